//! The loader's error type: one clear line saying what is wrong and where.

use std::fmt;

/// Where in a file a problem was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// 1-based line number in a text file.
    Line(usize),
    /// 0-based byte offset in a binary file (after decompression for `.gz`).
    Byte(usize),
    /// The whole file (no better position is known).
    File,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(n) => write!(f, "line {n}: "),
            Location::Byte(n) => write!(f, "byte offset {n}: "),
            Location::File => Ok(()),
        }
    }
}

/// A fatal problem: the file cannot be turned into a usable mesh.
///
/// `Display` is one line: the location (if known) followed by what is wrong, e.g.
/// `line 17: face index 912 out of range (file has 900 vertices)`.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    /// The input holds no bytes (or only whitespace).
    Empty,
    /// The content matches none of OBJ, OFF, PLY and STL.
    UnknownFormat {
        /// What was seen instead.
        detail: String,
    },
    /// Malformed content: a bad keyword, number or header line.
    Syntax {
        /// Where.
        at: Location,
        /// What was expected or found.
        msg: String,
    },
    /// The file ends before the data its header or structure promises.
    Truncated {
        /// Where the data stopped.
        at: Location,
        /// What was still missing.
        msg: String,
    },
    /// A count in the header disagrees with the data that follows.
    CountMismatch {
        /// Where the disagreement shows.
        at: Location,
        /// The two counts.
        msg: String,
    },
    /// A header claims more elements than the remaining bytes could possibly hold.
    ClaimTooLarge {
        /// Where the claim is.
        at: Location,
        /// What is counted ("vertices", "faces", ...).
        what: String,
        /// The claimed count.
        claimed: u64,
        /// Bytes left in the file after the header.
        bytes_left: u64,
    },
    /// A face refers to a vertex index `>=` the number of vertices.
    IndexOutOfRange {
        /// Where the face is.
        at: Location,
        /// The index as written in the file (0-based for OFF/PLY, 1-based for OBJ).
        index: i64,
        /// Number of vertices the file has.
        vertex_count: u64,
    },
    /// A face refers to a negative vertex index (or, for OBJ, a relative index that
    /// points before the first vertex, or index 0).
    NegativeIndex {
        /// Where the face is.
        at: Location,
        /// The index as written in the file.
        index: i64,
        /// Why it is invalid.
        msg: String,
    },
    /// A vertex coordinate is NaN or infinite.
    NonFinite {
        /// Where the vertex is.
        at: Location,
        /// 0-based vertex index.
        vertex: u64,
    },
    /// A vertex coordinate's magnitude exceeds [`crate::limits::MAX_ABS_COORDINATE`].
    CoordinateTooLarge {
        /// Where the vertex is.
        at: Location,
        /// 0-based vertex index.
        vertex: u64,
        /// The offending coordinate.
        value: f64,
    },
    /// After parsing and repair there is no triangle left.
    NoTriangles {
        /// Why (e.g. "the file has 12 vertices and no faces").
        detail: String,
    },
    /// A size past one of the limits in [`crate::limits`].
    LimitExceeded {
        /// Where.
        at: Location,
        /// What is counted.
        what: String,
        /// The value found (or reached).
        value: u64,
        /// The limit.
        limit: u64,
    },
    /// A gzip stream is corrupt.
    Gzip {
        /// Message from the decompressor.
        msg: String,
    },
    /// The file could not be read.
    Io {
        /// Message from the operating system.
        msg: String,
    },
    /// `write` was given data it cannot store (e.g. an index out of range).
    InvalidInput {
        /// What is wrong.
        msg: String,
    },
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::Empty => write!(f, "file is empty"),
            MeshError::UnknownFormat { detail } => {
                write!(
                    f,
                    "unrecognised mesh format (not OBJ, OFF, PLY or STL): {detail}"
                )
            }
            MeshError::Syntax { at, msg } => write!(f, "{at}{msg}"),
            MeshError::Truncated { at, msg } => write!(f, "{at}file is truncated: {msg}"),
            MeshError::CountMismatch { at, msg } => write!(f, "{at}{msg}"),
            MeshError::ClaimTooLarge {
                at,
                what,
                claimed,
                bytes_left,
            } => write!(
                f,
                "{at}header claims {claimed} {what} but the file holds at most {bytes_left} bytes after the header"
            ),
            MeshError::IndexOutOfRange {
                at,
                index,
                vertex_count,
            } => write!(
                f,
                "{at}face index {index} out of range (file has {vertex_count} vertices)"
            ),
            MeshError::NegativeIndex { at, index, msg } => {
                write!(f, "{at}face index {index} is invalid: {msg}")
            }
            MeshError::NonFinite { at, vertex } => {
                write!(f, "{at}vertex {vertex} has a NaN or infinite coordinate")
            }
            MeshError::CoordinateTooLarge { at, vertex, value } => write!(
                f,
                "{at}vertex {vertex} has coordinate {value:e}, past the limit of ±{:e}",
                crate::limits::MAX_ABS_COORDINATE
            ),
            MeshError::NoTriangles { detail } => write!(f, "no triangles: {detail}"),
            MeshError::LimitExceeded {
                at,
                what,
                value,
                limit,
            } => write!(
                f,
                "{at}{what} {value} exceeds the limit of {limit} (see cactus_mesh::limits)"
            ),
            MeshError::Gzip { msg } => write!(f, "corrupt gzip data: {msg}"),
            MeshError::Io { msg } => write!(f, "cannot read file: {msg}"),
            MeshError::InvalidInput { msg } => write!(f, "cannot write mesh: {msg}"),
        }
    }
}

impl std::error::Error for MeshError {}

impl MeshError {
    /// Shorthand for a [`MeshError::Syntax`].
    pub(crate) fn syntax(at: Location, msg: impl Into<String>) -> Self {
        MeshError::Syntax {
            at,
            msg: msg.into(),
        }
    }

    /// Shorthand for a [`MeshError::Truncated`].
    pub(crate) fn truncated(at: Location, msg: impl Into<String>) -> Self {
        MeshError::Truncated {
            at,
            msg: msg.into(),
        }
    }
}
