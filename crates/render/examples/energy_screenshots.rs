//! Before/after screenshots of the blob demo for the README (issue 19): plain ARAP
//! (`spokes`) against smoothed-rotation ARAP (`smooth-rotations`, α = 0.02) on two edits
//! of the top handle, rendered offscreen with the viewport renderer.
//!
//! ```text
//! WGPU_BACKEND=vulkan cargo run --release -p cactus-render --example energy_screenshots \
//!     [-- --out-dir docs] [--view YAW,PITCH]
//! ```
//!
//! Writes `blob-sideways.png` (the handle moved sideways by 0.4 × the mesh height along x)
//! and `blob-rotate60.png` (the handle rotated 60° about z through its centroid and moved
//! 0.1 × the height along x) into the output directory (default `docs`), each the two renders side
//! by side: spokes on the left, smooth-rotations on the right, same camera. Prints, per
//! edit and energy, the largest change of the angle between neighbouring triangles'
//! normals away from the constraints (the crease). `--view` (degrees) overrides both
//! edits' cameras, for trying other views. The solves take about a minute in all.

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    if let Err(e) = native::main() {
        eprintln!("energy_screenshots: {e}");
        std::process::exit(1);
    }
}

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use std::collections::HashMap;
    use std::path::{Path, PathBuf};

    use cactus_arap::{
        ArapSolver, ConstraintSet, EnergyKind, Handle, Init, Method, RigidTransform, SolverOptions,
        StopRule,
    };
    use cactus_render::camera::OrbitCamera;
    use cactus_render::headless::headless_device;
    use cactus_render::readback::read_rgba8;
    use cactus_render::{FrameSettings, GpuMesh, ViewportRenderer};
    use glam::Vec3;

    /// The editor's colours (crates/editor: `FREE_COLOR`, `STATIC_COLOR`, `HANDLE_COLOR`).
    const FREE_COLOR: [u8; 4] = [176, 196, 160, 255];
    const STATIC_COLOR: [u8; 4] = [214, 72, 62, 255];
    const HANDLE_COLOR: [u8; 4] = [222, 150, 40, 255];

    /// Side of one render, pixels.
    const PANEL: u32 = 480;
    /// Width of the dark line between the two renders, pixels.
    const GAP: u32 = 2;
    /// Smoothness α of the smooth-rotations energy (the default, CGAL's).
    const SMOOTHNESS: f64 = 0.02;

    /// One edit of the handle and the view that shows its crease.
    struct Edit {
        file: &'static str,
        what: &'static str,
        transform: RigidTransform,
        /// Camera yaw and pitch, degrees: picked by eye so that the crease shows.
        yaw_pitch: (f32, f32),
    }

    struct Args {
        out_dir: PathBuf,
        /// Overrides every edit's camera (for trying views).
        yaw_pitch: Option<(f32, f32)>,
    }

    fn parse_args() -> Result<Args, String> {
        let mut args = Args {
            out_dir: PathBuf::from("docs"),
            yaw_pitch: None,
        };
        let mut it = std::env::args().skip(1);
        while let Some(a) = it.next() {
            let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
            match a.as_str() {
                "--out-dir" => args.out_dir = PathBuf::from(value("--out-dir")?),
                "--view" => {
                    let v = value("--view")?;
                    let (y, p) = v
                        .split_once(',')
                        .ok_or("--view takes YAW,PITCH in degrees")?;
                    let num = |s: &str| s.trim().parse::<f32>().map_err(|e| format!("{s}: {e}"));
                    args.yaw_pitch = Some((num(y)?, num(p)?));
                }
                "-h" | "--help" => {
                    println!(
                        "usage: energy_screenshots [--out-dir DIR] [--view YAW,PITCH]\n\
                         writes DIR/blob-sideways.png and DIR/blob-rotate60.png (default DIR: docs)"
                    );
                    std::process::exit(0);
                }
                other => return Err(format!("unknown argument {other:?} (try --help)")),
            }
        }
        Ok(args)
    }

    pub fn main() -> Result<(), String> {
        let args = parse_args()?;
        let demo = cactus_mesh::demo::build("blob").ok_or("no blob demo")?;
        let rest = &demo.mesh.positions;
        let tris = &demo.mesh.triangles;
        let (lo, hi) = demo.mesh.bounds().ok_or("empty mesh")?;
        let height = hi[1] - lo[1];
        let away = away_from(
            rest.len(),
            tris,
            &demo.static_vertices,
            &demo.handle_vertices,
        );
        println!(
            "blob: {} vertices, {} triangles, {} static, {} handle, height {height:.3}",
            rest.len(),
            tris.len(),
            demo.static_vertices.len(),
            demo.handle_vertices.len()
        );

        let rotate =
            RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 60.0).ok_or("rotation")?;
        let edits = [
            Edit {
                file: "blob-sideways.png",
                what: "handle moved sideways by 0.4 × height along x",
                transform: RigidTransform::from_translation([0.4 * height, 0.0, 0.0]),
                yaw_pitch: (25.0, 12.0),
            },
            Edit {
                file: "blob-rotate60.png",
                what: "handle rotated 60° about z through its centroid, moved 0.1 × height along x",
                transform: RigidTransform {
                    rotation: rotate,
                    translation: [0.1 * height, 0.0, 0.0],
                    pivot: None,
                },
                yaw_pitch: (-30.0, 12.0),
            },
        ];

        let (adapter, device, queue) = headless_device()?;
        let samples = ViewportRenderer::best_sample_count(&adapter);
        let mut renderer = ViewportRenderer::new(&device, samples, None);
        let colors: Vec<[u8; 4]> = {
            let mut c = vec![FREE_COLOR; rest.len()];
            demo.static_vertices
                .iter()
                .for_each(|&v| c[v as usize] = STATIC_COLOR);
            demo.handle_vertices
                .iter()
                .for_each(|&v| c[v as usize] = HANDLE_COLOR);
            c
        };
        std::fs::create_dir_all(&args.out_dir)
            .map_err(|e| format!("{}: {e}", args.out_dir.display()))?;

        for edit in &edits {
            println!("{}: {}", edit.file, edit.what);
            let constraints = ConstraintSet {
                static_vertices: demo.static_vertices.clone(),
                handles: vec![Handle {
                    vertices: demo.handle_vertices.clone(),
                    transform: edit.transform,
                }],
            };
            let mut shapes = Vec::new();
            for energy in [EnergyKind::Spokes, EnergyKind::SmoothRotations] {
                let options = SolverOptions {
                    energy,
                    smoothness: SMOOTHNESS,
                    method: Method::Anderson,
                    ..SolverOptions::default()
                };
                let start = std::time::Instant::now();
                let mut solver = ArapSolver::new(rest, tris, &constraints, &options)
                    .map_err(|e| format!("{energy:?}: {e}"))?;
                let mut cur = solver.init_positions(Init::Rest);
                let report = solver
                    .solve(&mut cur, &StopRule::gradient(20_000, 1e-6))
                    .map_err(|e| format!("{energy:?}: {e}"))?;
                let (crease, at) = max_crease(rest, &cur, tris, &away);
                println!(
                    "  {:<16} {} iterations ({}), {:.1} s; largest normal-angle change away \
                     from the constraints: {crease:.3} rad ({:.1}°) at ({:.2}, {:.2}, {:.2})",
                    format!("{energy:?}"),
                    report.iterations,
                    if report.converged {
                        "converged"
                    } else {
                        "NOT converged"
                    },
                    start.elapsed().as_secs_f64(),
                    crease.to_degrees(),
                    at[0],
                    at[1],
                    at[2],
                );
                shapes.push(cur);
            }

            // One camera for both renders, framing both shapes.
            let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
            for p in shapes.iter().flatten() {
                let p = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
                lo = lo.min(p);
                hi = hi.max(p);
            }
            let (yaw, pitch) = args.yaw_pitch.unwrap_or(edit.yaw_pitch);
            let mut camera = OrbitCamera {
                yaw: yaw.to_radians(),
                pitch: pitch.to_radians(),
                ..Default::default()
            };
            camera.frame_bounds(lo, hi);
            let settings = FrameSettings {
                ground_height: lo.y,
                grid_spacing: grid_spacing_for(hi - lo),
                ..Default::default()
            };
            let panels = shapes
                .iter()
                .map(|shape| {
                    let pos: Vec<[f32; 3]> = shape.iter().map(|p| p.map(|x| x as f32)).collect();
                    let mesh = GpuMesh::new(&device, &pos, tris, &colors);
                    let mut encoder = device.create_command_encoder(&Default::default());
                    renderer.render(
                        &device,
                        &queue,
                        &mut encoder,
                        Some(&mesh),
                        &camera,
                        &settings,
                        [PANEL, PANEL],
                    );
                    queue.submit([encoder.finish()]);
                    let texture = renderer.color_texture().ok_or("nothing rendered")?;
                    read_rgba8(&device, &queue, texture)
                })
                .collect::<Result<Vec<_>, String>>()?;
            let path = args.out_dir.join(edit.file);
            write_side_by_side(&path, &panels)?;
            let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            println!("  wrote {} ({} KB)", path.display(), bytes / 1024);
        }
        Ok(())
    }

    /// The editor's grid spacing: a power of ten of the extent's order.
    fn grid_spacing_for(extent: Vec3) -> f32 {
        10f32.powf((extent.max_element().max(1e-6) / 5.0).log10().floor())
    }

    /// Whether each vertex is at least three edges from a constrained one.
    fn away_from(n: usize, tris: &[[u32; 3]], fixed: &[u32], handle: &[u32]) -> Vec<bool> {
        let mut away = vec![true; n];
        for &v in fixed.iter().chain(handle) {
            away[v as usize] = false;
        }
        for _ in 0..3 {
            let near: Vec<bool> = away.iter().map(|a| !a).collect();
            for t in tris {
                if t.iter().any(|&v| near[v as usize]) {
                    t.iter().for_each(|&v| away[v as usize] = false);
                }
            }
        }
        away
    }

    fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }

    fn unit_normal(p: &[[f64; 3]], t: &[u32; 3]) -> [f64; 3] {
        let [a, b, c] = t.map(|v| p[v as usize]);
        let (u, v) = (sub(b, a), sub(c, a));
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-300);
        n.map(|x| x / len)
    }

    fn normal_angle(p: &[[f64; 3]], f: &[u32; 3], g: &[u32; 3]) -> f64 {
        let (a, b) = (unit_normal(p, f), unit_normal(p, g));
        (a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
            .clamp(-1.0, 1.0)
            .acos()
    }

    /// The largest change, from rest to `cur`, of the angle between the normals of two
    /// triangles sharing an edge, over triangles whose vertices are all `away`; and the
    /// midpoint of that edge in `cur`.
    fn max_crease(
        rest: &[[f64; 3]],
        cur: &[[f64; 3]],
        tris: &[[u32; 3]],
        away: &[bool],
    ) -> (f64, [f64; 3]) {
        let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        for (f, t) in tris.iter().enumerate() {
            if t.iter().all(|&v| away[v as usize]) {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    by_edge.entry((a.min(b), a.max(b))).or_default().push(f);
                }
            }
        }
        let mut worst = (0.0, [0.0; 3]);
        for (&(a, b), faces) in &by_edge {
            if let [f, g] = faces[..] {
                let (f, g) = (&tris[f], &tris[g]);
                let change = (normal_angle(cur, f, g) - normal_angle(rest, f, g)).abs();
                if change > worst.0 {
                    let (pa, pb) = (cur[a as usize], cur[b as usize]);
                    worst = (change, [0, 1, 2].map(|k| 0.5 * (pa[k] + pb[k])));
                }
            }
        }
        worst
    }

    /// Writes the panels (each `PANEL × PANEL` RGBA, top row first) side by side as an
    /// RGB PNG, with a dark line between them.
    fn write_side_by_side(path: &Path, panels: &[Vec<u8>]) -> Result<(), String> {
        let n = panels.len() as u32;
        let width = n * PANEL + (n - 1) * GAP;
        let mut rgb = Vec::with_capacity((width * PANEL * 3) as usize);
        for y in 0..PANEL as usize {
            for (i, panel) in panels.iter().enumerate() {
                if i > 0 {
                    rgb.extend(std::iter::repeat_n(24u8, 3 * GAP as usize));
                }
                let row = &panel[y * PANEL as usize * 4..(y + 1) * PANEL as usize * 4];
                for px in row.as_chunks::<4>().0 {
                    rgb.extend_from_slice(&px[..3]);
                }
            }
        }
        let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, PANEL);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::High);
        let mut writer = encoder
            .write_header()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        writer
            .write_image_data(&rgb)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        writer
            .finish()
            .map_err(|e| format!("{}: {e}", path.display()))
    }
}
