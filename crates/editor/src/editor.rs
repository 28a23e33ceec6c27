//! Editor state and the per-frame orchestration. The UI pieces live in their own files:
//! `panels` (menu, side panel, status bar, energy panel), `tools`
//! (pointer and keyboard tools in the 3D view), [`crate::files`] (open, save, export).

use std::sync::atomic::Ordering;

use cactus_arap::{Scene, VertexRole};

use crate::backend::BackendInfo;
use crate::document::{Document, FREE_COLOR};
use crate::files::{PathDialog, PendingOpen, Platform};
use crate::gizmo::{GizmoPoints, GizmoState};
use crate::selection::Tool;
use crate::session::{Session, now_ms};
use crate::tools::PointerTool;
use crate::undo::{EditState, Pose, UndoStack};
use crate::viewport::ViewState;

/// The demo loaded at start-up.
pub const STARTUP_DEMO: &str = "cactus";

/// Colour of static anchors (gamma RGBA).
pub const STATIC_COLOR: [u8; 4] = [214, 72, 62, 255];
/// Colour of handle vertices.
pub const HANDLE_COLOR: [u8; 4] = [222, 150, 40, 255];
/// Colour of the active handle's vertices (brighter).
pub const ACTIVE_HANDLE_COLOR: [u8; 4] = [255, 226, 90, 255];

/// How serious a message shown to the user is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Informational (e.g. what a repair did).
    Info,
    /// Something failed; the previous state was kept.
    Error,
}

/// Frame counters for `window.cactus.stats()` and the status bar.
#[derive(Clone, Debug, Default)]
pub struct FrameStats {
    /// UI frames run.
    pub ui_frames: u64,
    /// Duration of the last UI frame's CPU work (solver included), ms.
    pub last_ui_ms: f64,
    /// Longest UI frame so far, ms.
    pub max_ui_ms: f64,
    /// Extra egui passes (layout discards) run so far.
    pub extra_passes: u64,
}

/// The editor: everything the UI shows and edits.
pub struct Editor {
    pub(crate) ctx: egui::Context,
    backend: BackendInfo,
    /// The mesh being edited, if one loaded.
    pub(crate) doc: Option<Document>,
    /// Camera and display settings.
    pub(crate) view: ViewState,
    /// Constraints and the live solver.
    pub(crate) session: Session,
    /// The tool a left-drag on the mesh uses.
    pub(crate) tool: Tool,
    /// Brush radius as a fraction of the mesh's bounding-box diagonal.
    pub(crate) brush_radius_frac: f32,
    /// The gizmo on the active handle.
    pub(crate) gizmo: GizmoState,
    /// Undo and redo of selection and handle edits.
    pub(crate) undo: UndoStack,
    /// Messages for the user, oldest first, grouped by mesh.
    pub(crate) messages: crate::messages::Messages,
    /// What the energy plot shows.
    pub(crate) plot_settings: crate::energy_plot::PlotSettings,
    /// Frame counters.
    pub(crate) stats: FrameStats,
    pub(crate) pointer: PointerTool,
    pub(crate) platform: Option<Box<dyn Platform>>,
    pub(crate) path_dialog: Option<PathDialog>,
    /// "Apply as rest" was asked for while undo steps exist: the confirmation is open.
    pub(crate) confirm_apply_rest: bool,
    pub(crate) pending_open: Option<PendingOpen>,
    /// Where picked and dropped mesh files are parsed.
    pub(crate) parser: Box<dyn crate::mesh_parser::MeshParser>,
    pub(crate) gizmo_points: Option<GizmoPoints>,
    /// The mesh, constraint-lists version and active handle the colours were made for.
    colored: Option<(u64, u64, Option<usize>)>,
    /// The loaded demo's suggested first move (`None` for other meshes).
    pub(crate) suggested: Option<cactus_mesh::demo::SuggestedMove>,
    /// Flipped triangles of the settled shape, with the positions version counted.
    pub(crate) flips: Option<(u64, usize)>,
    /// Where the session is saved (installed by the shell).
    pub(crate) store: Option<Box<dyn crate::session_restore::SessionStore>>,
    /// A saved session found at start-up, waiting for Restore or Start clean.
    pub(crate) restore_offer: Option<crate::session_store::SavedSession>,
    /// The work last saved.
    pub(crate) saved_key: Option<crate::session_restore::SavedKey>,
    /// Undoable edits since the mesh loaded, and their count at the last export or scene
    /// save (the page warns before closing when they differ).
    pub(crate) edits: u64,
    pub(crate) exported_edits: u64,
}

