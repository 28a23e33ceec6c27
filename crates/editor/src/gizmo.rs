//! The translate/rotate gizmo on the active handle (transform-gizmo-egui), driven by hand
//! so that the viewport keeps its own orbit/pan/zoom input: the gizmo only takes a drag
//! that starts on one of its parts.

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
    /// Translation step as a fraction of the mesh's bounding-box diagonal.
    pub distance_frac: f32,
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
                distance_frac: 0.02,
            },
            drag_start: None,
            cancelled: false,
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

impl GizmoState {
    fn configure(&mut self, view: &ViewState, mesh_diagonal: f64) {
        let aspect = view.aspect();
        let cfg = GizmoConfig {
            view_matrix: row_major(view.camera.view_from_world().as_dmat4()),
            projection_matrix: row_major(view.camera.clip_from_view(aspect).as_dmat4()),
            viewport: egui::Rect::from_min_max(view.rect.min, view.rect.max),
            modes: modes(self.kind),
            orientation: if self.local {
                GizmoOrientation::Local
            } else {
                GizmoOrientation::Global
            },
            snapping: self.snapping.enabled,
            snap_angle: self.snapping.angle_deg.to_radians(),
            snap_distance: (self.snapping.distance_frac as f64 * mesh_diagonal) as f32,
            pixels_per_point: view.pixels_per_point,
            ..*self.gizmo.config()
        };
        self.gizmo.update_config(cfg);
    }

    /// Whether a drag of the gizmo is in progress.
    pub fn dragging(&self) -> bool {
        self.drag_start.is_some()
    }

    /// Whether the pointer at `pos` is over a part of the gizmo as drawn last frame.
    pub fn hit(&self, pos: egui::Pos2) -> bool {
        self.gizmo.pick_preview((pos.x, pos.y))
    }

    /// Runs one frame of the gizmo on handle `handle` (with rest pivot `pivot_rest` and
    /// transform `current`) and draws it. `pointer_free`: no other tool owns the pointer.
    #[allow(clippy::too_many_arguments)]
    pub fn frame(
        &mut self,
        ui: &egui::Ui,
        view: &ViewState,
        mesh_diagonal: f64,
        handle: usize,
        pivot_rest: [f64; 3],
        current: &RigidTransform,
        pointer_free: bool,
    ) -> GizmoOutcome {
        self.configure(view, mesh_diagonal);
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
        let targets = [gizmo_transform(pivot_rest, current)];
        let mut outcome = GizmoOutcome::Idle;
        if self.dragging() && esc {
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
            let interaction = GizmoInteraction {
                cursor_pos: (cursor.x, cursor.y),
                hovered: in_view && (pointer_free || self.dragging()),
                drag_started: pressed,
                dragging: down,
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
                    self.drag_start = None;
                    if in_view && self.hit(cursor) {
                        outcome = GizmoOutcome::Hovered;
                    }
                }
            }
        }
        self.paint(ui, view);
        outcome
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
        let eye = view.camera.eye_world();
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
