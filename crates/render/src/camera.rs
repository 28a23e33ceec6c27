//! The orbit camera: every camera transform in one place.
//!
//! Spaces:
//! - *world*: the mesh's model space (y up by convention of the demo models).
//! - *view*: camera at the origin looking down −z, +y up, right-handed.
//! - *clip*: wgpu clip space; after the perspective divide, *NDC* with x, y ∈ [−1, 1]
//!   (y up) and depth z ∈ [0, 1].
//! - *viewport pixels*: x right, y down, origin at the viewport's top-left corner.

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

/// A ray in world space. `dir` is unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point, world space.
    pub origin: Vec3,
    /// Unit direction, world space.
    pub dir: Vec3,
}

impl Ray {
    /// The point at parameter `t` (world units along `dir`).
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// Which world axis points up: the axis the camera orbits about, and the ground grid's
/// normal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum UpAxis {
    /// +y up (OBJ, most graphics tools).
    #[default]
    Y,
    /// +z up (scanners, CAD, Blender): the *front* view looks along +y.
    Z,
}

impl UpAxis {
    /// Maps the camera's y-up frame (in which yaw and pitch are defined) to world space:
    /// the identity for [`UpAxis::Y`], a quarter turn about +x for [`UpAxis::Z`]
    /// (frame +y → world +z, frame +z → world −y).
    pub fn world_from_frame(self) -> Mat3 {
        match self {
            UpAxis::Y => Mat3::IDENTITY,
            UpAxis::Z => Mat3::from_cols(Vec3::X, Vec3::Z, -Vec3::Y),
        }
    }

    /// The up direction, world space.
    pub fn up_world(self) -> Vec3 {
        self.world_from_frame() * Vec3::Y
    }
}

/// How the view projects.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Projection {
    /// Perspective with the vertical field of view `fov_y`.
    #[default]
    Perspective,
    /// Orthographic: parallel rays, the view's height at the pivot kept from the
    /// perspective view at the same distance (`2 · distance · tan(fov_y / 2)`).
    Orthographic,
}

/// A camera orbiting a pivot point, with yaw about the up axis and pitch above the horizon.
///
/// With y up, yaw 0 and pitch 0 look along −z (the *front* view, eye on +z); pitch +90°
/// looks straight down (*top*, screen up = −z), −90° straight up (*bottom*, screen up =
/// +z). With z up ([`UpAxis::Z`]) the same angles act in a frame turned a quarter about
/// +x: the front view looks along +y, the top view down along −z.
#[derive(Clone, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The point the camera orbits and looks at, world space.
    pub pivot_world: Vec3,
    /// Distance from the eye to the pivot, world units (> 0).
    pub distance: f32,
    /// Rotation about world +y, radians.
    pub yaw: f32,
    /// Elevation above the horizontal plane, radians, kept within ±90°.
    pub pitch: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Radius of the scene's bounding sphere, world units: sets near and far planes.
    pub scene_radius: f32,
    /// The world's up axis.
    pub up: UpAxis,
    /// Perspective or orthographic.
    pub projection: Projection,
}

const MAX_PITCH: f32 = std::f32::consts::FRAC_PI_2;

/// Yaw of the canonical three-quarter view a new mesh opens in, radians (35°: from the
/// front right).
pub const CANONICAL_YAW: f32 = 35.0 * std::f32::consts::PI / 180.0;
/// Pitch of the canonical three-quarter view, radians (20° above the horizon).
pub const CANONICAL_PITCH: f32 = 20.0 * std::f32::consts::PI / 180.0;

/// The standard views: the eye on one side of the pivot, looking along a world axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StandardView {
    /// Eye on +z, looking along −z.
    Front,
    /// Eye on −z, looking along +z.
    Back,
    /// Eye on −x, looking along +x.
    Left,
    /// Eye on +x, looking along −x.
    Right,
    /// Eye on +y, looking down along −y (screen up = −z).
    Top,
    /// Eye on −y, looking up along +y (screen up = +z).
    Bottom,
}

impl StandardView {
    /// All six, in menu order.
    pub const ALL: [StandardView; 6] = [
        StandardView::Front,
        StandardView::Back,
        StandardView::Left,
        StandardView::Right,
        StandardView::Top,
        StandardView::Bottom,
    ];

