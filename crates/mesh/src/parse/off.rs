//! OFF reader: `OFF`, `COFF`, `NOFF`, `CNOFF`, `STOFF` headers, `#` comments, counts on
//! the header line or the next, polygon faces (fan-triangulated), per-vertex and
//! per-face extra values (colours, normals, texture coordinates) ignored, and loose
//! whitespace (a record may wrap over several lines).

use super::Parsed;
use super::text::{TokenStream, parse_f64, parse_i64, show};
use super::{check_claim, check_index};
use crate::error::{Location, MeshError};
use crate::format::is_off_keyword;
use crate::limits::{MAX_TRIANGLES, MAX_VERTICES};

/// Parses OFF text.
pub(crate) fn parse(bytes: &[u8]) -> Result<Parsed, MeshError> {
    let mut ts = TokenStream::new(bytes);
    let first = ts
        .next_token()?
        .ok_or_else(|| MeshError::truncated(Location::File, "no OFF header"))?;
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
        let tok = ts.next_token()?.ok_or_else(|| {
            MeshError::truncated(ts.at(), format!("missing {what} count in the header"))
        })?;
        let v = parse_i64(tok, ts.at(), &format!("the {what} count"))?;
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
    check_claim(counts_at, "vertices", nv, MAX_VERTICES, 6, ts.bytes_left())?;
    check_claim(counts_at, "faces", nf, MAX_TRIANGLES, 8, ts.bytes_left())?;
    let mut out = Parsed {
        positions: Vec::with_capacity(nv as usize),
        triangles: Vec::with_capacity(nf as usize),
        ..Parsed::default()
    };
    for i in 0..nv {
        let mut p = [0.0f64; 3];
        for (k, c) in p.iter_mut().enumerate() {
            let tok = ts.next_token()?.ok_or_else(|| {
                MeshError::truncated(
                    ts.at(),
                    format!(
                        "header claims {nv} vertices but the data ends in vertex {i} (coordinate {k})"
                    ),
                )
            })?;
            *c = parse_f64(tok, ts.at(), "a vertex coordinate")?;
        }
        out.push_vertex(p, ts.at())?;
        ts.skip_line();
    }
    let mut corners: Vec<u32> = Vec::new();
    for f in 0..nf {
        let tok = ts.next_token()?.ok_or_else(|| {
            MeshError::truncated(
                ts.at(),
                format!("header claims {nf} faces but the data ends after {f}"),
            )
        })?;
        let at = ts.at();
        let k = parse_i64(tok, at, "a face corner count")?;
        if k < 0 {
            return Err(MeshError::syntax(
                at,
                format!("negative face corner count {k}"),
            ));
        }
        corners.clear();
        for _ in 0..k {
            let tok = ts.next_token()?.ok_or_else(|| {
                MeshError::truncated(ts.at(), format!("face {f} ends before its {k} indices"))
            })?;
            let idx = parse_i64(tok, ts.at(), "a face vertex index")?;
            corners.push(check_index(idx, nv, ts.at())?);
            if corners.len() as u64 > crate::limits::MAX_FACE_CORNERS {
                return Err(MeshError::LimitExceeded {
                    at,
                    what: "face corner count".into(),
                    value: k as u64,
                    limit: crate::limits::MAX_FACE_CORNERS,
                });
            }
        }
        out.push_polygon(&corners, at)?;
        ts.skip_line();
    }
    if let Some(tok) = ts.next_token()? {
        return Err(MeshError::CountMismatch {
            at: ts.at(),
            msg: format!(
                "data `{}` after the {nv} vertices and {nf} faces the header declares",
                show(tok)
            ),
        });
    }
    Ok(out)
}
