//! Picking benchmark: BVH build, refit and raycast on ~1M-triangle meshes.
//!
//! Run: `cargo run --release -p cactus-pick --example pick_bench [-- RAYS]`
//!
//! Meshes: a procedural bumpy torus of 1,000,000 triangles, and, when
//! readable, `../shared/meshes/ladder/arm_1m.ply.gz` (2,000,000 triangles).
//! For each: build time, adjacency build, refit time after a twist
//! deformation, pick time (mean / p99 / max over RAYS rays aimed at random
//! surface points from random directions, default 10,000), and a brush query.

use std::io::Read;
use std::time::Instant;

use cactus_pick::{Bvh, Hit, Ray, VertexAdjacency, brush_region};

type Mesh = (Vec<[f32; 3]>, Vec<[u32; 3]>);

fn main() {
    let rays: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let torus = bumpy_torus(1000, 500);
    run("bumpy torus (procedural)", &torus, rays);
    let arm = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/meshes/ladder/arm_1m.ply.gz"
    );
    match load_ply_gz(arm) {
        Ok(mesh) => run("arm_1m.ply.gz", &mesh, rays),
        Err(e) => println!("\nskipping arm_1m.ply.gz: {e}"),
    }
}

fn run(name: &str, (rest_pos, tris): &Mesh, n_rays: usize) {
    println!(
        "\n== {name}: {} vertices, {} triangles",
        rest_pos.len(),
        tris.len()
    );
    let mut build_ms = Vec::new();
    let mut bvh = None;
    let cpu0 = cpu_ms();
    for _ in 0..RUNS {
        let t = Instant::now();
        let b = Bvh::build(rest_pos, tris).expect("valid mesh");
        build_ms.push(ms(t));
        bvh = Some(b);
    }
    let build_cpu = cpu_ms().map(|c| (c - cpu0.unwrap_or(0.0)) / RUNS as f64);
    let Some(mut bvh) = bvh else { return };
    println!(
        "build:      min {} ms wall, {} ms CPU per build ({RUNS} runs, wall: {}), {} nodes, SAH cost {:.1}",
        fmt(min(&build_ms)),
        build_cpu.map_or("?".into(), |c| format!("{c:.0}")),
        list(&build_ms),
        bvh.node_count(),
        bvh.sah_cost()
    );

    let t = Instant::now();
    let adj = VertexAdjacency::new(rest_pos.len(), tris).expect("valid mesh");
    println!("adjacency:  {} ms ({} edges)", fmt(ms(t)), adj.edge_count());

    let mut rng = Rng(42);
    let rest_rays = aimed_rays(&mut rng, rest_pos, tris, n_rays);
    let rest_stats = pick_stats(&bvh, rest_pos, &rest_rays);
    println!("pick (rest, fresh build): {rest_stats}");

    // Twist about the longest axis by up to 90 degrees: a large smooth deformation.
    let cur_pos = twist(rest_pos);
    let mut refit_ms = Vec::new();
    for _ in 0..RUNS {
        let t = Instant::now();
        bvh.refit(&cur_pos).expect("same vertex count");
        refit_ms.push(ms(t));
    }
    println!(
        "refit:      min {} ms wall ({RUNS} runs: {}), quality ratio after twist {:.2}, needs_rebuild = {}",
        fmt(min(&refit_ms)),
        list(&refit_ms),
        bvh.quality_ratio(),
        bvh.needs_rebuild()
    );
    let cur_rays = aimed_rays(&mut rng, &cur_pos, tris, n_rays);
    println!(
        "pick (deformed, refitted): {}",
        pick_stats(&bvh, &cur_pos, &cur_rays)
    );
    let rebuilt = Bvh::build(&cur_pos, tris).expect("valid mesh");
    println!(
        "pick (deformed, rebuilt):  {}",
        pick_stats(&rebuilt, &cur_pos, &cur_rays)
    );

    // Brush of radius 2% of the bounding-box diagonal at a few hits.
    let diag = diagonal(&cur_pos);
    let hits: Vec<Hit> = cur_rays
        .iter()
        .take(100)
        .filter_map(|r| rebuilt.raycast(&cur_pos, r).ok().flatten())
        .collect();
    let t = Instant::now();
    let mut total = 0;
    for h in &hits {
        total += brush_region(&cur_pos, &adj, h, 0.02 * diag)
            .expect("ok")
            .len();
    }
    let per = ms(t) / hits.len().max(1) as f64;
    println!(
        "brush r = 2% diag: {} ms per stroke sample, {} vertices on average",
        fmt(per),
        total / hits.len().max(1)
    );
}

