//! Solver options: energy, weights, initialisation and stopping rule.

use serde::{Deserialize, Serialize};

/// Which ARAP energy to minimise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EnergyKind {
    /// Sorkine & Alexa 2007: the cell of vertex i is its one-ring of edges (spokes).
    /// Reported energy: `E = Σ_i Σ_{j∈N(i)} w_ij ‖(p'_i − p'_j) − R_i (p_i − p_j)‖²`, so each
    /// undirected edge is counted twice (once in the cell of each endpoint). Default.
    #[default]
    Spokes,
    /// Chao et al. 2010 (libigl's and CGAL's default): the cell of vertex i is every edge of
    /// every triangle incident to i. Reported energy:
    /// `E = Σ_i Σ_{t∋i} Σ_{(a,b)∈t} h_t,ab ‖e'_ab − R_i e_ab‖²` with `h_t,ab = ½ cot` of the
    /// angle of t opposite (a,b); each (triangle, edge) pair is counted three times.
    SpokesAndRims,
}

/// How edge weights are computed from the rest shape.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WeightKind {
    /// `w_ij = ½(cot α_ij + cot β_ij)`, one cotangent on boundary edges. Can be negative on
    /// obtuse triangles; then the energy is not guaranteed to decrease. The matrix is the
    /// (positive semi-definite) linear FEM stiffness matrix, but the factorization fails
    /// when a free vertex touches only zero-area triangles.
    Cotan,
    /// Cotangent weights with negative values raised to a tiny positive floor
    /// (`1e-8 ×` the mean positive weight) so that the system stays positive definite on
    /// every constrained component. Default.
    #[default]
    CotanClamped,
    /// Every edge weighs 1 (spokes); every (triangle, edge) pair weighs ½ (spokes-and-rims).
    Uniform,
}

/// The starting shape of a solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Init {
    /// Rest positions, with constrained vertices at their targets. Default.
    #[default]
    Rest,
    /// Naive Laplacian editing: one global solve with every rotation set to the identity.
    Laplacian,
}

/// Options of [`crate::ArapSolver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// Energy to minimise; default [`EnergyKind::Spokes`].
    pub energy: EnergyKind,
    /// Edge weights; default [`WeightKind::CotanClamped`].
    pub weights: WeightKind,
    /// Starting shape used by callers that start from scratch; default [`Init::Rest`].
    pub init: Init,
    /// Iteration cap of a solve; default 100.
    pub max_iterations: usize,
    /// Relative stopping tolerance: stop when `|E_k − E_{k−1}| ≤ tolerance · E_k`;
    /// default 1e-6.
    pub tolerance: f64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            energy: EnergyKind::default(),
            weights: WeightKind::default(),
            init: Init::default(),
            max_iterations: DEFAULT_MAX_ITERATIONS,
            tolerance: DEFAULT_TOLERANCE,
        }
    }
}

/// Default iteration cap of a solve.
pub const DEFAULT_MAX_ITERATIONS: usize = 100;
/// Default relative energy tolerance of a solve.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;
