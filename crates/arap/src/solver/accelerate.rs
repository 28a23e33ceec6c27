//! What the accelerated methods add to a plain iteration: Anderson mixing of the
//! global step (and of the rotations, with the smooth-rotations energy), the energy
//! safeguard's plain step and its over-relaxation, and the coarse start of
//! [`Method::Multilevel`].

use super::*;

/// Weight of the rotations against the positions in the Anderson mixing of the
/// smooth-rotations energy, in mean edge lengths. Measured (bbox edit, α = 0.02):
/// iterations to (E − E*)/E* ≤ 1e-3 on dino_14k 437 at 1 (history cleared on rejection),
/// 176 at 10, 109 at 100, 98 at 300, 308 at 1 000; armadillo_43k 118 at 100, 109 at 300,
/// 460 at 1 000.
const ROTATION_WEIGHT: f64 = 200.0;

/// The largest over-relaxation of the plain step that [`ArapSolver::extrapolate`] tries
/// is `2^EXTRAPOLATION_DOUBLINGS`. Measured (iterations to (E − E*)/E* ≤ 1e-3 with the
/// adaptive search): armadillo_43k twist 339 with 4 doublings (ω up to 16), 269 with 6,
/// 225 with 8 and 10 (927 without any over-relaxation); armadillo_43k bbox 912, 806, 681,
/// 681; nefertiti_50k twist 205 with 6, 194 with 8; dino_14k bbox and twist unchanged.
const EXTRAPOLATION_DOUBLINGS: usize = 8;

