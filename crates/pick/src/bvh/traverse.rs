//! Ray queries: first hit and any hit.

use super::Bvh;
use crate::PickError;
use crate::hit::Hit;
use crate::ray::Ray;
use crate::triangle::{PreparedRay, TriangleHit};

impl Bvh {
    /// The first surface point hit by `ray`, using the current `positions`
    /// (`[n_vertices]`, model/world space; the ones last passed to
    /// [`Bvh::build`] or [`Bvh::refit`]: bounds must contain the triangles).
    ///
    /// Both faces count; degenerate triangles are never hit; hits need `t > 0`.
    /// `Ok(None)` when the ray misses (or its direction is zero/non-finite).
    ///
    /// # Errors
    /// [`PickError::PositionCountMismatch`] when `positions` has another
    /// vertex count than the tree was built for.
    pub fn raycast(&self, positions: &[[f32; 3]], ray: &Ray) -> Result<Option<Hit>, PickError> {
        self.raycast_within(positions, ray, f32::INFINITY)
    }

    /// Like [`Bvh::raycast`], but only hits with `0 < t < t_max` count.
    ///
    /// # Errors
    /// As [`Bvh::raycast`].
    pub fn raycast_within(
        &self,
        positions: &[[f32; 3]],
        ray: &Ray,
        t_max: f32,
    ) -> Result<Option<Hit>, PickError> {
        self.check_positions(positions)?;
        Ok(self
            .traverse(positions, ray, t_max, false)
            .map(|(slot, h)| self.make_hit(positions, slot, h)))
    }

    /// True when some triangle is hit with `0 < t < t_max` (an occlusion
    /// query: stops at the first hit found, not the nearest).
    ///
    /// # Errors
    /// As [`Bvh::raycast`].
    pub fn any_hit(
        &self,
        positions: &[[f32; 3]],
        ray: &Ray,
        t_max: f32,
    ) -> Result<bool, PickError> {
        self.check_positions(positions)?;
        Ok(self.traverse(positions, ray, t_max, true).is_some())
    }

    /// Stack traversal, nearer child first. Returns the slot and hit of the
    /// nearest triangle (or, with `any`, the first one found).
    fn traverse(
        &self,
        positions: &[[f32; 3]],
        ray: &Ray,
        t_max: f32,
        any: bool,
    ) -> Option<(usize, TriangleHit)> {
        let o = ray.origin;
        let d = ray.dir;
        let finite = o.iter().chain(d.iter()).all(|x| x.is_finite());
        if !finite || d == [0.0; 3] || t_max.is_nan() || t_max <= 0.0 || self.nodes.is_empty() {
            return None;
        }
        let prepared = PreparedRay::new(o, d)?;
        let inv = [1.0 / d[0], 1.0 / d[1], 1.0 / d[2]];
        let mut best_t = t_max;
        let mut best: Option<(usize, TriangleHit)> = None;
        let mut stack: Vec<(u32, f32)> = Vec::with_capacity(64);
        if let Some(t0) = self.nodes[0].bounds.ray_entry(o, inv, best_t) {
            stack.push((0, t0));
        }
        while let Some((ni, t_entry)) = stack.pop() {
            if t_entry >= best_t {
                continue;
            }
            let n = self.nodes[ni as usize];
            if n.count > 0 {
                let first = n.first as usize;
                let leaf = &self.tri_verts[first..first + n.count as usize];
                for (k, &[a, b, c]) in leaf.iter().enumerate() {
                    let slot = first + k;
                    let hit = prepared.intersect(
                        positions[a as usize],
                        positions[b as usize],
                        positions[c as usize],
                        0.0,
                        best_t,
                    );
                    if let Some(h) = hit {
                        best_t = h.t;
                        best = Some((slot, h));
                        if any {
                            return best;
                        }
                    }
                }
            } else {
                let l = n.first;
                let r = l + 1;
                let tl = self.nodes[l as usize].bounds.ray_entry(o, inv, best_t);
                let tr = self.nodes[r as usize].bounds.ray_entry(o, inv, best_t);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        if a <= b {
                            stack.push((r, b));
                            stack.push((l, a));
                        } else {
                            stack.push((l, a));
                            stack.push((r, b));
                        }
                    }
                    (Some(a), None) => stack.push((l, a)),
                    (None, Some(b)) => stack.push((r, b)),
                    (None, None) => {}
                }
            }
        }
        best
    }

    /// Turns a slot hit into the public [`Hit`].
    fn make_hit(&self, positions: &[[f32; 3]], slot: usize, h: TriangleHit) -> Hit {
        let tri = self.tri_verts[slot];
        let w = [1.0 - h.u - h.v, h.u, h.v];
        let p = tri.map(|v| positions[v as usize]);
        let point = [0, 1, 2].map(|k| w[0] * p[0][k] + w[1] * p[1][k] + w[2] * p[2][k]);
        let mut nearest = 0;
        let mut nearest_d2 = f32::INFINITY;
        for (i, q) in p.iter().enumerate() {
            let d2 = (0..3)
                .map(|k| (q[k] - point[k]) * (q[k] - point[k]))
                .sum::<f32>();
            if d2 < nearest_d2 {
                nearest_d2 = d2;
                nearest = i;
            }
        }
        Hit {
            triangle: self.tri_ids[slot],
            t: h.t,
            point,
            vertices: tri,
            barycentric: w,
            nearest_vertex: tri[nearest],
        }
    }
}
