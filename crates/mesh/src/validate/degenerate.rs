//! Dropping degenerate triangles: repeated indices or zero area.

/// Relative tolerance for "zero area": `|cross| <= ZERO_AREA_REL × longest edge²`.
pub const ZERO_AREA_REL: f64 = 1e-12;

/// Whether triangle `t` has a repeated index or (numerically) zero area.
pub fn is_degenerate(positions: &[[f64; 3]], t: [u32; 3]) -> bool {
    if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
        return true;
    }
    let [a, b, c] = t.map(|i| positions[i as usize]);
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ac = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let bc = [c[0] - b[0], c[1] - b[1], c[2] - b[2]];
    let cross = [
        ab[1] * ac[2] - ab[2] * ac[1],
        ab[2] * ac[0] - ab[0] * ac[2],
        ab[0] * ac[1] - ab[1] * ac[0],
    ];
    let n2 = |v: [f64; 3]| v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let longest2 = n2(ab).max(n2(ac)).max(n2(bc));
    n2(cross).sqrt() <= ZERO_AREA_REL * longest2
}

/// Removes degenerate triangles in place (order of the rest kept); returns how many.
pub(crate) fn drop_degenerate(positions: &[[f64; 3]], triangles: &mut Vec<[u32; 3]>) -> usize {
    let before = triangles.len();
    triangles.retain(|&t| !is_degenerate(positions, t));
    before - triangles.len()
}
