//! Structural self-check of a tree, for tests and debugging.

use super::{Bvh, triangle_bounds};
use crate::aabb::Aabb;

impl Bvh {
    /// Checks the tree's invariants against `positions` (`[n_vertices]`, the
    /// positions of the last build or refit): every node is reached exactly
    /// once from the root, children come after their parent, every triangle
    /// sits in exactly one leaf of at most [`Bvh::MAX_LEAF_TRIANGLES`], and
    /// every box contains its children's boxes and its triangles. O(n).
    ///
    /// # Errors
    /// A description of the first violation found.
    pub fn check_invariants(&self, positions: &[[f32; 3]]) -> Result<(), String> {
        self.check_positions(positions).map_err(|e| e.to_string())?;
        let n_tris = self.tri_ids.len();
        if self.tri_verts.len() != n_tris {
            return Err("tri_verts and tri_ids differ in length".into());
        }
        if self.nodes.is_empty() {
            return if n_tris == 0 {
                Ok(())
            } else {
                Err("no nodes but triangles".into())
            };
        }
        let mut node_seen = vec![false; self.nodes.len()];
        let mut slot_seen = vec![false; n_tris];
        let mut id_seen = vec![false; n_tris];
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            if std::mem::replace(&mut node_seen[i], true) {
                return Err(format!("node {i} reached twice"));
            }
            let n = &self.nodes[i];
            let first = n.first as usize;
            if n.count > 0 {
                let count = n.count as usize;
                if count > Self::MAX_LEAF_TRIANGLES {
                    return Err(format!("leaf {i} holds {count} triangles"));
                }
                let slots = self
                    .tri_verts
                    .get(first..first + count)
                    .ok_or(format!("leaf {i} slots out of range"))?;
                for (k, &t) in slots.iter().enumerate() {
                    let slot = first + k;
                    if std::mem::replace(&mut slot_seen[slot], true) {
                        return Err(format!("slot {slot} in two leaves"));
                    }
                    let id = self.tri_ids[slot] as usize;
                    if id >= n_tris || std::mem::replace(&mut id_seen[id], true) {
                        return Err(format!("triangle id {id} invalid or repeated"));
                    }
                    if !contains(&n.bounds, &triangle_bounds(positions, t)) {
                        return Err(format!("leaf {i} does not contain triangle {id}"));
                    }
                }
            } else {
                if first <= i || first + 1 >= self.nodes.len() {
                    return Err(format!(
                        "node {i} has children {first}, {} out of order",
                        first + 1
                    ));
                }
                for c in [first, first + 1] {
                    if !contains(&n.bounds, &self.nodes[c].bounds) {
                        return Err(format!("node {i} does not contain child {c}"));
                    }
                    stack.push(c);
                }
            }
        }
        if let Some(i) = node_seen.iter().position(|&s| !s) {
            return Err(format!("node {i} unreachable"));
        }
        if slot_seen.iter().any(|&s| !s) {
            return Err("a triangle slot is in no leaf".into());
        }
        Ok(())
    }
}

/// `outer` contains `inner` (an empty `inner` is contained in anything;
/// NaN coordinates, which the bounds ignore, are skipped).
fn contains(outer: &Aabb, inner: &Aabb) -> bool {
    (0..3).all(|k| {
        let lo_ok =
            inner.min[k].is_nan() || inner.min[k] == f32::INFINITY || outer.min[k] <= inner.min[k];
        let hi_ok = inner.max[k].is_nan()
            || inner.max[k] == f32::NEG_INFINITY
            || outer.max[k] >= inner.max[k];
        lo_ok && hi_ok
    })
}
