//! The live ARAP solve: constraints being edited, the solver's lifecycle (factorize once
//! per constrained set, warm-started steps within a per-frame time budget), and the
//! energy history the plot shows.

use cactus_arap::{ArapSolver, ConstraintSet, Handle, RigidTransform, SolverOptions};

use crate::document::Document;

/// Default time budget of solver iterations per frame, ms.
pub const DEFAULT_BUDGET_MS: f64 = 8.0;
/// Energy history points kept for the plot.
const HISTORY_CAP: usize = 20_000;

/// The constrained vertex set and options a factorization belongs to.
#[derive(Clone, Debug, PartialEq)]
struct FactorKey {
    static_vertices: Vec<u32>,
    handle_vertices: Vec<Vec<u32>>,
    // Only what the matrix depends on: tolerance, iteration cap and initialisation are
    // read by the session's own loop and need no refactorization.
    energy: cactus_arap::EnergyKind,
    weights: cactus_arap::WeightKind,
    rest_version: u64,
}

/// Energy per iteration, with the indices where the constraints changed.
#[derive(Clone, Debug, Default)]
pub struct EnergyHistory {
    /// Energy of each iterate, in solve order (model units², see `cactus_arap::EnergyKind`).
    pub energy: Vec<f64>,
    /// Indices into `energy` where a new problem started (constraints moved or changed).
    pub marks: Vec<usize>,
}

impl EnergyHistory {
    fn push(&mut self, e: f64) {
        self.energy.push(e);
        if self.energy.len() > HISTORY_CAP {
            let drop = self.energy.len() - HISTORY_CAP;
            self.energy.drain(..drop);
            self.marks.retain_mut(|m| {
                *m = m.saturating_sub(drop);
                *m > 0
            });
        }
    }

    fn mark(&mut self) {
        let at = self.energy.len();
        if self.marks.last() != Some(&at) {
            self.marks.push(at);
        }
    }
}

/// What the solver panel and `window.cactus.solverState()` show.
#[derive(Clone, Debug, Default)]
pub struct SolveStatus {
    /// Iterations since the constraints last changed.
    pub iterations: usize,
    /// Iterations run since the mesh loaded.
    pub total_iterations: u64,
    /// The energy tolerance is met (or the iteration cap reached) for the current
    /// constraints.
    pub converged: bool,
    /// Wall time of the last iteration, ms.
    pub last_iteration_ms: f64,
    /// Time of the last setup + factorization, ms.
    pub factor_ms: f64,
    /// Relative RMS edge-length error of the current shape.
    pub rms_edge_error: f64,
    /// A refactorization is pending: the UI shows "preparing" for one frame first.
    pub preparing: bool,
    /// Why the solver is not running (no constraints, solver error), if so.
    pub message: Option<String>,
}

/// The constraints being edited and the live solver.
pub struct Session {
    /// Static anchors and handles with their current rigid transforms.
    pub constraints: ConstraintSet,
    /// Solver options (energy, weights, init, iteration cap, tolerance).
    pub options: SolverOptions,
    /// Index into `constraints.handles` of the handle the gizmo is on.
    pub active_handle: Option<usize>,
    /// Per-frame budget for iterations, ms.
    pub budget_ms: f64,
    /// Energy history for the plot.
    pub history: EnergyHistory,
    /// Status for the panels.
    pub status: SolveStatus,
    /// While true (a brush stroke is in progress) the solver is not refactorized.
    pub hold: bool,
    solver: Option<ArapSolver>,
    key: Option<FactorKey>,
    applied: Vec<RigidTransform>,
    episode_iterations: usize,
    rest_version: u64,
    /// Energies below this are rounding noise of a rigid pose (model units²).
    energy_floor: f64,
}