    /// Yaw and pitch, radians.
    pub fn yaw_pitch(self) -> (f32, f32) {
        use std::f32::consts::{FRAC_PI_2, PI};
        match self {
            StandardView::Front => (0.0, 0.0),
            StandardView::Back => (PI, 0.0),
            StandardView::Left => (PI + FRAC_PI_2, 0.0),
            StandardView::Right => (FRAC_PI_2, 0.0),
            StandardView::Top => (0.0, FRAC_PI_2),
            StandardView::Bottom => (0.0, -FRAC_PI_2),
        }
    }

    /// The direction the camera looks along, world space.
    pub fn forward_world(self) -> Vec3 {
        match self {
            StandardView::Front => -Vec3::Z,
            StandardView::Back => Vec3::Z,
            StandardView::Left => Vec3::X,
            StandardView::Right => -Vec3::X,
            StandardView::Top => -Vec3::Y,
            StandardView::Bottom => Vec3::Y,
        }
    }

    /// The view's name in menus.
    pub fn label(self) -> &'static str {
        match self {
            StandardView::Front => "Front",
            StandardView::Back => "Back",
            StandardView::Left => "Left",
            StandardView::Right => "Right",
            StandardView::Top => "Top",
            StandardView::Bottom => "Bottom",
        }
    }
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            pivot_world: Vec3::ZERO,
            distance: 3.0,
            yaw: CANONICAL_YAW,
            pitch: CANONICAL_PITCH,
            fov_y: 45f32.to_radians(),
            scene_radius: 1.0,
            up: UpAxis::Y,
            projection: Projection::Perspective,
        }
    }
}

impl OrbitCamera {
    /// Unit vector from the pivot towards the eye, world space.
    pub fn back_world(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.up.world_from_frame() * Vec3::new(cp * sy, sp, cp * cy)
    }

    /// Where the view sees `point_world` from, world space: the eye (perspective), or the
    /// point of the eye's plane straight back from it (orthographic, parallel rays). For
    /// occlusion tests along the line of sight.
    pub fn eye_for(&self, point_world: Vec3) -> Vec3 {
        match self.projection {
            Projection::Perspective => self.eye_world(),
            Projection::Orthographic => {
                let back = self.back_world();
                point_world + back * (self.eye_world() - point_world).dot(back)
            }
        }
    }

    /// The direction a standard view looks along, world space, for this camera's up axis.
    pub fn view_forward_world(&self, view: StandardView) -> Vec3 {
        self.up.world_from_frame() * view.forward_world()
    }

    /// The eye position, world space.
    pub fn eye_world(&self) -> Vec3 {
        self.pivot_world + self.back_world() * self.distance
    }

    /// The camera's rigid pose: maps view-space points to world space.
    ///
    /// Columns: right, up and back (= −forward) axes, and the eye position. The right axis
    /// is horizontal and depends on the yaw only, so that the straight-down and
    /// straight-up views (pitch ±90°) are well defined.
    pub fn world_from_view(&self) -> Mat4 {
        let back = self.back_world();
        let (sy, cy) = self.yaw.sin_cos();
        let right = self.up.world_from_frame() * Vec3::new(cy, 0.0, -sy);
        let up = back.cross(right);
        Mat4::from_cols(
            right.extend(0.0),
            up.extend(0.0),
            back.extend(0.0),
            self.eye_world().extend(1.0),
        )
    }

    /// Maps world-space points to view space (inverse of [`Self::world_from_view`]).
    pub fn view_from_world(&self) -> Mat4 {
        self.world_from_view().inverse()
    }

    /// Near and far plane distances, view-space units, from the distance and scene radius.
    pub fn near_far(&self) -> (f32, f32) {
        let r = self.scene_radius.max(1e-6);
        let far = self.distance + r * 50.0;
        let near = (self.distance - r * 2.0)
            .max(self.distance * 1e-3)
            .max(far * 1e-5);
        (near, far)
    }

