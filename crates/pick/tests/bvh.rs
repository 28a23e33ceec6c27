mod common;

use cactus_pick::{Bvh, Hit, PickError, Ray};
use common::{Rng, brute_force, bumpy_sphere, corpus, dist, load_off, random_rays, uv_sphere};

/// Checks one BVH answer against the brute-force reference.
fn assert_same(hit: Option<Hit>, reference: Option<(u32, f32)>, ray: &Ray) {
    match (hit, reference) {
        (None, None) => {}
        (Some(h), Some((tri, t))) => {
            assert!(
                (h.t - t).abs() <= 1e-5 * t.abs().max(1e-3),
                "t differs: bvh {} vs brute force {} (ray {ray:?})",
                h.t,
                t
            );
            if h.triangle != tri {
                // Only acceptable as a tie on a shared edge or vertex.
                assert!(
                    (h.t - t).abs() <= 1e-6 * t.abs().max(1e-3),
                    "different triangle, different t"
                );
            }
        }
        (a, b) => panic!("hit/miss disagree: bvh {a:?} vs brute force {b:?} (ray {ray:?})"),
    }
}

fn check_hit_fields(h: &Hit, pos: &[[f32; 3]], tris: &[[u32; 3]], ray: &Ray) {
    assert_eq!(h.vertices, tris[h.triangle as usize]);
    let wsum: f32 = h.barycentric.iter().sum();
    assert!((wsum - 1.0).abs() < 1e-5, "barycentric sum {wsum}");
    assert!(
        h.barycentric
            .iter()
            .all(|&w| (-1e-6..=1.0 + 1e-6).contains(&w))
    );
    let on_ray = ray.at(h.t);
    let scale = dist(ray.origin, on_ray).max(1e-3);
    assert!(
        dist(on_ray, h.point) <= 1e-4 * scale,
        "point {:?} not on ray {:?}",
        h.point,
        on_ray
    );
    assert!(h.vertices.contains(&h.nearest_vertex));
    let dn = dist(pos[h.nearest_vertex as usize], h.point);
    for &v in &h.vertices {
        assert!(dn <= dist(pos[v as usize], h.point) + 1e-7);
    }
}

type Mesh = (Vec<[f32; 3]>, Vec<[u32; 3]>);

#[test]
fn raycast_matches_brute_force_on_bunny() {
    let Some(dir) = corpus() else { return };
    check_raycast_matches_brute_force(load_off(&dir, "real/bunny_3k.off"));
}

#[test]
fn raycast_matches_brute_force_on_a_bumpy_sphere() {
    check_raycast_matches_brute_force(bumpy_sphere(40, 72));
}

fn check_raycast_matches_brute_force((pos, tris): Mesh) {
    let bvh = Bvh::build(&pos, &tris).expect("valid mesh");
    assert_eq!(bvh.triangle_count(), tris.len());
    bvh.check_invariants(&pos).expect("well-formed tree");
    let mut rng = Rng(7);
    let rays = random_rays(&mut rng, &pos, &tris, 1000);
    let mut hits = 0;
    for ray in &rays {
        let hit = bvh.raycast(&pos, ray).expect("positions match");
        let reference = brute_force(&pos, &tris, ray, f32::INFINITY);
        assert_same(hit, reference, ray);
        if let Some(h) = hit {
            check_hit_fields(&h, &pos, &tris, ray);
            hits += 1;
        }
    }
    // Aimed rays (half of them) must essentially all hit; the random ones from inside often do too.
    assert!(hits >= rays.len() / 2, "only {hits} hits of {}", rays.len());
}

#[test]
fn raycast_within_and_any_hit_respect_t_max() {
    let Some(dir) = corpus() else { return };
    check_t_max(load_off(&dir, "real/bunny_3k.off"));
}

#[test]
fn raycast_within_and_any_hit_respect_t_max_on_a_bumpy_sphere() {
    check_t_max(bumpy_sphere(40, 72));
}

