//! Undo and redo of selection, handle and pose edits (Ctrl+Z, Ctrl+Shift+Z, Ctrl+Y).
//!
//! ARAP is not convex: the shape the solver reaches depends on the path it took. So a step
//! restores the constraints *and* the exact positions the user saw before the edit
//! ([`Pose`]), rather than re-solving for the old constraints. Poses are shared between
//! steps whose positions did not change (a paint stroke holds the solver, so every
//! selection edit shares its neighbour's buffer), and the history is bounded in bytes:
//! the oldest steps go first.

use std::collections::VecDeque;
use std::sync::Arc;

use cactus_arap::ConstraintSet;

use crate::session::SolveStatus;

/// The shape the user saw when a step was recorded, and what the solver panel said of it.
#[derive(Clone, Debug)]
pub struct Pose {
    /// n × 3 current positions, model units. Shared between steps (and with the
    /// document's cache) while the shape does not change.
    pub cur_pos: Arc<Vec<[f64; 3]>>,
    /// The solver status shown with this shape.
    pub status: SolveStatus,
}

impl Pose {
    /// Heap bytes of the positions.
    fn bytes(&self) -> usize {
        self.cur_pos.len() * std::mem::size_of::<[f64; 3]>()
    }
}

/// What one undo step restores: the constraints (selection and handle poses), which handle
/// is active, and the shape.
#[derive(Clone, Debug)]
pub struct EditState {
    /// Static anchors and handles with their transforms.
    pub constraints: ConstraintSet,
    /// The active handle.
    pub active_handle: Option<usize>,
    /// The shape shown; `None` without a mesh.
    pub pose: Option<Pose>,
}

impl EditState {
    /// Whether this state has the same constraints and active handle (the edit the user
    /// made; the pose follows from the solver).
    pub fn same_edit(&self, constraints: &ConstraintSet, active_handle: Option<usize>) -> bool {
        self.active_handle == active_handle && self.constraints == *constraints
    }
}

/// Bounded undo/redo stacks of [`EditState`]s.
pub struct UndoStack {
    undo: VecDeque<EditState>,
    redo: Vec<EditState>,
    /// The redo steps that the last [`UndoStack::push`] set aside: they come back if that
    /// step turns out to change nothing ([`UndoStack::drop_if_unchanged`]).
    stashed_redo: Option<Vec<EditState>>,
    budget_bytes: usize,
    /// Steps dropped for the step or byte limit since the last [`UndoStack::take_dropped`].
    dropped: usize,
}

/// Steps kept at most.
pub const MAX_STEPS: usize = 200;

/// Bytes of positions the history may hold by default (256 MiB).
pub const DEFAULT_BUDGET_BYTES: usize = 256 << 20;

impl Default for UndoStack {
    fn default() -> Self {
        Self::with_budget(DEFAULT_BUDGET_BYTES)
    }
}

impl UndoStack {
    /// An empty history that holds at most `budget_bytes` of positions (the newest undo
    /// step is kept even when it alone is larger).
    pub fn with_budget(budget_bytes: usize) -> Self {
        Self {
            undo: VecDeque::new(),
            redo: Vec::new(),
            stashed_redo: None,
            budget_bytes,
            dropped: 0,
        }
    }

    /// Records `before`, the state an edit is about to change. Sets redo aside: it is
    /// cleared unless [`UndoStack::drop_if_unchanged`] finds the edit changed nothing.
    pub fn push(&mut self, before: EditState) {
        self.undo.push_back(before);
        let redo = std::mem::take(&mut self.redo);
        // A second push without a drop in between: the first edit was real.
        self.stashed_redo = Some(redo);
        if self.undo.len() > MAX_STEPS {
            self.undo.pop_front();
            self.dropped += 1;
        }
        self.enforce_budget();
    }

    /// Forgets the last recorded step if the edit since left the constraints and active
    /// handle as they were (a click on empty space, a drag that did not move): the redo
    /// history comes back as if nothing happened.
    pub fn drop_if_unchanged(&mut self, constraints: &ConstraintSet, active_handle: Option<usize>) {
        let Some(redo) = self.stashed_redo.take() else {
            return;
        };
        if self
            .undo
            .back()
            .is_some_and(|s| s.same_edit(constraints, active_handle))
        {
            self.undo.pop_back();
            self.redo = redo;
        }
    }

    /// Takes back the step of the edit in progress (recorded by the last
    /// [`UndoStack::push`]): returns it for the caller to restore, and the redo history
    /// comes back. `None` if no edit is open.
    pub fn take_open(&mut self) -> Option<EditState> {
        let redo = self.stashed_redo.take()?;
        let state = self.undo.pop_back()?;
        self.redo = redo;
        Some(state)
    }

    /// The state to go back to, given the `current` one (which becomes redoable).
    pub fn undo(&mut self, current: EditState) -> Option<EditState> {
        self.stashed_redo = None;
        let prev = self.undo.pop_back()?;
        self.redo.push(current);
        self.enforce_budget();
        Some(prev)
    }

    /// The state to go forward to, given the `current` one.
    pub fn redo(&mut self, current: EditState) -> Option<EditState> {
        self.stashed_redo = None;
        let next = self.redo.pop()?;
        self.undo.push_back(current);
        self.enforce_budget();
        Some(next)
    }

    /// The undo steps, oldest first.
    pub fn undo_steps(&self) -> impl DoubleEndedIterator<Item = &EditState> + ExactSizeIterator {
        self.undo.iter()
    }

    /// The redo steps, the next one last.
    pub fn redo_steps(&self) -> impl DoubleEndedIterator<Item = &EditState> + ExactSizeIterator {
        self.redo.iter()
    }

