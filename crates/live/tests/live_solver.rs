//! The live solver as the editor drives it: setups, coalesced handle moves, epochs,
//! failures; results must equal driving `ArapSolver` by hand.

use cactus_arap::{ArapSolver, ConstraintSet, Init, RigidTransform, StopRule};
use cactus_live::{Command, Event, LiveSolver, Progress};

mod common;
use common::bar_setup;

fn moved() -> RigidTransform {
    RigidTransform {
        rotation: RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 25.0).expect("axis"),
        translation: [0.1, 0.3, -0.05],
        pivot: None,
    }
}

/// Pumps until idle; returns every progress event.
fn run_to_idle(live: &mut LiveSolver) -> Vec<Progress> {
    run_to_idle_in_slices_of(live, 1.0)
}

/// Pumps with `budget_ms` per slice until idle; returns every progress event. A budget
/// of 0 ms makes every slice exactly one iteration, whatever the machine's speed.
fn run_to_idle_in_slices_of(live: &mut LiveSolver, budget_ms: f64) -> Vec<Progress> {
    let mut out = Vec::new();
    for _ in 0..10_000 {
        match live.pump(budget_ms) {
            Some(Event::Progress(p)) => out.push(*p),
            Some(other) => panic!("unexpected event {other:?}"),
            None => break,
        }
    }
    assert!(live.is_idle(), "did not go idle");
    out
}

#[test]
fn setup_answers_ready_then_converges_like_the_solver_driven_by_hand() {
    let setup = bar_setup(1);
    let mut live = common::live_with_bar();
    match live.handle(Command::Setup(Box::new(setup.clone()))) {
        Some(Event::Ready(r)) => {
            assert_eq!(r.epoch, 1);
            let fixed = setup.constraints.static_vertices.len()
                + setup.constraints.handles[0].vertices.len();
            assert_eq!(r.free_vertices, common::bar_mesh().rest_pos.len() - fixed);
            assert!(r.unconstrained.is_empty(), "{:?}", r.unconstrained);
            // factor_ms is setup plus factorization, timed around what setup_ms times.
            assert!(r.setup_ms > 0.0 && r.factor_ms.is_finite(), "{r:?}");
            assert!(r.factor_ms >= r.setup_ms - 1e-9, "{r:?}");
        }
        other => panic!("expected ready, got {other:?}"),
    }
    // At rest with identity handles the first episode converges at once, at the energy
    // floor, where the relative gradient (rounding noise over rounding noise) reads 0.
    let at_rest = run_to_idle(&mut live);
    let last = at_rest.last().expect("progress at rest");
    assert!(last.converged && last.episode_iterations == 1, "{last:?}");
    assert_eq!(last.relative_gradient, 0.0);
    // Counted: the mesh and the setup.
    assert_eq!(last.commands, 2);
    assert!(live.handle(Command::Transforms(vec![moved()])).is_none());
    assert!(live.handle(Command::Ack).is_none());
    assert!(!live.is_idle());
    // Zero budget: one iteration per slice, so the slicing does not depend on timing.
    let progress = run_to_idle_in_slices_of(&mut live, 0.0);
    let last = progress.last().expect("progress");
    assert!(last.converged);
    assert!(progress.len() > 1, "several slices expected");
    assert_eq!(
        progress.len(),
        last.episode_iterations,
        "one iteration per slice"
    );
    assert!(progress[0].episode_started);
    assert!(progress[1..].iter().all(|p| !p.episode_started));
    // The transforms counted, the acknowledgement not.
    assert!(progress.iter().all(|p| p.commands == 3));
    // The first slice also carries the energy before the episode's first iteration.
    assert_eq!(progress[0].energies.len(), 2);
    assert!(progress[1..].iter().all(|p| p.energies.len() == 1));
    assert!(progress[..progress.len() - 1].iter().all(|p| !p.converged));

    // The same iterations by hand.
    let mesh = common::bar_mesh();
    let mut solver = ArapSolver::new(
        &mesh.rest_pos,
        &mesh.triangles,
        &setup.constraints,
        &setup.options,
    )
    .expect("solver");
    let mut cur = setup.cur_pos.clone();
    // The first episode (identity) ran until converged; replay it with the same rule.
    let rule =
        StopRule::for_run(&setup.run, &setup.options).with_energy_floor(solver.energy_floor());
    let first = solver.solve(&mut cur, &rule).expect("solve");
    assert!(first.iterations >= 1 && first.converged, "{first:?}");
    solver.set_handle_transforms(&[moved()]).expect("move");
    let mut energies = Vec::new();
    for it in 0..last.episode_iterations {
        let s = solver.step(&mut cur).expect("step");
        if it == 0 {
            energies.push(s.energy_before);
        }
        energies.push(s.energy);
    }
    let live_energies: Vec<f64> = progress.iter().flat_map(|p| p.energies.clone()).collect();
    assert_eq!(live_energies, energies);
    assert_eq!(last.positions, cur, "bitwise the same shape");
    // Energy never rises within the episode.
    for w in live_energies.windows(2) {
        assert!(w[1] <= w[0] * (1.0 + 1e-12), "energy rose: {w:?}");
    }
}

