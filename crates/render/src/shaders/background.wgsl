// Background: a vertical gradient, and a ground grid on the plane up · p = ground height
// (up: +y or +z), for perspective and orthographic views alike.

@group(0) @binding(0) var<uniform> frame: Frame;

struct BgOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
};

@vertex
fn vs_background(@builtin(vertex_index) i: u32) -> BgOut {
    let xy = fullscreen_xy(i);
    var out: BgOut;
    out.clip = vec4<f32>(xy, 0.0, 1.0);
    out.ndc = xy;
    return out;
}

fn grid_line(coord: vec2<f32>) -> f32 {
    let w = fwidth(coord);
    let g = abs(fract(coord - 0.5) - 0.5) / max(w, vec2<f32>(1e-6));
    return 1.0 - min(min(g.x, g.y), 1.0);
}

@fragment
fn fs_background(f: BgOut) -> @location(0) vec4<f32> {
    let top = vec3<f32>(0.36, 0.40, 0.47);
    let bottom = vec3<f32>(0.12, 0.13, 0.15);
    let s = clamp(f.ndc.y * 0.5 + 0.5, 0.0, 1.0);
    var color = mix(bottom, top, s);

    let near_h = frame.world_from_clip * vec4<f32>(f.ndc, 0.0, 1.0);
    let far_h = frame.world_from_clip * vec4<f32>(f.ndc, 1.0, 1.0);
    let near_p = near_h.xyz / near_h.w;
    let far_p = far_h.xyz / far_h.w;
    let dir = normalize(far_p - near_p);
    // The ray starts on the near plane: the eye for a perspective view, a point of the
    // eye plane's parallel for an orthographic one.
    let origin = near_p;
    let up = frame.up_world.xyz;
    let spacing = max(frame.ground.y, 1e-6);
    // Always evaluate derivatives in uniform control flow.
    var t = -1.0;
    let along = dot(dir, up);
    if (abs(along) > 1e-6) {
        t = (frame.ground.x - dot(origin, up)) / along;
    }
    let hit = origin + dir * max(t, 0.0);
    // The plane's own coordinates: x and the horizontal axis that is not up.
    var coord = hit.xz / spacing;
    if (up.z > 0.5) {
        coord = hit.xy / spacing;
    }
    let minor = grid_line(coord);
    let major = grid_line(coord / 10.0);
    if (frame.ground.z > 0.5 && t > 0.0) {
        let fade = clamp(1.0 - t / (frame.ground.w * 0.35), 0.0, 1.0);
        let floor_color = vec3<f32>(0.20, 0.21, 0.24);
        color = mix(color, floor_color, 0.5 * fade);
        color = mix(color, vec3<f32>(0.55, 0.58, 0.62), max(minor * 0.35, major * 0.7) * fade);
    }
    return vec4<f32>(color, 1.0);
}
