//! The solver's own-shape loop (`iterate`, `set_positions`, `positions`) against the
//! caller-owned `step`, and the per-iteration edge-length error against its definition:
//! on real meshes (the corpus suite, skipped without the corpus; see `common::corpus`)
//! and on meshes generated in code (always).

mod common;

use std::collections::BTreeSet;

use cactus_arap::protocol::benchmark_constraints;
use cactus_arap::{
    ArapError, ArapSolver, EnergyKind, Init, RigidTransform, SolverOptions, StopRule,
};
use common::*;

fn options(energy: EnergyKind) -> SolverOptions {
    SolverOptions {
        energy,
        ..SolverOptions::default()
    }
}

/// `√(mean(((l − l′)/l)²))` over the mesh's undirected edges with non-zero rest length,
/// straight from the triangles.
fn rms_edge_error(rest: &[[f64; 3]], tris: &[[u32; 3]], cur: &[[f64; 3]]) -> f64 {
    let mut edges = BTreeSet::new();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a != b {
                edges.insert((a.min(b), a.max(b)));
            }
        }
    }
    let len = |p: &[[f64; 3]], a: u32, b: u32| {
        let (p, q) = (p[a as usize], p[b as usize]);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    let (mut sum, mut count) = (0.0, 0usize);
    for &(a, b) in &edges {
        let l = len(rest, a, b);
        if l > 0.0 {
            sum += ((l - len(cur, a, b)) / l).powi(2);
            count += 1;
        }
    }
    (sum / count as f64).sqrt()
}

/// The rest shape of `mesh` and two identical solvers of it (benchmark constraints).
fn twin_solvers((rest, tris): Mesh, energy: EnergyKind) -> (Vec<[f64; 3]>, ArapSolver, ArapSolver) {
    let cons = benchmark_constraints(&rest, None);
    let new = || ArapSolver::new(&rest, &tris, &cons, &options(energy)).expect("setup");
    let (a, b) = (new(), new());
    (rest, a, b)
}

fn bits(p: &[[f64; 3]]) -> Vec<[u64; 3]> {
    p.iter().map(|v| v.map(f64::to_bits)).collect()
}

/// `step` on a caller-owned shape and `iterate` on the solver's own one, fed back the
/// same shape, give the same bits (the caller's unchanged shape keeps the fitted
/// rotations), and `positions`/`positions_into` read out what `step` writes back.
#[test]
fn step_and_iterate_agree_and_positions_read_the_shape_out() {
    let Some(dir) = corpus() else { return };
    check_step_and_iterate_agree(|| load(&dir, "real/bunny_3k.off"));
}

#[test]
fn step_and_iterate_agree_and_positions_read_the_shape_out_on_the_cactus_demo() {
    check_step_and_iterate_agree(|| demo("cactus"));
}

fn check_step_and_iterate_agree(mesh: impl Fn() -> Mesh) {
    for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
        let (rest, mut a, mut b) = twin_solvers(mesh(), energy);
        let mut cur = a.init_positions(Init::Rest);
        b.init_positions(Init::Rest);
        for _ in 0..6 {
            let sa = a.step(&mut cur).expect("step");
            let sb = b.iterate().expect("iterate");
            assert_eq!(sa.energy_before.to_bits(), sb.energy_before.to_bits());
            assert_eq!(sa.energy.to_bits(), sb.energy.to_bits());
            assert_eq!(sa.rms_edge_error.to_bits(), sb.rms_edge_error.to_bits());
        }
        assert_eq!(bits(&cur), bits(&b.positions()));
        let mut out = vec![[0.0; 3]; rest.len()];
        b.positions_into(&mut out).expect("positions");
        assert_eq!(bits(&cur), bits(&out));
    }
}

#[test]
fn set_positions_restarts_from_the_given_shape() {
    let Some(dir) = corpus() else { return };
    check_set_positions_restarts(load(&dir, "real/decimated-knight.off"));
}

#[test]
fn set_positions_restarts_from_the_given_shape_on_a_generated_mesh() {
    check_set_positions_restarts(lumpy_sphere());
}

