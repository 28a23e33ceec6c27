//! Helpers shared by the end-to-end tests of the `cactus` binary.
//!
//! Tests that read the real-mesh corpus (the "corpus suite") get its directory from
//! [`corpus`]: `CACTUS_MESHES` (a relative path is taken from the repository root), by
//! default `../shared/meshes` beside the repository. A clone without it still passes:
//! those tests print one line saying they were skipped, and what they check is also
//! checked on meshes generated in code and written with [`write_mesh`].
#![allow(dead_code)]

use std::io::Write as _;
use std::path::{Component, Path, PathBuf};

/// `path` with `.` and `..` resolved lexically (for readable messages).
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}

/// Directory of the real-mesh corpus: `$CACTUS_MESHES` (relative to the repository
/// root), by default `../shared/meshes`. It may not exist: see [`corpus`].
pub fn mesh_dir() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    match std::env::var_os("CACTUS_MESHES") {
        Some(dir) if !dir.is_empty() => normalize(&root.join(dir)),
        _ => normalize(&root.join("../shared/meshes")),
    }
}

/// The corpus directory for a test of the corpus suite, or `None` when it is missing:
/// then the test returns early (it passes). Either way one line goes to stderr, past the
/// test harness's capture, `corpus: running TEST on DIR` or `corpus: skipped TEST: …`
/// (scripts/test.sh counts them).
pub fn corpus() -> Option<PathBuf> {
    let dir = mesh_dir();
    let thread = std::thread::current();
    let test = thread.name().unwrap_or("a test");
    let found = dir.is_dir();
    let line = if found {
        format!("corpus: running {test} on {}\n", dir.display())
    } else {
        format!(
            "corpus: skipped {test}: {} not found (the real-mesh corpus; set CACTUS_MESHES \
             to its directory to run it)\n",
            dir.display()
        )
    };
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
    found.then_some(dir)
}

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
