//! What the accelerated methods add to a plain iteration: Anderson mixing of the
//! global step (and of the rotations, with the smooth-rotations energy), the energy
//! safeguard's plain step, and the coarse start of [`Method::Multilevel`].

use super::*;

/// Weight of the rotations against the positions in the Anderson mixing of the
/// smooth-rotations energy, in mean edge lengths. Measured (bbox edit, α = 0.02):
/// iterations to (E − E*)/E* ≤ 1e-3 on dino_14k 437 at 1 (history cleared on rejection),
/// 176 at 10, 109 at 100, 98 at 300, 308 at 1 000; armadillo_43k 118 at 100, 109 at 300,
/// 460 at 1 000.
const ROTATION_WEIGHT: f64 = 200.0;

/// [`Method::Anderson`]'s history and work vectors: 3 × free vertices each (factor
/// order), then, with the smooth-rotations energy, 9 × vertices (the rotations, scaled
/// by the mean edge length).
pub(super) struct AndersonState {
    pub(super) mix: Anderson,
    x: Vec<f64>,
    pub(super) g: Vec<f64>,
    out: Vec<f64>,
}

impl AndersonState {
    /// The state for `options`' method over `nf` free of `n` vertices (`None` for
    /// [`Method::LocalGlobal`]); `with_rotations` for the smooth-rotations energy.
    pub(super) fn for_problem(
        options: &SolverOptions,
        nf: usize,
        n: usize,
        with_rotations: bool,
    ) -> Option<Self> {
        let dim = 3 * nf + if with_rotations { 9 * n } else { 0 };
        match options.method {
            Method::LocalGlobal => None,
            Method::Anderson | Method::Multilevel => Some(Self {
                mix: Anderson::new(options.history, dim),
                x: vec![0.0; dim],
                g: vec![0.0; dim],
                out: vec![0.0; dim],
            }),
        }
    }

    /// The mixed point of the history and the new pair `(x, g)` into `out`; `false`
    /// (the history forgotten when the mix overflowed) when there is none: the plain
    /// step `g` stands.
    fn mix(&mut self) -> bool {
        let AndersonState { mix, x, g, out } = self;
        let mixed = mix.step(x, g, out);
        if mixed && !out.iter().all(|v| v.is_finite()) {
            // An overflowing mix: forget the history, keep the plain step.
            mix.reset();
            return false;
        }
        mixed
    }
}

/// Copies the free rows of `cur_pos` (internal numbering) in factor order
/// (`fac_vertex`) into `out` (3 values per row).
fn gather_free(fac_vertex: &[u32], cur_pos: &[[f64; 3]], out: &mut [f64]) {
    for (o, &v) in out.as_chunks_mut::<3>().0.iter_mut().zip(fac_vertex) {
        *o = cur_pos[v as usize];
    }
}

/// Copies the global step's solution (factor order) into `out` (3 values per row).
fn gather_solution(x: &[crate::factor::Row], out: &mut [f64]) {
    for (o, r) in out.as_chunks_mut::<3>().0.iter_mut().zip(x) {
        *o = [r[0], r[1], r[2]];
    }
}

/// Writes `from` (3 values per free row, factor order) into the free rows of `cur_pos`.
fn scatter_free(fac_vertex: &[u32], from: &[f64], cur_pos: &mut [[f64; 3]]) {
    for (o, &v) in from.as_chunks::<3>().0.iter().zip(fac_vertex) {
        cur_pos[v as usize] = *o;
    }
}

impl ArapSolver {
    /// The global step of [`Method::Anderson`]: the plain step `g = G(x)` from the
    /// current shape `x`, then the mixed point written into the shape. Returns whether
    /// the shape is mixed (`false`: it is `g`).
    pub(super) fn global_mixed(&mut self) -> Result<bool, ArapError> {
        let Some(mut a) = self.anderson.take() else {
            self.global()?;
            return Ok(false);
        };
        gather_free(&self.fac_vertex, &self.cur_int, &mut a.x);
        if let Err(err) = self.global() {
            self.anderson = Some(a);
            return Err(err);
        }
        gather_solution(&self.x, &mut a.g);
        let mixed = a.mix();
        if mixed {
            scatter_free(&self.fac_vertex, &a.out, &mut self.cur_int);
        }
        self.anderson = Some(a);
        Ok(mixed)
    }

