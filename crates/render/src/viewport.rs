//! Pipelines and offscreen targets of the 3D viewport.
//!
//! [`ViewportRenderer::render`] draws background, mesh and wireframe into a multisampled
//! colour + depth target of the viewport's size, resolved into a single-sample
//! `Rgba8Unorm` texture. [`ViewportRenderer::paint`] copies that texture into a host render
//! pass (egui's), so MSAA and depth do not depend on how the host pass is configured.

use std::borrow::Cow;

use glam::Mat4;
use wgpu::util::DeviceExt;

use crate::camera::OrbitCamera;
use crate::gpu_mesh::GpuMesh;
use crate::shaders;

/// Colour format of the offscreen target (gamma-encoded, like egui's framebuffer).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth format of the offscreen target.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// Per-frame settings of the viewport besides the camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSettings {
    /// Draw the wireframe overlay.
    pub wireframe: bool,
    /// Draw the ground grid.
    pub grid: bool,
    /// Height of the ground plane along the camera's up axis, usually the mesh's lowest point.
    pub ground_height: f32,
    /// Distance between minor grid lines, world units.
    pub grid_spacing: f32,
}

impl Default for FrameSettings {
    fn default() -> Self {
        Self {
            wireframe: false,
            grid: true,
            ground_height: 0.0,
            grid_spacing: 0.1,
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FrameUniform {
    clip_from_world: [[f32; 4]; 4],
    world_from_clip: [[f32; 4]; 4],
    eye_world: [f32; 4],
    light_dir_world: [f32; 4],
    ground: [f32; 4],
    up_world: [f32; 4],
    wire_color: [f32; 4],
}

struct Targets {
    size: [u32; 2],
    msaa_color: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
    blit_bind_group: Option<wgpu::BindGroup>,
}

/// Renders the 3D viewport offscreen and blits it into a host pass.
pub struct ViewportRenderer {
    sample_count: u32,
    frame_buffer: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    background: wgpu::RenderPipeline,
    shaded: wgpu::RenderPipeline,
    wire: wgpu::RenderPipeline,
    blit: Option<(wgpu::RenderPipeline, wgpu::BindGroupLayout, wgpu::Sampler)>,
    targets: Option<Targets>,
}

fn shader(device: &wgpu::Device, label: &str, src: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(src)),
    })
}

