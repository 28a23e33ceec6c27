//! The closed quad surface of a set of unit voxels.

use std::collections::HashMap;

use super::quads::QuadMesh;

/// Boundary quads of the voxels `filled(i, j, k)` for `i, j, k` in `lo..hi`, with
/// corners at `lattice × cell` (model units), oriented outward. Lattice points shared
/// by several quads are one vertex. The caller must avoid voxels that touch only along
/// an edge or at a corner (that would be non-manifold).
pub(crate) fn surface(
    lo: [i32; 3],
    hi: [i32; 3],
    cell: f64,
    filled: impl Fn(i32, i32, i32) -> bool,
) -> QuadMesh {
    let mut out = QuadMesh::default();
    let mut index: HashMap<[i32; 3], u32> = HashMap::new();
    let mut vertex = |p: [i32; 3], out: &mut QuadMesh| -> u32 {
        *index.entry(p).or_insert_with(|| {
            out.positions
                .push([p[0] as f64 * cell, p[1] as f64 * cell, p[2] as f64 * cell]);
            (out.positions.len() - 1) as u32
        })
    };
    let inside = |i: i32, j: i32, k: i32| {
        i >= lo[0]
            && i < hi[0]
            && j >= lo[1]
            && j < hi[1]
            && k >= lo[2]
            && k < hi[2]
            && filled(i, j, k)
    };
    for i in lo[0]..hi[0] {
        for j in lo[1]..hi[1] {
            for k in lo[2]..hi[2] {
                if !inside(i, j, k) {
                    continue;
                }
                for axis in 0..3 {
                    for side in [0, 1] {
                        let mut n = [i, j, k];
                        n[axis] += if side == 1 { 1 } else { -1 };
                        if inside(n[0], n[1], n[2]) {
                            continue;
                        }
                        // The face lies at coordinate c[axis] = cell + side; u, v span it.
                        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                        let corner = |du: i32, dv: i32| {
                            let mut c = [i, j, k];
                            c[axis] += side;
                            c[u] += du;
                            c[v] += dv;
                            c
                        };
                        // (u, v, axis) is right-handed, so (0,0)→(1,0)→(1,1)→(0,1) is
                        // counter-clockwise seen from +axis.
                        let mut q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                        if side == 0 {
                            q.reverse();
                        }
                        let quad = q.map(|c| vertex(c, &mut out));
                        out.quads.push(quad);
                    }
                }
            }
        }
    }
    out
}
