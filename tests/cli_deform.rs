//! `cactus deform` end to end: scene files, reports and bad input, on real meshes (the
//! corpus suite, skipped without the corpus; see `common::corpus`) and on demo models
//! generated in code and written to a scratch directory (always).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use cactus_arap::Scene;
use cactus_arap::protocol::benchmark_constraints;
use common::{corpus, demo, s, write_mesh};

fn scenes() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes"))
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    common::scratch("cli-deform", name)
}

/// The bar demo (1666 vertices, 3328 triangles) written as OFF into `dir`.
fn bar_demo_file(dir: &Path) -> (PathBuf, cactus_mesh::demo::Demo) {
    let bar = demo("bar");
    let path = dir.join("bar_demo.off");
    write_mesh(&path, &bar.mesh);
    (path, bar)
}

fn deform(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cactus"))
        .arg("deform")
        .args(args)
        .output()
        .expect("run cactus");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn deforms_the_knight_scene_and_reports() {
    let Some(meshes) = corpus() else { return };
    let dir = scratch("knight");
    let mesh = meshes.join("real/decimated-knight.off");
    let scene_path = scenes().join("knight.json");
    check_deform_and_report(&dir, &mesh, &scene_path, (502, 1000));
}

/// The knight scene's kind (a static set, a translated handle and a rotated one,
/// spokes-and-rims, at most 50 iterations to 1e-7) on the bar demo: the bottom face
/// static, the top face moved, the middle ring turned.
#[test]
fn deforms_a_scene_on_a_generated_mesh_and_reports() {
    let dir = scratch("bar-scene");
    let (mesh, bar) = bar_demo_file(&dir);
    let ring: Vec<u32> = (0..bar.mesh.positions.len() as u32)
        .filter(|&v| (bar.mesh.positions[v as usize][1] - 3.0).abs() < 1e-9)
        .collect();
    assert!(ring.len() >= 32, "the bar has a vertex ring at y = 3");
    let scene = serde_json::json!({
        "static": bar.static_vertices,
        "handles": [
            {"vertices": bar.handle_vertices, "translation": [0.0, 0.1, 0.05]},
            {
                "vertices": ring,
                "translation": [0.0, -0.05, 0.0],
                "rotation": {"axis": [1, 0, 0], "degrees": 30},
            },
        ],
        "solver": {
            "energy": "spokes-and-rims",
            "weights": "cotan-clamped",
            "init": "rest",
            "max_iterations": 50,
            "tolerance": 1e-7,
        },
    });
    let scene_path = dir.join("bar.json");
    std::fs::write(&scene_path, scene.to_string()).expect("write scene");
    check_deform_and_report(&dir, &mesh, &scene_path, (1666, 3328));
}

/// Deforms `mesh` (of `vertices` and `faces`) by the scene at `scene_path` (at most
/// 50 iterations, spokes-and-rims): the output keeps the triangles, static vertices stay,
/// the first handle vertex moves, and the report adds up.
fn check_deform_and_report(
    dir: &Path,
    mesh: &Path,
    scene_path: &Path,
    (vertices, faces): (usize, usize),
) {
    let out = dir.join("deformed.off");
    let report = dir.join("report.json");
    let (ok, err) = deform(&[
        "--mesh",
        s(mesh),
        "--scene",
        s(scene_path),
        "--out",
        s(&out),
        "--report",
        s(&report),
    ]);
    assert!(ok, "{err}");

    let rest = cactus_mesh::load_path(mesh).expect("load rest").mesh;
    let got = cactus_mesh::load_path(&out).expect("load output").mesh;
    assert_eq!(got.positions.len(), rest.positions.len());
    assert_eq!(got.triangles, rest.triangles);
    let scene =
        Scene::from_json(&std::fs::read_to_string(scene_path).expect("scene")).expect("parse");
    for &v in &scene.static_vertices {
        assert_eq!(
            got.positions[v as usize], rest.positions[v as usize],
            "static vertex {v}"
        );
    }
    let moved = scene.handles[0].vertices[0] as usize;
    let d = (0..3)
        .map(|k| (got.positions[moved][k] - rest.positions[moved][k]).powi(2))
        .sum::<f64>();
    assert!(d.sqrt() > 0.05, "handle vertex did not move");

    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).expect("report")).expect("json");
    assert_eq!(r["vertices"], vertices);
    assert_eq!(r["faces"], faces);
    let fixed = scene.static_vertices.len()
        + scene
            .handles
            .iter()
            .map(|h| h.vertices.len())
            .sum::<usize>();
    assert_eq!(r["free_vertices"].as_u64(), Some((vertices - fixed) as u64));
    let iterations = r["iterations"].as_u64().expect("iterations") as usize;
    let energy: Vec<f64> = serde_json::from_value(r["energy"].clone()).expect("energy");
    let ms: Vec<f64> = serde_json::from_value(r["iteration_ms"].clone()).expect("iteration_ms");
    assert_eq!(energy.len(), iterations + 1);
    assert_eq!(ms.len(), iterations);
    assert!((1..=50).contains(&iterations));
    for k in 1..energy.len() {
        assert!(
            energy[k] <= energy[k - 1] * (1.0 + 1e-10),
            "energy rose: {energy:?}"
        );
    }
    assert!(r["factor_nnz"].as_u64().unwrap_or(0) > 0);
    assert!(r["setup_ms"].as_f64().is_some() && r["factor_ms"].as_f64().is_some());
    assert!(
        r["rms_edge_error"]
            .as_f64()
            .is_some_and(|x| x > 0.0 && x < 1.0)
    );
    assert!(r["converged"].is_boolean());
    assert_eq!(r["converged"].as_bool(), Some(iterations < 50));
    assert!(
        r["peak_memory_bytes"]
            .as_u64()
            .is_some_and(|b| b > 1_000_000)
    );
    assert_eq!(r["energy_kind"], "spokes-and-rims");
}

