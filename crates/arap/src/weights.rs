//! Edge weights: the one source of truth for the matrix, the right-hand side, the local
//! step's covariances and the reported energy.

use crate::options::{EnergyKind, WeightKind};
use crate::topology::Csr;

/// Relative threshold below which a triangle counts as degenerate: if
/// `‖u × v‖ ≤ DEGENERATE_SIN · ‖u‖‖v‖` at a corner, all of the triangle's cotangents are 0.
pub const DEGENERATE_SIN: f64 = 1e-12;

/// Relative floor of clamped weights: `CLAMP_FLOOR ×` the mean positive weight.
pub const CLAMP_FLOOR: f64 = 1e-8;

/// The weights of one problem.
#[derive(Clone, Debug, Default)]
pub struct Weights {
    /// Matrix weight of each adjacency entry, aligned with `Csr::items` (so `w_ij` for
    /// every directed edge; symmetric). For spokes, the edge weight itself; for
    /// spokes-and-rims, the sum over the edge's triangles of their `h_t`.
    pub adjacency: Vec<f64>,
    /// Spokes-and-rims only: `h_t,k` for the edge opposite corner k of triangle t, shape
    /// m × 3. Empty for spokes.
    pub triangle: Vec<[f64; 3]>,
}

/// Half cotangents of every triangle: `half_cot[t][k] = ½ cot` of the angle at corner k,
/// which weights the edge opposite corner k. Degenerate triangles (zero area, repeated
/// vertices, non-finite results) get zeros.
pub fn half_cotangents(rest_pos: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<[f64; 3]> {
    triangles
        .iter()
        .map(|tri| {
            let p = tri.map(|v| rest_pos[v as usize]);
            // Edge k, opposite corner k; corner k lies between edges k+1 and k+2, and
            // cot_k = −(e_{k+1}·e_{k+2}) / ‖e_{k+1} × e_{k+2}‖, where the cross product has
            // the same length (twice the area) for every pair of edges.
            let e = [sub(p[2], p[1]), sub(p[0], p[2]), sub(p[1], p[0])];
            let len2 = e.map(|x| dot(x, x));
            let cr = cross(e[1], e[2]);
            let cn2 = dot(cr, cr);
            let mut h = [0.0; 3];
            for k in 0..3 {
                let (a, b) = ((k + 1) % 3, (k + 2) % 3);
                // sin of the angle at corner k at most DEGENERATE_SIN (or NaN).
                if cn2.is_nan() || cn2 <= DEGENERATE_SIN * DEGENERATE_SIN * (len2[a] * len2[b]) {
                    return [0.0; 3];
                }
            }
            let inv = 1.0 / cn2.sqrt();
            for (k, hk) in h.iter_mut().enumerate() {
                let cot = -dot(e[(k + 1) % 3], e[(k + 2) % 3]) * inv;
                if !cot.is_finite() {
                    return [0.0; 3];
                }
                *hk = 0.5 * cot;
            }
            h
        })
        .collect()
}

/// Builds the weights of `energy` with `kind` from the rest shape.
pub fn build(
    rest_pos: &[[f64; 3]],
    triangles: &[[u32; 3]],
    adj: &Csr,
    energy: EnergyKind,
    kind: WeightKind,
) -> Weights {
    let nnz = adj.items.len();
    let mut h = match kind {
        WeightKind::Uniform => vec![[0.5; 3]; triangles.len()],
        WeightKind::Cotan | WeightKind::CotanClamped => half_cotangents(rest_pos, triangles),
        WeightKind::CotanAngleClamped => {
            let mut h = half_cotangents(rest_pos, triangles);
            if energy != EnergyKind::SpokesAndRims {
                h.iter_mut().flatten().for_each(|x| *x = x.max(0.0));
            }
            h
        }
    };
    // Repeated vertices inside a triangle: no edge, no weight.
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            if tri[(k + 1) % 3] == tri[(k + 2) % 3] {
                h[t][k] = 0.0;
            }
        }
    }
    let accumulate = |h: &[[f64; 3]]| {
        let mut w = vec![0.0; nnz];
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let a = tri[(k + 1) % 3];
                let b = tri[(k + 2) % 3];
                if a == b {
                    continue;
                }
                if let (Some(i), Some(j)) = (adj.slot(a, b), adj.slot(b, a)) {
                    w[i] += h[t][k];
                    w[j] += h[t][k];
                }
            }
        }
        w
    };
    match energy {
        EnergyKind::Spokes | EnergyKind::SmoothRotations => {
            let mut w = accumulate(&h);
            match kind {
                WeightKind::Uniform => w.iter_mut().for_each(|x| *x = 1.0),
                WeightKind::CotanClamped | WeightKind::CotanAngleClamped => {
                    let floor = CLAMP_FLOOR * mean_positive(&w);
                    w.iter_mut().for_each(|x| *x = x.max(floor));
                }
                WeightKind::Cotan => {}
            }
            Weights {
                adjacency: w,
                triangle: Vec::new(),
            }
        }
        EnergyKind::SpokesAndRims => {
            if matches!(
                kind,
                WeightKind::CotanClamped | WeightKind::CotanAngleClamped
            ) {
                let flat: Vec<f64> = h.iter().flatten().copied().collect();
                let floor = CLAMP_FLOOR * mean_positive(&flat);
                for (t, tri) in triangles.iter().enumerate() {
                    for k in 0..3 {
                        if tri[(k + 1) % 3] != tri[(k + 2) % 3] {
                            h[t][k] = h[t][k].max(floor);
                        }
                    }
                }
            }
            Weights {
                adjacency: accumulate(&h),
                triangle: h,
            }
        }
    }
}

/// Total area of `triangles` at `rest_pos` (model units²), summed in triangle order.
pub fn surface_area(rest_pos: &[[f64; 3]], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| rest_pos[v as usize]);
            let n = cross(sub(b, a), sub(c, a));
            0.5 * dot(n, n).sqrt()
        })
        .sum()
}

/// Mean of the positive entries of `w`, or 1 when there are none.
fn mean_positive(w: &[f64]) -> f64 {
    let (s, c) = w
        .iter()
        .filter(|&&x| x > 0.0)
        .fold((0.0, 0usize), |(s, c), &x| (s + x, c + 1));
    if c == 0 { 1.0 } else { s / c as f64 }
}

#[inline]
pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
