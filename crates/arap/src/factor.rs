//! The global step's matrix over the free vertices and its sparse Cholesky factorization
//! (faer's symbolic analysis, supernodal or simplicial as faer picks, AMD fill-reducing
//! ordering; the numeric factorization of a supernodal factor in [`crate::multifrontal`],
//! of a simplicial one by faer), and this crate's triangular solves over it (three
//! right-hand sides at once; the packed layout and its kernels are in `packed.rs`).

use std::mem::MaybeUninit;

use faer::dyn_stack::MemStack;
#[cfg(test)]
use faer::dyn_stack::StackReq;
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::linalg::{SupernodalThreshold, SymbolicSupernodalParams};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Par, Side};

mod packed;

use crate::error::ArapError;
use crate::lanes::prefetch;
use crate::multifrontal;
use crate::topology::Csr;
use packed::{AHEAD, GROUP, Packed, Scattered, backward_group, forward_group, repack};

/// Supernode amalgamation: two adjacent supernodes of `n` columns in all are merged while
/// the fraction of explicit zeros this stores stays below the bound of the first entry
/// with `n ≤ entry.0`. Tighter than faer's default (`(4, 1.0), (16, 0.8), (48, 0.1),
/// (∞, 0.05)`): the triangular solves, which run every iteration, stream every stored
/// value, zeros included, so fewer zeros make them faster (−10 % stored values at 200k
/// and 1M vertices), at no cost to the factorization.
const SUPERNODE_RELAX: &[(usize, f64)] = &[(4, 0.25), (16, 0.1), (48, 0.02), (usize::MAX, 0.01)];

/// From this many free vertices on, the factor is always supernodal: this crate's
/// supernodal solves stream packed rows and beat the simplicial ones from about 20k
/// unknowns on (armadillo_43k: 8.8 against 9.9 ms per iteration), where faer would
/// still pick a simplicial factor. Below, faer chooses by its flop ratio.
const SUPERNODAL_FROM: usize = 16_384;

/// One right-hand-side row: x, y, z and a padding lane (kept 0) so that rows are
/// 32-byte vectors.
pub type Row = [f64; 4];

#[inline(always)]
pub(super) fn scale(v: Row, d: f64) -> Row {
    [v[0] * d, v[1] * d, v[2] * d, v[3] * d]
}

/// A factorized `L_ff` (free × free block of the weighted Laplacian), ready to solve with
/// three right-hand sides at a time without allocating.
pub struct Factor {
    symbolic: SymbolicCholesky<u32>,
    /// Factor values: faer's simplicial layout, or for a supernodal factor the packed
    /// layout of [`repack`]; either way with every diagonal entry replaced by its
    /// reciprocal (the solves multiply by it: the same bits as dividing `1` by it there).
    values: Vec<f64>,
    /// Start of each supernode in `values` (supernodal factor only).
    packed_starts: Vec<usize>,
    /// faer's own values (reference solves in tests).
    #[cfg(test)]
    faer_values: Vec<f64>,
    #[cfg(test)]
    scratch: Vec<MaybeUninit<u8>>,
    tmp: Vec<Row>,
    nrows: usize,
}

/// A lower triangle in compressed columns (32-bit indices, rows sorted in each column).
struct LowerMatrix {
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    vals: Vec<f64>,
}

