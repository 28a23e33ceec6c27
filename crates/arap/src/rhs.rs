//! The global step's right-hand side from the fitted rotations.
//!
//! Spokes: `b_i = Σ_j (w_ij/2)(R_i + R_j)(p_i − p_j)`.
//! Spokes-and-rims: `b_a = Σ_{t∋a} Σ_{b∈t} (h_t,ab/3)(R_t1 + R_t2 + R_t3)(p_a − p_b)`, from
//! the folded rest edges (see [`crate::rims`]).
//! Both pair with the same Laplacian `L_ij = −w_ij` built from the same weights. Both are
//! the same sum: vertex j's rotation sends `R_j g_ji` to every neighbour's row i (a rest
//! vector per adjacency slot, [`Sent`]) and `R_j own_j` to its own row.

use crate::chunks::{CHUNK, for_chunks_sum};
use crate::rims;
use crate::svd3::{Block, LANES};
use crate::topology::Csr;

#[inline(always)]
fn mat_vec(r: &[f64; 9], v: &[f64; 3]) -> [f64; 3] {
    [
        r[0] * v[0] + r[1] * v[1] + r[2] * v[2],
        r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
        r[6] * v[0] + r[7] * v[1] + r[8] * v[2],
    ]
}

/// The rest vectors `g_ji` that vertex j's rotation sends to its neighbours' rows.
#[derive(Clone, Copy, Debug)]
pub enum Sent<'a> {
    /// Spokes: `g_ji = (w_ij/2)(p_i − p_j)`, from the rest positions (n × 3) and the
    /// adjacency weights (one per slot).
    Spokes {
        /// Rest positions, n × 3.
        rest_pos: &'a [[f64; 3]],
        /// One weight per adjacency slot.
        w: &'a [f64],
    },
    /// Spokes-and-rims: `g_ji = −f_ji / 3` from the folded rest edges (one per slot,
    /// [`rims::Folded::edge`]).
    Folded(&'a [[f64; 3]]),
}

impl Sent<'_> {
    /// `g_ji` for slot `k` of row j, whose entry is i.
    #[inline(always)]
    fn at(&self, j: usize, i: usize, k: usize) -> [f64; 3] {
        match *self {
            Sent::Spokes { rest_pos, w } => half_edge(rest_pos[i], rest_pos[j], w[k]),
            Sent::Folded(f) => f[k].map(|x| rims::SENT_SCALE * x),
        }
    }
}

