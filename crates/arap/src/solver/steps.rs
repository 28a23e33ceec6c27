//! The two steps of an iteration: the local step (rotations fitted to the shape, the
//! energy on the way) and the global step (the shape for those rotations), with the
//! right-hand side and the gradient norm between them.

use super::*;
use crate::local::{PassOutput, RimsInput, SpokesInput};
use crate::rhs::Residual;

/// Feeds the right-hand side from the local pass's blocks.
struct RhsSink<'a> {
    rhs: &'a Rhs,
    adj: &'a Csr,
    sent: Sent<'a>,
    free: &'a [bool],
    b: &'a mut [[f64; 3]],
    store_rot: bool,
}

impl local::BlockSink for RhsSink<'_> {
    fn block(&mut self, start: usize, r: &crate::svd3::Block, count: usize) {
        self.rhs
            .scatter_block(self.adj, self.sent, self.free, start, r, count, self.b);
    }
    // The right-hand side is the rotations' only consumer in a serial solver, unless
    // they are kept for a finer level (see `ArapSolver::keep_rotations`).
    fn needs_rot(&self) -> bool {
        self.store_rot
    }
}

impl ArapSolver {
    /// Local step on the internal positions: fits the rotations (into `self.rot`, or for
    /// a serial solver straight into the right-hand side `self.b`) and returns the
    /// energy and the edge-length error sum.
    /// With `use_cache`, the fixed blocks keep the rotations and energies of the last
    /// pass, which must have seen the constrained vertices at the current targets.
    pub(super) fn local(&mut self, use_cache: bool) -> LocalSums {
        let cur_pos = &self.cur_int;
        if let (Some(smooth), EnergyData::Spokes { rest, .. }) = (&mut self.smooth, &self.energy) {
            // The rotations are coupled: all are fitted before `global` gathers the
            // right-hand side from them (feeding it vertex by vertex as the sweep goes
            // took 19 % of an iteration on armadillo_43k, the gather 7 %).
            self.valid.rhs.mark_outdated();
            let input = SpokesInput {
                rest_pos: &self.rest_int,
                adj: &self.adj,
                w: &self.w,
                rest,
                edges: &self.edges,
            };
            self.valid.lap_cur = true;
            return smooth.local(input, cur_pos, &mut self.rot, &mut self.fixed, use_cache);
        }
        // Serially, each block's rotations go straight into the right-hand side while its
        // rows are in cache, instead of a separate pass in `global` (which rewrites every
        // row it reads when the sink is not fed).
        if local::FEEDS_SINK && self.valid.rhs != RhsState::Zeroed {
            self.b.iter_mut().for_each(|r| *r = [0.0; 3]);
        }
        self.valid.rhs = if local::FEEDS_SINK {
            RhsState::Fresh
        } else {
            RhsState::Stale
        };
        let (adj, w) = (&self.adj, &self.w[..]);
        let out = PassOutput {
            rot: &mut self.rot,
            partials: &mut self.partials,
            fixed: &mut self.fixed,
        };
        match &mut self.energy {
            EnergyData::Spokes { rest, rhs } => {
                let rest_pos = &self.rest_int[..];
                let mut sink = RhsSink {
                    rhs,
                    adj,
                    sent: Sent::Spokes { rest_pos, w },
                    free: &self.classes.free_mask,
                    b: &mut self.b,
                    store_rot: self.store_rotations,
                };
                let input = SpokesInput {
                    rest_pos,
                    adj,
                    w,
                    rest,
                    edges: &self.edges,
                };
                local::spokes(input, cur_pos, out, use_cache, &mut sink)
            }
            EnergyData::Rims { folded, rhs } => {
                let mut sink = RhsSink {
                    rhs,
                    adj,
                    sent: Sent::Folded(&folded.edge),
                    free: &self.classes.free_mask,
                    b: &mut self.b,
                    store_rot: self.store_rotations,
                };
                let input = RimsInput {
                    adj,
                    w,
                    folded,
                    edges: &self.edges,
                };
                local::spokes_and_rims(input, cur_pos, out, use_cache, &mut sink)
            }
        }
    }

    /// [`ArapSolver::local`] when the constrained vertices are at their targets: uses the
    /// fixed blocks' cache when valid, and leaves it valid.
    pub(super) fn local_at_targets(&mut self) -> LocalSums {
        let sums = self.local(self.valid.fixed_blocks);
        self.valid.fixed_blocks = true;
        sums
    }

