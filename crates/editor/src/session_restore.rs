//! Keeping the session across a closed window: the editor saves the mesh, the scene and
//! the exact shape ([`crate::session_store`]) to the shell's [`SessionStore`] whenever the
//! work changed and settled, and at start-up offers to restore what it finds
//! (bit for bit), or says why a damaged store was discarded.

use std::sync::Arc;

use cactus_arap::Scene;
use cactus_mesh::TriMesh;

use crate::document::Document;
use crate::editor::{Editor, Level};
use crate::session_store::{
    self, HISTORY_BUDGET_BYTES, HISTORY_MAX_STEPS, HistoryView, SavedSession, SavedStep,
};
use crate::undo::{EditState, Pose, UndoStack};

/// Where the shell keeps the saved session (a file in the platform's data directory
/// natively).
pub trait SessionStore {
    /// The stored bytes: `None` when nothing is stored, an error when it cannot be read.
    fn load(&self) -> Option<Result<Vec<u8>, String>>;
    /// Replaces the stored session (may finish later, off the UI thread).
    fn save(&self, bytes: Vec<u8>);
    /// Forgets the stored session.
    fn clear(&self);
}

/// The work last saved: the mesh, the shape's version, the constraints and the options.
pub(crate) type SavedKey = (
    u64,
    u64,
    cactus_arap::ConstraintSet,
    cactus_arap::SolverOptions,
    cactus_arap::RunOptions,
);

impl Editor {
    /// Installs the shell's store and looks at what it holds: a readable session waits for
    /// the user to restore it or start clean; a damaged one is reported and discarded.
    pub fn set_session_store(&mut self, store: Box<dyn SessionStore>) {
        match store.load() {
            None => {}
            Some(Ok(bytes)) => match session_store::decode(&bytes) {
                Ok(saved) => self.restore_offer = Some(saved),
                Err(err) => {
                    store.clear();
                    self.messages.push((
                        Level::Error,
                        format!("The saved session was discarded: {err}. Starting clean."),
                    ));
                }
            },
            Some(Err(err)) => {
                store.clear();
                self.messages.push((
                    Level::Error,
                    format!("The saved session could not be read ({err}); starting clean."),
                ));
            }
        }
        self.store = Some(store);
    }

    /// Replaces the mesh, scene and shape with `saved`, the shape exactly as saved (the
    /// solver holds it). On error nothing changes.
    pub fn restore_session(&mut self, saved: SavedSession) -> Result<(), String> {
        let scene = Scene::from_json(&saved.scene_json).map_err(|e| format!("scene: {e}"))?;
        let n = saved.rest_pos.len();
        if saved.cur_pos.len() != n {
            return Err("the saved shapes differ in length".into());
        }
        let constraints = scene.constraints().map_err(|e| format!("scene: {e}"))?;
        if !constraints.is_empty() {
            constraints.roles(n).map_err(|e| format!("scene: {e}"))?;
        }
        let shapes: Vec<Arc<Vec<[f64; 3]>>> =
            saved.history.shapes.into_iter().map(Arc::new).collect();
        if shapes.iter().any(|s| s.len() != n) {
            return Err("history: a shape of another mesh".into());
        }
        let undo = restored_steps(&saved.history.undo, &shapes, n)?;
        let redo = restored_steps(&saved.history.redo, &shapes, n)?;
        let mesh = TriMesh {
            positions: saved.rest_pos,
            triangles: saved.triangles,
        };
        let lines = vec![format!(
            "{}: {} vertices, {} triangles (restored session)",
            saved.mesh_name,
            mesh.positions.len(),
            mesh.triangles.len()
        )];
        self.set_document(Document::new(saved.mesh_name, mesh, lines));
        self.apply_scene(scene, false)?;
        // Restored work is still work that was not exported.
        self.edits = 1;
        if let Some(doc) = self.doc.as_mut() {
            let status = crate::session::SolveStatus {
                converged: true,
                ..Default::default()
            };
            let pose = Pose {
                cur_pos: Arc::new(saved.cur_pos),
                status,
            };
            self.session.restore_pose(doc, pose);
        }
        self.undo.restore_steps(undo, redo);
        self.frame_all();
        Ok(())
    }

    /// The saved session waiting for Restore or Start clean, if any.
    pub fn restore_offer(&self) -> Option<&SavedSession> {
        self.restore_offer.as_ref()
    }

    /// Answers the start-up offer: restore the saved session, or start clean and forget
    /// it. Does nothing without an offer.
    pub fn answer_restore_offer(&mut self, restore: bool) -> Result<(), String> {
        let Some(saved) = self.restore_offer.take() else {
            return Ok(());
        };
        if restore {
            self.restore_session(saved)
        } else {
            if let Some(store) = &self.store {
                store.clear();
            }
            Ok(())
        }
    }

    /// The start-up question, while a saved session waits: Restore, or Start clean.
    pub(crate) fn restore_offer_ui(&mut self, ui: &egui::Ui) {
        let Some(saved) = &self.restore_offer else {
            return;
        };
        let text = format!(
            "{}: {} vertices, {} triangles, with its anchors, handles and pose.",
            saved.mesh_name,
            saved.rest_pos.len(),
            saved.triangles.len()
        );
        let mut choice = None;
        egui::Modal::new(egui::Id::new("restore_session")).show(ui.ctx(), |ui| {
            ui.heading("Restore the last session?");
            ui.label(text);
            ui.horizontal(|ui| {
                if ui.button("Restore").clicked() {
                    choice = Some(true);
                }
                if ui.button("Start clean").clicked() {
                    choice = Some(false);
                }
            });
        });
        if let Some(restore) = choice {
            let result = self.answer_restore_offer(restore);
            self.report(result.map_err(|e| format!("restore: {e}")));
        }
    }

