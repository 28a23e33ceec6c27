// NDC xy of corner `i` (0, 1, 2) of one triangle that covers the whole viewport.
fn fullscreen_xy(i: u32) -> vec2<f32> {
    return vec2<f32>(f32((i << 1u) & 2u) * 2.0 - 1.0, f32(i & 2u) * 2.0 - 1.0);
}
