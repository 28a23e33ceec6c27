//! Where picked and dropped mesh files are parsed: [`MeshParser`] is the seam, like
//! [`crate::engine::SolveEngine`] for the solver. The default parses on this thread
//! (native, tests); the browser's shell installs one that parses in a Web Worker, so
//! that the page keeps drawing, with a progress bar, while a large file loads.

use cactus_mesh::TriMesh;

/// A parsed mesh, validated and repaired, with the load report's lines.
#[derive(Clone, Debug)]
pub struct ParsedMesh {
    /// The mesh.
    pub mesh: TriMesh,
    /// What the loader reported (format, counts, repairs), one line each.
    pub report_lines: Vec<String>,
}

/// What became of a parse since the last poll.
#[derive(Debug)]
pub enum ParseUpdate {
    /// The fraction of the file read so far (0 to 1).
    Progress(f64),
    /// The parse ended: the mesh, or a message that names the file and the problem.
    Done(Result<ParsedMesh, String>),
}

/// Parses mesh files for the editor, one at a time.
pub trait MeshParser {
    /// Starts parsing `bytes` of the file `name`; a parse still running is abandoned
    /// (its result never arrives).
    fn start(&mut self, name: &str, bytes: Vec<u8>);
    /// The updates of the current parse since the last poll, oldest first.
    fn poll(&mut self) -> Vec<ParseUpdate>;
    /// A short name for the status line ("this thread", "web worker").
    fn name(&self) -> &'static str;
}

/// Parses on the calling thread, at the first poll after `start` (so that the editor
/// draws its loading notice first).
#[derive(Default)]
pub struct InlineParser {
    pending: Option<(String, Vec<u8>)>,
}

impl MeshParser for InlineParser {
    fn start(&mut self, name: &str, bytes: Vec<u8>) {
        self.pending = Some((name.to_string(), bytes));
    }

    fn poll(&mut self) -> Vec<ParseUpdate> {
        let Some((name, bytes)) = self.pending.take() else {
            return Vec::new();
        };
        vec![ParseUpdate::Done(parse(&name, &bytes))]
    }

    fn name(&self) -> &'static str {
        "this thread"
    }
}

/// Loads `bytes` of `name` ([`cactus_mesh::load_bytes`]) into a [`ParsedMesh`], or a
/// message that starts with the file's name.
pub fn parse(name: &str, bytes: &[u8]) -> Result<ParsedMesh, String> {
    let loaded = cactus_mesh::load_bytes(name, bytes).map_err(|e| format!("{name}: {e}"))?;
    Ok(ParsedMesh {
        report_lines: loaded.report.summary_lines(),
        mesh: loaded.mesh,
    })
}
