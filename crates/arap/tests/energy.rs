//! Monotone energy, rigid invariance, exact constraints and convergence: on real meshes
//! (the corpus suite, skipped without the corpus; see `common::corpus`) and on meshes
//! generated in code (always).

mod common;

use cactus_arap::protocol::benchmark_constraints;
use cactus_arap::{
    ArapSolver, ConstraintSet, EnergyKind, Handle, Init, Method, RigidTransform, SolverOptions,
    StopRule, WeightKind,
};
use common::*;

fn options(energy: EnergyKind, weights: WeightKind) -> SolverOptions {
    SolverOptions {
        energy,
        weights,
        ..SolverOptions::default()
    }
}

#[test]
fn energy_never_increases_on_real_meshes() {
    let Some(dir) = corpus() else { return };
    for mesh in SMALL_REAL {
        check_energy_never_increases(mesh, load(&dir, mesh));
    }
}

#[test]
fn energy_never_increases_on_generated_meshes() {
    for (mesh, m) in small_generated() {
        check_energy_never_increases(mesh, m);
    }
}

/// 25 iterations under the benchmark constraints, both energies, clamped cotangent and
/// uniform weights: the energy never rises and at least halves.
fn check_energy_never_increases(mesh: &str, (rest, tris): Mesh) {
    let cons = benchmark_constraints(&rest, None);
    for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
        for weights in [WeightKind::CotanClamped, WeightKind::Uniform] {
            let mut s = ArapSolver::new(&rest, &tris, &cons, &options(energy, weights))
                .unwrap_or_else(|e| panic!("{mesh}: {e}"));
            let mut cur = s.init_positions(Init::Rest);
            let report = s
                .solve(&mut cur, &StopRule::energy_change(25, 0.0))
                .expect("solve");
            let e = &report.energy;
            assert_eq!(e.len(), 26);
            for k in 1..e.len() {
                assert!(
                    e[k] <= e[k - 1] + 1e-10 * e[0],
                    "{mesh} {energy:?} {weights:?}: energy rose at iteration {k}: {} -> {}",
                    e[k - 1],
                    e[k]
                );
            }
            assert!(e[25] < 0.5 * e[0], "{mesh}: energy barely decreased: {e:?}");
            assert!(cur.iter().flatten().all(|x| x.is_finite()));
        }
    }
}

/// Every constraint moved by one rigid motion: the rigidly moved mesh is a fixed point
/// with zero energy, and a solve from rest converges to it.
#[test]
fn rigid_motion_of_all_constraints_gives_that_motion() {
    let Some(dir) = corpus() else { return };
    for mesh in ["real/armadillo_1k.off", "real/camelhead_11381_boundary.off"] {
        check_rigid_motion(mesh, load(&dir, mesh));
    }
}

/// The same on a closed mesh and on one with a boundary, generated in code.
#[test]
fn rigid_motion_of_all_constraints_gives_that_motion_on_generated_meshes() {
    check_rigid_motion("lumpy sphere", lumpy_sphere());
    check_rigid_motion("lumpy tube (boundary)", lumpy_tube());
}

fn check_rigid_motion(mesh: &str, (rest, tris): Mesh) {
    let proto = benchmark_constraints(&rest, None);
    let rotation = RigidTransform::rotation_from_axis_degrees([1.0, 2.0, 0.5], 40.0).unwrap();
    let motion = RigidTransform {
        rotation,
        translation: [0.3, -0.2, 0.1],
        pivot: Some([0.1, 0.2, 0.3]),
    };
    let cons = ConstraintSet {
        static_vertices: vec![],
        handles: vec![
            Handle {
                vertices: proto.static_vertices.clone(),
                transform: motion,
            },
            Handle {
                vertices: proto.handles[0].vertices.clone(),
                transform: motion,
            },
        ],
    };
    let expected: Vec<[f64; 3]> = rest
        .iter()
        .map(|&p| motion.apply([0.1, 0.2, 0.3], p))
        .collect();
    let ext = extent(&rest);
    for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
        let mut s = ArapSolver::new(
            &rest,
            &tris,
            &cons,
            &options(energy, WeightKind::CotanClamped),
        )
        .expect("setup");
        let at_rest = s.energy(&rest).expect("energy");
        // Fixed point.
        let mut cur = expected.clone();
        let st = s.step(&mut cur).expect("step");
        assert!(
            max_dist(&cur, &expected) < 1e-10 * ext,
            "{mesh}: moved off the rigid motion"
        );
        let moved_energy = {
            // Energy of a non-rigid shape, to scale "about zero".
            let mut stretched = rest.clone();
            stretched.iter_mut().for_each(|p| p[0] *= 1.1);
            s.energy(&stretched).expect("energy")
        };
        assert!(
            at_rest.abs() < 1e-12 * moved_energy,
            "rest energy {at_rest}"
        );
        assert!(
            st.energy.abs() < 1e-12 * moved_energy,
            "{mesh}: energy {} vs {moved_energy}",
            st.energy
        );
        assert!(st.rms_edge_error < 1e-10);
        // From rest, the solve converges to the motion.
        let mut cur = s.init_positions(Init::Rest);
        let rep = s
            .solve(&mut cur, &StopRule::energy_change(300, 1e-14))
            .expect("solve");
        let last = rep.energy[rep.energy.len() - 1];
        assert!(
            last < 1e-6 * rep.energy[0],
            "{mesh} {energy:?}: final energy {last} vs {}",
            rep.energy[0]
        );
        assert!(
            max_dist(&cur, &expected) < 1e-2 * ext,
            "{mesh}: {} off",
            max_dist(&cur, &expected) / ext
        );
    }
}

