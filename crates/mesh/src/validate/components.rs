//! Connected components and the referenced-vertex mask.

use super::union_find::UnionFind;
use crate::TriMesh;

/// `mask[v]` is true when some triangle uses vertex `v`. Length `mesh.positions.len()`.
/// Unreferenced vertices stay in the mesh (never renumbered) but are not part of a
/// solve.
pub fn referenced_mask(mesh: &TriMesh) -> Vec<bool> {
    let mut mask = vec![false; mesh.positions.len()];
    for t in &mesh.triangles {
        for &v in t {
            if let Some(m) = mask.get_mut(v as usize) {
                *m = true;
            }
        }
    }
    mask
}

/// Component counts.
pub(crate) struct Components {
    /// Connected components of the referenced vertices, through triangles.
    pub count: usize,
    /// Components with negative signed volume (only counted when `closed`).
    pub inward: usize,
}

/// Counts connected components of the referenced vertices (unreferenced vertices do
/// not count) and, for a closed mesh, those with negative signed volume
/// `Σ a · (b × c) / 6`.
pub(crate) fn components(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    referenced: &[bool],
    closed: bool,
) -> Components {
    let n = positions.len();
    let mut uf = UnionFind::new(n);
    for t in triangles {
        uf.union(t[0], t[1]);
        uf.union(t[1], t[2]);
    }
    let count = (0..n)
        .filter(|&v| referenced[v] && uf.find(v as u32) == v as u32)
        .count();
    let mut inward = 0;
    if closed {
        let mut vol = vec![0.0f64; n];
        for t in triangles {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let cross = [
                b[1] * c[2] - b[2] * c[1],
                b[2] * c[0] - b[0] * c[2],
                b[0] * c[1] - b[1] * c[0],
            ];
            let r = uf.find(t[0]) as usize;
            vol[r] += (a[0] * cross[0] + a[1] * cross[1] + a[2] * cross[2]) / 6.0;
        }
        inward = vol.iter().filter(|&&v| v < 0.0).count();
    }
    Components { count, inward }
}
