//! The solver side of an engine that runs off the UI thread, the same for the native
//! solver thread and the browser's Web Worker: commands wait in an inbox and are applied,
//! coalesced, at the start of the next slice; a slice then iterates for [`SLICE_MS`]
//! (while a drag lasts or commands keep coming) or [`SETTLE_SLICE_MS`] (settling);
//! events leave through an [`Outbox`] (one merged progress per acknowledgement), and the
//! solver runs at most [`MAX_SLICES_AHEAD`] slices past the last acknowledged one while
//! the user acts, [`SETTLE_SLICES_AHEAD`] while the shape settles.
//!
//! The shells only move messages: the native thread blocks on its channel while
//! [`Driver::has_work`] is false, the Web Worker schedules a task per slice.
//!
//! ```
//! use cactus_live::{Command, Driver, Event};
//!
//! let mut driver = Driver::new();
//! assert!(!driver.has_work());
//! // The mesh, sent once; then a setup on it. It fails (a triangle with a vertex out of
//! // range), and says so at the next slice.
//! let mesh = cactus_live::MeshData {
//!     mesh_id: 5,
//!     rest_pos: vec![[0.0; 3]; 3],
//!     triangles: vec![[0, 1, 7]],
//! };
//! assert!(driver.receive(Command::Mesh(Box::new(mesh))).is_empty());
//! let setup = cactus_live::Setup {
//!     epoch: 1,
//!     mesh_id: 5,
//!     constraints: Default::default(),
//!     options: Default::default(),
//!     run: Default::default(),
//!     cur_pos: vec![[0.0; 3]; 3],
//! };
//! assert!(driver.receive(Command::Setup(Box::new(setup))).is_empty());
//! assert!(driver.has_work());
//! let events = driver.slice();
//! assert!(matches!(events.as_slice(), [Event::Failed { epoch: 1, .. }]));
//! assert!(!driver.has_work());
//! ```

use crate::live_solver::LiveSolver;
use crate::message::{Command, Event, coalesce};
use crate::outbox::Outbox;

/// How long one slice iterates before the shape is reported, ms. Shorter slices show
/// handle moves sooner; longer ones send fewer copies of the positions.
pub const SLICE_MS: f64 = 12.0;

/// How long one slice iterates once the shape is settling (no drag in progress and no
/// command in the last slice), ms: fewer copies of the shape for a receiver that only
/// shows it, and still at most this long before a new command is read.
pub const SETTLE_SLICE_MS: f64 = 48.0;

/// Slices the solver runs past the last one the receiver acknowledged while the user
/// acts (a drag, or commands coming in). A receiver that draws slowly (software
/// rendering on the same CPU) then gets the CPU back instead of competing with a solver
/// whose results it cannot show yet, and the gizmo keeps following the mouse.
///
/// Measured with `web/bench/drag-bench.mjs webgpu` (headless Chromium, software WebGPU,
/// two cores), nefertiti_50k: with 4, the solver ran 470 iterations during the drag
/// and needed 100 more over 3.0–3.3 s after mouse-up; with 8, 880–900 during the drag
/// and 67–69 over 2.1–2.4 s, the page's frames as smooth (the longest gap 383–417 ms
/// against 400–417 ms).
pub const MAX_SLICES_AHEAD: u32 = 8;

/// Slices the solver runs past the last acknowledged one while the shape settles: the
/// receiver then only shows the shape, and making the solver wait for it delays the
/// converged shape (nefertiti_50k, as above: 104 iterations over 6.0 s after mouse-up
/// with 4 slices of 12 ms, while they compute in 2.0 s).
pub const SETTLE_SLICES_AHEAD: u32 = 16;

/// A [`LiveSolver`] with its inbox, outbox and flow control; see the module docs.
#[derive(Default)]
pub struct Driver {
    live: LiveSolver,
    outbox: Outbox,
    /// Commands received and not yet applied.
    inbox: Vec<Command>,
    /// Slices with progress run since the receiver last acknowledged.
    ahead: u32,
    /// The last slice applied commands.
    commanded: bool,
}

impl Driver {
    /// An idle driver with no problem.
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes a command from the receiver. [`Command::Ack`] is flow control: it releases
    /// the progress waiting in the outbox, returned here to be sent at once. Every other
    /// command waits for the next [`Driver::slice`].
    pub fn receive(&mut self, command: Command) -> Vec<Event> {
        if command == Command::Ack {
            self.ahead = 0;
            self.outbox.ack();
            return self.outbox.take();
        }
        self.inbox.push(command);
        Vec::new()
    }

    /// Whether [`Driver::slice`] has something to do: commands to apply, or iterations
    /// to run while the receiver is not too far behind.
    pub fn has_work(&self) -> bool {
        !self.inbox.is_empty() || (self.ahead < self.slices_ahead() && !self.live.is_idle())
    }

    /// The shape only settles: no drag in progress, and no command arrived for the last
    /// slice or since.
    fn settling(&self) -> bool {
        !(self.live.dragging() || self.commanded || !self.inbox.is_empty())
    }

    /// How long the next slice iterates, ms: [`SETTLE_SLICE_MS`] while the shape
    /// settles, else [`SLICE_MS`].
    pub fn slice_ms(&self) -> f64 {
        if self.settling() {
            SETTLE_SLICE_MS
        } else {
            SLICE_MS
        }
    }

    /// How many slices the solver may run past the last acknowledged one now:
    /// [`SETTLE_SLICES_AHEAD`] while the shape settles, else [`MAX_SLICES_AHEAD`].
    pub fn slices_ahead(&self) -> u32 {
        if self.settling() {
            SETTLE_SLICES_AHEAD
        } else {
            MAX_SLICES_AHEAD
        }
    }

    /// One slice: applies the queued commands (coalesced: a burst of setups costs one
    /// factorization), then iterates for up to [`Driver::slice_ms`] unless the receiver
    /// is [`Driver::slices_ahead`] slices behind. Returns the events to send now.
    pub fn slice(&mut self) -> Vec<Event> {
        let budget_ms = self.slice_ms();
        let slices_ahead = self.slices_ahead();
        self.commanded = !self.inbox.is_empty();
        let queued = std::mem::take(&mut self.inbox);
        let received = queued.len();
        let commands = coalesce(queued);
        self.live.count_dropped(received - commands.len());
        for command in commands {
            if let Some(event) = self.live.handle(command) {
                self.outbox.push(event);
            }
        }
        if self.ahead < slices_ahead
            && let Some(event) = self.live.pump(budget_ms)
        {
            if matches!(event, Event::Progress(_)) {
                self.ahead += 1;
            }
            self.outbox.push(event);
        }
        self.outbox.take()
    }
}
