//! Opening, saving and exporting: meshes and SCENE.json, by file picker, drag and drop,
//! download (web) or a path dialog (native).

use crate::editor::{Editor, Level};

/// What a file dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A mesh (OBJ, OFF, PLY, STL, optionally .gz).
    Mesh,
    /// A SCENE.json.
    Scene,
}

/// File dialogs of a shell. The web shell opens the browser's file picker (and later
/// calls [`Editor::open_bytes`] through its handle) and saves by download.
pub trait Platform {
    /// Asks the user for a file of `kind`; the result arrives asynchronously.
    fn request_open(&self, kind: FileKind);
    /// Offers `bytes` to the user as a file called `name`. Returns a description of
    /// where it went.
    fn save(&self, name: &str, bytes: &[u8]) -> Result<String, String>;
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

impl Editor {
    /// Opens a file from bytes: a `.json` name is a scene, anything else a mesh. Errors
    /// are shown in the UI; the current mesh and edits stay.
    pub fn open_bytes(&mut self, name: &str, bytes: &[u8]) {
        let result = if name.to_ascii_lowercase().ends_with(".json") {
            std::str::from_utf8(bytes)
                .map_err(|_| format!("{name}: not UTF-8 text"))
                .and_then(|text| {
                    self.load_scene_json(text)
                        .map_err(|e| format!("{name}: {e}"))
                })
        } else {
            self.load_mesh_bytes(name, bytes)
        };
        self.report(result);
    }

    pub(crate) fn request_open(&mut self, kind: FileKind) {
        match &self.platform {
            Some(p) => p.request_open(kind),
            None => {
                self.path_dialog = Some(PathDialog {
                    save: None,
                    kind,
                    path: String::new(),
                })
            }
        }
    }

    fn offer_save(&mut self, name: String, bytes: Vec<u8>) -> Result<(), String> {
        match &self.platform {
            Some(p) => {
                let where_to = p.save(&name, &bytes)?;
                self.messages
                    .push((Level::Info, format!("Saved {where_to}")));
            }
            None => {
                self.path_dialog = Some(PathDialog {
                    path: name.clone(),
                    save: Some((name, bytes)),
                    kind: FileKind::Mesh,
                })
            }
        }
        Ok(())
    }

    /// The deformed mesh (current positions, input vertex order) as a file of `format`.
    pub fn export_bytes(&self, format: cactus_mesh::Format) -> Result<(String, Vec<u8>), String> {
        let doc = self.doc.as_ref().ok_or("no mesh to export")?;
        let bytes = cactus_mesh::write(format, &doc.cur_pos, &doc.triangles)
            .map_err(|e| format!("export: {e}"))?;
        let stem = doc
            .name
            .rsplit_once('.')
            .map_or(doc.name.as_str(), |(s, _)| s)
            .trim_end_matches(".ply")
            .trim_end_matches(".off")
            .trim_end_matches(".obj");
        let ext = match format {
            cactus_mesh::Format::Obj => "obj",
            cactus_mesh::Format::Off => "off",
            cactus_mesh::Format::Ply => "ply",
            cactus_mesh::Format::Stl => "stl",
        };
        Ok((format!("{stem}-deformed.{ext}"), bytes))
    }

    pub(crate) fn export_mesh(&mut self, format: cactus_mesh::Format) -> Result<(), String> {
        let (name, bytes) = self.export_bytes(format)?;
        self.offer_save(name, bytes)
    }

    pub(crate) fn save_scene(&mut self) -> Result<(), String> {
        let json = self.scene().to_json_pretty();
        self.offer_save("scene.json".to_string(), json.into_bytes())
    }

    /// Files dropped on the window: read natively here, handed to the shell on the web
    /// (browsers read files asynchronously).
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
