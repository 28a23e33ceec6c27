//! Shared helpers of the editor's kittest tests (egui_kittest on wgpu / lavapipe): the
//! harness, frames until the solver settles, pointer and key input at screen points, and
//! reading the editor's state.
#![allow(dead_code)]

use cactus_arap::RigidTransform;
use cactus_editor::{CactusApp, Editor};
use egui_kittest::Harness;

/// The editor as the tests drive it.
pub type H = Harness<'static, CactusApp>;

/// Positions, n × 3, model units.
pub type Positions = Vec<[f64; 3]>;

/// The editor in a `width` × `height` window on wgpu, before its first frame (the
/// start-up demo is loaded).
pub fn build(width: f32, height: f32) -> H {
    Harness::builder()
        .with_size(egui::vec2(width, height))
        .wgpu()
        .build_eframe(|cc| CactusApp::new(cc).expect("the editor needs a wgpu adapter"))
}

/// The editor in a `width` × `height` window after `frames` frames.
pub fn harness(width: f32, height: f32, frames: usize) -> H {
    let mut h = build(width, height);
    h.run_steps(frames);
    h
}

/// A wgpu device (lavapipe in CI) for many harnesses: creating one takes most of a
/// harness's start-up.
pub fn shared_device() -> egui_wgpu::RenderState {
    egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    )
}

/// The editor in a `width` × `height` window on `device` (its own renderer), before
/// its first frame.
pub fn build_on(device: &egui_wgpu::RenderState, width: f32, height: f32) -> H {
    let setup = egui_wgpu::WgpuSetup::Existing(egui_wgpu::WgpuSetupExisting {
        instance: device.instance.clone(),
        adapter: device.adapter.clone(),
        device: device.device.clone(),
        queue: device.queue.clone(),
    });
    Harness::builder()
        .with_size(egui::vec2(width, height))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_setup(setup))
        .build_eframe(|cc| CactusApp::new(cc).expect("the editor needs a wgpu adapter"))
}

/// Runs `f` on the editor (between frames).
pub fn with<R>(h: &H, f: impl FnOnce(&mut Editor) -> R) -> R {
    h.state().handle().with(f)
}

// ---- Frames until the solver settles ----

/// Whether the solver has nothing left to do: nothing to send, stopped, not preparing.
pub fn is_settled(e: &Editor) -> bool {
    let s = &e.session().status();
    !e.session().busy() && s.done() && !s.preparing
}

/// Steps frames until the solver has nothing left to do (at most 400); panics with the
/// status otherwise.
pub fn settle(h: &mut H) {
    for _ in 0..400 {
        h.step();
        if with(h, |e| is_settled(e)) {
            return;
        }
    }
    let state = with(h, |e| {
        format!(
            "{} busy {} {:?} static {:?}",
            e.session().status().word(),
            e.session().busy(),
            e.session().status().message,
            e.session().constraints().static_vertices.len()
        )
    });
    panic!("the solver did not settle in 400 frames: {state}");
}

/// Steps frames (with short sleeps, for a solver on another thread) until the solve has
/// nothing left to do, for at most 60 s; stopping at the iteration cap fails.
pub fn wait_idle(h: &mut H) {
    let started = std::time::Instant::now();
    loop {
        h.step();
        let (done, capped) = with(h, |e| (is_settled(e), e.session().status().capped));
        if done {
            // Stopping at the safety limit is not settling.
            assert!(!capped, "the solver stopped at its iteration cap");
            return;
        }
        assert!(
            started.elapsed().as_secs() < 60,
            "the solve did not finish in 60 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
}

/// Steps frames until the solver says converged (and is not preparing), at most
/// `frames`; no failure if it does not.
pub fn wait_converged(h: &mut H, frames: usize) {
    for _ in 0..frames {
        h.step();
        if with(h, |e| {
            e.session().status().converged && !e.session().status().preparing
        }) {
            break;
        }
    }
}

// ---- Pointer and keys at screen points ----

/// A screen point from `[x, y]`.
pub fn pos(p: [f32; 2]) -> egui::Pos2 {
    egui::pos2(p[0], p[1])
}

/// A left click at `at`: hover, press, release, each in its frame, then three frames.
pub fn click(h: &mut H, at: egui::Pos2) {
    h.hover_at(at);
    h.step();
    h.drag_at(at);
    h.step();
    h.drop_at(at);
    h.run_steps(3);
}

/// A left drag from `from` to `to` in `steps` moves: the pointer rests on `from` for two
/// frames (the gizmo picks what was hovered the frame before), one frame per move, and
/// one frame after the release.
pub fn drag(h: &mut H, from: egui::Pos2, to: egui::Pos2, steps: usize) {
    h.hover_at(from);
    h.step();
    h.step();
    h.drag_at(from);
    h.step();
    for i in 1..=steps {
        let t = i as f32 / steps as f32;
        h.hover_at(from + (to - from) * t);
        h.step();
    }
    h.drop_at(to);
    h.step();
}

/// Runs one frame with `events` as its input (kittest's own helpers run one frame per
/// event).
pub fn frame(h: &mut H, events: impl IntoIterator<Item = egui::Event>) {
    h.input_mut().events.extend(events);
    h.step();
}

/// A pointer button event at `at`.
pub fn button(
    at: egui::Pos2,
    button: egui::PointerButton,
    pressed: bool,
    modifiers: egui::Modifiers,
) -> egui::Event {
    egui::Event::PointerButton {
        pos: at,
        button,
        pressed,
        modifiers,
    }
}

/// A key event (the physical key is the key).
pub fn key(key: egui::Key, pressed: bool, modifiers: egui::Modifiers) -> egui::Event {
    egui::Event::Key {
        key,
        physical_key: Some(key),
        pressed,
        repeat: false,
        modifiers,
    }
}

/// A key pressed and released within one frame with `modifiers` held (they stay held
/// until the next [`egui::Event::ModifiersChanged`]).
pub fn tap(h: &mut H, modifiers: egui::Modifiers, k: egui::Key) {
    frame(
        h,
        [
            egui::Event::ModifiersChanged(modifiers),
            key(k, true, modifiers),
            key(k, false, modifiers),
        ],
    );
}

/// Ctrl as egui on Linux reports it (ctrl and command).
pub const CTRL: egui::Modifiers = egui::Modifiers {
    alt: false,
    ctrl: true,
    shift: false,
    mac_cmd: false,
    command: true,
};

// ---- Reading the editor's state ----

/// The current shape.
pub fn cur_pos(h: &H) -> Positions {
    with(h, |e| e.doc().expect("mesh").cur_pos.clone())
}

/// The solver's status word.
pub fn status_word(h: &H) -> &'static str {
    with(h, |e| e.session().status().word())
}

/// The first handle's translation.
pub fn handle_translation(h: &H) -> [f64; 3] {
    with(h, |e| {
        e.session().constraints().handles[0].transform.translation
    })
}

/// Whether two shapes are the same bit for bit.
pub fn same_bits(a: &[[f64; 3]], b: &[[f64; 3]]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| p.map(f64::to_bits) == q.map(f64::to_bits))
}