#[test]
fn constraints_are_met_exactly() {
    let Some(dir) = corpus() else { return };
    check_constraints_are_met_exactly(load(&dir, "real/bar1_722.off"));
}

#[test]
fn constraints_are_met_exactly_on_the_bar_demo() {
    check_constraints_are_met_exactly(demo("bar"));
}

fn check_constraints_are_met_exactly((rest, tris): Mesh) {
    let cons = benchmark_constraints(&rest, None);
    let mut s = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("setup");
    let mut cur = s.init_positions(Init::Laplacian);
    s.solve(&mut cur, &StopRule::energy_change(10, 0.0))
        .expect("solve");
    let h = &cons.handles[0];
    let mut centroid = [0.0; 3];
    for &v in &h.vertices {
        for k in 0..3 {
            centroid[k] += rest[v as usize][k] / h.vertices.len() as f64;
        }
    }
    let targets: Vec<(u32, [f64; 3])> = s.targets().collect();
    assert_eq!(targets.len(), h.vertices.len() + cons.static_vertices.len());
    for (v, t) in targets {
        let got = cur[v as usize];
        for k in 0..3 {
            assert_eq!(got[k].to_bits(), t[k].to_bits(), "constrained vertex {v}");
        }
        if cons.static_vertices.contains(&v) {
            assert_eq!(t, rest[v as usize], "static vertex {v}");
        } else {
            let want = h.transform.apply(centroid, rest[v as usize]);
            assert!(max_dist(&[t], &[want]) < 1e-12, "handle target of {v}");
        }
    }
    // The handle really moved.
    assert!(max_dist(&cur, &rest) > 0.05 * extent(&rest));
}

/// Moving a handle only changes the right-hand side: a solver whose handle was moved
/// after setup gives bitwise the same iterates as one set up with the new transform.
#[test]
fn moving_a_handle_matches_a_fresh_setup() {
    let Some(dir) = corpus() else { return };
    check_moving_a_handle_matches_a_fresh_setup(load(&dir, "real/armadillo_1k.off"));
}

#[test]
fn moving_a_handle_matches_a_fresh_setup_on_a_generated_mesh() {
    check_moving_a_handle_matches_a_fresh_setup(lumpy_sphere());
}

fn check_moving_a_handle_matches_a_fresh_setup((rest, tris): Mesh) {
    let cons = benchmark_constraints(&rest, None);
    let mut moved = cons.clone();
    moved.handles[0].transform.translation[0] += 0.2;
    let opts = SolverOptions::default();
    let mut a = ArapSolver::new(&rest, &tris, &cons, &opts).expect("setup");
    let nnz = a.factor_nnz();
    a.set_handle_transforms(&[moved.handles[0].transform])
        .expect("move");
    assert_eq!(a.factor_nnz(), nnz);
    let mut b = ArapSolver::new(&rest, &tris, &moved, &opts).expect("setup");
    let mut ca = a.init_positions(Init::Rest);
    let mut cb = b.init_positions(Init::Rest);
    for _ in 0..3 {
        let sa = a.step(&mut ca).expect("step");
        let sb = b.step(&mut cb).expect("step");
        assert_eq!(sa.energy.to_bits(), sb.energy.to_bits());
    }
    assert_eq!(ca, cb);
}

