//! Mesh connectivity: vertex adjacency (CSR), renumbering, components.

use crate::error::ArapError;

/// Compressed sparse rows over vertices: row `v` is `items[offsets[v]..offsets[v + 1]]`.
#[derive(Clone, Debug, Default)]
pub struct Csr {
    /// Row starts, length n + 1.
    pub offsets: Vec<usize>,
    /// Row contents, length `offsets[n]`.
    pub items: Vec<u32>,
}

impl Csr {
    /// The entries of row `v`.
    #[inline]
    pub fn row(&self, v: usize) -> &[u32] {
        &self.items[self.offsets[v]..self.offsets[v + 1]]
    }

    /// The slot (index into `items`) of entry `u` in row `v`, whose entries are sorted;
    /// `None` when `u` is not a neighbour of `v`.
    pub fn slot(&self, v: u32, u: u32) -> Option<usize> {
        let r = self.range(v as usize);
        self.items[r.clone()]
            .binary_search(&u)
            .ok()
            .map(|i| r.start + i)
    }

    /// Index range of row `v` in `items`.
    #[inline]
    pub fn range(&self, v: usize) -> std::ops::Range<usize> {
        self.offsets[v]..self.offsets[v + 1]
    }
}

impl Csr {
    /// The same symmetric vertex graph in a new numbering: row `k` is old row
    /// `order[k]` with entries mapped through `rank` (`rank[order[k]] = k`), sorted.
    pub fn renumbered(&self, order: &[u32], rank: &[u32]) -> Csr {
        let mut offsets = Vec::with_capacity(order.len() + 1);
        offsets.push(0usize);
        let mut items = Vec::with_capacity(self.items.len());
        for &o in order {
            let start = items.len();
            items.extend(self.row(o as usize).iter().map(|&u| rank[u as usize]));
            items[start..].sort_unstable();
            offsets.push(items.len());
        }
        Csr { offsets, items }
    }
}

