//! OFF reader: header variants, comments, loose whitespace, polygons, extra values.

use cactus_mesh::{Format, MeshError, load_bytes};

#[test]
fn coff_with_comments_colours_and_loose_whitespace() {
    let src = "# leading comment\nCOFF # header comment\n\n  4   2\t0 \n# vertices\n0 0 0 255 0 0 255\n1 0 0\t 0 255 0 255\n\
               1 1 0 0 0 255 255   # trailing comment\n0\n1\n0 1 1 1 255\n3 0 1 2 0.5 0.5 0.5\n3  0 2\n 3\n";
    let l = load_bytes("a.off", src.as_bytes()).expect("loads");
    assert_eq!(l.format, Format::Off);
    assert_eq!(l.mesh.positions[3], [0.0, 1.0, 0.0]);
    assert_eq!(l.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
}

#[test]
fn counts_on_the_header_line_and_polygons() {
    let src = "OFF 5 1 0\n0 0 0\n1 0 0\n1 1 0\n0.5 2 0\n0 1 0\n5 0 1 2 3 4\n";
    let l = load_bytes("p.off", src.as_bytes()).expect("loads");
    assert_eq!(l.mesh.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    assert_eq!(l.report.polygons_triangulated, 1);
}

#[test]
fn noff_normals_are_ignored() {
    let src = "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n";
    let l = load_bytes("n.off", src.as_bytes()).expect("loads");
    assert_eq!(l.mesh.positions[1], [1.0, 0.0, 0.0]);
}

#[test]
fn negative_count_and_bad_corner_count() {
    let e = load_bytes("x.off", b"OFF\n-3 1 0\n").unwrap_err();
    assert!(
        matches!(e, MeshError::Syntax { .. }) && e.to_string().contains("negative vertex count")
    );
    let e = load_bytes("x.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\nthree 0 1 2\n").unwrap_err();
    assert!(
        e.to_string()
            .contains("line 6: expected a face corner count, found `three`"),
        "{e}"
    );
}
