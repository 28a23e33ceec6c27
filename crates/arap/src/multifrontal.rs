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
//! The dense steps are [`front::factor_front`]'s: one fixed order of IEEE operations on
//! every target, so the factor's bits are the same natively and on wasm32.

use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;

use crate::front;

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

/// The supernodal elimination tree as child lists: the children of supernode `s` are
/// `children[child_start[s]..child_start[s + 1]]` (the parent of a supernode holds its
/// first pattern row).
fn supernode_children(sym: &SymbolicSupernodalCholesky<u32>) -> (Vec<u32>, Vec<u32>) {
    let ns = sym.n_supernodes();
    let (begin, end) = (sym.supernode_begin(), sym.supernode_end());
    let (cp_row, nnz, row_idx) = (
        sym.col_ptr_for_row_idx(),
        sym.nnz_per_super(),
        sym.row_idx(),
    );
    let pattern = |s: usize| &row_idx[cp_row[s] as usize..][..nnz[s] as usize];
    let n = sym.nrows();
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
    (child_start, children)
}

/// Adds a child's update block `cu` (p_c × p_c column-major over its pattern `cpat`,
/// lower triangle) into its parent: rows and columns in the parent's diagonal block go
/// to its front `ls` (`m` rows, `k` columns), the rest to its own update block `upd`
/// (`local[r]`: row `r`'s position in the parent's front).
fn extend_add(
    cu: &[f64],
    cpat: &[u32],
    local: &[u32],
    k: usize,
    m: usize,
    ls: &mut [f64],
    upd: &mut [f64],
) {
    let p = m - k;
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

    let (child_start, children) = supernode_children(sym);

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
            extend_add(&cu, pattern(c), &local, k, m, ls, &mut upd);
        }
        front::factor_front(ls, &mut upd, k, p).map_err(|e| NotPositiveDefinite {
            index: s0 + e.index,
        })?;
        for &r in pat {
            local[r as usize] = u32::MAX;
        }
        if p > 0 {
            pending[s] = upd;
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
