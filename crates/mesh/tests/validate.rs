//! Validation and repair: degenerate and duplicate faces, orientation, topology counts.

use std::time::{Duration, Instant};

use cactus_mesh::{MeshError, Report, TriMesh, load_bytes, validate_and_repair};

fn tet() -> TriMesh {
    TriMesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    }
}

fn run(mut m: TriMesh) -> (TriMesh, Report) {
    let r = validate_and_repair(&mut m).expect("valid");
    (m, r)
}

/// Torus grid with `a × b` quads (closed, genus 1).
fn torus(a: u32, b: u32) -> TriMesh {
    let mut positions = Vec::new();
    for i in 0..a {
        for j in 0..b {
            let (u, v) = (
                i as f64 / a as f64 * std::f64::consts::TAU,
                j as f64 / b as f64 * std::f64::consts::TAU,
            );
            let r = 2.0 + v.cos();
            positions.push([r * u.cos(), r * u.sin(), v.sin()]);
        }
    }
    let id = |i: u32, j: u32| (i % a) * b + (j % b);
    let mut triangles = Vec::new();
    for i in 0..a {
        for j in 0..b {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh {
        positions,
        triangles,
    }
}

#[test]
fn clean_tetrahedron() {
    let (m, r) = run(tet());
    assert_eq!(m, tet());
    assert_eq!((r.vertices, r.faces, r.edges), (4, 4, 6));
    assert_eq!(
        (r.boundary_loops, r.components, r.euler_characteristic),
        (0, 1, 2)
    );
    assert_eq!(r.repairs.total(), 0);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

#[test]
fn torus_has_euler_characteristic_zero() {
    let (_, r) = run(torus(12, 8));
    assert_eq!(r.euler_characteristic, 0);
    assert_eq!(
        (
            r.boundary_loops,
            r.nonmanifold_edges,
            r.nonmanifold_vertices
        ),
        (0, 0, 0)
    );
}

#[test]
fn degenerate_faces_are_dropped_in_order() {
    let mut m = tet();
    m.positions.push([2.0, 0.0, 0.0]); // 4: collinear with 0 and 1
    m.triangles.insert(1, [0, 0, 3]); // repeated index
    m.triangles.insert(3, [0, 1, 4]); // zero area
    let (m, r) = run(m);
    assert_eq!(m.triangles, tet().triangles);
    assert_eq!(r.repairs.degenerate_faces_dropped, 2);
    // Vertex 4 is now unused: kept in place and reported.
    assert_eq!(m.positions.len(), 5);
    assert_eq!(r.unreferenced_vertices, 1);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("1 vertices are used by no triangle"))
    );
}

#[test]
fn duplicates_in_either_orientation_are_dropped_keeping_the_first() {
    let mut m = tet();
    m.triangles.push([2, 1, 0]); // same as face 0, same orientation (rotated)
    m.triangles.insert(2, [3, 1, 0]); // face 1 reversed
    let (m, r) = run(m);
    assert_eq!(m.triangles, tet().triangles);
    assert_eq!(r.repairs.duplicate_faces_dropped, 2);
    assert_eq!(r.nonmanifold_edges, 0);
}

#[test]
fn one_flipped_face_is_flipped_back() {
    let mut m = tet();
    m.triangles[2] = [0, 2, 3];
    let (fixed, r) = run(m);
    assert_eq!(r.repairs.faces_flipped, 1);
    assert_eq!(r.inconsistent_orientation_edges, 3);
    assert_eq!(r.non_orientable_components, 0);
    // The repaired mesh is consistent: a second pass changes nothing.
    let (again, r2) = run(fixed.clone());
    assert_eq!(again, fixed);
    assert_eq!(
        (r2.repairs.faces_flipped, r2.inconsistent_orientation_edges),
        (0, 0)
    );
    // Flipped face keeps its vertex set; the rest are untouched.
    let mut s = fixed.triangles[2];
    s.sort();
    assert_eq!(s, [0, 2, 3]);
    assert_eq!(fixed.triangles[0], tet().triangles[0]);
}

#[test]
fn majority_orientation_wins() {
    let mut m = tet();
    for t in &mut m.triangles[1..] {
        t.swap(1, 2);
    }
    let (fixed, r) = run(m);
    assert_eq!(
        r.repairs.faces_flipped, 1,
        "flip the single odd face, not three"
    );
    assert_eq!(
        fixed.triangles[1..],
        {
            let mut t = tet().triangles;
            for x in &mut t {
                x.swap(1, 2);
            }
            t
        }[1..]
    );
}

#[test]
fn moebius_strip_is_non_orientable() {
    let n = 12u32;
    let mut positions = Vec::new();
    for i in 0..n {
        let u = i as f64 / n as f64 * std::f64::consts::TAU;
        for s in [-0.3, 0.3] {
            let w = s * (u / 2.0).cos();
            let r = 1.0 + s * (u / 2.0).cos() * 0.0 + w;
            positions.push([r * u.cos(), r * u.sin(), s * (u / 2.0).sin()]);
        }
    }
    let mut triangles = Vec::new();
    for i in 0..n {
        let (a, b) = (2 * i, 2 * i + 1);
        let (c, d) = if i + 1 < n {
            (2 * i + 2, 2 * i + 3)
        } else {
            (1, 0)
        }; // half twist
        triangles.push([a, c, b]);
        triangles.push([b, c, d]);
    }
    let (_, r) = run(TriMesh {
        positions,
        triangles,
    });
    assert_eq!(r.non_orientable_components, 1);
    assert_eq!(r.boundary_loops, 1, "a Möbius strip has one boundary curve");
    assert!(r.warnings.iter().any(|w| w.contains("not orientable")));
}

#[test]
fn nonmanifold_edge_and_vertex_are_counted() {
    // Three triangles on edge 0-1 (a "book").
    let book = TriMesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        triangles: vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    };
    let (_, r) = run(book);
    assert_eq!(r.nonmanifold_edges, 1);
    // The two ends of the shared edge have three separate fans each.
    assert_eq!(r.nonmanifold_vertices, 2);
    assert!(r.warnings.iter().any(|w| w.contains("non-manifold")));
    // Two tetrahedra sharing only vertex 0 (a pinch).
    let mut m = tet();
    let off = m.positions.len() as u32;
    for p in [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]] {
        m.positions.push(p);
    }
    for t in tet().triangles {
        let map = |i: u32| if i == 0 { 0 } else { i - 1 + off };
        m.triangles.push([map(t[0]), map(t[2]), map(t[1])]);
    }
    let (_, r) = run(m);
    assert_eq!(r.nonmanifold_vertices, 1);
    assert_eq!(r.nonmanifold_edges, 0);
    assert_eq!(r.components, 1);
}

