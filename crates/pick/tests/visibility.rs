mod common;

use cactus_pick::{
    Bvh, PickError, is_vertex_visible, is_vertex_visible_with_tolerance, select_in_rect,
};
use common::uv_sphere;

const EYE: [f32; 3] = [0.0, 0.0, 5.0];

#[test]
fn front_hemisphere_of_a_sphere_is_visible_back_is_hidden() {
    let (pos, tris) = uv_sphere(1.0, 32, 64);
    let bvh = Bvh::build(&pos, &tris).expect("valid");
    // From distance 5 the silhouette is at z = 1/5 on the unit sphere.
    let (mut seen, mut hidden) = (0, 0);
    for (v, p) in pos.iter().enumerate() {
        let vis = is_vertex_visible(&bvh, &pos, EYE, v as u32).expect("ok");
        if p[2] > 0.3 {
            assert!(vis, "front vertex {v} at {p:?} reported hidden");
            seen += 1;
        } else if p[2] < 0.1 {
            assert!(!vis, "back vertex {v} at {p:?} reported visible");
            hidden += 1;
        }
    }
    assert!(seen > 100 && hidden > 100);
}

#[test]
fn box_select_of_visible_vertices_skips_the_far_side() {
    let (pos, tris) = uv_sphere(1.0, 24, 48);
    let bvh = Bvh::build(&pos, &tris).expect("valid");
    // Orthographic-like check through a perspective camera at EYE looking down -z.
    let f = 1.0 / 30f32.to_radians().tan();
    let (n, fa) = (0.1f32, 100.0f32);
    let m = [
        [f, 0.0, 0.0, 0.0],
        [0.0, f, 0.0, 0.0],
        [0.0, 0.0, fa / (n - fa), -1.0],
        [0.0, 0.0, -5.0 * fa / (n - fa) + n * fa / (n - fa), 5.0],
    ];
    let all = select_in_rect(&pos, m, [-1.0, -1.0, 1.0, 1.0], |_| true);
    assert_eq!(all.len(), pos.len(), "the whole sphere is on screen");
    let visible = select_in_rect(&pos, m, [-1.0, -1.0, 1.0, 1.0], |v| {
        is_vertex_visible(&bvh, &pos, EYE, v).unwrap_or(false)
    });
    assert!(
        visible.len() < pos.len() / 2 && visible.len() > pos.len() / 4,
        "{} of {}",
        visible.len(),
        pos.len()
    );
    assert!(visible.iter().all(|&v| pos[v as usize][2] > 0.1));
}

#[test]
fn tolerance_is_relative_to_the_distance() {
    // Vertex 3 sits 1e-3 below a large occluding triangle, seen from 10 units above.
    let pos = vec![
        [-5.0, -5.0, 0.0],
        [5.0, -5.0, 0.0],
        [0.0, 5.0, 0.0],
        [0.0, 0.0, -1e-3],
    ];
    let tris = vec![[0, 1, 2]];
    let bvh = Bvh::build(&pos, &tris).expect("valid");
    let eye = [0.0, 0.0, 10.0];
    // Gap 1e-4 of the distance: inside the default tolerance, so treated as visible.
    assert!(is_vertex_visible(&bvh, &pos, eye, 3).expect("ok"));
    // A stricter tolerance sees the occluder.
    assert!(!is_vertex_visible_with_tolerance(&bvh, &pos, eye, 3, 1e-6).expect("ok"));
    // The triangle's own vertices are visible.
    assert!(is_vertex_visible(&bvh, &pos, eye, 0).expect("ok"));
    assert!(matches!(
        is_vertex_visible(&bvh, &pos, eye, 4),
        Err(PickError::IndexOutOfRange { what: "vertex", .. })
    ));
}
