//! Setting a solver up: validation, renumbering, weights, the matrix over the free
//! vertices and its factorization, once per constrained vertex set.

use super::*;

/// What a solver's cells and weights come from.
#[derive(Clone, Copy)]
pub(crate) enum Source<'a> {
    /// A triangle mesh: m × 3 vertex indices; weights from [`SolverOptions::weights`].
    Mesh(&'a [[u32; 3]]),
    /// A graph (the coarse levels of [`Method::Multilevel`]): a symmetric adjacency with
    /// sorted rows and no self-loops, and a positive weight per adjacency slot,
    /// symmetric; always the spokes energy.
    Graph { adj: &'a Csr, w: &'a [f64] },
}

/// A graph's weights (per slot of `adj0`, the input numbering) per slot of `adj`, its
/// renumbering by `order` (`order[new] = old`).
pub(super) fn graph_weights(adj0: &Csr, w0: &[f64], adj: &Csr, order: &[u32]) -> Vec<f64> {
    let mut w = Vec::with_capacity(adj.items.len());
    for i in 0..adj.offsets.len() - 1 {
        let oi = order[i] as usize;
        let row = adj0.row(oi);
        let base = adj0.offsets[oi];
        for &j in adj.row(i) {
            let oj = order[j as usize];
            // Rows are sorted and the adjacency symmetric, so the edge is there.
            let w_ij = row.binary_search(&oj).map_or(0.0, |k| w0[base + k]);
            w.push(w_ij);
        }
    }
    w
}

/// Mean length of the edges of `adj` at `rest_pos` (1 when there is none or it is not a
/// positive finite number).
pub(super) fn mean_edge_length(rest_pos: &[[f64; 3]], adj: &Csr) -> f64 {
    let mut sum = 0.0;
    for (i, p) in rest_pos.iter().enumerate() {
        for &j in adj.row(i) {
            let d = weights::sub(*p, rest_pos[j as usize]);
            sum += weights::dot(d, d).sqrt();
        }
    }
    let mean = sum / adj.items.len().max(1) as f64;
    if mean.is_finite() && mean > 0.0 {
        mean
    } else {
        1.0
    }
}

/// Checks the input of a setup (options, finite rest positions, triangles, the
/// constraint set) and returns each vertex's role (input numbering).
fn validated_roles(
    rest_pos: &[[f64; 3]],
    source: Source<'_>,
    constraints: &ConstraintSet,
    options: &SolverOptions,
) -> Result<Vec<VertexRole>, ArapError> {
    options.validate()?;
    let n = rest_pos.len();
    if let Some(v) = rest_pos
        .iter()
        .position(|p| !p.iter().all(|x| x.is_finite()))
    {
        return Err(ArapError::NonFiniteRestPosition { vertex: v });
    }
    if let Source::Mesh(triangles) = source {
        topology::check_triangles(triangles, n)?;
    }
    constraints.roles(n)
}

/// Marks the vertices no edge reaches as unreferenced and those of components without
/// a constrained vertex as held at rest (`roles`, input numbering), and returns those
/// components. `bfs`, `comp_starts`: [`ordering::breadth_first`] of `adj0`.
fn mark_components(
    source: Source<'_>,
    adj0: &Csr,
    bfs: &[u32],
    comp_starts: &[usize],
    roles: &mut [VertexRole],
) -> Vec<UnconstrainedComponent> {
    let (labels, ncomp) = match source {
        Source::Mesh(triangles) => topology::components(triangles, bfs, comp_starts),
        // Vertices with no edge are in no component, as unreferenced mesh vertices.
        Source::Graph { .. } => {
            topology::label_components(bfs, comp_starts, |v| !adj0.range(v as usize).is_empty())
        }
    };
    let mut comp_constrained = vec![false; ncomp];
    for (v, r) in roles.iter().enumerate() {
        if !r.is_free() && labels[v] != u32::MAX {
            comp_constrained[labels[v] as usize] = true;
        }
    }
    let mut unconstrained: Vec<UnconstrainedComponent> = Vec::new();
    let mut comp_slot = vec![usize::MAX; ncomp];
    for (v, role) in roles.iter_mut().enumerate() {
        let l = labels[v];
        if l == u32::MAX {
            if role.is_free() {
                *role = VertexRole::Unreferenced;
            }
            continue;
        }
        if !comp_constrained[l as usize] {
            *role = VertexRole::UnconstrainedComponent;
            if comp_slot[l as usize] == usize::MAX {
                comp_slot[l as usize] = unconstrained.len();
                unconstrained.push(UnconstrainedComponent {
                    vertices: Vec::new(),
                });
            }
            unconstrained[comp_slot[l as usize]].vertices.push(v as u32);
        }
    }
    unconstrained
}

