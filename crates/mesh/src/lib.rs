//! Triangle mesh data, mesh files in and out, validation and repair, and demo models.
//!
//! Contract used by the solver, the CLI and the editor (keep it stable):
//! - [`TriMesh`]: `positions` (n × 3, f64, model units) and `triangles` (m × 3 vertex
//!   indices into `positions`, counter-clockwise = outward).
//! - `load_bytes(name, bytes) -> Result<Loaded, MeshError>` and `load_path(path)`: detect
//!   the format from content (extension as a hint), parse, validate and repair.
//!   Repairs never renumber vertices.
//! - `write(positions, triangles, format) -> Vec<u8>` for OBJ, OFF and PLY.
//! - `demo::all()`: Cactus's own demo models, each with a default selection.

mod trimesh;

pub use trimesh::TriMesh;
