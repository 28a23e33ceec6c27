//! The ARAP solver: setup (weights, matrix, factorization) once per constrained vertex
//! set, then cheap local/global iterations whose handle targets can move between steps.
//!
//! `setup.rs` builds a solver, `steps.rs` holds the local and global steps, and
//! `accelerate.rs` what Anderson mixing and the coarse start add to them.

use crate::renumbering::Renumbering;

mod accelerate;
mod classes;
mod coupling;
mod setup;
mod steps;
mod validity;

use accelerate::AndersonState;
use classes::VertexClasses;
use coupling::Coupling;
pub(crate) use setup::Source;
use validity::{RhsState, Validity};

use crate::anderson::Anderson;
use crate::constraints::{ConstraintSet, VertexRole};
use crate::edge_lengths::EdgeLengths;
use crate::error::ArapError;
use crate::factor::Factor;
use crate::fixed_blocks::FixedBlocks;
use crate::local::{self, LocalSums, SpokesRest};
use crate::multilevel::Hierarchy;
use crate::options::{EnergyKind, Init, Method, SolverOptions};
use crate::ordering;
use crate::rhs::{Rhs, Sent};
use crate::rims::Folded;
use crate::smooth_rotations::SmoothRotations;
use crate::stop_rule::{Stop, StopRule, relative_gradient};
use crate::topology::{self, Csr};
use crate::transform::RigidTransform;
use crate::weights;

/// Statistics of one local/global iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationStats {
    /// Energy of the input shape (constraints at their targets) with fitted rotations.
    pub energy_before: f64,
    /// Energy of the output shape with rotations fitted to it (units: model units², with the
    /// constant factor stated in [`EnergyKind`]).
    pub energy: f64,
    /// Relative RMS edge-length error of the output shape, `√(mean(((l − l')/l)²))`.
    pub rms_edge_error: f64,
    /// Norm of the energy's gradient over the free vertices at the input shape, after
    /// the local step (rotations fitted): `‖L x − b(R)‖` over the free rows, in model
    /// units × weight units. Only ratios of it are meaningful (see [`StopRule`]).
    pub gradient_before: f64,
    /// The same at the output shape.
    pub gradient_norm: f64,
    /// Whether the output is an accelerated (mixed) step; `false` for a plain
    /// local-global step, which [`Method::Anderson`] takes when it has no history or
    /// when the mixed shape would not have lowered the energy.
    pub accelerated: bool,
    /// Wall time of the iteration in milliseconds (0 where no clock is available, see
    /// [`ArapSolver::set_clock`]).
    pub ms: f64,
}

/// Result of [`ArapSolver::solve`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// Iterations run.
    pub iterations: usize,
    /// Energy per iterate: entry 0 is the initial shape, then one entry per iteration
    /// (length `iterations + 1`).
    pub energy: Vec<f64>,
    /// Wall time of each iteration in ms (length `iterations`).
    pub iteration_ms: Vec<f64>,
    /// RMS edge-length error after each iteration (length `iterations`).
    pub rms_edge_error: Vec<f64>,
    /// Gradient norm per iterate relative to the initial shape's (entry 0 is 1, or 0 when
    /// the start is already a minimum; length `iterations + 1`).
    pub gradient_norm: Vec<f64>,
    /// Whether each iteration took an accelerated step (length `iterations`).
    pub accelerated: Vec<bool>,
    /// Whether the stopping rule held (rather than the iteration cap ending the run).
    pub converged: bool,
}

/// A mesh component with no constrained vertex. Its vertices are held rigidly at their
/// rest positions (treated as fixed), so the rest of the mesh can still be solved.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnconstrainedComponent {
    /// The component's vertices, in increasing order.
    pub vertices: Vec<u32>,
}

/// Handle data resolved at setup.
#[derive(Clone, Debug)]
struct HandleData {
    vertices: Vec<u32>,
    centroid: [f64; 3],
    transform: RigidTransform,
}

enum EnergyData {
    Spokes { rest: SpokesRest, rhs: Rhs },
    Rims { folded: Folded, rhs: Rhs },
}

fn default_clock() -> Option<fn() -> f64> {
    #[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
    {
        fn now() -> f64 {
            use std::sync::OnceLock;
            use std::time::Instant;
            static START: OnceLock<Instant> = OnceLock::new();
            START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1e3
        }
        Some(now)
    }
    #[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
    {
        None
    }
}

