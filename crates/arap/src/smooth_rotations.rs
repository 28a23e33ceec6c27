//! The local step of the smooth-rotations energy ([`EnergyKind::SmoothRotations`]):
//! smoothed-rotation ARAP (Levi & Gotsman 2014, "Smooth Rotation Enhanced
//! As-Rigid-As-Possible Mesh Animation"; CGAL's `SRE_ARAP`).
//!
//! # The energy
//! `E(x, R) = Σ_i [ Σ_{j∈N(i)} w_ij ‖e'_ij − R_i e_ij‖² ] + α·A·Σ_i Σ_{j∈N(i)} b_ij ‖R_i − R_j‖²_F`
//! with the spokes energy's cells and weights, `A` the rest surface area, `α` the
//! smoothness and `b_ij = (1/d_i + 1/d_j)/4` (`d_i`: the number of neighbours of i).
//! Each undirected edge appears twice in the bending sum, as in the spokes sum.
//!
//! The bending term does not involve positions, so the global step (and its matrix) is
//! the spokes energy's. Only the local step changes: the rotations are coupled.
//!
//! # The local step
//! With every rotation but `R_i` fixed, the terms of E that hold `R_i` are
//! `Σ_j w_ij ‖e'_ij − R_i e_ij‖² + 2αA Σ_j b_ij ‖R_i − R_j‖²` (the edge (i, j) appears in
//! the sums of i and of j). With `‖R e‖ = ‖e‖` and `‖R_i − R_j‖² = 6 − 2⟨R_i, R_j⟩`
//! that is a constant minus `2⟨R_i, M_i⟩` with
//! `M_i = Σ_j w_ij e'_ij e_ijᵀ + 2αA Σ_j b_ij R_j`,
//! so the best `R_i` is the rotation closest to `M_i`: one 3x3 SVD, as for plain ARAP,
//! through the same batched kernel ([`svd3::rotations_block`]).
//!
//! **Order: Gauss–Seidel by colours.** A Jacobi update (every `R_i` from last
//! iteration's neighbours) minimises each term for neighbours that change at the same
//! time, and can raise E. Updating one vertex at a time lowers E at every update, but
//! is serial. Here the vertices are greedily coloured so that no two neighbours share a
//! colour, and the sweep goes chunk by chunk of [`SWEEP_CHUNK`] vertices (internal
//! numbering, a breadth-first order, so a chunk is a patch of the surface) and within a
//! chunk colour by colour. The vertices of one colour in one chunk are independent, so
//! they are one exact block-coordinate step and run in SVD batches; any order of such
//! steps is a Gauss–Seidel sweep, and this one keeps a patch's rotations and
//! covariances in cache while its colours are visited (all colours of the whole mesh
//! one after the other streamed every array once per colour). E never rises in the
//! local step, the global step minimises E over the positions exactly, so E never rises
//! over an iteration. The colouring, the order and every sum are fixed, so native and
//! wasm32 results are bitwise equal.
//!
//! The rotations are state: each local step starts from the last one's (the identity at
//! a fresh start), as CGAL's does. The covariances of cells whose vertices are all
//! constrained are kept between local steps while the targets stay (the solver's
//! [`FixedBlocks`]); their rotations are fitted in every sweep, being coupled to the free
//! ones.
//!
//! # Against CGAL
//! CGAL 5.5's `SRE_ARAP` adds `α·A·R_jᵀ / d_i` to vertex i's covariance (in its
//! transposed convention) for every neighbour j, and updates the vertices one by one in
//! vertex order. Its weight `1/d_i` is not symmetric, so its update is not the exact
//! minimiser of any one energy when neighbours differ in valence (the energy can rise).
//! `2 b_ij = (1/d_i + 1/d_j)/2` is its symmetric form: equal to CGAL's wherever
//! neighbours have the same valence. (Levi & Gotsman weigh the bending term with the
//! cotangent weights instead; CGAL's uniform form is kept so that `α` means what it
//! means in CGAL.) CGAL's base energy is the spokes energy with its `Cotangent_weight`,
//! which is [`crate::WeightKind::CotanAngleClamped`] here.
//!
//! [`EnergyKind::SmoothRotations`]: crate::EnergyKind::SmoothRotations

use crate::fixed_blocks::FixedBlocks;
use crate::local::{self, CovarianceOut, LocalSums, SpokesInput};
use crate::svd3::{self, Block, LANES};
use crate::topology::Csr;

/// Most Gauss–Seidel sweeps of [`SmoothRotations::settled_energy`].
const QUERY_SWEEPS: usize = 500;

