//! Ray–triangle intersection (Möller–Trumbore).

/// A ray–triangle intersection: ray parameter and barycentric coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter: the hit is at `origin + t * dir`.
    pub t: f32,
    /// Weight of the triangle's second vertex `b`.
    pub u: f32,
    /// Weight of the triangle's third vertex `c`; the first vertex `a` has `1 - u - v`.
    pub v: f32,
}

/// Intersects the ray `origin + t * dir` with triangle `(a, b, c)` (all in the
/// same model/world space), Möller–Trumbore, both faces counted.
///
/// Returns the hit when `t_min < t < t_max` and the point lies in the closed
/// triangle. Degenerate triangles (zero area, repeated or non-finite vertices)
/// and rays parallel to the triangle's plane return `None`; so does a zero or
/// non-finite `dir`.
#[inline]
pub fn intersect_triangle(
    origin: [f32; 3],
    dir: [f32; 3],
    a: [f32; 3],
    b: [f32; 3],
    c: [f32; 3],
    t_min: f32,
    t_max: f32,
) -> Option<TriangleHit> {
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let p = cross(dir, e2);
    let det = dot(e1, p);
    // Relative parallel/degeneracy test: det = dir · (e1 × e2), so compare it
    // with |dir| |e1| |e2| (squared to avoid square roots). This rejects
    // zero-area triangles and grazing rays whose barycentrics would be
    // dominated by rounding.
    // In f64 so that large coordinates do not overflow the product.
    let scale2 = f64::from(dot(dir, dir)) * f64::from(dot(e1, e1)) * f64::from(dot(e2, e2));
    let det64 = f64::from(det);
    let well_conditioned = det64 * det64 > 1e-14 * scale2;
    if !well_conditioned || !det.is_finite() {
        return None;
    }
    let inv_det = 1.0 / det;
    let s = sub(origin, a);
    let u = dot(s, p) * inv_det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = cross(s, e1);
    let v = dot(dir, q) * inv_det;
    if !(v >= 0.0 && u + v <= 1.0) {
        return None;
    }
    let t = dot(e2, q) * inv_det;
    (t > t_min && t < t_max).then_some(TriangleHit { t, u, v })
}

#[inline]
fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
