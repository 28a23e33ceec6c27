//! The dense steps of one supernode's front in the multifrontal factorization, with one
//! fixed order of IEEE operations on every target, so that native and wasm32 factors are
//! bitwise equal.
//!
//! A front is `ls` (`m × k` column-major, `m = k + p`: the supernode's k columns, rows its
//! own k then its p pattern rows) and its update block `upd` (`p × p` column-major, lower
//! triangle). [`factor_front`] turns `ls` into the factor's columns (left-looking
//! Cholesky, pattern rows included) and subtracts `L₂₁ L₂₁ᵀ` from `upd`.
//!
//! Every entry is reduced the same way whatever the path: starting from its assembled
//! value, `x ← x − a·b` for each earlier column `c = 0, 1, …` in turn (a multiplication,
//! then a subtraction: never a fused multiply-add), then the pivot's square root, and the
//! rows below it multiplied by `1 / pivot`. Large fronts compute the same sequence in
//! register tiles (rows × target columns, all earlier columns streamed through them),
//! written with AVX-512, AVX2, SSE2 or SIMD128 vectors ([`crate::lanes`]); the tile shape
//! is per target, the bits are not.

use crate::lanes::{self, Lanes};

/// Fronts with at most this many columns and pattern rows use the plain loops.
const SMALL_COLS: usize = 8;
const SMALL_ROWS: usize = 48;

/// How many source columns ahead a tile prefetches.
const PREFETCH_COLS: usize = 8;

/// A non-positive (or NaN) pivot at column `index` of the front.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BadPivot {
    /// Column of the front (0-based, below k).
    pub index: usize,
}

/// Factorizes one front in place: `ls` (`m × k`, `m = k + p`, column-major, assembled on
/// and below the diagonal, zero above it) becomes `[L₁₁; L₂₁]` (still zero above the
/// diagonal), and `upd` (`p × p`, column-major) gets `−L₂₁ L₂₁ᵀ` added to its lower
/// triangle (its upper triangle is left unspecified). A non-positive pivot stops it with
/// that column.
pub fn factor_front(ls: &mut [f64], upd: &mut [f64], k: usize, p: usize) -> Result<(), BadPivot> {
    debug_assert_eq!(ls.len(), (k + p) * k);
    debug_assert_eq!(upd.len(), p * p);
    if k <= SMALL_COLS && p <= SMALL_ROWS {
        return small_front(ls, upd, k, p);
    }
    #[cfg(target_arch = "x86_64")]
    {
        if crate::lanes::use_avx512f() {
            // SAFETY: the CPU supports AVX-512F, checked just above.
            return unsafe { large_front_avx512(ls, upd, k, p) };
        }
        if crate::lanes::use_avx2() {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { large_front_avx2(ls, upd, k, p) };
        }
        // SAFETY: every x86-64 CPU has SSE2.
        unsafe { large_front::<lanes::Sse2, 2, 4>(ls, upd, k, p) }
    }
    #[cfg(target_arch = "wasm32")]
    {
        // A wasm engine without SIMD rejects the whole module at load time.
        large_front_simd128(ls, upd, k, p)
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "wasm32")))]
    // SAFETY: plain f64.
    unsafe {
        large_front::<lanes::Scalar, 4, 4>(ls, upd, k, p)
    }
}

