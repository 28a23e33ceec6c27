//! `cactus info FILE`: JSON report on success, one-line error and non-zero exit on a
//! fatal problem. The report of a real mesh is checked in the corpus suite (skipped
//! without the corpus; see `common::corpus`), those of generated meshes always.

mod common;

use std::process::Command;

use common::{corpus, demo, scratch, write_mesh};

const BROKEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/broken");

fn info(path: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cactus"))
        .args(["info", path])
        .output()
        .expect("cactus runs")
}

/// `cactus info PATH` succeeds with the JSON report of an uncompressed OFF file of
/// `vertices` and `faces` with one boundary loop, one component and nothing to repair or
/// warn about.
fn assert_clean_off_report(path: &str, vertices: u64, faces: u64) {
    let out = info(path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["file"], path);
    assert_eq!(v["format"], "off");
    assert_eq!(v["gzipped"], false);
    assert!(v["load_ms"].as_f64().is_some_and(|ms| ms >= 0.0));
    assert_eq!(v["vertices"], vertices);
    assert_eq!(v["faces"], faces);
    assert_eq!(v["boundary_loops"], 1);
    assert_eq!(v["components"], 1);
    assert_eq!(v["nonmanifold_edges"], 0);
    assert_eq!(v["repairs"]["faces_flipped"], 0);
    assert!(v["warnings"].as_array().is_some_and(|w| w.is_empty()));
}

#[test]
fn prints_the_report_as_json() {
    let Some(meshes) = corpus() else { return };
    let path = format!("{}/real/camelhead_11381_boundary.off", meshes.display());
    assert_clean_off_report(&path, 11381, 22704);
}

/// The spiky-plane demo (one boundary loop, like camelhead) written as OFF.
#[test]
fn prints_the_report_of_a_generated_mesh_as_json() {
    let dir = scratch("info", "plane");
    let path = dir.join("spiky_plane.off");
    write_mesh(&path, &demo("spiky-plane").mesh);
    let path = path.to_string_lossy().into_owned();
    assert_clean_off_report(&path, 6561, 12800);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two components, one of them with a fin (an edge of three triangles): both counted,
/// as PLY.
#[test]
fn counts_components_and_nonmanifold_edges() {
    let dir = scratch("info", "fin");
    let mut mesh = demo("bar").mesh;
    let n = mesh.positions.len() as u32;
    // A closed tetrahedron beside the bar, then a fin on the bar's first triangle's edge.
    mesh.positions.extend([
        [5.0, 0.0, 0.0],
        [6.0, 0.0, 0.0],
        [5.0, 1.0, 0.0],
        [5.0, 0.0, 1.0],
    ]);
    mesh.triangles.extend([
        [n, n + 2, n + 1],
        [n, n + 1, n + 3],
        [n, n + 3, n + 2],
        [n + 1, n + 2, n + 3],
    ]);
    let [a, b, _] = mesh.triangles[0];
    let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
    mesh.positions.push([
        0.5 * (pa[0] + pb[0]) - 0.3,
        0.5 * (pa[1] + pb[1]),
        0.5 * (pa[2] + pb[2]) - 0.3,
    ]);
    mesh.triangles.push([b, a, n + 4]);
    let path = dir.join("bar_and_tetrahedron.ply");
    write_mesh(&path, &mesh);
    let out = info(&path.to_string_lossy());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["format"], "ply");
    assert_eq!(v["vertices"], 1666 + 5);
    assert_eq!(v["faces"], 3328 + 5);
    assert_eq!(v["components"], 2);
    assert_eq!(v["nonmanifold_edges"], 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reports_repairs() {
    let dir = std::env::temp_dir().join(format!("cactus-info-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("dirty.obj");
    // Tetrahedron with one flipped face, a duplicate, a degenerate face and an unused vertex.
    std::fs::write(
        &path,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 9 9 9\nf 1 3 2\nf 1 2 4\nf 1 3 4\nf 2 3 4\nf 2 4 1\nf 1 1 2\n",
    )
    .expect("write");
    let out = info(&path.to_string_lossy());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["format"], "obj");
    assert_eq!(v["repairs"]["faces_flipped"], 1);
    assert_eq!(v["repairs"]["duplicate_faces_dropped"], 1);
    assert_eq!(v["repairs"]["degenerate_faces_dropped"], 1);
    assert_eq!(v["unreferenced_vertices"], 1);
    assert_eq!(v["faces"], 4);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fatal_problem_exits_non_zero_with_path_and_line() {
    let path = format!("{BROKEN}/obj_index_out_of_range.obj");
    let out = info(&path);
    assert!(!out.status.success());
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err.trim_end(),
        format!("cactus info: {path}: line 4: face index 4 out of range (file has 3 vertices)")
    );
}

#[test]
fn giant_claim_fails_fast() {
    let path = format!("{BROKEN}/ply_giant_count.ply");
    let out = info(&path);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("claims 2147483648 vertices but the file holds at most 100 bytes"),
        "{err}"
    );
}

#[test]
fn usage_errors() {
    let out = Command::new(env!("CARGO_BIN_EXE_cactus"))
        .arg("info")
        .output()
        .expect("runs");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("usage: cactus info FILE"));
    let out = Command::new(env!("CARGO_BIN_EXE_cactus"))
        .args(["info", "--bogus", "x.obj"])
        .output()
        .expect("runs");
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown option --bogus"));
}
