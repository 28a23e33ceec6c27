//! The translate/rotate gizmo on the active handle (transform-gizmo-egui), driven by hand
//! so that the viewport keeps its own orbit/pan/zoom input: the gizmo only takes a drag
//! that starts on one of its parts.
//!
//! The translate gizmo is picked here, not by the crate: transform-gizmo 0.11 ranks an
//! arrow by its parameter along a 1e14-long ray (≈ 0) and a plane or the view-plane
//! circle by the distance along the ray, so any arrow within reach wins, and an arrow
//! that points at the camera (drawn as a stub over the centre) takes a press on the
//! centre circle and drags the handle along the view direction. [`GizmoState::pick`]
//! mirrors the crate's geometry but lets the centre circle win inside its radius and
//! otherwise takes the nearest part on screen; the drag then runs with the crate's
//! `mode_override` set to that part, so the crate's own view-plane mode (a plane through
//! the handle facing the camera) moves it under the cursor.

use cactus_arap::RigidTransform;
use glam::{DMat3, DQuat, DVec3};
use transform_gizmo_egui::math::Transform;
use transform_gizmo_egui::{EnumSet, mint};
use transform_gizmo_egui::{
    Gizmo, GizmoConfig, GizmoInteraction, GizmoMode, GizmoOrientation, GizmoResult,
};

use crate::viewport::ViewState;

/// Translate or rotate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GizmoKind {
    /// Arrows and planes (W or G).
    Translate,
    /// Rings about the axes and the view axis (E or R).
    Rotate,
}

/// Snapping steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapping {
    /// Snap at all.
    pub enabled: bool,
    /// Rotation step, degrees.
    pub angle_deg: f32,
    /// Translation step, model units (set to a round value near 2 % of the mesh's size
    /// when a mesh loads).
    pub distance: f64,
}

/// Gizmo state across frames.
pub struct GizmoState {
    gizmo: Gizmo,
    /// Translate or rotate.
    pub kind: GizmoKind,
    /// Axes in world space (false) or the handle's local frame (true).
    pub local: bool,
    /// Snapping settings.
    pub snapping: Snapping,
    /// The handle transform when the current drag started (Esc restores it).
    drag_start: Option<(usize, RigidTransform)>,
    /// The drag was cancelled with Esc: ignore the gizmo until the button is released.
    cancelled: bool,
    /// The part being dragged (translate gizmo: picked by [`Self::pick`]).
    active_mode: Option<GizmoMode>,
    /// The gizmo's pose and the view as configured last (for [`Self::pick`]).
    last: Option<PickFrame>,
}

/// What picking needs of the last configured frame.
#[derive(Clone, Copy)]
struct PickFrame {
    centre: DVec3,
    rotation: DQuat,
    eye: DVec3,
    clip_from_world: glam::DMat4,
    rect: egui::Rect,
    /// World units per screen point at the gizmo's depth.
    per_point: f64,
}

impl Default for GizmoState {
    fn default() -> Self {
        Self {
            gizmo: Gizmo::default(),
            kind: GizmoKind::Translate,
            local: false,
            snapping: Snapping {
                enabled: false,
                angle_deg: 15.0,
                distance: 0.02,
            },
            drag_start: None,
            cancelled: false,
            active_mode: None,
            last: None,
        }
    }
}

/// What a gizmo frame did.
pub enum GizmoOutcome {
    /// Nothing (not hovered, not dragged).
    Idle,
    /// The pointer is over a gizmo part (a press would grab it).
    Hovered,
    /// A drag started: the caller records an undo step with the pose before.
    DragStarted,
    /// The handle moved to this transform.
    Moved(RigidTransform),
    /// The button was released after a drag.
    DragEnded,
    /// Esc cancelled the drag: the handle goes back to this transform.
    Cancelled(RigidTransform),
}

fn row_major(m: glam::DMat4) -> mint::RowMatrix4<f64> {
    let c = m.transpose().to_cols_array_2d();
    mint::RowMatrix4::from(c)
}

fn modes(kind: GizmoKind) -> EnumSet<GizmoMode> {
    match kind {
        GizmoKind::Translate => {
            GizmoMode::TranslateX
                | GizmoMode::TranslateY
                | GizmoMode::TranslateZ
                | GizmoMode::TranslateXY
                | GizmoMode::TranslateXZ
                | GizmoMode::TranslateYZ
                | GizmoMode::TranslateView
        }
        GizmoKind::Rotate => {
            GizmoMode::RotateX | GizmoMode::RotateY | GizmoMode::RotateZ | GizmoMode::RotateView
        }
    }
}

