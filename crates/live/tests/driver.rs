//! The off-thread engines' shared loop: commands wait for the next slice and are
//! coalesced, progress waits for acknowledgements, and the solver stops
//! `MAX_SLICES_AHEAD` slices past the last acknowledged one.

use cactus_arap::RigidTransform;
use cactus_live::{Command, Driver, Event, MAX_SLICES_AHEAD, SETTLE_SLICES_AHEAD, Setup};

mod common;

/// The bar demo's setup, never converging within the test: every slice has progress
/// to report.
fn bar_setup(epoch: u64) -> Setup {
    let mut setup = common::bar_setup(epoch);
    setup.run.tolerance = 0.0;
    setup.run.max_iterations = 1_000_000;
    setup
}

fn moved() -> RigidTransform {
    RigidTransform {
        rotation: RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 50.0).expect("axis"),
        translation: [0.3, 0.6, -0.1],
        pivot: None,
    }
}

fn count(events: &[Event], f: impl Fn(&Event) -> bool) -> usize {
    events.iter().filter(|e| f(e)).count()
}

#[test]
fn queued_setups_cost_one_factorization_and_progress_waits_for_acknowledgements() {
    let mut driver = Driver::new();
    // The mesh, then two setups before the first slice: the first setup is moot, the
    // mesh is not (the setup after it needs it).
    assert!(
        driver
            .receive(Command::Mesh(Box::new(common::bar_mesh())))
            .is_empty()
    );
    assert!(
        driver
            .receive(Command::Setup(Box::new(bar_setup(1))))
            .is_empty()
    );
    assert!(
        driver
            .receive(Command::Setup(Box::new(bar_setup(2))))
            .is_empty()
    );
    assert!(
        driver
            .receive(Command::Transforms(vec![moved()]))
            .is_empty()
    );
    assert!(driver.has_work());
    let first = driver.slice();
    let ready: Vec<u64> = first
        .iter()
        .filter_map(|e| match e {
            Event::Ready(r) => Some(r.epoch),
            _ => None,
        })
        .collect();
    assert_eq!(ready, [2], "one factorization, of the last setup");
    assert_eq!(count(&first, |e| matches!(e, Event::Progress(_))), 1);

    // Without an acknowledgement, progress stays in the outbox, merged, and the solver
    // stops after SETTLE_SLICES_AHEAD slices while the shape settles.
    let mut slices = 1;
    while driver.has_work() {
        let out = driver.slice();
        assert!(
            out.is_empty(),
            "progress sent without credit: {}",
            out.len()
        );
        slices += 1;
        assert!(slices <= SETTLE_SLICES_AHEAD, "ran {slices} slices ahead");
    }
    assert_eq!(slices, SETTLE_SLICES_AHEAD);
    // The acknowledgement releases one merged progress with every energy since, and
    // lets the solver run again.
    let released = driver.receive(Command::Ack);
    assert_eq!(released.len(), 1);
    let Event::Progress(p) = &released[0] else {
        panic!("expected progress, got {released:?}");
    };
    assert!(!p.positions.is_empty(), "the latest shape");
    // Every command sent counts, the moot setup too (the acknowledgement does not): the
    // receiver compares this with what it sent.
    assert_eq!(p.commands, 4);
    assert!(
        p.energies.len() >= (MAX_SLICES_AHEAD - 1) as usize,
        "{}",
        p.energies.len()
    );
    assert!(driver.has_work());
    // Sending it used the credit: the next slice's progress waits for the next ack.
    assert!(driver.slice().is_empty());
    let next = driver.receive(Command::Ack);
    assert_eq!(count(&next, |e| matches!(e, Event::Progress(_))), 1);

    // While the user drags, the solver stops after MAX_SLICES_AHEAD slices.
    driver.receive(Command::Drag(true));
    let further = RigidTransform {
        translation: [0.2, 0.7, 0.0],
        ..moved()
    };
    driver.receive(Command::Transforms(vec![further]));
    let mut slices = 0;
    while driver.has_work() {
        driver.slice();
        slices += 1;
        assert!(slices <= MAX_SLICES_AHEAD, "ran {slices} slices ahead");
    }
    assert_eq!(slices, MAX_SLICES_AHEAD);
}

#[test]
fn a_failed_setup_answers_at_once_and_leaves_nothing_to_do() {
    let mut driver = Driver::new();
    let mut bad = common::bar_mesh();
    bad.triangles[0][0] = u32::MAX;
    driver.receive(Command::Mesh(Box::new(bad)));
    driver.receive(Command::Setup(Box::new(bar_setup(3))));
    let out = driver.slice();
    assert!(
        matches!(out.as_slice(), [Event::Failed { epoch: 3, .. }]),
        "{out:?}"
    );
    assert!(!driver.has_work());
    // Handle moves without a problem are ignored.
    driver.receive(Command::Transforms(vec![moved()]));
    assert!(driver.slice().is_empty());
    assert!(!driver.has_work());
}

/// Slices are short while the user acts (a drag, or commands coming in) and long once
/// the shape only settles, so that a slow receiver costs the solver less waiting.
#[test]
fn slices_are_short_while_the_user_acts_and_long_while_the_shape_settles() {
    use cactus_live::{SETTLE_SLICE_MS, SLICE_MS};
    let mut driver = Driver::new();
    driver.receive(Command::Mesh(Box::new(common::bar_mesh())));
    driver.receive(Command::Setup(Box::new(bar_setup(1))));
    let mut budgets = Vec::new();
    let mut slice = |driver: &mut Driver| {
        budgets.push(driver.slice_ms());
        driver.slice();
        driver.receive(Command::Ack);
    };
    for _ in 0..3 {
        slice(&mut driver);
    }
    driver.receive(Command::Drag(true));
    for _ in 0..3 {
        slice(&mut driver);
        driver.receive(Command::Transforms(vec![moved()]));
    }
    slice(&mut driver);
    slice(&mut driver);
    driver.receive(Command::Drag(false));
    for _ in 0..3 {
        slice(&mut driver);
    }
    let (s, l) = (SLICE_MS, SETTLE_SLICE_MS);
    assert!(l > s);
    assert_eq!(
        budgets,
        [s, s, l, s, s, s, s, s, s, s, l],
        "setup, settle; drag; release, settle"
    );
}
