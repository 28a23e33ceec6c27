//! Pointer and keyboard tools in the 3D view: brush strokes and clicks that paint
//! anchors and handles, box selection, the gizmo on the active handle, and the keyboard
//! shortcuts.
//!
//! A left press anywhere in the view in a selection mode starts a stroke (a click selects
//! the vertex under the cursor, or nothing off the mesh; a drag paints with the brush
//! wherever it touches the surface); in navigate mode a left drag orbits; the middle
//! button orbits in every mode; a press on the gizmo drags the gizmo. Alt+drag (or the
//! Box button) selects the visible vertices in a rectangle.

use cactus_pick::{VertexAdjacency, brush_region};
use glam::{DVec3, Vec3};

use crate::editor::Editor;
use crate::gizmo::{GizmoKind, GizmoOutcome};
use crate::selection::{self, SelectOp, Tool};

/// Pointer movement (points) below which a press and release is a click.
const CLICK_SLOP: f32 = 3.0;

/// A brush stroke or click in progress.
pub(crate) struct Stroke {
    op: SelectOp,
    start: egui::Pos2,
    painted: bool,
    target_handle: Option<usize>,
    /// Started off the surface: the undo step is recorded at the first change (a click
    /// on empty space then leaves the undo and redo history alone).
    undo_pending: bool,
}

/// A box selection in progress.
pub(crate) struct BoxDrag {
    op: SelectOp,
    start: egui::Pos2,
}

/// Pointer-tool state across frames.
#[derive(Default)]
pub(crate) struct PointerTool {
    stroke: Option<Stroke>,
    box_drag: Option<BoxDrag>,
    /// The next left press starts a box selection.
    pub(crate) box_armed: bool,
    adjacency: Option<(u64, VertexAdjacency)>,
    hover: Option<cactus_pick::Hit>,
    /// A field of the handle transform panel is being dragged or typed in, and its
    /// undo step is recorded.
    pub(crate) numeric_edit_open: bool,
}

impl Editor {
    /// The vertex adjacency of the loaded mesh, built on first use.
    fn adjacency(&mut self) -> Option<&VertexAdjacency> {
        let doc = self.doc.as_ref()?;
        let id = doc.mesh_id();
        if self
            .pointer
            .adjacency
            .as_ref()
            .is_none_or(|(i, _)| *i != id)
        {
            let adj = VertexAdjacency::new(doc.vertex_count(), &doc.triangles).ok()?;
            self.pointer.adjacency = Some((id, adj));
        }
        self.pointer.adjacency.as_ref().map(|(_, a)| a)
    }

    /// Vertices the brush covers around a hit (connected through the mesh), plus the
    /// vertex nearest to the hit.
    fn brush_vertices(&mut self, hit: &cactus_pick::Hit) -> Vec<u32> {
        let radius = self.brush_radius_world();
        let positions = match &self.doc {
            Some(d) => std::sync::Arc::clone(d.cur_pos_f32()),
            None => return Vec::new(),
        };
        let mut verts = match self.adjacency() {
            Some(adj) => brush_region(&positions, adj, hit, radius).unwrap_or_default(),
            None => Vec::new(),
        };
        verts.push(hit.nearest_vertex);
        verts
    }

    /// Applies a selection edit with the current tool; returns whether anything changed.
    fn select(&mut self, op: SelectOp, vertices: &[u32], target: &mut Option<usize>) -> bool {
        let (constraints, active) = self.session.constraints_mut();
        selection::apply(constraints, active, target, self.tool, op, vertices)
    }