#[test]
fn boundary_loops_and_components() {
    let m = TriMesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [5.0, 0.0, 0.0],
            [6.0, 0.0, 0.0],
            [5.0, 1.0, 0.0],
        ],
        triangles: vec![[0, 1, 2], [3, 4, 5]],
    };
    let (_, r) = run(m);
    assert_eq!(
        (r.components, r.boundary_loops, r.boundary_edges),
        (2, 2, 6)
    );
}

#[test]
fn bad_input_is_rejected() {
    let mut m = tet();
    m.triangles.push([0, 1, 9]);
    assert!(matches!(
        validate_and_repair(&mut m),
        Err(MeshError::InvalidInput { .. })
    ));
    let mut m = tet();
    m.triangles.clear();
    let e = validate_and_repair(&mut m).unwrap_err();
    assert!(matches!(e, MeshError::NoTriangles { .. }));
}

#[test]
fn inward_closed_mesh_is_warned_about() {
    let mut m = tet();
    for t in &mut m.triangles {
        t.swap(1, 2);
    }
    let (_, r) = run(m);
    assert!(
        r.warnings.iter().any(|w| w.contains("negative volume")),
        "{:?}",
        r.warnings
    );
}

/// Generous bound for the adversarial cases below (a few ms each in release; the
/// quadratic passes they replace took 7 to 28 s at 50k to 100k faces).
const FAST: Duration = Duration::from_secs(3);

/// `k` copies of one triangle.
fn copies(k: usize) -> TriMesh {
    TriMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        triangles: vec![[0, 1, 2]; k],
    }
}

/// `k` triangles on the edge 0-1, each with its own apex.
fn fan(k: usize) -> TriMesh {
    let mut m = TriMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        triangles: Vec::new(),
    };
    for i in 0..k {
        let a = i as f64 / k as f64 * std::f64::consts::TAU;
        m.positions.push([0.5, a.cos(), a.sin()]);
        m.triangles.push([0, 1, i as u32 + 2]);
    }
    m
}

#[test]
fn many_copies_of_one_triangle_are_dropped_fast() {
    let t = Instant::now();
    let (m, r) = run(copies(200_000));
    assert!(t.elapsed() < FAST, "{:?}", t.elapsed());
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(r.repairs.duplicate_faces_dropped, 199_999);
    assert_eq!((r.edges, r.boundary_edges, r.nonmanifold_edges), (3, 3, 0));
    // Copies in alternating orientation: duplicates either way round.
    let mut m = copies(100_000);
    for t in m.triangles.iter_mut().skip(1).step_by(2) {
        t.swap(1, 2);
    }
    let (m, r) = run(m);
    assert_eq!(
        (m.triangles.len(), r.repairs.duplicate_faces_dropped),
        (1, 99_999)
    );
}

#[test]
fn a_fan_of_many_faces_on_one_edge_is_fast() {
    let k = 200_000;
    let t = Instant::now();
    let (m, r) = run(fan(k));
    assert!(t.elapsed() < FAST, "{:?}", t.elapsed());
    assert_eq!(m.triangles.len(), k);
    assert_eq!(r.nonmanifold_edges, 1);
    assert_eq!(r.nonmanifold_vertices, 2);
    assert_eq!(r.edges, 1 + 2 * k);
    assert_eq!(r.repairs.total(), 0);
    // With every face also copied once, the copies are found among the k.
    let mut m = fan(k / 2);
    let extra = m.triangles.clone();
    m.triangles.extend(extra);
    let (m, r) = run(m);
    assert_eq!(
        (m.triangles.len(), r.repairs.duplicate_faces_dropped),
        (k / 2, k / 2)
    );
}

#[test]
fn an_ascii_stl_of_copies_of_one_facet_loads_fast() {
    let facet = "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n";
    let text = format!("solid copies\n{}endsolid copies\n", facet.repeat(100_000));
    let t = Instant::now();
    let l = load_bytes("copies.stl", text.as_bytes()).expect("loads");
    assert!(t.elapsed() < FAST, "{:?}", t.elapsed());
    assert_eq!((l.mesh.positions.len(), l.mesh.triangles.len()), (3, 1));
    assert_eq!(l.report.vertices_welded, 299_997);
    assert_eq!(l.report.repairs.duplicate_faces_dropped, 99_999);
}
