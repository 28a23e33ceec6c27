//! Headless subcommands of the `cactus` binary.
//!
//! Every subcommand returns `Result<(), CliError>`; the error is printed once here as a
//! single line `cactus <cmd>: <message>` and the process exits non-zero.

mod args;
mod bench;
mod deform;
mod info;

use std::process::ExitCode;

pub use args::{Args, CliError};

/// Usage text printed by `cactus --help`.
pub const USAGE: &str = "\
usage:
  cactus                                   open the editor window
  cactus deform --mesh IN --scene SCENE.json --out OUT [--report REPORT.json]
  cactus bench  --mesh IN [--iterations N] [--energy spokes|spokes-and-rims] [--json OUT.json]
  cactus info   FILE                       print the mesh validation report as JSON";

/// Runs subcommand `cmd` with the remaining arguments `rest`.
pub fn run(cmd: &str, rest: &[String]) -> ExitCode {
    let result = match cmd {
        "deform" => deform::run(Args::new(rest)),
        "bench" => bench::run(Args::new(rest)),
        "info" => info::run(Args::new(rest)),
        other => Err(CliError::new(format!("unknown command `{other}`\n{USAGE}"))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("cactus {cmd}: {err}");
            ExitCode::FAILURE
        }
    }
}
