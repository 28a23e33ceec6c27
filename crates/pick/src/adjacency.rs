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
        for (ti, t) in triangles.iter().enumerate() {
            for &v in t {
                if v as usize >= n_vertices {
                    return Err(PickError::VertexIndexOutOfRange {
                        triangle: ti,
                        vertex: v,
                        n_vertices,
                    });
                }
            }
        }
        let (offsets, neighbors) = cactus_topology::vertex_adjacency(n_vertices, triangles);
        Ok(Self { offsets, neighbors })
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
