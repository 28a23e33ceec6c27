//! The local step: per-vertex covariances, best-fit rotations (batched SVD) and the
//! energy of the current shape with those rotations.
//!
//! Work is split into fixed chunks of [`CHUNK`] vertices (or triangles), see
//! [`crate::chunks`]. Blocks whose cells are all constrained are skipped while the
//! targets stay ([`FixedBlocks`]), and the edge-length error is summed on the way
//! ([`EdgeLengths`]).

use crate::chunks::CHUNK;
#[cfg(feature = "parallel")]
use crate::chunks::for_chunks_with;
use crate::edge_lengths::EdgeLengths;
use crate::fixed_blocks::FixedBlocks;
use crate::rims::{self, Folded};
use crate::svd3::{self, Block, LANES};
use crate::topology::Csr;

/// Rest-shape data of the spokes local step.
#[derive(Clone, Debug, Default)]
pub struct SpokesRest {
    /// `Σ_j w_ij ‖p_i − p_j‖²` per vertex, length n.
    pub rest_sq: Vec<f64>,
}

impl SpokesRest {
    /// Precomputes the rest terms.
    pub fn new(rest_pos: &[[f64; 3]], adj: &Csr, w: &[f64]) -> Self {
        let rest_sq = (0..rest_pos.len())
            .map(|i| {
                let pi = rest_pos[i];
                adj.range(i)
                    .map(|k| {
                        let pj = rest_pos[adj.items[k] as usize];
                        let e = [pi[0] - pj[0], pi[1] - pj[1], pi[2] - pj[2]];
                        w[k] * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
                    })
                    .sum()
            })
            .collect();
        Self { rest_sq }
    }
}

/// Fits rotations `r` for a block of `count ≤ LANES` matrices `m`, stores them in `rot`
/// when given, and returns `Σ q − 2 tr(Rᵀ M)` over the block, each term clamped at 0 when
/// `clamp` (cells whose energy is a sum of squares).
#[inline(always)]
fn finish_block(
    m: &Block,
    q: &[f64; LANES],
    count: usize,
    r: &mut Block,
    rot: Option<&mut [[f64; 9]]>,
    clamp: bool,
) -> f64 {
    svd3::rotations_block(m, r);
    if let Some(rot) = rot {
        for (lane, out) in rot.iter_mut().enumerate().take(count) {
            for k in 0..9 {
                out[k] = r[k][lane];
            }
        }
    }
    let mut energy = 0.0;
    for lane in 0..count {
        let mut tr = 0.0;
        for k in 0..9 {
            tr += r[k][lane] * m[k][lane];
        }
        // A cell's energy is a sum of squares; clamp the rounding of the expansion (and
        // keep a NaN a NaN, so that an overflowed shape shows in the energy).
        let e = q[lane] - 2.0 * tr;
        energy += if clamp && e < 0.0 { 0.0 } else { e };
    }
    energy
}

/// What a spokes local pass reads besides the current shape (internal numbering): the
/// rest shape (n × 3, model units), the adjacency and its weights, the cells' rest
/// terms and the rest edge lengths.
#[derive(Clone, Copy)]
pub struct SpokesInput<'a> {
    /// Rest positions, n × 3.
    pub rest_pos: &'a [[f64; 3]],
    /// One-ring adjacency.
    pub adj: &'a Csr,
    /// Weight per adjacency slot.
    pub w: &'a [f64],
    /// The cells' rest terms.
    pub rest: &'a SpokesRest,
    /// Rest edge lengths (for the edge-length error).
    pub edges: &'a EdgeLengths,
}

/// What a spokes-and-rims local pass reads besides the current shape (internal
/// numbering).
#[derive(Clone, Copy)]
pub struct RimsInput<'a> {
    /// One-ring adjacency.
    pub adj: &'a Csr,
    /// Weight per adjacency slot (the spokes of the cells).
    pub w: &'a [f64],
    /// The folded rest edges of the rims (see [`crate::rims`]).
    pub folded: &'a Folded,
    /// Rest edge lengths (for the edge-length error).
    pub edges: &'a EdgeLengths,
}

/// Where a local pass writes besides its sink: the rotations (when the sink asks for
/// them, see [`BlockSink::needs_rot`]; n entries, row-major), the per-chunk partial
/// sums, and the fixed blocks' cache.
pub struct PassOutput<'a> {
    /// Fitted rotations, n entries.
    pub rot: &'a mut [[f64; 9]],
    /// One partial sum per chunk (see [`crate::chunks`]).
    pub partials: &'a mut [LocalSums],
    /// Rotations and energies of the blocks of constrained cells.
    pub fixed: &'a mut FixedBlocks,
}

