//! The live solver on a native worker thread, so a long factorization or a slow
//! iteration never blocks the window.

use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};

use cactus_live::{Command, Driver, Event};

use crate::engine::SolveEngine;

/// A [`Driver`] on its own thread; see the module docs. Dropping it lets the thread
/// finish its current slice and stop.
pub struct ThreadEngine {
    commands: Sender<Command>,
    events: Receiver<Event>,
    stopped: bool,
}

impl ThreadEngine {
    /// Starts the worker. `wake` is called (from the worker thread) after every batch of
    /// events, e.g. `egui::Context::request_repaint`.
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

/// The thread's loop: blocks for a command while the driver has nothing to do, takes
/// whatever else arrived, runs a slice. Returns when either channel closes.
fn run(commands: &Receiver<Command>, events: &Sender<Event>, wake: &dyn Fn()) {
    let mut driver = Driver::new();
    let post = |out: Vec<Event>| -> bool {
        let any = !out.is_empty();
        for event in out {
            if events.send(event).is_err() {
                return false;
            }
        }
        if any {
            wake();
        }
        true
    };
    loop {
        if !driver.has_work() {
            match commands.recv() {
                Ok(c) => {
                    if !post(driver.receive(c)) {
                        return;
                    }
                }
                Err(_) => return,
            }
        }
        loop {
            match commands.try_recv() {
                Ok(c) => {
                    if !post(driver.receive(c)) {
                        return;
                    }
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => return,
            }
        }
        if driver.has_work() && !post(driver.slice()) {
            return;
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
        if events.iter().any(|e| matches!(e, Event::Progress(_))) {
            // Applied once this frame's tick returns: the thread may send the next one.
            self.send(Command::Ack);
        }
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
