//! `serve`: a small static file server for dist/, bound to 127.0.0.1 only.

use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};

use crate::build_web::BuildOptions;
use crate::dist_dir;

/// Options of `cargo xtask serve`.
pub struct ServeOptions {
    port: u16,
    build: Option<BuildOptions>,
}

impl ServeOptions {
    /// Parses `[--port N] [--no-build] [--dev] [--wasm-opt PATH]`.
    pub fn parse(args: &[String]) -> Result<Self, String> {
        let mut port = 8080u16;
        let mut no_build = false;
        let mut build_args = Vec::new();
        let mut it = args.iter();
        while let Some(a) = it.next() {
            match a.as_str() {
                "--port" => {
                    let v = it.next().ok_or("--port needs a number")?;
                    port = v
                        .parse()
                        .map_err(|_| format!("--port: `{v}` is not a port number"))?;
                }
                "--no-build" => no_build = true,
                "--dev" => build_args.push(a.clone()),
                "--wasm-opt" => {
                    build_args.push(a.clone());
                    build_args.push(it.next().ok_or("--wasm-opt needs a path")?.clone());
                }
                other => return Err(format!("serve: unknown option `{other}`")),
            }
        }
        let build = if no_build {
            None
        } else {
            Some(BuildOptions::parse(&build_args)?)
        };
        Ok(Self { port, build })
    }

    /// Builds (unless `--no-build`) and serves until killed.
    pub fn run(&self) -> Result<(), String> {
        if let Some(build) = &self.build {
            build.run()?;
        }
        let root = dist_dir();
        if !root.join("index.html").is_file() {
            return Err(format!(
                "{} has no index.html; run `cargo xtask build-web` first",
                root.display()
            ));
        }
        let addr = format!("127.0.0.1:{}", self.port);
        let listener =
            TcpListener::bind(&addr).map_err(|e| format!("could not listen on {addr}: {e}"))?;
        println!("Serving {} at http://{addr}/", root.display());
        for stream in listener.incoming() {
            let Ok(stream) = stream else { continue };
            let root = root.clone();
            std::thread::spawn(move || {
                if let Err(err) = handle(stream, &root) {
                    eprintln!("serve: {err}");
                }
            });
        }
        Ok(())
    }
}

/// Answers one HTTP/1.1 request (GET or HEAD), then closes the connection.
fn handle(stream: TcpStream, root: &Path) -> std::io::Result<()> {
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut request_line = String::new();
    reader.read_line(&mut request_line)?;
    // Headers: only Accept-Encoding matters.
    let mut accept_encoding = String::new();
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line)? == 0 || line == "\r\n" || line == "\n" {
            break;
        }
        if let Some((name, value)) = line.split_once(':')
            && name.trim().eq_ignore_ascii_case("accept-encoding")
        {
            accept_encoding = value.trim().to_ascii_lowercase();
        }
    }
    let mut parts = request_line.split_whitespace();
    let method = parts.next().unwrap_or("");
    let target = parts.next().unwrap_or("/");
    let mut out = stream;
    if method != "GET" && method != "HEAD" {
        return respond(
            &mut out,
            405,
            "text/plain",
            b"method not allowed",
            method == "HEAD",
        );
    }
    let Some(path) = resolve(root, target) else {
        return respond(&mut out, 404, "text/plain", b"not found", method == "HEAD");
    };
    let (file, encoding) = encoded_variant(&path, &accept_encoding);
    match std::fs::read(&file) {
        Ok(body) => respond_with(
            &mut out,
            200,
            mime_type(&path),
            encoding,
            &body,
            method == "HEAD",
        ),
        Err(_) => respond(&mut out, 404, "text/plain", b"not found", method == "HEAD"),
    }
}

/// The file to send for `path` and its Content-Encoding: the precompressed `.br` or `.gz`
/// copy (written by `build-web`) when the client accepts that encoding, else the file.
fn encoded_variant(path: &Path, accept_encoding: &str) -> (PathBuf, Option<&'static str>) {
    let accepts = |enc: &str| {
        accept_encoding.split(',').any(|part| {
            let mut it = part.split(';');
            let name = it.next().unwrap_or("").trim();
            // `br;q=0` refuses it.
            let refused = it.any(|p| p.trim().replace(' ', "") == "q=0");
            name == enc && !refused
        })
    };
    for (enc, suffix) in [("br", "br"), ("gzip", "gz")] {
        if accepts(enc) {
            let mut name = path.as_os_str().to_owned();
            name.push(".");
            name.push(suffix);
            let candidate = PathBuf::from(name);
            if candidate.is_file() {
                return (candidate, Some(enc));
            }
        }
    }
    (path.to_path_buf(), None)
}

