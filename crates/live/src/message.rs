//! Commands to the live solver and the events it answers with.
//!
//! Every command that replaces the shape (a new problem, new positions, a fresh
//! initialisation) carries an `epoch` chosen by the sender; events carry the epoch of the
//! shape they belong to, so the receiver can drop progress that was computed for a shape
//! it has since replaced. Handle moves keep the epoch: they warm-start from the shape.

use cactus_arap::{
    ConstraintSet, Init, IterationStats, RigidTransform, RunOptions, SolverOptions, StopKind,
};

/// The mesh that later setups solve on: its rest shape and triangles. Sent once per mesh
/// (and again when the rest shape changes), not with every setup: at a million vertices
/// the two are 48 MB, and a setup follows every change of the anchors.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshData {
    /// The sender's name for this mesh; a [`Setup`] names the mesh it is for.
    pub mesh_id: u64,
    /// n × 3 rest positions, model units.
    pub rest_pos: Vec<[f64; 3]>,
    /// m × 3 vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// A new problem on the current mesh ([`Command::Mesh`]): constraints and options.
/// Building it factorizes the system.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    /// The shape epoch this problem starts.
    pub epoch: u64,
    /// The [`MeshData::mesh_id`] of the mesh it is for: a setup for another mesh than
    /// the current one fails.
    pub mesh_id: u64,
    /// Static anchors and handles, with the handles' current transforms.
    pub constraints: ConstraintSet,
    /// Energy (and its smoothness), weights and method.
    pub options: SolverOptions,
    /// The stopping rule and the iteration cap of each episode (its `init` is not read:
    /// iterations start from `cur_pos`, and [`Command::Initialise`] names its own).
    pub run: RunOptions,
    /// n × 3 starting shape (the editor's current shape: a warm start).
    pub cur_pos: Vec<[f64; 3]>,
}

/// What the live solver is told to do.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Replace the mesh (and drop the problem, which was on the old one); answered by
    /// nothing: the next [`Command::Setup`] uses it.
    Mesh(Box<MeshData>),
    /// Replace the problem (factorizes; answered by [`Event::Ready`] or
    /// [`Event::Failed`]).
    Setup(Box<Setup>),
    /// New handle transforms, one per handle in order; iterations resume warm-started.
    Transforms(Vec<RigidTransform>),
    /// Replace the shape (n × 3) and iterate from it.
    Positions {
        /// The new shape epoch.
        epoch: u64,
        /// n × 3 positions, model units.
        positions: Vec<[f64; 3]>,
    },
    /// Take this shape and these handle transforms as they are, without iterating: an
    /// undo or redo restores a pose the user saw, bit for bit. The solver then waits
    /// for the next change, which starts a new edit from this shape.
    Pose {
        /// The new shape epoch.
        epoch: u64,
        /// n × 3 positions, model units.
        positions: Vec<[f64; 3]>,
        /// One transform per handle, in order.
        transforms: Vec<RigidTransform>,
    },
    /// Restart from the configured initialisation (`rest` or `laplacian`).
    Initialise {
        /// The new shape epoch.
        epoch: u64,
        /// Which starting shape.
        init: Init,
    },
    /// A new stopping rule and iteration cap (the run options but `init`); iterations
    /// resume if the rule is stricter than the one met.
    Limits {
        /// Which stopping rule.
        stop: StopKind,
        /// Iterations per episode (an episode starts at every change of the problem): a
        /// safety limit.
        max_iterations: usize,
        /// Tolerance of the stopping rule (relative gradient norm, or relative energy
        /// change).
        tolerance: f64,
    },
    /// New bending stiffness `α` of the smooth-rotations energy (finite, ≥ 0): no new
    /// factorization; iterations resume warm-started as a new edit. Ignored by the
    /// other energies (the value is kept for a later switch).
    Smoothness(f64),
    /// A gizmo drag began (`true`) or ended (`false`, sent after the release's
    /// transforms). A drag is one edit for the stopping rule: its transforms after the
    /// first continue the edit even where the solver settled between two mouse moves,
    /// so the gradient reference stays the drag's, not that of one small move. While a
    /// drag lasts a worker also keeps its slices short ([`crate::driver`]).
    Drag(bool),
    /// Drop the problem (no constraints, or a new mesh); the solver goes idle.
    Clear,
    /// Flow control, not a solver change: the receiver has applied the events sent so
    /// far (see [`crate::Outbox`]).
    Ack,
}

