//! Times the solver on one mesh with the benchmark protocol, without the CLI, so that the
//! same code can run natively and as wasm32-wasip1 under Node:
//!
//! ```text
//! cargo run --release -p cactus-arap --example iterate -- MESH [ITERATIONS] [--bits] [--energy spokes-and-rims]
//! cargo build --release -p cactus-arap --example iterate --target wasm32-wasip1
//! node crates/arap/examples/run_wasi.mjs target/wasm32-wasip1/release/examples/iterate.wasm MESH
//! ```
//! Prints setup, factorization, median and minimum per-iteration milliseconds and the final
//! energy; with `--bits`, then every energy and the final shape as the hex bits of each
//! `f64` (for comparing builds exactly). `--energy` picks the energy (default `spokes`),
//! `--method` the iteration (default `local-global`, the plain iteration timed here).

use std::io::Write;
use std::time::Instant;

use cactus_arap::protocol::{benchmark_constraints, time_iterations};
use cactus_arap::{ArapSolver, EnergyKind, Method, SolverOptions};

fn main() {
    let usage = || -> ! {
        eprintln!(
            "usage: iterate MESH [ITERATIONS] [--bits] [--energy spokes|spokes-and-rims|smooth-rotations] [--smoothness A] \
             [--method local-global|anderson|multilevel]"
        );
        std::process::exit(2);
    };
    let mut positional = Vec::new();
    let mut bits = false;
    // The plain iteration by default: this times one iteration (the accelerated methods
    // are timed to convergence by the `converge` example).
    let mut options = SolverOptions {
        method: Method::LocalGlobal,
        ..SolverOptions::default()
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--bits" => bits = true,
            "--method" => {
                options.method = match args.next().as_deref() {
                    Some("local-global") => Method::LocalGlobal,
                    Some("anderson") => Method::Anderson,
                    Some("multilevel") => Method::Multilevel,
                    _ => usage(),
                }
            }
            "--energy" => {
                options.energy = match args.next().as_deref() {
                    Some("spokes") => EnergyKind::Spokes,
                    Some("spokes-and-rims") => EnergyKind::SpokesAndRims,
                    Some("smooth-rotations") => EnergyKind::SmoothRotations,
                    _ => usage(),
                }
            }
            "--smoothness" => {
                options.smoothness = match args.next().and_then(|a| a.parse().ok()) {
                    Some(a) => a,
                    None => usage(),
                }
            }
            _ if a.starts_with("--") => usage(),
            _ => positional.push(a),
        }
    }
    let Some(path) = positional.first() else {
        usage()
    };
    let iterations: usize = match positional.get(1).map(|s| s.parse()) {
        None => 20,
        Some(Ok(k)) => k,
        Some(Err(_)) => usage(),
    };
    let loaded = match std::fs::read(path)
        .map_err(|e| e.to_string())
        .and_then(|b| cactus_mesh::load_bytes(path, &b).map_err(|e| e.to_string()))
    {
        Ok(l) => l,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    };
    let mesh = loaded.mesh;
    let referenced = cactus_mesh::referenced_mask(&mesh);
    let cons = benchmark_constraints(&mesh.positions, Some(&referenced));
    let t = Instant::now();
    let mut solver = match ArapSolver::new(&mesh.positions, &mesh.triangles, &cons, &options) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    };
    let setup_total = t.elapsed().as_secs_f64() * 1e3;
    let times = match time_iterations(&mut solver, iterations) {
        Ok(times) => times,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    };
    let (median, min) = (times.median_ms(), times.min_ms());
    let energies = &times.energies;
    let energy = energies.last().copied().unwrap_or(0.0);
    println!(
        "vertices {} setup+factor_ms {setup_total:.1} median_ms_per_iter {median:.2} min_ms_per_iter {min:.2} final_energy {energy:.17e} bits {:016x}",
        mesh.positions.len(),
        energy.to_bits()
    );
    if !bits {
        std::process::exit(0);
    }
    // For comparing builds (web/tests/solver-wasm.test.mjs): every energy, and the final
    // shape, exactly.
    let hex: Vec<String> = energies
        .iter()
        .map(|e| format!("{:016x}", e.to_bits()))
        .collect();
    println!("energies {}", hex.join(","));
    // In small writes: Node's WASI crashes on a single write of megabytes.
    let mut out = std::io::BufWriter::with_capacity(1 << 14, std::io::stdout().lock());
    let written = (|| -> std::io::Result<()> {
        write!(out, "shape")?;
        for (k, x) in solver.positions().iter().flatten().enumerate() {
            write!(
                out,
                "{}{:016x}",
                if k == 0 { ' ' } else { ',' },
                x.to_bits()
            )?;
        }
        writeln!(out)?;
        out.flush()
    })();
    if let Err(e) = written {
        eprintln!("stdout: {e}");
        std::process::exit(1);
    }
    // Exit here rather than return from main: Node 20's WASI crashes (SIGSEGV inside V8)
    // when a wasm32-wasip1 `_start` that ran faer's supernodal factorization returns.
    std::process::exit(0);
}
