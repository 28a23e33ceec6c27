//! What the solver's derived data is valid for. The inputs of an iteration (the current
//! shape, the handle targets, the energy's parameters) change through a few entry
//! points; each says what it invalidated through one of the transitions below, instead
//! of setting flags one by one.
//!
//! | derived data | valid while | made stale by |
//! |---|---|---|
//! | `rot`, `last_energy`, `last_gradient` (`fitted`) | neither shape nor targets changed since the local step | [`Validity::targets_moved`], [`Validity::shape_replaced`], [`Validity::forget_fits`] |
//! | the fixed blocks' cached rotations and energies (`fixed_blocks`) | the last full local pass saw the current targets | [`Validity::targets_moved`], [`Validity::forget_fits`] |
//! | `coupling_rhs` (`coupling`) | the targets did not move | [`Validity::targets_moved`] |
//! | `b`'s free rows (`rhs`) | see [`RhsState`] | [`Validity::rotations_replaced`] and the steps themselves |
//! | the smooth-rotations `L x` (`lap_cur`) | the shape did not change since the local step | [`Validity::shape_moved`] (the global step, a mix, the plain step taken back), and every transition above |
//! | the coarse start (`new_edit`) | consumed by the next iteration | [`Validity::targets_moved`], [`Validity::shape_replaced`] |

/// What the free rows of the right-hand side buffer `b` hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum RhsState {
    /// Zeros: `global` zeroes the rows as it reads them, so that the next local pass
    /// that feeds `b` need not clear it first.
    Zeroed,
    /// The right-hand side of the current rotations (fed by the local pass, see
    /// [`crate::local::FEEDS_SINK`], or assembled); `global` uses it as it is.
    Fresh,
    /// Anything else: `global` assembles the right-hand side first.
    Stale,
}

impl RhsState {
    /// After the rotations changed: a fresh right-hand side is stale now (zeros stay
    /// known as zeros).
    pub(super) fn mark_outdated(&mut self) {
        if *self == RhsState::Fresh {
            *self = RhsState::Stale;
        }
    }
}

/// Which of the solver's derived data match its current inputs (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Validity {
    /// The rotations, energy and gradient norm were fitted to the current shape with the
    /// constrained vertices at the current targets.
    pub(super) fitted: bool,
    /// The fixed blocks' cached rotations and energies belong to the current targets.
    pub(super) fixed_blocks: bool,
    /// `coupling_rhs` was computed from the current targets.
    pub(super) coupling: bool,
    /// What the free rows of `b` hold.
    pub(super) rhs: RhsState,
    /// The smooth-rotations local step's `L x` is of the current shape: set by that
    /// step, cleared by every change of the shape ([`Validity::shape_moved`]).
    pub(super) lap_cur: bool,
    /// The next iteration starts a new edit (targets or shape replaced): the coarse
    /// level of `Method::Multilevel` may offer its start.
    pub(super) new_edit: bool,
}

impl Validity {
    /// A new solver: nothing fitted yet, `b` zeroed, an edit about to start.
    pub(super) fn new() -> Self {
        Self {
            fitted: false,
            fixed_blocks: false,
            coupling: false,
            rhs: RhsState::Zeroed,
            lap_cur: false,
            new_edit: true,
        }
    }

    /// The shape changed inside an iteration (a global step, a mix, the plain step
    /// taken back): `L x` of the last local step is stale.
    pub(super) fn shape_moved(&mut self) {
        self.lap_cur = false;
    }

    /// The handle targets moved: every fit to the old ones is stale, and an edit starts.
    pub(super) fn targets_moved(&mut self) {
        self.shape_moved();
        self.fitted = false;
        self.fixed_blocks = false;
        self.coupling = false;
        self.new_edit = true;
    }

    /// The current shape was replaced from outside an iteration: its fit is stale, and
    /// an edit starts (the fixed blocks see only the targets, so they stay valid).
    pub(super) fn shape_replaced(&mut self) {
        self.shape_moved();
        self.fitted = false;
        self.new_edit = true;
    }

    /// The fits must be redone on the next local pass (a pass on another shape
    /// overwrote the fixed blocks' cache, or the pass changes what it stores).
    pub(super) fn forget_fits(&mut self) {
        self.shape_moved();
        self.fitted = false;
        self.fixed_blocks = false;
    }

    /// The rotations (or the energy they minimise) were replaced without a local pass:
    /// the fits and a right-hand side fed from the old rotations are stale.
    pub(super) fn rotations_replaced(&mut self) {
        self.forget_fits();
        self.rhs.mark_outdated();
    }
}
