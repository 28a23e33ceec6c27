//! The live ARAP solve behind the Cactus editor, kept apart from any UI.
//!
//! The editor talks to the solver only through messages: it sends [`Command`]s (a new
//! problem, moved handles, a new shape) and receives [`Event`]s (the factorization is
//! ready, progress with the latest positions and energies). A [`LiveSolver`] consumes
//! the commands and runs warm-started iterations in budgeted slices with
//! [`LiveSolver::pump`]. Because nothing is shared, the same solver runs
//!
//! - inline on the UI thread (tests, and the fallback when no worker can start),
//! - on a native worker thread (the native window), or
//! - in a Web Worker (the browser), where messages cross as [`wire::Wire`] buffers.
//!
//! - [`message`]: the command and event types.
//! - [`live_solver`]: the state machine that turns commands into progress.
//! - [`outbox`]: flow control, so a solver running ahead sends one merged progress per
//!   acknowledgement.
//! - [`driver`]: the loop of an off-thread engine (inbox, coalesced commands, slices,
//!   outbox), shared by the native solver thread and the Web Worker.
//! - [`wire`]: a flat encoding of both (a small JSON header plus `f64`/`u32` arrays),
//!   for `postMessage` with transferable buffers.

#![warn(missing_docs)]

pub mod driver;
pub mod live_solver;
pub mod message;
pub mod outbox;
pub mod wire;

pub use driver::{Driver, MAX_SLICES_AHEAD, SETTLE_SLICE_MS, SETTLE_SLICES_AHEAD, SLICE_MS};
pub use live_solver::LiveSolver;
pub use message::{Command, ENGINE_FAILED, Event, MeshData, Progress, Ready, Setup, coalesce};
pub use outbox::Outbox;

/// Milliseconds on a monotonic clock (native, browser main thread and Web Workers).
pub fn now_ms() -> f64 {
    use std::sync::OnceLock;
    static START: OnceLock<web_time::Instant> = OnceLock::new();
    START
        .get_or_init(web_time::Instant::now)
        .elapsed()
        .as_secs_f64()
        * 1e3
}
