//! The camera as a user drives it (egui_kittest on wgpu / lavapipe): framing that keeps
//! the gizmo on screen, Frame handle, the orbit rate, the standard views and their keys,
//! and the canonical view a new mesh opens in.

mod common;

use cactus_editor::gizmo::GizmoKind;
use cactus_editor::selection::Tool;
use cactus_render::camera::{CANONICAL_PITCH, CANONICAL_YAW, StandardView};
use common::{H, with};
use egui::{Key, Modifiers};
use egui_kittest::kittest::Queryable;
use glam::Vec3;

fn harness() -> H {
    common::harness(1000.0, 700.0, 3)
}

/// Every gizmo part (centre, arrow tips, ring points) and the whole gizmo disc (its outer
/// ring) lie inside the view with `margin` points to spare.
fn assert_gizmo_in_view(h: &H, what: &str, margin: f32) {
    with(h, |e| {
        let rect = e.view().rect;
        let inner = rect.shrink(margin);
        let points = e
            .gizmo_points()
            .unwrap_or_else(|| panic!("{what}: the active handle has a gizmo"));
        for p in std::iter::once(points.center)
            .chain(points.translate)
            .chain(points.rotate)
        {
            assert!(
                inner.contains(egui::pos2(p[0], p[1])),
                "{what}: gizmo point {p:?} outside {inner:?}"
            );
        }
        let c = egui::pos2(points.center[0], points.center[1]);
        let r = e.gizmo().screen_radius();
        assert!(
            inner.shrink(r).contains(c),
            "{what}: the gizmo (radius {r}) around {c:?} leaves {inner:?}"
        );
    });
}

/// Every vertex of the current shape projects inside the view.
fn assert_mesh_in_view(h: &H, what: &str) {
    with(h, |e| {
        let rect = e.view().rect;
        let doc = e.doc().unwrap();
        for (i, p) in doc.cur_pos_f32().iter().enumerate().step_by(3) {
            let s = e
                .view()
                .screen_from_world(Vec3::from_array(*p))
                .unwrap_or_else(|| panic!("{what}: vertex {i} behind the eye"));
            assert!(
                rect.contains(s),
                "{what}: vertex {i} at {s:?} outside {rect:?}"
            );
        }
    });
}

fn forward(h: &H) -> Vec3 {
    with(h, |e| -e.view().camera.world_from_view().z_axis.truncate())
}

#[test]
fn every_demo_opens_and_frames_with_the_whole_gizmo_in_view() {
    let mut h = harness();
    // The start-up demo, framed on the first frames.
    assert_gizmo_in_view(&h, "start-up", 8.0);
    assert_mesh_in_view(&h, "start-up");
    for demo in cactus_mesh::demo::names() {
        for kind in [GizmoKind::Translate, GizmoKind::Rotate] {
            with(&h, |e| {
                e.set_gizmo_kind(kind);
                e.load_demo(demo).unwrap();
            });
            h.run_steps(2);
            assert_gizmo_in_view(&h, &format!("{demo} {kind:?} on load"), 8.0);
            assert_mesh_in_view(&h, &format!("{demo} on load"));
            // Look from somewhere else, move the pivot off, zoom in; then F.
            with(&h, |e| {
                e.view_mut().camera.orbit(2.0, -0.9);
                e.view_mut().camera.pivot_world += Vec3::new(0.3, -0.2, 0.1);
                e.view_mut().camera.distance *= 0.3;
            });
            h.key_press(Key::F);
            h.run_steps(2);
            assert_gizmo_in_view(&h, &format!("{demo} {kind:?} after F"), 8.0);
            assert_mesh_in_view(&h, &format!("{demo} after F"));
        }
    }
}

