//! The native shell's file dialogs: the system's open and save dialogs (rfd, through the
//! XDG desktop portal or zenity on Linux), each on a background thread so the window keeps
//! drawing while a dialog is open. Results come back through [`Platform::poll`].

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};

use crate::editor::Level;
use crate::files::{FileKind, Platform, PlatformEvent};

/// Extensions the open dialog offers for meshes.
pub const MESH_EXTENSIONS: [&str; 6] = ["obj", "off", "ply", "stl", "gz", "json"];

/// System file dialogs; see the module docs.
pub struct NativePlatform {
    events_tx: Sender<PlatformEvent>,
    events: Receiver<PlatformEvent>,
    /// A dialog is open (one at a time, like a modal dialog).
    open: Arc<AtomicBool>,
    wake: Arc<dyn Fn() + Send + Sync>,
}

impl NativePlatform {
    /// Dialog results wake the UI with `wake` (e.g. `egui::Context::request_repaint`).
    pub fn new(wake: impl Fn() + Send + Sync + 'static) -> Self {
        let (events_tx, events) = mpsc::channel();
        Self {
            events_tx,
            events,
            open: Arc::new(AtomicBool::new(false)),
            wake: Arc::new(wake),
        }
    }

    /// Runs `dialog` on its own thread unless one is already open.
    fn spawn(&self, dialog: impl FnOnce() -> Option<PlatformEvent> + Send + 'static) {
        if self.open.swap(true, Ordering::SeqCst) {
            let _ = self.events_tx.send(PlatformEvent::Message(
                Level::Info,
                "A file dialog is already open.".to_string(),
            ));
            return;
        }
        let (tx, open, wake) = (
            self.events_tx.clone(),
            Arc::clone(&self.open),
            Arc::clone(&self.wake),
        );
        let spawned = std::thread::Builder::new()
            .name("cactus-file-dialog".into())
            .spawn(move || {
                if let Some(event) = dialog() {
                    let _ = tx.send(event);
                }
                open.store(false, Ordering::SeqCst);
                wake();
            });
        if let Err(err) = spawned {
            self.open.store(false, Ordering::SeqCst);
            let _ = self.events_tx.send(PlatformEvent::Message(
                Level::Error,
                format!("could not open a file dialog: {err}"),
            ));
        }
    }
}

impl Platform for NativePlatform {
    fn request_open(&self, kind: FileKind) {
        self.spawn(move || {
            let dialog = match kind {
                FileKind::Mesh => rfd::FileDialog::new()
                    .set_title("Open mesh")
                    .add_filter("Meshes and scenes", &MESH_EXTENSIONS),
                FileKind::Scene => rfd::FileDialog::new()
                    .set_title("Load scene")
                    .add_filter("SCENE.json", &["json"]),
            };
            let path = dialog.add_filter("All files", &["*"]).pick_file()?;
            let name = path.file_name().map_or_else(
                || path.display().to_string(),
                |n| n.to_string_lossy().into(),
            );
            Some(match std::fs::read(&path) {
                Ok(bytes) => PlatformEvent::Opened { name, bytes },
                Err(e) => PlatformEvent::Message(Level::Error, format!("{}: {e}", path.display())),
            })
        });
    }

    fn save(&self, name: &str, bytes: &[u8]) -> Result<Option<String>, String> {
        let (name, bytes) = (name.to_string(), bytes.to_vec());
        self.spawn(move || {
            let ext = name.rsplit_once('.').map_or("", |(_, e)| e).to_string();
            let mut dialog = rfd::FileDialog::new()
                .set_title("Save as")
                .set_file_name(&name);
            if !ext.is_empty() {
                dialog = dialog.add_filter(ext.to_ascii_uppercase(), &[ext.as_str()]);
            }
            let path = dialog.save_file()?;
            Some(match std::fs::write(&path, &bytes) {
                Ok(()) => PlatformEvent::Message(Level::Info, format!("Saved {}", path.display())),
                Err(e) => PlatformEvent::Message(Level::Error, format!("{}: {e}", path.display())),
            })
        });
        Ok(None)
    }

    fn poll(&self) -> Vec<PlatformEvent> {
        self.events.try_iter().collect()
    }
}
