//! The Cactus editor: an eframe app with the 3D viewport and its panels.
//!
//! The UI library is kept apart from its shells: the native window lives in the root
//! `cactus` package ([`run_native`]), the browser shell in `crates/web`. Both build a
//! [`CactusApp`], and both may keep an [`EditorHandle`] to drive and read the editor from
//! outside (the web shell exposes it as `window.cactus`).
//!
//! - [`app`]: the `eframe::App` and the shared [`EditorHandle`].
//! - [`editor`]: editor state and the per-frame UI.
//! - [`demo_move`]: a demo's suggested first move, and the flipped-triangle count.
//! - [`document`]: the loaded mesh: rest and current positions, colours, versions.
//! - [`viewport`]: the 3D view widget: camera input and the paint callback.
//! - [`gpu`]: the wgpu paint callback and its GPU resources.
//! - [`backend`]: which graphics backend we got (`webgpu`, `webgl2`, `vulkan`, …).
//! - [`session`]: the live solve as the editor sees it (refactorize once per anchor set,
//!   energy history, status), talking to the solver only by messages.
//! - [`engine`]: where the solver runs: [`engine::InlineEngine`] (UI thread) or
//!   [`thread_engine::ThreadEngine`] (native worker thread); the web shell adds a Web
//!   Worker.
//! - [`session_store`] and [`session_restore`]: the saved session (versioned,
//!   checksummed) and the start-up offer to restore it.
//! - [`selection`]: painting anchors and handles (pure edits of the constraint set).
//! - [`gizmo`]: the translate/rotate gizmo on the active handle.
//! - [`undo`]: undo/redo of selection, handle and pose edits (exact shapes, bounded
//!   in bytes).
//! - [`transform_panel`]: the active handle's numeric transform (move and XYZ angles).
//! - [`energy_history`]: the iterations of the last edits, bounded, for the plot.
//! - [`energy_plot`]: the plot of energy, edge error or gradient per iteration.
//! - [`fonts`]: egui's fonts less the colour emoji font (a smaller web download).
//! - [`messages`]: the Messages log (grouped by mesh, bounded) and its error notification.
//! - [`files`]: open, save, export, drag and drop; the shell's [`files::Platform`].
//! - `native_platform`: the native window's system file dialogs (rfd).
//! - `native_store`: the native window's saved session, a file in the data directory.
//! - `panels` and `tools`: the side panels and the pointer/keyboard tools.

#![warn(missing_docs)]

pub mod app;
pub mod backend;
pub mod demo_move;
pub mod document;
pub mod editor;
mod editor_access;
pub mod energy_history;
pub mod energy_plot;
pub mod engine;
pub mod files;
pub mod fonts;
pub mod gizmo;
pub mod gpu;
pub mod mesh_parser;
pub mod messages;
#[cfg(not(target_arch = "wasm32"))]
pub mod native_platform;
#[cfg(not(target_arch = "wasm32"))]
pub mod native_store;
mod panels;
pub mod selection;
pub mod session;
pub mod session_restore;
pub mod session_store;
#[cfg(not(target_arch = "wasm32"))]
pub mod thread_engine;
mod tools;
pub mod transform_panel;
pub mod undo;
pub mod viewport;

pub use app::{CactusApp, EditorHandle};
pub use backend::BackendInfo;
pub use editor::Editor;
pub use editor_access::BRUSH_RADIUS_RANGE;
pub use files::{FileKind, Platform};

/// Opens the editor in a native window and runs until it is closed.
#[cfg(not(target_arch = "wasm32"))]
pub fn run_native() -> Result<(), String> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Cactus")
            .with_inner_size([1280.0, 800.0]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "Cactus",
        options,
        Box::new(|cc| {
            let app = CactusApp::new(cc)?;
            let ctx = cc.egui_ctx.clone();
            let platform = native_platform::NativePlatform::new(move || ctx.request_repaint());
            app.handle().with(|e| e.set_platform(Box::new(platform)));
            // The session survives a closed window (offered back at the next start).
            if let Some(store) = native_store::FileStore::in_data_dir() {
                app.handle().with(|e| e.set_session_store(Box::new(store)));
            }
            // Solve on a worker thread so the window never waits for the solver.
            let ctx = cc.egui_ctx.clone();
            match thread_engine::ThreadEngine::spawn(move || ctx.request_repaint()) {
                Ok(engine) => app
                    .handle()
                    .with(|e| e.session.set_engine(Box::new(engine))),
                Err(err) => log::warn!("no solver thread ({err}); solving on the UI thread"),
            }
            Ok(Box::new(app) as Box<dyn eframe::App>)
        }),
    )
    .map_err(|e| e.to_string())
}
