//! Blocks of the local step whose cells hold only constrained vertices, whose rotations
//! and energy the local step keeps while the targets stay.

use crate::local::LocalSums;
use crate::svd3::LANES;
use crate::topology::Csr;

/// Blocks of [`LANES`] vertices (internal numbering) whose cells hold only constrained
/// vertices: the vertices and all their neighbours are constrained. While the constraints
/// stay at their targets such a block's rotations and energy do not change, so the local
/// step can keep them from the last time it computed them (the same bits).
#[derive(Clone, Debug, Default)]
pub struct FixedBlocks {
    /// Per block: whether it is fixed.
    pub fixed: Vec<bool>,
    /// Per block: its [`LocalSums`] when last computed (fixed blocks only).
    pub sums: Vec<LocalSums>,
}

impl FixedBlocks {
    /// The fixed blocks of `adj` (n rows) given which vertices are free.
    pub fn new(adj: &Csr, is_free: impl Fn(usize) -> bool) -> Self {
        let n = adj.offsets.len().saturating_sub(1);
        let fixed: Vec<bool> = (0..n.div_ceil(LANES))
            .map(|b| {
                (b * LANES..((b + 1) * LANES).min(n))
                    .all(|i| crate::ordering::cell_is_fixed(adj, &is_free, i))
            })
            .collect();
        Self {
            sums: vec![LocalSums::default(); fixed.len()],
            fixed,
        }
    }
}