/// Spokes local step: for every vertex i, `M_i = Σ_j w_ij e'_ij e_ijᵀ`
/// (`e = rest_i − rest_j`, `e' = cur_i − cur_j`), `rot[i] = best rotation of M_i`
/// (row-major), and returns the energy `Σ_i Σ_j w_ij ‖e'_ij − R_i e_ij‖²`. With
/// `use_cache`, the blocks of `fixed` keep their rotations and energies (see
/// [`FixedBlocks`]).
pub fn spokes(
    input: SpokesInput<'_>,
    cur_pos: &[[f64; 3]],
    out: PassOutput<'_>,
    use_cache: bool,
    sink: &mut dyn BlockSink,
) -> LocalSums {
    let cells = SpokesCells {
        rest_pos: input.rest_pos,
        cur_pos,
        adj: input.adj,
        w: input.w,
        edges: input.edges,
    };
    let PassOutput {
        rot,
        partials,
        fixed,
    } = out;
    local_pass(
        rot,
        partials,
        fixed,
        use_cache,
        &input.rest.rest_sq,
        cells,
        sink,
    )
}

/// What [`spokes_covariances`] writes, per vertex i: `cov[slot[i]] = M_i =
/// Σ_j w_ij e'_ij e_ijᵀ` (row-major), `sq[slot[i]] = Σ_j w_ij (‖e'_ij‖² + ‖e_ij‖²)` (the
/// cell's energy with rotation R is `sq − 2⟨R, M_i⟩`), and, when given, `lap_cur[i] =
/// (L x)_i = Σ_j w_ij e'_ij` (the graph Laplacian of the current shape; for the gradient,
/// see [`crate::rhs::Residual`]). Each has length n; `slot` is a permutation of `0..n`.
pub struct CovarianceOut<'a> {
    /// The spokes covariances, row-major, at `slot[i]`.
    pub cov: &'a mut [[f64; 9]],
    /// The cells' sums of squares, at `slot[i]`.
    pub sq: &'a mut [f64],
    /// Where vertex i's entries of `cov` and `sq` go.
    pub slot: &'a [u32],
    /// `(L x)_i` in vertex order (model units), when asked for.
    pub lap_cur: Option<&'a mut [[f64; 3]]>,
}

/// The spokes cells without their rotations (the first half of the smooth-rotations
/// local step, [`crate::smooth_rotations`]) into `out` (see [`CovarianceOut`]). Returns
/// the edge-length error sum. Each covariance and sum of squares has the bits of
/// [`spokes`]'s (its scalar path; the AVX-512 path gives the same bits), and `L x` those of
/// [`crate::rhs::Rhs::gather_spokes`]'s residual at `cur_pos`.
///
/// With `cache`, a [`FixedBlocks`] and whether it is valid: its fixed blocks keep their
/// entries of `out` and their edge-length error from the last pass when it is valid (that
/// pass must have seen the constrained vertices where they are now), and store their
/// error when it is not. Without, every block is computed.
pub fn spokes_covariances(
    input: SpokesInput<'_>,
    cur_pos: &[[f64; 3]],
    out: CovarianceOut<'_>,
    cache: Option<(&mut FixedBlocks, bool)>,
) -> f64 {
    let n = out.cov.len();
    assert!(
        out.sq.len() == n
            && out.slot.len() == n
            && out.slot.iter().all(|&s| (s as usize) < n)
            && out.lap_cur.as_ref().is_none_or(|l| l.len() == n)
    );
    #[cfg(target_arch = "x86_64")]
    if crate::lanes::use_avx2() {
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { covariances_avx2(input, cur_pos, out, cache) };
    }
    covariances(input, cur_pos, out, cache)
}

/// [`covariances`] compiled for AVX2 (the same IEEE operations without FMA, so the same
/// bits).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn covariances_avx2(
    input: SpokesInput<'_>,
    cur_pos: &[[f64; 3]],
    out: CovarianceOut<'_>,
    cache: Option<(&mut FixedBlocks, bool)>,
) -> f64 {
    covariances(input, cur_pos, out, cache)
}

/// The body of [`spokes_covariances`]: block by block of [`LANES`] vertices (the fixed
/// blocks' granularity), the edge-length errors summed per block, then over blocks.
#[inline(always)]
fn covariances(
    input: SpokesInput<'_>,
    cur_pos: &[[f64; 3]],
    out: CovarianceOut<'_>,
    mut cache: Option<(&mut FixedBlocks, bool)>,
) -> f64 {
    let SpokesInput {
        rest_pos,
        adj,
        w,
        rest,
        edges,
    } = input;
    let CovarianceOut {
        cov,
        sq,
        slot,
        mut lap_cur,
    } = out;
    let n = cov.len();
    let mut edge_error_sum = 0.0;
    for (b, start) in (0..n).step_by(LANES).enumerate() {
        let fixed = match &mut cache {
            Some((blocks, valid)) if blocks.fixed[b] => {
                if *valid {
                    edge_error_sum += blocks.sums[b].edge_error_sum;
                    continue;
                }
                Some(&mut blocks.sums[b])
            }
            _ => None,
        };
        let mut block_error = 0.0;
        for i in start..(start + LANES).min(n) {
            let mut acc = [0.0; 9];
            let mut cur_sq = 0.0;
            let mut lap = [0.0; 3];
            // `L x` is summed even when not asked for (energy queries, which are rare): a
            // second instance of the cell loop for them made the local step 2.5 % slower.
            spokes_cell::<true>(
                rest_pos,
                cur_pos,
                adj,
                w,
                i,
                &mut acc,
                &mut cur_sq,
                &mut lap,
            );
            block_error += edges.vertex_sum(cur_pos, adj, i);
            let s = slot[i] as usize;
            cov[s] = acc;
            sq[s] = cur_sq + rest.rest_sq[i];
            if let Some(l) = lap_cur.as_deref_mut() {
                l[i] = lap;
            }
        }
        if let Some(sums) = fixed {
            sums.edge_error_sum = block_error;
        }
        edge_error_sum += block_error;
    }
    edge_error_sum
}

