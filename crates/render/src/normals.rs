//! Vertex normals.

/// Area-weighted vertex normals of a triangle mesh, unit length.
///
/// `positions`: n × 3, `triangles`: m × 3 indices `< n` (out-of-range triangles are
/// skipped). Returns n × 3. A vertex with no (non-degenerate) incident triangle gets
/// `[0, 1, 0]`, so the shader never sees NaN.
pub fn vertex_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut acc = vec![[0.0f32; 3]; positions.len()];
    vertex_normals_into(positions, triangles, &mut acc);
    acc
}

/// Like [`vertex_normals`], writing into `out` (resized to n) to avoid reallocating
/// every frame.
pub fn vertex_normals_into(
    positions: &[[f32; 3]],
    triangles: &[[u32; 3]],
    out: &mut Vec<[f32; 3]>,
) {
    out.clear();
    out.resize(positions.len(), [0.0; 3]);
    let n = positions.len();
    for t in triangles {
        let [a, b, c] = t.map(|i| i as usize);
        if a >= n || b >= n || c >= n {
            continue;
        }
        let (pa, pb, pc) = (positions[a], positions[b], positions[c]);
        let e1 = sub(pb, pa);
        let e2 = sub(pc, pa);
        // Cross product: length is twice the area, so the sum is area-weighted.
        let fnrm = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        for v in [a, b, c] {
            for k in 0..3 {
                out[v][k] += fnrm[k];
            }
        }
    }
    for nrm in out.iter_mut() {
        let len = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt();
        *nrm = if len > 0.0 && len.is_finite() {
            [nrm[0] / len, nrm[1] / len, nrm[2] / len]
        } else {
            [0.0, 1.0, 0.0]
        };
    }
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The unique undirected edges of a triangle mesh, as index pairs `(lo, hi)`, sorted.
///
/// Used for the wireframe overlay. Shape: e × 2.
pub fn unique_edges(triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut edges: Vec<[u32; 2]> = Vec::with_capacity(triangles.len() * 3);
    for t in triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            if a != b {
                edges.push([a.min(b), a.max(b)]);
            }
        }
    }
    edges.sort_unstable();
    edges.dedup();
    edges
}
