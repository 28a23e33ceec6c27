//! `cactus info FILE`: load a mesh, validate and repair it, and print the report as
//! pretty JSON on stdout: every [`cactus_mesh::Report`] field plus `file`, `format`,
//! `gzipped` and `load_ms` (wall-clock milliseconds for read + parse + validate).
//! A fatal problem is returned as `FILE: message` (exit status non-zero).

use std::path::Path;
use std::time::Instant;

use super::{Args, CliError};

/// Runs `cactus info` with `args` (one positional argument: the mesh file).
pub fn run(args: Args) -> Result<(), CliError> {
    args.check_known(&[])?;
    let [path] = args.positional() else {
        return Err(CliError::new("usage: cactus info FILE"));
    };
    let start = Instant::now();
    let loaded = cactus_mesh::load_path(Path::new(path))
        .map_err(|e| CliError::new(format!("{path}: {e}")))?;
    let load_ms = start.elapsed().as_secs_f64() * 1e3;
    let mut json = serde_json::Map::new();
    json.insert("file".into(), path.clone().into());
    json.insert("format".into(), loaded.format.name().into());
    json.insert("gzipped".into(), loaded.gzipped.into());
    json.insert(
        "load_ms".into(),
        ((load_ms * 1000.0).round() / 1000.0).into(),
    );
    let report = serde_json::to_value(&loaded.report)
        .map_err(|e| CliError::new(format!("{path}: cannot encode the report: {e}")))?;
    if let serde_json::Value::Object(fields) = report {
        json.extend(fields);
    }
    let text = serde_json::to_string_pretty(&serde_json::Value::Object(json))
        .map_err(|e| CliError::new(format!("{path}: cannot encode the report: {e}")))?;
    println!("{text}");
    Ok(())
}
