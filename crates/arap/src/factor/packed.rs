//! The packed layout of a supernodal factor and the triangular-solve kernels over it:
//! [`repack`] rewrites faer's column-major supernodes into groups of [`GROUP`] columns,
//! each row's group entries consecutive, so that each group is one sequential stream
//! (diagonal entries stored as reciprocals); [`forward_group`] and [`backward_group`]
//! solve one group for three right-hand sides at once (the 4th lane of a [`Row`] is
//! padding).

use super::{Row, scale};
use crate::lanes::prefetch;
use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;

/// Columns of a supernode processed together by the triangular solves.
pub(super) const GROUP: usize = 4;

/// The rows of a supernode below its diagonal block (its pattern rows), as the
/// triangular-solve kernels see them.
pub(super) trait BelowRows {
    /// Value of pattern row `p` (backward solve).
    fn get(&self, p: usize) -> Row;
    /// Applies a forward contribution `acc` (`L_pk · x_k` summed over a group) to pattern
    /// row `p`.
    fn update(&mut self, p: usize, acc: Row);
}

/// Pattern rows gathered into a contiguous buffer; forward contributions are accumulated
/// (and subtracted from x afterwards).
pub(super) struct Packed<'a>(pub(super) &'a mut [Row]);

impl BelowRows for Packed<'_> {
    #[inline(always)]
    fn get(&self, p: usize) -> Row {
        self.0[p]
    }
    #[inline(always)]
    fn update(&mut self, p: usize, acc: Row) {
        let t = &mut self.0[p];
        for d in 0..4 {
            t[d] += acc[d];
        }
    }
}

/// Pattern rows read and written in place in x (`x[0]` is row `base`).
pub(super) struct Scattered<'a> {
    pub(super) pattern: &'a [u32],
    pub(super) x: &'a mut [Row],
    pub(super) base: usize,
}

impl BelowRows for Scattered<'_> {
    #[inline(always)]
    fn get(&self, p: usize) -> Row {
        self.x[self.pattern[p] as usize - self.base]
    }
    #[inline(always)]
    fn update(&mut self, p: usize, acc: Row) {
        let t = &mut self.x[self.pattern[p] as usize - self.base];
        for d in 0..4 {
            t[d] -= acc[d];
        }
    }
}

/// Distance of the software prefetches ahead of the rows being read, in `f64`s.
pub(super) const AHEAD: usize = 512;

/// `Σ_k row[k] · xg[k]` (row of a packed group times the group's solution rows).
#[inline(always)]
pub(super) fn row_times<const B: usize>(row: &[f64; B], xg: &[Row; B]) -> Row {
    let mut acc = scale(xg[0], row[0]);
    for k in 1..B {
        let lv = row[k];
        for d in 0..4 {
            acc[d] += lv * xg[k][d];
        }
    }
    acc
}

/// Forward solve of the columns `jb..jb+B` of a supernode. `g` is the group in the packed
/// layout (see [`repack`]): rows `jb..nrows`, `B` consecutive entries each. Solves the
/// group's diagonal part in `top`, subtracts its contribution from the later diagonal
/// rows (in `top`) and applies it to the pattern rows (`below`).
#[inline(always)]
pub(super) fn forward_group<const B: usize, P: BelowRows>(
    g: &[f64],
    ncols: usize,
    jb: usize,
    top: &mut [Row],
    below: &mut P,
) {
    let (diag, rest) = g.split_at(B * B);
    let mut xg = [[0.0; 4]; B];
    for k in 0..B {
        let row = &diag[k * B..k * B + B];
        let mut v = top[jb + k];
        for (q, xq) in xg.iter().enumerate().take(k) {
            let lv = row[q];
            for d in 0..4 {
                v[d] -= lv * xq[d];
            }
        }
        xg[k] = scale(v, row[k]);
        top[jb + k] = xg[k];
    }
    let (in_top, in_below) = rest.split_at(B * (ncols - jb - B));
    for (row, t) in in_top.as_chunks::<B>().0.iter().zip(&mut top[jb + B..]) {
        prefetch(row.as_ptr().wrapping_add(AHEAD));
        let acc = row_times::<B>(row, &xg);
        for d in 0..4 {
            t[d] -= acc[d];
        }
    }
    for (p, row) in in_below.as_chunks::<B>().0.iter().enumerate() {
        prefetch(row.as_ptr().wrapping_add(AHEAD));
        below.update(p, row_times::<B>(row, &xg));
    }
}

