//! Every bad input gives a typed error with a clear message, never a panic or NaN.

mod common;

use cactus_arap::{
    ArapError, ArapSolver, ConstraintSet, Handle, Init, RigidTransform, SolverOptions, WeightKind,
};
use common::*;

fn grid_mesh() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    grid(6, 6, 1.0, 1.0, 0)
}

fn handle(vertices: Vec<u32>, t: RigidTransform) -> Handle {
    Handle {
        vertices,
        transform: t,
    }
}

fn setup(cons: &ConstraintSet) -> Result<ArapSolver, ArapError> {
    let (rest, tris) = grid_mesh();
    ArapSolver::new(&rest, &tris, cons, &SolverOptions::default())
}

fn ok_constraints() -> ConstraintSet {
    ConstraintSet {
        static_vertices: vec![0, 1, 2],
        handles: vec![handle(
            vec![33, 34, 35],
            RigidTransform::from_translation([0.0, 0.0, 0.3]),
        )],
    }
}

#[test]
fn no_constraints() {
    let err = setup(&ConstraintSet::default()).unwrap_err();
    assert_eq!(err, ArapError::NoConstraints);
    assert!(err.to_string().contains("no constraints"));
    // Handles without vertices count as no constraint either... but are reported as empty
    // handles when other constraints exist.
    let cons = ConstraintSet {
        static_vertices: vec![0],
        handles: vec![handle(vec![], RigidTransform::IDENTITY)],
    };
    assert_eq!(
        setup(&cons).unwrap_err(),
        ArapError::EmptyHandle { handle: 0 }
    );
}

#[test]
fn indices_out_of_range() {
    let mut cons = ok_constraints();
    cons.static_vertices.push(36);
    let err = setup(&cons).unwrap_err();
    assert!(
        matches!(
            err,
            ArapError::IndexOutOfRange {
                index: 36,
                vertex_count: 36,
                ..
            }
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("static anchors"), "{err}");

    let mut cons = ok_constraints();
    cons.handles[0].vertices.push(1000);
    let err = setup(&cons).unwrap_err();
    assert!(
        err.to_string().contains("handle 0") && err.to_string().contains("1000"),
        "{err}"
    );

    let (rest, mut tris) = grid_mesh();
    tris[7] = [0, 1, 99];
    let err =
        ArapSolver::new(&rest, &tris, &ok_constraints(), &SolverOptions::default()).unwrap_err();
    assert!(err.to_string().contains("triangle 7"), "{err}");

    // An empty mesh with constraints: out of range, not a panic.
    let err = ArapSolver::new(&[], &[], &ok_constraints(), &SolverOptions::default()).unwrap_err();
    assert!(matches!(
        err,
        ArapError::IndexOutOfRange {
            vertex_count: 0,
            ..
        }
    ));
}

#[test]
fn conflicting_groups() {
    let mut cons = ok_constraints();
    cons.handles[0].vertices.push(1);
    let err = setup(&cons).unwrap_err();
    assert_eq!(
        err,
        ArapError::ConflictingConstraint {
            vertex: 1,
            first: "static anchors".into(),
            second: "handle 0".into()
        }
    );
    // Duplicates inside one group are fine.
    let mut cons = ok_constraints();
    cons.static_vertices.push(0);
    cons.handles[0].vertices.push(33);
    assert!(setup(&cons).is_ok());
}

#[test]
fn non_finite_input() {
    let (mut rest, tris) = grid_mesh();
    rest[5][1] = f64::NAN;
    let err =
        ArapSolver::new(&rest, &tris, &ok_constraints(), &SolverOptions::default()).unwrap_err();
    assert_eq!(err, ArapError::NonFiniteRestPosition { vertex: 5 });

    let mut cons = ok_constraints();
    cons.handles[0].transform.translation[2] = f64::INFINITY;
    assert_eq!(
        setup(&cons).unwrap_err(),
        ArapError::NonFiniteTarget { handle: 0 }
    );

    let mut s = setup(&ok_constraints()).expect("setup");
    let mut t = RigidTransform::IDENTITY;
    t.pivot = Some([f64::NAN, 0.0, 0.0]);
    assert_eq!(
        s.set_handle_transforms(&[t]).unwrap_err(),
        ArapError::NonFiniteTarget { handle: 0 }
    );
    // Huge but finite numbers that overflow in the target.
    let t2 = RigidTransform {
        rotation: RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 180.0).unwrap(),
        translation: [0.0; 3],
        pivot: Some([f64::MAX, 0.0, 0.0]),
    };
    assert_eq!(
        s.set_handle_transforms(&[t2]).unwrap_err(),
        ArapError::NonFiniteTarget { handle: 0 }
    );

    // A NaN warm start is refused, and the solver still works afterwards.
    let mut cur = s.init_positions(Init::Rest);
    cur[10][0] = f64::NAN;
    assert_eq!(
        s.step(&mut cur).unwrap_err(),
        ArapError::NonFinitePosition { vertex: 10 }
    );
    let mut cur = s.init_positions(Init::Rest);
    let st = s.step(&mut cur).expect("step");
    assert!(st.energy.is_finite() && cur.iter().flatten().all(|x| x.is_finite()));
}

