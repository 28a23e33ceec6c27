//! The real-mesh corpus for the mesh tests that read it (the "corpus suite"):
//! `CACTUS_MESHES` (a relative path is taken from the repository root), by default
//! `../shared/meshes` beside the repository. A clone without it still passes: those tests
//! print one line saying they were skipped (scripts/test.sh counts the lines), and what
//! they check of the parsers and writers is also checked on meshes generated in code.
#![allow(dead_code)]

#[allow(unused_imports)] // not every test binary reads the corpus
pub use cactus_testdata::corpus;