/// The lower triangle of `L_ff`, the Laplacian over the free vertices (`free_index`:
/// each vertex's free row or `u32::MAX`), in compressed columns: column pointers, row
/// indices (sorted, diagonal first) and values. Fails on a non-finite entry or a matrix
/// too large for 32-bit indices.
fn lower_matrix(
    free_vertices: &[u32],
    free_index: &[u32],
    adj: &Csr,
    w: &[f64],
) -> Result<LowerMatrix, ArapError> {
    let nf = free_vertices.len();
    if u32::try_from(nf).is_err() {
        return Err(fail("too many free vertices for 32-bit indices"));
    }
    let mut col_ptr: Vec<u32> = Vec::with_capacity(nf + 1);
    col_ptr.push(0);
    let mut row_idx: Vec<u32> = Vec::new();
    let mut vals = Vec::new();
    for (f, &v) in free_vertices.iter().enumerate() {
        let range = adj.range(v as usize);
        let diag: f64 = w[range.clone()].iter().sum();
        row_idx.push(f as u32);
        vals.push(diag);
        // Rows are sorted by vertex id, and free rows are numbered in vertex order, so
        // the row indices come out sorted.
        for k in range {
            let fi = free_index[adj.items[k] as usize];
            if fi != u32::MAX && fi as usize > f {
                row_idx.push(fi);
                vals.push(-w[k]);
            }
        }
        col_ptr.push(
            u32::try_from(row_idx.len())
                .map_err(|_| fail("too many matrix entries for 32-bit indices"))?,
        );
    }
    if let Some(bad) = vals.iter().position(|x| !x.is_finite()) {
        return Err(ArapError::FactorizationFailed {
            detail: format!("non-finite matrix entry at position {bad}"),
        });
    }
    Ok(LowerMatrix {
        col_ptr,
        row_idx,
        vals,
    })
}

/// The numeric factorization of the lower triangle `lower` over `symbolic`: this
/// crate's multifrontal one for a supernodal factor (which frees `lower` first), faer's
/// for a simplicial one. The values are in faer's layout.
fn numeric_factor(
    symbolic: &SymbolicCholesky<u32>,
    lower: LowerMatrix,
) -> Result<Vec<f64>, ArapError> {
    let LowerMatrix {
        col_ptr,
        row_idx,
        vals,
    } = lower;
    let nf = col_ptr.len() - 1;
    let mut values = zeroed_values(symbolic.len_val())?;
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(ssym) => {
            // The permuted copy replaces the matrix (freed before the factorization).
            let (cp, rows, vs) = match symbolic.perm() {
                Some(p) => {
                    let permuted = permuted_lower(&col_ptr, &row_idx, &vals, p.arrays().1);
                    drop((col_ptr, row_idx, vals));
                    permuted
                }
                None => (col_ptr, row_idx, vals),
            };
            let lower = multifrontal::LowerCsc {
                col_ptr: &cp,
                row_idx: &rows,
                val: &vs,
            };
            multifrontal::factorize(&mut values, &lower, ssym).map_err(|e| {
                ArapError::FactorizationFailed {
                    detail: format!("non-positive pivot in factor column {}", e.index),
                }
            })?;
        }
        SymbolicCholeskyRaw::Simplicial(_) => {
            // faer zeroes the values itself before it adds the matrix in.
            let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
            let mut buf = vec![MaybeUninit::<u8>::uninit(); req.unaligned_bytes_required()];
            let sym = SymbolicSparseColMatRef::new_checked(nf, nf, &col_ptr, None, &row_idx);
            let mat = SparseColMatRef::new(sym, &vals);
            symbolic
                .factorize_numeric_llt(
                    &mut values,
                    mat,
                    Side::Lower,
                    LltRegularization::default(),
                    Par::Seq,
                    MemStack::new(&mut buf),
                    Default::default(),
                )
                .map_err(fail)?;
        }
    }
    Ok(values)
}

/// `L y = b`, then `Lᵀ x = y`, in place over the rows of `x`, with a simplicial factor
/// (faer's layout; `vals` with reciprocal diagonals).
// Inlined as `Supernodes::forward` is: as a call, camelhead_11381 and dino_14k iterated
// 6–11 % slower.
#[inline(always)]
fn simplicial_solve(
    sym: &faer::sparse::linalg::cholesky::simplicial::SymbolicSimplicialCholesky<u32>,
    nrows: usize,
    vals: &[f64],
    x: &mut [Row],
) {
    let l = sym.factor();
    let cp = l.col_ptr();
    let ri = l.row_idx();
    // Forward: L y = b (column j: diagonal first, then rows below).
    for j in 0..nrows {
        let (a, b) = (cp[j] as usize, cp[j + 1] as usize);
        prefetch(vals.as_ptr().wrapping_add(a + AHEAD));
        prefetch(ri.as_ptr().wrapping_add(a + AHEAD).cast());
        let xj = scale(x[j], vals[a]);
        x[j] = xj;
        for (&r, &lv) in ri[a + 1..b].iter().zip(&vals[a + 1..b]) {
            let xr = &mut x[r as usize];
            for d in 0..4 {
                xr[d] -= lv * xj[d];
            }
        }
    }
    // Backward: Lᵀ x = y.
    for j in (0..nrows).rev() {
        let (a, b) = (cp[j] as usize, cp[j + 1] as usize);
        prefetch(vals.as_ptr().wrapping_add(a).wrapping_sub(AHEAD));
        prefetch(ri.as_ptr().wrapping_add(a).wrapping_sub(AHEAD).cast());
        let mut acc = x[j];
        for (&r, &lv) in ri[a + 1..b].iter().zip(&vals[a + 1..b]) {
            let xr = x[r as usize];
            for d in 0..4 {
                acc[d] -= lv * xr[d];
            }
        }
        x[j] = scale(acc, vals[a]);
    }
}

