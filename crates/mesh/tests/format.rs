//! Format names, extensions and detection from content (extension only a hint).

use cactus_mesh::{Format, detect, load_bytes};

#[test]
fn names_and_extensions() {
    for f in Format::ALL {
        assert_eq!(Format::from_extension(f.name()), Some(f));
        assert_eq!(Format::from_extension(&f.name().to_uppercase()), Some(f));
    }
    assert_eq!(
        Format::from_file_name("a/b/Model.PLY.gz"),
        Some(Format::Ply)
    );
    assert_eq!(Format::from_file_name("noext"), None);
    assert_eq!(Format::from_extension("xyz"), None);
}

#[test]
fn content_decides_when_the_extension_lies() {
    let off = b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    let l = load_bytes("lying.obj", off).expect("loads");
    assert_eq!(l.format, Format::Off);
    assert!(l.report.warnings[0].contains("file name says OBJ but the content is OFF"));
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    assert_eq!(load_bytes("noext", obj).expect("loads").format, Format::Obj);
    assert_eq!(detect(b"ply\nformat ascii 1.0\n"), Some(Format::Ply));
    assert_eq!(detect(b"# c\nCOFF\n"), Some(Format::Off));
    assert_eq!(detect(b"solid x\n"), Some(Format::Stl));
    assert_eq!(detect(b"hello world"), None);
}

#[test]
fn gzip_of_each_format_is_detected() {
    use std::io::Write;
    let src = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    enc.write_all(src).expect("compress");
    let gz = enc.finish().expect("finish");
    let l = load_bytes("t.obj.gz", &gz).expect("loads");
    assert!(l.gzipped);
    assert_eq!(l.format, Format::Obj);
    let l = load_bytes("no-extension", &gz).expect("loads");
    assert_eq!(l.format, Format::Obj);
}
