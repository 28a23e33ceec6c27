//! Loading with a progress report, for a loader that runs off the UI thread (the
//! browser's parser worker) and tells the page how far it is: the fraction of the
//! file's bytes read so far (of the compressed bytes for a gzip file).

use std::io::{BufRead, Read};

use crate::error::MeshError;
use crate::format;
use crate::input::Input;
use crate::limits::Limits;
use crate::load::{Loaded, check_file_size, load_gzip, load_input};

/// Bytes read between two progress reports.
const REPORT_EVERY: usize = 1 << 20;

/// [`crate::load_bytes_with`], calling `progress` with the fraction of `bytes` read so
/// far: rising, from 0 to 1, about once per MiB. Validation and repair follow the last
/// report. The same result as [`crate::load_bytes_with`].
pub fn load_bytes_with_progress(
    name: &str,
    bytes: &[u8],
    limits: &Limits,
    progress: &mut dyn FnMut(f64),
) -> Result<Loaded, MeshError> {
    limits.check()?;
    progress(0.0);
    let reader = Reporting {
        bytes,
        pos: 0,
        next_report: REPORT_EVERY,
        progress,
    };
    if format::is_gzip(bytes) {
        load_gzip(name, bytes, reader, limits)
    } else {
        check_file_size(bytes.len() as u64, limits)?;
        let input = Input::from_reader(reader, Some(bytes.len() as u64), None);
        load_input(name, input, false, limits)
    }
}

/// A reader of `bytes` that reports the fraction read.
struct Reporting<'a, 'p> {
    bytes: &'a [u8],
    pos: usize,
    /// Position of the next report.
    next_report: usize,
    progress: &'p mut dyn FnMut(f64),
}

impl Reporting<'_, '_> {
    fn advance(&mut self, n: usize) {
        self.pos = (self.pos + n).min(self.bytes.len());
        if self.pos >= self.next_report || (n > 0 && self.pos == self.bytes.len()) {
            (self.progress)(self.pos as f64 / self.bytes.len().max(1) as f64);
            self.next_report = self.pos + REPORT_EVERY;
        }
    }
}

impl Read for Reporting<'_, '_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let rest = &self.bytes[self.pos..];
        let n = rest.len().min(buf.len());
        buf[..n].copy_from_slice(&rest[..n]);
        self.advance(n);
        Ok(n)
    }
}

impl BufRead for Reporting<'_, '_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        Ok(&self.bytes[self.pos..])
    }

    fn consume(&mut self, amount: usize) {
        self.advance(amount);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obj(n: usize) -> Vec<u8> {
        let mut s = String::new();
        for i in 0..n {
            s.push_str(&format!("v {i} {} 0\nv {i} {} 1\n", i % 7, i % 5));
        }
        for i in 0..n.saturating_sub(1) {
            let (a, b) = (2 * i + 1, 2 * i + 2);
            s.push_str(&format!("f {a} {} {b}\nf {b} {} {}\n", a + 2, a + 2, b + 2));
        }
        s.into_bytes()
    }

    /// The same mesh and report as the plain loader, plain and gzipped, with reports
    /// that rise to 1.
    #[test]
    fn progress_rises_to_one_and_the_result_is_the_plain_loaders() {
        let bytes = obj(150_000);
        assert!(bytes.len() > 3 * REPORT_EVERY);
        let limits = Limits::default();
        let gz = {
            use std::io::Write;
            let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
            e.write_all(&bytes).expect("gzip");
            e.finish().expect("gzip")
        };
        for (name, data) in [("strip.obj", &bytes), ("strip.obj.gz", &gz)] {
            let mut seen = Vec::new();
            let with = load_bytes_with_progress(name, data, &limits, &mut |f| seen.push(f))
                .expect("loads");
            let plain = crate::load_bytes_with(name, data, &limits).expect("loads");
            assert_eq!(with.mesh.positions, plain.mesh.positions, "{name}");
            assert_eq!(with.mesh.triangles, plain.mesh.triangles, "{name}");
            assert_eq!(
                with.report.summary_lines(),
                plain.report.summary_lines(),
                "{name}"
            );
            assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{name}: {seen:?}");
            assert_eq!(seen.first(), Some(&0.0), "{name}");
            assert_eq!(seen.last(), Some(&1.0), "{name}");
            if name.ends_with(".obj") {
                assert!(seen.len() >= 4, "{name}: {seen:?}");
            }
        }
    }

    /// A bad file fails as it does with the plain loader.
    #[test]
    fn errors_are_the_plain_loaders() {
        let limits = Limits::default();
        let bad = b"v 0 0 0\nv 1 0 0\nf 1 2 9\n";
        let with = load_bytes_with_progress("bad.obj", bad, &limits, &mut |_| {}).unwrap_err();
        let plain = crate::load_bytes_with("bad.obj", bad, &limits).unwrap_err();
        assert_eq!(with.to_string(), plain.to_string());
    }
}
