mod common;

use cactus_pick::{PickError, VertexAdjacency};
use common::{corpus, load_off, thin_slab, uv_sphere};

#[test]
fn quad_of_two_triangles() {
    let adj = VertexAdjacency::new(5, &[[0, 1, 2], [0, 2, 3]]).expect("valid");
    assert_eq!(adj.vertex_count(), 5);
    assert_eq!(adj.neighbors(0), &[1, 2, 3]);
    assert_eq!(adj.neighbors(1), &[0, 2]);
    assert_eq!(adj.neighbors(2), &[0, 1, 3]);
    assert_eq!(adj.neighbors(3), &[0, 2]);
    assert!(adj.neighbors(4).is_empty(), "isolated vertex");
    assert!(adj.neighbors(99).is_empty(), "out of range");
    assert_eq!(adj.edge_count(), 5);
}

#[test]
fn degenerate_triangle_adds_no_self_loop() {
    let adj = VertexAdjacency::new(2, &[[0, 0, 1]]).expect("valid");
    assert_eq!(adj.neighbors(0), &[1]);
    assert_eq!(adj.neighbors(1), &[0]);
}

#[test]
fn bunny_adjacency_is_symmetric_and_counts_edges() {
    let Some(dir) = corpus() else { return };
    let (pos, tris) = load_off(&dir, "real/bunny_3k.off");
    let adj = VertexAdjacency::new(pos.len(), &tris).expect("valid");
    // stats.jsonl: 10449 edges (closed manifold: 3F / 2).
    assert_eq!(adj.edge_count(), 10449);
    assert_closed_manifold_adjacency(&adj, pos.len(), &tris);
}

/// The same on generated closed meshes: a sphere (genus 0, so E = V + F − 2 as well)
/// and a thin slab (a sphere too, made of a top, a bottom and a rim).
#[test]
fn generated_closed_meshes_have_symmetric_adjacency_and_count_edges() {
    let (pos, tris) = uv_sphere(1.0, 12, 20);
    let adj = VertexAdjacency::new(pos.len(), &tris).expect("valid");
    assert_eq!(adj.edge_count(), pos.len() + tris.len() - 2);
    // 12 rings × 20 segments: 222 vertices, 440 triangles.
    assert_eq!((pos.len(), tris.len(), adj.edge_count()), (222, 440, 660));
    assert_closed_manifold_adjacency(&adj, pos.len(), &tris);
    let (pos, tris, _) = thin_slab(1.0, 0.1, 6);
    let adj = VertexAdjacency::new(pos.len(), &tris).expect("valid");
    assert_eq!(adj.edge_count(), pos.len() + tris.len() - 2);
    assert_closed_manifold_adjacency(&adj, pos.len(), &tris);
}

/// A closed manifold's adjacency: 3F / 2 edges, rows sorted without duplicates,
/// symmetric, and holding every triangle edge.
fn assert_closed_manifold_adjacency(adj: &VertexAdjacency, n: usize, tris: &[[u32; 3]]) {
    assert_eq!(adj.edge_count(), 3 * tris.len() / 2);
    for v in 0..n as u32 {
        let row = adj.neighbors(v);
        assert!(row.windows(2).all(|w| w[0] < w[1]), "sorted, no duplicates");
        for &w in row {
            assert!(
                adj.neighbors(w).binary_search(&v).is_ok(),
                "{v}-{w} not symmetric"
            );
        }
    }
    for t in tris {
        for k in 0..3 {
            assert!(adj.neighbors(t[k]).binary_search(&t[(k + 1) % 3]).is_ok());
        }
    }
}

#[test]
fn rejects_out_of_range_vertex() {
    let err = VertexAdjacency::new(3, &[[0, 1, 2], [2, 5, 0]]).expect_err("vertex 5");
    assert_eq!(
        err,
        PickError::VertexIndexOutOfRange {
            triangle: 1,
            vertex: 5,
            n_vertices: 3
        }
    );
}
