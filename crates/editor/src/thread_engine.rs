//! The live solver on a native worker thread, so a long factorization or a slow
//! iteration never blocks the window.

use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};

use cactus_live::{Command, Event, LiveSolver};

use crate::engine::SolveEngine;

/// How long the worker iterates before it reports the shape, ms. Shorter slices show
/// handle moves sooner; longer ones send fewer copies of the positions.
pub const SLICE_MS: f64 = 12.0;

/// A [`LiveSolver`] on its own thread; see the module docs. Dropping it lets the thread
/// finish its current slice and stop.
pub struct ThreadEngine {
    commands: Sender<Command>,
    events: Receiver<Event>,
    stopped: bool,
}

impl ThreadEngine {
    /// Starts the worker. `wake` is called (from the worker thread) after every event,
    /// e.g. `egui::Context::request_repaint`.
    pub fn spawn(wake: impl Fn() + Send + 'static) -> std::io::Result<Self> {
        let (command_tx, command_rx) = mpsc::channel::<Command>();
        let (event_tx, event_rx) = mpsc::channel::<Event>();
        std::thread::Builder::new()
            .name("cactus-solver".into())
            .spawn(move || run(&command_rx, &event_tx, &wake))?;
        Ok(Self {
            commands: command_tx,
            events: event_rx,
            stopped: false,
        })
    }
}

fn run(commands: &Receiver<Command>, events: &Sender<Event>, wake: &dyn Fn()) {
    let mut live = LiveSolver::new();
    loop {
        // Idle: block for the next command. Busy: take whatever arrived, then iterate.
        let mut pending = Vec::new();
        if live.is_idle() {
            match commands.recv() {
                Ok(c) => pending.push(c),
                Err(_) => return,
            }
        }
        loop {
            match commands.try_recv() {
                Ok(c) => pending.push(c),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => return,
            }
        }
        for command in cactus_live::coalesce(pending) {
            if let Some(event) = live.handle(command) {
                if events.send(event).is_err() {
                    return;
                }
                wake();
            }
        }
        if let Some(event) = live.pump(SLICE_MS) {
            if events.send(event).is_err() {
                return;
            }
            wake();
        }
    }
}

impl SolveEngine for ThreadEngine {
    fn send(&mut self, command: Command) {
        // A send fails only if the worker has stopped, which `poll` reports.
        let _ = self.commands.send(command);
    }

    fn poll(&mut self, _budget_ms: Option<f64>) -> Vec<Event> {
        let mut events: Vec<Event> = self.events.try_iter().collect();
        if !self.stopped && matches!(self.events.try_recv(), Err(TryRecvError::Disconnected)) {
            self.stopped = true;
            events.push(Event::Failed {
                epoch: cactus_live::ENGINE_FAILED,
                message: "the solver thread stopped unexpectedly; save the scene and reload"
                    .to_string(),
            });
        }
        events
    }

    fn is_inline(&self) -> bool {
        false
    }

    fn name(&self) -> &'static str {
        "worker thread"
    }
}
