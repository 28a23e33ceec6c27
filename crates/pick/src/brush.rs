//! The surface brush: vertices near the hit point, connected through the mesh.

use crate::PickError;
use crate::adjacency::VertexAdjacency;
use crate::hit::Hit;

/// Vertices painted by a brush of `radius` (model units) centred on
/// `seed_hit.point`, sorted ascending.
///
/// A vertex is in the region when it is within Euclidean distance `radius` of
/// the hit point *and* reachable from the hit triangle through mesh edges whose
/// both ends are within the radius (flood fill seeded by the hit triangle's
/// vertices that are inside). So the brush does not leak to the other side of
/// a thin part unless the surface connects the two inside the ball. The region
/// is empty when no vertex of the hit triangle lies within `radius`; a click
/// should then select `seed_hit.nearest_vertex`.
///
/// `positions` are the current vertex positions (`[n_vertices]`, the space the
/// hit was computed in).
///
/// # Errors
/// [`PickError::PositionCountMismatch`] when `positions` and `adjacency`
/// disagree on the vertex count; [`PickError::IndexOutOfRange`] when the hit's
/// vertices do not exist; [`PickError::InvalidRadius`] for a negative or
/// non-finite radius.
pub fn brush_region(
    positions: &[[f32; 3]],
    adjacency: &VertexAdjacency,
    seed_hit: &Hit,
    radius: f32,
) -> Result<Vec<u32>, PickError> {
    if !(radius >= 0.0 && radius.is_finite()) {
        return Err(PickError::InvalidRadius(radius));
    }
    let n = adjacency.vertex_count();
    if positions.len() != n {
        return Err(PickError::PositionCountMismatch {
            expected: n,
            got: positions.len(),
        });
    }
    for &v in &seed_hit.vertices {
        if v as usize >= n {
            return Err(PickError::IndexOutOfRange {
                what: "vertex",
                index: v,
                len: n,
            });
        }
    }
    let c = seed_hit.point;
    let r2 = radius * radius;
    let inside = |v: u32| {
        let p = positions[v as usize];
        let d2 = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2);
        d2 <= r2
    };
    let mut visited = vec![false; n];
    let mut region = Vec::new();
    let mut queue = Vec::new();
    for &v in &seed_hit.vertices {
        if !visited[v as usize] && inside(v) {
            visited[v as usize] = true;
            queue.push(v);
        }
    }
    while let Some(v) = queue.pop() {
        region.push(v);
        for &w in adjacency.neighbors(v) {
            if !visited[w as usize] && inside(w) {
                visited[w as usize] = true;
                queue.push(w);
            }
        }
    }
    region.sort_unstable();
    Ok(region)
}
