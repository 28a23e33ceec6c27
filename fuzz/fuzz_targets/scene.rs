//! SCENE.json: `Scene::from_json`, the constraint set it gives, its normalisation, its
//! validation against a vertex count, and the editor's entry point for a loaded scene
//! (`Editor::apply_scene`, what `load_scene_json` and `window.cactus.setScene` call) on
//! a 4-vertex mesh.
//!
//! Invariants: an error is one non-empty line; a parsed scene writes and reads back as
//! itself (quaternions as axis + degrees); every rotation it gives is a proper rotation;
//! normalising sorts and deduplicates each list, keeps its set of vertices and is
//! idempotent; validation accepts the normalised set exactly when it accepts the set,
//! and the roles it gives match the lists; the editor accepts exactly the scenes that
//! validate, then holds the normalised set and the scene's options, and on an error
//! keeps what it had.
#![no_main]

use std::cell::RefCell;

use cactus_arap::{ArapError, ConstraintSet, Rotation, Scene, VertexRole};
use cactus_editor::backend::BackendInfo;
use cactus_editor::editor::Editor;
use libfuzzer_sys::fuzz_target;

include!("seeds.rs");

/// Scenes as the editor and `cactus deform` write them (`Scene::to_json_pretty` of
/// `Scene::from_parts`), and the input-only forms written by hand.
fn seeds() -> Vec<(String, Vec<u8>)> {
    let turn = cactus_arap::RigidTransform {
        rotation: cactus_arap::RigidTransform::rotation_from_axis_degrees([1.0, 2.0, 2.0], 40.0)
            .expect("a rotation"),
        translation: [0.0, 0.5, -0.25],
        pivot: Some([0.0, 0.0, 1.0]),
    };
    let set = ConstraintSet {
        static_vertices: vec![0, 1],
        handles: vec![
            cactus_arap::Handle {
                vertices: vec![3],
                transform: turn,
            },
            cactus_arap::Handle {
                vertices: vec![2],
                transform: cactus_arap::RigidTransform::IDENTITY,
            },
        ],
    };
    let smooth = Scene::from_json(
        r#"{"solver": {"energy": "smooth-rotations", "smoothness": 0.5, "method": "multilevel", "stop": "energy-change", "weights": "cotan-angle-clamped", "init": "laplacian", "history": 3, "max_iterations": 40, "tolerance": 1e-7}}"#,
    )
    .expect("a scene");
    let written = |s: &Scene| s.to_json_pretty().into_bytes();
    vec![
        (
            "editor_default.json".into(),
            written(&Scene::from_parts(&set, &Default::default(), &Default::default())),
        ),
        (
            "editor_smooth.json".into(),
            written(&Scene::from_parts(
                &set,
                &smooth.solver_options(),
                &smooth.run_options(),
            )),
        ),
        ("empty.json".into(), written(&Scene::default())),
        ("quaternion.json".into(), br#"{"static": [0], "handles": [{"vertices": [3, 3, 2], "rotation": {"quaternion": [0.9, 0, 0.1, 0.3]}}]}"#.to_vec()),
        ("conflict.json".into(), br#"{"static": [1, 0, 1], "handles": [{"vertices": [1]}, {"vertices": []}]}"#.to_vec()),
        ("out_of_range.json".into(), br#"{"static": [4294967295], "handles": [{"vertices": [2], "pivot": [1e30, -0.0, 5e-324]}]}"#.to_vec()),
        ("tiny_axis.json".into(), br#"{"handles": [{"vertices": [1], "rotation": {"axis": [1e-160, 0, 0], "degrees": 90}}, {"vertices": [2], "rotation": {"axis": [1e200, 1e200, 0], "degrees": 90}}, {"vertices": [3], "rotation": {"quaternion": [1e-170, 0, 0, 1e-170]}}]}"#.to_vec()),
        ("axis.json".into(), br#"{"handles": [{"vertices": [2], "translation": [1, 2, 3], "rotation": {"axis": [0, 0, 1e-3], "degrees": -720}}], "solver": {"method": "local-global", "energy": "spokes-and-rims", "weights": "cotan"}}"#.to_vec()),
    ]
}

/// The editor's mesh: a tetrahedron, so the fuzzer reaches valid sets quickly.
const TET: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

thread_local! {
    static EDITOR: RefCell<Editor> = RefCell::new({
        let backend = BackendInfo { name: "none".into(), adapter: "fuzz".into() };
        let mut e = Editor::new(egui::Context::default(), backend);
        e.load_mesh_bytes("tet.obj", TET.as_bytes()).expect("the tetrahedron loads");
        e
    });
}

fn check_message(e: &dyn std::fmt::Display) {
    let msg = e.to_string();
    assert!(
        !msg.is_empty() && !msg.contains('\n'),
        "bad message {msg:?}"
    );
}

/// `scene` as `to_json_pretty` writes it: quaternions that give a rotation become
/// axis + degrees.
fn as_written(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    for h in &mut s.handles {
        if let Some(r) = &h.rotation
            && r.quaternion.is_some()
            && let Ok(m) = r.matrix(0)
        {
            h.rotation = Some(Rotation::from_matrix(&m));
        }
    }
    s
}

fn sorted_unique(v: &[u32]) -> Vec<u32> {
    let mut v = v.to_vec();
    v.sort_unstable();
    v.dedup();
    v
}

/// Checks `roles(n)` of `set` against its lists.
fn check_roles(set: &ConstraintSet, n: usize) -> Result<(), ArapError> {
    let roles = set.roles(n)?;
    assert_eq!(roles.len(), n);
    for &v in &set.static_vertices {
        assert_eq!(roles[v as usize], VertexRole::Static);
    }
    let mut constrained = sorted_unique(&set.static_vertices).len();
    for (h, handle) in set.handles.iter().enumerate() {
        assert!(!handle.vertices.is_empty());
        for &v in &handle.vertices {
            assert_eq!(roles[v as usize], VertexRole::Handle(h as u32));
        }
        constrained += sorted_unique(&handle.vertices).len();
    }
    assert_eq!(roles.iter().filter(|r| !r.is_free()).count(), constrained);
    Ok(())
}

fn check_constraints(scene: &Scene, set: &ConstraintSet) {
    assert_eq!(set.static_vertices, scene.static_vertices);
    assert_eq!(set.handles.len(), scene.handles.len());
    for (h, handle) in set.handles.iter().enumerate() {
        assert_eq!(handle.vertices, scene.handles[h].vertices);
        let t = &handle.transform;
        assert_eq!(t.translation, scene.handles[h].translation);
        assert_eq!(t.pivot, scene.handles[h].pivot);
        if let Err(e) = t.check() {
            panic!(
                "handle {h}: {:?} gives no rotation: {e}",
                scene.handles[h].rotation
            );
        }
    }
    let norm = set.clone().normalized();
    assert!(norm.is_normalized());
    assert_eq!(norm.static_vertices, sorted_unique(&set.static_vertices));
    for (a, b) in norm.handles.iter().zip(&set.handles) {
        assert_eq!(a.vertices, sorted_unique(&b.vertices));
        assert_eq!(a.transform, b.transform);
    }
    assert_eq!(norm.clone().normalized(), norm, "idempotent");
    assert_eq!(norm.is_empty(), set.is_empty());
    let top = set
        .static_vertices
        .iter()
        .chain(set.handles.iter().flat_map(|h| &h.vertices))
        .max()
        .map_or(0, |&v| v as usize + 1);
    // Vertex counts around the largest index (each costs a role per vertex, so not past
    // what a mesh could have here).
    for n in [0, 1, 4, top.saturating_sub(1), top] {
        if n > 1 << 16 {
            continue;
        }
        let (a, b) = (check_roles(set, n), check_roles(&norm, n));
        assert_eq!(a.is_ok(), b.is_ok(), "n = {n}: {a:?} vs {b:?}");
        if let Err(e) = a {
            check_message(&e);
        }
    }
    let rest = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    for h in 0..set.handles.len() {
        if let Some(p) = norm.pivot(&rest, h) {
            assert!(p.iter().all(|c| c.is_finite()));
        }
    }
}

fuzz_target!(init: write_seeds_if_asked(seeds), |data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let scene = match Scene::from_json(&text) {
        Ok(s) => s,
        Err(e) => {
            check_message(&e);
            if let ArapError::Scene { line, message, .. } = &e {
                assert!(!message.is_empty());
                assert!(*line <= text.lines().count() + 1, "line {line}");
            }
            return;
        }
    };
    let written = scene.to_json_pretty();
    let back = Scene::from_json(&written)
        .unwrap_or_else(|e| panic!("our own SCENE.json does not parse: {e}\n{written}"));
    assert_eq!(back, as_written(&scene), "{written}");

    let options = scene.solver_options();
    if let Err(e) = options.validate() {
        check_message(&e);
    }
    let constraints = scene.constraints();
    match &constraints {
        Ok(set) => check_constraints(&scene, set),
        Err(e) => check_message(e),
    }
    let valid = constraints
        .as_ref()
        .is_ok_and(|s| s.is_empty() || s.roles(4).is_ok());

    EDITOR.with(|cell| {
        let mut e = cell.borrow_mut();
        assert_eq!(e.vertex_count(), 4);
        let before = (e.session().constraints().clone(), *e.session().options());
        match e.apply_scene(scene.clone(), false) {
            Ok(()) => {
                assert!(valid, "the editor took a scene that does not validate");
                let set = constraints.as_ref().expect("valid").clone().normalized();
                assert_eq!(*e.session().constraints(), set);
                assert_eq!(*e.session().options(), options);
                assert_eq!(e.session().active_handle(), set.handles.len().checked_sub(1));
                // The editor's scene (its Save scene) reads back into the same set.
                let saved = e.scene().to_json_pretty();
                let again = Scene::from_json(&saved)
                    .and_then(|s| s.constraints())
                    .unwrap_or_else(|err| panic!("the editor's scene: {err}\n{saved}"));
                assert_eq!(again.static_vertices, set.static_vertices);
                for (a, b) in again.handles.iter().zip(&set.handles) {
                    assert_eq!(a.vertices, b.vertices);
                    assert_eq!(a.transform.translation, b.transform.translation);
                    assert_eq!(a.transform.pivot, b.transform.pivot);
                    for (ra, rb) in a.transform.rotation.iter().flatten().zip(b.transform.rotation.iter().flatten()) {
                        assert!((ra - rb).abs() < 1e-9, "rotation {ra} vs {rb}");
                    }
                }
            }
            Err(msg) => {
                assert!(!valid, "the editor refused a valid scene: {msg}");
                assert!(msg.starts_with("scene: ") && !msg.contains('\n'), "{msg:?}");
                assert_eq!((e.session().constraints().clone(), *e.session().options()), before);
            }
        }
    });
});