#[test]
fn bad_rotation_and_counts() {
    let mut s = setup(&ok_constraints()).expect("setup");
    let mut t = RigidTransform::IDENTITY;
    t.rotation[0][0] = 2.0;
    assert!(matches!(
        s.set_handle_transforms(&[t]).unwrap_err(),
        ArapError::NotARotation { handle: 0, .. }
    ));
    let mut refl = RigidTransform::IDENTITY;
    refl.rotation[2][2] = -1.0;
    let err = s.set_handle_transforms(&[refl]).unwrap_err();
    assert!(err.to_string().contains("reflection"), "{err}");
    assert_eq!(
        s.set_handle_transforms(&[]).unwrap_err(),
        ArapError::HandleCountMismatch {
            expected: 1,
            got: 0
        }
    );
    let mut short = vec![[0.0; 3]; 5];
    assert_eq!(
        s.step(&mut short).unwrap_err(),
        ArapError::PositionCountMismatch {
            expected: 36,
            got: 5
        }
    );
    assert!(RigidTransform::rotation_from_axis_degrees([0.0; 3], 10.0).is_none());
}

/// Raw cotangent weights are those of the linear finite-element stiffness matrix, which
/// is positive semi-definite; the factorization fails when a free vertex touches only
/// zero-area triangles (all its weights are 0).
#[test]
fn factorization_failure_is_reported() {
    let (mut rest, mut tris) = grid(4, 4, 1.0, 1.0, 0);
    let a = rest.len() as u32;
    rest.push([2.0, 0.0, 0.0]);
    rest.push([2.5, 0.0, 0.0]);
    rest.push([3.0, 0.0, 0.0]);
    tris.push([a, a + 1, a + 2]);
    tris.push([3, a, 7]);
    let cons = ConstraintSet {
        static_vertices: vec![0, 1, 2, 3],
        handles: vec![handle(
            vec![12, 13, 14, 15],
            RigidTransform::from_translation([0.0, 0.0, 0.2]),
        )],
    };
    let raw = SolverOptions {
        weights: WeightKind::Cotan,
        ..SolverOptions::default()
    };
    let err = ArapSolver::new(&rest, &tris, &cons, &raw).unwrap_err();
    assert!(
        matches!(err, ArapError::FactorizationFailed { .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("not positive definite"));
    // Clamped weights (with their positive floor) handle the same mesh.
    let mut s = ArapSolver::new(&rest, &tris, &cons, &SolverOptions::default()).expect("clamped");
    let mut cur = s.init_positions(Init::Rest);
    s.step(&mut cur).expect("step");
    assert!(cur.iter().flatten().all(|x| x.is_finite()));
}
