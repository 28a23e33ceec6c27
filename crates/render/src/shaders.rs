//! WGSL sources of the viewport, embedded at compile time. `frame.wgsl` (the per-frame
//! uniform) and `fullscreen.wgsl` (the full-screen triangle) are prepended where used.

/// Background gradient and ground grid (full-screen triangle).
pub const BACKGROUND: &str = concat!(
    include_str!("shaders/frame.wgsl"),
    include_str!("shaders/fullscreen.wgsl"),
    include_str!("shaders/background.wgsl")
);
/// Shaded mesh with per-vertex colours, and the wireframe overlay.
pub const MESH: &str = concat!(
    include_str!("shaders/frame.wgsl"),
    include_str!("shaders/mesh.wgsl")
);
/// Copies the resolved viewport texture into the host (egui) render pass.
pub const BLIT: &str = concat!(
    include_str!("shaders/fullscreen.wgsl"),
    include_str!("shaders/blit.wgsl")
);

/// Every shader, with a name, for validation tests.
pub const ALL: &[(&str, &str)] = &[("background", BACKGROUND), ("mesh", MESH), ("blit", BLIT)];