/// The bending term's data and the local step's work arrays (internal numbering).
///
/// The sweep visits the vertices chunk by chunk and within a chunk colour by colour
/// ("sweep order", [`sweep_order`]), and its data is laid out in that order, so that it
/// streams through memory: each vertex's neighbours and bending weights, the neighbours
/// earlier in the sweep first (their rotations are final when the vertex is fitted, so
/// its part of the bending energy is summed over them without a branch), and the
/// covariances.
#[derive(Clone, Debug)]
pub(crate) struct SmoothRotations {
    /// The vertex at each sweep position (see [`sweep_order`]).
    order: Vec<u32>,
    /// The sweep position of each vertex (the inverse of `order`).
    slot: Vec<u32>,
    /// Start of each segment of `order` (the vertices of one colour in one chunk), then
    /// n.
    segment_start: Vec<usize>,
    /// Per sweep position, the start of its entries in `nbr` and `nbr_bend`, then the
    /// total.
    nbr_start: Vec<usize>,
    /// Per sweep position, how many of its neighbours (the first ones) come earlier in
    /// the sweep.
    early: Vec<u32>,
    /// The neighbours of each sweep position (vertex ids), those earlier in the sweep
    /// first, each part in adjacency order.
    nbr: Vec<u32>,
    /// `α·A·b_ij` for each entry of `nbr`.
    nbr_bend: Vec<f64>,
    /// Per sweep position, its vertex's spokes covariance `M_i` (row-major) at the last
    /// local step.
    cov: Vec<[f64; 9]>,
    /// Per sweep position, `Σ_j w_ij (‖e'_ij‖² + ‖e_ij‖²)` at the last local step.
    sq: Vec<f64>,
    /// Per vertex (vertex order), `(L x)_i = Σ_j w_ij e'_ij` at the last local step's
    /// shape (model units; rows of the cached fixed blocks are left as they were: those
    /// vertices are constrained), for the gradient norm ([`SmoothRotations::lap_cur`]).
    lap_cur: Vec<[f64; 3]>,
}

impl SmoothRotations {
    /// The bending term of stiffness `smoothness` (α) over `adj` (n rows, symmetric) for
    /// a rest surface of area `area`.
    pub fn new(adj: &Csr, area: f64, smoothness: f64) -> Self {
        let n = adj.offsets.len().saturating_sub(1);
        let (colour, count) = colouring(adj);
        let (order, segment_start) = sweep_order(&colour, count, SWEEP_CHUNK);
        let bend = bend_weights(adj, area * smoothness);
        let mut slot = vec![0u32; n];
        for (p, &i) in order.iter().enumerate() {
            slot[i as usize] = p as u32;
        }
        let mut nbr_start = Vec::with_capacity(n + 1);
        let mut early = Vec::with_capacity(n);
        let mut nbr = Vec::with_capacity(adj.items.len());
        let mut nbr_bend = Vec::with_capacity(adj.items.len());
        nbr_start.push(0);
        for &i in &order {
            let i = i as usize;
            let si = slot[i];
            let before = nbr.len();
            for pass_early in [true, false] {
                for k in adj.range(i) {
                    let j = adj.items[k];
                    if (slot[j as usize] < si) == pass_early {
                        nbr.push(j);
                        nbr_bend.push(bend[k]);
                    }
                }
                if pass_early {
                    early.push((nbr.len() - before) as u32);
                }
            }
            nbr_start.push(nbr.len());
        }
        Self {
            order,
            slot,
            segment_start,
            nbr_start,
            early,
            nbr,
            nbr_bend,
            cov: vec![[0.0; 9]; n],
            sq: vec![0.0; n],
            lap_cur: vec![[0.0; 3]; n],
        }
    }

    /// `L x` of the last local step's shape, per vertex (n × 3, vertex order; see the
    /// field). Its free rows are those of the graph Laplacian (weights `w`) at that shape.
    pub fn lap_cur(&self) -> &[[f64; 3]] {
        &self.lap_cur
    }

