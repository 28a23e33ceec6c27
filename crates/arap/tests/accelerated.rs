//! The accelerated methods (Anderson, multilevel) on meshes generated here: they never
//! raise the energy, meet the constraints exactly, reach the mesh's own ARAP minimum (the
//! plain iteration's fixed point), and handle degenerate coarse levels and bad input.

mod common;

use cactus_arap::protocol::{bbox_constraints, twist_constraints};
use cactus_arap::{
    ArapSolver, ConstraintSet, EnergyKind, Handle, Init, Method, RigidTransform, SolverOptions,
    StopRule,
};
use common::*;

/// A bumpy open tube of 32 × 200 vertices (length 12, radius 1): over 4 000 free vertices
/// under the bbox edit, so the multilevel method has a coarse level, and long enough for
/// the plain iteration to be slow.
fn long_tube() -> Mesh {
    let (mut pos, tris) = cylinder(32, 200, 12.0);
    jitter(&mut pos, 0.01, 11);
    (pos, tris)
}

fn options(method: Method, energy: EnergyKind) -> SolverOptions {
    SolverOptions {
        method,
        energy,
        ..SolverOptions::default()
    }
}

/// Runs `method` from rest to a relative gradient of `tolerance` (at most `cap`
/// iterations); returns the solver, the final shape and the report.
fn run(
    mesh: &Mesh,
    cons: &ConstraintSet,
    method: Method,
    energy: EnergyKind,
    tolerance: f64,
    cap: usize,
) -> (ArapSolver, Vec<[f64; 3]>, cactus_arap::SolveReport) {
    let mut s = ArapSolver::new(&mesh.0, &mesh.1, cons, &options(method, energy)).expect("setup");
    let mut cur = s.init_positions(Init::Rest);
    let report = s
        .solve(&mut cur, &StopRule::gradient(cap, tolerance))
        .expect("solve");
    (s, cur, report)
}

#[test]
fn multilevel_reaches_the_plain_iterations_fixed_point_in_far_fewer_iterations() {
    let mesh = long_tube();
    // 90° and a quarter of the length: an edit whose minimum the plain iteration from
    // rest and the coarse start both reach (with a move of half the length they settle
    // in different local minima, 0.13 % apart: see the multilevel module's docs).
    let cons = bbox_constraints(&mesh.0, None, 90.0, 0.25);
    let (s, cur, ml) = run(
        &mesh,
        &cons,
        Method::Multilevel,
        EnergyKind::Spokes,
        1e-10,
        3000,
    );
    assert!(
        !s.coarse_level_sizes().is_empty(),
        "a coarse level is expected at {} vertices",
        mesh.0.len()
    );
    assert!(ml.converged, "multilevel: {} iterations", ml.iterations);
    assert_monotone("multilevel", &ml.energy);
    assert_targets_exact("multilevel", &s, &cur);
    assert!(cur.iter().flatten().all(|x| x.is_finite()));
    // The plain iteration, long: it must not find a lower energy than the accelerated
    // result, and it needs many times the iterations to come within 1e-3 of it.
    let (_, _, plain) = run(
        &mesh,
        &cons,
        Method::LocalGlobal,
        EnergyKind::Spokes,
        0.0,
        1500,
    );
    assert_monotone("local-global", &plain.energy);
    let e_ml = ml.energy[ml.energy.len() - 1];
    let e_star = plain.energy.iter().copied().fold(e_ml, f64::min);
    assert!(
        (e_ml - e_star) <= 1e-4 * e_star,
        "multilevel ends at {e_ml}, the plain iteration reaches {e_star}"
    );
    let to = |energy: &[f64], t: f64| energy.iter().position(|&e| e - e_star <= t * e_star);
    let ml_1e3 = to(&ml.energy, 1e-3).expect("multilevel reaches 1e-3");
    let plain_1e3 = to(&plain.energy, 1e-3).unwrap_or(usize::MAX);
    assert!(
        ml_1e3.saturating_mul(3) <= plain_1e3,
        "multilevel needs {ml_1e3} iterations to 1e-3, the plain iteration {plain_1e3}"
    );
    // ARAP's own minimum, not a smoothed shape: one more plain local-global iteration
    // from the result leaves it where it is.
    let mut check = ArapSolver::new(
        &mesh.0,
        &mesh.1,
        &cons,
        &options(Method::LocalGlobal, EnergyKind::Spokes),
    )
    .expect("setup");
    let mut again = cur.clone();
    check.step(&mut again).expect("step");
    let moved = max_dist(&again, &cur);
    assert!(
        moved < 1e-7 * extent(&mesh.0),
        "a plain iteration still moves the result by {moved}"
    );
}

