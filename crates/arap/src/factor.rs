//! The global step's matrix over the free vertices and its sparse Cholesky factorization
//! (faer, supernodal or simplicial as faer picks, AMD fill-reducing ordering).

use std::mem::MaybeUninit;

use faer::dyn_stack::{MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use crate::error::ArapError;
use crate::topology::Csr;

/// A factorized `L_ff` (free × free block of the weighted Laplacian), ready to solve with
/// three right-hand sides at a time without allocating.
pub struct Factor {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    scratch: Vec<MaybeUninit<u8>>,
    nrows: usize,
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
        let mut col_ptr = Vec::with_capacity(nf + 1);
        col_ptr.push(0usize);
        let mut row_idx = Vec::new();
        let mut vals = Vec::new();
        for (f, &v) in free_vertices.iter().enumerate() {
            let range = adj.range(v as usize);
            let diag: f64 = w[range.clone()].iter().sum();
            row_idx.push(f);
            vals.push(diag);
            // Rows are sorted by vertex id, and free rows are numbered in vertex order, so
            // the row indices come out sorted.
            for k in range {
                let fi = free_index[adj.items[k] as usize];
                if fi != u32::MAX && fi as usize > f {
                    row_idx.push(fi as usize);
                    vals.push(-w[k]);
                }
            }
            col_ptr.push(row_idx.len());
        }
        if let Some(bad) = vals.iter().position(|x| !x.is_finite()) {
            return Err(ArapError::FactorizationFailed {
                detail: format!("non-finite matrix entry at position {bad}"),
            });
        }
        let sym = SymbolicSparseColMatRef::new_checked(nf, nf, &col_ptr, None, &row_idx);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(fail)?;
        let mut values = Vec::new();
        values
            .try_reserve_exact(symbolic.len_val())
            .map_err(|e| fail(format!("out of memory: {e}")))?;
        values.resize(symbolic.len_val(), 0.0);
        let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let mut buf = vec![MaybeUninit::<u8>::uninit(); req.unaligned_bytes_required()];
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
        if let Some(bad) = values.iter().position(|x| !x.is_finite()) {
            return Err(ArapError::FactorizationFailed {
                detail: format!("non-finite factor entry at position {bad}"),
            });
        }
        drop(buf);
        let sreq: StackReq = symbolic.solve_in_place_scratch::<f64>(3, Par::Seq);
        let scratch = vec![MaybeUninit::<u8>::uninit(); sreq.unaligned_bytes_required()];
        Ok(Self {
            symbolic,
            values,
            scratch,
            nrows: nf,
        })
    }

    /// Number of stored entries of the Cholesky factor.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// Solves `L_ff X = rhs` in place; `rhs` has shape `nrows × k` (k = 3 here).
    pub fn solve_in_place(&mut self, rhs: MatMut<'_, f64>) {
        if self.nrows == 0 {
            return;
        }
        let llt = LltRef::new(&self.symbolic, &self.values);
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut self.scratch));
    }
}
