//! Shared test helpers: the bar demo as a live-solver mesh and setup.
#![allow(dead_code)]

use cactus_arap::{ConstraintSet, Handle, RigidTransform, RunOptions, SolverOptions};
use cactus_live::{Command, LiveSolver, MeshData, Setup};

/// The [`MeshData::mesh_id`] of [`bar_mesh`].
pub const BAR_MESH: u64 = 1;

/// The bar demo's rest shape and triangles.
pub fn bar_mesh() -> MeshData {
    let demo = cactus_mesh::demo::build("bar").expect("bar demo");
    MeshData {
        mesh_id: BAR_MESH,
        rest_pos: demo.mesh.positions,
        triangles: demo.mesh.triangles,
    }
}

/// A live solver that holds [`bar_mesh`].
pub fn live_with_bar() -> LiveSolver {
    let mut live = LiveSolver::new();
    assert!(live.handle(Command::Mesh(Box::new(bar_mesh()))).is_none());
    live
}

/// The bar demo with its default anchors and handle (at rest), a cap of 500 iterations
/// and a gradient tolerance of 1e-9, on [`bar_mesh`].
pub fn bar_setup(epoch: u64) -> Setup {
    let demo = cactus_mesh::demo::build("bar").expect("bar demo");
    Setup {
        epoch,
        mesh_id: BAR_MESH,
        cur_pos: demo.mesh.positions,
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