/// What [`Rhs::gather_spokes`] sums the residual `‖L x − b‖²` from.
#[derive(Clone, Copy, Debug)]
pub enum Residual<'a> {
    /// No residual (0 is returned).
    None,
    /// At this shape (n × 3): `L x` summed through each row's neighbours.
    At(&'a [[f64; 3]]),
    /// From `L x` itself (n × 3, as [`crate::local::spokes_covariances`] gives it).
    Laplacian(&'a [[f64; 3]]),
}

/// [`Rhs::gather_spokes_impl`]'s modes, one per [`Residual`] variant.
const NONE: u8 = 0;
const AT: u8 = 1;
const LAPLACIAN: u8 = 2;

/// Rest data of the right-hand side besides [`Sent`].
#[derive(Clone, Debug, Default)]
pub struct Rhs {
    /// What each vertex's rotation sends to its own row, per vertex: `½ Σ_j w_ij (p_i − p_j)`
    /// (spokes) or `(1/3) Σ_j f_ij` (spokes-and-rims, [`Rhs::folded`]).
    pub own: Vec<[f64; 3]>,
}

impl Rhs {
    /// The spokes right-hand side with `own` the half Laplacian of the rest shape.
    pub fn spokes(rest_pos: &[[f64; 3]], adj: &Csr, w: &[f64]) -> Self {
        let own = (0..rest_pos.len())
            .map(|i| {
                let mut c = [0.0; 3];
                for k in adj.range(i) {
                    let e = half_edge(rest_pos[i], rest_pos[adj.items[k] as usize], w[k]);
                    c = add3(c, e);
                }
                c
            })
            .collect();
        Self { own }
    }

    /// The spokes-and-rims right-hand side with `own_i = (1/3) Σ_j f_ij` from the folded
    /// rest edges (one per slot of `adj`, [`rims::Folded::edge`]).
    pub fn folded(adj: &Csr, edge: &[[f64; 3]]) -> Self {
        let n = adj.offsets.len().saturating_sub(1);
        let own = (0..n)
            .map(|i| {
                let mut c = [0.0; 3];
                for f in &edge[adj.range(i)] {
                    c = add3(c, *f);
                }
                c.map(|x| x * (1.0 / 3.0))
            })
            .collect();
        Self { own }
    }

    /// Spokes only: `b_i = R_i own_i + Σ_j R_j (w_ij/2)(p_i − p_j)` for every vertex with
    /// `free[i]` (the others' rows are left as they are), from `rot` (row-major per
    /// vertex), gathering over each vertex's neighbours in fixed chunks (parallel with the
    /// `parallel` feature, same bits either way).
    ///
    /// With a [`Residual`] other than `None` it also returns `Σ_i ‖(L x)_i − b_i‖²` over
    /// the free rows at that shape (`(L x)_i = Σ_j w_ij (x_i − x_j)`; the gradient of the
    /// energy is a multiple of it), summed on the way (`At`: through the same neighbours);
    /// with `None`, 0. Both forms give the same bits.
    ///
    /// The terms are added in the order in which [`Rhs::scatter_block`] adds them
    /// (neighbours in increasing index, the vertex's own term where its index falls), so
    /// both give the same bits.
    #[allow(clippy::too_many_arguments)]
    pub fn gather_spokes(
        &self,
        rest_pos: &[[f64; 3]],
        adj: &Csr,
        w: &[f64],
        rot: &[[f64; 9]],
        free: &[bool],
        residual: Residual<'_>,
        b: &mut [[f64; 3]],
    ) -> f64 {
        match residual {
            Residual::At(cur_pos) => {
                self.gather_spokes_impl::<AT>(rest_pos, adj, w, rot, free, cur_pos, b)
            }
            Residual::Laplacian(lap_cur) => {
                self.gather_spokes_impl::<LAPLACIAN>(rest_pos, adj, w, rot, free, lap_cur, b)
            }
            Residual::None => self.gather_spokes_impl::<NONE>(rest_pos, adj, w, rot, free, &[], b),
        }
    }

    /// [`Rhs::gather_spokes`]; `MODE` is [`NONE`], [`AT`] (`x`: the shape, n × 3) or
    /// [`LAPLACIAN`] (`x`: `L x`, n × 3); `x` is unused with `NONE`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn gather_spokes_impl<const MODE: u8>(
        &self,
        rest_pos: &[[f64; 3]],
        adj: &Csr,
        w: &[f64],
        rot: &[[f64; 9]],
        free: &[bool],
        x: &[[f64; 3]],
        b: &mut [[f64; 3]],
    ) -> f64 {
        for_chunks_sum(b, |c, chunk| {
            let base = c * CHUNK;
            let mut residual_sq = 0.0;
            for (o, bi) in chunk.iter_mut().enumerate() {
                let i = base + o;
                if !free[i] {
                    continue;
                }
                let pi = rest_pos[i];
                let r = adj.range(i);
                let row = &adj.items[r.clone()];
                let wr = &w[r];
                let split = row.partition_point(|&j| (j as usize) < i);
                let xi = if MODE == AT { x[i] } else { [0.0; 3] };
                // `L x` of row i, when asked for.
                let mut lx = if MODE == LAPLACIAN { x[i] } else { [0.0; 3] };
                let mut term = |j: u32, wk: f64| {
                    if MODE == AT {
                        let xj = x[j as usize];
                        for d in 0..3 {
                            lx[d] += wk * (xi[d] - xj[d]);
                        }
                    }
                    mat_vec(&rot[j as usize], &half_edge(pi, rest_pos[j as usize], wk))
                };
                let mut acc = [0.0; 3];
                for (&j, &wk) in row[..split].iter().zip(&wr[..split]) {
                    acc = add3(acc, term(j, wk));
                }
                acc = add3(acc, mat_vec(&rot[i], &self.own[i]));
                for (&j, &wk) in row[split..].iter().zip(&wr[split..]) {
                    acc = add3(acc, term(j, wk));
                }
                *bi = acc;
                if MODE != NONE {
                    let res = [lx[0] - acc[0], lx[1] - acc[1], lx[2] - acc[2]];
                    residual_sq += res[0] * res[0] + res[1] * res[1] + res[2] * res[2];
                }
            }
            residual_sq
        })
    }

    /// The contributions of one block of fitted rotations to the right-hand side, for the
    /// local pass to hand on as it goes: vertex `j = start + l` (`l < count`) with
    /// rotation `r[·][l]` (struct-of-arrays, row-major entries) adds `R_j own_j` to its
    /// own row and `R_j g_ji` to every neighbour's row, free rows only. Fed every vertex
    /// in increasing order, starting from zero rows, this gives [`Rhs::gather_spokes`]'s
    /// result bitwise; vertices whose neighbours are all constrained may be left out (they
    /// add to no free row).
    // `l` indexes the lanes of all nine entry rows of `r`.
    #[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
    #[inline]
    pub fn scatter_block(
        &self,
        adj: &Csr,
        sent: Sent<'_>,
        free: &[bool],
        start: usize,
        r: &Block,
        count: usize,
        b: &mut [[f64; 3]],
    ) {
        for l in 0..count {
            let rj: [f64; 9] = std::array::from_fn(|k| r[k][l]);
            self.scatter_vertex(adj, sent, free, start + l, &rj, b);
        }
    }

    /// One vertex's share of [`Rhs::scatter_block`]: vertex j with rotation `rj`
    /// (row-major) adds `R_j own_j` to its own row and `R_j g_ji` to every neighbour's
    /// row, free rows only.
    #[inline]
    pub fn scatter_vertex(
        &self,
        adj: &Csr,
        sent: Sent<'_>,
        free: &[bool],
        j: usize,
        rj: &[f64; 9],
        b: &mut [[f64; 3]],
    ) {
        if free[j] {
            b[j] = add3(b[j], mat_vec(rj, &self.own[j]));
        }
        for k in adj.range(j) {
            let i = adj.items[k] as usize;
            if free[i] {
                b[i] = add3(b[i], mat_vec(rj, &sent.at(j, i, k)));
            }
        }
    }

    /// The whole right-hand side from `rot` (row-major per vertex): zeroes `b` and feeds
    /// [`Rhs::scatter_block`] every block of [`LANES`] vertices in order, so it gives the
    /// bits that the local pass's blocks give (serially).
    pub fn scatter_all(
        &self,
        adj: &Csr,
        sent: Sent<'_>,
        rot: &[[f64; 9]],
        free: &[bool],
        b: &mut [[f64; 3]],
    ) {
        b.iter_mut().for_each(|x| *x = [0.0; 3]);
        let mut soa: Block = [[0.0; LANES]; 9];
        for (blk, rows) in rot.chunks(LANES).enumerate() {
            for (l, m) in rows.iter().enumerate() {
                for k in 0..9 {
                    soa[k][l] = m[k];
                }
            }
            self.scatter_block(adj, sent, free, blk * LANES, &soa, rows.len(), b);
        }
    }
}