/// A supernodal factor in the packed layout of [`repack`]: faer's symbolic structure's
/// arrays, the values, and the start of each supernode in them.
struct Supernodes<'a> {
    begin: &'a [u32],
    end: &'a [u32],
    cp_row: &'a [u32],
    nnz: &'a [u32],
    row_idx: &'a [u32],
    vals: &'a [f64],
    starts: &'a [usize],
}

impl<'a> Supernodes<'a> {
    fn new(
        sym: &'a faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky<u32>,
        vals: &'a [f64],
        starts: &'a [usize],
    ) -> Self {
        Self {
            begin: sym.supernode_begin(),
            end: sym.supernode_end(),
            cp_row: sym.col_ptr_for_row_idx(),
            nnz: sym.nnz_per_super(),
            row_idx: sym.row_idx(),
            vals,
            starts,
        }
    }

    /// The number of supernodes.
    fn len(&self) -> usize {
        self.begin.len()
    }

    /// Supernode `s`: its first column, its number of columns, the rows below its
    /// diagonal block, and its packed values.
    #[inline(always)]
    fn block(&self, s: usize) -> (usize, usize, &'a [u32], &'a [f64]) {
        let start = self.begin[s] as usize;
        let ncols = self.end[s] as usize - start;
        let r0 = self.cp_row[s] as usize;
        let pattern = &self.row_idx[r0..r0 + self.nnz[s] as usize];
        let vals = &self.vals[self.starts[s]..self.starts[s + 1]];
        (start, ncols, pattern, vals)
    }

    /// Forward substitution `L y = b` in place (`tmp`: at least as many rows as the
    /// largest supernode's pattern).
    // Inlined into `solve_rows`: as separate functions the solves made an iteration 7–9 %
    // slower on armadillo_43k, nefertiti_50k and igea_134k.
    #[inline(always)]
    fn forward(&self, x: &mut [Row], tmp: &mut [Row]) {
        let ns = self.len();
        for s in 0..ns {
            let (start, ncols, pattern, l) = self.block(s);
            let nrows = ncols + pattern.len();
            let (top, after) = x[start..].split_at_mut(ncols);
            if ncols <= GROUP {
                // One group: update the pattern rows of x directly.
                let mut below = Scattered {
                    pattern,
                    x: after,
                    base: start + ncols,
                };
                match ncols {
                    4 => forward_group::<4, _>(l, ncols, 0, top, &mut below),
                    3 => forward_group::<3, _>(l, ncols, 0, top, &mut below),
                    2 => forward_group::<2, _>(l, ncols, 0, top, &mut below),
                    _ => forward_group::<1, _>(l, ncols, 0, top, &mut below),
                }
                continue;
            }
            let mut below = Packed(&mut tmp[..pattern.len()]);
            below.0.iter_mut().for_each(|t| *t = [0.0; 4]);
            let mut jb = 0;
            let mut off = 0;
            while jb < ncols {
                let bs = (ncols - jb).min(GROUP);
                let len = bs * (nrows - jb);
                let g = &l[off..off + len];
                match bs {
                    4 => forward_group::<4, _>(g, ncols, jb, top, &mut below),
                    3 => forward_group::<3, _>(g, ncols, jb, top, &mut below),
                    2 => forward_group::<2, _>(g, ncols, jb, top, &mut below),
                    _ => forward_group::<1, _>(g, ncols, jb, top, &mut below),
                }
                off += len;
                jb += bs;
            }
            let base = start + ncols;
            for (&r, t) in pattern.iter().zip(below.0.iter()) {
                let xr = &mut after[r as usize - base];
                for d in 0..4 {
                    xr[d] -= t[d];
                }
            }
        }
    }

