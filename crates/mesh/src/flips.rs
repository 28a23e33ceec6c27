//! Triangles a deformation turned over: a triangle is flipped when its normal points
//! against the mean normal of its three corners (area-weighted vertex normals of the same
//! shape) although it did not at rest. That catches the folds an ARAP edit can make near a
//! handle (a triangle folded back over its neighbours), whatever the overall rotation.

type Points = [[f64; 3]];

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Per triangle, the sign of `n_t · (n_a + n_b + n_c)` (`n_t` its area-weighted normal,
/// `n_v` the vertex normals): `true` where it is negative. Out-of-range indices count as
/// not flipped.
fn against_corners(pos: &Points, triangles: &[[u32; 3]]) -> Vec<bool> {
    let face = |t: &[u32; 3]| -> Option<[f64; 3]> {
        let [a, b, c] = t.map(|v| pos.get(v as usize).copied());
        Some(cross(sub(b?, a?), sub(c?, a?)))
    };
    let mut vertex = vec![[0.0; 3]; pos.len()];
    for t in triangles {
        if let Some(n) = face(t) {
            for &v in t {
                let acc = &mut vertex[v as usize];
                *acc = [acc[0] + n[0], acc[1] + n[1], acc[2] + n[2]];
            }
        }
    }
    triangles
        .iter()
        .map(|t| {
            face(t).is_some_and(|n| {
                let corners = t.iter().fold([0.0; 3], |s, &v| {
                    let m = vertex[v as usize];
                    [s[0] + m[0], s[1] + m[1], s[2] + m[2]]
                });
                dot(n, corners) < 0.0
            })
        })
        .collect()
}

/// Indices of the triangles that `cur_pos` turned over relative to `rest_pos` (both n × 3,
/// model units, the same numbering); see the module docs. O(n + m).
///
/// ```
/// // A 3 × 3 grid of unit cells' corners, two triangles per cell.
/// let rest: Vec<[f64; 3]> = (0..9).map(|v| [(v % 3) as f64, (v / 3) as f64, 0.0]).collect();
/// let mut triangles = Vec::new();
/// for (i, j) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
///     let v = |di: u32, dj: u32| (i + di) + 3 * (j + dj);
///     triangles.push([v(0, 0), v(1, 0), v(0, 1)]);
///     triangles.push([v(1, 0), v(1, 1), v(0, 1)]);
/// }
/// assert!(cactus_mesh::flipped_triangles(&rest, &rest, &triangles).is_empty());
/// // The corner pulled inwards across its triangle's far edge folds that triangle back.
/// let mut folded = rest.clone();
/// folded[0] = [0.8, 0.8, 0.0];
/// assert_eq!(cactus_mesh::flipped_triangles(&rest, &folded, &triangles), [0]);
/// // A rigid motion flips nothing.
/// let turned: Vec<[f64; 3]> = rest.iter().map(|p| [-p[1], p[0], p[2] + 2.0]).collect();
/// assert!(cactus_mesh::flipped_triangles(&rest, &turned, &triangles).is_empty());
/// ```
pub fn flipped_triangles(rest_pos: &Points, cur_pos: &Points, triangles: &[[u32; 3]]) -> Vec<u32> {
    if rest_pos.len() != cur_pos.len() {
        return Vec::new();
    }
    let rest = against_corners(rest_pos, triangles);
    let cur = against_corners(cur_pos, triangles);
    (0..triangles.len())
        .filter(|&t| cur[t] && !rest[t])
        .map(|t| t as u32)
        .collect()
}
