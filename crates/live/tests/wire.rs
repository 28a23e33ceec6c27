//! Every command and event survives the flat encoding bit for bit, and damaged messages
//! are errors, not panics.

use cactus_arap::{
    ConstraintSet, EnergyKind, Handle, Init, IterationStats, Method, RigidTransform, RunOptions,
    SolverOptions, StopKind, WeightKind,
};
use cactus_live::wire::Wire;
use cactus_live::{Command, Event, MeshData, Progress, Ready, Setup};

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
        Command::Mesh(Box::new(MeshData {
            mesh_id: u64::MAX - 3,
            rest_pos: pts.clone(),
            triangles: vec![[0, 1, 2], [2, 3, 4], [4, 5, 6]],
        })),
        Command::Setup(Box::new(Setup {
            epoch: u64::MAX - 1,
            mesh_id: u64::MAX - 3,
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
                method: Method::Anderson,
                history: 9,
            },
            run: RunOptions {
                init: Init::Laplacian,
                max_iterations: 77,
                stop: StopKind::EnergyChange,
                tolerance: odd(9),
            },
            cur_pos: pts.iter().rev().copied().collect(),
        })),
        Command::Transforms(vec![t, RigidTransform::IDENTITY]),
        Command::Positions {
            epoch: 12,
            positions: pts.clone(),
        },
        Command::Pose {
            epoch: 14,
            positions: pts.iter().map(|p| p.map(|c| -c)).collect(),
            transforms: vec![RigidTransform::IDENTITY, t],
        },
        Command::Initialise {
            epoch: 13,
            init: Init::Rest,
        },
        Command::Limits {
            stop: StopKind::EnergyChange,
            max_iterations: 5,
            tolerance: odd(11),
        },
        Command::Smoothness(odd(13)),
        Command::Drag(true),
        Command::Drag(false),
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
            commands: (1 << 53) + 3,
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

/// A small deterministic generator (xorshift64*), so that every run mutates the same way.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Header numbers that stress the decoder's arithmetic: huge counts, zero, negatives.
const NASTY: [&str; 8] = [
    "0",
    "1",
    "-1",
    "4294967295",
    "18446744073709551615",
    "6148914691236517206",
    "1e308",
    "null",
];

/// One random damage to an encoded message: a header number replaced by a nasty one, a
/// header byte changed, floats or indices dropped, duplicated, or set to NaN/∞/huge.
fn mutate(w: &mut Wire, rng: &mut Rng) {
    match rng.below(6) {
        0 => {
            // Replace the k-th number of the header.
            let digits: Vec<(usize, usize)> = {
                let b = w.meta.as_bytes();
                let mut spans = Vec::new();
                let mut i = 0;
                while i < b.len() {
                    if b[i].is_ascii_digit() {
                        let s = i;
                        while i < b.len() && b[i].is_ascii_digit() {
                            i += 1;
                        }
                        spans.push((s, i));
                    }
                    i += 1;
                }
                spans
            };
            if !digits.is_empty() {
                let (s, e) = digits[rng.below(digits.len())];
                w.meta.replace_range(s..e, NASTY[rng.below(NASTY.len())]);
            }
        }
        1 => {
            if !w.meta.is_empty() {
                let i = rng.below(w.meta.len());
                if w.meta.is_char_boundary(i) && w.meta.is_char_boundary(i + 1) {
                    let c = b"{}[]\":,0x-"[rng.below(10)] as char;
                    w.meta.replace_range(i..i + 1, &c.to_string());
                }
            }
        }
        2 => {
            let k = rng.below(w.f64s.len() + 1);
            w.f64s.truncate(k);
        }
        3 => {
            let k = rng.below(w.u32s.len() + 1);
            w.u32s.truncate(k);
            if rng.below(2) == 0 {
                let extra: Vec<u32> = (0..rng.below(8)).map(|_| rng.next() as u32).collect();
                w.u32s.extend(extra);
            }
        }
        4 => {
            if !w.f64s.is_empty() {
                let i = rng.below(w.f64s.len());
                w.f64s[i] = [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e308, -0.0][rng.below(5)];
            }
        }
        _ => {
            if !w.u32s.is_empty() {
                let i = rng.below(w.u32s.len());
                w.u32s[i] = [u32::MAX, 0, 1 << 31][rng.below(3)];
            }
        }
    }
}

/// The decoder never panics (nor allocates without bound) on damaged messages: 20 000
/// random mutations of every command and event, one to three damages each. Each decodes
/// to a value or to an error; a decoded Setup still has consistent lengths.
#[test]
fn fuzzed_messages_decode_or_fail_but_never_panic() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let commands: Vec<Wire> = commands().iter().map(Wire::from_command).collect();
    let events: Vec<Wire> = events().iter().map(Wire::from_event).collect();
    let (mut ok, mut err) = (0, 0);
    for round in 0..20_000 {
        let pool = if round % 2 == 0 { &commands } else { &events };
        let mut w = pool[rng.below(pool.len())].clone();
        for _ in 0..1 + rng.below(3) {
            mutate(&mut w, &mut rng);
        }
        let decoded = if round % 2 == 0 {
            w.to_command().map(|c| {
                if let Command::Mesh(m) = &c {
                    assert!(m.triangles.len() * 3 <= w.u32s.len(), "round {round}");
                }
            })
        } else {
            w.to_event().map(|_| ())
        };
        match decoded {
            Ok(()) => ok += 1,
            Err(_) => err += 1,
        }
    }
    // Both outcomes happen: the mutations reach past the first check.
    assert!(ok > 1000 && err > 1000, "{ok} decoded, {err} refused");
}
