//! The cells of the local step, eight vertices at a time with AVX-512 gathers (x86-64
//! only; chosen at run time). Each vertex is one lane, and slot `k` of every lane is its
//! `k`-th neighbour (with, for spokes-and-rims, the folded rest edge of that slot); lanes
//! whose row is shorter are masked. Every lane does the IEEE operations of the scalar cells
//! (`local::spokes_cell`, `RimsCells::cell`, `EdgeLengths::vertex_sum`) in their order
//! and without FMA, so the results are bitwise the scalar ones (tested in `local`).

use std::arch::x86_64::*;

use crate::edge_lengths::EdgeLengths;
use crate::svd3::{Block, LANES};
use crate::topology::Csr;

/// Whether [`cells_block`] can index `adj` (and three values per slot) and positions of
/// `n` vertices with the 32-bit offsets of the gathers.
pub fn fits(adj: &Csr, n: usize) -> bool {
    adj.items.len().saturating_mul(3) <= i32::MAX as usize
        && n.saturating_mul(3) <= i32::MAX as usize
}

/// The mesh data the cells read.
pub struct CellsIn<'a> {
    /// Rest positions, n × 3 (not read with `folded`).
    pub rest_pos: &'a [[f64; 3]],
    /// Current positions, n × 3.
    pub cur_pos: &'a [[f64; 3]],
    /// Vertex adjacency, rows sorted.
    pub adj: &'a Csr,
    /// One spoke weight per entry of `adj`.
    pub w: &'a [f64],
    /// Rest lengths of the edges `i < j` (the last entries of each row).
    pub edges: &'a EdgeLengths,
    /// Spokes-and-rims: the folded rest edge `f_ij` of every slot (`rims::Folded::edge`),
    /// which takes the place of `w_ij (p_i − p_j)`.
    pub folded: Option<&'a [[f64; 3]]>,
}

impl CellsIn<'_> {
    /// Whether the array lengths agree with `adj` (n + 1 offsets, every per-vertex array
    /// n long, every per-slot array one per slot) and [`fits`] holds: with the vertex
    /// indices of the rows below n (an invariant of every `Csr` this crate builds),
    /// that is what [`cells_block`] needs to stay in bounds.
    pub fn in_bounds(&self) -> bool {
        let n = self.cur_pos.len();
        let slots = self.adj.items.len();
        self.adj.offsets.len() == n + 1
            && self.adj.offsets.last() == Some(&slots)
            && (self.folded.is_some() || self.rest_pos.len() == n)
            && self.w.len() == slots
            && self.folded.is_none_or(|f| f.len() == slots)
            && self.edges.start.len() == n + 1
            && fits(self.adj, n)
    }
}

/// What [`cells_block`] adds up besides the covariances.
pub struct BlockOut<'a> {
    /// `Σ w ‖d‖²` over each lane's terms.
    pub cur_sq: &'a mut [f64; LANES],
    /// `Σ_{j > i} ((l − l′)/l)²` per lane (`EdgeLengths::vertex_sum`).
    pub edge_sum: &'a mut [f64; LANES],
}

/// Positions `p[index]` (n × 3 at `base`) of the live lanes of `index` (3 × vertex).
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn gather3(base: *const f64, index: __m256i, live: __mmask8) -> [__m512d; 3] {
    let zero = _mm512_setzero_pd();
    // SAFETY: the caller passes indices 3v, v < n, in its live lanes.
    unsafe {
        [
            _mm512_mask_i32gather_pd::<8>(zero, live, index, base),
            _mm512_mask_i32gather_pd::<8>(zero, live, index, base.add(1)),
            _mm512_mask_i32gather_pd::<8>(zero, live, index, base.add(2)),
        ]
    }
}

/// Adds `w (c_a − c_b)(p_a − p_b)ᵀ` to `acc` and `w ‖c_a − c_b‖²` to `sq` in the live
/// lanes (`local::accumulate_edge`, lane-wise); returns `c_a − c_b`.
#[inline]
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
fn add_edge(
    acc: &mut [__m512d; 9],
    sq: &mut __m512d,
    live: __mmask8,
    w: __m512d,
    pa: &[__m512d; 3],
    pb: &[__m512d; 3],
    ca: &[__m512d; 3],
    cb: &[__m512d; 3],
) -> [__m512d; 3] {
    let e = [
        _mm512_sub_pd(pa[0], pb[0]),
        _mm512_sub_pd(pa[1], pb[1]),
        _mm512_sub_pd(pa[2], pb[2]),
    ];
    let d = [
        _mm512_sub_pd(ca[0], cb[0]),
        _mm512_sub_pd(ca[1], cb[1]),
        _mm512_sub_pd(ca[2], cb[2]),
    ];
    let f = [
        _mm512_mul_pd(w, d[0]),
        _mm512_mul_pd(w, d[1]),
        _mm512_mul_pd(w, d[2]),
    ];
    for r in 0..3 {
        for s in 0..3 {
            let a = &mut acc[r * 3 + s];
            *a = _mm512_mask_add_pd(*a, live, *a, _mm512_mul_pd(f[r], e[s]));
        }
    }
    let t = _mm512_add_pd(_mm512_mul_pd(f[0], d[0]), _mm512_mul_pd(f[1], d[1]));
    let t = _mm512_add_pd(t, _mm512_mul_pd(f[2], d[2]));
    *sq = _mm512_mask_add_pd(*sq, live, *sq, t);
    d
}

