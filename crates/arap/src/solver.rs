//! The ARAP solver: setup (weights, matrix, factorization) once per constrained vertex
//! set, then cheap local/global iterations whose handle targets can move between steps.

use crate::anderson::Anderson;
use crate::constraints::{ConstraintSet, VertexRole};
use crate::error::ArapError;
use crate::factor::Factor;
use crate::local::{self, EdgeLengths, FixedBlocks, LocalSums, SpokesRest};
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

/// Feeds the right-hand side from the local pass's blocks.
struct RhsSink<'a> {
    rhs: &'a Rhs,
    adj: &'a Csr,
    sent: Sent<'a>,
    free: &'a [bool],
    b: &'a mut [[f64; 3]],
    store_rot: bool,
}

impl local::BlockSink for RhsSink<'_> {
    fn block(&mut self, start: usize, r: &crate::svd3::Block, count: usize) {
        self.rhs
            .scatter_block(self.adj, self.sent, self.free, start, r, count, self.b);
    }
    // The right-hand side is the rotations' only consumer in a serial solver, unless
    // they are kept for a finer level (see `ArapSolver::keep_rotations`).
    fn needs_rot(&self) -> bool {
        self.store_rot
    }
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
    rest_pos: Vec<[f64; 3]>,
    int_roles: Vec<VertexRole>,
    roles: Vec<VertexRole>,
    order: Vec<u32>,
    cur: Vec<[f64; 3]>,
    free_vertices: Vec<u32>,
    constrained: Vec<u32>,
    targets: Vec<[f64; 3]>,
    handles: Vec<HandleData>,
    unconstrained: Vec<UnconstrainedComponent>,
    adj: Csr,
    w: Vec<f64>,
    coupling: Csr,
    coupling_w: Vec<f64>,
    /// `Σ_c w_fc target_c` per free row (factor order): the constrained vertices' part
    /// of the right-hand side, which changes only with the targets.
    coupling_rhs: Vec<[f64; 3]>,
    /// Whether `coupling_rhs` is stale (the targets changed since it was computed).
    coupling_stale: bool,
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
    rot_valid: bool,
    /// Whether `b` already holds the right-hand side of `rot` (fed by the local pass, see
    /// [`local::FEEDS_SINK`]); otherwise `global` assembles it.
    rhs_fresh: bool,
    /// Whether every free row of `b` is zero (`global` zeroes the rows as it reads them,
    /// so that the next fed local pass need not clear `b` first).
    b_zero: bool,
    /// Blocks whose cells hold only constrained vertices (see [`FixedBlocks`]).
    fixed: FixedBlocks,
    /// Whether each vertex (internal numbering) is free.
    free_mask: Vec<bool>,
    /// Whether `fixed`'s cached rotations and energies belong to the current targets.
    fixed_valid: bool,
    /// Gradient norm of the current shape, valid with `rot_valid`.
    last_gradient: f64,
    /// Anderson mixing over the free rows in factor order (3 values per row), with its
    /// work vectors: the accepted iterate, its plain step, the mixed point.
    anderson: Option<AndersonState>,
    /// The coarse level of [`Method::Multilevel`], when the problem has one.
    hierarchy: Option<Hierarchy>,
    /// Whether the next iteration starts a new edit (targets or shape replaced), when the
    /// coarse level offers its start.
    coarse_pending: bool,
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

/// Weight of the rotations against the positions in the Anderson mixing of the
/// smooth-rotations energy, in mean edge lengths. Measured (bbox edit, α = 0.02):
/// iterations to (E − E*)/E* ≤ 1e-3 on dino_14k 437 at 1 (history cleared on rejection),
/// 176 at 10, 109 at 100, 98 at 300, 308 at 1 000; armadillo_43k 118 at 100, 109 at 300,
/// 460 at 1 000.
const ROTATION_WEIGHT: f64 = 200.0;

/// The identity rotation, row-major.
const IDENTITY: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

/// What a solver's cells and weights come from.
#[derive(Clone, Copy)]
pub(crate) enum Source<'a> {
    /// A triangle mesh: m × 3 vertex indices; weights from [`SolverOptions::weights`].
    Mesh(&'a [[u32; 3]]),
    /// A graph (the coarse levels of [`Method::Multilevel`]): a symmetric adjacency with
    /// sorted rows and no self-loops, and a positive weight per adjacency slot,
    /// symmetric; always the spokes energy.
    Graph { adj: &'a Csr, w: &'a [f64] },
}

/// A graph's weights (per slot of `adj0`, the input numbering) per slot of `adj`, its
/// renumbering by `order` (`order[new] = old`).
fn graph_weights(adj0: &Csr, w0: &[f64], adj: &Csr, order: &[u32]) -> Vec<f64> {
    let mut w = Vec::with_capacity(adj.items.len());
    for i in 0..adj.offsets.len() - 1 {
        let oi = order[i] as usize;
        let row = adj0.row(oi);
        let base = adj0.offsets[oi];
        for &j in adj.row(i) {
            let oj = order[j as usize];
            // Rows are sorted and the adjacency symmetric, so the edge is there.
            let w_ij = row.binary_search(&oj).map_or(0.0, |k| w0[base + k]);
            w.push(w_ij);
        }
    }
    w
}

