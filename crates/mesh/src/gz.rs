//! Gzip decompression as a stream, checking the decompressed size and the expansion
//! ratio as the data arrives.

use std::io::{BufRead, Read};

use crate::error::{Location, MeshError};
use crate::limits::{EXPANSION_GRACE_BYTES, Limits};

/// Decompresses gzip `bytes` (multi-member streams included) into memory, failing
/// as soon as the output passes `max_decompressed_bytes` or `max_expansion_ratio`
/// of [`Limits::from_env`]. The loaders do not use it: they parse the stream as it
/// decompresses and never hold the whole output.
pub fn gunzip(bytes: &[u8]) -> Result<Vec<u8>, MeshError> {
    let mut out = Vec::new();
    GzReader::new(bytes, &Limits::from_env()?)
        .read_to_end(&mut out)
        .map_err(|e| match e.into_inner() {
            Some(inner) => match inner.downcast::<MeshError>() {
                Ok(mesh_error) => *mesh_error,
                Err(other) => MeshError::Gzip {
                    msg: other.to_string(),
                },
            },
            None => MeshError::Gzip {
                msg: "read failed".into(),
            },
        })?;
    Ok(out)
}

/// The uncompressed size a one-member gzip file of `len` bytes records in its last
/// four bytes `tail` (modulo 2³²): a guess, for format detection only.
pub(crate) fn size_hint(len: u64, tail: [u8; 4]) -> Option<u64> {
    (len >= 18).then(|| u32::from_le_bytes(tail) as u64)
}

/// A [`BufRead`] that counts the bytes its reader consumes.
struct Counted<R> {
    inner: R,
    consumed: u64,
}

impl<R: BufRead> Read for Counted<R> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(out)?;
        self.consumed += n as u64;
        Ok(n)
    }
}

impl<R: BufRead> BufRead for Counted<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        self.inner.fill_buf()
    }

    fn consume(&mut self, n: usize) {
        self.consumed += n as u64;
        self.inner.consume(n);
    }
}

/// The decompressed bytes of a gzip stream read from `R`. Its errors carry a
/// [`MeshError`]: [`MeshError::Gzip`] for corrupt data,
/// [`MeshError::LimitExceeded`] past `max_decompressed_bytes` and
/// [`MeshError::DecompressionBomb`] past `max_expansion_ratio`, each raised by the
/// read that crosses the limit.
pub(crate) struct GzReader<R: BufRead> {
    decoder: flate2::bufread::MultiGzDecoder<Counted<R>>,
    produced: u64,
    max_bytes: u64,
    max_ratio: u64,
}

impl<R: BufRead> GzReader<R> {
    /// Decompresses `compressed` under `limits`.
    pub fn new(compressed: R, limits: &Limits) -> Self {
        GzReader {
            decoder: flate2::bufread::MultiGzDecoder::new(Counted {
                inner: compressed,
                consumed: 0,
            }),
            produced: 0,
            max_bytes: limits.max_decompressed_bytes,
            max_ratio: limits.max_expansion_ratio,
        }
    }

    /// The limit error for the output so far, if any.
    fn check(&self) -> Option<MeshError> {
        if self.produced > self.max_bytes {
            return Some(MeshError::LimitExceeded {
                at: Location::File,
                what: "decompressed size in bytes".into(),
                value: self.produced,
                limit: self.max_bytes,
                setting: "max_decompressed_bytes",
            });
        }
        let compressed = self.decoder.get_ref().consumed;
        if self.max_ratio > 0
            && self.produced > EXPANSION_GRACE_BYTES
            && self.produced > compressed.saturating_mul(self.max_ratio)
        {
            return Some(MeshError::DecompressionBomb {
                decompressed: self.produced,
                compressed,
                ratio: self.max_ratio,
            });
        }
        None
    }
}

impl<R: BufRead> Read for GzReader<R> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let n = self
            .decoder
            .read(out)
            .map_err(|e| std::io::Error::other(MeshError::Gzip { msg: e.to_string() }))?;
        self.produced += n as u64;
        match self.check() {
            Some(e) => Err(std::io::Error::other(e)),
            None => Ok(n),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::io::Write;

    use super::*;

    fn gzip(data: &[u8]) -> Vec<u8> {
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(data).unwrap();
        enc.finish().unwrap()
    }

    #[test]
    fn round_trip_and_size_hint() {
        let data = b"v 0 0 0\n".repeat(1000);
        let gz = gzip(&data);
        assert_eq!(gunzip(&gz).unwrap(), data);
        let tail: [u8; 4] = gz[gz.len() - 4..].try_into().unwrap();
        assert_eq!(size_hint(gz.len() as u64, tail), Some(8000));
    }

    #[test]
    fn output_past_the_limit_is_refused_by_the_read_that_crosses_it() {
        let gz = gzip(&vec![b' '; 1 << 20]);
        let limits = Limits {
            max_decompressed_bytes: 1000,
            ..Limits::default()
        };
        let mut r = GzReader::new(&gz[..], &limits);
        let mut buf = vec![0u8; 4096];
        let mut total = 0;
        let err = loop {
            match r.read(&mut buf) {
                Ok(0) => panic!("read to the end"),
                Ok(n) => total += n,
                Err(e) => break e,
            }
        };
        assert!(total <= 1000);
        let inner = err.into_inner().unwrap().downcast::<MeshError>().unwrap();
        assert!(
            matches!(
                *inner,
                MeshError::LimitExceeded {
                    limit: 1000,
                    setting: "max_decompressed_bytes",
                    ..
                }
            ),
            "{inner:?}"
        );
    }

    #[test]
    fn a_bomb_is_refused_after_the_grace() {
        let gz = gzip(&vec![0u8; 2 * EXPANSION_GRACE_BYTES as usize]);
        let mut r = GzReader::new(&gz[..], &Limits::default());
        let mut out = Vec::new();
        let err = r.read_to_end(&mut out).unwrap_err();
        let inner = err.into_inner().unwrap().downcast::<MeshError>().unwrap();
        assert!(
            matches!(*inner, MeshError::DecompressionBomb { ratio: 100, .. }),
            "{inner:?}"
        );
        assert!(out.len() as u64 <= EXPANSION_GRACE_BYTES + (1 << 20));
        // The same data passes with the check off.
        let limits = Limits {
            max_expansion_ratio: 0,
            ..Limits::default()
        };
        let mut out = Vec::new();
        GzReader::new(&gz[..], &limits)
            .read_to_end(&mut out)
            .unwrap();
        assert_eq!(out.len() as u64, 2 * EXPANSION_GRACE_BYTES);
    }
}
