//! Loading a mesh from bytes or a path: decompress, detect, parse, validate, repair.

use std::path::Path;

use crate::error::MeshError;
use crate::format::{self, Format};
use crate::parse;
use crate::report::Report;
use crate::trimesh::TriMesh;
use crate::validate::validate_and_repair;

/// A successfully loaded (and repaired) mesh with its report.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The mesh: positions in file order (never renumbered), triangles after repair.
    pub mesh: TriMesh,
    /// Counts, repairs and warnings.
    pub report: Report,
    /// The format the content was parsed as.
    pub format: Format,
    /// Whether the input was gzip-compressed.
    pub gzipped: bool,
}

/// Loads a mesh from the bytes of a file called `name`.
///
/// `name` is only a hint (its extension, looking through `.gz`); the content decides
/// the format (see [`format::detect`]). Gzip input is recognised by its magic number.
pub fn load_bytes(name: &str, bytes: &[u8]) -> Result<Loaded, MeshError> {
    let gzipped = format::is_gzip(bytes);
    let owned;
    let data: &[u8] = if gzipped {
        owned = crate::gz::gunzip(bytes)?;
        &owned
    } else {
        bytes
    };
    if data.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(MeshError::Empty);
    }
    let hinted = Format::from_file_name(name);
    let format = match format::detect(data).or(hinted) {
        Some(f) => f,
        None => {
            let head = &data[..data.len().min(16)];
            let shown: String = head
                .iter()
                .map(|&b| {
                    if b.is_ascii_graphic() || b == b' ' {
                        (b as char).to_string()
                    } else {
                        format!("\\x{b:02x}")
                    }
                })
                .collect();
            return Err(MeshError::UnknownFormat {
                detail: format!("file starts with \"{shown}\""),
            });
        }
    };
    let mut loaded = load_bytes_as(format, data)?;
    loaded.gzipped = gzipped;
    if let Some(h) = hinted
        && h != format
    {
        loaded.report.warnings.insert(
            0,
            format!(
                "the file name says {} but the content is {}; read as {}",
                h.name().to_uppercase(),
                format.name().to_uppercase(),
                format.name().to_uppercase()
            ),
        );
    }
    Ok(loaded)
}

/// Parses uncompressed `bytes` as `format` (no detection), then validates and
/// repairs like [`load_bytes`]. For "open as" and for fuzzing one parser.
pub fn load_bytes_as(format: Format, bytes: &[u8]) -> Result<Loaded, MeshError> {
    let data = bytes;
    if data.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(MeshError::Empty);
    }
    let parsed = match format {
        Format::Obj => parse::obj::parse(data)?,
        Format::Off => parse::off::parse(data)?,
        Format::Ply => parse::ply::parse(data)?,
        Format::Stl => parse::stl::parse(data)?,
    };
    let mut mesh = TriMesh {
        positions: parsed.positions,
        triangles: parsed.triangles,
    };
    if mesh.triangles.is_empty() && parsed.short_faces_dropped == 0 {
        return Err(MeshError::NoTriangles {
            detail: format!(
                "the {} file has {} vertices and no faces",
                format.name().to_uppercase(),
                mesh.positions.len()
            ),
        });
    }
    let mut report = validate_and_repair(&mut mesh)?;
    report.polygons_triangulated = parsed.polygons_triangulated as usize;
    report.vertices_welded = parsed.vertices_welded as usize;
    report.repairs.short_faces_dropped = parsed.short_faces_dropped as usize;
    let mut warnings = parsed.warnings;
    warnings.append(&mut report.warnings);
    report.warnings = warnings;
    Ok(Loaded {
        mesh,
        report,
        format,
        gzipped: false,
    })
}

/// Reads and loads the file at `path` (see [`load_bytes`]).
pub fn load_path(path: &Path) -> Result<Loaded, MeshError> {
    let bytes = std::fs::read(path).map_err(|e| MeshError::Io { msg: e.to_string() })?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    load_bytes(&name, &bytes)
}
