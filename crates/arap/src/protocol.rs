//! The benchmark protocols, shared by `cactus bench`, the convergence benchmark and the
//! tests. All select along the longest bounding-box axis `a` (then `b = a + 1`,
//! `c = a + 2`, mod 3) the bottom 10% and the top 10% of the vertices:
//! - [`benchmark_constraints`] (the protocol of `../shared/meshes/README.md`): the bottom
//!   is static, the top one handle rotated 30° about `b` through its centroid and moved
//!   0.15 × the longest extent along `c`;
//! - [`bbox_constraints`]: the same with any angle and move (the convergence benchmark's
//!   large edit is 90° and 0.5);
//! - [`twist_constraints`]: two handles and no static vertex, the bottom turned by
//!   `−degrees/2` and the top by `+degrees/2` about `a`.

use crate::constraints::{ConstraintSet, Handle};
use crate::transform::RigidTransform;

/// Constraints of the benchmark protocol for `rest_pos` (n × 3). Only vertices with
/// `referenced[v]` (when given, length n) are selected. Returns an empty set for an empty
/// or flat mesh.
pub fn benchmark_constraints(rest_pos: &[[f64; 3]], referenced: Option<&[bool]>) -> ConstraintSet {
    bbox_constraints(rest_pos, referenced, 30.0, 0.15)
}