#[test]
fn handle_moves_between_pumps_coalesce_to_the_latest() {
    let mut a = common::live_with_bar();
    let mut b = common::live_with_bar();
    for live in [&mut a, &mut b] {
        live.handle(Command::Setup(Box::new(bar_setup(0))));
    }
    let far = RigidTransform::from_translation([5.0, 0.0, 0.0]);
    a.handle(Command::Transforms(vec![far]));
    a.handle(Command::Transforms(vec![moved()]));
    b.handle(Command::Transforms(vec![moved()]));
    let pa = run_to_idle(&mut a);
    let pb = run_to_idle(&mut b);
    assert_eq!(
        pa.last().map(|p| &p.positions),
        pb.last().map(|p| &p.positions)
    );
}

#[test]
fn shape_commands_carry_their_epoch_and_restart_an_episode() {
    let setup = bar_setup(3);
    let rest = common::bar_mesh().rest_pos;
    let mut live = common::live_with_bar();
    live.handle(Command::Setup(Box::new(setup)));
    live.handle(Command::Transforms(vec![moved()]));
    let first = run_to_idle(&mut live);
    assert!(first.iter().all(|p| p.epoch == 3));
    live.handle(Command::Positions {
        epoch: 4,
        positions: rest.clone(),
    });
    let second = run_to_idle(&mut live);
    assert!(second[0].episode_started && second.iter().all(|p| p.epoch == 4));
    // From rest with the handle moved, the shape converges to the same pose again.
    let (a, b) = (
        &first.last().expect("a").positions,
        &second.last().expect("b").positions,
    );
    let diff = a
        .iter()
        .zip(b)
        .map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    assert!(diff < 1e-3, "same pose expected, differs by {diff}");

    live.handle(Command::Initialise {
        epoch: 5,
        init: Init::Laplacian,
    });
    let third = run_to_idle(&mut live);
    assert!(third[0].episode_started && third.iter().all(|p| p.epoch == 5));

    // A shape of the wrong size fails and leaves the solver idle.
    match live.handle(Command::Positions {
        epoch: 6,
        positions: rest[..10].to_vec(),
    }) {
        Some(Event::Failed { epoch: 6, message }) => assert!(message.contains("vertices")),
        other => panic!("expected failure, got {other:?}"),
    }
    assert!(live.is_idle());
}

#[test]
fn bad_setups_and_bad_transforms_fail_with_messages_and_stay_idle() {
    let mut setup = bar_setup(9);
    setup.constraints = ConstraintSet::default();
    let mut live = common::live_with_bar();
    match live.handle(Command::Setup(Box::new(setup))) {
        Some(Event::Failed { epoch: 9, message }) => assert!(message.starts_with("solver:")),
        other => panic!("expected failure, got {other:?}"),
    }
    assert!(live.is_idle() && live.pump(10.0).is_none());

    live.handle(Command::Setup(Box::new(bar_setup(10))));
    run_to_idle(&mut live);
    let nan = RigidTransform::from_translation([f64::NAN, 0.0, 0.0]);
    live.handle(Command::Transforms(vec![nan]));
    match live.pump(10.0) {
        Some(Event::Failed { epoch: 10, message }) => assert!(message.starts_with("handle:")),
        other => panic!("expected failure, got {other:?}"),
    }
    assert!(live.is_idle());
    live.handle(Command::Clear);
    assert!(live.pump(10.0).is_none());
}

