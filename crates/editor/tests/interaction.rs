//! Interactive editing with simulated pointer input (egui_kittest on wgpu / lavapipe):
//! selecting, painting, dragging and rotating the gizmo, and undo.

mod common;

use cactus_editor::gizmo::GizmoKind;
use cactus_editor::selection::Tool;
use common::{
    H, assert_handle_meets_its_targets, clear_scene, click, drag, handle_translation, pos,
    visible_vertex_near_centre, wait_idle, with,
};
use egui_kittest::kittest::Queryable;

fn harness() -> H {
    common::harness(1000.0, 700.0, 3)
}

#[test]
fn click_in_static_mode_selects_the_vertex_under_the_cursor() {
    let mut h = harness();
    clear_scene(&mut h);
    with(&h, |e| e.set_tool(Tool::Static));
    let (v, at) = visible_vertex_near_centre(&h);
    click(&mut h, at);
    let statics = with(&h, |e| e.session().constraints().static_vertices.clone());
    assert_eq!(
        statics,
        vec![v],
        "clicking at vertex {v} selects exactly it"
    );
}

#[test]
fn brush_stroke_selects_a_connected_patch() {
    let mut h = harness();
    clear_scene(&mut h);
    with(&h, |e| {
        e.set_tool(Tool::Static);
        e.set_brush_radius_frac(0.05);
    });
    let (_, at) = visible_vertex_near_centre(&h);
    drag(&mut h, at, at + egui::vec2(25.0, 0.0), 5);
    h.run_steps(2);
    let (statics, connected) = with(&h, |e| {
        let doc = e.doc().unwrap();
        let s = e.session().constraints().static_vertices.clone();
        // Connectedness: flood fill inside the selection from its first vertex.
        let set: std::collections::HashSet<u32> = s.iter().copied().collect();
        let mut seen = std::collections::HashSet::new();
        let mut stack = vec![s[0]];
        while let Some(v) = stack.pop() {
            if !seen.insert(v) {
                continue;
            }
            for t in doc.triangles.iter() {
                if t.contains(&v) {
                    for &w in t {
                        if set.contains(&w) && !seen.contains(&w) {
                            stack.push(w);
                        }
                    }
                }
            }
        }
        (s.clone(), seen.len() == s.len())
    });
    assert!(
        statics.len() > 5,
        "the brush painted {} vertices",
        statics.len()
    );
    assert!(connected, "the painted patch is connected through the mesh");
}

/// Sets up the bar demo with its default anchors and handle, and waits for convergence.
fn bar_with_handle() -> H {
    let mut h = harness();
    with(&h, |e| {
        e.load_demo("bar").unwrap();
        // Look at the handle, as a user would, so the whole gizmo is in view.
        let doc = e.doc().unwrap();
        let p = e.session().pivot_rest(doc, 0).unwrap();
        e.view_mut().camera.pivot_world = glam::Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
    });
    common::wait_converged(&mut h, 200);
    h.run_steps(2);
    h
}