fn check_t_max((pos, tris): Mesh) {
    let bvh = Bvh::build(&pos, &tris).expect("valid mesh");
    let mut rng = Rng(11);
    for ray in random_rays(&mut rng, &pos, &tris, 400) {
        let t_max = rng.range(0.0, 2.0);
        let hit = bvh.raycast_within(&pos, &ray, t_max).expect("ok");
        let reference = brute_force(&pos, &tris, &ray, t_max);
        assert_same(hit, reference, &ray);
        assert_eq!(
            bvh.any_hit(&pos, &ray, t_max).expect("ok"),
            reference.is_some()
        );
    }
}

#[test]
fn back_faces_count_from_inside_a_closed_sphere() {
    let (pos, tris) = uv_sphere(1.0, 24, 48);
    let bvh = Bvh::build(&pos, &tris).expect("valid mesh");
    let mut rng = Rng(3);
    for _ in 0..200 {
        let ray = Ray::new([0.0; 3], rng.unit());
        let h = bvh
            .raycast(&pos, &ray)
            .expect("ok")
            .expect("every ray from the centre hits");
        // Inscribed polygon: the hit lies between the inner flat-face distance and the radius.
        assert!(h.t <= 1.0 + 1e-5 && h.t > 0.98, "t = {}", h.t);
    }
}

#[test]
fn refit_after_deformation_matches_rebuild_and_brute_force() {
    let Some(dir) = corpus() else { return };
    check_refit(load_off(&dir, "real/bunny_3k.off"), 12.0);
}

#[test]
fn refit_after_deformation_matches_rebuild_and_brute_force_on_a_bumpy_sphere() {
    check_refit(bumpy_sphere(40, 72), 1.5);
}

/// Twists `rest_pos` by `twist` radians per unit of y, stretches it along y, and checks
/// the refitted tree against a rebuilt one and brute force.
fn check_refit((rest_pos, tris): Mesh, twist: f32) {
    let mut bvh = Bvh::build(&rest_pos, &tris).expect("valid mesh");
    // Twist and stretch: a smooth but large deformation.
    let cur_pos: Vec<[f32; 3]> = rest_pos
        .iter()
        .map(|p| {
            let a = twist * p[1];
            let (s, c) = a.sin_cos();
            [c * p[0] - s * p[2], 1.8 * p[1] + 0.05, s * p[0] + c * p[2]]
        })
        .collect();
    bvh.refit(&cur_pos).expect("same vertex count");
    bvh.check_invariants(&cur_pos)
        .expect("refit keeps the tree well-formed");
    let rebuilt = Bvh::build(&cur_pos, &tris).expect("valid mesh");
    let mut rng = Rng(5);
    let mut hits = 0;
    for ray in random_rays(&mut rng, &cur_pos, &tris, 1000) {
        let a = bvh.raycast(&cur_pos, &ray).expect("ok");
        let b = rebuilt.raycast(&cur_pos, &ray).expect("ok");
        let reference = brute_force(&cur_pos, &tris, &ray, f32::INFINITY);
        assert_same(a, reference, &ray);
        assert_same(b, reference, &ray);
        hits += usize::from(a.is_some());
    }
    assert!(hits > 500);
    // The refitted root box is the deformed mesh's bounding box.
    let (lo, hi) = common::bounds(&cur_pos);
    assert_eq!(bvh.bounds().min, lo);
    assert_eq!(bvh.bounds().max, hi);
}

