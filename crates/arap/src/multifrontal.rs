//! The numeric supernodal Cholesky factorization, multifrontal, into faer's supernodal
//! layout (faer computes the symbolic analysis).
//!
//! faer's own numeric factorization is left-looking: every supernode gathers one update
//! from each descendant that touches it, a small scattered matrix product per pair. On
//! mesh Laplacians most supernodes have a few columns, so those calls, not the
//! arithmetic, take most of its time. Here every supernode s instead:
//! 1. assembles its columns (`m × k`, `m = k + p` with p pattern rows, straight into its
//!    place in the values) and an update block (`p × p`) from its entries of the matrix
//!    and the update blocks of its children (extend-add);
//! 2. factorizes its diagonal block (`L₁₁ L₁₁ᵀ`), solves its pattern rows
//!    (`L₂₁ = A₂₁ L₁₁⁻ᵀ`) and subtracts `L₂₁ L₂₁ᵀ` from its update block, which waits for
//!    its parent.
//!
//! Small supernodes use plain loops; large ones faer's dense kernels.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::linalg::matmul::triangular::BlockStructure;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;
use faer::{Accum, MatMut, Par};

/// Supernodes with at most this many columns and pattern rows use the plain loops.
const SMALL_COLS: usize = 8;
const SMALL_ROWS: usize = 48;

/// The lower triangle of a symmetric matrix in factor order, column by column: column j
/// holds `(i, a_ij)` with `i ≥ j`, in any order.
pub struct LowerCsc<'a> {
    /// Column starts, length n + 1.
    pub col_ptr: &'a [u32],
    /// Row of each entry.
    pub row_idx: &'a [u32],
    /// Value of each entry.
    pub val: &'a [f64],
}

/// A non-positive (or NaN) pivot in factor column `index`: the matrix is not positive
/// definite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotPositiveDefinite {
    /// Factor column of the pivot.
    pub index: usize,
}

/// Computes the factor `L` of `a` into `values` (length `sym.len_val()`, every entry
/// written), laid out as faer's supernodal values: supernode s at
/// `col_ptr_for_val[s]`, `m × k` column-major (its k columns, rows: its own k then its
/// pattern's).
pub fn factorize(
    values: &mut [f64],
    a: &LowerCsc<'_>,
    sym: &SymbolicSupernodalCholesky<u32>,
) -> Result<(), NotPositiveDefinite> {
    let ns = sym.n_supernodes();
    let n = sym.nrows();
    let begin = sym.supernode_begin();
    let end = sym.supernode_end();
    let cp_row = sym.col_ptr_for_row_idx();
    let cp_val = sym.col_ptr_for_val();
    let row_idx = sym.row_idx();
    let nnz = sym.nnz_per_super();
    // The rows below supernode s's diagonal block, increasing; a parent always comes after
    // its children (it holds a later column), so the loop below meets children first.
    let pattern = |s: usize| &row_idx[cp_row[s] as usize..][..nnz[s] as usize];

    // The supernodal elimination tree: the parent of s holds its first pattern row.
    let mut super_of = vec![0u32; n];
    for s in 0..ns {
        super_of[begin[s] as usize..end[s] as usize].fill(s as u32);
    }
    let mut child_count = vec![0u32; ns + 1];
    for s in 0..ns {
        if let Some(&r) = pattern(s).first() {
            child_count[super_of[r as usize] as usize + 1] += 1;
        }
    }
    for s in 0..ns {
        child_count[s + 1] += child_count[s];
    }
    let child_start = child_count;
    let mut children = vec![0u32; child_start[ns] as usize];
    let mut fill = child_start.clone();
    for s in 0..ns {
        if let Some(&r) = pattern(s).first() {
            let p = super_of[r as usize] as usize;
            children[fill[p] as usize] = s as u32;
            fill[p] += 1;
        }
    }
    drop(fill);
    drop(super_of);

    let max_cols = (0..ns)
        .map(|s| (end[s] - begin[s]) as usize)
        .max()
        .unwrap_or(0);
    let mut scratch = MemBuffer::new(cholesky_in_place_scratch::<f64>(
        max_cols,
        Par::Seq,
        Default::default(),
    ));
    // Update blocks waiting for their parent, p × p column-major (lower triangle used).
    let mut pending: Vec<Vec<f64>> = vec![Vec::new(); ns];
    let mut local = vec![u32::MAX; n];
    for s in 0..ns {
        let (s0, s1) = (begin[s] as usize, end[s] as usize);
        let k = s1 - s0;
        let pat = pattern(s);
        let p = pat.len();
        let m = k + p;
        for (i, &r) in pat.iter().enumerate() {
            local[r as usize] = (k + i) as u32;
        }
        for (j, l) in local[s0..s1].iter_mut().enumerate() {
            *l = j as u32;
        }
        let ls = &mut values[cp_val[s] as usize..cp_val[s + 1] as usize];
        debug_assert_eq!(ls.len(), m * k);
        ls.fill(0.0);
        let mut upd = vec![0.0; p * p];
        // The matrix's entries of columns s0..s1.
        for j in s0..s1 {
            let lj = j - s0;
            let r = a.col_ptr[j] as usize..a.col_ptr[j + 1] as usize;
            for (&i, &v) in a.row_idx[r.clone()].iter().zip(&a.val[r]) {
                let li = local[i as usize] as usize;
                ls[lj * m + li] += v;
            }
        }
        // The children's update blocks.
        for &c in &children[child_start[s] as usize..child_start[s + 1] as usize] {
            let c = c as usize;
            let cu = std::mem::take(&mut pending[c]);
            let cpat = pattern(c);
            let pc = cpat.len();
            for (b, &gb) in cpat.iter().enumerate() {
                let lb = local[gb as usize] as usize;
                let col = &cu[b * pc..(b + 1) * pc];
                if lb < k {
                    let dst = &mut ls[lb * m..(lb + 1) * m];
                    for (&ga, &v) in cpat[b..].iter().zip(&col[b..]) {
                        dst[local[ga as usize] as usize] += v;
                    }
                } else {
                    let ub = lb - k;
                    let dst = &mut upd[ub * p..(ub + 1) * p];
                    for (&ga, &v) in cpat[b..].iter().zip(&col[b..]) {
                        dst[local[ga as usize] as usize - k] += v;
                    }
                }
            }
        }
        if k <= SMALL_COLS && p <= SMALL_ROWS {
            small_front(ls, &mut upd, k, p, s0)?;
        } else {
            let mut lmat = MatMut::from_column_major_slice_mut(ls, m, k);
            let (mut top, mut bot) = lmat.rb_mut().split_at_row_mut(k);
            cholesky_in_place(
                top.rb_mut(),
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut scratch),
                Default::default(),
            )
            .map_err(|e| match e {
                faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
                    NotPositiveDefinite { index: s0 + index }
                }
            })?;
            solve_lower_triangular_in_place(top.rb(), bot.rb_mut().transpose_mut(), Par::Seq);
            if p > 0 {
                let bot = bot.rb();
                let u = MatMut::from_column_major_slice_mut(&mut upd, p, p);
                faer::linalg::matmul::triangular::matmul(
                    u,
                    BlockStructure::TriangularLower,
                    Accum::Add,
                    bot,
                    BlockStructure::Rectangular,
                    bot.transpose(),
                    BlockStructure::Rectangular,
                    -1.0,
                    Par::Seq,
                );
            }
        }
        for &r in pat {
            local[r as usize] = u32::MAX;
        }
        if p > 0 {
            pending[s] = upd;
        }
    }
    Ok(())
}