/// [`Method::Anderson`]'s history and work vectors: 3 × free vertices each (factor
/// order), then, with the smooth-rotations energy, 9 × vertices (the rotations, scaled
/// by the mean edge length).
struct AndersonState {
    mix: Anderson,
    x: Vec<f64>,
    g: Vec<f64>,
    out: Vec<f64>,
}

impl AndersonState {
    /// The state for `options`' method over `nf` free of `n` vertices (`None` for
    /// [`Method::LocalGlobal`]); `with_rotations` for the smooth-rotations energy.
    fn for_problem(
        options: &SolverOptions,
        nf: usize,
        n: usize,
        with_rotations: bool,
    ) -> Option<Self> {
        let dim = 3 * nf + if with_rotations { 9 * n } else { 0 };
        match options.method {
            Method::LocalGlobal => None,
            Method::Anderson | Method::Multilevel => Some(Self {
                mix: Anderson::new(options.history, dim),
                x: vec![0.0; dim],
                g: vec![0.0; dim],
                out: vec![0.0; dim],
            }),
        }
    }
}

/// Mean length of the edges of `adj` at `rest_pos` (1 when there is none or it is not a
/// positive finite number).
fn mean_edge_length(rest_pos: &[[f64; 3]], adj: &Csr) -> f64 {
    let mut sum = 0.0;
    for (i, p) in rest_pos.iter().enumerate() {
        for &j in adj.row(i) {
            let d = weights::sub(*p, rest_pos[j as usize]);
            sum += weights::dot(d, d).sqrt();
        }
    }
    let mean = sum / adj.items.len().max(1) as f64;
    if mean.is_finite() && mean > 0.0 {
        mean
    } else {
        1.0
    }
}

impl std::fmt::Debug for ArapSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArapSolver")
            .field("vertices", &self.rest_pos.len())
            .field("free_vertices", &self.free_vertices.len())
            .field("factor_nnz", &self.factor.nnz())
            .finish()
    }
}

impl ArapSolver {
    /// Sets up the problem: validates the input, builds the weights, the matrix over the
    /// free vertices and its sparse Cholesky factorization.
    ///
    /// `rest_pos`: n × 3 rest positions (model units). `triangles`: m × 3 vertex indices.
    /// Vertices no triangle references stay at rest. A mesh component without any
    /// constrained vertex is held rigidly at rest and listed in
    /// [`ArapSolver::unconstrained_components`].
    pub fn new(
        rest_pos: &[[f64; 3]],
        triangles: &[[u32; 3]],
        constraints: &ConstraintSet,
        options: &SolverOptions,
    ) -> Result<Self, ArapError> {
        Self::build(
            rest_pos,
            Source::Mesh(triangles),
            constraints,
            options,
            default_clock(),
        )
    }

    /// [`ArapSolver::new`] with an explicit clock (milliseconds, any origin) for the
    /// setup and per-iteration timings, e.g. `performance.now` on
    /// wasm32-unknown-unknown, where there is no default clock.
    pub fn new_with_clock(
        rest_pos: &[[f64; 3]],
        triangles: &[[u32; 3]],
        constraints: &ConstraintSet,
        options: &SolverOptions,
        clock: fn() -> f64,
    ) -> Result<Self, ArapError> {
        Self::build(
            rest_pos,
            Source::Mesh(triangles),
            constraints,
            options,
            Some(clock),
        )
    }

