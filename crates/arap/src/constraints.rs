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

/// The centroid of the distinct vertices of `vertices` at `rest_pos` (summed in
/// increasing vertex order, then scaled by `1 / count`): the pivot of a handle that has
/// none of its own, as the solver rotates about it and the editor draws its gizmo.
/// `None` when `vertices` is empty or holds an index out of range.
pub fn handle_centroid(rest_pos: &[[f64; 3]], vertices: &[u32]) -> Option<[f64; 3]> {
    let mut vs = vertices.to_vec();
    vs.sort_unstable();
    vs.dedup();
    let mut c = [0.0; 3];
    for &v in &vs {
        let p = rest_pos.get(v as usize)?;
        for k in 0..3 {
            c[k] += p[k];
        }
    }
    let inv = 1.0 / vs.len() as f64;
    (!vs.is_empty()).then(|| c.map(|x| x * inv))
}

impl ConstraintSet {
    /// The same set with every vertex list sorted and free of duplicates: the form the
    /// editor keeps (its selection edits binary-search and merge the lists) and the
    /// solver works with. Transforms and the order of the handles stay.
    pub fn normalized(mut self) -> Self {
        let tidy = |v: &mut Vec<u32>| {
            v.sort_unstable();
            v.dedup();
        };
        tidy(&mut self.static_vertices);
        for h in &mut self.handles {
            tidy(&mut h.vertices);
        }
        self
    }

    /// Whether every vertex list is sorted and free of duplicates (see
    /// [`ConstraintSet::normalized`]).
    pub fn is_normalized(&self) -> bool {
        let tidy = |v: &[u32]| v.windows(2).all(|w| w[0] < w[1]);
        tidy(&self.static_vertices) && self.handles.iter().all(|h| tidy(&h.vertices))
    }

    /// The rotation centre of handle `h` in rest space: its transform's pivot, or else
    /// [`handle_centroid`] of its vertices (what the solver uses). `None` for a handle
    /// that does not exist, is empty or holds an index out of range.
    pub fn pivot(&self, rest_pos: &[[f64; 3]], h: usize) -> Option<[f64; 3]> {
        let handle = self.handles.get(h)?;
        match handle.transform.pivot {
            Some(p) => Some(p),
            None => handle_centroid(rest_pos, &handle.vertices),
        }
    }

    /// Whether the set holds no vertex at all.
    pub fn is_empty(&self) -> bool {
        self.static_vertices.is_empty() && self.handles.iter().all(|h| h.vertices.is_empty())
    }

    /// Per-vertex roles (`vertex_count` entries) that never fail, for display while a
    /// set is being edited: indices out of range are ignored, and a later role wins (a
    /// handle over static anchors, a later handle over an earlier one).
    /// [`ConstraintSet::roles`] refuses such sets instead.
    pub fn roles_lenient(&self, vertex_count: usize) -> Vec<VertexRole> {
        let mut roles = vec![VertexRole::Free; vertex_count];
        for &v in &self.static_vertices {
            if let Some(r) = roles.get_mut(v as usize) {
                *r = VertexRole::Static;
            }
        }
        for (h, handle) in self.handles.iter().enumerate() {
            for &v in &handle.vertices {
                if let Some(r) = roles.get_mut(v as usize) {
                    *r = VertexRole::Handle(h as u32);
                }
            }
        }
        roles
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transform::RigidTransform;

    #[test]
    fn lenient_roles_ignore_what_roles_refuses_and_let_later_roles_win() {
        let set = ConstraintSet {
            static_vertices: vec![0, 1, 9],
            handles: vec![
                Handle {
                    vertices: vec![1, 2],
                    transform: RigidTransform::IDENTITY,
                },
                Handle {
                    vertices: vec![2, 3, 40],
                    transform: RigidTransform::IDENTITY,
                },
            ],
        };
        // Out of range (9, 40) and overlapping (1, 2): refused by the checked roles.
        assert!(set.roles(5).is_err());
        assert_eq!(
            set.roles_lenient(5),
            vec![
                VertexRole::Static,
                VertexRole::Handle(0),
                VertexRole::Handle(1),
                VertexRole::Handle(1),
                VertexRole::Free,
            ]
        );
        // A valid set gives the checked roles.
        let valid = ConstraintSet {
            static_vertices: vec![0],
            handles: vec![Handle {
                vertices: vec![3],
                transform: RigidTransform::IDENTITY,
            }],
        };
        assert_eq!(valid.roles_lenient(5), valid.roles(5).expect("valid"));
    }
}