/// The factorization of a [`Setup`] is done.
#[derive(Clone, Debug, PartialEq)]
pub struct Ready {
    /// The epoch of the setup.
    pub epoch: u64,
    /// Weights and matrix assembly, ms.
    pub setup_ms: f64,
    /// Setup plus factorization, ms (what the editor shows as "factorization").
    pub factor_ms: f64,
    /// Free vertices (unknowns of the global solve).
    pub free_vertices: usize,
    /// Mesh components with no constrained vertex, which stay at rest: one entry per
    /// component with its vertex count and smallest vertex index.
    pub unconstrained: Vec<(usize, u32)>,
}

/// Iterations run since the last progress event, with the shape they produced.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// The shape epoch the positions belong to.
    pub epoch: u64,
    /// Commands the solver had received (all but [`Command::Ack`], counted from its
    /// start) when it ran these iterations. A sender that has sent more commands since
    /// knows that `converged` and `capped` describe the problem as it was before them:
    /// a worker's progress can cross a handle move on its way.
    pub commands: u64,
    /// A new episode (constraints moved or the shape was replaced) started with these
    /// iterations: the energy plot puts a marker before them.
    pub episode_started: bool,
    /// Energies to append to the history: the starting energy first when an episode
    /// started, then one per iteration (model units²).
    pub energies: Vec<f64>,
    /// Statistics of the last iteration.
    pub last: IterationStats,
    /// Iterations run in this episode so far.
    pub episode_iterations: usize,
    /// The stopping rule held: the shape has settled. No more progress until the next
    /// command.
    pub converged: bool,
    /// The episode reached the iteration cap before the stopping rule held: iterations
    /// stopped, but the shape may not have settled.
    pub capped: bool,
    /// Gradient norm of the latest shape relative to that at the start of the edit (the
    /// first episode since the solver last stopped; a drag is one edit), the quantity of
    /// the gradient stopping rule; 0 at the energy floor (a rigid pose), where both
    /// gradients are rounding noise.
    pub relative_gradient: f64,
    /// n × 3 current shape, model units.
    pub positions: Vec<[f64; 3]>,
}

/// The epoch of an [`Event::Failed`] that is about the engine itself rather than one
/// problem: a worker that stopped, or a message that could not be decoded. Receivers
/// should stop using that engine.
pub const ENGINE_FAILED: u64 = u64::MAX;

/// What the live solver reports.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// A setup was factorized.
    Ready(Ready),
    /// A setup or an iteration failed; the solver is idle until the next setup.
    Failed {
        /// The epoch of the shape at the failure.
        epoch: u64,
        /// A one-line message for the user.
        message: String,
    },
    /// Iterations ran.
    Progress(Box<Progress>),
}

/// Drops the commands that a later one makes moot, for a solver that finds several
/// queued at once (e.g. after a long factorization): everything before the last
/// [`Command::Setup`] or [`Command::Clear`] except acknowledgements, drag starts and
/// ends (about the user, not the problem) and the last [`Command::Mesh`] (which the
/// setups after it need), in that order. A burst of anchor
/// edits then costs one factorization, not one per edit.
pub fn coalesce(commands: Vec<Command>) -> Vec<Command> {
    let Some(last_reset) = commands
        .iter()
        .rposition(|c| matches!(c, Command::Setup(_) | Command::Clear))
    else {
        return commands;
    };
    let last_mesh = commands[..last_reset]
        .iter()
        .rposition(|c| matches!(c, Command::Mesh(_)));
    let mut out = Vec::with_capacity(commands.len() - last_reset + 2);
    let mut mesh = None;
    let mut tail = Vec::new();
    for (i, command) in commands.into_iter().enumerate() {
        if i >= last_reset {
            tail.push(command);
        } else if Some(i) == last_mesh {
            mesh = Some(command);
        } else if matches!(command, Command::Ack | Command::Drag(_)) {
            out.push(command);
        }
    }
    out.extend(mesh);
    out.extend(tail);
    out
}