fn check_set_positions_restarts(mesh: Mesh) {
    let cons = benchmark_constraints(&mesh.0, None);
    let fresh =
        || ArapSolver::new(&mesh.0, &mesh.1, &cons, &options(EnergyKind::Spokes)).expect("setup");
    let (_, mut a, mut b) = twin_solvers(mesh.clone(), EnergyKind::Spokes);
    let mut cur = a.init_positions(Init::Rest);
    for _ in 0..3 {
        a.step(&mut cur).expect("step");
    }
    // b has run on its own, then is handed a's shape: it must continue from that shape,
    // with the energy before its first iteration fitted to it, not its own last one, and
    // nothing of its own run (an accelerated method's history) carried over: exactly as
    // a new solver that starts from that shape.
    b.init_positions(Init::Laplacian);
    let before = b.iterate().expect("iterate");
    b.iterate().expect("iterate");
    b.set_positions(&cur).expect("set");
    let mut c = fresh();
    c.set_positions(&cur).expect("set");
    let sb = b.iterate().expect("iterate");
    let sc = c.iterate().expect("iterate");
    let sa = a.step(&mut cur).expect("step");
    assert_ne!(before.energy.to_bits(), sb.energy_before.to_bits());
    assert_eq!(sa.energy_before.to_bits(), sb.energy_before.to_bits());
    assert_eq!(sc.energy_before.to_bits(), sb.energy_before.to_bits());
    assert_eq!(sc.energy.to_bits(), sb.energy.to_bits());
    assert_eq!(bits(&c.positions()), bits(&b.positions()));
}

#[test]
fn bad_positions_are_refused_and_the_shape_kept() {
    let Some(dir) = corpus() else { return };
    check_bad_positions_are_refused(load(&dir, "real/decimated-knight.off"));
}

#[test]
fn bad_positions_are_refused_and_the_shape_kept_on_a_generated_mesh() {
    check_bad_positions_are_refused(lumpy_sphere());
}

fn check_bad_positions_are_refused((rest, tris): Mesh) {
    let cons = benchmark_constraints(&rest, None);
    let mut s = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("setup");
    s.init_positions(Init::Rest);
    s.iterate().expect("iterate");
    let kept = s.positions();
    let mut bad = kept.clone();
    bad[7][1] = f64::NAN;
    assert!(matches!(
        s.set_positions(&bad),
        Err(ArapError::NonFinitePosition { vertex: 7 })
    ));
    assert!(matches!(
        s.set_positions(&kept[1..]),
        Err(ArapError::PositionCountMismatch { .. })
    ));
    let mut short = vec![[0.0; 3]; 3];
    assert!(matches!(
        s.positions_into(&mut short),
        Err(ArapError::PositionCountMismatch { .. })
    ));
    assert_eq!(bits(&kept), bits(&s.positions()));
    let st = s.iterate().expect("iterate");
    assert!(st.energy.is_finite() && st.energy <= st.energy_before);
    assert!(s.positions().iter().flatten().all(|x| x.is_finite()));
}

/// The error is added up inside the local pass, row by row over the adjacency, with
/// each edge counted once: it must still be the definition's, every iteration, before
/// and after a handle moves.
#[test]
fn edge_error_follows_its_definition() {
    let Some(dir) = corpus() else { return };
    for mesh in ["real/camelhead_11381_boundary.off", "real/bunny_3k.off"] {
        check_edge_error_follows_its_definition(mesh, load(&dir, mesh));
    }
}

/// The same on a mesh with a boundary and a closed one, generated in code.
#[test]
fn edge_error_follows_its_definition_on_generated_meshes() {
    check_edge_error_follows_its_definition("spiky-plane demo", demo("spiky-plane"));
    check_edge_error_follows_its_definition("cactus demo", demo("cactus"));
}

fn check_edge_error_follows_its_definition(mesh: &str, (rest, tris): Mesh) {
    let cons = benchmark_constraints(&rest, None);
    for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
        let mut s = ArapSolver::new(&rest, &tris, &cons, &options(energy)).expect("setup");
        s.init_positions(Init::Rest);
        for it in 0..8 {
            if it == 4 {
                let t = RigidTransform {
                    translation: [0.0, 0.1 * extent(&rest), 0.0],
                    ..cons.handles[0].transform
                };
                s.set_handle_transforms(&[t]).expect("move");
            }
            let st = s.iterate().expect("iterate");
            let want = rms_edge_error(&rest, &tris, &s.positions());
            assert!(want > 1e-6, "{mesh}: the shape did not deform");
            assert!(
                (st.rms_edge_error - want).abs() <= 1e-12 * want,
                "{mesh} {energy:?} iteration {it}: {} vs {want}",
                st.rms_edge_error
            );
        }
    }
}