    /// Handles pointer input in the view, draws the view, the gizmo and the overlays.
    pub(crate) fn viewport_ui(&mut self, ui: &mut egui::Ui, rect: egui::Rect) {
        if self.view.frame_pending {
            // A load before the view was laid out: frame now that its size is known, and
            // again while the layout still changes it (the first frames).
            let settled = self.view.shown && self.view.rect == rect;
            self.view.rect = rect;
            self.view.shown = true;
            self.frame_all();
            self.view.frame_pending = !settled;
        }
        let (pressed, press_pos, down, hover, modifiers) = ui.input(|i| {
            (
                i.pointer.primary_pressed(),
                i.pointer.press_origin(),
                i.pointer.primary_down(),
                i.pointer.hover_pos(),
                i.modifiers,
            )
        });
        // In the view, and not under a menu, dialog or notification drawn over it (their
        // clicks are theirs: a click on a modal's button above the mesh painted it).
        let (ctx, view_layer) = (ui.ctx().clone(), ui.layer_id());
        let in_rect = |p: Option<egui::Pos2>| {
            p.is_some_and(|p| {
                rect.contains(p) && ctx.layer_id_at(p).is_none_or(|l| l == view_layer)
            })
        };
        let has_active = self
            .session
            .active_handle
            .is_some_and(|h| h < self.session.constraints().handles.len());
        let on_gizmo = has_active
            && (self.gizmo.dragging() || press_pos.is_some_and(|p| pressed && self.gizmo.hit(p)));

        // Start a stroke or a box on a left press in the view.
        if pressed && in_rect(press_pos) && !on_gizmo && self.tool.selects() && self.doc.is_some() {
            let pos = press_pos.unwrap_or_default();
            if modifiers.alt || self.pointer.box_armed {
                self.pointer.box_armed = false;
                self.pointer.box_drag = Some(BoxDrag {
                    op: SelectOp::from_modifiers(modifiers, SelectOp::Replace),
                    start: pos,
                });
                self.record_undo();
            } else {
                // A stroke starts anywhere in the view (not only on the surface): one that
                // starts just off the silhouette paints once the brush reaches the mesh,
                // and a click off the mesh selects nothing. The middle button orbits.
                let on_surface = self.pick(pos).is_some();
                if on_surface {
                    self.record_undo();
                }
                self.session.hold = true;
                self.pointer.stroke = Some(Stroke {
                    op: SelectOp::from_modifiers(modifiers, SelectOp::Replace),
                    start: pos,
                    painted: false,
                    target_handle: None,
                    undo_pending: !on_surface,
                });
            }
        }
        let primary_orbits =
            self.pointer.stroke.is_none() && self.pointer.box_drag.is_none() && !on_gizmo;
        let input = self.view.show(ui, rect, self.doc.as_mut(), primary_orbits);

        self.update_stroke(hover, down);
        self.update_box(ui, hover, down);
        self.gizmo_ui(ui, has_active);

        // Brush size: Ctrl+wheel over the view.
        if input.response.hovered() && modifiers.ctrl {
            let zoom = ui.input(|i| i.zoom_delta());
            if zoom != 1.0 {
                self.set_brush_radius_frac(self.brush_radius_frac * zoom);
            }
        }
        self.pointer.hover = if self.tool.selects() && in_rect(hover) && !self.gizmo.dragging() {
            hover.and_then(|p| self.pick(p))
        } else {
            None
        };
        self.brush_overlay(ui);
    }

    /// The first hit under a screen position on the current surface.
    fn pick(&mut self, pos: egui::Pos2) -> Option<cactus_pick::Hit> {
        let ray = self.view.ray_at(pos);
        self.doc.as_mut()?.raycast(&ray)
    }

    fn update_stroke(&mut self, hover: Option<egui::Pos2>, down: bool) {
        let Some(mut stroke) = self.pointer.stroke.take() else {
            return;
        };
        let moved = hover.is_some_and(|p| p.distance(stroke.start) > CLICK_SLOP);
        if down {
            if moved || stroke.painted {
                // Painting: the first sample is at the press point.
                let samples: Vec<egui::Pos2> = if stroke.painted {
                    hover.into_iter().collect()
                } else {
                    [stroke.start].into_iter().chain(hover).collect()
                };
                let op = match stroke.op {
                    SelectOp::Subtract => SelectOp::Subtract,
                    _ => SelectOp::Add,
                };
                for p in samples {
                    if let Some(hit) = self.pick(p) {
                        if std::mem::take(&mut stroke.undo_pending) {
                            self.record_undo();
                        }
                        let verts = self.brush_vertices(&hit);
                        let mut target = stroke.target_handle;
                        self.select(op, &verts, &mut target);
                        stroke.target_handle = target;
                    }
                }
                stroke.painted = true;
            }
            self.pointer.stroke = Some(stroke);
            return;
        }
        // Released.
        if !stroke.painted
            && let Some(hit) = self.pick(stroke.start)
        {
            let v = hit.nearest_vertex;
            let on_handle = self
                .session
                .constraints()
                .handles
                .iter()
                .position(|h| h.vertices.binary_search(&v).is_ok());
            match (self.tool, on_handle, stroke.op) {
                // Clicking a handle group in Handle mode makes it active.
                (Tool::Handle, Some(h), SelectOp::Replace) => self.session.active_handle = Some(h),
                _ => {
                    let mut target = on_handle.filter(|_| stroke.op == SelectOp::Add);
                    self.select(stroke.op, &[v], &mut target);
                }
            }
        }
        self.freeze_pivots();
        self.session.hold = false;
        self.drop_undo_if_unchanged();
    }