/// The triangles in a new vertex numbering (`rank[old] = new`, indices valid), ordered
/// by their lowest new vertex and, within that, as given (a counting sort: passes over
/// the triangles then walk the vertices in order).
pub fn renumber_triangles(triangles: &[[u32; 3]], rank: &[u32]) -> Vec<[u32; 3]> {
    let n = rank.len();
    let mut start = vec![0usize; n + 1];
    let renumbered = |t: &[u32; 3]| t.map(|v| rank[v as usize]);
    for t in triangles {
        let r = renumbered(t);
        start[r[0].min(r[1]).min(r[2]) as usize + 1] += 1;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut out = vec![[0u32; 3]; triangles.len()];
    for t in triangles {
        let r = renumbered(t);
        let slot = &mut start[r[0].min(r[1]).min(r[2]) as usize];
        out[*slot] = r;
        *slot += 1;
    }
    out
}

/// Checks that every triangle index is `< vertex_count`.
pub fn check_triangles(triangles: &[[u32; 3]], vertex_count: usize) -> Result<(), ArapError> {
    for (t, tri) in triangles.iter().enumerate() {
        for &v in tri {
            if v as usize >= vertex_count {
                return Err(ArapError::IndexOutOfRange {
                    what: format!("triangle {t}"),
                    index: u64::from(v),
                    vertex_count,
                });
            }
        }
    }
    Ok(())
}

/// Symmetric vertex adjacency from the triangles' edges: row v lists v's distinct
/// neighbours in increasing order (no self loops). Indices must be valid (see
/// [`check_triangles`]). See [`cactus_topology::vertex_adjacency`].
pub fn adjacency(vertex_count: usize, triangles: &[[u32; 3]]) -> Csr {
    let (offsets, items) = cactus_topology::vertex_adjacency(vertex_count, triangles);
    Csr { offsets, items }
}

/// Connected components of the triangle graph, from the components of its vertex
/// adjacency in breadth-first order (`order`, `starts` of
/// `ordering::breadth_first`): `labels[v]` is the component id of v (ids are
/// dense, in order of first vertex), or `u32::MAX` for a vertex that no triangle
/// references. Returns `(labels, component_count)`.
pub fn components(triangles: &[[u32; 3]], order: &[u32], starts: &[usize]) -> (Vec<u32>, usize) {
    let mut referenced = vec![false; order.len()];
    for tri in triangles {
        for &v in tri {
            referenced[v as usize] = true;
        }
    }
    label_components(order, starts, |v| referenced[v as usize])
}

/// Component labels from a breadth-first order and its component starts: a component of
/// one vertex for which `in_use` is false (no triangle, or no edge) gets none
/// (`u32::MAX`); every other component the next dense id. A component of several
/// vertices has edges, so it is always in use. Returns `(labels, component_count)`.
pub fn label_components(
    order: &[u32],
    starts: &[usize],
    in_use: impl Fn(u32) -> bool,
) -> (Vec<u32>, usize) {
    let mut labels = vec![u32::MAX; order.len()];
    let mut count = 0;
    for c in starts.windows(2) {
        let members = &order[c[0]..c[1]];
        if members.len() == 1 && !in_use(members[0]) {
            continue;
        }
        for &v in members {
            labels[v as usize] = count as u32;
        }
        count += 1;
    }
    (labels, count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renumbered_triangles_are_ordered_by_lowest_vertex_and_stable() {
        let triangles = [[0, 1, 2], [2, 3, 4], [4, 0, 3], [1, 4, 2], [3, 3, 1]];
        let rank = [4, 0, 3, 1, 2]; // old -> new
        let out = renumber_triangles(&triangles, &rank);
        let mapped: Vec<[u32; 3]> = triangles
            .iter()
            .map(|t| t.map(|v| rank[v as usize]))
            .collect();
        // A permutation of the renumbered triangles (corner order kept)...
        let mut a = out.clone();
        let mut b = mapped.clone();
        a.sort_unstable();
        b.sort_unstable();
        assert_eq!(a, b);
        // ...ordered by lowest vertex, ties in input order.
        let key = |t: &[u32; 3]| t[0].min(t[1]).min(t[2]);
        let mut want = mapped.clone();
        want.sort_by_key(key);
        assert_eq!(out, want);
    }

    /// Reference: union-find over the triangles.
    /// Connected components of the triangle graph: `labels[v]` is the component id of v
    /// (ids are dense, in order of first vertex), or `u32::MAX` for a vertex that no triangle
    /// references. Returns `(labels, component_count)`.
    fn components_union_find(vertex_count: usize, triangles: &[[u32; 3]]) -> (Vec<u32>, usize) {
        let mut parent: Vec<u32> = (0..vertex_count as u32).collect();
        fn find(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                let p = parent[x as usize];
                parent[x as usize] = parent[p as usize];
                x = p;
            }
            x
        }
        let mut referenced = vec![false; vertex_count];
        for tri in triangles {
            for &v in tri {
                referenced[v as usize] = true;
            }
            for &v in &tri[1..] {
                let a = find(&mut parent, tri[0]);
                let b = find(&mut parent, v);
                if a != b {
                    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                    parent[hi as usize] = lo;
                }
            }
        }
        let mut labels = vec![u32::MAX; vertex_count];
        let mut root_label = vec![u32::MAX; vertex_count];
        let mut count = 0usize;
        for v in 0..vertex_count {
            if !referenced[v] {
                continue;
            }
            let r = find(&mut parent, v as u32) as usize;
            if root_label[r] == u32::MAX {
                root_label[r] = count as u32;
                count += 1;
            }
            labels[v] = root_label[r];
        }
        (labels, count)
    }

    #[test]
    fn components_match_a_union_find_over_the_triangles() {
        let mut rand = crate::test_rng::uniform(0x0c0f_fee5_eed5_u64);
        let n = 60;
        // Two random clusters (0..20 and 20..50, sparse enough to fall apart further),
        // unused vertices and degenerate triangles.
        let mut triangles: Vec<[u32; 3]> = (0..30)
            .map(|t| {
                let (lo, len) = if t < 15 { (0.0, 20.0) } else { (20.0, 30.0) };
                std::array::from_fn(|_| (lo + (rand() + 0.5) * len) as u32)
            })
            .collect();
        triangles.push([55, 55, 55]);
        triangles.push([56, 56, 57]);
        let adj = adjacency(n, &triangles);
        let (order, starts) = crate::ordering::breadth_first(&adj);
        let got = components(&triangles, &order, &starts);
        let want = components_union_find(n, &triangles);
        assert_eq!(got, want);
        assert!(want.1 >= 4, "the soup has several components");
        assert_eq!(got.0[58], u32::MAX, "an unused vertex has no component");
    }
}
