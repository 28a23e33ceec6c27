//! Catmull–Clark subdivision of a closed quad mesh.

use std::collections::HashMap;

use super::quads::QuadMesh;

/// One Catmull–Clark step on a closed quad mesh (every edge has two faces). Original
/// vertices keep their indices; edge points follow, then face points. Each quad
/// becomes four, with the same orientation.
pub(crate) fn catmull_clark(m: &QuadMesh) -> QuadMesh {
    let nv = m.positions.len();
    let mut edge_id: HashMap<(u32, u32), u32> = HashMap::new();
    let mut edges: Vec<(u32, u32)> = Vec::new();
    let mut edge_faces: Vec<Vec<u32>> = Vec::new();
    let mut face_edges: Vec<[u32; 4]> = Vec::with_capacity(m.quads.len());
    for (f, q) in m.quads.iter().enumerate() {
        let mut fe = [0u32; 4];
        for k in 0..4 {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            let key = (a.min(b), a.max(b));
            let id = *edge_id.entry(key).or_insert_with(|| {
                edges.push(key);
                edge_faces.push(Vec::new());
                (edges.len() - 1) as u32
            });
            edge_faces[id as usize].push(f as u32);
            fe[k] = id;
        }
        face_edges.push(fe);
    }
    let avg = |pts: &mut dyn Iterator<Item = [f64; 3]>| {
        let mut s = [0.0; 3];
        let mut n = 0.0f64;
        for p in pts {
            for k in 0..3 {
                s[k] += p[k];
            }
            n += 1.0;
        }
        s.map(|c| c / n.max(1.0))
    };
    let face_pts: Vec<[f64; 3]> = m
        .quads
        .iter()
        .map(|q| avg(&mut q.iter().map(|&i| m.positions[i as usize])))
        .collect();
    let edge_pts: Vec<[f64; 3]> = edges
        .iter()
        .zip(&edge_faces)
        .map(|(&(a, b), fs)| {
            avg(&mut [m.positions[a as usize], m.positions[b as usize]]
                .into_iter()
                .chain(fs.iter().map(|&f| face_pts[f as usize])))
        })
        .collect();
    // Vertex update: (Q + 2R + (n - 3) V) / n.
    let mut q_sum = vec![[0.0f64; 3]; nv];
    let mut r_sum = vec![[0.0f64; 3]; nv];
    let mut valence = vec![0.0f64; nv];
    let mut face_count = vec![0.0f64; nv];
    for (f, q) in m.quads.iter().enumerate() {
        for &v in q {
            for k in 0..3 {
                q_sum[v as usize][k] += face_pts[f][k];
            }
            face_count[v as usize] += 1.0;
        }
    }
    for &(a, b) in &edges {
        let mid =
            [0, 1, 2].map(|k| 0.5 * (m.positions[a as usize][k] + m.positions[b as usize][k]));
        for v in [a, b] {
            for k in 0..3 {
                r_sum[v as usize][k] += mid[k];
            }
            valence[v as usize] += 1.0;
        }
    }
    let mut positions = Vec::with_capacity(nv + edges.len() + m.quads.len());
    for v in 0..nv {
        let n = valence[v];
        let p = m.positions[v];
        if n < 3.0 {
            positions.push(p);
            continue;
        }
        positions.push([0, 1, 2].map(|k| {
            let q = q_sum[v][k] / face_count[v];
            let r = r_sum[v][k] / n;
            (q + 2.0 * r + (n - 3.0) * p[k]) / n
        }));
    }
    positions.extend(edge_pts);
    positions.extend(face_pts);
    let e0 = nv as u32;
    let f0 = (nv + edges.len()) as u32;
    let mut quads = Vec::with_capacity(m.quads.len() * 4);
    for (f, q) in m.quads.iter().enumerate() {
        let e = face_edges[f].map(|id| e0 + id);
        let c = f0 + f as u32;
        // Corner k sits between edge k-1 (into it) and edge k (out of it).
        for k in 0..4 {
            quads.push([q[k], e[k], c, e[(k + 3) % 4]]);
        }
    }
    QuadMesh { positions, quads }
}