#[test]
fn a_stricter_limit_resumes_a_converged_episode() {
    let mut setup = bar_setup(1);
    setup.run.tolerance = 1e-2;
    let mut live = common::live_with_bar();
    live.handle(Command::Setup(Box::new(setup)));
    live.handle(Command::Transforms(vec![moved()]));
    let loose = run_to_idle(&mut live);
    live.handle(Command::Limits {
        stop: cactus_arap::StopKind::Gradient,
        max_iterations: 500,
        tolerance: 1e-10,
    });
    let strict = run_to_idle(&mut live);
    let (a, b) = (loose.last().expect("a"), strict.last().expect("b"));
    assert!(b.episode_iterations > a.episode_iterations);
    assert!(b.last.energy <= a.last.energy);
}

/// `Command::Limits` carries the rule's kind: an episode that the energy-change rule
/// ended early (a loose tolerance, the gradient still large) resumes under the gradient
/// rule until the gradient rule holds. Before the kind was sent, the editor's "Stop
/// when" choice reached the solver only with the next factorization.
#[test]
fn limits_switch_the_stopping_rule() {
    let mut setup = bar_setup(1);
    setup.run.stop = cactus_arap::StopKind::EnergyChange;
    setup.run.tolerance = 1e-1;
    let mut live = common::live_with_bar();
    live.handle(Command::Setup(Box::new(setup)));
    live.handle(Command::Transforms(vec![moved()]));
    let loose = run_to_idle(&mut live);
    let a = loose.last().expect("progress");
    assert!(a.converged && a.relative_gradient > 1e-3, "{a:?}");
    live.handle(Command::Limits {
        stop: cactus_arap::StopKind::Gradient,
        max_iterations: 500,
        tolerance: 1e-3,
    });
    let resumed = run_to_idle(&mut live);
    let b = resumed.last().expect("progress");
    assert!(b.converged && b.relative_gradient <= 1e-3, "{b:?}");
    assert!(b.episode_iterations > a.episode_iterations);
}

#[test]
fn queued_commands_before_the_last_setup_or_clear_are_dropped_but_acks_kept() {
    use cactus_live::coalesce;
    let setup = |epoch| Command::Setup(Box::new(bar_setup(epoch)));
    let epochs = |cs: &[Command]| -> Vec<String> {
        cs.iter()
            .map(|c| match c {
                Command::Setup(s) => format!("setup{}", s.epoch),
                Command::Transforms(_) => "transforms".into(),
                Command::Positions { epoch, .. } => format!("positions{epoch}"),
                Command::Ack => "ack".into(),
                Command::Clear => "clear".into(),
                other => format!("{other:?}"),
            })
            .collect()
    };
    let queued = vec![
        setup(1),
        Command::Transforms(vec![moved()]),
        Command::Ack,
        setup(2),
        Command::Transforms(vec![moved()]),
        Command::Positions {
            epoch: 3,
            positions: vec![],
        },
    ];
    assert_eq!(
        epochs(&coalesce(queued)),
        ["ack", "setup2", "transforms", "positions3"]
    );
    let cleared = vec![
        setup(1),
        Command::Ack,
        Command::Drag(true),
        Command::Clear,
        Command::Ack,
    ];
    assert_eq!(
        epochs(&coalesce(cleared)),
        ["ack", "Drag(true)", "clear", "ack"]
    );
    let moves = vec![Command::Transforms(vec![moved()]), Command::Ack];
    assert_eq!(epochs(&coalesce(moves)), ["transforms", "ack"]);
}