/// [`Method::Anderson`]'s history and work vectors: 3 × free vertices each (factor
/// order), then, with the smooth-rotations energy, 9 × vertices (the rotations, scaled
/// by the mean edge length).
pub(super) struct AndersonState {
    pub(super) mix: Anderson,
    x: Vec<f64>,
    pub(super) g: Vec<f64>,
    out: Vec<f64>,
    /// The over-relaxation [`ArapSolver::extrapolate`] kept last (2 when it kept none):
    /// where it starts next time.
    omega: f64,
    /// The local results of the best shape [`ArapSolver::extrapolate`] has tried (empty
    /// until it first runs; then kept, so that it allocates once).
    best: LocalResults,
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
                omega: 2.0,
                best: LocalResults::default(),
            }),
        }
    }

    /// The mixed point of the history and the new pair `(x, g)` into `out`; `false`
    /// (the history forgotten when the mix overflowed) when there is none: the plain
    /// step `g` stands.
    fn mix(&mut self) -> bool {
        let AndersonState { mix, x, g, out, .. } = self;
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

/// What a local step leaves behind besides the shape, copied (see
/// [`ArapSolver::save_local_results`]): the right-hand side it fed (serial builds),
/// the rotations it stored (when it stores them), what `b` holds.
struct LocalResults {
    b: Vec<[f64; 3]>,
    rot: Vec<[f64; 9]>,
    rhs: RhsState,
}

impl Default for LocalResults {
    fn default() -> Self {
        Self {
            b: Vec::new(),
            rot: Vec::new(),
            rhs: RhsState::Zeroed,
        }
    }
}

/// `out = x + ω (g − x)`, elementwise.
fn over_relaxed(x: &[f64], g: &[f64], omega: f64, out: &mut [f64]) {
    for ((o, &x), &g) in out.iter_mut().zip(x).zip(g) {
        *o = x + omega * (g - x);
    }
}

impl ArapSolver {
    /// Writes `from` (3 values per free row, factor order) into the free rows of the
    /// current shape, which makes what was derived from the old shape stale
    /// ([`Validity::shape_moved`]).
    fn set_free_rows(&mut self, from: &[f64]) {
        for (o, &v) in from.as_chunks::<3>().0.iter().zip(&self.fac_vertex) {
            self.cur_int[v as usize] = *o;
        }
        self.valid.shape_moved();
    }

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
            self.set_free_rows(&a.out);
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
            self.set_free_rows(&a.out[..nf3]);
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

    /// After a rejected mix, with the plain step `g = G(x)` as the current shape and
    /// `plain` its local step: tries over-relaxed steps `x + ω (g − x)`, ω a power of 2
    /// from 2 to `2^EXTRAPOLATION_DOUBLINGS`, keeps the one of lowest energy, and returns
    /// its local step (`plain` when none is lower than the plain step). The search starts
    /// at the ω kept last time, halves it while no ω beats the plain step, and doubles
    /// it while each beats the one before: on a long creep ω stays high, and each
    /// iteration needs one or two local steps more, not seven. The local results of the
    /// best shape are copied, so coming back to it needs no further local step.
    ///
    /// # Why
    /// A large edit from rest often passes near a saddle of the energy (a limb about to
    /// give way to one side of a twist): there the plain iteration creeps out along the
    /// unstable direction, growing its step by a factor barely above 1 per iteration,
    /// while every Anderson mix, which extrapolates towards a fixed point of the map,
    /// aims back at the saddle and is rejected. On armadillo_43k's twist no mix was
    /// accepted from iteration 200 to 800. The plain step then points along the
    /// escape, and lengthening it by ω shortens the creep by as much; the energy test
    /// stops it before the step overshoots. Every shape it keeps has a lower energy
    /// than the plain step's, so the energy still never rises.
    pub(super) fn extrapolate(&mut self, plain: LocalSums) -> LocalSums {
        let Some(mut a) = self.anderson.take() else {
            return plain;
        };
        let max = f64::from(1u32 << EXTRAPOLATION_DOUBLINGS);
        // The best shape so far: its ω and local step (its local results in `a.best`).
        let mut best = (1.0, plain);
        self.save_local_results(&mut a.best);
        // From the ω that was best last time: down while no ω beats the plain step,
        // then (or at once) up while each beats the one before.
        let mut omega = a.omega.clamp(2.0, max);
        let mut descending = true;
        // The ω of the shape the solver holds.
        let current = loop {
            over_relaxed(&a.x, &a.g, omega, &mut a.out);
            self.set_free_rows(&a.out);
            let sums = self.local_at_targets();
            if sums.energy < best.1.energy {
                best = (omega, sums);
                if omega >= max || (descending && omega < a.omega) {
                    break omega;
                }
                self.save_local_results(&mut a.best);
                descending = false;
                omega *= 2.0;
            } else if !descending || omega <= 2.0 {
                break omega;
            } else {
                omega /= 2.0;
            }
        };
        let (best_omega, sums) = best;
        if current != best_omega {
            if best_omega == 1.0 {
                self.set_free_rows(&a.g);
            } else {
                over_relaxed(&a.x, &a.g, best_omega, &mut a.out);
                self.set_free_rows(&a.out);
            }
            self.restore_local_results(&a.best);
        }
        a.omega = best_omega.max(2.0);
        self.anderson = Some(a);
        sums
    }

    /// Copies into `into` what the local step leaves for the global step and the
    /// gradient besides the shape.
    fn save_local_results(&self, into: &mut LocalResults) {
        if local::FEEDS_SINK {
            into.b.clone_from(&self.b);
        }
        if !local::FEEDS_SINK || self.store_rotations {
            into.rot.clone_from(&self.rot);
        }
        into.rhs = self.valid.rhs;
    }

    /// Brings back what [`ArapSolver::save_local_results`] copied.
    fn restore_local_results(&mut self, from: &LocalResults) {
        if local::FEEDS_SINK {
            self.b.copy_from_slice(&from.b);
        }
        if !local::FEEDS_SINK || self.store_rotations {
            self.rot.copy_from_slice(&from.rot);
        }
        self.valid.rhs = from.rhs;
    }

    /// Replaces a rejected mixed shape with the plain step of the same iteration.
    pub(super) fn take_plain_step(&mut self) {
        if let Some(a) = self.anderson.take() {
            self.set_free_rows(&a.g);
            self.anderson = Some(a);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::twist_constraints;

    /// An open tube around the z axis: `nu` vertices around, `nv` rings, radius 1,
    /// height `h`.
    fn tube(nu: usize, nv: usize, h: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let pos = (0..nv)
            .flat_map(|j| {
                (0..nu).map(move |i| {
                    let a = std::f64::consts::TAU * i as f64 / nu as f64;
                    [a.cos(), a.sin(), h * j as f64 / (nv - 1) as f64]
                })
            })
            .collect();
        let id = |i: usize, j: usize| ((j * nu) + (i % nu)) as u32;
        let tris = (0..nv - 1)
            .flat_map(|j| {
                (0..nu).flat_map(move |i| {
                    [
                        [id(i, j), id(i + 1, j), id(i + 1, j + 1)],
                        [id(i, j), id(i + 1, j + 1), id(i, j + 1)],
                    ]
                })
            })
            .collect();
        (pos, tris)
    }

    /// The path a rejected mix takes, by hand, iteration after iteration of a half-turn
    /// twist: the plain step, then `extrapolate`. Whatever it keeps (the plain step, or
    /// an over-relaxed one) must have no higher energy, and the solver's state must be
    /// that of the shape it kept: the next global step equals that of a new solver given
    /// the same shape, bit for bit, and so does the energy.
    #[test]
    fn extrapolation_keeps_a_lower_energy_and_a_state_true_to_its_shape() {
        let (pos, tris) = tube(16, 60, 6.0);
        let cons = twist_constraints(&pos, None, 180.0);
        let options = SolverOptions {
            method: Method::Anderson,
            ..SolverOptions::default()
        };
        let mut s = ArapSolver::new(&pos, &tris, &cons, &options).expect("setup");
        s.init_positions(Init::Rest);
        let (mut kept_plain, mut kept_longer) = (0, 0);
        for _ in 0..300 {
            s.write_targets();
            s.local_at_targets();
            let mut a = s.anderson.take().expect("anderson");
            gather_free(&s.fac_vertex, &s.cur_int, &mut a.x);
            s.global().expect("global");
            gather_solution(&s.x, &mut a.g);
            s.anderson = Some(a);
            let plain = s.local_at_targets();
            let kept = s.extrapolate(plain);
            assert!(kept.energy <= plain.energy);
            if kept.energy < plain.energy {
                kept_longer += 1;
            } else {
                kept_plain += 1;
            }
            let shape = s.positions();
            let mut fresh = ArapSolver::new(&pos, &tris, &cons, &options).expect("setup");
            fresh.set_positions(&shape).expect("shape");
            fresh.write_targets();
            let energy = fresh.local_at_targets().energy;
            assert_eq!(energy.to_bits(), kept.energy.to_bits());
            fresh.global().expect("global");
            s.global().expect("global");
            assert_eq!(fresh.positions(), s.positions());
        }
        // Both outcomes were met on the way.
        assert!(
            kept_plain > 0 && kept_longer > 0,
            "{kept_plain} plain, {kept_longer} longer"
        );
    }
}
