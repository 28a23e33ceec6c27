//! The live ARAP solve as the editor sees it: the constraints being edited, when to
//! refactorize (once per constrained set), the energy history the plot shows, and the
//! status the panels show. The solver itself runs behind a [`SolveEngine`] (inline,
//! a worker thread or a Web Worker) and is only talked to through messages.

use cactus_arap::{ConstraintSet, Handle, RigidTransform, RunOptions, SolverOptions};
use cactus_live::{Command, ENGINE_FAILED, Event, MeshData, Progress, Ready, Setup};

use crate::document::Document;
pub use crate::energy_history::EnergyHistory;
use crate::energy_history::Slice;
use crate::engine::{InlineEngine, SolveEngine};
use crate::undo::Pose;

pub use cactus_live::now_ms;
/// Default time budget of solver iterations per frame, ms.
pub const DEFAULT_BUDGET_MS: f64 = 8.0;

/// The constrained vertex set and options a factorization belongs to.
#[derive(Clone, Debug, PartialEq)]
struct FactorKey {
    static_vertices: Vec<u32>,
    handle_vertices: Vec<Vec<u32>>,
    // Only what the matrix depends on: the tolerance and iteration cap go to the solver
    // as `Command::Limits`, the smoothness as `Command::Smoothness` and the
    // initialisation as `Command::Initialise`, none of which refactorizes.
    energy: cactus_arap::EnergyKind,
    weights: cactus_arap::WeightKind,
    rest_version: u64,
}

/// A restored shape waiting to be sent, with the problem it belongs to.
#[derive(Debug)]
struct PendingPose {
    pose: Pose,
    /// The restored constraint set's key: if the user changed the set before the pose
    /// was sent, the new setup starts from the shape on screen instead.
    key: FactorKey,
    /// The restored handles' transforms.
    transforms: Vec<RigidTransform>,
}

/// What the solver panel and `window.cactus.solverState()` show.
#[derive(Clone, Debug, Default)]
pub struct SolveStatus {
    /// Iterations since the constraints last changed.
    pub iterations: usize,
    /// Iterations run since the mesh loaded.
    pub total_iterations: u64,
    /// The stopping rule held for the current constraints: the shape has settled.
    pub converged: bool,
    /// The solver stopped at the iteration cap (a safety limit) before the stopping rule
    /// held: the shape may not have settled.
    pub capped: bool,
    /// The last setup or iteration failed (see `message`): nothing runs until the next
    /// change.
    pub failed: bool,
    /// Gradient norm of the current shape relative to the start of the edit.
    pub relative_gradient: f64,
    /// There is nothing to solve (no constraints, or no mesh).
    pub idle: bool,
    /// Wall time of the last iteration, ms.
    pub last_iteration_ms: f64,
    /// Time of the last setup + factorization, ms.
    pub factor_ms: f64,
    /// Relative RMS edge-length error of the current shape.
    pub rms_edge_error: f64,
    /// A refactorization is pending: the UI shows "preparing" for one frame first.
    pub preparing: bool,
    /// The shape is an undo or redo step's, held as it was shown: nothing runs until
    /// the next change.
    pub restored: bool,
    /// Why the solver is not running (no constraints, solver error), if so.
    pub message: Option<String>,
}

impl SolveStatus {
    /// Whether the solver has stopped for the current constraints: converged, at the
    /// iteration cap, or failed.
    pub fn done(&self) -> bool {
        self.converged || self.capped || self.failed || self.idle || self.restored
    }

    /// The status word for the panel and `window.cactus.solverState().status`:
    /// `idle`, `preparing`, `solving`, `converged`, `stopped` (at the iteration cap),
    /// `failed`, or `restored` (an undo step recorded before the solver had settled).
    pub fn word(&self) -> &'static str {
        if self.idle {
            "idle"
        } else if self.preparing {
            "preparing"
        } else if self.failed {
            "failed"
        } else if self.converged {
            "converged"
        } else if self.capped {
            "stopped"
        } else if self.restored {
            "restored"
        } else {
            "solving"
        }
    }
}

