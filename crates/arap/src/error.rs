//! Typed errors of the solver and the scene format.

use std::fmt;

/// Everything that can go wrong when setting up or running the ARAP solver, or reading a
/// scene. Every variant names the offending item so the message can be shown as is.
#[derive(Clone, Debug, PartialEq)]
pub enum ArapError {
    /// The constraint set holds no vertex at all (no static anchor, no handle vertex).
    NoConstraints,
    /// A vertex index is `>= vertex_count`. `what` says where it was found
    /// (for example `"triangle 12"`, `"static anchors"`, `"handle 0"`).
    IndexOutOfRange {
        /// Where the index was found.
        what: String,
        /// The offending index.
        index: u64,
        /// Number of vertices of the mesh.
        vertex_count: usize,
    },
    /// Handle `handle` has no vertex.
    EmptyHandle {
        /// Index of the handle in the constraint set.
        handle: usize,
    },
    /// A vertex appears in two different constraint groups.
    ConflictingConstraint {
        /// The vertex.
        vertex: u32,
        /// The first group, for example `"static anchors"` or `"handle 2"`.
        first: String,
        /// The second group.
        second: String,
    },
    /// A rest position is NaN or infinite.
    NonFiniteRestPosition {
        /// The vertex.
        vertex: usize,
    },
    /// A current position passed to a step is NaN or infinite.
    NonFinitePosition {
        /// The vertex.
        vertex: usize,
    },
    /// A handle transform (rotation, translation or pivot) holds NaN or infinity, or
    /// would move a handle vertex to a non-finite target.
    NonFiniteTarget {
        /// Index of the handle.
        handle: usize,
    },
    /// A handle rotation is not a proper rotation (not orthonormal within 1e-6, or det < 0),
    /// or a rotation axis has zero length.
    NotARotation {
        /// Index of the handle.
        handle: usize,
        /// What is wrong.
        detail: String,
    },
    /// `set_handle_transforms` got a different number of transforms than there are handles.
    HandleCountMismatch {
        /// Number of handles of the solver.
        expected: usize,
        /// Number of transforms given.
        got: usize,
    },
    /// An iteration produced a NaN or infinite position or energy: the targets or the
    /// shape are too large for `f64` arithmetic (for example a translation of 1e308).
    /// The solver's positions stay finite.
    NonFiniteResult {
        /// What was not finite: `"position of vertex N"` or `"energy"`.
        what: String,
    },
    /// A position slice has the wrong length.
    PositionCountMismatch {
        /// Number of vertices of the solver.
        expected: usize,
        /// Length of the slice given.
        got: usize,
    },
    /// The sparse Cholesky factorization failed: the matrix over the free vertices is not
    /// numerically positive definite (raw `cotan` weights on obtuse meshes can do this), or
    /// memory ran out.
    FactorizationFailed {
        /// Message of the underlying solver.
        detail: String,
    },
    /// A solver option is outside its range (e.g. an Anderson history of 0, a negative or
    /// NaN tolerance).
    InvalidOption {
        /// The option's name as in SCENE.json.
        option: &'static str,
        /// What is wrong and what is allowed.
        detail: String,
    },
    /// A scene JSON document could not be read. `line` and `column` are 1-based
    /// (0 when unknown).
    Scene {
        /// 1-based line of the problem, 0 when unknown.
        line: usize,
        /// 1-based column of the problem, 0 when unknown.
        column: usize,
        /// What is wrong.
        message: String,
    },
}

impl fmt::Display for ArapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoConstraints => {
                f.write_str("no constraints: add at least one static anchor or handle vertex")
            }
            Self::IndexOutOfRange {
                what,
                index,
                vertex_count,
            } => write!(
                f,
                "{what}: vertex index {index} is out of range (the mesh has {vertex_count} vertices)"
            ),
            Self::EmptyHandle { handle } => write!(f, "handle {handle} has no vertices"),
            Self::ConflictingConstraint {
                vertex,
                first,
                second,
            } => write!(f, "vertex {vertex} is in both {first} and {second}"),
            Self::NonFiniteRestPosition { vertex } => {
                write!(f, "rest position of vertex {vertex} is NaN or infinite")
            }
            Self::NonFinitePosition { vertex } => {
                write!(f, "current position of vertex {vertex} is NaN or infinite")
            }
            Self::NonFiniteTarget { handle } => write!(
                f,
                "handle {handle}: transform is NaN or infinite (or gives a non-finite target)"
            ),
            Self::NotARotation { handle, detail } => {
                write!(
                    f,
                    "handle {handle}: rotation is not a proper rotation: {detail}"
                )
            }
            Self::HandleCountMismatch { expected, got } => write!(
                f,
                "expected {expected} handle transforms (one per handle), got {got}"
            ),
            Self::NonFiniteResult { what } => write!(
                f,
                "the iteration overflowed ({what} is NaN or infinite): bring the handles or \
                 the shape back to a reasonable size"
            ),
            Self::PositionCountMismatch { expected, got } => write!(
                f,
                "expected {expected} positions (one per vertex), got {got}"
            ),
            Self::FactorizationFailed { detail } => write!(
                f,
                "sparse Cholesky factorization failed (matrix not positive definite: a free \
                 vertex with only zero-weight edges, e.g. around zero-area triangles; try \
                 cotan-clamped or uniform weights): {detail}"
            ),
            Self::InvalidOption { option, detail } => write!(f, "solver option {option}: {detail}"),
            Self::Scene {
                line,
                column,
                message,
            } => {
                if *line > 0 {
                    write!(f, "line {line} column {column}: {message}")
                } else {
                    write!(f, "scene: {message}")
                }
            }
        }
    }
}

impl std::error::Error for ArapError {}
