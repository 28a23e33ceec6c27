//! SCENE.json: parsing, defaults, round trips and error positions.

mod common;

use cactus_arap::{
    ArapError, ArapSolver, ConstraintSet, EnergyKind, Handle, Init, Method, RigidTransform,
    RunOptions, Scene, SolverOptions, StopKind, WeightKind,
};

const ISSUE_EXAMPLE: &str = r#"{
  "static": [0, 1, 2],
  "handles": [
    {"vertices": [10, 11, 12], "translation": [0.0, 0.5, 0.0],
     "rotation": {"axis": [0, 0, 1], "degrees": 30}, "pivot": [0, 1, 0]}
  ],
  "solver": {"energy": "spokes", "weights": "cotan-clamped", "init": "rest",
             "max_iterations": 100, "tolerance": 1e-6}
}"#;

fn close(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> bool {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .all(|(x, y)| (x - y).abs() < 1e-12)
}

#[test]
fn parses_the_issue_example() {
    let scene = Scene::from_json(ISSUE_EXAMPLE).expect("parse");
    let cons = scene.constraints().expect("constraints");
    assert_eq!(cons.static_vertices, vec![0, 1, 2]);
    assert_eq!(cons.handles.len(), 1);
    let h = &cons.handles[0];
    assert_eq!(h.vertices, vec![10, 11, 12]);
    assert_eq!(h.transform.translation, [0.0, 0.5, 0.0]);
    assert_eq!(h.transform.pivot, Some([0.0, 1.0, 0.0]));
    let want = RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 30.0).unwrap();
    assert!(close(&h.transform.rotation, &want));
    // 30° about z maps x to (cos 30, sin 30, 0).
    assert!((h.transform.rotation[1][0] - 0.5).abs() < 1e-12);
    // The example's cap and tolerance, everything else the defaults (its tolerance now
    // applies to the default gradient rule).
    assert_eq!(scene.solver_options(), SolverOptions::default());
    assert_eq!(
        scene.run_options(),
        RunOptions {
            max_iterations: 100,
            tolerance: 1e-6,
            ..RunOptions::default()
        }
    );
}

#[test]
fn optional_fields_take_documented_defaults() {
    let scene =
        Scene::from_json(r#"{"static": [3], "handles": [{"vertices": [1]}]}"#).expect("parse");
    let cons = scene.constraints().expect("constraints");
    assert_eq!(cons.handles[0].transform, RigidTransform::IDENTITY);
    let (o, r) = (scene.solver_options(), scene.run_options());
    assert_eq!(o.energy, EnergyKind::Spokes);
    assert_eq!(o.weights, WeightKind::CotanClamped);
    assert_eq!(r.init, Init::Rest);
    assert_eq!(o.method, Method::Anderson);
    assert_eq!(o.history, 6);
    assert_eq!(r.max_iterations, 10_000);
    assert_eq!(r.stop, StopKind::Gradient);
    assert_eq!(r.tolerance, 1e-3);
    // The energy-change rule brings its own default tolerance; methods by name.
    let scene = Scene::from_json(
        r#"{"static": [3], "solver": {"stop": "energy-change", "method": "local-global", "history": 3}}"#,
    )
    .expect("parse");
    let (o, r) = (scene.solver_options(), scene.run_options());
    assert_eq!(
        (r.stop, r.tolerance, o.method, o.history),
        (StopKind::EnergyChange, 1e-6, Method::LocalGlobal, 3)
    );
    assert!(
        Scene::from_json(r#"{"static": [3], "solver": {"method": "newton"}}"#).is_err(),
        "an unknown method is an error"
    );
    let scene = Scene::from_json(
        r#"{"static": [3], "solver": {"energy": "spokes-and-rims", "weights": "uniform", "init": "laplacian"}}"#,
    )
    .expect("parse");
    let o = scene.solver_options();
    assert_eq!(
        (o.energy, o.weights, scene.run_options().init),
        (
            EnergyKind::SpokesAndRims,
            WeightKind::Uniform,
            Init::Laplacian
        )
    );
}

#[test]
fn round_trip_writes_axis_and_degrees() {
    let scene = Scene::from_json(
        r#"{"static": [0], "handles": [{"vertices": [5, 6], "translation": [1, 2, 3],
            "rotation": {"quaternion": [0.9238795325112867, 0.0, 0.3826834323650898, 0.0]}}]}"#,
    )
    .expect("parse");
    let cons = scene.constraints().expect("constraints");
    let text = scene.to_json_pretty();
    assert!(
        text.contains("\"axis\"") && text.contains("\"degrees\"") && !text.contains("quaternion"),
        "{text}"
    );
    let again = Scene::from_json(&text).expect("reparse");
    let cons2 = again.constraints().expect("constraints");
    assert!(close(
        &cons.handles[0].transform.rotation,
        &cons2.handles[0].transform.rotation
    ));
    let deg = again.handles[0]
        .rotation
        .as_ref()
        .and_then(|r| r.degrees)
        .unwrap_or(0.0);
    assert!((deg - 45.0).abs() < 1e-9, "{deg}");

    let opts = SolverOptions {
        energy: EnergyKind::SpokesAndRims,
        ..SolverOptions::default()
    };
    let run = RunOptions {
        max_iterations: 7,
        ..RunOptions::default()
    };
    let s = Scene::from_parts(&cons, &opts, &run);
    let back = Scene::from_json(&s.to_json_pretty()).expect("parse");
    // The one-line form is the same document.
    let compact = s.to_json();
    assert!(!compact.contains('\n'), "{compact}");
    assert_eq!(Scene::from_json(&compact).expect("parse"), back);
    assert_eq!(back.solver_options(), opts);
    assert_eq!(back.run_options(), run);
    let bc = back.constraints().expect("constraints");
    assert_eq!(bc.static_vertices, cons.static_vertices);
    assert!(close(
        &bc.handles[0].transform.rotation,
        &cons.handles[0].transform.rotation
    ));
    // Rotations by 180 degrees and the identity survive the axis-angle form.
    for (axis, deg) in [
        ([0.0, 1.0, 0.0], 180.0),
        ([1.0, 1.0, 0.0], 180.0),
        ([0.0, 0.0, 1.0], 0.0),
        ([1.0, 2.0, 3.0], 123.0),
    ] {
        let m = RigidTransform::rotation_from_axis_degrees(axis, deg).unwrap();
        let (ax, d) = RigidTransform::axis_degrees(&m);
        let m2 = RigidTransform::rotation_from_axis_degrees(ax, d).unwrap();
        assert!(close(&m, &m2), "{axis:?} {deg}");
    }
}

