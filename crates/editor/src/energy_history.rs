//! What the energy plot shows: the iterations of the last few edits ("episodes"), each
//! from a change of the problem until the shape settled, a whole gizmo drag being one
//! edit with its drag as one span. Bounded by design: at most [`MAX_EPISODES`] edits
//! and [`MAX_POINTS`] iterations in all; the oldest go first, and a long edit keeps its
//! latest iterations (its x axis still counts from the edit's start).

use std::collections::VecDeque;

/// Edits kept for the plot.
pub const MAX_EPISODES: usize = 8;
/// Iterations kept in all.
pub const MAX_POINTS: usize = 20_000;

/// One edit's iterations.
#[derive(Clone, Debug, Default)]
pub struct Episode {
    /// Which edit since the mesh loaded (1 for the first), for the legend.
    pub number: u64,
    /// Iterations of this edit dropped from the front ([`MAX_POINTS`]): entry `i` of the
    /// vectors below is iteration `dropped + i` of the edit.
    pub dropped: usize,
    /// Energy of each iterate, model units² (see `cactus_arap::EnergyKind`).
    pub energy: Vec<f64>,
    /// `[iteration, relative RMS edge-length error]` at the end of each reported slice.
    pub rms_edge_error: Vec<[f64; 2]>,
    /// `[iteration, gradient norm relative to the edit's start]` per reported slice.
    pub gradient: Vec<[f64; 2]>,
    /// Iterations `[first, last]` run while a gizmo drag was in progress, if any.
    pub drag: Option<[usize; 2]>,
    /// The solver stopped for this edit: converged, or at the iteration cap (`capped`).
    pub settled: bool,
    /// It stopped at the iteration cap, not by the stopping rule.
    pub capped: bool,
}

impl Episode {
    /// The iteration number of the next energy (counting from the edit's start).
    pub fn next_iteration(&self) -> usize {
        self.dropped + self.energy.len()
    }

    /// Iterations the edit has run (the plot's last iteration number): every energy
    /// but the start's.
    pub fn iterations(&self) -> usize {
        self.next_iteration().saturating_sub(1)
    }
}

/// The episodes, oldest first; see the module docs.
#[derive(Clone, Debug, Default)]
pub struct EnergyHistory {
    episodes: VecDeque<Episode>,
    next_number: u64,
    points: usize,
    /// A drag began since the last progress: its first iterations start a new edit.
    drag_began: bool,
}

/// One reported slice of iterations, as the session hands it over.
#[derive(Clone, Copy, Debug)]
pub struct Slice<'a> {
    /// The solver started a new episode with this slice (its first energy is the start
    /// shape's).
    pub episode_started: bool,
    /// Energies of the iterates.
    pub energies: &'a [f64],
    /// Relative RMS edge error at the end of the slice.
    pub rms_edge_error: f64,
    /// Relative gradient at the end of the slice.
    pub relative_gradient: f64,
    /// The episode converged with this slice.
    pub converged: bool,
    /// The episode stopped at the iteration cap with this slice.
    pub capped: bool,
    /// A gizmo drag is in progress (the slice's iterations go into the drag's span).
    pub dragging: bool,
    /// The poses this slice solves for were sent during a drag or at its release: a new
    /// solver episode is still the drag's edit (a worker's progress arrives later than the
    /// drag frames that caused it).
    pub drag_edit: bool,
}

impl EnergyHistory {
    /// The edits kept, oldest first.
    pub fn episodes(&self) -> impl DoubleEndedIterator<Item = &Episode> + ExactSizeIterator {
        self.episodes.iter()
    }

    /// The latest edit.
    pub fn current(&self) -> Option<&Episode> {
        self.episodes.back()
    }

    /// The latest energy.
    pub fn last_energy(&self) -> Option<f64> {
        self.current().and_then(|e| e.energy.last().copied())
    }

    /// Every energy kept, edits concatenated in order (`window.cactus.energyHistory()`).
    pub fn all_energies(&self) -> Vec<f64> {
        self.episodes
            .iter()
            .flat_map(|e| e.energy.iter().copied())
            .collect()
    }

    /// Iterations kept in all.
    pub fn len(&self) -> usize {
        self.points
    }

    /// Whether nothing is kept.
    pub fn is_empty(&self) -> bool {
        self.points == 0
    }

    /// Call when a gizmo drag starts: the drag is a new edit.
    pub fn drag_began(&mut self) {
        self.drag_began = true;
    }

