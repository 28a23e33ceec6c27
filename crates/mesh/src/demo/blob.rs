//! `blob`: a smooth closed shape of 40 962 vertices for speed tests: an icosphere
//! (6 subdivisions) stretched along y and displaced by low-frequency waves.
//! Static: the bottom 10 % (in y); handle: the top 10 %.

use std::collections::HashMap;

use super::{Demo, select};
use crate::TriMesh;

/// Subdivision levels of the icosahedron (10 · 4^L + 2 vertices).
const LEVELS: u32 = 6;

fn normalize(p: [f64; 3]) -> [f64; 3] {
    let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    [p[0] / l, p[1] / l, p[2] / l]
}

/// Unit icosphere with `levels` midpoint subdivisions, outward oriented
/// (10 · 4^levels + 2 vertices).
pub fn icosphere(levels: u32) -> TriMesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut positions: Vec<[f64; 3]> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .into_iter()
    .map(normalize)
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(triangles.len() * 3 / 2);
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for t in &triangles {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                m[k] = *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let (pa, pb) = (positions[a as usize], positions[b as usize]);
                    positions.push(normalize([pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]]));
                    (positions.len() - 1) as u32
                });
            }
            next.push([t[0], m[0], m[2]]);
            next.push([t[1], m[1], m[0]]);
            next.push([t[2], m[2], m[1]]);
            next.push([m[0], m[1], m[2]]);
        }
        triangles = next;
    }
    TriMesh {
        positions,
        triangles,
    }
}

pub(super) fn build() -> Demo {
    let mut mesh = icosphere(LEVELS);
    for p in &mut mesh.positions {
        let [x, y, z] = *p;
        let r = 1.0
            + 0.12 * (3.0 * x).sin() * (2.0 * y).cos()
            + 0.08 * (2.5 * z + 1.0).sin() * (1.5 * x).cos();
        *p = [0.9 * r * x, 1.5 * r * y, 0.8 * r * z];
    }
    let (lo, hi) = mesh.bounds().unwrap_or(([0.0; 3], [0.0; 3]));
    let h = hi[1] - lo[1];
    let static_vertices = select(&mesh, |p| p[1] < lo[1] + 0.1 * h);
    let handle_vertices = select(&mesh, |p| p[1] > hi[1] - 0.1 * h);
    Demo {
        name: "blob",
        title: "Blob (smooth, 41k vertices)",
        mesh,
        static_vertices,
        handle_vertices,
        suggested_move: super::SuggestedMove {
            description: "lean the top sideways",
            translation: [0.5, -0.1, 0.0],
            axis: [0.0, 0.0, 1.0],
            degrees: -20.0,
            max_rms_edge_error: 0.05,
        },
    }
}
