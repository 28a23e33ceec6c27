//! Times building each demo model: `cargo run --release -p cactus-mesh --example
//! demo_time [-- --write DIR]`. With `--write DIR`, also writes each as `DIR/NAME.obj`.

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out_dir = args
        .iter()
        .position(|a| a == "--write")
        .and_then(|i| args.get(i + 1));
    for name in cactus_mesh::demo::names() {
        let mut best = f64::INFINITY;
        let mut demo = None;
        for _ in 0..5 {
            let t = Instant::now();
            demo = cactus_mesh::demo::build(name);
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
        }
        let Some(d) = demo else { continue };
        let (min_a, max_a) = angle_range(&d.mesh);
        println!(
            "{name}: {best:.2} ms (best of 5), {} vertices, {} triangles, {} static, {} handle, angles {min_a:.1}°..{max_a:.1}°",
            d.mesh.positions.len(),
            d.mesh.triangles.len(),
            d.static_vertices.len(),
            d.handle_vertices.len()
        );
        if let Some(dir) = out_dir {
            let bytes = cactus_mesh::write(
                cactus_mesh::Format::Obj,
                &d.mesh.positions,
                &d.mesh.triangles,
            );
            let path = std::path::Path::new(dir).join(format!("{name}.obj"));
            match bytes.map(|b| std::fs::write(&path, b)) {
                Ok(Ok(())) => println!("  wrote {}", path.display()),
                Ok(Err(e)) => eprintln!("  cannot write {}: {e}", path.display()),
                Err(e) => eprintln!("  {e}"),
            }
        }
    }
}

/// Smallest and largest triangle angle in degrees.
fn angle_range(m: &cactus_mesh::TriMesh) -> (f64, f64) {
    let (mut lo, mut hi) = (180.0f64, 0.0f64);
    for t in &m.triangles {
        for k in 0..3 {
            let p = m.positions[t[k] as usize];
            let a = m.positions[t[(k + 1) % 3] as usize];
            let b = m.positions[t[(k + 2) % 3] as usize];
            let u = [a[0] - p[0], a[1] - p[1], a[2] - p[2]];
            let v = [b[0] - p[0], b[1] - p[1], b[2] - p[2]];
            let dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
            let n = (u.iter().map(|c| c * c).sum::<f64>() * v.iter().map(|c| c * c).sum::<f64>())
                .sqrt();
            let ang = (dot / n).clamp(-1.0, 1.0).acos().to_degrees();
            lo = lo.min(ang);
            hi = hi.max(ang);
        }
    }
    (lo, hi)
}
