//! Vertex–vertex adjacency of a triangle mesh, in compressed sparse rows.

use crate::PickError;

/// For each vertex, the sorted, duplicate-free list of vertices it shares a
/// triangle edge with (CSR: `offsets` of shape `[n_vertices + 1]`, `neighbors`
/// of shape `[2 * n_edges]`). Topology only: it stays valid while the mesh
/// deforms.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct VertexAdjacency {
    /// Row starts: the neighbours of `v` are `neighbors[offsets[v]..offsets[v + 1]]`.
    offsets: Vec<usize>,
    /// Concatenated neighbour lists, each sorted ascending.
    neighbors: Vec<u32>,
}

impl VertexAdjacency {
    /// Builds the adjacency of `n_vertices` vertices from `triangles`
    /// (`[n_triangles]` vertex-index triples). Degenerate triangles add no
    /// self-loops; edges shared by several triangles appear once.
    ///
    /// # Errors
    /// [`PickError::VertexIndexOutOfRange`] when a triangle refers to a vertex
    /// `>= n_vertices`.
    pub fn new(n_vertices: usize, triangles: &[[u32; 3]]) -> Result<Self, PickError> {
        let mut degree = vec![0usize; n_vertices + 1];
        for (ti, t) in triangles.iter().enumerate() {
            for &v in t {
                if v as usize >= n_vertices {
                    return Err(PickError::VertexIndexOutOfRange {
                        triangle: ti,
                        vertex: v,
                        n_vertices,
                    });
                }
                degree[v as usize] += 2;
            }
        }
        // Raw rows, with duplicates.
        let mut start = vec![0usize; n_vertices + 1];
        for v in 0..n_vertices {
            start[v + 1] = start[v] + degree[v];
        }
        let mut fill = start.clone();
        let mut raw = vec![0u32; start[n_vertices]];
        for t in triangles {
            for k in 0..3 {
                let a = t[k];
                for &b in &[t[(k + 1) % 3], t[(k + 2) % 3]] {
                    raw[fill[a as usize]] = b;
                    fill[a as usize] += 1;
                }
            }
        }
        // Sort, dedup and drop self-loops per row, compacting in place.
        let mut offsets = Vec::with_capacity(n_vertices + 1);
        offsets.push(0);
        let mut out = 0usize;
        for v in 0..n_vertices {
            let row = &mut raw[start[v]..start[v + 1]];
            row.sort_unstable();
            let mut prev: Option<u32> = None;
            for i in start[v]..start[v + 1] {
                let b = raw[i];
                if b as usize != v && prev != Some(b) {
                    raw[out] = b;
                    out += 1;
                }
                prev = Some(b);
            }
            offsets.push(out);
        }
        raw.truncate(out);
        raw.shrink_to_fit();
        Ok(Self {
            offsets,
            neighbors: raw,
        })
    }

    /// Number of vertices (rows).
    pub fn vertex_count(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Number of distinct undirected edges.
    pub fn edge_count(&self) -> usize {
        self.neighbors.len() / 2
    }

    /// Neighbours of vertex `v`, sorted ascending; empty for an isolated or
    /// out-of-range vertex.
    pub fn neighbors(&self, v: u32) -> &[u32] {
        let v = v as usize;
        match (self.offsets.get(v), self.offsets.get(v + 1)) {
            (Some(&a), Some(&b)) => &self.neighbors[a..b],
            _ => &[],
        }
    }
}