#[test]
fn stale_bvh_without_refit_misses_moved_geometry() {
    // Guards the refit test: without refit, queries on moved vertices go wrong.
    let (rest_pos, tris) = uv_sphere(1.0, 16, 32);
    let bvh = Bvh::build(&rest_pos, &tris).expect("valid mesh");
    let cur_pos: Vec<[f32; 3]> = rest_pos.iter().map(|p| [p[0] + 5.0, p[1], p[2]]).collect();
    let ray = Ray::new([5.0, 0.0, 10.0], [0.0, 0.0, -1.0]);
    assert!(brute_force(&cur_pos, &tris, &ray, f32::INFINITY).is_some());
    assert!(bvh.raycast(&cur_pos, &ray).expect("ok").is_none());
    let mut refitted = bvh.clone();
    refitted.refit(&cur_pos).expect("ok");
    assert!(refitted.raycast(&cur_pos, &ray).expect("ok").is_some());
}

#[test]
fn needs_rebuild_after_scrambling_but_not_after_rigid_motion() {
    let (rest_pos, tris) = uv_sphere(1.0, 32, 64);
    let mut bvh = Bvh::build(&rest_pos, &tris).expect("valid mesh");
    assert!(!bvh.needs_rebuild());
    assert!((bvh.quality_ratio() - 1.0).abs() < 1e-6);
    // A rigid translation keeps the tree exactly as good.
    let moved: Vec<[f32; 3]> = rest_pos
        .iter()
        .map(|p| [p[0] + 3.0, p[1] - 1.0, p[2]])
        .collect();
    bvh.refit(&moved).expect("ok");
    assert!(
        (bvh.quality_ratio() - 1.0).abs() < 1e-3,
        "ratio {}",
        bvh.quality_ratio()
    );
    assert!(!bvh.needs_rebuild());
    // Swapping vertices far apart makes leaf boxes huge.
    let mut rng = Rng(9);
    let mut scrambled = rest_pos.clone();
    for i in 0..scrambled.len() {
        let j = rng.index(scrambled.len());
        scrambled.swap(i, j);
    }
    bvh.refit(&scrambled).expect("ok");
    assert!(bvh.needs_rebuild(), "ratio {}", bvh.quality_ratio());
    // Still exact.
    for ray in random_rays(&mut rng, &scrambled, &tris, 100) {
        assert_same(
            bvh.raycast(&scrambled, &ray).expect("ok"),
            brute_force(&scrambled, &tris, &ray, f32::INFINITY),
            &ray,
        );
    }
}

#[test]
fn build_rejects_out_of_range_indices() {
    let pos = vec![[0.0; 3]; 3];
    let err = Bvh::build(&pos, &[[0, 1, 2], [0, 1, 3]]).expect_err("vertex 3 does not exist");
    assert_eq!(
        err,
        PickError::VertexIndexOutOfRange {
            triangle: 1,
            vertex: 3,
            n_vertices: 3
        }
    );
    assert!(err.to_string().contains("vertex 3"));
}

#[test]
fn queries_reject_wrong_position_count() {
    let (pos, tris) = uv_sphere(1.0, 8, 8);
    let mut bvh = Bvh::build(&pos, &tris).expect("valid mesh");
    let short = &pos[..pos.len() - 1];
    let ray = Ray::new([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]);
    assert!(matches!(
        bvh.raycast(short, &ray),
        Err(PickError::PositionCountMismatch { .. })
    ));
    assert!(matches!(
        bvh.refit(short),
        Err(PickError::PositionCountMismatch { .. })
    ));
    // The failed refit left the tree usable.
    assert!(bvh.raycast(&pos, &ray).expect("ok").is_some());
}

