//! The ARAP solver: setup (weights, matrix, factorization) once per constrained vertex
//! set, then cheap local/global iterations whose handle targets can move between steps.

use crate::constraints::{ConstraintSet, VertexRole};
use crate::error::ArapError;
use crate::factor::Factor;
use crate::local::{self, EdgeLengths, FixedBlocks, LocalSums, SpokesRest};
use crate::options::{EnergyKind, Init, SolverOptions};
use crate::ordering;
use crate::rhs::{Rhs, Sent};
use crate::rims::Folded;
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
    /// Whether `|E_k − E_{k−1}| ≤ tolerance · E_k` was reached.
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
}

impl local::BlockSink for RhsSink<'_> {
    fn block(&mut self, start: usize, r: &crate::svd3::Block, count: usize) {
        self.rhs
            .scatter_block(self.adj, self.sent, self.free, start, r, count, self.b);
    }
    // The right-hand side is the rotations' only consumer in a serial solver.
    fn needs_rot(&self) -> bool {
        false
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
    setup_ms: f64,
    factor_ms: f64,
    clock: Option<fn() -> f64>,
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
        Self::build(rest_pos, triangles, constraints, options, default_clock())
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
        Self::build(rest_pos, triangles, constraints, options, Some(clock))
    }

    fn build(
        rest_pos: &[[f64; 3]],
        triangles: &[[u32; 3]],
        constraints: &ConstraintSet,
        options: &SolverOptions,
        clock: Option<fn() -> f64>,
    ) -> Result<Self, ArapError> {
        let t0 = clock.map(|c| c());
        let n = rest_pos.len();
        if let Some(v) = rest_pos
            .iter()
            .position(|p| !p.iter().all(|x| x.is_finite()))
        {
            return Err(ArapError::NonFiniteRestPosition { vertex: v });
        }
        topology::check_triangles(triangles, n)?;
        let mut roles = constraints.roles(n)?;

        // Internal, cache-friendly numbering (see `ordering`); everything below the
        // renumbering uses it. The breadth-first pass also gives the components.
        let adj0 = topology::adjacency(n, triangles);
        let (bfs, comp_starts) = ordering::breadth_first(&adj0);
        let (labels, ncomp) = topology::components(triangles, &bfs, &comp_starts);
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
                let mut c = [0.0; 3];
                for &v in &vs {
                    for k in 0..3 {
                        c[k] += rest_pos[v as usize][k];
                    }
                }
                let inv = 1.0 / vs.len().max(1) as f64;
                HandleData {
                    vertices: vs,
                    centroid: [c[0] * inv, c[1] * inv, c[2] * inv],
                    transform: h.transform,
                }
            })
            .collect();

        let order = ordering::constrained_interior_last(bfs, &adj0, |v| roles[v].is_free());
        let rank = ordering::inverse(&order);
        let adj = adj0.renumbered(&order, &rank);
        drop(adj0);
        let roles_orig = roles;
        let rest_int: Vec<[f64; 3]> = order.iter().map(|&o| rest_pos[o as usize]).collect();
        let rest_pos = &rest_int[..];
        let tri_int = topology::renumber_triangles(triangles, &rank);
        let triangles = &tri_int[..];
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

        let wts = weights::build(rest_pos, triangles, &adj, options.energy, options.weights);
        let w = wts.adjacency;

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
        let energy = match options.energy {
            EnergyKind::Spokes => EnergyData::Spokes {
                rest: SpokesRest::new(rest_pos, &adj, &w),
                rhs: Rhs::spokes(rest_pos, &adj, &w),
            },
            EnergyKind::SpokesAndRims => {
                let folded = Folded::new(rest_pos, &adj, &w, triangles, &wts.triangle);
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
            rot: vec![[0.0; 9]; n],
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
            free_mask,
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

    /// The options the solver was built with.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Number of vertices n.
    pub fn vertex_count(&self) -> usize {
        self.rest_pos.len()
    }

    /// Rest positions, n × 3.
    pub fn rest_positions(&self) -> &[[f64; 3]] {
        &self.rest_pos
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
        Ok(())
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
        self.fixed_valid = true;
        sums
    }

    /// Global step with the rotations in `self.rot`: solves for the free vertices and
    /// writes them into the internal positions (whose constrained entries must hold the
    /// targets).
    fn global(&mut self) -> Result<(), ArapError> {
        let cur_pos = &mut self.cur;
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

    /// A starting shape: rest positions with constrained vertices at their targets, and
    /// for [`Init::Laplacian`] one global solve with every rotation set to the identity.
    /// Returns n × 3 positions (input numbering).
    pub fn init_positions(&mut self, init: Init) -> Vec<[f64; 3]> {
        self.cur.copy_from_slice(&self.rest_pos);
        self.write_targets();
        self.rot_valid = false;
        if init == Init::Laplacian {
            self.rot
                .iter_mut()
                .for_each(|r| *r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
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
        let kept = self.cur.clone();
        self.gather(cur_pos)?;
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
        let energy_before = if self.rot_valid {
            self.last_energy
        } else {
            self.local_at_targets().energy
        };
        self.global()?;
        let sums = self.local_at_targets();
        let (energy, rms) = (sums.energy, self.edges.rms(sums.edge_error_sum));
        if !energy.is_finite() {
            // Finite positions whose energy overflows.
            self.rot_valid = false;
            return Err(ArapError::NonFiniteResult {
                what: "energy".into(),
            });
        }
        self.last_energy = energy;
        self.rot_valid = true;
        Ok(IterationStats {
            energy_before,
            energy,
            rms_edge_error: rms,
            ms: self.now() - t0,
        })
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
    /// failure) until `max_iterations` or until
    /// `|E_k − E_{k−1}| ≤ tolerance · E_k`.
    pub fn solve(
        &mut self,
        cur_pos: &mut [[f64; 3]],
        max_iterations: usize,
        tolerance: f64,
    ) -> Result<SolveReport, ArapError> {
        self.check_positions(cur_pos)?;
        let mut report = SolveReport::default();
        if max_iterations == 0 {
            self.gather(cur_pos)?;
            self.write_targets();
            self.scatter(cur_pos);
            self.rot_valid = false;
            report.energy.push(self.local_at_targets().energy);
            return Ok(report);
        }
        self.gather(cur_pos)?;
        for it in 0..max_iterations {
            let s = match self.iterate() {
                Ok(s) => s,
                Err(e) => {
                    self.scatter(cur_pos);
                    return Err(e);
                }
            };
            if it == 0 {
                report.energy.push(s.energy_before);
            }
            let prev = report.energy[report.energy.len() - 1];
            report.energy.push(s.energy);
            report.iteration_ms.push(s.ms);
            report.rms_edge_error.push(s.rms_edge_error);
            report.iterations = it + 1;
            if (s.energy - prev).abs() <= tolerance * s.energy {
                report.converged = true;
                break;
            }
        }
        self.scatter(cur_pos);
        Ok(report)
    }
}
