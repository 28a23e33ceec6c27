//! The real-mesh corpus for the mesh tests that read it (the "corpus suite"):
//! `CACTUS_MESHES` (a relative path is taken from the repository root), by default
//! `../shared/meshes` beside the repository. A clone without it still passes: those tests
//! print one line saying they were skipped (scripts/test.sh counts the lines), and what
//! they check of the parsers and writers is also checked on meshes generated in code.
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

/// The corpus directory, or `None` when it is missing (the test then returns early and
/// passes). Either way one line goes to stderr: `corpus: running TEST on DIR` or
/// `corpus: skipped TEST: …`.
pub fn corpus() -> Option<PathBuf> {
    let root = normalize(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."));
    let dir = match std::env::var_os("CACTUS_MESHES") {
        Some(dir) if !dir.is_empty() => normalize(&root.join(dir)),
        _ => normalize(&root.join("../shared/meshes")),
    };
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
