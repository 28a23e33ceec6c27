//! The broken-file corpus in `tests/broken/` (repo root): every file fails with its
//! specific error variant, location and message. Regenerate the files with
//! `python3 tests/broken/make_corpus.py`.

use cactus_mesh::{Location, MeshError};

const BROKEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/broken");

fn load(name: &str) -> MeshError {
    let path = std::path::Path::new(BROKEN).join(name);
    match cactus_mesh::load_path(&path) {
        Ok(l) => panic!("{name} loaded but must fail: {:?}", l.report),
        Err(e) => e,
    }
}

/// Asserts the error of `name` matches `pred` and its message contains `text`.
fn expect(name: &str, pred: impl Fn(&MeshError) -> bool, text: &str) {
    let e = load(name);
    let msg = e.to_string();
    assert!(pred(&e), "{name}: unexpected variant {e:?}");
    assert!(msg.contains(text), "{name}: message {msg:?} lacks {text:?}");
    assert!(!msg.contains('\n'), "{name}: message must be one line");
}

use Location::{Byte, Line};

#[test]
fn obj_errors() {
    expect(
        "obj_index_out_of_range.obj",
        |e| {
            matches!(
                e,
                MeshError::IndexOutOfRange {
                    at: Line(4),
                    index: 4,
                    vertex_count: 3
                }
            )
        },
        "line 4: face index 4 out of range (file has 3 vertices)",
    );
    expect(
        "obj_negative_index.obj",
        |e| {
            matches!(
                e,
                MeshError::NegativeIndex {
                    at: Line(4),
                    index: -5,
                    ..
                }
            )
        },
        "points before the first vertex",
    );
    expect(
        "obj_zero_index.obj",
        |e| {
            matches!(
                e,
                MeshError::NegativeIndex {
                    at: Line(4),
                    index: 0,
                    ..
                }
            )
        },
        "OBJ indices start at 1",
    );
    expect(
        "obj_nan.obj",
        |e| {
            matches!(
                e,
                MeshError::NonFinite {
                    at: Line(1),
                    vertex: 0
                }
            )
        },
        "NaN",
    );
    expect(
        "obj_huge_coordinate.obj",
        |e| {
            matches!(
                e,
                MeshError::CoordinateTooLarge {
                    at: Line(2),
                    vertex: 1,
                    ..
                }
            )
        },
        "vertex 1 has coordinate 1e300, past the limit of ±1e30",
    );
    expect(
        "obj_inf.obj",
        |e| {
            matches!(
                e,
                MeshError::NonFinite {
                    at: Line(2),
                    vertex: 1
                }
            )
        },
        "infinite",
    );
    expect(
        "obj_bad_number.obj",
        |e| matches!(e, MeshError::Syntax { at: Line(2), .. }),
        "expected a vertex coordinate, found `abc`",
    );
    expect(
        "obj_short_vertex.obj",
        |e| matches!(e, MeshError::Syntax { at: Line(2), .. }),
        "vertex needs 3 coordinates, found 2",
    );
    expect(
        "obj_no_faces.obj",
        |e| matches!(e, MeshError::NoTriangles { .. }),
        "3 vertices and no faces",
    );
    expect(
        "obj_only_degenerate.obj",
        |e| matches!(e, MeshError::NoTriangles { .. }),
        "all 2 triangles are degenerate",
    );
    expect(
        "obj_binary_garbage.obj",
        |e| matches!(e, MeshError::Syntax { at: Line(2), .. }),
        "binary data (NUL byte at byte offset 8)",
    );
}

#[test]
fn off_errors() {
    expect(
        "off_truncated_vertices.off",
        |e| matches!(e, MeshError::Truncated { .. }),
        "header claims 4 vertices but the data ends in vertex 2",
    );
    expect(
        "off_truncated_faces.off",
        |e| matches!(e, MeshError::Truncated { .. }),
        "header claims 2 faces but the data ends after 1",
    );
    expect(
        "off_extra_data.off",
        |e| matches!(e, MeshError::CountMismatch { at: Line(7), .. }),
        "after the 3 vertices and 1 faces the header declares",
    );
    expect(
        "off_giant_count.off",
        |e| {
            matches!(
                e,
                MeshError::ClaimTooLarge {
                    at: Line(2),
                    claimed: 2147483648,
                    ..
                }
            )
        },
        "header claims 2147483648 vertices but the file holds at most",
    );
    expect(
        "off_index_out_of_range.off",
        |e| {
            matches!(
                e,
                MeshError::IndexOutOfRange {
                    at: Line(6),
                    index: 3,
                    vertex_count: 3
                }
            )
        },
        "line 6: face index 3 out of range (file has 3 vertices)",
    );
    expect(
        "off_negative_index.off",
        |e| {
            matches!(
                e,
                MeshError::NegativeIndex {
                    at: Line(6),
                    index: -1,
                    ..
                }
            )
        },
        "face index -1 is invalid",
    );
    expect(
        "off_nan.off",
        |e| {
            matches!(
                e,
                MeshError::NonFinite {
                    at: Line(4),
                    vertex: 1
                }
            )
        },
        "vertex 1",
    );
    expect(
        "off_bad_header.off",
        |e| matches!(e, MeshError::Syntax { at: Line(1), .. }),
        "expected an OFF header",
    );
    expect(
        "off_no_faces.off",
        |e| matches!(e, MeshError::NoTriangles { .. }),
        "no faces",
    );
}