#[test]
fn errors_name_line_and_column() {
    let text = "{\n  \"static\": [0, 1],\n  \"handles\": [ {\"vertices\": [1,]} ]\n}";
    match Scene::from_json(text) {
        Err(ArapError::Scene {
            line,
            column,
            message,
        }) => {
            assert_eq!(line, 3, "{message}");
            assert!(column > 0);
            assert!(!message.contains(" at line "), "{message}");
        }
        other => panic!("expected a scene error, got {other:?}"),
    }
    let err =
        Scene::from_json("{\"static\": [0],\n \"solver\": {\"energy\": \"rims\"}}").unwrap_err();
    let msg = err.to_string();
    assert!(msg.starts_with("line 2 column"), "{msg}");
    assert!(msg.contains("rims"), "{msg}");
    let err = Scene::from_json("{\"statics\": [0]}").unwrap_err();
    assert!(err.to_string().contains("statics"), "{err}");
    let err = Scene::from_json("{\"static\": [-1]}").unwrap_err();
    assert!(matches!(err, ArapError::Scene { line: 1, .. }));
    // A zero rotation axis is caught when building constraints.
    let scene = Scene::from_json(
        r#"{"handles": [{"vertices": [1], "rotation": {"axis": [0,0,0], "degrees": 5}}]}"#,
    )
    .expect("parse");
    assert!(matches!(
        scene.constraints().unwrap_err(),
        ArapError::NotARotation { handle: 0, .. }
    ));
    let scene = Scene::from_json(r#"{"handles": [{"vertices": [1], "rotation": {"degrees": 5}}]}"#)
        .expect("parse");
    assert!(scene.constraints().is_err());
}

/// Unsorted, repeated lists (as a hand-written SCENE.json may hold) normalise to sorted,
/// duplicate-free ones, and the pivot a caller resolves is the one the solver rotates
/// about, to the bit.
#[test]
fn constraint_lists_normalise_and_the_pivot_is_the_solvers() {
    let mesh = common::lumpy_tube();
    let rotation = cactus_arap::RigidTransform::rotation_from_axis_degrees([0.3, 1.0, 0.2], 40.0)
        .expect("rotation");
    let n = mesh.0.len() as u32;
    let top: Vec<u32> = (n - 30..n).rev().chain([n - 1, n - 5, n - 1]).collect();
    let set = ConstraintSet {
        static_vertices: vec![7, 3, 3, 0, 1, 2, 7],
        handles: vec![Handle {
            vertices: top.clone(),
            transform: RigidTransform {
                rotation,
                translation: [0.1, 0.2, 0.3],
                pivot: None,
            },
        }],
    };
    assert!(!set.is_normalized());
    let tidy = set.clone().normalized();
    assert!(tidy.is_normalized());
    assert_eq!(tidy.static_vertices, [0, 1, 2, 3, 7]);
    let mut expected: Vec<u32> = (n - 30..n).collect();
    expected.dedup();
    assert_eq!(tidy.handles[0].vertices, expected);
    assert_eq!(tidy.handles[0].transform, set.handles[0].transform);
    let pivot = tidy.pivot(&mesh.0, 0).expect("pivot");
    assert_eq!(
        set.pivot(&mesh.0, 0),
        Some(pivot),
        "duplicates do not move it"
    );
    let solver = ArapSolver::new(&mesh.0, &mesh.1, &set, &SolverOptions::default()).expect("setup");
    for (v, target) in solver.targets() {
        if expected.contains(&v) {
            let mine = set.handles[0].transform.apply(pivot, mesh.0[v as usize]);
            assert_eq!(
                mine.map(f64::to_bits),
                target.map(f64::to_bits),
                "vertex {v}"
            );
        }
    }
    assert_eq!(set.pivot(&mesh.0, 1), None);
    assert_eq!(
        cactus_arap::handle_centroid(&mesh.0, &[n]),
        None,
        "out of range"
    );
}

/// SCENE.json parsing, constraint building, normalisation and validation never panic on
/// damaged documents: 20 000 deterministic mutations (characters replaced, inserted or
/// deleted; numbers replaced by extreme ones) of a full scene. Each ends in a value or a
/// typed error; a set that validates is normalised and its pivots finite or `None`.
#[test]
fn fuzzed_scene_json_parses_or_fails_but_never_panics() {
    let base = Scene::from_parts(
        &ConstraintSet {
            static_vertices: vec![0, 1, 2, 3],
            handles: vec![
                Handle {
                    vertices: vec![9, 8, 8, 7],
                    transform: RigidTransform {
                        rotation: RigidTransform::rotation_from_axis_degrees([0.0, 1.0, 0.0], 30.0)
                            .expect("rotation"),
                        translation: [0.5, 0.0, -0.25],
                        pivot: Some([1.0, 2.0, 3.0]),
                    },
                },
                Handle {
                    vertices: vec![5],
                    transform: RigidTransform::IDENTITY,
                },
            ],
        },
        &SolverOptions::default(),
        &RunOptions::default(),
    )
    .to_json_pretty();
    let rest: Vec<[f64; 3]> = (0..12).map(|i| [i as f64, (i * i) as f64, 1.0]).collect();
    let nasty = [
        "-1",
        "1e400",
        "4294967296",
        "NaN",
        "null",
        "\"x\"",
        "[]",
        "{}",
        "1e-400",
        "0",
    ];
    let pieces = ["{", "}", "[", "]", ",", ":", "\"", "-", "e", "9", " "];
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n.max(1) as u64) as usize
    };
    let (mut parsed, mut refused) = (0, 0);
    for _ in 0..20_000 {
        let mut text = base.clone();
        for _ in 0..1 + next(3) {
            let at = next(text.len());
            if !text.is_char_boundary(at) {
                continue;
            }
            match next(4) {
                0 => text.insert_str(at, pieces[next(pieces.len())]),
                1 => {
                    let end = (at + 1 + next(4)).min(text.len());
                    if text.is_char_boundary(end) {
                        text.replace_range(at..end, "");
                    }
                }
                2 => {
                    // Replace the number starting at or after `at`.
                    if let Some(off) = text[at..].find(|c: char| c.is_ascii_digit()) {
                        let s = at + off;
                        let e = s + text[s..]
                            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                            .unwrap_or(text.len() - s);
                        text.replace_range(s..e, nasty[next(nasty.len())]);
                    }
                }
                _ => {
                    let end = (at + 1).min(text.len());
                    if text.is_char_boundary(end) {
                        text.replace_range(at..end, pieces[next(pieces.len())]);
                    }
                }
            }
        }
        let Ok(scene) = Scene::from_json(&text) else {
            refused += 1;
            continue;
        };
        parsed += 1;
        let _ = scene.solver_options().validate();
        let _ = scene.run_options().validate();
        let Ok(set) = scene.constraints() else {
            continue;
        };
        let set = set.normalized();
        assert!(set.is_normalized());
        if set.roles(rest.len()).is_ok() {
            for h in 0..set.handles.len() {
                if let Some(p) = set.pivot(&rest, h) {
                    assert!(
                        p.iter().all(|x| x.is_finite()) || set.handles[h].transform.pivot.is_some()
                    );
                }
            }
        }
    }
    assert!(
        parsed > 1000 && refused > 1000,
        "{parsed} parsed, {refused} refused"
    );
}
