// Shared by the scene shaders: the per-frame uniform, and the full-screen triangle.

struct Frame {
    clip_from_world: mat4x4<f32>,
    world_from_clip: mat4x4<f32>,
    eye_world: vec4<f32>,
    // xyz: unit direction towards the key light, world space.
    light_dir_world: vec4<f32>,
    // x: ground height (along `up`), y: grid spacing, z: grid on (1) / off (0), w: far
    // distance.
    ground: vec4<f32>,
    // xyz: the world's up axis (+y or +z), unit.
    up_world: vec4<f32>,
    // rgb: wireframe colour (gamma), a: opacity.
    wire_color: vec4<f32>,
};