    /// Backward substitution `Lᵀ x = y` in place (`tmp` as for [`Supernodes::forward`]).
    #[inline(always)]
    fn backward(&self, x: &mut [Row], tmp: &mut [Row]) {
        let ns = self.len();
        for s in (0..ns).rev() {
            let (start, ncols, pattern, l) = self.block(s);
            let nrows = ncols + pattern.len();
            let (top, after) = x[start..].split_at_mut(ncols);
            let base = start + ncols;
            if ncols <= GROUP {
                let below = Scattered {
                    pattern,
                    x: after,
                    base,
                };
                match ncols {
                    4 => backward_group::<4, _>(l, ncols, 0, top, &below),
                    3 => backward_group::<3, _>(l, ncols, 0, top, &below),
                    2 => backward_group::<2, _>(l, ncols, 0, top, &below),
                    _ => backward_group::<1, _>(l, ncols, 0, top, &below),
                }
                continue;
            }
            let below = Packed(&mut tmp[..pattern.len()]);
            for (&r, t) in pattern.iter().zip(below.0.iter_mut()) {
                *t = after[r as usize - base];
            }
            let ng = ncols.div_ceil(GROUP);
            for gi in (0..ng).rev() {
                let jb = gi * GROUP;
                let bs = (ncols - jb).min(GROUP);
                // The groups before `gi` are full: Σ_{q<gi} GROUP·(nrows − GROUP·q).
                let off = GROUP * gi * nrows - GROUP * GROUP * gi * gi.saturating_sub(1) / 2;
                let g = &l[off..off + bs * (nrows - jb)];
                match bs {
                    4 => backward_group::<4, _>(g, ncols, jb, top, &below),
                    3 => backward_group::<3, _>(g, ncols, jb, top, &below),
                    2 => backward_group::<2, _>(g, ncols, jb, top, &below),
                    _ => backward_group::<1, _>(g, ncols, jb, top, &below),
                }
            }
        }
    }
}

impl std::fmt::Debug for Factor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Factor")
            .field("nrows", &self.nrows)
            .field("nnz", &self.values.len())
            .finish()
    }
}

fn fail(e: impl std::fmt::Debug) -> ArapError {
    ArapError::FactorizationFailed {
        detail: format!("{e:?}"),
    }
}

