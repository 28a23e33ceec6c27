//! Which vertices a solver moves: each vertex's role in both numberings, the free
//! vertices (the unknowns of the global step) and the constrained ones (written with
//! their targets).

use crate::constraints::VertexRole;
use crate::renumbering::Renumbering;

/// The vertex classes of a problem, fixed at setup.
pub(super) struct VertexClasses {
    /// Each vertex's role, the caller's numbering.
    pub(super) roles_input: Vec<VertexRole>,
    /// Each vertex's role, internal numbering.
    pub(super) roles_int: Vec<VertexRole>,
    /// The free vertices, internal numbering, increasing.
    pub(super) free: Vec<u32>,
    /// The constrained vertices (static, handle, held at rest, unreferenced), internal
    /// numbering, increasing.
    pub(super) constrained: Vec<u32>,
    /// Whether each vertex (internal numbering) is free.
    pub(super) free_mask: Vec<bool>,
}

impl VertexClasses {
    /// The classes of `roles_input` (the caller's numbering) under `numbering`.
    pub(super) fn new(roles_input: Vec<VertexRole>, numbering: &Renumbering) -> Self {
        let roles_int: Vec<VertexRole> = numbering.to_internal(&roles_input);
        let mut free = Vec::new();
        let mut constrained = Vec::new();
        for (v, r) in roles_int.iter().enumerate() {
            if r.is_free() {
                free.push(v as u32);
            } else {
                constrained.push(v as u32);
            }
        }
        let free_mask = roles_int.iter().map(|r| r.is_free()).collect();
        Self {
            roles_input,
            roles_int,
            free,
            constrained,
            free_mask,
        }
    }

    /// Each vertex's index among the free vertices (`u32::MAX` for the others),
    /// internal numbering.
    pub(super) fn free_index(&self) -> Vec<u32> {
        let mut index = vec![u32::MAX; self.roles_int.len()];
        for (i, &v) in self.free.iter().enumerate() {
            index[v as usize] = i as u32;
        }
        index
    }
}