/// Maps a request target to a file under `root`, refusing `..` and absolute escapes.
fn resolve(root: &Path, target: &str) -> Option<PathBuf> {
    let path = target.split(['?', '#']).next().unwrap_or("/");
    let rel = Path::new(path.trim_start_matches('/'));
    if rel
        .components()
        .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
    {
        return None;
    }
    let mut full = root.join(rel);
    if full.is_dir() {
        full = full.join("index.html");
    }
    full.is_file().then_some(full)
}

/// The Content-Type for a file, by extension.
fn mime_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "wasm" => "application/wasm",
        "css" => "text/css; charset=utf-8",
        "json" => "application/json",
        "png" => "image/png",
        "svg" => "image/svg+xml",
        "ico" => "image/x-icon",
        "obj" | "off" | "txt" => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

fn respond(
    out: &mut TcpStream,
    status: u16,
    content_type: &str,
    body: &[u8],
    head_only: bool,
) -> std::io::Result<()> {
    respond_with(out, status, content_type, None, body, head_only)
}

fn respond_with(
    out: &mut TcpStream,
    status: u16,
    content_type: &str,
    encoding: Option<&str>,
    body: &[u8],
    head_only: bool,
) -> std::io::Result<()> {
    let reason = match status {
        200 => "OK",
        404 => "Not Found",
        _ => "Method Not Allowed",
    };
    let encoding = encoding.map_or(String::new(), |e| format!("Content-Encoding: {e}\r\n"));
    write!(
        out,
        "HTTP/1.1 {status} {reason}\r\nContent-Type: {content_type}\r\n{encoding}\
         Content-Length: {}\r\nVary: Accept-Encoding\r\nCache-Control: no-cache\r\n\
         Connection: close\r\n\r\n",
        body.len()
    )?;
    if !head_only {
        out.write_all(body)?;
    }
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mime_types_include_wasm_and_js() {
        assert_eq!(
            mime_type(Path::new("a/cactus_web_bg.wasm")),
            "application/wasm"
        );
        assert!(mime_type(Path::new("cactus_web.js")).starts_with("text/javascript"));
        assert!(mime_type(Path::new("index.html")).starts_with("text/html"));
    }

    #[test]
    fn precompressed_copies_are_chosen_by_accept_encoding() {
        let root = std::env::temp_dir().join(format!("xtask-encoding-{}", std::process::id()));
        std::fs::create_dir_all(&root).unwrap();
        let wasm = root.join("m.wasm");
        std::fs::write(&wasm, "raw").unwrap();
        std::fs::write(root.join("m.wasm.gz"), "gz").unwrap();
        let br = root.join("m.wasm.br");
        let gz = root.join("m.wasm.gz");
        assert_eq!(encoded_variant(&wasm, ""), (wasm.clone(), None));
        assert_eq!(
            encoded_variant(&wasm, "gzip, deflate, br"),
            (gz.clone(), Some("gzip")),
            "no .br copy yet"
        );
        std::fs::write(&br, "br").unwrap();
        assert_eq!(
            encoded_variant(&wasm, "gzip, deflate, br, zstd"),
            (br.clone(), Some("br"))
        );
        assert_eq!(
            encoded_variant(&wasm, "br;q=0, gzip"),
            (gz.clone(), Some("gzip"))
        );
        assert_eq!(encoded_variant(&wasm, "identity"), (wasm.clone(), None));
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn resolve_refuses_parent_components() {
        let root = std::env::temp_dir().join(format!("xtask-serve-{}", std::process::id()));
        std::fs::create_dir_all(&root).unwrap();
        std::fs::write(root.join("index.html"), "x").unwrap();
        assert_eq!(resolve(&root, "/"), Some(root.join("index.html")));
        assert_eq!(
            resolve(&root, "/index.html?x=1"),
            Some(root.join("index.html"))
        );
        assert_eq!(resolve(&root, "/../etc/passwd"), None);
        assert_eq!(resolve(&root, "/missing.js"), None);
        std::fs::remove_dir_all(&root).unwrap();
    }
}
