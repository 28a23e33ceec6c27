//! Agreement with an independent dense reference implementation (nalgebra) for both
//! energies: on small real meshes (the corpus suite, skipped without the corpus; see
//! `common::corpus`) and on small meshes generated in code (always).

mod common;

use cactus_arap::protocol::benchmark_constraints;
use cactus_arap::{ArapSolver, EnergyKind, Init, Method, SolverOptions, WeightKind};
use common::*;
use nalgebra::{DMatrix, Matrix3, Vector3};

fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

/// Half cotangent of the angle at corner k of triangle `t` (weights the opposite edge).
fn half_cot(rest: &[[f64; 3]], t: [u32; 3], k: usize) -> f64 {
    let a = v3(rest[t[k] as usize]);
    let b = v3(rest[t[(k + 1) % 3] as usize]);
    let c = v3(rest[t[(k + 2) % 3] as usize]);
    let u = b - a;
    let v = c - a;
    0.5 * u.dot(&v) / u.cross(&v).norm()
}

fn mean_positive(v: impl Iterator<Item = f64>) -> f64 {
    let (s, c) = v
        .filter(|&x| x > 0.0)
        .fold((0.0, 0), |(s, c), x| (s + x, c + 1));
    s / c as f64
}

/// Dense ARAP: `iterations` local/global steps from rest with `fixed` vertices at their
/// targets, in libigl's order (local then global), cotan-clamped weights.
fn dense_arap(
    rest: &[[f64; 3]],
    tris: &[[u32; 3]],
    fixed: &[(u32, [f64; 3])],
    energy: EnergyKind,
    iterations: usize,
) -> Vec<[f64; 3]> {
    // The smooth-rotations reference is `dense_sre` in tests/smooth_rotations.rs.
    assert_ne!(energy, EnergyKind::SmoothRotations);
    let n = rest.len();
    let mut h: Vec<[f64; 3]> = tris
        .iter()
        .map(|&t| {
            [
                half_cot(rest, t, 0),
                half_cot(rest, t, 1),
                half_cot(rest, t, 2),
            ]
        })
        .collect();
    let mut w = DMatrix::<f64>::zeros(n, n);
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let a = tri[(k + 1) % 3] as usize;
            let b = tri[(k + 2) % 3] as usize;
            w[(a, b)] += h[t][k];
            w[(b, a)] += h[t][k];
        }
    }
    let edge = |i: usize, j: usize| v3(rest[i]) - v3(rest[j]);
    match energy {
        EnergyKind::Spokes | EnergyKind::SmoothRotations => {
            let floor = 1e-8 * mean_positive(w.iter().copied().filter(|&x| x != 0.0));
            let mask = w.map(|x| x != 0.0);
            for i in 0..n {
                for j in 0..n {
                    if mask[(i, j)] {
                        w[(i, j)] = w[(i, j)].max(floor);
                    }
                }
            }
        }
        EnergyKind::SpokesAndRims => {
            let floor = 1e-8 * mean_positive(h.iter().flatten().copied());
            h.iter_mut().flatten().for_each(|x| *x = x.max(floor));
            w.fill(0.0);
            for (t, tri) in tris.iter().enumerate() {
                for k in 0..3 {
                    let a = tri[(k + 1) % 3] as usize;
                    let b = tri[(k + 2) % 3] as usize;
                    w[(a, b)] += h[t][k];
                    w[(b, a)] += h[t][k];
                }
            }
        }
    }
    let mut is_fixed = vec![false; n];
    let mut x: Vec<Vector3<f64>> = rest.iter().map(|&p| v3(p)).collect();
    for &(v, t) in fixed {
        is_fixed[v as usize] = true;
        x[v as usize] = v3(t);
    }
    let free: Vec<usize> = (0..n).filter(|&v| !is_fixed[v]).collect();
    let nf = free.len();
    let mut l = DMatrix::<f64>::zeros(nf, nf);
    for (a, &i) in free.iter().enumerate() {
        for (b, &j) in free.iter().enumerate() {
            l[(a, b)] = if a == b { w.row(i).sum() } else { -w[(i, j)] };
        }
    }
    let chol = l.cholesky().expect("dense Cholesky");
    for _ in 0..iterations {
        let mut rot = vec![Matrix3::<f64>::zeros(); n];
        match energy {
            EnergyKind::Spokes | EnergyKind::SmoothRotations => {
                for (i, r) in rot.iter_mut().enumerate() {
                    let mut m = Matrix3::zeros();
                    for j in 0..n {
                        if w[(i, j)] != 0.0 {
                            m += w[(i, j)] * (x[i] - x[j]) * edge(i, j).transpose();
                        }
                    }
                    *r = rotation(&m);
                }
            }
            EnergyKind::SpokesAndRims => {
                let mut m = vec![Matrix3::<f64>::zeros(); n];
                for (t, tri) in tris.iter().enumerate() {
                    let mut mt = Matrix3::zeros();
                    for k in 0..3 {
                        let a = tri[(k + 1) % 3] as usize;
                        let b = tri[(k + 2) % 3] as usize;
                        mt += h[t][k] * (x[a] - x[b]) * edge(a, b).transpose();
                    }
                    for &v in tri {
                        m[v as usize] += mt;
                    }
                }
                for (r, mi) in rot.iter_mut().zip(&m) {
                    *r = rotation(mi);
                }
            }
        }
        let mut b = vec![Vector3::<f64>::zeros(); n];
        match energy {
            EnergyKind::Spokes | EnergyKind::SmoothRotations => {
                for i in 0..n {
                    for j in 0..n {
                        if w[(i, j)] != 0.0 {
                            b[i] += 0.5 * w[(i, j)] * (rot[i] + rot[j]) * edge(i, j);
                        }
                    }
                }
            }
            EnergyKind::SpokesAndRims => {
                for (t, tri) in tris.iter().enumerate() {
                    let rs = rot[tri[0] as usize] + rot[tri[1] as usize] + rot[tri[2] as usize];
                    for k in 0..3 {
                        let a = tri[(k + 1) % 3] as usize;
                        let bb = tri[(k + 2) % 3] as usize;
                        let v = (h[t][k] / 3.0) * rs * edge(a, bb);
                        b[a] += v;
                        b[bb] -= v;
                    }
                }
            }
        }
        let mut rhs = DMatrix::<f64>::zeros(nf, 3);
        for (a, &i) in free.iter().enumerate() {
            let mut acc = b[i];
            for j in 0..n {
                if is_fixed[j] && w[(i, j)] != 0.0 {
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
    x.iter().map(|p| [p[0], p[1], p[2]]).collect()
}

/// Five plain local-global iterations of the sparse solver from rest, under the benchmark constraints, agree
/// with five of the dense reference to 1e-9 × the extent; returns the sparse result.
fn assert_matches_dense(
    label: &str,
    rest: &[[f64; 3]],
    tris: &[[u32; 3]],
    energy: EnergyKind,
) -> Vec<[f64; 3]> {
    let cons = benchmark_constraints(rest, None);
    let ext = extent(rest);
    // The paper's plain iteration, which the dense reference repeats step by step.
    let opts = SolverOptions {
        energy,
        weights: WeightKind::CotanClamped,
        method: Method::LocalGlobal,
        ..SolverOptions::default()
    };
    let mut s = ArapSolver::new(rest, tris, &cons, &opts).expect("setup");
    let fixed: Vec<(u32, [f64; 3])> = s.targets().collect();
    let mut cur = s.init_positions(Init::Rest);
    for _ in 0..5 {
        s.step(&mut cur).expect("step");
    }
    let reference = dense_arap(rest, tris, &fixed, energy, 5);
    let d = max_dist(&cur, &reference);
    assert!(
        d < 1e-9 * ext,
        "{label} {energy:?}: off by {d} (extent {ext})"
    );
    cur
}

/// Both energies match the dense reference, and the deformation is not trivial.
fn assert_both_energies_match_dense(label: &str, rest: &[[f64; 3]], tris: &[[u32; 3]]) {
    for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
        let cur = assert_matches_dense(label, rest, tris, energy);
        // And the deformation is not trivial.
        assert!(max_dist(&cur, rest) > 0.05 * extent(rest), "{label}");
    }
}

#[test]
fn sparse_solver_matches_dense_reference() {
    let Some(dir) = corpus() else { return };
    for mesh in ["real/decimated-knight.off", "real/armadillo_1k.off"] {
        let (rest, tris) = load(&dir, mesh);
        assert_both_energies_match_dense(mesh, &rest, &tris);
    }
}

/// The same on a closed irregular mesh and a genus-1 one, generated in code.
#[test]
fn sparse_solver_matches_dense_reference_on_generated_meshes() {
    for (label, (rest, tris)) in [
        ("lumpy sphere", lumpy_sphere()),
        ("lumpy torus (genus 1)", lumpy_torus()),
    ] {
        assert_both_energies_match_dense(label, &rest, &tris);
    }
}

/// Every 7th triangle flipped.
fn flip_every_7th(tris: &mut [[u32; 3]]) {
    for (t, tri) in tris.iter_mut().enumerate() {
        if t % 7 == 0 {
            tri.swap(1, 2);
        }
    }
}

/// Inconsistently oriented triangles put some rims off the adjacency slots (see
/// `cactus_arap::rims`): the result must not change.
#[test]
fn inconsistent_orientation_matches_dense_reference() {
    let Some(dir) = corpus() else { return };
    let (rest, mut tris) = load(&dir, "real/decimated-knight.off");
    flip_every_7th(&mut tris);
    assert_matches_dense(
        "knight, every 7th triangle flipped",
        &rest,
        &tris,
        EnergyKind::SpokesAndRims,
    );
}

#[test]
fn inconsistent_orientation_matches_dense_reference_on_a_generated_mesh() {
    let (rest, mut tris) = lumpy_sphere();
    flip_every_7th(&mut tris);
    assert_matches_dense(
        "lumpy sphere, every 7th triangle flipped",
        &rest,
        &tris,
        EnergyKind::SpokesAndRims,
    );
}
