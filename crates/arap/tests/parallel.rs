//! With the `parallel` feature, results are bitwise the same for any thread count.
//! Run with `cargo test -p cactus-arap --features parallel --test parallel`.
#![cfg(feature = "parallel")]

mod common;

use cactus_arap::protocol::benchmark_constraints;
use cactus_arap::{ArapSolver, EnergyKind, Init, SolverOptions};
use common::*;

fn run(threads: usize, energy: EnergyKind) -> (Vec<[f64; 3]>, Vec<f64>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let (rest, tris) = load("real/camelhead_11381_boundary.off");
        let cons = benchmark_constraints(&rest, None);
        let opts = SolverOptions {
            energy,
            ..SolverOptions::default()
        };
        let mut s = ArapSolver::new(&rest, &tris, &cons, &opts).expect("setup");
        let mut cur = s.init_positions(Init::Rest);
        let rep = s.solve(&mut cur, 8, 0.0).expect("solve");
        (cur, rep.energy)
    })
}

#[test]
fn thread_count_does_not_change_results() {
    for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
        let (a, ea) = run(1, energy);
        for t in [2, 3, 5] {
            let (b, eb) = run(t, energy);
            assert_eq!(a, b, "{t} threads");
            let bits = |e: &[f64]| e.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&ea), bits(&eb));
        }
    }
}