    /// Saves the session when the work changed and has settled: in the frame where the
    /// solver stopped, with nothing being dragged or painted (so never during a drag).
    /// A bundled demo that was not edited is no work (it would replace the last session
    /// with nothing). It asks for no frame of its own: an idle editor stays idle.
    pub(crate) fn autosave(&mut self) {
        if self.store.is_none() || self.restore_offer.is_some() {
            return;
        }
        let edited = self.undo.undo_len() + self.undo.redo_len() > 0;
        if self.suggested.is_some() && !edited {
            return;
        }
        let Some(doc) = self.doc.as_ref() else {
            return;
        };
        // Compared in place every frame; cloned only when it is saved.
        let unchanged = self.saved_key.as_ref().is_some_and(|(id, v, c, o, r)| {
            *id == doc.mesh_id()
                && *v == doc.positions_version()
                && c == self.session.constraints()
                && *o == self.session.options
                && *r == self.session.run
        });
        if unchanged {
            return;
        }
        let status = &self.session.status;
        // The frame that ends the solve or the drag comes anyway.
        if !status.done() || status.preparing || self.gizmo.dragging() || self.session.hold {
            return;
        }
        let key = (
            doc.mesh_id(),
            doc.positions_version(),
            self.session.constraints().clone(),
            self.session.options,
            self.session.run,
        );
        if let Some(store) = &self.store {
            let scene_json = self.scene().to_json_pretty();
            let history = history_view(&self.undo, doc.vertex_count());
            // Encoded straight from the document: the shapes are copied once.
            let bytes = session_store::encode(&session_store::SessionView {
                mesh_name: &doc.name,
                rest_pos: &doc.rest_pos,
                cur_pos: &doc.cur_pos,
                triangles: &doc.triangles,
                scene_json: &scene_json,
                history,
            });
            store.save(bytes);
            self.saved_key = Some(key);
        }
    }
}

/// The newest part of `undo`'s history, at most [`HISTORY_MAX_STEPS`] steps whose shapes
/// fit [`HISTORY_BUDGET_BYTES`] (n
/// vertices each), for [`session_store::encode`]: the undo steps from the newest back,
/// then the redo steps from the next one on, each shape stored once however many steps
/// share it; the first step whose shape does not fit ends its list.
fn history_view(undo: &UndoStack, n: usize) -> HistoryView<'_> {
    /// The index of `state`'s shape in `shapes` (added when new): `Some(None)` for a
    /// step without a shape, `None` when a new shape would pass the budget.
    fn take<'a>(
        state: &'a EditState,
        shapes: &mut Vec<&'a Arc<Vec<[f64; 3]>>>,
        n: usize,
    ) -> Option<Option<usize>> {
        let Some(pose) = state.pose.as_ref().filter(|p| p.cur_pos.len() == n) else {
            return Some(None);
        };
        if let Some(i) = shapes.iter().position(|s| Arc::ptr_eq(s, &pose.cur_pos)) {
            return Some(Some(i));
        }
        if (shapes.len() + 1) * 24 * n > HISTORY_BUDGET_BYTES {
            return None;
        }
        shapes.push(&pose.cur_pos);
        Some(Some(shapes.len() - 1))
    }
    let mut shapes: Vec<&Arc<Vec<[f64; 3]>>> = Vec::new();
    let step = |state: &EditState, shape: Option<usize>| SavedStep {
        scene_json: Scene::from_parts(
            &state.constraints,
            &cactus_arap::SolverOptions::default(),
            &cactus_arap::RunOptions::default(),
        )
        .to_json(),
        active_handle: state.active_handle,
        shape,
    };
    let mut undo_steps = Vec::new();
    for state in undo.undo_steps().rev().take(HISTORY_MAX_STEPS) {
        let Some(shape) = take(state, &mut shapes, n) else {
            break;
        };
        undo_steps.push(step(state, shape));
    }
    undo_steps.reverse();
    let mut redo_steps = Vec::new();
    let room = HISTORY_MAX_STEPS - undo_steps.len();
    for state in undo.redo_steps().rev().take(room) {
        let Some(shape) = take(state, &mut shapes, n) else {
            break;
        };
        redo_steps.push(step(state, shape));
    }
    redo_steps.reverse();
    HistoryView {
        undo: undo_steps,
        redo: redo_steps,
        shapes: shapes.into_iter().map(|s| s.as_slice()).collect(),
    }
}

/// The saved steps as undo states on a mesh of `n` vertices, every one checked (its
/// scene parses and fits the mesh): an error refuses the whole restore.
fn restored_steps(
    steps: &[SavedStep],
    shapes: &[Arc<Vec<[f64; 3]>>],
    n: usize,
) -> Result<Vec<EditState>, String> {
    steps
        .iter()
        .map(|st| {
            let scene = Scene::from_json(&st.scene_json).map_err(|e| format!("history: {e}"))?;
            let constraints = scene
                .constraints()
                .map_err(|e| format!("history: {e}"))?
                .normalized();
            if !constraints.is_empty() {
                constraints.roles(n).map_err(|e| format!("history: {e}"))?;
            }
            let pose = match st.shape {
                None => None,
                Some(i) => Some(Pose {
                    cur_pos: Arc::clone(shapes.get(i).ok_or("history: a missing shape")?),
                    status: crate::session::SolveStatus {
                        converged: true,
                        ..Default::default()
                    },
                }),
            };
            Ok(EditState {
                active_handle: st.active_handle.filter(|&a| a < constraints.handles.len()),
                constraints,
                pose,
            })
        })
        .collect()
}
