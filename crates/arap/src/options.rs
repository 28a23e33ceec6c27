//! Options: what a solver is built with ([`SolverOptions`]: energy, weights, method) and
//! how a run goes ([`RunOptions`]: initialisation and stopping rule).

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
    /// Smoothed-rotation ARAP (Levi & Gotsman 2014, CGAL's `SRE_ARAP`): the spokes energy
    /// plus a bending term that penalises the difference of neighbouring rotations,
    /// `E = E_spokes + α·A·Σ_i Σ_{j∈N(i)} b_ij ‖R_i − R_j‖²_F` with
    /// `b_ij = (1/d_i + 1/d_j)/4` (`d_i` the number of neighbours of i), `A` the rest
    /// surface area and `α` = [`SolverOptions::smoothness`]. Removes the creases and folds
    /// that plain ARAP leaves near small handles on smooth shapes. The bending weight is
    /// CGAL's `α·A/d_i` made symmetric (they agree wherever neighbours have the same
    /// valence), so that the local step minimises one energy; see `smooth_rotations.rs`.
    /// The system matrix is that of [`EnergyKind::Spokes`]; at `α = 0` the results are
    /// bitwise the spokes energy's.
    SmoothRotations,
}

impl EnergyKind {
    /// Whether the energy is the spokes energy plus, possibly, the bending term (the
    /// same weights, matrix and right-hand side).
    pub fn is_spokes_based(self) -> bool {
        matches!(self, EnergyKind::Spokes | EnergyKind::SmoothRotations)
    }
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
    /// CGAL's `Cotangent_weight`: each half-cotangent raised to 0 before they are summed
    /// (`w_ij = ½ max(0, cot α_ij) + ½ max(0, cot β_ij)`); edges whose sum is 0 get the
    /// floor of [`WeightKind::CotanClamped`]. For comparisons with CGAL; for
    /// spokes-and-rims it is [`WeightKind::CotanClamped`] (whose triangle weights are
    /// already clamped one by one).
    CotanAngleClamped,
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

/// How the solver iterates. Either way an "iteration" is one local step (rotations fitted
/// to the shape) and one global solve (the shape for those rotations), so iteration
/// counts compare.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Sorkine & Alexa's plain local-global iteration, exactly as in the paper.
    LocalGlobal,
    /// Default. Local-global accelerated by Anderson mixing of the last
    /// [`SolverOptions::history`] iterates (Peng et al. 2018), with an energy safeguard: a
    /// mixed shape whose energy is not below the last accepted one is replaced by the
    /// plain step, so the energy after each iteration still never rises. Converges to the
    /// minimum that `local-global` converges to (measured on every mesh of the
    /// convergence benchmark), 2 to 14 times sooner.
    #[default]
    Anderson,
    /// [`Method::Anderson`] on the mesh, started at each new edit from a coarse
    /// level: the mesh clustered into a graph about 4 times smaller, ARAP solved there
    /// (recursively coarsened while over 4 000 free nodes; each coarse solve costs at most
    /// about 25 mesh iterations), its rotations carried to the vertices and one global
    /// solve. The coarse start is taken only when it lowers the energy, so the energy
    /// still never rises, and the iterations converge to a minimum of the mesh's own
    /// energy (a fixed point of `local-global`; for large edits possibly another local
    /// minimum than `local-global` from rest settles in, see the crate docs). Meshes
    /// under 4 000 free vertices have no coarse level (then this is `anderson`). Much
    /// faster than `anderson` for a large bend of one handle on a large mesh (and there
    /// it found lower minima), slower for twists; see the README's table. With
    /// [`EnergyKind::SmoothRotations`] at a positive smoothness it runs as `anderson`
    /// (the coarse start, from the plain spokes energy, led to far higher minima).
    Multilevel,
}

/// When a solve stops (besides the iteration cap).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopKind {
    /// Default: the gradient of the energy over the free vertices, after the local step,
    /// has fallen to `tolerance` × its value at the start of the solve. Does not stop on
    /// slow progress.
    #[default]
    Gradient,
    /// The relative energy change of one iteration `|E_k − E_{k−1}| ≤ tolerance · E_k`
    /// (the rule of earlier versions; it stops early on large meshes, where the energy
    /// falls slowly long before the shape has settled).
    EnergyChange,
}

impl StopKind {
    /// The default tolerance of the rule.
    pub fn default_tolerance(self) -> f64 {
        match self {
            StopKind::Gradient => DEFAULT_GRADIENT_TOLERANCE,
            StopKind::EnergyChange => DEFAULT_TOLERANCE,
        }
    }
}

