// Shared by every target (included with `include!`): the invariants a successful load
// must satisfy, and a write/reload round trip.

#[allow(dead_code)]
fn check(result: Result<cactus_mesh::Loaded, cactus_mesh::MeshError>) {
    let loaded = match result {
        Ok(l) => l,
        Err(e) => {
            // The message must be one non-empty line.
            let msg = e.to_string();
            assert!(!msg.is_empty() && !msg.contains('\n'), "bad message {msg:?}");
            return;
        }
    };
    let m = &loaded.mesh;
    let n = m.positions.len();
    assert!(!m.triangles.is_empty());
    assert!(m.positions.iter().all(|p| p.iter().all(|c| c.is_finite())));
    for t in &m.triangles {
        assert!(t.iter().all(|&i| (i as usize) < n));
        assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    }
    assert_eq!(loaded.report.vertices, n);
    assert_eq!(loaded.report.faces, m.triangles.len());
    // Writing and reading back gives the same mesh (when it is not repaired further).
    let bytes = cactus_mesh::write(cactus_mesh::Format::Ply, &m.positions, &m.triangles)
        .expect("writing a loaded mesh succeeds");
    let again = cactus_mesh::load_bytes("x.ply", &bytes).expect("reloading our own PLY succeeds");
    assert_eq!(again.mesh.positions, m.positions);
    assert_eq!(again.mesh.triangles.len(), m.triangles.len());
}