#[test]
fn ply_errors() {
    expect(
        "ply_truncated_binary.ply",
        |e| matches!(e, MeshError::Truncated { at: Byte(_), .. }),
        "header claims 1 `face` elements but the data ends in element 0",
    );
    expect(
        "ply_giant_count.ply",
        |e| {
            matches!(
                e,
                MeshError::ClaimTooLarge {
                    at: Line(3),
                    claimed: 2147483648,
                    bytes_left: 100,
                    ..
                }
            )
        },
        "header claims 2147483648 vertices but the file holds at most 100 bytes",
    );
    expect(
        "ply_no_end_header.ply",
        |e| matches!(e, MeshError::Truncated { .. }),
        "no `end_header`",
    );
    expect(
        "ply_bad_format.ply",
        |e| matches!(e, MeshError::Syntax { at: Line(2), .. }),
        "unknown PLY format `binary_middle_endian`",
    );
    expect(
        "ply_unknown_type.ply",
        |e| matches!(e, MeshError::Syntax { at: Line(4), .. }),
        "unknown PLY type `float128`",
    );
    expect(
        "ply_missing_z.ply",
        |e| matches!(e, MeshError::Syntax { .. }),
        "no `z` property",
    );
    expect(
        "ply_index_out_of_range_ascii.ply",
        |e| {
            matches!(
                e,
                MeshError::IndexOutOfRange {
                    at: Line(13),
                    index: 7,
                    vertex_count: 3
                }
            )
        },
        "line 13: face index 7 out of range",
    );
    expect(
        "ply_negative_index_binary.ply",
        |e| {
            matches!(
                e,
                MeshError::NegativeIndex {
                    at: Byte(_),
                    index: -1,
                    ..
                }
            )
        },
        "byte offset",
    );
    expect(
        "ply_nan_binary_be.ply",
        |e| {
            matches!(
                e,
                MeshError::NonFinite {
                    at: Byte(_),
                    vertex: 1
                }
            )
        },
        "vertex 1 has a NaN",
    );
    expect(
        "ply_trailing_data.ply",
        |e| matches!(e, MeshError::CountMismatch { at: Line(14), .. }),
        "after all the elements the header declares",
    );
    expect(
        "ply_no_faces.ply",
        |e| matches!(e, MeshError::NoTriangles { .. }),
        "no faces",
    );
}

#[test]
fn stl_errors() {
    expect(
        "stl_truncated_binary.stl",
        |e| {
            matches!(
                e,
                MeshError::ClaimTooLarge {
                    claimed: 2,
                    bytes_left: 50,
                    ..
                }
            )
        },
        "header claims 2 triangles but the file holds at most 50 bytes",
    );
    expect(
        "stl_short_header.stl",
        |e| matches!(e, MeshError::Truncated { .. }),
        "needs an 84-byte header, the file has 40 bytes",
    );
    expect(
        "stl_trailing_bytes.stl",
        |e| matches!(e, MeshError::CountMismatch { at: Byte(134), .. }),
        "53 bytes follow the header",
    );
    expect(
        "stl_giant_count.stl",
        |e| {
            matches!(
                e,
                MeshError::ClaimTooLarge {
                    claimed: 4294967295,
                    ..
                }
            )
        },
        "header claims 4294967295 triangles",
    );
    expect(
        "stl_ascii_unclosed.stl",
        |e| matches!(e, MeshError::Truncated { at: Line(3), .. }),
        "has no `endloop`",
    );
    expect(
        "stl_ascii_nan.stl",
        |e| matches!(e, MeshError::NonFinite { at: Line(5), .. }),
        "NaN",
    );
    expect(
        "stl_ascii_bad_keyword.stl",
        |e| matches!(e, MeshError::Syntax { at: Line(4), .. }),
        "unexpected `vertx`",
    );
}

#[test]
fn gzip_and_generic_errors() {
    expect(
        "gz_corrupt.obj.gz",
        |e| matches!(e, MeshError::Gzip { .. }),
        "corrupt gzip data",
    );
    expect(
        "gz_truncated.obj.gz",
        |e| matches!(e, MeshError::Gzip { .. }),
        "corrupt gzip data",
    );
    expect(
        "empty.obj",
        |e| matches!(e, MeshError::Empty),
        "file is empty",
    );
    expect(
        "whitespace_only.off",
        |e| matches!(e, MeshError::Empty),
        "file is empty",
    );
    expect(
        "garbage.bin",
        |e| matches!(e, MeshError::UnknownFormat { .. }),
        "unrecognised mesh format",
    );
}

#[test]
fn every_corpus_file_is_covered_and_tiny() {
    let covered = include_str!("broken_corpus.rs");
    for entry in std::fs::read_dir(BROKEN).expect("corpus dir") {
        let p = entry.expect("entry").path();
        let name = p
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        if name.ends_with(".py") {
            continue;
        }
        assert!(
            covered.contains(&format!("\"{name}\"")),
            "{name} has no assertion"
        );
        let len = std::fs::metadata(&p).expect("metadata").len();
        assert!(
            len < 4096,
            "{name} is {len} bytes; corpus files must be tiny"
        );
    }
}

#[test]
fn missing_file_is_an_io_error() {
    let e = cactus_mesh::load_path(std::path::Path::new("/nonexistent/x.obj")).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }));
    assert!(e.to_string().starts_with("cannot read file"));
}

#[test]
fn face_corner_limit_is_named() {
    // One polygon with MAX_FACE_CORNERS + 1 corners (about 7 MB of text, built here).
    let n = cactus_mesh::limits::MAX_FACE_CORNERS as usize + 1;
    let mut s = String::from("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n");
    s.push_str(&n.to_string());
    for i in 0..n {
        s.push_str(if i % 3 == 0 {
            " 0"
        } else if i % 3 == 1 {
            " 1"
        } else {
            " 2"
        });
    }
    s.push('\n');
    let e = cactus_mesh::load_bytes("big.off", s.as_bytes()).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::LimitExceeded {
                limit: 1_000_000,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("exceeds the limit of 1000000"),
        "{e}"
    );
}
