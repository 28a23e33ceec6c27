//! Cactus build tool.
//!
//! ```text
//! cargo xtask build-web [--dev] [--wasm-opt PATH]   build the web app into dist/
//! cargo xtask serve [--port 8080] [--no-build]        build, then serve dist/ on 127.0.0.1
//! ```
//!
//! The wasm module is compiled with cargo for `wasm32-unknown-unknown`, and the JS bindings
//! are generated in-process with the `wasm-bindgen-cli-support` library, which must be the
//! exact version of the `wasm-bindgen` crate in Cargo.lock (checked). Nothing is downloaded.

mod build_web;
mod precompress;
mod serve;

use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "\
usage:
  cargo xtask build-web [--dev] [--wasm-opt PATH]
      Compile crates/web for wasm32-unknown-unknown (the `web` profile: LTO, the solver at
      opt-level 3; or the dev profile with --dev), generate the bindings with
      wasm-bindgen-cli-support and write a self-contained static dist/, with .br and .gz
      copies of its text and wasm files beside them (not with --dev).
      --wasm-opt PATH runs a working wasm-opt (e.g. binaryen@132 from npm) for size;
      Debian's binaryen 108 breaks the output, so it is never picked up implicitly.
  cargo xtask serve [--port N] [--no-build] [--dev]
      Build (unless --no-build), then serve dist/ on http://127.0.0.1:N (default 8080),
      sending the .br or .gz copy of a file with its Content-Encoding when the browser
      accepts it.";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("build-web") => build_web::BuildOptions::parse(&args[1..]).and_then(|o| o.run()),
        Some("serve") => serve::ServeOptions::parse(&args[1..]).and_then(|o| o.run()),
        Some("-h" | "--help") | None => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Some(other) => Err(format!("unknown command `{other}`\n{USAGE}")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("xtask: {err}");
            ExitCode::FAILURE
        }
    }
}

/// The workspace root (two levels above this crate's manifest).
fn workspace_root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest
        .parent()
        .and_then(|p| p.parent())
        .map(PathBuf::from)
        .unwrap_or(manifest)
}

/// The directory served and written by `build-web`.
fn dist_dir() -> PathBuf {
    workspace_root().join("dist")
}
