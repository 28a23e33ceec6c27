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
//!
//! The algorithm is written once, generic over [`Lane`]: `f64` for one matrix, and
//! [`Wide`] (`WIDTH` matrices in struct-of-arrays layout) for the batched kernel, whose every
//! operation is a fixed-length loop that the compiler turns into SIMD instructions.
//! Both use the same IEEE operations in the same order (no FMA contraction), so the
//! batched results are bitwise those of the scalar path, on every target.

use std::ops::{Add, Mul, Neg, Sub};

/// Number of cyclic Jacobi sweeps (3 rotations each). Four sweeps reach double precision
/// on the test matrices (see the tests against nalgebra).
pub const JACOBI_SWEEPS: usize = 4;

/// Width of [`Wide`]: 16 lanes natively (two independent AVX-512 dependency chains per
/// operation, which hides the latency of the square roots and divisions), 4 on wasm32
/// (two SIMD128 registers per value: wider blocks spill more than they hide there).
/// The width changes no result bit: every operation is per lane.
#[cfg(not(any(target_arch = "wasm32", feature = "narrow")))]
pub const WIDTH: usize = 16;
/// Width of [`Wide`] (see the native definition; also with the `narrow` feature).
#[cfg(any(target_arch = "wasm32", feature = "narrow"))]
pub const WIDTH: usize = 4;

/// Width of [`Wide`] in the AVX2 kernel: two 4-lane registers per value, as [`WIDTH`]
/// is two AVX-512 registers (AVX2 has half their width and half their number, so 16
/// lanes would spill).
pub const AVX2_WIDTH: usize = 8;

/// Number of matrices processed together by [`rotations_block`].
pub const LANES: usize = 32;

/// Struct-of-arrays block of `LANES` 3x3 matrices: `m[r * 3 + c][lane]`.
pub type Block = [[f64; LANES]; 9];

const TINY: f64 = 1e-300;
/// Floor of a Jacobi denominator; its square stays a normal number.
const DEN_TINY: f64 = 1e-150;

/// The arithmetic the SVD needs; implemented by `f64` and [`Wide`].
pub trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// All lanes equal to `x`.
    fn splat(x: f64) -> Self;
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    /// Correctly rounded `1 / self`.
    fn recip(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `if self > o { self } else { o }`, per lane.
    fn max(self, o: Self) -> Self;
    /// `if a < b { x } else { y }`, per lane.
    fn select_lt(a: Self, b: Self, x: Self, y: Self) -> Self;
}

impl Lane for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn recip(self) -> Self {
        1.0 / self
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        if self > o { self } else { o }
    }
    #[inline(always)]
    fn select_lt(a: Self, b: Self, x: Self, y: Self) -> Self {
        if a < b { x } else { y }
    }
}

/// `W` f64 lanes (by default [`WIDTH`]); every operation is a per-lane loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wide<const W: usize = WIDTH>(pub [f64; W]);

macro_rules! wide_binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const W: usize> $tr for Wide<W> {
            type Output = Wide<W>;
            #[inline(always)]
            fn $f(self, o: Wide<W>) -> Wide<W> {
                let mut r = [0.0; W];
                for i in 0..W {
                    r[i] = self.0[i] $op o.0[i];
                }
                Wide(r)
            }
        }
    };
}
wide_binop!(Add, add, +);
wide_binop!(Sub, sub, -);
wide_binop!(Mul, mul, *);

impl<const W: usize> Neg for Wide<W> {
    type Output = Wide<W>;
    #[inline(always)]
    fn neg(self) -> Wide<W> {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = -self.0[i];
        }
        Wide(r)
    }
}

impl<const W: usize> Lane for Wide<W> {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Wide([x; W])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = self.0[i].sqrt();
        }
        Wide(r)
    }
    #[inline(always)]
    fn recip(self) -> Self {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = 1.0 / self.0[i];
        }
        Wide(r)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = self.0[i].abs();
        }
        Wide(r)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = if self.0[i] > o.0[i] {
                self.0[i]
            } else {
                o.0[i]
            };
        }
        Wide(r)
    }
    #[inline(always)]
    fn select_lt(a: Self, b: Self, x: Self, y: Self) -> Self {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = if a.0[i] < b.0[i] { x.0[i] } else { y.0[i] };
        }
        Wide(r)
    }
}

