//! Writing OBJ, OFF and PLY, in the given vertex and triangle order.

use std::fmt::Write as _;

use crate::error::MeshError;
use crate::format::Format;

/// Serialises a mesh as `format`.
///
/// `positions` (n × 3) and `triangles` (m × 3, indices `< n`) are written in the given
/// order, so a deformed mesh lines up with its original file. Coordinates are written
/// so they read back bit-exactly: OBJ and OFF as shortest round-trip decimal text, PLY
/// as `binary_little_endian` with `double x, y, z` and `list uchar int vertex_indices`.
/// STL is not written (it cannot keep vertex identity).
///
/// Errors: [`MeshError::InvalidInput`] for STL, an out-of-range index or a non-finite
/// coordinate.
pub fn write(
    format: Format,
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
) -> Result<Vec<u8>, MeshError> {
    let n = positions.len();
    if let Some(v) = positions
        .iter()
        .position(|p| !p.iter().all(|c| c.is_finite()))
    {
        return Err(MeshError::InvalidInput {
            msg: format!("vertex {v} has a NaN or infinite coordinate"),
        });
    }
    if let Some(t) = triangles
        .iter()
        .position(|t| t.iter().any(|&i| i as usize >= n))
    {
        return Err(MeshError::InvalidInput {
            msg: format!("triangle {t} refers to a vertex >= {n}"),
        });
    }
    if n > i32::MAX as usize {
        return Err(MeshError::InvalidInput {
            msg: format!("{n} vertices do not fit PLY/OBJ int indices"),
        });
    }
    Ok(match format {
        Format::Obj => write_obj(positions, triangles).into_bytes(),
        Format::Off => write_off(positions, triangles).into_bytes(),
        Format::Ply => write_ply(positions, triangles),
        Format::Stl => {
            return Err(MeshError::InvalidInput {
                msg: "STL output is not supported (it cannot keep vertex identity); use OBJ, OFF or PLY".into(),
            });
        }
    })
}

fn write_obj(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> String {
    let mut s = String::with_capacity(positions.len() * 40 + triangles.len() * 24);
    s.push_str("# written by cactus-mesh\n");
    for p in positions {
        let _ = writeln!(s, "v {} {} {}", p[0], p[1], p[2]);
    }
    for t in triangles {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

fn write_off(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> String {
    let mut s = String::with_capacity(positions.len() * 40 + triangles.len() * 24);
    let _ = writeln!(s, "OFF\n{} {} 0", positions.len(), triangles.len());
    for p in positions {
        let _ = writeln!(s, "{} {} {}", p[0], p[1], p[2]);
    }
    for t in triangles {
        let _ = writeln!(s, "3 {} {} {}", t[0], t[1], t[2]);
    }
    s
}

fn write_ply(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<u8> {
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment written by cactus-mesh\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        positions.len(),
        triangles.len()
    );
    let mut out = Vec::with_capacity(header.len() + positions.len() * 24 + triangles.len() * 13);
    out.extend_from_slice(header.as_bytes());
    for p in positions {
        for c in p {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in triangles {
        out.push(3);
        for &i in t {
            out.extend_from_slice(&(i as i32).to_le_bytes());
        }
    }
    out
}
