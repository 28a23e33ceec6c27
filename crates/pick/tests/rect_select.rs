use cactus_pick::{project_to_ndc, select_in_rect};

type Mat = [[f32; 4]; 4];

/// Column-major product a * b.
fn mul(a: &Mat, b: &Mat) -> Mat {
    let mut out = [[0.0; 4]; 4];
    for (c, col) in out.iter_mut().enumerate() {
        for (r, x) in col.iter_mut().enumerate() {
            *x = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    out
}

/// Right-handed perspective, depth in [0, 1] (wgpu), column-major.
fn perspective(fovy: f32, aspect: f32, near: f32, far: f32) -> Mat {
    let f = 1.0 / (0.5 * fovy).tan();
    [
        [f / aspect, 0.0, 0.0, 0.0],
        [0.0, f, 0.0, 0.0],
        [0.0, 0.0, far / (near - far), -1.0],
        [0.0, 0.0, near * far / (near - far), 0.0],
    ]
}

/// Camera at (0, 0, `dist`) looking down -z: clip_from_world.
fn camera(dist: f32) -> (Mat, f32) {
    let fovy = 60f32.to_radians();
    let view: Mat = [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, -dist, 1.0],
    ];
    (
        mul(&perspective(fovy, 1.0, 0.1, 100.0), &view),
        1.0 / (0.5 * fovy).tan(),
    )
}

fn grid() -> Vec<[f32; 3]> {
    let mut pos = Vec::new();
    for i in -8..=8 {
        for j in -8..=8 {
            pos.push([0.25 * i as f32, 0.25 * j as f32, 0.0]);
        }
    }
    pos
}

#[test]
fn projection_of_known_points() {
    let (m, f) = camera(5.0);
    let ndc = project_to_ndc(&m, [1.0, -0.5, 0.0]).expect("in front");
    assert!((ndc[0] - f / 5.0).abs() < 1e-6);
    assert!((ndc[1] + 0.5 * f / 5.0).abs() < 1e-6);
    assert!(ndc[2] > 0.0 && ndc[2] < 1.0);
    assert!(
        project_to_ndc(&m, [0.0, 0.0, 6.0]).is_none(),
        "behind the eye"
    );
    assert!(
        project_to_ndc(&m, [0.0, 0.0, 5.0]).is_none(),
        "at the eye plane"
    );
}

#[test]
fn selects_exactly_the_points_projecting_into_the_rect() {
    let (m, f) = camera(5.0);
    let pos = grid();
    let rect = [-0.5, -0.2, 0.5, 0.6];
    let got = select_in_rect(&pos, m, rect, |_| true);
    let expected: Vec<u32> = (0..pos.len() as u32)
        .filter(|&v| {
            let p = pos[v as usize];
            let (x, y) = (f * p[0] / 5.0, f * p[1] / 5.0);
            (-0.5..=0.5).contains(&x) && (-0.2..=0.6).contains(&y)
        })
        .collect();
    assert!(!expected.is_empty() && expected.len() < pos.len());
    assert_eq!(got, expected);
    // Corners given the other way round.
    assert_eq!(
        select_in_rect(&pos, m, [0.5, 0.6, -0.5, -0.2], |_| true),
        expected
    );
    // The visibility filter is applied.
    let even: Vec<u32> = expected.iter().copied().filter(|v| v % 2 == 0).collect();
    assert_eq!(select_in_rect(&pos, m, rect, |v| v % 2 == 0), even);
}

#[test]
fn points_behind_the_camera_are_never_selected() {
    let (m, _) = camera(5.0);
    // On the axis behind the eye: x/w = y/w = 0 would fall in the rect if w were not checked.
    let pos = vec![[0.0, 0.0, 10.0], [0.0, 0.0, 0.0], [0.1, 0.1, 20.0]];
    assert_eq!(
        select_in_rect(&pos, m, [-1.0, -1.0, 1.0, 1.0], |_| true),
        vec![1]
    );
}

#[test]
fn visible_callback_only_runs_for_points_in_the_rect() {
    let (m, _) = camera(5.0);
    let pos = grid();
    let calls = std::cell::Cell::new(0usize);
    let got = select_in_rect(&pos, m, [-0.05, -0.05, 0.05, 0.05], |_| {
        calls.set(calls.get() + 1);
        true
    });
    assert_eq!(got.len(), 1, "only the centre point");
    assert_eq!(calls.get(), 1);
}
