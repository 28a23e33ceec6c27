//! `cactus info FILE`: JSON report on success, one-line error and non-zero exit on a
//! fatal problem.

use std::process::Command;

const MESHES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/meshes");
const BROKEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/broken");

fn info(path: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cactus"))
        .args(["info", path])
        .output()
        .expect("cactus runs")
}

#[test]
fn prints_the_report_as_json() {
    let path = format!("{MESHES}/real/camelhead_11381_boundary.off");
    let out = info(&path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["file"], path.as_str());
    assert_eq!(v["format"], "off");
    assert_eq!(v["gzipped"], false);
    assert!(v["load_ms"].as_f64().is_some_and(|ms| ms >= 0.0));
    assert_eq!(v["vertices"], 11381);
    assert_eq!(v["faces"], 22704);
    assert_eq!(v["boundary_loops"], 1);
    assert_eq!(v["components"], 1);
    assert_eq!(v["nonmanifold_edges"], 0);
    assert_eq!(v["repairs"]["faces_flipped"], 0);
    assert!(v["warnings"].as_array().is_some_and(|w| w.is_empty()));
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