// The tile shapes: 2 vectors of rows × 8 columns, 16 accumulators of AVX-512's 32
// registers; 2 × 4, 8 of the 16 registers of AVX2 and SIMD128.

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn large_front_avx512(ls: &mut [f64], upd: &mut [f64], k: usize, p: usize) -> Result<(), BadPivot> {
    // SAFETY: AVX-512F is enabled here.
    unsafe { large_front::<lanes::Avx512, 2, 8>(ls, upd, k, p) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn large_front_avx2(ls: &mut [f64], upd: &mut [f64], k: usize, p: usize) -> Result<(), BadPivot> {
    // SAFETY: AVX2 is enabled here.
    unsafe { large_front::<lanes::Avx2, 2, 4>(ls, upd, k, p) }
}

#[cfg(target_arch = "wasm32")]
#[target_feature(enable = "simd128")]
fn large_front_simd128(
    ls: &mut [f64],
    upd: &mut [f64],
    k: usize,
    p: usize,
) -> Result<(), BadPivot> {
    // SAFETY: SIMD128 is enabled here.
    unsafe { large_front::<lanes::Simd128, 2, 4>(ls, upd, k, p) }
}

/// The pivot of column j (its diagonal after every earlier column's update): its square
/// root, or the error when it is not positive (`d <= 0` would let a NaN through).
#[inline(always)]
fn pivot(d: f64, j: usize) -> Result<f64, BadPivot> {
    if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(BadPivot { index: j });
    }
    Ok(d.sqrt())
}

/// The plain loops: column by column, each earlier column's update, then the pivot.
fn small_front(ls: &mut [f64], upd: &mut [f64], k: usize, p: usize) -> Result<(), BadPivot> {
    let m = k + p;
    for j in 0..k {
        for c in 0..j {
            let ljc = ls[c * m + j];
            // Skipping a zero factor changes no bit but the sign of an exact zero, and the
            // large path takes no front that this path takes.
            if ljc != 0.0 {
                for i in j..m {
                    ls[j * m + i] -= ls[c * m + i] * ljc;
                }
            }
        }
        let d = pivot(ls[j * m + j], j)?;
        ls[j * m + j] = d;
        let inv = 1.0 / d;
        for i in j + 1..m {
            ls[j * m + i] *= inv;
        }
    }
    for c in 0..k {
        let col = &ls[c * m + k..(c + 1) * m];
        for b in 0..p {
            let lb = col[b];
            if lb != 0.0 {
                let dst = &mut upd[b * p..(b + 1) * p];
                for a in b..p {
                    dst[a] -= col[a] * lb;
                }
            }
        }
    }
    Ok(())
}

/// The tiled path: blocks of `TC` columns, each first updated by every column before the
/// block (register tiles of `NV` vectors of `L` by `TC` columns), then finished column by
/// column inside the block; then `upd` by blocks of `TC` columns, likewise.
///
/// # Safety
/// The CPU must have `L`'s instruction set (the caller is a `#[target_feature]` function
/// for it).
#[inline(always)]
unsafe fn large_front<L: Lanes, const NV: usize, const TC: usize>(
    ls: &mut [f64],
    upd: &mut [f64],
    k: usize,
    p: usize,
) -> Result<(), BadPivot> {
    let m = k + p;
    let mut j0 = 0;
    while j0 < k {
        let nt = (k - j0).min(TC);
        {
            let (done, rest) = ls.split_at_mut(j0 * m);
            // Rows j0.. of the block's columns: the tiles also pass over the block's upper
            // triangle (rows i < j), which is then set back to its zero.
            let src = Src {
                data: done,
                ld: m,
                cols: j0,
            };
            // SAFETY: forwarded from the caller.
            unsafe { sub_products::<L, NV>(rest, m, j0..m, &src, j0, j0, nt) };
            for t in 1..nt {
                rest[t * m + j0..t * m + j0 + t].fill(0.0);
            }
        }
        for t in 0..nt {
            let j = j0 + t;
            let (before, col) = ls.split_at_mut(j * m);
            let col = &mut col[..m];
            for c in j0..j {
                let ljc = before[c * m + j];
                for i in j..m {
                    col[i] -= before[c * m + i] * ljc;
                }
            }
            let d = pivot(col[j], j)?;
            col[j] = d;
            let inv = 1.0 / d;
            for x in &mut col[j + 1..] {
                *x *= inv;
            }
        }
        j0 += nt;
    }
    // upd −= L₂₁ L₂₁ᵀ by blocks of target columns b0..b0 + nt, rows b0.. (upd's row a is
    // the front's row k + a; the tiles' pass over the upper triangle is harmless, as only
    // the lower one is read).
    let src = Src {
        data: ls,
        ld: m,
        cols: k,
    };
    let mut b0 = 0;
    while b0 < p {
        let nt = (p - b0).min(TC);
        // SAFETY: forwarded from the caller.
        unsafe { sub_products::<L, NV>(&mut upd[b0 * p..], p, b0..p, &src, k + b0, k + b0, nt) };
        b0 += nt;
    }
    Ok(())
}

/// Columns `0..cols` of a column-major matrix with leading dimension `ld`.
struct Src<'a> {
    data: &'a [f64],
    ld: usize,
    cols: usize,
}