#[test]
fn frame_handle_brings_a_far_moved_gizmo_back_into_view() {
    let mut h = harness();
    with(&h, |e| {
        e.load_demo("bar").unwrap();
        // A large edit: the handle five mesh diagonals away, behind the camera's side.
        let d = e.mesh_diagonal() * 5.0;
        {
            let mut t = e.session().constraints().handles[0].transform;
            t.translation = [d, -d, d];
            e.move_handle(0, t);
        }
    });
    h.run_steps(2);
    let off = with(&h, |e| {
        e.gizmo_points()
            .is_none_or(|p| !e.view().rect.contains(egui::pos2(p.center[0], p.center[1])))
    });
    assert!(off, "the edit took the gizmo out of view");
    h.key_press(Key::Period);
    h.run_steps(2);
    assert_gizmo_in_view(&h, "after Frame handle (.)", 8.0);
    // The menu entry does the same.
    with(&h, |e| {
        e.view_mut().camera.pivot_world = Vec3::splat(-50.0);
    });
    h.run_steps(1);
    h.get_by_label("View").click();
    h.run_steps(2);
    h.get_by_label("Frame handle (.)").click();
    h.run_steps(2);
    assert_gizmo_in_view(&h, "after View ▸ Frame handle", 8.0);
}

#[test]
fn a_100_point_orbit_drag_turns_the_camera_by_40_degrees() {
    let mut h = harness();
    with(&h, |e| e.set_tool(Tool::Navigate));
    let (rect, yaw0, pitch0) = with(&h, |e| {
        (e.view().rect, e.view().camera.yaw, e.view().camera.pitch)
    });
    // Empty space near the view's top-left corner (the mesh and gizmo are centred).
    let from = rect.min + egui::vec2(40.0, 40.0);
    for (delta, horizontal) in [
        (egui::vec2(100.0, 0.0), true),
        (egui::vec2(0.0, 100.0), false),
    ] {
        let (yaw_before, pitch_before) = with(&h, |e| (e.view().camera.yaw, e.view().camera.pitch));
        common::drag(&mut h, from, from + delta, 20);
        h.run_steps(1);
        let (yaw, pitch) = with(&h, |e| (e.view().camera.yaw, e.view().camera.pitch));
        let turned = if horizontal {
            let d = (yaw_before - yaw).rem_euclid(std::f32::consts::TAU);
            d.to_degrees()
        } else {
            (pitch - pitch_before).to_degrees()
        };
        assert!(
            (turned - 40.0).abs() <= 3.0,
            "a 100-point drag {delta:?} turned the camera by {turned}° (from yaw {yaw0}, pitch {pitch0})"
        );
    }
}

#[test]
fn the_view_keys_give_the_standard_views_without_touching_the_tools() {
    let mut h = harness();
    with(&h, |e| e.set_tool(Tool::Navigate));
    let shift = Modifiers::SHIFT;
    let ctrl_shift = Modifiers::SHIFT | Modifiers::CTRL;
    for (mods, key, view) in [
        (shift, Key::Num1, StandardView::Front),
        (ctrl_shift, Key::Num1, StandardView::Back),
        (shift, Key::Num3, StandardView::Right),
        (ctrl_shift, Key::Num3, StandardView::Left),
        (shift, Key::Num7, StandardView::Top),
        (ctrl_shift, Key::Num7, StandardView::Bottom),
    ] {
        h.key_press_modifiers(mods, key);
        h.run_steps(2);
        let f = forward(&h);
        assert!(
            (f - view.forward_world()).length() < 1e-5,
            "{mods:?}+{key:?}: looks along {f}, not {view:?}"
        );
        assert_eq!(with(&h, |e| e.tool()), Tool::Navigate, "{key:?}");
        assert_gizmo_in_view(&h, &format!("{view:?}"), 8.0);
    }
    // The View menu has them too.
    h.get_by_label("View").click();
    h.run_steps(2);
    h.get_by_label("Front (Shift+1)").click();
    h.run_steps(2);
    assert!((forward(&h) - StandardView::Front.forward_world()).length() < 1e-5);
    // Shift+F resets to the canonical three-quarter view.
    h.key_press_modifiers(shift, Key::F);
    h.run_steps(2);
    let (yaw, pitch) = with(&h, |e| (e.view().camera.yaw, e.view().camera.pitch));
    assert_eq!((yaw, pitch), (CANONICAL_YAW, CANONICAL_PITCH));
    // A quick Shift+3 whose Shift is already up when the frame reads the modifiers is
    // still a view key, not the Erase tool.
    for pressed in [true, false] {
        h.event(egui::Event::Key {
            key: Key::Num3,
            physical_key: Some(Key::Num3),
            pressed,
            repeat: false,
            modifiers: shift,
        });
    }
    h.run_steps(2);
    assert_eq!(with(&h, |e| e.tool()), Tool::Navigate);
    assert!((forward(&h) - StandardView::Right.forward_world()).length() < 1e-5);
    // The plain digits are still the tools.
    h.key_press(Key::Num1);
    h.run_steps(1);
    assert_eq!(with(&h, |e| e.tool()), Tool::Static);
}

