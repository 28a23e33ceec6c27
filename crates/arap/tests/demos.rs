//! Every demo's suggested first move (issue 16, item 10), solved as the editor solves it
//! (its default options; smooth-rotations for the blob), settles with no flipped triangle
//! and an RMS edge-length error below the demo's stated bound.

use cactus_arap::{
    ArapSolver, ConstraintSet, EnergyKind, Handle, RigidTransform, SolverOptions, StopRule,
};

#[test]
fn every_demo_settles_its_suggested_move_without_flips() {
    for name in cactus_mesh::demo::names() {
        let demo = cactus_mesh::demo::build(name).expect("demo");
        let m = demo.suggested_move;
        let transform = RigidTransform {
            rotation: RigidTransform::rotation_from_axis_degrees(m.axis, m.degrees).expect("axis"),
            translation: m.translation,
            pivot: None,
        };
        let constraints = ConstraintSet {
            static_vertices: demo.static_vertices.clone(),
            handles: vec![Handle {
                vertices: demo.handle_vertices.clone(),
                transform,
            }],
        };
        let options = SolverOptions {
            energy: if *name == "blob" {
                EnergyKind::SmoothRotations
            } else {
                SolverOptions::default().energy
            },
            ..SolverOptions::default()
        };
        let rest = &demo.mesh.positions;
        let mut solver =
            ArapSolver::new(rest, &demo.mesh.triangles, &constraints, &options).expect("solver");
        let mut cur = rest.clone();
        let report = solver
            .solve(
                &mut cur,
                &StopRule::for_run(&cactus_arap::RunOptions::default(), &options),
            )
            .expect("solve");
        let rms = report.rms_edge_error.last().copied().unwrap_or(f64::NAN);
        let flipped = cactus_mesh::flipped_triangles(rest, &cur, &demo.mesh.triangles);
        println!(
            "{name}: {} iterations, converged {}, RMS edge error {rms:.4} (bound {}), {} flipped",
            report.iterations,
            report.converged,
            m.max_rms_edge_error,
            flipped.len()
        );
        assert!(report.converged, "{name}: did not converge");
        assert!(flipped.is_empty(), "{name}: flipped triangles {flipped:?}");
        assert!(rms < m.max_rms_edge_error, "{name}: RMS edge error {rms}");
        // A visible move: the handle went somewhere.
        let moved = demo
            .handle_vertices
            .iter()
            .map(|&v| {
                let (a, b) = (rest[v as usize], cur[v as usize]);
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            })
            .fold(0.0, f64::max);
        assert!(moved > 0.05, "{name}: the handle moved {moved}");
    }
}
