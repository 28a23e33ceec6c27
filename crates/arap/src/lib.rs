//! As-Rigid-As-Possible surface deformation (Sorkine & Alexa 2007), with the
//! spokes-and-rims variant (Chao et al. 2010).
//!
//! # Use
//! - [`ArapSolver::new`] does the setup once per set of constrained vertices: weights
//!   ([`WeightKind`]), the Laplacian over the free vertices and its sparse Cholesky
//!   factorization (faer's symbolic analysis with AMD ordering; a supernodal factor's
//!   numeric factorization is this crate's, multifrontal, with its own dense kernels, a
//!   simplicial one faer's; the
//!   triangular solves are this crate's, three right-hand sides at once).
//! - [`ArapSolver::set_handle_transforms`] moves handles: only the right-hand side
//!   changes, nothing is refactorized.
//! - [`ArapSolver::iterate`] runs one local (batched 3x3 SVD) + global iteration on the
//!   solver's own current shape (set by [`ArapSolver::init_positions`] or
//!   [`ArapSolver::set_positions`], read with [`ArapSolver::positions_into`]): the loop of
//!   an interactive session, which reads the shape out only when it draws it.
//!   [`ArapSolver::step`] does the same warm-started from, and back into, the caller's
//!   positions; [`ArapSolver::solve`] iterates to convergence. All report the energy
//!   with rotations fitted to the shape ([`EnergyKind`] states the constant factor) and
//!   the RMS edge-length error.
//! - [`Scene`] is the SCENE.json format shared by the editor and the CLI.
//!
//! ```
//! use cactus_arap::{
//!     ArapSolver, ConstraintSet, Handle, Init, RigidTransform, RunOptions, SolverOptions, StopRule,
//! };
//!
//! // A strip of 8 × 2 squares in the xy plane: 9 × 3 vertices, 32 triangles.
//! let (nx, ny) = (9u32, 3u32);
//! let rest_pos: Vec<[f64; 3]> = (0..ny)
//!     .flat_map(|y| (0..nx).map(move |x| [x as f64, y as f64, 0.0]))
//!     .collect();
//! let mut triangles = Vec::new();
//! for y in 0..ny - 1 {
//!     for x in 0..nx - 1 {
//!         let v = y * nx + x;
//!         triangles.push([v, v + 1, v + nx + 1]);
//!         triangles.push([v, v + nx + 1, v + nx]);
//!     }
//! }
//! // The left column is held at rest; the right column is a handle lifted by 2 along z.
//! let column = |x: u32| (0..ny).map(|y| y * nx + x).collect::<Vec<u32>>();
//! let constraints = ConstraintSet {
//!     static_vertices: column(0),
//!     handles: vec![Handle {
//!         vertices: column(nx - 1),
//!         transform: RigidTransform { translation: [0.0, 0.0, 2.0], ..RigidTransform::IDENTITY },
//!     }],
//! };
//! let options = SolverOptions::default();
//! let mut solver = ArapSolver::new(&rest_pos, &triangles, &constraints, &options)?;
//! let mut cur_pos = solver.init_positions(Init::Rest);
//! let report = solver.solve(&mut cur_pos, &StopRule::for_run(&RunOptions::default(), &options))?;
//! assert!(report.converged);
//! // Constraints are met exactly; the free middle bends up between them.
//! assert_eq!(cur_pos[(nx - 1) as usize][2], 2.0);
//! assert_eq!(cur_pos[0], rest_pos[0]);
//! let middle = cur_pos[(nx / 2) as usize][2];
//! assert!(middle > 0.2 && middle < 1.8, "{middle}");
//! # Ok::<(), cactus_arap::ArapError>(())
//! ```
//!
//! Points: `rest_pos` is the undeformed shape, `cur_pos` the deformed one; both are
//! n × 3 arrays of `f64` in model units, in the caller's vertex numbering. Rotations are
//! row-major 3x3.
//!
//! # Behaviour on awkward input
//! - Vertices that no triangle references stay at their rest position.
//! - A mesh component without any constrained vertex is held rigidly at rest and listed in
//!   [`ArapSolver::unconstrained_components`] (so the editor keeps working while anchors
//!   are being painted); a constraint set with no vertex at all is
//!   [`ArapError::NoConstraints`].
//! - Degenerate (zero-area) triangles contribute zero cotangents; clamped weights get a
//!   tiny positive floor so the system stays positive definite.
//! - Every other bad input is a typed [`ArapError`]; nothing panics or returns NaN.
//!
//! # Determinism and speed
//! Internally the vertices are renumbered breadth-first for cache locality, with the
//! constrained vertices whose neighbours are all constrained moved to the end, where the
//! local step skips them in whole blocks (results are returned in the caller's numbering).
//! The SVD kernel runs on 16 matrices at a time (4 on wasm32) in struct-of-arrays form
//! (AVX-512/AVX2 chosen at run time on x86-64, SIMD128 on wasm32) with the same IEEE
//! operations as the scalar path and no FMA. Blocks of cells whose vertices and neighbours
//! are all constrained are fitted once per set of targets and kept (the same bits as
//! refitting them). Native and wasm32 results are bitwise identical: no kernel uses FMA,
//! each vector kernel does its scalar path's IEEE operations in the same order, and the
//! dense steps of a supernodal factor are this crate's (`front.rs`), not faer's FMA
//! kernels (`web/tests/solver-wasm.test.mjs` checks camelhead_11381, simplicial, and
//! armadillo_43k, supernodal). The `parallel` feature runs the per-vertex passes on
//! rayon over fixed chunks with per-chunk partial sums added in order, so results do not
//! depend on the thread count. Timings use `std::time::Instant`, except on wasm32-unknown-unknown where
//! [`ArapSolver::new_with_clock`] or [`ArapSolver::set_clock`] supply one (e.g.
//! `performance.now`).

#![warn(missing_docs)]

mod anderson;
#[cfg(target_arch = "x86_64")]
mod cells_x8;
mod chunks;
mod clustering;
mod constraints;
mod edge_lengths;
mod error;
mod factor;
mod fixed_blocks;
mod front;
mod lanes;
mod local;
mod multifrontal;
mod multilevel;
mod options;
mod ordering;
pub mod protocol;
mod renumbering;
mod rhs;
mod rims;
mod scene;
mod smooth_rotations;
mod solver;
mod stop_rule;
pub mod svd3;
#[cfg(test)]
mod test_rng;
mod topology;
mod transform;
mod weights;

pub use constraints::{ConstraintSet, Handle, VertexRole, handle_centroid};
pub use error::ArapError;
pub use options::{
    DEFAULT_GRADIENT_TOLERANCE, DEFAULT_HISTORY, DEFAULT_MAX_ITERATIONS, DEFAULT_SMOOTHNESS,
    DEFAULT_TOLERANCE, EnergyKind, Init, Method, RunOptions, SolverOptions, StopKind, WeightKind,
};
pub use scene::{Rotation, Scene, SceneHandle, SceneSolver};
pub use solver::{ArapSolver, IterationStats, SolveReport, UnconstrainedComponent, energy_floor};
pub use stop_rule::{Stop, StopRule, relative_gradient};
pub use transform::RigidTransform;
