//! The rims of the spokes-and-rims cells, stored on the adjacency.
//!
//! The rim of triangle t in the cell of its corner i is the edge opposite i, `(a, b)`
//! with `(i, a, b)` in the triangle's order. Both ends are neighbours of i, so the rim is
//! stored on the adjacency slot of `a` in row i: the position of `b` in the same row and
//! the weight `h_t,i`. The local step then reads every rim's positions from the
//! neighbours it has just loaded for the spokes, without looking the triangle up. On a
//! consistently oriented manifold every slot holds at most one rim (a slot whose edge is
//! on the boundary holds none); any rim that does not fit (inconsistent orientation,
//! non-manifold fans, rows longer than [`MAX_ROW`]) goes to a per-vertex list of triangle
//! corners instead.

use crate::topology::Csr;

/// No rim on this slot.
pub const NONE: u8 = u8::MAX;

/// Longest adjacency row whose rims are stored on slots (offsets fit in a `u8`).
pub const MAX_ROW: usize = NONE as usize;

/// The two corners after corner `k` of a triangle: the ends of the edge opposite `k`.
pub const NEXT: [usize; 3] = [1, 2, 0];
/// See [`NEXT`].
pub const PREV: [usize; 3] = [2, 0, 1];

/// Rims of every vertex (see the module docs).
#[derive(Clone, Debug, Default)]
pub struct Rims {
    /// Per adjacency slot (aligned with `Csr::items`): offset within the row of the rim's
    /// other end, or [`NONE`]; then 3 padding bytes ([`NONE`]).
    pub next: Vec<u8>,
    /// Per adjacency slot: the rim's weight `h_t,i` (0 where there is no rim).
    pub weight: Vec<f64>,
    /// Per vertex: `3 t + k` for the rims not stored on slots (usually empty).
    pub extra: Csr,
}

impl Rims {
    /// Builds the rims of the triangles with three distinct vertices (a triangle with a
    /// repeated vertex has no rim: its edges are all spokes), from the adjacency `adj`
    /// (rows sorted) and the per-triangle weights `h` (m × 3). `None` when `3 m` does not
    /// fit in `u32`.
    pub fn new(adj: &Csr, triangles: &[[u32; 3]], h: &[[f64; 3]]) -> Option<Self> {
        u32::try_from(triangles.len().checked_mul(3)?).ok()?;
        let n = adj.offsets.len().saturating_sub(1);
        // Three bytes of padding at the end: the AVX-512 cells read `next` by 32-bit
        // gathers (`cells_x8`).
        let mut next = vec![NONE; adj.items.len() + 3];
        let mut weight = vec![0.0; adj.items.len()];
        let mut extra_of: Vec<(u32, u32)> = Vec::new();
        let slot = |v: u32, u: u32| {
            let r = adj.range(v as usize);
            adj.items[r.clone()].binary_search(&u).ok()
        };
        for (t, tri) in triangles.iter().enumerate() {
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                continue;
            }
            for k in 0..3 {
                let (i, a, b) = (tri[k], tri[NEXT[k]], tri[PREV[k]]);
                let row_len = adj.range(i as usize).len();
                let placed = match (slot(i, a), slot(i, b)) {
                    (Some(sa), Some(sb)) if row_len <= MAX_ROW => {
                        let at = adj.offsets[i as usize] + sa;
                        if next[at] == NONE {
                            next[at] = sb as u8;
                            weight[at] = h[t][k];
                            true
                        } else {
                            false
                        }
                    }
                    _ => false,
                };
                if !placed {
                    extra_of.push((i, (3 * t + k) as u32));
                }
            }
        }
        extra_of.sort_unstable();
        let mut offsets = vec![0usize; n + 1];
        for &(v, _) in &extra_of {
            offsets[v as usize + 1] += 1;
        }
        for v in 0..n {
            offsets[v + 1] += offsets[v];
        }
        let extra = Csr {
            offsets,
            items: extra_of.into_iter().map(|(_, c)| c).collect(),
        };
        Some(Self {
            next,
            weight,
            extra,
        })
    }
}