/// The constraints being edited and the live solver.
pub struct Session {
    /// Static anchors and handles with their current rigid transforms: read with
    /// [`Session::constraints`]; vertex lists change through
    /// [`Session::constraints_mut`] (which counts the change), transforms through
    /// [`Session::transform_mut`].
    constraints: ConstraintSet,
    /// Counts the borrows that may have changed a vertex list of `constraints`.
    constraints_version: u64,
    /// Solver options (energy, smoothness, weights, method, history).
    pub(crate) options: SolverOptions,
    /// Run options (init, stopping rule, tolerance, iteration cap).
    pub(crate) run: RunOptions,
    /// Index into `constraints.handles` of the handle the gizmo is on.
    pub(crate) active_handle: Option<usize>,
    /// Per-frame budget for iterations when the solver runs inline, ms.
    pub(crate) budget_ms: f64,
    /// Energy history for the plot.
    pub(crate) history: EnergyHistory,
    /// Status for the panels.
    pub(crate) status: SolveStatus,
    /// While true (a brush stroke is in progress) the solver is not refactorized.
    pub(crate) hold: bool,
    /// A gizmo drag is in progress (its iterations are one edit in the plot).
    dragging: bool,
    /// The problem changed and its setup waits one frame (showing "preparing").
    setup_deferred: bool,
    /// A drag ended since the last tick (its release may send the last pose).
    released: bool,
    /// The last command that starts a solver episode was a drag's pose: its progress
    /// belongs to the drag's edit of the plot.
    drag_edit: bool,
    engine: Box<dyn SolveEngine>,
    /// Commands sent to `engine` (all but acknowledgements, which engines send
    /// themselves): what [`cactus_live::Progress::commands`] counts.
    commands_sent: u64,
    /// `commands_sent` after the last command that makes the solver iterate again: a
    /// progress that had not seen that many was computed before it, so its `converged`
    /// and `capped` are about an older problem and are not shown.
    commands_awaited: u64,
    /// The problem the engine holds (or is factorizing), if any.
    key: Option<FactorKey>,
    /// The engine has (or is building) a problem: its setup did not fail.
    problem_live: bool,
    /// Transforms and stopping rule last sent to the engine.
    applied: Vec<RigidTransform>,
    limits: (cactus_arap::StopKind, usize, f64),
    /// Smoothness of the smooth-rotations energy last sent (it changes without a new
    /// factorization).
    smoothness: f64,
    /// An undo step's shape to hand to the engine as it is ([`Command::Pose`]), once the
    /// problem for the restored constraints is set up.
    pending_pose: Option<PendingPose>,
    /// Epoch of the shape the engine iterates; progress of older shapes is dropped.
    epoch: u64,
    /// Epoch of the last setup sent.
    setup_epoch: u64,
    rest_version: u64,
    /// The mesh and rest shape (`Document::mesh_id`, `rest_version`) the engine holds,
    /// if it holds one: sent as [`Command::Mesh`] before the first setup on them.
    mesh_sent: Option<(u64, u64)>,
    /// The [`MeshData::mesh_id`] of the last mesh sent.
    mesh_seq: u64,
    /// Lines for the Messages panel, taken by the editor each frame.
    notices: Vec<String>,
    /// Energies at or below this are rounding noise of a rigid pose (model units²):
    /// 1e-12 × the squared bounding-box diagonal.
    energy_floor: f64,
}

impl Default for Session {
    fn default() -> Self {
        Self {
            constraints: ConstraintSet::default(),
            constraints_version: 0,
            options: SolverOptions::default(),
            run: RunOptions::default(),
            active_handle: None,
            budget_ms: DEFAULT_BUDGET_MS,
            history: EnergyHistory::default(),
            status: SolveStatus {
                idle: true,
                ..Default::default()
            },
            hold: false,
            dragging: false,
            setup_deferred: false,
            released: false,
            drag_edit: false,
            engine: Box::new(InlineEngine::default()),
            commands_sent: 0,
            commands_awaited: 0,
            key: None,
            problem_live: false,
            applied: Vec::new(),
            limits: (cactus_arap::StopKind::Gradient, 0, 0.0),
            smoothness: 0.0,
            pending_pose: None,
            epoch: 0,
            setup_epoch: 0,
            rest_version: 0,
            mesh_sent: None,
            mesh_seq: 0,
            notices: Vec::new(),
            energy_floor: 0.0,
        }
    }
}

impl Session {
    /// Static anchors and handles with their current rigid transforms.
    pub fn constraints(&self) -> &ConstraintSet {
        &self.constraints
    }

    /// A counter that changes whenever the vertex lists may have changed (not with the
    /// handles' transforms): a cache key for what depends on the lists only, such as
    /// the vertex colours.
    pub fn constraints_version(&self) -> u64 {
        self.constraints_version
    }

    /// The constraint set and the active handle, to edit the vertex lists (counted in
    /// [`Session::constraints_version`]). The caller keeps the lists sorted and unique.
    pub(crate) fn constraints_mut(&mut self) -> (&mut ConstraintSet, &mut Option<usize>) {
        self.constraints_version += 1;
        (&mut self.constraints, &mut self.active_handle)
    }

    /// Replaces the constraint set (a loaded scene, an undo step); `constraints` must
    /// have sorted, unique lists.
    pub(crate) fn set_constraints(&mut self, constraints: ConstraintSet) {
        self.constraints_version += 1;
        self.constraints = constraints;
    }

    /// Handle `h`'s rigid transform, to change (a gizmo drag, the transform panel).
    pub(crate) fn transform_mut(&mut self, h: usize) -> Option<&mut RigidTransform> {
        self.constraints
            .handles
            .get_mut(h)
            .map(|hd| &mut hd.transform)
    }

