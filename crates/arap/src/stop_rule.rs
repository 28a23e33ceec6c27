//! The one stopping rule of [`crate::ArapSolver::solve`], the live solver and the tests.

use crate::options::{RunOptions, SolverOptions, StopKind};
use crate::solver::IterationStats;

/// The smallest relative energy change the rotations' guard asks for: below it, the
/// change is rounding.
const ROUNDING: f64 = 1e-12;

/// Why a run of iterations ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// The stopping rule held (or the energy reached the floor of a rigid pose).
    Converged,
    /// The iteration cap was reached first: the shape may not have settled.
    MaxIterations,
}

/// When to stop iterating: [`StopKind`] with its tolerance, an iteration cap and an energy
/// floor below which a shape counts as rigid (rounding noise).
///
/// The gradient rule compares the gradient norm after an iteration with a reference, the
/// norm at the start of the run ([`IterationStats::gradient_before`] of its first
/// iteration), so it is free of the mesh's scale and units.
///
/// With the smooth-rotations energy ([`StopRule::rotations_guard`]) it also waits for the
/// energy to fall by at most `tolerance²` (relative, and not below 1e-12) per iteration. The gradient is taken
/// over the positions at the current rotations, and one Gauss–Seidel sweep moves the
/// coupled rotations only a little per iteration: after a large jump of the handles, the
/// position gradient falls below `tolerance` × its start value within an iteration or two
/// while the rotations are still far from settled (the blob demo's suggested move stopped
/// after 1 iteration at 6.7 % RMS edge error, against 3.4 % settled).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopRule {
    /// Which test.
    pub kind: StopKind,
    /// Its tolerance (relative gradient norm, or relative energy change).
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Energies at or below this count as zero (model units², see
    /// [`crate::ArapSolver::energy_floor`]); 0 to disable.
    pub energy_floor: f64,
    /// The gradient rule also needs the relative energy change of the iteration to be at
    /// most `tolerance²` (at least 1e-12; see the type's docs): on for smooth rotations (smoothness > 0).
    pub rotations_guard: bool,
}

impl StopRule {
    /// The rule of `run` (kind, tolerance, cap) for a solver built with `options` (the
    /// rotations' guard for the smooth-rotations energy at a smoothness above 0), with no
    /// energy floor.
    pub fn for_run(run: &RunOptions, options: &SolverOptions) -> Self {
        Self {
            kind: run.stop,
            tolerance: run.tolerance,
            max_iterations: run.max_iterations,
            energy_floor: 0.0,
            rotations_guard: Self::needs_rotations_guard(options),
        }
    }

    /// Whether a solver built with `options` needs [`StopRule::rotations_guard`]: the
    /// smooth-rotations energy at a smoothness above 0.
    pub fn needs_rotations_guard(options: &SolverOptions) -> bool {
        options.energy == crate::options::EnergyKind::SmoothRotations && options.smoothness > 0.0
    }

    /// The relative energy change rule ([`StopKind::EnergyChange`]): stop after
    /// `max_iterations` or once `|E_k − E_{k−1}| ≤ tolerance · E_k`; no energy floor.
    pub fn energy_change(max_iterations: usize, tolerance: f64) -> Self {
        Self {
            kind: StopKind::EnergyChange,
            tolerance,
            max_iterations,
            energy_floor: 0.0,
            rotations_guard: false,
        }
    }

    /// The relative gradient rule ([`StopKind::Gradient`]): stop after `max_iterations`
    /// or once the gradient norm is at most `tolerance` × its start value; no energy
    /// floor.
    pub fn gradient(max_iterations: usize, tolerance: f64) -> Self {
        Self {
            kind: StopKind::Gradient,
            tolerance,
            max_iterations,
            energy_floor: 0.0,
            rotations_guard: false,
        }
    }

    /// The same rule with an energy floor.
    pub fn with_energy_floor(self, energy_floor: f64) -> Self {
        Self {
            energy_floor,
            ..self
        }
    }

    /// Whether to stop after `iterations` iterations of a run whose last iteration gave
    /// `stats`; `gradient_ref` is the run's reference gradient norm (see the type's docs).
    pub fn check(
        &self,
        iterations: usize,
        stats: &IterationStats,
        gradient_ref: f64,
    ) -> Option<Stop> {
        let met = match self.kind {
            StopKind::Gradient => {
                relative_gradient(stats.gradient_norm, gradient_ref) <= self.tolerance
                    && (!self.rotations_guard
                        || (stats.energy_before - stats.energy).abs()
                            <= (self.tolerance * self.tolerance).max(ROUNDING) * stats.energy.abs())
            }
            StopKind::EnergyChange => {
                (stats.energy_before - stats.energy).abs() <= self.tolerance * stats.energy.abs()
            }
        };
        if met || stats.energy <= self.energy_floor {
            Some(Stop::Converged)
        } else if iterations >= self.max_iterations {
            Some(Stop::MaxIterations)
        } else {
            None
        }
    }
}

/// `gradient / reference`, 0 when the reference is 0 (a run that starts at a minimum).
pub fn relative_gradient(gradient: f64, reference: f64) -> f64 {
    if reference > 0.0 {
        gradient / reference
    } else {
        0.0
    }
}
