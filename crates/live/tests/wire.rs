//! Every command and event survives the flat encoding bit for bit, and damaged messages
//! are errors, not panics.

use cactus_arap::{
    ConstraintSet, EnergyKind, Handle, Init, IterationStats, Method, RigidTransform, SolverOptions,
    StopKind, WeightKind,
};
use cactus_live::wire::Wire;
use cactus_live::{Command, Event, Progress, Ready, Setup};

fn odd(i: usize) -> f64 {
    // Values whose decimal forms would not round-trip through a naive printer.
    (i as f64 + 0.1) / 3.0 * if i.is_multiple_of(2) { 1e-7 } else { -1e5 }
}

fn commands() -> Vec<Command> {
    let pts: Vec<[f64; 3]> = (0..7).map(|i| [odd(i), odd(i + 1), odd(i + 2)]).collect();
    let t = RigidTransform {
        rotation: RigidTransform::rotation_from_axis_degrees([1.0, 2.0, 3.0], 33.3).expect("axis"),
        translation: [odd(1), odd(2), odd(3)],
        pivot: Some([odd(4), odd(5), odd(6)]),
    };
    vec![
        Command::Setup(Box::new(Setup {
            epoch: u64::MAX - 1,
            rest_pos: pts.clone(),
            triangles: vec![[0, 1, 2], [2, 3, 4], [4, 5, 6]],
            constraints: ConstraintSet {
                static_vertices: vec![0, 1],
                handles: vec![
                    Handle {
                        vertices: vec![5, 6],
                        transform: t,
                    },
                    Handle {
                        vertices: vec![3],
                        transform: RigidTransform::IDENTITY,
                    },
                ],
            },
            options: SolverOptions {
                energy: EnergyKind::SmoothRotations,
                smoothness: odd(12),
                weights: WeightKind::CotanAngleClamped,
                init: Init::Laplacian,
                method: Method::Anderson,
                history: 9,
                max_iterations: 77,
                stop: StopKind::EnergyChange,
                tolerance: odd(9),
            },
            cur_pos: pts.iter().rev().copied().collect(),
            energy_floor: odd(10),
        })),
        Command::Transforms(vec![t, RigidTransform::IDENTITY]),
        Command::Positions {
            epoch: 12,
            positions: pts,
        },
        Command::Initialise {
            epoch: 13,
            init: Init::Rest,
        },
        Command::Limits {
            max_iterations: 5,
            tolerance: odd(11),
        },
        Command::Smoothness(odd(13)),
        Command::Clear,
        Command::Ack,
    ]
}

fn events() -> Vec<Event> {
    vec![
        Event::Ready(Ready {
            epoch: 4,
            setup_ms: odd(1),
            factor_ms: odd(2),
            free_vertices: 1234,
            unconstrained: vec![(10, 3), (4, 99)],
        }),
        Event::Failed {
            epoch: 5,
            message: "solver: \"quoted\" ünïcode".to_string(),
        },
        Event::Progress(Box::new(Progress {
            epoch: 6,
            episode_started: true,
            energies: vec![odd(3), odd(4), odd(5)],
            last: IterationStats {
                energy_before: odd(4),
                energy: odd(5),
                rms_edge_error: odd(6),
                ms: odd(7),
                gradient_before: odd(8),
                gradient_norm: odd(9),
                accelerated: true,
            },
            episode_iterations: 2,
            converged: false,
            capped: true,
            relative_gradient: odd(10),
            positions: (0..5).map(|i| [odd(i), odd(2 * i), odd(3 * i)]).collect(),
        })),
    ]
}

#[test]
fn commands_round_trip_exactly() {
    for c in commands() {
        let back = Wire::from_command(&c).to_command().expect("decode");
        assert_eq!(back, c);
    }
}

#[test]
fn events_round_trip_exactly() {
    for e in events() {
        let back = Wire::from_event(&e).to_event().expect("decode");
        assert_eq!(back, e);
    }
}

#[test]
fn truncated_or_garbled_messages_are_errors() {
    for c in commands() {
        let w = Wire::from_command(&c);
        if !w.f64s.is_empty() && !matches!(c, Command::Positions { .. }) {
            let mut short = w.clone();
            short.f64s.pop();
            assert!(
                short.to_command().is_err(),
                "{c:?} decoded with a float missing"
            );
        }
        if !w.u32s.is_empty() {
            let mut short = w.clone();
            short.u32s.pop();
            assert!(
                short.to_command().is_err(),
                "{c:?} decoded with an index missing"
            );
        }
        let mut garbled = w.clone();
        garbled.meta.truncate(garbled.meta.len() / 2);
        assert!(garbled.to_command().is_err());
    }
    let bad = Wire {
        meta: r#"{"kind":"progress","epoch":1,"started":true,"episode_iterations":1,"converged":true,"energies":100000000000}"#.into(),
        f64s: vec![0.0; 8],
        u32s: vec![],
    };
    assert!(bad.to_event().is_err());
    let unknown = Wire {
        meta: r#"{"kind":"explode"}"#.into(),
        ..Wire::default()
    };
    assert!(unknown.to_event().is_err() && unknown.to_command().is_err());
}