/// The bottom and top 10% along the longest axis `a` (see the module docs), with that
/// axis and the longest extent; `None` for an empty or flat mesh.
fn ends(
    rest_pos: &[[f64; 3]],
    referenced: Option<&[bool]>,
) -> Option<(Vec<u32>, Vec<u32>, usize, f64)> {
    let use_v = |v: usize| referenced.is_none_or(|r| r.get(v).copied().unwrap_or(false));
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (v, p) in rest_pos.iter().enumerate() {
        if use_v(v) {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let a = (0..3)
        .max_by(|&x, &y| ext[x].total_cmp(&ext[y]))
        .unwrap_or(0);
    if ext[a].is_nan() || ext[a] <= 0.0 {
        return None;
    }
    let mut static_vertices = Vec::new();
    let mut handle = Vec::new();
    for (v, p) in rest_pos.iter().enumerate() {
        if !use_v(v) {
            continue;
        }
        if p[a] <= lo[a] + 0.1 * ext[a] {
            static_vertices.push(v as u32);
        } else if p[a] >= hi[a] - 0.1 * ext[a] {
            handle.push(v as u32);
        }
    }
    Some((static_vertices, handle, a, ext[a]))
}

/// The bottom 10% static, the top 10% one handle rotated `degrees` about axis `b` through
/// its centroid and moved `move_fraction` × the longest extent along `c`. Empty for an
/// empty or flat mesh.
pub fn bbox_constraints(
    rest_pos: &[[f64; 3]],
    referenced: Option<&[bool]>,
    degrees: f64,
    move_fraction: f64,
) -> ConstraintSet {
    let Some((static_vertices, handle, a, extent)) = ends(rest_pos, referenced) else {
        return ConstraintSet::default();
    };
    let mut axis = [0.0; 3];
    axis[(a + 1) % 3] = 1.0;
    let mut translation = [0.0; 3];
    translation[(a + 2) % 3] = move_fraction * extent;
    let rotation = RigidTransform::rotation_from_axis_degrees(axis, degrees)
        .unwrap_or(RigidTransform::IDENTITY.rotation);
    ConstraintSet {
        static_vertices,
        handles: vec![Handle {
            vertices: handle,
            transform: RigidTransform {
                rotation,
                translation,
                pivot: None,
            },
        }],
    }
}

/// Two handles, no static vertex: the bottom 10% turned by `−degrees/2` and the top 10%
/// by `+degrees/2` about the longest axis, each through its centroid. Empty for an empty
/// or flat mesh.
pub fn twist_constraints(
    rest_pos: &[[f64; 3]],
    referenced: Option<&[bool]>,
    degrees: f64,
) -> ConstraintSet {
    let Some((bottom, top, a, _)) = ends(rest_pos, referenced) else {
        return ConstraintSet::default();
    };
    let mut axis = [0.0; 3];
    axis[a] = 1.0;
    let turn = |d: f64| RigidTransform {
        rotation: RigidTransform::rotation_from_axis_degrees(axis, d)
            .unwrap_or(RigidTransform::IDENTITY.rotation),
        translation: [0.0; 3],
        pivot: None,
    };
    ConstraintSet {
        static_vertices: Vec::new(),
        handles: vec![
            Handle {
                vertices: bottom,
                transform: turn(-0.5 * degrees),
            },
            Handle {
                vertices: top,
                transform: turn(0.5 * degrees),
            },
        ],
    }
}

/// What [`time_iterations`] measured: the wall time of every iteration and the energies
/// (the start's, then one per iteration).
#[derive(Clone, Debug, Default)]
pub struct IterationTimes {
    /// Milliseconds per iteration, in order.
    pub ms: Vec<f64>,
    /// The energy before the first iteration, then after each (model units²).
    pub energies: Vec<f64>,
}

impl IterationTimes {
    /// The median milliseconds per iteration (the mean of the middle two for an even
    /// count; 0 for none): the figure `cactus bench` and the `iterate` example report.
    pub fn median_ms(&self) -> f64 {
        let mut s = self.ms.clone();
        s.sort_by(f64::total_cmp);
        match s.len() {
            0 => 0.0,
            n if n % 2 == 1 => s[n / 2],
            n => 0.5 * (s[n / 2 - 1] + s[n / 2]),
        }
    }

    /// The fastest iteration (milliseconds; 0 for none): the least disturbed by other
    /// load on the machine.
    pub fn min_ms(&self) -> f64 {
        self.ms.iter().copied().reduce(f64::min).unwrap_or(0.0)
    }
}

/// The per-iteration timing of the benchmark protocol: `iterations` plain
/// [`crate::ArapSolver::iterate`] calls on the solver's own shape from rest (the
/// editor's loop), each timed with [`std::time::Instant`]. Not for
/// wasm32-unknown-unknown, which has no clock.
#[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
pub fn time_iterations(
    solver: &mut crate::ArapSolver,
    iterations: usize,
) -> Result<IterationTimes, crate::ArapError> {
    solver.init_positions(crate::Init::Rest);
    let mut times = IterationTimes {
        ms: Vec::with_capacity(iterations),
        energies: Vec::with_capacity(iterations + 1),
    };
    for it in 0..iterations {
        let t = std::time::Instant::now();
        let stats = solver.iterate()?;
        times.ms.push(t.elapsed().as_secs_f64() * 1e3);
        if it == 0 {
            times.energies.push(stats.energy_before);
        }
        times.energies.push(stats.energy);
    }
    Ok(times)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_of_an_even_count_is_the_mean_of_the_middle_two() {
        let t = |ms: &[f64]| IterationTimes {
            ms: ms.to_vec(),
            energies: Vec::new(),
        };
        assert_eq!(t(&[5.0, 1.0, 3.0]).median_ms(), 3.0);
        assert_eq!(t(&[4.0, 1.0, 3.0, 2.0]).median_ms(), 2.5);
        assert_eq!(t(&[4.0, 1.0, 3.0, 2.0]).min_ms(), 1.0);
        assert_eq!(t(&[]).median_ms(), 0.0);
        assert_eq!(t(&[]).min_ms(), 0.0);
    }

    #[test]
    fn timed_iterations_are_the_solver_s_own_loop() {
        let mesh = cactus_mesh::demo::build("bar").expect("bar demo").mesh;
        let cons = benchmark_constraints(&mesh.positions, None);
        let options = crate::SolverOptions {
            method: crate::Method::LocalGlobal,
            ..crate::SolverOptions::default()
        };
        let mut a = crate::ArapSolver::new(&mesh.positions, &mesh.triangles, &cons, &options)
            .expect("setup");
        let times = time_iterations(&mut a, 4).expect("iterations");
        assert_eq!(times.ms.len(), 4);
        assert_eq!(times.energies.len(), 5);
        // The same energies as iterating by hand from rest.
        let mut b = crate::ArapSolver::new(&mesh.positions, &mesh.triangles, &cons, &options)
            .expect("setup");
        b.init_positions(crate::Init::Rest);
        for e in &times.energies[1..] {
            assert_eq!(b.iterate().expect("iterate").energy.to_bits(), e.to_bits());
        }
    }
}
