//! `bar`: a long box 1 × 6 × 1 (y up), its faces gridded with 0.125-unit squares.
//! Static: the bottom face (y = 0); handle: the top face (y = 6).

use super::{Demo, select, voxel};

/// Cells across the width and along the length.
const WIDTH_CELLS: i32 = 8;
const LENGTH_CELLS: i32 = 48;
const CELL: f64 = 0.125;

pub(super) fn build() -> Demo {
    let q = voxel::surface(
        [0, 0, 0],
        [WIDTH_CELLS, LENGTH_CELLS, WIDTH_CELLS],
        CELL,
        |_, _, _| true,
    );
    // Alternate diagonals in a checkerboard so bending is symmetric.
    let parity: Vec<bool> = q
        .quads
        .iter()
        .map(|quad| {
            let c = q.positions[quad[0] as usize];
            let s = (c[0] / CELL).round() + (c[1] / CELL).round() + (c[2] / CELL).round();
            (s as i64) % 2 == 0
        })
        .collect();
    let mut mesh = q.triangulate(|f| parity[f]);
    // Centre the bar on x and z.
    let half = WIDTH_CELLS as f64 * CELL / 2.0;
    for p in &mut mesh.positions {
        p[0] -= half;
        p[2] -= half;
    }
    let top = LENGTH_CELLS as f64 * CELL;
    let static_vertices = select(&mesh, |p| p[1] < 1e-9);
    let handle_vertices = select(&mesh, |p| p[1] > top - 1e-9);
    Demo {
        name: "bar",
        title: "Bar (long subdivided box, for bending and twisting)",
        mesh,
        static_vertices,
        handle_vertices,
        suggested_move: super::SuggestedMove {
            description: "bend the bar sideways, its top tilting with it",
            translation: [1.5, -0.2, 0.0],
            axis: [0.0, 0.0, 1.0],
            degrees: -35.0,
            max_rms_edge_error: 0.05,
        },
    }
}
