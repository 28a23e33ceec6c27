//! Wavefront OBJ reader.
//!
//! Our own streaming reader rather than `tobj`: tobj renumbers vertices by first use
//! (per object) and drops unreferenced ones, which breaks "repairs never renumber", and
//! it reports no line numbers. Reads `v` (first three numbers; `w` and colours
//! ignored) and `f` (first index of each `v/vt/vn` corner; negative = relative). Points
//! (`p`), lines (`l`), normals, UVs, groups, smoothing groups and materials are
//! tolerated and ignored.

use super::Parsed;
use super::lines::Lines;
use super::text::{parse_f64, parse_i64, show, strip_comment, tokens};
use crate::error::{Location, MeshError};
use crate::input::Input;
use crate::limits::Limits;

/// Parses OBJ text.
pub(crate) fn parse(input: Input, limits: &Limits) -> Result<Parsed, MeshError> {
    let mut out = Parsed::new(limits);
    let mut lines = Lines::new(input, limits.max_line_bytes)?;
    let mut corners: Vec<u32> = Vec::new();
    // Largest 0-based index used by a face and the line of its first use; faces may
    // (rarely) refer to vertices defined further down, so range is checked at the end.
    let mut max_index: Option<(u32, usize)> = None;
    let mut ignored_lines = 0u64;
    let mut pending: Vec<u8> = Vec::new();
    let mut pending_line = 0usize;
    while let Some((line_no, raw)) = lines.next_line()? {
        let joined: Vec<u8>;
        // A trailing backslash continues the line.
        let (line_no, line): (usize, &[u8]) = if let Some(head) = raw.strip_suffix(b"\\") {
            if pending.is_empty() {
                pending_line = line_no;
            }
            pending.extend_from_slice(head);
            pending.push(b' ');
            if pending.len() as u64 > limits.max_line_bytes {
                return Err(MeshError::LimitExceeded {
                    at: Location::Line(pending_line),
                    what: "length in bytes of a line continued with `\\`".into(),
                    value: pending.len() as u64,
                    limit: limits.max_line_bytes,
                    setting: "max_line_bytes",
                });
            }
            continue;
        } else if !pending.is_empty() {
            pending.extend_from_slice(raw);
            joined = std::mem::take(&mut pending);
            (pending_line, &joined)
        } else {
            (line_no, raw)
        };
        let at = Location::Line(line_no);
        let line = strip_comment(line);
        let mut toks = tokens(line);
        match toks.next() {
            Some(b"v") => {
                let mut p = [0.0f64; 3];
                for (k, c) in p.iter_mut().enumerate() {
                    let tok = toks.next().ok_or_else(|| {
                        MeshError::syntax(at, format!("vertex needs 3 coordinates, found {k}"))
                    })?;
                    *c = parse_f64(tok, at, "a vertex coordinate")?;
                }
                out.push_vertex(p, at)?;
            }
            Some(b"f") | Some(b"fo") => {
                corners.clear();
                let n = out.positions.len() as i64;
                for tok in toks {
                    let vtok = tok.split(|&b| b == b'/').next().unwrap_or(tok);
                    let idx = parse_i64(vtok, at, "a face vertex index")?;
                    let abs = if idx > 0 {
                        idx - 1
                    } else if idx < 0 {
                        let abs = n + idx;
                        if abs < 0 {
                            return Err(MeshError::NegativeIndex {
                                at,
                                index: idx,
                                msg: format!(
                                    "relative index points before the first vertex (only {n} vertices so far)"
                                ),
                            });
                        }
                        abs
                    } else {
                        return Err(MeshError::NegativeIndex {
                            at,
                            index: 0,
                            msg: "OBJ indices start at 1".into(),
                        });
                    };
                    if abs as u64 >= limits.max_vertices {
                        return Err(MeshError::IndexOutOfRange {
                            at,
                            index: idx,
                            vertex_count: n as u64,
                        });
                    }
                    let abs = abs as u32;
                    if max_index.is_none_or(|(m, _)| abs > m) {
                        max_index = Some((abs, line_no));
                    }
                    corners.push(abs);
                }
                out.push_polygon(&corners, at)?;
            }
            Some(
                b"vt" | b"vn" | b"vp" | b"o" | b"g" | b"s" | b"usemtl" | b"mtllib" | b"l" | b"p",
            )
            | None => {}
            Some(other) => {
                if other.iter().any(|b| !b.is_ascii_graphic()) {
                    return Err(MeshError::syntax(
                        at,
                        format!("unexpected bytes `{}`: not OBJ text", show(other)),
                    ));
                }
                ignored_lines += 1;
            }
        }
    }
    if let Some((m, line)) = max_index
        && m as usize >= out.positions.len()
    {
        return Err(MeshError::IndexOutOfRange {
            at: Location::Line(line),
            index: m as i64 + 1,
            vertex_count: out.positions.len() as u64,
        });
    }
    if ignored_lines > 0 {
        out.warnings.push(format!(
            "{ignored_lines} lines with unknown OBJ keywords were ignored"
        ));
    }
    Ok(out)
}