impl Factor {
    /// Builds the lower triangle of `L_ff` and factorizes it.
    ///
    /// `free_index[v]` is the row of free vertex v (`u32::MAX` for constrained ones) and
    /// `free_vertices[f]` its inverse; `adj`/`w` give the symmetric weights `w_ij`.
    /// `L_ii = Σ_j w_ij` over all neighbours, `L_ij = −w_ij`.
    pub fn new(
        free_vertices: &[u32],
        free_index: &[u32],
        adj: &Csr,
        w: &[f64],
    ) -> Result<Self, ArapError> {
        let nf = free_vertices.len();
        let lower = lower_matrix(free_vertices, free_index, adj, w)?;
        let sym =
            SymbolicSparseColMatRef::new_checked(nf, nf, &lower.col_ptr, None, &lower.row_idx);
        let symbolic = analyse(
            sym,
            if nf >= SUPERNODAL_FROM {
                SupernodalThreshold::FORCE_SUPERNODAL
            } else {
                SupernodalThreshold::AUTO
            },
        )
        .map_err(fail)?;
        let mut values = numeric_factor(&symbolic, lower)?;
        if let Some(bad) = values.iter().position(|x| !x.is_finite()) {
            return Err(ArapError::FactorizationFailed {
                detail: format!("non-finite factor entry at position {bad}"),
            });
        }
        #[cfg(test)]
        let faer_values = values.clone();
        let packed_starts = match symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(sym) => repack(&mut values, sym),
            SymbolicCholeskyRaw::Simplicial(sym) => {
                // The solves only divide by the diagonal (first in each column).
                let cp = sym.factor().col_ptr();
                for j in 0..nf {
                    let d = &mut values[cp[j] as usize];
                    *d = 1.0 / *d;
                }
                Vec::new()
            }
        };
        #[cfg(test)]
        let scratch = {
            let sreq: StackReq = symbolic.solve_in_place_scratch::<f64>(3, Par::Seq);
            vec![MaybeUninit::<u8>::uninit(); sreq.unaligned_bytes_required()]
        };
        let max_pattern = match symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(sym) => {
                sym.nnz_per_super().iter().map(|&k| k as usize).max()
            }
            SymbolicCholeskyRaw::Simplicial(_) => None,
        };
        Ok(Self {
            symbolic,
            values,
            packed_starts,
            #[cfg(test)]
            faer_values,
            #[cfg(test)]
            scratch,
            tmp: vec![[0.0; 4]; max_pattern.unwrap_or(0)],
            nrows: nf,
        })
    }

    /// Number of stored entries of the Cholesky factor.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// The fill-reducing permutation: `perm[p]` is the free row stored at factor row `p`
    /// (identity when faer chose none).
    pub fn permutation(&self) -> Vec<usize> {
        match self.symbolic.perm() {
            Some(p) => p.arrays().0.iter().map(|&i| i as usize).collect(),
            None => (0..self.nrows).collect(),
        }
    }

    /// Solves `L_ff x = b` for three right-hand sides at once, in place, with `x` given
    /// in factor order (row `p` is free row `permutation()[p]`), shape `nrows × 3`.
    /// Reads the factor once per triangular pass (rows interleaved). A supernodal factor
    /// is read in the packed layout of [`repack`], one sequential stream per group of
    /// columns with software prefetches ahead of it; supernodes of at most [`GROUP`]
    /// columns update their pattern rows of `x` directly.
    /// Uses AVX2 (one 4-lane operation per row update) when the CPU has it; no FMA, so
    /// the results are bitwise those of the portable path.
    pub fn solve3_permuted(&mut self, x: &mut [Row]) {
        if self.nrows == 0 || x.len() != self.nrows {
            return;
        }
        #[cfg(target_arch = "x86_64")]
        {
            if crate::lanes::use_avx2() {
                // SAFETY: the CPU supports AVX2, checked just above.
                unsafe { self.solve_avx2(x) };
                return;
            }
        }
        #[cfg(target_arch = "wasm32")]
        self.solve_simd128(x);
        #[cfg(not(target_arch = "wasm32"))]
        self.solve_rows(x);
    }

    /// wasm SIMD128 build of the solves (an engine without SIMD rejects the module at
    /// load time, so this only runs where it exists).
    #[cfg(target_arch = "wasm32")]
    #[target_feature(enable = "simd128")]
    fn solve_simd128(&mut self, x: &mut [Row]) {
        self.solve_rows(x);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn solve_avx2(&mut self, x: &mut [Row]) {
        self.solve_rows(x);
    }

    #[inline(always)]
    fn solve_rows(&mut self, x: &mut [Row]) {
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(sym) => {
                simplicial_solve(sym, self.nrows, &self.values, x)
            }
            SymbolicCholeskyRaw::Supernodal(sym) => {
                let nodes = Supernodes::new(sym, &self.values, &self.packed_starts);
                nodes.forward(x, &mut self.tmp);
                nodes.backward(x, &mut self.tmp);
            }
        }
    }

    /// Solves `L_ff X = rhs` in place with faer's own solver; `rhs` has shape
    /// `nrows × k` (reference path for tests).
    #[cfg(test)]
    pub fn solve_in_place(&mut self, rhs: faer::MatMut<'_, f64>) {
        use faer::Conj;
        use faer::sparse::linalg::cholesky::LltRef;
        if self.nrows == 0 {
            return;
        }
        let llt = LltRef::new(&self.symbolic, &self.faer_values);
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut self.scratch));
    }
}