/// Warm start: after the handle moves, the energy reported before the next step is the
/// new problem's (targets written first), and the iteration continues decreasing.
#[test]
fn warm_start_after_handle_move() {
    let Some(dir) = corpus() else { return };
    check_warm_start_after_handle_move(load(&dir, "real/armadillo_1k.off"));
}

#[test]
fn warm_start_after_handle_move_on_a_generated_mesh() {
    check_warm_start_after_handle_move(lumpy_sphere());
}

fn check_warm_start_after_handle_move((rest, tris): Mesh) {
    let cons = benchmark_constraints(&rest, None);
    let mut s = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("setup");
    let mut cur = s.init_positions(Init::Rest);
    let first = s
        .solve(&mut cur, &StopRule::energy_change(10, 0.0))
        .expect("solve");
    let mut t = cons.handles[0].transform;
    t.translation[1] += 0.05;
    s.set_handle_transforms(&[t]).expect("move");
    let st = s.step(&mut cur).expect("step");
    assert!(
        st.energy_before > first.energy[10],
        "new targets should raise the energy"
    );
    let st2 = s.step(&mut cur).expect("step");
    assert!(st2.energy_before == st.energy, "cached rotations reused");
    assert!(st2.energy <= st.energy * (1.0 + 1e-12));
}

#[test]
fn laplacian_init_solves_the_laplacian_system() {
    let Some(dir) = corpus() else { return };
    check_laplacian_init(load(&dir, "real/decimated-knight.off"));
}

#[test]
fn laplacian_init_solves_the_laplacian_system_on_a_generated_mesh() {
    check_laplacian_init(lumpy_sphere());
}

fn check_laplacian_init((rest, tris): Mesh) {
    let cons = benchmark_constraints(&rest, None);
    let mut s = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("setup");
    let x = s.init_positions(Init::Laplacian);
    let (off, nbr, w) = s.weights();
    let roles = s.roles().to_vec();
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for i in 0..rest.len() {
        if !roles[i].is_free() {
            continue;
        }
        for d in 0..3 {
            let mut lhs = 0.0;
            let mut rhs = 0.0;
            for k in off[i]..off[i + 1] {
                let j = nbr[k] as usize;
                lhs += w[k] * (x[i][d] - x[j][d]);
                rhs += w[k] * (rest[i][d] - rest[j][d]);
                scale = scale.max((w[k] * (rest[i][d] - rest[j][d])).abs());
            }
            worst = worst.max((lhs - rhs).abs());
        }
    }
    assert!(
        worst < 1e-9 * scale,
        "Laplacian residual {worst} (scale {scale})"
    );
    assert!(max_dist(&x, &rest) > 0.01 * extent(&rest));
}

#[test]
fn solve_stops_at_tolerance() {
    let Some(dir) = corpus() else { return };
    check_solve_stops_at_tolerance(load(&dir, "real/decimated-knight.off"));
}

#[test]
fn solve_stops_at_tolerance_on_a_generated_mesh() {
    check_solve_stops_at_tolerance(lumpy_sphere());
}

fn check_solve_stops_at_tolerance((rest, tris): Mesh) {
    let cons = benchmark_constraints(&rest, None);
    let mut s = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("setup");
    let mut cur = s.init_positions(Init::Rest);
    let rep = s
        .solve(&mut cur, &StopRule::energy_change(1000, 1e-4))
        .expect("solve");
    assert!(rep.converged);
    assert!(rep.iterations < 1000);
    let n = rep.energy.len();
    assert_eq!(n, rep.iterations + 1);
    assert!((rep.energy[n - 1] - rep.energy[n - 2]).abs() <= 1e-4 * rep.energy[n - 1]);
    assert!((rep.energy[n - 2] - rep.energy[n - 3]).abs() > 1e-4 * rep.energy[n - 2]);
    assert_eq!(rep.iteration_ms.len(), rep.iterations);
}

#[test]
fn synthetic_cylinder_bends_and_stays_finite() {
    let (rest, tris) = cylinder(24, 30, 6.0);
    let cons = benchmark_constraints(&rest, None);
    assert!(!cons.static_vertices.is_empty() && !cons.handles[0].vertices.is_empty());
    for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
        let mut s = ArapSolver::new(&rest, &tris, &cons, &options(energy, WeightKind::Cotan))
            .expect("setup");
        let mut cur = s.init_positions(Init::Rest);
        let rep = s
            .solve(&mut cur, &StopRule::energy_change(30, 0.0))
            .expect("solve");
        assert!(rep.energy.iter().all(|e| e.is_finite()));
        assert!(rep.energy[30] < 0.5 * rep.energy[0], "{:?}", rep.energy);
        assert!(rep.rms_edge_error.iter().all(|e| e.is_finite() && *e > 0.0));
    }
}