/// A prefactorized ARAP problem. Owns all its data (`Send + 'static`).
///
/// Typical use: `new` once per set of constrained vertices and `init_positions` (or
/// `set_positions`), then per frame `set_handle_transforms` followed by one or more
/// `iterate`s, each warm-started from the last, and `positions_into` when the shape is
/// drawn. `step` does one iteration on a caller-owned `cur_pos`; `solve` iterates until
/// convergence.
pub struct ArapSolver {
    options: SolverOptions,
    /// The rest shape, internal numbering (n × 3).
    rest_int: Vec<[f64; 3]>,
    /// Between the caller's vertex numbering and the internal one.
    numbering: Renumbering,
    /// The current shape, internal numbering (n × 3).
    cur_int: Vec<[f64; 3]>,
    /// Free and constrained vertices, and each vertex's role.
    classes: VertexClasses,
    /// The target of each constrained vertex (`classes.constrained` order).
    targets: Vec<[f64; 3]>,
    handles: Vec<HandleData>,
    unconstrained: Vec<UnconstrainedComponent>,
    adj: Csr,
    w: Vec<f64>,
    /// The free rows' coupling to the constrained vertices.
    coupling: Coupling,
    edges: EdgeLengths,
    energy: EnergyData,
    factor: Factor,
    /// Fitted rotations per vertex (row-major), read by `global` when it assembles the
    /// right-hand side itself; serial solvers feed the right-hand side from the
    /// local pass instead and do not store them (see [`local::BlockSink::needs_rot`]).
    rot: Vec<[f64; 9]>,
    partials: Vec<LocalSums>,
    b: Vec<[f64; 3]>,
    x: Vec<crate::factor::Row>,
    fac_vertex: Vec<u32>,
    last_energy: f64,
    /// Which of the derived data above and below match the current inputs.
    valid: Validity,
    /// Blocks whose cells hold only constrained vertices (see [`FixedBlocks`]).
    fixed: FixedBlocks,
    /// Gradient norm of the current shape, valid with `valid.fitted`.
    last_gradient: f64,
    /// Anderson mixing over the free rows in factor order (3 values per row), with its
    /// work vectors: the accepted iterate, its plain step, the mixed point.
    anderson: Option<AndersonState>,
    /// The coarse level of [`Method::Multilevel`], when the problem has one.
    hierarchy: Option<Hierarchy>,
    /// Whether the local pass also stores the rotations in `rot` (a coarse level's, read
    /// by the finer level).
    store_rotations: bool,
    /// The bending term of [`EnergyKind::SmoothRotations`] when its smoothness is
    /// positive (then `rot` is the rotation state the local step updates in place).
    smooth: Option<SmoothRotations>,
    /// Rest surface area (model units²): the scale of the bending term.
    area: f64,
    /// The rotations an iteration started from, kept while a mixed shape or a coarse
    /// start is tried with the smooth-rotations energy (restored when it is rejected).
    rot_saved: Vec<[f64; 9]>,
    /// Mean rest edge length (model units): the weight of the rotations against the
    /// positions when Anderson mixes both (smooth-rotations energy).
    rot_scale: f64,
    setup_ms: f64,
    factor_ms: f64,
    clock: Option<fn() -> f64>,
}

/// The identity rotation, row-major.
const IDENTITY: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

impl std::fmt::Debug for ArapSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArapSolver")
            .field("vertices", &self.rest_int.len())
            .field("free_vertices", &self.classes.free.len())
            .field("factor_nnz", &self.factor.nnz())
            .finish()
    }
}

impl ArapSolver {
    /// Replaces the clock used for timings (milliseconds, any origin). On
    /// wasm32-unknown-unknown there is none by default; pass e.g. `performance.now`.
    pub fn set_clock(&mut self, clock: fn() -> f64) {
        self.clock = Some(clock);
    }

    fn now(&self) -> f64 {
        self.clock.map_or(0.0, |c| c())
    }

