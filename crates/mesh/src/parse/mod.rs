//! Format parsers. Each turns bytes into a [`Parsed`] mesh whose indices are already
//! checked to be in range and whose coordinates are finite; topology is checked later
//! by [`crate::validate`].

pub(crate) mod obj;
pub(crate) mod off;
pub(crate) mod ply;
pub(crate) mod stl;
pub(crate) mod text;

use crate::error::{Location, MeshError};
use crate::limits::{MAX_ABS_COORDINATE, MAX_FACE_CORNERS, MAX_TRIANGLES, MAX_VERTICES};

/// What a parser hands to validation: positions in file order and triangles.
#[derive(Debug, Default)]
pub(crate) struct Parsed {
    /// Vertex positions in file order, shape n × 3.
    pub positions: Vec<[f64; 3]>,
    /// Triangles (polygons fan-triangulated), shape m × 3, indices `< n`.
    pub triangles: Vec<[u32; 3]>,
    /// Faces with fewer than 3 corners that were skipped.
    pub short_faces_dropped: u64,
    /// Polygons with more than 3 corners that were fan-triangulated.
    pub polygons_triangulated: u64,
    /// Vertices merged because they were bit-identical (STL only).
    pub vertices_welded: u64,
    /// Non-fatal notes (ignored data, unusual headers).
    pub warnings: Vec<String>,
}

impl Parsed {
    /// Appends a vertex, checking finiteness and the vertex limit.
    pub fn push_vertex(&mut self, p: [f64; 3], at: Location) -> Result<(), MeshError> {
        if !(p[0].is_finite() && p[1].is_finite() && p[2].is_finite()) {
            return Err(MeshError::NonFinite {
                at,
                vertex: self.positions.len() as u64,
            });
        }
        if let Some(&value) = p.iter().find(|c| c.abs() > MAX_ABS_COORDINATE) {
            return Err(MeshError::CoordinateTooLarge {
                at,
                vertex: self.positions.len() as u64,
                value,
            });
        }
        if self.positions.len() as u64 >= MAX_VERTICES {
            return Err(MeshError::LimitExceeded {
                at,
                what: "vertex count".into(),
                value: self.positions.len() as u64 + 1,
                limit: MAX_VERTICES,
            });
        }
        self.positions.push(p);
        Ok(())
    }

    /// Appends polygon `corners` (already range-checked indices), fan-triangulated
    /// around its first corner. Polygons with fewer than 3 corners are counted and
    /// skipped.
    pub fn push_polygon(&mut self, corners: &[u32], at: Location) -> Result<(), MeshError> {
        if corners.len() < 3 {
            self.short_faces_dropped += 1;
            return Ok(());
        }
        if corners.len() as u64 > MAX_FACE_CORNERS {
            return Err(MeshError::LimitExceeded {
                at,
                what: "face corner count".into(),
                value: corners.len() as u64,
                limit: MAX_FACE_CORNERS,
            });
        }
        let added = corners.len() as u64 - 2;
        if self.triangles.len() as u64 + added > MAX_TRIANGLES {
            return Err(MeshError::LimitExceeded {
                at,
                what: "triangle count".into(),
                value: self.triangles.len() as u64 + added,
                limit: MAX_TRIANGLES,
            });
        }
        if corners.len() > 3 {
            self.polygons_triangulated += 1;
        }
        let a = corners[0];
        for w in corners[1..].windows(2) {
            self.triangles.push([a, w[0], w[1]]);
        }
        Ok(())
    }
}

/// Checks a claimed element count against the bytes left (`min_bytes_each` is the
/// least an element can occupy) and then against the limit, before anything is
/// allocated. A claim the bytes cannot hold is reported as such even when it is also
/// past the limit.
pub(crate) fn check_claim(
    at: Location,
    what: &str,
    claimed: u64,
    limit: u64,
    min_bytes_each: u64,
    bytes_left: u64,
) -> Result<(), MeshError> {
    if claimed.saturating_mul(min_bytes_each) > bytes_left {
        return Err(MeshError::ClaimTooLarge {
            at,
            what: what.into(),
            claimed,
            bytes_left,
        });
    }
    if claimed > limit {
        let noun = match what {
            "vertices" => "vertex count".to_string(),
            "faces" => "face count".to_string(),
            "triangles" => "triangle count".to_string(),
            other => format!("count of {other}"),
        };
        return Err(MeshError::LimitExceeded {
            at,
            what: noun,
            value: claimed,
            limit,
        });
    }
    Ok(())
}

/// Converts a file index to `u32`, checking `0 <= index < vertex_count`.
pub(crate) fn check_index(index: i64, vertex_count: u64, at: Location) -> Result<u32, MeshError> {
    if index < 0 {
        return Err(MeshError::NegativeIndex {
            at,
            index,
            msg: "indices must be >= 0".into(),
        });
    }
    if index as u64 >= vertex_count {
        return Err(MeshError::IndexOutOfRange {
            at,
            index,
            vertex_count,
        });
    }
    // vertex_count <= MAX_VERTICES < u32::MAX, so this fits.
    Ok(index as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn claim_past_the_bytes_is_reported_before_the_limit() {
        let e = check_claim(Location::Line(2), "vertices", 1 << 31, MAX_VERTICES, 6, 100);
        assert!(
            matches!(e, Err(MeshError::ClaimTooLarge { claimed, bytes_left: 100, .. }) if claimed == 1 << 31)
        );
    }

    #[test]
    fn claim_within_the_bytes_but_past_the_limit_names_the_limit() {
        let e = check_claim(
            Location::Line(2),
            "vertices",
            MAX_VERTICES + 1,
            MAX_VERTICES,
            1,
            u64::MAX,
        )
        .unwrap_err();
        assert!(matches!(e, MeshError::LimitExceeded { limit, .. } if limit == MAX_VERTICES));
        assert!(
            e.to_string()
                .contains("vertex count 50000001 exceeds the limit of 50000000")
        );
    }

    #[test]
    fn claim_within_bytes_and_limit_passes() {
        assert!(check_claim(Location::File, "faces", 10, MAX_TRIANGLES, 8, 80).is_ok());
        assert!(check_claim(Location::File, "faces", 11, MAX_TRIANGLES, 8, 80).is_err());
    }
}
