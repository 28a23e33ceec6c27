//! `cactus bench --mesh FILE [--iterations 20] [--energy spokes|spokes-and-rims|smooth-rotations]
//! [--smoothness 0.02] [--weights cotan|cotan-clamped|cotan-angle-clamped|uniform] [--method local-global|anderson|multilevel]
//! [--json OUT.json]`: times the ARAP solver with
//! the benchmark protocol of `../shared/meshes/README.md` (bottom 10% of the longest axis
//! static, top 10% rotated 30° about the next axis and moved 0.15 × extent along the
//! third; median ms per iteration), next to the libigl and CGAL figures measured there.
//! The method is the plain `local-global` by default (what those figures time); another
//! method's setup (with its coarse levels), per-iteration time and peak memory are
//! reported the same way.

use std::path::Path;
use std::time::Instant;

use cactus_arap::protocol::{benchmark_constraints, time_iterations};
use cactus_arap::{ArapSolver, EnergyKind, Method, SolverOptions, WeightKind};

use super::{Args, CliError};

/// Peak resident memory of this process in bytes (`VmHWM` of `/proc/self/status`), when
/// the platform reports it.
pub(super) fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// CPU time of this process (user + system) in milliseconds, from `/proc/self/stat`
/// (clock ticks of 10 ms), when the platform reports it.
fn cpu_time_ms() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name, which is in parentheses and may contain spaces.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) * 10.0)
}

/// Parses an energy name as written in SCENE.json.
pub(super) fn parse_energy(s: &str) -> Result<EnergyKind, CliError> {
    serde_json::from_value(serde_json::Value::String(s.to_string())).map_err(|_| {
        CliError::new(format!(
            "--energy: `{s}` is not one of spokes, spokes-and-rims, smooth-rotations"
        ))
    })
}

/// Parses a method name as written in SCENE.json.
pub(super) fn parse_method(s: &str) -> Result<Method, CliError> {
    serde_json::from_value(serde_json::Value::String(s.to_string())).map_err(|_| {
        CliError::new(format!(
            "--method: `{s}` is not one of local-global, anderson, multilevel"
        ))
    })
}

/// Parses a weight name as written in SCENE.json.
pub(super) fn parse_weights(s: &str) -> Result<WeightKind, CliError> {
    serde_json::from_value(serde_json::Value::String(s.to_string())).map_err(|_| {
        CliError::new(format!(
            "--weights: `{s}` is not one of cotan, cotan-clamped, cotan-angle-clamped, uniform"
        ))
    })
}

/// The peers' figures from `../shared/meshes/README.md`:
/// (file stem, libigl precompute s, libigl ms/iter, CGAL ms/iter).
const PEERS: [(&str, f64, f64, f64); 6] = [
    ("cactus_survey_5k", 0.064, 4.6, 3.9),
    ("dino_14k", 0.15, 11.6, 12.0),
    ("armadillo_43k", 0.57, 39.0, 65.0),
    ("igea_134k", 2.3, 148.0, 215.0),
    ("arm_200k", 3.5, 244.0, 440.0),
    ("arm_1m", 34.7, 1445.0, 2438.0),
];