impl Default for Session {
    fn default() -> Self {
        Self {
            constraints: ConstraintSet::default(),
            options: SolverOptions::default(),
            active_handle: None,
            budget_ms: DEFAULT_BUDGET_MS,
            history: EnergyHistory::default(),
            status: SolveStatus {
                converged: true,
                ..Default::default()
            },
            hold: false,
            solver: None,
            key: None,
            applied: Vec::new(),
            episode_iterations: 0,
            rest_version: 0,
            energy_floor: 0.0,
        }
    }
}

/// Milliseconds on a monotonic clock, native and web.
pub fn now_ms() -> f64 {
    use std::sync::OnceLock;
    static START: OnceLock<web_time::Instant> = OnceLock::new();
    START
        .get_or_init(web_time::Instant::now)
        .elapsed()
        .as_secs_f64()
        * 1e3
}

impl Session {
    fn current_key(&self) -> FactorKey {
        FactorKey {
            static_vertices: self.constraints.static_vertices.clone(),
            handle_vertices: self
                .constraints
                .handles
                .iter()
                .map(|h| h.vertices.clone())
                .collect(),
            energy: self.options.energy,
            weights: self.options.weights,
            rest_version: self.rest_version,
        }
    }

    /// The rest shape changed ("apply as rest"): the next tick refactorizes.
    pub fn rest_changed(&mut self) {
        self.rest_version += 1;
    }

    /// Whether the solver has work to do (the caller keeps repainting while true).
    pub fn busy(&self) -> bool {
        !self.hold
            && !self.constraints.is_empty()
            && (self.status.preparing
                || !self.status.converged
                || self.key.as_ref() != Some(&self.current_key())
                || self.applied != self.transforms())
    }

    fn transforms(&self) -> Vec<RigidTransform> {
        self.constraints
            .handles
            .iter()
            .map(|h| h.transform)
            .collect()
    }

    /// The pivot of handle `h` in rest space: its own, or the centroid of its rest
    /// positions.
    pub fn pivot_rest(&self, doc: &Document, h: usize) -> Option<[f64; 3]> {
        let handle = self.constraints.handles.get(h)?;
        if let Some(p) = handle.transform.pivot {
            return Some(p);
        }
        centroid(&doc.rest_pos, &handle.vertices)
    }

    /// Drops the solver (a new mesh was loaded).
    pub fn reset_for_new_mesh(&mut self) {
        *self = Self {
            options: self.options,
            budget_ms: self.budget_ms,
            ..Default::default()
        };
    }