/// "mean / p99 / p99.9 / max" of raycast times plus the hit rate. Each ray
/// is cast 3 times: the statistics use the first cast; the "warm max"
/// is the slowest ray when each takes its fastest cast, which removes
/// spikes from the OS preempting the benchmark on a busy machine.
fn pick_stats(bvh: &Bvh, pos: &[[f32; 3]], rays: &[Ray]) -> String {
    let mut times = Vec::with_capacity(rays.len());
    let mut worst_min3 = 0.0f64;
    let mut hits = 0usize;
    for r in rays {
        let mut best = f64::INFINITY;
        for rep in 0..3 {
            let t = Instant::now();
            let h = bvh.raycast(pos, r).expect("positions match");
            let dt = ms(t);
            if rep == 0 {
                times.push(dt);
                hits += usize::from(h.is_some());
            }
            best = best.min(dt);
        }
        worst_min3 = worst_min3.max(best);
    }
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
    times.sort_by(f64::total_cmp);
    let p99 = times.get(times.len() * 99 / 100).copied().unwrap_or(0.0);
    let p999 = times.get(times.len() * 999 / 1000).copied().unwrap_or(0.0);
    let max = times.last().copied().unwrap_or(0.0);
    format!(
        "mean {} ms, p99 {} ms, p99.9 {} ms, max {} ms, warm max (min of 3 casts) {} ms over {} rays ({:.1}% hit)",
        fmt(mean),
        fmt(p99),
        fmt(p999),
        fmt(max),
        fmt(worst_min3),
        rays.len(),
        100.0 * hits as f64 / rays.len().max(1) as f64
    )
}

/// Timed repetitions of build and refit.
const RUNS: usize = 5;

/// CPU time (user + system) of this process so far, from `/proc/self/stat`
/// (Linux; 10 ms resolution, USER_HZ = 100). Unlike wall time it does not
/// count time spent waiting for a core on a busy machine.
fn cpu_ms() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = after.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) * 10.0)
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}
fn fmt(x: f64) -> String {
    format!("{x:.4}")
}
fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}
fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.1}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Torus in the xy plane with bumps: `nu * nv * 2` triangles.
fn bumpy_torus(nu: u32, nv: u32) -> Mesh {
    let (big_r, small_r) = (1.0f32, 0.35f32);
    let mut pos = Vec::with_capacity((nu * nv) as usize);
    for i in 0..nu {
        let u = std::f32::consts::TAU * i as f32 / nu as f32;
        for j in 0..nv {
            let v = std::f32::consts::TAU * j as f32 / nv as f32;
            let r = small_r
                * (1.0
                    + 0.15 * (7.0 * u).sin() * (5.0 * v).sin()
                    + 0.03 * (41.0 * u).sin() * (29.0 * v).cos());
            pos.push([
                (big_r + r * v.cos()) * u.cos(),
                (big_r + r * v.cos()) * u.sin(),
                r * v.sin(),
            ]);
        }
    }
    let idx = |i: u32, j: u32| (i % nu) * nv + (j % nv);
    let mut tris = Vec::with_capacity((2 * nu * nv) as usize);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    }
    (pos, tris)
}

/// Twist about the longest bounding-box axis, 0 to 90 degrees along it.
fn twist(pos: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let (lo, hi) = bounds(pos);
    let ext = [0, 1, 2].map(|k| hi[k] - lo[k]);
    let ax = (0..3)
        .max_by(|&a, &b| ext[a].total_cmp(&ext[b]))
        .unwrap_or(0);
    let (p, q) = ((ax + 1) % 3, (ax + 2) % 3);
    let c = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
    pos.iter()
        .map(|x| {
            let s = (x[ax] - lo[ax]) / ext[ax].max(f32::MIN_POSITIVE);
            let (sn, cs) = (s * std::f32::consts::FRAC_PI_2).sin_cos();
            let (dp, dq) = (x[p] - c[p], x[q] - c[q]);
            let mut y = *x;
            y[p] = c[p] + cs * dp - sn * dq;
            y[q] = c[q] + sn * dp + cs * dq;
            y
        })
        .collect()
}

