//! Meshes with boundaries, several components, unreferenced vertices and degenerate
//! triangles; the input numbering kept (on a real mesh in the corpus suite, skipped
//! without the corpus, see `common::corpus`, and on a generated one).

mod common;

use cactus_arap::protocol::benchmark_constraints;
use cactus_arap::{
    ArapSolver, ConstraintSet, EnergyKind, Handle, Init, RigidTransform, SolverOptions, StopRule,
    VertexRole, WeightKind,
};
use common::*;

fn lift(t: f64) -> RigidTransform {
    RigidTransform {
        rotation: RigidTransform::rotation_from_axis_degrees([1.0, 0.0, 0.0], 25.0).unwrap(),
        translation: [0.0, 0.0, t],
        pivot: None,
    }
}

fn all_options() -> Vec<SolverOptions> {
    let mut v = Vec::new();
    for energy in [EnergyKind::Spokes, EnergyKind::SpokesAndRims] {
        for weights in [
            WeightKind::CotanClamped,
            WeightKind::Uniform,
            WeightKind::Cotan,
        ] {
            v.push(SolverOptions {
                energy,
                weights,
                ..SolverOptions::default()
            });
        }
    }
    v
}

fn assert_monotone(e: &[f64], what: &str) {
    for k in 1..e.len() {
        assert!(
            e[k] <= e[k - 1] + 1e-10 * e[0],
            "{what}: energy rose at {k}: {e:?}"
        );
    }
}

#[test]
fn open_grid_with_boundary() {
    let (rest, tris) = grid(15, 10, 3.0, 2.0, 0);
    let cons = benchmark_constraints(&rest, None);
    for opts in all_options() {
        let mut s = ArapSolver::new(&rest, &tris, &cons, &opts).expect("setup");
        let mut cur = s.init_positions(Init::Rest);
        let rep = s
            .solve(&mut cur, &StopRule::energy_change(20, 0.0))
            .expect("solve");
        assert!(cur.iter().flatten().all(|x| x.is_finite()));
        if opts.weights != WeightKind::Cotan {
            assert_monotone(&rep.energy, &format!("{opts:?}"));
        }
        assert!(rep.energy[20] < rep.energy[0]);
    }
}

