//! The wgpu paint callback of the 3D view, and the GPU resources it keeps in egui-wgpu's
//! callback resources.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use cactus_render::{FrameSettings, GpuMesh, OrbitCamera, ViewportRenderer};

/// GPU state of the viewport, stored once in `egui_wgpu::Renderer::callback_resources`.
pub struct ViewportResources {
    renderer: ViewportRenderer,
    mesh: Option<GpuMesh>,
    mesh_id: u64,
    positions_version: u64,
    colors_version: u64,
}

impl ViewportResources {
    /// Creates the pipelines for a host pass of `target_format` (egui's framebuffer).
    pub fn new(render_state: &egui_wgpu::RenderState) -> Self {
        let samples = if is_software_browser_adapter(&render_state.adapter.get_info()) {
            1
        } else {
            ViewportRenderer::best_sample_count(&render_state.adapter)
        };
        Self {
            renderer: ViewportRenderer::new(
                &render_state.device,
                samples,
                Some(render_state.target_format),
            ),
            mesh: None,
            mesh_id: 0,
            positions_version: 0,
            colors_version: 0,
        }
    }

    /// Installs the resources into the egui renderer. Call once at start-up.
    pub fn install(render_state: &egui_wgpu::RenderState) {
        let resources = Self::new(render_state);
        render_state
            .renderer
            .write()
            .callback_resources
            .insert(resources);
    }
}

/// What one frame of the viewport needs: the camera, settings, and the mesh data, which
/// is uploaded only when its id or versions differ from what the GPU has.
#[derive(Clone)]
pub struct ViewportFrame {
    /// The camera of this frame.
    pub camera: OrbitCamera,
    /// Wireframe, grid and ground settings.
    pub settings: FrameSettings,
    /// Size of the viewport in physical pixels.
    pub size_px: [u32; 2],
    /// The mesh to draw, if any.
    pub mesh: Option<MeshFrame>,
    /// Incremented each time the GPU renders a frame (read by `window.cactus`).
    pub gpu_frames: Arc<AtomicU64>,
}

/// The mesh data of a frame, shared (not copied) with the editor.
#[derive(Clone)]
pub struct MeshFrame {
    /// Topology id ([`crate::document::Document::mesh_id`]).
    pub mesh_id: u64,
    /// Current positions, n × 3, world space.
    pub positions: Arc<Vec<[f32; 3]>>,
    /// Version of `positions`.
    pub positions_version: u64,
    /// Triangles, m × 3.
    pub triangles: Arc<Vec<[u32; 3]>>,
    /// Vertex colours, n × RGBA8.
    pub colors: Arc<Vec<[u8; 4]>>,
    /// Version of `colors`.
    pub colors_version: u64,
}

impl egui_wgpu::CallbackTrait for ViewportFrame {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        egui_encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(res) = resources.get_mut::<ViewportResources>() else {
            return Vec::new();
        };
        match &self.mesh {
            Some(m) if m.mesh_id != res.mesh_id || res.mesh.is_none() => {
                res.mesh = Some(GpuMesh::new(device, &m.positions, &m.triangles, &m.colors));
                res.mesh_id = m.mesh_id;
                res.positions_version = m.positions_version;
                res.colors_version = m.colors_version;
            }
            Some(m) => {
                if let Some(gpu_mesh) = &mut res.mesh {
                    if m.positions_version != res.positions_version {
                        gpu_mesh.update_positions(queue, &m.positions);
                        res.positions_version = m.positions_version;
                    }
                    if m.colors_version != res.colors_version {
                        gpu_mesh.update_colors(queue, &m.colors);
                        res.colors_version = m.colors_version;
                    }
                }
            }
            None => {
                res.mesh = None;
                res.mesh_id = 0;
            }
        }
        res.renderer.render(
            device,
            queue,
            egui_encoder,
            res.mesh.as_ref(),
            &self.camera,
            &self.settings,
            self.size_px,
        );
        self.gpu_frames.fetch_add(1, Ordering::Relaxed);
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(res) = resources.get::<ViewportResources>() {
            res.renderer.paint(render_pass);
        }
    }
}

/// A browser rendering in software (SwiftShader, llvmpipe): it rasterises on the CPU that
/// also runs the page and the solver, so 4× MSAA would cost most of each frame. Native
/// software adapters (lavapipe in tests) keep MSAA so that pictures match.
fn is_software_browser_adapter(info: &wgpu::AdapterInfo) -> bool {
    let name = info.name.to_ascii_lowercase();
    cfg!(target_arch = "wasm32")
        && (info.device_type == wgpu::DeviceType::Cpu
            || ["swiftshader", "llvmpipe", "software"]
                .iter()
                .any(|s| name.contains(s)))
}