    /// Replaces the history with `undo` (oldest first) and `redo` (the next one last), as
    /// a restored session had it; the step and byte limits apply.
    pub fn restore_steps(&mut self, undo: Vec<EditState>, redo: Vec<EditState>) {
        self.undo = undo.into();
        self.redo = redo;
        self.stashed_redo = None;
        while self.undo.len() > MAX_STEPS {
            self.undo.pop_front();
        }
        self.enforce_budget();
        self.dropped = 0;
    }

    /// Number of undoable steps.
    pub fn undo_len(&self) -> usize {
        self.undo.len()
    }

    /// Number of redoable steps.
    pub fn redo_len(&self) -> usize {
        self.redo.len()
    }

    /// Forgets everything (a new mesh was loaded).
    pub fn clear(&mut self) {
        self.undo.clear();
        self.redo.clear();
        self.stashed_redo = None;
    }

    /// Bytes of positions held, each shared buffer counted once.
    pub fn bytes(&self) -> usize {
        let mut seen: Vec<*const Vec<[f64; 3]>> = Vec::new();
        let stashed = self.stashed_redo.iter().flatten();
        let mut total = 0;
        for pose in self
            .undo
            .iter()
            .chain(&self.redo)
            .chain(stashed)
            .filter_map(|s| s.pose.as_ref())
        {
            let ptr = Arc::as_ptr(&pose.cur_pos);
            if !seen.contains(&ptr) {
                seen.push(ptr);
                total += pose.bytes();
            }
        }
        total
    }

    /// The byte limit of [`UndoStack::bytes`].
    pub fn budget_bytes(&self) -> usize {
        self.budget_bytes
    }

    /// How many old steps were dropped (for the step or byte limit) since the last call:
    /// the editor says so in Messages.
    pub fn take_dropped(&mut self) -> usize {
        std::mem::take(&mut self.dropped)
    }

    /// Drops the oldest undo steps while the history is over its byte budget, keeping the
    /// newest one.
    fn enforce_budget(&mut self) {
        while self.undo.len() > 1 && self.bytes() > self.budget_bytes {
            self.undo.pop_front();
            self.dropped += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(v: u32) -> EditState {
        EditState {
            constraints: ConstraintSet {
                static_vertices: vec![v],
                handles: Vec::new(),
            },
            active_handle: None,
            pose: None,
        }
    }

    fn vertex(s: &EditState) -> u32 {
        s.constraints.static_vertices[0]
    }

    fn posed(v: u32, cur_pos: &Arc<Vec<[f64; 3]>>) -> EditState {
        EditState {
            pose: Some(Pose {
                cur_pos: Arc::clone(cur_pos),
                status: SolveStatus::default(),
            }),
            ..state(v)
        }
    }

    #[test]
    fn undo_then_redo_round_trips() {
        let mut s = UndoStack::default();
        s.push(state(1));
        s.push(state(2));
        assert_eq!(s.undo(state(3)).as_ref().map(vertex), Some(2));
        assert_eq!(s.undo(state(2)).as_ref().map(vertex), Some(1));
        assert!(s.undo(state(1)).is_none());
        assert_eq!(s.redo(state(1)).as_ref().map(vertex), Some(2));
        assert_eq!(s.redo(state(2)).as_ref().map(vertex), Some(3));
        assert!(s.redo(state(3)).is_none());
    }

    #[test]
    fn a_new_edit_clears_redo_and_a_noop_keeps_it() {
        let mut s = UndoStack::default();
        s.push(state(1));
        let _ = s.undo(state(2));
        assert_eq!(s.redo_len(), 1);
        // An edit that changes nothing (still state 1): dropped, and redo comes back.
        s.push(state(1));
        s.drop_if_unchanged(&state(1).constraints, None);
        assert_eq!((s.undo_len(), s.redo_len()), (0, 1));
        // A real edit (1 → 5): kept, and redo is gone.
        s.push(state(1));
        s.drop_if_unchanged(&state(5).constraints, None);
        assert_eq!((s.undo_len(), s.redo_len()), (1, 0));
        // A drop without a push before it does nothing.
        s.drop_if_unchanged(&state(1).constraints, None);
        assert_eq!(s.undo_len(), 1);
    }

    #[test]
    fn shared_poses_count_once_and_the_budget_drops_the_oldest() {
        let n = 1000;
        let bytes = n * 24;
        let a = Arc::new(vec![[0.0; 3]; n]);
        let b = Arc::new(vec![[1.0; 3]; n]);
        let mut s = UndoStack::with_budget(2 * bytes);
        s.push(posed(1, &a));
        s.push(posed(2, &a));
        assert_eq!(s.bytes(), bytes, "one buffer shared by two steps");
        s.push(posed(3, &b));
        assert_eq!((s.bytes(), s.take_dropped()), (2 * bytes, 0));
        s.push(posed(4, &Arc::new(vec![[2.0; 3]; n])));
        // Over budget: steps 1 and 2 (buffer a) go, oldest first.
        assert_eq!(s.take_dropped(), 2);
        assert_eq!(s.undo_len(), 2);
        assert!(s.bytes() <= s.budget_bytes());
        assert_eq!(s.undo(state(9)).as_ref().map(vertex), Some(4));
        assert_eq!(s.undo(state(9)).as_ref().map(vertex), Some(3));
        assert!(s.undo(state(9)).is_none());
    }

    #[test]
    fn the_newest_step_stays_even_over_budget() {
        let big = Arc::new(vec![[0.0; 3]; 100]);
        let mut s = UndoStack::with_budget(10);
        s.push(posed(1, &big));
        s.push(posed(2, &Arc::new(vec![[1.0; 3]; 100])));
        assert_eq!(s.undo_len(), 1);
        assert_eq!(s.take_dropped(), 1);
    }
}