#[test]
fn unconstrained_component_is_held_at_rest() {
    let (mut rest, mut tris) = grid(6, 6, 1.0, 1.0, 0);
    let (rest2, tris2) = grid(5, 5, 1.0, 1.0, 36);
    rest.extend(rest2.iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    tris.extend(tris2);
    let cons = ConstraintSet {
        static_vertices: (0..6).collect(),
        handles: vec![Handle {
            vertices: (30..36).collect(),
            transform: lift(0.4),
        }],
    };
    let mut s = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("setup");
    let comps = s.unconstrained_components();
    assert_eq!(comps.len(), 1);
    assert_eq!(comps[0].vertices, (36..61).collect::<Vec<u32>>());
    assert_eq!(s.free_vertex_count(), 36 - 12);
    assert!(s.roles()[40] == VertexRole::UnconstrainedComponent);
    let mut cur = s.init_positions(Init::Rest);
    let rep = s
        .solve(&mut cur, &StopRule::energy_change(30, 0.0))
        .expect("solve");
    assert_monotone(&rep.energy, "two components");
    for v in 36..61 {
        assert_eq!(
            cur[v], rest[v],
            "vertex {v} of the unconstrained component moved"
        );
    }
    assert!(max_dist(&cur[..36], &rest[..36]) > 0.1);
}

#[test]
fn every_component_constrained() {
    let (mut rest, mut tris) = grid(6, 6, 1.0, 1.0, 0);
    let (rest2, tris2) = grid(6, 6, 1.0, 1.0, 36);
    rest.extend(rest2.iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    tris.extend(tris2);
    let cons = ConstraintSet {
        static_vertices: (0..6).chain(36..42).collect(),
        handles: vec![
            Handle {
                vertices: (30..36).collect(),
                transform: lift(0.4),
            },
            Handle {
                vertices: (66..72).collect(),
                transform: lift(-0.4),
            },
        ],
    };
    let mut s = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("setup");
    assert!(s.unconstrained_components().is_empty());
    let mut cur = s.init_positions(Init::Rest);
    s.solve(&mut cur, &StopRule::energy_change(20, 0.0))
        .expect("solve");
    // The two halves deform in mirror: z displacement opposite.
    let dz1 = cur[20][2] - rest[20][2];
    let dz2 = cur[56][2] - rest[56][2];
    assert!(dz1 > 0.05 && (dz1 + dz2).abs() < 1e-9, "{dz1} {dz2}");
}

#[test]
fn unreferenced_vertices_stay_in_place() {
    let (mut rest, tris) = grid(6, 6, 1.0, 1.0, 0);
    rest.push([9.0, 9.0, 9.0]);
    rest.push([-1.0, 2.0, 3.0]);
    let cons = ConstraintSet {
        static_vertices: (0..6).collect(),
        handles: vec![Handle {
            vertices: (30..36).collect(),
            transform: lift(0.4),
        }],
    };
    for opts in all_options() {
        let mut s = ArapSolver::new(&rest, &tris, &cons, &opts).expect("setup");
        assert_eq!(s.free_vertex_count(), 24);
        assert_eq!(s.roles()[36], VertexRole::Unreferenced);
        assert!(s.unconstrained_components().is_empty());
        let mut cur = s.init_positions(Init::Laplacian);
        s.solve(&mut cur, &StopRule::energy_change(10, 0.0))
            .expect("solve");
        assert_eq!(cur[36], rest[36]);
        assert_eq!(cur[37], rest[37]);
        assert!(cur.iter().flatten().all(|x| x.is_finite()));
    }
}

#[test]
fn degenerate_triangles_give_finite_weights() {
    let (mut rest, mut tris) = grid(8, 8, 1.0, 1.0, 0);
    // Collapse vertex 27 onto 28: the triangles around that edge get zero area.
    rest[27] = rest[28];
    // Three collinear vertices and a triangle with a repeated index.
    let a = rest.len() as u32;
    rest.push([2.0, 0.0, 0.0]);
    rest.push([2.5, 0.0, 0.0]);
    rest.push([3.0, 0.0, 0.0]);
    tris.push([a, a + 1, a + 2]);
    tris.push([7, 7, 15]);
    let cons = ConstraintSet {
        static_vertices: (0..8).chain([a]).collect(),
        handles: vec![Handle {
            vertices: (56..64).collect(),
            transform: lift(0.3),
        }],
    };
    for opts in all_options() {
        if opts.weights == WeightKind::Cotan {
            continue; // raw cotangents may be indefinite; covered in bad_input.
        }
        let mut s = ArapSolver::new(&rest, &tris, &cons, &opts).expect("setup");
        let (_, _, w) = s.weights();
        assert!(w.iter().all(|x| x.is_finite() && *x > 0.0), "{opts:?}");
        let mut cur = s.init_positions(Init::Rest);
        let rep = s
            .solve(&mut cur, &StopRule::energy_change(15, 0.0))
            .expect("solve");
        assert!(cur.iter().flatten().all(|x| x.is_finite()), "{opts:?}");
        assert!(rep.energy.iter().all(|e| e.is_finite()));
        assert!(rep.rms_edge_error.iter().all(|e| e.is_finite()));
        assert_monotone(&rep.energy, &format!("degenerate {opts:?}"));
    }
}

/// The mesh loader's repairs never renumber; the solver keeps the caller's numbering in
/// its output even though it reorders internally.
#[test]
fn output_keeps_input_numbering() {
    let Some(dir) = corpus() else { return };
    check_output_keeps_input_numbering(load(&dir, "real/armadillo_1k.off"));
}

#[test]
fn output_keeps_input_numbering_on_a_generated_mesh() {
    check_output_keeps_input_numbering(lumpy_sphere());
}

fn check_output_keeps_input_numbering((rest, tris): Mesh) {
    // Reverse the numbering of the mesh and compare with the original.
    let n = rest.len();
    let rev: Vec<[f64; 3]> = rest.iter().rev().copied().collect();
    let rev_tris: Vec<[u32; 3]> = tris.iter().map(|t| t.map(|v| (n - 1) as u32 - v)).collect();
    let cons = benchmark_constraints(&rest, None);
    let map = |c: &ConstraintSet| ConstraintSet {
        static_vertices: c
            .static_vertices
            .iter()
            .map(|&v| (n - 1) as u32 - v)
            .collect(),
        handles: c
            .handles
            .iter()
            .map(|h| Handle {
                vertices: h.vertices.iter().map(|&v| (n - 1) as u32 - v).collect(),
                transform: h.transform,
            })
            .collect(),
    };
    let mut a = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("a");
    let mut b =
        ArapSolver::new(&rev, &rev_tris, &map(&cons), &SolverOptions::default()).expect("b");
    let mut ca = a.init_positions(Init::Rest);
    let mut cb = b.init_positions(Init::Rest);
    a.solve(&mut ca, &StopRule::energy_change(10, 0.0))
        .expect("solve");
    b.solve(&mut cb, &StopRule::energy_change(10, 0.0))
        .expect("solve");
    let cb_back: Vec<[f64; 3]> = cb.iter().rev().copied().collect();
    assert!(max_dist(&ca, &cb_back) < 1e-9 * extent(&rest));
}

/// No triangles at all: nothing is free, every vertex stays at rest, no panic.
#[test]
fn mesh_without_triangles() {
    let rest = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let cons = ConstraintSet {
        static_vertices: vec![0],
        handles: vec![Handle {
            vertices: vec![1],
            transform: RigidTransform::from_translation([0.0, 0.0, 1.0]),
        }],
    };
    let mut s = ArapSolver::new(&rest, &[], &cons, &SolverOptions::default()).expect("setup");
    assert_eq!(s.free_vertex_count(), 0);
    let mut cur = s.init_positions(Init::Laplacian);
    let rep = s
        .solve(&mut cur, &StopRule::energy_change(3, 1e-6))
        .expect("solve");
    assert_eq!(cur[1], [1.0, 0.0, 1.0]);
    assert_eq!(cur[2], rest[2]);
    assert_eq!(rep.energy[0], 0.0);
    assert!(rep.converged);
}

/// A single-vertex handle can be translated (its rotation has no effect on a lone
/// vertex's target), and an explicit pivot is honoured.
#[test]
fn single_vertex_handle_and_explicit_pivot() {
    let (rest, tris) = grid(6, 6, 1.0, 1.0, 0);
    let t = RigidTransform {
        rotation: RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 90.0).unwrap(),
        translation: [0.0, 0.0, 0.5],
        pivot: None,
    };
    let cons = ConstraintSet {
        static_vertices: (0..6).collect(),
        handles: vec![Handle {
            vertices: vec![35],
            transform: t,
        }],
    };
    let mut s = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("setup");
    let mut cur = s.init_positions(Init::Rest);
    s.solve(&mut cur, &StopRule::energy_change(10, 0.0))
        .expect("solve");
    assert_eq!(cur[35], [rest[35][0], rest[35][1], 0.5]);
    let pivoted = RigidTransform {
        pivot: Some([0.0, 0.0, 0.0]),
        ..t
    };
    s.set_handle_transforms(&[pivoted]).expect("move");
    s.step(&mut cur).expect("step");
    // (1, 1, 0) rotated 90° about z through the origin is (−1, 1, 0), then lifted.
    assert!(max_dist(&[cur[35]], &[[-1.0, 1.0, 0.5]]) < 1e-12);
}