/// Vertex i's cell: its covariance (row-major 3x3), `Σ w·|d|²` over its terms, and its
/// edge-length error sum (see [`EdgeLengths::vertex_sum`]).
trait Cells {
    /// Whether the cells are folded spokes-and-rims cells (see [`crate::rims`]): their
    /// `Σ w·|d|²` is scaled by [`rims::CUR_SQ_SCALE`], and their energies are not each a
    /// sum of squares (only the total is clamped at 0).
    const FOLDED: bool = false;

    fn cell(&self, i: usize) -> ([f64; 9], f64, f64);

    /// The cells of vertices `start .. start + count` (`count ≤ LANES`): covariances into
    /// `m[entry][lane]` and `Σ w·|d|²` into `cur_sq[lane]` (zeros from lane `count` on);
    /// returns the block's edge-length error sum, lane sums added in lane order. `WIDE`:
    /// the caller runs with AVX-512F enabled (it may use kernels that need it).
    #[inline(always)]
    fn block<const WIDE: bool>(
        &self,
        start: usize,
        count: usize,
        m: &mut Block,
        cur_sq: &mut [f64; LANES],
    ) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if let Some(e) = wide_block::<WIDE>(&self.wide_input(), start, count, m, cur_sq) {
            return e;
        }
        scalar_block(self, start, count, m, cur_sq)
    }

    /// What the AVX-512 kernel reads for these cells.
    #[cfg(target_arch = "x86_64")]
    fn wide_input(&self) -> crate::cells_x8::CellsIn<'_>;
}

/// [`Cells::block`] one [`Cells::cell`] at a time.
#[inline(always)]
fn scalar_block<C: Cells + ?Sized>(
    cells: &C,
    start: usize,
    count: usize,
    m: &mut Block,
    cur_sq: &mut [f64; LANES],
) -> f64 {
    let mut edge_error_sum = 0.0;
    for lane in 0..LANES {
        let mut acc = [0.0; 9];
        cur_sq[lane] = 0.0;
        if lane < count {
            let edge_sum;
            (acc, cur_sq[lane], edge_sum) = cells.cell(start + lane);
            edge_error_sum += edge_sum;
        }
        for k in 0..9 {
            m[k][lane] = acc[k];
        }
    }
    edge_error_sum
}

/// [`Cells::block`] by the AVX-512 kernel (`None` where it does not apply: `WIDE` false,
/// or indices beyond its 32-bit offsets). Returns the block's edge-length error sum, lane
/// sums added in lane order as [`scalar_block`] does.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn wide_block<const WIDE: bool>(
    input: &crate::cells_x8::CellsIn<'_>,
    start: usize,
    count: usize,
    m: &mut Block,
    cur_sq: &mut [f64; LANES],
) -> Option<f64> {
    if !WIDE || !input.in_bounds() {
        return None;
    }
    let mut edge_sum = [0.0; LANES];
    let out = crate::cells_x8::BlockOut {
        cur_sq,
        edge_sum: &mut edge_sum,
    };
    // SAFETY: `WIDE` says the CPU has AVX-512F; the lengths were checked just above
    // (`in_bounds`), and the crate's adjacency (a private type, built from validated
    // triangles) only holds vertex indices below n.
    unsafe { crate::cells_x8::cells_block(input, start, count, m, out) };
    Some(edge_sum[..count].iter().fold(0.0, |s, &e| s + e))
}

/// The cells of the spokes energy.
struct SpokesCells<'a> {
    rest_pos: &'a [[f64; 3]],
    cur_pos: &'a [[f64; 3]],
    adj: &'a Csr,
    w: &'a [f64],
    edges: &'a EdgeLengths,
}

impl Cells for SpokesCells<'_> {
    #[inline(always)]
    fn cell(&self, i: usize) -> ([f64; 9], f64, f64) {
        let mut acc = [0.0; 9];
        let mut cur_sq = 0.0;
        let (cur_pos, adj) = (self.cur_pos, self.adj);
        spokes_cell::<false>(
            self.rest_pos,
            cur_pos,
            adj,
            self.w,
            i,
            &mut acc,
            &mut cur_sq,
            &mut [0.0; 3],
        );
        (acc, cur_sq, self.edges.vertex_sum(cur_pos, adj, i))
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn wide_input(&self) -> crate::cells_x8::CellsIn<'_> {
        crate::cells_x8::CellsIn {
            rest_pos: self.rest_pos,
            cur_pos: self.cur_pos,
            adj: self.adj,
            w: self.w,
            edges: self.edges,
            folded: None,
        }
    }
}

