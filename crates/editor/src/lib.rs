//! The Cactus editor: an eframe app with the 3D viewport and its panels.
//!
//! The UI library is kept apart from its shells: the native window lives in the root
//! `cactus` package ([`run_native`]), the browser shell in `crates/web`. Both build a
//! [`CactusApp`], and both may keep an [`EditorHandle`] to drive and read the editor from
//! outside (the web shell exposes it as `window.cactus`).
//!
//! - [`app`]: the `eframe::App` and the shared [`EditorHandle`].
//! - [`editor`]: editor state and the per-frame UI.
//! - [`document`]: the loaded mesh: rest and current positions, colours, versions.
//! - [`viewport`]: the 3D view widget: camera input and the paint callback.
//! - [`gpu`]: the wgpu paint callback and its GPU resources.
//! - [`backend`]: which graphics backend we got (`webgpu`, `webgl2`, `vulkan`, …).
//! - [`session`]: the live solve (factorize once per anchor set, budgeted warm steps).
//! - [`selection`]: painting anchors and handles (pure edits of the constraint set).
//! - [`gizmo`]: the translate/rotate gizmo on the active handle.
//! - [`undo`]: undo/redo of selection and handle edits.
//! - [`energy_plot`]: the energy-per-iteration plot.
//! - [`files`]: open, save, export, drag and drop; the shell's [`files::Platform`].
//! - `panels` and `tools`: the side panels and the pointer/keyboard tools.

pub mod app;
pub mod backend;
pub mod document;
pub mod editor;
pub mod energy_plot;
pub mod files;
pub mod gizmo;
pub mod gpu;
mod panels;
pub mod selection;
pub mod session;
mod tools;
pub mod undo;
pub mod viewport;

pub use app::{CactusApp, EditorHandle};
pub use backend::BackendInfo;
pub use editor::Editor;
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
            CactusApp::new(cc)
                .map(|app| Box::new(app) as Box<dyn eframe::App>)
                .map_err(|e| e.into())
        }),
    )
    .map_err(|e| e.to_string())
}
