//! Opening, saving and exporting: meshes and SCENE.json, by file picker, drag and drop,
//! download (web) or the system's file dialogs (native, [`crate::native_platform`]), with
//! a typed-path window as the fallback.

use crate::document::Document;
use crate::editor::{Editor, Level};
use crate::mesh_parser::{MeshParser, ParseUpdate};

/// What a file dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A mesh (OBJ, OFF, PLY, STL, optionally .gz).
    Mesh,
    /// A SCENE.json.
    Scene,
}

/// What a shell's file dialog produced since the last frame.
#[derive(Clone, Debug, PartialEq)]
pub enum PlatformEvent {
    /// The user picked a file; open it like a dropped one.
    Opened {
        /// File name (decides scene vs mesh, and names the mesh).
        name: String,
        /// The file's bytes.
        bytes: Vec<u8>,
    },
    /// A line for the Messages panel (saved, or why not).
    Message(Level, String),
}

/// File dialogs of a shell. The web shell opens the browser's file picker (and later
/// calls [`Editor::open_bytes`] through its handle) and saves by download; the native
/// shell opens the system's dialogs on a background thread and reports through
/// [`Platform::poll`].
pub trait Platform {
    /// Asks the user for a file of `kind`; the result arrives asynchronously.
    fn request_open(&self, kind: FileKind);
    /// Offers `bytes` to the user as a file called `name`. Returns where it went when it
    /// is done at once, `None` when the result comes later through [`Platform::poll`].
    fn save(&self, name: &str, bytes: &[u8]) -> Result<Option<String>, String>;
    /// Results of dialogs that finished since the last call (the editor polls every
    /// frame).
    fn poll(&self) -> Vec<PlatformEvent> {
        Vec::new()
    }
    /// Reads a file dropped on the page and opens it (web only: reading is async).
    #[cfg(target_arch = "wasm32")]
    fn read_dropped(&self, file: egui::DroppedFileHandle);
}

/// The native path dialog (an egui window with a path field).
pub(crate) struct PathDialog {
    /// Open or save.
    pub(crate) save: Option<(String, Vec<u8>)>,
    /// What an open is for.
    pub(crate) kind: FileKind,
    /// The path being typed.
    pub(crate) path: String,
}

/// Files at least this big (bytes) show "Loading…" for a frame before they are parsed,
/// which blocks the UI thread (about 1.5 s for a million vertices in the browser).
pub const SHOW_LOADING_BYTES: usize = 4 << 20;

/// A picked or dropped mesh file being parsed by the editor's [`MeshParser`].
pub(crate) struct PendingOpen {
    name: String,
    /// The file's size in bytes.
    len: usize,
    /// The fraction of the file read so far, as the parser last said.
    progress: f64,
    /// The loading notice has been drawn once (the inline parser runs after that).
    shown: bool,
}

impl Editor {
    /// Opens a file the user picked or dropped: a `.json` name is a scene, anything else
    /// a mesh. Meshes of [`SHOW_LOADING_BYTES`] and more go to the editor's
    /// [`MeshParser`] (in the browser a Web Worker: the page keeps drawing, with a
    /// progress bar), after a loading notice is on screen. Errors are shown in the UI;
    /// the current mesh and edits stay.
    pub fn open_bytes(&mut self, name: &str, bytes: &[u8]) {
        let scene = name.to_ascii_lowercase().ends_with(".json");
        if bytes.len() >= SHOW_LOADING_BYTES && !scene {
            self.pending_open = Some(PendingOpen {
                name: name.to_string(),
                len: bytes.len(),
                progress: 0.0,
                shown: false,
            });
            self.parser.start(name, bytes.to_vec());
            self.ctx.request_repaint();
            return;
        }
        self.open_bytes_now(name, bytes);
    }

    /// Whether a picked or dropped file is being parsed (its name, if so).
    pub fn pending_open(&self) -> Option<&str> {
        self.pending_open.as_ref().map(|p| p.name.as_str())
    }

