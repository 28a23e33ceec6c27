//! A cache-friendly internal vertex order: breadth-first over the mesh graph, so that a
//! vertex's neighbours have nearby indices and the gathers of the local step, the
//! right-hand side and the energy hit the cache. (Loop-subdivided and scanned meshes
//! often store neighbours far apart.)

use crate::topology::Csr;

/// Breadth-first order of the vertices of `adj` (n rows): `order[new] = old`. Each
/// component starts at its lowest-numbered vertex; isolated vertices keep their
/// relative order.
pub fn breadth_first(adj: &Csr) -> Vec<u32> {
    let n = adj.offsets.len().saturating_sub(1);
    let mut order = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    for start in 0..n {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        let mut head = order.len();
        order.push(start as u32);
        while head < order.len() {
            let v = order[head] as usize;
            head += 1;
            for &u in adj.row(v) {
                if !seen[u as usize] {
                    seen[u as usize] = true;
                    order.push(u);
                }
            }
        }
    }
    order
}

/// The inverse permutation: `rank[order[k]] = k`.
pub fn inverse(order: &[u32]) -> Vec<u32> {
    let mut rank = vec![0u32; order.len()];
    for (k, &o) in order.iter().enumerate() {
        rank[o as usize] = k as u32;
    }
    rank
}
