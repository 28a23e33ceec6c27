// Copies the resolved viewport texture into the host render pass (egui's), whose viewport
// is set to the 3D view's rectangle.

@group(0) @binding(0) var viewport_tex: texture_2d<f32>;
@group(0) @binding(1) var viewport_sampler: sampler;

struct BlitOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_blit(@builtin(vertex_index) i: u32) -> BlitOut {
    let xy = fullscreen_xy(i);
    var out: BlitOut;
    out.clip = vec4<f32>(xy, 0.0, 1.0);
    out.uv = vec2<f32>(xy.x * 0.5 + 0.5, 0.5 - xy.y * 0.5);
    return out;
}

@fragment
fn fs_blit(f: BlitOut) -> @location(0) vec4<f32> {
    return textureSample(viewport_tex, viewport_sampler, f.uv);
}