    /// The options the solver was built with (with the smoothness last set by
    /// [`ArapSolver::set_smoothness`]).
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Sets the bending stiffness `α` of [`EnergyKind::SmoothRotations`] (finite, ≥ 0)
    /// without a new factorization: the system matrix does not depend on it. The next
    /// iteration refits the rotations (from the current ones) and the acceleration
    /// history is cleared. With the other energies the value is only stored. Fails with
    /// [`ArapError::InvalidOption`] on a negative or non-finite value (nothing changes).
    pub fn set_smoothness(&mut self, smoothness: f64) -> Result<(), ArapError> {
        crate::options::check_smoothness(smoothness)?;
        if smoothness.to_bits() == self.options.smoothness.to_bits() {
            return Ok(());
        }
        self.options.smoothness = smoothness;
        // Coarse levels (graphs, no area) always run the plain spokes energy.
        if self.options.energy == EnergyKind::SmoothRotations && self.area > 0.0 {
            let had = self.smooth.is_some();
            self.smooth =
                (smoothness > 0.0).then(|| SmoothRotations::new(&self.adj, self.area, smoothness));
            if had != self.smooth.is_some() {
                self.build_hierarchy();
                self.anderson = AndersonState::for_problem(
                    &self.options,
                    self.fac_vertex.len(),
                    self.rest_int.len(),
                    self.smooth.is_some(),
                );
            }
            self.valid.rotations_replaced();
            self.reset_acceleration();
        }
        Ok(())
    }

    /// The coarse level of [`Method::Multilevel`], when the method asks for it and the
    /// bending term is off. With the smooth-rotations energy the coarse start (from the
    /// plain spokes energy of the cluster graph) led armadillo_43k's bbox edit into a
    /// minimum 4 times higher than the one `anderson` reaches, so there the method runs
    /// as `anderson`.
    fn build_hierarchy(&mut self) {
        self.hierarchy = None;
        if self.options.method != Method::Multilevel || self.smooth.is_some() {
            return;
        }
        let centroids: Vec<[f64; 3]> = self.handles.iter().map(|h| h.centroid).collect();
        self.hierarchy = Hierarchy::new(
            &self.rest_int,
            &self.adj,
            &self.w,
            &self.classes.roles_int,
            &centroids,
            &self.options,
        );
        self.valid.new_edit = true;
    }

    /// Rest surface area `A` (model units²), the scale of the smooth-rotations energy's
    /// bending term; 0 for a coarse level.
    pub fn surface_area(&self) -> f64 {
        self.area
    }

    /// Number of vertices n.
    pub fn vertex_count(&self) -> usize {
        self.rest_int.len()
    }

    /// Rest positions, n × 3, in the caller's vertex numbering (a copy: the solver keeps
    /// them in its internal order).
    pub fn rest_positions(&self) -> Vec<[f64; 3]> {
        self.numbering.to_input(&self.rest_int)
    }

    /// Role of every vertex (input numbering), length n.
    pub fn roles(&self) -> &[VertexRole] {
        &self.classes.roles_input
    }

    /// Number of unknowns of the global solve.
    pub fn free_vertex_count(&self) -> usize {
        self.classes.free.len()
    }

    /// Stored entries of the Cholesky factor.
    pub fn factor_nnz(&self) -> usize {
        self.factor.nnz()
    }

    /// Milliseconds spent on validation, weights and matrix assembly in `new`.
    pub fn setup_ms(&self) -> f64 {
        self.setup_ms
    }

    /// Milliseconds spent on the symbolic + numeric factorization in `new`.
    pub fn factor_ms(&self) -> f64 {
        self.factor_ms
    }

    /// Components without a constrained vertex (held rigidly at rest). Empty normally.
    pub fn unconstrained_components(&self) -> &[UnconstrainedComponent] {
        &self.unconstrained
    }

    /// Number of handles.
    pub fn handle_count(&self) -> usize {
        self.handles.len()
    }

    /// Matrix weights `w_ij` in the input numbering (for inspection and tests):
    /// `(offsets (n+1), neighbours (sorted per row), weights)`.
    pub fn weights(&self) -> (Vec<usize>, Vec<u32>, Vec<f64>) {
        let n = self.numbering.len();
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        let mut nbr = Vec::with_capacity(self.adj.items.len());
        let mut w = Vec::with_capacity(self.adj.items.len());
        let rank = self.numbering.internal_of();
        let mut row: Vec<(u32, f64)> = Vec::new();
        for &i in rank {
            let i = i as usize;
            row.clear();
            for k in self.adj.range(i) {
                row.push((self.numbering.input_vertex(self.adj.items[k]), self.w[k]));
            }
            row.sort_by_key(|x| x.0);
            nbr.extend(row.iter().map(|x| x.0));
            w.extend(row.iter().map(|x| x.1));
            offsets.push(nbr.len());
        }
        (offsets, nbr, w)
    }

