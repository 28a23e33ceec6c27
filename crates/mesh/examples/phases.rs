//! Breakdown of load time: `cargo run --release -p cactus-mesh --example phases -- FILE`.
//! Prints read, gunzip, parse+validate (load_bytes on decompressed data) and validate
//! alone.

use std::time::Instant;

fn main() {
    for f in std::env::args().skip(1) {
        let t = Instant::now();
        let Ok(bytes) = std::fs::read(&f) else {
            println!("{f}: cannot read");
            continue;
        };
        let read_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let raw = if cactus_mesh::detect(&bytes).is_none() && bytes.starts_with(&[0x1f, 0x8b]) {
            cactus_mesh::gunzip(&bytes).unwrap_or_default()
        } else {
            bytes
        };
        let gz_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let loaded = cactus_mesh::load_bytes(&f, &raw);
        let load_ms = t.elapsed().as_secs_f64() * 1e3;
        let Ok(loaded) = loaded else {
            println!("{f}: load error");
            continue;
        };
        let mut mesh = loaded.mesh.clone();
        let t = Instant::now();
        let _ = cactus_mesh::validate_and_repair(&mut mesh);
        let val_ms = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "{f}: read {read_ms:.1} ms, gunzip {gz_ms:.1} ms, load_bytes (parse+validate) {load_ms:.1} ms, of which validate {val_ms:.1} ms"
        );
    }
}
