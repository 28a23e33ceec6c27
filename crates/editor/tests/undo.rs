//! Undo and redo restore the exact shape the user saw (issue 16, item 1): ARAP is not
//! convex, so a re-solve for the old constraints would not bring the old shape back.
//! Runs the editor in egui_kittest (wgpu / lavapipe) with edits made through its API.

use cactus_arap::RigidTransform;
use cactus_editor::CactusApp;
use egui_kittest::Harness;

type Positions = Vec<[f64; 3]>;

/// The bar demo with its default anchors and handle, settled.
fn bar() -> Harness<'static, CactusApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(800.0, 600.0))
        .wgpu()
        .build_eframe(|cc| CactusApp::new(cc).expect("the editor needs a wgpu adapter"));
    h.run_steps(2);
    h.state()
        .handle()
        .with(|e| e.load_demo("bar").expect("bar demo"));
    settle(&mut h);
    h
}

/// Steps frames until the solver has nothing left to do (at most 400).
fn settle(h: &mut Harness<'static, CactusApp>) {
    for _ in 0..400 {
        h.step();
        let done = h.state().handle().with(|e| {
            let s = &e.session.status;
            !e.session.busy() && s.done() && !s.preparing
        });
        if done {
            return;
        }
    }
    let state = h.state().handle().with(|e| {
        format!(
            "{} busy {} {:?} static {:?}",
            e.session.status.word(),
            e.session.busy(),
            e.session.status.message,
            e.session.constraints.static_vertices.len()
        )
    });
    panic!("the solver did not settle in 400 frames: {state}");
}

fn cur_pos(h: &Harness<'static, CactusApp>) -> Positions {
    h.state()
        .handle()
        .with(|e| e.doc.as_ref().expect("mesh").cur_pos.clone())
}

fn status_word(h: &Harness<'static, CactusApp>) -> &'static str {
    h.state().handle().with(|e| e.session.status.word())
}

/// An edit of the active handle's pose, recorded as one undo step (as a gizmo drag is).
fn move_handle(h: &mut Harness<'static, CactusApp>, t: RigidTransform) {
    h.state().handle().with(|e| {
        e.record_undo();
        e.session.constraints.handles[0].transform = t;
    });
}

fn transform(axis: [f64; 3], degrees: f64, translation: [f64; 3]) -> RigidTransform {
    RigidTransform {
        rotation: RigidTransform::rotation_from_axis_degrees(axis, degrees).expect("axis"),
        translation,
        pivot: None,
    }
}

fn same_bits(a: &[[f64; 3]], b: &[[f64; 3]]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| p.map(f64::to_bits) == q.map(f64::to_bits))
}

#[test]
fn undo_after_a_drag_and_a_rotation_restores_the_shapes_bit_for_bit() {
    let mut h = bar();
    let settled = cur_pos(&h);
    move_handle(&mut h, transform([0.0, 0.0, 1.0], 0.0, [0.0, 0.0, 0.4]));
    settle(&mut h);
    let dragged = cur_pos(&h);
    move_handle(&mut h, transform([1.0, 0.0, 0.0], 70.0, [0.0, 0.0, 0.4]));
    settle(&mut h);
    let rotated = cur_pos(&h);
    assert!(!same_bits(&settled, &dragged) && !same_bits(&dragged, &rotated));

    assert!(h.state().handle().with(|e| e.undo()));
    assert!(h.state().handle().with(|e| e.undo()));
    assert!(
        same_bits(&cur_pos(&h), &settled),
        "undo shows the first shape"
    );
    // The solver holds the restored shape: it does not re-solve from it.
    h.run_steps(30);
    assert!(same_bits(&cur_pos(&h), &settled), "and keeps it");
    assert_eq!(status_word(&h), "converged", "the status it had then");

    assert!(h.state().handle().with(|e| e.redo()));
    h.run_steps(10);
    assert!(same_bits(&cur_pos(&h), &dragged));
    assert!(h.state().handle().with(|e| e.redo()));
    h.run_steps(10);
    assert!(same_bits(&cur_pos(&h), &rotated));

    // After an undo, the next edit solves on from the restored shape, and works as usual.
    assert!(h.state().handle().with(|e| e.undo()));
    move_handle(&mut h, transform([0.0, 1.0, 0.0], 30.0, [0.1, 0.0, 0.4]));
    settle(&mut h);
    assert_eq!(status_word(&h), "converged");
    assert!(!same_bits(&cur_pos(&h), &dragged));
    assert_eq!(h.state().handle().with(|e| e.undo.redo_len()), 0);
}