#[test]
fn empty_and_degenerate_inputs_hit_nothing() {
    let bvh = Bvh::build(&[], &[]).expect("empty mesh is fine");
    assert_eq!(bvh.node_count(), 0);
    assert!(
        bvh.raycast(&[], &Ray::new([0.0; 3], [1.0, 0.0, 0.0]))
            .expect("ok")
            .is_none()
    );

    // All triangles collapsed to one point, plus a NaN vertex.
    let pos = vec![
        [1.0, 1.0, 1.0],
        [1.0, 1.0, 1.0],
        [1.0, 1.0, 1.0],
        [f32::NAN, 0.0, 0.0],
    ];
    let tris = vec![[0, 1, 2]; 10]
        .into_iter()
        .chain([[0, 1, 3]])
        .collect::<Vec<_>>();
    let bvh = Bvh::build(&pos, &tris).expect("degenerate triangles are accepted");
    bvh.check_invariants(&pos).expect("well-formed tree");
    let ray = Ray::new([1.0, 1.0, 5.0], [0.0, 0.0, -1.0]);
    assert!(bvh.raycast(&pos, &ray).expect("ok").is_none());
    // Zero and non-finite directions.
    let (pos, tris) = uv_sphere(1.0, 8, 8);
    let bvh = Bvh::build(&pos, &tris).expect("valid mesh");
    assert!(
        bvh.raycast(&pos, &Ray::new([0.0, 0.0, 5.0], [0.0; 3]))
            .expect("ok")
            .is_none()
    );
    assert!(
        bvh.raycast(&pos, &Ray::new([0.0, 0.0, 5.0], [f32::NAN, 0.0, -1.0]))
            .expect("ok")
            .is_none()
    );
}

#[test]
fn coplanar_grid_of_many_identical_centroids_still_builds_small_leaves() {
    // Many coincident triangles force the median fallback; the tree must still answer.
    let pos = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let tris = vec![[0u32, 1, 2]; 1000];
    let bvh = Bvh::build(&pos, &tris).expect("valid");
    bvh.check_invariants(&pos).expect("well-formed tree");
    // At most 4 per leaf: at least 250 leaves, so at least 499 nodes.
    assert!(
        bvh.node_count() >= 2 * (1000 / Bvh::MAX_LEAF_TRIANGLES) - 1,
        "{} nodes",
        bvh.node_count()
    );
    let h = bvh
        .raycast(&pos, &Ray::new([0.25, 0.25, 1.0], [0.0, 0.0, -1.0]))
        .expect("ok")
        .expect("hit");
    assert!((h.t - 1.0).abs() < 1e-6);
    assert!((h.barycentric[1] - 0.25).abs() < 1e-6 && (h.barycentric[2] - 0.25).abs() < 1e-6);
}

#[test]
fn check_invariants_detects_a_stale_tree() {
    // Guards the invariant checker itself: moved vertices without refit break containment.
    let (pos, tris) = uv_sphere(1.0, 8, 16);
    let bvh = Bvh::build(&pos, &tris).expect("valid mesh");
    bvh.check_invariants(&pos).expect("fresh tree is fine");
    let moved: Vec<[f32; 3]> = pos.iter().map(|p| [p[0] * 1.5, p[1], p[2]]).collect();
    let err = bvh
        .check_invariants(&moved)
        .expect_err("bounds no longer contain the triangles");
    assert!(err.contains("does not contain"), "{err}");
}

#[test]
fn large_random_soup_builds_a_valid_tree_that_matches_brute_force() {
    // Unstructured triangles of very different sizes exercise the SAH sampling path (> 1024 per node).
    let mut rng = Rng(21);
    let mut pos = Vec::new();
    let mut tris = Vec::new();
    for i in 0..6000u32 {
        let c = [
            rng.range(-10.0, 10.0),
            rng.range(-10.0, 10.0),
            rng.range(-1.0, 1.0),
        ];
        let s = if i % 50 == 0 { 3.0 } else { 0.2 };
        for _ in 0..3 {
            let d = rng.unit();
            pos.push([c[0] + s * d[0], c[1] + s * d[1], c[2] + s * d[2]]);
        }
        tris.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    let bvh = Bvh::build(&pos, &tris).expect("valid");
    bvh.check_invariants(&pos).expect("well-formed tree");
    for ray in random_rays(&mut rng, &pos, &tris, 300) {
        assert_same(
            bvh.raycast(&pos, &ray).expect("ok"),
            brute_force(&pos, &tris, &ray, f32::INFINITY),
            &ray,
        );
    }
}
