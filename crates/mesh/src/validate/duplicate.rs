//! Dropping duplicate triangles: the same three vertices (in either orientation) as an
//! earlier triangle. Linear: triangles are bucketed by their smallest vertex.

/// Removes later copies of a triangle in place (first occurrence and the order of
/// the rest kept); returns how many were removed. `n` is the vertex count.
pub(crate) fn drop_duplicates(n: usize, triangles: &mut Vec<[u32; 3]>) -> usize {
    let sorted = |t: [u32; 3]| {
        let mut s = t;
        s.sort_unstable();
        s
    };
    let mut start = vec![0u32; n + 1];
    for t in triangles.iter() {
        start[sorted(*t)[0] as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut order = vec![0u32; triangles.len()];
    for (i, t) in triangles.iter().enumerate() {
        let v = sorted(*t)[0] as usize;
        order[fill[v] as usize] = i as u32;
        fill[v] += 1;
    }
    let mut dup = vec![false; triangles.len()];
    let mut any = false;
    for v in 0..n {
        let bucket = &mut order[start[v] as usize..start[v + 1] as usize];
        if bucket.len() < 2 {
            continue;
        }
        bucket.sort_unstable_by_key(|&i| (sorted(triangles[i as usize]), i));
        for w in bucket.windows(2) {
            if sorted(triangles[w[0] as usize]) == sorted(triangles[w[1] as usize]) {
                dup[w[1] as usize] = true;
                any = true;
            }
        }
    }
    if !any {
        return 0;
    }
    let mut i = 0;
    triangles.retain(|_| {
        i += 1;
        !dup[i - 1]
    });
    dup.iter().filter(|&&d| d).count()
}
