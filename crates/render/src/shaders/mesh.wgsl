// Shaded mesh with per-vertex colours, and the wireframe overlay.
// Output is gamma-encoded (sRGB curve) into an Rgba8Unorm target, like egui's.

@group(0) @binding(0) var<uniform> frame: Frame;

struct MeshIn {
    @location(0) pos_world: vec3<f32>,
    @location(1) normal_world: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) pos_world: vec3<f32>,
    @location(1) normal_world: vec3<f32>,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_mesh(v: MeshIn) -> MeshOut {
    var out: MeshOut;
    out.clip = frame.clip_from_world * vec4<f32>(v.pos_world, 1.0);
    out.pos_world = v.pos_world;
    out.normal_world = v.normal_world;
    out.color = v.color;
    return out;
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    return pow(max(c, vec3<f32>(0.0)), vec3<f32>(2.2));
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    return pow(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(1.0 / 2.2));
}

@fragment
fn fs_mesh(f: MeshOut) -> @location(0) vec4<f32> {
    let to_eye = normalize(frame.eye_world.xyz - f.pos_world);
    var n = f.normal_world;
    let len = length(n);
    if (len > 1e-12) {
        n = n / len;
    } else {
        n = to_eye;
    }
    // Two-sided lighting: back faces of open meshes are lit like front faces.
    if (dot(n, to_eye) < 0.0) {
        n = -n;
    }
    let l = normalize(frame.light_dir_world.xyz);
    let base = srgb_to_linear(f.color.rgb);
    let key = max(dot(n, l), 0.0);
    let head = max(dot(n, to_eye), 0.0);
    let sky = 0.5 + 0.5 * n.y;
    let h = normalize(l + to_eye);
    let spec = pow(max(dot(n, h), 0.0), 48.0) * 0.18;
    let lit = base * (0.62 * key + 0.28 * head + 0.16 * sky) + vec3<f32>(spec);
    return vec4<f32>(linear_to_srgb(lit), 1.0);
}

struct WireOut {
    @builtin(position) clip: vec4<f32>,
};

@vertex
fn vs_wire(@location(0) pos_world: vec3<f32>) -> WireOut {
    // Pull the line slightly towards the eye so it wins the depth test against its faces.
    let toward_eye = (frame.eye_world.xyz - pos_world) * 0.002;
    var out: WireOut;
    out.clip = frame.clip_from_world * vec4<f32>(pos_world + toward_eye, 1.0);
    return out;
}

@fragment
fn fs_wire() -> @location(0) vec4<f32> {
    return frame.wire_color;
}