    /// Adds a reported slice. A new edit starts with an episode of the solver unless a
    /// drag is in progress that already has its edit (each drag frame restarts the
    /// solver's episode).
    pub fn push(&mut self, slice: Slice<'_>) {
        // While the drag lasts its frames belong to its edit, even those where the
        // solver settled before the next frame came.
        let continues_drag =
            slice.drag_edit && !self.drag_began && self.current().is_some_and(|e| e.drag.is_some());
        if (slice.episode_started && !continues_drag) || self.episodes.is_empty() {
            self.next_number += 1;
            self.episodes.push_back(Episode {
                number: self.next_number,
                ..Default::default()
            });
        }
        self.drag_began = false;
        let Some(ep) = self.episodes.back_mut() else {
            return;
        };
        let first = ep.next_iteration();
        ep.energy.extend_from_slice(slice.energies);
        let last = ep.iterations();
        if slice.dragging {
            let start = ep.drag.map_or(first, |[s, _]| s);
            ep.drag = Some([start, last.max(start)]);
        }
        ep.rms_edge_error.push([last as f64, slice.rms_edge_error]);
        ep.gradient.push([last as f64, slice.relative_gradient]);
        ep.settled = slice.converged || slice.capped;
        ep.capped = slice.capped;
        self.points += slice.energies.len();
        self.enforce_bounds();
    }

    /// Drops old edits, then the current edit's oldest iterations, until within bounds.
    fn enforce_bounds(&mut self) {
        while self.episodes.len() > MAX_EPISODES
            || (self.points > MAX_POINTS && self.episodes.len() > 1)
        {
            if let Some(old) = self.episodes.pop_front() {
                self.points -= old.energy.len();
            }
        }
        if self.points > MAX_POINTS
            && let Some(ep) = self.episodes.back_mut()
        {
            let drop = self.points - MAX_POINTS;
            ep.energy.drain(..drop);
            ep.dropped += drop;
            let first = ep.dropped as f64;
            ep.rms_edge_error.retain(|p| p[0] >= first);
            ep.gradient.retain(|p| p[0] >= first);
            self.points = MAX_POINTS;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slice(energies: &[f64], started: bool, dragging: bool, converged: bool) -> Slice<'_> {
        Slice {
            episode_started: started,
            energies,
            rms_edge_error: 0.01,
            relative_gradient: 0.1,
            converged,
            capped: false,
            dragging,
            drag_edit: dragging,
        }
    }

    #[test]
    fn a_drag_is_one_edit_with_one_span_and_the_next_change_a_new_one() {
        let mut h = EnergyHistory::default();
        h.push(slice(&[5.0, 4.0], true, false, true));
        h.drag_began();
        // Three drag frames, each restarting the solver's episode, then the settle.
        h.push(slice(&[4.0, 3.0], true, true, false));
        h.push(slice(&[3.5, 3.0], true, true, false));
        h.push(slice(&[3.2, 2.9], true, true, false));
        h.push(slice(&[2.8, 2.7], false, false, true));
        h.push(slice(&[2.7, 1.0], true, false, true));
        let eps: Vec<&Episode> = h.episodes().collect();
        assert_eq!(eps.len(), 3);
        assert_eq!(eps[1].energy.len(), 8);
        assert_eq!(eps[1].drag, Some([0, 5]));
        assert!(eps[1].settled && eps[2].settled);
        assert_eq!(eps.iter().map(|e| e.number).collect::<Vec<_>>(), [1, 2, 3]);
        assert_eq!(h.all_energies().len(), 12);
        assert_eq!(h.len(), 12);
    }

    #[test]
    fn episodes_of_poses_sent_during_the_drag_stay_in_its_edit_after_the_release() {
        let mut h = EnergyHistory::default();
        h.drag_began();
        h.push(slice(&[4.0, 3.0], true, true, true));
        // Released; the worker reports the episodes of the last drag poses afterwards.
        h.push(Slice {
            drag_edit: true,
            ..slice(&[3.0, 2.0], true, false, true)
        });
        assert_eq!(h.episodes().len(), 1);
        assert_eq!(
            h.current().and_then(|e| e.drag),
            Some([0, 1]),
            "span: the drag only"
        );
        h.push(slice(&[2.0, 1.0], true, false, true));
        assert_eq!(h.episodes().len(), 2, "the next change is a new edit");
    }

    #[test]
    fn a_new_drag_before_the_last_settled_is_a_new_edit() {
        let mut h = EnergyHistory::default();
        h.drag_began();
        h.push(slice(&[4.0, 3.0], true, true, false));
        h.drag_began();
        h.push(slice(&[4.0, 3.0], true, true, false));
        assert_eq!(h.episodes().len(), 2);
    }

    #[test]
    fn old_edits_and_then_old_iterations_are_dropped() {
        let mut h = EnergyHistory::default();
        for _ in 0..MAX_EPISODES + 3 {
            h.push(slice(&[2.0, 1.0], true, false, true));
        }
        assert_eq!(h.episodes().len(), MAX_EPISODES);
        assert_eq!(h.current().map(|e| e.number), Some(MAX_EPISODES as u64 + 3));
        let long = vec![1.0; MAX_POINTS + 10];
        h.push(slice(&long, true, false, false));
        assert_eq!(h.episodes().len(), 1);
        assert_eq!(h.len(), MAX_POINTS);
        let ep = h.current().expect("current");
        assert_eq!((ep.dropped, ep.energy.len()), (10, MAX_POINTS));
        assert_eq!(ep.next_iteration(), MAX_POINTS + 10);
    }
}
