//! Selection edits on the constraint set: painting static anchors and handle groups,
//! erasing, clearing and inverting. Pure functions of the constraints, so the pointer
//! tools, the side panel's buttons and the tests share them.

use cactus_arap::{ConstraintSet, Handle, RigidTransform};

/// The tool that a left-drag on the mesh uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Left-drag always orbits (key Q).
    Navigate,
    /// Paint static anchors (key 1).
    Static,
    /// Paint handle regions (key 2).
    Handle,
    /// Remove any constraint (key 3).
    Erase,
}

impl Tool {
    /// Whether a left-drag on the mesh paints instead of orbiting.
    pub fn selects(self) -> bool {
        self != Tool::Navigate
    }

    /// Label for the UI, with its key.
    pub fn label(self) -> &'static str {
        match self {
            Tool::Navigate => "Navigate (Q)",
            Tool::Static => "Static (1)",
            Tool::Handle => "Handle (2)",
            Tool::Erase => "Erase (3)",
        }
    }
}

/// How a selection edit combines with what is there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SelectOp {
    /// Replace the tool's set (plain click or box).
    Replace,
    /// Add to it (Shift, or painting).
    Add,
    /// Remove from it (Ctrl).
    Subtract,
}

impl SelectOp {
    /// The op for modifiers: Ctrl subtracts, Shift adds, otherwise `plain`.
    pub fn from_modifiers(m: egui::Modifiers, plain: SelectOp) -> Self {
        if m.ctrl || m.command {
            SelectOp::Subtract
        } else if m.shift {
            SelectOp::Add
        } else {
            plain
        }
    }
}

/// The handle a handle-mode stroke over `vertices` edits: an existing handle that the
/// vertices touch, or `None` (the stroke creates a new one).
pub fn touched_handle(c: &ConstraintSet, vertices: &[u32]) -> Option<usize> {
    c.handles
        .iter()
        .position(|h| vertices.iter().any(|v| h.vertices.binary_search(v).is_ok()))
}

/// Applies one selection edit of `tool` with `op` over `vertices` (any order).
///
/// `target_handle`: for [`Tool::Handle`], the handle being painted (created on the first
/// call of a stroke that touches no handle, then reused). Keeps every vertex list sorted
/// and unique, gives each vertex at most one role, drops empty handles and keeps
/// `active` pointing at the same handle. Returns true if anything changed.
pub fn apply(
    c: &mut ConstraintSet,
    active: &mut Option<usize>,
    target_handle: &mut Option<usize>,
    tool: Tool,
    op: SelectOp,
    vertices: &[u32],
) -> bool {
    let before = c.clone();
    let mut sel: Vec<u32> = vertices.to_vec();
    sel.sort_unstable();
    sel.dedup();
    match (tool, op) {
        (Tool::Navigate, _) => {}
        (Tool::Erase, _) => {
            subtract(&mut c.static_vertices, &sel);
            for h in &mut c.handles {
                subtract(&mut h.vertices, &sel);
            }
        }
        (Tool::Static, SelectOp::Subtract) => subtract(&mut c.static_vertices, &sel),
        (Tool::Static, add_or_replace) => {
            for h in &mut c.handles {
                subtract(&mut h.vertices, &sel);
            }
            if add_or_replace == SelectOp::Replace {
                c.static_vertices = sel.clone();
            } else {
                union(&mut c.static_vertices, &sel);
            }
        }
        (Tool::Handle, SelectOp::Subtract) => {
            for h in &mut c.handles {
                subtract(&mut h.vertices, &sel);
            }
        }
        (Tool::Handle, add_or_replace) => {
            let h = match target_handle.filter(|&h| h < c.handles.len()) {
                Some(h) => h,
                None => {
                    let h = touched_handle(c, &sel).unwrap_or_else(|| {
                        c.handles.push(Handle {
                            vertices: Vec::new(),
                            transform: RigidTransform::IDENTITY,
                        });
                        c.handles.len() - 1
                    });
                    *target_handle = Some(h);
                    h
                }
            };
            subtract(&mut c.static_vertices, &sel);
            for (i, other) in c.handles.iter_mut().enumerate() {
                if i != h {
                    subtract(&mut other.vertices, &sel);
                }
            }
            if add_or_replace == SelectOp::Replace {
                c.handles[h].vertices = sel.clone();
            } else {
                union(&mut c.handles[h].vertices, &sel);
            }
            *active = Some(h);
        }
    }
    drop_empty_handles(c, active, target_handle);
    *c != before
}

