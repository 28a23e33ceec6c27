//! The solver worker's wire format (`cactus_live::wire`): `Wire::to_command` and
//! `Wire::to_event` on arbitrary headers and arrays.
//!
//! Input: a control byte (bit 0: decode as an event instead of a command), the JSON
//! header up to the first NUL byte, a little-endian `u16` count of `f64`s, that many
//! `f64`s (as many as there are bytes for), and `u32`s from the rest.
//!
//! Invariants: an error is one non-empty line; a decoded message encodes again to
//! arrays of the same lengths (every value of the message was used, none invented)
//! and that encoding decodes to the same message, bit for bit (NaN payloads and -0.0
//! included); a setup's shapes have the same length.
#![no_main]

use cactus_arap::{
    ConstraintSet, Handle, Init, IterationStats, RigidTransform, RunOptions, SolverOptions,
    StopKind,
};
use cactus_live::message::{Command, Event, MeshData, Progress, Ready, Setup};
use cactus_live::wire::Wire;
use libfuzzer_sys::fuzz_target;

include!("seeds.rs");

/// `wire` in this target's input format (see the module docs).
fn input(event: bool, wire: &Wire) -> Vec<u8> {
    let mut out = vec![u8::from(event)];
    out.extend(wire.meta.as_bytes());
    out.push(0);
    out.extend((wire.f64s.len() as u16).to_le_bytes());
    out.extend(wire.f64s.iter().flat_map(|x| x.to_le_bytes()));
    out.extend(wire.u32s.iter().flat_map(|x| x.to_le_bytes()));
    out
}

/// One message of every kind, encoded by the real encoder, on a tetrahedron.
fn seeds() -> Vec<(String, Vec<u8>)> {
    let rest_pos = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let moved = vec![
        [0.0, 0.0, 0.0],
        [1.0, -0.0, 0.0],
        [0.0, 1.0, f64::MIN_POSITIVE],
        [0.1, 0.2, 1.5],
    ];
    let turn = RigidTransform {
        rotation: RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 30.0)
            .expect("a rotation"),
        translation: [0.0, 0.5, 0.0],
        pivot: Some([0.0, 0.0, 1.0]),
    };
    let setup = |(options, run): (SolverOptions, RunOptions), handles: Vec<Handle>| {
        Command::Setup(Box::new(Setup {
            epoch: 3,
            mesh_id: 2,
            constraints: ConstraintSet {
                static_vertices: vec![0, 1],
                handles,
            },
            options,
            run,
            cur_pos: moved.clone(),
        }))
    };
    let one = vec![Handle {
        vertices: vec![3],
        transform: turn,
    }];
    let two = vec![
        Handle {
            vertices: vec![2],
            transform: RigidTransform::IDENTITY,
        },
        Handle {
            vertices: vec![3],
            transform: turn,
        },
    ];
    let smooth = serde_json::from_str::<cactus_arap::SceneSolver>(
        r#"{"energy": "smooth-rotations", "method": "multilevel", "stop": "energy-change", "weights": "uniform", "init": "laplacian"}"#,
    )
    .map(|s| cactus_arap::Scene { solver: s, ..Default::default() })
    .map(|s| (s.solver_options(), s.run_options()))
    .expect("solver settings");
    let commands = [
        (
            "mesh",
            Command::Mesh(Box::new(MeshData {
                mesh_id: 2,
                rest_pos: rest_pos.clone(),
                triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
            })),
        ),
        ("setup", setup(Default::default(), one)),
        ("setup_two_handles", setup(smooth, two)),
        (
            "transforms",
            Command::Transforms(vec![turn, RigidTransform::IDENTITY]),
        ),
        (
            "positions",
            Command::Positions {
                epoch: 4,
                positions: moved.clone(),
            },
        ),
        (
            "pose",
            Command::Pose {
                epoch: 5,
                positions: moved.clone(),
                transforms: vec![turn],
            },
        ),
        (
            "initialise",
            Command::Initialise {
                epoch: 6,
                init: Init::Laplacian,
            },
        ),
        (
            "limits",
            Command::Limits {
                stop: StopKind::EnergyChange,
                max_iterations: 500,
                tolerance: 1e-4,
            },
        ),
        ("smoothness", Command::Smoothness(0.5)),
        ("drag", Command::Drag(true)),
        ("clear", Command::Clear),
        ("ack", Command::Ack),
    ];
    let stats = IterationStats {
        energy_before: 2.0,
        energy: 1.5,
        rms_edge_error: 0.01,
        gradient_before: 3.0,
        gradient_norm: 1.0,
        accelerated: true,
        ms: 0.25,
    };
    let events = [
        (
            "ready",
            Event::Ready(Ready {
                epoch: 3,
                setup_ms: 1.0,
                factor_ms: 2.5,
                free_vertices: 2,
                unconstrained: vec![(4, 7)],
            }),
        ),
        (
            "failed",
            Event::Failed {
                epoch: 3,
                message: "handle 0: not a rotation".into(),
            },
        ),
        (
            "progress",
            Event::Progress(Box::new(Progress {
                epoch: 3,
                commands: 7,
                episode_started: true,
                energies: vec![2.0, 1.5],
                last: stats,
                episode_iterations: 2,
                converged: false,
                capped: false,
                relative_gradient: 0.3,
                positions: moved.clone(),
            })),
        ),
    ];
    let mut out: Vec<(String, Vec<u8>)> = commands
        .iter()
        .map(|(name, c)| {
            (
                format!("command_{name}"),
                input(false, &Wire::from_command(c)),
            )
        })
        .collect();
    out.extend(
        events
            .iter()
            .map(|(name, e)| (format!("event_{name}"), input(true, &Wire::from_event(e)))),
    );
    out
}