/// Demos whose default scene uses the smooth-rotations energy: smooth shapes with small
/// handles, where plain ARAP leaves a crease (issue 19; see the README's energy guide).
const SMOOTH_DEMOS: &[&str] = &["blob"];

impl Editor {
    /// A new editor with the start-up demo loaded.
    pub fn new(ctx: egui::Context, backend: BackendInfo) -> Self {
        let mut editor = Self {
            ctx,
            backend,
            doc: None,
            view: ViewState::default(),
            session: Session::default(),
            tool: Tool::Navigate,
            brush_radius_frac: 0.04,
            gizmo: GizmoState::default(),
            undo: UndoStack::default(),
            messages: Default::default(),
            plot_settings: Default::default(),
            stats: FrameStats::default(),
            pointer: PointerTool::default(),
            platform: None,
            path_dialog: None,
            confirm_apply_rest: false,
            pending_open: None,
            parser: Box::new(crate::mesh_parser::InlineParser::default()),
            gizmo_points: None,
            colored: None,
            suggested: None,
            flips: None,
            store: None,
            restore_offer: None,
            saved_key: None,
            edits: 0,
            exported_edits: 0,
        };
        if let Err(err) = editor.load_demo(STARTUP_DEMO) {
            editor.messages.push((Level::Error, err));
        }
        editor
    }

    /// Installs the shell's file dialogs (the web shell's picker and downloads).
    pub fn set_platform(&mut self, platform: Box<dyn Platform>) {
        self.platform = Some(platform);
    }

    /// The graphics backend in use.
    pub fn backend(&self) -> &BackendInfo {
        &self.backend
    }

    /// The egui context (to request repaints after outside changes).
    pub fn ctx(&self) -> &egui::Context {
        &self.ctx
    }

    /// Frames the GPU has rendered.
    pub fn gpu_frames(&self) -> u64 {
        self.view.gpu_frames.load(Ordering::Relaxed)
    }

    /// Vertex count of the loaded mesh (0 when none).
    pub fn vertex_count(&self) -> usize {
        self.doc.as_ref().map_or(0, Document::vertex_count)
    }

    /// Counters for `window.cactus.stats()`, as a JSON object.
    pub fn stats_json(&self) -> serde_json::Value {
        serde_json::json!({
            "backend": self.backend.name,
            "adapter": self.backend.adapter,
            "mesh": self.doc.as_ref().map(|d| d.name.clone()),
            "vertices": self.vertex_count(),
            "triangles": self.doc.as_ref().map_or(0, Document::triangle_count),
            "uiFrames": self.stats.ui_frames,
            "gpuFrames": self.gpu_frames(),
            "lastUiMs": self.stats.last_ui_ms,
            "maxUiMs": self.stats.max_ui_ms,
            "extraPasses": self.stats.extra_passes,
            "tool": format!("{:?}", self.tool),
            "brushRadius": self.brush_radius_world(),
            "viewport": [
                self.view.rect.min.x,
                self.view.rect.min.y,
                self.view.rect.width(),
                self.view.rect.height()
            ],
        })
    }

