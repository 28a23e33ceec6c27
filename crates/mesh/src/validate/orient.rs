//! Making face orientation consistent: a breadth-first walk over manifold edges flips
//! faces so that neighbours traverse their shared edge in opposite directions.

use super::edges::NO_TWIN;

/// Outcome of [`orient`].
pub(crate) struct Orientation {
    /// Faces whose winding was reversed.
    pub flipped: usize,
    /// Face-connected components (through manifold edges) with no consistent
    /// orientation (e.g. a Möbius strip); they are left partly inconsistent.
    pub non_orientable: usize,
}

/// Flips faces of `triangles` in place (swapping corners 1 and 2) so that every
/// orientable patch is consistent, choosing per patch the orientation that needs the
/// fewest flips. `twin` comes from [`super::edges::build`] on the same triangles.
pub(crate) fn orient(triangles: &mut [[u32; 3]], twin: &[u32]) -> Orientation {
    let m = triangles.len();
    // 0 = unvisited, 1 = keep, 2 = flip.
    let mut state = vec![0u8; m];
    let mut queue: Vec<u32> = Vec::new();
    let mut patch: Vec<u32> = Vec::new();
    let mut flipped = 0;
    let mut non_orientable = 0;
    for seed in 0..m {
        if state[seed] != 0 {
            continue;
        }
        state[seed] = 1;
        queue.clear();
        patch.clear();
        queue.push(seed as u32);
        let mut head = 0;
        let mut consistent = true;
        while head < queue.len() {
            let t = queue[head] as usize;
            head += 1;
            patch.push(t as u32);
            for k in 0..3 {
                let g = twin[3 * t + k];
                if g == NO_TWIN {
                    continue;
                }
                let u = g as usize / 3;
                let from_t = triangles[t][k];
                let from_u = triangles[u][g as usize % 3];
                let same_dir = from_t == from_u;
                let want = if same_dir == (state[t] == 2) { 1 } else { 2 };
                if state[u] == 0 {
                    state[u] = want;
                    queue.push(u as u32);
                } else if state[u] != want {
                    consistent = false;
                }
            }
        }
        if !consistent {
            non_orientable += 1;
        }
        let flips = patch.iter().filter(|&&t| state[t as usize] == 2).count();
        let invert = 2 * flips > patch.len();
        for &t in &patch {
            let flip = (state[t as usize] == 2) != invert;
            if flip {
                let tri = &mut triangles[t as usize];
                tri.swap(1, 2);
                flipped += 1;
            }
        }
    }
    Orientation {
        flipped,
        non_orientable,
    }
}
