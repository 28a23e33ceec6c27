//! `cactus`: the native editor window (no arguments) and the headless CLI.
//!
//! ```text
//! cactus                                   open the editor window
//! cactus deform --mesh IN --scene SCENE.json --out OUT [--report REPORT.json]
//! cactus bench  --mesh IN [options]        time the solver (see `cactus bench --help`)
//! cactus info   FILE                       print the mesh validation report as JSON
//! ```

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None => run_gui(),
        Some("-h" | "--help" | "help") => {
            println!("{}", cli::USAGE);
            ExitCode::SUCCESS
        }
        Some(cmd) => cli::run(cmd, &args[1..]),
    }
}

#[cfg(feature = "gui")]
fn run_gui() -> ExitCode {
    match cactus_editor::run_native() {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("cactus: could not open the editor window: {err}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(not(feature = "gui"))]
fn run_gui() -> ExitCode {
    eprintln!(
        "cactus: built without the `gui` feature; use a subcommand:\n{}",
        cli::USAGE
    );
    ExitCode::FAILURE
}
