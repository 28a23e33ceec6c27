//! `cactus deform --mesh IN --scene SCENE.json --out OUT [--report REPORT.json]`: runs the
//! ARAP solver headless on a mesh with the constraints and settings of a scene file, and
//! writes the deformed mesh (format from OUT's extension, IN's vertex order).

use std::path::Path;
use std::time::Instant;

use cactus_arap::{ArapSolver, Scene, StopRule};

use super::bench::peak_memory_bytes;
use super::{Args, CliError};

/// Runs the command.
pub fn run(args: Args) -> Result<(), CliError> {
    args.check_known(&["mesh", "scene", "out", "report"])?;
    let mesh_path = args.req("mesh")?;
    let scene_path = args.req("scene")?;
    let out_path = args.req("out")?;
    let out_format = cactus_mesh::Format::from_file_name(out_path)
        .filter(|f| f.writable())
        .ok_or_else(|| {
            CliError::new(format!(
                "{out_path}: output extension must be .obj, .off or .ply"
            ))
        })?;

    let t_total = Instant::now();
    let loaded = cactus_mesh::load_path(Path::new(mesh_path))
        .map_err(|e| CliError::new(format!("{mesh_path}: {e}")))?;
    let mesh = loaded.mesh;
    let scene_text = std::fs::read_to_string(scene_path)
        .map_err(|e| CliError::new(format!("{scene_path}: {e}")))?;
    let scene =
        Scene::from_json(&scene_text).map_err(|e| CliError::new(format!("{scene_path}: {e}")))?;
    let constraints = scene
        .constraints()
        .map_err(|e| CliError::new(format!("{scene_path}: {e}")))?;
    let options = scene.solver_options();
    let run = scene.run_options();
    run.validate()
        .map_err(|e| CliError::new(format!("{scene_path}: {e}")))?;

    let mut solver = ArapSolver::new(&mesh.positions, &mesh.triangles, &constraints, &options)
        .map_err(|e| CliError::new(format!("{scene_path}: {e}")))?;
    for c in solver.unconstrained_components() {
        eprintln!(
            "cactus deform: warning: a component of {} vertices (first {}) has no constrained \
             vertex; it is held at rest",
            c.vertices.len(),
            c.vertices.first().copied().unwrap_or(0)
        );
    }
    let mut cur = solver.init_positions(run.init);
    let rule = StopRule::for_run(&run, &options).with_energy_floor(solver.energy_floor());
    let report = solver
        .solve(&mut cur, &rule)
        .map_err(|e| CliError::new(format!("{mesh_path}: {e}")))?;

    let bytes = cactus_mesh::write(out_format, &cur, &mesh.triangles)
        .map_err(|e| CliError::new(format!("{out_path}: {e}")))?;
    std::fs::write(out_path, bytes).map_err(|e| CliError::new(format!("{out_path}: {e}")))?;

    if let Some(report_path) = args.opt("report") {
        let json = serde_json::json!({
            "mesh": mesh_path,
            "scene": scene_path,
            "out": out_path,
            "vertices": mesh.positions.len(),
            "faces": mesh.triangles.len(),
            "free_vertices": solver.free_vertex_count(),
            "energy_kind": options.energy,
            "smoothness": (options.energy == cactus_arap::EnergyKind::SmoothRotations)
                .then_some(options.smoothness),
            "surface_area": solver.surface_area(),
            "weights": options.weights,
            "init": run.init,
            "method": options.method,
            "history": options.history,
            "coarse_levels": solver.coarse_level_sizes(),
            "max_iterations": run.max_iterations,
            "stop": run.stop,
            "tolerance": run.tolerance,
            "setup_ms": solver.setup_ms(),
            "factor_ms": solver.factor_ms(),
            "factor_nnz": solver.factor_nnz(),
            "iterations": report.iterations,
            "iteration_ms": report.iteration_ms,
            "energy": report.energy,
            "gradient_norm": report.gradient_norm,
            "accelerated": report.accelerated,
            "rms_edge_error": report.rms_edge_error.last().copied(),
            "rms_edge_error_per_iteration": report.rms_edge_error,
            "converged": report.converged,
            "stopped": if report.converged { "converged" } else { "max_iterations" },
            "unconstrained_components": solver
                .unconstrained_components()
                .iter()
                .map(|c| c.vertices.clone())
                .collect::<Vec<_>>(),
            "total_ms": t_total.elapsed().as_secs_f64() * 1e3,
            "peak_memory_bytes": peak_memory_bytes(),
        });
        let text = serde_json::to_string_pretty(&json)
            .map_err(|e| CliError::new(format!("{report_path}: {e}")))?;
        std::fs::write(report_path, text)
            .map_err(|e| CliError::new(format!("{report_path}: {e}")))?;
    }
    Ok(())
}
