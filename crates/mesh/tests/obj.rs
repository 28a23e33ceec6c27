//! OBJ reader: polygons, relative indices, `v/vt/vn` corners, ignored statements, and
//! agreement with tobj on a real file.

mod common;

use cactus_mesh::{Format, load_bytes, load_bytes_as};

#[test]
fn polygons_are_fan_triangulated_and_extras_ignored() {
    let src = "# square with extras\nmtllib x.mtl\no sq\ng grp\nv 0 0 0\nv 1 0 0 1.0\nv 1 1 0 0.5 0.5 0.5\nv 0 1 0\n\
               vt 0 0\nvn 0 0 1\nusemtl red\ns 1\nf 1/1/1 2/1/1 3/1/1 4/1/1\nl 1 2\np 3\n";
    let l = load_bytes("sq.obj", src.as_bytes()).expect("loads");
    assert_eq!(l.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(l.report.polygons_triangulated, 1);
    assert_eq!(l.report.boundary_loops, 1);
    // `v x y z w` keeps x y z as written (w is ignored, not divided).
    assert_eq!(l.mesh.positions[1], [1.0, 0.0, 0.0]);
}

#[test]
fn negative_indices_are_relative_to_the_vertices_so_far() {
    let src = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 0 0 1\nf -4 -1 -3\n";
    let l = load_bytes("r.obj", src.as_bytes()).expect("loads");
    assert_eq!(l.mesh.triangles[0], [0, 1, 2]);
    assert_eq!(l.mesh.triangles[1][1], 3);
}

#[test]
fn forward_references_are_allowed_when_the_vertex_exists() {
    let src = "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let l = load_bytes("fw.obj", src.as_bytes()).expect("loads");
    assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
}

#[test]
fn line_continuations_crlf_and_short_faces() {
    let src = "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 \\\r\n 2 3\r\nf 1 2\r\n";
    let l = load_bytes("c.obj", src.as_bytes()).expect("loads");
    assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
    assert_eq!(l.report.repairs.short_faces_dropped, 1);
}

#[test]
fn unreferenced_vertices_keep_their_numbers() {
    let src = "v 9 9 9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 2 3 4\n";
    let l = load_bytes_as(Format::Obj, src.as_bytes()).expect("loads");
    assert_eq!(l.mesh.positions.len(), 4);
    assert_eq!(l.mesh.triangles, vec![[1, 2, 3]]);
    assert_eq!(l.report.unreferenced_vertices, 1);
    assert_eq!(
        cactus_mesh::referenced_mask(&l.mesh),
        vec![false, true, true, true]
    );
}

#[test]
fn huge_index_is_an_error_not_a_panic() {
    let src = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999\n";
    let e = load_bytes("h.obj", src.as_bytes()).unwrap_err();
    assert!(e.to_string().contains("line 4"), "{e}");
    let src = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9223372036854775808\n";
    let e = load_bytes("h.obj", src.as_bytes()).unwrap_err();
    assert!(
        e.to_string().contains("points before the first vertex"),
        "{e}"
    );
}

#[test]
fn agrees_with_tobj_on_spot() {
    let Some(dir) = common::corpus() else { return };
    assert_agrees_with_tobj(&dir.join("real/spot_3k.obj"));
}

#[test]
fn agrees_with_tobj_on_a_generated_file() {
    // The blob demo written as OBJ with polygons, relative indices and v/vt/vn corners
    // mixed in, as exporters write them.
    let demo = cactus_mesh::demo::build("blob").expect("blob demo");
    let mut src = String::from("# generated\no blob\nvt 0 0\nvn 0 0 1\n");
    for p in &demo.mesh.positions {
        src.push_str(&format!("v {:.9} {:.9} {:.9}\n", p[0], p[1], p[2]));
    }
    let n = demo.mesh.positions.len() as i64;
    for (k, t) in demo.mesh.triangles.iter().enumerate() {
        let [a, b, c] = t.map(|v| i64::from(v) + 1);
        match k % 3 {
            0 => src.push_str(&format!("f {a} {b} {c}\n")),
            1 => src.push_str(&format!("f {a}/1/1 {b}/1/1 {c}/1/1\n")),
            _ => src.push_str(&format!("f {} {} {}\n", a - n - 1, b - n - 1, c - n - 1)),
        }
    }
    let dir = std::env::temp_dir().join(format!("cactus-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("blob.obj");
    std::fs::write(&path, src).expect("write");
    assert_agrees_with_tobj(&path);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Our OBJ reader and tobj give the same triangles (compared by corner positions, since
/// tobj renumbers the vertices).
fn assert_agrees_with_tobj(path: &std::path::Path) {
    let ours = cactus_mesh::load_path(path).expect("our reader loads it");
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj(path, &opts).expect("tobj loads it");
    // tobj renumbers vertices by first use; compare triangle by triangle via positions.
    let mut tri = 0;
    for m in &models {
        let p = &m.mesh.positions;
        for t in m.mesh.indices.as_chunks::<3>().0 {
            let ours_t = ours.mesh.triangles[tri];
            for k in 0..3 {
                let q = ours.mesh.positions[ours_t[k] as usize];
                let i = t[k] as usize * 3;
                let theirs = [p[i] as f64, p[i + 1] as f64, p[i + 2] as f64];
                for c in 0..3 {
                    assert!((q[c] - theirs[c]).abs() < 1e-6, "triangle {tri}");
                }
            }
            tri += 1;
        }
    }
    assert_eq!(tri, ours.mesh.triangles.len());
}

#[test]
fn byte_order_mark_is_skipped() {
    let src = b"\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let l = load_bytes("bom.obj", src).expect("loads");
    assert_eq!(l.mesh.positions.len(), 3);
    let off = b"\xEF\xBB\xBFOFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    assert_eq!(
        load_bytes("bom.off", off).expect("loads").format,
        Format::Off
    );
}
