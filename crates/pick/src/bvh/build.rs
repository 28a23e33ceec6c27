//! Top-down construction with a binned surface-area heuristic.

use super::{Bvh, Node, triangle_bounds};
use crate::PickError;
use crate::aabb::Aabb;

/// Bins per axis for the SAH split search.
const BINS: usize = 16;

/// A triangle during the build: its bounds, centroid and original index.
#[derive(Clone, Copy)]
struct Item {
    bounds: Aabb,
    centroid: [f32; 3],
    id: u32,
}

/// One bin of the split search: triangle count and bounds of its triangles.
#[derive(Clone, Copy)]
struct Bin {
    count: u32,
    bounds: Aabb,
}

const EMPTY_BIN: Bin = Bin {
    count: 0,
    bounds: Aabb::EMPTY,
};

impl Bvh {
    /// Builds the tree over `triangles` (`[n_triangles]` vertex-index triples)
    /// with vertex `positions` (`[n_vertices]`, model/world space, f32).
    ///
    /// Binned SAH (16 bins on each axis) top-down, falling back to a median
    /// split when the centroids do not separate; leaves hold at most
    /// [`Bvh::MAX_LEAF_TRIANGLES`] triangles. Single-threaded, O(n log n);
    /// degenerate and non-finite triangles are accepted (they are simply
    /// never hit).
    ///
    /// # Errors
    /// [`PickError::VertexIndexOutOfRange`] when a triangle refers to a vertex
    /// `>= positions.len()`; [`PickError::TooManyElements`] past `u32` triangle
    /// indices.
    pub fn build(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Result<Bvh, PickError> {
        let n_vertices = positions.len();
        if u32::try_from(triangles.len()).is_err() {
            return Err(PickError::TooManyElements {
                what: "triangles",
                count: triangles.len(),
            });
        }
        for (ti, t) in triangles.iter().enumerate() {
            for &v in t {
                if v as usize >= n_vertices {
                    return Err(PickError::VertexIndexOutOfRange {
                        triangle: ti,
                        vertex: v,
                        n_vertices,
                    });
                }
            }
        }

        let mut items: Vec<Item> = triangles
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let bounds = triangle_bounds(positions, t);
                Item {
                    bounds,
                    centroid: bounds.center(),
                    id: i as u32,
                }
            })
            .collect();

        let mut nodes: Vec<Node> =
            Vec::with_capacity(2 * items.len() / Self::MAX_LEAF_TRIANGLES + 1);
        if !items.is_empty() {
            nodes.push(Node {
                bounds: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            // (node index, first item, end item)
            let mut stack: Vec<(usize, usize, usize)> = vec![(0, 0, items.len())];
            while let Some((ni, start, end)) = stack.pop() {
                let part = &mut items[start..end];
                let mut bounds = Aabb::EMPTY;
                let mut cbounds = Aabb::EMPTY;
                for it in part.iter() {
                    bounds = bounds.union(&it.bounds);
                    cbounds.grow(it.centroid);
                }
                if part.len() <= Self::MAX_LEAF_TRIANGLES {
                    nodes[ni] = Node {
                        bounds,
                        first: start as u32,
                        count: part.len() as u32,
                    };
                    continue;
                }
                let split = sah_partition(part, &cbounds)
                    .unwrap_or_else(|| median_partition(part, &cbounds));
                let mid = start + split;
                let left = nodes.len();
                nodes.push(Node {
                    bounds: Aabb::EMPTY,
                    first: 0,
                    count: 0,
                });
                nodes.push(Node {
                    bounds: Aabb::EMPTY,
                    first: 0,
                    count: 0,
                });
                nodes[ni] = Node {
                    bounds,
                    first: left as u32,
                    count: 0,
                };
                stack.push((left + 1, mid, end));
                stack.push((left, start, mid));
            }
        }

        let tri_ids: Vec<u32> = items.iter().map(|it| it.id).collect();
        let tri_verts: Vec<[u32; 3]> = tri_ids.iter().map(|&i| triangles[i as usize]).collect();
        let mut bvh = Bvh {
            nodes,
            tri_verts,
            tri_ids,
            n_vertices,
            build_cost: 0.0,
            current_cost: 0.0,
        };
        bvh.build_cost = bvh.compute_sah_cost();
        bvh.current_cost = bvh.build_cost;
        Ok(bvh)
    }
}

/// Bin of a centroid coordinate along one axis.
#[inline]
fn bin_of(c: f32, cmin: f32, scale: f32) -> usize {
    // `as usize` saturates (and maps NaN to 0), so this never goes out of range.
    (((c - cmin) * scale) as usize).min(BINS - 1)
}

/// Finds the cheapest SAH split over all axes and partitions `part` in place.
/// Returns the number of items in the left half, or `None` when no axis
/// separates the centroids.
fn sah_partition(part: &mut [Item], cbounds: &Aabb) -> Option<usize> {
    let ext = cbounds.extent();
    let mut scale = [0.0f32; 3];
    let mut usable = [false; 3];
    for k in 0..3 {
        if ext[k] > 0.0 && ext[k].is_finite() {
            scale[k] = BINS as f32 / ext[k];
            usable[k] = true;
        }
    }
    if !usable.iter().any(|&u| u) {
        return None;
    }
    let mut bins = [[EMPTY_BIN; BINS]; 3];
    for it in part.iter() {
        for k in 0..3 {
            if usable[k] {
                let b = &mut bins[k][bin_of(it.centroid[k], cbounds.min[k], scale[k])];
                b.count += 1;
                b.bounds = b.bounds.union(&it.bounds);
            }
        }
    }
    // (cost, axis, first bin of the right side)
    let mut best: Option<(f32, usize, usize)> = None;
    for k in 0..3 {
        if !usable[k] {
            continue;
        }
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0u32; BINS];
        let mut acc = EMPTY_BIN;
        for s in (1..BINS).rev() {
            acc.count += bins[k][s].count;
            acc.bounds = acc.bounds.union(&bins[k][s].bounds);
            right_area[s] = acc.bounds.half_area();
            right_count[s] = acc.count;
        }
        let mut left = EMPTY_BIN;
        for s in 1..BINS {
            left.count += bins[k][s - 1].count;
            left.bounds = left.bounds.union(&bins[k][s - 1].bounds);
            if left.count == 0 || right_count[s] == 0 {
                continue;
            }
            let cost =
                left.bounds.half_area() * left.count as f32 + right_area[s] * right_count[s] as f32;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, k, s));
            }
        }
    }
    let (_, axis, split_bin) = best?;
    let (cmin, sc) = (cbounds.min[axis], scale[axis]);
    // In-place partition: left side gets bins < split_bin.
    let mut i = 0;
    let mut j = part.len();
    while i < j {
        if bin_of(part[i].centroid[axis], cmin, sc) < split_bin {
            i += 1;
        } else {
            j -= 1;
            part.swap(i, j);
        }
    }
    (i > 0 && i < part.len()).then_some(i)
}

/// Splits `part` at its middle by centroid along the longest centroid axis
/// (any order when the centroids coincide). Returns the left count (> 0).
fn median_partition(part: &mut [Item], cbounds: &Aabb) -> usize {
    let ext = cbounds.extent();
    let axis = if ext[0] >= ext[1] && ext[0] >= ext[2] {
        0
    } else if ext[1] >= ext[2] {
        1
    } else {
        2
    };
    let mid = part.len() / 2;
    part.select_nth_unstable_by(mid, |a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
    mid
}