    /// One local step at `cur_pos`: the covariances, then one Gauss–Seidel sweep (in
    /// sweep order) updating `rot` (n entries, vertex order) in place from its current value.
    /// Returns the energy `E(cur_pos, rot)` and the edge-length error sum.
    ///
    /// With `use_cache`, the cells of `fixed`'s blocks keep their covariances from the
    /// last local step (which must have seen the constrained vertices at the current
    /// targets); without, they are computed and their edge-length errors stored in
    /// `fixed`. Their rotations are fitted in the sweep either way: they are coupled to
    /// their neighbours'.
    pub fn local(
        &mut self,
        input: SpokesInput<'_>,
        cur_pos: &[[f64; 3]],
        rot: &mut [[f64; 9]],
        fixed: &mut FixedBlocks,
        use_cache: bool,
    ) -> LocalSums {
        let out = CovarianceOut {
            cov: &mut self.cov,
            sq: &mut self.sq,
            slot: &self.slot,
            lap_cur: Some(&mut self.lap_cur),
        };
        let edge_error_sum =
            local::spokes_covariances(input, cur_pos, out, Some((fixed, use_cache)));
        LocalSums {
            energy: self.sweep(rot),
            edge_error_sum,
        }
    }

    /// The energy of `cur_pos` with rotations fitted to it: from every cell's own best
    /// rotation, Gauss–Seidel sweeps until the energy stops falling (relative change
    /// ≤ 1e-12, at most [`QUERY_SWEEPS`]). `rot` is work space (n entries). Every
    /// covariance is recomputed: a cache of fixed blocks kept for the local step is stale
    /// afterwards.
    pub fn settled_energy(
        &mut self,
        input: SpokesInput<'_>,
        cur_pos: &[[f64; 3]],
        rot: &mut [[f64; 9]],
    ) -> f64 {
        let out = CovarianceOut {
            cov: &mut self.cov,
            sq: &mut self.sq,
            slot: &self.slot,
            lap_cur: None,
        };
        local::spokes_covariances(input, cur_pos, out, None);
        let mut m: Block = [[0.0; LANES]; 9];
        let mut r: Block = [[0.0; LANES]; 9];
        for (cov, order) in self.cov.chunks(LANES).zip(self.order.chunks(LANES)) {
            for k in 0..9 {
                m[k] = [0.0; LANES];
                for (lane, c) in cov.iter().enumerate() {
                    m[k][lane] = c[k];
                }
            }
            svd3::rotations_block(&m, &mut r);
            for (lane, &i) in order.iter().enumerate() {
                rot[i as usize] = std::array::from_fn(|k| r[k][lane]);
            }
        }
        let mut energy = self.energy(rot);
        for _ in 0..QUERY_SWEEPS {
            let next = self.sweep(rot);
            let settled = next >= energy - 1e-12 * energy || next.is_nan();
            energy = energy.min(next);
            if settled {
                break;
            }
        }
        energy
    }

