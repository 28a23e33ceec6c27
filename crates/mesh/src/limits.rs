//! Hard size limits of the loader, so a hostile or broken file fails with a message
//! naming the limit instead of exhausting memory.

/// Most vertices a mesh may have (50 million).
pub const MAX_VERTICES: u64 = 50_000_000;

/// Most triangles a mesh may have after polygons are triangulated (100 million).
pub const MAX_TRIANGLES: u64 = 100_000_000;

/// Most bytes a gzip stream may decompress to (4 GiB).
pub const MAX_DECOMPRESSED_BYTES: u64 = 4 * 1024 * 1024 * 1024;

/// Most corners a single polygon face may have (1 million).
pub const MAX_FACE_CORNERS: u64 = 1_000_000;

/// Largest coordinate magnitude accepted (model units). Beyond it, squared lengths in
/// the solver would overflow `f64`.
pub const MAX_ABS_COORDINATE: f64 = 1e30;