/// Removes every constraint of the tool: static anchors, the active handle, or all.
pub fn clear(c: &mut ConstraintSet, active: &mut Option<usize>, tool: Tool) -> bool {
    let before = c.clone();
    match tool {
        Tool::Static => c.static_vertices.clear(),
        Tool::Handle => {
            if let Some(h) = *active
                && h < c.handles.len()
            {
                c.handles.remove(h);
                // The last handle becomes active (below), as when a stroke empties one.
                *active = None;
            }
        }
        Tool::Erase | Tool::Navigate => {
            c.static_vertices.clear();
            c.handles.clear();
            *active = None;
        }
    }
    drop_empty_handles(c, active, &mut None);
    *c != before
}

/// Inverts the static set among vertices that are not in any handle (Static tool), or
/// the active handle among vertices that are neither static nor in another handle
/// (Handle tool). `referenced[v]` is false for vertices no triangle uses (never
/// selected).
pub fn invert(
    c: &mut ConstraintSet,
    active: &mut Option<usize>,
    tool: Tool,
    referenced: &[bool],
) -> bool {
    let before = c.clone();
    let n = referenced.len() as u32;
    let in_handles = |c: &ConstraintSet, v: u32, except: Option<usize>| {
        c.handles
            .iter()
            .enumerate()
            .any(|(i, h)| Some(i) != except && h.vertices.binary_search(&v).is_ok())
    };
    match tool {
        Tool::Static => {
            let inverted: Vec<u32> = (0..n)
                .filter(|&v| referenced[v as usize])
                .filter(|v| c.static_vertices.binary_search(v).is_err())
                .filter(|&v| !in_handles(c, v, None))
                .collect();
            c.static_vertices = inverted;
        }
        Tool::Handle => {
            if let Some(h) = active.filter(|&h| h < c.handles.len()) {
                let inverted: Vec<u32> = (0..n)
                    .filter(|&v| referenced[v as usize])
                    .filter(|v| c.handles[h].vertices.binary_search(v).is_err())
                    .filter(|v| c.static_vertices.binary_search(v).is_err())
                    .filter(|&v| !in_handles(c, v, Some(h)))
                    .collect();
                c.handles[h].vertices = inverted;
            }
        }
        Tool::Erase | Tool::Navigate => {}
    }
    drop_empty_handles(c, active, &mut None);
    *c != before
}

fn drop_empty_handles(
    c: &mut ConstraintSet,
    active: &mut Option<usize>,
    target: &mut Option<usize>,
) {
    let mut i = 0;
    while i < c.handles.len() {
        if c.handles[i].vertices.is_empty() {
            c.handles.remove(i);
            for slot in [&mut *active, &mut *target] {
                *slot = match *slot {
                    Some(a) if a == i => None,
                    Some(a) if a > i => Some(a - 1),
                    other => other,
                };
            }
        } else {
            i += 1;
        }
    }
    if active.is_none() && !c.handles.is_empty() {
        *active = Some(c.handles.len() - 1);
    }
}

/// `set ∪= add`, both sorted unique.
fn union(set: &mut Vec<u32>, add: &[u32]) {
    if add.is_empty() {
        return;
    }
    let mut out = Vec::with_capacity(set.len() + add.len());
    let (mut i, mut j) = (0, 0);
    while i < set.len() || j < add.len() {
        let next = match (set.get(i), add.get(j)) {
            (Some(&a), Some(&b)) if a == b => {
                i += 1;
                j += 1;
                a
            }
            (Some(&a), Some(&b)) if a < b => {
                i += 1;
                a
            }
            (Some(_), Some(&b)) => {
                j += 1;
                b
            }
            (Some(&a), None) => {
                i += 1;
                a
            }
            (None, Some(&b)) => {
                j += 1;
                b
            }
            (None, None) => break,
        };
        out.push(next);
    }
    *set = out;
}

