//! The smooth-rotations energy (SRE-ARAP) on meshes generated here: the energy never
//! rises with any method, rigid motions give zero energy, constraints are met exactly,
//! α = 0 is bitwise the spokes energy, changing α needs no new solver, the converged
//! shape agrees with an independent dense reference (nalgebra), and the bending term
//! removes creases.

mod common;

use cactus_arap::protocol::{bbox_constraints, twist_constraints};
use cactus_arap::{
    ArapError, ArapSolver, ConstraintSet, EnergyKind, Init, Method, RigidTransform, Scene,
    SolverOptions, StopRule, WeightKind,
};
use common::*;
use nalgebra::{DMatrix, Matrix3, Vector3};

fn options(method: Method, smoothness: f64) -> SolverOptions {
    SolverOptions {
        energy: EnergyKind::SmoothRotations,
        weights: WeightKind::CotanAngleClamped,
        method,
        smoothness,
        ..SolverOptions::default()
    }
}

/// A bumpy open tube of `nu × nv` vertices, length 4.
fn tube(nu: usize, nv: usize) -> Mesh {
    let (mut pos, tris) = cylinder(nu, nv, 4.0);
    jitter(&mut pos, 0.01, 5);
    (pos, tris)
}

fn run(
    mesh: &Mesh,
    cons: &ConstraintSet,
    opts: &SolverOptions,
    rule: &StopRule,
) -> (ArapSolver, Vec<[f64; 3]>, cactus_arap::SolveReport) {
    let mut s = ArapSolver::new(&mesh.0, &mesh.1, cons, opts).expect("setup");
    let mut cur = s.init_positions(Init::Rest);
    let report = s.solve(&mut cur, rule).expect("solve");
    (s, cur, report)
}

#[test]
fn energy_never_rises_and_constraints_hold_with_every_method() {
    // 32 × 160: over 4 000 free vertices, so the multilevel method has a coarse level.
    let mesh = tube(32, 160);
    let cons = bbox_constraints(&mesh.0, None, 90.0, 0.5);
    for method in [Method::LocalGlobal, Method::Anderson, Method::Multilevel] {
        for alpha in [0.02, 1.0] {
            let label = format!("{method:?} α={alpha}");
            let (s, cur, report) = run(
                &mesh,
                &cons,
                &options(method, alpha),
                &StopRule::gradient(150, 1e-6),
            );
            assert!(report.iterations > 10, "{label}: {}", report.iterations);
            assert_monotone(&label, &report.energy);
            let first = report.energy[0];
            let last = *report.energy.last().expect("energies");
            assert!(last < 0.5 * first, "{label}: {first} -> {last}");
            assert!(cur.iter().flatten().all(|x| x.is_finite()), "{label}");
            assert_targets_exact(&label, &s, &cur);
        }
    }
}

#[test]
fn a_rigid_motion_of_every_constraint_gives_zero_energy() {
    let mesh = tube(16, 24);
    let ext = extent(&mesh.0);
    let mut cons = twist_constraints(&mesh.0, None, 0.0);
    let rotation =
        RigidTransform::rotation_from_axis_degrees([1.0, 2.0, 0.5], 70.0).expect("rotation");
    let motion = RigidTransform {
        rotation,
        translation: [0.3, -1.2, 2.0],
        pivot: Some([0.0; 3]),
    };
    for h in &mut cons.handles {
        h.transform = motion;
    }
    for method in [Method::LocalGlobal, Method::Anderson] {
        let (mut s, cur, report) = run(
            &mesh,
            &cons,
            &options(method, 0.5),
            &StopRule::gradient(20_000, 1e-10),
        );
        assert!(
            report.converged,
            "{method:?}: {} iterations",
            report.iterations
        );
        // The start (rest, handles moved rigidly, rotations the identity) is not rigid.
        assert!(report.energy[0] > 1e-3, "{method:?}: {}", report.energy[0]);
        // Zero up to the solver's rounding floor of a rigid pose (1e-12 × diagonal²).
        let energy = s.energy(&cur).expect("energy");
        assert!(
            energy <= s.energy_floor(),
            "{method:?}: {energy} > {}",
            s.energy_floor()
        );
        let rigid: Vec<[f64; 3]> = mesh.0.iter().map(|&p| motion.apply([0.0; 3], p)).collect();
        let d = max_dist(&cur, &rigid);
        assert!(d < 1e-7 * ext, "{method:?}: {d} from the rigid motion");
    }
    // At rest with every constraint at rest, the energy is zero from the first step.
    let rest_cons = twist_constraints(&mesh.0, None, 0.0);
    let (s_rest, _, report) = run(
        &mesh,
        &rest_cons,
        &options(Method::Anderson, 0.5),
        &StopRule::gradient(3, 0.0),
    );
    let floor = s_rest.energy_floor();
    assert!(
        report.energy.iter().all(|&e| e <= floor),
        "{:?} (floor {floor})",
        report.energy
    );
}

