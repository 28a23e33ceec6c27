//! Times `load_path` on each file given: `cargo run --release -p cactus-mesh --example
//! load_time -- FILES...`. Prints one line per file (best of 3 runs) with the counts.

use std::time::Instant;

fn main() {
    let files: Vec<String> = std::env::args().skip(1).collect();
    if files.is_empty() {
        eprintln!("usage: load_time FILES...");
        std::process::exit(2);
    }
    for f in files {
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..3 {
            let t0 = Instant::now();
            let r = cactus_mesh::load_path(std::path::Path::new(&f));
            best = best.min(t0.elapsed().as_secs_f64() * 1e3);
            last = Some(r);
        }
        match last {
            Some(Ok(l)) => println!(
                "{f}: {:.1} ms (best of 3), {} vertices, {} faces, format {}{}",
                best,
                l.report.vertices,
                l.report.faces,
                l.format,
                if l.gzipped { " (gzip)" } else { "" }
            ),
            Some(Err(e)) => println!("{f}: error: {e}"),
            None => {}
        }
    }
}
