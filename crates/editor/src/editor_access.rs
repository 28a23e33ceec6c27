//! The editor's surface for its shells (`crates/web`, the native app) and for tests:
//! read access to its state, and the few settings a shell or a script sets directly.
//! Everything else changes through the editor's own actions (`load_demo`,
//! `apply_scene`, `undo`, the tools and panels), which keep its invariants: the
//! constraint lists sorted and unique, an undo step per edit, the solver told.

use cactus_arap::{RigidTransform, RunOptions, SolverOptions};

use crate::document::Document;
use crate::editor::{Editor, FrameStats, Level};
use crate::engine::SolveEngine;
use crate::gizmo::{GizmoKind, GizmoState};
use crate::messages::Messages;
use crate::selection::{SelectOp, Tool};
use crate::session::Session;
use crate::undo::UndoStack;
use crate::viewport::ViewState;

/// The brush radius slider's range, as a fraction of the mesh's bounding-box diagonal.
pub const BRUSH_RADIUS_RANGE: std::ops::RangeInclusive<f32> = 0.002..=0.5;

impl Editor {
    /// The mesh being edited, if one loaded.
    pub fn doc(&self) -> Option<&Document> {
        self.doc.as_ref()
    }

    /// The mesh being edited, to change its shape or colours directly (a script's or a
    /// test's edit: no undo step; call [`Document::positions_changed`] after moving it).
    pub fn doc_mut(&mut self) -> Option<&mut Document> {
        self.doc.as_mut()
    }

    /// Camera and display settings.
    pub fn view(&self) -> &ViewState {
        &self.view
    }

    /// Camera and display settings, to change (what the view menu and the mouse do).
    pub fn view_mut(&mut self) -> &mut ViewState {
        &mut self.view
    }

    /// Constraints, options and the live solver's status.
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// The tool a left-drag on the mesh uses.
    pub fn tool(&self) -> Tool {
        self.tool
    }

    /// Chooses the tool a left-drag on the mesh uses (the toolbar's buttons).
    pub fn set_tool(&mut self, tool: Tool) {
        self.tool = tool;
    }

    /// Brush radius as a fraction of the mesh's bounding-box diagonal.
    pub fn brush_radius_frac(&self) -> f32 {
        self.brush_radius_frac
    }

    /// Sets the brush radius (a fraction of the diagonal, clamped to
    /// [`BRUSH_RADIUS_RANGE`]; NaN keeps the radius).
    pub fn set_brush_radius_frac(&mut self, frac: f32) {
        if !frac.is_nan() {
            self.brush_radius_frac =
                frac.clamp(*BRUSH_RADIUS_RANGE.start(), *BRUSH_RADIUS_RANGE.end());
        }
    }

    /// The gizmo on the active handle.
    pub fn gizmo(&self) -> &GizmoState {
        &self.gizmo
    }

    /// Switches the gizmo between translate and rotate (the toolbar's W and E).
    pub fn set_gizmo_kind(&mut self, kind: GizmoKind) {
        self.gizmo.kind = kind;
    }

    /// Undo and redo steps of selection and handle edits.
    pub fn undo_stack(&self) -> &UndoStack {
        &self.undo
    }

    /// Replaces the undo history with an empty one holding at most `bytes` of steps.
    pub fn reset_undo_with_budget(&mut self, bytes: usize) {
        self.undo = UndoStack::with_budget(bytes);
    }

    /// Messages for the user, oldest first, grouped by mesh.
    pub fn messages(&self) -> &Messages {
        &self.messages
    }

    /// Adds a message for the user (a shell's, e.g. a failed file read).
    pub fn push_message(&mut self, level: Level, text: String) {
        self.messages.push((level, text));
    }

    /// Frame counters.
    pub fn stats(&self) -> &FrameStats {
        &self.stats
    }

    /// Runs the solver behind `engine` (a worker thread, a Web Worker) from now on; the
    /// current problem is set up again there.
    pub fn set_engine(&mut self, engine: Box<dyn SolveEngine>) {
        self.session.set_engine(engine);
    }

    /// Sets handle `h`'s rigid transform as one frame of a gizmo drag does (no undo step:
    /// [`Editor::record_undo`] first makes one). Returns `false`, changing nothing, when
    /// there is no handle `h`.
    pub fn move_handle(&mut self, h: usize, transform: RigidTransform) -> bool {
        match self.session.transform_mut(h) {
            Some(t) => {
                *t = transform;
                true
            }
            None => false,
        }
    }

    /// One selection edit, as one dab of a brush stroke of `tool` with `op` over
    /// `vertices` (any order, out-of-range ones ignored) does: the lists stay sorted and
    /// unique, a vertex keeps at most one role. No undo step ([`Editor::record_undo`]
    /// first makes one). Returns whether anything changed.
    pub fn select_with(&mut self, tool: Tool, op: SelectOp, vertices: &[u32]) -> bool {
        let n = self.vertex_count() as u32;
        let vertices: Vec<u32> = vertices.iter().copied().filter(|&v| v < n).collect();
        let (constraints, active) = self.session.constraints_mut();
        crate::selection::apply(constraints, active, &mut None, tool, op, &vertices)
    }

    /// Replaces the solver options (what the side panel's Solver section sets).
    pub fn set_solver_options(&mut self, options: SolverOptions) {
        self.session.options = options;
    }

    /// Replaces the run options (initialisation, stopping rule, safety limit).
    pub fn set_run_options(&mut self, run: RunOptions) {
        self.session.run = run;
    }

    /// Per-frame time budget of an inline solver, ms (clamped to the panel's 1 to 100
    /// ms; 0 runs one iteration per frame).
    pub fn set_budget_ms(&mut self, ms: f64) {
        if !ms.is_nan() {
            self.session.budget_ms = ms.clamp(0.0, 100.0);
        }
    }

    /// Pins what differs between runs of the same session in the side panel, for
    /// snapshot tests: 1 ms per iteration, a 10 ms factorization, an empty energy plot.
    #[doc(hidden)]
    pub fn pin_timings_for_snapshots(&mut self) {
        self.session.status.last_iteration_ms = 1.0;
        self.session.status.factor_ms = 10.0;
        self.session.history = Default::default();
    }
}