#[test]
fn dragging_the_x_arrow_moves_the_handle_along_x_and_deforms_the_mesh() {
    let mut h = bar_with_handle();
    let before_pos = with(&h, |e| e.doc().unwrap().cur_pos.clone());
    let points = with(&h, |e| e.gizmo_points()).expect("the active handle has a gizmo");
    let tip = pos(points.translate[0]);
    let origin_screen = with(&h, |e| {
        let t = e.session().constraints().handles[0].transform;
        let doc = e.doc().unwrap();
        let p = e.session().pivot_rest(doc, 0).unwrap();
        let w = glam::Vec3::new(
            (p[0] + t.translation[0]) as f32,
            (p[1] + t.translation[1]) as f32,
            (p[2] + t.translation[2]) as f32,
        );
        e.view().screen_from_world(w).unwrap()
    });
    let edits_before = with(&h, |e| {
        e.session().history().current().map_or(0, |ep| ep.number)
    });
    let along = (tip - origin_screen).normalized();
    drag(&mut h, tip, tip + along * 60.0, 12);
    let t = handle_translation(&h);
    assert!(t[0].abs() > 1e-3, "handle moved along x: {t:?}");
    assert!(
        t[1].abs() < 1e-9 && t[2].abs() < 1e-9,
        "only along x: {t:?}"
    );

    // Let the solve finish, then check the result.
    for _ in 0..300 {
        h.step();
        if with(&h, |e| e.session().status().converged) {
            break;
        }
    }
    with(&h, |e| {
        assert_handle_meets_its_targets(e);
        let doc = e.doc().unwrap();
        let handle = &e.session().constraints().handles[0];
        // Free vertices moved.
        let moved = doc
            .cur_pos
            .iter()
            .zip(&before_pos)
            .filter(|(a, b)| (a[0] - b[0]).abs() > 1e-6)
            .count();
        assert!(moved > handle.vertices.len(), "{moved} vertices moved");
        // The whole drag is one edit of the plot, with its drag span; once the drag
        // ended, the energy never increases.
        let ep = e.session().history().current().expect("an edit");
        assert_eq!(ep.number, edits_before + 1, "one edit for the drag");
        let [_, drag_end] = ep.drag.expect("the drag's span");
        assert!(ep.settled && !ep.capped, "the edit converged");
        for w in ep.energy[(drag_end + 1).min(ep.energy.len())..].windows(2) {
            assert!(
                w[1] <= w[0] * (1.0 + 1e-9) + 1e-12,
                "energy rose: {} -> {}",
                w[0],
                w[1]
            );
        }
        // The solver restarted at every move of the drag: its count since the last move
        // is below the edit's, which the plot shows.
        assert!(e.session().status().iterations < ep.iterations());
    });
    // The status bar counts the edit's iterations, as the plot does.
    h.run_steps(1);
    let edit_iterations = with(&h, |e| {
        e.session().history().current().unwrap().iterations()
    });
    assert!(
        h.query_by_label(&format!("iterations: {edit_iterations}"))
            .is_some(),
        "the status bar shows the plot's {edit_iterations} iterations"
    );
}

/// A demo in a standard view, framed on the whole mesh, so that the handle is off the
/// view's centre and the arrow of the axis facing the camera is drawn and pickable.
fn demo_in_view(demo: &str, view: cactus_render::camera::StandardView) -> H {
    let mut h = harness();
    with(&h, |e| {
        e.load_demo(demo).unwrap();
        e.view_mut().camera.set_standard_view(view);
    });
    h.run_steps(3);
    h
}

fn gizmo_centre_world(e: &cactus_editor::Editor) -> glam::DVec3 {
    let doc = e.doc().unwrap();
    let t = e.session().constraints().handles[0].transform;
    glam::DVec3::from_array(e.session().pivot_rest(doc, 0).unwrap())
        + glam::DVec3::from_array(t.translation)
}

#[test]
fn a_view_plane_drag_follows_the_cursor_with_no_depth_change() {
    use cactus_render::camera::StandardView;
    for (demo, view) in [("cactus", StandardView::Top), ("bar", StandardView::Front)] {
        view_plane_drag(demo, view);
    }
}

fn view_plane_drag(demo: &str, view: cactus_render::camera::StandardView) {
    let mut h = demo_in_view(demo, view);
    let (centre, before) = with(&h, |e| {
        let p = e.gizmo_points().expect("the active handle has a gizmo");
        (pos(p.center), gizmo_centre_world(e))
    });
    // The handle is well off the view's centre: its y arrow is drawn and pickable.
    let view_centre = with(&h, |e| e.view().rect.center());
    assert!(
        (centre - view_centre).length() > 100.0,
        "{demo} {view:?}: the handle is off centre: {centre:?} vs {view_centre:?}"
    );
    // The centre circle wins over the arrow drawn as a stub over it.
    assert_eq!(
        with(&h, |e| e.gizmo().pick(centre)),
        Some(transform_gizmo_egui::GizmoMode::TranslateView),
        "{demo} {view:?}"
    );
    let delta = egui::vec2(80.0, -50.0);
    drag(&mut h, centre, centre + delta, 10);
    h.run_steps(2);
    let (after_screen, after, depth_axis) = with(&h, |e| {
        let w = gizmo_centre_world(e);
        let s = e
            .view()
            .screen_from_world(w.as_vec3())
            .expect("the handle is in view");
        let back = e
            .view()
            .camera
            .world_from_view()
            .z_axis
            .truncate()
            .as_dvec3();
        (s, w, back)
    });
    let moved = after - before;
    assert!(
        moved.dot(depth_axis).abs() < 1e-9 * moved.length().max(1.0),
        "{demo} {view:?}: a view-plane drag does not move along the view direction: {moved:?}"
    );
    let on_screen = after_screen - centre;
    assert!(
        (on_screen - delta).length() < 1.5,
        "{demo} {view:?}: the handle follows the cursor: moved {on_screen:?} on screen for a drag of {delta:?}"
    );
}