#[test]
fn zero_smoothness_is_bitwise_the_spokes_energy() {
    let mesh = tube(24, 40);
    let cons = bbox_constraints(&mesh.0, None, 90.0, 0.5);
    for method in [Method::LocalGlobal, Method::Anderson] {
        let spokes = SolverOptions {
            energy: EnergyKind::Spokes,
            ..options(method, 0.0)
        };
        let rule = StopRule::gradient(40, 0.0);
        let (_, a, ra) = run(&mesh, &cons, &spokes, &rule);
        let (_, b, rb) = run(&mesh, &cons, &options(method, 0.0), &rule);
        // And a solver built with α > 0, then set to 0.
        let mut s = ArapSolver::new(&mesh.0, &mesh.1, &cons, &options(method, 0.3)).expect("setup");
        s.set_smoothness(0.0).expect("α = 0");
        let mut c = s.init_positions(Init::Rest);
        let rc = s.solve(&mut c, &rule).expect("solve");
        let bits = |p: &[[f64; 3]]| p.iter().map(|q| q.map(f64::to_bits)).collect::<Vec<_>>();
        let ebits = |e: &[f64]| e.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "{method:?}");
        assert_eq!(bits(&a), bits(&c), "{method:?}");
        assert_eq!(ebits(&ra.energy), ebits(&rb.energy), "{method:?}");
        assert_eq!(ebits(&ra.energy), ebits(&rc.energy), "{method:?}");
        // And α > 0 does change the result.
        let (_, d, _) = run(&mesh, &cons, &options(method, 0.02), &rule);
        assert!(max_dist(&a, &d) > 1e-3, "{method:?}");
    }
}

#[test]
fn changing_the_smoothness_gives_the_solver_built_with_it() {
    let mesh = tube(24, 40);
    let cons = bbox_constraints(&mesh.0, None, 60.0, 0.3);
    let rule = StopRule::gradient(30, 0.0);
    let (fresh, a, ra) = run(&mesh, &cons, &options(Method::Anderson, 0.02), &rule);
    let mut s =
        ArapSolver::new(&mesh.0, &mesh.1, &cons, &options(Method::Anderson, 2.0)).expect("setup");
    let nnz = s.factor_nnz();
    s.set_smoothness(0.02).expect("set");
    assert_eq!(s.options().smoothness, 0.02);
    assert_eq!(s.factor_nnz(), nnz);
    assert_eq!(s.factor_nnz(), fresh.factor_nnz());
    let mut b = s.init_positions(Init::Rest);
    let rb = s.solve(&mut b, &rule).expect("solve");
    let bits = |p: &[[f64; 3]]| p.iter().map(|q| q.map(f64::to_bits)).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(
        ra.energy.iter().map(|e| e.to_bits()).collect::<Vec<_>>(),
        rb.energy.iter().map(|e| e.to_bits()).collect::<Vec<_>>()
    );
}