    /// Right-handed projection (perspective or orthographic, [`Self::projection`]) with
    /// depth in [0, 1], for `aspect` = width/height.
    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        let (near, far) = self.near_far();
        let f = 1.0 / (0.5 * self.fov_y).tan();
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        if self.projection == Projection::Orthographic {
            // Half the view's height at the pivot, as the perspective view shows it.
            let half_h = self.distance / f;
            return Mat4::from_cols(
                Vec4::new(1.0 / (half_h * aspect), 0.0, 0.0, 0.0),
                Vec4::new(0.0, 1.0 / half_h, 0.0, 0.0),
                Vec4::new(0.0, 0.0, 1.0 / (near - far), 0.0),
                Vec4::new(0.0, 0.0, near / (near - far), 1.0),
            );
        }
        Mat4::from_cols(
            Vec4::new(f / aspect, 0.0, 0.0, 0.0),
            Vec4::new(0.0, f, 0.0, 0.0),
            Vec4::new(0.0, 0.0, far / (near - far), -1.0),
            Vec4::new(0.0, 0.0, near * far / (near - far), 0.0),
        )
    }

    /// World space to clip space.
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        self.clip_from_view(aspect) * self.view_from_world()
    }

    /// Projects a world point to NDC (x, y in [−1, 1], z depth in [0, 1]).
    /// `None` when the point is behind the eye.
    pub fn ndc_from_world(&self, point_world: Vec3, aspect: f32) -> Option<Vec3> {
        let clip = self.clip_from_world(aspect) * point_world.extend(1.0);
        (clip.w > 1e-12).then(|| clip.truncate() / clip.w)
    }

    /// The ray through NDC point `ndc` (x, y in [−1, 1], y up), world space: from the
    /// eye (perspective), or from the eye plane along the view direction (orthographic).
    pub fn ray_from_ndc(&self, ndc: Vec2, aspect: f32) -> Ray {
        let half_h = (0.5 * self.fov_y).tan();
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        let world_from_view = self.world_from_view();
        if self.projection == Projection::Orthographic {
            let s = self.distance * half_h;
            let offset_view = Vec3::new(ndc.x * s * aspect, ndc.y * s, 0.0);
            return Ray {
                origin: self.eye_world() + world_from_view.transform_vector3(offset_view),
                dir: -self.back_world(),
            };
        }
        let dir_view = Vec3::new(ndc.x * half_h * aspect, ndc.y * half_h, -1.0).normalize();
        Ray {
            origin: self.eye_world(),
            dir: world_from_view.transform_vector3(dir_view).normalize(),
        }
    }

    /// Rotates about the pivot by `d_yaw` and `d_pitch` radians.
    pub fn orbit(&mut self, d_yaw: f32, d_pitch: f32) {
        self.yaw = (self.yaw + d_yaw).rem_euclid(std::f32::consts::TAU);
        self.pitch = (self.pitch + d_pitch).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// World units per NDC unit (vertically) in the plane through the pivot.
    fn world_per_ndc_at_pivot(&self) -> f32 {
        self.distance * (0.5 * self.fov_y).tan()
    }

    /// Moves the pivot (and the eye with it) in the view plane so that the point under
    /// the cursor follows a cursor move of `delta_ndc` (NDC units, y up).
    pub fn pan(&mut self, delta_ndc: Vec2, aspect: f32) {
        let s = self.world_per_ndc_at_pivot();
        let world_from_view = self.world_from_view();
        let right = world_from_view.x_axis.truncate();
        let up = world_from_view.y_axis.truncate();
        self.pivot_world -= right * (delta_ndc.x * s * aspect) + up * (delta_ndc.y * s);
    }

    /// Scales the distance by `factor` (< 1 zooms in), keeping the point under the cursor
    /// at NDC `cursor_ndc` (on the plane through the pivot) fixed on screen.
    pub fn zoom_toward(&mut self, factor: f32, cursor_ndc: Vec2, aspect: f32) {
        if !factor.is_finite() || factor <= 0.0 {
            return;
        }
        let r = self.scene_radius.max(1e-6);
        let new_distance = (self.distance * factor).clamp(r * 1e-3, r * 1e3);
        let factor = new_distance / self.distance;
        let s = self.world_per_ndc_at_pivot();
        let world_from_view = self.world_from_view();
        let right = world_from_view.x_axis.truncate();
        let up = world_from_view.y_axis.truncate();
        let under_cursor =
            self.pivot_world + right * (cursor_ndc.x * s * aspect) + up * (cursor_ndc.y * s);
        self.pivot_world += (under_cursor - self.pivot_world) * (1.0 - factor);
        self.distance = new_distance;
    }

    /// Sets a new pivot without moving the eye (the view direction changes to look at it).
    pub fn set_pivot_keep_eye(&mut self, pivot_world: Vec3) {
        let eye = self.eye_world();
        let back = eye - pivot_world;
        let dist = back.length();
        if !(dist.is_finite() && dist > 1e-9) {
            return;
        }
        // In the camera's y-up frame.
        let b = self.up.world_from_frame().transpose() * (back / dist);
        self.pivot_world = pivot_world;
        self.distance = dist;
        self.pitch = b.y.clamp(-1.0, 1.0).asin().clamp(-MAX_PITCH, MAX_PITCH);
        // Straight above or below the yaw is undefined: keep it.
        if b.x.hypot(b.z) > 1e-6 {
            self.yaw = b.x.atan2(b.z);
        }
    }

    /// Turns the camera about its pivot to look along a standard view (distance kept).
    pub fn set_standard_view(&mut self, view: StandardView) {
        (self.yaw, self.pitch) = view.yaw_pitch();
    }

    /// Turns the camera about its pivot to the canonical three-quarter view.
    pub fn set_canonical_view(&mut self) {
        self.yaw = CANONICAL_YAW;
        self.pitch = CANONICAL_PITCH;
    }

    /// The smallest distance from the pivot (direction and pivot kept) at which every
    /// point of `points` projects inside a viewport of `viewport_px` (points or pixels)
    /// shrunk by `margin_px` on every side, and every disc `(centre, radius_px)` (a
    /// screen-sized widget such as the gizmo) lies inside it too. A disc too large for
    /// the viewport only needs its centre inside.
    pub fn fit_distance(
        &self,
        points: &[Vec3],
        discs: &[(Vec3, f32)],
        viewport_px: Vec2,
        margin_px: f32,
    ) -> f32 {
        let w = viewport_px.x.max(1.0);
        let h = viewport_px.y.max(1.0);
        let f = 1.0 / (0.5 * self.fov_y).tan();
        let world_from_view = self.world_from_view();
        let right = world_from_view.x_axis.truncate();
        let up = world_from_view.y_axis.truncate();
        let back = world_from_view.z_axis.truncate();
        let margin = margin_px.clamp(0.0, 0.25 * w.min(h));
        let half = Vec2::new(0.5 * w - margin, 0.5 * h - margin);
        // View-plane offsets from the pivot and height towards the eye.
        let items: Vec<(Vec2, f32, f32)> = points
            .iter()
            .map(|&p| (p, 0.0))
            .chain(discs.iter().copied())
            .filter(|(p, _)| p.is_finite())
            .map(|(p, r)| {
                let d = p - self.pivot_world;
                let r = if r < 0.9 * half.min_element() { r } else { 0.0 };
                (Vec2::new(d.dot(right), d.dot(up)), d.dot(back), r.max(0.0))
            })
            .collect();
        // Pixels from the viewport centre at distance `dist` (projection: y pixels per
        // unit of tan = h/2 · f).
        let fits = |dist: f32| {
            items.iter().all(|&(xy, z, r)| {
                let depth = dist - z;
                if depth <= 0.0 {
                    return false;
                }
                // Orthographic: the same scale at every depth, the pivot's.
                let depth = if self.projection == Projection::Orthographic {
                    dist
                } else {
                    depth
                };
                let px = xy * (0.5 * h * f / depth);
                px.x.abs() + r <= half.x && px.y.abs() + r <= half.y
            })
        };
        let scale = self.scene_radius.max(1e-6);
        let nearest = items.iter().map(|&(_, z, _)| z).fold(0.0f32, f32::max);
        let mut lo = nearest + scale * 1e-3;
        if fits(lo) {
            return lo;
        }
        let mut hi = lo.max(scale) * 2.0;
        let mut doublings = 0;
        while !fits(hi) && doublings < 60 {
            lo = hi;
            hi *= 2.0;
            doublings += 1;
        }
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if fits(mid) { hi = mid } else { lo = mid }
        }
        hi
    }

    /// Frames the axis-aligned box `[min, max]` (world space) and screen-sized discs in a
    /// viewport of `viewport_px`: the pivot goes to the centre of the box (grown to hold
    /// the discs' centres), the direction stays, and the distance is the smallest at which
    /// the box's corners and the discs fit with `margin_px` to spare
    /// ([`Self::fit_distance`]). `scene_radius` becomes the box's.
    pub fn frame_bounds_in_view(
        &mut self,
        min: Vec3,
        max: Vec3,
        discs: &[(Vec3, f32)],
        viewport_px: Vec2,
        margin_px: f32,
    ) {
        if !(min.is_finite() && max.is_finite()) {
            return;
        }
        let (mut lo, mut hi) = (min, max);
        for (c, _) in discs.iter().filter(|(c, _)| c.is_finite()) {
            lo = lo.min(*c);
            hi = hi.max(*c);
        }
        self.pivot_world = (lo + hi) * 0.5;
        self.scene_radius = ((hi - lo).length() * 0.5).max(1e-6);
        let corners: Vec<Vec3> = (0..8)
            .map(|i| {
                Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect();
        self.distance = self.fit_distance(&corners, discs, viewport_px, margin_px);
    }

    /// Frames the axis-aligned box `[min, max]` (world space): the pivot goes to its centre
    /// and the distance makes its bounding sphere fit the vertical field of view.
    pub fn frame_bounds(&mut self, min: Vec3, max: Vec3) {
        if !(min.is_finite() && max.is_finite()) {
            return;
        }
        let radius = ((max - min).length() * 0.5).max(1e-6);
        self.pivot_world = (min + max) * 0.5;
        self.scene_radius = radius;
        self.distance = radius / (0.5 * self.fov_y).sin() * 1.05;
    }
}

/// Converts viewport pixels (x right, y down, origin top-left) to NDC (y up).
pub fn ndc_from_viewport_px(px: Vec2, viewport_size_px: Vec2) -> Vec2 {
    Vec2::new(
        px.x / viewport_size_px.x.max(1.0) * 2.0 - 1.0,
        1.0 - px.y / viewport_size_px.y.max(1.0) * 2.0,
    )
}

/// Converts NDC (y up) to viewport pixels (x right, y down, origin top-left).
pub fn viewport_px_from_ndc(ndc: Vec2, viewport_size_px: Vec2) -> Vec2 {
    Vec2::new(
        (ndc.x + 1.0) * 0.5 * viewport_size_px.x,
        (1.0 - ndc.y) * 0.5 * viewport_size_px.y,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn approx(a: Vec3, b: Vec3, tol: f32) -> bool {
        (a - b).length() <= tol
    }

    #[test]
    fn world_from_view_inverts_view_from_world() {
        let cam = OrbitCamera {
            pivot_world: Vec3::new(1.0, 2.0, -3.0),
            distance: 4.0,
            yaw: 1.1,
            pitch: -0.4,
            ..Default::default()
        };
        let p = Vec3::new(0.3, -0.7, 2.0);
        let round = cam
            .world_from_view()
            .transform_point3(cam.view_from_world().transform_point3(p));
        assert!(approx(round, p, 1e-5));
        // The eye maps to the view origin, the pivot to (0, 0, -distance).
        let pivot_view = cam.view_from_world().transform_point3(cam.pivot_world);
        assert!(approx(pivot_view, Vec3::new(0.0, 0.0, -4.0), 1e-5));
    }

    #[test]
    fn pivot_projects_to_screen_centre_and_ray_hits_it() {
        let cam = OrbitCamera::default();
        let ndc = cam.ndc_from_world(cam.pivot_world, 1.5).unwrap();
        assert!(ndc.truncate().length() < 1e-5);
        assert!(ndc.z > 0.0 && ndc.z < 1.0);
        let ray = cam.ray_from_ndc(Vec2::ZERO, 1.5);
        assert!(approx(ray.at(cam.distance), cam.pivot_world, 1e-4));
    }

    #[test]
    fn ray_from_ndc_passes_through_projected_point() {
        let cam = OrbitCamera {
            yaw: 2.0,
            pitch: 0.8,
            ..Default::default()
        };
        let p = Vec3::new(0.4, -0.2, 0.1);
        let ndc = cam.ndc_from_world(p, 0.7).unwrap();
        let ray = cam.ray_from_ndc(ndc.truncate(), 0.7);
        let t = (p - ray.origin).dot(ray.dir);
        assert!(approx(ray.at(t), p, 1e-4));
    }

    #[test]
    fn zoom_keeps_point_under_cursor() {
        let mut cam = OrbitCamera::default();
        let cursor = Vec2::new(0.5, -0.3);
        let aspect = 1.3;
        // The point under the cursor in the pivot plane.
        let before = cam.ray_from_ndc(cursor, aspect);
        let plane_n = cam.back_world();
        let t = (cam.pivot_world - before.origin).dot(plane_n) / before.dir.dot(plane_n);
        let target = before.at(t);
        cam.zoom_toward(0.5, cursor, aspect);
        let ndc = cam.ndc_from_world(target, aspect).unwrap();
        assert!((ndc.truncate() - cursor).length() < 1e-4, "{ndc:?}");
        assert!((cam.distance - 1.5).abs() < 1e-5);
    }

    #[test]
    fn pan_moves_pivot_point_with_cursor() {
        let mut cam = OrbitCamera::default();
        let aspect = 1.0;
        let world_point = cam.pivot_world;
        cam.pan(Vec2::new(0.2, 0.1), aspect);
        let ndc = cam.ndc_from_world(world_point, aspect).unwrap();
        assert!(
            (ndc.truncate() - Vec2::new(0.2, 0.1)).length() < 1e-4,
            "{ndc:?}"
        );
    }

    #[test]
    fn frame_bounds_fits_box() {
        let mut cam = OrbitCamera::default();
        let (lo, hi) = (Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 4.0, 1.0));
        cam.frame_bounds(lo, hi);
        assert!(approx(cam.pivot_world, Vec3::new(0.0, 2.0, 0.0), 1e-6));
        for corner in [lo, hi, Vec3::new(lo.x, hi.y, hi.z)] {
            let ndc = cam.ndc_from_world(corner, 1.0).unwrap();
            assert!(
                ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0,
                "{corner} -> {ndc}"
            );
            assert!(ndc.z > 0.0 && ndc.z < 1.0);
        }
    }

    #[test]
    fn set_pivot_keeps_eye() {
        let mut cam = OrbitCamera::default();
        let eye = cam.eye_world();
        cam.set_pivot_keep_eye(Vec3::new(0.5, 0.2, -0.1));
        assert!(approx(cam.eye_world(), eye, 1e-4));
        let ndc = cam.ndc_from_world(Vec3::new(0.5, 0.2, -0.1), 1.0).unwrap();
        assert!(ndc.truncate().length() < 1e-4);
    }

    #[test]
    fn each_standard_view_looks_along_its_axis() {
        let mut cam = OrbitCamera {
            pivot_world: Vec3::new(0.5, -1.0, 2.0),
            yaw: 1.0,
            pitch: -0.7,
            ..Default::default()
        };
        for view in StandardView::ALL {
            cam.set_standard_view(view);
            let forward = -cam.world_from_view().z_axis.truncate();
            assert!(
                approx(forward, view.forward_world(), 1e-6),
                "{view:?}: {forward}"
            );
            // A proper rotation, even straight up or down.
            let m = cam.world_from_view();
            let (r, u, b) = (
                m.x_axis.truncate(),
                m.y_axis.truncate(),
                m.z_axis.truncate(),
            );
            assert!(approx(r.cross(u), b, 1e-6), "{view:?}");
            assert!((r.length() - 1.0).abs() < 1e-6 && (u.length() - 1.0).abs() < 1e-6);
            // The pivot stays at the screen centre.
            let ndc = cam.ndc_from_world(cam.pivot_world, 1.3).unwrap();
            assert!(ndc.truncate().length() < 1e-5, "{view:?}");
        }
        // Top: screen up is −z (the back of the model), bottom: +z.
        cam.set_standard_view(StandardView::Top);
        assert!(approx(
            cam.world_from_view().y_axis.truncate(),
            -Vec3::Z,
            1e-6
        ));
        cam.set_standard_view(StandardView::Bottom);
        assert!(approx(
            cam.world_from_view().y_axis.truncate(),
            Vec3::Z,
            1e-6
        ));
    }

    #[test]
    fn orbit_reaches_straight_down_and_no_further() {
        let mut cam = OrbitCamera::default();
        cam.orbit(0.3, 10.0);
        assert_eq!(cam.pitch, std::f32::consts::FRAC_PI_2);
        assert!(cam.world_from_view().is_finite());
        cam.orbit(0.0, -20.0);
        assert_eq!(cam.pitch, -std::f32::consts::FRAC_PI_2);
    }

    #[test]
    fn set_pivot_from_straight_above_keeps_the_yaw() {
        let mut cam = OrbitCamera {
            yaw: 0.8,
            ..Default::default()
        };
        cam.set_standard_view(StandardView::Top);
        cam.yaw = 0.8;
        let eye = cam.eye_world();
        cam.set_pivot_keep_eye(cam.pivot_world);
        assert_eq!(cam.yaw, 0.8);
        assert!(approx(cam.eye_world(), eye, 1e-5));
    }

    /// Pixels from the top-left of a `size` viewport.
    fn px(cam: &OrbitCamera, p: Vec3, size: Vec2) -> Vec2 {
        let ndc = cam.ndc_from_world(p, size.x / size.y).unwrap();
        viewport_px_from_ndc(ndc.truncate(), size)
    }

    #[test]
    fn framing_fits_the_box_and_a_screen_sized_disc_with_the_margin() {
        for size in [Vec2::new(800.0, 500.0), Vec2::new(400.0, 900.0)] {
            let mut cam = OrbitCamera::default();
            let (lo, hi) = (Vec3::new(-2.0, -0.2, -0.2), Vec3::new(2.0, 0.2, 0.2));
            // A gizmo of radius 90 px on the end of a long bar.
            let disc = (Vec3::new(2.0, 0.0, 0.0), 90.0);
            let margin = 12.0;
            cam.frame_bounds_in_view(lo, hi, &[disc], size, margin);
            let inside = |p: Vec2, r: f32| {
                p.x >= margin + r - 0.5
                    && p.y >= margin + r - 0.5
                    && p.x <= size.x - margin - r + 0.5
                    && p.y <= size.y - margin - r + 0.5
            };
            for i in 0..8 {
                let c = Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                assert!(inside(px(&cam, c, size), 0.0), "{size}: corner {c}");
            }
            let g = px(&cam, disc.0, size);
            assert!(inside(g, disc.1), "{size}: gizmo at {g}");
            // And it is tight: a little closer and something is out.
            let mut closer = cam.clone();
            closer.distance *= 0.97;
            let out = (0..8).any(|i| {
                let c = Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                !inside(px(&closer, c, size), 0.0)
            }) || !inside(px(&closer, disc.0, size), disc.1);
            assert!(out, "{size}: the fit is tight");
        }
    }

    #[test]
    fn pixel_ndc_round_trip() {
        let size = Vec2::new(640.0, 480.0);
        let px = Vec2::new(100.0, 300.0);
        let back = viewport_px_from_ndc(ndc_from_viewport_px(px, size), size);
        assert!((back - px).length() < 1e-4);
        assert_eq!(ndc_from_viewport_px(Vec2::ZERO, size), Vec2::new(-1.0, 1.0));
    }

    fn every_camera() -> Vec<OrbitCamera> {
        let mut out = Vec::new();
        for up in [UpAxis::Y, UpAxis::Z] {
            for projection in [Projection::Perspective, Projection::Orthographic] {
                out.push(OrbitCamera {
                    pivot_world: Vec3::new(0.3, -0.4, 0.2),
                    distance: 3.5,
                    yaw: 2.0,
                    pitch: 0.5,
                    up,
                    projection,
                    ..Default::default()
                });
            }
        }
        out
    }

    #[test]
    fn rays_pass_through_projected_points_in_every_up_axis_and_projection() {
        for cam in every_camera() {
            for p in [
                Vec3::new(0.4, -0.2, 0.1),
                Vec3::new(-0.9, 0.5, 0.6),
                cam.pivot_world,
            ] {
                let ndc = cam.ndc_from_world(p, 0.7).expect("in front");
                assert!(ndc.z > 0.0 && ndc.z < 1.0, "{cam:?}: depth {ndc}");
                let ray = cam.ray_from_ndc(ndc.truncate(), 0.7);
                let t = (p - ray.origin).dot(ray.dir);
                assert!(
                    approx(ray.at(t), p, 1e-4),
                    "{:?} {:?}: {p}",
                    cam.up,
                    cam.projection
                );
                if cam.projection == Projection::Orthographic {
                    assert!(approx(ray.dir, -cam.back_world(), 1e-6), "parallel rays");
                }
            }
            // The camera frame is a rotation: orthonormal and right-handed.
            let m = cam.world_from_view();
            let (r, u, b) = (
                m.x_axis.truncate(),
                m.y_axis.truncate(),
                m.z_axis.truncate(),
            );
            assert!((r.cross(u) - b).length() < 1e-5 && (r.length() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn z_up_turns_the_standard_views_and_the_horizon() {
        let mut cam = OrbitCamera {
            up: UpAxis::Z,
            ..Default::default()
        };
        assert_eq!(cam.up.up_world(), Vec3::Z);
        for view in StandardView::ALL {
            cam.set_standard_view(view);
            let forward = -cam.back_world();
            assert!(
                approx(forward, cam.view_forward_world(view), 1e-6),
                "{view:?}"
            );
        }
        cam.set_standard_view(StandardView::Front);
        assert!(
            approx(-cam.back_world(), Vec3::Y, 1e-6),
            "front looks along +y"
        );
        assert!(
            approx(cam.world_from_view().y_axis.truncate(), Vec3::Z, 1e-6),
            "screen up = +z"
        );
        cam.set_standard_view(StandardView::Top);
        assert!(
            approx(-cam.back_world(), -Vec3::Z, 1e-6),
            "top looks down −z"
        );
        // Orbiting in yaw keeps the eye's height above the ground plane (z).
        cam.set_canonical_view();
        let height = cam.eye_world().z;
        cam.orbit(1.0, 0.0);
        assert!((cam.eye_world().z - height).abs() < 1e-5);
        // A new pivot keeps the eye in the z-up frame too.
        let eye = cam.eye_world();
        cam.set_pivot_keep_eye(Vec3::new(0.5, 0.2, -0.3));
        assert!(approx(cam.eye_world(), eye, 1e-4));
    }

    #[test]
    fn orthographic_shows_the_pivot_plane_at_the_perspective_size() {
        let persp = OrbitCamera::default();
        let ortho = OrbitCamera {
            projection: Projection::Orthographic,
            ..persp.clone()
        };
        let up = persp.world_from_view().y_axis.truncate();
        let p = persp.pivot_world + up * 0.7;
        let a = persp.ndc_from_world(p, 1.2).expect("in view");
        let b = ortho.ndc_from_world(p, 1.2).expect("in view");
        assert!((a.y - b.y).abs() < 1e-5, "{a} vs {b}");
        // And it does not shrink with depth: a point behind the pivot projects the same.
        let behind = p - persp.back_world() * 0.5;
        let c = ortho.ndc_from_world(behind, 1.2).expect("in view");
        assert!((c.y - b.y).abs() < 1e-5);
        // Framing fits the same box in both.
        let size = Vec2::new(800.0, 500.0);
        let mut cam = ortho.clone();
        cam.frame_bounds_in_view(Vec3::splat(-1.0), Vec3::splat(1.0), &[], size, 10.0);
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            let q = px(&cam, c, size);
            assert!(
                q.x >= 9.5 && q.y >= 9.5 && q.x <= 790.5 && q.y <= 490.5,
                "{c}: {q}"
            );
        }
    }
}
