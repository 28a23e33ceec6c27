//! The relative RMS edge-length error of a shape against the rest shape, summed by the
//! local pass as it reads the neighbours.

use crate::topology::Csr;

/// Rest lengths for the relative RMS edge-length error `√(mean(((l − l′)/l)²))`, laid
/// out along the adjacency so that the local pass, which already reads every
/// neighbour's position, adds it up on the way: each undirected edge `i < j` belongs to
/// the row of `i`, where it is one of the entries `j > i`, the end of the sorted row.
#[derive(Clone, Debug, Default)]
pub struct EdgeLengths {
    /// Per vertex i, the start of its edges `i < j` in `inv_len`; length n + 1.
    pub start: Vec<usize>,
    /// `1 / l` per undirected edge (0 for a zero-length edge), in row order.
    pub inv_len: Vec<f64>,
    /// Number of edges with non-zero rest length.
    pub nonzero: usize,
}

impl EdgeLengths {
    /// The rest lengths of the edges of `adj` (rows sorted, n rows) at `rest_pos`.
    pub fn new(rest_pos: &[[f64; 3]], adj: &Csr) -> Self {
        let n = adj.offsets.len().saturating_sub(1);
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        let mut inv_len = Vec::with_capacity(adj.items.len() / 2);
        for i in 0..n {
            let pi = rest_pos[i];
            for &j in adj.row(i).iter().filter(|&&j| j as usize > i) {
                let pj = rest_pos[j as usize];
                let e = [pi[0] - pj[0], pi[1] - pj[1], pi[2] - pj[2]];
                let l = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
                inv_len.push(if l > 0.0 { 1.0 / l } else { 0.0 });
            }
            start.push(inv_len.len());
        }
        let nonzero = inv_len.iter().filter(|&&x| x > 0.0).count();
        Self {
            start,
            inv_len,
            nonzero,
        }
    }

    /// `Σ ((l − l′)/l)²` over vertex i's edges `i < j` at `cur_pos`.
    #[inline(always)]
    pub fn vertex_sum(&self, cur_pos: &[[f64; 3]], adj: &Csr, i: usize) -> f64 {
        let inv = &self.inv_len[self.start[i]..self.start[i + 1]];
        let row = adj.row(i);
        let upper = &row[row.len() - inv.len()..];
        let ci = cur_pos[i];
        let mut sum = 0.0;
        for (&j, &inv) in upper.iter().zip(inv) {
            let cj = cur_pos[j as usize];
            let d = [ci[0] - cj[0], ci[1] - cj[1], ci[2] - cj[2]];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let r = 1.0 - l * inv;
            sum += if inv > 0.0 { r * r } else { 0.0 };
        }
        sum
    }

    /// The relative RMS edge-length error from a total of [`EdgeLengths::vertex_sum`]
    /// (0 for a mesh without edges of non-zero length).
    pub fn rms(&self, edge_error_sum: f64) -> f64 {
        if self.nonzero == 0 {
            0.0
        } else {
            (edge_error_sum / self.nonzero as f64).sqrt()
        }
    }
}