/// Whether `local_pass` (through [`spokes`] and [`spokes_and_rims`]) feeds its
/// [`BlockSink`]: only when it runs serially, without the `parallel` feature (a sink
/// that adds into shared rows cannot run on several threads).
pub const FEEDS_SINK: bool = cfg!(not(feature = "parallel"));

/// Receives each block's rotations as soon as the local pass has fitted them, while the
/// block's rows are still in cache (see [`FEEDS_SINK`]).
pub trait BlockSink {
    /// `r` holds the rotations of vertices `start .. start + count` (internal numbering)
    /// in struct-of-arrays layout, `r[entry][lane]` (row-major entries). Called in
    /// increasing `start` order for every block the pass computes; the fixed blocks that
    /// it keeps from the cache are left out.
    fn block(&mut self, start: usize, r: &Block, count: usize);
    /// Whether the pass must also store the rotations in `rot` (false when the sink is
    /// their only consumer).
    fn needs_rot(&self) -> bool {
        true
    }
}

/// A [`BlockSink`] that does nothing (the parallel passes, whose right-hand side is
/// assembled afterwards).
#[cfg(feature = "parallel")]
pub struct NoSink;

#[cfg(feature = "parallel")]
impl BlockSink for NoSink {
    fn block(&mut self, _start: usize, _r: &Block, _count: usize) {}
}

/// What one local pass adds up besides the rotations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LocalSums {
    /// The energy `Σ_i Σ_j w_ij ‖e'_ij − R_i e_ij‖²` (or its spokes-and-rims form).
    pub energy: f64,
    /// `Σ ((l − l′)/l)²` over the undirected edges with non-zero rest length (see
    /// [`EdgeLengths`]).
    pub edge_error_sum: f64,
}

impl std::ops::Add for LocalSums {
    type Output = LocalSums;
    fn add(self, o: LocalSums) -> LocalSums {
        LocalSums {
            energy: self.energy + o.energy,
            edge_error_sum: self.edge_error_sum + o.edge_error_sum,
        }
    }
}

/// The local step's skeleton, over fixed chunks: `cells` gives each vertex's covariance,
/// `Σ w·|d|²` and edge-length error sum; fills `rot` and returns the sums. With
/// `use_cache`, fixed blocks are skipped (rotations and sums from the last pass);
/// otherwise their sums are stored. `sink` gets every computed block when
/// [`FEEDS_SINK`].
fn local_pass<C>(
    rot: &mut [[f64; 9]],
    partials: &mut [LocalSums],
    fixed: &mut FixedBlocks,
    use_cache: bool,
    rest_sq: &[f64],
    cells: C,
    sink: &mut dyn BlockSink,
) -> LocalSums
where
    C: Cells + Sync,
{
    let pass = Pass {
        is_fixed: &fixed.fixed,
        use_cache,
        rest_sq,
        cells,
    };
    #[cfg(feature = "parallel")]
    {
        let _ = sink;
        for_chunks_with(rot, &mut fixed.sums, BLOCKS, partials, |c, r, s| {
            pass.chunk::<false>(c, r, s, &mut NoSink)
        });
    }
    #[cfg(not(feature = "parallel"))]
    {
        #[cfg(target_arch = "x86_64")]
        let (wide, avx2) = (crate::lanes::use_avx512f(), crate::lanes::use_avx2());
        #[cfg(not(target_arch = "x86_64"))]
        let (wide, avx2) = (false, false);
        if wide {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU supports AVX-512F, checked just above.
            unsafe {
                pass.all_avx512(rot, &mut fixed.sums, partials, sink)
            };
        } else if avx2 {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe {
                pass.all_avx2(rot, &mut fixed.sums, partials, sink)
            };
        } else {
            pass.all::<false>(rot, &mut fixed.sums, partials, sink);
        }
    }
    let sums = partials.iter().fold(LocalSums::default(), |a, &b| a + b);
    if C::FOLDED && sums.energy < 0.0 {
        // Rounding below zero near a rigid motion (a NaN stays a NaN).
        LocalSums {
            energy: 0.0,
            ..sums
        }
    } else {
        sums
    }
}

/// Blocks per chunk.
const BLOCKS: usize = CHUNK / LANES;

/// One local pass's inputs besides the arrays it fills.
struct Pass<'a, C> {
    is_fixed: &'a [bool],
    use_cache: bool,
    rest_sq: &'a [f64],
    cells: C,
}

