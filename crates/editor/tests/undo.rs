//! Undo and redo restore the exact shape the user saw (issue 16, item 1): ARAP is not
//! convex, so a re-solve for the old constraints would not bring the old shape back.
//! Runs the editor in egui_kittest (wgpu / lavapipe) with edits made through its API.

mod common;

use cactus_arap::RigidTransform;
use cactus_editor::selection::{SelectOp, Tool};
use common::{H, Positions, Rng, cur_pos, same_bits, settle, status_word, transform, with};

/// The bar demo with its default anchors and handle, settled.
fn bar() -> H {
    let mut h = common::harness(800.0, 600.0, 2);
    with(&h, |e| e.load_demo("bar").expect("bar demo"));
    settle(&mut h);
    h
}

/// An edit of the active handle's pose, recorded as one undo step (as a gizmo drag is).
fn move_handle(h: &mut H, t: RigidTransform) {
    with(h, |e| {
        e.record_undo();
        e.move_handle(0, t);
    });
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

    assert!(with(&h, |e| e.undo()));
    assert!(with(&h, |e| e.undo()));
    assert!(
        same_bits(&cur_pos(&h), &settled),
        "undo shows the first shape"
    );
    // The solver holds the restored shape: it does not re-solve from it.
    h.run_steps(30);
    assert!(same_bits(&cur_pos(&h), &settled), "and keeps it");
    assert_eq!(status_word(&h), "converged", "the status it had then");

    assert!(with(&h, |e| e.redo()));
    h.run_steps(10);
    assert!(same_bits(&cur_pos(&h), &dragged));
    assert!(with(&h, |e| e.redo()));
    h.run_steps(10);
    assert!(same_bits(&cur_pos(&h), &rotated));

    // After an undo, the next edit solves on from the restored shape, and works as usual.
    assert!(with(&h, |e| e.undo()));
    move_handle(&mut h, transform([0.0, 1.0, 0.0], 30.0, [0.1, 0.0, 0.4]));
    settle(&mut h);
    assert_eq!(status_word(&h), "converged");
    assert!(!same_bits(&cur_pos(&h), &dragged));
    assert_eq!(with(&h, |e| e.undo_stack().redo_len()), 0);
}

#[test]
fn a_shape_recorded_mid_solve_comes_back_as_it_was_and_says_so() {
    let mut h = bar();
    // One iteration per frame.
    with(&h, |e| e.set_budget_ms(0.0));
    move_handle(&mut h, transform([0.0, 0.0, 1.0], 40.0, [0.0, 0.3, 0.3]));
    // A few frames only: the next drag starts before the solver has settled.
    h.run_steps(2);
    let partway = cur_pos(&h);
    assert_eq!(status_word(&h), "solving");
    move_handle(&mut h, transform([0.0, 0.0, 1.0], 0.0, [0.0, 0.0, 0.0]));
    settle(&mut h);
    assert!(with(&h, |e| e.undo()));
    h.run_steps(20);
    assert!(same_bits(&cur_pos(&h), &partway));
    assert_eq!(status_word(&h), "restored");
}

