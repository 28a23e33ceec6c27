//! Top-down construction with a binned surface-area heuristic.

use super::{Bvh, Node, triangle_bounds};
use crate::PickError;
use crate::aabb::Aabb;

/// Most bins per axis for the SAH split search (small nodes use one bin per
/// triangle, which keeps their fixed per-node cost low).
const BINS: usize = 16;

/// Nodes with more triangles than this choose their split from an evenly
/// strided sample of about this many triangles (the partition itself is
/// exact). At the top levels this cuts the binning work several-fold for a
/// negligible change in tree quality.
const SAMPLE_TARGET: usize = 1024;

/// A triangle during the build: its bounds and original index.
#[derive(Clone, Copy)]
struct Item {
    bounds: Aabb,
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
    /// Binned SAH top-down (up to 16 bins along the longest centroid axis;
    /// nodes over 1024 triangles pick the split from a strided sample),
    /// falling back to a median split when the centroids do not separate;
    /// leaves hold at most [`Bvh::MAX_LEAF_TRIANGLES`] triangles.
    /// Single-threaded, O(n log n): about 0.35 s per million triangles on one
    /// core of the development machine. Degenerate and non-finite triangles
    /// are accepted (they are simply never hit).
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
            .map(|(i, &t)| Item {
                bounds: triangle_bounds(positions, t),
                id: i as u32,
            })
            .collect();

