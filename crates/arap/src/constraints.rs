//! Constraint sets: static anchors and rigidly moved handles, and their validation.

use crate::error::ArapError;
use crate::transform::RigidTransform;

/// A group of vertices moved together by one rigid transform.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Handle {
    /// Vertex indices (into the rest positions); must not be empty. Duplicates are ignored.
    pub vertices: Vec<u32>,
    /// The current transform of the group.
    pub transform: RigidTransform,
}

/// All constraints of a solve: static anchors held at rest, and handles.
///
/// A vertex may belong to at most one group (the static anchors or one handle).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ConstraintSet {
    /// Vertices held at their rest positions. Duplicates are ignored.
    pub static_vertices: Vec<u32>,
    /// Rigidly moved groups, in order; [`crate::ArapSolver::set_handle_transforms`] takes
    /// one transform per handle in this order.
    pub handles: Vec<Handle>,
}

/// What a vertex is to the solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexRole {
    /// Unknown of the global solve.
    Free,
    /// Static anchor, held at rest.
    Static,
    /// Member of handle `h`.
    Handle(u32),
    /// In a mesh component with no constrained vertex: held rigidly at rest.
    UnconstrainedComponent,
    /// Referenced by no triangle: stays at rest.
    Unreferenced,
}

impl VertexRole {
    /// Whether the vertex is an unknown of the global solve.
    pub fn is_free(self) -> bool {
        self == Self::Free
    }
}

impl ConstraintSet {
    /// Whether the set holds no vertex at all.
    pub fn is_empty(&self) -> bool {
        self.static_vertices.is_empty() && self.handles.iter().all(|h| h.vertices.is_empty())
    }

    /// Validates indices, empty handles and conflicts for a mesh of `vertex_count`
    /// vertices, and returns the role of every vertex (length `vertex_count`):
    /// `Static`, `Handle(h)` or `Free`.
    pub fn roles(&self, vertex_count: usize) -> Result<Vec<VertexRole>, ArapError> {
        if self.is_empty() {
            return Err(ArapError::NoConstraints);
        }
        let mut roles = vec![VertexRole::Free; vertex_count];
        let name = |r: VertexRole| match r {
            VertexRole::Handle(h) => format!("handle {h}"),
            _ => "static anchors".to_string(),
        };
        let mut assign = |v: u32, role: VertexRole| -> Result<(), ArapError> {
            let slot = roles
                .get_mut(v as usize)
                .ok_or_else(|| ArapError::IndexOutOfRange {
                    what: name(role),
                    index: u64::from(v),
                    vertex_count,
                })?;
            if *slot != VertexRole::Free && *slot != role {
                return Err(ArapError::ConflictingConstraint {
                    vertex: v,
                    first: name(*slot),
                    second: name(role),
                });
            }
            *slot = role;
            Ok(())
        };
        for &v in &self.static_vertices {
            assign(v, VertexRole::Static)?;
        }
        for (h, handle) in self.handles.iter().enumerate() {
            if handle.vertices.is_empty() {
                return Err(ArapError::EmptyHandle { handle: h });
            }
            let hid = u32::try_from(h).unwrap_or(u32::MAX);
            for &v in &handle.vertices {
                assign(v, VertexRole::Handle(hid))?;
            }
        }
        Ok(roles)
    }
}
