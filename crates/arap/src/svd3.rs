//! Batched 3x3 SVD and best-fit rotations, branch-free (McAdams et al. 2011 style).
//!
//! Method, per matrix `M` (row-major, 9 entries):
//! 1. scale `M` by `1 / max|M_ab|` (changes no singular vector);
//! 2. a fixed number of cyclic Jacobi sweeps on `MᵀM` with exact rotations gives `V`;
//! 3. the columns of `B = M V` are sorted by decreasing norm (swaps keep `det V = +1`);
//! 4. a QR factorization of `B` by three Givens rotations gives `U` and `Σ`.
//!
//! `U` and `V` are always proper rotations, so the sign of `det M` ends up on `σ₃` and the
//! best-fit rotation `R = U Vᵀ` (maximising `tr(Rᵀ M)`) is reflection-corrected for free.
//! Every step is straight-line code with selects instead of branches, so the batched
//! kernels vectorise across matrices laid out as struct-of-arrays.

/// Number of cyclic Jacobi sweeps (3 rotations each). Four sweeps reach double precision
/// on the test matrices (see the tests against nalgebra).
pub const JACOBI_SWEEPS: usize = 4;

/// Number of matrices processed together by the batched kernels.
pub const LANES: usize = 32;

/// Struct-of-arrays block of `LANES` 3x3 matrices: `m[r * 3 + c][lane]`.
pub type Block = [[f64; LANES]; 9];

const TINY: f64 = 1e-300;

/// A 3x3 singular value decomposition `M = U diag(sigma) Vᵀ`, with `U`, `V` proper
/// rotations (row-major), `sigma[0] ≥ sigma[1] ≥ |sigma[2]|`, and `sigma[2]` carrying the
/// sign of `det M`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Svd3 {
    /// Left singular vectors as columns, row-major 3x3, det +1.
    pub u: [f64; 9],
    /// Signed singular values.
    pub sigma: [f64; 3],
    /// Right singular vectors as columns, row-major 3x3, det +1.
    pub v: [f64; 9],
}

#[inline(always)]
fn sel(c: bool, a: f64, b: f64) -> f64 {
    if c { a } else { b }
}

/// One Jacobi rotation zeroing `s[p][q]` of the symmetric `s` (full row-major storage),
/// accumulated into `v`.
#[inline(always)]
fn jacobi<const P: usize, const Q: usize, const R: usize>(s: &mut [f64; 9], v: &mut [f64; 9]) {
    let apq = s[P * 3 + Q];
    let d = s[Q * 3 + Q] - s[P * 3 + P];
    let den = d.abs() + (d * d + 4.0 * apq * apq).sqrt();
    let sign = sel(d < 0.0, -1.0, 1.0);
    let t = 2.0 * apq * sign / den.max(TINY);
    let c = 1.0 / (1.0 + t * t).sqrt();
    let sn = t * c;
    let spp = s[P * 3 + P] - t * apq;
    let sqq = s[Q * 3 + Q] + t * apq;
    let srp = s[R * 3 + P];
    let srq = s[R * 3 + Q];
    let nrp = c * srp - sn * srq;
    let nrq = sn * srp + c * srq;
    s[P * 3 + P] = spp;
    s[Q * 3 + Q] = sqq;
    s[P * 3 + Q] = 0.0;
    s[Q * 3 + P] = 0.0;
    s[R * 3 + P] = nrp;
    s[P * 3 + R] = nrp;
    s[R * 3 + Q] = nrq;
    s[Q * 3 + R] = nrq;
    for k in 0..3 {
        let vp = v[k * 3 + P];
        let vq = v[k * 3 + Q];
        v[k * 3 + P] = c * vp - sn * vq;
        v[k * 3 + Q] = sn * vp + c * vq;
    }
}

/// Swaps columns `P` and `Q` of `b` and `v` when `cond`, negating the new column `Q` so
/// that `det v` stays +1 and `b = M v` stays true.
#[inline(always)]
fn cswap<const P: usize, const Q: usize>(cond: bool, b: &mut [f64; 9], v: &mut [f64; 9]) {
    for m in [b, v] {
        for k in 0..3 {
            let x = m[k * 3 + P];
            let y = m[k * 3 + Q];
            m[k * 3 + P] = sel(cond, y, x);
            m[k * 3 + Q] = sel(cond, -x, y);
        }
    }
}