    /// Every handle's rigid transform, to change.
    pub(crate) fn transforms_mut(&mut self) -> impl Iterator<Item = &mut RigidTransform> {
        self.constraints
            .handles
            .iter_mut()
            .map(|hd| &mut hd.transform)
    }

    /// Solver options (energy, smoothness, weights, method, history).
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Run options (initialisation, stopping rule, tolerance, safety limit).
    pub fn run(&self) -> &RunOptions {
        &self.run
    }

    /// Index into the handles of the one the gizmo is on.
    pub fn active_handle(&self) -> Option<usize> {
        self.active_handle
    }

    /// Per-frame budget of an inline solver, ms.
    pub fn budget_ms(&self) -> f64 {
        self.budget_ms
    }

    /// The energy history the plot shows.
    pub fn history(&self) -> &EnergyHistory {
        &self.history
    }

    /// What the panels show of the solve.
    pub fn status(&self) -> &SolveStatus {
        &self.status
    }

    /// A brush stroke is in progress: the solver is not refactorized until it ends.
    pub fn hold(&self) -> bool {
        self.hold
    }

    fn current_key(&self) -> FactorKey {
        FactorKey {
            static_vertices: self.constraints.static_vertices.clone(),
            handle_vertices: self
                .constraints
                .handles
                .iter()
                .map(|h| h.vertices.clone())
                .collect(),
            energy: self.solver_options().energy,
            weights: self.options.weights,
            rest_version: self.rest_version,
        }
    }

    /// The bending stiffness the solver runs with: the smoothness for the
    /// smooth-rotations energy, 0 for plain spokes (bitwise the spokes energy).
    fn effective_smoothness(&self) -> f64 {
        if self.options.energy == cactus_arap::EnergyKind::SmoothRotations {
            self.options.smoothness
        } else {
            0.0
        }
    }

    /// The options sent to the solver: `spokes` and `smooth-rotations` share one system
    /// matrix, so both are set up as `smooth-rotations` with the effective smoothness, and
    /// switching between them (or moving the smoothness slider) sends
    /// [`Command::Smoothness`] instead of refactorizing.
    fn solver_options(&self) -> SolverOptions {
        let mut options = self.options;
        if options.energy.is_spokes_based() {
            options.energy = cactus_arap::EnergyKind::SmoothRotations;
            options.smoothness = self.effective_smoothness();
        }
        options
    }

    /// Moves the solver to `engine` (the shells install a worker); the next tick sets the
    /// problem up there.
    pub fn set_engine(&mut self, engine: Box<dyn SolveEngine>) {
        self.send(Command::Clear);
        self.engine = engine;
        self.commands_sent = 0;
        self.commands_awaited = 0;
        self.key = None;
        // The new engine has no mesh yet.
        self.mesh_sent = None;
        self.problem_live = false;
        self.setup_deferred = false;
        self.status.preparing = false;
    }

    /// Tells the session whether a gizmo drag is in progress (call every frame before
    /// [`Session::tick`]): the plot draws a drag as one edit with one shaded span, and
    /// the solver takes it as one edit for its stopping rule ([`Command::Drag`]; the
    /// end goes out after the release's pose).
    pub fn set_dragging(&mut self, dragging: bool) {
        if dragging && !self.dragging {
            self.history.drag_began();
            self.send(Command::Drag(true));
        }
        if !dragging && self.dragging {
            self.released = true;
        }
        self.dragging = dragging;
    }

    /// Energies at or below this count as zero (rounding noise of a rigid pose, model
    /// units²); 0 before the first setup.
    pub fn energy_floor(&self) -> f64 {
        self.energy_floor
    }