/// `(w/2)(p_i − p_j)`.
#[inline(always)]
fn half_edge(pi: [f64; 3], pj: [f64; 3], w: f64) -> [f64; 3] {
    let hw = 0.5 * w;
    [
        hw * (pi[0] - pj[0]),
        hw * (pi[1] - pj[1]),
        hw * (pi[2] - pj[2]),
    ]
}

#[inline(always)]
fn add3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::{EnergyKind, WeightKind};
    use crate::{svd3, topology, weights};

    /// A bumpy grid of `nx × nx` vertices (two triangles per square, the squares of
    /// every fifth row with their diagonal flipped and one triangle of every seventh
    /// square with its orientation reversed), rotations fitted to random matrices, and a
    /// free mask with the first row constrained.
    #[allow(clippy::type_complexity)]
    fn setup(nx: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>, Csr, Vec<[f64; 9]>, Vec<bool>) {
        let mut rand = crate::test_rng::uniform(0x2545_f491_4f6c_dd1d_u64);
        let rest: Vec<[f64; 3]> = (0..nx * nx)
            .map(|v| [(v % nx) as f64, (v / nx) as f64, 0.3 * rand()])
            .collect();
        let mut tris = Vec::new();
        for j in 0..nx - 1 {
            for i in 0..nx - 1 {
                let v = (j * nx + i) as u32;
                let n = nx as u32;
                let (t0, t1) = if j % 5 == 2 {
                    ([v, v + 1, v + n], [v + 1, v + n + 1, v + n])
                } else {
                    ([v, v + 1, v + n + 1], [v, v + n + 1, v + n])
                };
                tris.push(t0);
                tris.push(if (j * nx + i) % 7 == 3 {
                    [t1[0], t1[2], t1[1]]
                } else {
                    t1
                });
            }
        }
        let adj = topology::adjacency(rest.len(), &tris);
        let rot = (0..rest.len())
            .map(|_| svd3::best_rotation(&std::array::from_fn(|_| rand())))
            .collect();
        let free = (0..rest.len()).map(|v| v >= nx).collect();
        (rest, tris, adj, rot, free)
    }

    fn max_abs(b: &[[f64; 3]]) -> f64 {
        b.iter().flatten().fold(0.0, |m, x| m.max(x.abs()))
    }

    #[test]
    fn scattered_blocks_give_the_gathered_spokes_rhs_bitwise() {
        let (rest, tris, adj, rot, free) = setup(37);
        let w = weights::build(&rest, &tris, &adj, EnergyKind::Spokes, WeightKind::Cotan).adjacency;
        let rhs = Rhs::spokes(&rest, &adj, &w);
        let mut gathered = vec![[0.0; 3]; rest.len()];
        rhs.gather_spokes(&rest, &adj, &w, &rot, &free, Residual::None, &mut gathered);
        // Blocks of LANES, as the local pass hands them on (the last one shorter).
        let mut scattered = vec![[0.0; 3]; rest.len()];
        let sent = Sent::Spokes {
            rest_pos: &rest,
            w: &w,
        };
        rhs.scatter_all(&adj, sent, &rot, &free, &mut scattered);
        let scale = max_abs(&gathered);
        for i in (0..rest.len()).filter(|&i| free[i]) {
            assert_eq!(gathered[i], scattered[i], "row {i}");
            // And both are the formula, b_i = Σ_j (w_ij/2)(R_i + R_j)(p_i − p_j).
            let mut want = [0.0; 3];
            for k in adj.range(i) {
                let j = adj.items[k] as usize;
                let e = half_edge(rest[i], rest[j], w[k]);
                want = add3(want, add3(mat_vec(&rot[i], &e), mat_vec(&rot[j], &e)));
            }
            for d in 0..3 {
                assert!((want[d] - gathered[i][d]).abs() <= 1e-12 * scale, "row {i}");
            }
        }
    }

    /// Gathered with the residual, the right-hand side has the same bits, and the
    /// residual is `Σ ‖L x − b‖²` over the free rows, computed directly from a dense `L`.
    #[test]
    fn the_gather_with_the_residual_gives_the_same_rows_and_the_residual() {
        let (rest, tris, adj, rot, free) = setup(29);
        let w = weights::build(&rest, &tris, &adj, EnergyKind::Spokes, WeightKind::Cotan).adjacency;
        let rhs = Rhs::spokes(&rest, &adj, &w);
        let n = rest.len();
        let mut seed = 11u64;
        let cur: Vec<[f64; 3]> = rest
            .iter()
            .map(|p| {
                std::array::from_fn(|d| {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    p[d] + ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
                })
            })
            .collect();
        let mut plain = vec![[0.0; 3]; n];
        assert_eq!(
            rhs.gather_spokes(&rest, &adj, &w, &rot, &free, Residual::None, &mut plain),
            0.0
        );
        let mut with = vec![[0.0; 3]; n];
        let got = rhs.gather_spokes(&rest, &adj, &w, &rot, &free, Residual::At(&cur), &mut with);
        assert_eq!(plain, with);
        // Dense L: L_ii = Σ_j w_ij, L_ij = −w_ij.
        let mut lap = vec![vec![0.0; n]; n];
        for (i, row) in lap.iter_mut().enumerate() {
            for k in adj.range(i) {
                let j = adj.items[k] as usize;
                row[i] += w[k];
                row[j] -= w[k];
            }
        }
        let mut want = 0.0;
        for i in (0..n).filter(|&i| free[i]) {
            for d in 0..3 {
                let lx: f64 = (0..n).map(|j| lap[i][j] * cur[j][d]).sum();
                want += (lx - plain[i][d]).powi(2);
            }
        }
        assert!(want > 0.0);
        assert!((got - want).abs() <= 1e-10 * want, "{got} against {want}");
    }

    /// The folded spokes-and-rims right-hand side is libigl's per-triangle formula,
    /// `b_a = Σ_{t∋a} Σ_{b∈t} (h_t,ab/3)(R_t1 + R_t2 + R_t3)(p_a − p_b)`, also where the
    /// triangles are not consistently oriented.
    #[test]
    fn folded_rims_give_the_per_triangle_rhs() {
        let (rest, tris, adj, rot, free) = setup(23);
        let wts = weights::build(
            &rest,
            &tris,
            &adj,
            EnergyKind::SpokesAndRims,
            WeightKind::Cotan,
        );
        let folded = rims::Folded::new(&rest, &adj, &wts.adjacency, &tris, &wts.triangle);
        let rhs = Rhs::folded(&adj, &folded.edge);
        let mut got = vec![[0.0; 3]; rest.len()];
        rhs.scatter_all(&adj, Sent::Folded(&folded.edge), &rot, &free, &mut got);
        let mut want = vec![[0.0; 3]; rest.len()];
        for (tri, ht) in tris.iter().zip(&wts.triangle) {
            let [r0, r1, r2] = tri.map(|v| rot[v as usize]);
            let rs: [f64; 9] = std::array::from_fn(|k| r0[k] + r1[k] + r2[k]);
            for k in 0..3 {
                let (a, bb) = (tri[(k + 1) % 3] as usize, tri[(k + 2) % 3] as usize);
                let g: [f64; 3] = std::array::from_fn(|d| ht[k] / 3.0 * (rest[a][d] - rest[bb][d]));
                let v = mat_vec(&rs, &g);
                want[a] = add3(want[a], v);
                want[bb] = add3(want[bb], v.map(|x| -x));
            }
        }
        let scale = max_abs(&want);
        assert!(scale > 0.1);
        for i in (0..rest.len()).filter(|&i| free[i]) {
            for d in 0..3 {
                assert!(
                    (want[i][d] - got[i][d]).abs() <= 1e-12 * scale,
                    "row {i}: {:?} against {:?}",
                    got[i],
                    want[i]
                );
            }
        }
    }
}
