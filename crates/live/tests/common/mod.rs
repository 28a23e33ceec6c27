//! Shared test helpers: the bar demo as a live-solver setup.
#![allow(dead_code)]

use cactus_arap::{ConstraintSet, Handle, RigidTransform, RunOptions, SolverOptions};
use cactus_live::Setup;

/// The bar demo with its default anchors and handle (at rest), a cap of 500 iterations
/// and a gradient tolerance of 1e-9.
pub fn bar_setup(epoch: u64) -> Setup {
    let demo = cactus_mesh::demo::build("bar").expect("bar demo");
    Setup {
        epoch,
        cur_pos: demo.mesh.positions.clone(),
        rest_pos: demo.mesh.positions,
        triangles: demo.mesh.triangles,
        constraints: ConstraintSet {
            static_vertices: demo.static_vertices,
            handles: vec![Handle {
                vertices: demo.handle_vertices,
                transform: RigidTransform::IDENTITY,
            }],
        },
        options: SolverOptions::default(),
        run: RunOptions {
            max_iterations: 500,
            tolerance: 1e-9,
            ..RunOptions::default()
        },
    }
}