/// [`factorize`]'s dense steps for one small supernode: `ls` (`m × k`, column-major,
/// `m = k + p`) becomes its factor columns and `upd` (`p × p`) gets `−L₂₁ L₂₁ᵀ` (lower
/// triangle). `s0` is its first column (for the error).
fn small_front(
    ls: &mut [f64],
    upd: &mut [f64],
    k: usize,
    p: usize,
    s0: usize,
) -> Result<(), NotPositiveDefinite> {
    let m = k + p;
    // Left-looking Cholesky of the columns, pattern rows included.
    for j in 0..k {
        for c in 0..j {
            let ljc = ls[c * m + j];
            if ljc != 0.0 {
                for i in j..m {
                    ls[j * m + i] -= ls[c * m + i] * ljc;
                }
            }
        }
        let d = ls[j * m + j];
        // Not `d <= 0.0`: a NaN pivot fails too.
        if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(NotPositiveDefinite { index: s0 + j });
        }
        let d = d.sqrt();
        ls[j * m + j] = d;
        let inv = 1.0 / d;
        for i in j + 1..m {
            ls[j * m + i] *= inv;
        }
    }
    // upd −= L₂₁ L₂₁ᵀ (lower triangle).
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

/// The entries of the factor in `values` (faer's supernodal layout) on and below the
/// diagonal, in layout order (tests: the diagonal blocks' upper triangles are not part of
/// the factor).
#[cfg(test)]
pub fn lower_entries(values: &[f64], sym: &SymbolicSupernodalCholesky<u32>) -> Vec<f64> {
    let mut out = Vec::new();
    for s in 0..sym.n_supernodes() {
        let k = (sym.supernode_end()[s] - sym.supernode_begin()[s]) as usize;
        let m = k + sym.nnz_per_super()[s] as usize;
        let base = sym.col_ptr_for_val()[s] as usize;
        for j in 0..k {
            out.extend_from_slice(&values[base + j * m + j..base + (j + 1) * m]);
        }
    }
    out
}
