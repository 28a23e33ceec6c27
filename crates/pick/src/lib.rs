//! Ray picking and selection geometry for the Cactus editor.
//!
//! Everything here works in one space: the *model/world space of the current
//! (deformed) mesh*, i.e. the `cur_pos` array the renderer draws. Positions are
//! `&[[f32; 3]]` (one entry per vertex) and triangles `&[[u32; 3]]` (vertex
//! indices, any winding). No UI lives here; the editor builds rays from its
//! camera and turns the returned vertex lists into selections.
//!
//! - [`Ray`], [`Hit`]: a query and its answer.
//! - [`Bvh`]: bounding volume hierarchy over the triangles: [`Bvh::build`],
//!   [`Bvh::refit`] after a deformation, [`Bvh::raycast`] for the first hit.
//! - [`VertexAdjacency`] and [`brush_region`]: the brush that stays on the
//!   connected surface patch around the hit.
//! - [`select_in_rect`] and [`is_vertex_visible`]: box selection of visible
//!   vertices.
//!
//! The crate is pure `std` Rust, single-threaded, and builds for
//! `wasm32-unknown-unknown`.
//!
//! ```
//! use cactus_pick::{Bvh, Ray, VertexAdjacency, brush_region};
//!
//! // A unit square in z = 0 as two triangles.
//! let mut cur_pos = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
//! let triangles = [[0, 1, 2], [0, 2, 3]];
//! let mut bvh = Bvh::build(&cur_pos, &triangles)?;
//! let adjacency = VertexAdjacency::new(cur_pos.len(), &triangles)?;
//!
//! // Click: ray from above at (0.9, 0.2).
//! let ray = Ray::new([0.9, 0.2, 5.0], [0.0, 0.0, -1.0]);
//! let hit = bvh.raycast(&cur_pos, &ray)?.expect("hits the square");
//! assert_eq!(hit.triangle, 0);
//! assert_eq!(hit.nearest_vertex, 1);
//! // Brush of radius 0.5 around the hit: only vertex 1 is that close.
//! assert_eq!(brush_region(&cur_pos, &adjacency, &hit, 0.5)?, vec![1]);
//!
//! // After a solve moves the vertices: refit (cheap), rebuild when degraded.
//! cur_pos[1][2] = 0.5;
//! bvh.refit(&cur_pos)?;
//! if bvh.needs_rebuild() {
//!     bvh = Bvh::build(&cur_pos, &triangles)?;
//! }
//! assert!(bvh.raycast(&cur_pos, &ray)?.is_some());
//! # Ok::<(), cactus_pick::PickError>(())
//! ```

#![warn(missing_docs)]

mod aabb;
mod adjacency;
mod brush;
mod bvh;
mod error;
mod hit;
mod ray;
mod rect_select;
mod triangle;
mod visibility;

pub use aabb::Aabb;
pub use adjacency::VertexAdjacency;
pub use brush::brush_region;
pub use bvh::Bvh;
pub use error::PickError;
pub use hit::Hit;
pub use ray::Ray;
pub use rect_select::{project_to_ndc, select_in_rect};
pub use triangle::{TriangleHit, intersect_triangle};
pub use visibility::{
    DEFAULT_VISIBILITY_TOLERANCE, is_vertex_visible, is_vertex_visible_with_tolerance,
};
