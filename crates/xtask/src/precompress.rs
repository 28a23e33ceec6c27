//! Precompression of dist/: a `.br` (brotli, quality 11) and a `.gz` (gzip, level 9)
//! beside every text and wasm file, so `cargo xtask serve` (or any static host that
//! knows the convention) can send them with a `Content-Encoding` and no work per request.
//! The originals stay, for hosts and clients without compression.

use std::io::Write;
use std::path::Path;

/// Extensions that are worth compressing (images are compressed already).
const COMPRESSIBLE: &[&str] = &["wasm", "js", "mjs", "html", "css", "json", "svg"];

/// Bytes written in all, per encoding.
#[derive(Clone, Copy, Debug, Default)]
pub struct Compressed {
    /// Sum of the `.br` files.
    pub brotli: u64,
    /// Sum of the `.gz` files.
    pub gzip: u64,
}

/// Writes `FILE.br` and `FILE.gz` beside every compressible file under `dir`
/// (recursively).
pub fn dir(dir: &Path) -> Result<Compressed, String> {
    let mut total = Compressed::default();
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("could not read {}: {e}", dir.display()))?;
    for entry in entries {
        let path = entry.map_err(|e| format!("{}: {e}", dir.display()))?.path();
        if path.is_dir() {
            let sub = self::dir(&path)?;
            total.brotli += sub.brotli;
            total.gzip += sub.gzip;
            continue;
        }
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !COMPRESSIBLE.contains(&ext) {
            continue;
        }
        let data =
            std::fs::read(&path).map_err(|e| format!("could not read {}: {e}", path.display()))?;
        let br = brotli(&data);
        let gz = gzip(&data).map_err(|e| format!("gzip of {}: {e}", path.display()))?;
        for (bytes, suffix) in [(&br, "br"), (&gz, "gz")] {
            let out = path.with_extension(format!("{ext}.{suffix}"));
            std::fs::write(&out, bytes)
                .map_err(|e| format!("could not write {}: {e}", out.display()))?;
        }
        total.brotli += br.len() as u64;
        total.gzip += gz.len() as u64;
    }
    Ok(total)
}

/// Brotli at the best quality and a 16 MiB window (the module is larger than the default
/// 4 MiB one).
pub fn brotli(data: &[u8]) -> Vec<u8> {
    let params = brotli::enc::BrotliEncoderParams {
        quality: 11,
        lgwin: 24,
        ..Default::default()
    };
    let mut out = Vec::new();
    // Writing to a Vec cannot fail.
    let _ = brotli::BrotliCompress(&mut &data[..], &mut out, &params);
    out
}

/// Gzip at level 9.
pub fn gzip(data: &[u8]) -> std::io::Result<Vec<u8>> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    enc.write_all(data)?;
    enc.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    fn sample() -> Vec<u8> {
        (0..200_000u32)
            .flat_map(|i| (i % 251).to_le_bytes())
            .collect()
    }

    #[test]
    fn both_encodings_decode_to_the_original_and_are_smaller() {
        let data = sample();
        let br = brotli(&data);
        let mut back = Vec::new();
        brotli::BrotliDecompress(&mut &br[..], &mut back).expect("brotli decodes");
        assert_eq!(back, data);
        let gz = gzip(&data).expect("gzip");
        let mut back = Vec::new();
        flate2::read::GzDecoder::new(&gz[..])
            .read_to_end(&mut back)
            .expect("gzip decodes");
        assert_eq!(back, data);
        assert!(br.len() < data.len() / 10 && gz.len() < data.len() / 4);
    }

    #[test]
    fn a_directory_gets_br_and_gz_beside_text_and_wasm_files_only() {
        let root = std::env::temp_dir().join(format!("xtask-precompress-{}", std::process::id()));
        std::fs::create_dir_all(root.join("sub")).expect("temp dir");
        std::fs::write(root.join("a.wasm"), sample()).expect("write");
        std::fs::write(
            root.join("sub").join("b.js"),
            b"export const x = 1;\n".repeat(50),
        )
        .expect("write");
        std::fs::write(root.join("c.png"), [0u8; 100]).expect("write");
        let total = dir(&root).expect("precompress");
        for f in ["a.wasm.br", "a.wasm.gz", "sub/b.js.br", "sub/b.js.gz"] {
            assert!(root.join(f).is_file(), "{f}");
        }
        assert!(!root.join("c.png.br").exists());
        assert!(total.brotli > 0 && total.gzip > total.brotli);
        std::fs::remove_dir_all(&root).expect("cleanup");
    }
}