    /// [`Method::Anderson`] for the smooth-rotations energy, whose rotations are state
    /// the local step updates: the plain step `(g, R_g) = F(x, R)` (global, then local
    /// from `R`), then the mix of both over the history, written into the shape and the
    /// rotations (the mixed rotations are only the next local step's start; the local
    /// step makes them rotations again). Returns whether the state is mixed and the plain
    /// step's local sums; the plain step's rotations are kept in `rot_saved` (and its
    /// shape in the history's `g`) for the safeguard.
    pub(super) fn global_local_mixed(&mut self) -> Result<(bool, LocalSums), ArapError> {
        let Some(mut a) = self.anderson.take() else {
            self.global()?;
            return Ok((false, self.local_at_targets()));
        };
        let nf3 = 3 * self.fac_vertex.len();
        let scale = ROTATION_WEIGHT * self.rot_scale;
        let put_rot = |out: &mut [f64], rot: &[[f64; 9]]| {
            for (o, r) in out.as_chunks_mut::<9>().0.iter_mut().zip(rot) {
                *o = r.map(|x| scale * x);
            }
        };
        gather_free(&self.fac_vertex, &self.cur_int, &mut a.x[..nf3]);
        put_rot(&mut a.x[nf3..], &self.rot);
        if let Err(err) = self.global() {
            self.anderson = Some(a);
            return Err(err);
        }
        let plain = self.local_at_targets();
        gather_solution(&self.x, &mut a.g[..nf3]);
        put_rot(&mut a.g[nf3..], &self.rot);
        let mixed = a.mix();
        if mixed {
            self.rot_saved.clone_from(&self.rot);
            scatter_free(&self.fac_vertex, &a.out[..nf3], &mut self.cur_int);
            self.valid.rhs.mark_outdated();
            let inv = 1.0 / scale;
            for (r, o) in self.rot.iter_mut().zip(a.out[nf3..].as_chunks::<9>().0) {
                *r = o.map(|x| inv * x);
            }
        }
        self.anderson = Some(a);
        Ok((mixed, plain))
    }

    /// [`Method::Multilevel`]'s start of a new edit: solves the coarse level, gives every
    /// vertex its cluster's rotation and solves globally. Keeps that shape, and returns
    /// its energy, only when the energy is below `energy_now`, that of the current shape;
    /// otherwise the current shape stays (with its rotations fitted again). A coarse
    /// level that fails (an overflow) is dropped, and the solver goes on without it.
    pub(super) fn coarse_start(&mut self, energy_now: f64) -> Option<f64> {
        let mut hierarchy = self.hierarchy.take()?;
        if self.smooth.is_some() {
            self.rot_saved.clone_from(&self.rot);
        }
        if hierarchy.solve_and_prolong(&mut self.rot).is_err() {
            if self.smooth.is_some() {
                self.rot.copy_from_slice(&self.rot_saved);
            }
            return None;
        }
        self.hierarchy = Some(hierarchy);
        let kept = self.cur_int.clone();
        // The right-hand side from the prolonged rotations, not from the local pass.
        self.valid.rhs.mark_outdated();
        let energy = match self.global() {
            Ok(()) => self.local_at_targets().energy,
            Err(_) => f64::INFINITY,
        };
        if energy < energy_now {
            self.reset_acceleration();
            Some(energy)
        } else {
            self.cur_int = kept;
            if self.smooth.is_some() {
                self.rot.copy_from_slice(&self.rot_saved);
            }
            self.local_at_targets();
            None
        }
    }

    /// Replaces a rejected mixed shape with the plain step of the same iteration.
    pub(super) fn take_plain_step(&mut self) {
        if let Some(a) = self.anderson.as_ref() {
            for (p, &v) in self.fac_vertex.iter().enumerate() {
                let g = &a.g[3 * p..3 * p + 3];
                self.cur_int[v as usize] = [g[0], g[1], g[2]];
            }
        }
    }
}
