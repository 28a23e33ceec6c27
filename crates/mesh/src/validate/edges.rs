//! The undirected edges of a triangle list and how faces meet along them.
//!
//! Half-edge `h = 3 t + k` runs from `triangles[t][k]` to `triangles[t][(k + 1) % 3]`.
//! Built in O(n log n) worst case: half-edges are bucketed by their smaller endpoint
//! (counting sort), each bucket (a vertex's edges) is sorted by the larger endpoint,
//! and the faces of an edge with three or more are sorted by their third vertex to
//! find copies, so k faces on one edge cost O(k log k), not O(k²).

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
    /// Whether two triangles share all three vertices (found along a shared edge).
    pub has_duplicates: bool,
    /// Number of connected boundary curves (components of the boundary-edge graph).
    pub boundary_loops: usize,
    /// Vertices whose incident faces do not form one fan connected through
    /// two-face edges around the vertex.
    pub nonmanifold_vertices: usize,
}

/// Analyses the edges of `triangles` over `n` vertices.
pub(crate) fn build(n: usize, triangles: &[[u32; 3]]) -> Edges {
    let h_count = triangles.len() * 3;
    let mut start = vec![0u32; n + 1];
    for t in triangles {
        for k in 0..3 {
            let lo = t[k].min(t[(k + 1) % 3]);
            start[lo as usize + 1] += 1;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    // Packed (hi << 32 | h), bucketed by lo.
    let mut packed = vec![0u64; h_count];
    {
        let mut fill = start.clone();
        for (ti, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let (lo, hi) = (a.min(b), a.max(b));
                let slot = &mut fill[lo as usize];
                packed[*slot as usize] = ((hi as u64) << 32) | (3 * ti + k) as u64;
                *slot += 1;
            }
        }
    }
    let from = |h: u32| triangles[h as usize / 3][h as usize % 3];
    let third = |h: u32| triangles[h as usize / 3][(h as usize + 2) % 3];
    let mut has_duplicates = false;
    // Third vertices of the faces on one non-manifold edge (reused).
    let mut thirds: Vec<u32> = Vec::new();
    let mut twin = vec![NO_TWIN; h_count];
    let mut boundary_uf = UnionFind::new(n);
    let mut on_boundary = vec![false; n];
    let (mut edge_count, mut boundary_edges, mut nonmanifold_edges, mut inconsistent_edges) =
        (0, 0, 0, 0);
    for v in 0..n {
        let bucket = &mut packed[start[v] as usize..start[v + 1] as usize];
        bucket.sort_unstable();
        let mut i = 0;
        while i < bucket.len() {
            let hi = (bucket[i] >> 32) as u32;
            let mut j = i + 1;
            while j < bucket.len() && (bucket[j] >> 32) as u32 == hi {
                j += 1;
            }
            edge_count += 1;
            match j - i {
                1 => {
                    boundary_edges += 1;
                    boundary_uf.union(v as u32, hi);
                    on_boundary[v] = true;
                    on_boundary[hi as usize] = true;
                }
                2 => {
                    let h1 = bucket[i] as u32;
                    let h2 = bucket[i + 1] as u32;
                    twin[h1 as usize] = h2;
                    twin[h2 as usize] = h1;
                    if from(h1) == from(h2) {
                        inconsistent_edges += 1;
                    }
                    if third(h1) == third(h2) {
                        has_duplicates = true;
                    }
                }
                _ => {
                    nonmanifold_edges += 1;
                    if !has_duplicates {
                        thirds.clear();
                        thirds.extend(bucket[i..j].iter().map(|&g| third(g as u32)));
                        thirds.sort_unstable();
                        has_duplicates = thirds.windows(2).any(|w| w[0] == w[1]);
                    }
                }
            }
            i = j;
        }
    }
    drop(packed);
    let mut boundary_roots = vec![false; n];
    let mut boundary_loops = 0;
    for (v, _) in on_boundary.iter().enumerate().filter(|(_, b)| **b) {
        let r = boundary_uf.find(v as u32) as usize;
        if !boundary_roots[r] {
            boundary_roots[r] = true;
            boundary_loops += 1;
        }
    }
    let nonmanifold_vertices = count_nonmanifold_vertices(n, triangles, &twin);
    Edges {
        twin,
        edge_count,
        boundary_edges,
        nonmanifold_edges,
        inconsistent_edges,
        has_duplicates,
        boundary_loops,
        nonmanifold_vertices,
    }
}

/// Counts vertices with more than one fan: walks around each vertex from corner to
/// corner through two-face edges (either orientation) and counts the walks a vertex
/// needs to cover all its corners.
fn count_nonmanifold_vertices(n: usize, triangles: &[[u32; 3]], twin: &[u32]) -> usize {
    let m = triangles.len();
    let mut visited = vec![false; 3 * m];
    let mut fans = vec![0u8; n];
    for c0 in 0..3 * m {
        if visited[c0] {
            continue;
        }
        let v = triangles[c0 / 3][c0 % 3];
        visited[c0] = true;
        // The two half-edges of the corner's face that touch v: the outgoing one
        // (3t + k) and the incoming one (3t + (k + 2) % 3). Walk across each.
        for side in 0..2 {
            let (t, k) = (c0 / 3, c0 % 3);
            let mut h = if side == 0 {
                3 * t + k
            } else {
                3 * t + (k + 2) % 3
            };
            loop {
                let g = twin[h];
                if g == NO_TWIN {
                    break;
                }
                let u = g as usize / 3;
                let Some(ku) = triangles[u].iter().position(|&x| x == v) else {
                    break;
                };
                let cu = 3 * u + ku;
                if visited[cu] {
                    break;
                }
                visited[cu] = true;
                // Leave u through its other half-edge at v.
                let out_u = 3 * u + ku;
                let in_u = 3 * u + (ku + 2) % 3;
                h = if out_u == g as usize { in_u } else { out_u };
            }
        }
        fans[v as usize] = fans[v as usize].saturating_add(1);
    }
    fans.iter().filter(|&&f| f > 1).count()
}