    /// Gives every handle without a pivot the centroid of its vertices, so later
    /// additions do not move the gizmo.
    fn freeze_pivots(&mut self) {
        let Some(doc) = &self.doc else { return };
        for h in 0..self.session.constraints().handles.len() {
            let handle = &self.session.constraints().handles[h];
            if handle.transform.pivot.is_none() {
                let centroid = cactus_arap::handle_centroid(&doc.rest_pos, &handle.vertices);
                if let Some(t) = self.session.transform_mut(h) {
                    t.pivot = centroid;
                }
            }
        }
    }

    fn update_box(&mut self, ui: &egui::Ui, hover: Option<egui::Pos2>, down: bool) {
        let Some(drag) = self.pointer.box_drag.take() else {
            return;
        };
        let end = hover.unwrap_or(drag.start);
        let rect = egui::Rect::from_two_pos(drag.start, end);
        if down {
            ui.painter().rect_stroke(
                rect,
                0.0,
                egui::Stroke::new(1.0, egui::Color32::from_rgb(240, 240, 255)),
                egui::StrokeKind::Inside,
            );
            self.pointer.box_drag = Some(drag);
            return;
        }
        let verts = self.box_vertices(rect);
        let mut target = None;
        self.select(drag.op, &verts, &mut target);
        self.freeze_pivots();
        self.drop_undo_if_unchanged();
    }

    /// Visible vertices whose projection lies inside `rect` (screen points).
    fn box_vertices(&mut self, rect: egui::Rect) -> Vec<u32> {
        let a = self.view.ndc_from_screen(rect.min);
        let b = self.view.ndc_from_screen(rect.max);
        let ndc = [a.x.min(b.x), a.y.min(b.y), a.x.max(b.x), a.y.max(b.y)];
        let clip_from_world = self
            .view
            .camera
            .clip_from_world(self.view.aspect())
            .to_cols_array_2d();
        let camera = self.view.camera.clone();
        let Some(doc) = self.doc.as_mut() else {
            return Vec::new();
        };
        let positions = std::sync::Arc::clone(doc.cur_pos_f32());
        let Some(bvh) = doc.bvh() else {
            return Vec::new();
        };
        cactus_pick::select_in_rect(&positions, clip_from_world, ndc, |v| {
            let Some(&p) = positions.get(v as usize) else {
                return false;
            };
            let eye = camera.eye_for(Vec3::from_array(p)).to_array();
            cactus_pick::is_vertex_visible(bvh, &positions, eye, v).unwrap_or(false)
        })
    }

    /// Draws the brush radius on the surface around the hovered point.
    fn brush_overlay(&self, ui: &egui::Ui) {
        let Some(hit) = self.pointer.hover else {
            return;
        };
        let Some(doc) = &self.doc else { return };
        let pos = doc.cur_pos_f32();
        let [a, b, c] = hit.vertices.map(|v| Vec3::from_array(pos[v as usize]));
        let normal = (b - a).cross(c - a).normalize_or(Vec3::Y);
        let u = normal.any_orthonormal_vector();
        let w = normal.cross(u);
        let centre = Vec3::from_array(hit.point);
        let r = self.brush_radius_world();
        let points: Vec<egui::Pos2> = (0..=48)
            .filter_map(|i| {
                let t = i as f32 / 48.0 * std::f32::consts::TAU;
                self.view
                    .screen_from_world(centre + (u * t.cos() + w * t.sin()) * r)
            })
            .collect();
        let color = match self.tool {
            Tool::Static => egui::Color32::from_rgb(255, 120, 110),
            Tool::Handle => egui::Color32::from_rgb(255, 220, 120),
            _ => egui::Color32::from_rgb(230, 230, 230),
        };
        ui.painter()
            .with_clip_rect(self.view.rect)
            .add(egui::Shape::line(points, egui::Stroke::new(1.5, color)));
    }