    /// `{status, method, energy, smoothness, iterations, totalIterations, converged,
    /// capped, gradientNorm, lastIterationMs, factorMs, rmsEdgeError, flippedTriangles,
    /// preparing, message, engine}` for
    /// `window.cactus`: `converged` only when the stopping rule held, `capped` when the
    /// iteration cap stopped the solver first, `gradientNorm` relative to the start of
    /// the edit.
    pub fn solver_state_json(&self) -> serde_json::Value {
        let s = &self.session.status_now();
        serde_json::json!({
            "status": s.word(),
            "method": self.session.options.method,
            "energy": self.session.options.energy,
            "smoothness": self.session.options.smoothness,
            "iterations": s.iterations,
            "totalIterations": s.total_iterations,
            "converged": s.converged,
            "capped": s.capped,
            "gradientNorm": s.relative_gradient,
            "lastIterationMs": s.last_iteration_ms,
            "factorMs": s.factor_ms,
            "rmsEdgeError": s.rms_edge_error,
            "flippedTriangles": self.flipped_triangles(),
            "preparing": s.preparing,
            "message": s.message,
            "engine": self.session.engine_name(),
        })
    }

    /// The bounding-box diagonal of the current (deformed) shape, model units (1 when
    /// there is no mesh).
    pub fn mesh_diagonal(&self) -> f64 {
        self.doc
            .as_ref()
            .and_then(|d| crate::document::bounds_f32(d.cur_pos_f32()))
            .map_or(1.0, |(lo, hi)| f64::from((hi - lo).length()).max(1e-9))
    }

    /// Brush radius in world units.
    pub fn brush_radius_world(&self) -> f32 {
        self.brush_radius_frac * self.mesh_diagonal() as f32
    }

    /// Loads one of the bundled demo models by name (see `cactus_mesh::demo::names`),
    /// with its default scene. On failure the current mesh stays.
    pub fn load_demo(&mut self, name: &str) -> Result<(), String> {
        let demo = cactus_mesh::demo::build(name).ok_or_else(|| {
            format!(
                "unknown demo `{name}`; available: {}",
                cactus_mesh::demo::names().join(", ")
            )
        })?;
        let lines = vec![format!(
            "{}: {} vertices, {} triangles (generated)",
            demo.title,
            demo.mesh.positions.len(),
            demo.mesh.triangles.len()
        )];
        let scene = Scene {
            static_vertices: demo.static_vertices.clone(),
            handles: vec![cactus_arap::SceneHandle {
                vertices: demo.handle_vertices.clone(),
                ..Default::default()
            }],
            solver: cactus_arap::SceneSolver {
                energy: SMOOTH_DEMOS
                    .contains(&demo.name)
                    .then_some(cactus_arap::EnergyKind::SmoothRotations),
                ..Default::default()
            },
        };
        self.set_document(Document::new(demo.name, demo.mesh, lines));
        self.apply_scene(scene, false)?;
        self.suggested = Some(demo.suggested_move);
        self.messages.push((
            Level::Info,
            format!(
                "Try: {} (side panel ▸ Try the suggested move, or drag the gizmo).",
                demo.suggested_move.description
            ),
        ));
        // Again, now with the default handle's gizmo.
        self.frame_all();
        Ok(())
    }

    /// Loads a mesh file from bytes (OBJ, OFF, PLY, STL, optionally gzipped). On failure
    /// the current mesh and its edits stay and the error names the file and the problem.
    pub fn load_mesh_bytes(&mut self, name: &str, bytes: &[u8]) -> Result<(), String> {
        let parsed = crate::mesh_parser::parse(name, bytes)?;
        self.set_document(Document::new(name, parsed.mesh, parsed.report_lines));
        Ok(())
    }