    /// Takes the lines meant for the Messages panel (e.g. a worker that failed).
    pub fn take_notices(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notices)
    }

    /// Whether the solver runs on the UI thread (within `budget_ms` per frame).
    pub fn runs_inline(&self) -> bool {
        self.engine.is_inline()
    }

    /// Where the solver runs (`inline`, `worker thread`, `web worker`).
    pub fn engine_name(&self) -> &'static str {
        self.engine.name()
    }

    /// The rest shape changed ("apply as rest"): the next tick refactorizes.
    pub fn rest_changed(&mut self) {
        self.rest_version += 1;
    }

    /// Whether the UI must run another frame for the solver: something is still to be
    /// sent, or an inline solver has iterations to run. (Worker engines wake the UI when
    /// they report.)
    pub fn busy(&self) -> bool {
        if self.hold || self.constraints.is_empty() {
            return false;
        }
        self.key.as_ref() != Some(&self.current_key())
            || self.handles_moved()
            || self.limits != self.current_limits()
            || self.smoothness.to_bits() != self.effective_smoothness().to_bits()
            || (self.engine.is_inline() && (self.status.preparing || !self.status.done()))
    }

    /// The status of the shape on screen against the constraints as they are now: as
    /// shown, but not converged or stopped when the problem changed since the solver
    /// reported it (an edit not yet sent, or a setup not yet ready), since the shape was
    /// not solved for them. What an undo step records, and what scripts are told
    /// (`window.cactus.solverState()` right after `setScene`).
    pub fn status_now(&self) -> SolveStatus {
        let mut status = self.status.clone();
        // A restored step waiting to be sent shows the status recorded with it.
        let as_restored = self.pending_pose.as_ref().is_some_and(|p| {
            p.key == self.current_key() && same_transforms(&p.transforms, &self.constraints)
        });
        let unsolved = status.preparing
            || self.key.as_ref() != Some(&self.current_key())
            || self.handles_moved()
            || self.smoothness.to_bits() != self.effective_smoothness().to_bits();
        if unsolved && !as_restored {
            status.converged = false;
            status.capped = false;
        }
        status
    }

    fn transforms(&self) -> Vec<RigidTransform> {
        self.constraints
            .handles
            .iter()
            .map(|h| h.transform)
            .collect()
    }

    /// Whether the handles' transforms differ from those last sent, bit for bit (so a
    /// NaN pose counts as unchanged, not as changed on every frame).
    fn handles_moved(&self) -> bool {
        !same_transforms(&self.applied, &self.constraints)
    }

    fn current_limits(&self) -> (cactus_arap::StopKind, usize, f64) {
        (self.run.stop, self.run.max_iterations, self.run.tolerance)
    }

    /// The pivot of handle `h` in rest space: its own, or the centroid of its rest
    /// positions.
    pub fn pivot_rest(&self, doc: &Document, h: usize) -> Option<[f64; 3]> {
        self.constraints.pivot(&doc.rest_pos, h)
    }

    /// Drops the problem (a new mesh was loaded); keeps options, budget and engine.
    pub fn reset_for_new_mesh(&mut self) {
        let engine = std::mem::replace(&mut self.engine, Box::new(InlineEngine::default()));
        let epoch = self.epoch + 1;
        let notices = std::mem::take(&mut self.notices);
        *self = Self {
            options: self.options,
            run: self.run,
            budget_ms: self.budget_ms,
            engine,
            commands_sent: self.commands_sent,
            commands_awaited: self.commands_sent,
            epoch,
            setup_epoch: epoch,
            mesh_seq: self.mesh_seq,
            notices,
            ..Default::default()
        };
        self.send(Command::Clear);
    }

    /// Sends what changed to the solver and applies what it reported (inline: runs it
    /// for up to the frame budget). Returns true if `doc.cur_pos` changed.
    pub fn tick(&mut self, doc: &mut Document) -> bool {
        if self.hold {
            let events = self.engine.poll(None);
            return self.apply_events(doc, events);
        }
        if self.constraints.is_empty() {
            self.problem_live = false;
            // Restored already on screen; with no constraints there is no solver to tell.
            self.pending_pose = None;
            if self.key.take().is_some() {
                self.new_epoch();
                self.setup_epoch = self.epoch;
                self.send(Command::Clear);
            }
            self.setup_deferred = false;
            self.status.preparing = false;
            self.status.message = Some(
                "Paint static anchors (key 1) and a handle (key 2), then drag the gizmo."
                    .to_string(),
            );
            self.status.converged = false;
            self.status.capped = false;
            self.status.idle = true;
            if std::mem::take(&mut self.released) {
                self.send(Command::Drag(false));
            }
            let events = self.engine.poll(None);
            return self.apply_events(doc, events);
        }
        let key = self.current_key();
        // A setup that failed (e.g. on a non-finite handle pose) is retried once the
        // handles move again.
        let retry = !self.problem_live && self.key.is_some() && self.handles_moved();
        if self.key.as_ref() != Some(&key) || retry {
            if !self.setup_deferred {
                // Show "preparing" for one frame before a possibly long factorization.
                self.setup_deferred = true;
                self.status.preparing = true;
                return false;
            }
            self.setup_deferred = false;
            self.key = Some(key);
            self.send_setup(doc);
        } else if std::mem::take(&mut self.setup_deferred) {
            // The change was taken back (an undo) before its setup went out.
            self.status.preparing = false;
        }
        if let Some(pending) = self.pending_pose.take()
            && self.problem_live
            && self.key.as_ref() == Some(&pending.key)
        {
            // Settings changed since the step was recorded (a scene's tolerance, say) go
            // before the shape: the solver holds it until the next change, whether or
            // not they went out before the undo.
            self.send_settings(false);
            // Edits made since the restore (handle moves) are sent next, as usual.
            self.applied = pending.transforms;
            let epoch = self.new_epoch();
            self.send_edit(Command::Pose {
                epoch,
                positions: pending.pose.cur_pos.to_vec(),
                transforms: self.applied.clone(),
            });
            // A setup sent just before reset the status: show the restored one again.
            self.show_restored(&pending.pose.status);
        }
        let released = std::mem::take(&mut self.released);
        if self.handles_moved() {
            let transforms = self.transforms();
            self.send_edit(Command::Transforms(transforms.clone()));
            // A drag's pose (or its release's): its progress is the drag's edit.
            self.drag_edit = self.dragging || released;
            self.applied = transforms;
            self.expect_progress();
        }
        if released {
            self.send(Command::Drag(false));
        }
        self.send_settings(true);
        let events = self.engine.poll(Some(self.budget_ms));
        self.apply_events(doc, events)
    }

    /// Sends the stopping rule and the smoothness if they changed since last sent;
    /// `iterate`: the solver runs on with them (else a restored shape sent next holds).
    fn send_settings(&mut self, iterate: bool) {
        let limits = self.current_limits();
        if limits != self.limits {
            self.send_edit(Command::Limits {
                stop: limits.0,
                max_iterations: limits.1,
                tolerance: limits.2,
            });
            self.limits = limits;
            if iterate {
                self.expect_progress();
            }
        }
        let smoothness = self.effective_smoothness();
        if smoothness.to_bits() != self.smoothness.to_bits() {
            self.send_edit(Command::Smoothness(smoothness));
            self.smoothness = smoothness;
            if iterate {
                self.expect_progress();
            }
        }
    }

    fn send_setup(&mut self, doc: &Document) {
        self.energy_floor = cactus_arap::energy_floor(&doc.rest_pos);
        self.new_epoch();
        self.setup_epoch = self.epoch;
        self.applied = self.transforms();
        self.limits = self.current_limits();
        self.smoothness = self.effective_smoothness();
        self.status.preparing = true;
        self.status.converged = false;
        self.status.capped = false;
        self.status.restored = false;
        self.status.failed = false;
        self.status.idle = false;
        self.problem_live = true;
        let mesh = (doc.mesh_id(), self.rest_version);
        if self.mesh_sent != Some(mesh) {
            self.mesh_seq += 1;
            self.send(Command::Mesh(Box::new(MeshData {
                mesh_id: self.mesh_seq,
                rest_pos: doc.rest_pos.clone(),
                triangles: doc.triangles.to_vec(),
            })));
            self.mesh_sent = Some(mesh);
        }
        self.send_edit(Command::Setup(Box::new(Setup {
            epoch: self.epoch,
            mesh_id: self.mesh_seq,
            constraints: self.constraints.clone(),
            options: self.solver_options(),
            run: self.run,
            cur_pos: doc.cur_pos.clone(),
        })));
    }

    /// Sends a command that starts a solver episode; its progress is a new edit of the
    /// plot unless the caller then marks it as a drag's (`drag_edit`).
    fn send_edit(&mut self, command: Command) {
        self.drag_edit = false;
        self.send(command);
    }

    /// Sends a command to the engine, counting it.
    fn send(&mut self, command: Command) {
        self.commands_sent += 1;
        self.engine.send(command);
    }

    fn new_epoch(&mut self) -> u64 {
        self.epoch += 1;
        self.epoch
    }

    fn apply_events(&mut self, doc: &mut Document, events: Vec<Event>) -> bool {
        let mut changed = false;
        for event in events {
            match event {
                Event::Ready(ready) if ready.epoch == self.setup_epoch => self.on_ready(&ready),
                Event::Failed { epoch, message }
                    if epoch == ENGINE_FAILED && !self.engine.is_inline() =>
                {
                    // The worker is gone or garbled: solve on this thread from now on.
                    let from = self.engine.name();
                    self.set_engine(Box::new(InlineEngine::default()));
                    self.notices.push(format!(
                        "{message} (the {from} failed; solving on the UI thread from now on)"
                    ));
                    return changed;
                }
                Event::Failed { epoch, message } if epoch >= self.setup_epoch => {
                    self.problem_live = false;
                    self.status.preparing = false;
                    self.status.converged = false;
                    self.status.capped = false;
                    self.status.restored = false;
                    self.status.failed = true;
                    self.status.message = Some(message);
                }
                Event::Progress(p) if p.epoch == self.epoch => {
                    changed |= self.on_progress(doc, *p);
                }
                // Stale: computed for a shape or problem that has since been replaced.
                _ => {}
            }
        }
        if changed {
            doc.positions_changed();
        }
        changed
    }

    fn on_ready(&mut self, ready: &Ready) {
        self.status.preparing = false;
        self.status.factor_ms = ready.factor_ms;
        self.status.message = ready.unconstrained.first().map(|&(count, first)| {
            format!(
                "{} part(s) of the mesh have no anchor and stay at rest \
                 (e.g. {count} vertices starting at vertex {first}).",
                ready.unconstrained.len()
            )
        });
    }

    fn on_progress(&mut self, doc: &mut Document, p: Progress) -> bool {
        // Computed before the last edit reached the solver (a worker's progress crossing
        // a handle move): its shape and energies are shown, but whether it settled is
        // about the problem before the edit.
        let current = p.commands >= self.commands_awaited;
        let (converged, capped) = (p.converged && current, p.capped && current);
        self.history.push(Slice {
            episode_started: p.episode_started,
            energies: &p.energies,
            rms_edge_error: p.last.rms_edge_error,
            relative_gradient: p.relative_gradient,
            converged,
            capped,
            dragging: self.dragging,
            drag_edit: self.drag_edit,
        });
        // A damaged or merged progress may carry no energies although an episode started.
        let iterations = p
            .energies
            .len()
            .saturating_sub(usize::from(p.episode_started));
        self.status.total_iterations += iterations as u64;
        self.status.iterations = p.episode_iterations;
        self.status.converged = converged;
        self.status.capped = capped;
        self.status.restored = false;
        self.status.relative_gradient = p.relative_gradient;
        self.status.last_iteration_ms = p.last.ms;
        self.status.rms_edge_error = p.last.rms_edge_error;
        // Progress merged by a worker's outbox carries only the latest shape.
        if p.positions.len() != doc.cur_pos.len() {
            return false;
        }
        doc.cur_pos = p.positions;
        true
    }

    /// Shows an undo step's shape exactly as it was recorded, with the status shown then,
    /// and has the solver hold it (the constraints were restored by the caller): the
    /// next tick sets up the restored constraints if needed and sends the shape as
    /// [`Command::Pose`]. Progress of the shape before is dropped.
    pub fn restore_pose(&mut self, doc: &mut Document, pose: Pose) {
        if pose.cur_pos.len() != doc.vertex_count() {
            return;
        }
        doc.restore_cur_pos(&pose.cur_pos);
        // Progress still in flight belongs to the shape being replaced.
        self.new_epoch();
        self.show_restored(&pose.status);
        self.pending_pose = Some(PendingPose {
            pose,
            key: self.current_key(),
            transforms: self.transforms(),
        });
    }

    /// The status recorded with a restored shape (iterations, convergence, edge error),
    /// marked `restored` if the shape had not settled when it was recorded.
    fn show_restored(&mut self, recorded: &SolveStatus) {
        let s = &mut self.status;
        s.iterations = recorded.iterations;
        s.converged = recorded.converged;
        s.capped = recorded.capped;
        s.relative_gradient = recorded.relative_gradient;
        s.rms_edge_error = recorded.rms_edge_error;
        s.restored = !(recorded.converged || recorded.capped);
        s.idle = self.constraints.is_empty();
        if s.failed {
            s.failed = false;
            s.message = None;
        }
    }

    /// Puts every handle back to the identity transform and the shape back to rest
    /// (the solver then iterates from there).
    pub fn reset_pose(&mut self, doc: &mut Document) {
        for h in &mut self.constraints.handles {
            h.transform.rotation = RigidTransform::IDENTITY.rotation;
            h.transform.translation = [0.0; 3];
        }
        self.pending_pose = None;
        doc.cur_pos.clone_from(&doc.rest_pos);
        doc.positions_changed();
        self.applied = self.transforms();
        self.send(Command::Transforms(self.applied.clone()));
        let epoch = self.new_epoch();
        self.send_edit(Command::Positions {
            epoch,
            positions: doc.rest_pos.clone(),
        });
        self.expect_progress();
    }

    /// Restarts from the configured initialisation (`rest` or `laplacian`), used when the
    /// user asks for a fresh solve. The shape arrives with the next progress.
    pub fn initialise(&mut self) {
        if self.key.is_none() {
            return;
        }
        self.pending_pose = None;
        let epoch = self.new_epoch();
        self.send_edit(Command::Initialise {
            epoch,
            init: self.run.init,
        });
        self.expect_progress();
    }

    /// A command was sent that makes a live problem iterate again.
    fn expect_progress(&mut self) {
        self.commands_awaited = self.commands_sent;
        if self.problem_live {
            self.status.converged = false;
            self.status.capped = false;
            self.status.restored = false;
        }
    }

    /// Adds a handle over `vertices` and makes it active; returns its index.
    pub fn add_handle(&mut self, vertices: Vec<u32>) -> usize {
        self.constraints_version += 1;
        self.constraints.handles.push(Handle {
            vertices,
            transform: RigidTransform::IDENTITY,
        });
        let h = self.constraints.handles.len() - 1;
        self.active_handle = Some(h);
        h
    }
}

