//! The coarse levels of [`crate::Method::Multilevel`]: a clustering of the mesh into a
//! graph four times smaller (recursively, while a level has over [`MIN_FREE`] free
//! nodes), ARAP solved there, and its rotations carried back to the mesh as the start of
//! the fine iterations.
//!
//! # Why
//! Local-global iterations remove high-frequency error in a few steps but the lowest
//! frequencies (a whole limb swinging into place) one small factor at a time, in a number
//! of iterations that grows with the mesh. On a graph a dozen times smaller the same
//! modes take far fewer, far cheaper iterations, and below it the next level helps it in
//! turn.
//!
//! # Several minima
//! ARAP is not convex: a large edit (a limb turned 90°) has several local minima, and
//! which one an iteration settles in depends on where it starts. The coarse start is a
//! different start from the rest shape, so the multilevel method can settle in another
//! minimum than the plain iteration from rest: measured, a lower one on armadillo_43k
//! (1.3 % below), the same one on a long tube bent 60° or 90° with a small move, and a
//! 0.13 % higher one on that tube bent 90° and moved half its length.
//!
//! # The coarse problem
//! - **Clusters** ([`crate::clustering`]): connected, about [`CLUSTER_SIZE`] vertices,
//!   each of one class (free, static, or one handle), so every coarse node is free,
//!   static or in one handle, as all its vertices are. Vertices of components held at
//!   rest count as static; unreferenced vertices belong to no cluster.
//! - **Rest positions**: the mean rest position of each cluster.
//! - **Weights**: `W_IJ = Σ w_ij` over the fine edges between clusters `I` and `J` (the
//!   Galerkin coarsening `Pᵀ L P` of the Laplacian with piecewise-constant `P`), with the
//!   spokes energy on that graph. Positive fine weights give positive coarse weights.
//! - **Constraints**: static clusters are static; a handle's clusters form the same
//!   handle with the same transform about the *fine* handle's pivot (the coarse centroid
//!   differs), so every coarse target is the fine rigid motion of the cluster centre.
//!
//! Degenerate levels: a coarse level exists only above [`MIN_FREE`] free vertices, and
//! every free vertex is in a free cluster, so a coarse level always has free nodes; a
//! component smaller than a cluster is one cluster (static if anchored or held at rest);
//! a handle none of whose vertices is referenced, or a coarse setup that fails, leaves
//! the solver without a coarse level (it then iterates as `anderson`).
//!
//! The coarse solver is an [`ArapSolver`] itself, with [`crate::Method::Multilevel`], so
//! a coarse level that is still large has its own coarser level.
//!
//! # Prolongation
//! After the coarse solve, every fine vertex takes the rotation fitted to its cluster;
//! one fine global solve with these rotations gives the fine shape. The fine solver takes
//! it only when its energy is below that of the shape it had (see `ArapSolver::iterate`),
//! so a coarse level can never raise the energy, and with the coarse level's help or
//! without it the iterations then converge to the fine mesh's own ARAP minimum.

use crate::clustering::{self, NONE};
use crate::constraints::{ConstraintSet, Handle, VertexRole};
use crate::error::ArapError;
use crate::options::{Method, SolverOptions};
use crate::solver::{ArapSolver, Source};
use crate::stop_rule::StopRule;
use crate::topology::Csr;
use crate::transform::RigidTransform;

/// Target cluster size (vertices per coarse node). Larger clusters make a cheaper but
/// stiffer coarse model (one rotation per cluster resists bending more than the mesh
/// does): with 6 to 24 the coarse start led the fine iterations into other, higher local
/// minima on a long tube bent 60°–90°, with 4 into the plain iteration's minimum, and on
/// armadillo_43k into a lower one than with 12.
pub(crate) const CLUSTER_SIZE: usize = 4;
/// A level with fewer free vertices than this gets no coarser level.
pub(crate) const MIN_FREE: usize = 4000;
/// Relative gradient norm at which a coarse solve stops.
const COARSE_TOLERANCE: f64 = 1e-4;
/// A coarse solve costs at most about this many fine iterations: its iteration cap is
/// this × (fine vertices / coarse nodes), within [`COARSE_MIN_ITERATIONS`] and
/// [`COARSE_MAX_ITERATIONS`]. It bounds the pause before the first fine iteration of an
/// edit (each frame of a drag is one), and the coarse shape keeps converging over a
/// drag's frames, warm-started from the last.
const COARSE_COST: usize = 25;
/// The smallest iteration cap of one coarse solve.
const COARSE_MIN_ITERATIONS: usize = 20;
/// The largest iteration cap of one coarse solve.
const COARSE_MAX_ITERATIONS: usize = 400;

