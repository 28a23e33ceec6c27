//! Flow control for a solver that runs ahead of its receiver: progress waits in an
//! outbox until the receiver has applied what it got ([`Command::Ack`]), and progress
//! that piles up meanwhile is merged into one event (energies appended, latest shape).
//!
//! A browser main thread that draws a frame in 50 ms while the worker iterates every
//! 20 ms then gets one message per frame instead of a queue of full position copies.
//!
//! [`Command::Ack`]: crate::Command::Ack

use crate::message::{Event, Progress};

/// Events waiting for the receiver; see the module docs.
#[derive(Debug)]
pub struct Outbox {
    waiting: Vec<Event>,
    /// The receiver has applied everything sent so far.
    credit: bool,
}

impl Default for Outbox {
    fn default() -> Self {
        Self {
            waiting: Vec::new(),
            credit: true,
        }
    }
}

impl Outbox {
    /// Queues an event. Progress of the same shape epoch that continues the waiting
    /// progress (no new episode) is merged into it.
    pub fn push(&mut self, event: Event) {
        if let Event::Progress(later) = event {
            if let Some(Event::Progress(earlier)) = self.waiting.last_mut()
                && earlier.epoch == later.epoch
                && !later.episode_started
            {
                merge(earlier, *later);
                return;
            }
            self.waiting.push(Event::Progress(later));
        } else {
            self.waiting.push(event);
        }
    }

    /// The receiver applied what it got: the next [`Outbox::take`] may send.
    pub fn ack(&mut self) {
        self.credit = true;
    }

    /// Events to send now. Setup answers and failures go at once; progress only with
    /// credit, which sending it uses up. Earlier progress events lose their positions
    /// (the receiver only shows the latest shape), never their energies.
    pub fn take(&mut self) -> Vec<Event> {
        let has_progress = self.waiting.iter().any(|e| matches!(e, Event::Progress(_)));
        if has_progress && !self.credit {
            let (now, later): (Vec<Event>, Vec<Event>) = std::mem::take(&mut self.waiting)
                .into_iter()
                .partition(|e| !matches!(e, Event::Progress(_)));
            self.waiting = later;
            return now;
        }
        if has_progress {
            self.credit = false;
        }
        let mut out = std::mem::take(&mut self.waiting);
        if let Some(last) = out.iter().rposition(|e| matches!(e, Event::Progress(_))) {
            for e in &mut out[..last] {
                if let Event::Progress(p) = e {
                    p.positions = Vec::new();
                }
            }
        }
        out
    }

    /// Whether nothing is waiting.
    pub fn is_empty(&self) -> bool {
        self.waiting.is_empty()
    }
}

fn merge(earlier: &mut Progress, later: Progress) {
    earlier.commands = later.commands;
    earlier.energies.extend(later.energies);
    earlier.last = later.last;
    earlier.episode_iterations = later.episode_iterations;
    earlier.converged = later.converged;
    earlier.capped = later.capped;
    earlier.relative_gradient = later.relative_gradient;
    earlier.positions = later.positions;
}
