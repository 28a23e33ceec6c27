//! Mesh connectivity shared by the solver (`cactus-arap`) and picking (`cactus-pick`):
//! the vertex adjacency of a triangle mesh in compressed sparse rows.

#![warn(missing_docs)]

/// Symmetric vertex adjacency from the triangles' edges, in compressed sparse rows:
/// returns `(offsets, items)` where row v is `items[offsets[v]..offsets[v + 1]]`
/// (`offsets` has `vertex_count + 1` entries), v's distinct neighbours in increasing order,
/// no self loops. Every index must be `< vertex_count`. One pass over the triangles writes
/// each corner's two other corners into its row, then each row is sorted and deduplicated
/// in place.
///
/// # Panics
/// If a triangle refers to a vertex `>= vertex_count` (callers check first).
pub fn vertex_adjacency(vertex_count: usize, triangles: &[[u32; 3]]) -> (Vec<usize>, Vec<u32>) {
    let mut start = vec![0usize; vertex_count + 1];
    for tri in triangles {
        for &v in tri {
            start[v as usize + 1] += 2;
        }
    }
    for v in 0..vertex_count {
        start[v + 1] += start[v];
    }
    let mut items = vec![0u32; start[vertex_count]];
    let mut fill = start.clone();
    for tri in triangles {
        for k in 0..3 {
            let f = &mut fill[tri[k] as usize];
            items[*f] = tri[(k + 1) % 3];
            items[*f + 1] = tri[(k + 2) % 3];
            *f += 2;
        }
    }
    drop(fill);
    // Compact in place: row v's output starts at or before its raw entries.
    let mut offsets = Vec::with_capacity(vertex_count + 1);
    offsets.push(0usize);
    let mut out = 0;
    for v in 0..vertex_count {
        let raw = start[v]..start[v + 1];
        items[raw.clone()].sort_unstable();
        let mut prev = None;
        for i in raw {
            let u = items[i];
            if u as usize != v && prev != Some(u) {
                items[out] = u;
                out += 1;
                prev = Some(u);
            }
        }
        offsets.push(out);
    }
    items.truncate(out);
    items.shrink_to_fit();
    (offsets, items)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adjacency_lists_each_distinct_neighbour_once_in_order() {
        use std::collections::BTreeSet;
        let n = 40;
        // A triangle soup with repeated triangles, repeated corners and unused vertices.
        let mut triangles: Vec<[u32; 3]> = (0..120)
            .map(|t: u32| [(7 * t) % 30, (11 * t + 3) % 30, (13 * t + 5) % 29])
            .collect();
        triangles.push([5, 5, 5]);
        triangles.push([7, 7, 8]);
        triangles.push(triangles[0]);
        let (offsets, items) = vertex_adjacency(n, &triangles);
        let mut want = vec![BTreeSet::new(); n];
        for t in &triangles {
            for &a in t {
                for &b in t {
                    if a != b {
                        want[a as usize].insert(b);
                    }
                }
            }
        }
        assert_eq!(offsets.len(), n + 1);
        for v in 0..n {
            let got: Vec<u32> = items[offsets[v]..offsets[v + 1]].to_vec();
            let want: Vec<u32> = want[v].iter().copied().collect();
            assert_eq!(got, want, "row {v}");
        }
        assert_eq!(items.len(), offsets[n]);
    }
}