/// The gizmo's frame: where it sits (pivot + translation) and its rotation.
pub fn gizmo_transform(pivot_rest: [f64; 3], t: &RigidTransform) -> Transform {
    let rot = DQuat::from_mat3(&DMat3::from_cols_array_2d(&t.rotation).transpose());
    let pos = DVec3::from_array(pivot_rest) + DVec3::from_array(t.translation);
    Transform {
        scale: DVec3::ONE.into(),
        rotation: rot.into(),
        translation: pos.into(),
    }
}

/// The handle transform for a gizmo frame (inverse of [`gizmo_transform`]).
pub fn handle_transform(
    pivot_rest: [f64; 3],
    g: &Transform,
    pivot: Option<[f64; 3]>,
) -> RigidTransform {
    let q: DQuat = g.rotation.into();
    let q = q.normalize();
    let m = DMat3::from_quat(q).transpose().to_cols_array_2d();
    let pos: DVec3 = g.translation.into();
    RigidTransform {
        rotation: m,
        translation: (pos - DVec3::from_array(pivot_rest)).to_array(),
        pivot,
    }
}

/// The translate gizmo's parts, in the order that wins a tie.
const TRANSLATE_PARTS: [GizmoMode; 7] = [
    GizmoMode::TranslateView,
    GizmoMode::TranslateYZ,
    GizmoMode::TranslateXZ,
    GizmoMode::TranslateXY,
    GizmoMode::TranslateX,
    GizmoMode::TranslateY,
    GizmoMode::TranslateZ,
];

/// The ray through a screen point, as the crate builds it (near to far plane), world space.
fn pointer_ray(f: &PickFrame, pos: egui::Pos2) -> (DVec3, DVec3) {
    let inv = f.clip_from_world.inverse();
    let x = ((pos.x - f.rect.min.x) / f.rect.width().max(1.0)) as f64 * 2.0 - 1.0;
    let y = 1.0 - ((pos.y - f.rect.min.y) / f.rect.height().max(1.0)) as f64 * 2.0;
    let near = inv.project_point3(DVec3::new(x, y, 0.0));
    let far = inv.project_point3(DVec3::new(x, y, 1.0));
    (near, (far - near).normalize_or(DVec3::NEG_Z))
}

/// Screen position (points) of a world point.
fn screen_of(f: &PickFrame, p: DVec3) -> Option<egui::Pos2> {
    let clip = f.clip_from_world * p.extend(1.0);
    if clip.w <= 1e-12 {
        return None;
    }
    let ndc = clip.truncate() / clip.w;
    Some(egui::pos2(
        f.rect.min.x + ((ndc.x + 1.0) * 0.5) as f32 * f.rect.width(),
        f.rect.min.y + ((1.0 - ndc.y) * 0.5) as f32 * f.rect.height(),
    ))
}

/// Distance from `p` to the segment `a`–`b`, screen points.
fn segment_distance(p: egui::Pos2, a: egui::Pos2, b: egui::Pos2) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_sq().max(1e-12)).clamp(0.0, 1.0);
    p.distance(a + ab * t)
}

