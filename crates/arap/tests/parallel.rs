//! With the `parallel` feature, results are bitwise the same for any thread count: on a
//! real mesh (the corpus suite, skipped without the corpus; see `common::corpus`) and on
//! a demo model generated in code (always), each several chunks of the local step long.
//! Run with `cargo test -p cactus-arap --features parallel --test parallel`.
#![cfg(feature = "parallel")]

mod common;

use cactus_arap::protocol::benchmark_constraints;
use cactus_arap::{ArapSolver, EnergyKind, Init, SolverOptions, StopRule};
use common::*;

fn run(mesh: &Mesh, threads: usize, energy: EnergyKind) -> (Vec<[f64; 3]>, Vec<f64>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let (rest, tris) = mesh;
        let cons = benchmark_constraints(rest, None);
        let opts = SolverOptions {
            energy,
            ..SolverOptions::default()
        };
        let mut s = ArapSolver::new(rest, tris, &cons, &opts).expect("setup");
        let mut cur = s.init_positions(Init::Rest);
        let rep = s
            .solve(&mut cur, &StopRule::energy_change(8, 0.0))
            .expect("solve");
        (cur, rep.energy)
    })
}

#[test]
fn thread_count_does_not_change_results() {
    let Some(dir) = corpus() else { return };
    check_thread_count(&load(&dir, "real/camelhead_11381_boundary.off"));
}

/// The spiky plane (6561 vertices, a boundary) spans four chunks.
#[test]
fn thread_count_does_not_change_results_on_the_spiky_plane_demo() {
    check_thread_count(&demo("spiky-plane"));
}

fn check_thread_count(mesh: &Mesh) {
    for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
        let (a, ea) = run(mesh, 1, energy);
        for t in [2, 3, 5] {
            let (b, eb) = run(mesh, t, energy);
            assert_eq!(a, b, "{t} threads");
            let bits = |e: &[f64]| e.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&ea), bits(&eb));
        }
    }
}