#[test]
fn a_new_mesh_opens_at_the_canonical_view_whatever_the_last_view_was() {
    let mut h = harness();
    for (demo, view) in [
        ("bar", StandardView::Bottom),
        ("blob", StandardView::Back),
        ("cactus", StandardView::Left),
    ] {
        with(&h, |e| {
            e.standard_view(view);
            e.view_mut().camera.orbit(0.4, -0.3);
        });
        h.run_steps(1);
        with(&h, |e| e.load_demo(demo).unwrap());
        h.run_steps(2);
        let (yaw, pitch) = with(&h, |e| (e.view().camera.yaw, e.view().camera.pitch));
        assert_eq!((yaw, pitch), (CANONICAL_YAW, CANONICAL_PITCH), "{demo}");
    }
    // A mesh file too.
    with(&h, |e| {
        e.standard_view(StandardView::Top);
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
        e.load_mesh_bytes("tet.obj", obj.as_bytes()).unwrap();
    });
    h.run_steps(2);
    let (yaw, pitch) = with(&h, |e| (e.view().camera.yaw, e.view().camera.pitch));
    assert_eq!((yaw, pitch), (CANONICAL_YAW, CANONICAL_PITCH), "tet.obj");
    assert_mesh_in_view(&h, "tet.obj");
}

#[test]
fn z_up_and_orthographic_views_still_frame_pick_and_drive_the_gizmo() {
    let mut h = harness();
    with(&h, |e| e.load_demo("bar").expect("bar"));
    h.run_steps(3);
    // View ▸ Up axis: Z.
    h.get_by_label("View").click();
    h.run_steps(2);
    h.get_by_label("Z up").click();
    h.run_steps(3);
    with(&h, |e| {
        let cam = &e.view().camera;
        assert_eq!(cam.up, cactus_render::UpAxis::Z);
        assert_eq!((cam.yaw, cam.pitch), (CANONICAL_YAW, CANONICAL_PITCH));
        // The grid lies across z, under the mesh.
        let lo = e.doc().expect("mesh").cur_bounds().expect("bounds").0;
        assert_eq!(e.view().settings.ground_height, lo.z);
    });
    assert_gizmo_in_view(&h, "z up", 8.0);
    // The front view looks along +y now.
    h.key_press_modifiers(Modifiers::SHIFT, Key::Num1);
    h.run_steps(2);
    assert!((forward(&h) - Vec3::Y).length() < 1e-5, "{}", forward(&h));
    // Back to the three-quarter view (the front view looks down the bar's length).
    h.key_press_modifiers(Modifiers::SHIFT, Key::F);
    h.run_steps(2);

    // 5: orthographic; the view keeps its size, the gizmo stays in view, and a click still
    // picks the vertex under the cursor.
    let size_before = with(&h, |e| {
        let cam = &e.view().camera;
        let up = cam.world_from_view().y_axis.truncate();
        e.view().screen_from_world(cam.pivot_world + up * 0.5)
    });
    h.key_press(Key::Num5);
    h.run_steps(2);
    with(&h, |e| {
        assert_eq!(
            e.view().camera.projection,
            cactus_render::Projection::Orthographic
        );
        assert_eq!(e.tool(), Tool::Navigate, "5 is no tool key");
    });
    let size_after = with(&h, |e| {
        let cam = &e.view().camera;
        let up = cam.world_from_view().y_axis.truncate();
        e.view().screen_from_world(cam.pivot_world + up * 0.5)
    });
    let (a, b) = (size_before.expect("in view"), size_after.expect("in view"));
    assert!(
        (a - b).length() < 0.5,
        "the pivot plane keeps its size: {a:?} vs {b:?}"
    );
    assert_gizmo_in_view(&h, "orthographic", 8.0);
    with(&h, |e| {
        e.set_tool(Tool::Static);
        let mut scene = e.scene();
        scene.static_vertices.clear();
        e.apply_scene(scene, false).expect("scene");
    });
    h.run_steps(2);
    // The visible vertex nearest the middle of what is visible, away from the gizmo.
    let (v, at) = with(&h, |e| {
        let gizmo = e.gizmo_points().expect("gizmo").center;
        let gizmo = egui::pos2(gizmo[0], gizmo[1]);
        let seen: Vec<(u32, egui::Pos2)> = (0..e.vertex_count() as u32)
            .filter_map(|v| e.project_vertex(v).map(|p| (v, egui::pos2(p[0], p[1]))))
            .filter(|(_, p)| p.distance(gizmo) > 120.0)
            .collect();
        let n = seen.len().max(1) as f32;
        let mid = seen
            .iter()
            .fold(egui::Vec2::ZERO, |s, (_, p)| s + p.to_vec2() / n)
            .to_pos2();
        seen.into_iter()
            .min_by(|a, b| a.1.distance(mid).total_cmp(&b.1.distance(mid)))
            .expect("a visible vertex")
    });
    common::click(&mut h, at);
    let picked = with(&h, |e| {
        let doc = e.doc().expect("mesh");
        let s = &e.session().constraints().static_vertices;
        // The clicked vertex, or one at the same screen point (the bar's far side lines up
        // with its near side in a parallel view).
        s.len() == 1 && {
            let p = e.view().screen_from_world(Vec3::from_array(
                doc.cur_pos[s[0] as usize].map(|c| c as f32),
            ));
            p.is_some_and(|p| p.distance(at) < 3.0)
        }
    });
    let state = with(&h, |e| {
        (
            e.session().constraints().static_vertices.clone(),
            e.tool(),
            e.view().ray_at(at),
        )
    });
    assert!(
        picked,
        "the click on vertex {v} at {at:?} selected the vertex under the cursor: {state:?}"
    );
    // 5 again: back to perspective.
    h.key_press(Key::Num5);
    h.run_steps(2);
    with(&h, |e| {
        assert_eq!(
            e.view().camera.projection,
            cactus_render::Projection::Perspective
        )
    });
}