#[test]
fn dragging_a_ring_rotates_the_handle() {
    let mut h = bar_with_handle();
    with(&h, |e| e.set_gizmo_kind(GizmoKind::Rotate));
    h.run_steps(3);
    let points = with(&h, |e| e.gizmo_points()).expect("gizmo");
    // Drag along the ring tangent: the ring point, moved perpendicular to its radius.
    let centre = with(&h, |e| {
        let doc = e.doc().unwrap();
        let p = e.session().pivot_rest(doc, 0).unwrap();
        e.view()
            .screen_from_world(glam::Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32))
            .unwrap()
    });
    let ring = pos(points.rotate[2]);
    assert!(
        with(&h, |e| e.gizmo().hit(ring)),
        "the ring point grabs the ring"
    );
    let radial = (ring - centre).normalized();
    let tangent = egui::vec2(-radial.y, radial.x);
    drag(&mut h, ring, ring + tangent * 40.0, 10);
    let r = with(&h, |e| {
        e.session().constraints().handles[0].transform.rotation
    });
    let off_identity: f64 = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| (r[i][j] - if i == j { 1.0 } else { 0.0 }).abs())
        .sum();
    assert!(off_identity > 1e-3, "the handle rotated: {r:?}");
}

#[test]
fn undo_restores_the_exact_previous_scene() {
    let mut h = harness();
    clear_scene(&mut h);
    with(&h, |e| e.set_tool(Tool::Static));
    let before = with(&h, |e| e.scene());
    let (_, at) = visible_vertex_near_centre(&h);
    click(&mut h, at);
    let after = with(&h, |e| e.scene());
    assert_ne!(before, after);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(with(&h, |e| e.scene()), before);
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.run_steps(2);
    assert_eq!(with(&h, |e| e.scene()), after);
}

#[test]
fn escape_during_a_gizmo_drag_restores_the_pose_from_before() {
    let mut h = bar_with_handle();
    let before = handle_translation(&h);
    let undo_before = with(&h, |e| e.undo_stack().undo_len());
    let shape_before = with(&h, |e| e.doc().unwrap().cur_pos.clone());
    let tip = pos(with(&h, |e| e.gizmo_points()).expect("gizmo").translate[0]);
    h.hover_at(tip);
    h.step();
    h.step();
    h.drag_at(tip);
    h.step();
    for i in 1..=6 {
        h.hover_at(tip + egui::vec2(8.0 * i as f32, 0.0));
        h.step();
    }
    assert_ne!(handle_translation(&h), before, "the drag moved the handle");
    h.key_press(egui::Key::Escape);
    h.step();
    // Moving on after Esc does nothing; the release ends the cancelled drag.
    h.hover_at(tip + egui::vec2(80.0, 0.0));
    h.step();
    h.drop_at(tip + egui::vec2(80.0, 0.0));
    h.run_steps(3);
    assert_eq!(handle_translation(&h), before);
    assert_eq!(with(&h, |e| e.undo_stack().undo_len()), undo_before);
    // The shape is the one from before the drag, bit for bit (not a re-solve from the
    // dragged shape).
    h.run_steps(10);
    let shape = with(&h, |e| e.doc().unwrap().cur_pos.clone());
    assert_eq!(shape, shape_before);
}