/// Each handle's sorted, duplicate-free vertices (input numbering), transform and
/// default pivot (the centroid of its rest positions).
fn handle_data(constraints: &ConstraintSet, rest_pos: &[[f64; 3]]) -> Vec<HandleData> {
    constraints
        .handles
        .iter()
        .map(|h| {
            let mut vs = h.vertices.clone();
            vs.sort_unstable();
            vs.dedup();
            HandleData {
                // The roles checked the handle is not empty and in range.
                centroid: crate::constraints::handle_centroid(rest_pos, &vs).unwrap_or([0.0; 3]),
                vertices: vs,
                transform: h.transform,
            }
        })
        .collect()
}

/// The energy's rest data (internal numbering): the spokes' rest terms and right-hand
/// side, or spokes-and-rims' folded rest edges.
fn energy_data(
    kind: EnergyKind,
    rest_pos: &[[f64; 3]],
    adj: &Csr,
    w: &[f64],
    tri_int: &[[u32; 3]],
    triangle_weights: &[[f64; 3]],
) -> EnergyData {
    match kind {
        EnergyKind::Spokes | EnergyKind::SmoothRotations => EnergyData::Spokes {
            rest: SpokesRest::new(rest_pos, adj, w),
            rhs: Rhs::spokes(rest_pos, adj, w),
        },
        EnergyKind::SpokesAndRims => {
            let folded = Folded::new(rest_pos, adj, w, tri_int, triangle_weights);
            let rhs = Rhs::folded(adj, &folded.edge);
            EnergyData::Rims { folded, rhs }
        }
    }
}

/// A problem in the internal numbering, the one everything after the renumbering uses.
struct Numbered {
    numbering: Renumbering,
    /// The adjacency in the caller's numbering (a graph's weights are given in it).
    adj_input: Csr,
    /// The adjacency, internal numbering.
    adj: Csr,
    /// The rest shape, internal numbering (n × 3).
    rest_int: Vec<[f64; 3]>,
    /// The triangles, internal numbering (empty for a graph).
    tri_int: Vec<[u32; 3]>,
    classes: VertexClasses,
    /// The handles, internal numbering.
    handles: Vec<HandleData>,
    unconstrained: Vec<UnconstrainedComponent>,
}

/// Checks the input, finds the components and renumbers the problem: breadth-first for
/// cache locality, with the constrained vertices whose neighbours are all constrained
/// last (see `ordering`); the breadth-first pass also gives the components.
fn numbered(
    rest_pos: &[[f64; 3]],
    source: Source<'_>,
    constraints: &ConstraintSet,
    options: &SolverOptions,
) -> Result<Numbered, ArapError> {
    let mut roles = validated_roles(rest_pos, source, constraints, options)?;
    let adj_input = match source {
        Source::Mesh(triangles) => topology::adjacency(rest_pos.len(), triangles),
        Source::Graph { adj, .. } => adj.clone(),
    };
    let (bfs, comp_starts) = ordering::breadth_first(&adj_input);
    let unconstrained = mark_components(source, &adj_input, &bfs, &comp_starts, &mut roles);
    let mut handles = handle_data(constraints, rest_pos);
    let numbering =
        Renumbering::from_order(ordering::constrained_interior_last(bfs, &adj_input, |v| {
            roles[v].is_free()
        }));
    let rank = numbering.internal_of();
    let adj = adj_input.renumbered(numbering.input_of(), rank);
    let tri_int = match source {
        Source::Mesh(triangles) => topology::renumber_triangles(triangles, rank),
        Source::Graph { .. } => Vec::new(),
    };
    for h in &mut handles {
        h.vertices.iter_mut().for_each(|v| *v = rank[*v as usize]);
        h.vertices.sort_unstable();
    }
    Ok(Numbered {
        rest_int: numbering.to_internal(rest_pos),
        classes: VertexClasses::new(roles, &numbering),
        numbering,
        adj_input,
        adj,
        tri_int,
        handles,
        unconstrained,
    })
}

impl ArapSolver {
    /// Sets up the problem: validates the input, builds the weights, the matrix over the
    /// free vertices and its sparse Cholesky factorization.
    ///
    /// `rest_pos`: n × 3 rest positions (model units). `triangles`: m × 3 vertex indices.
    /// Vertices no triangle references stay at rest. A mesh component without any
    /// constrained vertex is held rigidly at rest and listed in
    /// [`ArapSolver::unconstrained_components`].
    pub fn new(
        rest_pos: &[[f64; 3]],
        triangles: &[[u32; 3]],
        constraints: &ConstraintSet,
        options: &SolverOptions,
    ) -> Result<Self, ArapError> {
        Self::build(
            rest_pos,
            Source::Mesh(triangles),
            constraints,
            options,
            default_clock(),
        )
    }