fn parse(data: &[u8]) -> Option<(bool, Wire)> {
    let (&ctl, rest) = data.split_first()?;
    let nul = rest.iter().position(|&b| b == 0).unwrap_or(rest.len());
    let meta = String::from_utf8_lossy(&rest[..nul]).into_owned();
    let rest = rest.get(nul + 1..).unwrap_or(&[]);
    let (nf, rest) = match rest {
        [a, b, rest @ ..] => (u16::from_le_bytes([*a, *b]) as usize, rest),
        _ => (0, rest),
    };
    let nf = nf.min(rest.len() / 8);
    let (floats, ints) = rest.split_at(nf * 8);
    let f64s = floats
        .as_chunks::<8>()
        .0
        .iter()
        .map(|c| f64::from_le_bytes(*c))
        .collect();
    let u32s = ints
        .as_chunks::<4>()
        .0
        .iter()
        .map(|c| u32::from_le_bytes(*c))
        .collect();
    Some((ctl & 1 == 1, Wire { meta, f64s, u32s }))
}

fn bits(w: &Wire) -> (String, Vec<u64>, Vec<u32>) {
    (
        w.meta.clone(),
        w.f64s.iter().map(|x| x.to_bits()).collect(),
        w.u32s.clone(),
    )
}

fn check_message(msg: &str) {
    assert!(
        !msg.is_empty() && !msg.contains('\n'),
        "bad message {msg:?}"
    );
}

/// The re-encoding `again` of a message decoded from `wire` used all of it, and decodes
/// (with `decode`, encoding with `encode`) to itself.
fn check_round_trip<T>(
    wire: &Wire,
    again: &Wire,
    decode: impl Fn(&Wire) -> Result<T, String>,
    encode: impl Fn(&T) -> Wire,
) {
    assert_eq!(
        again.f64s.len(),
        wire.f64s.len(),
        "floats used: {:?}",
        again.meta
    );
    assert_eq!(
        again.u32s.len(),
        wire.u32s.len(),
        "indices used: {:?}",
        again.meta
    );
    let decoded = decode(again).unwrap_or_else(|e| panic!("our own encoding fails: {e}"));
    assert_eq!(bits(&encode(&decoded)), bits(again));
}

fuzz_target!(init: write_seeds_if_asked(seeds), |data: &[u8]| {
    let Some((event, wire)) = parse(data) else {
        return;
    };
    if event {
        match wire.to_event() {
            Ok(e) => {
                let again = Wire::from_event(&e);
                check_round_trip(&wire, &again, Wire::to_event, Wire::from_event);
            }
            Err(msg) => check_message(&msg),
        }
    } else {
        match wire.to_command() {
            Ok(c) => {
                if let Command::Mesh(m) = &c {
                    assert_eq!(3 * m.rest_pos.len(), wire.f64s.len());
                }
                let again = Wire::from_command(&c);
                check_round_trip(&wire, &again, Wire::to_command, Wire::from_command);
            }
            Err(msg) => check_message(&msg),
        }
    }
});