#[test]
fn arrow_keys_move_the_active_handle_in_the_view_plane() {
    let mut h = bar_with_handle();
    let before = handle_translation(&h);
    // The step is 1 % of the mesh diagonal at the time of the key press.
    let (right, step) = with(&h, |e| {
        let r = e.view().camera.world_from_view().x_axis.truncate();
        (r, e.mesh_diagonal() * 0.01)
    });
    h.key_press(egui::Key::ArrowRight);
    h.run_steps(2);
    let after = handle_translation(&h);
    let moved = [
        after[0] - before[0],
        after[1] - before[1],
        after[2] - before[2],
    ];
    let len = (moved[0] * moved[0] + moved[1] * moved[1] + moved[2] * moved[2]).sqrt();
    assert!(
        (len - step).abs() < 1e-9 * step.max(1.0),
        "moved {len}, step {step}"
    );
    let along =
        (moved[0] * right.x as f64 + moved[1] * right.y as f64 + moved[2] * right.z as f64) / len;
    assert!(
        along > 0.999,
        "moved along the camera's right axis ({along})"
    );
    // One undo step per key press.
    assert!(with(&h, |e| e.undo()));
    assert_eq!(handle_translation(&h), before);
}

#[test]
fn a_worker_thread_solves_to_the_same_shape_as_the_inline_solver() {
    let run = |threaded: bool| {
        let mut h = harness();
        if threaded {
            let engine =
                cactus_editor::thread_engine::ThreadEngine::spawn(|| {}).expect("a solver thread");
            with(&h, |e| e.set_engine(Box::new(engine)));
        }
        with(&h, |e| e.load_demo("bar").unwrap());
        wait_idle(&mut h);
        with(&h, |e| {
            let mut t = e.session().constraints().handles[0].transform;
            t.translation = [0.2, 0.1, -0.05];
            t.rotation =
                cactus_arap::RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 20.0)
                    .unwrap();
            e.move_handle(0, t);
        });
        wait_idle(&mut h);
        with(&h, |e| {
            let expected = if threaded { "worker thread" } else { "inline" };
            assert_eq!(e.session().engine_name(), expected);
            let edit = e.session().history().current().expect("an edit");
            assert!(edit.energy.len() > 2, "iterations ran");
            (e.doc().unwrap().cur_pos.clone(), edit.energy.clone())
        })
    };
    let (inline_pos, inline_energy) = run(false);
    let (thread_pos, thread_energy) = run(true);
    assert_eq!(thread_energy, inline_energy, "the same iterations");
    assert_eq!(thread_pos, inline_pos, "bitwise the same shape");
}

/// An engine whose worker has died: every poll reports the engine failure.
struct DeadEngine;

impl cactus_editor::engine::SolveEngine for DeadEngine {
    fn send(&mut self, _command: cactus_live::Command) {}
    fn poll(&mut self, _budget_ms: Option<f64>) -> Vec<cactus_live::Event> {
        vec![cactus_live::Event::Failed {
            epoch: cactus_live::ENGINE_FAILED,
            message: "the solver worker stopped (test)".into(),
        }]
    }
    fn is_inline(&self) -> bool {
        false
    }
    fn name(&self) -> &'static str {
        "dead worker"
    }
}

#[test]
fn a_dead_worker_falls_back_to_solving_on_the_ui_thread() {
    let mut h = harness();
    with(&h, |e| e.set_engine(Box::new(DeadEngine)));
    with(&h, |e| {
        e.load_demo("bar").unwrap();
        {
            let mut t = e.session().constraints().handles[0].transform;
            t.translation = [0.1, 0.2, 0.0];
            e.move_handle(0, t);
        }
    });
    wait_idle(&mut h);
    with(&h, |e| {
        assert_eq!(e.session().engine_name(), "inline");
        assert!(
            e.messages()
                .iter()
                .any(|(_, m)| m.contains("the dead worker failed")),
            "the fallback is announced: {:?}",
            e.messages()
        );
        assert!(
            e.session().status().total_iterations > 0,
            "the inline solver ran"
        );
        assert_handle_meets_its_targets(e);
    });
}

