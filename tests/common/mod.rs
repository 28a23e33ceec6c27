//! Helpers shared by the end-to-end tests of the `cactus` binary.
//!
//! Tests that read the real-mesh corpus (the "corpus suite") get its directory from
//! [`corpus`]: `CACTUS_MESHES` (a relative path is taken from the repository root), by
//! default `../shared/meshes` beside the repository. A clone without it still passes:
//! those tests print one line saying they were skipped, and what they check is also
//! checked on meshes generated in code and written with [`write_mesh`].
#![allow(dead_code)]

use std::path::{Path, PathBuf};

#[allow(unused_imports)] // not every test binary reads the corpus
pub use cactus_testdata::corpus;

/// A fresh scratch directory for one test of `suite`.
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cactus-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Writes `mesh` as `path` (format from the extension: obj, off or ply).
pub fn write_mesh(path: &Path, mesh: &cactus_mesh::TriMesh) {
    let format = match path.extension().and_then(|e| e.to_str()) {
        Some("obj") => cactus_mesh::Format::Obj,
        Some("off") => cactus_mesh::Format::Off,
        Some("ply") => cactus_mesh::Format::Ply,
        other => panic!("no writer for {other:?}"),
    };
    let bytes = cactus_mesh::write(format, &mesh.positions, &mesh.triangles).expect("write");
    std::fs::write(path, bytes).expect("write mesh file");
}

/// The demo model `name` of `cactus_mesh::demo` (generated in code).
pub fn demo(name: &str) -> cactus_mesh::demo::Demo {
    cactus_mesh::demo::build(name).unwrap_or_else(|| panic!("no demo {name}"))
}

/// `s` of a path, which the tests keep in UTF-8.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}
