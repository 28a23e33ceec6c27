//! Times validation on adversarial meshes whose cost was once quadratic:
//! `cargo run --release -p cactus-mesh --example adversarial_time [-- K...]`.
//!
//! For each size k (default 50 000, 100 000, 200 000) it times, best of 3:
//! - `copies`: `validate_and_repair` on k copies of one triangle;
//! - `stl copies`: `load_bytes` of an ASCII STL holding k copies of one facet (parse,
//!   weld, validate);
//! - `fan`: `validate_and_repair` on k triangles sharing one edge, each with its own
//!   apex.
//!
//! Each line also shows the time relative to the previous size: about 2× per doubling
//! means O(n log n); 4× would be quadratic.

use std::time::Instant;

use cactus_mesh::{TriMesh, load_bytes, validate_and_repair};

/// k copies of one triangle.
fn copies(k: usize) -> TriMesh {
    TriMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        triangles: vec![[0, 1, 2]; k],
    }
}

/// k triangles on the edge (0, 1), apex i + 2 at a distinct point.
fn fan(k: usize) -> TriMesh {
    let mut positions = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    let mut triangles = Vec::with_capacity(k);
    for i in 0..k {
        let a = i as f64 / k as f64 * std::f64::consts::TAU;
        positions.push([0.5, a.cos(), a.sin()]);
        triangles.push([0, 1, i as u32 + 2]);
    }
    TriMesh {
        positions,
        triangles,
    }
}

/// An ASCII STL with k copies of one facet.
fn stl_copies(k: usize) -> Vec<u8> {
    let facet = "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n";
    let mut s = String::with_capacity(k * facet.len() + 32);
    s.push_str("solid copies\n");
    for _ in 0..k {
        s.push_str(facet);
    }
    s.push_str("endsolid copies\n");
    s.into_bytes()
}

/// Best of 3 wall-clock milliseconds of `f`.
fn best_ms(mut f: impl FnMut()) -> f64 {
    (0..3)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let mut sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.replace('_', "").parse().ok())
        .collect();
    if sizes.is_empty() {
        sizes = vec![50_000, 100_000, 200_000];
    }
    let cases: [(&str, &dyn Fn(usize) -> f64); 3] = [
        ("copies", &|k| {
            let m = copies(k);
            best_ms(|| {
                let mut m = m.clone();
                let r = validate_and_repair(&mut m);
                assert!(matches!(r, Ok(ref r) if r.faces == 1), "{r:?}");
            })
        }),
        ("stl copies", &|k| {
            let bytes = stl_copies(k);
            best_ms(|| {
                let l = load_bytes("copies.stl", &bytes);
                assert!(matches!(l, Ok(ref l) if l.report.faces == 1), "{l:?}");
            })
        }),
        ("fan", &|k| {
            let m = fan(k);
            best_ms(|| {
                let mut m = m.clone();
                let r = validate_and_repair(&mut m);
                assert!(matches!(r, Ok(ref r) if r.faces == k), "{r:?}");
            })
        }),
    ];
    for (name, run) in cases {
        let mut prev: Option<f64> = None;
        for &k in &sizes {
            let ms = run(k);
            let ratio = prev.map_or(String::new(), |p| format!(" ({:.2}x the previous)", ms / p));
            println!("{name:>10} k = {k:>7}: {ms:9.2} ms{ratio}");
            prev = Some(ms);
        }
    }
}
