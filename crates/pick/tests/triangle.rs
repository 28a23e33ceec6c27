use cactus_pick::intersect_triangle;

const A: [f32; 3] = [0.0, 0.0, 0.0];
const B: [f32; 3] = [2.0, 0.0, 0.0];
const C: [f32; 3] = [0.0, 2.0, 0.0];

#[test]
fn hit_inside_gives_t_and_barycentrics() {
    let h = intersect_triangle(
        [0.5, 0.4, 3.0],
        [0.0, 0.0, -2.0],
        A,
        B,
        C,
        0.0,
        f32::INFINITY,
    )
    .expect("hit");
    assert!((h.t - 1.5).abs() < 1e-6);
    assert!((h.u - 0.25).abs() < 1e-6, "u = {}", h.u);
    assert!((h.v - 0.2).abs() < 1e-6, "v = {}", h.v);
}

#[test]
fn back_face_counts_too() {
    let front = intersect_triangle(
        [0.5, 0.5, 1.0],
        [0.0, 0.0, -1.0],
        A,
        B,
        C,
        0.0,
        f32::INFINITY,
    );
    let back = intersect_triangle(
        [0.5, 0.5, -1.0],
        [0.0, 0.0, 1.0],
        A,
        B,
        C,
        0.0,
        f32::INFINITY,
    );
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
    let h = intersect_triangle(
        [1.0, 1.0, 1.0],
        [0.0, 0.0, -1.0],
        A,
        B,
        C,
        0.0,
        f32::INFINITY,
    )
    .expect("on the hypotenuse");
    assert!((h.u + h.v - 1.0).abs() < 1e-6);
    assert!(
        intersect_triangle(
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            A,
            B,
            C,
            0.0,
            f32::INFINITY
        )
        .is_some()
    );
}

#[test]
fn degenerate_triangles_and_parallel_rays_miss() {
    let down = [0.0, 0.0, -1.0];
    // Repeated vertex, collinear vertices, NaN vertex.
    assert!(intersect_triangle([0.5, 0.0, 1.0], down, A, A, B, 0.0, f32::INFINITY).is_none());
    assert!(
        intersect_triangle(
            [0.5, 0.0, 1.0],
            down,
            A,
            B,
            [4.0, 0.0, 0.0],
            0.0,
            f32::INFINITY
        )
        .is_none()
    );
    assert!(
        intersect_triangle(
            [0.5, 0.5, 1.0],
            down,
            A,
            B,
            [f32::NAN, 1.0, 0.0],
            0.0,
            f32::INFINITY
        )
        .is_none()
    );
    // Ray in the triangle's plane.
    assert!(
        intersect_triangle(
            [-1.0, 0.5, 0.0],
            [1.0, 0.0, 0.0],
            A,
            B,
            C,
            0.0,
            f32::INFINITY
        )
        .is_none()
    );
    // Zero direction.
    assert!(intersect_triangle([0.5, 0.5, 1.0], [0.0; 3], A, B, C, 0.0, f32::INFINITY).is_none());
}

#[test]
fn tiny_and_huge_triangles_are_not_rejected_as_degenerate() {
    // The degeneracy test is relative: scale must not matter.
    for s in [1e-6f32, 1.0, 1e6] {
        let (a, b, c) = (A.map(|x| x * s), B.map(|x| x * s), C.map(|x| x * s));
        let h = intersect_triangle(
            [0.5 * s, 0.5 * s, s],
            [0.0, 0.0, -1.0],
            a,
            b,
            c,
            0.0,
            f32::INFINITY,
        );
        let h = h.unwrap_or_else(|| panic!("scale {s} missed"));
        assert!((h.t - s).abs() <= 1e-5 * s);
    }
}

#[test]
fn watertight_on_shared_edges_and_vertices() {
    // A fan of 12 triangles around the origin, slightly tilted; rays from far away aimed
    // exactly at points of the shared edges and at the shared centre vertex must hit
    // at least one of the triangles.
    let n = 12;
    let ring: Vec<[f32; 3]> = (0..n)
        .map(|k| {
            let a = 2.0 * std::f32::consts::PI * k as f32 / n as f32;
            [a.cos(), a.sin(), 0.1 * (3.0 * a).sin()]
        })
        .collect();
    let centre = [0.0, 0.0, 0.05];
    let mut state = 0x1234_5678_u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    for i in 0..2000 {
        let k = i % n;
        let s = if i % 7 == 0 { 0.0 } else { rnd() };
        let p = ring[k];
        let target = [0, 1, 2].map(|j| centre[j] + s * (p[j] - centre[j]));
        let origin = [
            1000.0 * (rnd() - 0.5),
            1000.0 * (rnd() - 0.5),
            300.0 + 100.0 * rnd(),
        ];
        let dir = [0, 1, 2].map(|j| target[j] - origin[j]);
        let hits = (0..n)
            .filter(|&m| {
                intersect_triangle(
                    origin,
                    dir,
                    centre,
                    ring[m],
                    ring[(m + 1) % n],
                    0.0,
                    f32::INFINITY,
                )
                .is_some()
            })
            .count();
        assert!(hits >= 1, "ray {i} slipped through edge {k} at s = {s}");
    }
}