#[test]
fn a_failed_setup_idles_with_a_message_and_recovers_when_the_handle_moves() {
    let mut h = harness();
    with(&h, |e| {
        e.load_demo("bar").unwrap();
        {
            let mut t = e.session().constraints().handles[0].transform;
            t.translation = [f64::NAN, 0.0, 0.0];
            e.move_handle(0, t);
        }
    });
    wait_idle(&mut h);
    with(&h, |e| {
        let message = e.session().status().message.clone().unwrap_or_default();
        assert!(message.starts_with("solver:"), "{message}");
        assert!(e.session().status().failed && !e.session().status().converged);
        assert_eq!(e.session().status().word(), "failed");
        assert!(
            e.doc()
                .unwrap()
                .cur_pos
                .iter()
                .flatten()
                .all(|c| c.is_finite()),
            "no NaN reaches the shape"
        );
    });
    // Idle means idle: no more frames are asked for.
    h.run_steps(3);
    assert!(!with(&h, |e| e.session().busy()));

    with(&h, |e| {
        let mut t = e.session().constraints().handles[0].transform;
        t.translation = [0.0, 0.3, 0.0];
        e.move_handle(0, t);
    });
    wait_idle(&mut h);
    with(&h, |e| {
        assert!(e.session().status().iterations > 0, "the solve ran again");
        assert!(
            e.session().status().converged,
            "the rule held after the recovery"
        );
        assert_handle_meets_its_targets(e);
    });
}

#[test]
fn the_energy_menu_offers_smooth_rotations_with_a_smoothness_slider() {
    let mut h = harness();
    with(&h, |e| e.load_demo("bar").unwrap());
    h.run_steps(3);
    assert!(
        h.query_by_label("Smoothness").is_none(),
        "no slider for spokes"
    );
    h.get_by_value("spokes").click();
    h.run_steps(2);
    h.get_by_label("smooth-rotations").click();
    h.run_steps(3);
    assert!(
        h.query_by_label("Smoothness").is_some(),
        "the slider appears"
    );
    let options = with(&h, |e| *e.session().options());
    assert_eq!(options.energy, cactus_arap::EnergyKind::SmoothRotations);
    assert_eq!(options.smoothness, cactus_arap::DEFAULT_SMOOTHNESS);
    // The blob demo's default scene uses it; the bar's does not.
    with(&h, |e| e.load_demo("blob").unwrap());
    h.run_steps(2);
    let energy = with(&h, |e| e.session().options().energy);
    assert_eq!(energy, cactus_arap::EnergyKind::SmoothRotations);
    with(&h, |e| e.load_demo("bar").unwrap());
    h.run_steps(2);
    let energy = with(&h, |e| e.session().options().energy);
    assert_eq!(energy, cactus_arap::EnergyKind::Spokes);
}

#[test]
fn a_scene_with_unsorted_repeated_lists_is_stored_normalised_with_the_solvers_pivot() {
    let h = harness();
    with(&h, |e| {
        e.load_demo("bar").unwrap();
        let mut scene = e.scene();
        let mut handle = scene.handles[0].vertices.clone();
        handle.reverse();
        handle.extend_from_slice(&[handle[0], handle[1], handle[0]]);
        let mut anchors = scene.static_vertices.clone();
        anchors.reverse();
        anchors.push(anchors[0]);
        scene.handles[0].vertices = handle.clone();
        scene.handles[0].pivot = None;
        scene.static_vertices = anchors;
        e.apply_scene(scene, false).unwrap();
        let stored = e.scene();
        let sorted = |v: &[u32]| v.windows(2).all(|w| w[0] < w[1]);
        assert!(
            sorted(&stored.static_vertices),
            "{:?}",
            stored.static_vertices
        );
        assert!(sorted(&stored.handles[0].vertices));
        let mut unique = handle;
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(stored.handles[0].vertices, unique);
        // The gizmo's pivot is the solver's: the centroid of the distinct vertices.
        let doc = e.doc().expect("document");
        let pivot = e.session().pivot_rest(doc, 0).expect("pivot");
        let solver = cactus_arap::handle_centroid(&doc.rest_pos, &unique).expect("centroid");
        assert_eq!(pivot.map(f64::to_bits), solver.map(f64::to_bits));
    });
}