#[test]
fn accelerated_methods_never_raise_the_energy_and_meet_the_constraints() {
    let mut meshes = small_generated();
    meshes.push(("long tube", long_tube()));
    for (name, mesh) in &meshes {
        for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
            for method in [Method::Anderson, Method::Multilevel] {
                let label = format!("{name}, {energy:?}, {method:?}");
                for cons in [
                    bbox_constraints(&mesh.0, None, 90.0, 0.5),
                    twist_constraints(&mesh.0, None, 120.0),
                ] {
                    let (s, cur, r) = run(mesh, &cons, method, energy, 1e-6, 150);
                    assert_monotone(&label, &r.energy);
                    assert_targets_exact(&label, &s, &cur);
                    assert!(
                        r.accelerated.iter().any(|&a| a),
                        "{label}: no accelerated step was taken"
                    );
                    assert!(r.gradient_norm.iter().all(|g| g.is_finite()), "{label}");
                }
            }
        }
    }
}

/// A tube twisted half a turn passes saddles of the energy on its way from rest (a
/// stationary shape that would rather buckle to one side): the plain iteration creeps
/// away from one, growing its step by a factor barely above 1 per iteration, and before
/// the over-relaxed plain step (`extrapolate` in `solver/accelerate.rs`) Anderson crept
/// too, every mix being rejected: after 4 000 iterations both were still at 7.07. Now
/// Anderson reaches a minimum 44 % lower within 700 iterations (no stopping rule: with
/// one, a run may stop at a saddle, where the gradient vanishes too).
#[test]
fn anderson_leaves_the_slow_plateau_of_a_half_turn_twist() {
    let mesh = cylinder(16, 60, 6.0);
    let cons = twist_constraints(&mesh.0, None, 180.0);
    let (s, cur, fast) = run(&mesh, &cons, Method::Anderson, EnergyKind::Spokes, 0.0, 700);
    assert_monotone("anderson", &fast.energy);
    assert_targets_exact("anderson", &s, &cur);
    let (_, _, plain) = run(
        &mesh,
        &cons,
        Method::LocalGlobal,
        EnergyKind::Spokes,
        0.0,
        700,
    );
    let (e_fast, e_plain) = (fast.energy[700], plain.energy[700]);
    assert!(
        e_fast < 0.8 * e_plain,
        "after 700 iterations anderson is at {e_fast}, the plain iteration at {e_plain}"
    );
}

