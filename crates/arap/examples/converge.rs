//! The convergence benchmark: iterations and wall time until a large edit settles, per
//! iteration method, natively and as wasm32-wasip1 under Node (same code):
//!
//! ```text
//! cargo run --release -p cactus-arap --example converge -- MESH [options]
//! cargo build --release -p cactus-arap --example converge --target wasm32-wasip1
//! node crates/arap/examples/run_wasi.mjs target/wasm32-wasip1/release/examples/converge.wasm MESH [options]
//! ```
//! Options:
//! - `--edit bbox` (default): the bottom 10% along the longest axis static, the top 10%
//!   one handle rotated `--degrees` (default 90) about the second axis and moved `--move`
//!   (default 0.5) × the longest extent along the third; `--edit twist`: two handles
//!   turned by ∓`--degrees`/2 about the longest axis; `--scene SCENE.json`: a scene's
//!   constraints (and energy and weights).
//! - `--methods local-global,anderson,multilevel` (default all three), `--history M`,
//!   `--energy spokes|spokes-and-rims|smooth-rotations`, `--smoothness A`, `--max-iterations N` (default 3000 per method),
//!   `--reference-iterations N` (default 6000: the long run of the default method that
//!   gives E*), `--trace` (per method, also the accelerated iterations per 100 and
//!   (E − E*)/E* at a few iterations).
//!
//! E* is the lowest energy of the reference run and of every method's run. For each
//! method it prints the iterations and milliseconds (sum of the solver's per-iteration
//! times, setup excluded) until `(E − E*)/E* ≤ 1e-2, 1e-3, 1e-4` ("-" when not reached),
//! the final energy, the RMS edge-length error, the final relative gradient norm and the
//! share of accelerated iterations. Every run starts from rest (`Init::Rest`).

use std::time::Instant;

use cactus_arap::protocol::{bbox_constraints, twist_constraints};
use cactus_arap::{
    ArapSolver, ConstraintSet, EnergyKind, Init, Method, Scene, SolverOptions, StopKind, StopRule,
};

const THRESHOLDS: [f64; 3] = [1e-2, 1e-3, 1e-4];

struct Args {
    mesh: String,
    edit: String,
    degrees: f64,
    move_fraction: f64,
    scene: Option<String>,
    methods: Vec<Method>,
    options: SolverOptions,
    max_iterations: usize,
    reference_iterations: usize,
    trace: bool,
}

fn usage() -> ! {
    eprintln!(
        "usage: converge MESH [--edit bbox|twist] [--degrees D] [--move F] [--scene SCENE.json] \
         [--methods local-global,anderson] [--history M] [--energy spokes|spokes-and-rims|smooth-rotations] [--smoothness A] \
         [--max-iterations N] [--reference-iterations N] [--trace]"
    );
    std::process::exit(2);
}

fn parse_args() -> Args {
    let mut args = std::env::args().skip(1);
    let mut out = Args {
        mesh: String::new(),
        edit: "bbox".into(),
        degrees: 90.0,
        move_fraction: 0.5,
        scene: None,
        methods: vec![Method::LocalGlobal, Method::Anderson, Method::Multilevel],
        options: SolverOptions::default(),
        max_iterations: 3000,
        reference_iterations: 6000,
        trace: false,
    };
    let num =
        |v: Option<String>| -> f64 { v.and_then(|s| s.parse().ok()).unwrap_or_else(|| usage()) };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--edit" => out.edit = args.next().unwrap_or_else(|| usage()),
            "--degrees" => out.degrees = num(args.next()),
            "--move" => out.move_fraction = num(args.next()),
            "--scene" => out.scene = Some(args.next().unwrap_or_else(|| usage())),
            "--history" => out.options.history = num(args.next()) as usize,
            "--max-iterations" => out.max_iterations = num(args.next()) as usize,
            "--reference-iterations" => out.reference_iterations = num(args.next()) as usize,
            "--energy" => {
                out.options.energy = match args.next().as_deref() {
                    Some("spokes") => EnergyKind::Spokes,
                    Some("spokes-and-rims") => EnergyKind::SpokesAndRims,
                    Some("smooth-rotations") => EnergyKind::SmoothRotations,
                    _ => usage(),
                }
            }
            "--smoothness" => {
                out.options.smoothness = match args.next().and_then(|a| a.parse().ok()) {
                    Some(a) => a,
                    None => usage(),
                }
            }
            "--trace" => out.trace = true,
            "--methods" => {
                let list = args.next().unwrap_or_else(|| usage());
                out.methods = list
                    .split(',')
                    .map(|m| {
                        serde_json::from_value(serde_json::Value::String(m.into()))
                            .unwrap_or_else(|_| usage())
                    })
                    .collect();
            }
            _ if a.starts_with("--") => usage(),
            _ if out.mesh.is_empty() => out.mesh = a,
            _ => usage(),
        }
    }
    if out.mesh.is_empty() {
        usage();
    }
    out
}

fn fail(what: &str, e: impl std::fmt::Display) -> ! {
    eprintln!("{what}: {e}");
    std::process::exit(1);
}

/// One method's run: energy, cumulative ms, RMS edge error and relative gradient per
/// iterate (entry 0 is the start).
struct Run {
    energy: Vec<f64>,
    ms: Vec<f64>,
    rms: f64,
    gradient: f64,
    accelerated: usize,
    /// Accelerated iterations per 100.
    accepted_per_100: Vec<usize>,
    setup_ms: f64,
}