impl<C: Cells> Pass<'_, C> {
    /// All chunks in order (serial builds).
    #[cfg(not(feature = "parallel"))]
    #[inline(always)]
    fn all<const WIDE: bool>(
        &self,
        rot: &mut [[f64; 9]],
        cache: &mut [LocalSums],
        partials: &mut [LocalSums],
        sink: &mut dyn BlockSink,
    ) {
        let chunks = rot.chunks_mut(CHUNK).zip(cache.chunks_mut(BLOCKS));
        for (c, ((r, s), p)) in chunks.zip(partials.iter_mut()).enumerate() {
            *p = self.chunk::<WIDE>(c, r, s, sink);
        }
    }

    /// [`Pass::all`] compiled for AVX-512 (three-operand forms and twice the registers:
    /// fewer copies and spills than the SSE2 baseline; 3–7 % less time per iteration in
    /// interleaved runs). The same IEEE operations without FMA contraction, so the same
    /// bits.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[cfg(all(target_arch = "x86_64", not(feature = "parallel")))]
    #[target_feature(enable = "avx512f")]
    unsafe fn all_avx512(
        &self,
        rot: &mut [[f64; 9]],
        cache: &mut [LocalSums],
        partials: &mut [LocalSums],
        sink: &mut dyn BlockSink,
    ) {
        self.all::<true>(rot, cache, partials, sink);
    }

    /// [`Pass::all`] compiled for AVX2, on CPUs without AVX-512 (the same IEEE
    /// operations without FMA, so the same bits).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(all(target_arch = "x86_64", not(feature = "parallel")))]
    #[target_feature(enable = "avx2")]
    unsafe fn all_avx2(
        &self,
        rot: &mut [[f64; 9]],
        cache: &mut [LocalSums],
        partials: &mut [LocalSums],
        sink: &mut dyn BlockSink,
    ) {
        self.all::<false>(rot, cache, partials, sink);
    }

    /// Chunk `c`: its rotations `rot_chunk` and the fixed blocks' cache `cache`; returns
    /// the chunk's sums.
    #[inline(always)]
    fn chunk<const WIDE: bool>(
        &self,
        c: usize,
        rot_chunk: &mut [[f64; 9]],
        cache: &mut [LocalSums],
        sink: &mut dyn BlockSink,
    ) -> LocalSums {
        let base = c * CHUNK;
        let mut m: Block = [[0.0; LANES]; 9];
        let mut r: Block = [[0.0; LANES]; 9];
        let mut q = [0.0; LANES];
        let mut sums = LocalSums::default();
        let store_rot = sink.needs_rot();
        for (b, (rot_block, cached)) in rot_chunk.chunks_mut(LANES).zip(cache).enumerate() {
            let fixed_block = self.is_fixed[c * BLOCKS + b];
            if fixed_block && self.use_cache {
                sums = sums + *cached;
                continue;
            }
            let start = base + b * LANES;
            let count = rot_block.len();
            let edge_error_sum = self.cells.block::<WIDE>(start, count, &mut m, &mut q);
            for (lane, q) in q.iter_mut().enumerate().take(count) {
                *q = if C::FOLDED {
                    rims::CUR_SQ_SCALE * *q + self.rest_sq[start + lane]
                } else {
                    *q + self.rest_sq[start + lane]
                };
            }
            let store = if store_rot {
                Some(&mut *rot_block)
            } else {
                None
            };
            let block = LocalSums {
                energy: finish_block(&m, &q, count, &mut r, store, !C::FOLDED),
                edge_error_sum,
            };
            sink.block(start, &r, count);
            if fixed_block {
                *cached = block;
            }
            sums = sums + block;
        }
        sums
    }
}

/// Adds vertex i's spokes `Σ_j w_ij e'_ij e_ijᵀ` to `acc` and `Σ_j w_ij ‖e'_ij‖²` to
/// `cur_sq`, and with `LAP` `(L x)_i = Σ_j w_ij e'_ij` to `lap` (untouched otherwise).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn spokes_cell<const LAP: bool>(
    rest_pos: &[[f64; 3]],
    cur_pos: &[[f64; 3]],
    adj: &Csr,
    w: &[f64],
    i: usize,
    acc: &mut [f64; 9],
    cur_sq: &mut f64,
    lap: &mut [f64; 3],
) {
    let pi = rest_pos[i];
    let ci = cur_pos[i];
    let r = adj.range(i);
    for (&j, &wk) in adj.items[r.clone()].iter().zip(&w[r]) {
        let pj = rest_pos[j as usize];
        let cj = cur_pos[j as usize];
        accumulate_edge(acc, cur_sq, wk, pi, pj, ci, cj);
        if LAP {
            for d in 0..3 {
                lap[d] += wk * (ci[d] - cj[d]);
            }
        }
    }
}

/// Adds one weighted edge to a vertex's covariance `acc` (row-major 3x3, Σ w·d·eᵀ with
/// rest edge `e = p_a − p_b` and current edge `d = c_a − c_b`) and `w·|d|²` to `cur_sq`.
/// Shared by both energies so their arithmetic (and bits) stay identical.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn accumulate_edge(
    acc: &mut [f64; 9],
    cur_sq: &mut f64,
    w: f64,
    pa: [f64; 3],
    pb: [f64; 3],
    ca: [f64; 3],
    cb: [f64; 3],
) {
    let e = [pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]];
    let d = [ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]];
    let f = [w * d[0], w * d[1], w * d[2]];
    for r in 0..3 {
        for s in 0..3 {
            acc[r * 3 + s] += f[r] * e[s];
        }
    }
    *cur_sq += f[0] * d[0] + f[1] * d[1] + f[2] * d[2];
}