    /// Runs the solver for up to the frame budget. Returns true if `doc.cur_pos` changed.
    pub fn tick(&mut self, doc: &mut Document) -> bool {
        if self.hold {
            return false;
        }
        if self.constraints.is_empty() {
            self.solver = None;
            self.key = None;
            self.status.message = Some(
                "Paint static anchors (key 1) and a handle (key 2), then drag the gizmo."
                    .to_string(),
            );
            self.status.converged = true;
            return false;
        }
        let key = self.current_key();
        if self.key.as_ref() != Some(&key) {
            if !self.status.preparing {
                // Show "preparing" for one frame before a possibly long factorization.
                self.status.preparing = true;
                return false;
            }
            self.status.preparing = false;
            self.key = Some(key);
            let started = now_ms();
            match ArapSolver::new(
                &doc.rest_pos,
                &doc.triangles,
                &self.constraints,
                &self.options,
            ) {
                Ok(mut solver) => {
                    solver.set_clock(now_ms);
                    let diag = crate::document::bounds_f32(doc.cur_pos_f32())
                        .map_or(1.0, |(lo, hi)| f64::from((hi - lo).length()));
                    self.energy_floor = 1e-12 * diag * diag;
                    self.status.factor_ms = now_ms() - started;
                    self.status.message = solver.unconstrained_components().first().map(|c| {
                        format!(
                            "{} part(s) of the mesh have no anchor and stay at rest \
                             (e.g. {} vertices starting at vertex {}).",
                            solver.unconstrained_components().len(),
                            c.vertices.len(),
                            c.vertices.first().copied().unwrap_or(0)
                        )
                    });
                    self.solver = Some(solver);
                    self.applied = self.transforms();
                    self.start_episode();
                }
                Err(err) => {
                    self.solver = None;
                    self.status.message = Some(format!("solver: {err}"));
                    self.status.converged = true;
                    return false;
                }
            }
        }
        let Some(solver) = self.solver.as_mut() else {
            return false;
        };
        let transforms: Vec<RigidTransform> = self
            .constraints
            .handles
            .iter()
            .map(|h| h.transform)
            .collect();
        if transforms != self.applied {
            if let Err(err) = solver.set_handle_transforms(&transforms) {
                self.status.message = Some(format!("handle: {err}"));
                self.status.converged = true;
                return false;
            }
            self.applied = transforms;
            self.start_episode();
        }
        if self.status.converged {
            return false;
        }
        let Some(solver) = self.solver.as_mut() else {
            return false;
        };
        let started = now_ms();
        let mut changed = false;
        loop {
            match solver.step(&mut doc.cur_pos) {
                Ok(stats) => {
                    changed = true;
                    if self.episode_iterations == 0 {
                        self.history.push(stats.energy_before);
                    }
                    self.episode_iterations += 1;
                    self.status.total_iterations += 1;
                    self.status.iterations = self.episode_iterations;
                    self.history.push(stats.energy);
                    self.status.last_iteration_ms = stats.ms;
                    self.status.rms_edge_error = stats.rms_edge_error;
                    let de = (stats.energy_before - stats.energy).abs();
                    if de <= self.options.tolerance * stats.energy.abs()
                        || stats.energy <= self.energy_floor
                        || self.episode_iterations >= self.options.max_iterations
                    {
                        self.status.converged = true;
                        break;
                    }
                }
                Err(err) => {
                    self.status.message = Some(format!("solver step: {err}"));
                    self.status.converged = true;
                    break;
                }
            }
            if now_ms() - started >= self.budget_ms {
                break;
            }
        }
        if changed {
            doc.positions_changed();
        }
        changed
    }

    fn start_episode(&mut self) {
        self.history.mark();
        self.episode_iterations = 0;
        self.status.iterations = 0;
        self.status.converged = false;
    }

    /// Puts every handle back to the identity transform and the shape back to rest
    /// (or to the configured initialisation once the solver runs).
    pub fn reset_pose(&mut self, doc: &mut Document) {
        for h in &mut self.constraints.handles {
            h.transform.rotation = RigidTransform::IDENTITY.rotation;
            h.transform.translation = [0.0; 3];
        }
        doc.cur_pos.clone_from(&doc.rest_pos);
        doc.positions_changed();
        self.applied.clear();
        self.status.converged = false;
    }

    /// Sets the shape from the configured initialisation (`rest` or `laplacian`), used
    /// when the user asks for a fresh solve.
    pub fn initialise(&mut self, doc: &mut Document) {
        if let Some(solver) = self.solver.as_mut() {
            doc.cur_pos = solver.init_positions(self.options.init);
            doc.positions_changed();
            self.start_episode();
        }
    }

    /// Adds a handle over `vertices` and makes it active; returns its index.
    pub fn add_handle(&mut self, vertices: Vec<u32>) -> usize {
        self.constraints.handles.push(Handle {
            vertices,
            transform: RigidTransform::IDENTITY,
        });
        let h = self.constraints.handles.len() - 1;
        self.active_handle = Some(h);
        h
    }
}

/// Centroid of `positions[vertices]`, or `None` if empty or out of range.
pub fn centroid(positions: &[[f64; 3]], vertices: &[u32]) -> Option<[f64; 3]> {
    let mut sum = [0.0; 3];
    let mut count = 0usize;
    for &v in vertices {
        let p = positions.get(v as usize)?;
        for k in 0..3 {
            sum[k] += p[k];
        }
        count += 1;
    }
    (count > 0).then(|| sum.map(|s| s / count as f64))
}