#[test]
fn any_sequence_of_edits_undos_and_redos_shows_the_stored_shapes_bit_for_bit() {
    for seed in 1..=3u64 {
        let mut rng = Rng(seed);
        let mut h = bar();
        let n = with(&h, |e| e.vertex_count()) as u64;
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
                    let edited = with(&h, |e| {
                        let c = e.session().constraints();
                        if c.handles.iter().any(|hd| hd.vertices.contains(&v)) {
                            return false;
                        }
                        let op = if c.static_vertices.binary_search(&v).is_ok() {
                            SelectOp::Subtract
                        } else {
                            SelectOp::Add
                        };
                        e.record_undo();
                        e.select_with(Tool::Static, op, &[v])
                    });
                    if edited {
                        undo.push(before);
                        redo.clear();
                    }
                }
                3 | 4 => {
                    let done = with(&h, |e| e.undo());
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
                    let done = with(&h, |e| e.redo());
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
    let bytes = with(&h, |e| e.vertex_count()) * 24;
    // Room for three distinct shapes.
    with(&h, |e| {
        e.reset_undo_with_budget(3 * bytes);
    });
    for i in 1..=6 {
        move_handle(
            &mut h,
            transform([0.0, 0.0, 1.0], 5.0 * i as f64, [0.0, 0.0, 0.05 * i as f64]),
        );
        settle(&mut h);
    }
    with(&h, |e| {
        assert!(
            e.undo_stack().bytes() <= 3 * bytes,
            "{} bytes",
            e.undo_stack().bytes()
        );
        assert_eq!(e.undo_stack().undo_len(), 3);
        assert!(
            e.messages()
                .iter()
                .any(|(_, m)| m.contains("Undo history: dropped the")),
            "a message says old steps were dropped"
        );
    });
    // Selection-only edits share the shape: they cost no bytes.
    let before = with(&h, |e| e.undo_stack().bytes());
    with(&h, |e| {
        for v in [0u32, 1, 2] {
            e.record_undo();
            e.select_with(Tool::Static, SelectOp::Add, &[v]);
        }
    });
    assert!(with(&h, |e| e.undo_stack().bytes()) <= before);
}

#[test]
fn a_step_recorded_before_the_solver_saw_the_edit_does_not_come_back_as_converged() {
    // Found by the monkey test: an anchor painted on the deformed shape and undone in
    // the next frame (before its setup) came back with the redo as "converged", the
    // anchor off its rest position and the solver holding it there.
    for frames in [0, 1] {
        let mut h = bar();
        move_handle(&mut h, transform([0.0, 0.0, 1.0], 30.0, [0.0, 0.3, 0.3]));
        settle(&mut h);
        let v = with(&h, |e| {
            let doc = e.doc().expect("mesh");
            let c = e.session().constraints();
            let v = (0..doc.vertex_count() as u32)
                .filter(|v| c.static_vertices.binary_search(v).is_err())
                .filter(|v| {
                    c.handles
                        .iter()
                        .all(|h| h.vertices.binary_search(v).is_err())
                })
                .max_by(|&a, &b| {
                    let off = |v: u32| {
                        let (p, q) = (doc.cur_pos[v as usize], doc.rest_pos[v as usize]);
                        (0..3).map(|k| (p[k] - q[k]).abs()).sum::<f64>()
                    };
                    off(a).total_cmp(&off(b))
                })
                .expect("a free vertex");
            e.record_undo();
            e.select_with(Tool::Static, SelectOp::Add, &[v]);
            v
        });
        h.run_steps(frames);
        assert!(with(&h, |e| e.undo()));
        h.run_steps(2);
        assert!(with(&h, |e| e.redo()));
        h.run_steps(10);
        let (at, rest) = with(&h, |e| {
            let doc = e.doc().expect("mesh");
            (doc.cur_pos[v as usize], doc.rest_pos[v as usize])
        });
        assert_ne!(
            at, rest,
            "{frames} frames: the shape is held as it was shown"
        );
        assert_eq!(status_word(&h), "restored", "{frames} frames: not settled");
    }
}

#[test]
fn a_scene_undone_before_its_setup_leaves_the_restored_shape_held_whatever_its_settings() {
    // Found by the monkey test: the scene's tolerance and energy, still unsent when its
    // load was undone in the next frame, went to the solver after the restored shape and
    // set it iterating again (had a frame passed first, the shape was held).
    let mut h = bar();
    move_handle(&mut h, transform([0.0, 0.0, 1.0], 30.0, [0.0, 0.3, 0.3]));
    settle(&mut h);
    let shape = cur_pos(&h);
    let json = with(&h, |e| {
        let mut scene = e.scene();
        scene.static_vertices.truncate(5);
        scene.solver.tolerance = Some(1e-9);
        scene.solver.energy = Some(cactus_arap::EnergyKind::SmoothRotations);
        scene.to_json_pretty()
    });
    with(&h, |e| e.open_bytes("scene.json", json.as_bytes()));
    // The scene's frame: its setup waits a frame ("preparing").
    h.step();
    assert!(with(&h, |e| e.undo()));
    h.run_steps(20);
    assert!(
        same_bits(&cur_pos(&h), &shape),
        "the restored shape is held"
    );
    assert_eq!(status_word(&h), "converged");
}
