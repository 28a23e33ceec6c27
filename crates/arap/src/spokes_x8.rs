//! The spokes cells of the local step, eight vertices at a time with AVX-512 gathers
//! (x86-64 only; chosen at run time). Each vertex is one lane, and slot `k` of every
//! lane is its `k`-th neighbour; lanes whose row is shorter are masked. Every lane does
//! the IEEE operations of the scalar `local::spokes_cell`, in its order and without FMA,
//! so the results are bitwise the scalar ones (tested in `local`).

use std::arch::x86_64::*;

use crate::local::EdgeLengths;
use crate::svd3::{Block, LANES};
use crate::topology::Csr;

/// Whether [`spokes_block`] can index `adj` and positions of `n` vertices with the 32-bit
/// offsets of the gathers.
pub fn fits(adj: &Csr, n: usize) -> bool {
    adj.items.len() <= i32::MAX as usize && n.saturating_mul(3) <= i32::MAX as usize
}

/// What [`spokes_block`] adds up besides the covariances.
pub struct BlockOut<'a> {
    /// `Σ_j w_ij ‖c_i − c_j‖²` per lane.
    pub cur_sq: &'a mut [f64; LANES],
    /// `Σ_{j > i} ((l − l′)/l)²` per lane (`local::EdgeLengths::vertex_sum`).
    pub edge_sum: &'a mut [f64; LANES],
}

