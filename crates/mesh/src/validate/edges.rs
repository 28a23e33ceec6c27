//! The undirected edges of a triangle list and how faces meet along them.
//!
//! Half-edge `h = 3 t + k` runs from `triangles[t][k]` to `triangles[t][(k + 1) % 3]`.
//! Built in linear time by bucketing half-edges by their smaller endpoint.

use super::union_find::UnionFind;

/// Marks a half-edge without a unique twin (boundary or non-manifold edge).
pub(crate) const NO_TWIN: u32 = u32::MAX;

/// Edge statistics and the twin of each half-edge.
pub(crate) struct Edges {
    /// For each half-edge, the other half-edge of its edge when exactly two faces
    /// share the edge, else [`NO_TWIN`]. Length 3 × triangles.
    pub twin: Vec<u32>,
    /// Number of undirected edges.
    pub edge_count: usize,
    /// Edges with exactly one face.
    pub boundary_edges: usize,
    /// Edges with three or more faces.
    pub nonmanifold_edges: usize,
    /// Manifold edges whose two faces traverse them in the same direction.
    pub inconsistent_edges: usize,
    /// Number of connected boundary curves (components of the boundary-edge graph).
    pub boundary_loops: usize,
    /// Vertices whose incident faces do not form one connected fan.
    pub nonmanifold_vertices: usize,
}

/// Analyses the edges of `triangles` over `n` vertices.
pub(crate) fn build(n: usize, triangles: &[[u32; 3]]) -> Edges {
    let h_count = triangles.len() * 3;
    let ends = |h: usize| {
        let t = triangles[h / 3];
        let k = h % 3;
        (t[k], t[(k + 1) % 3])
    };
    let lo_of = |h: usize| {
        let (a, b) = ends(h);
        a.min(b)
    };
    let hi_of = |h: usize| {
        let (a, b) = ends(h);
        a.max(b)
    };
    let mut start = vec![0u32; n + 1];
    for h in 0..h_count {
        start[lo_of(h) as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut order = vec![0u32; h_count];
    for h in 0..h_count {
        let v = lo_of(h) as usize;
        order[fill[v] as usize] = h as u32;
        fill[v] += 1;
    }
    drop(fill);
    let mut twin = vec![NO_TWIN; h_count];
    let mut corners = UnionFind::new(h_count);
    let mut boundary_uf = UnionFind::new(n);
    let mut on_boundary = vec![false; n];
    let (mut edge_count, mut boundary_edges, mut nonmanifold_edges, mut inconsistent_edges) =
        (0, 0, 0, 0);
    // Corner (3 t + k) of vertex `v` in the face of half-edge `h`.
    let corner_of = |h: usize, v: u32| {
        let t = h / 3;
        let tri = triangles[t];
        let k = if tri[0] == v {
            0
        } else if tri[1] == v {
            1
        } else {
            2
        };
        (3 * t + k) as u32
    };
    for v in 0..n {
        let bucket = &mut order[start[v] as usize..start[v + 1] as usize];
        bucket.sort_unstable_by_key(|&h| hi_of(h as usize));
        let mut i = 0;
        while i < bucket.len() {
            let hi = hi_of(bucket[i] as usize);
            let mut j = i + 1;
            while j < bucket.len() && hi_of(bucket[j] as usize) == hi {
                j += 1;
            }
            let group = &bucket[i..j];
            edge_count += 1;
            match group.len() {
                1 => {
                    boundary_edges += 1;
                    boundary_uf.union(v as u32, hi);
                    on_boundary[v] = true;
                    on_boundary[hi as usize] = true;
                }
                2 => {
                    let (h1, h2) = (group[0], group[1]);
                    twin[h1 as usize] = h2;
                    twin[h2 as usize] = h1;
                    if ends(h1 as usize).0 == ends(h2 as usize).0 {
                        inconsistent_edges += 1;
                    }
                }
                _ => nonmanifold_edges += 1,
            }
            let (h0, lo) = (group[0] as usize, v as u32);
            for &h in &group[1..] {
                corners.union(corner_of(h0, lo), corner_of(h as usize, lo));
                corners.union(corner_of(h0, hi), corner_of(h as usize, hi));
            }
            i = j;
        }
    }
    let mut boundary_roots = vec![false; n];
    let mut boundary_loops = 0;
    for v in 0..n {
        if on_boundary[v] {
            let r = boundary_uf.find(v as u32) as usize;
            if !boundary_roots[r] {
                boundary_roots[r] = true;
                boundary_loops += 1;
            }
        }
    }
    let mut fan_root = vec![NO_TWIN; n];
    let mut nonmanifold = vec![false; n];
    for (t, tri) in triangles.iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            let r = corners.find((3 * t + k) as u32);
            let slot = &mut fan_root[v as usize];
            if *slot == NO_TWIN {
                *slot = r;
            } else if *slot != r {
                nonmanifold[v as usize] = true;
            }
        }
    }
    Edges {
        twin,
        edge_count,
        boundary_edges,
        nonmanifold_edges,
        inconsistent_edges,
        boundary_loops,
        nonmanifold_vertices: nonmanifold.iter().filter(|&&b| b).count(),
    }
}
