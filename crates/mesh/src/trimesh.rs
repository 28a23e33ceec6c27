//! The in-memory triangle mesh.

/// An indexed triangle mesh.
///
/// `positions[i]` is vertex `i` in model space (units of the file). `triangles[t]` holds
/// three indices into `positions`, counter-clockwise seen from outside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions, shape n × 3.
    pub positions: Vec<[f64; 3]>,
    /// Triangles, shape m × 3, each index `< positions.len()`.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Number of vertices n.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles m.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Axis-aligned bounding box `(min, max)` of all positions, or `None` when empty.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let first = *self.positions.first()?;
        let mut lo = first;
        let mut hi = first;
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        Some((lo, hi))
    }
}
