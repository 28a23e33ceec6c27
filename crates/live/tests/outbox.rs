//! Flow control: one progress per acknowledgement, merged without losing energies.

use cactus_arap::IterationStats;
use cactus_live::{Event, Outbox, Progress, Ready};

fn progress(epoch: u64, started: bool, energies: &[f64], marker: f64) -> Event {
    Event::Progress(Box::new(Progress {
        epoch,
        commands: (marker as u64) * 2,
        episode_started: started,
        energies: energies.to_vec(),
        last: IterationStats {
            energy_before: 0.0,
            energy: *energies.last().unwrap_or(&0.0),
            rms_edge_error: 0.0,
            ms: 1.0,
            gradient_before: 1.0,
            gradient_norm: 0.5,
            accelerated: false,
        },
        episode_iterations: energies.len(),
        converged: false,
        capped: false,
        relative_gradient: 0.5,
        positions: vec![[marker; 3]; 4],
    }))
}

fn energies(events: &[Event]) -> Vec<f64> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Progress(p) => Some(p.energies.clone()),
            _ => None,
        })
        .flatten()
        .collect()
}

#[test]
fn progress_waits_for_an_ack_and_merges_meanwhile() {
    let mut out = Outbox::default();
    out.push(progress(1, true, &[9.0, 8.0], 1.0));
    let first = out.take();
    assert_eq!(energies(&first), [9.0, 8.0]);
    // No credit: later slices wait and merge.
    out.push(progress(1, false, &[7.0], 2.0));
    out.push(progress(1, false, &[6.0, 5.0], 3.0));
    assert!(out.take().is_empty());
    out.ack();
    let merged = out.take();
    assert_eq!(merged.len(), 1);
    match &merged[0] {
        Event::Progress(p) => {
            assert_eq!(p.energies, [7.0, 6.0, 5.0]);
            assert_eq!(p.positions, vec![[3.0; 3]; 4], "latest shape");
            assert_eq!(p.commands, 6, "the latest count of commands received");
            assert!(!p.episode_started);
        }
        other => panic!("expected progress, got {other:?}"),
    }
    assert!(out.is_empty());
}

#[test]
fn new_episodes_keep_their_marker_and_only_the_last_shape_travels() {
    let mut out = Outbox::default();
    out.push(progress(1, true, &[9.0], 1.0));
    out.take();
    out.push(progress(1, false, &[8.0], 2.0));
    out.push(progress(1, true, &[4.0, 3.0], 3.0));
    out.push(progress(2, false, &[2.0], 4.0));
    out.ack();
    let sent = out.take();
    assert_eq!(sent.len(), 3);
    assert_eq!(energies(&sent), [8.0, 4.0, 3.0, 2.0]);
    let started: Vec<bool> = sent
        .iter()
        .map(|e| matches!(e, Event::Progress(p) if p.episode_started))
        .collect();
    assert_eq!(started, [false, true, false]);
    let shapes: Vec<usize> = sent
        .iter()
        .map(|e| match e {
            Event::Progress(p) => p.positions.len(),
            _ => 0,
        })
        .collect();
    assert_eq!(shapes, [0, 0, 4]);
}

#[test]
fn setup_answers_do_not_wait_for_credit() {
    let mut out = Outbox::default();
    out.push(progress(1, true, &[1.0], 1.0));
    out.take();
    out.push(progress(1, false, &[0.5], 2.0));
    out.push(Event::Ready(Ready {
        epoch: 2,
        setup_ms: 1.0,
        factor_ms: 2.0,
        free_vertices: 3,
        unconstrained: vec![],
    }));
    let now = out.take();
    assert!(matches!(now.as_slice(), [Event::Ready(_)]));
    assert!(!out.is_empty(), "the progress still waits");
    out.ack();
    assert_eq!(energies(&out.take()), [0.5]);
}