/// For the vertices `start .. start + count` (`count ≤ LANES`, lane `l` is vertex
/// `start + l`), writes `m[entry][l] = Σ_j w_ij (c_i − c_j)(p_i − p_j)ᵀ` (row-major
/// entries) and `cur_sq[l] = Σ_j w_ij ‖c_i − c_j‖²`; lanes from `count` on get zeros.
/// `rest_pos`, `cur_pos`: n × 3; `w`: one weight per entry of `adj`; `edges`: the rest
/// lengths of the edges `i < j` (the last entries of each sorted row), whose error terms
/// go to `out.edge_sum`.
///
/// # Safety
/// The CPU must support AVX-512F, and [`fits`] must hold for `adj` and n; the rows of
/// `adj` must hold vertex indices below n (as every `Csr` of the solver does).
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
pub unsafe fn spokes_block(
    rest_pos: &[[f64; 3]],
    cur_pos: &[[f64; 3]],
    adj: &Csr,
    w: &[f64],
    edges: &EdgeLengths,
    start: usize,
    count: usize,
    m: &mut Block,
    out: BlockOut<'_>,
) {
    let rest = rest_pos.as_ptr().cast::<f64>();
    let cur = cur_pos.as_ptr().cast::<f64>();
    let items = adj.items.as_ptr().cast::<i32>();
    let wp = w.as_ptr();
    for l0 in (0..LANES).step_by(8) {
        let mut off = [0i32; 16];
        let mut len = [0i32; 16];
        let mut upper = [0i32; 16];
        let mut inv_base = [0i32; 16];
        let mut own = [0i32; 8];
        let mut longest = 0;
        for l in 0..8 {
            let lane = l0 + l;
            let i = if lane < count { start + lane } else { start };
            if lane < count {
                let (a, b) = (adj.offsets[i], adj.offsets[i + 1]);
                off[l] = a as i32;
                len[l] = (b - a) as i32;
                // Slot k is the edge i < j numbered `edges.start[i] + k - upper` for
                // k ≥ upper.
                let n_up = edges.start[i + 1] - edges.start[i];
                upper[l] = (b - a - n_up) as i32;
                inv_base[l] = edges.start[i] as i32 - upper[l];
                longest = longest.max(b - a);
            }
            own[l] = (3 * i) as i32;
        }
        // SAFETY (whole block): the CPU has AVX-512F (caller); every gather is masked to
        // the lanes whose slot exists, at offsets below `adj.items.len()` and 3n (`fits`).
        unsafe {
            let off = _mm512_loadu_si512(off.as_ptr().cast());
            let len = _mm512_loadu_si512(len.as_ptr().cast());
            let upper = _mm512_loadu_si512(upper.as_ptr().cast());
            let inv_base = _mm512_loadu_si512(inv_base.as_ptr().cast());
            let inv_len = edges.inv_len.as_ptr();
            let one = _mm512_set1_pd(1.0);
            let mut esum = _mm512_setzero_pd();
            let own = _mm256_loadu_si256(own.as_ptr().cast());
            let pi = [
                _mm512_i32gather_pd::<8>(own, rest),
                _mm512_i32gather_pd::<8>(own, rest.add(1)),
                _mm512_i32gather_pd::<8>(own, rest.add(2)),
            ];
            let ci = [
                _mm512_i32gather_pd::<8>(own, cur),
                _mm512_i32gather_pd::<8>(own, cur.add(1)),
                _mm512_i32gather_pd::<8>(own, cur.add(2)),
            ];
            let zero = _mm512_setzero_pd();
            let mut acc = [zero; 9];
            let mut sq = zero;
            for k in 0..longest as i32 {
                let kk = _mm512_set1_epi32(k);
                let live16 = _mm512_cmplt_epi32_mask(kk, len);
                let live = live16 as __mmask8;
                let pos16 = _mm512_add_epi32(off, kk);
                let pos = _mm512_castsi512_si256(pos16);
                let j =
                    _mm512_mask_i32gather_epi32::<4>(_mm512_setzero_si512(), live16, pos16, items);
                let j = _mm512_castsi512_si256(j);
                let j3 = _mm256_add_epi32(_mm256_add_epi32(j, j), j);
                let wk = _mm512_mask_i32gather_pd::<8>(zero, live, pos, wp);
                let pj = [
                    _mm512_mask_i32gather_pd::<8>(zero, live, j3, rest),
                    _mm512_mask_i32gather_pd::<8>(zero, live, j3, rest.add(1)),
                    _mm512_mask_i32gather_pd::<8>(zero, live, j3, rest.add(2)),
                ];
                let cj = [
                    _mm512_mask_i32gather_pd::<8>(zero, live, j3, cur),
                    _mm512_mask_i32gather_pd::<8>(zero, live, j3, cur.add(1)),
                    _mm512_mask_i32gather_pd::<8>(zero, live, j3, cur.add(2)),
                ];
                let e = [
                    _mm512_sub_pd(pi[0], pj[0]),
                    _mm512_sub_pd(pi[1], pj[1]),
                    _mm512_sub_pd(pi[2], pj[2]),
                ];
                let d = [
                    _mm512_sub_pd(ci[0], cj[0]),
                    _mm512_sub_pd(ci[1], cj[1]),
                    _mm512_sub_pd(ci[2], cj[2]),
                ];
                let f = [
                    _mm512_mul_pd(wk, d[0]),
                    _mm512_mul_pd(wk, d[1]),
                    _mm512_mul_pd(wk, d[2]),
                ];
                for r in 0..3 {
                    for s in 0..3 {
                        let a = &mut acc[r * 3 + s];
                        *a = _mm512_mask_add_pd(*a, live, *a, _mm512_mul_pd(f[r], e[s]));
                    }
                }
                let t = _mm512_add_pd(_mm512_mul_pd(f[0], d[0]), _mm512_mul_pd(f[1], d[1]));
                let t = _mm512_add_pd(t, _mm512_mul_pd(f[2], d[2]));
                sq = _mm512_mask_add_pd(sq, live, sq, t);
                let up = _mm512_mask_cmpge_epi32_mask(live16, kk, upper) as __mmask8;
                if up != 0 {
                    let at = _mm512_castsi512_si256(_mm512_add_epi32(inv_base, kk));
                    let inv = _mm512_mask_i32gather_pd::<8>(zero, up, at, inv_len);
                    let l2 = _mm512_add_pd(_mm512_mul_pd(d[0], d[0]), _mm512_mul_pd(d[1], d[1]));
                    let l2 = _mm512_add_pd(l2, _mm512_mul_pd(d[2], d[2]));
                    let r = _mm512_sub_pd(one, _mm512_mul_pd(_mm512_sqrt_pd(l2), inv));
                    // The scalar path adds 0 for an edge of zero rest length (inv = 0).
                    let add = _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(up, inv, zero);
                    esum = _mm512_mask_add_pd(esum, add, esum, _mm512_mul_pd(r, r));
                }
            }
            for (k, a) in acc.iter().enumerate() {
                _mm512_storeu_pd(m[k].as_mut_ptr().add(l0), *a);
            }
            _mm512_storeu_pd(out.cur_sq.as_mut_ptr().add(l0), sq);
            _mm512_storeu_pd(out.edge_sum.as_mut_ptr().add(l0), esum);
        }
    }
}