/// One coarse level below a solver.
pub(crate) struct Hierarchy {
    /// Coarse node of each fine vertex, in the coarse solver's internal numbering
    /// ([`NONE`] for a vertex in no cluster); indexed by fine internal numbering.
    node_of: Vec<u32>,
    coarse: Box<ArapSolver>,
    /// When a coarse solve stops: the gradient rule at [`COARSE_TOLERANCE`], with a cap
    /// of [`COARSE_COST`] fine iterations' worth.
    rule: StopRule,
    /// Each fine handle's default pivot (the centroid of its rest positions).
    centroids: Vec<[f64; 3]>,
    /// The largest gradient norm a coarse solve has started from: the reference of the
    /// coarse stopping rule. Relative to each solve's own start, the small steps of a
    /// drag (each a new solve from a nearly converged shape) would each have to gain the
    /// same factor as the first big one.
    gradient_ref: f64,
}

/// The rest position of each of the `count` clusters (`cluster[v]`: the cluster of
/// vertex `v`, or [`NONE`]): the mean of its vertices' rest positions.
fn cluster_means(rest_pos: &[[f64; 3]], cluster: &[u32], count: usize) -> Vec<[f64; 3]> {
    let mut sum = vec![[0.0; 3]; count];
    let mut size = vec![0usize; count];
    for (v, &c) in cluster.iter().enumerate() {
        if c != NONE {
            for k in 0..3 {
                sum[c as usize][k] += rest_pos[v][k];
            }
            size[c as usize] += 1;
        }
    }
    sum.iter()
        .zip(&size)
        .map(|(s, &k)| s.map(|x| x / k as f64))
        .collect()
}

/// The coarse constraints: the static clusters, and each of the `handle_count`
/// handles' clusters in handle order (`class[v]`: 0 free, 1 static, `2 + h` handle `h`,
/// [`NONE`] unreferenced; clusters never mix classes). `None` when a handle has no
/// cluster.
fn cluster_constraints(
    cluster: &[u32],
    class: &[u32],
    count: usize,
    handle_count: usize,
) -> Option<ConstraintSet> {
    let mut static_vertices = Vec::new();
    let mut handles: Vec<Handle> = (0..handle_count)
        .map(|_| Handle {
            vertices: Vec::new(),
            transform: RigidTransform::IDENTITY,
        })
        .collect();
    let mut class_of = vec![NONE; count];
    for (v, &c) in cluster.iter().enumerate() {
        if c != NONE {
            class_of[c as usize] = class[v];
        }
    }
    for (c, &k) in class_of.iter().enumerate() {
        match k {
            0 | NONE => {}
            1 => static_vertices.push(c as u32),
            h => handles.get_mut((h - 2) as usize)?.vertices.push(c as u32),
        }
    }
    if handles.iter().any(|h| h.vertices.is_empty()) {
        return None;
    }
    Some(ConstraintSet {
        static_vertices,
        handles,
    })
}

impl Hierarchy {
    /// The coarse level of a fine problem given in its internal numbering: rest
    /// positions (n × 3), adjacency and matrix weights per slot, roles, and per handle
    /// the default pivot. `None` when the problem is too small for a coarse level or the
    /// coarse problem cannot be set up (then the fine solver iterates on its own).
    pub(crate) fn new(
        rest_pos: &[[f64; 3]],
        adj: &Csr,
        w: &[f64],
        roles: &[VertexRole],
        centroids: &[[f64; 3]],
        options: &SolverOptions,
    ) -> Option<Self> {
        let free = roles.iter().filter(|r| r.is_free()).count();
        if free < MIN_FREE {
            return None;
        }
        let class: Vec<u32> = roles
            .iter()
            .map(|r| match r {
                VertexRole::Free => 0,
                VertexRole::Static | VertexRole::UnconstrainedComponent => 1,
                VertexRole::Handle(h) => 2 + *h,
                VertexRole::Unreferenced => NONE,
            })
            .collect();
        let (cluster, count) = clustering::clusters(adj, &class, CLUSTER_SIZE);
        if count == 0 {
            return None;
        }
        let coarse_rest = cluster_means(rest_pos, &cluster, count);
        let (coarse_adj, coarse_w) = coarse_graph(adj, w, &cluster, count);
        let constraints = cluster_constraints(&cluster, &class, count, centroids.len())?;
        let coarse_options = SolverOptions {
            method: Method::Multilevel,
            ..*options
        };
        let mut coarse = ArapSolver::build(
            &coarse_rest,
            Source::Graph {
                adj: &coarse_adj,
                w: &coarse_w,
            },
            &constraints,
            &coarse_options,
            None,
        )
        .ok()?;
        coarse.keep_rotations();
        coarse.init_positions(crate::options::Init::Rest);
        let rule = StopRule::gradient(
            (COARSE_COST * rest_pos.len() / count)
                .clamp(COARSE_MIN_ITERATIONS, COARSE_MAX_ITERATIONS),
            COARSE_TOLERANCE,
        )
        .with_energy_floor(coarse.energy_floor());
        let rank = coarse.internal_rank();
        let node_of = cluster
            .iter()
            .map(|&c| if c == NONE { NONE } else { rank[c as usize] })
            .collect();
        Some(Self {
            node_of,
            coarse: Box::new(coarse),
            rule,
            centroids: centroids.to_vec(),
            gradient_ref: 0.0,
        })
    }

