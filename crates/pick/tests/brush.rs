mod common;

use cactus_pick::{Bvh, PickError, Ray, VertexAdjacency, brush_region};
use common::{dist, thin_slab};

const HALF: f32 = 1.0;
const THICKNESS: f32 = 0.02;
const N: u32 = 20;

/// Slab, its BVH and adjacency, and a hit from above at (x, y).
fn slab_hit(x: f32, y: f32) -> (Vec<[f32; 3]>, VertexAdjacency, cactus_pick::Hit, usize) {
    let (pos, tris, n_top) = thin_slab(HALF, THICKNESS, N);
    let bvh = Bvh::build(&pos, &tris).expect("valid");
    let adj = VertexAdjacency::new(pos.len(), &tris).expect("valid");
    let hit = bvh
        .raycast(&pos, &Ray::new([x, y, 1.0], [0.0, 0.0, -1.0]))
        .expect("ok")
        .expect("hits the top");
    assert!(
        (hit.point[2] - 0.5 * THICKNESS).abs() < 1e-6,
        "hit the top face"
    );
    (pos, adj, hit, n_top)
}

#[test]
fn brush_stays_on_the_top_of_a_thin_slab() {
    let (pos, adj, hit, n_top) = slab_hit(0.03, 0.04);
    let radius = 0.3;
    let region = brush_region(&pos, &adj, &hit, radius).expect("ok");
    // A plain Euclidean ball would take bottom vertices: the test is meaningful.
    let ball: Vec<u32> = (0..pos.len() as u32)
        .filter(|&v| dist(pos[v as usize], hit.point) <= radius)
        .collect();
    assert!(
        ball.iter().any(|&v| v as usize >= n_top),
        "ball reaches the bottom"
    );
    // The brush is exactly the top vertices of the ball: the top disc is connected.
    let expected: Vec<u32> = ball
        .iter()
        .copied()
        .filter(|&v| (v as usize) < n_top)
        .collect();
    assert!(expected.len() > 20);
    assert_eq!(region, expected);
}

#[test]
fn brush_wraps_around_the_rim_when_the_ball_covers_it() {
    // Near the edge x = 1 the ball contains the rim, so the surface connects top and bottom inside it.
    let (pos, adj, hit, n_top) = slab_hit(0.93, 0.02);
    let radius = 0.25;
    let region = brush_region(&pos, &adj, &hit, radius).expect("ok");
    assert!(
        region.iter().any(|&v| v as usize >= n_top),
        "reaches the bottom through the rim"
    );
    for &v in &region {
        assert!(dist(pos[v as usize], hit.point) <= radius);
    }
    // The bottom vertices it takes are the ones within the radius (all connected via the rim strip).
    let bottom_in_ball = (n_top..pos.len())
        .filter(|&v| dist(pos[v], hit.point) <= radius)
        .count();
    assert_eq!(
        region.iter().filter(|&&v| v as usize >= n_top).count(),
        bottom_in_ball
    );
}

#[test]
fn brush_does_not_jump_gaps_on_the_same_surface() {
    // Remove the triangles of one grid column from a strip so the ball holds two pieces.
    let (pos, tris, n_top) = thin_slab(HALF, THICKNESS, N);
    let adj_full = VertexAdjacency::new(pos.len(), &tris).expect("valid");
    let bvh = Bvh::build(&pos, &tris).expect("valid");
    let hit = bvh
        .raycast(&pos, &Ray::new([0.02, 0.03, 1.0], [0.0, 0.0, -1.0]))
        .expect("ok")
        .expect("hit");
    // Keep only adjacency between vertices with x <= 0.15 or x >= 0.25 on the top, i.e. cut
    // every edge crossing the band 0.15 < x < 0.25 (grid spacing 0.1: the column at x = 0.2).
    let cut: Vec<[u32; 3]> = tris
        .iter()
        .copied()
        .filter(|t| {
            !t.iter()
                .any(|&v| (v as usize) < n_top && (pos[v as usize][0] - 0.2).abs() < 0.05)
        })
        .collect();
    let adj_cut = VertexAdjacency::new(pos.len(), &cut).expect("valid");
    let radius = 0.45;
    let full = brush_region(&pos, &adj_full, &hit, radius).expect("ok");
    let with_gap = brush_region(&pos, &adj_cut, &hit, radius).expect("ok");
    assert!(full.iter().any(|&v| pos[v as usize][0] > 0.25));
    assert!(
        with_gap.iter().all(|&v| pos[v as usize][0] < 0.15),
        "crossed the gap"
    );
    assert!(with_gap.len() < full.len());
}

#[test]
fn tiny_radius_selects_nothing_and_bad_radius_is_an_error() {
    let (pos, adj, hit, _) = slab_hit(0.05, 0.05); // centre of a grid cell: corners 0.07 away
    assert!(brush_region(&pos, &adj, &hit, 0.01).expect("ok").is_empty());
    assert_eq!(
        brush_region(&pos, &adj, &hit, -1.0),
        Err(PickError::InvalidRadius(-1.0))
    );
    assert!(matches!(
        brush_region(&pos, &adj, &hit, f32::NAN),
        Err(PickError::InvalidRadius(_))
    ));
    assert!(matches!(
        brush_region(&pos[..10], &adj, &hit, 0.1),
        Err(PickError::PositionCountMismatch { .. })
    ));
    let mut bad = hit;
    bad.vertices[0] = pos.len() as u32;
    assert!(matches!(
        brush_region(&pos, &adj, &bad, 0.1),
        Err(PickError::IndexOutOfRange { what: "vertex", .. })
    ));
}