/// A rigid transform from an axis, an angle and a translation (about the centroid).
pub fn transform(axis: [f64; 3], degrees: f64, translation: [f64; 3]) -> RigidTransform {
    RigidTransform {
        rotation: RigidTransform::rotation_from_axis_degrees(axis, degrees).expect("axis"),
        translation,
        pivot: None,
    }
}

/// The first vertex of any handle that is not exactly (bitwise) where its rigid
/// transform puts it, with the two positions.
pub fn handle_off_target(e: &Editor) -> Option<String> {
    let doc = e.doc()?;
    for (h, handle) in e.session().constraints().handles.iter().enumerate() {
        let Some(pivot) = e.session().pivot_rest(doc, h) else {
            continue;
        };
        for &v in &handle.vertices {
            let (Some(&rest), Some(&at)) =
                (doc.rest_pos.get(v as usize), doc.cur_pos.get(v as usize))
            else {
                return Some(format!("handle {h} vertex {v} is out of range"));
            };
            let target = handle.transform.apply(pivot, rest);
            if at.map(f64::to_bits) != target.map(f64::to_bits) {
                return Some(format!(
                    "handle {h} vertex {v} at {at:?}, its target is {target:?}"
                ));
            }
        }
    }
    None
}

/// The first handle's vertices sit exactly (bitwise) where its rigid transform puts them.
pub fn assert_handle_meets_its_targets(e: &Editor) {
    let doc = e.doc().unwrap();
    let handle = &e.session().constraints().handles[0];
    let pivot = e.session().pivot_rest(doc, 0).unwrap();
    for &v in &handle.vertices {
        let target = handle.transform.apply(pivot, doc.rest_pos[v as usize]);
        assert_eq!(doc.cur_pos[v as usize], target, "handle vertex {v}");
    }
}

/// A vertex near the centre of the view that is visible, and its screen position.
pub fn visible_vertex_near_centre(h: &H) -> (u32, egui::Pos2) {
    with(h, |e| {
        let centre = e.view().rect.center();
        let n = e.vertex_count() as u32;
        let mut best: Option<(f32, u32, egui::Pos2)> = None;
        for v in (0..n).step_by(7) {
            if let Some(p) = e.project_vertex(v) {
                let d = pos(p).distance(centre);
                if best.is_none_or(|(bd, _, _)| d < bd) {
                    best = Some((d, v, pos(p)));
                }
            }
        }
        let (_, v, p) = best.expect("some vertex is visible");
        (v, p)
    })
}

/// Clears the loaded demo's default scene so a test starts from nothing.
pub fn clear_scene(h: &mut H) {
    with(h, |e| {
        let mut scene = e.scene();
        scene.static_vertices.clear();
        scene.handles.clear();
        e.apply_scene(scene, false).unwrap();
    });
    h.run_steps(2);
}

// ---- Randomness ----

/// A small deterministic generator (splitmix64).
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n` > 0).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }

    /// Uniform in [-1, 1).
    pub fn signed(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}
