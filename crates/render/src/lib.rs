//! The Cactus viewport renderer (wgpu), independent of egui.
//!
//! - [`camera`]: the orbit camera and all camera math (`world_from_view`, `clip_from_world`,
//!   rays through the cursor). Picking and the gizmo reuse it.
//! - [`normals`]: area-weighted vertex normals, recomputed whenever positions change.
//! - [`gpu_mesh`]: GPU buffers of one mesh (positions, normals, colours, triangles, edges).
//! - [`viewport`]: pipelines and offscreen targets; renders background grid, shaded mesh
//!   and wireframe into an MSAA texture, resolves it, and blits it into a host render pass.
//! - [`headless`]: a windowless device for tests (native only).
//! - [`readback`]: copies a texture back to the CPU (tests and screenshots).
//! - [`shaders`]: the WGSL sources.

#![warn(missing_docs)]

pub mod camera;
pub mod gpu_mesh;
#[cfg(not(target_arch = "wasm32"))]
pub mod headless;
pub mod normals;
pub mod readback;
pub mod shaders;
pub mod viewport;

pub use camera::{OrbitCamera, Projection, Ray, UpAxis};
pub use gpu_mesh::GpuMesh;
pub use viewport::{FrameSettings, ViewportRenderer};
