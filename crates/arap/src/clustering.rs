//! A partition of a graph's vertices into small connected clusters of one class each: the
//! coarsening of [`crate::multilevel`].
//!
//! # The method
//! Vertices are visited in the solver's internal order (breadth-first, so seeds advance
//! as a front over the surface). An unassigned vertex seeds a cluster, which grows
//! breadth-first over unassigned neighbours of the same class until it has `size`
//! vertices. Clusters left with fewer than `size / 3` vertices (pieces cut off between
//! earlier clusters) are then merged into the neighbouring cluster of the same class that
//! shares the most edges with them, if any. Every cluster is connected and holds one
//! class (a static anchor, one handle, or free vertices), so no cluster straddles a
//! constraint boundary. Each vertex is visited a bounded number of times per edge:
//! O(n + edges), deterministic.

use crate::topology::Csr;

/// Marks a vertex that no cluster holds (e.g. one that no triangle references).
pub(crate) const NONE: u32 = u32::MAX;

/// Clusters of about `size` vertices. `class[v]` is the vertex's class, [`NONE`] for a
/// vertex to leave out. Returns the cluster of every vertex ([`NONE`] for those left out)
/// and the number of clusters, numbered in order of their seeds.
pub(crate) fn clusters(adj: &Csr, class: &[u32], size: usize) -> (Vec<u32>, usize) {
    let n = class.len();
    let size = size.max(1);
    let mut cluster = vec![NONE; n];
    let mut members: Vec<Vec<u32>> = Vec::new();
    let mut queue = Vec::new();
    for seed in 0..n {
        if class[seed] == NONE || cluster[seed] != NONE {
            continue;
        }
        let c = members.len() as u32;
        let mut list = vec![seed as u32];
        cluster[seed] = c;
        queue.clear();
        queue.push(seed as u32);
        let mut head = 0;
        'grow: while head < queue.len() && list.len() < size {
            let v = queue[head] as usize;
            head += 1;
            for &u in adj.row(v) {
                let u = u as usize;
                if cluster[u] == NONE && class[u] == class[seed] {
                    cluster[u] = c;
                    list.push(u as u32);
                    queue.push(u as u32);
                    if list.len() >= size {
                        break 'grow;
                    }
                }
            }
        }
        members.push(list);
    }
    // Merge the small pieces into their best-connected neighbour of the same class.
    let small = size / 3;
    let mut target: Vec<u32> = (0..members.len() as u32).collect();
    let mut links: Vec<(u32, usize)> = Vec::new();
    for c in 0..members.len() {
        if members[c].len() >= small.max(1) {
            continue;
        }
        links.clear();
        for &v in &members[c] {
            for &u in adj.row(v as usize) {
                let d = cluster[u as usize];
                if d != NONE && d as usize != c && class[u as usize] == class[v as usize] {
                    match links.iter_mut().find(|(x, _)| *x == d) {
                        Some(l) => l.1 += 1,
                        None => links.push((d, 1)),
                    }
                }
            }
        }
        // Most shared edges, then the lowest cluster (deterministic).
        if let Some(&(d, _)) = links
            .iter()
            .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
        {
            // Follow earlier merges so that chains end at a kept cluster.
            let mut t = d;
            while target[t as usize] != t {
                t = target[t as usize];
            }
            if t as usize != c {
                target[c] = t;
                let moved = std::mem::take(&mut members[c]);
                for &v in &moved {
                    cluster[v as usize] = t;
                }
                members[t as usize].extend(moved);
            }
        }
    }
    // Renumber the kept clusters densely, in seed order.
    let mut dense = vec![NONE; members.len()];
    let mut count = 0u32;
    for (c, m) in members.iter().enumerate() {
        if !m.is_empty() {
            dense[c] = count;
            count += 1;
        }
    }
    for c in cluster.iter_mut() {
        if *c != NONE {
            *c = dense[*c as usize];
        }
    }
    (cluster, count as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A w × h grid graph (4-neighbour), row-major.
    fn grid(w: usize, h: usize) -> Csr {
        let mut offsets = vec![0];
        let mut items = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let mut row = Vec::new();
                if y > 0 {
                    row.push(((y - 1) * w + x) as u32);
                }
                if x > 0 {
                    row.push((y * w + x - 1) as u32);
                }
                if x + 1 < w {
                    row.push((y * w + x + 1) as u32);
                }
                if y + 1 < h {
                    row.push(((y + 1) * w + x) as u32);
                }
                items.extend(row);
                offsets.push(items.len());
            }
        }
        Csr { offsets, items }
    }

    /// Whether the vertices of cluster `c` are connected through the cluster.
    fn connected(adj: &Csr, cluster: &[u32], c: u32) -> bool {
        let members: Vec<usize> = (0..cluster.len()).filter(|&v| cluster[v] == c).collect();
        let Some(&start) = members.first() else {
            return false;
        };
        let mut seen = vec![false; cluster.len()];
        let mut stack = vec![start];
        seen[start] = true;
        let mut reached = 0;
        while let Some(v) = stack.pop() {
            reached += 1;
            for &u in adj.row(v) {
                let u = u as usize;
                if !seen[u] && cluster[u] == c {
                    seen[u] = true;
                    stack.push(u);
                }
            }
        }
        reached == members.len()
    }

    #[test]
    fn clusters_are_connected_pure_and_near_the_size() {
        let (w, h) = (40, 30);
        let adj = grid(w, h);
        // Three classes: a static strip, a handle strip, free in between; one vertex out.
        let mut class: Vec<u32> = (0..w * h)
            .map(|v| match v % w {
                0..=3 => 1,
                36.. => 2,
                _ => 0,
            })
            .collect();
        class[5 * w + 20] = NONE;
        let (cluster, count) = clusters(&adj, &class, 12);
        assert_eq!(cluster[5 * w + 20], NONE);
        let mut sizes = vec![0usize; count];
        for (v, &c) in cluster.iter().enumerate() {
            if class[v] == NONE {
                continue;
            }
            assert_ne!(c, NONE, "vertex {v} has no cluster");
            sizes[c as usize] += 1;
        }
        for c in 0..count as u32 {
            assert!(connected(&adj, &cluster, c), "cluster {c} is not connected");
            let classes: Vec<u32> = (0..w * h)
                .filter(|&v| cluster[v] == c)
                .map(|v| class[v])
                .collect();
            assert!(
                classes.windows(2).all(|p| p[0] == p[1]),
                "cluster {c} mixes classes"
            );
        }
        let mean = sizes.iter().sum::<usize>() as f64 / count as f64;
        assert!((6.0..=16.0).contains(&mean), "mean cluster size {mean}");
        assert!(*sizes.iter().min().unwrap_or(&0) >= 1);
    }

    #[test]
    fn a_size_of_one_keeps_every_vertex_apart() {
        let adj = grid(5, 4);
        let class = vec![0; 20];
        let (cluster, count) = clusters(&adj, &class, 1);
        assert_eq!(count, 20);
        let mut seen = cluster.clone();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 20);
    }
}
