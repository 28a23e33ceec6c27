//! Triangle mesh data, mesh files in and out, validation and repair, and demo models.
//!
//! Contract used by the solver, the CLI and the editor (keep it stable):
//! - [`TriMesh`]: `positions` (n × 3, f64, model units) and `triangles` (m × 3 vertex
//!   indices into `positions`, counter-clockwise = outward).
//! - [`load_bytes`]`(name, bytes) -> Result<Loaded, MeshError>` and [`load_path`]:
//!   detect the format from content (extension as a hint), parse, validate and repair.
//!   Repairs never renumber vertices; unreferenced vertices stay (see
//!   [`referenced_mask`]). Gzip input is parsed as it decompresses, files as they are
//!   read, and every [`Limits`] setting is checked while reading; [`load_bytes_with`]
//!   and [`load_path_with`] take explicit limits.
//! - [`write`]`(format, positions, triangles) -> Result<Vec<u8>, MeshError>` for OBJ,
//!   OFF and PLY (binary little-endian).
//! - [`demo`]: Cactus's own demo models, each with a default selection.
//!
//! Runs on wasm32 too: no threads, no file mapping; everything works from bytes.

#![warn(missing_docs)]

pub mod demo;
mod error;
mod flips;
mod format;
mod gz;
mod input;
pub mod limits;
mod load;
mod parse;
mod progress;
mod report;
mod trimesh;
mod validate;
mod working_set;
mod write;

pub use error::{Location, MeshError};
pub use flips::flipped_triangles;
pub use format::{Format, detect};
pub use gz::gunzip;
pub use limits::Limits;
pub use load::{Loaded, load_bytes, load_bytes_as, load_bytes_with, load_path, load_path_with};
pub use progress::load_bytes_with_progress;
pub use report::{Repairs, Report};
pub use trimesh::TriMesh;
pub use validate::{ZERO_AREA_REL, is_degenerate, referenced_mask, validate_and_repair};
pub use working_set::{BYTES_PER_TRIANGLE, BYTES_PER_VERTEX, working_set_bytes};
pub use write::write;
