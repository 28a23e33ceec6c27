//! Gzip decompression with the size limit.

use std::io::Read;

use crate::error::MeshError;
use crate::limits::MAX_DECOMPRESSED_BYTES;

/// Decompresses gzip `bytes` (multi-member streams included), failing past
/// [`MAX_DECOMPRESSED_BYTES`]. Memory grows only as decompressed data arrives.
pub fn gunzip(bytes: &[u8]) -> Result<Vec<u8>, MeshError> {
    let decoder = flate2::read::MultiGzDecoder::new(bytes);
    let mut out = Vec::new();
    decoder
        .take(MAX_DECOMPRESSED_BYTES + 1)
        .read_to_end(&mut out)
        .map_err(|e| MeshError::Gzip { msg: e.to_string() })?;
    if out.len() as u64 > MAX_DECOMPRESSED_BYTES {
        return Err(MeshError::LimitExceeded {
            at: crate::error::Location::File,
            what: "decompressed size in bytes".into(),
            value: out.len() as u64,
            limit: MAX_DECOMPRESSED_BYTES,
        });
    }
    Ok(out)
}