#[test]
fn a_scene_handle_too_far_for_f32_keeps_the_view_finite_and_the_gizmo_drawable() {
    // Found by the monkey test: a SCENE.json handle at 1e20 framed the camera to an
    // infinite distance, and one at 1e33 or 1e150 made the gizmo crate draw NaN (a panic
    // in epaint's debug checks).
    for far in [1e20f64, 1e33, 1e150] {
        let mut h = harness();
        with(&h, |e| e.load_demo("bar").expect("bar"));
        h.run_steps(2);
        let json = format!(
            r#"{{"static": [46, 47, 48], "handles": [{{"vertices": [125], "translation": [{far}, -{far}, {far}]}}]}}"#
        );
        with(&h, |e| e.open_bytes("far.json", json.as_bytes()));
        for kind in [GizmoKind::Translate, GizmoKind::Rotate] {
            with(&h, |e| e.set_gizmo_kind(kind));
            h.run_steps(3);
            h.key_press(Key::Period);
            h.run_steps(3);
            h.key_press(Key::F);
            h.run_steps(3);
        }
        with(&h, |e| {
            let c = &e.view().camera;
            assert!(
                c.pivot_world.is_finite() && c.distance.is_finite() && c.scene_radius.is_finite(),
                "{far:e}: {c:?}"
            );
            assert_eq!(
                e.session().constraints().handles[0].transform.translation[0],
                far
            );
        });
    }
}

#[test]
fn a_wide_field_in_the_side_panel_leaves_the_view_at_least_half_the_window() {
    // Found by the monkey test: a handle moved to 1e150 by a SCENE.json shows its
    // translation with 151 digits, which widened the side panel over the whole window
    // and left the view (and the gizmo's maths) zero points wide.
    let mut h = harness();
    with(&h, |e| e.load_demo("bar").expect("bar"));
    h.run_steps(2);
    let json = r#"{"static": [46, 47, 48], "handles": [{"vertices": [125], "translation": [1e150, 0, 0]}]}"#;
    with(&h, |e| e.open_bytes("far.json", json.as_bytes()));
    h.run_steps(5);
    let (view, window) = with(&h, |e| (e.view().rect, e.ctx().content_rect()));
    assert!(
        view.width() >= window.width() * 0.5 - 1.0,
        "the view is {view:?} of the window {window:?}"
    );
}