#[test]
fn a_rigid_motion_of_every_constraint_gives_zero_energy() {
    let mesh = long_tube();
    // Both handles (no static vertex) under one rigid motion.
    let mut cons = twist_constraints(&mesh.0, None, 0.0);
    let rotation =
        RigidTransform::rotation_from_axis_degrees([1.0, 2.0, 0.5], 70.0).expect("rotation");
    for h in &mut cons.handles {
        h.transform = RigidTransform {
            rotation,
            translation: [0.3, -2.0, 1.0],
            pivot: Some([0.0, 0.0, 0.0]),
        };
    }
    let (s, cur, r) = run(
        &mesh,
        &cons,
        Method::Multilevel,
        EnergyKind::Spokes,
        1e-9,
        2000,
    );
    let e = r.energy[r.energy.len() - 1];
    assert!(
        e <= 1e-10 * r.energy[0].max(1.0),
        "rigid motion ends at energy {e} (start {})",
        r.energy[0]
    );
    // Every vertex moved rigidly.
    let t = cons.handles[0].transform;
    for (v, p) in mesh.0.iter().enumerate() {
        let want = t.apply([0.0; 3], *p);
        let d = (0..3)
            .map(|k| (cur[v][k] - want[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            d < 1e-6 * extent(&mesh.0),
            "vertex {v} is {d} from its rigid image"
        );
    }
    assert!(!s.coarse_level_sizes().is_empty());
}

#[test]
fn degenerate_coarse_levels_and_unanchored_parts_stay_finite() {
    // The tube plus many separate triangles (components smaller than a cluster), half of
    // them anchored, half not (held at rest), and an anchored handle on the tube.
    let (mut pos, mut tris) = long_tube();
    let base = pos.len() as u32;
    for k in 0..40u32 {
        let x = 5.0 + f64::from(k);
        pos.extend([[x, 0.0, 0.0], [x + 0.5, 0.0, 0.0], [x, 0.5, 0.0]]);
        tris.push([base + 3 * k, base + 3 * k + 1, base + 3 * k + 2]);
    }
    let mesh = (pos, tris);
    let mut cons = bbox_constraints(&mesh.0[..base as usize], None, 60.0, 0.3);
    cons.static_vertices
        .extend((0..20u32).map(|k| base + 3 * k));
    let (s, cur, r) = run(
        &mesh,
        &cons,
        Method::Multilevel,
        EnergyKind::Spokes,
        1e-6,
        500,
    );
    assert!(r.converged, "{} iterations", r.iterations);
    assert_monotone("tube and triangles", &r.energy);
    assert!(cur.iter().flatten().all(|x| x.is_finite()));
    assert_eq!(s.unconstrained_components().len(), 20);
    for c in s.unconstrained_components() {
        for &v in &c.vertices {
            assert_eq!(cur[v as usize], mesh.0[v as usize], "unanchored part moved");
        }
    }
    assert_targets_exact("tube and triangles", &s, &cur);
}

#[test]
fn bad_targets_are_refused_and_the_accelerated_run_goes_on() {
    let mesh = long_tube();
    let cons = bbox_constraints(&mesh.0, None, 45.0, 0.2);
    let mut s = ArapSolver::new(
        &mesh.0,
        &mesh.1,
        &cons,
        &options(Method::Multilevel, EnergyKind::Spokes),
    )
    .expect("setup");
    s.init_positions(Init::Rest);
    for _ in 0..5 {
        s.iterate().expect("iterate");
    }
    let before = s.positions();
    let mut bad = cons.handles[0].transform;
    bad.translation[0] = f64::NAN;
    assert!(
        s.set_handle_transforms(&[bad]).is_err(),
        "NaN target accepted"
    );
    bad.translation[0] = f64::INFINITY;
    assert!(
        s.set_handle_transforms(&[bad]).is_err(),
        "infinite target accepted"
    );
    assert_eq!(s.positions(), before, "a refused target changed the shape");
    let mut e = f64::INFINITY;
    for _ in 0..20 {
        let st = s.iterate().expect("iterate");
        assert!(st.energy.is_finite() && st.energy <= e * (1.0 + 1e-12));
        e = st.energy;
    }
    // An out-of-range history is a typed error, not a panic.
    for history in [0, 17] {
        let o = SolverOptions {
            history,
            ..SolverOptions::default()
        };
        assert!(
            ArapSolver::new(&mesh.0, &mesh.1, &cons, &o).is_err(),
            "history {history}"
        );
    }
}

#[test]
fn energy_queries_do_not_disturb_an_accelerated_run() {
    let mesh = long_tube();
    let cons = bbox_constraints(&mesh.0, None, 90.0, 0.5);
    let o = options(Method::Multilevel, EnergyKind::Spokes);
    let mut a = ArapSolver::new(&mesh.0, &mesh.1, &cons, &o).expect("setup");
    let mut b = ArapSolver::new(&mesh.0, &mesh.1, &cons, &o).expect("setup");
    a.init_positions(Init::Rest);
    b.init_positions(Init::Rest);
    for it in 0..12 {
        if it % 4 == 1 {
            a.energy(&mesh.0).expect("energy");
        }
        let (sa, sb) = (a.iterate().expect("a"), b.iterate().expect("b"));
        assert_eq!(sa.energy.to_bits(), sb.energy.to_bits(), "iteration {it}");
        assert_eq!(sa.accelerated, sb.accelerated, "iteration {it}");
    }
    assert_eq!(a.positions(), b.positions());
}

#[test]
fn handles_of_single_vertices_get_a_coarse_level_too() {
    // A handle of one vertex is a cluster of its own: the coarse level keeps it.
    let mesh = long_tube();
    let mut cons = bbox_constraints(&mesh.0, None, 0.0, 0.0);
    let tip = cons.handles[0].vertices[0];
    cons.handles = vec![Handle {
        vertices: vec![tip],
        transform: RigidTransform {
            translation: [0.5, 0.0, 0.0],
            ..RigidTransform::IDENTITY
        },
    }];
    let (s, cur, r) = run(
        &mesh,
        &cons,
        Method::Multilevel,
        EnergyKind::Spokes,
        1e-6,
        800,
    );
    assert!(!s.coarse_level_sizes().is_empty());
    assert!(r.converged, "{} iterations", r.iterations);
    assert_monotone("single-vertex handle", &r.energy);
    assert_targets_exact("single-vertex handle", &s, &cur);
}

#[test]
fn rest_positions_come_back_in_the_callers_numbering() {
    // The solver renumbers its vertices internally; what it returns is in the caller's
    // numbering (the long tube's breadth-first order differs from its ring order).
    let mesh = long_tube();
    let cons = bbox_constraints(&mesh.0, None, 30.0, 0.1);
    for method in [Method::LocalGlobal, Method::Multilevel] {
        let s = ArapSolver::new(
            &mesh.0,
            &mesh.1,
            &cons,
            &options(method, EnergyKind::Spokes),
        )
        .expect("setup");
        assert_eq!(s.rest_positions(), mesh.0, "{method:?}");
    }
}
