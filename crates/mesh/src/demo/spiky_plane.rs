//! `spiky-plane`: a 2 × 2 square (in x–z, y up) on an 81 × 81 vertex grid, with five
//! smooth spikes, like the original report's "spiky plane". Static: the border;
//! handle: the tip of the central spike.

use super::quads::QuadMesh;
use super::{Demo, select};

/// Grid cells per side.
const CELLS: u32 = 80;
/// Spikes: centre (x, z), height, base radius. Height / radius stays below 1.6 so the
/// steepest slope (about 1.72 × that ratio) keeps grid triangles well shaped.
const SPIKES: [(f64, f64, f64, f64); 5] = [
    (0.0, 0.0, 0.55, 0.35),
    (0.55, 0.5, 0.4, 0.25),
    (-0.55, 0.5, 0.35, 0.22),
    (0.5, -0.55, 0.38, 0.24),
    (-0.5, -0.5, 0.45, 0.28),
];

/// Height of the surface at (x, z): smooth bumps `h (1 - (r/r0)²)³` inside r0.
fn height(x: f64, z: f64) -> f64 {
    SPIKES
        .iter()
        .map(|&(cx, cz, h, r0)| {
            let s = ((x - cx).powi(2) + (z - cz).powi(2)) / (r0 * r0);
            if s < 1.0 { h * (1.0 - s).powi(3) } else { 0.0 }
        })
        .sum()
}

pub(super) fn build() -> Demo {
    let n = CELLS + 1;
    let step = 2.0 / CELLS as f64;
    let mut positions = Vec::with_capacity((n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (-1.0 + i as f64 * step, -1.0 + j as f64 * step);
            positions.push([x, height(x, z), z]);
        }
    }
    let id = |i: u32, j: u32| j * n + i;
    let mut quads = Vec::with_capacity((CELLS * CELLS) as usize);
    for j in 0..CELLS {
        for i in 0..CELLS {
            // Counter-clockwise seen from +y: (i, j) → (i, j+1) → (i+1, j+1) → (i+1, j).
            quads.push([id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)]);
        }
    }
    // Shorter diagonal on the slopes; alternating diagonals on the flat part.
    let mesh = QuadMesh { positions, quads }.triangulate(|f| {
        let (i, j) = (f as u32 % CELLS, f as u32 / CELLS);
        (i + j) % 2 == 0
    });
    let edge = 1.0 - 0.5 * step;
    let static_vertices = select(&mesh, |p| p[0].abs() > edge || p[2].abs() > edge);
    let tip = SPIKES[0];
    let handle_vertices = select(&mesh, |p| {
        (p[0] - tip.0).powi(2) + (p[2] - tip.1).powi(2) < (0.3 * tip.3).powi(2)
    });
    Demo {
        name: "spiky-plane",
        title: "Spiky plane (five spikes, border fixed)",
        mesh,
        static_vertices,
        handle_vertices,
        suggested_move: super::SuggestedMove {
            description: "pull the spike up",
            translation: [0.0, 0.3, 0.0],
            axis: [0.0, 1.0, 0.0],
            degrees: 0.0,
            max_rms_edge_error: 0.05,
        },
    }
}
