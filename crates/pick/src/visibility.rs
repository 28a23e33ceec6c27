//! Is a vertex seen from the eye, or hidden behind other parts of the mesh?

use crate::PickError;
use crate::bvh::Bvh;
use crate::ray::Ray;

/// Default relative tolerance of [`is_vertex_visible`]: hits within the last
/// 0.1% of the eye–vertex distance do not occlude (they are the vertex's own
/// triangles, up to rounding).
pub const DEFAULT_VISIBILITY_TOLERANCE: f32 = 1e-3;

/// True when the segment from `eye` to vertex `v` hits no triangle before
/// `(1 - DEFAULT_VISIBILITY_TOLERANCE)` of the way, i.e. the vertex is not
/// hidden by the mesh. `eye` and `positions` (`[n_vertices]`) are in the same
/// model/world space; for an orthographic camera pass a far point along the
/// reversed view direction. Back faces occlude too.
///
/// # Errors
/// [`PickError::IndexOutOfRange`] for a vertex that does not exist;
/// [`PickError::PositionCountMismatch`] as in [`Bvh::raycast`].
pub fn is_vertex_visible(
    bvh: &Bvh,
    positions: &[[f32; 3]],
    eye: [f32; 3],
    v: u32,
) -> Result<bool, PickError> {
    is_vertex_visible_with_tolerance(bvh, positions, eye, v, DEFAULT_VISIBILITY_TOLERANCE)
}

/// [`is_vertex_visible`] with an explicit relative tolerance `rel_tol`
/// (fraction of the eye–vertex distance, e.g. `1e-3`; clamped to `[0, 1]`).
///
/// # Errors
/// As [`is_vertex_visible`].
pub fn is_vertex_visible_with_tolerance(
    bvh: &Bvh,
    positions: &[[f32; 3]],
    eye: [f32; 3],
    v: u32,
    rel_tol: f32,
) -> Result<bool, PickError> {
    let Some(&p) = positions.get(v as usize) else {
        return Err(PickError::IndexOutOfRange {
            what: "vertex",
            index: v,
            len: positions.len(),
        });
    };
    let ray = Ray::between(eye, p);
    let tol = if rel_tol.is_finite() {
        rel_tol.clamp(0.0, 1.0)
    } else {
        0.0
    };
    Ok(!bvh.any_hit(positions, &ray, 1.0 - tol)?)
}
