//! The global step's right-hand side from the fitted rotations.
//!
//! Spokes: `b_i = Σ_j (w_ij/2)(R_i + R_j)(p_i − p_j)`.
//! Spokes-and-rims: `b_a = Σ_{t∋a} Σ_{b∈t} (h_t,ab/3)(R_t1 + R_t2 + R_t3)(p_a − p_b)`.
//! Both pair with the same Laplacian `L_ij = −w_ij` built from the same weights.

use crate::local::{CHUNK, for_chunks_each};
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
                let mut acc = mat_vec(&rot[i], &self.half_lap[i]);
                let r = adj.range(i);
                for (&j, &wk) in adj.items[r.clone()].iter().zip(&w[r]) {
                    let pj = rest_pos[j as usize];
                    let hw = 0.5 * wk;
                    let e = [
                        hw * (pi[0] - pj[0]),
                        hw * (pi[1] - pj[1]),
                        hw * (pi[2] - pj[2]),
                    ];
                    let v = mat_vec(&rot[j as usize], &e);
                    acc[0] += v[0];
                    acc[1] += v[1];
                    acc[2] += v[2];
                }
                *bi = acc;
            }
        });
    }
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