/// The editor moves the solver to a worker thread: it must own all its data.
#[test]
fn solver_is_send_and_static() {
    fn assert_send_static<T: Send + 'static>() {}
    assert_send_static::<ArapSolver>();
}

/// Timings come from the clock given at setup.
#[test]
fn explicit_clock_is_used() {
    let Some(dir) = corpus() else { return };
    check_explicit_clock_is_used(load(&dir, "real/decimated-knight.off"));
}

#[test]
fn explicit_clock_is_used_on_a_generated_mesh() {
    check_explicit_clock_is_used(lumpy_sphere());
}

fn check_explicit_clock_is_used((rest, tris): Mesh) {
    fn fake_clock() -> f64 {
        use std::sync::atomic::{AtomicU64, Ordering};
        static T: AtomicU64 = AtomicU64::new(0);
        T.fetch_add(5, Ordering::Relaxed) as f64
    }
    let cons = benchmark_constraints(&rest, None);
    let mut s =
        ArapSolver::new_with_clock(&rest, &tris, &cons, &SolverOptions::default(), fake_clock)
            .expect("setup");
    assert!(s.setup_ms() > 0.0 && s.setup_ms() % 5.0 == 0.0);
    assert!(s.factor_ms() > 0.0 && s.factor_ms() % 5.0 == 0.0);
    let mut cur = s.init_positions(Init::Rest);
    let st = s.step(&mut cur).expect("step");
    assert!(st.ms > 0.0 && st.ms % 5.0 == 0.0);
}

/// The local step keeps the cells of fully constrained regions between steps. Evaluating
/// another shape (constrained vertices moved) with `energy`, or moving a handle and back,
/// must not leave stale rotations or energies behind: the iterates stay bitwise those of
/// a solver that never did either.
#[test]
fn energy_queries_and_handle_moves_leave_no_stale_cells() {
    // A sheet whose lower half is static (many fully constrained cells) and whose top rows
    // are a handle, bent out of plane.
    let (nx, ny) = (40, 40);
    let (mut rest, tris) = grid(nx, ny, 1.0, 1.0, 0);
    for (v, p) in rest.iter_mut().enumerate() {
        p[2] = 0.01 * ((v * 7) % 5) as f64;
    }
    let static_vertices: Vec<u32> = (0..(nx * ny / 2) as u32).collect();
    let handle: Vec<u32> = ((nx * (ny - 3)) as u32..(nx * ny) as u32).collect();
    let mut t = RigidTransform::IDENTITY;
    t.translation = [0.0, 0.1, 0.3];
    let cons = ConstraintSet {
        static_vertices,
        handles: vec![Handle {
            vertices: handle,
            transform: t,
        }],
    };
    for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
        // The plain iteration: an accelerated one forgets its history when the handle
        // moves (by design), so `a` and `b` would differ for that reason alone.
        let opts = SolverOptions {
            method: Method::LocalGlobal,
            ..options(energy, WeightKind::CotanClamped)
        };
        let mut a = ArapSolver::new(&rest, &tris, &cons, &opts).expect("setup");
        let mut b = ArapSolver::new(&rest, &tris, &cons, &opts).expect("setup");
        let mut ca = a.init_positions(Init::Rest);
        let mut cb = b.init_positions(Init::Rest);
        for it in 0..5 {
            if it == 1 {
                // A shape with every vertex moved, constrained ones included.
                let other: Vec<[f64; 3]> = rest
                    .iter()
                    .map(|p| [p[0] * 1.1, p[1] - 0.05, p[2] + 0.2 * p[0] * p[1]])
                    .collect();
                a.energy(&other).expect("energy");
            }
            if it == 3 {
                let mut moved = t;
                moved.translation[1] += 0.3;
                a.set_handle_transforms(&[moved]).expect("move");
                let mut tmp = ca.clone();
                a.step(&mut tmp).expect("step");
                a.set_handle_transforms(&[t]).expect("move back");
            }
            let sa = a.step(&mut ca).expect("step");
            let sb = b.step(&mut cb).expect("step");
            assert_eq!(
                sa.energy.to_bits(),
                sb.energy.to_bits(),
                "{energy:?} it {it}"
            );
        }
        assert_eq!(ca, cb, "{energy:?}");
    }
}
