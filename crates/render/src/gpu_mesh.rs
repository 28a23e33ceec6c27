//! GPU buffers of one triangle mesh.

use wgpu::util::DeviceExt;

use crate::normals::{unique_edges, vertex_normals_into};

/// The GPU copy of a mesh: positions, normals and colours (one entry per vertex), the
/// triangle index buffer, and the edge index buffer of the wireframe.
///
/// Topology is fixed at creation; positions and colours can be updated every frame.
pub struct GpuMesh {
    positions: wgpu::Buffer,
    normals: wgpu::Buffer,
    colors: wgpu::Buffer,
    triangles: wgpu::Buffer,
    edges: wgpu::Buffer,
    vertex_count: u32,
    triangle_index_count: u32,
    edge_index_count: u32,
    triangles_cpu: Vec<[u32; 3]>,
    normals_scratch: Vec<[f32; 3]>,
}

impl GpuMesh {
    /// Uploads a mesh. `positions_world`: n × 3; `triangles`: m × 3 indices `< n`;
    /// `colors`: n × RGBA8 (gamma-encoded), or empty for a uniform grey.
    pub fn new(
        device: &wgpu::Device,
        positions_world: &[[f32; 3]],
        triangles: &[[u32; 3]],
        colors: &[[u8; 4]],
    ) -> Self {
        let n = positions_world.len();
        // Drop triangles that index past the vertex array rather than letting the GPU
        // read out of bounds (the mesh loader rejects them earlier; this is a guard).
        let triangles_cpu: Vec<[u32; 3]> = triangles
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&i| (i as usize) < n))
            .collect();
        let mut normals = Vec::new();
        vertex_normals_into(positions_world, &triangles_cpu, &mut normals);
        let edges = unique_edges(&triangles_cpu);
        let grey = vec![[200u8, 200, 200, 255]; n];
        let colors = if colors.len() == n { colors } else { &grey };

        // wgpu refuses zero-sized vertex buffers on some backends: pad to one element.
        let pad3 = [[0.0f32; 3]];
        let vb = |label: &str, data: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: data,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            })
        };
        let nonempty3 = |v: &[[f32; 3]]| -> Vec<u8> {
            if v.is_empty() {
                bytemuck::cast_slice(&pad3).to_vec()
            } else {
                bytemuck::cast_slice(v).to_vec()
            }
        };
        let positions = vb("cactus positions", &nonempty3(positions_world));
        let normals_buf = vb("cactus normals", &nonempty3(&normals));
        let color_bytes: Vec<u8> = if colors.is_empty() {
            vec![0; 4]
        } else {
            bytemuck::cast_slice(colors).to_vec()
        };
        let colors_buf = vb("cactus colors", &color_bytes);
        let ib = |label: &str, data: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: if data.is_empty() { &[0u8; 4] } else { data },
                usage: wgpu::BufferUsages::INDEX,
            })
        };
        let triangles_buf = ib("cactus triangles", bytemuck::cast_slice(&triangles_cpu));
        let edges_buf = ib("cactus edges", bytemuck::cast_slice(&edges));
        Self {
            positions,
            normals: normals_buf,
            colors: colors_buf,
            triangles: triangles_buf,
            edges: edges_buf,
            vertex_count: n as u32,
            triangle_index_count: (triangles_cpu.len() * 3) as u32,
            edge_index_count: (edges.len() * 2) as u32,
            triangles_cpu,
            normals_scratch: normals,
        }
    }

    /// Number of vertices n.
    pub fn vertex_count(&self) -> u32 {
        self.vertex_count
    }

    /// Replaces all positions (n × 3, world space) and recomputes the normals.
    /// Ignored if the length does not match the mesh.
    pub fn update_positions(&mut self, queue: &wgpu::Queue, positions_world: &[[f32; 3]]) {
        if positions_world.len() != self.vertex_count as usize || positions_world.is_empty() {
            return;
        }
        vertex_normals_into(
            positions_world,
            &self.triangles_cpu,
            &mut self.normals_scratch,
        );
        queue.write_buffer(&self.positions, 0, bytemuck::cast_slice(positions_world));
        queue.write_buffer(
            &self.normals,
            0,
            bytemuck::cast_slice(&self.normals_scratch),
        );
    }

    /// Replaces all vertex colours (n × RGBA8, gamma-encoded). Ignored on length mismatch.
    pub fn update_colors(&mut self, queue: &wgpu::Queue, colors: &[[u8; 4]]) {
        if colors.len() != self.vertex_count as usize || colors.is_empty() {
            return;
        }
        queue.write_buffer(&self.colors, 0, bytemuck::cast_slice(colors));
    }

    pub(crate) fn draw_shaded(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.triangle_index_count == 0 {
            return;
        }
        pass.set_vertex_buffer(0, self.positions.slice(..));
        pass.set_vertex_buffer(1, self.normals.slice(..));
        pass.set_vertex_buffer(2, self.colors.slice(..));
        pass.set_index_buffer(self.triangles.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.triangle_index_count, 0, 0..1);
    }

    pub(crate) fn draw_wire(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.edge_index_count == 0 {
            return;
        }
        pass.set_vertex_buffer(0, self.positions.slice(..));
        pass.set_index_buffer(self.edges.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.edge_index_count, 0, 0..1);
    }
}
