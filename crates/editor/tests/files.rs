//! Files in the editor: export keeps the input vertex order, SCENE.json round-trips, and
//! bad files leave the mesh and the edits as they were, with the error in the UI.

use cactus_editor::CactusApp;
use cactus_editor::editor::Level;
use egui_kittest::Harness;

fn harness() -> Harness<'static, CactusApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(900.0, 600.0))
        .wgpu()
        .build_eframe(|cc| CactusApp::new(cc).expect("the editor needs a wgpu adapter"));
    h.run_steps(2);
    h
}

#[test]
fn exported_mesh_reloads_with_the_current_positions_in_input_order() {
    let h = harness();
    h.state().handle().with(|e| {
        // Move the shape so that export must write current, not rest, positions.
        let doc = e.doc.as_mut().unwrap();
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
            let doc = e.doc.as_ref().unwrap();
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
    h.state().handle().with(|e| {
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
            e.session.constraints.handles[0].transform.translation,
            [0.0; 3]
        );
    });
}

#[test]
fn bad_files_keep_the_mesh_and_edits_and_show_the_error() {
    let h = harness();
    h.state().handle().with(|e| {
        let before_mesh = e.doc.as_ref().unwrap().cur_pos.clone();
        let before_scene = e.scene();
        let errors_before = e
            .messages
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
            .messages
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
        assert_eq!(e.doc.as_ref().unwrap().cur_pos, before_mesh);
        assert_eq!(e.scene(), before_scene);
    });
}