    /// [`ArapSolver::new`] with an explicit clock (milliseconds, any origin) for the
    /// setup and per-iteration timings, e.g. `performance.now` on
    /// wasm32-unknown-unknown, where there is no default clock.
    pub fn new_with_clock(
        rest_pos: &[[f64; 3]],
        triangles: &[[u32; 3]],
        constraints: &ConstraintSet,
        options: &SolverOptions,
        clock: fn() -> f64,
    ) -> Result<Self, ArapError> {
        Self::build(
            rest_pos,
            Source::Mesh(triangles),
            constraints,
            options,
            Some(clock),
        )
    }

    /// The setup behind [`ArapSolver::new`], for a mesh or (coarse levels) a weighted
    /// graph: checks, components, the internal numbering, weights, factorization, the
    /// coupling to the constrained vertices and the energy's rest data.
    pub(crate) fn build(
        rest_pos: &[[f64; 3]],
        source: Source<'_>,
        constraints: &ConstraintSet,
        options: &SolverOptions,
        clock: Option<fn() -> f64>,
    ) -> Result<Self, ArapError> {
        let t0 = clock.map(|c| c());
        let Numbered {
            numbering,
            adj_input,
            adj,
            rest_int,
            tri_int,
            classes,
            handles,
            unconstrained,
        } = numbered(rest_pos, source, constraints, options)?;
        let rest_pos = &rest_int[..];
        let n = rest_pos.len();
        let (w, triangle_weights) = match source {
            Source::Mesh(_) => {
                let wts = weights::build(rest_pos, &tri_int, &adj, options.energy, options.weights);
                (wts.adjacency, wts.triangle)
            }
            Source::Graph { w: w0, .. } => {
                let order = numbering.input_of();
                (graph_weights(&adj_input, w0, &adj, order), Vec::new())
            }
        };
        drop(adj_input);

        let t1 = clock.map(|c| c());
        let factor = Factor::new(&classes.free, &classes.free_index(), &adj, &w)?;
        let t2 = clock.map(|c| c());
        let nf = classes.free.len();
        // Vertex of each factor row (fill-reducing order).
        let fac_vertex: Vec<u32> = factor
            .permutation()
            .iter()
            .map(|&f| classes.free[f])
            .collect();
        let coupling = Coupling::new(&fac_vertex, &adj, &w, &classes.roles_int);

        let edges = EdgeLengths::new(rest_pos, &adj);
        let (energy_kind, area) = match source {
            Source::Mesh(_) => (options.energy, weights::surface_area(rest_pos, &tri_int)),
            Source::Graph { .. } => (EnergyKind::Spokes, 0.0),
        };
        let smooth =
            (energy_kind == EnergyKind::SmoothRotations && options.smoothness > 0.0 && area > 0.0)
                .then(|| SmoothRotations::new(&adj, area, options.smoothness));
        let energy = energy_data(energy_kind, rest_pos, &adj, &w, &tri_int, &triangle_weights);
        drop(tri_int);
        let rot_scale = mean_edge_length(rest_pos, &adj);
        let fixed = FixedBlocks::new(&adj, |v| classes.roles_int[v].is_free());
        // Until a shape is set, iterations start from rest (as `Init::Rest`).
        let cur_int = rest_int.clone();
        let elapsed = |a: Option<f64>, b: Option<f64>| a.zip(b).map_or(0.0, |(a, b)| b - a);
        let mut solver = Self {
            options: *options,
            edges,
            rot_scale,
            cur_int,
            rest_int,
            numbering,
            targets: vec![[0.0; 3]; classes.constrained.len()],
            classes,
            handles,
            unconstrained,
            adj,
            w,
            coupling,
            energy,
            factor,
            rot: vec![IDENTITY; n],
            partials: vec![LocalSums::default(); crate::chunks::chunk_count(n)],
            b: vec![[0.0; 3]; n],
            x: vec![[0.0; 4]; nf],
            anderson: AndersonState::for_problem(options, nf, n, smooth.is_some()),
            fac_vertex,
            last_energy: 0.0,
            valid: Validity::new(),
            fixed,
            last_gradient: 0.0,
            hierarchy: None,
            store_rotations: false,
            smooth,
            area,
            rot_saved: Vec::new(),
            setup_ms: elapsed(t0, t1),
            factor_ms: elapsed(t1, t2),
            clock,
        };
        solver.build_hierarchy();
        let transforms: Vec<RigidTransform> = solver.handles.iter().map(|h| h.transform).collect();
        solver.set_handle_transforms(&transforms)?;
        Ok(solver)
    }
}
