// Shared by the mesh targets (included with `include!`): the invariants a successful
// load must satisfy, and a write/reload round trip.

/// Checks one load result: an error is one non-empty line; a mesh has indices in range,
/// finite coordinates within the loader's bound, no repeated-index triangle, sizes
/// within `limits`, a report that agrees with it, and it survives a PLY round trip.
#[allow(dead_code)]
fn check_with(
    result: &Result<cactus_mesh::Loaded, cactus_mesh::MeshError>,
    limits: &cactus_mesh::Limits,
) {
    let loaded = match result {
        Ok(l) => l,
        Err(e) => {
            let msg = e.to_string();
            assert!(
                !msg.is_empty() && !msg.contains('\n'),
                "bad message {msg:?}"
            );
            return;
        }
    };
    let m = &loaded.mesh;
    let n = m.positions.len();
    assert!(!m.triangles.is_empty());
    assert!(
        n as u64 <= limits.max_vertices,
        "{n} vertices past the limit"
    );
    assert!(m.triangles.len() as u64 <= limits.max_triangles);
    assert!(
        m.positions
            .iter()
            .flatten()
            .all(|c| c.is_finite() && c.abs() <= cactus_mesh::limits::MAX_ABS_COORDINATE)
    );
    let mut referenced = vec![false; n];
    for t in &m.triangles {
        assert!(t.iter().all(|&i| (i as usize) < n));
        assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
        for &i in t {
            referenced[i as usize] = true;
        }
    }
    let r = &loaded.report;
    assert_eq!(r.vertices, n);
    assert_eq!(r.faces, m.triangles.len());
    assert_eq!(
        r.unreferenced_vertices,
        referenced.iter().filter(|&&x| !x).count()
    );
    assert!(
        r.faces_in_file >= r.faces,
        "{} faces in the file, {} kept",
        r.faces_in_file,
        r.faces
    );
    assert!(r.warnings.iter().all(|w| !w.is_empty()));
    // Writing and reading back gives the same mesh (when it is not repaired further).
    let bytes = cactus_mesh::write(cactus_mesh::Format::Ply, &m.positions, &m.triangles)
        .expect("writing a loaded mesh succeeds");
    let again = cactus_mesh::load_bytes("x.ply", &bytes).expect("reloading our own PLY succeeds");
    assert_eq!(again.mesh.positions, m.positions);
    assert_eq!(again.mesh.triangles.len(), m.triangles.len());
}

/// [`check_with`] under the default limits (what `load_bytes` and `load_bytes_as` use
/// when no `CACTUS_*` variable is set).
#[allow(dead_code)]
fn check(result: Result<cactus_mesh::Loaded, cactus_mesh::MeshError>) {
    check_with(&result, &cactus_mesh::Limits::default());
}
