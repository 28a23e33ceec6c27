//! The spokes-and-rims cells folded onto the spokes: one rest vector per adjacency slot,
//! so that the local step and the right-hand side of spokes-and-rims cost what those of
//! spokes cost.
//!
//! The cell of vertex i holds every edge `(a, b)` of every triangle t incident to i, with
//! weight `h_t,ab`. Written with the spokes of i, `D_x = c_i − c_x` and `E_x = p_i − p_x`
//! (current and rest, `D_i = E_i = 0`), such an edge is `c_a − c_b = D_b − D_a` and
//! `p_a − p_b = E_b − E_a`, so the cell's covariance is bilinear in the spokes:
//!
//! `S_i = Σ_t Σ_(a,b) h (D_b − D_a)(E_b − E_a)ᵀ = Σ_x D_x f_ixᵀ`, with
//! `f_ix = w_ix (p_i − p_x) + Σ_{t ∋ i,x} h_t,i (p_o − p_x)`
//!
//! over the neighbours x of i, where o is the third corner of t and `h_t,i` the weight of
//! the edge opposite i (the rim). `f_ix` depends on the rest shape only: it is computed
//! once, and the cell is then one term per neighbour, like a spokes cell.
//!
//! The same vectors give the right-hand side. The rotation `R_i` sends `−R_i f_ix / 3` to
//! row x and `R_i Σ_x f_ix / 3` to row i: the gradient of the linear term `Σ_x D_x·R_i f_ix`,
//! scaled as the Laplacian (`L_ij = −w_ij`; the quadratic term counts each edge three
//! times), which is `b_a = Σ_{t∋a} Σ_{b∈t} (h_t,ab/3)(R_t1 + R_t2 + R_t3)(p_a − p_b)`.
//!
//! The quadratic term `Σ_t Σ_(a,b) h ‖D_b − D_a‖²` of cell i needs pairs of spokes. Its sum
//! over the cells is `(3/2) Σ_i Σ_x w_ix ‖D_x‖²` (each edge of a triangle is a rim once and
//! a spoke of both ends), so each cell reports [`CUR_SQ_SCALE`]` · Σ_x w_ix ‖D_x‖²` and,
//! for the rest term, [`Folded::rest_sq`]: the cells' energies are then not each a sum of
//! squares, but their total is the energy, to rounding.
//!
//! Triangles with a repeated vertex have no rim: their edges count as spokes only (through
//! `w`). With the rest term as defined in [`Folded::rest_sq`], the reported energy is the
//! energy that the global step minimises (its quadratic term is the Laplacian's, for any
//! triangles), so it is zero at rigid motions and never increases.

use crate::topology::Csr;

/// Each cell's `Σ_x w_ix ‖D_x‖²` times this is its share of the quadratic term.
pub const CUR_SQ_SCALE: f64 = 1.5;

/// Row x gets `R_i f_ix` times this from vertex i; row i gets `−` this times `R_i Σ_x f_ix`.
pub const SENT_SCALE: f64 = -1.0 / 3.0;

/// The two corners after corner `k` of a triangle: the ends of the edge opposite `k`.
pub const NEXT: [usize; 3] = [1, 2, 0];
/// See [`NEXT`].
pub const PREV: [usize; 3] = [2, 0, 1];

/// The folded spokes-and-rims cells of a mesh (see the module docs).
#[derive(Clone, Debug, Default)]
pub struct Folded {
    /// Per adjacency slot (aligned with `Csr::items`): `f_ix`, in model units (weights are
    /// dimensionless).
    pub edge: Vec<[f64; 3]>,
    /// Per vertex i: `2 Σ_x E_x·f_ix − (3/2) Σ_x w_ix ‖E_x‖²`, the cell's rest term. With
    /// the current shape at rest and identity rotations the cell's energy,
    /// `(3/2) Σ_x w_ix ‖D_x‖² − 2 tr(S_i) + rest_sq_i`, is zero; summed over the cells it is
    /// `Σ_i Σ_{t∋i} Σ_(a,b) h ‖e_ab‖²` (no triangle with a repeated vertex).
    pub rest_sq: Vec<f64>,
}

impl Folded {
    /// Folds the rims of `triangles` (their weights `h`, m × 3, `h[t][k]` for the edge
    /// opposite corner k) onto the adjacency `adj` (n rows, sorted, holding every edge of
    /// every triangle) with the spoke weights `w_ij = Σ_{t∋ij} h` at `rest_pos` (n × 3).
    pub fn new(
        rest_pos: &[[f64; 3]],
        adj: &Csr,
        w: &[f64],
        triangles: &[[u32; 3]],
        h: &[[f64; 3]],
    ) -> Self {
        let n = adj.offsets.len().saturating_sub(1);
        let mut edge = vec![[0.0; 3]; adj.items.len()];
        for i in 0..n {
            let pi = rest_pos[i];
            for k in adj.range(i) {
                let px = rest_pos[adj.items[k] as usize];
                let wk = w[k];
                edge[k] = [
                    wk * (pi[0] - px[0]),
                    wk * (pi[1] - px[1]),
                    wk * (pi[2] - px[2]),
                ];
            }
        }
        let slot = |v: u32, u: u32| adj.slot(v, u);
        for (tri, ht) in triangles.iter().zip(h) {
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                continue;
            }
            for k in 0..3 {
                let (i, a, b) = (tri[k], tri[NEXT[k]], tri[PREV[k]]);
                // Both are neighbours of i in an adjacency built from these triangles.
                let (Some(sa), Some(sb)) = (slot(i, a), slot(i, b)) else {
                    continue;
                };
                let (pa, pb) = (rest_pos[a as usize], rest_pos[b as usize]);
                let hk = ht[k];
                for d in 0..3 {
                    let g = hk * (pa[d] - pb[d]);
                    edge[sb][d] += g;
                    edge[sa][d] -= g;
                }
            }
        }
        let mut rest_sq = Vec::with_capacity(n);
        for i in 0..n {
            let pi = rest_pos[i];
            let (mut cross, mut sq) = (0.0, 0.0);
            for k in adj.range(i) {
                let px = rest_pos[adj.items[k] as usize];
                let e = [pi[0] - px[0], pi[1] - px[1], pi[2] - px[2]];
                let f = edge[k];
                cross += e[0] * f[0] + e[1] * f[1] + e[2] * f[2];
                sq += w[k] * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
            }
            rest_sq.push(2.0 * cross - CUR_SQ_SCALE * sq);
        }
        Self { edge, rest_sq }
    }
}
