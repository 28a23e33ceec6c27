//! A ray in the model/world space of the current mesh.

/// A half-line `origin + t * dir`, `t >= 0`, in the model/world space of the
/// current (deformed) mesh positions.
///
/// `dir` need not be normalised: hit parameters `t` are in units of `dir`'s
/// length (with a unit `dir`, `t` is a distance in model units). A zero or
/// non-finite `dir` hits nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point, model/world units.
    pub origin: [f32; 3],
    /// Direction (any non-zero length), model/world units per unit of `t`.
    pub dir: [f32; 3],
}

impl Ray {
    /// Creates a ray from its origin and direction.
    pub fn new(origin: [f32; 3], dir: [f32; 3]) -> Self {
        Self { origin, dir }
    }

    /// Ray from `from` towards `to`, with `dir = to - from`, so `t = 1` is at `to`.
    pub fn between(from: [f32; 3], to: [f32; 3]) -> Self {
        Self {
            origin: from,
            dir: [to[0] - from[0], to[1] - from[1], to[2] - from[2]],
        }
    }

    /// The point `origin + t * dir`, model/world units.
    pub fn at(&self, t: f32) -> [f32; 3] {
        [
            self.origin[0] + t * self.dir[0],
            self.origin[1] + t * self.dir[1],
            self.origin[2] + t * self.dir[2],
        ]
    }
}
