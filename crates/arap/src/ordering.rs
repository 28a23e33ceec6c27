//! A cache-friendly internal vertex order: breadth-first over the mesh graph, so that a
//! vertex's neighbours have nearby indices and the gathers of the local step, the
//! right-hand side and the energy hit the cache. (Loop-subdivided and scanned meshes
//! often store neighbours far apart.) Then the constrained vertices whose neighbours are
//! all constrained go last, so that the local step can skip them in whole blocks.

use crate::topology::Csr;

/// Breadth-first order of the vertices of `adj` (n rows), `order[new] = old`, and where
/// each connected component begins in it: component c is `order[starts[c]..starts[c + 1]]`
/// (`starts` ends with n). Each component starts at its lowest-numbered vertex, so the
/// components come in order of their lowest vertex; an isolated vertex is a component of
/// its own.
pub fn breadth_first(adj: &Csr) -> (Vec<u32>, Vec<usize>) {
    let n = adj.offsets.len().saturating_sub(1);
    let mut order = Vec::with_capacity(n);
    let mut starts = Vec::new();
    let mut seen = vec![false; n];
    for start in 0..n {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        let mut head = order.len();
        starts.push(head);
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
    starts.push(n);
    (order, starts)
}

/// `order` (`order[new] = old`) with the constrained vertices whose neighbours are all
/// constrained moved to the end, each part keeping its relative order. The local step
/// keeps the rotations and energy of blocks whose cells are all constrained (see
/// `fixed_blocks::FixedBlocks`); in breadth-first order such vertices are mixed into blocks with
/// free ones (at armadillo_43k under the benchmark protocol, only 3872 of its 7403 are in
/// such blocks), at the end they fill whole blocks. The free vertices keep their order,
/// so the factorization does not change.
pub fn constrained_interior_last(
    order: Vec<u32>,
    adj: &Csr,
    is_free: impl Fn(usize) -> bool,
) -> Vec<u32> {
    let interior = |v: usize| cell_is_fixed(adj, &is_free, v);
    let (mut front, back): (Vec<u32>, Vec<u32>) =
        order.into_iter().partition(|&v| !interior(v as usize));
    front.extend(back);
    front
}

/// Whether vertex `v` and all its neighbours in `adj` are constrained: its cell does not
/// change while the constraints stay at their targets.
pub fn cell_is_fixed(adj: &Csr, is_free: impl Fn(usize) -> bool, v: usize) -> bool {
    !is_free(v) && adj.row(v).iter().all(|&j| !is_free(j as usize))
}

/// The inverse permutation: `rank[order[k]] = k`.
pub fn inverse(order: &[u32]) -> Vec<u32> {
    let mut rank = vec![0u32; order.len()];
    for (k, &o) in order.iter().enumerate() {
        rank[o as usize] = k as u32;
    }
    rank
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path 0 - 1 - … - (n−1).
    fn path(n: usize) -> Csr {
        let mut offsets = vec![0];
        let mut items = Vec::new();
        for v in 0..n {
            if v > 0 {
                items.push(v as u32 - 1);
            }
            if v + 1 < n {
                items.push(v as u32 + 1);
            }
            offsets.push(items.len());
        }
        Csr { offsets, items }
    }

    #[test]
    fn interior_constrained_vertices_go_last_in_order() {
        // 0..=3 constrained (interior: 0, 1, 2), 4..=7 free, 8..=11 constrained
        // (interior: 9, 10, 11).
        let adj = path(12);
        let free = |v: usize| (4..8).contains(&v);
        let (bfs, starts) = breadth_first(&adj);
        assert_eq!(starts, vec![0, adj.offsets.len() - 1]);
        let order = constrained_interior_last(bfs.clone(), &adj, free);
        assert_eq!(order, vec![3, 4, 5, 6, 7, 8, 0, 1, 2, 9, 10, 11]);
        // A permutation of the breadth-first order.
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..12).collect::<Vec<u32>>());
        assert_eq!(bfs, (0..12).collect::<Vec<u32>>());
    }

    #[test]
    fn free_vertices_keep_their_relative_order() {
        let adj = path(40);
        let free = |v: usize| !v.is_multiple_of(7) && !(20..30).contains(&v);
        let (bfs, starts) = breadth_first(&adj);
        assert_eq!(starts, vec![0, adj.offsets.len() - 1]);
        let order = constrained_interior_last(bfs.clone(), &adj, free);
        let free_in = |o: &[u32]| {
            o.iter()
                .copied()
                .filter(|&v| free(v as usize))
                .collect::<Vec<_>>()
        };
        assert_eq!(free_in(&order), free_in(&bfs));
        let interior =
            |v: u32| !free(v as usize) && adj.row(v as usize).iter().all(|&j| !free(j as usize));
        let first_interior = order
            .iter()
            .position(|&v| interior(v))
            .unwrap_or(order.len());
        assert!(order[first_interior..].iter().all(|&v| interior(v)));
        assert_eq!(order.len() - first_interior, (21..29).count());
    }
}
