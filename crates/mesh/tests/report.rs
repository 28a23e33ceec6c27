//! The report: JSON field names (the CLI and the editor rely on them) and summary lines.

use cactus_mesh::load_bytes;

#[test]
fn json_has_the_contract_fields() {
    let src = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf 1 2 3\nf 1 1 2\nf 3 2 1\n";
    let l = load_bytes("r.obj", src).expect("loads");
    let v = serde_json::to_value(&l.report).expect("serialises");
    for key in [
        "vertices",
        "faces",
        "boundary_loops",
        "components",
        "nonmanifold_edges",
        "nonmanifold_vertices",
        "unreferenced_vertices",
        "warnings",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["repairs"]["degenerate_faces_dropped"], 1);
    assert_eq!(v["repairs"]["duplicate_faces_dropped"], 1);
    assert_eq!(v["repairs"]["faces_flipped"], 0);
    assert_eq!(v["unreferenced_vertices"], 1);
}

#[test]
fn summary_lines_mention_repairs_and_warnings() {
    let src = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf 1 2 3\nf 1 1 2\n";
    let l = load_bytes("r.obj", src).expect("loads");
    let lines = l.report.summary_lines();
    assert_eq!(lines[0], "4 vertices, 1 triangles, 3 edges");
    assert!(
        lines[1].contains("1 components, 1 boundary loops, manifold"),
        "{lines:?}"
    );
    assert!(
        lines
            .iter()
            .any(|s| s == "repaired: 1 degenerate triangles dropped")
    );
    assert!(
        lines
            .iter()
            .any(|s| s.starts_with("warning: 1 vertices are used by no triangle"))
    );
    let clean = load_bytes("c.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").expect("loads");
    assert!(
        clean
            .report
            .summary_lines()
            .iter()
            .any(|s| s == "no repairs needed")
    );
}