    pub(crate) fn set_document(&mut self, doc: Document) {
        // A new mesh opens from the canonical three-quarter view, whatever the last one's.
        self.view.camera.set_canonical_view();
        self.messages.set_mesh(&doc.name);
        for line in &doc.report_lines {
            self.messages.push((Level::Info, line.clone()));
        }
        self.doc = Some(doc);
        // A file still being parsed would replace this mesh: it is abandoned.
        self.pending_open = None;
        self.edits = 0;
        self.exported_edits = 0;
        self.suggested = None;
        self.flips = None;
        // Snapping moves in round model units near 2 % of the mesh's size.
        self.gizmo.snapping.distance =
            crate::transform_panel::nice_step(0.02 * self.mesh_diagonal());
        self.session.reset_for_new_mesh();
        self.undo.clear();
        self.pointer = PointerTool::default();
        self.colored = None;
        self.frame_all();
        self.ctx.request_repaint();
    }

    /// The active handle's gizmo centre (its pivot moved by its translation), world
    /// space, when there is one with a pose finite in the view's f32.
    pub fn active_gizmo_centre(&self) -> Option<glam::DVec3> {
        let doc = self.doc.as_ref()?;
        let h = self
            .session
            .active_handle
            .filter(|&h| h < self.session.constraints().handles.len())?;
        let pivot = self.session.pivot_rest(doc, h)?;
        let t = self.session.constraints().handles[h].transform;
        let c = glam::DVec3::from_array(pivot) + glam::DVec3::from_array(t.translation);
        // The view works in f32: a centre beyond it has no gizmo to frame.
        (c.is_finite() && c.as_vec3().is_finite()).then_some(c)
    }

    /// Frames the mesh and the active gizmo (F, Home; every load), keeping the view
    /// direction.
    pub fn frame_all(&mut self) {
        let gizmo = self
            .active_gizmo_centre()
            .map(|c| (c.as_vec3(), self.gizmo.screen_radius()));
        if let Some(doc) = &self.doc {
            self.view.frame_document(doc, gizmo);
        }
    }

    /// Centres the view on the active handle's gizmo and zooms out if needed so that
    /// the handle and its gizmo fit (View ▸ Frame handle, `.`). Nothing without one.
    pub fn frame_handle(&mut self) {
        let (Some(centre), Some(doc)) = (self.active_gizmo_centre(), self.doc.as_ref()) else {
            return;
        };
        let Some(h) = self.session.active_handle else {
            return;
        };
        let pos = doc.cur_pos_f32();
        let points: Vec<glam::Vec3> = self.session.constraints().handles[h]
            .vertices
            .iter()
            .filter_map(|&v| pos.get(v as usize))
            .map(|&p| glam::Vec3::from_array(p))
            .collect();
        let radius = self.gizmo.screen_radius();
        self.view.frame_handle(centre.as_vec3(), radius, &points);
    }

    /// Makes `axis` the world's up axis (View ▸ Up axis): the camera orbits about it, the
    /// ground grid lies across it, and the view turns to the canonical three-quarter view
    /// of the new frame, framed.
    pub fn set_up_axis(&mut self, axis: cactus_render::UpAxis) {
        if self.view.camera.up != axis {
            self.view.camera.up = axis;
            self.reset_view();
        }
    }

    /// Switches between perspective and orthographic projection (View ▸ Orthographic,
    /// key 5), keeping the pivot, direction and the view's size at the pivot.
    pub fn toggle_projection(&mut self) {
        use cactus_render::Projection;
        let camera = &mut self.view.camera;
        camera.projection = match camera.projection {
            Projection::Perspective => Projection::Orthographic,
            Projection::Orthographic => Projection::Perspective,
        };
        self.ctx.request_repaint();
    }

    /// The canonical three-quarter view, framed (View ▸ Reset view).
    pub fn reset_view(&mut self) {
        self.view.camera.set_canonical_view();
        self.frame_all();
    }

    /// Turns to a standard view about the pivot and frames (View ▸ Front … Bottom).
    pub fn standard_view(&mut self, view: cactus_render::camera::StandardView) {
        self.view.camera.set_standard_view(view);
        self.frame_all();
    }