/// Adds `(c_i − c_j) fᵀ` to `acc` and `w ‖c_i − c_j‖²` to `sq` in the live lanes
/// (`RimsCells::cell`, lane-wise); returns `c_i − c_j`.
#[inline]
#[target_feature(enable = "avx512f")]
fn add_folded(
    acc: &mut [__m512d; 9],
    sq: &mut __m512d,
    live: __mmask8,
    w: __m512d,
    f: &[__m512d; 3],
    ci: &[__m512d; 3],
    cj: &[__m512d; 3],
) -> [__m512d; 3] {
    let d = [
        _mm512_sub_pd(ci[0], cj[0]),
        _mm512_sub_pd(ci[1], cj[1]),
        _mm512_sub_pd(ci[2], cj[2]),
    ];
    for r in 0..3 {
        for s in 0..3 {
            let a = &mut acc[r * 3 + s];
            *a = _mm512_mask_add_pd(*a, live, *a, _mm512_mul_pd(d[r], f[s]));
        }
    }
    let g = [
        _mm512_mul_pd(w, d[0]),
        _mm512_mul_pd(w, d[1]),
        _mm512_mul_pd(w, d[2]),
    ];
    let t = _mm512_add_pd(_mm512_mul_pd(g[0], d[0]), _mm512_mul_pd(g[1], d[1]));
    let t = _mm512_add_pd(t, _mm512_mul_pd(g[2], d[2]));
    *sq = _mm512_mask_add_pd(*sq, live, *sq, t);
    d
}

/// For the vertices `start .. start + count` (`count ≤ LANES`, lane `l` is vertex
/// `start + l`), writes the covariance `m[entry][l]` (row-major entries) of each cell:
/// `Σ_j w_ij (c_i − c_j)(p_i − p_j)ᵀ` over the spokes, or with `input.folded`
/// `Σ_j (c_i − c_j) f_ijᵀ`; `out.cur_sq[l]` (`Σ_j w_ij ‖c_i − c_j‖²`) and `out.edge_sum[l]`
/// likewise. Lanes from `count` on get zeros.
///
/// # Safety
/// The CPU must support AVX-512F, [`CellsIn::in_bounds`] must hold, and the rows of
/// `adj` must hold vertex indices below n (as every `Csr` of the solver does).
#[target_feature(enable = "avx512f")]
pub unsafe fn cells_block(
    input: &CellsIn<'_>,
    start: usize,
    count: usize,
    m: &mut Block,
    out: BlockOut<'_>,
) {
    let CellsIn {
        rest_pos,
        cur_pos,
        adj,
        w,
        edges,
        folded,
    } = *input;
    let rest = rest_pos.as_ptr().cast::<f64>();
    let cur = cur_pos.as_ptr().cast::<f64>();
    let items = adj.items.as_ptr().cast::<i32>();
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
        // the lanes whose slot exists, at offsets below 3 `adj.items.len()` and 3n (`fits`).
        unsafe {
            let off = _mm512_loadu_si512(off.as_ptr().cast());
            let len = _mm512_loadu_si512(len.as_ptr().cast());
            let upper = _mm512_loadu_si512(upper.as_ptr().cast());
            let inv_base = _mm512_loadu_si512(inv_base.as_ptr().cast());
            let own = _mm256_loadu_si256(own.as_ptr().cast());
            let all = 0xff;
            let pi = if folded.is_none() {
                gather3(rest, own, all)
            } else {
                [_mm512_setzero_pd(); 3]
            };
            let ci = gather3(cur, own, all);
            let zero = _mm512_setzero_pd();
            let one = _mm512_set1_pd(1.0);
            let mut acc = [zero; 9];
            let mut sq = zero;
            let mut esum = zero;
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
                let wk = _mm512_mask_i32gather_pd::<8>(zero, live, pos, w.as_ptr());
                let cj = gather3(cur, j3, live);
                let d = match folded {
                    None => {
                        let pj = gather3(rest, j3, live);
                        add_edge(&mut acc, &mut sq, live, wk, &pi, &pj, &ci, &cj)
                    }
                    Some(folded) => {
                        let pos3 = _mm256_add_epi32(_mm256_add_epi32(pos, pos), pos);
                        let f = gather3(folded.as_ptr().cast(), pos3, live);
                        add_folded(&mut acc, &mut sq, live, wk, &f, &ci, &cj)
                    }
                };
                let up = _mm512_mask_cmpge_epi32_mask(live16, kk, upper) as __mmask8;
                if up != 0 {
                    let at = _mm512_castsi512_si256(_mm512_add_epi32(inv_base, kk));
                    let inv = _mm512_mask_i32gather_pd::<8>(zero, up, at, edges.inv_len.as_ptr());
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
