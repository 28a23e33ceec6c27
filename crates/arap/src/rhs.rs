//! The global step's right-hand side from the fitted rotations.
//!
//! Spokes: `b_i = Σ_j (w_ij/2)(R_i + R_j)(p_i − p_j)`.
//! Spokes-and-rims: `b_a = Σ_{t∋a} Σ_{b∈t} (h_t,ab/3)(R_t1 + R_t2 + R_t3)(p_a − p_b)`.
//! Both pair with the same Laplacian `L_ij = −w_ij` built from the same weights.

use crate::local::{CHUNK, for_chunks_each};
use crate::svd3::Block;
use crate::topology::Csr;

#[inline(always)]
fn mat_vec(r: &[f64; 9], v: &[f64; 3]) -> [f64; 3] {
    [
        r[0] * v[0] + r[1] * v[1] + r[2] * v[2],
        r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
        r[6] * v[0] + r[7] * v[1] + r[8] * v[2],
    ]
}

/// Rest data of the spokes right-hand side.
#[derive(Clone, Debug, Default)]
pub struct SpokesRhs {
    /// `½ Σ_j w_ij (p_i − p_j)` per vertex.
    pub half_lap: Vec<[f64; 3]>,
}

impl SpokesRhs {
    /// `b_i = ½ R_i c_i + Σ_j R_j (w_ij/2)(p_i − p_j)` for every vertex with `free[i]`
    /// (the others' rows are left as they are), from `rot` (row-major per vertex),
    /// gathering over each vertex's neighbours in fixed chunks (parallel with the
    /// `parallel` feature, same bits either way).
    ///
    /// The terms are added in the order in which [`SpokesRhs::scatter_block`] adds them
    /// (neighbours in increasing index, the vertex's own term where its index falls), so
    /// both give the same bits.
    pub fn assemble(
        &self,
        rest_pos: &[[f64; 3]],
        adj: &Csr,
        w: &[f64],
        rot: &[[f64; 9]],
        free: &[bool],
        b: &mut [[f64; 3]],
    ) {
        for_chunks_each(b, |c, chunk| {
            let base = c * CHUNK;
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
                let term = |j: u32, wk: f64| {
                    mat_vec(&rot[j as usize], &half_edge(pi, rest_pos[j as usize], wk))
                };
                let mut acc = [0.0; 3];
                for (&j, &wk) in row[..split].iter().zip(&wr[..split]) {
                    acc = add3(acc, term(j, wk));
                }
                acc = add3(acc, mat_vec(&rot[i], &self.half_lap[i]));
                for (&j, &wk) in row[split..].iter().zip(&wr[split..]) {
                    acc = add3(acc, term(j, wk));
                }
                *bi = acc;
            }
        });
    }

    /// The contributions of one block of fitted rotations to the right-hand side, for the
    /// local pass to hand on as it goes: vertex `j = start + l` (`l < count`) with
    /// rotation `r[·][l]` (struct-of-arrays, row-major entries) adds `½ R_j c_j` to its
    /// own row and `R_j (w_ij/2)(p_i − p_j)` to every neighbour's row, free rows only.
    /// Fed every vertex in increasing order, starting from zero rows, this gives
    /// [`SpokesRhs::assemble`]'s result bitwise; vertices whose neighbours are all
    /// constrained may be left out (they add to no free row).
    // `l` indexes the lanes of all nine entry rows of `r`.
    #[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
    #[inline]
    pub fn scatter_block(
        &self,
        rest_pos: &[[f64; 3]],
        adj: &Csr,
        w: &[f64],
        free: &[bool],
        start: usize,
        r: &Block,
        count: usize,
        b: &mut [[f64; 3]],
    ) {
        for l in 0..count {
            let rj: [f64; 9] = std::array::from_fn(|k| r[k][l]);
            let j = start + l;
            let pj = rest_pos[j];
            if free[j] {
                b[j] = add3(b[j], mat_vec(&rj, &self.half_lap[j]));
            }
            let rg = adj.range(j);
            for (&i, &wk) in adj.items[rg.clone()].iter().zip(&w[rg]) {
                let i = i as usize;
                if free[i] {
                    b[i] = add3(b[i], mat_vec(&rj, &half_edge(rest_pos[i], pj, wk)));
                }
            }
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

/// The spokes-and-rims right-hand side (no stored data: edge vectors are recomputed).
#[derive(Clone, Copy, Debug, Default)]
pub struct RimsRhs;

impl RimsRhs {
    /// `b = Σ …` for every vertex with `free[i]` (length n; the other rows are only
    /// partly summed) from `rot`, the per-triangle weights `h` (m × 3) and the rest
    /// positions. Triangles without a free vertex are skipped.
    pub fn assemble(
        &self,
        rest_pos: &[[f64; 3]],
        triangles: &[[u32; 3]],
        h: &[[f64; 3]],
        rot: &[[f64; 9]],
        free: &[bool],
        b: &mut [[f64; 3]],
    ) {
        b.iter_mut().for_each(|x| *x = [0.0; 3]);
        for (tri, ht) in triangles.iter().zip(h) {
            if !(free[tri[0] as usize] | free[tri[1] as usize] | free[tri[2] as usize]) {
                continue;
            }
            let (r0, r1, r2) = (
                &rot[tri[0] as usize],
                &rot[tri[1] as usize],
                &rot[tri[2] as usize],
            );
            let mut rs = [0.0; 9];
            for k in 0..9 {
                rs[k] = r0[k] + r1[k] + r2[k];
            }
            for k in 0..3 {
                let a = tri[(k + 1) % 3] as usize;
                let bb = tri[(k + 2) % 3] as usize;
                if a == bb {
                    continue;
                }
                let s = ht[k] * (1.0 / 3.0);
                let (pa, pb) = (rest_pos[a], rest_pos[bb]);
                let g = [
                    s * (pa[0] - pb[0]),
                    s * (pa[1] - pb[1]),
                    s * (pa[2] - pb[2]),
                ];
                let v = mat_vec(&rs, &g);
                for d in 0..3 {
                    b[a][d] += v[d];
                    b[bb][d] -= v[d];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::{EnergyKind, WeightKind};
    use crate::{svd3, topology, weights};

    /// A bumpy grid of `nx × nx` vertices (two triangles per square), its cotangent
    /// weights, rotations fitted to random matrices, and a free mask with the first row
    /// constrained.
    #[allow(clippy::type_complexity)]
    fn setup(nx: usize) -> (Vec<[f64; 3]>, Csr, Vec<f64>, Vec<[f64; 9]>, Vec<bool>) {
        let mut rand = crate::test_rng::uniform(0x2545_f491_4f6c_dd1d_u64);
        let rest: Vec<[f64; 3]> = (0..nx * nx)
            .map(|v| [(v % nx) as f64, (v / nx) as f64, 0.3 * rand()])
            .collect();
        let mut tris = Vec::new();
        for j in 0..nx - 1 {
            for i in 0..nx - 1 {
                let v = (j * nx + i) as u32;
                let n = nx as u32;
                tris.push([v, v + 1, v + n + 1]);
                tris.push([v, v + n + 1, v + n]);
            }
        }
        let adj = topology::adjacency(rest.len(), &tris);
        let w = weights::build(&rest, &tris, &adj, EnergyKind::Spokes, WeightKind::Cotan).adjacency;
        let rot = (0..rest.len())
            .map(|_| svd3::best_rotation(&std::array::from_fn(|_| rand())))
            .collect();
        let free = (0..rest.len()).map(|v| v >= nx).collect();
        (rest, adj, w, rot, free)
    }

    fn half_lap(rest: &[[f64; 3]], adj: &Csr, w: &[f64]) -> Vec<[f64; 3]> {
        (0..rest.len())
            .map(|i| {
                let mut c = [0.0; 3];
                for k in adj.range(i) {
                    let j = adj.items[k] as usize;
                    c = add3(c, half_edge(rest[i], rest[j], w[k]));
                }
                c
            })
            .collect()
    }

    #[test]
    fn scattered_blocks_give_the_assembled_rhs_bitwise() {
        let (rest, adj, w, rot, free) = setup(37);
        let rhs = SpokesRhs {
            half_lap: half_lap(&rest, &adj, &w),
        };
        let mut gathered = vec![[0.0; 3]; rest.len()];
        rhs.assemble(&rest, &adj, &w, &rot, &free, &mut gathered);
        // Blocks of LANES, as the local pass hands them on (the last one shorter).
        let mut scattered = vec![[0.0; 3]; rest.len()];
        for (b, block) in rot.chunks(svd3::LANES).enumerate() {
            let mut soa: Block = [[0.0; svd3::LANES]; 9];
            for (l, m) in block.iter().enumerate() {
                for k in 0..9 {
                    soa[k][l] = m[k];
                }
            }
            let start = b * svd3::LANES;
            rhs.scatter_block(
                &rest,
                &adj,
                &w,
                &free,
                start,
                &soa,
                block.len(),
                &mut scattered,
            );
        }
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
                assert!((want[d] - gathered[i][d]).abs() <= 1e-12, "row {i}");
            }
        }
    }
}