/// Backward (transposed) solve of the columns `jb..jb+B` of a supernode (packed group
/// `g`), the rows below the group being final already (`top` rows after the group,
/// `below` the pattern rows). Two interleaved sets of partial sums keep the dependency
/// chains short.
#[inline(always)]
pub(super) fn backward_group<const B: usize, P: BelowRows>(
    g: &[f64],
    ncols: usize,
    jb: usize,
    top: &mut [Row],
    below: &P,
) {
    let (diag, rest) = g.split_at(B * B);
    let (in_top, in_below) = rest.split_at(B * (ncols - jb - B));
    let mut acc = [[[0.0; 4]; B]; 2];
    let add = |acc: &mut [Row; B], row: &[f64], y: Row| {
        for k in 0..B {
            let lv = row[k];
            for d in 0..4 {
                acc[k][d] += lv * y[d];
            }
        }
    };
    let ytop = &top[jb + B..ncols];
    let mut pairs = in_top.chunks_exact(2 * B);
    let mut i = 0;
    for pair in &mut pairs {
        prefetch(pair.as_ptr().wrapping_add(AHEAD));
        prefetch(pair.as_ptr().wrapping_sub(AHEAD));
        add(&mut acc[0], &pair[..B], ytop[i]);
        add(&mut acc[1], &pair[B..], ytop[i + 1]);
        i += 2;
    }
    if !pairs.remainder().is_empty() {
        add(&mut acc[0], pairs.remainder(), ytop[i]);
    }
    let mut pairs = in_below.chunks_exact(2 * B);
    let mut p = 0;
    for pair in &mut pairs {
        prefetch(pair.as_ptr().wrapping_add(AHEAD));
        prefetch(pair.as_ptr().wrapping_sub(AHEAD));
        add(&mut acc[0], &pair[..B], below.get(p));
        add(&mut acc[1], &pair[B..], below.get(p + 1));
        p += 2;
    }
    if !pairs.remainder().is_empty() {
        add(&mut acc[0], pairs.remainder(), below.get(p));
    }
    for k in (0..B).rev() {
        let mut v = top[jb + k];
        for d in 0..4 {
            v[d] -= acc[0][k][d] + acc[1][k][d];
        }
        for q in k + 1..B {
            let lv = diag[q * B + k];
            let xq = top[jb + q];
            for d in 0..4 {
                v[d] -= lv * xq[d];
            }
        }
        top[jb + k] = scale(v, diag[k * B + k]);
    }
}

/// Rewrites every supernode's values in place from faer's column-major
/// `nrows × ncols` block into the layout of the triangular-solve kernels: for each
/// group of [`GROUP`] columns `jb..jb+B` in turn, rows `jb..nrows` with the group's `B`
/// entries of each row consecutive (one sequential stream per group). Entries above the
/// diagonal are dropped, diagonal entries are replaced by their reciprocals, and the
/// supernodes are moved together, so `values` shrinks.
/// Returns where each supernode starts (`n_supernodes + 1` offsets).
pub(super) fn repack(values: &mut Vec<f64>, sym: &SymbolicSupernodalCholesky<u32>) -> Vec<usize> {
    let begin = sym.supernode_begin();
    let end = sym.supernode_end();
    let cp_val = sym.col_ptr_for_val();
    let nnz = sym.nnz_per_super();
    let mut starts = Vec::with_capacity(sym.n_supernodes() + 1);
    let mut buf: Vec<f64> = Vec::new();
    let mut o = 0;
    for s in 0..sym.n_supernodes() {
        starts.push(o);
        let ncols = (end[s] - begin[s]) as usize;
        let nrows = ncols + nnz[s] as usize;
        let base = cp_val[s] as usize;
        // Output up to group g ends before the source columns of group g + 1 begin
        // (`o <= base`, and a packed group is no longer than its columns), so only the
        // current group's columns need a copy.
        let mut jb = 0;
        while jb < ncols {
            let bs = (ncols - jb).min(GROUP);
            buf.clear();
            buf.extend_from_slice(&values[base + jb * nrows..base + (jb + bs) * nrows]);
            let out = &mut values[o..o + bs * (nrows - jb)];
            match bs {
                4 => pack_group::<4>(&buf, nrows, jb, out),
                3 => pack_group::<3>(&buf, nrows, jb, out),
                2 => pack_group::<2>(&buf, nrows, jb, out),
                _ => pack_group::<1>(&buf, nrows, jb, out),
            }
            o += bs * (nrows - jb);
            jb += bs;
        }
    }
    starts.push(o);
    values.truncate(o);
    values.shrink_to_fit();
    starts
}

/// One group of [`repack`]: the columns `jb..jb+B` of a supernode, given column-major in
/// `buf` (`B × nrows`), rows `jb..nrows`, into `out` row by row (diagonal entries as
/// reciprocals).
pub(super) fn pack_group<const B: usize>(buf: &[f64], nrows: usize, jb: usize, out: &mut [f64]) {
    let cols: [&[f64]; B] = std::array::from_fn(|k| &buf[k * nrows..(k + 1) * nrows]);
    let (diag, below) = out.split_at_mut(B * B);
    for (q, row) in diag.as_chunks_mut::<B>().0.iter_mut().enumerate() {
        for (k, x) in row.iter_mut().enumerate() {
            let v = cols[k][jb + q];
            *x = if k == q { 1.0 / v } else { v };
        }
    }
    for (p, row) in below.as_chunks_mut::<B>().0.iter_mut().enumerate() {
        let i = jb + B + p;
        for k in 0..B {
            row[k] = cols[k][i];
        }
    }
}
