//! Axis-aligned bounding boxes.

/// An axis-aligned box `[min, max]` in model/world units. The empty box has
/// `min = +inf`, `max = -inf`, so growing it by any point gives that point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner, model/world units.
    pub min: [f32; 3],
    /// Largest corner, model/world units.
    pub max: [f32; 3],
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Aabb {
    /// The empty box: contains nothing; the identity of [`Aabb::union`].
    pub const EMPTY: Aabb = Aabb {
        min: [f32::INFINITY; 3],
        max: [f32::NEG_INFINITY; 3],
    };

    /// Grows the box to contain `p`. Non-finite coordinates (NaN) are ignored.
    #[inline]
    pub fn grow(&mut self, p: [f32; 3]) {
        for k in 0..3 {
            self.min[k] = min_keep(self.min[k], p[k]);
            self.max[k] = max_keep(self.max[k], p[k]);
        }
    }

    /// The smallest box containing both `self` and `other`.
    #[inline]
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: [
                min_keep(self.min[0], other.min[0]),
                min_keep(self.min[1], other.min[1]),
                min_keep(self.min[2], other.min[2]),
            ],
            max: [
                max_keep(self.max[0], other.max[0]),
                max_keep(self.max[1], other.max[1]),
                max_keep(self.max[2], other.max[2]),
            ],
        }
    }

    /// True when the box contains no point (some `min > max`).
    #[inline]
    pub fn is_empty(&self) -> bool {
        !(self.min[0] <= self.max[0] && self.min[1] <= self.max[1] && self.min[2] <= self.max[2])
    }

    /// Edge lengths `max - min` per axis (model units); zero for an empty box.
    #[inline]
    pub fn extent(&self) -> [f32; 3] {
        if self.is_empty() {
            return [0.0; 3];
        }
        [
            self.max[0] - self.min[0],
            self.max[1] - self.min[1],
            self.max[2] - self.min[2],
        ]
    }

    /// Half the surface area (`xy + yz + zx`, model units squared); the SAH
    /// only needs ratios, so the factor 2 is dropped. Zero for an empty box.
    #[inline]
    pub fn half_area(&self) -> f32 {
        let e = self.extent();
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    }

    /// Box centre (model units). Meaningless for an empty box.
    #[inline]
    pub fn center(&self) -> [f32; 3] {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
            0.5 * (self.min[2] + self.max[2]),
        ]
    }

    /// Entry parameter of the ray `origin + t * dir` into the box, clipped to
    /// `[0, t_max]`, or `None` when it misses in that range. `inv_dir` is
    /// `1 / dir` per component (infinite for zero components).
    #[inline]
    pub fn ray_entry(&self, origin: [f32; 3], inv_dir: [f32; 3], t_max: f32) -> Option<f32> {
        let mut t0 = 0.0f32;
        let mut t1 = t_max;
        for k in 0..3 {
            let (near, far) = if inv_dir[k] >= 0.0 {
                (self.min[k], self.max[k])
            } else {
                (self.max[k], self.min[k])
            };
            // A zero direction component gives 0 * inf = NaN when the origin
            // lies on the slab plane; `max_keep`/`min_keep` drop the NaN, so that axis
            // does not constrain the ray (it runs inside the slab plane).
            t0 = max_keep(t0, (near - origin[k]) * inv_dir[k]);
            t1 = min_keep(t1, (far - origin[k]) * inv_dir[k]);
        }
        // Widen the exit by a few ulps so rounding never makes a box miss a
        // ray that its triangle test would hit (Ize 2013, "Robust BVH ray traversal").
        (t0 <= t1 * (1.0 + 4.0 * f32::EPSILON)).then_some(t0)
    }
}

/// `min(acc, x)`, keeping `acc` when `x` is NaN (a single `minss`, unlike
/// `f32::min`, which also handles a NaN `acc`; accumulators here never are).
#[inline(always)]
fn min_keep(acc: f32, x: f32) -> f32 {
    if x < acc { x } else { acc }
}

/// `max(acc, x)`, keeping `acc` when `x` is NaN.
#[inline(always)]
fn max_keep(acc: f32, x: f32) -> f32 {
    if x > acc { x } else { acc }
}
