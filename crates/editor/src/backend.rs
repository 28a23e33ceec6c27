//! Which graphics backend the editor runs on.

/// The graphics backend in use, for the UI and `window.cactus.backend()`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BackendInfo {
    /// Short name: `webgpu`, `webgl2`, `vulkan`, `gl`, `metal`, `dx12` or `none`.
    pub name: String,
    /// The adapter's name as the driver reports it (e.g. "llvmpipe", "SwiftShader").
    pub adapter: String,
}

impl BackendInfo {
    /// Describes a wgpu adapter.
    pub fn from_adapter(adapter: &wgpu::Adapter) -> Self {
        let info = adapter.get_info();
        let name = match info.backend {
            wgpu::Backend::BrowserWebGpu => "webgpu",
            // On the web, wgpu's GL backend is WebGL2.
            wgpu::Backend::Gl if cfg!(target_arch = "wasm32") => "webgl2",
            wgpu::Backend::Gl => "gl",
            wgpu::Backend::Vulkan => "vulkan",
            wgpu::Backend::Metal => "metal",
            wgpu::Backend::Dx12 => "dx12",
            wgpu::Backend::Noop => "none",
        };
        Self {
            name: name.to_string(),
            adapter: info.name,
        }
    }
}