impl GizmoState {
    /// The translate part under `pos` (screen points) on the gizmo as configured last, or
    /// `None`. Mirrors transform-gizmo 0.11's geometry and fades (arrows from the inner
    /// circle to the gizmo size, hidden when they point within 8° of the eye; plane
    /// squares at half the size, hidden when nearly edge-on; the centre circle of 20 %
    /// of the size), with the crate's reach of half a stroke plus 5 points. Inside the
    /// centre circle the view plane wins; elsewhere the nearest part on screen.
    pub fn pick(&self, pos: egui::Pos2) -> Option<GizmoMode> {
        let (in_centre, parts) = self.parts_in_reach(pos)?;
        if in_centre {
            return Some(GizmoMode::TranslateView);
        }
        parts
            .iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|&(_, m)| m)
    }

    /// Whether `pos` is inside the centre circle, and the translate parts within reach
    /// of it with their distances (screen points), in [`TRANSLATE_PARTS`] order.
    fn parts_in_reach(&self, pos: egui::Pos2) -> Option<(bool, Vec<(f64, GizmoMode)>)> {
        let f = self.last.as_ref()?;
        if self.kind != GizmoKind::Translate || !f.rect.contains(pos) {
            return None;
        }
        let v = self.gizmo.config().visuals;
        let (size, stroke) = (f64::from(v.gizmo_size), f64::from(v.stroke_width));
        let reach = stroke / 2.0 + 5.0;
        let inner = size * 0.2;
        let centre_px = screen_of(f, f.centre)?;
        let to_eye = (f.eye - f.centre).normalize_or(DVec3::Z);
        let axis = |k: usize| {
            let a = [DVec3::X, DVec3::Y, DVec3::Z][k];
            if self.local { f.rotation * a } else { a }
        };
        let d_centre = f64::from(pos.distance(centre_px));
        let (ray_origin, ray_dir) = pointer_ray(f, pos);
        // Distance in screen points from the cursor to each part that is within reach.
        let distance = |mode: GizmoMode| -> Option<f64> {
            let (k, plane) = match mode {
                GizmoMode::TranslateView => {
                    let d = (d_centre - inner).max(0.0);
                    return (d <= reach).then_some(d);
                }
                GizmoMode::TranslateX => (0, false),
                GizmoMode::TranslateY => (1, false),
                GizmoMode::TranslateZ => (2, false),
                GizmoMode::TranslateYZ => (0, true),
                GizmoMode::TranslateXZ => (1, true),
                GizmoMode::TranslateXY => (2, true),
                _ => return None,
            };
            let dir = axis(k);
            let dot = to_eye.dot(dir).abs();
            if plane {
                // Normal `dir`; the square's centre is half the size along both others.
                if 1.0 - dot > 0.86 - 1e-9 {
                    return None;
                }
                let (a, b) = (axis((k + 1) % 3), axis((k + 2) % 3));
                let origin = f.centre + (a + b) * (size * 0.5 * f.per_point);
                let denom = dir.dot(ray_dir);
                if denom.abs() < 1e-7 {
                    return None;
                }
                let t = (origin - ray_origin).dot(dir) / denom;
                let hit = ray_origin + ray_dir * t;
                let radius = (size * 0.1 + stroke * 2.0) * f.per_point;
                let d = ((hit - origin).length() - radius) / f.per_point;
                (t >= 0.0 && d <= 0.0).then_some(0.0)
            } else {
                if dot >= 0.99 {
                    return None;
                }
                let start = inner + stroke * 0.5;
                let end = size - 2.0 * stroke;
                let a = screen_of(f, f.centre + dir * (start * f.per_point))?;
                let b = screen_of(f, f.centre + dir * (end * f.per_point))?;
                let d = f64::from(segment_distance(pos, a, b));
                (d <= reach).then_some(d)
            }
        };
        let parts = TRANSLATE_PARTS
            .iter()
            .filter_map(|&m| distance(m).map(|d| (d, m)))
            .collect();
        Some((d_centre <= inner, parts))
    }

    /// Whether the crate, picking on its own, would focus the part that [`Self::pick`]
    /// chose (it lets any arrow within reach win): its hover highlight is shown only then.
    fn crate_agrees(&self, pos: egui::Pos2) -> bool {
        let Some(chosen) = self.pick(pos) else {
            return false;
        };
        let Some((_, parts)) = self.parts_in_reach(pos) else {
            return false;
        };
        let arrows: Vec<GizmoMode> = parts
            .iter()
            .map(|&(_, m)| m)
            .filter(|m| {
                matches!(
                    m,
                    GizmoMode::TranslateX | GizmoMode::TranslateY | GizmoMode::TranslateZ
                )
            })
            .collect();
        match arrows.as_slice() {
            [] => true,
            [only] => *only == chosen,
            _ => false,
        }
    }

    fn configure(&mut self, view: &ViewState, centre: DVec3, rotation: DQuat) {
        let aspect = view.aspect();
        let view_from_world = view.camera.view_from_world().as_dmat4();
        let clip_from_view = view.camera.clip_from_view(aspect).as_dmat4();
        let clip_from_world = clip_from_view * view_from_world;
        // World units per point at the gizmo's depth, as the crate scales it.
        let w = (clip_from_world * centre.extend(1.0)).w;
        let per_point = w / clip_from_view.x_axis.x / f64::from(view.rect.width().max(1.0)) * 2.0;
        self.last = Some(PickFrame {
            centre,
            rotation,
            eye: view.camera.eye_for(centre.as_vec3()).as_dvec3(),
            clip_from_world,
            rect: view.rect,
            per_point,
        });
        let cfg = GizmoConfig {
            view_matrix: row_major(view_from_world),
            projection_matrix: row_major(clip_from_view),
            viewport: egui::Rect::from_min_max(view.rect.min, view.rect.max),
            modes: modes(self.kind),
            mode_override: self.active_mode,
            orientation: if self.local {
                GizmoOrientation::Local
            } else {
                GizmoOrientation::Global
            },
            snapping: self.snapping.enabled,
            snap_angle: self.snapping.angle_deg.to_radians(),
            snap_distance: self.snapping.distance as f32,
            pixels_per_point: view.pixels_per_point,
            ..*self.gizmo.config()
        };
        self.gizmo.update_config(cfg);
    }

    /// The radius of the gizmo on screen, points: its outer rotation ring (the largest
    /// part of either kind) with its stroke, so that framing fits it whichever is shown.
    pub fn screen_radius(&self) -> f32 {
        let v = self.gizmo.config().visuals;
        v.gizmo_size + v.stroke_width * 1.5 + 5.0
    }

    /// Whether a drag of the gizmo is in progress.
    pub fn dragging(&self) -> bool {
        self.drag_start.is_some()
    }

    /// Whether the pointer at `pos` is over a part of the gizmo as drawn last frame.
    pub fn hit(&self, pos: egui::Pos2) -> bool {
        match self.kind {
            GizmoKind::Translate => self.pick(pos).is_some(),
            GizmoKind::Rotate => self.gizmo.pick_preview((pos.x, pos.y)),
        }
    }

    /// Runs one frame of the gizmo on handle `handle` (with rest pivot `pivot_rest` and
    /// transform `current`) and draws it. `pointer_free`: no other tool owns the pointer.
    pub fn frame(
        &mut self,
        ui: &egui::Ui,
        view: &ViewState,
        handle: usize,
        pivot_rest: [f64; 3],
        current: &RigidTransform,
        pointer_free: bool,
    ) -> GizmoOutcome {
        let (cursor, pressed, down, esc) = ui.input(|i| {
            (
                i.pointer.hover_pos(),
                i.pointer.primary_pressed(),
                i.pointer.primary_down(),
                i.key_pressed(egui::Key::Escape),
            )
        });
        let cursor = cursor.unwrap_or(egui::pos2(-1e6, -1e6));
        let in_view = view.rect.contains(cursor);
        if !down {
            self.cancelled = false;
        }
        let target = gizmo_transform(pivot_rest, current);
        let targets = [target];
        let escape = self.dragging() && esc;
        // The translate gizmo: our pick (on the gizmo as drawn last frame) chooses the part
        // at the press, and the crate drags only that part until the release.
        let translate = self.kind == GizmoKind::Translate;
        if !translate || !down || escape {
            self.active_mode = None;
        } else if self.active_mode.is_none()
            && pressed
            && in_view
            && pointer_free
            && !self.cancelled
            && !self.dragging()
        {
            self.active_mode = self.pick(cursor);
        }
        self.configure(view, target.translation.into(), target.rotation.into());
        let mut outcome = GizmoOutcome::Idle;
        if escape {
            let start = self.drag_start.take();
            self.cancelled = true;
            // Release the gizmo's own drag state.
            let _ = self.gizmo.update(GizmoInteraction::default(), &targets);
            if let Some((h, t)) = start
                && h == handle
            {
                outcome = GizmoOutcome::Cancelled(t);
            }
        } else if !self.cancelled {
            let free = in_view && (pointer_free || self.dragging());
            let interaction = if translate {
                let dragging = self.active_mode.is_some();
                GizmoInteraction {
                    cursor_pos: (cursor.x, cursor.y),
                    // While not dragging, only for the hover highlight.
                    hovered: dragging || (free && self.crate_agrees(cursor)),
                    drag_started: dragging,
                    dragging,
                }
            } else {
                GizmoInteraction {
                    cursor_pos: (cursor.x, cursor.y),
                    hovered: free,
                    drag_started: pressed,
                    dragging: down,
                }
            };
            match self.gizmo.update(interaction, &targets) {
                Some((result, new)) => {
                    if self.drag_start.is_none() {
                        self.drag_start = Some((handle, *current));
                        outcome = GizmoOutcome::DragStarted;
                    } else if let Some(g) = new.first() {
                        let mut moved = handle_transform(pivot_rest, g, current.pivot);
                        if matches!(result, GizmoResult::Translation { .. }) {
                            moved.rotation = current.rotation;
                        }
                        outcome = GizmoOutcome::Moved(moved);
                    }
                }
                None => {
                    if self.drag_start.take().is_some() {
                        outcome = GizmoOutcome::DragEnded;
                    } else if in_view && self.hit(cursor) {
                        outcome = GizmoOutcome::Hovered;
                    }
                }
            }
        }
        self.paint(ui, view);
        if matches!(outcome, GizmoOutcome::Hovered | GizmoOutcome::Idle)
            && !self.dragging()
            && translate
            && in_view
            && pointer_free
            && self.pick(cursor) == Some(GizmoMode::TranslateView)
            && !self.crate_agrees(cursor)
        {
            // The crate would highlight the arrow over the centre: highlight the circle
            // that a press takes instead.
            self.paint_centre_highlight(ui, view);
        }
        outcome
    }

    /// The centre circle drawn as the crate draws it focused.
    fn paint_centre_highlight(&self, ui: &egui::Ui, view: &ViewState) {
        let Some(f) = self.last.as_ref() else { return };
        let Some(c) = screen_of(f, f.centre) else {
            return;
        };
        let v = self.gizmo.config().visuals;
        let color = v
            .highlight_color
            .unwrap_or(v.s_color)
            .linear_multiply(v.highlight_alpha);
        let [r, g, b, a] = color.to_array();
        ui.painter().with_clip_rect(view.rect).circle_stroke(
            c,
            v.gizmo_size * 0.2,
            egui::Stroke::new(
                v.stroke_width,
                egui::Color32::from_rgba_premultiplied(r, g, b, a),
            ),
        );
    }

    fn paint(&self, ui: &egui::Ui, view: &ViewState) {
        let draw = self.gizmo.draw();
        let mesh = egui::Mesh {
            indices: draw.indices,
            vertices: draw
                .vertices
                .into_iter()
                .zip(draw.colors)
                .map(|(pos, [r, g, b, a])| egui::epaint::Vertex {
                    pos: pos.into(),
                    uv: egui::Pos2::default(),
                    color: egui::Rgba::from_rgba_premultiplied(r, g, b, a).into(),
                })
                .collect(),
            ..Default::default()
        };
        ui.painter().with_clip_rect(view.rect).add(mesh);
    }

    /// Screen points (egui points) of the gizmo parts for tests and `window.cactus`:
    /// a point near the tip of each translate arrow and one grabbable point on each
    /// rotation ring, for the gizmo at `pivot_world` with rotation `rotation` (row-major).
    pub fn part_points(
        &self,
        view: &ViewState,
        pivot_world: [f64; 3],
        rotation: &[[f64; 3]; 3],
    ) -> Option<GizmoPoints> {
        let centre = glam::Vec3::from_array(pivot_world.map(|c| c as f32));
        let eye = view.camera.eye_for(centre);
        let aspect = view.aspect();
        // World units per screen point at the gizmo's depth (the gizmo's scale factor).
        let clip = view.camera.clip_from_world(aspect) * centre.extend(1.0);
        let proj_xx = view.camera.clip_from_view(aspect).x_axis.x;
        let per_point = clip.w / proj_xx / view.rect.width().max(1.0) * 2.0;
        let visuals = self.gizmo.config().visuals;
        let size = visuals.gizmo_size * per_point;
        let axes: [glam::Vec3; 3] = if self.local {
            let m = DMat3::from_cols_array_2d(rotation).transpose();
            [m.x_axis, m.y_axis, m.z_axis].map(|a| a.as_vec3().normalize())
        } else {
            [glam::Vec3::X, glam::Vec3::Y, glam::Vec3::Z]
        };
        let to_eye = (eye - centre).normalize_or(glam::Vec3::Z);
        let screen = |p: glam::Vec3| view.screen_from_world(p).map(|s| [s.x, s.y]);
        let mut translate = [[0.0f32; 2]; 3];
        let mut rotate = [[0.0f32; 2]; 3];
        for (k, axis) in axes.iter().enumerate() {
            // Arrow: from the inner circle to `size` (less two stroke widths); 85% along.
            let tip = centre + *axis * (size - 2.0 * visuals.stroke_width * per_point) * 0.85;
            translate[k] = screen(tip)?;
            // Ring in the plane normal to `axis`: the point facing the camera, turned 60°
            // towards the silhouette so it is well inside the visible half.
            let toward =
                (to_eye - *axis * to_eye.dot(*axis)).normalize_or(axis.any_orthonormal_vector());
            let side = axis.cross(toward).normalize_or(toward);
            let dir = (toward * 0.5 + side * 0.866).normalize();
            rotate[k] = screen(centre + dir * size)?;
        }
        Some(GizmoPoints {
            center: screen(centre)?,
            translate,
            rotate,
        })
    }
}

/// Screen points of the gizmo parts, egui points: `[x, y]` per axis x, y, z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GizmoPoints {
    /// The gizmo's centre (the handle's pivot).
    pub center: [f32; 2],
    /// Near the tip of each translate arrow.
    pub translate: [[f32; 2]; 3],
    /// A point on each rotation ring.
    pub rotate: [[f32; 2]; 3],
}