#[test]
fn a_shape_recorded_mid_solve_comes_back_as_it_was_and_says_so() {
    let mut h = bar();
    // One iteration per frame.
    h.state().handle().with(|e| e.session.budget_ms = 0.0);
    move_handle(&mut h, transform([0.0, 0.0, 1.0], 40.0, [0.0, 0.3, 0.3]));
    // A few frames only: the next drag starts before the solver has settled.
    h.run_steps(2);
    let partway = cur_pos(&h);
    assert_eq!(status_word(&h), "solving");
    move_handle(&mut h, transform([0.0, 0.0, 1.0], 0.0, [0.0, 0.0, 0.0]));
    settle(&mut h);
    assert!(h.state().handle().with(|e| e.undo()));
    h.run_steps(20);
    assert!(same_bits(&cur_pos(&h), &partway));
    assert_eq!(status_word(&h), "restored");
}

/// A small deterministic generator (splitmix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }

    fn signed(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

#[test]
fn any_sequence_of_edits_undos_and_redos_shows_the_stored_shapes_bit_for_bit() {
    for seed in 1..=3u64 {
        let mut rng = Rng(seed);
        let mut h = bar();
        let n = h.state().handle().with(|e| e.vertex_count()) as u64;
        // The model: the shapes the user saw before each undoable edit.
        let mut undo: Vec<Positions> = Vec::new();
        let mut redo: Vec<Positions> = Vec::new();
        for step in 0..40 {
            let before = cur_pos(&h);
            let mut held = false;
            match rng.below(6) {
                // A handle move (a drag or a typed transform).
                0 | 1 => {
                    let t = transform(
                        [rng.signed(), rng.signed(), 1.0],
                        60.0 * rng.signed(),
                        [0.3 * rng.signed(), 0.3 * rng.signed(), 0.3 * rng.signed()],
                    );
                    move_handle(&mut h, t);
                    undo.push(before);
                    redo.clear();
                }
                // A selection edit: one vertex more or less among the static anchors
                // (a new factorization).
                2 => {
                    let v = rng.below(n) as u32;
                    let edited = h.state().handle().with(|e| {
                        let c = &e.session.constraints;
                        if c.handles.iter().any(|hd| hd.vertices.contains(&v)) {
                            return false;
                        }
                        e.record_undo();
                        let s = &mut e.session.constraints.static_vertices;
                        match s.binary_search(&v) {
                            Ok(i) => {
                                s.remove(i);
                            }
                            Err(i) => s.insert(i, v),
                        }
                        true
                    });
                    if edited {
                        undo.push(before);
                        redo.clear();
                    }
                }
                3 | 4 => {
                    let done = h.state().handle().with(|e| e.undo());
                    assert_eq!(done, !undo.is_empty(), "seed {seed} step {step}");
                    held = done;
                    if done {
                        redo.push(before);
                        let expected = undo.pop().expect("model");
                        assert!(
                            same_bits(&cur_pos(&h), &expected),
                            "seed {seed} step {step}: undo"
                        );
                    }
                }
                _ => {
                    let done = h.state().handle().with(|e| e.redo());
                    assert_eq!(done, !redo.is_empty(), "seed {seed} step {step}");
                    held = done;
                    if done {
                        undo.push(before);
                        let expected = redo.pop().expect("model");
                        assert!(
                            same_bits(&cur_pos(&h), &expected),
                            "seed {seed} step {step}: redo"
                        );
                    }
                }
            }
            // Sometimes the next action comes before the solver settles.
            let after_op = cur_pos(&h);
            match rng.below(3) {
                0 => h.run_steps(1),
                1 => h.run_steps(4),
                _ => settle(&mut h),
            }
            let shape = cur_pos(&h);
            assert!(
                shape.iter().flatten().all(|c| c.is_finite()),
                "seed {seed} step {step}: finite"
            );
            if held {
                assert!(
                    same_bits(&shape, &after_op),
                    "seed {seed} step {step}: a restored shape is held"
                );
            }
        }
    }
}

#[test]
fn the_history_is_bounded_in_bytes_and_says_when_it_drops_steps() {
    let mut h = bar();
    let bytes = h.state().handle().with(|e| e.vertex_count()) * 24;
    // Room for three distinct shapes.
    h.state().handle().with(|e| {
        e.undo = cactus_editor::undo::UndoStack::with_budget(3 * bytes);
    });
    for i in 1..=6 {
        move_handle(
            &mut h,
            transform([0.0, 0.0, 1.0], 5.0 * i as f64, [0.0, 0.0, 0.05 * i as f64]),
        );
        settle(&mut h);
    }
    h.state().handle().with(|e| {
        assert!(e.undo.bytes() <= 3 * bytes, "{} bytes", e.undo.bytes());
        assert_eq!(e.undo.undo_len(), 3);
        assert!(
            e.messages
                .iter()
                .any(|(_, m)| m.contains("Undo history: dropped the")),
            "a message says old steps were dropped"
        );
    });
    // Selection-only edits share the shape: they cost no bytes.
    let before = h.state().handle().with(|e| e.undo.bytes());
    h.state().handle().with(|e| {
        for v in [0u32, 1, 2] {
            e.record_undo();
            let s = &mut e.session.constraints.static_vertices;
            if let Err(i) = s.binary_search(&v) {
                s.insert(i, v);
            }
        }
    });
    assert!(h.state().handle().with(|e| e.undo.bytes()) <= before);
}
