//! The solver side of an engine that runs off the UI thread, the same for the native
//! solver thread and the browser's Web Worker: commands wait in an inbox and are applied,
//! coalesced, at the start of the next slice; a slice then iterates for [`SLICE_MS`];
//! events leave through an [`Outbox`] (one merged progress per acknowledgement), and the
//! solver runs at most [`MAX_SLICES_AHEAD`] slices past the last acknowledged one.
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

/// Slices the solver runs past the last one the receiver acknowledged. A receiver that
/// draws slowly (software rendering on the same CPU) then gets the CPU back instead of
/// competing with a solver whose results it cannot show yet.
pub const MAX_SLICES_AHEAD: u32 = 4;

/// A [`LiveSolver`] with its inbox, outbox and flow control; see the module docs.
#[derive(Default)]
pub struct Driver {
    live: LiveSolver,
    outbox: Outbox,
    /// Commands received and not yet applied.
    inbox: Vec<Command>,
    /// Slices with progress run since the receiver last acknowledged.
    ahead: u32,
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
        !self.inbox.is_empty() || (self.ahead < MAX_SLICES_AHEAD && !self.live.is_idle())
    }

    /// One slice: applies the queued commands (coalesced: a burst of setups costs one
    /// factorization), then iterates for up to [`SLICE_MS`] unless the receiver is
    /// [`MAX_SLICES_AHEAD`] slices behind. Returns the events to send now.
    pub fn slice(&mut self) -> Vec<Event> {
        let queued = std::mem::take(&mut self.inbox);
        let received = queued.len();
        let commands = coalesce(queued);
        self.live.count_dropped(received - commands.len());
        for command in commands {
            if let Some(event) = self.live.handle(command) {
                self.outbox.push(event);
            }
        }
        if self.ahead < MAX_SLICES_AHEAD
            && let Some(event) = self.live.pump(SLICE_MS)
        {
            if matches!(event, Event::Progress(_)) {
                self.ahead += 1;
            }
            self.outbox.push(event);
        }
        self.outbox.take()
    }
}