fn bounds(pos: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for x in pos {
        for k in 0..3 {
            lo[k] = lo[k].min(x[k]);
            hi[k] = hi[k].max(x[k]);
        }
    }
    (lo, hi)
}

fn diagonal(pos: &[[f32; 3]]) -> f32 {
    let (lo, hi) = bounds(pos);
    ((0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f32>()).sqrt()
}

/// Rays from random points on a sphere of twice the bounding radius, aimed at
/// random points on random triangles (what a user clicking on the mesh does).
fn aimed_rays(rng: &mut Rng, pos: &[[f32; 3]], tris: &[[u32; 3]], n: usize) -> Vec<Ray> {
    let (lo, hi) = bounds(pos);
    let c = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
    let r = diagonal(pos);
    (0..n)
        .map(|_| {
            let d = rng.unit();
            let origin = [0, 1, 2].map(|k| c[k] + r * d[k]);
            let t = tris[rng.index(tris.len())];
            let (mut u, mut v) = (rng.f32(), rng.f32());
            if u + v > 1.0 {
                u = 1.0 - u;
                v = 1.0 - v;
            }
            let [a, b, cc] = t.map(|i| pos[i as usize]);
            let target = [0, 1, 2].map(|k| a[k] + u * (b[k] - a[k]) + v * (cc[k] - a[k]));
            Ray::between(origin, target)
        })
        .collect()
}

/// SplitMix64.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn f32(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn index(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn unit(&mut self) -> [f32; 3] {
        loop {
            let v = [0, 1, 2].map(|_| 2.0 * self.f32() - 1.0);
            let l2: f32 = v.iter().map(|x| x * x).sum();
            if l2 > 1e-4 && l2 <= 1.0 {
                let l = l2.sqrt();
                return v.map(|x| x / l);
            }
        }
    }
}

/// Reads the binary little-endian PLY layout of the shared ladder meshes
/// (double x, y, z; uchar-counted int triangle lists) from a gzip file.
fn load_ply_gz(path: &str) -> Result<Mesh, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{path}: {e}"))?;
    let mut bytes = Vec::new();
    flate2::read::GzDecoder::new(file)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{path}: {e}"))?;
    let end = b"end_header\n";
    let header_len = bytes
        .windows(end.len())
        .position(|w| w == end)
        .ok_or("no end_header")?
        + end.len();
    let header = std::str::from_utf8(&bytes[..header_len]).map_err(|e| e.to_string())?;
    let count = |elem: &str| -> Result<usize, String> {
        header
            .lines()
            .find_map(|l| l.strip_prefix(&format!("element {elem} ")))
            .and_then(|n| n.trim().parse().ok())
            .ok_or(format!("no element {elem}"))
    };
    let expected = "format binary_little_endian 1.0";
    if !header.contains(expected)
        || !header.contains("property double x\nproperty double y\nproperty double z\nelement face")
        || !header.contains("property list uchar int vertex_indices")
    {
        return Err("unexpected PLY layout".into());
    }
    let (nv, nf) = (count("vertex")?, count("face")?);
    let mut at = header_len;
    let mut take = |n: usize| -> Result<&[u8], String> {
        let s = bytes.get(at..at + n).ok_or("truncated PLY")?;
        at += n;
        Ok(s)
    };
    let mut pos = Vec::with_capacity(nv);
    for _ in 0..nv {
        let b = take(24)?;
        let f =
            |i: usize| f64::from_le_bytes(b[8 * i..8 * i + 8].try_into().unwrap_or([0; 8])) as f32;
        pos.push([f(0), f(1), f(2)]);
    }
    let mut tris = Vec::with_capacity(nf);
    for _ in 0..nf {
        let b = take(13)?;
        if b[0] != 3 {
            return Err("non-triangle face".into());
        }
        let g = |i: usize| u32::from_le_bytes(b[1 + 4 * i..5 + 4 * i].try_into().unwrap_or([0; 4]));
        tris.push([g(0), g(1), g(2)]);
    }
    Ok((pos, tris))
}