/// `len` zeros, or an out-of-memory error instead of an abort. Freshly mapped zero pages
/// (`alloc_zeroed`) rather than a fill: the numeric factorization writes every entry, so
/// the pages are first touched there, once.
fn zeroed_values(len: usize) -> Result<Vec<f64>, ArapError> {
    if len == 0 {
        return Ok(Vec::new());
    }
    let layout = std::alloc::Layout::array::<f64>(len)
        .map_err(|_| fail(format!("out of memory: {len} factor values")))?;
    // SAFETY: `layout` has a non-zero size (len > 0).
    let ptr = unsafe { std::alloc::alloc_zeroed(layout) }.cast::<f64>();
    if ptr.is_null() {
        return Err(fail(format!("out of memory: {len} factor values")));
    }
    // SAFETY: `ptr` was allocated by the global allocator with the layout of `len` f64s,
    // all zero bits (a valid f64 0.0), so it is a vector of length and capacity `len`.
    Ok(unsafe { Vec::from_raw_parts(ptr, len, len) })
}

/// faer's symbolic analysis of the lower triangle `sym`: AMD ordering, this crate's
/// supernode amalgamation, supernodal or simplicial by `supernodal`.
fn analyse(
    sym: SymbolicSparseColMatRef<'_, u32>,
    supernodal: SupernodalThreshold,
) -> Result<SymbolicCholesky<u32>, faer::sparse::FaerError> {
    factorize_symbolic_cholesky(
        sym,
        Side::Lower,
        SymmetricOrdering::Amd,
        CholeskySymbolicParams {
            supernodal_params: SymbolicSupernodalParams {
                relax: Some(SUPERNODE_RELAX),
            },
            supernodal_flop_ratio_threshold: supernodal,
            ..Default::default()
        },
    )
}