/// Runs the benchmark.
pub fn run(args: Args) -> Result<(), CliError> {
    args.check_known(&[
        "mesh",
        "iterations",
        "energy",
        "smoothness",
        "weights",
        "method",
        "json",
    ])?;
    let mesh_path = args.req("mesh")?;
    let iterations: usize = args.parse_or("iterations", 20)?;
    let energy = args
        .opt("energy")
        .map(parse_energy)
        .transpose()?
        .unwrap_or_default();
    let smoothness: f64 = args.parse_or("smoothness", cactus_arap::DEFAULT_SMOOTHNESS)?;
    let weights = args
        .opt("weights")
        .map(parse_weights)
        .transpose()?
        .unwrap_or_default();
    let method = args
        .opt("method")
        .map(parse_method)
        .transpose()?
        .unwrap_or(Method::LocalGlobal);

    let t_load = Instant::now();
    let loaded = cactus_mesh::load_path(Path::new(mesh_path))
        .map_err(|e| CliError::new(format!("{mesh_path}: {e}")))?;
    let load_ms = t_load.elapsed().as_secs_f64() * 1e3;
    let mesh = loaded.mesh;
    let referenced = cactus_mesh::referenced_mask(&mesh);
    let constraints = benchmark_constraints(&mesh.positions, Some(&referenced));
    // Time per plain iteration (the protocol the libigl and CGAL figures use); the
    // convergence benchmark (`converge` example) compares the methods.
    let options = SolverOptions {
        energy,
        smoothness,
        weights,
        method,
        ..SolverOptions::default()
    };
    let t_setup = Instant::now();
    let mut solver = ArapSolver::new(&mesh.positions, &mesh.triangles, &constraints, &options)
        .map_err(|e| CliError::new(format!("{mesh_path}: {e}")))?;
    let total_setup_ms = t_setup.elapsed().as_secs_f64() * 1e3;
    // The editor's loop: iterations on the solver's own shape, read out when drawn.
    let cpu0 = cpu_time_ms();
    let times = time_iterations(&mut solver, iterations)
        .map_err(|e| CliError::new(format!("{mesh_path}: {e}")))?;
    let med = times.median_ms();
    let cpu_per_iter = match (cpu0, cpu_time_ms()) {
        (Some(a), Some(b)) if iterations > 0 => Some((b - a) / iterations as f64),
        _ => None,
    };
    let peak = peak_memory_bytes();
    let stem = Path::new(mesh_path)
        .file_name()
        .and_then(|s| s.to_str())
        .map(|s| s.split('.').next().unwrap_or(s).to_string())
        .unwrap_or_default();
    let peer = PEERS.iter().find(|p| p.0 == stem);

    println!("mesh             {mesh_path}");
    println!(
        "vertices         {}  faces {}  free {}",
        mesh.positions.len(),
        mesh.triangles.len(),
        solver.free_vertex_count()
    );
    if energy == cactus_arap::EnergyKind::SmoothRotations {
        println!("energy/weights   {energy:?} (smoothness {smoothness}) / {weights:?}");
    } else {
        println!("energy/weights   {energy:?} / {weights:?}");
    }
    println!(
        "method           {method:?} (coarse levels {:?})",
        solver.coarse_level_sizes()
    );
    println!("load_ms          {load_ms:.1}");
    println!("setup_ms         {:.1}", solver.setup_ms());
    println!("factor_ms        {:.1}", solver.factor_ms());
    println!("setup+factor_ms  {total_setup_ms:.1}");
    println!("factor_nnz       {}", solver.factor_nnz());
    println!("median ms/iter   {med:.2}  ({iterations} iterations)");
    if let Some(c) = cpu_per_iter {
        println!("cpu ms/iter      {c:.2}  (mean process CPU time, 10 ms ticks)");
    }
    if let (Some(first), Some(last)) = (times.energies.first(), times.energies.last()) {
        println!("energy           {first:.6e} -> {last:.6e}");
    }
    match peak {
        Some(p) => println!("peak memory      {:.1} MB", p as f64 / 1e6),
        None => println!("peak memory      unknown"),
    }
    if let Some((_, pre, igl, cgal)) = peer {
        println!(
            "peers            libigl precompute {pre} s, {igl} ms/iter; CGAL {cgal} ms/iter \
             (speed-up vs libigl {:.1}x, vs CGAL {:.1}x)",
            igl / med,
            cgal / med
        );
    }
    if let Some(out) = args.opt("json") {
        let json = serde_json::json!({
            "mesh": mesh_path,
            "vertices": mesh.positions.len(),
            "faces": mesh.triangles.len(),
            "free_vertices": solver.free_vertex_count(),
            "energy_kind": energy,
            "smoothness": (energy == cactus_arap::EnergyKind::SmoothRotations).then_some(smoothness),
            "weights": weights,
            "method": method,
            "coarse_levels": solver.coarse_level_sizes(),
            "load_ms": load_ms,
            "setup_ms": solver.setup_ms(),
            "factor_ms": solver.factor_ms(),
            "setup_and_factor_ms": total_setup_ms,
            "factor_nnz": solver.factor_nnz(),
            "iterations": iterations,
            "iteration_ms": times.ms,
            "median_iteration_ms": med,
            "cpu_ms_per_iteration": cpu_per_iter,
            "energy": times.energies,
            "peak_memory_bytes": peak,
            "libigl_ms_per_iter": peer.map(|p| p.2),
            "cgal_ms_per_iter": peer.map(|p| p.3),
            "libigl_precompute_s": peer.map(|p| p.1),
        });
        let text = serde_json::to_string_pretty(&json)
            .map_err(|e| CliError::new(format!("--json: {e}")))?;
        std::fs::write(out, text).map_err(|e| CliError::new(format!("{out}: {e}")))?;
    }
    Ok(())
}