fn run(
    mesh: &cactus_mesh::TriMesh,
    cons: &ConstraintSet,
    options: &SolverOptions,
    iterations: usize,
) -> Run {
    let t = Instant::now();
    let mut solver = ArapSolver::new(&mesh.positions, &mesh.triangles, cons, options)
        .unwrap_or_else(|e| fail("setup", e));
    let setup_ms = t.elapsed().as_secs_f64() * 1e3;
    let mut cur = solver.init_positions(Init::Rest);
    let rule = StopRule {
        kind: StopKind::Gradient,
        tolerance: 1e-12,
        max_iterations: iterations,
        energy_floor: 0.0,
        rotations_guard: false,
    };
    let report = solver
        .solve(&mut cur, &rule)
        .unwrap_or_else(|e| fail("solve", e));
    let mut ms = vec![0.0];
    for m in &report.iteration_ms {
        ms.push(ms[ms.len() - 1] + m);
    }
    Run {
        energy: report.energy,
        ms,
        rms: report.rms_edge_error.last().copied().unwrap_or(0.0),
        gradient: report.gradient_norm.last().copied().unwrap_or(0.0),
        accelerated: report.accelerated.iter().filter(|&&a| a).count(),
        accepted_per_100: report
            .accelerated
            .chunks(100)
            .map(|c| c.iter().filter(|&&a| a).count())
            .collect(),
        setup_ms,
    }
}

fn main() {
    let args = parse_args();
    let bytes = std::fs::read(&args.mesh).unwrap_or_else(|e| fail(&args.mesh, e));
    let mesh = cactus_mesh::load_bytes(&args.mesh, &bytes)
        .unwrap_or_else(|e| fail(&args.mesh, e))
        .mesh;
    let referenced = cactus_mesh::referenced_mask(&mesh);
    let mut options = args.options;
    let (cons, edit) = match &args.scene {
        Some(path) => {
            let text = std::fs::read_to_string(path).unwrap_or_else(|e| fail(path, e));
            let scene = Scene::from_json(&text).unwrap_or_else(|e| fail(path, e));
            let s = scene.solver_options();
            options.energy = s.energy;
            options.weights = s.weights;
            let cons = scene.constraints().unwrap_or_else(|e| fail(path, e));
            (cons, format!("scene {path}"))
        }
        None => match args.edit.as_str() {
            "bbox" => (
                bbox_constraints(
                    &mesh.positions,
                    Some(&referenced),
                    args.degrees,
                    args.move_fraction,
                ),
                format!("bbox {}° + {} extent", args.degrees, args.move_fraction),
            ),
            "twist" => (
                twist_constraints(&mesh.positions, Some(&referenced), args.degrees),
                format!("twist {}°", args.degrees),
            ),
            _ => usage(),
        },
    };
    println!(
        "mesh {} vertices {} edit {edit} energy {:?} weights {:?}",
        args.mesh,
        mesh.positions.len(),
        options.energy,
        options.weights
    );
    let reference = run(
        &mesh,
        &cons,
        &SolverOptions {
            method: Method::default(),
            ..options
        },
        args.reference_iterations,
    );
    let runs: Vec<(Method, Run)> = args
        .methods
        .iter()
        .map(|&method| {
            let o = SolverOptions { method, ..options };
            (method, run(&mesh, &cons, &o, args.max_iterations))
        })
        .collect();
    let e_star = runs
        .iter()
        .map(|(_, r)| &r.energy)
        .chain(std::iter::once(&reference.energy))
        .flat_map(|e| e.iter().copied())
        .fold(f64::INFINITY, f64::min);
    println!(
        "E* {e_star:.12e} (reference: {} iterations, final relative gradient {:.2e})",
        reference.energy.len() - 1,
        reference.gradient
    );
    println!(
        "{:<14} {:>16} {:>16} {:>16} {:>12} {:>20} {:>10} {:>9} {:>7} {:>9}",
        "method",
        "to 1e-2 it/ms",
        "to 1e-3 it/ms",
        "to 1e-4 it/ms",
        "iterations",
        "final (E-E*)/E*",
        "rms_edge",
        "rel_grad",
        "accel%",
        "setup_ms"
    );
    for (method, r) in &runs {
        let name = serde_json::to_value(method)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default();
        let cell = |t: f64| -> String {
            match r.energy.iter().position(|&e| (e - e_star) <= t * e_star) {
                Some(k) => format!("{k}/{:.0}", r.ms[k]),
                None => "-".into(),
            }
        };
        let iterations = r.energy.len() - 1;
        let last = r.energy.last().copied().unwrap_or(f64::NAN);
        println!(
            "{:<14} {:>16} {:>16} {:>16} {:>12} {:>20.3e} {:>10.3e} {:>9.2e} {:>7.1} {:>9.0}",
            name,
            cell(THRESHOLDS[0]),
            cell(THRESHOLDS[1]),
            cell(THRESHOLDS[2]),
            iterations,
            (last - e_star) / e_star,
            r.rms,
            r.gradient,
            100.0 * r.accelerated as f64 / iterations.max(1) as f64,
            r.setup_ms
        );
        if args.trace {
            println!("  accelerated per 100: {:?}", r.accepted_per_100);
            let pick = [0usize, 1, 2, 3, 5, 10, 20, 30, 50, 75, 100, 150, 200, 300];
            let gaps: Vec<String> = pick
                .iter()
                .filter(|&&k| k < r.energy.len())
                .map(|&k| format!("{k}:{:.1e}", (r.energy[k] - e_star) / e_star))
                .collect();
            println!("  (E-E*)/E*: {}", gaps.join(" "));
        }
    }
    // Exit here rather than return from main (Node 20's WASI, see `iterate`).
    std::process::exit(0);
}
