//! Demo models: valid, closed (or one boundary loop for the plane), consistently
//! oriented outward, well-shaped triangles, and a usable default selection.

use cactus_mesh::demo::{self, Demo};
use cactus_mesh::{TriMesh, validate_and_repair};

/// Smallest interior angle of any triangle, in degrees.
fn min_angle_deg(m: &TriMesh) -> f64 {
    let mut min = 180.0f64;
    for t in &m.triangles {
        for k in 0..3 {
            let p = m.positions[t[k] as usize];
            let a = m.positions[t[(k + 1) % 3] as usize];
            let b = m.positions[t[(k + 2) % 3] as usize];
            let u = [a[0] - p[0], a[1] - p[1], a[2] - p[2]];
            let v = [b[0] - p[0], b[1] - p[1], b[2] - p[2]];
            let dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
            let nu = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
            let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            min = min.min((dot / (nu * nv)).clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    min
}

fn all() -> Vec<Demo> {
    demo::names()
        .iter()
        .map(|n| demo::build(n).unwrap_or_else(|| panic!("{n} builds")))
        .collect()
}

#[test]
fn names_build_and_unknown_is_none() {
    assert_eq!(demo::names(), ["cactus", "bar", "spiky-plane", "blob"]);
    for d in all() {
        assert!(demo::names().contains(&d.name));
        assert!(!d.title.is_empty());
    }
    assert!(demo::build("teapot").is_none());
}

#[test]
fn demos_are_clean_and_consistently_oriented() {
    for d in all() {
        let mut m = d.mesh.clone();
        let r = validate_and_repair(&mut m).unwrap_or_else(|e| panic!("{}: {e}", d.name));
        assert_eq!(m, d.mesh, "{}: validation changed the mesh", d.name);
        assert_eq!(r.repairs.total(), 0, "{}: {:?}", d.name, r.repairs);
        assert_eq!(r.components, 1, "{}", d.name);
        assert_eq!(
            (r.nonmanifold_edges, r.nonmanifold_vertices),
            (0, 0),
            "{}",
            d.name
        );
        assert_eq!(r.unreferenced_vertices, 0, "{}", d.name);
        assert_eq!(r.inconsistent_orientation_edges, 0, "{}", d.name);
        // No warnings: in particular closed ones enclose positive volume (outward).
        assert!(r.warnings.is_empty(), "{}: {:?}", d.name, r.warnings);
        let expect_loops = if d.name == "spiky-plane" { 1 } else { 0 };
        assert_eq!(r.boundary_loops, expect_loops, "{}", d.name);
        if expect_loops == 0 {
            assert_eq!(r.euler_characteristic, 2, "{}: genus 0", d.name);
        }
    }
}

#[test]
fn plane_normals_point_up() {
    let d = demo::build("spiky-plane").expect("builds");
    let flat = d.mesh.triangles.iter().filter(|t| {
        let [a, b, c] = t.map(|i| d.mesh.positions[i as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        u[2] * v[0] - u[0] * v[2] > 0.0 // y component of u × v
    });
    assert_eq!(flat.count(), d.mesh.triangles.len());
}

#[test]
fn triangles_are_well_shaped() {
    for d in all() {
        let a = min_angle_deg(&d.mesh);
        assert!(a > 12.0, "{}: smallest angle {a:.1}°", d.name);
    }
}

#[test]
fn default_selection_is_usable() {
    for d in all() {
        let n = d.mesh.positions.len() as u32;
        assert!(d.static_vertices.len() >= 3, "{}: static", d.name);
        assert!(d.handle_vertices.len() >= 3, "{}: handle", d.name);
        for sel in [&d.static_vertices, &d.handle_vertices] {
            assert!(
                sel.windows(2).all(|w| w[0] < w[1]),
                "{}: sorted unique",
                d.name
            );
            assert!(sel.iter().all(|&v| v < n), "{}: in range", d.name);
        }
        assert!(
            d.handle_vertices
                .iter()
                .all(|v| d.static_vertices.binary_search(v).is_err()),
            "{}: disjoint",
            d.name
        );
        // Anchors and handle are far apart (so there is something to deform).
        let (lo, hi) = d.mesh.bounds().expect("non-empty");
        let diag = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
        let mut dist = f64::INFINITY;
        for &a in &d.static_vertices {
            for &b in &d.handle_vertices {
                let (p, q) = (d.mesh.positions[a as usize], d.mesh.positions[b as usize]);
                dist = dist.min((0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt());
            }
        }
        assert!(
            dist > 0.25 * diag,
            "{}: handle {dist} from anchors, diag {diag}",
            d.name
        );
    }
}

#[test]
fn blob_size_is_in_range() {
    let d = demo::build("blob").expect("builds");
    let n = d.mesh.positions.len();
    assert!((20_000..=50_000).contains(&n), "{n} vertices");
}

#[test]
fn cactus_stands_on_its_base_with_two_arms() {
    let d = demo::build("cactus").expect("builds");
    let (lo, hi) = d.mesh.bounds().expect("non-empty");
    // Taller than wide, wider than deep (arms stick out in x).
    assert!(hi[1] - lo[1] > hi[0] - lo[0]);
    assert!(hi[0] - lo[0] > hi[2] - lo[2]);
    // Anchors are at the bottom.
    let max_static_y = d
        .static_vertices
        .iter()
        .map(|&v| d.mesh.positions[v as usize][1])
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(max_static_y < lo[1] + 0.05 * (hi[1] - lo[1]));
    // Handle on the right arm (x > 0), left arm exists too (vertices far on -x).
    assert!(
        d.handle_vertices
            .iter()
            .all(|&v| d.mesh.positions[v as usize][0] > 0.0)
    );
    assert!(d.mesh.positions.iter().any(|p| p[0] < 0.7 * lo[0]));
}

#[test]
fn demos_survive_a_file_round_trip() {
    for d in all() {
        let bytes = cactus_mesh::write(
            cactus_mesh::Format::Obj,
            &d.mesh.positions,
            &d.mesh.triangles,
        )
        .expect("write");
        let l = cactus_mesh::load_bytes("demo.obj", &bytes).expect("reload");
        assert_eq!(l.mesh, d.mesh, "{}", d.name);
    }
}