/// `out[t·ldo + r] −= Σ_{c < src.cols} src[c, srow0 + (r − rows.start)] · src[c, brow0 + t]`
/// for `r` in `rows` and `t < nt` (at most 8), each term subtracted in turn for
/// c = 0, 1, … (a multiplication, then a subtraction). Tiles of `NV` vectors of `L`, then
/// of one vector of each narrower width for the last rows.
///
/// # Safety
/// The CPU must have `L`'s instruction set.
#[inline(always)]
unsafe fn sub_products<L: Lanes, const NV: usize>(
    out: &mut [f64],
    ldo: usize,
    rows: std::ops::Range<usize>,
    src: &Src<'_>,
    srow0: usize,
    brow0: usize,
    nt: usize,
) {
    assert!(nt <= 8);
    assert!(nt == 0 || (nt - 1) * ldo + rows.end <= out.len());
    assert!(
        src.cols == 0
            || (src.cols - 1) * src.ld + (srow0 + rows.len()).max(brow0 + nt) <= src.data.len()
    );
    let nr = rows.len();
    let mut i = 0;
    let out_ptr = out.as_mut_ptr();
    let at = |i: usize| Tile {
        out: out_ptr,
        ldo,
        o0: rows.start + i,
        src: src.data.as_ptr(),
        lds: src.ld,
        cols: src.cols,
        s0: srow0 + i,
        b0: brow0,
    };
    // SAFETY (all calls): every tile lies inside the bounds asserted above, and the CPU
    // has L's instruction set, hence its narrower ones.
    while nr - i >= NV * L::W {
        unsafe { tiles::<L, NV>(at(i), nt) };
        i += NV * L::W;
    }
    type N1<L> = <L as Lanes>::Narrow;
    type N2<L> = <N1<L> as Lanes>::Narrow;
    type N3<L> = <N2<L> as Lanes>::Narrow;
    if nr - i >= L::W {
        unsafe { tiles::<L, 1>(at(i), nt) };
        i += L::W;
    }
    if nr - i >= N1::<L>::W {
        unsafe { tiles::<N1<L>, 1>(at(i), nt) };
        i += N1::<L>::W;
    }
    if nr - i >= N2::<L>::W {
        unsafe { tiles::<N2<L>, 1>(at(i), nt) };
        i += N2::<L>::W;
    }
    if nr - i >= N3::<L>::W {
        unsafe { tiles::<N3<L>, 1>(at(i), nt) };
        i += N3::<L>::W;
    }
    debug_assert_eq!(i, nr);
}

/// Where one register tile reads and writes: output rows `o0..` of `out` (leading
/// dimension `ldo`, target column t at `t·ldo`), source rows `s0..` against source rows
/// `b0 + t`, over source columns `0..cols` (leading dimension `lds`).
#[derive(Clone, Copy)]
struct Tile {
    out: *mut f64,
    ldo: usize,
    o0: usize,
    src: *const f64,
    lds: usize,
    cols: usize,
    s0: usize,
    b0: usize,
}

