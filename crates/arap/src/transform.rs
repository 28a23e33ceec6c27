//! Rigid transforms that move handles.

/// A rigid motion of a handle: a handle vertex with rest position `rest_pos` goes to
/// `pivot + rotation · (rest_pos − pivot) + translation`.
///
/// `rotation` is a row-major 3x3 proper rotation matrix (`rotation[r][c]`), `translation`
/// is in model units, and `pivot` is a point in rest space; `None` means the centroid of the
/// handle's rest positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidTransform {
    /// Row-major rotation matrix, shape 3 × 3.
    pub rotation: [[f64; 3]; 3],
    /// Translation, model units.
    pub translation: [f64; 3],
    /// Rotation centre in rest space; `None` = centroid of the handle's rest positions.
    pub pivot: Option<[f64; 3]>,
}

impl Default for RigidTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl RigidTransform {
    /// The identity: handle vertices stay at rest.
    pub const IDENTITY: Self = Self {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
        pivot: None,
    };

    /// A pure translation by `t` (model units).
    pub fn from_translation(t: [f64; 3]) -> Self {
        Self {
            translation: t,
            ..Self::IDENTITY
        }
    }

    /// The rotation matrix of `degrees` about `axis` (any non-zero length; right-hand rule).
    /// Returns `None` when the axis has zero or non-finite length.
    pub fn rotation_from_axis_degrees(axis: [f64; 3], degrees: f64) -> Option<[[f64; 3]; 3]> {
        let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if !(len.is_finite() && len > 0.0 && degrees.is_finite()) {
            return None;
        }
        let [x, y, z] = [axis[0] / len, axis[1] / len, axis[2] / len];
        let (s, c) = degrees.to_radians().sin_cos();
        let t = 1.0 - c;
        Some([
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ])
    }

    /// The rotation matrix of the unit quaternion `[w, x, y, z]` (normalised here).
    /// Returns `None` for a zero or non-finite quaternion.
    pub fn rotation_from_quaternion(q: [f64; 4]) -> Option<[[f64; 3]; 3]> {
        let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        let [w, x, y, z] = [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
        Some([
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ])
    }

    /// Axis (unit length) and angle in degrees (in `[0, 180]`) of `rotation`. The axis is
    /// `[0, 0, 1]` for the identity.
    pub fn axis_degrees(rotation: &[[f64; 3]; 3]) -> ([f64; 3], f64) {
        let r = rotation;
        let trace = r[0][0] + r[1][1] + r[2][2];
        let cos = ((trace - 1.0) * 0.5).clamp(-1.0, 1.0);
        let angle = cos.acos();
        let v = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
        let vn = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if vn > 1e-9 {
            return ([v[0] / vn, v[1] / vn, v[2] / vn], angle.to_degrees());
        }
        if cos > 0.0 {
            return ([0.0, 0.0, 1.0], 0.0);
        }
        // 180 degrees: R = 2 a aᵀ − I; take the largest diagonal column.
        let k = (0..3)
            .max_by(|&a, &b| r[a][a].total_cmp(&r[b][b]))
            .unwrap_or(0);
        let mut a = [0.0; 3];
        let akk = ((r[k][k] + 1.0) * 0.5).max(0.0).sqrt();
        for (i, ai) in a.iter_mut().enumerate() {
            *ai = if i == k {
                akk
            } else {
                (r[i][k] + r[k][i]) * 0.25 / akk.max(1e-300)
            };
        }
        let an = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt().max(1e-300);
        ([a[0] / an, a[1] / an, a[2] / an], 180.0)
    }

    /// Where a vertex with rest position `rest_pos` goes, given the resolved `pivot`.
    pub fn apply(&self, pivot: [f64; 3], rest_pos: [f64; 3]) -> [f64; 3] {
        let d = [
            rest_pos[0] - pivot[0],
            rest_pos[1] - pivot[1],
            rest_pos[2] - pivot[2],
        ];
        let r = &self.rotation;
        let mut out = [0.0; 3];
        for (k, o) in out.iter_mut().enumerate() {
            *o =
                pivot[k] + (r[k][0] * d[0] + r[k][1] * d[1] + r[k][2] * d[2]) + self.translation[k];
        }
        out
    }

    /// Checks that every number is finite and that `rotation` is a proper rotation
    /// (orthonormal within 1e-6 and det > 0). `Err` holds a description.
    pub fn check(&self) -> Result<(), String> {
        let finite = self.rotation.iter().flatten().all(|v| v.is_finite())
            && self.translation.iter().all(|v| v.is_finite())
            && self.pivot.is_none_or(|p| p.iter().all(|v| v.is_finite()));
        if !finite {
            return Err("non-finite".into());
        }
        let r = &self.rotation;
        for a in 0..3 {
            for b in 0..3 {
                let dot: f64 = (0..3).map(|k| r[k][a] * r[k][b]).sum();
                let want = if a == b { 1.0 } else { 0.0 };
                if (dot - want).abs() > 1e-6 {
                    return Err(format!("columns {a} and {b} have dot product {dot}"));
                }
            }
        }
        let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
            - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
        if det <= 0.0 {
            return Err(format!("determinant {det} (a reflection)"));
        }
        Ok(())
    }
}