    /// Global step with the rotations in `self.rot`: solves for the free vertices and
    /// writes them into the internal positions (whose constrained entries must hold the
    /// targets).
    pub(super) fn global(&mut self) -> Result<(), ArapError> {
        self.assemble_rhs();
        self.valid.shape_moved();
        let cur_pos = &mut self.cur_int;
        let rows = self
            .x
            .iter_mut()
            .zip(&self.fac_vertex)
            .zip(self.coupling.rhs());
        for ((x, &v), k) in rows {
            let b = std::mem::replace(&mut self.b[v as usize], [0.0; 3]);
            *x = [b[0] + k[0], b[1] + k[1], b[2] + k[2], 0.0];
        }
        // The free rows were read (and zeroed) just above; the others are never written.
        self.valid.rhs = RhsState::Zeroed;
        self.factor.solve3_permuted(&mut self.x);
        // Checked before anything is written: an overflow keeps the previous shape.
        if let Some(p) = self
            .x
            .iter()
            .position(|r| !(r[0].is_finite() & r[1].is_finite() & r[2].is_finite()))
        {
            let v = self.numbering.input_vertex(self.fac_vertex[p]);
            return Err(ArapError::NonFiniteResult {
                what: format!("position of vertex {v}"),
            });
        }
        for (p, &v) in self.fac_vertex.iter().enumerate() {
            let r = self.x[p];
            cur_pos[v as usize] = [r[0], r[1], r[2]];
        }
        Ok(())
    }

    /// Brings `b` to the right-hand side of the current rotations, unless the local pass
    /// already fed it.
    pub(super) fn assemble_rhs(&mut self) {
        match &self.energy {
            _ if self.valid.rhs == RhsState::Fresh => {}
            EnergyData::Spokes { rhs, .. } => {
                rhs.gather_spokes(
                    &self.rest_int,
                    &self.adj,
                    &self.w,
                    &self.rot,
                    &self.classes.free_mask,
                    Residual::None,
                    &mut self.b,
                );
            }
            EnergyData::Rims { folded, rhs } => rhs.scatter_all(
                &self.adj,
                Sent::Folded(&folded.edge),
                &self.rot,
                &self.classes.free_mask,
                &mut self.b,
            ),
        }
        self.valid.rhs = RhsState::Fresh;
    }

    /// Norm of the energy's gradient over the free vertices at the current shape with
    /// the current rotations: `‖L x − b‖` over the free rows (the global step solves
    /// `L x = b` there; the gradient is a constant multiple of the residual).
    ///
    /// When the spokes right-hand side still has to be gathered (the smooth-rotations
    /// energy, a parallel solver, a mixed step), the residual is summed in the same pass.
    pub(super) fn gradient_norm(&mut self) -> f64 {
        if let (EnergyData::Spokes { rhs, .. }, false) =
            (&self.energy, self.valid.rhs == RhsState::Fresh)
        {
            // `L x` from the smooth-rotations local step when it saw this shape: the
            // residual then reads no position (the same bits).
            let residual = match &self.smooth {
                Some(smooth) if self.valid.lap_cur => Residual::Laplacian(smooth.lap_cur()),
                _ => Residual::At(&self.cur_int),
            };
            let residual_sq = rhs.gather_spokes(
                &self.rest_int,
                &self.adj,
                &self.w,
                &self.rot,
                &self.classes.free_mask,
                residual,
                &mut self.b,
            );
            #[cfg(debug_assertions)]
            if let Residual::Laplacian(_) = residual {
                let mut b = self.b.clone();
                let at = rhs.gather_spokes(
                    &self.rest_int,
                    &self.adj,
                    &self.w,
                    &self.rot,
                    &self.classes.free_mask,
                    Residual::At(&self.cur_int),
                    &mut b,
                );
                assert_eq!(at.to_bits(), residual_sq.to_bits(), "stale L x");
            }
            self.valid.rhs = RhsState::Fresh;
            return residual_sq.sqrt();
        }
        self.assemble_rhs();
        let (cur, adj, w) = (&self.cur_int, &self.adj, &self.w);
        let free = &self.classes.free_mask;
        #[cfg(target_arch = "x86_64")]
        if crate::lanes::use_avx2() {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { residual_norm_avx2(cur, adj, w, free, &self.b) };
        }
        residual_norm(cur, adj, w, free, &self.b)
    }
}

/// `‖L x − b‖` over the rows with `free` (x = `cur`, n × 3; `b`: n rows).
#[inline(always)]
fn residual_norm(cur: &[[f64; 3]], adj: &Csr, w: &[f64], free: &[bool], b: &[[f64; 3]]) -> f64 {
    let mut sum = [0.0; 3];
    for (v, (&free, b)) in free.iter().zip(b).enumerate() {
        if !free {
            continue;
        }
        let p = cur[v];
        let mut r = [-b[0], -b[1], -b[2]];
        for k in adj.range(v) {
            let q = cur[adj.items[k] as usize];
            for d in 0..3 {
                r[d] += w[k] * (p[d] - q[d]);
            }
        }
        for d in 0..3 {
            sum[d] += r[d] * r[d];
        }
    }
    (sum[0] + sum[1] + sum[2]).sqrt()
}

/// [`residual_norm`] compiled for AVX2 (the same IEEE operations without FMA, so the
/// same bits).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn residual_norm_avx2(
    cur: &[[f64; 3]],
    adj: &Csr,
    w: &[f64],
    free: &[bool],
    b: &[[f64; 3]],
) -> f64 {
    residual_norm(cur, adj, w, free, b)
}