/// A non-finite starting shape or new shape fails (the setup before any factorization),
/// and the solver then stays idle: later handle moves bring no progress.
#[test]
fn non_finite_shapes_fail_and_leave_the_solver_idle() {
    let mut setup = bar_setup(3);
    setup.cur_pos[5][2] = f64::NAN;
    let mut live = common::live_with_bar();
    match live.handle(Command::Setup(Box::new(setup))) {
        Some(Event::Failed { epoch: 3, message }) => {
            assert!(message.contains("vertex 5"), "{message}")
        }
        other => panic!("expected failure, got {other:?}"),
    }
    assert!(live.is_idle() && live.pump(10.0).is_none());

    let setup = bar_setup(4);
    let mut bad = common::bar_mesh().rest_pos;
    assert!(matches!(
        live.handle(Command::Setup(Box::new(setup))),
        Some(Event::Ready(_))
    ));
    run_to_idle(&mut live);
    bad[2][0] = f64::INFINITY;
    match live.handle(Command::Positions {
        epoch: 5,
        positions: bad,
    }) {
        Some(Event::Failed { epoch: 5, message }) => assert!(message.contains("vertex 2")),
        other => panic!("expected failure, got {other:?}"),
    }
    live.handle(Command::Transforms(vec![moved()]));
    assert!(live.is_idle() && live.pump(10.0).is_none());
}

/// Targets too large for `f64` arithmetic fail the step with a message; no progress
/// carries a non-finite position.
#[test]
fn overflowing_targets_fail_instead_of_sending_nan() {
    let mut live = common::live_with_bar();
    assert!(matches!(
        live.handle(Command::Setup(Box::new(bar_setup(7)))),
        Some(Event::Ready(_))
    ));
    run_to_idle(&mut live);
    let huge = RigidTransform {
        translation: [1e308, 0.0, 0.0],
        ..RigidTransform::IDENTITY
    };
    live.handle(Command::Transforms(vec![huge]));
    let mut failed = None;
    for _ in 0..100 {
        match live.pump(1.0) {
            Some(Event::Progress(p)) => {
                assert!(p.positions.iter().flatten().all(|x| x.is_finite()));
                assert!(p.energies.iter().all(|e| e.is_finite()));
            }
            Some(Event::Failed { message, .. }) => {
                failed = Some(message);
                break;
            }
            Some(other) => panic!("unexpected {other:?}"),
            None => break,
        }
    }
    let message = failed.expect("the overflow must fail");
    assert!(message.contains("NaN or infinite"), "{message}");
    assert!(live.is_idle());
}

#[test]
fn a_new_smoothness_resumes_without_a_setup_and_matches_the_solver_set_by_hand() {
    let mut setup = bar_setup(1);
    setup.options.energy = cactus_arap::EnergyKind::SmoothRotations;
    setup.options.smoothness = 0.0;
    let mut live = common::live_with_bar();
    assert!(matches!(
        live.handle(Command::Setup(Box::new(setup.clone()))),
        Some(Event::Ready(_))
    ));
    live.handle(Command::Transforms(vec![moved()]));
    let plain = run_to_idle(&mut live);
    // A new smoothness is answered by progress only (no Ready: nothing refactorized),
    // and the episode resumes from the settled shape.
    assert!(live.handle(Command::Smoothness(0.3)).is_none());
    assert!(!live.is_idle());
    let smooth = run_to_idle_in_slices_of(&mut live, 0.0);
    let last = smooth.last().expect("progress");
    assert!(
        last.converged && smooth[0].episode_started,
        "{} iterations, capped {}, gradient {}",
        last.episode_iterations,
        last.capped,
        last.relative_gradient
    );
    let plain_last = plain.last().expect("progress");
    assert!(last.energies.last() != plain_last.energies.last());
    // The same by hand: settle at α = 0, then set α and iterate as many times.
    let mesh = common::bar_mesh();
    let mut solver = ArapSolver::new(
        &mesh.rest_pos,
        &mesh.triangles,
        &setup.constraints,
        &setup.options,
    )
    .expect("solver");
    let mut cur = setup.cur_pos.clone();
    solver.set_handle_transforms(&[moved()]).expect("move");
    for _ in 0..plain_last.episode_iterations {
        solver.step(&mut cur).expect("step");
    }
    assert!(
        plain_last.positions == cur,
        "bitwise the same shape at α = 0"
    );
    solver.set_smoothness(0.3).expect("smoothness");
    for _ in 0..last.episode_iterations {
        solver.step(&mut cur).expect("step");
    }
    assert!(last.positions == cur, "bitwise the same shape");
    // A refused value is reported, never applied as NaN.
    match live.handle(Command::Smoothness(f64::NAN)) {
        Some(Event::Failed { message, .. }) => assert!(message.contains("smoothness"), "{message}"),
        other => panic!("expected a failure, got {other:?}"),
    }
}