#[test]
fn apply_as_rest_asks_first_when_it_would_clear_the_undo_history() {
    let mut h = harness();
    with(&h, |e| {
        e.load_demo("bar").unwrap();
        let mut scene = e.scene();
        scene.handles[0].translation = [0.0, 0.3, 0.0];
        // Undoable: one undo step.
        e.apply_scene(scene, true).unwrap();
    });
    h.run_steps(20);
    let rest_before = with(&h, |e| e.doc().expect("doc").rest_pos.clone());
    h.get_by_label("Apply as rest").click();
    h.run_steps(3);
    assert!(
        h.query_by_label("Apply as rest?").is_some(),
        "a confirmation opens"
    );
    h.get_by_label("Cancel").click();
    h.run_steps(3);
    assert!(h.query_by_label("Apply as rest?").is_none());
    let rest = with(&h, |e| e.doc().expect("doc").rest_pos.clone());
    assert!(rest == rest_before, "cancel keeps the rest shape");

    h.get_by_label("Apply as rest").click();
    h.run_steps(3);
    h.get_by_label("Apply").click();
    h.run_steps(3);
    let (rest, moved) = with(&h, |e| {
        let doc = e.doc().expect("doc");
        (doc.rest_pos.clone(), doc.cur_pos.clone())
    });
    assert!(rest != rest_before, "applied");
    let off = rest
        .iter()
        .zip(&moved)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0, f64::max);
    assert!(
        off < 1e-9,
        "the shown shape is the new rest shape ({off} off)"
    );
    assert_eq!(with(&h, |e| e.undo_stack().undo_len()), 0);
    // Now there is no history to lose: the next one applies at once.
    h.get_by_label("Apply as rest").click();
    h.run_steps(3);
    assert!(h.query_by_label("Apply as rest?").is_none());
}

#[test]
fn a_paint_stroke_may_start_off_the_mesh_and_the_middle_button_orbits_in_paint_modes() {
    let mut h = harness();
    clear_scene(&mut h);
    with(&h, |e| e.set_tool(Tool::Static));
    h.run_steps(2);
    let (_, on_mesh) = visible_vertex_near_centre(&h);
    let corner = with(&h, |e| e.view().rect.min) + egui::vec2(12.0, 12.0);
    let off_mesh = with(&h, |e| {
        let ray = e.view().ray_at(corner);
        e.doc_mut().expect("doc").raycast(&ray).is_none()
    });
    assert!(off_mesh, "the corner of the view is off the mesh");
    let yaw = with(&h, |e| e.view().camera.yaw);
    // A click off the mesh selects nothing and keeps the history.
    click(&mut h, corner);
    let (anchors, undo) = with(&h, |e| {
        (
            e.session().constraints().static_vertices.len(),
            e.undo_stack().undo_len(),
        )
    });
    assert_eq!((anchors, undo), (0, 0));
    // A stroke from off the mesh onto it paints (and does not orbit).
    drag(&mut h, corner, on_mesh, 12);
    h.run_steps(2);
    let (anchors, undo, yaw_after) = with(&h, |e| {
        (
            e.session().constraints().static_vertices.len(),
            e.undo_stack().undo_len(),
            e.view().camera.yaw,
        )
    });
    assert!(anchors > 0, "the stroke painted once it reached the mesh");
    assert_eq!(undo, 1, "one undo step for the stroke");
    assert_eq!(yaw_after, yaw, "a paint stroke does not orbit");
    // The middle button orbits in a paint mode.
    let modifiers = egui::Modifiers::NONE;
    let button = egui::PointerButton::Middle;
    h.event(egui::Event::PointerMoved(on_mesh));
    h.event(egui::Event::PointerButton {
        pos: on_mesh,
        button,
        pressed: true,
        modifiers,
    });
    h.step();
    for i in 1..=8 {
        h.event(egui::Event::PointerMoved(
            on_mesh + egui::vec2(10.0 * i as f32, 0.0),
        ));
        h.step();
    }
    let end = on_mesh + egui::vec2(80.0, 0.0);
    h.event(egui::Event::PointerButton {
        pos: end,
        button,
        pressed: false,
        modifiers,
    });
    h.run_steps(2);
    let (orbited, anchors_after) = with(&h, |e| {
        (
            e.view().camera.yaw,
            e.session().constraints().static_vertices.len(),
        )
    });
    assert!(
        (orbited - yaw).abs() > 0.1,
        "middle drag orbited: {yaw} -> {orbited}"
    );
    assert_eq!(anchors_after, anchors, "and painted nothing");
}

