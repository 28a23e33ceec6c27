//! Watertight ray–triangle intersection (Woop, Benthin & Wald 2013).
//!
//! Möller–Trumbore can let a ray slip between two triangles through their
//! shared edge when rounding makes both reject it, which happens in practice
//! for rays from an eye on a symmetry axis aimed at mesh vertices. The
//! watertight test shears the triangle into the ray's frame so that both
//! triangles evaluate the shared edge with identical arithmetic: a ray through
//! the interior of a closed mesh always hits at least one of them.

/// A ray–triangle intersection: ray parameter and barycentric coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter: the hit is at `origin + t * dir`.
    pub t: f32,
    /// Weight of the triangle's second vertex `b`, in `[0, 1]`.
    pub u: f32,
    /// Weight of the triangle's third vertex `c`, in `[0, 1]`; the first vertex
    /// `a` has `1 - u - v`.
    pub v: f32,
}

/// A ray prepared for many triangle tests: the shear that maps `dir` onto
/// the +z axis of a permuted frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PreparedRay {
    origin: [f32; 3],
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

impl PreparedRay {
    /// Prepares the ray `origin + t * dir`; `None` for a zero or non-finite `dir`.
    #[inline]
    pub(crate) fn new(origin: [f32; 3], dir: [f32; 3]) -> Option<Self> {
        if !dir.iter().all(|x| x.is_finite()) || dir == [0.0; 3] {
            return None;
        }
        let ad = dir.map(f32::abs);
        let kz = if ad[0] >= ad[1] && ad[0] >= ad[2] {
            0
        } else if ad[1] >= ad[2] {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Some(Self {
            origin,
            kx,
            ky,
            kz,
            sx: dir[kx] / dir[kz],
            sy: dir[ky] / dir[kz],
            sz: 1.0 / dir[kz],
        })
    }

    /// Intersects triangle `(a, b, c)`; both faces count. `None` when the ray
    /// misses, the hit is outside `t_min < t < t_max`, or the triangle is
    /// degenerate as seen along the ray (zero projected area, non-finite).
    #[inline]
    pub(crate) fn intersect(
        &self,
        a: [f32; 3],
        b: [f32; 3],
        c: [f32; 3],
        t_min: f32,
        t_max: f32,
    ) -> Option<TriangleHit> {
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let o = self.origin;
        let rel = |p: [f32; 3]| [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
        let (pa, pb, pc) = (rel(a), rel(b), rel(c));
        let ax = pa[kx] - self.sx * pa[kz];
        let ay = pa[ky] - self.sy * pa[kz];
        let bx = pb[kx] - self.sx * pb[kz];
        let by = pb[ky] - self.sy * pb[kz];
        let cx = pc[kx] - self.sx * pc[kz];
        let cy = pc[ky] - self.sy * pc[kz];
        // Scaled barycentrics: edge functions of the edges opposite a, b, c.
        let mut eu = cx * by - cy * bx;
        let mut ev = ax * cy - ay * cx;
        let mut ew = bx * ay - by * ax;
        if eu == 0.0 || ev == 0.0 || ew == 0.0 {
            // Exactly on an edge in f32: decide in f64 so neighbours agree.
            let (ax, ay, bx, by, cx, cy) = (
                f64::from(ax),
                f64::from(ay),
                f64::from(bx),
                f64::from(by),
                f64::from(cx),
                f64::from(cy),
            );
            eu = (cx * by - cy * bx) as f32;
            ev = (ax * cy - ay * cx) as f32;
            ew = (bx * ay - by * ax) as f32;
        }
        let has_neg = eu < 0.0 || ev < 0.0 || ew < 0.0;
        let has_pos = eu > 0.0 || ev > 0.0 || ew > 0.0;
        if has_neg && has_pos {
            return None;
        }
        let det = eu + ev + ew;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let az = self.sz * pa[kz];
        let bz = self.sz * pb[kz];
        let cz = self.sz * pc[kz];
        let t = (eu * az + ev * bz + ew * cz) / det;
        if !(t > t_min && t < t_max) {
            return None;
        }
        Some(TriangleHit {
            t,
            u: ev / det,
            v: ew / det,
        })
    }
}

/// Intersects the ray `origin + t * dir` with triangle `(a, b, c)` (all in the
/// same model/world space), watertight, both faces counted.
///
/// Returns the hit when `t_min < t < t_max` and the point lies in the closed
/// triangle. Triangles that are degenerate as seen along the ray (zero area,
/// repeated or non-finite vertices, or the ray lying in their plane) return
/// `None`; so does a zero or non-finite `dir`. For many triangles against one
/// ray, [`crate::Bvh::raycast`] prepares the ray once.
#[inline]
pub fn intersect_triangle(
    origin: [f32; 3],
    dir: [f32; 3],
    a: [f32; 3],
    b: [f32; 3],
    c: [f32; 3],
    t_min: f32,
    t_max: f32,
) -> Option<TriangleHit> {
    PreparedRay::new(origin, dir)?.intersect(a, b, c, t_min, t_max)
}