    /// Target position of every constrained vertex: `(vertex, target)` pairs (input
    /// numbering).
    pub fn targets(&self) -> impl Iterator<Item = (u32, [f64; 3])> + '_ {
        self.classes
            .constrained
            .iter()
            .map(|&v| self.numbering.input_vertex(v))
            .zip(self.targets.iter().copied())
    }

    /// Sets one rigid transform per handle (in the order of the constraint set). Only the
    /// right-hand side changes; nothing is refactorized.
    pub fn set_handle_transforms(
        &mut self,
        transforms: &[RigidTransform],
    ) -> Result<(), ArapError> {
        if transforms.len() != self.handles.len() {
            return Err(ArapError::HandleCountMismatch {
                expected: self.handles.len(),
                got: transforms.len(),
            });
        }
        for (h, t) in transforms.iter().enumerate() {
            t.check().map_err(|detail| {
                if detail == "non-finite" {
                    ArapError::NonFiniteTarget { handle: h }
                } else {
                    ArapError::NotARotation { handle: h, detail }
                }
            })?;
            let pivot = t.pivot.unwrap_or(self.handles[h].centroid);
            for &v in &self.handles[h].vertices {
                let p = t.apply(pivot, self.rest_int[v as usize]);
                if !p.iter().all(|x| x.is_finite()) {
                    return Err(ArapError::NonFiniteTarget { handle: h });
                }
            }
        }
        for (h, t) in transforms.iter().enumerate() {
            self.handles[h].transform = *t;
        }
        for (slot, &v) in self.classes.constrained.iter().enumerate() {
            let rest = self.rest_int[v as usize];
            self.targets[slot] = match self.classes.roles_int[v as usize] {
                VertexRole::Handle(h) => {
                    let hd = &self.handles[h as usize];
                    hd.transform
                        .apply(hd.transform.pivot.unwrap_or(hd.centroid), rest)
                }
                _ => rest,
            };
        }
        self.valid.targets_moved();
        // A new fixed-point map: its history would mix in the old one's.
        self.reset_acceleration();
        if let Some(h) = self.hierarchy.as_mut()
            && h.set_handle_transforms(transforms).is_err()
        {
            // The fine transforms are valid, so this cannot happen; without the coarse
            // level the solver still converges.
            self.hierarchy = None;
        }
        Ok(())
    }

    /// Makes every local pass store the fitted rotations (read by
    /// [`ArapSolver::fitted_rotations`]).
    pub(crate) fn keep_rotations(&mut self) {
        self.store_rotations = true;
        self.valid.forget_fits();
    }

    /// The rotations fitted to the current shape (internal numbering, row-major), for a
    /// solver with [`ArapSolver::keep_rotations`].
    pub(crate) fn fitted_rotations(&mut self) -> &[[f64; 9]] {
        if !self.valid.fitted {
            self.write_targets();
            self.last_energy = self.local_at_targets().energy;
            self.last_gradient = self.gradient_norm();
            self.valid.fitted = true;
        }
        &self.rot
    }

    /// `rank[input vertex] = internal vertex`.
    pub(crate) fn internal_rank(&self) -> &[u32] {
        self.numbering.internal_of()
    }

    /// Nodes of each coarse level of [`Method::Multilevel`], the finest first (empty when
    /// the problem has none: too small, or a coarse level could not be set up).
    pub fn coarse_level_sizes(&self) -> Vec<usize> {
        self.hierarchy
            .as_ref()
            .map_or_else(Vec::new, Hierarchy::level_sizes)
    }

    /// Forgets [`Method::Anderson`]'s history (the next iteration is a plain step).
    fn reset_acceleration(&mut self) {
        if let Some(a) = self.anderson.as_mut() {
            a.mix.reset();
        }
    }

    /// Writes the constrained vertices' targets into the internal positions, and brings
    /// the constant part of the right-hand side up to date with them.
    fn write_targets(&mut self) {
        for (&v, t) in self.classes.constrained.iter().zip(&self.targets) {
            self.cur_int[v as usize] = *t;
        }
        if !self.valid.coupling {
            self.coupling.update(&self.cur_int);
            self.valid.coupling = true;
        }
    }

    /// Copies `cur_pos` (input numbering) into the internal positions; the fitted
    /// rotations stay valid only if they were already equal to it (bitwise as floats).
    /// Fails (leaving the current shape as it was) on a wrong length or a non-finite
    /// position.
    fn gather(&mut self, cur_pos: &[[f64; 3]]) -> Result<(), ArapError> {
        if cur_pos.len() != self.rest_int.len() {
            return Err(ArapError::PositionCountMismatch {
                expected: self.rest_int.len(),
                got: cur_pos.len(),
            });
        }
        // Compare first (read only): in the usual warm start nothing changed and nothing
        // needs writing.
        let bits = |p: [f64; 3]| p.map(f64::to_bits);
        let mut same = true;
        let mut finite = true;
        for (c, v) in self.numbering.pairs(&self.cur_int, cur_pos) {
            let v = *v;
            same &= bits(*c) == bits(v);
            finite &= v[0].is_finite() & v[1].is_finite() & v[2].is_finite();
        }
        if !finite {
            // Leaves the current shape as it was.
            self.check_positions(cur_pos)?;
        }
        if !same {
            self.cur_int = self.numbering.to_internal(cur_pos);
            self.valid.shape_replaced();
            self.reset_acceleration();
        }
        Ok(())
    }

    /// Copies the internal positions out to `cur_pos` (input numbering).
    fn scatter(&self, cur_pos: &mut [[f64; 3]]) {
        self.numbering.write_input(&self.cur_int, cur_pos);
    }

    fn check_positions(&self, cur_pos: &[[f64; 3]]) -> Result<(), ArapError> {
        if cur_pos.len() != self.rest_int.len() {
            return Err(ArapError::PositionCountMismatch {
                expected: self.rest_int.len(),
                got: cur_pos.len(),
            });
        }
        if let Some(v) = cur_pos
            .iter()
            .position(|p| !p.iter().all(|x| x.is_finite()))
        {
            return Err(ArapError::NonFinitePosition { vertex: v });
        }
        Ok(())
    }

    /// A starting shape: rest positions with constrained vertices at their targets, and
    /// for [`Init::Laplacian`] one global solve with every rotation set to the identity.
    /// Returns n × 3 positions (input numbering).
    pub fn init_positions(&mut self, init: Init) -> Vec<[f64; 3]> {
        self.cur_int.copy_from_slice(&self.rest_int);
        if self.smooth.is_some() {
            // A fresh start of the rotation state, as the shape's.
            self.rot.iter_mut().for_each(|r| *r = IDENTITY);
            self.valid.rhs.mark_outdated();
        }
        self.write_targets();
        self.valid.shape_replaced();
        self.reset_acceleration();
        if init == Init::Laplacian {
            self.rot.iter_mut().for_each(|r| *r = IDENTITY);
            self.valid.rotations_replaced();
            if self.global().is_err() {
                // Overflowed targets: start from rest with the targets written instead.
                self.cur_int.copy_from_slice(&self.rest_int);
                self.write_targets();
            }
        }
        let mut out = vec![[0.0; 3]; self.cur_int.len()];
        self.scatter(&mut out);
        out
    }

    /// Energy of `cur_pos` (n × 3) as it is (no targets written) with rotations fitted to
    /// it. The solver's current shape stays as it was.
    pub fn energy(&mut self, cur_pos: &[[f64; 3]]) -> Result<f64, ArapError> {
        self.check_positions(cur_pos)?;
        // A copy, not `gather`: the run (its acceleration history, its pending coarse
        // start) goes on as if this query had not happened.
        let other = self.numbering.to_internal(cur_pos);
        if let (Some(smooth), EnergyData::Spokes { rest, .. }) = (&mut self.smooth, &self.energy) {
            // Coupled rotations: fitted by sweeps to convergence, in a copy (the run's
            // rotation state stays as it was).
            let mut rot = vec![IDENTITY; other.len()];
            let input = local::SpokesInput {
                rest_pos: &self.rest_int,
                adj: &self.adj,
                w: &self.w,
                rest,
                edges: &self.edges,
            };
            let energy = smooth.settled_energy(input, &other, &mut rot);
            // The cached fixed covariances now hold this shape's.
            self.valid.fixed_blocks = false;
            return Ok(energy);
        }
        let kept = std::mem::replace(&mut self.cur_int, other);
        // The constrained vertices may be anywhere: compute every cell, and forget the
        // cached fixed blocks (they now hold this shape's rotations).
        self.valid.forget_fits();
        let energy = self.local(false).energy;
        self.cur_int = kept;
        Ok(energy)
    }

    /// One local + global iteration on the solver's own current shape (the one set by
    /// [`ArapSolver::init_positions`], [`ArapSolver::set_positions`] or the previous
    /// iteration), with the constrained vertices at their targets. This is the loop of an
    /// interactive session: read the shape out with [`ArapSolver::positions_into`] only
    /// when it is needed.
    ///
    /// Fails with [`ArapError::NonFiniteResult`] when the iteration overflows (targets
    /// or shape too large for `f64`). Positions stay finite: a global step that overflows
    /// leaves the shape as it was.
    pub fn iterate(&mut self) -> Result<IterationStats, ArapError> {
        let t0 = self.now();
        self.write_targets();
        // Rotations fitted to the current shape are reused when neither the shape nor
        // the targets changed since they were fitted.
        let (energy_before, gradient_before) = if self.valid.fitted {
            (self.last_energy, self.last_gradient)
        } else {
            let energy = self.local_at_targets().energy;
            (energy, self.gradient_norm())
        };
        // The energy of the shape this iteration starts from (a coarse start may replace
        // the input shape).
        let mut energy_start = energy_before;
        if std::mem::take(&mut self.valid.new_edit)
            && let Some(energy) = self.coarse_start(energy_before)
        {
            energy_start = energy;
        }
        // With the smooth-rotations energy the rotations are state, and Anderson mixes
        // them with the shape: the plain step (global and local) comes first.
        let mut plain = None;
        let mut accelerated = if self.anderson.is_none() {
            self.global()?;
            false
        } else if self.smooth.is_some() {
            let (mixed, plain_sums) = self.global_local_mixed()?;
            plain = Some(plain_sums);
            mixed
        } else {
            self.global_mixed()?
        };
        let sums = match plain {
            // Not mixed: the plain step is the iterate, its local step already done.
            Some(plain_sums) if !accelerated => plain_sums,
            _ => self.local_at_targets(),
        };
        let sums = if accelerated {
            let (sums, kept) = self.safeguard(sums, energy_start, plain);
            accelerated = kept;
            sums
        } else {
            sums
        };
        let (energy, rms) = (sums.energy, self.edges.rms(sums.edge_error_sum));
        if !energy.is_finite() {
            // Finite positions whose energy overflows.
            self.valid.fitted = false;
            return Err(ArapError::NonFiniteResult {
                what: "energy".into(),
            });
        }
        let gradient_norm = self.gradient_norm();
        self.last_energy = energy;
        self.last_gradient = gradient_norm;
        self.valid.fitted = true;
        Ok(IterationStats {
            energy_before,
            energy,
            rms_edge_error: rms,
            gradient_before,
            gradient_norm,
            accelerated,
            ms: self.now() - t0,
        })
    }

    /// The energy safeguard of an accelerated iteration: the mixed shape (its local
    /// step `sums`) must lower the energy from `energy_start`. Returns `sums` and `true`
    /// when it does; otherwise takes the plain step instead (which cannot raise the
    /// energy) and returns its local step and `false`. `plain`: the plain step's local
    /// step when it was already done (smooth rotations).
    fn safeguard(
        &mut self,
        sums: LocalSums,
        energy_start: f64,
        plain: Option<LocalSums>,
    ) -> (LocalSums, bool) {
        let lowered = sums
            .energy
            .partial_cmp(&energy_start)
            .is_some_and(|o| o.is_le());
        if lowered {
            return (sums, true);
        }
        self.take_plain_step();
        let sums = match plain {
            Some(plain_sums) => {
                // The plain step's rotations, kept by `global_local_mixed` (the
                // right-hand side is of the rejected ones). With the rotations in the
                // history, keeping it after a rejection converged in half the
                // iterations or less (dino_14k, armadillo_43k).
                self.rot.copy_from_slice(&self.rot_saved);
                self.valid.rhs.mark_outdated();
                plain_sums
            }
            None => {
                let sums = self.local_at_targets();
                // The history is cleared: it modelled the map where it has just failed
                // (fewer iterations to converge than keeping it, on armadillo_43k and
                // arm_200k).
                self.reset_acceleration();
                self.extrapolate(sums)
            }
        };
        (sums, false)
    }

    /// Replaces the solver's current shape with `cur_pos` (n × 3, input numbering), for
    /// [`ArapSolver::iterate`] to start from. Fails on a wrong length or a non-finite
    /// position.
    pub fn set_positions(&mut self, cur_pos: &[[f64; 3]]) -> Result<(), ArapError> {
        self.gather(cur_pos)
    }

    /// Writes the solver's current shape (n × 3, input numbering) into `cur_pos`.
    /// Fails only on a wrong length.
    pub fn positions_into(&self, cur_pos: &mut [[f64; 3]]) -> Result<(), ArapError> {
        if cur_pos.len() != self.rest_int.len() {
            return Err(ArapError::PositionCountMismatch {
                expected: self.rest_int.len(),
                got: cur_pos.len(),
            });
        }
        self.scatter(cur_pos);
        Ok(())
    }

    /// The solver's current shape, n × 3 (input numbering).
    pub fn positions(&self) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.rest_int.len()];
        self.scatter(&mut out);
        out
    }

    /// One local + global iteration, warm-started from `cur_pos` (n × 3, updated in
    /// place): [`ArapSolver::set_positions`], [`ArapSolver::iterate`], then the result
    /// written back. Constrained vertices are first set to their targets.
    pub fn step(&mut self, cur_pos: &mut [[f64; 3]]) -> Result<IterationStats, ArapError> {
        let t0 = self.now();
        self.gather(cur_pos)?;
        let mut stats = self.iterate()?;
        self.scatter(cur_pos);
        stats.ms = self.now() - t0;
        Ok(stats)
    }

    /// Runs [`ArapSolver::iterate`] from `cur_pos` (written back at the end, also on
    /// failure) until `rule` says stop.
    pub fn solve(
        &mut self,
        cur_pos: &mut [[f64; 3]],
        rule: &StopRule,
    ) -> Result<SolveReport, ArapError> {
        self.check_positions(cur_pos)?;
        let mut report = SolveReport::default();
        self.gather(cur_pos)?;
        if rule.max_iterations == 0 {
            self.write_targets();
            self.scatter(cur_pos);
            self.valid.fitted = false;
            let energy = self.local_at_targets().energy;
            let gradient = self.gradient_norm();
            report.energy.push(energy);
            report
                .gradient_norm
                .push(relative_gradient(gradient, gradient));
            report.converged = rule.energy_floor >= energy || gradient == 0.0;
            return Ok(report);
        }
        let mut gradient_ref = 0.0;
        for it in 0..rule.max_iterations {
            let s = match self.iterate() {
                Ok(s) => s,
                Err(e) => {
                    self.scatter(cur_pos);
                    return Err(e);
                }
            };
            if it == 0 {
                gradient_ref = s.gradient_before;
                report.energy.push(s.energy_before);
                report
                    .gradient_norm
                    .push(relative_gradient(s.gradient_before, gradient_ref));
            }
            report.energy.push(s.energy);
            report
                .gradient_norm
                .push(relative_gradient(s.gradient_norm, gradient_ref));
            report.iteration_ms.push(s.ms);
            report.rms_edge_error.push(s.rms_edge_error);
            report.accelerated.push(s.accelerated);
            report.iterations = it + 1;
            if let Some(stop) = rule.check(it + 1, &s, gradient_ref) {
                report.converged = stop == Stop::Converged;
                break;
            }
        }
        self.scatter(cur_pos);
        Ok(report)
    }

    /// Energies at or below this are rounding noise of a rigid pose (model units²):
    /// [`energy_floor`] of the rest shape.
    pub fn energy_floor(&self) -> f64 {
        energy_floor(&self.rest_int)
    }
}

/// Energies at or below this are rounding noise of a rigid pose of `rest_pos` (n × 3;
/// model units²): 1e-12 × the squared diagonal of its bounding box (0 when that is not
/// finite). The solver's stopping rule and the editor's plot use it.
pub fn energy_floor(rest_pos: &[[f64; 3]]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in rest_pos {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let d2: f64 = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum();
    if d2.is_finite() { 1e-12 * d2 } else { 0.0 }
}
