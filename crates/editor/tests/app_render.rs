//! The whole editor, rendered headless with egui_kittest on wgpu (lavapipe on CI).
//!
//! These tests need a wgpu adapter and fail (never skip) without one.

use cactus_editor::CactusApp;
use egui_kittest::{Harness, SnapshotOptions};

const RED: [u8; 4] = [230, 30, 30, 255];

fn harness() -> Harness<'static, CactusApp> {
    let mut harness = Harness::builder()
        .with_size(egui::vec2(960.0, 640.0))
        .wgpu()
        .build_eframe(|cc| CactusApp::new(cc).expect("the editor needs a wgpu adapter"));
    settle(&mut harness);
    harness
}

/// Steps until the solver is idle (the start-up demo has a default scene to solve).
fn settle(harness: &mut Harness<'static, CactusApp>) {
    for _ in 0..2000 {
        harness.step();
        if !harness.state().handle().with(|e| e.session().busy()) {
            break;
        }
    }
    assert!(
        !harness.state().handle().with(|e| e.session().busy()),
        "solver never went idle"
    );
    harness.run();
}

/// The view's rectangle in image pixels (pixels_per_point is 1 in the harness).
fn view_rect(harness: &Harness<'static, CactusApp>) -> egui::Rect {
    harness.state().handle().with(|e| e.view().rect)
}

fn rgb(img: &image::RgbaImage, x: f32, y: f32) -> [u8; 3] {
    let p = img.get_pixel(x as u32, y as u32).0;
    [p[0], p[1], p[2]]
}

fn distance(a: [u8; 3], b: [u8; 3]) -> u32 {
    (0..3).map(|k| a[k].abs_diff(b[k]) as u32).sum()
}

#[test]
fn viewport_shows_the_demo_mesh_over_the_background() {
    let mut harness = harness();
    let img = harness.render().expect("render");
    let rect = view_rect(&harness);
    assert!(
        rect.width() > 400.0 && rect.height() > 300.0,
        "view {rect:?}"
    );

    // The top-left corner of the view is background.
    let bg = rgb(&img, rect.min.x + 3.0, rect.min.y + 3.0);
    // The middle of the view is covered by the mesh.
    let mut mesh_px = 0;
    let mut total = 0;
    let (cx, cy) = (rect.center().x, rect.center().y);
    for dy in -20..=20 {
        for dx in -10..=10 {
            total += 1;
            if distance(rgb(&img, cx + dx as f32, cy + dy as f32 * 2.0), bg) > 40 {
                mesh_px += 1;
            }
        }
    }
    assert!(
        mesh_px * 10 >= total * 6,
        "mesh covers {mesh_px}/{total} centre pixels"
    );

    // Free vertices are drawn in the free colour: greenish.
    let c = rgb(&img, cx, cy);
    assert!(
        c[1] > c[0] && c[1] > c[2],
        "centre pixel {c:?} should be the free (green) colour"
    );
}

#[test]
fn per_vertex_colours_reach_the_screen() {
    let mut harness = harness();
    let rect = view_rect(&harness);
    let before = harness.render().expect("render");
    harness.state().handle().with(|e| {
        let doc = e.doc_mut().expect("demo loaded");
        let n = doc.vertex_count();
        doc.set_colors(vec![RED; n]);
    });
    harness.run();
    let after = harness.render().expect("render");
    let (cx, cy) = (rect.center().x, rect.center().y);
    let was = rgb(&before, cx, cy);
    let now = rgb(&after, cx, cy);
    assert!(
        now[0] > now[1] + 60 && now[0] > now[2] + 60,
        "centre {now:?} should be red"
    );
    assert!(was[1] > was[0], "before: {was:?}");
    // The background did not change.
    let corner = (rect.min.x + 3.0, rect.min.y + 3.0);
    assert_eq!(
        rgb(&before, corner.0, corner.1),
        rgb(&after, corner.0, corner.1)
    );
}

#[test]
fn wireframe_toggle_changes_the_mesh_pixels() {
    let mut harness = harness();
    let rect = view_rect(&harness);
    let plain = harness.render().expect("render");
    harness
        .state()
        .handle()
        .with(|e| e.view_mut().settings.wireframe = true);
    harness.run();
    let wired = harness.render().expect("render");
    let mut changed = 0;
    for y in (rect.min.y as u32 + 20)..(rect.max.y as u32 - 20) {
        for x in (rect.min.x as u32 + 20)..(rect.max.x as u32 - 20) {
            if distance(
                rgb(&plain, x as f32, y as f32),
                rgb(&wired, x as f32, y as f32),
            ) > 30
            {
                changed += 1;
            }
        }
    }
    assert!(changed > 200, "wireframe changed only {changed} pixels");
}

#[test]
fn editor_ui_snapshot() {
    let mut harness = harness();
    // Timings and rounding-level energies differ between runs: pin them so the snapshot
    // shows the layout, the colours and the 3D view.
    harness.state().handle().with(|e| {
        e.pin_timings_for_snapshots();
    });
    harness.run();
    // Tolerant: software rasterisers may differ in anti-aliased edges.
    let options = SnapshotOptions::new().threshold(2.0).max_failed_pixels(400);
    harness.snapshot_options("editor_startup", &options);
}