        let mut nodes: Vec<Node> =
            Vec::with_capacity(2 * items.len() / Self::MAX_LEAF_TRIANGLES + 1);
        if !items.is_empty() {
            let (bounds, cbounds) = bounds_of(&items);
            nodes.push(Node {
                bounds,
                first: 0,
                count: 0,
            });
            let mut stack = vec![Task {
                node: 0,
                start: 0,
                end: items.len(),
                bounds,
                cbounds,
            }];
            while let Some(task) = stack.pop() {
                let Task {
                    node,
                    start,
                    end,
                    bounds,
                    cbounds,
                } = task;
                if end - start <= Self::MAX_LEAF_TRIANGLES {
                    nodes[node] = Node {
                        bounds,
                        first: start as u32,
                        count: (end - start) as u32,
                    };
                    continue;
                }
                let part = &mut items[start..end];
                let (mid, left, right) = match sah_partition(part, &cbounds) {
                    Some(split) => split,
                    None => {
                        let mid = median_partition(part, &cbounds);
                        let (lb, lc) = bounds_of(&part[..mid]);
                        let (rb, rc) = bounds_of(&part[mid..]);
                        (mid, (lb, lc), (rb, rc))
                    }
                };
                let first = nodes.len();
                for b in [left.0, right.0] {
                    nodes.push(Node {
                        bounds: b,
                        first: 0,
                        count: 0,
                    });
                }
                nodes[node] = Node {
                    bounds,
                    first: first as u32,
                    count: 0,
                };
                stack.push(Task {
                    node: first + 1,
                    start: start + mid,
                    end,
                    bounds: right.0,
                    cbounds: right.1,
                });
                stack.push(Task {
                    node: first,
                    start,
                    end: start + mid,
                    bounds: left.0,
                    cbounds: left.1,
                });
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

/// A pending node: its item range, bounds and centroid bounds.
struct Task {
    node: usize,
    start: usize,
    end: usize,
    bounds: Aabb,
    cbounds: Aabb,
}

/// Twice the centroid of an item along axis `k` (`min + max`; the factor 2
/// cancels in the binning, which works on these doubled centroids throughout).
#[inline]
fn c2(it: &Item, k: usize) -> f32 {
    it.bounds.min[k] + it.bounds.max[k]
}

/// Bounds and doubled-centroid bounds of the items.
fn bounds_of(items: &[Item]) -> (Aabb, Aabb) {
    let mut b = Aabb::EMPTY;
    let mut c = Aabb::EMPTY;
    for it in items {
        b = b.union(&it.bounds);
        c.grow([c2(it, 0), c2(it, 1), c2(it, 2)]);
    }
    (b, c)
}

/// Bin of a doubled centroid coordinate along one axis, in `0..=last`.
#[inline]
fn bin_of(c: f32, cmin: f32, scale: f32, last: i32) -> usize {
    // `as i32` saturates and maps NaN to 0; the clamp keeps it in range.
    (((c - cmin) * scale) as i32).clamp(0, last) as usize
}

/// (left count, (left bounds, left centroid bounds), (right bounds, right centroid bounds)).
type Split = (usize, (Aabb, Aabb), (Aabb, Aabb));

/// Finds the cheapest SAH split over all axes and partitions `part` in place.
/// Returns the split with the children's bounds, or `None` when no axis
/// separates the centroids.
fn sah_partition(part: &mut [Item], cbounds: &Aabb) -> Option<Split> {
    let ext = cbounds.extent();
    let nb = part.len().min(BINS);
    let last = nb as i32 - 1;
    let mut scale = [0.0f32; 3];
    let mut usable = [false; 3];
    // Only the longest centroid axis is binned: a third of the work of binning all three,
    // for a tree whose SAH cost is about 4% higher on the benchmark torus.
    let longest = longest_axis(&ext);
    if ext[longest] > 0.0 && ext[longest].is_finite() {
        scale[longest] = nb as f32 / ext[longest];
        usable[longest] = true;
    }
    if !usable.iter().any(|&u| u) {
        return None;
    }
    // Unusable axes have scale 0: everything lands in bin 0 and they are skipped below.
    let mut bins = [[EMPTY_BIN; BINS]; 3];
    let step = (part.len() / SAMPLE_TARGET).max(1);
    for it in part.iter().step_by(step) {
        let b =
            &mut bins[longest][bin_of(c2(it, longest), cbounds.min[longest], scale[longest], last)];
        b.count += 1;
        b.bounds = b.bounds.union(&it.bounds);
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
        for s in (1..nb).rev() {
            acc.count += bins[k][s].count;
            acc.bounds = acc.bounds.union(&bins[k][s].bounds);
            right_area[s] = acc.bounds.half_area();
            right_count[s] = acc.count;
        }
        let mut left = EMPTY_BIN;
        for s in 1..nb {
            left.count += bins[k][s - 1].count;
            left.bounds = left.bounds.union(&bins[k][s - 1].bounds);
            if left.count == 0 || right_count[s] == 0 {
                continue;
            }
            let cost =
                left.bounds.half_area() * left.count as f32 + right_area[s] * right_count[s] as f32;
            if best.is_none_or(|b| cost < b.0) {
                best = Some((cost, k, s));
            }
        }
    }
    let (_, axis, split_bin) = best?;
    let (cmin, sc) = (cbounds.min[axis], scale[axis]);
    // In-place partition (left side: bins < split_bin), collecting the
    // children's bounds and centroid bounds on the way.
    let (mut lb, mut lc) = (Aabb::EMPTY, Aabb::EMPTY);
    let (mut rb, mut rc) = (Aabb::EMPTY, Aabb::EMPTY);
    let mut i = 0;
    let mut j = part.len();
    while i < j {
        let it = &part[i];
        let c = [c2(it, 0), c2(it, 1), c2(it, 2)];
        if bin_of(c[axis], cmin, sc, last) < split_bin {
            lb = lb.union(&it.bounds);
            lc.grow(c);
            i += 1;
        } else {
            rb = rb.union(&it.bounds);
            rc.grow(c);
            j -= 1;
            part.swap(i, j);
        }
    }
    (i > 0 && i < part.len()).then_some((i, (lb, lc), (rb, rc)))
}

/// Splits `part` at its middle by centroid along the longest centroid axis
/// (any order when the centroids coincide). Returns the left count (> 0).
fn median_partition(part: &mut [Item], cbounds: &Aabb) -> usize {
    let axis = longest_axis(&cbounds.extent());
    let mid = part.len() / 2;
    part.select_nth_unstable_by(mid, |a, b| c2(a, axis).total_cmp(&c2(b, axis)));
    mid
}

/// Index of the largest of the three extents (the first on ties).
fn longest_axis(ext: &[f32; 3]) -> usize {
    if ext[0] >= ext[1] && ext[0] >= ext[2] {
        0
    } else if ext[1] >= ext[2] {
        1
    } else {
        2
    }
}
