//! Tests only: the real-mesh corpus of the "corpus suite".
//!
//! The corpus directory is `CACTUS_MESHES` (a relative path is taken from the repository
//! root), by default `../shared/meshes` beside the repository. A clone without it still
//! passes: a corpus test calls [`corpus`], which prints one line saying it was skipped,
//! and returns early; `scripts/test.sh` counts those lines. Every crate's tests use this
//! one helper.
//!
//! ```
//! // In a test of the corpus suite:
//! let Some(dir) = cactus_testdata::corpus() else { return };
//! assert!(dir.is_dir());
//! ```

#![warn(missing_docs)]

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

/// The repository root (this crate is `crates/testdata`).
pub fn repository_root() -> PathBuf {
    normalize(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
}

/// Directory of the real-mesh corpus: `$CACTUS_MESHES` (relative to the repository
/// root), by default `../shared/meshes`. It may not exist: see [`corpus`].
pub fn mesh_dir() -> PathBuf {
    let root = repository_root();
    match std::env::var_os("CACTUS_MESHES") {
        Some(dir) if !dir.is_empty() => normalize(&root.join(dir)),
        _ => normalize(&root.join("../shared/meshes")),
    }
}

/// The corpus directory for a test of the corpus suite, or `None` when it is missing:
/// then the test returns early (it passes). Either way one line goes to stderr, past the
/// test harness's capture: `corpus: running TEST on DIR` or `corpus: skipped TEST: …`
/// (TEST is the thread's name, which the test harness sets to the test's).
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
