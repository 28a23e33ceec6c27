//! A live drag without the editor: the time from mouse-up until the shape has settled, per
//! iteration method, natively or as wasm32-wasip1 under Node (as `converge`):
//!
//! ```text
//! cargo run --release -p cactus-arap --example drag -- MESH [--frames F] [--frame-ms B] [--degrees D] [--move M] [--methods ...]
//! ```
//! The bbox edit of `converge` (default 90° and 0.5 × the extent) is reached over `F`
//! frames (default 60), the handle moved a step per frame as a gizmo drag moves it, with
//! `B` ms of iterations per frame (default 8, at least one iteration), as the live solver
//! runs them. After the last frame ("mouse-up") it iterates until the live stopping rule
//! holds (relative gradient ≤ 1e-3 from the start of the drag, as `cactus-live` measures
//! it) or 20 000 iterations. Prints, per method, the iterations and ms after mouse-up, the
//! longest single iteration during the drag (a stall the user would feel) and the energy
//! gap to the best energy of all methods at mouse-up and at the end.

use std::time::Instant;

use cactus_arap::protocol::bbox_constraints;
use cactus_arap::{ArapSolver, Init, Method, RigidTransform, SolverOptions, Stop, StopRule};

fn fail(what: &str, e: impl std::fmt::Display) -> ! {
    eprintln!("{what}: {e}");
    std::process::exit(1);
}

struct Outcome {
    method: Method,
    drag_iterations: usize,
    longest_ms: f64,
    energy_at_release: f64,
    after_iterations: usize,
    after_ms: f64,
    converged: bool,
    energy: f64,
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut mesh_path = None;
    let (mut frames, mut frame_ms, mut degrees, mut move_fraction) = (60usize, 8.0f64, 90.0, 0.5);
    let mut methods = vec![Method::LocalGlobal, Method::Anderson, Method::Multilevel];
    let num = |v: Option<String>| -> f64 {
        v.and_then(|s| s.parse().ok())
            .unwrap_or_else(|| fail("arguments", "expected a number"))
    };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--frames" => frames = num(args.next()) as usize,
            "--frame-ms" => frame_ms = num(args.next()),
            "--degrees" => degrees = num(args.next()),
            "--move" => move_fraction = num(args.next()),
            "--methods" => {
                methods = args
                    .next()
                    .unwrap_or_default()
                    .split(',')
                    .map(|m| {
                        serde_json::from_value(serde_json::Value::String(m.into()))
                            .unwrap_or_else(|e| fail("--methods", e))
                    })
                    .collect()
            }
            _ if a.starts_with("--") => fail("arguments", format!("unknown option {a}")),
            _ => mesh_path = Some(a),
        }
    }
    let Some(path) = mesh_path else {
        fail(
            "usage",
            "drag MESH [--frames F] [--frame-ms B] [--degrees D] [--move M] [--methods ...]",
        )
    };
    let bytes = std::fs::read(&path).unwrap_or_else(|e| fail(&path, e));
    let mesh = cactus_mesh::load_bytes(&path, &bytes)
        .unwrap_or_else(|e| fail(&path, e))
        .mesh;
    let referenced = cactus_mesh::referenced_mask(&mesh);
    let frame_transform = |t: f64| -> RigidTransform {
        let c = bbox_constraints(
            &mesh.positions,
            Some(&referenced),
            t * degrees,
            t * move_fraction,
        );
        c.handles
            .first()
            .map_or(RigidTransform::IDENTITY, |h| h.transform)
    };
    let cons = bbox_constraints(&mesh.positions, Some(&referenced), 0.0, 0.0);
    let mut outcomes = Vec::new();
    for &method in &methods {
        let options = SolverOptions {
            method,
            ..SolverOptions::default()
        };
        let mut solver = ArapSolver::new(&mesh.positions, &mesh.triangles, &cons, &options)
            .unwrap_or_else(|e| fail("setup", e));
        solver.init_positions(Init::Rest);
        let rule = StopRule::for_run(&cactus_arap::RunOptions::default(), &options)
            .with_energy_floor(solver.energy_floor());
        let mut gradient_ref = 0.0f64;
        let mut longest_ms = 0.0f64;
        let mut drag_iterations = 0;
        let mut energy = 0.0;
        for f in 1..=frames {
            solver
                .set_handle_transforms(&[frame_transform(f as f64 / frames as f64)])
                .unwrap_or_else(|e| fail("move", e));
            let start = Instant::now();
            let mut first = true;
            loop {
                let s = solver.iterate().unwrap_or_else(|e| fail("iterate", e));
                if first {
                    gradient_ref = gradient_ref.max(s.gradient_before);
                    first = false;
                }
                longest_ms = longest_ms.max(s.ms);
                drag_iterations += 1;
                energy = s.energy;
                if start.elapsed().as_secs_f64() * 1e3 >= frame_ms {
                    break;
                }
            }
        }
        let energy_at_release = energy;
        let released = Instant::now();
        let mut after_iterations = 0;
        let converged = loop {
            let s = solver.iterate().unwrap_or_else(|e| fail("iterate", e));
            after_iterations += 1;
            energy = s.energy;
            if let Some(stop) = rule.check(after_iterations, &s, gradient_ref) {
                break stop == Stop::Converged;
            }
            if after_iterations >= 20_000 {
                break false;
            }
        };
        outcomes.push(Outcome {
            method,
            drag_iterations,
            longest_ms,
            energy_at_release,
            after_iterations,
            after_ms: released.elapsed().as_secs_f64() * 1e3,
            converged,
            energy,
        });
    }
    let best = outcomes
        .iter()
        .map(|o| o.energy)
        .fold(f64::INFINITY, f64::min);
    println!(
        "mesh {path} vertices {} drag {degrees}° + {move_fraction} extent over {frames} frames of {frame_ms} ms",
        mesh.positions.len()
    );
    println!(
        "{:<14} {:>10} {:>12} {:>18} {:>14} {:>12} {:>10} {:>16}",
        "method",
        "drag_its",
        "longest_ms",
        "gap at release",
        "after_its",
        "after_ms",
        "converged",
        "final gap"
    );
    for o in &outcomes {
        let name = serde_json::to_value(o.method)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default();
        println!(
            "{:<14} {:>10} {:>12.1} {:>18.3e} {:>14} {:>12.0} {:>10} {:>16.3e}",
            name,
            o.drag_iterations,
            o.longest_ms,
            (o.energy_at_release - best) / best,
            o.after_iterations,
            o.after_ms,
            o.converged,
            (o.energy - best) / best
        );
    }
    std::process::exit(0);
}
