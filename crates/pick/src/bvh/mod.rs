//! Bounding volume hierarchy over the mesh triangles, for ray picking.
//!
//! Built once per topology with a binned surface-area heuristic
//! ([`Bvh::build`]), refitted in O(n) after every deformation
//! ([`Bvh::refit`]), queried for the first hit ([`Bvh::raycast`]).
//!
//! Refitting keeps every query *exact* (bounds always contain their
//! triangles) but the tree was split for the rest shape; after a large
//! deformation boxes overlap more and queries slow down. [`Bvh::needs_rebuild`]
//! says when the estimated query cost has grown by more than
//! [`Bvh::REBUILD_COST_RATIO`]; the editor rebuilds lazily then (e.g. when a
//! drag ends).

mod build;
mod refit;
mod traverse;
mod verify;

use crate::aabb::Aabb;

/// One node of the flat tree (32 bytes).
///
/// Interior (`count == 0`): children are `first` and `first + 1`, and both
/// have larger indices than their parent (what lets [`Bvh::refit`] run as one
/// reverse sweep). Leaf (`count > 0`): triangle slots `first..first + count`
/// of [`Bvh::tri_verts`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Node {
    pub(crate) bounds: Aabb,
    pub(crate) first: u32,
    pub(crate) count: u32,
}

/// A BVH over a triangle mesh whose vertices move but whose topology does not.
///
/// Holds its own copy of the triangles, in leaf order, so [`Bvh::refit`] and
/// the queries only need the current positions (`&[[f32; 3]]`, one per vertex,
/// model/world space) of the same `n_vertices` the tree was built for.
/// Memory: about 16 bytes per triangle plus 32 bytes per node (roughly half a
/// node per triangle), i.e. ~32 MB for 1M triangles.
#[derive(Clone, Debug)]
pub struct Bvh {
    /// Flat node array; node 0 is the root (absent for an empty mesh).
    pub(crate) nodes: Vec<Node>,
    /// Vertex indices of each triangle slot, in leaf order; shape `[n_triangles]`.
    pub(crate) tri_verts: Vec<[u32; 3]>,
    /// Original index (into the `triangles` given to [`Bvh::build`]) of each slot.
    pub(crate) tri_ids: Vec<u32>,
    /// Number of vertices the positions array must have.
    pub(crate) n_vertices: usize,
    /// SAH cost right after the build.
    pub(crate) build_cost: f32,
    /// SAH cost of the current bounds (updated by refit).
    pub(crate) current_cost: f32,
}

impl Bvh {
    /// Most triangles in one leaf.
    pub const MAX_LEAF_TRIANGLES: usize = 4;

    /// [`Bvh::needs_rebuild`] turns true once the SAH cost after refits
    /// exceeds the cost right after the build by this factor.
    pub const REBUILD_COST_RATIO: f32 = 2.0;

    /// Number of triangles the tree was built over.
    pub fn triangle_count(&self) -> usize {
        self.tri_ids.len()
    }

    /// Number of vertices the positions passed to queries and refits must have.
    pub fn vertex_count(&self) -> usize {
        self.n_vertices
    }

    /// Number of nodes in the flat array (interior and leaves).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bounds of the whole mesh at the last build/refit (model units);
    /// [`Aabb::EMPTY`] for a mesh without triangles.
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, |n| n.bounds)
    }

    /// Surface-area-heuristic cost of the tree with its current bounds: the
    /// expected number of node visits plus triangle tests for a random ray
    /// hitting the root box (dimensionless). Grows as refits loosen the tree.
    pub fn sah_cost(&self) -> f32 {
        self.current_cost
    }

    /// Ratio of the current SAH cost to the cost right after the build
    /// (1.0 right after a build; larger after refits that loosened the tree).
    pub fn quality_ratio(&self) -> f32 {
        if self.build_cost > 0.0 {
            self.current_cost / self.build_cost
        } else {
            1.0
        }
    }

    /// True when refits have degraded the tree enough
    /// ([`Bvh::quality_ratio`] `>` [`Bvh::REBUILD_COST_RATIO`]) that a fresh
    /// [`Bvh::build`] pays off. Queries stay correct either way.
    pub fn needs_rebuild(&self) -> bool {
        self.quality_ratio() > Self::REBUILD_COST_RATIO
    }

    /// Checks that `positions` has the vertex count the tree was built for.
    pub(crate) fn check_positions(&self, positions: &[[f32; 3]]) -> Result<(), crate::PickError> {
        if positions.len() == self.n_vertices {
            Ok(())
        } else {
            Err(crate::PickError::PositionCountMismatch {
                expected: self.n_vertices,
                got: positions.len(),
            })
        }
    }

    /// SAH cost of the subtree bounds as they are now (dimensionless,
    /// relative to the root box's area).
    pub(crate) fn compute_sah_cost(&self) -> f32 {
        const TRAVERSAL: f32 = 1.0;
        const INTERSECT: f32 = 1.0;
        let Some(root) = self.nodes.first() else {
            return 0.0;
        };
        let root_area = root.bounds.half_area();
        if root_area.is_nan() || root_area <= 0.0 {
            return 0.0;
        }
        let mut cost = 0.0f64;
        for n in &self.nodes {
            let a = f64::from(n.bounds.half_area());
            if n.count == 0 {
                cost += f64::from(TRAVERSAL) * a;
            } else {
                cost += f64::from(INTERSECT) * a * f64::from(n.count);
            }
        }
        (cost / f64::from(root_area)) as f32
    }
}

/// Bounds of one triangle from the current positions (indices already validated).
#[inline]
pub(crate) fn triangle_bounds(positions: &[[f32; 3]], t: [u32; 3]) -> Aabb {
    let mut b = Aabb::EMPTY;
    b.grow(positions[t[0] as usize]);
    b.grow(positions[t[1] as usize]);
    b.grow(positions[t[2] as usize]);
    b
}
