//! Box selection: vertices whose projection falls inside a screen rectangle.

/// Projects the model/world point `p` with the column-major matrix
/// `clip_from_world` (`m[col][row]`, as glam's `Mat4::to_cols_array_2d`) and
/// divides by `w`: normalised device coordinates `[x, y, z]` (x right, y up,
/// in `[-1, 1]` on screen; z in the projection's depth convention).
/// `None` for points at or behind the eye plane (`w <= 0`) or non-finite input.
pub fn project_to_ndc(clip_from_world: &[[f32; 4]; 4], p: [f32; 3]) -> Option<[f32; 3]> {
    let m = clip_from_world;
    let clip =
        [0, 1, 2, 3].map(|row| m[0][row] * p[0] + m[1][row] * p[1] + m[2][row] * p[2] + m[3][row]);
    let w = clip[3];
    if w.is_nan() || w <= 0.0 {
        return None;
    }
    let ndc = [clip[0] / w, clip[1] / w, clip[2] / w];
    ndc.iter().all(|x| x.is_finite()).then_some(ndc)
}

/// Vertices (ascending indices) whose projection lies in the NDC rectangle
/// `rect = [x_min, y_min, x_max, y_max]` (edges included; swapped corners are
/// accepted) and for which `visible(vertex)` is true.
///
/// `positions` are the current vertex positions (`[n_vertices]`, model/world
/// space) and `clip_from_world` the column-major view-projection matrix. Only
/// points in front of the eye (`w > 0`) count; depth is not clipped. The
/// `visible` callback (e.g. [`crate::is_vertex_visible`], or `|_| true` to
/// select through the mesh) only runs for vertices inside the rectangle.
pub fn select_in_rect(
    positions: &[[f32; 3]],
    clip_from_world: [[f32; 4]; 4],
    rect: [f32; 4],
    visible: impl Fn(u32) -> bool,
) -> Vec<u32> {
    let (x0, x1) = (rect[0].min(rect[2]), rect[0].max(rect[2]));
    let (y0, y1) = (rect[1].min(rect[3]), rect[1].max(rect[3]));
    let mut out = Vec::new();
    for (i, &p) in positions.iter().enumerate() {
        let Ok(v) = u32::try_from(i) else { break };
        let Some(ndc) = project_to_ndc(&clip_from_world, p) else {
            continue;
        };
        if ndc[0] >= x0 && ndc[0] <= x1 && ndc[1] >= y0 && ndc[1] <= y1 && visible(v) {
            out.push(v);
        }
    }
    out
}
