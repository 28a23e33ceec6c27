//! Shared test helpers: synthetic meshes, real-mesh loading, small vector maths.
//!
//! Tests that read the real-mesh corpus (the "corpus suite") get its directory from
//! [`corpus`]: `CACTUS_MESHES` (a relative path is taken from the repository root),
//! by default `../shared/meshes` beside the repository. A clone without it still passes:
//! those tests print one line saying they were skipped, and the properties they check
//! are also checked on meshes generated here ([`small_generated`], the demo models).
#![allow(dead_code)]

use std::path::Path;

#[allow(unused_imports)] // not every test binary reads the corpus
pub use cactus_testdata::corpus;

/// A triangle mesh: (rest_pos, triangles).
pub type Mesh = (Vec<[f64; 3]>, Vec<[u32; 3]>);

/// Loads a real mesh by path relative to the corpus directory `dir` (from [`corpus`]):
/// (rest_pos, triangles).
pub fn load(dir: &Path, rel: &str) -> Mesh {
    let path = dir.join(rel);
    let loaded = cactus_mesh::load_path(&path)
        .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
    (loaded.mesh.positions, loaded.mesh.triangles)
}

/// A demo model of `cactus_mesh::demo` (generated in code): (rest_pos, triangles).
pub fn demo(name: &str) -> Mesh {
    let d = cactus_mesh::demo::build(name).unwrap_or_else(|| panic!("no demo {name}"));
    (d.mesh.positions, d.mesh.triangles)
}

/// SplitMix64 values in [-1, 1), deterministic from `seed`.
pub fn noise(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Every vertex moved by up to `amount` along each axis (deterministic).
pub fn jitter(pos: &mut [[f64; 3]], amount: f64, seed: u64) {
    let mut rand = noise(seed);
    for p in pos {
        for x in p.iter_mut() {
            *x += amount * rand();
        }
    }
}

/// A closed, consistently oriented (outward) unit icosphere with `levels` subdivisions:
/// the blob demo's base mesh (`cactus_mesh::demo::icosphere`).
pub fn icosphere(levels: u32) -> Mesh {
    let m = cactus_mesh::demo::icosphere(levels);
    (m.positions, m.triangles)
}

/// A closed torus (genus 1) around the z axis: `nu` vertices around the z axis, `nv`
/// around the tube, radii `big` and `small`, oriented outward.
pub fn torus(nu: usize, nv: usize, big: f64, small: f64) -> Mesh {
    let mut pos = Vec::new();
    for i in 0..nu {
        let u = std::f64::consts::TAU * i as f64 / nu as f64;
        for j in 0..nv {
            let v = std::f64::consts::TAU * j as f64 / nv as f64;
            let r = big + small * v.cos();
            pos.push([r * u.cos(), r * u.sin(), small * v.sin()]);
        }
    }
    let id = |i: usize, j: usize| ((i % nu) * nv + j % nv) as u32;
    let mut tris = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (pos, tris)
}

/// A closed, irregular icosphere (3 levels, 642 vertices) stretched to an ellipsoid
/// (1 × 1.6 × 0.8) with every vertex jittered: the default suite's stand-in for the
/// small closed real meshes (knight, armadillo_1k).
pub fn lumpy_sphere() -> Mesh {
    let (mut pos, tris) = icosphere(3);
    for p in &mut pos {
        *p = [p[0], 1.6 * p[1], 0.8 * p[2]];
    }
    jitter(&mut pos, 0.02, 1);
    (pos, tris)
}

/// A jittered torus (genus 1, 32 × 12 vertices), longest along x.
pub fn lumpy_torus() -> Mesh {
    let (mut pos, tris) = torus(32, 12, 1.0, 0.35);
    for p in &mut pos {
        p[0] *= 1.5;
    }
    jitter(&mut pos, 0.02, 2);
    (pos, tris)
}

/// A jittered open tube (two boundary loops, 24 × 20 vertices), 2 wide and 3 long.
pub fn lumpy_tube() -> Mesh {
    let (mut pos, tris) = cylinder(24, 20, 3.0);
    jitter(&mut pos, 0.02, 3);
    (pos, tris)
}

/// Meshes generated here that cover what [`SMALL_REAL`] covers without the corpus:
/// closed and irregular, a closed box, genus 1, and one boundary loop.
pub fn small_generated() -> Vec<(&'static str, Mesh)> {
    let (a, at) = lumpy_sphere();
    let (b, bt) = demo("bar");
    let (c, ct) = lumpy_torus();
    let (d, dt) = demo("spiky-plane");
    vec![
        ("lumpy sphere", (a, at)),
        ("bar demo", (b, bt)),
        ("lumpy torus (genus 1)", (c, ct)),
        ("spiky-plane demo (boundary)", (d, dt)),
    ]
}

/// An open grid of `nx × ny` vertices over `[0, sx] × [0, sy]` at z = 0, with vertex index
/// `offset` for the first vertex.
pub fn grid(nx: usize, ny: usize, sx: f64, sy: f64, offset: u32) -> Mesh {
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
pub fn cylinder(nu: usize, nv: usize, h: f64) -> Mesh {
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

/// Asserts that `energy` never rises by more than a relative 1e-12 from one entry to the
/// next.
pub fn assert_monotone(label: &str, energy: &[f64]) {
    for (k, w) in energy.windows(2).enumerate() {
        assert!(
            w[1] <= w[0] * (1.0 + 1e-12),
            "{label}: energy rose at iteration {k}: {} -> {}",
            w[0],
            w[1]
        );
    }
}

/// Asserts that every constrained vertex of `s` is at its target in `cur`, bit for bit.
pub fn assert_targets_exact(label: &str, s: &cactus_arap::ArapSolver, cur: &[[f64; 3]]) {
    for (v, t) in s.targets() {
        assert_eq!(
            cur[v as usize].map(f64::to_bits),
            t.map(f64::to_bits),
            "{label}: vertex {v} is off its target"
        );
    }
}

/// Best rotation R maximising tr(Rᵀ M), by nalgebra's SVD with the reflection fix.
pub fn rotation(m: &nalgebra::Matrix3<f64>) -> nalgebra::Matrix3<f64> {
    let svd = m.svd(true, true);
    let u = svd.u.unwrap_or_default();
    let vt = svd.v_t.unwrap_or_default();
    let mut r = u * vt;
    if r.determinant() < 0.0 {
        let k = (0..3)
            .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
            .unwrap_or(2);
        let mut uf = u;
        for row in 0..3 {
            uf[(row, k)] = -uf[(row, k)];
        }
        r = uf * vt;
    }
    r
}