    /// The fraction of the file being parsed that has been read (0 to 1), if one is.
    pub fn pending_open_progress(&self) -> Option<f64> {
        self.pending_open.as_ref().map(|p| p.progress)
    }

    /// Parses picked and dropped mesh files from now on with `parser` (the browser's
    /// parser worker); a parse in progress is abandoned.
    pub fn set_parser(&mut self, parser: Box<dyn MeshParser>) {
        self.parser = parser;
        self.pending_open = None;
    }

    /// Applies what the parser reports (once the loading notice has been on screen for
    /// a frame), and draws the notice with its progress bar while the parse runs.
    pub(crate) fn pending_open_ui(&mut self, ui: &egui::Ui) {
        let Some(pending) = self.pending_open.as_mut() else {
            // A parse abandoned (another mesh loaded meanwhile): drop what it says.
            self.parser.poll();
            return;
        };
        if pending.shown && ui.ctx().current_pass_index() == 0 {
            for update in self.parser.poll() {
                match update {
                    ParseUpdate::Progress(f) => {
                        if let Some(p) = self.pending_open.as_mut() {
                            p.progress = f.clamp(0.0, 1.0);
                        }
                    }
                    ParseUpdate::Done(result) => {
                        let Some(p) = self.pending_open.take() else {
                            continue;
                        };
                        let result = result.map(|parsed| {
                            self.set_document(Document::new(
                                p.name.as_str(),
                                parsed.mesh,
                                parsed.report_lines,
                            ));
                        });
                        self.report(result);
                    }
                }
            }
        }
        let Some(pending) = self.pending_open.as_mut() else {
            return;
        };
        pending.shown = true;
        let text = format!(
            "Loading {} ({:.1} MB)…",
            pending.name,
            pending.len as f64 / 1e6
        );
        let progress = pending.progress;
        egui::Area::new(egui::Id::new("loading_notice"))
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .order(egui::Order::Foreground)
            .show(ui.ctx(), |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.horizontal(|ui| {
                        ui.spinner();
                        ui.label(text);
                    });
                    if progress > 0.0 {
                        let label = if progress < 1.0 {
                            format!("{:.0} % read", 100.0 * progress)
                        } else {
                            "checking the mesh…".to_string()
                        };
                        ui.add(egui::ProgressBar::new(progress as f32).text(label));
                    }
                });
            });
        ui.ctx().request_repaint();
    }

    fn open_bytes_now(&mut self, name: &str, bytes: &[u8]) {
        let result = if name.to_ascii_lowercase().ends_with(".json") {
            std::str::from_utf8(bytes)
                .map_err(|_| format!("{name}: not UTF-8 text"))
                .and_then(|text| {
                    self.load_scene_json(text)
                        .map_err(|e| format!("{name}: {e}"))?;
                    // The scene's handles may sit anywhere: show the mesh and the gizmo.
                    self.frame_all();
                    Ok(())
                })
        } else {
            self.load_mesh_bytes(name, bytes)
        };
        self.report(result);
    }

    pub(crate) fn request_open(&mut self, kind: FileKind) {
        match &self.platform {
            Some(p) => p.request_open(kind),
            None => self.open_path_dialog(None, kind),
        }
    }

    fn offer_save(&mut self, name: String, bytes: Vec<u8>) -> Result<(), String> {
        match &self.platform {
            Some(p) => {
                if let Some(where_to) = p.save(&name, &bytes)? {
                    self.messages
                        .push((Level::Info, format!("Saved {where_to}")));
                }
            }
            None => self.open_path_dialog(Some((name, bytes)), FileKind::Mesh),
        }
        Ok(())
    }

    /// Opens the typed-path window: to save `save` (name, bytes), or to open a file of
    /// `kind` when `save` is `None`.
    pub(crate) fn open_path_dialog(&mut self, save: Option<(String, Vec<u8>)>, kind: FileKind) {
        self.path_dialog = Some(PathDialog {
            path: save.as_ref().map(|(n, _)| n.clone()).unwrap_or_default(),
            save,
            kind,
        });
    }

    /// Applies what the shell's dialogs produced since the last frame.
    pub(crate) fn poll_platform(&mut self) {
        let events = self.platform.as_ref().map(|p| p.poll()).unwrap_or_default();
        for event in events {
            match event {
                PlatformEvent::Opened { name, bytes } => self.open_bytes(&name, &bytes),
                PlatformEvent::Message(level, text) => self.messages.push((level, text)),
            }
        }
    }

    /// The deformed mesh (current positions, input vertex order) as a file of `format`.
    pub fn export_bytes(&self, format: cactus_mesh::Format) -> Result<(String, Vec<u8>), String> {
        let doc = self.doc.as_ref().ok_or("no mesh to export")?;
        let bytes = cactus_mesh::write(format, &doc.cur_pos, &doc.triangles)
            .map_err(|e| format!("export: {e}"))?;
        let stem = file_stem(&doc.name);
        let ext = match format {
            cactus_mesh::Format::Obj => "obj",
            cactus_mesh::Format::Off => "off",
            cactus_mesh::Format::Ply => "ply",
            cactus_mesh::Format::Stl => "stl",
        };
        Ok((format!("{stem}-deformed.{ext}"), bytes))
    }

    /// File → Export: offers the deformed mesh as a file of `format` (download or dialog).
    pub fn export_mesh(&mut self, format: cactus_mesh::Format) -> Result<(), String> {
        let (name, bytes) = self.export_bytes(format)?;
        self.offer_save(name, bytes)?;
        self.exported_edits = self.edits;
        Ok(())
    }

    /// File → Save scene: offers the SCENE.json of the current edits, named after the
    /// mesh (`dino_14k.off` → `dino_14k.scene.json`; `scene.json` without a mesh).
    pub fn save_scene(&mut self) -> Result<(), String> {
        let json = self.scene().to_json_pretty();
        let name = match &self.doc {
            Some(doc) => format!("{}.scene.json", file_stem(&doc.name)),
            None => "scene.json".to_string(),
        };
        self.offer_save(name, json.into_bytes())?;
        self.exported_edits = self.edits;
        Ok(())
    }

    /// Files dropped on the window: read natively here, handed to the shell on the web
    /// (browsers read files asynchronously).
    /// While files are dragged over the window or page: a drop zone over everything that
    /// says what can be dropped.
    pub(crate) fn drop_zone_ui(&self, ui: &egui::Ui) {
        let names: Vec<String> = ui.input(|i| {
            i.raw
                .hovered_files
                .iter()
                .filter_map(|f| f.path.as_ref())
                .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
                .collect()
        });
        if !ui.input(|i| !i.raw.hovered_files.is_empty()) {
            return;
        }
        let rect = ui.ctx().content_rect().shrink(10.0);
        let accent = ui.visuals().selection.bg_fill;
        egui::Area::new(egui::Id::new("drop_zone"))
            .order(egui::Order::Foreground)
            .fixed_pos(rect.min)
            .interactable(false)
            .show(ui.ctx(), |ui| {
                egui::Frame::new()
                    .fill(egui::Color32::from_black_alpha(170))
                    .stroke(egui::Stroke::new(3.0, accent))
                    .corner_radius(12.0)
                    .show(ui, |ui| {
                        ui.set_min_size(rect.size() - egui::vec2(6.0, 6.0));
                        ui.centered_and_justified(|ui| {
                            let what = if names.is_empty() {
                                String::new()
                            } else {
                                format!("{}\n", names.join(", "))
                            };
                            ui.label(
                                egui::RichText::new(format!(
                                    "{what}Drop to open: a mesh (OBJ, OFF, PLY, STL, optionally \
                                     .gz) or a SCENE.json"
                                ))
                                .size(20.0)
                                .color(egui::Color32::WHITE),
                            );
                        });
                    });
            });
    }

    pub(crate) fn handle_dropped_files(&mut self, ui: &egui::Ui) {
        let dropped = ui.input(|i| i.raw.dropped_files.clone());
        for file in dropped {
            #[cfg(target_arch = "wasm32")]
            {
                match &self.platform {
                    Some(p) => p.read_dropped(file),
                    None => self
                        .messages
                        .push((Level::Error, "cannot read dropped files here".into())),
                }
            }
            #[cfg(not(target_arch = "wasm32"))]
            {
                let path = file.path().to_path_buf();
                let name = path.file_name().map_or_else(
                    || path.display().to_string(),
                    |n| n.to_string_lossy().into(),
                );
                match file.bytes() {
                    Ok(bytes) => self.open_bytes(&name, &bytes),
                    Err(e) => self
                        .messages
                        .push((Level::Error, format!("{}: {e}", path.display()))),
                }
            }
        }
    }

    /// The native open/save window.
    pub(crate) fn path_dialog_ui(&mut self, ui: &egui::Ui) {
        let Some(mut dialog) = self.path_dialog.take() else {
            return;
        };
        let title = match (&dialog.save, dialog.kind) {
            (Some(_), _) => "Save as",
            (None, FileKind::Mesh) => "Open mesh",
            (None, FileKind::Scene) => "Load scene",
        };
        let mut keep = true;
        let mut go = false;
        egui::Window::new(title)
            .collapsible(false)
            .resizable(false)
            .show(ui.ctx(), |ui| {
                ui.label("Path:");
                let edit = ui.text_edit_singleline(&mut dialog.path);
                if edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                    go = true;
                }
                ui.horizontal(|ui| {
                    if ui
                        .button(if dialog.save.is_some() {
                            "Save"
                        } else {
                            "Open"
                        })
                        .clicked()
                    {
                        go = true;
                    }
                    if ui.button("Cancel").clicked() {
                        keep = false;
                    }
                });
            });
        if go {
            keep = false;
            let path = std::path::PathBuf::from(dialog.path.trim());
            match &dialog.save {
                Some((_, bytes)) => match std::fs::write(&path, bytes) {
                    Ok(()) => self
                        .messages
                        .push((Level::Info, format!("Saved {}", path.display()))),
                    Err(e) => self
                        .messages
                        .push((Level::Error, format!("{}: {e}", path.display()))),
                },
                None => match std::fs::read(&path) {
                    Ok(bytes) => {
                        let name = path
                            .file_name()
                            .map_or_else(|| dialog.path.clone(), |n| n.to_string_lossy().into());
                        self.open_bytes(&name, &bytes);
                    }
                    Err(e) => self
                        .messages
                        .push((Level::Error, format!("{}: {e}", path.display()))),
                },
            }
        }
        if keep {
            self.path_dialog = Some(dialog);
        }
    }
}

/// A mesh file's name without its directory, compression and mesh extensions
/// (`dir/dino_14k.off.gz` → `dino_14k`), for the names of files saved from it; `mesh`
/// when nothing is left.
fn file_stem(name: &str) -> &str {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    let mut stem = base.strip_suffix(".gz").unwrap_or(base);
    for ext in [
        ".obj", ".off", ".ply", ".stl", ".OBJ", ".OFF", ".PLY", ".STL",
    ] {
        if let Some(s) = stem.strip_suffix(ext) {
            stem = s;
            break;
        }
    }
    if stem.is_empty() { "mesh" } else { stem }
}

#[cfg(test)]
mod tests {
    use super::file_stem;

    #[test]
    fn saved_files_are_named_after_the_mesh() {
        assert_eq!(file_stem("dino_14k.off"), "dino_14k");
        assert_eq!(file_stem("dir/sub/arm_1m.ply.gz"), "arm_1m");
        assert_eq!(file_stem("C:\\models\\Knight.OBJ"), "Knight");
        assert_eq!(file_stem("model.v2.stl"), "model.v2");
        assert_eq!(file_stem("cactus"), "cactus");
        assert_eq!(file_stem(".obj"), "mesh");
    }
}