/// A 3x3 singular value decomposition `M = U diag(sigma) Vᵀ`, with `U`, `V` proper
/// rotations (row-major), `sigma[0] ≥ sigma[1] ≥ |sigma[2]|` (up to rounding), and
/// `sigma[2]` carrying the sign of `det M`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Svd3<T = f64> {
    /// Left singular vectors as columns, row-major 3x3, det +1.
    pub u: [T; 9],
    /// Signed singular values.
    pub sigma: [T; 3],
    /// Right singular vectors as columns, row-major 3x3, det +1.
    pub v: [T; 9],
}

/// One Jacobi rotation zeroing `s[p][q]` of the symmetric `s` (full row-major storage),
/// accumulated into `v`.
#[inline(always)]
fn jacobi<T: Lane, const P: usize, const Q: usize, const R: usize>(s: &mut [T; 9], v: &mut [T; 9]) {
    let apq = s[P * 3 + Q];
    let spp = s[P * 3 + P];
    let sqq = s[Q * 3 + Q];
    let d = sqq - spp;
    // tan θ = num / den with |θ| ≤ π/4 (the smaller of the two zeroing angles).
    let den = d.abs() + (d * d + T::splat(4.0) * apq * apq).sqrt();
    let sign = T::select_lt(d, T::splat(0.0), T::splat(-1.0), T::splat(1.0));
    let num = T::splat(2.0) * apq * sign;
    let den = den.max(T::splat(DEN_TINY));
    let inv = (den * den + num * num).sqrt().recip();
    let c = den * inv;
    let sn = num * inv;
    let cc = c * c;
    let ss = sn * sn;
    let cs2 = T::splat(2.0) * c * sn * apq;
    s[P * 3 + P] = cc * spp - cs2 + ss * sqq;
    s[Q * 3 + Q] = ss * spp + cs2 + cc * sqq;
    s[P * 3 + Q] = T::splat(0.0);
    s[Q * 3 + P] = T::splat(0.0);
    let srp = s[R * 3 + P];
    let srq = s[R * 3 + Q];
    let nrp = c * srp - sn * srq;
    let nrq = sn * srp + c * srq;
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

/// Swaps columns `P` and `Q` of `b` and `v` where column `P` is shorter, negating the new
/// column `Q` so that `det v` stays +1 and `b = M v` stays true.
#[inline(always)]
fn sort_pair<T: Lane, const P: usize, const Q: usize>(b: &mut [T; 9], v: &mut [T; 9]) {
    let n = |b: &[T; 9], c: usize| b[c] * b[c] + b[3 + c] * b[3 + c] + b[6 + c] * b[6 + c];
    let np = n(b, P);
    let nq = n(b, Q);
    for m in [b, v] {
        for k in 0..3 {
            let x = m[k * 3 + P];
            let y = m[k * 3 + Q];
            m[k * 3 + P] = T::select_lt(np, nq, y, x);
            m[k * 3 + Q] = T::select_lt(np, nq, -x, y);
        }
    }
}

/// Givens rotation on rows `P`, `Q` of `b` zeroing `b[Q][COL]`, accumulated into `u`.
#[inline(always)]
fn givens<T: Lane, const P: usize, const Q: usize, const COL: usize>(
    b: &mut [T; 9],
    u: &mut [T; 9],
) {
    let a = b[P * 3 + COL];
    let bb = b[Q * 3 + COL];
    let r2 = a * a + bb * bb;
    let tiny = T::splat(TINY);
    let inv = r2.max(tiny).sqrt().recip();
    // r² below TINY (both entries ~0): identity rotation.
    let c = T::select_lt(r2, tiny, T::splat(1.0), a * inv);
    let s = T::select_lt(r2, tiny, T::splat(0.0), bb * inv);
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

/// The SVD of row-major 3x3 matrices (any finite entries, including zero and
/// rank-deficient ones), generic over the lane type. See the module docs.
#[inline(always)]
pub fn svd3_lanes<T: Lane>(m: &[T; 9]) -> Svd3<T> {
    let mut mx = T::splat(0.0);
    for x in m {
        mx = x.abs().max(mx);
    }
    let mx = mx.max(T::splat(TINY));
    let inv = mx.recip();
    let one = T::splat(1.0);
    let zero = T::splat(0.0);
    // (Plain loops rather than array::from_fn: closures may not inline into the
    // target-feature kernels.)
    let mut a = [zero; 9];
    for k in 0..9 {
        a[k] = m[k] * inv;
    }
    // s = aᵀ a
    let mut s = [zero; 9];
    for i in 0..3 {
        for j in 0..3 {
            s[i * 3 + j] = a[i] * a[j] + a[3 + i] * a[3 + j] + a[6 + i] * a[6 + j];
        }
    }
    let mut v = [one, zero, zero, zero, one, zero, zero, zero, one];
    for _ in 0..JACOBI_SWEEPS {
        jacobi::<T, 0, 1, 2>(&mut s, &mut v);
        jacobi::<T, 0, 2, 1>(&mut s, &mut v);
        jacobi::<T, 1, 2, 0>(&mut s, &mut v);
    }
    // b = a v
    let mut b = [zero; 9];
    for i in 0..3 {
        for j in 0..3 {
            b[i * 3 + j] = a[i * 3] * v[j] + a[i * 3 + 1] * v[3 + j] + a[i * 3 + 2] * v[6 + j];
        }
    }
    sort_pair::<T, 0, 1>(&mut b, &mut v);
    sort_pair::<T, 0, 2>(&mut b, &mut v);
    sort_pair::<T, 1, 2>(&mut b, &mut v);
    let mut u = [one, zero, zero, zero, one, zero, zero, zero, one];
    givens::<T, 0, 1, 0>(&mut b, &mut u);
    givens::<T, 0, 2, 0>(&mut b, &mut u);
    givens::<T, 1, 2, 1>(&mut b, &mut u);
    Svd3 {
        u,
        sigma: [b[0] * mx, b[4] * mx, b[8] * mx],
        v,
    }
}

/// The SVD of one row-major 3x3 matrix.
pub fn svd3(m: &[f64; 9]) -> Svd3 {
    svd3_lanes(m)
}

#[inline(always)]
fn rotation_lanes<T: Lane>(m: &[T; 9]) -> [T; 9] {
    let d = svd3_lanes(m);
    let mut r = [T::splat(0.0); 9];
    for i in 0..3 {
        for j in 0..3 {
            r[i * 3 + j] = d.u[i * 3] * d.v[j * 3]
                + d.u[i * 3 + 1] * d.v[j * 3 + 1]
                + d.u[i * 3 + 2] * d.v[j * 3 + 2];
        }
    }
    r
}

/// The rotation `R = U Vᵀ` closest to `m` (maximising `tr(Rᵀ m)`, reflection-corrected),
/// row-major. The zero matrix gives the identity.
pub fn best_rotation(m: &[f64; 9]) -> [f64; 9] {
    rotation_lanes(m)
}

/// [`rotations_block`] in groups of `W` matrices.
#[inline(always)]
fn rotations_block_impl<const W: usize>(m: &Block, r: &mut Block) {
    for g in 0..LANES / W {
        let mut x = [Wide([0.0; W]); 9];
        for k in 0..9 {
            x[k].0.copy_from_slice(&m[k][g * W..(g + 1) * W]);
        }
        let y = rotation_lanes(&x);
        for k in 0..9 {
            r[k][g * W..(g + 1) * W].copy_from_slice(&y[k].0);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn rotations_block_avx512(m: &Block, r: &mut Block) {
    rotations_block_impl::<WIDTH>(m, r);
}

/// Groups of [`AVX2_WIDTH`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn rotations_block_avx2(m: &Block, r: &mut Block) {
    rotations_block_impl::<AVX2_WIDTH>(m, r);
}

#[cfg(target_arch = "wasm32")]
#[target_feature(enable = "simd128")]
fn rotations_block_simd128(m: &Block, r: &mut Block) {
    rotations_block_impl::<WIDTH>(m, r);
}

/// Best-fit rotations of a block of `LANES` matrices (struct-of-arrays, row-major entry
/// index first): `r[·][lane] = best_rotation(m[·][lane])`, bitwise. Uses AVX-512 or AVX2
/// when the CPU has them, and wasm SIMD128 on wasm32 (same IEEE operations, no FMA, so the
/// same bits).
pub fn rotations_block(m: &Block, r: &mut Block) {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::lanes::use_avx512f() {
            // SAFETY: the CPU supports AVX-512F, checked just above.
            unsafe { rotations_block_avx512(m, r) };
            return;
        }
        if crate::lanes::use_avx2() {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { rotations_block_avx2(m, r) };
            return;
        }
    }
    #[cfg(target_arch = "wasm32")]
    {
        // A wasm engine without SIMD rejects the whole module at load time, so this only
        // ever runs where simd128 exists (all current browsers, Node >= 16).
        rotations_block_simd128(m, r);
    }
    #[cfg(not(target_arch = "wasm32"))]
    rotations_block_impl::<WIDTH>(m, r);
}
