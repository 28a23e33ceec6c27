//! OFF reader: `OFF`, `COFF`, `NOFF`, `CNOFF`, `STOFF` headers, `#` comments, counts on
//! the header line or the next, polygon faces (fan-triangulated), per-vertex and
//! per-face extra values (colours, normals, texture coordinates) ignored, and loose
//! whitespace (a record may wrap over several lines).

use super::Parsed;
use super::lines::Lines;
use super::text::{TokenStream, show};
use super::{check_claim, check_index};
use crate::error::{Location, MeshError};
use crate::format::is_off_keyword;
use crate::input::Input;
use crate::limits::Limits;

/// Parses OFF text.
pub(crate) fn parse(input: Input, limits: &Limits) -> Result<Parsed, MeshError> {
    let mut ts = TokenStream::new(Lines::new(input, limits.max_line_bytes)?);
    let first = ts
        .next_token()?
        .ok_or_else(|| MeshError::truncated(Location::File, "no OFF header"))?;
    let first = ts.get(first);
    if !is_off_keyword(first) {
        return Err(MeshError::syntax(
            ts.at(),
            format!(
                "expected an OFF header (OFF, COFF, NOFF, ...), found `{}`",
                show(first)
            ),
        ));
    }
    let mut count = |what: &str| -> Result<i64, MeshError> {
        let v = ts.i64(&format!("the {what} count"), |at| {
            MeshError::truncated(at, format!("missing {what} count in the header"))
        })?;
        if v < 0 {
            return Err(MeshError::syntax(
                ts.at(),
                format!("negative {what} count {v}"),
            ));
        }
        Ok(v)
    };
    let nv = count("vertex")? as u64;
    let nf = count("face")? as u64;
    let _ne = count("edge")?;
    ts.skip_line();
    let counts_at = ts.at();
    // Each vertex needs at least 3 numbers and 3 separators ("0 0 0\n" = 6 bytes);
    // each face at least "3 0 0 0\n" (8 bytes).
    let vertex_limit = (limits.max_vertices, "max_vertices");
    let face_limit = (limits.max_triangles, "max_triangles");
    check_claim(counts_at, "vertices", nv, vertex_limit, 6, ts.bytes_left())?;
    check_claim(counts_at, "faces", nf, face_limit, 8, ts.bytes_left())?;
    let mut out = Parsed::new(limits);
    out.reserve(counts_at, nv, nf)?;
    for i in 0..nv {
        let mut p = [0.0f64; 3];
        for (k, c) in p.iter_mut().enumerate() {
            *c = ts.f64("a vertex coordinate", |at| {
                MeshError::truncated(
                    at,
                    format!(
                        "header claims {nv} vertices but the data ends in vertex {i} (coordinate {k})"
                    ),
                )
            })?;
        }
        out.push_vertex(p, ts.at())?;
        ts.skip_line();
    }
    let mut corners: Vec<u32> = Vec::new();
    for f in 0..nf {
        let k = ts.i64("a face corner count", |at| {
            MeshError::truncated(
                at,
                format!("header claims {nf} faces but the data ends after {f}"),
            )
        })?;
        let at = ts.at();
        if k < 0 {
            return Err(MeshError::syntax(
                at,
                format!("negative face corner count {k}"),
            ));
        }
        if k as u64 > limits.max_face_corners {
            return Err(out.too_many_corners(at, k as u64));
        }
        corners.clear();
        for _ in 0..k {
            let idx = ts.i64("a face vertex index", |at| {
                MeshError::truncated(at, format!("face {f} ends before its {k} indices"))
            })?;
            corners.push(check_index(idx, nv, ts.at())?);
        }
        out.push_polygon(&corners, at)?;
        ts.skip_line();
    }
    if let Some(tok) = ts.next_token()? {
        return Err(MeshError::CountMismatch {
            at: ts.at(),
            msg: format!(
                "data `{}` after the {nv} vertices and {nf} faces the header declares",
                show(ts.get(tok))
            ),
        });
    }
    Ok(out)
}
