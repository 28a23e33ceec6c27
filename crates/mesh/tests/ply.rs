//! PLY reader: encodings, property types, extra properties and elements, strips.

use cactus_mesh::{MeshError, load_bytes};

fn header(fmt: &str, vprops: &str, extra: &str) -> String {
    format!(
        "ply\nformat {fmt} 1.0\ncomment c\nobj_info o\nelement vertex 3\n{vprops}element face 1\n\
         property uchar flags\nproperty list uchar uint vertex_index\n{extra}end_header\n"
    )
}

#[test]
fn ascii_with_extra_properties_and_elements() {
    let mut s = header(
        "ascii",
        "property float nx\nproperty double x\nproperty float y\nproperty float z\nproperty uchar red\n",
        "element edge 1\nproperty int v1\nproperty int v2\n",
    );
    s.push_str("9 0 0 0 1\n9 1 0 0 2\n9 0 1 0 3\n7 3 0 1 2\n0 1\n");
    let l = load_bytes("a.ply", s.as_bytes()).expect("loads");
    assert_eq!(
        l.mesh.positions,
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    );
    assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
}

fn binary(big: bool) -> Vec<u8> {
    let fmt = if big {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut out = header(
        fmt,
        "property short x\nproperty int8 y\nproperty float64 z\nproperty list uchar float junk\n",
        "",
    )
    .into_bytes();
    let verts: [(i16, i8, f64); 3] = [(0, 0, 0.5), (2, 0, 0.5), (0, -3, 0.5)];
    for (x, y, z) in verts {
        if big {
            out.extend(x.to_be_bytes());
            out.extend(y.to_be_bytes());
            out.extend(z.to_be_bytes());
            out.push(2);
            out.extend(1.5f32.to_be_bytes());
            out.extend(2.5f32.to_be_bytes());
        } else {
            out.extend(x.to_le_bytes());
            out.extend(y.to_le_bytes());
            out.extend(z.to_le_bytes());
            out.push(2);
            out.extend(1.5f32.to_le_bytes());
            out.extend(2.5f32.to_le_bytes());
        }
    }
    out.push(5); // flags
    out.push(3);
    for i in [0u32, 1, 2] {
        out.extend(if big {
            i.to_be_bytes()
        } else {
            i.to_le_bytes()
        });
    }
    out
}

#[test]
fn binary_both_endians_any_types_and_lists_in_vertices() {
    for big in [false, true] {
        let l = load_bytes("b.ply", &binary(big)).unwrap_or_else(|e| panic!("big={big}: {e}"));
        assert_eq!(
            l.mesh.positions,
            vec![[0.0, 0.0, 0.5], [2.0, 0.0, 0.5], [0.0, -3.0, 0.5]],
            "big={big}"
        );
        assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
    }
}

#[test]
fn tristrips_with_restarts() {
    let s = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n\
             element tristrips 1\nproperty list int int vertex_indices\nend_header\n\
             0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 1 0\n8 0 1 2 3 -1 1 4 3\n";
    let l = load_bytes("s.ply", s.as_bytes()).expect("loads");
    // Strip 0 1 2 3 -> (0 1 2), (2 1 3); strip 1 4 3 -> (1 4 3).
    assert_eq!(l.mesh.triangles, vec![[0, 1, 2], [2, 1, 3], [1, 4, 3]]);
}

#[test]
fn truncated_binary_face_gives_byte_offset() {
    let mut b = binary(false);
    b.truncate(b.len() - 2);
    let e = load_bytes("t.ply", &b).unwrap_err();
    assert!(matches!(e, MeshError::Truncated { .. }), "{e:?}");
    assert!(e.to_string().starts_with("byte offset"), "{e}");
}

#[test]
fn float_index_lists_are_rejected() {
    let s = "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n\
             element face 0\nproperty list uchar float vertex_indices\nend_header\n";
    let e = load_bytes("f.ply", s.as_bytes()).unwrap_err();
    assert!(e.to_string().contains("integer item type"), "{e}");
}

#[test]
fn duplicate_element_is_rejected() {
    let s =
        "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nelement vertex 0\nend_header\n";
    let e = load_bytes("d.ply", s.as_bytes()).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::Syntax {
                at: cactus_mesh::Location::Line(5),
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("element `vertex` is declared twice"),
        "{e}"
    );
}
