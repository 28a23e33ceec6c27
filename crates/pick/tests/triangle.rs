use cactus_pick::intersect_triangle;

const A: [f32; 3] = [0.0, 0.0, 0.0];
const B: [f32; 3] = [2.0, 0.0, 0.0];
const C: [f32; 3] = [0.0, 2.0, 0.0];

#[test]
fn hit_inside_gives_t_and_barycentrics() {
    let h = intersect_triangle([0.5, 0.4, 3.0], [0.0, 0.0, -2.0], A, B, C, 0.0, f32::INFINITY).expect("hit");
    assert!((h.t - 1.5).abs() < 1e-6);
    assert!((h.u - 0.25).abs() < 1e-6, "u = {}", h.u);
    assert!((h.v - 0.2).abs() < 1e-6, "v = {}", h.v);
}

#[test]
fn back_face_counts_too() {
    let front = intersect_triangle([0.5, 0.5, 1.0], [0.0, 0.0, -1.0], A, B, C, 0.0, f32::INFINITY);
    let back = intersect_triangle([0.5, 0.5, -1.0], [0.0, 0.0, 1.0], A, B, C, 0.0, f32::INFINITY);
    assert!(front.is_some() && back.is_some());
    assert_eq!(front.map(|h| h.t), back.map(|h| h.t));
}

#[test]
fn outside_behind_and_beyond_t_max_miss() {
    let down = [0.0, 0.0, -1.0];
    assert!(intersect_triangle([1.5, 1.5, 1.0], down, A, B, C, 0.0, f32::INFINITY).is_none());
    assert!(intersect_triangle([-0.1, 0.5, 1.0], down, A, B, C, 0.0, f32::INFINITY).is_none());
    // Triangle behind the origin.
    assert!(intersect_triangle([0.5, 0.5, -1.0], down, A, B, C, 0.0, f32::INFINITY).is_none());
    assert!(intersect_triangle([0.5, 0.5, 1.0], down, A, B, C, 0.0, 0.99).is_none());
    assert!(intersect_triangle([0.5, 0.5, 1.0], down, A, B, C, 1.01, 5.0).is_none());
}

#[test]
fn edges_are_closed() {
    let h = intersect_triangle([1.0, 1.0, 1.0], [0.0, 0.0, -1.0], A, B, C, 0.0, f32::INFINITY).expect("on the hypotenuse");
    assert!((h.u + h.v - 1.0).abs() < 1e-6);
    assert!(intersect_triangle([0.0, 0.0, 1.0], [0.0, 0.0, -1.0], A, B, C, 0.0, f32::INFINITY).is_some());
}

#[test]
fn degenerate_triangles_and_parallel_rays_miss() {
    let down = [0.0, 0.0, -1.0];
    // Repeated vertex, collinear vertices, NaN vertex.
    assert!(intersect_triangle([0.5, 0.0, 1.0], down, A, A, B, 0.0, f32::INFINITY).is_none());
    assert!(intersect_triangle([0.5, 0.0, 1.0], down, A, B, [4.0, 0.0, 0.0], 0.0, f32::INFINITY).is_none());
    assert!(intersect_triangle([0.5, 0.5, 1.0], down, A, B, [f32::NAN, 1.0, 0.0], 0.0, f32::INFINITY).is_none());
    // Ray in the triangle's plane.
    assert!(intersect_triangle([-1.0, 0.5, 0.0], [1.0, 0.0, 0.0], A, B, C, 0.0, f32::INFINITY).is_none());
    // Zero direction.
    assert!(intersect_triangle([0.5, 0.5, 1.0], [0.0; 3], A, B, C, 0.0, f32::INFINITY).is_none());
}

#[test]
fn tiny_and_huge_triangles_are_not_rejected_as_degenerate() {
    // The degeneracy test is relative: scale must not matter.
    for s in [1e-6f32, 1.0, 1e6] {
        let (a, b, c) = (A.map(|x| x * s), B.map(|x| x * s), C.map(|x| x * s));
        let h = intersect_triangle([0.5 * s, 0.5 * s, s], [0.0, 0.0, -1.0], a, b, c, 0.0, f32::INFINITY);
        let h = h.unwrap_or_else(|| panic!("scale {s} missed"));
        assert!((h.t - s).abs() <= 1e-5 * s);
    }
}