impl ViewportRenderer {
    /// Creates the pipelines.
    ///
    /// `sample_count`: MSAA samples of the offscreen target (use
    /// [`Self::best_sample_count`]). `host_format`: the colour format of the pass that
    /// [`Self::paint`] draws into (egui's target format, single-sampled, no depth), or
    /// `None` when the result is only read back (tests).
    pub fn new(
        device: &wgpu::Device,
        sample_count: u32,
        host_format: Option<wgpu::TextureFormat>,
    ) -> Self {
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("cactus frame layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let frame_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("cactus frame uniform"),
            contents: bytemuck::bytes_of(&FrameUniform::zeroed_default()),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("cactus frame"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("cactus scene layout"),
            bind_group_layouts: &[Some(&frame_layout)],
            immediate_size: 0,
        });
        let mesh_module = shader(device, "cactus mesh.wgsl", shaders::MESH);
        let bg_module = shader(device, "cactus background.wgsl", shaders::BACKGROUND);
        let multisample = wgpu::MultisampleState {
            count: sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let depth = |write: bool, compare: wgpu::CompareFunction| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(compare),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        };
        let pipeline = |label: &str,
                        module: &wgpu::ShaderModule,
                        vs: &str,
                        fs: &str,
                        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                        topology: wgpu::PrimitiveTopology,
                        depth_state: wgpu::DepthStencilState,
                        blend: Option<wgpu::BlendState>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some(vs),
                    buffers,
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    ..Default::default()
                },
                depth_stencil: Some(depth_state),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(fs),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOR_FORMAT,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let background = pipeline(
            "cactus background",
            &bg_module,
            "vs_background",
            "fs_background",
            &[],
            wgpu::PrimitiveTopology::TriangleList,
            depth(false, wgpu::CompareFunction::Always),
            None,
        );
        let vec3_layout = |location: u32| wgpu::VertexBufferLayout {
            array_stride: 12,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: match location {
                0 => &wgpu::vertex_attr_array![0 => Float32x3],
                _ => &wgpu::vertex_attr_array![1 => Float32x3],
            },
        };
        let color_layout = wgpu::VertexBufferLayout {
            array_stride: 4,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![2 => Unorm8x4],
        };
        let shaded = pipeline(
            "cactus shaded mesh",
            &mesh_module,
            "vs_mesh",
            "fs_mesh",
            &[
                Some(vec3_layout(0)),
                Some(vec3_layout(1)),
                Some(color_layout),
            ],
            wgpu::PrimitiveTopology::TriangleList,
            depth(true, wgpu::CompareFunction::Less),
            None,
        );
        let wire = pipeline(
            "cactus wireframe",
            &mesh_module,
            "vs_wire",
            "fs_wire",
            &[Some(vec3_layout(0))],
            wgpu::PrimitiveTopology::LineList,
            depth(false, wgpu::CompareFunction::LessEqual),
            Some(wgpu::BlendState::ALPHA_BLENDING),
        );
        let blit = host_format.map(|format| Self::blit_pipeline(device, format));
        Self {
            sample_count,
            frame_buffer,
            frame_bind_group,
            background,
            shaded,
            wire,
            blit,
            targets: None,
        }
    }

    /// The largest MSAA sample count (4, else 1) the adapter supports for the target.
    pub fn best_sample_count(adapter: &wgpu::Adapter) -> u32 {
        let color = adapter.get_texture_format_features(COLOR_FORMAT);
        let depth = adapter.get_texture_format_features(DEPTH_FORMAT);
        if color.flags.sample_count_supported(4) && depth.flags.sample_count_supported(4) {
            4
        } else {
            1
        }
    }

    /// MSAA samples of the offscreen target.
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    fn blit_pipeline(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
    ) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout, wgpu::Sampler) {
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("cactus blit layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("cactus blit pipeline layout"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let module = shader(device, "cactus blit.wgsl", shaders::BLIT);
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("cactus blit"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_blit"),
                buffers: &[],
                compilation_options: wgpu::PipelineCompilationOptions::default(),
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_blit"),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
                compilation_options: wgpu::PipelineCompilationOptions::default(),
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("cactus blit sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        (pipeline, bgl, sampler)
    }

    fn ensure_targets(&mut self, device: &wgpu::Device, size: [u32; 2]) {
        let size = [size[0].max(1), size[1].max(1)];
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let extent = wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        };
        let tex = |label: &str, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let msaa_color = (self.sample_count > 1).then(|| {
            tex(
                "cactus msaa color",
                COLOR_FORMAT,
                self.sample_count,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&Default::default())
        });
        let depth = tex(
            "cactus depth",
            DEPTH_FORMAT,
            self.sample_count,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
        .create_view(&Default::default());
        let resolved = tex(
            "cactus viewport color",
            COLOR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
        );
        let resolved_view = resolved.create_view(&Default::default());
        let blit_bind_group = self.blit.as_ref().map(|(_, bgl, sampler)| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("cactus blit"),
                layout: bgl,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&resolved_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(sampler),
                    },
                ],
            })
        });
        self.targets = Some(Targets {
            size,
            msaa_color,
            depth,
            resolved,
            resolved_view,
            blit_bind_group,
        });
    }

    /// Renders one frame of `mesh` seen by `camera` into the offscreen target of
    /// `size_px` (physical pixels), recording into `encoder`.
    #[allow(clippy::too_many_arguments)] // the wgpu context plus the frame's inputs
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        mesh: Option<&GpuMesh>,
        camera: &OrbitCamera,
        settings: &FrameSettings,
        size_px: [u32; 2],
    ) {
        self.ensure_targets(device, size_px);
        let Some(targets) = &self.targets else { return };
        let aspect = targets.size[0] as f32 / targets.size[1] as f32;
        let clip_from_world = camera.clip_from_world(aspect);
        let world_from_clip = clip_from_world.inverse();
        let eye = camera.eye_world();
        // Key light from above, slightly to the camera's right.
        let world_from_view = camera.world_from_view();
        let up = camera.up.up_world();
        let light = (world_from_view.x_axis.truncate() * 0.4
            + up * 0.8
            + world_from_view.z_axis.truncate() * 0.5)
            .normalize();
        let (_, far) = camera.near_far();
        let uniform = FrameUniform {
            clip_from_world: clip_from_world.to_cols_array_2d(),
            world_from_clip: world_from_clip.to_cols_array_2d(),
            eye_world: eye.extend(1.0).to_array(),
            light_dir_world: light.extend(0.0).to_array(),
            ground: [
                settings.ground_height,
                settings.grid_spacing,
                if settings.grid { 1.0 } else { 0.0 },
                far,
            ],
            up_world: up.extend(0.0).to_array(),
            wire_color: [0.05, 0.06, 0.08, 0.55],
        };
        queue.write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&uniform));

        let (view, resolve_target) = match &targets.msaa_color {
            Some(msaa) => (msaa, Some(&targets.resolved_view)),
            None => (&targets.resolved_view, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("cactus viewport"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.frame_bind_group, &[]);
        pass.set_pipeline(&self.background);
        pass.draw(0..3, 0..1);
        if let Some(mesh) = mesh {
            pass.set_pipeline(&self.shaded);
            mesh.draw_shaded(&mut pass);
            if settings.wireframe {
                pass.set_pipeline(&self.wire);
                mesh.draw_wire(&mut pass);
            }
        }
    }

    /// Draws the last rendered frame into `pass`, whose viewport the host has set to the
    /// 3D view's rectangle. Does nothing before the first [`Self::render`] or without a
    /// host format.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let (Some((pipeline, _, _)), Some(targets)) = (&self.blit, &self.targets) else {
            return;
        };
        let Some(bind_group) = &targets.blit_bind_group else {
            return;
        };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.draw(0..3, 0..1);
    }

    /// The resolved single-sample colour texture of the last frame (`Rgba8Unorm`).
    pub fn color_texture(&self) -> Option<&wgpu::Texture> {
        self.targets.as_ref().map(|t| &t.resolved)
    }

    /// The clip-from-world matrix used for a target of `size_px`.
    pub fn clip_from_world(camera: &OrbitCamera, size_px: [u32; 2]) -> Mat4 {
        camera.clip_from_world(size_px[0].max(1) as f32 / size_px[1].max(1) as f32)
    }
}

impl FrameUniform {
    fn zeroed_default() -> Self {
        bytemuck::Zeroable::zeroed()
    }
}
