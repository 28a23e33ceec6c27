//! `build-web`: cargo build for wasm32, then wasm-bindgen (as a library) into dist/.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::{dist_dir, workspace_root};

/// Name of the wasm crate's library (crates/web), as cargo writes it.
const WASM_LIB: &str = "cactus_web";
/// The bindgen library version this tool is compiled with (the Cargo.toml pin).
const BINDGEN_LIB_VERSION: &str = "0.2.130";

/// Options of `cargo xtask build-web`.
pub struct BuildOptions {
    /// Build with the dev profile instead of release.
    pub dev: bool,
    /// A working `wasm-opt` to run on the output (optional size pass).
    pub wasm_opt: Option<PathBuf>,
}

impl BuildOptions {
    /// Parses `[--dev] [--wasm-opt PATH]`.
    pub fn parse(args: &[String]) -> Result<Self, String> {
        let mut opts = Self {
            dev: false,
            wasm_opt: None,
        };
        let mut it = args.iter();
        while let Some(a) = it.next() {
            match a.as_str() {
                "--dev" => opts.dev = true,
                "--wasm-opt" => {
                    let p = it.next().ok_or("--wasm-opt needs a path")?;
                    opts.wasm_opt = Some(PathBuf::from(p));
                }
                other => return Err(format!("build-web: unknown option `{other}`")),
            }
        }
        Ok(opts)
    }

    /// Builds the web app into `dist/`.
    pub fn run(&self) -> Result<(), String> {
        let root = workspace_root();
        check_bindgen_version(&root.join("Cargo.lock"))?;

        let started = Instant::now();
        // The `web` profile (root Cargo.toml): LTO for size, the solver at opt-level 3.
        let profile = if self.dev { "debug" } else { "web" };
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(&root).args([
            "build",
            "--package",
            "cactus-web",
            "--lib",
            "--target",
            "wasm32-unknown-unknown",
        ]);
        if !self.dev {
            cmd.args(["--profile", "web"]);
        }
        eprintln!("xtask: compiling crates/web for wasm32-unknown-unknown ({profile})");
        let status = cmd
            .status()
            .map_err(|e| format!("could not run cargo: {e}"))?;
        if !status.success() {
            return Err(format!("cargo build for wasm32 failed ({status})"));
        }

        let target_dir = std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| root.join("target"));
        let wasm_path = target_dir
            .join("wasm32-unknown-unknown")
            .join(profile)
            .join(format!("{WASM_LIB}.wasm"));

        let dist = dist_dir();
        if dist.exists() {
            std::fs::remove_dir_all(&dist)
                .map_err(|e| format!("could not clear {}: {e}", dist.display()))?;
        }
        std::fs::create_dir_all(&dist)
            .map_err(|e| format!("could not create {}: {e}", dist.display()))?;

        eprintln!("xtask: generating bindings with wasm-bindgen-cli-support {BINDGEN_LIB_VERSION}");
        let mut bindgen = wasm_bindgen_cli_support::Bindgen::new();
        bindgen
            .input_path(&wasm_path)
            .out_name(WASM_LIB)
            .typescript(false)
            .omit_default_module_path(false)
            // Function names and the toolchain list only serve debuggers: about 10 % of
            // the module.
            .remove_name_section(!self.dev)
            .remove_producers_section(!self.dev)
            .web(true)
            .map_err(|e| format!("wasm-bindgen: {e}"))?;
        bindgen
            .generate(&dist)
            .map_err(|e| format!("wasm-bindgen on {}: {e:#}", wasm_path.display()))?;

        let out_wasm = dist.join(format!("{WASM_LIB}_bg.wasm"));
        if let Some(wasm_opt) = &self.wasm_opt {
            run_wasm_opt(wasm_opt, &out_wasm)?;
        }

        let size = std::fs::metadata(&out_wasm).map(|m| m.len()).unwrap_or(0);
        write_index(&root.join("index.html"), &dist.join("index.html"), size)?;
        let static_dir = root.join("web").join("static");
        if static_dir.is_dir() {
            copy_dir(&static_dir, &dist)?;
        }
        let compressed = if self.dev {
            None
        } else {
            Some(crate::precompress::dir(&dist)?)
        };

        eprintln!(
            "xtask: wrote {} ({:.1} MB wasm{}) in {:.1} s",
            dist.display(),
            size as f64 / 1e6,
            compressed.map_or(String::new(), |c| format!(
                "; {:.2} MB brotli, {:.2} MB gzip in all",
                c.brotli as f64 / 1e6,
                c.gzip as f64 / 1e6
            )),
            started.elapsed().as_secs_f64()
        );
        Ok(())
    }
}