    /// One Gauss–Seidel sweep in sweep order, each vertex's rotation the closest to
    /// `M_i + 2αA Σ_j b_ij R_j` with its neighbours' current rotations. Returns the
    /// energy with the new rotations, summed on the way: a vertex's cell when it is
    /// fitted, and each edge's bending term when its end later in the sweep is (then
    /// both ends are final).
    fn sweep(&self, rot: &mut [[f64; 9]]) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if crate::lanes::use_avx2() {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { self.sweep_avx2(rot) };
        }
        self.sweep_impl(rot)
    }

    /// [`SmoothRotations::sweep`] compiled for AVX2 (wider loads and arithmetic for the
    /// neighbour sums; the same IEEE operations without FMA, so the same bits).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn sweep_avx2(&self, rot: &mut [[f64; 9]]) -> f64 {
        self.sweep_impl(rot)
    }

    #[inline(always)]
    fn sweep_impl(&self, rot: &mut [[f64; 9]]) -> f64 {
        let mut m: Block = [[0.0; LANES]; 9];
        let mut r: Block = [[0.0; LANES]; 9];
        let mut cells = 0.0;
        // The bending energy entry by entry (`Σ 2 b (R_i − R_j)²` per matrix entry, summed
        // over the entries at the end): no sum across a matrix per edge.
        let mut bending = [0.0; 9];
        for seg in self.segment_start.windows(2) {
            let (lo, hi) = (seg[0], seg[1]);
            let mut first = lo;
            while first < hi {
                let count = (hi - first).min(LANES);
                #[allow(clippy::needless_range_loop)] // `lane` indexes all nine rows of `m`
                for lane in 0..LANES {
                    let mut acc = [0.0; 9];
                    let mut own = [0.0; 9];
                    if lane < count {
                        let p = first + lane;
                        let entries = self.nbr_start[p]..self.nbr_start[p + 1];
                        for (&j, &b) in self.nbr[entries.clone()]
                            .iter()
                            .zip(&self.nbr_bend[entries])
                        {
                            let rj = &rot[j as usize];
                            for e in 0..9 {
                                acc[e] += b * rj[e];
                            }
                        }
                        own = self.cov[p];
                    }
                    for e in 0..9 {
                        m[e][lane] = own[e] + 2.0 * acc[e];
                    }
                }
                svd3::rotations_block(&m, &mut r);
                #[allow(clippy::needless_range_loop)] // `lane` indexes all nine rows of `r`
                for lane in 0..count {
                    let p = first + lane;
                    let ri: [f64; 9] = std::array::from_fn(|e| r[e][lane]);
                    rot[self.order[p] as usize] = ri;
                    // A sum of squares: rounding below 0 is clamped, a NaN kept.
                    let cell = self.sq[p] - 2.0 * dot9(&ri, &self.cov[p]);
                    cells += if cell < 0.0 { 0.0 } else { cell };
                    let start = self.nbr_start[p];
                    let entries = start..start + self.early[p] as usize;
                    for (&j, &b) in self.nbr[entries.clone()]
                        .iter()
                        .zip(&self.nbr_bend[entries])
                    {
                        let rj = &rot[j as usize];
                        // Both ordered pairs (i, j) and (j, i).
                        let b2 = 2.0 * b;
                        for e in 0..9 {
                            let d = ri[e] - rj[e];
                            bending[e] += b2 * d * d;
                        }
                    }
                }
                first += count;
            }
        }
        cells + sum9(&bending)
    }

    /// `E(x, rot)` from the covariances of the last local step: each cell's
    /// `sq_i − 2⟨R_i, M_i⟩` (a sum of squares: rounding below 0 is clamped, a NaN kept)
    /// plus the bending term, summed in sweep order (the bending term entry by entry).
    fn energy(&self, rot: &[[f64; 9]]) -> f64 {
        let mut cells = 0.0;
        // Entry by entry, as in the sweep.
        let mut bending = [0.0; 9];
        for (p, (m, &sq)) in self.cov.iter().zip(&self.sq).enumerate() {
            let ri = &rot[self.order[p] as usize];
            let cell = sq - 2.0 * dot9(ri, m);
            cells += if cell < 0.0 { 0.0 } else { cell };
            let entries = self.nbr_start[p]..self.nbr_start[p + 1];
            for (&j, &b) in self.nbr[entries.clone()]
                .iter()
                .zip(&self.nbr_bend[entries])
            {
                let rj = &rot[j as usize];
                for e in 0..9 {
                    let d = ri[e] - rj[e];
                    bending[e] += b * d * d;
                }
            }
        }
        cells + sum9(&bending)
    }
}

/// `scale · (1/d_i + 1/d_j) / 4` per slot (i, j) of `adj`.
fn bend_weights(adj: &Csr, scale: f64) -> Vec<f64> {
    let n = adj.offsets.len().saturating_sub(1);
    let inv_deg: Vec<f64> = (0..n)
        .map(|i| {
            let d = adj.range(i).len();
            if d == 0 { 0.0 } else { 1.0 / d as f64 }
        })
        .collect();
    let mut bend = Vec::with_capacity(adj.items.len());
    for (i, &inv_i) in inv_deg.iter().enumerate() {
        for &j in adj.row(i) {
            bend.push(scale * (inv_i + inv_deg[j as usize]) * 0.25);
        }
    }
    bend
}

/// A greedy colouring of `adj` in vertex order (each vertex takes the smallest colour
/// none of its neighbours has): each vertex's colour, and the number of colours.
fn colouring(adj: &Csr) -> (Vec<u32>, usize) {
    let n = adj.offsets.len().saturating_sub(1);
    let mut colour = vec![u32::MAX; n];
    // `seen[c] == i + 1`: a neighbour of vertex i has colour c.
    let mut seen: Vec<usize> = Vec::new();
    let mut count = 0usize;
    for i in 0..n {
        for &j in adj.row(i) {
            let c = colour[j as usize];
            if c != u32::MAX {
                seen[c as usize] = i + 1;
            }
        }
        let c = (0..count).find(|&c| seen[c] != i + 1).unwrap_or(count);
        if c == count {
            count += 1;
            seen.push(0);
        }
        colour[i] = c as u32;
    }
    (colour, count)
}

/// Vertices per chunk of the sweep order.
const SWEEP_CHUNK: usize = 2048;

