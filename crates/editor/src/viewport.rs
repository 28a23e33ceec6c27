//! The 3D view widget: camera navigation and the paint callback.
//!
//! Mouse: left-drag (when the active tool lets it) and middle-drag (always) orbit at 0.4°
//! per point, as Blender does, right-drag, Shift+middle-drag or Shift+left-drag pans, the
//! wheel zooms toward the
//! cursor, double-click sets the orbit pivot on the surface. The view keys (framing,
//! standard views) are the editor's shortcuts (`tools.rs`): framing fits the gizmo too.

use std::sync::Arc;
use std::sync::atomic::AtomicU64;

use cactus_render::camera::{ndc_from_viewport_px, viewport_px_from_ndc};
use cactus_render::{FrameSettings, OrbitCamera, Ray};
use glam::{Vec2, Vec3};

use crate::document::Document;
use crate::gpu::{MeshFrame, ViewportFrame};

/// Radians of orbit per point of mouse drag: 0.4°, Blender's turntable rate.
pub const ORBIT_SPEED: f32 = 0.4 * std::f32::consts::PI / 180.0;
/// Space kept free around the framed mesh and gizmo, points.
pub const FRAME_MARGIN: f32 = 16.0;
/// Zoom factor exponent per point of wheel scroll.
const ZOOM_SPEED: f32 = 0.0015;

/// The view: camera, display settings and where the view is on screen.
pub struct ViewState {
    /// The orbit camera.
    pub camera: OrbitCamera,
    /// Display settings (wireframe, grid, ground).
    pub settings: FrameSettings,
    /// The view's rectangle in egui points (CSS pixels on the web), last frame.
    pub rect: egui::Rect,
    /// Physical pixels per egui point, last frame.
    pub pixels_per_point: f32,
    /// Frames rendered by the GPU so far.
    pub gpu_frames: Arc<AtomicU64>,
    /// The view has been laid out at least once (`rect` is real).
    pub shown: bool,
    /// Frame the mesh and gizmo again once the view is laid out (a load before the
    /// first frame).
    pub frame_pending: bool,
}

impl Default for ViewState {
    fn default() -> Self {
        Self {
            camera: OrbitCamera::default(),
            settings: FrameSettings {
                grid: true,
                ..Default::default()
            },
            rect: egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1.0, 1.0)),
            pixels_per_point: 1.0,
            gpu_frames: Arc::new(AtomicU64::new(0)),
            shown: false,
            frame_pending: false,
        }
    }
}

/// What the caller's tool needs to know about this frame's pointer interaction.
pub struct ViewInput {
    /// The egui response of the view (click, drag, hover).
    pub response: egui::Response,
}

impl ViewState {
    /// Width / height of the view.
    pub fn aspect(&self) -> f32 {
        self.rect.width().max(1.0) / self.rect.height().max(1.0)
    }

    /// NDC (y up) of a screen position in egui points.
    pub fn ndc_from_screen(&self, pos: egui::Pos2) -> Vec2 {
        let local = pos - self.rect.min;
        ndc_from_viewport_px(
            Vec2::new(local.x, local.y),
            Vec2::new(self.rect.width(), self.rect.height()),
        )
    }

    /// Screen position (egui points) of a world point, or `None` behind the eye or
    /// outside the depth range.
    pub fn screen_from_world(&self, point_world: Vec3) -> Option<egui::Pos2> {
        let ndc = self.camera.ndc_from_world(point_world, self.aspect())?;
        if !(0.0..=1.0).contains(&ndc.z) {
            return None;
        }
        let local = viewport_px_from_ndc(
            ndc.truncate(),
            Vec2::new(self.rect.width(), self.rect.height()),
        );
        Some(self.rect.min + egui::vec2(local.x, local.y))
    }

    /// The world-space ray through a screen position (egui points).
    pub fn ray_at(&self, pos: egui::Pos2) -> Ray {
        self.camera
            .ray_from_ndc(self.ndc_from_screen(pos), self.aspect())
    }

    /// Frames the current shape of `doc` and the gizmo (`(centre, radius in points)`)
    /// with [`FRAME_MARGIN`] to spare, keeping the view direction, and puts the ground
    /// under the mesh. Before the view is laid out, frames again on its first frame.
    pub fn frame_document(&mut self, doc: &Document, gizmo: Option<(Vec3, f32)>) {
        if let Some((lo, hi)) = doc.cur_bounds() {
            let size = Vec2::new(self.rect.width(), self.rect.height());
            let before = self.camera.clone();
            let discs: Vec<(Vec3, f32)> = gizmo.into_iter().collect();
            self.camera
                .frame_bounds_in_view(lo, hi, &discs, size, FRAME_MARGIN);
            if !camera_is_finite(&self.camera) && !discs.is_empty() {
                // A gizmo too far off for f32 (a scene's handle at 1e20): the mesh alone.
                self.camera = before.clone();
                self.camera
                    .frame_bounds_in_view(lo, hi, &[], size, FRAME_MARGIN);
            }
            if !camera_is_finite(&self.camera) {
                self.camera = before;
            }
            self.settings.ground_height = lo.dot(self.camera.up.up_world());
            self.settings.grid_spacing = grid_spacing_for(hi - lo);
        }
        self.frame_pending = !self.shown;
    }

