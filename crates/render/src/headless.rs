//! A wgpu device without a window, for native tests and offline renders.

/// Creates a device on the first software or hardware adapter (lavapipe on CI).
///
/// Honours `WGPU_BACKEND` (e.g. `gl`). Fails with a clear message when no adapter exists,
/// so tests that need a GPU fail loudly instead of skipping.
pub fn headless_device() -> Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue), String> {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends =
        wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::GL);
    let instance = wgpu::Instance::new(desc);
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::LowPower,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .map_err(|e| {
        format!(
            "no wgpu adapter found ({e}); install Mesa's lavapipe: \
             `apt-get install mesa-vulkan-drivers`"
        )
    })?;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("cactus headless"),
        required_limits:
            wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .map_err(|e| format!("could not create a wgpu device: {e}"))?;
    Ok((adapter, device, queue))
}