/// Spokes-and-rims local step: `M_i = Σ_{t∋i} Σ_k h_t,k e'_k e_kᵀ` over the three edges of
/// every triangle incident to i, `rot[i]` its best rotation, and returns the energy
/// `Σ_i Σ_{t∋i} Σ_k h_t,k ‖e'_k − R_i e_k‖²`, each cell from its spokes and the folded
/// rest edges `folded` (see [`crate::rims`]). `fixed`, `use_cache` and `sink` as in
/// [`spokes`].
pub fn spokes_and_rims(
    input: RimsInput<'_>,
    cur_pos: &[[f64; 3]],
    out: PassOutput<'_>,
    use_cache: bool,
    sink: &mut dyn BlockSink,
) -> LocalSums {
    let RimsInput {
        adj,
        w,
        folded,
        edges,
    } = input;
    let cells = RimsCells {
        cur_pos,
        adj,
        w,
        folded: &folded.edge,
        edges,
    };
    let PassOutput {
        rot,
        partials,
        fixed,
    } = out;
    local_pass(
        rot,
        partials,
        fixed,
        use_cache,
        &folded.rest_sq,
        cells,
        sink,
    )
}

/// The cells of the spokes-and-rims energy, folded onto the spokes.
struct RimsCells<'a> {
    cur_pos: &'a [[f64; 3]],
    adj: &'a Csr,
    w: &'a [f64],
    /// [`Folded::edge`].
    folded: &'a [[f64; 3]],
    edges: &'a EdgeLengths,
}