#[test]
fn bad_smoothness_is_a_typed_error_and_changes_nothing() {
    let mesh = tube(16, 12);
    let cons = bbox_constraints(&mesh.0, None, 30.0, 0.1);
    for bad in [f64::NAN, -0.1, f64::INFINITY] {
        let err = ArapSolver::new(&mesh.0, &mesh.1, &cons, &options(Method::Anderson, bad))
            .expect_err("refused");
        assert!(
            matches!(
                err,
                ArapError::InvalidOption {
                    option: "smoothness",
                    ..
                }
            ),
            "{bad}: {err}"
        );
        let mut s = ArapSolver::new(&mesh.0, &mesh.1, &cons, &options(Method::Anderson, 0.1))
            .expect("setup");
        assert!(s.set_smoothness(bad).is_err(), "{bad}");
        assert_eq!(s.options().smoothness, 0.1);
    }
    let err = Scene::from_json(r#"{"solver": {"smoothness": "high"}}"#)
        .expect_err("a string is not a number");
    assert!(err.to_string().contains("line 1"), "{err}");
}

#[test]
fn scene_json_reads_and_writes_the_energy_and_its_smoothness() {
    let scene = Scene::from_json(
        r#"{"static": [0], "handles": [{"vertices": [1]}],
            "solver": {"energy": "smooth-rotations", "smoothness": 0.5,
                       "weights": "cotan-angle-clamped"}}"#,
    )
    .expect("scene");
    let o = scene.solver_options();
    assert_eq!(o.energy, EnergyKind::SmoothRotations);
    assert_eq!(o.smoothness, 0.5);
    assert_eq!(o.weights, WeightKind::CotanAngleClamped);
    let again = Scene::from_json(
        &Scene::from_parts(&scene.constraints().expect("c"), &o, &scene.run_options())
            .to_json_pretty(),
    )
    .expect("round trip");
    assert_eq!(again.solver_options(), o);
    // The default is CGAL's α.
    let d = Scene::from_json(r#"{"solver": {"energy": "smooth-rotations"}}"#).expect("scene");
    assert_eq!(d.solver_options().smoothness, 0.02);
}

/// CGAL's `Cotangent_weight`, densely: each half-cotangent raised to 0, then summed;
/// edges whose sum is 0 get 1e-8 × the mean positive weight.
fn angle_clamped_weights(rest: &[[f64; 3]], tris: &[[u32; 3]]) -> DMatrix<f64> {
    let n = rest.len();
    let v = |i: u32| Vector3::from(rest[i as usize]);
    let mut w = DMatrix::<f64>::zeros(n, n);
    let mut edge = DMatrix::<bool>::from_element(n, n, false);
    for t in tris {
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let (u, q) = (v(b) - v(a), v(c) - v(a));
            let h = (0.5 * u.dot(&q) / u.cross(&q).norm()).max(0.0);
            w[(b as usize, c as usize)] += h;
            w[(c as usize, b as usize)] += h;
            edge[(b as usize, c as usize)] = true;
            edge[(c as usize, b as usize)] = true;
        }
    }
    let (s, m) = w
        .iter()
        .filter(|&&x| x > 0.0)
        .fold((0.0, 0), |(s, m), &x| (s + x, m + 1));
    let floor = 1e-8 * s / m as f64;
    for i in 0..n {
        for j in 0..n {
            if edge[(i, j)] {
                w[(i, j)] = w[(i, j)].max(floor);
            }
        }
    }
    w
}

/// Dense SRE-ARAP as the crate documents it, written independently: vertex-by-vertex
/// Gauss–Seidel rotations (CGAL's order), nalgebra's SVD, a dense Cholesky global step.
/// Returns the shape after `iterations` and its energy with its rotations.
fn dense_sre(
    rest: &[[f64; 3]],
    tris: &[[u32; 3]],
    fixed: &[(u32, [f64; 3])],
    alpha: f64,
    iterations: usize,
) -> (Vec<[f64; 3]>, f64) {
    let n = rest.len();
    let w = angle_clamped_weights(rest, tris);
    let nbrs: Vec<Vec<usize>> = (0..n)
        .map(|i| (0..n).filter(|&j| j != i && w[(i, j)] != 0.0).collect())
        .collect();
    let area: f64 = tris
        .iter()
        .map(|t| {
            let p = t.map(|v| Vector3::from(rest[v as usize]));
            0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm()
        })
        .sum();
    let bend = |i: usize, j: usize| {
        alpha * area * (1.0 / nbrs[i].len() as f64 + 1.0 / nbrs[j].len() as f64) / 4.0
    };
    let e = |i: usize, j: usize| Vector3::from(rest[i]) - Vector3::from(rest[j]);
    let mut is_fixed = vec![false; n];
    let mut x: Vec<Vector3<f64>> = rest.iter().map(|&p| Vector3::from(p)).collect();
    for &(v, t) in fixed {
        is_fixed[v as usize] = true;
        x[v as usize] = Vector3::from(t);
    }
    let free: Vec<usize> = (0..n).filter(|&v| !is_fixed[v]).collect();
    let mut l = DMatrix::<f64>::zeros(free.len(), free.len());
    for (a, &i) in free.iter().enumerate() {
        for (b, &j) in free.iter().enumerate() {
            l[(a, b)] = if a == b { w.row(i).sum() } else { -w[(i, j)] };
        }
    }
    let chol = l.cholesky().expect("dense Cholesky");
    let mut rot = vec![Matrix3::<f64>::identity(); n];
    let energy = |x: &[Vector3<f64>], rot: &[Matrix3<f64>]| -> f64 {
        let mut total = 0.0;
        for i in 0..n {
            for &j in &nbrs[i] {
                total += w[(i, j)] * (x[i] - x[j] - rot[i] * e(i, j)).norm_squared();
                total += bend(i, j) * (rot[i] - rot[j]).norm_squared();
            }
        }
        total
    };
    let local = |x: &[Vector3<f64>], rot: &mut [Matrix3<f64>]| {
        for i in 0..n {
            let mut m = Matrix3::zeros();
            for &j in &nbrs[i] {
                m += w[(i, j)] * (x[i] - x[j]) * e(i, j).transpose();
                m += 2.0 * bend(i, j) * rot[j];
            }
            rot[i] = rotation(&m);
        }
    };
    for _ in 0..iterations {
        local(&x, &mut rot);
        let mut rhs = DMatrix::<f64>::zeros(free.len(), 3);
        for (a, &i) in free.iter().enumerate() {
            let mut acc = Vector3::zeros();
            for &j in &nbrs[i] {
                acc += 0.5 * w[(i, j)] * (rot[i] + rot[j]) * e(i, j);
                if is_fixed[j] {
                    acc += w[(i, j)] * x[j];
                }
            }
            for d in 0..3 {
                rhs[(a, d)] = acc[d];
            }
        }
        let sol = chol.solve(&rhs);
        for (a, &i) in free.iter().enumerate() {
            x[i] = Vector3::new(sol[(a, 0)], sol[(a, 1)], sol[(a, 2)]);
        }
    }
    local(&x, &mut rot);
    let out = x.iter().map(|p| [p[0], p[1], p[2]]).collect();
    (out, energy(&x, &rot))
}