/// Givens rotation on rows `P`, `Q` of `b` zeroing `b[Q][COL]`, accumulated into `u`.
#[inline(always)]
fn givens<const P: usize, const Q: usize, const COL: usize>(b: &mut [f64; 9], u: &mut [f64; 9]) {
    let a = b[P * 3 + COL];
    let bb = b[Q * 3 + COL];
    let r = (a * a + bb * bb).sqrt();
    let ok = r > TINY;
    let rr = r.max(TINY);
    let c = sel(ok, a / rr, 1.0);
    let s = sel(ok, bb / rr, 0.0);
    for k in 0..3 {
        let bp = b[P * 3 + k];
        let bq = b[Q * 3 + k];
        b[P * 3 + k] = c * bp + s * bq;
        b[Q * 3 + k] = -s * bp + c * bq;
        let up = u[k * 3 + P];
        let uq = u[k * 3 + Q];
        u[k * 3 + P] = c * up + s * uq;
        u[k * 3 + Q] = -s * up + c * uq;
    }
}

/// The SVD of the row-major 3x3 `m` (any finite entries, including zero and rank-deficient
/// matrices). See the module docs for the method.
#[inline(always)]
pub fn svd3(m: &[f64; 9]) -> Svd3 {
    let mut mx = 0.0f64;
    for x in m {
        mx = mx.max(x.abs());
    }
    let inv = 1.0 / mx.max(TINY);
    let mut a = [0.0; 9];
    for k in 0..9 {
        a[k] = m[k] * inv;
    }
    // s = aᵀ a
    let mut s = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            s[i * 3 + j] = a[i] * a[j] + a[3 + i] * a[3 + j] + a[6 + i] * a[6 + j];
        }
    }
    let mut v = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    for _ in 0..JACOBI_SWEEPS {
        jacobi::<0, 1, 2>(&mut s, &mut v);
        jacobi::<0, 2, 1>(&mut s, &mut v);
        jacobi::<1, 2, 0>(&mut s, &mut v);
    }
    // b = a v
    let mut b = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            b[i * 3 + j] = a[i * 3] * v[j] + a[i * 3 + 1] * v[3 + j] + a[i * 3 + 2] * v[6 + j];
        }
    }
    let n = |b: &[f64; 9], c: usize| b[c] * b[c] + b[3 + c] * b[3 + c] + b[6 + c] * b[6 + c];
    let c01 = n(&b, 0) < n(&b, 1);
    cswap::<0, 1>(c01, &mut b, &mut v);
    let c02 = n(&b, 0) < n(&b, 2);
    cswap::<0, 2>(c02, &mut b, &mut v);
    let c12 = n(&b, 1) < n(&b, 2);
    cswap::<1, 2>(c12, &mut b, &mut v);
    let mut u = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    givens::<0, 1, 0>(&mut b, &mut u);
    givens::<0, 2, 0>(&mut b, &mut u);
    givens::<1, 2, 1>(&mut b, &mut u);
    Svd3 {
        u,
        sigma: [b[0] * mx, b[4] * mx, b[8] * mx],
        v,
    }
}

/// The rotation `R = U Vᵀ` closest to `m` (maximising `tr(Rᵀ m)`, reflection-corrected),
/// row-major. The zero matrix gives the identity.
#[inline(always)]
pub fn best_rotation(m: &[f64; 9]) -> [f64; 9] {
    let d = svd3(m);
    let mut r = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            r[i * 3 + j] =
                d.u[i * 3] * d.v[j * 3] + d.u[i * 3 + 1] * d.v[j * 3 + 1] + d.u[i * 3 + 2] * d.v[j * 3 + 2];
        }
    }
    r
}

#[inline(always)]
fn rotations_block_impl(m: &Block, r: &mut Block) {
    for lane in 0..LANES {
        let mut x = [0.0; 9];
        for k in 0..9 {
            x[k] = m[k][lane];
        }
        let y = best_rotation(&x);
        for k in 0..9 {
            r[k][lane] = y[k];
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rotations_block_avx2(m: &Block, r: &mut Block) {
    // AVX2 without FMA: the same IEEE operations as the scalar path, bit for bit.
    rotations_block_impl(m, r);
}

/// Best-fit rotations of a block of `LANES` matrices (struct-of-arrays, row-major entry
/// index first): `r[·][lane] = best_rotation(m[·][lane])`. Uses AVX2 when the CPU has it;
/// the results are bitwise the same either way (no FMA contraction).
pub fn rotations_block(m: &Block, r: &mut Block) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { rotations_block_avx2(m, r) };
            return;
        }
    }
    rotations_block_impl(m, r);
}