impl Cells for RimsCells<'_> {
    const FOLDED: bool = true;

    #[inline(always)]
    fn cell(&self, i: usize) -> ([f64; 9], f64, f64) {
        let (cur_pos, adj) = (self.cur_pos, self.adj);
        let mut acc = [0.0; 9];
        let mut cur_sq = 0.0;
        let ci = cur_pos[i];
        let r = adj.range(i);
        let slots = adj.items[r.clone()]
            .iter()
            .zip(&self.w[r.clone()])
            .zip(&self.folded[r]);
        for ((&j, &wk), f) in slots {
            let cj = cur_pos[j as usize];
            let d = [ci[0] - cj[0], ci[1] - cj[1], ci[2] - cj[2]];
            for r in 0..3 {
                for s in 0..3 {
                    acc[r * 3 + s] += d[r] * f[s];
                }
            }
            let g = [wk * d[0], wk * d[1], wk * d[2]];
            cur_sq += g[0] * d[0] + g[1] * d[1] + g[2] * d[2];
        }
        (acc, cur_sq, self.edges.vertex_sum(cur_pos, adj, i))
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn wide_input(&self) -> crate::cells_x8::CellsIn<'_> {
        crate::cells_x8::CellsIn {
            rest_pos: &[],
            cur_pos: self.cur_pos,
            adj: self.adj,
            w: self.w,
            edges: self.edges,
            folded: Some(self.folded),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::{EnergyKind, WeightKind};
    use crate::{svd3, topology, weights};

    /// The real-mesh corpus directory for a test of the corpus suite: `CACTUS_MESHES`
    /// (relative to the repository root), by default `../shared/meshes` beside the
    /// repository; `None` when it is missing, and the test returns early. Either way one
    /// line goes to stderr past the test harness's capture (scripts/test.sh counts them),
    /// as `tests/common/mod.rs` of the integration tests does.
    fn corpus() -> Option<std::path::PathBuf> {
        cactus_testdata::corpus()
    }

    /// bunny_3k from the corpus directory `dir`.
    fn bunny(dir: &std::path::Path) -> cactus_mesh::TriMesh {
        let path = dir.join("real/bunny_3k.off");
        cactus_mesh::load_path(&path)
            .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()))
            .mesh
    }

    /// The cactus demo model (generated in code; 4738 vertices, closed, irregular after
    /// its subdivision): the default suite's stand-in for bunny_3k.
    fn cactus_demo() -> cactus_mesh::TriMesh {
        cactus_mesh::demo::build("cactus")
            .expect("cactus demo")
            .mesh
    }

    /// Compares both paths of `cells.block` over vertices 0..n bitwise; returns the
    /// number of blocks with a non-zero edge error and covariance terms.
    fn compare_paths<C: Cells>(cells: &C, n: usize) -> usize {
        let mut blocks = 0;
        for start in (0..n).step_by(LANES) {
            let count = (n - start).min(LANES);
            let (mut m0, mut m1) = ([[f64::NAN; LANES]; 9], [[f64::NAN; LANES]; 9]);
            let (mut q0, mut q1) = ([f64::NAN; LANES], [f64::NAN; LANES]);
            let e0 = cells.block::<false>(start, count, &mut m0, &mut q0);
            let e1 = cells.block::<true>(start, count, &mut m1, &mut q1);
            let bits = |b: &Block| b.map(|row| row.map(f64::to_bits));
            assert_eq!(bits(&m0), bits(&m1), "covariances of block at {start}");
            let q_bits = |q: [f64; LANES]| q.map(f64::to_bits);
            assert_eq!(q_bits(q0), q_bits(q1), "Σ w|d|² at {start}");
            assert_eq!(e0.to_bits(), e1.to_bits(), "edge error at {start}");
            if e0 > 0.0 && q0[..count].iter().any(|&q| q != 0.0) {
                blocks += 1;
            }
        }
        blocks
    }

    /// A randomly displaced copy of `rest` (z stretched by 2).
    fn displaced(rest: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut rand = crate::test_rng::uniform(0x9e37_79b9_7f4a_7c15_u64);
        rest.iter()
            .map(|p| {
                [
                    p[0] + 0.1 * rand(),
                    p[1] + 0.1 * rand(),
                    2.0 * p[2] + 0.1 * rand(),
                ]
            })
            .collect()
    }

    /// Compares both paths of the spokes and the spokes-and-rims cells on `rest`, `tris`
    /// at a randomly displaced shape, with cotangent weights (negative ones included);
    /// returns the smaller number of non-trivial blocks.
    fn check_block_paths_agree(rest: &[[f64; 3]], tris: &[[u32; 3]]) -> usize {
        let n = rest.len();
        let adj = topology::adjacency(n, tris);
        let cur = displaced(rest);
        let edges = EdgeLengths::new(rest, &adj);
        let w = weights::build(rest, tris, &adj, EnergyKind::Spokes, WeightKind::Cotan).adjacency;
        let spokes = SpokesCells {
            rest_pos: rest,
            cur_pos: &cur,
            adj: &adj,
            w: &w,
            edges: &edges,
        };
        let blocks = compare_paths(&spokes, n);
        let wts = weights::build(
            rest,
            tris,
            &adj,
            EnergyKind::SpokesAndRims,
            WeightKind::Cotan,
        );
        let folded = Folded::new(rest, &adj, &wts.adjacency, tris, &wts.triangle);
        let cells = RimsCells {
            cur_pos: &cur,
            adj: &adj,
            w: &wts.adjacency,
            folded: &folded.edge,
            edges: &edges,
        };
        let rim_blocks = compare_paths(&cells, n);
        #[cfg(target_arch = "x86_64")]
        {
            // The wide path runs only on inputs whose lengths agree; the solver's do.
            assert!(spokes.wide_input().in_bounds());
            assert!(cells.wide_input().in_bounds());
            let short = SpokesCells {
                w: &w[..w.len() - 1],
                ..spokes
            };
            assert!(!short.wide_input().in_bounds(), "a short weight array");
            let fewer = SpokesCells {
                rest_pos: &rest[..n - 1],
                ..spokes
            };
            assert!(!fewer.wide_input().in_bounds(), "a short rest shape");
        }
        blocks.min(rim_blocks)
    }

    /// The AVX-512 gather kernels of the spokes and spokes-and-rims cells give the scalar
    /// path's bits on a real mesh (the corpus suite); see
    /// [`wide_cells_give_the_scalar_bits`] for the same on generated meshes.
    #[test]
    fn wide_cells_give_the_scalar_bits_on_a_real_mesh() {
        #[cfg(target_arch = "x86_64")]
        if !crate::lanes::use_avx512f() {
            eprintln!("no AVX-512F here: the wide path is never taken");
            return;
        }
        let Some(dir) = corpus() else { return };
        let mesh = bunny(&dir);
        let blocks = check_block_paths_agree(&mesh.positions, &mesh.triangles);
        assert!(blocks > 50);
    }

    /// The AVX-512 gather kernels of the spokes and spokes-and-rims cells give the scalar
    /// path's bits: on the cactus demo, and on a fan with a vertex of valence 40, a
    /// repeated vertex position (zero rest lengths), a repeated triangle (rims that do not
    /// fit on slots) and a partial last block.
    #[test]
    fn wide_cells_give_the_scalar_bits() {
        #[cfg(target_arch = "x86_64")]
        if !crate::lanes::use_avx512f() {
            eprintln!("no AVX-512F here: the wide path is never taken");
            return;
        }
        let mesh = cactus_demo();
        let blocks = check_block_paths_agree(&mesh.positions, &mesh.triangles);
        assert!(blocks > 50);
        // A fan around vertex 0 with rim 1..=40, the rim's vertex 7 repeated as 41.
        let mut rest = vec![[0.0, 0.0, 0.2]];
        for k in 0..40 {
            let a = k as f64 * std::f64::consts::TAU / 40.0;
            rest.push([a.cos(), a.sin(), 0.1 * (3.0 * a).sin()]);
        }
        rest.push(rest[7]);
        let mut tris: Vec<[u32; 3]> = (0..40u32).map(|k| [0, 1 + k, 1 + (k + 1) % 40]).collect();
        tris.push([7, 41, 8]);
        tris.push([0, 1, 2]);
        let blocks = check_block_paths_agree(&rest, &tris);
        assert_eq!(blocks, 2);
    }

    /// Triangles of `mesh`, with every ninth one reversed and a fin (three triangles on
    /// one edge) and a triangle with a repeated vertex added.
    fn awkward(mesh: cactus_mesh::TriMesh) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut rest = mesh.positions;
        let mut tris: Vec<[u32; 3]> = mesh
            .triangles
            .iter()
            .enumerate()
            .map(|(t, &[a, b, c])| if t % 9 == 4 { [a, c, b] } else { [a, b, c] })
            .collect();
        let [a, b, _] = tris[100];
        let (pa, pb) = (rest[a as usize], rest[b as usize]);
        rest.push([
            0.5 * (pa[0] + pb[0]) + 0.01,
            0.5 * (pa[1] + pb[1]) - 0.02,
            0.5 * (pa[2] + pb[2]) + 0.03,
        ]);
        tris.push([a, b, rest.len() as u32 - 1]);
        let [c, d, e] = tris[200];
        tris.push([c, c, d]);
        tris.push([e, d, c]);
        (rest, tris)
    }

    /// The folded spokes-and-rims cells are the per-triangle cells, on bunny_3k made
    /// awkward (the corpus suite).
    #[test]
    fn folded_cells_are_the_per_triangle_cells_on_a_real_mesh() {
        let Some(dir) = corpus() else { return };
        check_folded_cells_are_the_per_triangle_cells(awkward(bunny(&dir)));
    }

    /// The same on the cactus demo made awkward (always).
    #[test]
    fn folded_cells_are_the_per_triangle_cells() {
        check_folded_cells_are_the_per_triangle_cells(awkward(cactus_demo()));
    }

    /// The folded spokes-and-rims cells are the per-triangle cells: every covariance is
    /// `Σ_{t∋i} Σ_(a,b) h (c_a − c_b)(p_a − p_b)ᵀ` to rounding, and the energies add up to
    /// `Σ_i Σ_{t∋i} Σ_(a,b) h ‖(c_a − c_b) − R_i (p_a − p_b)‖²` with each cell's best
    /// rotation, on a mesh that is not consistently oriented and not manifold.
    fn check_folded_cells_are_the_per_triangle_cells((rest, tris): (Vec<[f64; 3]>, Vec<[u32; 3]>)) {
        let n = rest.len();
        let adj = topology::adjacency(n, &tris);
        let cur = displaced(&rest);
        let edges = EdgeLengths::new(&rest, &adj);
        let wts = weights::build(
            &rest,
            &tris,
            &adj,
            EnergyKind::SpokesAndRims,
            WeightKind::CotanClamped,
        );
        let folded = Folded::new(&rest, &adj, &wts.adjacency, &tris, &wts.triangle);
        let cells = RimsCells {
            cur_pos: &cur,
            adj: &adj,
            w: &wts.adjacency,
            folded: &folded.edge,
            edges: &edges,
        };
        let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        // The cells of each vertex: (triangle, edge) pairs of its triangles; a triangle
        // with a repeated vertex has no rim (its edges at i count as spokes only).
        let mut cell_terms: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
        for (t, tri) in tris.iter().enumerate() {
            let repeated = tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2];
            let mut corners = tri.to_vec();
            corners.sort_unstable();
            corners.dedup();
            for &i in &corners {
                for k in 0..3 {
                    let (a, b) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
                    if a != b && (!repeated || a == i || b == i) {
                        cell_terms[i as usize].push((t, k));
                    }
                }
            }
        }
        let edge_of = |t: usize, k: usize| {
            let tri = tris[t];
            let (a, b) = (tri[(k + 1) % 3] as usize, tri[(k + 2) % 3] as usize);
            (
                sub(cur[a], cur[b]),
                sub(rest[a], rest[b]),
                wts.triangle[t][k],
            )
        };
        let (mut got_energy, mut want_energy, mut scale) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let mut want = [0.0; 9];
            for &(t, k) in &cell_terms[i] {
                let (d, e, h) = edge_of(t, k);
                for r in 0..3 {
                    for s in 0..3 {
                        want[r * 3 + s] += h * d[r] * e[s];
                    }
                }
            }
            let (m, cur_sq, _) = cells.cell(i);
            let size = want.iter().fold(0.0f64, |s, x| s.max(x.abs()));
            for k in 0..9 {
                assert!(
                    (m[k] - want[k]).abs() <= 1e-12 * size,
                    "vertex {i}: {m:?} against {want:?}"
                );
            }
            let r = svd3::best_rotation(&m);
            let tr: f64 = (0..9).map(|k| r[k] * m[k]).sum();
            got_energy += rims::CUR_SQ_SCALE * cur_sq - 2.0 * tr + folded.rest_sq[i];
            for &(t, k) in &cell_terms[i] {
                let (d, e, h) = edge_of(t, k);
                let re = [
                    r[0] * e[0] + r[1] * e[1] + r[2] * e[2],
                    r[3] * e[0] + r[4] * e[1] + r[5] * e[2],
                    r[6] * e[0] + r[7] * e[1] + r[8] * e[2],
                ];
                let x = sub(d, re);
                want_energy += h * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
                scale += h * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            }
        }
        assert!(want_energy > 1e-3 * scale, "a real deformation");
        assert!(
            (got_energy - want_energy).abs() <= 1e-10 * scale,
            "energy {got_energy} against {want_energy}"
        );
    }
}