#[test]
fn converged_shape_and_energy_agree_with_a_dense_reference() {
    // 12 × 10 vertices: small enough for the dense reference to converge here.
    let mesh = tube(12, 10);
    let ext = extent(&mesh.0);
    let cons = bbox_constraints(&mesh.0, None, 60.0, 0.3);
    for alpha in [0.02, 0.5] {
        let (mut s, cur, report) = run(
            &mesh,
            &cons,
            &options(Method::Anderson, alpha),
            &StopRule::gradient(20_000, 1e-11),
        );
        assert!(
            report.converged,
            "α={alpha}: {} iterations",
            report.iterations
        );
        let fixed: Vec<(u32, [f64; 3])> = s.targets().collect();
        let (reference, reference_energy) = dense_sre(&mesh.0, &mesh.1, &fixed, alpha, 3000);
        let d = max_dist(&cur, &reference);
        assert!(d < 1e-6 * ext, "α={alpha}: shapes {d} apart (extent {ext})");
        // The solver's energy of the reference shape (rotations settled by its own
        // sweeps) is the reference's.
        let ours = s.energy(&reference).expect("energy");
        let rel = (ours - reference_energy).abs() / reference_energy;
        assert!(rel < 1e-8, "α={alpha}: {ours} vs {reference_energy}");
        // And the bending term matters at this α: the spokes energy's minimum differs.
        let spokes = SolverOptions {
            energy: EnergyKind::Spokes,
            ..options(Method::Anderson, alpha)
        };
        let (_, plain, _) = run(&mesh, &cons, &spokes, &StopRule::gradient(20_000, 1e-9));
        assert!(max_dist(&plain, &cur) > 1e-3 * ext, "α={alpha}");
    }
}

/// Largest change of the angle between the normals of two triangles sharing an edge,
/// from `rest` to `cur` (radians): a crease shows as a large value.
fn max_crease(rest: &[[f64; 3]], cur: &[[f64; 3]], tris: &[[u32; 3]], away: &[bool]) -> f64 {
    let normal = |p: &[[f64; 3]], t: &[u32; 3]| {
        let q = t.map(|v| Vector3::from(p[v as usize]));
        (q[1] - q[0]).cross(&(q[2] - q[0])).normalize()
    };
    let mut by_edge = std::collections::HashMap::new();
    for (f, t) in tris.iter().enumerate() {
        if !t.iter().all(|&v| away[v as usize]) {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
            by_edge.entry((a, b)).or_insert_with(Vec::new).push(f);
        }
    }
    let mut worst: f64 = 0.0;
    for faces in by_edge.values().filter(|f| f.len() == 2) {
        let (f, g) = (&tris[faces[0]], &tris[faces[1]]);
        let angle = |p: &[[f64; 3]]| normal(p, f).dot(&normal(p, g)).clamp(-1.0, 1.0).acos();
        worst = worst.max((angle(cur) - angle(rest)).abs());
    }
    worst
}

