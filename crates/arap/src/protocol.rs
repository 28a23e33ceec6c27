//! The benchmark protocol of `../shared/meshes/README.md`, shared by `cactus bench` and
//! the tests: along the longest bounding-box axis, the bottom 10% is static and the top
//! 10% is one handle, rotated 30° about the next axis through its centroid and moved
//! 0.15 × the longest extent along the third axis.

use crate::constraints::{ConstraintSet, Handle};
use crate::transform::RigidTransform;

/// Constraints of the benchmark protocol for `rest_pos` (n × 3). Only vertices with
/// `referenced[v]` (when given, length n) are selected. Returns an empty set for an empty
/// or flat mesh.
pub fn benchmark_constraints(rest_pos: &[[f64; 3]], referenced: Option<&[bool]>) -> ConstraintSet {
    let use_v = |v: usize| referenced.is_none_or(|r| r.get(v).copied().unwrap_or(false));
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (v, p) in rest_pos.iter().enumerate() {
        if use_v(v) {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let a = (0..3)
        .max_by(|&x, &y| ext[x].total_cmp(&ext[y]))
        .unwrap_or(0);
    if ext[a].is_nan() || ext[a] <= 0.0 {
        return ConstraintSet::default();
    }
    let b = (a + 1) % 3;
    let c = (a + 2) % 3;
    let mut static_vertices = Vec::new();
    let mut handle = Vec::new();
    for (v, p) in rest_pos.iter().enumerate() {
        if !use_v(v) {
            continue;
        }
        if p[a] <= lo[a] + 0.1 * ext[a] {
            static_vertices.push(v as u32);
        } else if p[a] >= hi[a] - 0.1 * ext[a] {
            handle.push(v as u32);
        }
    }
    let mut axis = [0.0; 3];
    axis[b] = 1.0;
    let mut translation = [0.0; 3];
    translation[c] = 0.15 * ext[a];
    let rotation = RigidTransform::rotation_from_axis_degrees(axis, 30.0)
        .unwrap_or(RigidTransform::IDENTITY.rotation);
    ConstraintSet {
        static_vertices,
        handles: vec![Handle {
            vertices: handle,
            transform: RigidTransform {
                rotation,
                translation,
                pivot: None,
            },
        }],
    }
}
