//! The browser shell of the Cactus editor.
//!
//! `start(canvas_id)` runs the editor on a canvas (WebGPU where the browser has it, else
//! WebGL2) and, once the first frame is on screen, defines `window.cactus`: a handle for
//! tests and embedding pages (see [`api`]). The solver runs in a Web Worker
//! (`solver-worker.js`, which loads this same module and calls `worker_main`), so the
//! main thread only draws; `?solver=inline` in the page URL keeps it on the main thread.
//! Picked and dropped meshes are parsed in another worker (`parser-worker.js`,
//! `parser_main`), with a progress bar on the page.
//! The session is kept in IndexedDB (`web_store.rs`) and offered back after a reload.
//! The allocator counts the live heap of each instance for the soak test (`heap_stats`).
//! Native builds compile this crate empty.

#![warn(missing_docs)]

#[cfg(target_arch = "wasm32")]
pub mod api;

#[cfg(target_arch = "wasm32")]
mod heap_stats;

#[cfg(target_arch = "wasm32")]
mod parser;

#[cfg(target_arch = "wasm32")]
mod parser_worker;

#[cfg(target_arch = "wasm32")]
mod platform;

#[cfg(target_arch = "wasm32")]
mod start;

#[cfg(target_arch = "wasm32")]
mod web_store;

#[cfg(target_arch = "wasm32")]
mod wire_js;

#[cfg(target_arch = "wasm32")]
mod worker;

#[cfg(target_arch = "wasm32")]
mod worker_engine;

#[cfg(target_arch = "wasm32")]
pub use start::start;

#[cfg(target_arch = "wasm32")]
pub use heap_stats::heap_live_bytes;

#[cfg(target_arch = "wasm32")]
pub use parser::parser_main;

#[cfg(target_arch = "wasm32")]
pub use worker::worker_main;