#[test]
fn benchmark_scene_to_obj_and_ply() {
    let Some(meshes) = corpus() else { return };
    let dir = scratch("bar");
    check_benchmark_scene_to_obj_and_ply(&dir, &meshes.join("real/bar1_722.off"));
}

#[test]
fn benchmark_scene_to_obj_and_ply_on_a_generated_mesh() {
    let dir = scratch("bar-demo");
    let (mesh, _) = bar_demo_file(&dir);
    check_benchmark_scene_to_obj_and_ply(&dir, &mesh);
}

fn check_benchmark_scene_to_obj_and_ply(dir: &Path, mesh: &Path) {
    let rest = cactus_mesh::load_path(mesh).expect("load").mesh;
    let cons = benchmark_constraints(&rest.positions, None);
    let scene = Scene::from_parts(
        &cons,
        &cactus_arap::SolverOptions::default(),
        &cactus_arap::RunOptions::default(),
    );
    let scene_path = dir.join("bar.json");
    std::fs::write(&scene_path, scene.to_json_pretty()).expect("write scene");
    for ext in ["obj", "ply"] {
        let out = dir.join(format!("bar.{ext}"));
        let (ok, err) = deform(&[
            "--mesh",
            s(mesh),
            "--scene",
            s(&scene_path),
            "--out",
            s(&out),
        ]);
        assert!(ok, "{err}");
        let got = cactus_mesh::load_path(&out).expect("load output").mesh;
        assert_eq!(got.positions.len(), rest.positions.len());
        for &v in &cons.static_vertices {
            assert_eq!(got.positions[v as usize], rest.positions[v as usize]);
        }
    }
}

#[test]
fn bad_input_exits_with_one_line() {
    let Some(meshes) = corpus() else { return };
    let dir = scratch("bad");
    check_bad_input(&dir, &meshes.join("real/decimated-knight.off"), 502);
}

#[test]
fn bad_input_exits_with_one_line_on_a_generated_mesh() {
    let dir = scratch("bad-demo");
    let (mesh, _) = bar_demo_file(&dir);
    check_bad_input(&dir, &mesh, 1666);
}

/// Bad scenes, a missing mesh, an unknown output format and a missing `--out`, with
/// `mesh` (of `vertices` vertices) otherwise valid: one line on stderr, no output file.
fn check_bad_input(dir: &Path, mesh: &Path, vertices: usize) {
    let out = dir.join("o.off");
    let bad_json = dir.join("bad.json");
    std::fs::write(
        &bad_json,
        "{\n  \"static\": [0, 1],\n  \"handles\": [ {\"vertices\": [1,]} ]\n}",
    )
    .expect("w");
    let (ok, err) = deform(&["--mesh", s(mesh), "--scene", s(&bad_json), "--out", s(&out)]);
    assert!(!ok);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("bad.json") && err.contains("line 3"), "{err}");

    let range = dir.join("range.json");
    std::fs::write(
        &range,
        r#"{"static": [0], "handles": [{"vertices": [5000]}]}"#,
    )
    .expect("w");
    let (ok, err) = deform(&["--mesh", s(mesh), "--scene", s(&range), "--out", s(&out)]);
    assert!(!ok);
    assert!(
        err.contains("handle 0") && err.contains("5000") && err.contains(&vertices.to_string()),
        "{err}"
    );

    let none = dir.join("none.json");
    std::fs::write(&none, "{}").expect("w");
    let (ok, err) = deform(&["--mesh", s(mesh), "--scene", s(&none), "--out", s(&out)]);
    assert!(!ok && err.contains("no constraints"), "{err}");

    let (ok, err) = deform(&[
        "--mesh",
        "/nonexistent/m.off",
        "--scene",
        s(&none),
        "--out",
        s(&out),
    ]);
    assert!(!ok && err.contains("/nonexistent/m.off"), "{err}");

    let (ok, err) = deform(&[
        "--mesh",
        s(mesh),
        "--scene",
        s(&range),
        "--out",
        s(&dir.join("o.xyz")),
    ]);
    assert!(!ok && err.contains("o.xyz"), "{err}");

    let (ok, err) = deform(&["--mesh", s(mesh), "--scene", s(&range)]);
    assert!(!ok && err.contains("--out"), "{err}");
    assert!(!out.exists());
}