/// `set −= remove`, both sorted unique.
fn subtract(set: &mut Vec<u32>, remove: &[u32]) {
    if remove.is_empty() || set.is_empty() {
        return;
    }
    set.retain(|v| remove.binary_search(v).is_err());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paint(c: &mut ConstraintSet, tool: Tool, op: SelectOp, v: &[u32]) -> (bool, Option<usize>) {
        let mut active = None;
        let mut target = None;
        let changed = apply(c, &mut active, &mut target, tool, op, v);
        (changed, active)
    }

    #[test]
    fn static_paint_adds_sorted_unique_and_steals_from_handles() {
        let mut c = ConstraintSet::default();
        paint(&mut c, Tool::Handle, SelectOp::Add, &[5, 6, 7]);
        paint(&mut c, Tool::Static, SelectOp::Add, &[3, 1, 3, 6]);
        assert_eq!(c.static_vertices, vec![1, 3, 6]);
        assert_eq!(c.handles[0].vertices, vec![5, 7]);
        paint(&mut c, Tool::Static, SelectOp::Subtract, &[3]);
        assert_eq!(c.static_vertices, vec![1, 6]);
        paint(&mut c, Tool::Static, SelectOp::Replace, &[9]);
        assert_eq!(c.static_vertices, vec![9]);
    }

    #[test]
    fn handle_strokes_create_groups_or_extend_the_touched_one() {
        let mut c = ConstraintSet::default();
        let (_, a) = paint(&mut c, Tool::Handle, SelectOp::Add, &[1, 2]);
        assert_eq!(a, Some(0));
        let (_, b) = paint(&mut c, Tool::Handle, SelectOp::Add, &[10, 11]);
        assert_eq!(b, Some(1));
        assert_eq!(c.handles.len(), 2);
        // Touching handle 0 extends it instead of creating a third.
        let (_, a2) = paint(&mut c, Tool::Handle, SelectOp::Add, &[2, 3]);
        assert_eq!(a2, Some(0));
        assert_eq!(c.handles[0].vertices, vec![1, 2, 3]);
        assert_eq!(c.handles.len(), 2);
    }

    #[test]
    fn erase_removes_roles_and_empty_handles() {
        let mut c = ConstraintSet::default();
        paint(&mut c, Tool::Handle, SelectOp::Add, &[1, 2]);
        paint(&mut c, Tool::Handle, SelectOp::Add, &[8]);
        paint(&mut c, Tool::Static, SelectOp::Add, &[4]);
        let mut active = Some(1);
        let (changed, _) = (
            apply(
                &mut c,
                &mut active,
                &mut None,
                Tool::Erase,
                SelectOp::Add,
                &[1, 2, 4],
            ),
            (),
        );
        assert!(changed);
        assert!(c.static_vertices.is_empty());
        assert_eq!(c.handles.len(), 1);
        assert_eq!(c.handles[0].vertices, vec![8]);
        assert_eq!(active, Some(0), "active follows the remaining handle");
        // Nothing left to erase: no change.
        assert!(!apply(
            &mut c,
            &mut active,
            &mut None,
            Tool::Erase,
            SelectOp::Add,
            &[1]
        ));
    }

    #[test]
    fn invert_static_skips_handles_and_unreferenced() {
        let mut c = ConstraintSet::default();
        paint(&mut c, Tool::Static, SelectOp::Add, &[0, 1]);
        paint(&mut c, Tool::Handle, SelectOp::Add, &[4]);
        let referenced = [true, true, true, true, true, false];
        let mut active = Some(0);
        assert!(invert(&mut c, &mut active, Tool::Static, &referenced));
        assert_eq!(c.static_vertices, vec![2, 3]);
    }

    #[test]
    fn clear_handle_removes_only_the_active_one() {
        let mut c = ConstraintSet::default();
        paint(&mut c, Tool::Handle, SelectOp::Add, &[1]);
        paint(&mut c, Tool::Handle, SelectOp::Add, &[2]);
        let mut active = Some(0);
        assert!(clear(&mut c, &mut active, Tool::Handle));
        assert_eq!(c.handles.len(), 1);
        assert_eq!(c.handles[0].vertices, vec![2]);
    }

    #[test]
    fn clear_leaves_the_active_handle_in_range() {
        // Found by the monkey test: Clear kept pointing at a removed handle, so the
        // remaining one had no gizmo.
        for tool in [Tool::Handle, Tool::Erase, Tool::Navigate] {
            let mut c = ConstraintSet::default();
            paint(&mut c, Tool::Handle, SelectOp::Add, &[1]);
            paint(&mut c, Tool::Handle, SelectOp::Add, &[2]);
            let mut active = Some(1);
            assert!(clear(&mut c, &mut active, tool));
            let expected = if tool == Tool::Handle { Some(0) } else { None };
            assert_eq!(active, expected, "{tool:?}");
            assert!(active.is_none_or(|a| a < c.handles.len()), "{tool:?}");
        }
    }

    #[test]
    fn union_merges_sorted_lists() {
        let mut s = vec![1, 4, 9];
        union(&mut s, &[0, 4, 5, 10]);
        assert_eq!(s, vec![0, 1, 4, 5, 9, 10]);
    }
}