/// Whether `transforms` are those of the handles of `c`, bit for bit (so a NaN pose
/// counts as unchanged, not as changed on every frame).
fn same_transforms(transforms: &[RigidTransform], c: &ConstraintSet) -> bool {
    let bits = |t: &RigidTransform| {
        let pivot = t.pivot.map(|p| p.map(f64::to_bits));
        (
            t.rotation.map(|r| r.map(f64::to_bits)),
            t.translation.map(f64::to_bits),
            pivot,
        )
    };
    transforms.len() == c.handles.len()
        && transforms
            .iter()
            .zip(&c.handles)
            .all(|(a, h)| bits(a) == bits(&h.transform))
}

#[cfg(test)]
mod tests {
    use super::*;
    use cactus_arap::EnergyKind;
    use std::cell::RefCell;
    use std::rc::Rc;

    /// The inline engine, recording the kind of every command sent.
    struct Recording {
        inner: InlineEngine,
        sent: Rc<RefCell<Vec<String>>>,
    }

    impl SolveEngine for Recording {
        fn send(&mut self, command: Command) {
            let kind = match &command {
                Command::Setup(s) => {
                    format!("setup {:?} {}", s.options.energy, s.options.smoothness)
                }
                Command::Smoothness(a) => format!("smoothness {a}"),
                Command::Mesh(m) => format!("mesh {}", m.mesh_id),
                other => format!("{other:?}").chars().take(12).collect(),
            };
            self.sent.borrow_mut().push(kind);
            self.inner.send(command);
        }
        fn poll(&mut self, budget_ms: Option<f64>) -> Vec<Event> {
            self.inner.poll(budget_ms)
        }
        fn is_inline(&self) -> bool {
            true
        }
        fn name(&self) -> &'static str {
            "recording"
        }
    }

    fn setups(sent: &[String]) -> Vec<&String> {
        sent.iter().filter(|s| s.starts_with("setup")).collect()
    }

    /// A recording inline engine that writes into `sent`.
    fn recording(sent: &Rc<RefCell<Vec<String>>>) -> Box<Recording> {
        Box::new(Recording {
            inner: InlineEngine::default(),
            sent: sent.clone(),
        })
    }

    /// The bar demo in a session with a [`Recording`] engine: its anchors static and its
    /// handle region one handle at `transform`.
    struct RecordedBar {
        doc: Document,
        session: Session,
        sent: Rc<RefCell<Vec<String>>>,
        /// The demo's static vertices.
        static_vertices: Vec<u32>,
    }

    fn recorded_bar(transform: RigidTransform) -> RecordedBar {
        let demo = cactus_mesh::demo::build("bar").expect("bar");
        let doc = Document::new("bar", demo.mesh, Vec::new());
        let sent = Rc::new(RefCell::new(Vec::new()));
        let mut session = Session::default();
        session.set_engine(recording(&sent));
        session.constraints = ConstraintSet {
            static_vertices: demo.static_vertices.clone(),
            handles: vec![Handle {
                vertices: demo.handle_vertices,
                transform,
            }],
        };
        RecordedBar {
            doc,
            session,
            sent,
            static_vertices: demo.static_vertices,
        }
    }

    /// `frames` ticks of `session` on `doc`.
    fn settle(session: &mut Session, doc: &mut Document, frames: usize) {
        for _ in 0..frames {
            session.tick(doc);
        }
    }

    #[test]
    fn spokes_smooth_rotations_and_the_smoothness_share_one_factorization() {
        let RecordedBar {
            mut doc,
            mut session,
            sent,
            ..
        } = recorded_bar(RigidTransform {
            translation: [0.3, 0.0, 0.0],
            ..RigidTransform::IDENTITY
        });
        let settle = |session: &mut Session, doc: &mut Document| settle(session, doc, 200);
        settle(&mut session, &mut doc);
        // Plain spokes runs as smooth-rotations at α = 0 (bitwise spokes).
        assert_eq!(setups(&sent.borrow()), ["setup SmoothRotations 0"]);
        let spokes_shape = doc.cur_pos.clone();

        session.options.energy = EnergyKind::SmoothRotations;
        settle(&mut session, &mut doc);
        session.options.smoothness = 0.5;
        settle(&mut session, &mut doc);
        {
            let sent = sent.borrow();
            assert_eq!(setups(&sent).len(), 1, "{sent:?}");
            let alphas: Vec<&String> = sent.iter().filter(|s| s.starts_with("smooth")).collect();
            assert_eq!(alphas, ["smoothness 0.02", "smoothness 0.5"]);
        }
        assert!(
            doc.cur_pos != spokes_shape,
            "the bending term changed nothing"
        );

        // Another matrix: a new factorization.
        session.options.energy = EnergyKind::SpokesAndRims;
        settle(&mut session, &mut doc);
        assert_eq!(setups(&sent.borrow()).len(), 2);
    }

    /// The rest shape and triangles go to the engine once per mesh and rest shape, not
    /// with every setup: anchor edits set up again on the mesh the engine holds; apply as
    /// rest, a new engine and a new mesh send it again.
    #[test]
    fn the_mesh_is_sent_once_per_rest_shape() {
        let RecordedBar {
            mut doc,
            mut session,
            sent,
            static_vertices,
        } = recorded_bar(RigidTransform::IDENTITY);
        let settle = |session: &mut Session, doc: &mut Document| settle(session, doc, 50);
        let meshes = |sent: &Rc<RefCell<Vec<String>>>| -> Vec<String> {
            sent.borrow()
                .iter()
                .filter(|s| s.starts_with("mesh"))
                .cloned()
                .collect()
        };
        settle(&mut session, &mut doc);
        for k in 0..3 {
            let (c, _) = session.constraints_mut();
            c.static_vertices.truncate(static_vertices.len() - 1 - k);
            settle(&mut session, &mut doc);
        }
        assert_eq!(setups(&sent.borrow()).len(), 4, "{:?}", sent.borrow());
        assert_eq!(meshes(&sent), ["mesh 1"]);
        assert!(!session.status.failed, "{:?}", session.status.message);
        session.rest_changed();
        settle(&mut session, &mut doc);
        assert_eq!(meshes(&sent), ["mesh 1", "mesh 2"]);
        session.set_engine(recording(&sent));
        settle(&mut session, &mut doc);
        assert_eq!(meshes(&sent), ["mesh 1", "mesh 2", "mesh 3"]);
        assert!(!session.status.failed, "{:?}", session.status.message);
    }

    /// A drag goes to the solver as one edit: its start before its first pose, its end
    /// after the release's pose (which the solver must still count as the drag's).
    #[test]
    fn a_drag_is_bracketed_by_its_start_and_an_end_after_the_release_pose() {
        let RecordedBar {
            mut doc,
            mut session,
            sent,
            ..
        } = recorded_bar(RigidTransform::IDENTITY);
        settle(&mut session, &mut doc, 5);
        sent.borrow_mut().clear();
        for (k, dragging) in [true, true, true, false, false].into_iter().enumerate() {
            session.set_dragging(dragging);
            session.constraints.handles[0].transform.translation = [0.05 * k as f64, 0.0, 0.0];
            session.tick(&mut doc);
        }
        let sent = sent.borrow();
        let kinds: Vec<&str> = sent
            .iter()
            .map(|s| s.as_str())
            .filter(|s| s.starts_with("Drag") || s.starts_with("Transforms"))
            .collect();
        assert_eq!(
            kinds,
            [
                "Drag(true)",
                // The first pose equals the last one sent (k = 0): nothing to send.
                "Transforms([",
                "Transforms([",
                "Transforms([",
                "Drag(false)",
                "Transforms([",
            ],
            "{sent:?}"
        );
    }

    /// A worker one frame behind: what it computes in one poll arrives with the next,
    /// after the UI may have sent more commands.
    #[derive(Default)]
    struct Lagging {
        driver: cactus_live::Driver,
        in_flight: Vec<Event>,
    }

    impl SolveEngine for Lagging {
        fn send(&mut self, command: Command) {
            let events = self.driver.receive(command);
            self.in_flight.extend(events);
        }
        fn poll(&mut self, _budget_ms: Option<f64>) -> Vec<Event> {
            let arrived = std::mem::take(&mut self.in_flight);
            if arrived.iter().any(|e| matches!(e, Event::Progress(_))) {
                self.send(Command::Ack);
            }
            if self.driver.has_work() {
                let events = self.driver.slice();
                self.in_flight.extend(events);
            }
            arrived
        }
        fn is_inline(&self) -> bool {
            false
        }
        fn name(&self) -> &'static str {
            "lagging"
        }
    }

    /// Found by the browser's API fuzz test: the rest pose's progress ("converged", at
    /// the energy floor) reached the page after a handle move had been sent, and the
    /// editor showed "converged" for the moved handle with a relative gradient of 300.
    #[test]
    fn progress_computed_before_a_handle_move_does_not_say_the_move_converged() {
        let demo = cactus_mesh::demo::build("bar").expect("bar");
        let mut doc = Document::new("bar", demo.mesh, Vec::new());
        let mut session = Session::default();
        session.set_engine(Box::<Lagging>::default());
        session.constraints = ConstraintSet {
            static_vertices: demo.static_vertices,
            handles: vec![Handle {
                vertices: demo.handle_vertices,
                transform: RigidTransform::IDENTITY,
            }],
        };
        // The setup goes out (after a frame showing "preparing") and the worker
        // converges the rest pose at once; its answer is still on the way.
        for _ in 0..2 {
            session.tick(&mut doc);
        }
        assert!(!session.status.converged, "nothing has arrived yet");
        session.constraints.handles[0].transform.translation = [0.3, 0.2, 0.0];
        session.tick(&mut doc);
        let crossed = session.status.total_iterations;
        assert!(crossed > 0, "the rest pose's progress arrived");
        assert!(
            !session.status.converged,
            "the rest pose's answer was taken for the moved handle's: {:?}",
            session.status
        );
        let mut ticks = 0;
        while !session.status.converged && ticks < 2000 {
            session.tick(&mut doc);
            ticks += 1;
        }
        assert!(session.status.converged, "{:?}", session.status);
        assert!(
            session.status.relative_gradient <= session.run.tolerance,
            "{:?}",
            session.status
        );
        assert!(doc.cur_pos != doc.rest_pos, "the shape follows the handle");
    }
}