    /// Moves the coarse handles with the fine handles' transforms (about the fine pivots).
    pub(crate) fn set_handle_transforms(
        &mut self,
        transforms: &[RigidTransform],
    ) -> Result<(), ArapError> {
        let coarse: Vec<RigidTransform> = transforms
            .iter()
            .zip(&self.centroids)
            .map(|(t, c)| RigidTransform {
                pivot: Some(t.pivot.unwrap_or(*c)),
                ..*t
            })
            .collect();
        self.coarse.set_handle_transforms(&coarse)
    }

    /// Solves the coarse problem from its current shape (warm start) and writes into
    /// `rot` (fine internal numbering, row-major) each fine vertex's cluster rotation,
    /// the identity for vertices in no cluster. Returns the coarse iterations run.
    pub(crate) fn solve_and_prolong(&mut self, rot: &mut [[f64; 9]]) -> Result<usize, ArapError> {
        let rule = self.rule;
        let mut iterations = 0;
        loop {
            let stats = self.coarse.iterate()?;
            if iterations == 0 {
                self.gradient_ref = self.gradient_ref.max(stats.gradient_before);
            }
            iterations += 1;
            if rule.check(iterations, &stats, self.gradient_ref).is_some() {
                break;
            }
        }
        let coarse_rot = self.coarse.fitted_rotations();
        const IDENTITY: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        for (r, &node) in rot.iter_mut().zip(&self.node_of) {
            *r = if node == NONE {
                IDENTITY
            } else {
                coarse_rot[node as usize]
            };
        }
        Ok(iterations)
    }

    /// Coarse nodes at each level below, the nearest first.
    pub(crate) fn level_sizes(&self) -> Vec<usize> {
        let mut sizes = vec![self.coarse.vertex_count()];
        sizes.extend(self.coarse.coarse_level_sizes());
        sizes
    }
}

/// The coarse graph: cluster adjacency with sorted rows and `W_IJ = Σ w_ij` over the fine
/// edges between clusters `I ≠ J`.
fn coarse_graph(adj: &Csr, w: &[f64], cluster: &[u32], count: usize) -> (Csr, Vec<f64>) {
    let mut pairs: Vec<(u32, u32, f64)> = Vec::new();
    for (i, &ci) in cluster.iter().enumerate() {
        if ci == NONE {
            continue;
        }
        for k in adj.range(i) {
            let cj = cluster[adj.items[k] as usize];
            if cj != NONE && cj != ci {
                pairs.push((ci, cj, w[k]));
            }
        }
    }
    // Sorted by (row, column); equal pairs keep the fine order, so sums are deterministic.
    pairs.sort_by_key(|p| (p.0, p.1));
    let mut offsets = Vec::with_capacity(count + 1);
    offsets.push(0);
    let mut items = Vec::new();
    let mut weights: Vec<f64> = Vec::new();
    let mut row = 0u32;
    for (ci, cj, wk) in pairs {
        while row < ci {
            offsets.push(items.len());
            row += 1;
        }
        if items.len() > offsets[offsets.len() - 1] && items[items.len() - 1] == cj {
            let last = weights.len() - 1;
            weights[last] += wk;
        } else {
            items.push(cj);
            weights.push(wk);
        }
    }
    while offsets.len() < count + 1 {
        offsets.push(items.len());
    }
    (Csr { offsets, items }, weights)
}
