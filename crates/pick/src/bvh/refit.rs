//! Bottom-up bounds update after the vertices moved.

use super::{Bvh, triangle_bounds};
use crate::PickError;
use crate::aabb::Aabb;

impl Bvh {
    /// Recomputes every node's bounds from the current `positions`
    /// (`[n_vertices]`, model/world space), keeping the tree shape: O(n), one
    /// reverse sweep over the flat node array (children come after parents).
    ///
    /// Queries afterwards are exact for the new positions; only their speed
    /// may degrade (see [`Bvh::needs_rebuild`]).
    ///
    /// # Errors
    /// [`PickError::PositionCountMismatch`] when `positions` does not have the
    /// vertex count the tree was built for; the tree is left unchanged.
    pub fn refit(&mut self, positions: &[[f32; 3]]) -> Result<(), PickError> {
        self.check_positions(positions)?;
        for i in (0..self.nodes.len()).rev() {
            let n = self.nodes[i];
            let bounds = if n.count > 0 {
                let first = n.first as usize;
                let mut b = Aabb::EMPTY;
                for &t in &self.tri_verts[first..first + n.count as usize] {
                    b = b.union(&triangle_bounds(positions, t));
                }
                b
            } else {
                let l = n.first as usize;
                self.nodes[l].bounds.union(&self.nodes[l + 1].bounds)
            };
            self.nodes[i].bounds = bounds;
        }
        self.current_cost = self.compute_sah_cost();
        Ok(())
    }
}
