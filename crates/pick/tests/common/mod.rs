//! Helpers shared by the integration tests: mesh loading and generation, a
//! deterministic RNG, and brute-force reference queries.
//!
//! Tests that read the real-mesh corpus (the "corpus suite") get its directory from
//! [`corpus`]: `CACTUS_MESHES` (a relative path is taken from the repository root), by
//! default `../shared/meshes` beside the repository. A clone without it still passes:
//! those tests print one line saying they were skipped, and what they check is also
//! checked on meshes generated here ([`bumpy_sphere`], [`uv_sphere`]).
#![allow(dead_code)]

use std::path::Path;

use cactus_pick::{Ray, intersect_triangle};

#[allow(unused_imports)] // not every test binary reads the corpus
pub use cactus_testdata::corpus;

/// Minimal OFF reader (triangles only, no comments inside the data) of `rel` in the
/// corpus directory `dir` (from [`corpus`]).
pub fn load_off(dir: &Path, rel: &str) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let path = dir.join(rel);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("test mesh {} not readable: {e}", path.display()));
    let mut tok = text.split_whitespace();
    assert_eq!(tok.next(), Some("OFF"));
    let mut num = || tok.next().expect("more tokens");
    let nv: usize = num().parse().expect("vertex count");
    let nf: usize = num().parse().expect("face count");
    let _ne = num();
    let mut pos = Vec::with_capacity(nv);
    for _ in 0..nv {
        let p = [0, 1, 2].map(|_| num().parse::<f32>().expect("coordinate"));
        pos.push(p);
    }
    let mut tris = Vec::with_capacity(nf);
    for _ in 0..nf {
        let k: usize = num().parse().expect("face size");
        assert_eq!(k, 3, "test meshes are triangle meshes");
        tris.push([0, 1, 2].map(|_| num().parse::<u32>().expect("index")));
    }
    (pos, tris)
}

/// SplitMix64: small deterministic RNG.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }
    /// Uniform index in 0..n.
    pub fn index(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// Uniform direction on the unit sphere.
    pub fn unit(&mut self) -> [f32; 3] {
        loop {
            let v = [
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            ];
            let l2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            if l2 > 1e-4 && l2 <= 1.0 {
                let l = l2.sqrt();
                return v.map(|x| x / l);
            }
        }
    }
}