/// [`tile`] for `nt` (0 to 8; 0 touches nothing) target columns.
///
/// # Safety
/// As [`tile`].
#[inline(always)]
unsafe fn tiles<L: Lanes, const NV: usize>(at: Tile, nt: usize) {
    // SAFETY: forwarded.
    unsafe {
        match nt {
            0 => {}
            1 => tile::<L, NV, 1>(at),
            2 => tile::<L, NV, 2>(at),
            3 => tile::<L, NV, 3>(at),
            4 => tile::<L, NV, 4>(at),
            5 => tile::<L, NV, 5>(at),
            6 => tile::<L, NV, 6>(at),
            7 => tile::<L, NV, 7>(at),
            // `sub_products` asserts nt ≤ 8.
            _ => tile::<L, NV, 8>(at),
        }
    }
}

/// One register tile: `NV · L::W` rows by `T` target columns, every source column streamed
/// through the accumulators in order.
///
/// # Safety
/// The CPU must have `L`'s instruction set, and every address the tile touches must be
/// in bounds (see [`sub_products`]).
// Indexed loops: the register arrays are indexed by tile row and column together.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
unsafe fn tile<L: Lanes, const NV: usize, const T: usize>(at: Tile) {
    // SAFETY: the caller guarantees the instruction set and the bounds.
    unsafe {
        let mut acc = [[L::splat(0.0); NV]; T];
        for t in 0..T {
            for v in 0..NV {
                acc[t][v] = L::load(at.out.add(t * at.ldo + at.o0 + v * L::W));
            }
        }
        for c in 0..at.cols {
            let col = at.src.add(c * at.lds);
            // The columns are a stride apart, too far for the hardware prefetcher.
            let ahead = col.wrapping_add(PREFETCH_COLS * at.lds);
            for r in (0..NV * L::W).step_by(8) {
                lanes::prefetch(ahead.wrapping_add(at.s0 + r));
            }
            lanes::prefetch(ahead.wrapping_add(at.s0 + NV * L::W - 1));
            lanes::prefetch(ahead.wrapping_add(at.b0));
            lanes::prefetch(ahead.wrapping_add(at.b0 + T - 1));
            let mut a = [L::splat(0.0); NV];
            for v in 0..NV {
                a[v] = L::load(col.add(at.s0 + v * L::W));
            }
            for t in 0..T {
                let b = L::splat(*col.add(at.b0 + t));
                for v in 0..NV {
                    acc[t][v] = L::mul_sub(acc[t][v], a[v], b);
                }
            }
        }
        for t in 0..T {
            for v in 0..NV {
                L::store(at.out.add(t * at.ldo + at.o0 + v * L::W), acc[t][v]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::uniform;

    #[test]
    fn a_tile_pass_of_no_target_columns_touches_nothing() {
        // Before, `tiles` took nt = 0 for 8 columns: an out-of-bounds write here (`out`
        // holds one column), which the bounds assertion let through for nt = 0.
        let mut out = [7.0; 16];
        let data: Vec<f64> = (0..64).map(|x| x as f64).collect();
        let src = Src {
            data: &data,
            ld: 16,
            cols: 4,
        };
        // SAFETY: plain f64 arithmetic.
        unsafe { sub_products::<lanes::Scalar, 4>(&mut out[..], 16, 0..16, &src, 0, 0, 0) };
        assert!(out.iter().all(|&x| x == 7.0));
    }

    /// A random symmetric positive definite front: `ls` (m × k) holds columns 0..k of
    /// the lower triangle of `B Bᵀ + m I`, `upd` (p × p) random.
    fn random_front(k: usize, p: usize, rng: &mut impl FnMut() -> f64) -> (Vec<f64>, Vec<f64>) {
        let m = k + p;
        let b: Vec<f64> = (0..m * m).map(|_| rng()).collect();
        let mut ls = vec![0.0; m * k];
        for j in 0..k {
            for i in j..m {
                let mut x = if i == j { m as f64 } else { 0.0 };
                for c in 0..m {
                    x += b[i * m + c] * b[j * m + c];
                }
                ls[j * m + i] = x;
            }
        }
        let upd = (0..p * p).map(|_| rng()).collect();
        (ls, upd)
    }

    type FrontFn = fn(&mut [f64], &mut [f64], usize, usize) -> Result<(), BadPivot>;

    /// Every tiled path this CPU can run, by name: the dispatched one, and each
    /// instruction set's on its own (a CPU with AVX-512 would never take the AVX2 one).
    fn tiled_paths() -> Vec<(&'static str, FrontFn)> {
        let mut paths: Vec<(&'static str, FrontFn)> = vec![("dispatched", factor_front)];
        // SAFETY (all): plain f64, or an instruction set checked before its path is listed.
        paths.push(("scalar", |l, u, k, p| unsafe {
            large_front::<lanes::Scalar, 4, 4>(l, u, k, p)
        }));
        #[cfg(target_arch = "x86_64")]
        {
            paths.push(("sse2", |l, u, k, p| unsafe {
                large_front::<lanes::Sse2, 2, 4>(l, u, k, p)
            }));
            if std::arch::is_x86_feature_detected!("avx2") {
                paths.push(("avx2", |l, u, k, p| unsafe { large_front_avx2(l, u, k, p) }));
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                paths.push(("avx512", |l, u, k, p| unsafe {
                    large_front_avx512(l, u, k, p)
                }));
            }
        }
        paths
    }

    /// Each tiled path gives the plain loops' bits (factor columns and update block), keeps
    /// the diagonal block's upper triangle zero, and factorizes: `L Lᵀ` is the front.
    #[test]
    fn tiled_fronts_give_the_plain_loops_bits() {
        let mut rng = uniform(7);
        let paths = tiled_paths();
        // Shapes around every tile edge: full tiles, partial column blocks, remainder rows.
        for &(k, p) in &[
            (9, 0),
            (9, 5),
            (12, 49),
            (17, 33),
            (31, 70),
            (40, 3),
            (64, 64),
        ] {
            let (ls0, upd0) = random_front(k, p, &mut rng);
            let m = k + p;
            let (mut a, mut ua) = (ls0.clone(), upd0.clone());
            small_front(&mut a, &mut ua, k, p).expect("positive definite");
            for &(name, path) in &paths {
                let (mut b, mut ub) = (ls0.clone(), upd0.clone());
                path(&mut b, &mut ub, k, p).expect("positive definite");
                for j in 0..k {
                    for i in 0..j {
                        assert_eq!(b[j * m + i], 0.0, "{name}: upper [{i},{j}] at k={k} p={p}");
                    }
                    for i in j..m {
                        let (x, y) = (a[j * m + i], b[j * m + i]);
                        assert_eq!(
                            x.to_bits(),
                            y.to_bits(),
                            "{name}: L[{i},{j}] at k={k} p={p}"
                        );
                    }
                }
                for bcol in 0..p {
                    for r in bcol..p {
                        let (x, y) = (ua[bcol * p + r], ub[bcol * p + r]);
                        assert_eq!(
                            x.to_bits(),
                            y.to_bits(),
                            "{name}: upd[{r},{bcol}] at k={k} p={p}"
                        );
                    }
                }
            }
            // And the factor is one: L Lᵀ gives back the front's columns.
            for j in 0..k {
                for i in j..m {
                    let s: f64 = (0..=j).map(|c| a[c * m + i] * a[c * m + j]).sum();
                    let want = ls0[j * m + i];
                    assert!(
                        (s - want).abs() <= 1e-12 * want.abs().max(m as f64),
                        "LLᵀ[{i},{j}]"
                    );
                }
            }
        }
    }

    #[test]
    fn tiled_front_reports_the_failing_pivot() {
        let mut rng = uniform(3);
        let (k, p) = (20, 30);
        let (mut ls, mut upd) = random_front(k, p, &mut rng);
        let m = k + p;
        // A negative diagonal at column 13: the columns before it are unaffected.
        ls[13 * m + 13] = -1.0;
        assert_eq!(
            factor_front(&mut ls, &mut upd, k, p),
            Err(BadPivot { index: 13 })
        );
    }
}