    /// Runs the gizmo on the active handle and applies its result.
    fn gizmo_ui(&mut self, ui: &egui::Ui, has_active: bool) {
        self.gizmo_points = None;
        let (Some(h), true) = (self.session.active_handle, has_active) else {
            return;
        };
        let Some(doc) = &self.doc else { return };
        let Some(pivot) = self.session.pivot_rest(doc, h) else {
            return;
        };
        let current = self.session.constraints().handles[h].transform;
        let finite = pivot
            .iter()
            .chain(&current.translation)
            .chain(current.rotation.iter().flatten())
            .all(|c| c.is_finite());
        let centre = DVec3::from_array(pivot) + DVec3::from_array(current.translation);
        let rect = self.view.rect;
        if !finite
            || self.view.screen_from_world(centre.as_vec3()).is_none()
            || rect.width() < 1.0
            || rect.height() < 1.0
        {
            // A non-finite pose (the solver refuses it and says so) has no gizmo, nor one
            // behind the eye or beyond the far plane (a scene's handle at 1e33), nor one in
            // an empty view: the gizmo crate's f32 screen maths would draw NaN.
            return;
        }
        // Under a menu, dialog or notification the pointer is theirs.
        let covered = ui
            .input(|i| i.pointer.hover_pos())
            .is_some_and(|p| ui.ctx().layer_id_at(p).is_some_and(|l| l != ui.layer_id()));
        let pointer_free =
            self.pointer.stroke.is_none() && self.pointer.box_drag.is_none() && !covered;
        let outcome = self
            .gizmo
            .frame(ui, &self.view, h, pivot, &current, pointer_free);
        match outcome {
            GizmoOutcome::DragStarted => self.record_undo(),
            GizmoOutcome::Moved(t) => {
                if let Some(current) = self.session.transform_mut(h) {
                    *current = t;
                }
            }
            // A drag that did not move the handle leaves no step.
            GizmoOutcome::DragEnded => self.drop_undo_if_unchanged(),
            GizmoOutcome::Cancelled(t) => {
                // Back to the pose before the drag, exactly (not a re-solve from the
                // dragged shape, which ARAP's path dependence would not bring back).
                if let Some(current) = self.session.transform_mut(h) {
                    *current = t;
                }
                self.revert_open_edit();
            }
            GizmoOutcome::Hovered | GizmoOutcome::Idle => {}
        }
        let t = self.session.constraints().handles[h].transform;
        let pivot_world = (DVec3::from_array(pivot) + DVec3::from_array(t.translation)).to_array();
        self.gizmo_points = self.gizmo.part_points(&self.view, pivot_world, &t.rotation);
    }

    /// Moves the active handle by `delta` (world units), as one undo step.
    pub fn nudge_active_handle(&mut self, delta: [f64; 3]) {
        let Some(h) = self
            .session
            .active_handle
            .filter(|&h| h < self.session.constraints().handles.len())
        else {
            return;
        };
        self.record_undo();
        if let Some(t) = self.session.transform_mut(h) {
            for k in 0..3 {
                t.translation[k] += delta[k];
            }
        }
        if self.session.constraints().handles[h]
            .transform
            .pivot
            .is_none()
        {
            self.freeze_pivots();
        }
    }