/// Evaluating another shape's energy does not move the solver off its own shape.
#[test]
fn energy_of_another_shape_keeps_the_current_one() {
    let Some(dir) = corpus() else { return };
    check_energy_of_another_shape(load(&dir, "real/decimated-knight.off"));
}

#[test]
fn energy_of_another_shape_keeps_the_current_one_on_a_generated_mesh() {
    check_energy_of_another_shape(lumpy_sphere());
}

fn check_energy_of_another_shape(mesh: Mesh) {
    let (rest, mut a, mut b) = twin_solvers(mesh, EnergyKind::Spokes);
    a.init_positions(Init::Rest);
    b.init_positions(Init::Rest);
    a.iterate().expect("iterate");
    b.iterate().expect("iterate");
    let other: Vec<[f64; 3]> = rest.iter().map(|p| [p[0] * 1.5, p[1], p[2]]).collect();
    let e_other = a.energy(&other).expect("energy");
    assert!(e_other > 0.0);
    assert_eq!(bits(&a.positions()), bits(&b.positions()));
    let (sa, sb) = (a.iterate().expect("iterate"), b.iterate().expect("iterate"));
    assert_eq!(sa.energy_before.to_bits(), sb.energy_before.to_bits());
    assert_eq!(sa.energy.to_bits(), sb.energy.to_bits());
    assert_eq!(bits(&a.positions()), bits(&b.positions()));
}

/// A handle moved beyond `f64` range makes the iteration fail, with the positions still
/// finite (the previous shape), instead of reporting a converged NaN shape.
#[test]
fn overflowing_targets_fail_and_keep_finite_positions() {
    let Some(dir) = corpus() else { return };
    check_overflowing_targets_fail(load(&dir, "real/bunny_3k.off"));
}

#[test]
fn overflowing_targets_fail_and_keep_finite_positions_on_a_generated_mesh() {
    check_overflowing_targets_fail(lumpy_sphere());
}

fn check_overflowing_targets_fail((rest, tris): Mesh) {
    let cons = benchmark_constraints(&rest, None);
    let mut s = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("setup");
    s.init_positions(Init::Rest);
    s.iterate().expect("iterate");
    let huge = RigidTransform {
        translation: [1e308, 0.0, 0.0],
        ..cons.handles[0].transform
    };
    s.set_handle_transforms(&[huge])
        .expect("a finite transform is accepted");
    let mut failed = false;
    for _ in 0..4 {
        match s.iterate() {
            Ok(st) => assert!(st.energy.is_finite()),
            Err(ArapError::NonFiniteResult { .. }) => {
                failed = true;
                break;
            }
            Err(other) => panic!("unexpected {other}"),
        }
    }
    assert!(failed, "the overflow went unnoticed");
    assert!(s.positions().iter().flatten().all(|x| x.is_finite()));
    let mut cur = s.positions();
    assert!(matches!(
        s.solve(&mut cur, &StopRule::energy_change(10, 0.0)),
        Err(ArapError::NonFiniteResult { .. })
    ));
    assert!(cur.iter().flatten().all(|x| x.is_finite()));
}

/// Before any shape is set, iterations start from rest (as `Init::Rest`).
#[test]
fn iterate_without_a_shape_starts_from_rest() {
    let Some(dir) = corpus() else { return };
    check_iterate_without_a_shape_starts_from_rest(load(&dir, "real/bunny_3k.off"));
}

#[test]
fn iterate_without_a_shape_starts_from_rest_on_a_generated_mesh() {
    check_iterate_without_a_shape_starts_from_rest(lumpy_sphere());
}

fn check_iterate_without_a_shape_starts_from_rest(mesh: Mesh) {
    let (_, mut a, mut b) = twin_solvers(mesh, EnergyKind::Spokes);
    b.init_positions(Init::Rest);
    let (sa, sb) = (a.iterate().expect("a"), b.iterate().expect("b"));
    assert_eq!(sa.energy_before.to_bits(), sb.energy_before.to_bits());
    assert_eq!(bits(&a.positions()), bits(&b.positions()));
}