#[test]
fn typing_in_the_handle_transform_fields_moves_and_turns_the_handle_one_step_each() {
    let mut h = bar_with_handle();
    let undo_before = with(&h, |e| e.undo_stack().undo_len());
    // The Move row's X field comes first, then the Rotate row's.
    h.get_all_by_label("X")
        .next()
        .expect("Move X field")
        .click();
    h.run_steps(2);
    h.get_all_by_label("X")
        .next()
        .expect("Move X field")
        .type_text("0.25");
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
    assert_eq!(handle_translation(&h), [0.25, 0.0, 0.0]);
    assert_eq!(with(&h, |e| e.undo_stack().undo_len()), undo_before + 1);

    h.get_all_by_label("Z")
        .nth(1)
        .expect("Rotate Z field")
        .click();
    h.run_steps(2);
    h.get_all_by_label("Z")
        .nth(1)
        .expect("Rotate Z field")
        .type_text("30");
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
    let rotation = with(&h, |e| {
        e.session().constraints().handles[0].transform.rotation
    });
    let expected =
        cactus_arap::RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 30.0).unwrap();
    for (a, b) in rotation.iter().flatten().zip(expected.iter().flatten()) {
        assert!((a - b).abs() < 1e-12, "{rotation:?}");
    }
    assert_eq!(handle_translation(&h), [0.25, 0.0, 0.0], "the move stays");
    assert_eq!(with(&h, |e| e.undo_stack().undo_len()), undo_before + 2);
    // The solver follows the typed pose.
    wait_idle(&mut h);
    with(&h, |e| assert_handle_meets_its_targets(e));
    // Undo takes the rotation back, then the move.
    assert!(with(&h, |e| e.undo()));
    assert_eq!(handle_translation(&h), [0.25, 0.0, 0.0]);
    assert!(with(&h, |e| e.undo()));
    assert_eq!(handle_translation(&h), [0.0, 0.0, 0.0]);
}

#[test]
fn snapping_steps_are_round_model_units_near_two_percent_of_the_mesh() {
    let h = bar_with_handle();
    with(&h, |e| {
        let step = e.gizmo().snapping.distance;
        let frac = step / e.mesh_diagonal();
        assert!(
            (0.01..=0.05).contains(&frac),
            "step {step} is {frac} of the size"
        );
        assert_eq!(step, cactus_editor::transform_panel::nice_step(step));
    });
}

