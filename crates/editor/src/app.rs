//! The `eframe::App` and the shared handle the shells use to drive the editor.

use std::cell::{RefCell, RefMut};
use std::rc::Rc;

use crate::backend::BackendInfo;
use crate::editor::Editor;
use crate::gpu::ViewportResources;

/// A shared handle to the editor state, for the web shell's `window.cactus` and tests.
///
/// The app and the handle share the same editor on one thread (the UI thread; on the web
/// the main thread). Calls from outside run between frames, never inside one.
#[derive(Clone)]
pub struct EditorHandle(Rc<RefCell<Editor>>);

impl EditorHandle {
    /// Runs `f` on the editor and asks egui to repaint afterwards.
    pub fn with<R>(&self, f: impl FnOnce(&mut Editor) -> R) -> R {
        let mut editor = self.lock();
        let result = f(&mut editor);
        editor.ctx().request_repaint();
        result
    }

    fn lock(&self) -> RefMut<'_, Editor> {
        self.0.borrow_mut()
    }
}

/// The Cactus editor as an eframe app (native window and web canvas).
pub struct CactusApp {
    handle: EditorHandle,
}

impl CactusApp {
    /// Creates the app. Needs eframe's wgpu renderer; errors with a clear message
    /// otherwise (the web shell shows it on the page).
    pub fn new(cc: &eframe::CreationContext<'_>) -> Result<Self, String> {
        let render_state = cc.wgpu_render_state.as_ref().ok_or(
            "the editor needs WebGPU or WebGL2 (wgpu), but no wgpu renderer could be created",
        )?;
        ViewportResources::install(render_state);
        crate::fonts::install(&cc.egui_ctx);
        let backend = BackendInfo::from_adapter(&render_state.adapter);
        log::info!("graphics backend: {} ({})", backend.name, backend.adapter);
        let editor = Editor::new(cc.egui_ctx.clone(), backend);
        Ok(Self {
            handle: EditorHandle(Rc::new(RefCell::new(editor))),
        })
    }

    /// A handle to the editor state, sharing it with this app.
    pub fn handle(&self) -> EditorHandle {
        self.handle.clone()
    }
}

impl eframe::App for CactusApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let mut editor = self.handle.lock();
        editor.ui(ui);
    }
}
