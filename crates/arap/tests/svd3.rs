//! The batched 3x3 SVD against nalgebra's SVD, on random and hard matrices.
#![allow(clippy::needless_range_loop)]

use cactus_arap::svd3::{self, Block, LANES};
use nalgebra::Matrix3;

/// Small deterministic generator (xorshift64*), uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn mat(&mut self) -> [f64; 9] {
        std::array::from_fn(|_| self.next())
    }
    fn rotation(&mut self) -> [f64; 9] {
        let q = [self.next(), self.next(), self.next(), self.next()];
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        let [w, x, y, z] = q.map(|v| v / n);
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ]
    }
}

fn na(m: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::from_row_slice(m)
}

fn mul(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    std::array::from_fn(|k| {
        let (i, j) = (k / 3, k % 3);
        (0..3).map(|t| a[i * 3 + t] * b[t * 3 + j]).sum()
    })
}

fn diag(s: [f64; 3]) -> [f64; 9] {
    [s[0], 0.0, 0.0, 0.0, s[1], 0.0, 0.0, 0.0, s[2]]
}

fn transpose(a: &[f64; 9]) -> [f64; 9] {
    std::array::from_fn(|k| a[(k % 3) * 3 + k / 3])
}

fn max_abs(a: &[f64; 9]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn diff(a: &[f64; 9], b: &[f64; 9]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Checks one matrix against nalgebra; returns the error of the rotation when the
/// optimal rotation is unique enough to compare (else 0).
fn check(m: &[f64; 9]) -> f64 {
    let d = svd3::svd3(m);
    let scale = max_abs(m).max(f64::MIN_POSITIVE);
    for x in [&d.u, &d.v] {
        let utu = mul(&transpose(x), x);
        assert!(
            diff(&utu, &diag([1.0; 3])) < 1e-13,
            "not orthonormal: {x:?} for {m:?}"
        );
        assert!(na(x).determinant() > 0.0, "det <= 0 for {m:?}");
    }
    let tol = 1e-14 * scale;
    assert!(
        d.sigma[0] >= d.sigma[1] - tol && d.sigma[1] >= d.sigma[2].abs() - tol,
        "{:?}",
        d.sigma
    );
    let rec = mul(&mul(&d.u, &diag(d.sigma)), &transpose(&d.v));
    assert!(
        diff(&rec, m) <= 1e-13 * scale,
        "reconstruction {} for {m:?}",
        diff(&rec, m) / scale
    );
    // Singular values against nalgebra (sign of the last from det).
    let reference = na(&m.map(|x| x / scale)).svd(true, true);
    let mut sv: Vec<f64> = reference
        .singular_values
        .iter()
        .map(|x| x * scale)
        .collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    let det = na(&m.map(|x| x / scale)).determinant();
    for k in 0..3 {
        let got = if k == 2 { d.sigma[2].abs() } else { d.sigma[k] };
        assert!(
            (got - sv[k]).abs() <= 1e-13 * scale,
            "sigma {k}: {got} vs {} for {m:?}",
            sv[k]
        );
    }
    if det.abs() > 1e-9 {
        assert_eq!(d.sigma[2] < 0.0, det < 0.0, "sign of sigma3 for {m:?}");
    }
    // Best rotation: optimal value tr(Rᵀ M) = σ1 + σ2 ± σ3 (Kabsch), and against the
    // nalgebra-derived rotation when the problem is well conditioned.
    let r = svd3::best_rotation(m);
    let tr: f64 = r.iter().zip(m).map(|(a, b)| a * b).sum();
    let best = sv[0] + sv[1] + if det < 0.0 { -sv[2] } else { sv[2] };
    assert!(
        tr >= best - 1e-13 * scale,
        "suboptimal rotation: {tr} < {best} for {m:?}"
    );
    if sv[1] + if det < 0.0 { -sv[2] } else { sv[2] } > 1e-3 * scale {
        let u = reference.u.unwrap_or_default();
        let vt = reference.v_t.unwrap_or_default();
        let mut s = Matrix3::identity();
        if (u * vt).determinant() < 0.0 {
            // Flip the column of the smallest singular value.
            let k = (0..3)
                .min_by(|&a, &b| {
                    reference.singular_values[a].total_cmp(&reference.singular_values[b])
                })
                .unwrap_or(2);
            s[(k, k)] = -1.0;
        }
        let rr = u * s * vt;
        let rr: [f64; 9] = std::array::from_fn(|k| rr[(k / 3, k % 3)]);
        return diff(&r, &rr);
    }
    0.0
}

#[test]
fn random_matrices_match_nalgebra() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let mut worst = 0.0f64;
    for _ in 0..20000 {
        let m = rng.mat();
        worst = worst.max(check(&m));
    }
    assert!(worst < 1e-10, "worst rotation error {worst}");
}

#[test]
fn hard_matrices() {
    let mut rng = Rng(42);
    let mut cases: Vec<[f64; 9]> = vec![
        [0.0; 9],
        diag([1.0; 3]),
        diag([1.0, 1.0, -1.0]),
        diag([-1.0, 1.0, 1.0]),
        diag([-1.0, -1.0, -1.0]),
        diag([2.0, 2.0, 2.0]),
        diag([1.0, 0.0, 0.0]),
        diag([0.0, 0.0, 3.0]),
        [1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 3.0, 6.0, 9.0],
        [1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1e-100, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ];
    for _ in 0..500 {
        let r = rng.rotation();
        let q = rng.rotation();
        let a = rng.mat();
        let b = rng.mat();
        // rank 1: a bᵀ
        let rank1: [f64; 9] = std::array::from_fn(|k| a[k / 3] * b[k % 3]);
        cases.push(rank1);
        // rank 2
        cases.push(mul(&mul(&r, &diag([2.0, 0.5, 0.0])), &q));
        // exact reflections and near-reflections
        cases.push(mul(&mul(&r, &diag([1.0, 1.0, -1.0])), &q));
        cases.push(mul(&r, &diag([3.0, 2.0, -1.0])));
        // near identity and near rotations
        let eps: [f64; 9] = std::array::from_fn(|k| 1e-9 * a[k]);
        let near: [f64; 9] = std::array::from_fn(|k| diag([1.0; 3])[k] + eps[k]);
        cases.push(near);
        cases.push(mul(&r, &near));
        // repeated singular values
        cases.push(mul(&mul(&r, &diag([1.0, 1.0, 0.5])), &q));
        // huge and tiny scales
        for s in [1e-12, 1e12, 1e-150, 1e150] {
            cases.push(a.map(|x| x * s));
            cases.push(mul(&r, &diag([s, s, s])));
        }
    }
    for m in &cases {
        let err = check(m);
        assert!(err < 1e-8, "rotation error {err} for {m:?}");
    }
}

#[test]
fn batched_kernel_is_bitwise_the_scalar_one() {
    let mut rng = Rng(7);
    let mut m: Block = [[0.0; LANES]; 9];
    for lane in 0..LANES {
        let x = rng.mat();
        for k in 0..9 {
            m[k][lane] = x[k];
        }
    }
    // Some lanes with special matrices.
    for k in 0..9 {
        m[k][0] = 0.0;
        m[k][1] = if k % 4 == 0 { -1.0 } else { 0.0 };
    }
    let mut r: Block = [[0.0; LANES]; 9];
    svd3::rotations_block(&m, &mut r);
    for lane in 0..LANES {
        let x: [f64; 9] = std::array::from_fn(|k| m[k][lane]);
        let y = svd3::best_rotation(&x);
        for k in 0..9 {
            assert_eq!(r[k][lane].to_bits(), y[k].to_bits(), "lane {lane}");
        }
    }
    // The zero matrix gives the identity.
    for k in 0..9 {
        assert_eq!(r[k][0], if k % 4 == 0 { 1.0 } else { 0.0 });
    }
}