#[test]
fn every_demo_offers_a_suggested_move_that_settles_without_flips() {
    let mut h = harness();
    for name in cactus_mesh::demo::names() {
        with(&h, |e| e.load_demo(name).expect("demo"));
        wait_idle(&mut h);
        let undo_before = with(&h, |e| e.undo_stack().undo_len());
        h.get_by_label("Try the suggested move").click();
        h.run_steps(2);
        wait_idle(&mut h);
        with(&h, |e| {
            let m = e.suggested_move().expect("a demo's move");
            assert_eq!(
                e.undo_stack().undo_len(),
                undo_before + 1,
                "{name}: one undo step"
            );
            let t = e.session().constraints().handles[0].transform;
            assert_eq!(t.translation, m.translation, "{name}");
            assert_eq!(e.session().status().word(), "converged", "{name}");
            assert_eq!(e.flipped_triangles(), Some(0), "{name}: flipped triangles");
            let rms = e.session().status().rms_edge_error;
            assert!(rms < m.max_rms_edge_error, "{name}: RMS edge error {rms}");
            assert!(rms > 1e-3, "{name}: the move deformed the mesh ({rms})");
            assert!(
                e.messages().iter().any(|(_, l)| l.starts_with("Try: ")),
                "{name}: the move is announced"
            );
        });
    }
    // A loaded file is no demo: no move offered.
    with(&h, |e| {
        e.open_bytes("t.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
        assert!(e.suggested_move().is_none());
        assert!(e.try_suggested_move().is_none());
    });
}

#[test]
fn a_click_on_a_dialog_over_the_view_does_not_reach_the_tools_under_it() {
    // Found by the monkey test: the view's tools read the raw pointer, so the Cancel of
    // the Apply-as-rest dialog, drawn over the view, also started a box selection there
    // (or a stroke) and changed the anchors.
    // Wide enough that the dialog, in the middle of the window, is over the view.
    let mut h = common::harness(1600.0, 800.0, 3);
    with(&h, |e| {
        e.load_demo("bar").expect("bar");
        e.set_tool(Tool::Static);
    });
    h.run_steps(3);
    // An undo step: Apply as rest asks first.
    h.key_press(egui::Key::ArrowRight);
    h.run_steps(2);
    h.get_by_label("Box select").click();
    h.run_steps(2);
    let before = with(&h, |e| e.session().constraints().clone());
    h.get_by_label("Apply as rest").click();
    h.run_steps(3);
    let at = h.get_by_label("Cancel").rect().center();
    assert!(
        with(&h, |e| e.view().rect.contains(at)),
        "the dialog's button at {at:?} is over the view {:?}",
        with(&h, |e| e.view().rect)
    );
    h.get_by_label("Cancel").click();
    h.run_steps(3);
    assert!(h.query_by_label("Apply as rest?").is_none(), "cancelled");
    assert_eq!(with(&h, |e| e.session().constraints().clone()), before);
    assert!(!with(&h, |e| e.session().hold()), "no stroke is open");
}

/// The vertex colours follow the vertex lists and the active handle, not the handles'
/// transforms: a drag's frames do not recolour the mesh (they did, with a clone of the
/// whole constraint set per frame), a painted anchor does.
#[test]
fn colours_are_remade_for_selection_edits_not_for_handle_moves() {
    let mut h = harness();
    wait_idle(&mut h);
    let version = |h: &H| with(h, |e| e.doc().expect("mesh").colors_version());
    let before = version(&h);
    for step in 1..=5 {
        with(&h, |e| {
            let mut t = e.session().constraints().handles[0].transform;
            t.translation = [0.02 * step as f64, 0.0, 0.0];
            assert!(e.move_handle(0, t));
        });
        h.run_steps(1);
    }
    assert_eq!(version(&h), before, "moving the handle recoloured the mesh");
    let free = with(&h, |e| {
        let c = e.session().constraints();
        let n = e.doc().expect("mesh").vertex_count() as u32;
        (0..n)
            .find(|v| {
                c.static_vertices.binary_search(v).is_err()
                    && c.handles
                        .iter()
                        .all(|hd| hd.vertices.binary_search(v).is_err())
            })
            .expect("a free vertex")
    });
    with(&h, |e| {
        assert!(e.select_with(
            Tool::Static,
            cactus_editor::selection::SelectOp::Add,
            &[free]
        ))
    });
    h.run_steps(1);
    assert!(
        version(&h) > before,
        "a new anchor left the colours as they were"
    );
}

/// A script that sets a scene and asks at once is not told that the old shape converged
/// for it: the change goes to the solver with the next frame.
#[test]
fn solver_state_right_after_a_scene_change_is_not_converged() {
    let mut h = harness();
    with(&h, |e| e.load_demo("bar").unwrap());
    h.run_steps(30);
    let state = with(&h, |e| e.solver_state_json());
    assert_eq!(state["converged"], true, "{state}");
    assert_eq!(
        state["gradientNorm"], 0.0,
        "at rest, at the energy floor: {state}"
    );
    with(&h, |e| {
        let mut scene = e.scene();
        scene.handles[0].translation = [0.0, 0.3, 0.0];
        e.apply_scene(scene, false).unwrap();
        let state = e.solver_state_json();
        assert_eq!(state["converged"], false, "{state}");
        assert_eq!(state["status"], "solving", "{state}");
    });
    for _ in 0..200 {
        h.run_steps(5);
        if with(&h, |e| e.solver_state_json()["converged"] == true) {
            break;
        }
    }
    let state = with(&h, |e| e.solver_state_json());
    assert_eq!(state["converged"], true, "{state}");
    let g = state["gradientNorm"].as_f64().expect("a number");
    assert!(g > 0.0 && g <= 1e-3, "{state}");
}
