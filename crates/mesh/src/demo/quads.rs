//! Quad meshes and their triangulation.

use crate::TriMesh;

/// A quad mesh: `quads[f]` lists 4 vertex indices counter-clockwise seen from outside.
#[derive(Clone, Debug, Default)]
pub(crate) struct QuadMesh {
    /// Vertex positions, n × 3.
    pub positions: Vec<[f64; 3]>,
    /// Quads, f × 4.
    pub quads: Vec<[u32; 4]>,
}

fn dist2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]) * (a[k] - b[k])).sum()
}

impl QuadMesh {
    /// Splits every quad into two triangles along its shorter diagonal (ties broken
    /// by `tie(face index)`: `true` = diagonal from corner 0).
    pub fn triangulate(self, tie: impl Fn(usize) -> bool) -> TriMesh {
        let mut triangles = Vec::with_capacity(self.quads.len() * 2);
        for (f, q) in self.quads.iter().enumerate() {
            let p = |i: usize| self.positions[q[i] as usize];
            let d02 = dist2(p(0), p(2));
            let d13 = dist2(p(1), p(3));
            let from0 = if (d02 - d13).abs() <= 1e-12 * (d02 + d13) {
                tie(f)
            } else {
                d02 < d13
            };
            if from0 {
                triangles.push([q[0], q[1], q[2]]);
                triangles.push([q[0], q[2], q[3]]);
            } else {
                triangles.push([q[1], q[2], q[3]]);
                triangles.push([q[1], q[3], q[0]]);
            }
        }
        TriMesh {
            positions: self.positions,
            triangles,
        }
    }
}