/// The lower triangle `col_ptr`/`row_idx`/`val` (column j: rows i ≥ j) symmetrically
/// permuted: entry (i, j) moves to `(inv[i], inv[j])`, stored in the lower triangle
/// (rows within a column unsorted).
fn permuted_lower(
    col_ptr: &[u32],
    row_idx: &[u32],
    val: &[f64],
    inv: &[u32],
) -> (Vec<u32>, Vec<u32>, Vec<f64>) {
    let n = col_ptr.len() - 1;
    let at = |i: u32, j: usize| {
        let (pi, pj) = (inv[i as usize], inv[j]);
        if pi >= pj { (pi, pj) } else { (pj, pi) }
    };
    let mut start = vec![0u32; n + 1];
    for j in 0..n {
        for &i in &row_idx[col_ptr[j] as usize..col_ptr[j + 1] as usize] {
            start[at(i, j).1 as usize + 1] += 1;
        }
    }
    for j in 0..n {
        start[j + 1] += start[j];
    }
    let mut fill = start.clone();
    let mut rows = vec![0u32; row_idx.len()];
    let mut vals = vec![0.0; row_idx.len()];
    for j in 0..n {
        let r = col_ptr[j] as usize..col_ptr[j + 1] as usize;
        for (&i, &v) in row_idx[r.clone()].iter().zip(&val[r]) {
            let (pi, pj) = at(i, j);
            let slot = &mut fill[pj as usize];
            rows[*slot as usize] = pi;
            vals[*slot as usize] = v;
            *slot += 1;
        }
    }
    (start, rows, vals)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Grid Laplacian with the first row of vertices constrained.
    fn grid(nx: usize) -> (Vec<u32>, Vec<u32>, Csr, Vec<f64>) {
        let n = nx * nx;
        let mut offsets = vec![0usize];
        let mut items = Vec::new();
        let mut w = Vec::new();
        for v in 0..n {
            let (i, j) = (v % nx, v / nx);
            let mut row = Vec::new();
            if j > 0 {
                row.push(v - nx);
            }
            if i > 0 {
                row.push(v - 1);
            }
            if i + 1 < nx {
                row.push(v + 1);
            }
            if j + 1 < nx {
                row.push(v + nx);
            }
            for u in row {
                items.push(u as u32);
                w.push(1.0 + ((u * 7 + v * 3) % 5) as f64 * 0.1);
            }
            offsets.push(items.len());
        }
        // Symmetrise the weights.
        let adj = Csr { offsets, items };
        let mut ws = w.clone();
        for v in 0..n {
            for k in adj.range(v) {
                let u = adj.items[k] as usize;
                let back = adj
                    .range(u)
                    .find(|&q| adj.items[q] as usize == v)
                    .unwrap_or(k);
                ws[k] = 0.5 * (w[k] + w[back]);
            }
        }
        let free: Vec<u32> = (nx as u32..n as u32).collect();
        let mut index = vec![u32::MAX; n];
        for (f, &v) in free.iter().enumerate() {
            index[v as usize] = f as u32;
        }
        (free, index, adj, ws)
    }

    #[test]
    fn three_column_solve_matches_faer() {
        // Small grids get a simplicial factor, large ones a supernodal one.
        let mut kinds = Vec::new();
        for nx in [6, 40, 160] {
            let (free, index, adj, w) = grid(nx);
            let mut f = Factor::new(&free, &index, &adj, &w).expect("factor");
            kinds.push(matches!(
                f.symbolic.raw(),
                SymbolicCholeskyRaw::Supernodal(_)
            ));
            let nf = free.len();
            let rhs: Vec<Row> = (0..nf)
                .map(|i| {
                    [
                        (i % 7) as f64 - 3.0,
                        (i % 3) as f64,
                        1.0 / (1.0 + i as f64),
                        0.0,
                    ]
                })
                .collect();
            let mut reference = faer::Mat::<f64>::zeros(nf, 3);
            for i in 0..nf {
                for d in 0..3 {
                    reference[(i, d)] = rhs[i][d];
                }
            }
            f.solve_in_place(reference.as_mut());
            let perm = f.permutation();
            let mut x: Vec<Row> = perm.iter().map(|&r| rhs[r]).collect();
            f.solve3_permuted(&mut x);
            let mut worst = 0.0f64;
            for (p, &r) in perm.iter().enumerate() {
                for d in 0..3 {
                    worst = worst.max((x[p][d] - reference[(r, d)]).abs());
                }
            }
            assert!(worst < 1e-10, "nx {nx}: {worst}");
        }
        assert!(kinds.contains(&true) && kinds.contains(&false), "{kinds:?}");
    }

    /// The lower triangle (column j: rows ≥ j) of `shift·I + L` for the Laplacian `L` of
    /// the nx × ny × nz lattice with weights varying along the edges.
    fn lattice(nx: usize, ny: usize, nz: usize, shift: f64) -> (Vec<u32>, Vec<u32>, Vec<f64>) {
        let n = nx * ny * nz;
        let id = |x: usize, y: usize, z: usize| x + nx * (y + ny * z);
        let mut cols: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
        let mut diag = vec![shift; n];
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let v = id(x, y, z);
                    let mut up = Vec::new();
                    if x + 1 < nx {
                        up.push(id(x + 1, y, z));
                    }
                    if y + 1 < ny {
                        up.push(id(x, y + 1, z));
                    }
                    if z + 1 < nz {
                        up.push(id(x, y, z + 1));
                    }
                    for u in up {
                        let w = 1.0 + ((u * 7 + v * 3) % 5) as f64 * 0.1;
                        diag[v] += w;
                        diag[u] += w;
                        cols[v].push((u as u32, -w));
                    }
                }
            }
        }
        let (mut col_ptr, mut rows, mut vals) = (vec![0u32], Vec::new(), Vec::new());
        for (v, col) in cols.iter().enumerate() {
            rows.push(v as u32);
            vals.push(diag[v]);
            for &(u, w) in col {
                rows.push(u);
                vals.push(w);
            }
            col_ptr.push(rows.len() as u32);
        }
        (col_ptr, rows, vals)
    }

    /// faer's supernodal symbolic analysis (AMD) of a lower triangle, and its numeric
    /// factor by faer's own left-looking code and by `multifrontal` (or its error).
    #[allow(clippy::type_complexity)]
    fn both_factors(
        col_ptr: &[u32],
        rows: &[u32],
        vals: &[f64],
    ) -> (
        SymbolicCholesky<u32>,
        Vec<f64>,
        Result<Vec<f64>, multifrontal::NotPositiveDefinite>,
    ) {
        let n = col_ptr.len() - 1;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, rows);
        let symbolic = analyse(sym, SupernodalThreshold::FORCE_SUPERNODAL).expect("symbolic");
        let mut reference = vec![0.0; symbolic.len_val()];
        let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let mut buf = vec![MaybeUninit::<u8>::uninit(); req.unaligned_bytes_required()];
        let faer_ok = symbolic
            .factorize_numeric_llt(
                &mut reference,
                SparseColMatRef::new(sym, vals),
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .is_ok();
        let SymbolicCholeskyRaw::Supernodal(ssym) = symbolic.raw() else {
            panic!("forced supernodal");
        };
        let inv = symbolic.perm().expect("AMD gives a permutation").arrays().1;
        let a = permuted_lower(col_ptr, rows, vals, inv);
        let lower = multifrontal::LowerCsc {
            col_ptr: &a.0,
            row_idx: &a.1,
            val: &a.2,
        };
        let mut ours = vec![f64::NAN; symbolic.len_val()];
        let ours = multifrontal::factorize(&mut ours, &lower, ssym).map(|()| ours);
        assert_eq!(
            faer_ok,
            ours.is_ok(),
            "faer and multifrontal disagree on success"
        );
        (symbolic, reference, ours)
    }

    /// The multifrontal factor is faer's left-looking one to rounding, on a 2D grid (many
    /// small supernodes: the plain loops) and a 3D lattice (large separators: the tiled
    /// fronts), every stored value written.
    #[test]
    fn multifrontal_factor_is_faers_factor() {
        for (nx, ny, nz) in [(90, 70, 1), (13, 12, 11)] {
            let (col_ptr, rows, vals) = lattice(nx, ny, nz, 1e-3);
            let (symbolic, reference, ours) = both_factors(&col_ptr, &rows, &vals);
            let ours = ours.expect("positive definite");
            let SymbolicCholeskyRaw::Supernodal(ssym) = symbolic.raw() else {
                unreachable!()
            };
            let widest = (0..ssym.n_supernodes())
                .map(|s| ssym.supernode_end()[s] - ssym.supernode_begin()[s])
                .max()
                .unwrap_or(0);
            assert!(
                ours.iter().all(|x| x.is_finite()),
                "every stored value written"
            );
            // Entries on and below the diagonal (the diagonal blocks' upper triangles are
            // not part of the factor).
            let (reference, ours) = (
                multifrontal::lower_entries(&reference, ssym),
                multifrontal::lower_entries(&ours, ssym),
            );
            let scale = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let worst = reference
                .iter()
                .zip(&ours)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                worst <= 1e-12 * scale,
                "{nx}x{ny}x{nz}: values differ by {worst} (largest {scale}, widest supernode {widest})"
            );
            if nz > 1 {
                assert!(widest > 8, "the dense-kernel path is exercised ({widest})");
            }
        }
    }

    /// A matrix that is not positive definite (a vertex whose row is all zeros) is an
    /// error at that vertex's factor column, not a NaN factor.
    #[test]
    fn multifrontal_reports_the_failing_pivot() {
        let (col_ptr, rows, mut vals) = lattice(30, 30, 1, 0.0);
        // Vertex 0 is a corner: its column holds its diagonal and two edges; remove them
        // from every column (its diagonal and the edges' ends) so its row is zero.
        let ends: Vec<u32> = rows[col_ptr[0] as usize + 1..col_ptr[1] as usize].to_vec();
        for k in col_ptr[0] as usize..col_ptr[1] as usize {
            let u = rows[k] as usize;
            if u != 0 {
                let d = col_ptr[u] as usize;
                vals[d] += vals[k];
            }
            vals[k] = 0.0;
        }
        assert_eq!(ends.len(), 2);
        // Shift the rest so that it stays positive definite.
        for j in 1..col_ptr.len() - 1 {
            vals[col_ptr[j] as usize] += 1e-3;
        }
        let (symbolic, _, ours) = both_factors(&col_ptr, &rows, &vals);
        let err = ours.expect_err("a zero pivot");
        let inv = symbolic
            .perm()
            .map(|p| p.arrays().1[0] as usize)
            .unwrap_or(0);
        assert_eq!(err.index, inv, "the pivot of vertex 0");
    }
}
