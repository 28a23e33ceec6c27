//! Files in the editor: export keeps the input vertex order, SCENE.json round-trips, and
//! bad files leave the mesh and the edits as they were, with the error in the UI.

mod common;

use cactus_editor::editor::Level;
use common::{H, with};
use egui_kittest::kittest::Queryable;

fn harness() -> H {
    common::harness(900.0, 600.0, 2)
}

#[test]
fn exported_mesh_reloads_with_the_current_positions_in_input_order() {
    let h = harness();
    with(&h, |e| {
        // Move the shape so that export must write current, not rest, positions.
        let doc = e.doc_mut().unwrap();
        for p in &mut doc.cur_pos {
            p[1] += 0.25;
        }
        doc.positions_changed();
        for format in [
            cactus_mesh::Format::Obj,
            cactus_mesh::Format::Off,
            cactus_mesh::Format::Ply,
        ] {
            let (name, bytes) = e.export_bytes(format).unwrap();
            let loaded = cactus_mesh::load_bytes(&name, &bytes).unwrap();
            let doc = e.doc().unwrap();
            assert_eq!(
                loaded.mesh.triangles, *doc.triangles,
                "{name}: triangle order"
            );
            assert_eq!(loaded.mesh.positions.len(), doc.cur_pos.len());
            for (a, b) in loaded.mesh.positions.iter().zip(&doc.cur_pos) {
                for k in 0..3 {
                    assert!(
                        (a[k] - b[k]).abs() <= 1e-6 * (1.0 + b[k].abs()),
                        "{name}: {a:?} vs {b:?}"
                    );
                }
            }
        }
    });
}

#[test]
fn scene_json_round_trips_through_save_and_load() {
    let h = harness();
    with(&h, |e| {
        let mut scene = e.scene();
        assert!(!scene.handles.is_empty(), "the demo has a default handle");
        scene.handles[0].translation = [0.1, 0.2, -0.3];
        let json = scene.to_json_pretty();
        e.open_bytes("scene.json", json.as_bytes());
        let again = e.scene();
        assert_eq!(again.static_vertices, scene.static_vertices);
        assert_eq!(again.handles[0].vertices, scene.handles[0].vertices);
        assert_eq!(again.handles[0].translation, [0.1, 0.2, -0.3]);
        // Loading a scene is undoable.
        assert!(e.undo());
        assert_eq!(
            e.session().constraints().handles[0].transform.translation,
            [0.0; 3]
        );
        // A scene whose handle sits far off is framed: its gizmo is in view.
        scene.handles[0].translation = [6.0, 4.0, 0.0];
        e.open_bytes("far.json", scene.to_json_pretty().as_bytes());
        let centre = e.active_gizmo_centre().expect("gizmo").as_vec3();
        let on_screen = e.view().screen_from_world(centre).expect("in front");
        assert!(
            e.view().rect.contains(on_screen),
            "{on_screen:?} in {:?}",
            e.view().rect
        );
    });
}

