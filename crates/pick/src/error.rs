//! Errors of the picking and selection functions.

use std::fmt;

/// What went wrong in a picking or selection call. All of them come from
/// inconsistent inputs (the data passed does not match itself or the
/// structure it is queried with); none comes from geometry.
#[derive(Clone, Debug, PartialEq)]
pub enum PickError {
    /// A triangle refers to a vertex index `>= n_vertices`.
    VertexIndexOutOfRange {
        /// Index of the offending triangle.
        triangle: usize,
        /// The out-of-range vertex index it holds.
        vertex: u32,
        /// Number of vertices available.
        n_vertices: usize,
    },
    /// More triangles or vertices than a `u32` index can address.
    TooManyElements {
        /// What overflowed ("triangles" or "vertices").
        what: &'static str,
        /// How many were given.
        count: usize,
    },
    /// The positions array does not have the length the structure was built for.
    PositionCountMismatch {
        /// Vertex count the structure expects.
        expected: usize,
        /// Length of the positions array given.
        got: usize,
    },
    /// The triangles array does not have the length the BVH was built for.
    TriangleCountMismatch {
        /// Triangle count the BVH expects.
        expected: usize,
        /// Length of the triangles array given.
        got: usize,
    },
    /// A hit or vertex index does not exist in the arrays given.
    IndexOutOfRange {
        /// What kind of index ("triangle" or "vertex").
        what: &'static str,
        /// The index.
        index: u32,
        /// The number of elements of that kind.
        len: usize,
    },
    /// A brush radius that is negative or not finite.
    InvalidRadius(f32),
}

impl fmt::Display for PickError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::VertexIndexOutOfRange {
                triangle,
                vertex,
                n_vertices,
            } => write!(
                f,
                "triangle {triangle} refers to vertex {vertex}, but the mesh has only {n_vertices} vertices"
            ),
            Self::TooManyElements { what, count } => {
                write!(f, "{count} {what} is more than a u32 index can address")
            }
            Self::PositionCountMismatch { expected, got } => write!(
                f,
                "expected positions for {expected} vertices, got {got} (was the mesh replaced without rebuilding?)"
            ),
            Self::TriangleCountMismatch { expected, got } => write!(
                f,
                "the BVH was built for {expected} triangles, got {got} (rebuild it after a topology change)"
            ),
            Self::IndexOutOfRange { what, index, len } => {
                write!(f, "{what} index {index} is out of range (there are {len})")
            }
            Self::InvalidRadius(r) => {
                write!(f, "brush radius must be finite and >= 0, got {r}")
            }
        }
    }
}

impl std::error::Error for PickError {}