    /// The undoable part of the state: constraints, active handle and the shape shown.
    pub fn edit_state(&mut self) -> EditState {
        let status = self.session.status_now();
        EditState {
            constraints: self.session.constraints().clone(),
            active_handle: self.session.active_handle,
            pose: self.doc.as_mut().map(|doc| Pose {
                cur_pos: doc.cur_pos_shared(),
                status,
            }),
        }
    }

    /// Restores an undo state: the constraints, and the shape exactly as it was shown
    /// (the solver holds it until the next change).
    fn restore(&mut self, state: EditState) {
        self.session.set_constraints(state.constraints);
        self.session.active_handle = state.active_handle;
        if let (Some(pose), Some(doc)) = (state.pose, self.doc.as_mut()) {
            self.session.restore_pose(doc, pose);
        }
    }

    /// Whether the user edited since the mesh loaded or was last exported (File ▸ Export
    /// or Save scene): the browser asks before the page closes.
    pub fn has_unexported_work(&self) -> bool {
        self.edits != self.exported_edits
    }

    /// Records the current state as an undo step (call before an edit).
    pub fn record_undo(&mut self) {
        self.edits += 1;
        let state = self.edit_state();
        self.undo.push(state);
        self.report_dropped_undo();
    }

    /// Forgets the step recorded before an edit if the edit changed nothing.
    pub fn drop_undo_if_unchanged(&mut self) {
        self.undo
            .drop_if_unchanged(self.session.constraints(), self.session.active_handle);
    }

    /// Takes back the edit in progress (Esc during a drag): its recorded step is restored
    /// and forgotten, and the redo history comes back.
    pub fn revert_open_edit(&mut self) {
        if let Some(state) = self.undo.take_open() {
            self.restore(state);
        }
    }

    /// Says in Messages when the history dropped old steps for its limits.
    fn report_dropped_undo(&mut self) {
        let dropped = self.undo.take_dropped();
        if dropped > 0 {
            self.messages.push((
                Level::Info,
                format!(
                    "Undo history: dropped the {dropped} oldest step{} (limits: {} steps, {} MB \
                 of shapes).",
                    if dropped == 1 { "" } else { "s" },
                    crate::undo::MAX_STEPS,
                    self.undo.budget_bytes() >> 20,
                ),
            ));
        }
    }

    /// Ctrl+Z.
    pub fn undo(&mut self) -> bool {
        let current = self.edit_state();
        let prev = self.undo.undo(current);
        self.report_dropped_undo();
        match prev {
            Some(prev) => {
                self.restore(prev);
                true
            }
            None => false,
        }
    }

    /// Ctrl+Shift+Z / Ctrl+Y.
    pub fn redo(&mut self) -> bool {
        let current = self.edit_state();
        let next = self.undo.redo(current);
        self.report_dropped_undo();
        match next {
            Some(next) => {
                self.restore(next);
                true
            }
            None => false,
        }
    }

    /// Makes the current shape the rest shape. Handle poses reset to identity; the undo
    /// history is cleared because its poses refer to the old rest shape.
    pub fn apply_as_rest(&mut self) {
        let Some(doc) = self.doc.as_mut() else { return };
        doc.make_current_the_rest();
        for t in self.session.transforms_mut() {
            *t = cactus_arap::RigidTransform::IDENTITY;
        }
        self.session.rest_changed();
        self.undo.clear();
        self.messages.push((
            Level::Info,
            "Applied the current shape as the new rest shape (undo history cleared).".into(),
        ));
    }

    /// The current constraints and solver settings as SCENE.json.
    pub fn scene(&self) -> Scene {
        Scene::from_parts(
            self.session.constraints(),
            &self.session.options,
            &self.session.run,
        )
    }