#[test]
fn bad_files_keep_the_mesh_and_edits_and_show_the_error() {
    let h = harness();
    with(&h, |e| {
        let before_mesh = e.doc().unwrap().cur_pos.clone();
        let before_scene = e.scene();
        let errors_before = e
            .messages()
            .iter()
            .filter(|(l, _)| *l == Level::Error)
            .count();

        e.open_bytes("broken.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n");
        e.open_bytes(
            "bad-scene.json",
            br#"{"static": [0], "handles": [{"vertices": [999999999]}]}"#,
        );
        e.open_bytes("typo.json", br#"{"statik": [0]}"#);

        let errors: Vec<&String> = e
            .messages()
            .iter()
            .filter(|(l, _)| *l == Level::Error)
            .map(|(_, m)| m)
            .collect();
        assert_eq!(errors.len(), errors_before + 3, "{errors:?}");
        assert!(
            errors.iter().any(|m| m.starts_with("broken.off:")),
            "{errors:?}"
        );
        assert!(
            errors.iter().any(|m| m.starts_with("bad-scene.json:")),
            "{errors:?}"
        );
        assert!(errors.iter().any(|m| m.contains("statik")), "{errors:?}");
        assert_eq!(e.doc().unwrap().cur_pos, before_mesh);
        assert_eq!(e.scene(), before_scene);
        // The latest error also shows over the view, and fades.
        let now = cactus_editor::session::now_ms();
        let (text, alpha) = e.messages().notification(now).expect("a notification");
        assert_eq!(Some(&text.to_string()), errors.last().copied());
        assert_eq!(alpha, 1.0);
        assert!(
            e.messages()
                .notification(now + cactus_editor::messages::NOTIFICATION_MS)
                .is_none()
        );
        // The lines are grouped under the mesh they concern, in order.
        let groups = e.messages().groups();
        let (mesh, lines) = groups.last().expect("a group");
        assert_eq!(*mesh, e.doc().unwrap().name);
        assert_eq!(lines.last().map(|l| &l.1), errors.last().copied());
    });
}

/// Shared between the test and the editor's platform.
type Shared<T> = std::rc::Rc<std::cell::RefCell<Vec<T>>>;

/// A shell whose dialogs answer from a script: what `poll` returns, and what was saved.
#[derive(Clone, Default)]
struct ScriptedPlatform {
    answers: Shared<cactus_editor::files::PlatformEvent>,
    saved: Shared<(String, Vec<u8>)>,
    opens: Shared<cactus_editor::FileKind>,
}

impl cactus_editor::Platform for ScriptedPlatform {
    fn request_open(&self, kind: cactus_editor::FileKind) {
        self.opens.borrow_mut().push(kind);
    }
    fn save(&self, name: &str, bytes: &[u8]) -> Result<Option<String>, String> {
        self.saved
            .borrow_mut()
            .push((name.to_string(), bytes.to_vec()));
        Ok(None)
    }
    fn poll(&self) -> Vec<cactus_editor::files::PlatformEvent> {
        std::mem::take(&mut *self.answers.borrow_mut())
    }
}

#[test]
fn file_menu_goes_through_the_shells_dialogs_and_their_answers_arrive_later() {
    use cactus_editor::files::PlatformEvent;
    let mut h = harness();
    let platform = ScriptedPlatform::default();
    with(&h, |e| e.set_platform(Box::new(platform.clone())));

    // File → Open mesh… asks the shell; its answer (a picked file) opens a frame later.
    h.get_by_label("File").click();
    h.run_steps(2);
    h.get_by_label("Open mesh…").click();
    h.run_steps(2);
    assert_eq!(*platform.opens.borrow(), [cactus_editor::FileKind::Mesh]);
    let tetra = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    platform.answers.borrow_mut().extend([
        PlatformEvent::Opened {
            name: "tetra.off".into(),
            bytes: tetra.as_bytes().to_vec(),
        },
        PlatformEvent::Message(Level::Info, "Saved /somewhere/x.obj".into()),
    ]);
    h.run_steps(2);
    with(&h, |e| {
        let doc = e.doc().expect("a mesh");
        assert_eq!(doc.name, "tetra.off");
        assert_eq!(doc.vertex_count(), 4);
        assert!(
            e.messages()
                .iter()
                .any(|(_, m)| m == "Saved /somewhere/x.obj"),
            "the dialog's message is shown"
        );
    });

    // Export hands the bytes to the shell's save dialog (no "Saved" until it answers).
    let messages_before = with(&h, |e| e.messages().len());
    with(&h, |e| e.export_mesh(cactus_mesh::Format::Obj)).expect("export");
    let saved = platform.saved.borrow().clone();
    assert_eq!(saved.len(), 1);
    assert_eq!(saved[0].0, "tetra-deformed.obj");
    // Save scene is named after the mesh too.
    with(&h, |e| e.save_scene()).expect("save scene");
    let saved = platform.saved.borrow().clone();
    assert_eq!(saved.len(), 2);
    assert_eq!(saved[1].0, "tetra.scene.json");
    assert!(
        cactus_arap::Scene::from_json(std::str::from_utf8(&saved[1].1).expect("utf-8")).is_ok()
    );
    let reloaded = cactus_mesh::load_bytes(&saved[0].0, &saved[0].1).expect("valid OBJ");
    assert_eq!(reloaded.mesh.positions.len(), 4);
    assert_eq!(with(&h, |e| e.messages().len()), messages_before);
}

#[test]
fn a_big_file_shows_a_loading_notice_for_a_frame_before_it_is_parsed() {
    let mut h = harness();
    let mut text = String::from("OFF\n");
    while text.len() < cactus_editor::files::SHOW_LOADING_BYTES {
        text.push_str("# a comment line that pads the file past the loading-notice size\n");
    }
    text.push_str("4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
    with(&h, |e| e.open_bytes("big.off", text.as_bytes()));
    h.step();
    with(&h, |e| {
        assert_eq!(e.pending_open(), Some("big.off"));
        assert_ne!(e.doc().map(|d| d.name.as_str()), Some("big.off"));
    });
    assert!(
        h.query_by_label_contains("Loading big.off").is_some(),
        "the notice is on screen"
    );
    h.run_steps(3);
    with(&h, |e| {
        assert_eq!(e.pending_open(), None);
        let doc = e.doc().expect("a mesh");
        assert_eq!((doc.name.as_str(), doc.vertex_count()), ("big.off", 4));
    });
    assert!(h.query_by_label_contains("Loading big.off").is_none());
}

#[test]
fn a_file_dragged_over_the_window_shows_a_drop_zone_until_it_leaves() {
    let mut h = harness();
    assert!(h.query_by_label_contains("Drop to open").is_none());
    h.input_mut().hovered_files.push(egui::HoveredFile {
        path: Some("models/dino_14k.off".into()),
        mime: String::new(),
    });
    h.run_steps(2);
    h.get_by_label_contains("Drop to open");
    assert!(
        h.query_by_label_contains("dino_14k.off").is_some(),
        "names the file"
    );
    assert!(
        h.query_by_label_contains("SCENE.json").is_some(),
        "says what can be dropped"
    );
    h.input_mut().hovered_files.clear();
    h.run_steps(2);
    assert!(h.query_by_label_contains("Drop to open").is_none());
}