    pub(crate) fn build(
        rest_pos: &[[f64; 3]],
        source: Source<'_>,
        constraints: &ConstraintSet,
        options: &SolverOptions,
        clock: Option<fn() -> f64>,
    ) -> Result<Self, ArapError> {
        let t0 = clock.map(|c| c());
        options.validate()?;
        let n = rest_pos.len();
        if let Some(v) = rest_pos
            .iter()
            .position(|p| !p.iter().all(|x| x.is_finite()))
        {
            return Err(ArapError::NonFiniteRestPosition { vertex: v });
        }
        if let Source::Mesh(triangles) = source {
            topology::check_triangles(triangles, n)?;
        }
        let mut roles = constraints.roles(n)?;

        // Internal, cache-friendly numbering (see `ordering`); everything below the
        // renumbering uses it. The breadth-first pass also gives the components.
        let adj0 = match source {
            Source::Mesh(triangles) => topology::adjacency(n, triangles),
            Source::Graph { adj, .. } => adj.clone(),
        };
        let (bfs, comp_starts) = ordering::breadth_first(&adj0);
        let (labels, ncomp) = match source {
            Source::Mesh(triangles) => topology::components(triangles, &bfs, &comp_starts),
            // Vertices with no edge are in no component, as unreferenced mesh vertices.
            Source::Graph { .. } => topology::label_components(&bfs, &comp_starts, |v| {
                !adj0.range(v as usize).is_empty()
            }),
        };
        let mut comp_constrained = vec![false; ncomp];
        for (v, r) in roles.iter().enumerate() {
            if !r.is_free() && labels[v] != u32::MAX {
                comp_constrained[labels[v] as usize] = true;
            }
        }
        let mut unconstrained: Vec<UnconstrainedComponent> = Vec::new();
        let mut comp_slot = vec![usize::MAX; ncomp];
        for v in 0..n {
            let l = labels[v];
            if l == u32::MAX {
                if roles[v].is_free() {
                    roles[v] = VertexRole::Unreferenced;
                }
                continue;
            }
            if !comp_constrained[l as usize] {
                roles[v] = VertexRole::UnconstrainedComponent;
                if comp_slot[l as usize] == usize::MAX {
                    comp_slot[l as usize] = unconstrained.len();
                    unconstrained.push(UnconstrainedComponent {
                        vertices: Vec::new(),
                    });
                }
                unconstrained[comp_slot[l as usize]].vertices.push(v as u32);
            }
        }

        let mut handles: Vec<HandleData> = constraints
            .handles
            .iter()
            .map(|h| {
                let mut vs = h.vertices.clone();
                vs.sort_unstable();
                vs.dedup();
                HandleData {
                    // `roles` above checked the handle is not empty and in range.
                    centroid: crate::constraints::handle_centroid(rest_pos, &vs)
                        .unwrap_or([0.0; 3]),
                    vertices: vs,
                    transform: h.transform,
                }
            })
            .collect();

        let order = ordering::constrained_interior_last(bfs, &adj0, |v| roles[v].is_free());
        let rank = ordering::inverse(&order);
        let adj = adj0.renumbered(&order, &rank);
        let roles_orig = roles;
        let rest_int: Vec<[f64; 3]> = order.iter().map(|&o| rest_pos[o as usize]).collect();
        let rest_pos = &rest_int[..];
        let tri_int = match source {
            Source::Mesh(triangles) => topology::renumber_triangles(triangles, &rank),
            Source::Graph { .. } => Vec::new(),
        };
        let roles: Vec<VertexRole> = order.iter().map(|&o| roles_orig[o as usize]).collect();
        for h in &mut handles {
            h.vertices.iter_mut().for_each(|v| *v = rank[*v as usize]);
            h.vertices.sort_unstable();
        }

        let mut free_vertices = Vec::new();
        let mut free_index = vec![u32::MAX; n];
        let mut constrained = Vec::new();
        for (v, r) in roles.iter().enumerate() {
            if r.is_free() {
                free_index[v] = free_vertices.len() as u32;
                free_vertices.push(v as u32);
            } else {
                constrained.push(v as u32);
            }
        }

        let (w, triangle_weights) = match source {
            Source::Mesh(_) => {
                let wts = weights::build(rest_pos, &tri_int, &adj, options.energy, options.weights);
                (wts.adjacency, wts.triangle)
            }
            Source::Graph { w: w0, .. } => (graph_weights(&adj0, w0, &adj, &order), Vec::new()),
        };
        drop(adj0);

        let t1 = clock.map(|c| c());
        let factor = Factor::new(&free_vertices, &free_index, &adj, &w)?;
        let t2 = clock.map(|c| c());
        let nf = free_vertices.len();
        // Vertex of each factor row (fill-reducing order).
        let fac_vertex: Vec<u32> = factor
            .permutation()
            .iter()
            .map(|&f| free_vertices[f])
            .collect();

        // Coupling of free rows (factor order) to constrained neighbours:
        // rhs_f += Σ w_fc x_c.
        let mut coupling = Csr {
            offsets: vec![0],
            items: Vec::new(),
        };
        let mut coupling_w = Vec::new();
        for &v in &fac_vertex {
            for k in adj.range(v as usize) {
                let j = adj.items[k];
                if !roles[j as usize].is_free() {
                    coupling.items.push(j);
                    coupling_w.push(w[k]);
                }
            }
            coupling.offsets.push(coupling.items.len());
        }

        let edges = EdgeLengths::new(rest_pos, &adj);
        let energy_kind = match source {
            Source::Mesh(_) => options.energy,
            Source::Graph { .. } => EnergyKind::Spokes,
        };
        let area = match source {
            Source::Mesh(_) => weights::surface_area(rest_pos, &tri_int),
            Source::Graph { .. } => 0.0,
        };
        let smooth =
            (energy_kind == EnergyKind::SmoothRotations && options.smoothness > 0.0 && area > 0.0)
                .then(|| SmoothRotations::new(&adj, area, options.smoothness));
        let has_smooth = smooth.is_some();
        let rot_scale = mean_edge_length(rest_pos, &adj);
        let energy = match energy_kind {
            EnergyKind::Spokes | EnergyKind::SmoothRotations => EnergyData::Spokes {
                rest: SpokesRest::new(rest_pos, &adj, &w),
                rhs: Rhs::spokes(rest_pos, &adj, &w),
            },
            EnergyKind::SpokesAndRims => {
                let folded = Folded::new(rest_pos, &adj, &w, &tri_int, &triangle_weights);
                let rhs = Rhs::folded(&adj, &folded.edge);
                EnergyData::Rims { folded, rhs }
            }
        };
        drop(tri_int);

        let fixed = FixedBlocks::new(&adj, |v| roles[v].is_free());
        let free_mask: Vec<bool> = roles.iter().map(|r| r.is_free()).collect();
        // Until a shape is set, iterations start from rest (as `Init::Rest`).
        let cur = rest_int.clone();
        let mut solver = Self {
            options: *options,
            rest_pos: rest_int,
            int_roles: roles,
            roles: roles_orig,
            cur,
            order,
            free_vertices,
            targets: vec![[0.0; 3]; constrained.len()],
            constrained,
            handles,
            unconstrained,
            adj,
            w,
            coupling,
            coupling_w,
            coupling_rhs: vec![[0.0; 3]; nf],
            coupling_stale: true,
            edges,
            energy,
            factor,
            rot: vec![IDENTITY; n],
            partials: vec![LocalSums::default(); local::chunk_count(n)],
            b: vec![[0.0; 3]; n],
            x: vec![[0.0; 4]; nf],
            fac_vertex,
            last_energy: 0.0,
            rot_valid: false,
            rhs_fresh: false,
            b_zero: true,
            fixed,
            fixed_valid: false,
            last_gradient: 0.0,
            hierarchy: None,
            coarse_pending: true,
            store_rotations: false,
            anderson: AndersonState::for_problem(options, nf, n, has_smooth),
            free_mask,
            smooth,
            area,
            rot_saved: Vec::new(),
            rot_scale,
            setup_ms: match (t0, t1) {
                (Some(a), Some(b)) => b - a,
                _ => 0.0,
            },
            factor_ms: match (t1, t2) {
                (Some(a), Some(b)) => b - a,
                _ => 0.0,
            },
            clock,
        };
        solver.build_hierarchy();
        let transforms: Vec<RigidTransform> = solver.handles.iter().map(|h| h.transform).collect();
        solver.set_handle_transforms(&transforms)?;
        Ok(solver)
    }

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
                    self.rest_pos.len(),
                    self.smooth.is_some(),
                );
            }
            self.rot_valid = false;
            self.fixed_valid = false;
            self.rhs_fresh = false;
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
            &self.rest_pos,
            &self.adj,
            &self.w,
            &self.int_roles,
            &centroids,
            &self.options,
        );
        self.coarse_pending = true;
    }

    /// Rest surface area `A` (model units²), the scale of the smooth-rotations energy's
    /// bending term; 0 for a coarse level.
    pub fn surface_area(&self) -> f64 {
        self.area
    }

    /// Number of vertices n.
    pub fn vertex_count(&self) -> usize {
        self.rest_pos.len()
    }

    /// Rest positions, n × 3, in the caller's vertex numbering (a copy: the solver keeps
    /// them in its internal order).
    pub fn rest_positions(&self) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.rest_pos.len()];
        for (p, &o) in self.rest_pos.iter().zip(&self.order) {
            out[o as usize] = *p;
        }
        out
    }

    /// Role of every vertex (input numbering), length n.
    pub fn roles(&self) -> &[VertexRole] {
        &self.roles
    }

    /// Number of unknowns of the global solve.
    pub fn free_vertex_count(&self) -> usize {
        self.free_vertices.len()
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
        let n = self.order.len();
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        let mut nbr = Vec::with_capacity(self.adj.items.len());
        let mut w = Vec::with_capacity(self.adj.items.len());
        let rank = ordering::inverse(&self.order);
        let mut row: Vec<(u32, f64)> = Vec::new();
        for &i in &rank {
            let i = i as usize;
            row.clear();
            for k in self.adj.range(i) {
                row.push((self.order[self.adj.items[k] as usize], self.w[k]));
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
        self.constrained
            .iter()
            .map(|&v| self.order[v as usize])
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
                let p = t.apply(pivot, self.rest_pos[v as usize]);
                if !p.iter().all(|x| x.is_finite()) {
                    return Err(ArapError::NonFiniteTarget { handle: h });
                }
            }
        }
        for (h, t) in transforms.iter().enumerate() {
            self.handles[h].transform = *t;
        }
        for (slot, &v) in self.constrained.iter().enumerate() {
            let rest = self.rest_pos[v as usize];
            self.targets[slot] = match self.int_roles[v as usize] {
                VertexRole::Handle(h) => {
                    let hd = &self.handles[h as usize];
                    hd.transform
                        .apply(hd.transform.pivot.unwrap_or(hd.centroid), rest)
                }
                _ => rest,
            };
        }
        self.rot_valid = false;
        self.fixed_valid = false;
        self.coupling_stale = true;
        // A new fixed-point map: its history would mix in the old one's.
        self.reset_acceleration();
        if let Some(h) = self.hierarchy.as_mut()
            && h.set_handle_transforms(transforms).is_err()
        {
            // The fine transforms are valid, so this cannot happen; without the coarse
            // level the solver still converges.
            self.hierarchy = None;
        }
        self.coarse_pending = true;
        Ok(())
    }

    /// Makes every local pass store the fitted rotations (read by
    /// [`ArapSolver::fitted_rotations`]).
    pub(crate) fn keep_rotations(&mut self) {
        self.store_rotations = true;
        self.rot_valid = false;
        self.fixed_valid = false;
    }

    /// The rotations fitted to the current shape (internal numbering, row-major), for a
    /// solver with [`ArapSolver::keep_rotations`].
    pub(crate) fn fitted_rotations(&mut self) -> &[[f64; 9]] {
        if !self.rot_valid {
            self.write_targets();
            self.last_energy = self.local_at_targets().energy;
            self.last_gradient = self.gradient_norm();
            self.rot_valid = true;
        }
        &self.rot
    }

    /// `rank[input vertex] = internal vertex`.
    pub(crate) fn internal_rank(&self) -> Vec<u32> {
        ordering::inverse(&self.order)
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
        for (&v, t) in self.constrained.iter().zip(&self.targets) {
            self.cur[v as usize] = *t;
        }
        if self.coupling_stale {
            for (p, out) in self.coupling_rhs.iter_mut().enumerate() {
                let mut acc = [0.0; 3];
                for k in self.coupling.range(p) {
                    let c = self.cur[self.coupling.items[k] as usize];
                    let wk = self.coupling_w[k];
                    for d in 0..3 {
                        acc[d] += wk * c[d];
                    }
                }
                *out = acc;
            }
            self.coupling_stale = false;
        }
    }

    /// Copies `cur_pos` (input numbering) into the internal positions; the fitted
    /// rotations stay valid only if they were already equal to it (bitwise as floats).
    /// Fails (leaving the current shape as it was) on a wrong length or a non-finite
    /// position.
    fn gather(&mut self, cur_pos: &[[f64; 3]]) -> Result<(), ArapError> {
        if cur_pos.len() != self.rest_pos.len() {
            return Err(ArapError::PositionCountMismatch {
                expected: self.rest_pos.len(),
                got: cur_pos.len(),
            });
        }
        // Compare first (read only): in the usual warm start nothing changed and nothing
        // needs writing.
        let bits = |p: [f64; 3]| p.map(f64::to_bits);
        let mut same = true;
        let mut finite = true;
        for (c, &o) in self.cur.iter().zip(&self.order) {
            let v = cur_pos[o as usize];
            same &= bits(*c) == bits(v);
            finite &= v[0].is_finite() & v[1].is_finite() & v[2].is_finite();
        }
        if !finite {
            // Leaves the current shape as it was.
            self.check_positions(cur_pos)?;
        }
        if !same {
            for (c, &o) in self.cur.iter_mut().zip(&self.order) {
                *c = cur_pos[o as usize];
            }
            self.rot_valid = false;
            self.reset_acceleration();
            self.coarse_pending = true;
        }
        Ok(())
    }

    /// Copies the internal positions out to `cur_pos` (input numbering).
    fn scatter(&self, cur_pos: &mut [[f64; 3]]) {
        for (c, &o) in self.cur.iter().zip(&self.order) {
            cur_pos[o as usize] = *c;
        }
    }

    fn check_positions(&self, cur_pos: &[[f64; 3]]) -> Result<(), ArapError> {
        if cur_pos.len() != self.rest_pos.len() {
            return Err(ArapError::PositionCountMismatch {
                expected: self.rest_pos.len(),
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

    /// Local step on the internal positions: fits the rotations (into `self.rot`, or for
    /// a serial solver straight into the right-hand side `self.b`) and returns the
    /// energy and the edge-length error sum.
    /// With `use_cache`, the fixed blocks keep the rotations and energies of the last
    /// pass, which must have seen the constrained vertices at the current targets.
    fn local(&mut self, use_cache: bool) -> LocalSums {
        let cur_pos = &self.cur;
        if let (Some(smooth), EnergyData::Spokes { rest, .. }) = (&mut self.smooth, &self.energy) {
            // The rotations are coupled: all are fitted before `global` gathers the
            // right-hand side from them (feeding it vertex by vertex as the sweep goes
            // took 19 % of an iteration on armadillo_43k, the gather 7 %).
            self.rhs_fresh = false;
            return smooth.local(
                &self.rest_pos,
                cur_pos,
                &self.adj,
                &self.w,
                rest,
                &self.edges,
                &mut self.rot,
            );
        }
        // Serially, each block's rotations go straight into the right-hand side while its
        // rows are in cache, instead of a separate pass in `global` (which rewrites every
        // row it reads when the sink is not fed).
        if local::FEEDS_SINK && !self.b_zero {
            self.b.iter_mut().for_each(|r| *r = [0.0; 3]);
        }
        self.b_zero = false;
        self.rhs_fresh = local::FEEDS_SINK;
        let (adj, w) = (&self.adj, &self.w[..]);
        match &mut self.energy {
            EnergyData::Spokes { rest, rhs } => {
                let rest_pos = &self.rest_pos[..];
                let mut sink = RhsSink {
                    rhs,
                    adj,
                    sent: Sent::Spokes { rest_pos, w },
                    free: &self.free_mask,
                    b: &mut self.b,
                    store_rot: self.store_rotations,
                };
                local::spokes(
                    rest_pos,
                    cur_pos,
                    adj,
                    w,
                    rest,
                    &self.edges,
                    &mut self.rot,
                    &mut self.partials,
                    &mut self.fixed,
                    use_cache,
                    &mut sink,
                )
            }
            EnergyData::Rims { folded, rhs } => {
                let mut sink = RhsSink {
                    rhs,
                    adj,
                    sent: Sent::Folded(&folded.edge),
                    free: &self.free_mask,
                    b: &mut self.b,
                    store_rot: self.store_rotations,
                };
                local::spokes_and_rims(
                    cur_pos,
                    adj,
                    w,
                    folded,
                    &self.edges,
                    &mut self.rot,
                    &mut self.partials,
                    &mut self.fixed,
                    use_cache,
                    &mut sink,
                )
            }
        }
    }

    /// [`ArapSolver::local`] when the constrained vertices are at their targets: uses the
    /// fixed blocks' cache when valid, and leaves it valid.
    fn local_at_targets(&mut self) -> LocalSums {
        let sums = self.local(self.fixed_valid);
        // The smooth-rotations pass neither reads nor fills the fixed blocks' cache.
        self.fixed_valid = self.smooth.is_none();
        sums
    }

    /// Global step with the rotations in `self.rot`: solves for the free vertices and
    /// writes them into the internal positions (whose constrained entries must hold the
    /// targets).
    fn global(&mut self) -> Result<(), ArapError> {
        self.assemble_rhs();
        let cur_pos = &mut self.cur;
        let rows = self
            .x
            .iter_mut()
            .zip(&self.fac_vertex)
            .zip(&self.coupling_rhs);
        for ((x, &v), k) in rows {
            let b = std::mem::replace(&mut self.b[v as usize], [0.0; 3]);
            *x = [b[0] + k[0], b[1] + k[1], b[2] + k[2], 0.0];
        }
        // The free rows were read (and zeroed) just above; the others are never written.
        self.b_zero = true;
        self.rhs_fresh = false;
        self.factor.solve3_permuted(&mut self.x);
        // Checked before anything is written: an overflow keeps the previous shape.
        if let Some(p) = self
            .x
            .iter()
            .position(|r| !(r[0].is_finite() & r[1].is_finite() & r[2].is_finite()))
        {
            let v = self.order[self.fac_vertex[p] as usize];
            return Err(ArapError::NonFiniteResult {
                what: format!("position of vertex {v}"),
            });
        }
        for (p, &v) in self.fac_vertex.iter().enumerate() {
            let r = self.x[p];
            cur_pos[v as usize] = [r[0], r[1], r[2]];
        }
        Ok(())
    }

    /// Brings `b` to the right-hand side of the current rotations, unless the local pass
    /// already fed it.
    fn assemble_rhs(&mut self) {
        match &self.energy {
            _ if self.rhs_fresh => {}
            EnergyData::Spokes { rhs, .. } => rhs.gather_spokes(
                &self.rest_pos,
                &self.adj,
                &self.w,
                &self.rot,
                &self.free_mask,
                &mut self.b,
            ),
            EnergyData::Rims { folded, rhs } => rhs.scatter_all(
                &self.adj,
                Sent::Folded(&folded.edge),
                &self.rot,
                &self.free_mask,
                &mut self.b,
            ),
        }
        self.rhs_fresh = true;
        self.b_zero = false;
    }

    /// Norm of the energy's gradient over the free vertices at the current shape with
    /// the current rotations: `‖L x − b‖` over the free rows (the global step solves
    /// `L x = b` there; the gradient is a constant multiple of the residual).
    fn gradient_norm(&mut self) -> f64 {
        self.assemble_rhs();
        let (cur, adj, w) = (&self.cur, &self.adj, &self.w);
        let mut sum = [0.0; 3];
        for (v, (&free, b)) in self.free_mask.iter().zip(&self.b).enumerate() {
            if !free {
                continue;
            }
            let p = cur[v];
            let mut r = [-b[0], -b[1], -b[2]];
            for k in adj.range(v) {
                let q = cur[adj.items[k] as usize];
                for d in 0..3 {
                    r[d] += w[k] * (p[d] - q[d]);
                }
            }
            for d in 0..3 {
                sum[d] += r[d] * r[d];
            }
        }
        (sum[0] + sum[1] + sum[2]).sqrt()
    }

    /// A starting shape: rest positions with constrained vertices at their targets, and
    /// for [`Init::Laplacian`] one global solve with every rotation set to the identity.
    /// Returns n × 3 positions (input numbering).
    pub fn init_positions(&mut self, init: Init) -> Vec<[f64; 3]> {
        self.cur.copy_from_slice(&self.rest_pos);
        if self.smooth.is_some() {
            // A fresh start of the rotation state, as the shape's.
            self.rot.iter_mut().for_each(|r| *r = IDENTITY);
            self.rhs_fresh = false;
        }
        self.write_targets();
        self.rot_valid = false;
        self.reset_acceleration();
        self.coarse_pending = true;
        if init == Init::Laplacian {
            self.rot.iter_mut().for_each(|r| *r = IDENTITY);
            self.rot_valid = false;
            self.rhs_fresh = false;
            self.fixed_valid = false;
            if self.global().is_err() {
                // Overflowed targets: start from rest with the targets written instead.
                self.cur.copy_from_slice(&self.rest_pos);
                self.write_targets();
            }
        }
        let mut out = vec![[0.0; 3]; self.cur.len()];
        self.scatter(&mut out);
        out
    }

    /// Energy of `cur_pos` (n × 3) as it is (no targets written) with rotations fitted to
    /// it. The solver's current shape stays as it was.
    pub fn energy(&mut self, cur_pos: &[[f64; 3]]) -> Result<f64, ArapError> {
        self.check_positions(cur_pos)?;
        // A copy, not `gather`: the run (its acceleration history, its pending coarse
        // start) goes on as if this query had not happened.
        let other: Vec<[f64; 3]> = self.order.iter().map(|&o| cur_pos[o as usize]).collect();
        if let (Some(smooth), EnergyData::Spokes { rest, .. }) = (&mut self.smooth, &self.energy) {
            // Coupled rotations: fitted by sweeps to convergence, in a copy (the run's
            // rotation state stays as it was).
            let mut rot = vec![IDENTITY; other.len()];
            return Ok(smooth.settled_energy(
                &self.rest_pos,
                &other,
                &self.adj,
                &self.w,
                rest,
                &self.edges,
                &mut rot,
            ));
        }
        let kept = std::mem::replace(&mut self.cur, other);
        self.rot_valid = false;
        // The constrained vertices may be anywhere: compute every cell, and forget the
        // cached fixed blocks (they now hold this shape's rotations).
        self.fixed_valid = false;
        let energy = self.local(false).energy;
        self.cur = kept;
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
        let (energy_before, gradient_before) = if self.rot_valid {
            (self.last_energy, self.last_gradient)
        } else {
            let energy = self.local_at_targets().energy;
            (energy, self.gradient_norm())
        };
        // The energy of the shape this iteration starts from (a coarse start may replace
        // the input shape).
        let mut energy_start = energy_before;
        if std::mem::take(&mut self.coarse_pending)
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
        let mut sums = match plain {
            // Not mixed: the plain step is the iterate, its local step already done.
            Some(plain_sums) if !accelerated => plain_sums,
            _ => self.local_at_targets(),
        };
        // The energy safeguard: a mixed shape must lower the energy, or the plain step
        // (which cannot raise it) is taken instead.
        // The history is cleared too: it modelled the map where it has just failed (fewer
        // iterations to converge than keeping it, on armadillo_43k and arm_200k).
        let lowered = sums
            .energy
            .partial_cmp(&energy_start)
            .is_some_and(|o| o.is_le());
        if accelerated && !lowered {
            self.take_plain_step();
            sums = match plain {
                Some(plain_sums) => {
                    // The plain step's rotations, kept by `global_local_mixed` (the
                    // right-hand side is of the rejected ones).
                    self.rot.copy_from_slice(&self.rot_saved);
                    self.rhs_fresh = false;
                    plain_sums
                }
                None => self.local_at_targets(),
            };
            accelerated = false;
            // With the rotations in the history, keeping it after a rejection converged
            // in half the iterations or less (dino_14k, armadillo_43k).
            if plain.is_none() {
                self.reset_acceleration();
            }
        }
        let (energy, rms) = (sums.energy, self.edges.rms(sums.edge_error_sum));
        if !energy.is_finite() {
            // Finite positions whose energy overflows.
            self.rot_valid = false;
            return Err(ArapError::NonFiniteResult {
                what: "energy".into(),
            });
        }
        let gradient_norm = self.gradient_norm();
        self.last_energy = energy;
        self.last_gradient = gradient_norm;
        self.rot_valid = true;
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

    /// The global step of [`Method::Anderson`]: the plain step `g = G(x)` from the
    /// current shape `x`, then the mixed point written into the shape. Returns whether
    /// the shape is mixed (`false`: it is `g`).
    fn global_mixed(&mut self) -> Result<bool, ArapError> {
        let Some(mut a) = self.anderson.take() else {
            self.global()?;
            return Ok(false);
        };
        for (p, &v) in self.fac_vertex.iter().enumerate() {
            a.x[3 * p..3 * p + 3].copy_from_slice(&self.cur[v as usize]);
        }
        if let Err(err) = self.global() {
            self.anderson = Some(a);
            return Err(err);
        }
        for (p, r) in self.x.iter().enumerate() {
            a.g[3 * p..3 * p + 3].copy_from_slice(&r[..3]);
        }
        let AndersonState { mix, x, g, out } = &mut a;
        let mut mixed = mix.step(x, g, out);
        if mixed && !out.iter().all(|v| v.is_finite()) {
            // An overflowing mix: forget the history, keep the plain step.
            mix.reset();
            mixed = false;
        }
        if mixed {
            for (p, &v) in self.fac_vertex.iter().enumerate() {
                let o = &out[3 * p..3 * p + 3];
                self.cur[v as usize] = [o[0], o[1], o[2]];
            }
        }
        self.anderson = Some(a);
        Ok(mixed)
    }

    /// [`Method::Anderson`] for the smooth-rotations energy, whose rotations are state
    /// the local step updates: the plain step `(g, R_g) = F(x, R)` (global, then local
    /// from `R`), then the mix of both over the history, written into the shape and the
    /// rotations (the mixed rotations are only the next local step's start; the local
    /// step makes them rotations again). Returns whether the state is mixed and the plain
    /// step's local sums; the plain step's rotations are kept in `rot_saved` (and its
    /// shape in the history's `g`) for the safeguard.
    fn global_local_mixed(&mut self) -> Result<(bool, LocalSums), ArapError> {
        let Some(mut a) = self.anderson.take() else {
            self.global()?;
            return Ok((false, self.local_at_targets()));
        };
        let nf3 = 3 * self.fac_vertex.len();
        let scale = ROTATION_WEIGHT * self.rot_scale;
        let put_rot = |out: &mut [f64], rot: &[[f64; 9]]| {
            for (o, r) in out.as_chunks_mut::<9>().0.iter_mut().zip(rot) {
                *o = r.map(|x| scale * x);
            }
        };
        for (p, &v) in self.fac_vertex.iter().enumerate() {
            a.x[3 * p..3 * p + 3].copy_from_slice(&self.cur[v as usize]);
        }
        put_rot(&mut a.x[nf3..], &self.rot);
        if let Err(err) = self.global() {
            self.anderson = Some(a);
            return Err(err);
        }
        let plain = self.local_at_targets();
        for (p, r) in self.x.iter().enumerate() {
            a.g[3 * p..3 * p + 3].copy_from_slice(&r[..3]);
        }
        put_rot(&mut a.g[nf3..], &self.rot);
        let AndersonState { mix, x, g, out } = &mut a;
        let mut mixed = mix.step(x, g, out);
        if mixed && !out.iter().all(|v| v.is_finite()) {
            mix.reset();
            mixed = false;
        }
        if mixed {
            self.rot_saved.clone_from(&self.rot);
            for (p, &v) in self.fac_vertex.iter().enumerate() {
                let o = &out[3 * p..3 * p + 3];
                self.cur[v as usize] = [o[0], o[1], o[2]];
            }
            self.rhs_fresh = false;
            let inv = 1.0 / scale;
            for (r, o) in self.rot.iter_mut().zip(out[nf3..].as_chunks::<9>().0) {
                *r = o.map(|x| inv * x);
            }
        }
        self.anderson = Some(a);
        Ok((mixed, plain))
    }

    /// [`Method::Multilevel`]'s start of a new edit: solves the coarse level, gives every
    /// vertex its cluster's rotation and solves globally. Keeps that shape, and returns
    /// its energy, only when the energy is below `energy_now`, that of the current shape;
    /// otherwise the current shape stays (with its rotations fitted again). A coarse
    /// level that fails (an overflow) is dropped, and the solver goes on without it.
    fn coarse_start(&mut self, energy_now: f64) -> Option<f64> {
        let mut hierarchy = self.hierarchy.take()?;
        if self.smooth.is_some() {
            self.rot_saved.clone_from(&self.rot);
        }
        if hierarchy.solve_and_prolong(&mut self.rot).is_err() {
            if self.smooth.is_some() {
                self.rot.copy_from_slice(&self.rot_saved);
            }
            return None;
        }
        self.hierarchy = Some(hierarchy);
        let kept = self.cur.clone();
        // The right-hand side from the prolonged rotations, not from the local pass.
        self.rhs_fresh = false;
        let energy = match self.global() {
            Ok(()) => self.local_at_targets().energy,
            Err(_) => f64::INFINITY,
        };
        if energy < energy_now {
            self.reset_acceleration();
            Some(energy)
        } else {
            self.cur = kept;
            if self.smooth.is_some() {
                self.rot.copy_from_slice(&self.rot_saved);
            }
            self.local_at_targets();
            None
        }
    }

    /// Replaces a rejected mixed shape with the plain step of the same iteration.
    fn take_plain_step(&mut self) {
        if let Some(a) = self.anderson.as_ref() {
            for (p, &v) in self.fac_vertex.iter().enumerate() {
                let g = &a.g[3 * p..3 * p + 3];
                self.cur[v as usize] = [g[0], g[1], g[2]];
            }
        }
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
        if cur_pos.len() != self.rest_pos.len() {
            return Err(ArapError::PositionCountMismatch {
                expected: self.rest_pos.len(),
                got: cur_pos.len(),
            });
        }
        self.scatter(cur_pos);
        Ok(())
    }

    /// The solver's current shape, n × 3 (input numbering).
    pub fn positions(&self) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.rest_pos.len()];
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
            self.rot_valid = false;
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
    /// 1e-12 × the squared diagonal of the rest shape's bounding box.
    pub fn energy_floor(&self) -> f64 {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.rest_pos {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let d2: f64 = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum();
        if d2.is_finite() { 1e-12 * d2 } else { 0.0 }
    }
}