/// The sweep order: chunk by chunk of `chunk` vertices, within a chunk colour by colour,
/// each colour's vertices in increasing order; and the start of every non-empty (chunk,
/// colour) segment, then n. `colour`: a proper colouring with `count` colours.
fn sweep_order(colour: &[u32], count: usize, chunk: usize) -> (Vec<u32>, Vec<usize>) {
    let n = colour.len();
    let mut order = Vec::with_capacity(n);
    let mut segment_start = vec![0];
    for lo in (0..n).step_by(chunk.max(1)) {
        let hi = (lo + chunk).min(n);
        for c in 0..count as u32 {
            let before = order.len();
            order.extend((lo..hi).filter(|&i| colour[i] == c).map(|i| i as u32));
            if order.len() > before {
                segment_start.push(order.len());
            }
        }
    }
    (order, segment_start)
}

/// `⟨a, b⟩` of two row-major 3x3 matrices, summed as a tree (a short dependency chain).
#[inline(always)]
fn dot9(a: &[f64; 9], b: &[f64; 9]) -> f64 {
    let p: [f64; 9] = std::array::from_fn(|e| a[e] * b[e]);
    sum9(&p)
}

/// The sum of nine numbers, as a tree: `((p0 + p1) + (p2 + p3)) + ((p4 + p5) + (p6 + p7))`,
/// then `+ p8`.
#[inline(always)]
fn sum9(p: &[f64; 9]) -> f64 {
    (((p[0] + p[1]) + (p[2] + p[3])) + ((p[4] + p[5]) + (p[6] + p[7]))) + p[8]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology;

    /// A small closed mesh: the blob demo's icosphere (2 subdivisions).
    fn sphere() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let m = cactus_mesh::demo::icosphere(2);
        (m.positions, m.triangles)
    }

    #[test]
    fn colouring_is_proper_with_few_colours() {
        let (rest, tris) = sphere();
        let adj = topology::adjacency(rest.len(), &tris);
        let (colour, count) = colouring(&adj);
        assert_eq!(colour.len(), rest.len());
        assert!(colour.iter().all(|&c| (c as usize) < count));
        for i in 0..rest.len() {
            for &j in adj.row(i) {
                assert_ne!(colour[i], colour[j as usize], "edge {i}-{j}");
            }
        }
        // Valence 5 and 6: a greedy colouring needs at most 7 colours.
        assert!(count <= 7, "{count} colours");
    }

    #[test]
    fn the_sweep_order_visits_every_vertex_once_in_independent_segments_by_chunk() {
        let (rest, tris) = sphere();
        let adj = topology::adjacency(rest.len(), &tris);
        let (colour, count) = colouring(&adj);
        let n = rest.len();
        let chunk = 40;
        let (order, segments) = sweep_order(&colour, count, chunk);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..n as u32).collect::<Vec<_>>());
        assert_eq!((segments[0], *segments.last().unwrap()), (0, n));
        let mut in_segment = vec![usize::MAX; n];
        for (s, seg) in segments.windows(2).enumerate() {
            assert!(seg[0] < seg[1], "segment {s} is empty");
            let part = &order[seg[0]..seg[1]];
            // One colour, one chunk, increasing.
            assert!(
                part.iter()
                    .all(|&v| colour[v as usize] == colour[part[0] as usize])
            );
            assert!(
                part.iter()
                    .all(|&v| v as usize / chunk == part[0] as usize / chunk)
            );
            assert!(part.windows(2).all(|p| p[0] < p[1]));
            for &v in part {
                in_segment[v as usize] = s;
            }
        }
        // Chunks in order: a later chunk's vertices come after an earlier chunk's.
        assert!(
            order
                .windows(2)
                .all(|p| p[0] as usize / chunk <= p[1] as usize / chunk)
        );
        // No two neighbours in one segment (one SVD batch fits them together).
        for i in 0..n {
            for &j in adj.row(i) {
                assert_ne!(in_segment[i], in_segment[j as usize], "edge {i}-{j}");
            }
        }
    }

    #[test]
    fn bend_weights_are_symmetric_and_cgal_s_on_uniform_valence() {
        let (rest, tris) = sphere();
        let adj = topology::adjacency(rest.len(), &tris);
        let bend = bend_weights(&adj, 2.0);
        for i in 0..rest.len() {
            let di = adj.range(i).len();
            for k in adj.range(i) {
                let j = adj.items[k] as usize;
                let back = adj.range(j).find(|&s| adj.items[s] as usize == i);
                let back = back.expect("symmetric adjacency");
                assert_eq!(bend[k].to_bits(), bend[back].to_bits());
                if adj.range(j).len() == di {
                    // 2 b_ij α A = α A / d_i: CGAL's weight.
                    let cgal = 2.0 / di as f64;
                    assert!((2.0 * bend[k] - cgal).abs() < 1e-15 * cgal);
                }
            }
        }
    }
}
