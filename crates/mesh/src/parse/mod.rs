//! Format parsers. Each turns bytes into a [`Parsed`] mesh whose indices are already
//! checked to be in range and whose coordinates are finite; topology is checked later
//! by [`crate::validate`].

pub(crate) mod lines;
pub(crate) mod obj;
pub(crate) mod off;
pub(crate) mod ply;
pub(crate) mod stl;
pub(crate) mod text;

use crate::error::{Location, MeshError};
use crate::limits::{Limits, MAX_ABS_COORDINATE};
use crate::working_set::{BYTES_PER_TRIANGLE, BYTES_PER_VERTEX, check_budget};

/// What a parser hands to validation: positions in file order and triangles.
#[derive(Debug)]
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
    /// The limits every push is checked against.
    pub limits: Limits,
    /// The working-set estimate of what has been pushed so far.
    working_set: u64,
}

impl Parsed {
    /// An empty mesh to be filled under `limits`.
    pub fn new(limits: &Limits) -> Self {
        Parsed {
            positions: Vec::new(),
            triangles: Vec::new(),
            short_faces_dropped: 0,
            polygons_triangulated: 0,
            vertices_welded: 0,
            warnings: Vec::new(),
            limits: *limits,
            working_set: 0,
        }
    }

    /// Checks counts a header claims against the memory budget, then reserves room
    /// for them (the caller has checked them against the count limits).
    pub fn reserve(
        &mut self,
        at: Location,
        vertices: u64,
        triangles: u64,
    ) -> Result<(), MeshError> {
        check_budget(at, vertices, triangles, &self.limits)?;
        self.positions.reserve(vertices as usize);
        self.triangles.reserve(triangles as usize);
        Ok(())
    }

    /// Appends a vertex, checking finiteness, the vertex limit and the budget.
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
        if self.positions.len() as u64 >= self.limits.max_vertices {
            return Err(MeshError::LimitExceeded {
                at,
                what: "vertex count".into(),
                value: self.positions.len() as u64 + 1,
                limit: self.limits.max_vertices,
                setting: "max_vertices",
            });
        }
        self.grow(at, BYTES_PER_VERTEX, 1, 0)?;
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
        if corners.len() as u64 > self.limits.max_face_corners {
            return Err(self.too_many_corners(at, corners.len() as u64));
        }
        let added = corners.len() as u64 - 2;
        if self.triangles.len() as u64 + added > self.limits.max_triangles {
            return Err(MeshError::LimitExceeded {
                at,
                what: "triangle count".into(),
                value: self.triangles.len() as u64 + added,
                limit: self.limits.max_triangles,
                setting: "max_triangles",
            });
        }
        self.grow(at, added * BYTES_PER_TRIANGLE, 0, added)?;
        if corners.len() > 3 {
            self.polygons_triangulated += 1;
        }
        let a = corners[0];
        for w in corners[1..].windows(2) {
            self.triangles.push([a, w[0], w[1]]);
        }
        Ok(())
    }

    /// The error for a polygon of `corners` corners, past `max_face_corners`.
    pub fn too_many_corners(&self, at: Location, corners: u64) -> MeshError {
        MeshError::LimitExceeded {
            at,
            what: "face corner count".into(),
            value: corners,
            limit: self.limits.max_face_corners,
            setting: "max_face_corners",
        }
    }

    /// Adds `bytes` to the working-set estimate for `vertices` and `triangles` more,
    /// failing past the budget.
    #[inline]
    fn grow(
        &mut self,
        at: Location,
        bytes: u64,
        vertices: u64,
        triangles: u64,
    ) -> Result<(), MeshError> {
        self.working_set += bytes;
        if self.working_set > self.limits.memory_budget_bytes {
            return check_budget(
                at,
                self.positions.len() as u64 + vertices,
                self.triangles.len() as u64 + triangles,
                &self.limits,
            );
        }
        Ok(())
    }
}

/// Checks a claimed element count against the bytes left when they are known
/// (`min_bytes_each` is the least an element can occupy) and then against `limit`
/// (the value of the [`Limits`] field `setting`), before anything is allocated. A
/// claim the bytes cannot hold is reported as such even when it is also past the
/// limit.
pub(crate) fn check_claim(
    at: Location,
    what: &str,
    claimed: u64,
    (limit, setting): (u64, &'static str),
    min_bytes_each: u64,
    bytes_left: Option<u64>,
) -> Result<(), MeshError> {
    if let Some(bytes_left) = bytes_left
        && claimed.saturating_mul(min_bytes_each) > bytes_left
    {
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
            setting,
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
    // vertex_count <= max_vertices <= VERTEX_CEILING = u32::MAX, so this fits.
    Ok(index as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    const VERTICES: (u64, &str) = (crate::limits::MAX_VERTICES, "max_vertices");

    #[test]
    fn claim_past_the_bytes_is_reported_before_the_limit() {
        let e = check_claim(
            Location::Line(2),
            "vertices",
            1 << 31,
            VERTICES,
            6,
            Some(100),
        );
        assert!(
            matches!(e, Err(MeshError::ClaimTooLarge { claimed, bytes_left: 100, .. }) if claimed == 1 << 31)
        );
    }

    #[test]
    fn claim_within_the_bytes_but_past_the_limit_names_the_limit() {
        let e = check_claim(
            Location::Line(2),
            "vertices",
            VERTICES.0 + 1,
            VERTICES,
            1,
            None,
        )
        .unwrap_err();
        assert!(matches!(e, MeshError::LimitExceeded { limit, .. } if limit == VERTICES.0));
        let msg = e.to_string();
        assert!(
            msg.contains("vertex count 3000001 exceeds the limit of 3000000"),
            "{msg}"
        );
        assert!(
            msg.contains("Limits::max_vertices; natively CACTUS_MAX_VERTICES"),
            "{msg}"
        );
    }

    #[test]
    fn claim_within_bytes_and_limit_passes() {
        let t = (crate::limits::MAX_TRIANGLES, "max_triangles");
        assert!(check_claim(Location::File, "faces", 10, t, 8, Some(80)).is_ok());
        assert!(check_claim(Location::File, "faces", 11, t, 8, Some(80)).is_err());
        assert!(check_claim(Location::File, "faces", 11, t, 8, None).is_ok());
    }

    #[test]
    fn pushes_past_the_budget_are_refused_with_the_counts() {
        let limits = Limits {
            memory_budget_bytes: 10 * BYTES_PER_VERTEX + 2 * BYTES_PER_TRIANGLE,
            ..Limits::default()
        };
        let mut p = Parsed::new(&limits);
        for _ in 0..10 {
            p.push_vertex([0.0; 3], Location::File).unwrap();
        }
        p.push_polygon(&[0, 1, 2, 3], Location::File).unwrap();
        let e = p.push_polygon(&[0, 1, 2], Location::Line(7)).unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::OverBudget {
                    at: Location::Line(7),
                    vertices: 10,
                    triangles: 3,
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(p.push_vertex([0.0; 3], Location::File).is_err());
    }
}
