//! Where the live solver runs: the editor only sends [`Command`]s and applies
//! [`Event`]s, so the solve can sit on the UI thread ([`InlineEngine`]), a native
//! worker thread ([`crate::thread_engine::ThreadEngine`]) or a Web Worker (the web
//! shell's engine).

use cactus_live::{Command, Event, LiveSolver};

/// A place the live solver runs.
pub trait SolveEngine {
    /// Sends a command. Worker engines return at once; the inline engine applies it here
    /// (a setup factorizes before this returns).
    fn send(&mut self, command: Command);

    /// Events that arrived since the last poll. With `Some(budget_ms)` the inline engine
    /// first runs iterations for up to that long; worker engines only collect.
    fn poll(&mut self, budget_ms: Option<f64>) -> Vec<Event>;

    /// Whether the solver runs on the calling thread, so the UI has to keep repainting
    /// while it has work. Worker engines instead wake the UI when an event arrives.
    fn is_inline(&self) -> bool;

    /// A short name for the status bar: `inline`, `worker thread` or `web worker`.
    fn name(&self) -> &'static str;
}

/// The live solver on the calling (UI) thread, within the per-frame budget.
#[derive(Default)]
pub struct InlineEngine {
    live: LiveSolver,
    events: Vec<Event>,
}

impl SolveEngine for InlineEngine {
    fn send(&mut self, command: Command) {
        if let Some(event) = self.live.handle(command) {
            self.events.push(event);
        }
    }

    fn poll(&mut self, budget_ms: Option<f64>) -> Vec<Event> {
        if let Some(budget) = budget_ms
            && let Some(event) = self.live.pump(budget)
        {
            self.events.push(event);
        }
        std::mem::take(&mut self.events)
    }

    fn is_inline(&self) -> bool {
        true
    }

    fn name(&self) -> &'static str {
        "inline"
    }
}