#[test]
fn the_bending_term_removes_the_crease_of_a_sideways_drag() {
    // The blob demo's shape at 2 562 vertices; the top 10 % dragged sideways by 40 % of
    // the height, the bottom 10 % static.
    let mut sphere = cactus_mesh::demo::icosphere(4);
    for p in &mut sphere.positions {
        let [x, y, z] = *p;
        let r = 1.0
            + 0.12 * (3.0 * x).sin() * (2.0 * y).cos()
            + 0.08 * (2.5 * z + 1.0).sin() * (1.5 * x).cos();
        *p = [0.9 * r * x, 1.5 * r * y, 0.8 * r * z];
    }
    let mesh: Mesh = (sphere.positions, sphere.triangles);
    let cons = bbox_constraints(&mesh.0, None, 0.0, 0.4);
    let rule = StopRule::gradient(5_000, 1e-6);
    let spokes = SolverOptions {
        energy: EnergyKind::Spokes,
        ..options(Method::Anderson, 0.0)
    };
    let (_, plain, _) = run(&mesh, &cons, &spokes, &rule);
    let (_, smooth, report) = run(&mesh, &cons, &options(Method::Anderson, 0.02), &rule);
    assert!(report.converged, "{} iterations", report.iterations);
    // Away from the constraints: vertices at least three edges from a constrained one.
    let mut away = vec![true; mesh.0.len()];
    for v in cons.static_vertices.iter().chain(&cons.handles[0].vertices) {
        away[*v as usize] = false;
    }
    for _ in 0..3 {
        let near: Vec<bool> = away.iter().map(|a| !a).collect();
        for t in &mesh.1 {
            if t.iter().any(|&v| near[v as usize]) {
                t.iter().for_each(|&v| away[v as usize] = false);
            }
        }
    }
    let a = max_crease(&mesh.0, &plain, &mesh.1, &away);
    let b = max_crease(&mesh.0, &smooth, &mesh.1, &away);
    eprintln!("largest normal-angle change: spokes {a:.3} rad, smooth-rotations {b:.3} rad");
    assert!(b < 0.3 * a, "spokes {a}, smooth-rotations {b}");
}

#[test]
fn multilevel_runs_as_anderson_with_the_bending_term_and_gets_its_levels_back_without() {
    let mesh = tube(32, 160);
    let cons = bbox_constraints(&mesh.0, None, 90.0, 0.5);
    let mut s = ArapSolver::new(&mesh.0, &mesh.1, &cons, &options(Method::Multilevel, 0.02))
        .expect("setup");
    assert!(s.coarse_level_sizes().is_empty());
    s.set_smoothness(0.0).expect("α = 0");
    assert!(
        !s.coarse_level_sizes().is_empty(),
        "plain spokes: a coarse level"
    );
    s.set_smoothness(0.5).expect("α = 0.5");
    assert!(s.coarse_level_sizes().is_empty());
    // And the same iterates as Anderson's.
    let rule = StopRule::gradient(30, 0.0);
    let (_, a, _) = run(&mesh, &cons, &options(Method::Multilevel, 0.5), &rule);
    let (_, b, _) = run(&mesh, &cons, &options(Method::Anderson, 0.5), &rule);
    assert!(a == b, "multilevel with the bending term is anderson");
}

#[test]
fn an_energy_query_between_iterations_changes_nothing() {
    // The local step keeps the covariances of cells whose vertices are all constrained
    // while the targets stay; a query at another shape (constrained vertices elsewhere)
    // recomputes every covariance, so the run must not reuse the kept ones afterwards.
    let mesh = tube(24, 40);
    let cons = bbox_constraints(&mesh.0, None, 90.0, 0.5);
    let bits = |p: &[[f64; 3]]| p.iter().map(|q| q.map(f64::to_bits)).collect::<Vec<_>>();
    for method in [Method::LocalGlobal, Method::Anderson] {
        let opts = options(method, 0.5);
        let run_with = |query: bool| {
            let mut s = ArapSolver::new(&mesh.0, &mesh.1, &cons, &opts).expect("setup");
            s.init_positions(Init::Rest);
            let mut energies = Vec::new();
            for k in 0..12 {
                if query && k == 5 {
                    // Every vertex moved, the constrained ones too.
                    let other: Vec<[f64; 3]> = mesh
                        .0
                        .iter()
                        .map(|p| [1.3 * p[0], p[1] - 0.2, 0.7 * p[2]])
                        .collect();
                    let e = s.energy(&other).expect("energy query");
                    assert!(e.is_finite() && e > 0.0, "{method:?}: {e}");
                }
                let stats = s.iterate().expect("iterate");
                energies.push(stats.energy.to_bits());
            }
            (bits(&s.positions()), energies)
        };
        let (plain_pos, plain_energy) = run_with(false);
        let (query_pos, query_energy) = run_with(true);
        assert_eq!(plain_energy, query_energy, "{method:?}");
        assert_eq!(plain_pos, query_pos, "{method:?}");
    }
}
