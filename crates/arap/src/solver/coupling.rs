//! The coupling of the free rows to the constrained vertices: the global step solves
//! `L_ff x_f = b_f(R) + Σ_c w_fc x_c` over the free vertices, and the second term
//! changes only when the targets move. It is kept per free row, recomputed once per
//! move of the targets instead of once per iteration.

use crate::constraints::VertexRole;
use crate::topology::Csr;

/// The constrained neighbours of each free row (factor order), their weights, and
/// `Σ_c w_fc x_c` per row for the targets last written.
pub(super) struct Coupling {
    /// Row `p` (a factor row): the constrained neighbours of its vertex (internal
    /// numbering).
    neighbours: Csr,
    /// Matrix weight `w_fc` per slot of `neighbours`.
    w: Vec<f64>,
    /// `Σ_c w_fc x_c` per free row, factor order (model units × weight units).
    rhs: Vec<[f64; 3]>,
}

impl Coupling {
    /// The coupling of the free rows (`fac_vertex[p]`: the vertex of factor row `p`,
    /// internal numbering) through the matrix weights `w` per slot of `adj`. The
    /// right-hand side part starts at zero: [`Coupling::update`] computes it.
    pub(super) fn new(fac_vertex: &[u32], adj: &Csr, w: &[f64], roles: &[VertexRole]) -> Self {
        let mut neighbours = Csr {
            offsets: vec![0],
            items: Vec::new(),
        };
        let mut coupling_w = Vec::new();
        for &v in fac_vertex {
            for k in adj.range(v as usize) {
                let j = adj.items[k];
                if !roles[j as usize].is_free() {
                    neighbours.items.push(j);
                    coupling_w.push(w[k]);
                }
            }
            neighbours.offsets.push(neighbours.items.len());
        }
        Self {
            neighbours,
            w: coupling_w,
            rhs: vec![[0.0; 3]; fac_vertex.len()],
        }
    }

    /// Recomputes the right-hand side part from the constrained vertices' positions in
    /// `cur_pos` (n × 3, internal numbering).
    pub(super) fn update(&mut self, cur_pos: &[[f64; 3]]) {
        for (p, out) in self.rhs.iter_mut().enumerate() {
            let mut acc = [0.0; 3];
            for k in self.neighbours.range(p) {
                let c = cur_pos[self.neighbours.items[k] as usize];
                let wk = self.w[k];
                for d in 0..3 {
                    acc[d] += wk * c[d];
                }
            }
            *out = acc;
        }
    }

    /// `Σ_c w_fc x_c` per free row, factor order, as of the last [`Coupling::update`].
    pub(super) fn rhs(&self) -> &[[f64; 3]] {
        &self.rhs
    }
}