/// Axis-aligned bounds (min, max) of the points.
pub fn bounds(pos: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in pos {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// A random point on a random triangle.
pub fn random_surface_point(rng: &mut Rng, pos: &[[f32; 3]], tris: &[[u32; 3]]) -> [f32; 3] {
    let t = tris[rng.index(tris.len())];
    let (mut u, mut v) = (rng.f32(), rng.f32());
    if u + v > 1.0 {
        u = 1.0 - u;
        v = 1.0 - v;
    }
    let [a, b, c] = t.map(|i| pos[i as usize]);
    [0, 1, 2].map(|k| a[k] + u * (b[k] - a[k]) + v * (c[k] - a[k]))
}

/// `n` rays: half from outside the bounding box aimed at random surface
/// points, half with random origin inside the box and random direction.
pub fn random_rays(rng: &mut Rng, pos: &[[f32; 3]], tris: &[[u32; 3]], n: usize) -> Vec<Ray> {
    let (lo, hi) = bounds(pos);
    let center = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
    let diag = ((0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f32>()).sqrt();
    (0..n)
        .map(|i| {
            if i % 2 == 0 {
                let d = rng.unit();
                let origin = [0, 1, 2].map(|k| center[k] + 1.5 * diag * d[k]);
                let target = random_surface_point(rng, pos, tris);
                Ray::between(origin, target)
            } else {
                let origin = [0, 1, 2].map(|k| rng.range(lo[k], hi[k]));
                Ray::new(origin, rng.unit())
            }
        })
        .collect()
}

/// Nearest hit by testing every triangle: (triangle index, t).
pub fn brute_force(
    pos: &[[f32; 3]],
    tris: &[[u32; 3]],
    ray: &Ray,
    t_max: f32,
) -> Option<(u32, f32)> {
    let mut best: Option<(u32, f32)> = None;
    let mut best_t = t_max;
    for (i, t) in tris.iter().enumerate() {
        let [a, b, c] = t.map(|v| pos[v as usize]);
        if let Some(h) = intersect_triangle(ray.origin, ray.dir, a, b, c, 0.0, best_t) {
            best_t = h.t;
            best = Some((i as u32, h.t));
        }
    }
    best
}

/// Regular UV sphere of `radius` at the origin: `rings` latitude bands and
/// `segments` longitudes, poles as single vertices. Closed, outward winding.
pub fn uv_sphere(radius: f32, rings: u32, segments: u32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let mut pos = vec![[0.0, 0.0, radius]];
    for r in 1..rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let phi = 2.0 * std::f32::consts::PI * s as f32 / segments as f32;
            pos.push([
                radius * theta.sin() * phi.cos(),
                radius * theta.sin() * phi.sin(),
                radius * theta.cos(),
            ]);
        }
    }
    let south = pos.len() as u32;
    pos.push([0.0, 0.0, -radius]);
    let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
    let mut tris = Vec::new();
    for s in 0..segments {
        tris.push([0, ring(1, s), ring(1, s + 1)]);
        tris.push([south, ring(rings - 1, s + 1), ring(rings - 1, s)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            let (a, b, c, d) = (
                ring(r, s),
                ring(r, s + 1),
                ring(r + 1, s),
                ring(r + 1, s + 1),
            );
            tris.push([a, c, d]);
            tris.push([a, d, b]);
        }
    }
    (pos, tris)
}

/// A closed, non-convex, irregular surface: a [`uv_sphere`] of radius 1 (`rings` ×
/// `segments`) with the radius modulated by bumps (±30 %) and every vertex but the poles
/// jittered, so rays from outside can cross it several times and triangles differ in
/// size and shape. The default suite's stand-in for bunny_3k.
pub fn bumpy_sphere(rings: u32, segments: u32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let (mut pos, tris) = uv_sphere(1.0, rings, segments);
    let mut rng = Rng(0xB0B);
    let last = pos.len() - 1;
    for (i, p) in pos.iter_mut().enumerate() {
        let theta = p[2].clamp(-1.0, 1.0).acos();
        let phi = p[1].atan2(p[0]);
        let r = 1.0 + 0.3 * (3.0 * theta).sin() * (5.0 * phi).cos();
        let jitter = if i == 0 || i == last { 0.0 } else { 0.01 };
        *p = [0, 1, 2].map(|k| r * p[k] + jitter * rng.range(-1.0, 1.0));
    }
    (pos, tris)
}

/// A closed thin slab: square `[-half, half]²` in x, y, thickness `thickness`
/// centred on z = 0, with an `n × n` quad grid on the top and the bottom joined
/// by one strip of side quads. Returns (positions, triangles, number of top
/// vertices); top vertices come first, then the bottom ones in the same order.
pub fn thin_slab(half: f32, thickness: f32, n: u32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>, usize) {
    let m = n + 1;
    let mut pos = Vec::new();
    for z in [0.5 * thickness, -0.5 * thickness] {
        for i in 0..m {
            for j in 0..m {
                let x = -half + 2.0 * half * i as f32 / n as f32;
                let y = -half + 2.0 * half * j as f32 / n as f32;
                pos.push([x, y, z]);
            }
        }
    }
    let top = |i: u32, j: u32| i * m + j;
    let bot = |i: u32, j: u32| m * m + i * m + j;
    let mut tris = Vec::new();
    for i in 0..n {
        for j in 0..n {
            tris.push([top(i, j), top(i + 1, j), top(i + 1, j + 1)]);
            tris.push([top(i, j), top(i + 1, j + 1), top(i, j + 1)]);
            tris.push([bot(i, j), bot(i + 1, j + 1), bot(i + 1, j)]);
            tris.push([bot(i, j), bot(i, j + 1), bot(i + 1, j + 1)]);
        }
    }
    // Perimeter walk of grid coordinates, counter-clockwise.
    let mut perim = Vec::new();
    for i in 0..n {
        perim.push((i, 0));
    }
    for j in 0..n {
        perim.push((n, j));
    }
    for i in (1..=n).rev() {
        perim.push((i, n));
    }
    for j in (1..=n).rev() {
        perim.push((0, j));
    }
    for k in 0..perim.len() {
        let (pi, pj) = perim[k];
        let (qi, qj) = perim[(k + 1) % perim.len()];
        let (a, b) = (top(pi, pj), top(qi, qj));
        let (c, d) = (bot(qi, qj), bot(pi, pj));
        tris.push([a, d, c]);
        tris.push([a, c, b]);
    }
    (pos, tris, (m * m) as usize)
}

/// Euclidean distance.
pub fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}