/// Errors unless Cargo.lock's `wasm-bindgen` is exactly the bindgen library's version:
/// a mismatch makes the generated JS disagree with the module's custom sections.
fn check_bindgen_version(lock_path: &Path) -> Result<(), String> {
    let lock = std::fs::read_to_string(lock_path)
        .map_err(|e| format!("could not read {}: {e}", lock_path.display()))?;
    let locked = locked_version(&lock, "wasm-bindgen")
        .ok_or("Cargo.lock has no wasm-bindgen package; run `cargo generate-lockfile`")?;
    if locked != BINDGEN_LIB_VERSION {
        return Err(format!(
            "Cargo.lock has wasm-bindgen {locked} but xtask uses wasm-bindgen-cli-support \
             {BINDGEN_LIB_VERSION}; pin both to the same version in the root Cargo.toml"
        ));
    }
    Ok(())
}

/// The version of package `name` in a Cargo.lock text.
fn locked_version<'a>(lock: &'a str, name: &str) -> Option<&'a str> {
    let needle = format!("name = \"{name}\"");
    let mut lines = lock.lines();
    while let Some(line) = lines.next() {
        if line.trim() == needle {
            let v = lines.next()?.trim();
            return v
                .strip_prefix("version = \"")
                .and_then(|v| v.strip_suffix('"'));
        }
    }
    None
}

fn run_wasm_opt(wasm_opt: &Path, wasm: &Path) -> Result<(), String> {
    eprintln!("xtask: running {} -Oz", wasm_opt.display());
    let status = Command::new(wasm_opt)
        .arg(wasm)
        .args([
            "-Oz",
            "--enable-bulk-memory",
            "--enable-nontrapping-float-to-int",
        ])
        .arg("--enable-reference-types")
        .arg("-o")
        .arg(wasm)
        .status()
        .map_err(|e| format!("could not run {}: {e}", wasm_opt.display()))?;
    if !status.success() {
        return Err(format!("wasm-opt failed ({status})"));
    }
    Ok(())
}

/// Marker in index.html that the build replaces with the wasm module's size in bytes
/// (the loading bar's total: with Content-Encoding, the response's length is the
/// compressed one).
const WASM_BYTES_MARKER: &str = "data-wasm-bytes=\"0\"";

/// Copies index.html into dist/ with the module's size filled in.
fn write_index(from: &Path, to: &Path, wasm_bytes: u64) -> Result<(), String> {
    let html = std::fs::read_to_string(from)
        .map_err(|e| format!("could not read {}: {e}", from.display()))?;
    if !html.contains(WASM_BYTES_MARKER) {
        return Err(format!("{} lacks {WASM_BYTES_MARKER}", from.display()));
    }
    let html = html.replacen(
        WASM_BYTES_MARKER,
        &format!("data-wasm-bytes=\"{wasm_bytes}\""),
        1,
    );
    std::fs::write(to, html).map_err(|e| format!("could not write {}: {e}", to.display()))
}

fn copy_file(from: &Path, to: &Path) -> Result<(), String> {
    std::fs::copy(from, to)
        .map(|_| ())
        .map_err(|e| format!("could not copy {} to {}: {e}", from.display(), to.display()))
}

fn copy_dir(from: &Path, to: &Path) -> Result<(), String> {
    let entries =
        std::fs::read_dir(from).map_err(|e| format!("could not read {}: {e}", from.display()))?;
    for entry in entries {
        let entry = entry.map_err(|e| format!("{}: {e}", from.display()))?;
        let path = entry.path();
        let dest = to.join(entry.file_name());
        if path.is_dir() {
            std::fs::create_dir_all(&dest).map_err(|e| format!("{}: {e}", dest.display()))?;
            copy_dir(&path, &dest)?;
        } else {
            copy_file(&path, &dest)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::locked_version;

    #[test]
    fn finds_locked_version_of_exact_name() {
        let lock = "[[package]]\nname = \"wasm-bindgen-macro\"\nversion = \"9.9.9\"\n\n\
                    [[package]]\nname = \"wasm-bindgen\"\nversion = \"0.2.130\"\n";
        assert_eq!(locked_version(lock, "wasm-bindgen"), Some("0.2.130"));
        assert_eq!(locked_version(lock, "wasm-bindgen-macro"), Some("9.9.9"));
        assert_eq!(locked_version(lock, "walrus"), None);
    }

    #[test]
    fn workspace_lock_matches_bindgen_library() {
        let lock = crate::workspace_root().join("Cargo.lock");
        super::check_bindgen_version(&lock).expect("Cargo.lock and xtask disagree");
    }
}