    /// Keyboard shortcuts (ignored while a text field has focus).
    pub(crate) fn handle_shortcuts(&mut self, ui: &egui::Ui) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        use egui::{Key, KeyboardShortcut, Modifiers};
        let undo = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
        let redo_z = KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
        let redo_y = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);
        // Consume the longer shortcut first.
        let (redo, undo) = ui.ctx().input_mut(|i| {
            let redo = i.consume_shortcut(&redo_z) || i.consume_shortcut(&redo_y);
            (redo, !redo && i.consume_shortcut(&undo))
        });
        if redo {
            self.redo();
        } else if undo {
            self.undo();
        }
        let pressed = |k: Key| ui.input(|i| i.key_pressed(k) && !i.modifiers.command);
        // Shift+digits are the views, below. The modifiers are read off each key event:
        // a quick Shift+3 can release Shift within the same frame, and the frame's
        // modifiers would then call it a plain 3.
        let plain = |k: Key| {
            ui.input(|i| {
                i.events.iter().any(|e| {
                    matches!(e, egui::Event::Key { key, pressed: true, modifiers, .. }
                        if *key == k && !modifiers.command && !modifiers.shift)
                })
            })
        };
        for (key, tool) in [
            (Key::Num1, Tool::Static),
            (Key::Num2, Tool::Handle),
            (Key::Num3, Tool::Erase),
        ] {
            if plain(key) {
                self.tool = tool;
            }
        }
        if pressed(Key::Q) {
            self.tool = Tool::Navigate;
        }
        // Blender's numpad 5: perspective / orthographic.
        if plain(Key::Num5) {
            self.toggle_projection();
        }
        // The view: F / Home frame the mesh and gizmo, Shift+F (or Shift+Home) resets to
        // the canonical view, `.` frames the active handle (Blender's numpad `.`). The
        // standard views are Blender's numpad 1 / 3 / 7 (front, right, top; Ctrl: the
        // opposite) on the number row with Shift, since the plain digits are the tools
        // (egui cannot tell the numpad from the number row); matched on the physical key
        // so that Shift+1 is `!` on no layout.
        let shift = ui.input(|i| i.modifiers.shift);
        if pressed(Key::F) || pressed(Key::Home) {
            if shift {
                self.reset_view();
            } else {
                self.frame_all();
            }
        }
        if pressed(Key::Period) {
            self.frame_handle();
        }
        if let Some(view) = ui.input(standard_view_key) {
            self.standard_view(view);
        }
        if pressed(Key::W) || pressed(Key::G) {
            self.gizmo.kind = GizmoKind::Translate;
        }
        if pressed(Key::E) || pressed(Key::R) {
            self.gizmo.kind = GizmoKind::Rotate;
        }
        if pressed(Key::OpenBracket) {
            self.brush_radius_frac = (self.brush_radius_frac / 1.25).max(0.002);
        }
        if pressed(Key::CloseBracket) {
            self.brush_radius_frac = (self.brush_radius_frac * 1.25).min(0.5);
        }
        // Arrows move the active handle in the view plane, PageUp/PageDown along the view
        // direction; the step is 1% of the mesh diagonal (Shift: 10%).
        let step = self.mesh_diagonal()
            * if ui.input(|i| i.modifiers.shift) {
                0.1
            } else {
                0.01
            };
        let world_from_view = self.view.camera.world_from_view().as_dmat4();
        let right = world_from_view.x_axis.truncate();
        let up = world_from_view.y_axis.truncate();
        let forward = -world_from_view.z_axis.truncate();
        for (key, dir) in [
            (Key::ArrowRight, right),
            (Key::ArrowLeft, -right),
            (Key::ArrowUp, up),
            (Key::ArrowDown, -up),
            (Key::PageUp, forward),
            (Key::PageDown, -forward),
        ] {
            if ui.input(|i| i.key_pressed(key)) {
                self.nudge_active_handle((dir * step).to_array());
            }
        }
    }
}

/// The standard view asked for by a key press this frame: Shift+1 / 3 / 7 front, right,
/// top; Ctrl+Shift+1 / 3 / 7 back, left, bottom (physical number-row keys).
fn standard_view_key(i: &egui::InputState) -> Option<cactus_render::camera::StandardView> {
    use cactus_render::camera::StandardView as V;
    use egui::Key;
    i.events.iter().rev().find_map(|e| match e {
        egui::Event::Key {
            key,
            physical_key,
            pressed: true,
            modifiers,
            ..
        } if modifiers.shift && !modifiers.alt => {
            let opposite = modifiers.ctrl || modifiers.command;
            match (physical_key.unwrap_or(*key), opposite) {
                (Key::Num1, false) => Some(V::Front),
                (Key::Num1, true) => Some(V::Back),
                (Key::Num3, false) => Some(V::Right),
                (Key::Num3, true) => Some(V::Left),
                (Key::Num7, false) => Some(V::Top),
                (Key::Num7, true) => Some(V::Bottom),
                _ => None,
            }
        }
        _ => None,
    })
}

impl Editor {
    /// Screen position (egui points) of vertex `i` of the current shape, or `None` when
    /// it is outside the view or hidden behind the surface.
    pub fn project_vertex(&mut self, i: u32) -> Option<[f32; 2]> {
        let doc = self.doc.as_mut()?;
        let p = *doc.cur_pos_f32().get(i as usize)?;
        let eye = self.view.camera.eye_for(Vec3::from_array(p)).to_array();
        let screen = self.view.screen_from_world(Vec3::from_array(p))?;
        if !self.view.rect.contains(screen) {
            return None;
        }
        let positions = std::sync::Arc::clone(doc.cur_pos_f32());
        let bvh = doc.bvh()?;
        cactus_pick::is_vertex_visible(bvh, &positions, eye, i)
            .ok()?
            .then_some([screen.x, screen.y])
    }

    /// Screen points of the active gizmo's parts, as drawn in the last frame.
    pub fn gizmo_points(&self) -> Option<crate::gizmo::GizmoPoints> {
        self.gizmo_points
    }
}
