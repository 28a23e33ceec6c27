//! Renders a coloured sphere offscreen (lavapipe on CI) and asserts on the pixels.
//!
//! Needs a wgpu adapter: without one the test fails with the install command.

use cactus_render::camera::OrbitCamera;
use cactus_render::headless::headless_device;
use cactus_render::readback::read_rgba8;
use cactus_render::{FrameSettings, GpuMesh, ViewportRenderer};
use glam::Vec3;

const RED: [u8; 4] = [220, 40, 40, 255];
const BLUE: [u8; 4] = [40, 60, 220, 255];

/// Positions, triangles and vertex colours of a test mesh.
type ColoredMesh = (Vec<[f32; 3]>, Vec<[u32; 3]>, Vec<[u8; 4]>);

/// A UV sphere of radius 1, red where x < 0 and blue where x >= 0.
fn sphere(rings: u32, segments: u32) -> ColoredMesh {
    let mut pos = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            pos.push([
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ]);
        }
    }
    let mut tris = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let a = r * segments + s;
            let b = r * segments + (s + 1) % segments;
            let c = a + segments;
            let d = b + segments;
            tris.push([a, c, b]);
            tris.push([b, c, d]);
        }
    }
    let colors = pos
        .iter()
        .map(|p| if p[0] < 0.0 { RED } else { BLUE })
        .collect();
    (pos, tris, colors)
}

fn render(mesh: bool, wireframe: bool) -> (Vec<u8>, [u32; 2]) {
    let (adapter, device, queue) = headless_device().expect("GPU adapter required");
    let samples = ViewportRenderer::best_sample_count(&adapter);
    let mut renderer = ViewportRenderer::new(&device, samples, None);
    let (pos, tris, colors) = sphere(24, 48);
    let gpu_mesh = GpuMesh::new(&device, &pos, &tris, &colors);
    let mut camera = OrbitCamera {
        yaw: 0.0,
        pitch: 0.0,
        ..Default::default()
    };
    camera.frame_bounds(Vec3::splat(-1.0), Vec3::splat(1.0));
    let size = [160, 120];
    let mut encoder = device.create_command_encoder(&Default::default());
    let settings = FrameSettings {
        wireframe,
        ground_height: -1.0,
        grid_spacing: 0.25,
        ..Default::default()
    };
    renderer.render(
        &device,
        &queue,
        &mut encoder,
        mesh.then_some(&gpu_mesh),
        &camera,
        &settings,
        size,
    );
    queue.submit([encoder.finish()]);
    let texture = renderer.color_texture().expect("rendered");
    (
        read_rgba8(&device, &queue, texture).expect("readback"),
        size,
    )
}

fn px(img: &[u8], size: [u32; 2], x: u32, y: u32) -> [u8; 4] {
    let i = ((y * size[0] + x) * 4) as usize;
    [img[i], img[i + 1], img[i + 2], img[i + 3]]
}

#[test]
fn sphere_covers_centre_with_vertex_colours_and_background_elsewhere() {
    let (with_mesh, size) = render(true, false);
    let (empty, _) = render(false, false);
    let (w, h) = (size[0], size[1]);

    // Corners are background: identical with and without the mesh.
    for (x, y) in [(1, 1), (w - 2, 1), (1, h - 2), (w - 2, h - 2)] {
        assert_eq!(
            px(&with_mesh, size, x, y),
            px(&empty, size, x, y),
            "corner {x},{y}"
        );
    }
    // The middle of the frame is covered by the mesh: most pixels in a central box differ
    // from the background.
    let mut covered = 0;
    let mut total = 0;
    for y in h / 3..2 * h / 3 {
        for x in w / 3..2 * w / 3 {
            total += 1;
            if px(&with_mesh, size, x, y) != px(&empty, size, x, y) {
                covered += 1;
            }
        }
    }
    assert!(
        covered * 10 >= total * 9,
        "mesh covers {covered}/{total} central pixels"
    );

    // Per-vertex colours: left of centre is red-dominant, right is blue-dominant.
    let left = px(&with_mesh, size, w / 2 - w / 10, h / 2);
    let right = px(&with_mesh, size, w / 2 + w / 10, h / 2);
    assert!(left[0] > left[2] + 40, "left {left:?} should be red");
    assert!(right[2] > right[0] + 40, "right {right:?} should be blue");

    // The background is a vertical gradient: top is lighter than bottom. Whole rows are
    // compared, so that a bright ground-grid line under one pixel cannot decide it.
    let luminance = |p: [u8; 4]| p[0] as u32 + p[1] as u32 + p[2] as u32;
    let row = |y: u32| {
        (0..w)
            .map(|x| luminance(px(&empty, size, x, y)))
            .sum::<u32>()
            / w
    };
    let (top, bottom) = (row(2), row(h - 3));
    assert!(
        top > bottom + 60,
        "top row luminance {top} should be well above the bottom row's {bottom}"
    );
    // And it goes down steadily from top to bottom above the horizon.
    let quarter = row(h / 4);
    assert!(
        top > quarter && quarter > row(h / 2 - 4),
        "gradient: rows {top}, {quarter}, {}",
        row(h / 2 - 4)
    );
}

#[test]
fn wireframe_overlay_darkens_some_mesh_pixels() {
    let (plain, size) = render(true, false);
    let (wired, _) = render(true, true);
    let luminance = |p: [u8; 4]| p[0] as u32 + p[1] as u32 + p[2] as u32;
    let mut darker = 0;
    for y in size[1] / 3..2 * size[1] / 3 {
        for x in size[0] / 3..2 * size[0] / 3 {
            if luminance(px(&wired, size, x, y)) + 30 < luminance(px(&plain, size, x, y)) {
                darker += 1;
            }
        }
    }
    assert!(
        darker > 50,
        "only {darker} pixels darkened by the wireframe"
    );
}
