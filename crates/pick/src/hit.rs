//! The answer to a ray pick.

/// The first intersection of a [`crate::Ray`] with the mesh surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Index of the hit triangle in the `triangles` array.
    pub triangle: u32,
    /// Ray parameter of the hit: `point = origin + t * dir` (units of `dir`'s length).
    pub t: f32,
    /// Hit point in the model/world space of the positions that were queried.
    pub point: [f32; 3],
    /// Vertex indices `[v0, v1, v2]` of the hit triangle (`triangles[triangle]`).
    pub vertices: [u32; 3],
    /// Barycentric weights `[w0, w1, w2]` of the hit point with respect to
    /// `vertices`; each in `[0, 1]`, summing to 1.
    pub barycentric: [f32; 3],
    /// The vertex of the hit triangle closest (Euclidean) to `point`:
    /// what a click selects.
    pub nearest_vertex: u32,
}
