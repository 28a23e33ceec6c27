//! `cactus`: a trunk with two bent arms standing on a base, echoing the original
//! Cactus project. Box-modelled from voxels, then smoothed by two Catmull–Clark steps
//! (about 4 700 vertices, like the cactus of the ARAP paper).
//! Static: the bottom of the base; handle: the tip of the right arm.

use super::quads::QuadMesh;
use super::subdivide::catmull_clark;
use super::{Demo, select, voxel};

/// Catmull–Clark steps (each multiplies the face count by 4).
const SUBDIVISIONS: usize = 2;

/// Voxel edge length in model units (the cactus is about 1.2 tall).
const CELL: f64 = 0.1;

/// Whether voxel `(i, j, k)` (cell `[i, i+1] × [j, j+1] × [k, k+1]`) is solid.
fn solid(i: i32, j: i32, k: i32) -> bool {
    let in_range = |x: i32, lo: i32, hi: i32| x >= lo && x < hi;
    let base = in_range(i, -3, 3) && in_range(j, 0, 1) && in_range(k, -3, 3);
    let trunk = in_range(i, -1, 1) && in_range(j, 1, 12) && in_range(k, -1, 1);
    let depth = in_range(k, -1, 1);
    let right = depth
        && ((in_range(i, 1, 3) && in_range(j, 5, 7)) || (in_range(i, 3, 5) && in_range(j, 5, 10)));
    let left = depth
        && ((in_range(i, -3, -1) && in_range(j, 3, 5))
            || (in_range(i, -5, -3) && in_range(j, 3, 8)));
    base || trunk || right || left
}

pub(super) fn build() -> Demo {
    let mut q: QuadMesh = voxel::surface([-6, 0, -4], [6, 13, 4], CELL, solid);
    for _ in 0..SUBDIVISIONS {
        q = catmull_clark(&q);
    }
    let mesh = q.triangulate(|f| f % 2 == 0);
    let min_y = mesh
        .positions
        .iter()
        .map(|p| p[1])
        .fold(f64::INFINITY, f64::min);
    // Right arm: x beyond the trunk's voxels; its tip is its highest point.
    let arm_top = mesh
        .positions
        .iter()
        .filter(|p| p[0] > 3.0 * CELL)
        .map(|p| p[1])
        .fold(f64::NEG_INFINITY, f64::max);
    let static_vertices = select(&mesh, |p| p[1] < min_y + 0.25 * CELL);
    let handle_vertices = select(&mesh, |p| p[0] > 3.0 * CELL && p[1] > arm_top - 1.0 * CELL);
    Demo {
        name: "cactus",
        title: "Cactus (two arms, on a base)",
        mesh,
        static_vertices,
        handle_vertices,
        suggested_move: super::SuggestedMove {
            description: "raise the right arm and bend it outwards",
            translation: [0.15, 0.1, 0.0],
            axis: [0.0, 0.0, 1.0],
            degrees: -20.0,
            max_rms_edge_error: 0.05,
        },
    }
}
