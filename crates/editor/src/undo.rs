//! Undo and redo of selection and handle edits (Ctrl+Z, Ctrl+Shift+Z, Ctrl+Y).

use cactus_arap::ConstraintSet;

/// What one undo step restores: the constraints (selection and handle poses) and which
/// handle is active.
#[derive(Clone, Debug, PartialEq)]
pub struct EditState {
    /// Static anchors and handles with their transforms.
    pub constraints: ConstraintSet,
    /// The active handle.
    pub active_handle: Option<usize>,
}

/// Bounded undo/redo stacks of [`EditState`]s.
#[derive(Default)]
pub struct UndoStack {
    undo: Vec<EditState>,
    redo: Vec<EditState>,
}

/// Steps kept.
const CAP: usize = 200;

impl UndoStack {
    /// Records `before`, the state an edit is about to change. Clears redo.
    pub fn push(&mut self, before: EditState) {
        if self.undo.last() == Some(&before) {
            return;
        }
        self.undo.push(before);
        if self.undo.len() > CAP {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// Forgets the last recorded step if it equals `current` (an edit that changed
    /// nothing).
    pub fn drop_if_unchanged(&mut self, current: &EditState) {
        if self.undo.last() == Some(current) {
            self.undo.pop();
        }
    }

    /// The state to go back to, given the `current` one (which becomes redoable).
    pub fn undo(&mut self, current: EditState) -> Option<EditState> {
        let prev = self.undo.pop()?;
        self.redo.push(current);
        Some(prev)
    }

    /// The state to go forward to, given the `current` one.
    pub fn redo(&mut self, current: EditState) -> Option<EditState> {
        let next = self.redo.pop()?;
        self.undo.push(current);
        Some(next)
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
        }
    }

    #[test]
    fn undo_then_redo_round_trips() {
        let mut s = UndoStack::default();
        s.push(state(1));
        s.push(state(2));
        assert_eq!(s.undo(state(3)), Some(state(2)));
        assert_eq!(s.undo(state(2)), Some(state(1)));
        assert_eq!(s.undo(state(1)), None);
        assert_eq!(s.redo(state(1)), Some(state(2)));
        assert_eq!(s.redo(state(2)), Some(state(3)));
        assert_eq!(s.redo(state(3)), None);
    }

    #[test]
    fn a_new_edit_clears_redo_and_noops_are_dropped() {
        let mut s = UndoStack::default();
        s.push(state(1));
        let _ = s.undo(state(2));
        assert_eq!(s.redo_len(), 1);
        s.push(state(1));
        assert_eq!(s.redo_len(), 0);
        s.drop_if_unchanged(&state(1));
        assert_eq!(s.undo_len(), 0);
    }
}