#[test]
fn a_pose_is_held_as_given_and_the_next_move_starts_a_new_edit_from_it() {
    let setup = bar_setup(1);
    let mut live = common::live_with_bar();
    live.handle(Command::Setup(Box::new(setup.clone())));
    live.handle(Command::Transforms(vec![moved()]));
    // Stop part way: a pose recorded while the solver was still moving.
    let mut partway = None;
    for _ in 0..3 {
        if let Some(Event::Progress(p)) = live.pump(0.0) {
            partway = Some(p.positions);
        }
    }
    let partway = partway.expect("progress");
    assert!(!live.is_idle());
    // Run on, then restore the partway shape: nothing iterates, nothing is reported.
    let settled = run_to_idle(&mut live);
    assert_ne!(settled.last().expect("settled").positions, partway);
    assert_eq!(
        live.handle(Command::Pose {
            epoch: 2,
            positions: partway.clone(),
            transforms: vec![moved()],
        }),
        None
    );
    assert!(live.is_idle(), "a restored pose is held");
    assert!(live.pump(1.0).is_none());

    // The next move iterates from the restored shape: its first iteration is the solver's
    // first step from that shape, as driving the solver by hand gives.
    let next = RigidTransform {
        translation: [0.2, 0.3, -0.05],
        ..moved()
    };
    live.handle(Command::Transforms(vec![next]));
    let Some(Event::Progress(first)) = live.pump(0.0) else {
        panic!("the next move iterates");
    };
    assert!(first.episode_started && first.epoch == 2);
    let mesh = common::bar_mesh();
    let mut by_hand = ArapSolver::new(
        &mesh.rest_pos,
        &mesh.triangles,
        &setup.constraints,
        &setup.options,
    )
    .expect("solver");
    by_hand.set_handle_transforms(&[next]).expect("transforms");
    by_hand.set_positions(&partway).expect("positions");
    by_hand.iterate().expect("iterate");
    assert_eq!(first.positions, by_hand.positions());

    // A pose of the wrong size fails and idles.
    match live.handle(Command::Pose {
        epoch: 3,
        positions: partway[..5].to_vec(),
        transforms: vec![next],
    }) {
        Some(Event::Failed { epoch: 3, message }) => assert!(message.contains("vertices")),
        other => panic!("expected failure, got {other:?}"),
    }
    assert!(live.is_idle());
}

/// A drag is one edit: a move after the solver settled mid-drag keeps the drag's
/// gradient reference, so the stopping rule is not that of one small move (1e-3 of a
/// tiny gradient). Outside a drag the same move is a new edit.
#[test]
fn a_drag_is_one_edit_for_the_stopping_rule() {
    let nudge = RigidTransform {
        translation: [0.1, 0.3, -0.04],
        ..moved()
    };
    let first_relative_gradient = |drag: bool| {
        let mut live = common::live_with_bar();
        live.handle(Command::Setup(Box::new(bar_setup(1))));
        run_to_idle(&mut live);
        if drag {
            live.handle(Command::Drag(true));
            assert!(live.dragging());
        }
        live.handle(Command::Transforms(vec![moved()]));
        let big = run_to_idle(&mut live);
        assert!(big.last().expect("progress").converged);
        // Settled between two mouse moves; the next one is small.
        live.handle(Command::Transforms(vec![nudge]));
        if drag {
            live.handle(Command::Drag(false));
            assert!(!live.dragging());
        }
        let small = run_to_idle_in_slices_of(&mut live, 0.0);
        assert!(small.last().expect("progress").converged);
        assert!(small[0].episode_started);
        (small[0].relative_gradient, small.len())
    };
    let (alone, alone_iterations) = first_relative_gradient(false);
    let (in_drag, drag_iterations) = first_relative_gradient(true);
    // The small move's own reference: its first iteration already cuts the gradient.
    assert!(alone > 0.05 && alone < 1.0, "{alone}");
    assert!(in_drag < alone / 10.0, "{in_drag} against {alone}");
    assert!(
        drag_iterations < alone_iterations,
        "{drag_iterations} against {alone_iterations}"
    );
}