/// What [`crate::ArapSolver`] is built with: the energy and its parameters, and the
/// iteration method. The factorization depends on `energy` and `weights` only (the
/// editor refactorizes when they change); `smoothness` and `history` change without one
/// ([`crate::ArapSolver::set_smoothness`]); `method` decides whether a coarse level is
/// built. How long a run goes on is [`RunOptions`], which the solver never reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// Energy to minimise; default [`EnergyKind::Spokes`].
    pub energy: EnergyKind,
    /// Edge weights; default [`WeightKind::CotanClamped`].
    pub weights: WeightKind,
    /// Stiffness `α` of the bending term of [`EnergyKind::SmoothRotations`] (finite,
    /// ≥ 0; default [`DEFAULT_SMOOTHNESS`], CGAL's). Scale-free: the term is multiplied
    /// by the rest surface area. Ignored by the other energies. Changing it
    /// ([`crate::ArapSolver::set_smoothness`]) needs no new factorization.
    pub smoothness: f64,
    /// Iteration method; default [`Method::Anderson`].
    pub method: Method,
    /// History length `m` of [`Method::Anderson`] and [`Method::Multilevel`] (1 to 16;
    /// default 6): the number of
    /// past iterates mixed. Memory: `2m + 2` vectors of 3 × (free vertices) `f64`.
    pub history: usize,
}

impl SolverOptions {
    /// Checks the ranges: `history` in 1..=16, `smoothness` finite and not negative.
    pub fn validate(&self) -> Result<(), crate::ArapError> {
        if !(1..=crate::anderson::MAX_HISTORY).contains(&self.history) {
            return Err(crate::ArapError::InvalidOption {
                option: "history",
                detail: format!(
                    "{} is outside 1 to {}",
                    self.history,
                    crate::anderson::MAX_HISTORY
                ),
            });
        }
        check_smoothness(self.smoothness)
    }
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            energy: EnergyKind::default(),
            weights: WeightKind::default(),
            smoothness: DEFAULT_SMOOTHNESS,
            method: Method::default(),
            history: DEFAULT_HISTORY,
        }
    }
}

/// How a run of iterations starts and when it ends: read by the callers that run a
/// solve (`cactus deform`, the live solver, [`crate::StopRule::for_run`]), never by
/// [`crate::ArapSolver`] itself, and changed without a new setup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// Starting shape of a run from scratch; default [`Init::Rest`].
    pub init: Init,
    /// Iteration cap (a safety limit); default [`DEFAULT_MAX_ITERATIONS`].
    pub max_iterations: usize,
    /// Stopping rule; default [`StopKind::Gradient`].
    pub stop: StopKind,
    /// Tolerance of the stopping rule; default [`StopKind::default_tolerance`].
    pub tolerance: f64,
}

impl RunOptions {
    /// Checks the ranges: `tolerance` finite and not negative.
    pub fn validate(&self) -> Result<(), crate::ArapError> {
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(crate::ArapError::InvalidOption {
                option: "tolerance",
                detail: format!("{} is not a finite number ≥ 0", self.tolerance),
            });
        }
        Ok(())
    }
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            init: Init::default(),
            max_iterations: DEFAULT_MAX_ITERATIONS,
            stop: StopKind::default(),
            tolerance: StopKind::default().default_tolerance(),
        }
    }
}

/// Checks a [`SolverOptions::smoothness`]: finite and not negative.
pub(crate) fn check_smoothness(smoothness: f64) -> Result<(), crate::ArapError> {
    if smoothness.is_finite() && smoothness >= 0.0 {
        Ok(())
    } else {
        Err(crate::ArapError::InvalidOption {
            option: "smoothness",
            detail: format!("{smoothness} is not a finite number ≥ 0"),
        })
    }
}

/// Default iteration cap of a solve: a safety limit, not a stopping rule.
pub const DEFAULT_MAX_ITERATIONS: usize = 10_000;
/// Default relative energy change of [`StopKind::EnergyChange`].
pub const DEFAULT_TOLERANCE: f64 = 1e-6;
/// Default relative gradient norm of [`StopKind::Gradient`].
pub const DEFAULT_GRADIENT_TOLERANCE: f64 = 1e-3;
/// Default [`SolverOptions::smoothness`]: CGAL's default `α` of `SRE_ARAP`.
pub const DEFAULT_SMOOTHNESS: f64 = 0.02;
/// Default history length of [`Method::Anderson`].
pub const DEFAULT_HISTORY: usize = 6;
