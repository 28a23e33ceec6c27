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
    /// A size past one of the [`Limits`](crate::Limits), found as soon as it was
    /// reached while reading.
    LimitExceeded {
        /// Where.
        at: Location,
        /// What is counted.
        what: String,
        /// The value found (or reached).
        value: u64,
        /// The limit.
        limit: u64,
        /// The [`Limits`](crate::Limits) field that sets it (`"max_vertices"`, ...).
        setting: &'static str,
    },
    /// The mesh's estimated working set (see [`crate::working_set_bytes`]) is past
    /// [`Limits::memory_budget_bytes`](crate::Limits::memory_budget_bytes); found
    /// from a header's counts before anything is allocated, or as the counts grow.
    OverBudget {
        /// Where.
        at: Location,
        /// Vertices (claimed or read so far).
        vertices: u64,
        /// Triangles (claimed or read so far).
        triangles: u64,
        /// The estimate in bytes.
        estimate: u64,
        /// The budget in bytes.
        budget: u64,
    },
    /// A gzip stream expands more than
    /// [`Limits::max_expansion_ratio`](crate::Limits::max_expansion_ratio) times: a
    /// decompression bomb.
    DecompressionBomb {
        /// Decompressed bytes produced so far.
        decompressed: u64,
        /// Compressed bytes they came from.
        compressed: u64,
        /// The most decompressed bytes allowed per compressed byte.
        ratio: u64,
    },
    /// A gzip stream is corrupt.
    Gzip {
        /// Message from the decompressor.
        msg: String,
    },
    /// A [`Limits`](crate::Limits) setting (or its environment variable) is invalid.
    BadSetting {
        /// Which and why.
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
                setting,
            } => write!(
                f,
                "{at}{what} {value} exceeds the limit of {limit} (cactus_mesh::Limits::{setting}; natively {})",
                crate::limits::env_name(setting)
            ),
            MeshError::OverBudget {
                at,
                vertices,
                triangles,
                estimate,
                budget,
            } => write!(
                f,
                "{at}a mesh of {vertices} vertices and {triangles} triangles needs about {} once shown and solved, over the memory budget of {} (cactus_mesh::Limits::memory_budget_bytes; natively {})",
                bytes(*estimate),
                bytes(*budget),
                crate::limits::env_name("memory_budget_bytes")
            ),
            MeshError::DecompressionBomb {
                decompressed,
                compressed,
                ratio,
            } => write!(
                f,
                "gzip data expands more than {ratio}-fold ({} from {} so far): refused as a decompression bomb (cactus_mesh::Limits::max_expansion_ratio; natively {})",
                bytes(*decompressed),
                bytes(*compressed),
                crate::limits::env_name("max_expansion_ratio")
            ),
            MeshError::Gzip { msg } => write!(f, "corrupt gzip data: {msg}"),
            MeshError::BadSetting { msg } => write!(f, "invalid loader limit: {msg}"),
            MeshError::Io { msg } => write!(f, "cannot read file: {msg}"),
            MeshError::InvalidInput { msg } => write!(f, "cannot write mesh: {msg}"),
        }
    }
}

impl std::error::Error for MeshError {}

/// `bytes` in decimal units with three significant digits: `"812 B"`, `"16.8 MB"`,
/// `"1.20 GB"`.
fn bytes(n: u64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut value = n as f64;
    let mut unit = 0;
    while value >= 999.5 && unit + 1 < units.len() {
        value /= 1000.0;
        unit += 1;
    }
    match unit {
        0 => format!("{n} B"),
        _ if value >= 99.95 => format!("{value:.0} {}", units[unit]),
        _ if value >= 9.995 => format!("{value:.1} {}", units[unit]),
        _ => format!("{value:.2} {}", units[unit]),
    }
}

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

#[cfg(test)]
mod tests {
    use super::bytes;

    #[test]
    fn byte_counts_read_in_decimal_units() {
        assert_eq!(bytes(0), "0 B");
        assert_eq!(bytes(999), "999 B");
        assert_eq!(bytes(1_000), "1.00 kB");
        assert_eq!(bytes(16_777_216), "16.8 MB");
        assert_eq!(bytes(1_200_000_000), "1.20 GB");
        assert_eq!(bytes(2_147_483_648), "2.15 GB");
        assert_eq!(bytes(999_999), "1.00 MB");
        assert_eq!(bytes(u64::MAX), "18.4 EB");
    }
}