    /// Centres the view on the gizmo at `centre` (radius `radius` points) and zooms out
    /// if needed so that `points` (the handle's vertices) and the gizmo fit with
    /// [`FRAME_MARGIN`] to spare; the view direction stays.
    pub fn frame_handle(&mut self, centre: Vec3, radius: f32, points: &[Vec3]) {
        if !centre.is_finite() {
            return;
        }
        let before = self.camera.clone();
        self.camera.pivot_world = centre;
        let fit = self.camera.fit_distance(
            points,
            &[(centre, radius)],
            Vec2::new(self.rect.width(), self.rect.height()),
            FRAME_MARGIN,
        );
        self.camera.distance = self.camera.distance.max(fit);
        // A handle too far off for f32 keeps the view as it was.
        if !camera_is_finite(&self.camera) {
            self.camera = before;
        }
    }

    /// Handles navigation input and paints the view into `rect`.
    ///
    /// `primary_orbits`: whether a plain left-drag orbits this frame (the selection tools
    /// turn it off while painting on the mesh).
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        rect: egui::Rect,
        doc: Option<&mut Document>,
        primary_orbits: bool,
    ) -> ViewInput {
        self.rect = rect;
        self.shown = true;
        self.pixels_per_point = ui.ctx().pixels_per_point();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let shift = ui.input(|i| i.modifiers.shift);
        let delta = response.drag_delta();
        let middle = response.dragged_by(egui::PointerButton::Middle);
        let pan_drag = response.dragged_by(egui::PointerButton::Secondary)
            || (middle && shift)
            || (response.dragged_by(egui::PointerButton::Primary) && shift);
        // The middle button orbits in every mode (as in Blender), so that a paint mode,
        // whose left button always paints, can still orbit.
        let orbit_drag =
            middle || (primary_orbits && response.dragged_by(egui::PointerButton::Primary));
        if pan_drag {
            let delta_ndc = Vec2::new(
                delta.x / rect.width().max(1.0) * 2.0,
                -delta.y / rect.height().max(1.0) * 2.0,
            );
            self.camera.pan(delta_ndc, self.aspect());
        } else if orbit_drag {
            self.camera
                .orbit(-delta.x * ORBIT_SPEED, delta.y * ORBIT_SPEED);
        }

        if response.hovered() {
            let (scroll, ctrl) = ui.input(|i| (i.smooth_scroll_delta.y, i.modifiers.ctrl));
            if scroll != 0.0
                && !ctrl
                && let Some(pos) = response.hover_pos()
            {
                let factor = (-scroll * ZOOM_SPEED).exp();
                let ndc = self.ndc_from_screen(pos);
                self.camera.zoom_toward(factor, ndc, self.aspect());
            }
        }

        let mut doc = doc;
        if response.double_clicked()
            && let (Some(pos), Some(d)) = (response.interact_pointer_pos(), doc.as_deref_mut())
        {
            let ray = self.ray_at(pos);
            if let Some(hit) = d.raycast(&ray) {
                self.camera.set_pivot_keep_eye(Vec3::from_array(hit.point));
            }
        }

        let size_px = [
            (rect.width() * self.pixels_per_point).round().max(1.0) as u32,
            (rect.height() * self.pixels_per_point).round().max(1.0) as u32,
        ];
        let mesh = doc.as_deref().map(|d| MeshFrame {
            mesh_id: d.mesh_id(),
            positions: Arc::clone(d.cur_pos_f32()),
            positions_version: d.positions_version(),
            triangles: Arc::clone(&d.triangles),
            colors: Arc::clone(d.colors()),
            colors_version: d.colors_version(),
        });
        let frame = ViewportFrame {
            camera: self.camera.clone(),
            settings: self.settings,
            size_px,
            mesh,
            gpu_frames: Arc::clone(&self.gpu_frames),
        };
        ui.painter()
            .add(egui_wgpu::Callback::new_paint_callback(rect, frame));
        ViewInput { response }
    }
}

/// A grid spacing that gives roughly ten to a hundred lines across the mesh: a power of
/// ten of the extent's order.
fn grid_spacing_for(extent: Vec3) -> f32 {
    let size = extent.max_element().max(1e-6);
    10f32.powf((size / 5.0).log10().floor())
}

/// Whether the camera and its view are finite (framing something too far off for f32
/// gives an infinite distance).
fn camera_is_finite(c: &OrbitCamera) -> bool {
    c.pivot_world.is_finite()
        && c.distance.is_finite()
        && c.yaw.is_finite()
        && c.pitch.is_finite()
        && c.scene_radius.is_finite()
        && c.view_from_world().is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_spacing_scales_with_mesh_size() {
        assert!((grid_spacing_for(Vec3::splat(1.0)) - 0.1).abs() < 1e-6);
        assert!((grid_spacing_for(Vec3::new(150.0, 30.0, 30.0)) - 10.0).abs() < 1e-4);
    }

    #[test]
    fn screen_projection_round_trips_through_rays() {
        let mut view = ViewState {
            rect: egui::Rect::from_min_size(egui::pos2(100.0, 50.0), egui::vec2(640.0, 480.0)),
            ..Default::default()
        };
        view.camera.frame_bounds_in_view(
            Vec3::splat(-1.0),
            Vec3::splat(1.0),
            &[],
            Vec2::new(640.0, 480.0),
            FRAME_MARGIN,
        );
        let p = Vec3::new(0.3, 0.2, -0.4);
        let screen = view.screen_from_world(p).unwrap();
        assert!(view.rect.contains(screen));
        let ray = view.ray_at(screen);
        let t = (p - ray.origin).dot(ray.dir);
        assert!((ray.at(t) - p).length() < 1e-3);
    }
}
