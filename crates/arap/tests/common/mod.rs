//! Shared test helpers: synthetic meshes, real-mesh loading, small vector maths.
#![allow(dead_code)]

use std::path::PathBuf;

/// Directory of the shared real test meshes.
pub fn mesh_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/meshes"
    ))
}

/// Loads a real mesh by path relative to the mesh directory: (rest_pos, triangles).
pub fn load(rel: &str) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let path = mesh_dir().join(rel);
    let loaded = cactus_mesh::load_path(&path)
        .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
    (loaded.mesh.positions, loaded.mesh.triangles)
}

/// An open grid of `nx × ny` vertices over `[0, sx] × [0, sy]` at z = 0, with vertex index
/// `offset` for the first vertex.
pub fn grid(nx: usize, ny: usize, sx: f64, sy: f64, offset: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut pos = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            pos.push([
                sx * i as f64 / (nx - 1) as f64,
                sy * j as f64 / (ny - 1) as f64,
                0.0,
            ]);
        }
    }
    let mut tris = Vec::new();
    let id = |i: usize, j: usize| offset + (j * nx + i) as u32;
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (pos, tris)
}

/// An open cylinder around the z axis: `nu` vertices around, `nv` rings, radius 1,
/// height `h`.
pub fn cylinder(nu: usize, nv: usize, h: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut pos = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            let a = std::f64::consts::TAU * i as f64 / nu as f64;
            pos.push([a.cos(), a.sin(), h * j as f64 / (nv - 1) as f64]);
        }
    }
    let mut tris = Vec::new();
    let id = |i: usize, j: usize| ((j * nu) + (i % nu)) as u32;
    for j in 0..nv - 1 {
        for i in 0..nu {
            tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (pos, tris)
}

/// Longest bounding-box extent.
pub fn extent(pos: &[[f64; 3]]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in pos {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max)
}

/// Max distance between corresponding points.
pub fn max_dist(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| {
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
}

/// Small real meshes used by the correctness tests: closed, genus 4, with a boundary.
pub const SMALL_REAL: [&str; 4] = [
    "real/decimated-knight.off",
    "real/armadillo_1k.off",
    "real/fertility_4494_genus4.off",
    "real/camelhead_11381_boundary.off",
];
