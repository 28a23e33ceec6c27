//! A/B benchmark of two versions of the solver crate in one process: their iterations
//! alternate, so both see the same machine load (built and run by scripts/ab-bench.sh).
//!
//! usage: abbench MESH [ITERS] [spokes|rims|smooth] [swap]
//!
//! `smooth`: the smooth-rotations energy as `scripts/cgal-compare.sh sre` runs it
//! (smoothness 0.02, cotan-angle-clamped weights, the plain local-global iteration).
//!
//! Prints both medians and the geometric mean of the per-iteration time ratios B/A.
//! `swap` builds B's solver first: the one built second can get a luckier memory
//! placement, so run both orders and combine them (the script does).
use std::time::Instant;

macro_rules! make {
    ($c:ident, $mesh:expr, $energy:expr) => {{
        let referenced = cactus_mesh::referenced_mask($mesh);
        let cons = $c::protocol::benchmark_constraints(&$mesh.positions, Some(&referenced));
        let mut opts = $c::SolverOptions::default();
        match $energy {
            "rims" => opts.energy = $c::EnergyKind::SpokesAndRims,
            "smooth" => {
                opts.energy = $c::EnergyKind::SmoothRotations;
                opts.smoothness = 0.02;
                opts.weights = $c::WeightKind::CotanAngleClamped;
                opts.method = $c::Method::LocalGlobal;
            }
            _ => {}
        }
        let mut s = $c::ArapSolver::new(&$mesh.positions, &$mesh.triangles, &cons, &opts).unwrap();
        s.init_positions($c::Init::Rest);
        s
    }};
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = &args[1];
    let iters: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(40);
    let energy = args.get(3).map(String::as_str).unwrap_or("spokes");
    let bytes = std::fs::read(path).unwrap();
    let mesh = cactus_mesh::load_bytes(path, &bytes).unwrap().mesh;
    // `swap`: build B first (the one built second may get a luckier memory placement).
    let swap = args.iter().any(|s| s == "swap");
    let (mut sa, mut sb);
    if swap {
        sb = make!(b, &mesh, energy);
        sa = make!(a, &mesh, energy);
    } else {
        sa = make!(a, &mesh, energy);
        sb = make!(b, &mesh, energy);
    }
    let (mut ta, mut tb, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    let (mut ea, mut eb) = (0.0, 0.0);
    for k in 0..iters {
        // Alternate which goes first. (Two solver types, so a macro, not a closure.)
        macro_rules! timed {
            ($s:expr) => {{
                let t = Instant::now();
                let e = $s.iterate().unwrap().energy;
                (t.elapsed().as_secs_f64() * 1e3, e)
            }};
        }
        let (x, y);
        if k % 2 == 0 {
            (x, ea) = timed!(sa);
            (y, eb) = timed!(sb);
        } else {
            (y, eb) = timed!(sb);
            (x, ea) = timed!(sa);
        }
        ta.push(x);
        tb.push(y);
        ratios.push(y / x);
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (ma, mb) = (med(&mut ta.clone()), med(&mut tb.clone()));
    let mina = ta.iter().cloned().fold(f64::INFINITY, f64::min);
    let minb = tb.iter().cloned().fold(f64::INFINITY, f64::min);
    let gm = (ratios.iter().map(|r| r.ln()).sum::<f64>() / ratios.len() as f64).exp();
    println!(
        "A med {ma:.2} min {mina:.2} | B med {mb:.2} min {minb:.2} | B/A geomean {gm:.3} median {:.3} | energies {ea:.6e} {eb:.6e}",
        med(&mut ratios)
    );
}