    /// Replaces constraints and solver settings with `scene`, after checking it against
    /// the mesh. `undoable`: record the previous state first. On error nothing changes.
    pub fn apply_scene(&mut self, scene: Scene, undoable: bool) -> Result<(), String> {
        let n = self.vertex_count();
        // Sorted, duplicate-free lists: what the selection edits and the pivot expect.
        let constraints = scene
            .constraints()
            .map_err(|e| format!("scene: {e}"))?
            .normalized();
        if !constraints.is_empty() {
            constraints.roles(n).map_err(|e| format!("scene: {e}"))?;
        }
        let (options, run) = (scene.solver_options(), scene.run_options());
        options.validate().map_err(|e| format!("scene: {e}"))?;
        run.validate().map_err(|e| format!("scene: {e}"))?;
        if undoable {
            self.record_undo();
        }
        self.session.options = options;
        self.session.run = run;
        self.session.active_handle = constraints.handles.len().checked_sub(1);
        self.session.set_constraints(constraints);
        Ok(())
    }

    /// Parses SCENE.json text and applies it (undoable).
    pub fn load_scene_json(&mut self, text: &str) -> Result<(), String> {
        let scene = Scene::from_json(text).map_err(|e| format!("scene: {e}"))?;
        self.apply_scene(scene, true)
    }

    /// Shows an error in the UI (and the log) instead of returning it.
    pub(crate) fn report<T>(&mut self, result: Result<T, String>) {
        if let Err(err) = result {
            log::warn!("{err}");
            self.messages.push((Level::Error, err));
        }
    }

    /// Recomputes vertex colours when the constraints or the active handle changed.
    fn update_colors(&mut self) {
        let Some(doc) = self.doc.as_mut() else { return };
        // The colours depend on the vertex lists (not the transforms) and the active
        // handle.
        let key = (
            doc.mesh_id(),
            self.session.constraints_version(),
            self.session.active_handle,
        );
        if self.colored == Some(key) {
            return;
        }
        let n = doc.vertex_count();
        let mut colors = vec![FREE_COLOR; n];
        let roles = self.session.constraints().roles_lenient(n);
        for (v, role) in roles.into_iter().enumerate() {
            colors[v] = match role {
                VertexRole::Static => STATIC_COLOR,
                VertexRole::Handle(h) if Some(h as usize) == self.session.active_handle => {
                    ACTIVE_HANDLE_COLOR
                }
                VertexRole::Handle(_) => HANDLE_COLOR,
                _ => FREE_COLOR,
            };
        }
        doc.set_colors(colors);
        self.colored = Some(key);
    }

    /// Draws the whole UI for one frame and runs the solver within its budget.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let started = now_ms();
        self.stats.ui_frames += 1;
        if ui.ctx().current_pass_index() > 0 {
            self.stats.extra_passes += 1;
        }
        self.handle_shortcuts(ui);
        self.handle_dropped_files(ui);
        self.poll_platform();
        self.menu_bar(ui);
        self.status_bar(ui);
        self.side_panel(ui);
        self.energy_panel(ui);
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let rect = ui.max_rect();
            self.viewport_ui(ui, rect);
        });
        self.path_dialog_ui(ui);
        self.confirm_apply_rest_ui(ui);
        self.restore_offer_ui(ui);
        self.error_notification(ui);
        self.drop_zone_ui(ui);
        self.pending_open_ui(ui);

        // egui may run several passes per frame (a discarded layout pass): solve once per
        // frame, in its first pass.
        if ui.ctx().current_pass_index() == 0
            && let Some(doc) = self.doc.as_mut()
        {
            self.session.set_dragging(self.gizmo.dragging());
            self.session.tick(doc);
        }
        for notice in self.session.take_notices() {
            self.messages.push((Level::Error, notice));
        }
        self.update_colors();
        self.update_flips();
        self.autosave();
        if self.session.busy() {
            self.ctx.request_repaint();
        }
        self.stats.last_ui_ms = now_ms() - started;
        self.stats.max_ui_ms = self.stats.max_ui_ms.max(self.stats.last_ui_ms);
    }
}
