//! STL reader: ASCII and binary, welding of bit-identical corners.

use cactus_mesh::{Format, load_bytes};

fn tri(out: &mut Vec<u8>, corners: [[f32; 3]; 3]) {
    for c in [0.0f32, 0.0, 1.0] {
        out.extend(c.to_le_bytes());
    }
    for p in corners {
        for c in p {
            out.extend(c.to_le_bytes());
        }
    }
    out.extend([0, 0]);
}

#[test]
fn binary_welds_identical_corners_including_signed_zero() {
    let mut b = b"solid but actually binary".to_vec();
    b.resize(80, b' ');
    b.extend(2u32.to_le_bytes());
    tri(&mut b, [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    tri(&mut b, [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, -0.0]]);
    let l = load_bytes("sq.stl", &b).expect("loads");
    assert_eq!(l.format, Format::Stl);
    assert_eq!(l.mesh.positions.len(), 4);
    assert_eq!(l.mesh.triangles, vec![[0, 1, 2], [1, 3, 2]]);
    assert_eq!(l.report.vertices_welded, 2);
    assert_eq!(l.report.boundary_loops, 1);
}

#[test]
fn ascii_with_odd_case_and_spacing() {
    let s = "solid sq\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n      vertex 0 1 0\n\
             endloop\n  endfacet\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 1 0 0\nVERTEX 1 1 0\nVERTEX 0 1 0\nENDLOOP\nENDFACET\nendsolid sq\n";
    let l = load_bytes("sq.stl", s.as_bytes()).expect("loads");
    assert_eq!(l.mesh.positions.len(), 4);
    assert_eq!(l.mesh.triangles.len(), 2);
    assert!(l.report.warnings.is_empty(), "{:?}", l.report.warnings);
}

#[test]
fn ascii_without_endsolid_warns() {
    let s = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
    let l = load_bytes("t.stl", s.as_bytes()).expect("loads");
    assert!(l.report.warnings.iter().any(|w| w.contains("endsolid")));
}
