//! As-Rigid-As-Possible surface deformation (Sorkine & Alexa 2007), with the
//! spokes-and-rims variant (Chao et al. 2010).
//!
//! - [`ArapSolver::new`] does the setup once per set of constrained vertices: cotangent
//!   (or uniform) weights, the Laplacian over the free vertices, and its sparse Cholesky
//!   factorization (faer, AMD ordering).
//! - [`ArapSolver::set_handle_transforms`] moves handles (right-hand side only), and
//!   [`ArapSolver::step`] runs one local (batched 3x3 SVD) + global (triangular solves)
//!   iteration warm-started from the caller's current positions.
//! - [`Scene`] is the SCENE.json format shared by the editor and the CLI.
//!
//! Points: `rest_pos` is the undeformed shape, `cur_pos` the deformed one; both are
//! n × 3 arrays of `f64` in model units. Rotations are row-major 3x3.

mod constraints;
mod error;
mod factor;
pub mod local;
mod options;
mod ordering;
pub mod protocol;
pub mod rhs;
mod scene;
mod solver;
pub mod svd3;
pub mod topology;
mod transform;
pub mod weights;

pub use constraints::{ConstraintSet, Handle, VertexRole};
pub use error::ArapError;
pub use options::{
    DEFAULT_MAX_ITERATIONS, DEFAULT_TOLERANCE, EnergyKind, Init, SolverOptions, WeightKind,
};
pub use scene::{Rotation, Scene, SceneHandle, SceneSolver};
pub use solver::{ArapSolver, IterationStats, SolveReport, UnconstrainedComponent};
pub use transform::RigidTransform;
