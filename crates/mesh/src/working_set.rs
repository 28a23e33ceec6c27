//! The memory a mesh will take once it is loaded, shown and solved, estimated from its
//! counts and checked against [`Limits::memory_budget_bytes`] before memory is
//! allocated for it (from a header's counts) and as its vertices and triangles arrive.

use crate::error::{Location, MeshError};
use crate::limits::Limits;

/// Estimated bytes per vertex: the rest and current positions (2 × 3 `f64`), the GPU
/// copy of the positions and the normals (2 × 3 `f32`), and the solver's sparse
/// Cholesky factor (about 60 `f64` per vertex for surface meshes).
pub const BYTES_PER_VERTEX: u64 = 2 * 24 + 2 * 12 + 60 * 8;

/// Estimated bytes per triangle: its indices (3 `u32`) and the GPU's copy of them.
pub const BYTES_PER_TRIANGLE: u64 = 2 * 12;

/// The estimated working set, in bytes, of a mesh with `vertices` vertices and
/// `triangles` triangles (saturating).
pub fn working_set_bytes(vertices: u64, triangles: u64) -> u64 {
    vertices
        .saturating_mul(BYTES_PER_VERTEX)
        .saturating_add(triangles.saturating_mul(BYTES_PER_TRIANGLE))
}

/// Fails with [`MeshError::OverBudget`] when a mesh of these counts would not fit
/// `limits.memory_budget_bytes`.
pub(crate) fn check_budget(
    at: Location,
    vertices: u64,
    triangles: u64,
    limits: &Limits,
) -> Result<(), MeshError> {
    let estimate = working_set_bytes(vertices, triangles);
    if estimate > limits.memory_budget_bytes {
        return Err(MeshError::OverBudget {
            at,
            vertices,
            triangles,
            estimate,
            budget: limits.memory_budget_bytes,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_limits_fit_the_default_budget() {
        let l = Limits::default();
        assert!(check_budget(Location::File, l.max_vertices, l.max_triangles, &l).is_ok());
    }

    #[test]
    fn a_mesh_past_the_budget_names_size_and_budget() {
        let l = Limits {
            memory_budget_bytes: 1_000_000_000,
            ..Limits::default()
        };
        let e = check_budget(Location::Line(3), 2_000_000, 4_000_000, &l).unwrap_err();
        assert!(matches!(
            e,
            MeshError::OverBudget {
                estimate: 1_200_000_000,
                budget: 1_000_000_000,
                ..
            }
        ));
        let msg = e.to_string();
        assert!(msg.starts_with("line 3: "), "{msg}");
        assert!(
            msg.contains("2000000 vertices and 4000000 triangles"),
            "{msg}"
        );
        assert!(msg.contains("1.20 GB"), "{msg}");
        assert!(msg.contains("1.00 GB"), "{msg}");
        assert_eq!(working_set_bytes(u64::MAX, 1), u64::MAX);
    }
}
