//! Round trips through every writer: positions bit-exact, triangles in stored order,
//! unreferenced vertices kept in place.

mod common;

use cactus_mesh::{Format, MeshError, TriMesh, load_bytes, write};

/// A closed octahedron with awkward coordinates, plus one unreferenced vertex (index 3)
/// in the middle of the vertex list.
fn sample() -> TriMesh {
    let positions = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 1e-300, -0.0],
        [0.1, 1.0, 0.0],
        [123456.789, -9.87654321e-7, 3.0], // unreferenced
        [0.0, -1.0, 1.0 / 3.0],
        [std::f64::consts::PI, 0.2, 1.0],
        [0.0, 0.3, -1.0e10],
    ];
    // Octahedron over vertices 0,1,2,4,5,6 (±x: 0,1; ±y: 2,4; ±z: 5,6), outward.
    let (px, nx, py, ny, pz, nz) = (0, 1, 2, 4, 5, 6);
    let triangles = vec![
        [px, py, pz],
        [py, nx, pz],
        [nx, ny, pz],
        [ny, px, pz],
        [py, px, nz],
        [nx, py, nz],
        [ny, nx, nz],
        [px, ny, nz],
    ];
    TriMesh {
        positions,
        triangles,
    }
}

fn round_trip(format: Format) {
    let m = sample();
    let bytes = write(format, &m.positions, &m.triangles).expect("write succeeds");
    let name = format!("out.{}", format.name());
    let l = load_bytes(&name, &bytes).unwrap_or_else(|e| panic!("{format}: {e}"));
    assert_eq!(l.format, format);
    assert_eq!(l.mesh.triangles, m.triangles, "{format}: triangle order");
    assert_eq!(l.mesh.positions.len(), m.positions.len());
    for (a, b) in l.mesh.positions.iter().zip(&m.positions) {
        for k in 0..3 {
            // Bit-exact, except that -0.0 may come back as 0.0 from text.
            assert!(
                a[k].to_bits() == b[k].to_bits() || (a[k] == 0.0 && b[k] == 0.0),
                "{format}: {a:?} != {b:?}"
            );
        }
    }
    assert_eq!(l.report.unreferenced_vertices, 1);
    assert_eq!(l.report.repairs.total(), 0);
}

#[test]
fn obj_round_trip_is_exact() {
    round_trip(Format::Obj);
}

#[test]
fn off_round_trip_is_exact() {
    round_trip(Format::Off);
}

#[test]
fn ply_round_trip_is_exact() {
    round_trip(Format::Ply);
}

#[test]
fn ply_output_is_binary_little_endian() {
    let m = sample();
    let bytes = write(Format::Ply, &m.positions, &m.triangles).expect("write");
    let head = String::from_utf8_lossy(&bytes[..120]);
    assert!(
        head.starts_with("ply\nformat binary_little_endian 1.0\n"),
        "{head}"
    );
}

#[test]
fn real_mesh_round_trip_keeps_positions_and_order() {
    let Some(dir) = common::corpus() else { return };
    let orig = cactus_mesh::load_path(&dir.join("real/bunny_3k.off")).expect("bunny loads");
    assert_round_trip(&orig);
}

#[test]
fn demo_mesh_round_trip_keeps_positions_and_order() {
    // The cactus demo (thousands of vertices, irregular coordinates), written as OFF and
    // loaded back as any file would be.
    let demo = cactus_mesh::demo::build("cactus").expect("cactus demo");
    let bytes = write(Format::Off, &demo.mesh.positions, &demo.mesh.triangles).expect("write");
    let orig = load_bytes("cactus.off", &bytes).expect("load");
    assert_eq!(orig.mesh, demo.mesh);
    assert_round_trip(&orig);
}

/// Every writer's output loads back to the same mesh and the same edge report.
fn assert_round_trip(orig: &cactus_mesh::Loaded) {
    for format in [Format::Obj, Format::Off, Format::Ply] {
        let bytes = write(format, &orig.mesh.positions, &orig.mesh.triangles).expect("write");
        let back = load_bytes("x", &bytes).expect("reload");
        assert_eq!(back.mesh, orig.mesh, "{format}");
        assert_eq!(back.report.edges, orig.report.edges);
    }
}

#[test]
fn writer_rejects_bad_input() {
    let m = sample();
    let bad_index = vec![[0, 1, 7]];
    let e = write(Format::Obj, &m.positions, &bad_index).unwrap_err();
    assert!(matches!(e, MeshError::InvalidInput { .. }));
    assert!(
        e.to_string().contains("triangle 0 refers to a vertex >= 7"),
        "{e}"
    );
    let mut nan = m.positions.clone();
    nan[2][1] = f64::NAN;
    let e = write(Format::Ply, &nan, &m.triangles).unwrap_err();
    assert!(e.to_string().contains("vertex 2 has a NaN"), "{e}");
    let e = write(Format::Stl, &m.positions, &m.triangles).unwrap_err();
    assert!(e.to_string().contains("STL output is not supported"), "{e}");
    assert!(!Format::Stl.writable() && Format::Ply.writable());
}
