//! STL reader (ASCII and binary). STL stores every triangle's corners separately;
//! corners with bit-identical coordinates are welded into one vertex (`-0.0` counts as
//! `0.0`), in order of first appearance.

use std::collections::HashMap;

use super::Parsed;
use super::text::{Lines, parse_f64, show, strip_comment, tokens};
use crate::error::{Location, MeshError};
use crate::limits::MAX_TRIANGLES;

/// Welds corners by exact coordinates.
struct Welder {
    map: HashMap<[u64; 3], u32>,
    corners: u64,
}

impl Welder {
    fn new() -> Self {
        Self {
            map: HashMap::new(),
            corners: 0,
        }
    }

    /// The vertex index for `p`, adding it to `out` when new.
    fn vertex(&mut self, p: [f64; 3], at: Location, out: &mut Parsed) -> Result<u32, MeshError> {
        self.corners += 1;
        // `+ 0.0` turns -0.0 into 0.0, so the two weld.
        let key = [
            (p[0] + 0.0).to_bits(),
            (p[1] + 0.0).to_bits(),
            (p[2] + 0.0).to_bits(),
        ];
        if let Some(&i) = self.map.get(&key) {
            return Ok(i);
        }
        let i = out.positions.len() as u32;
        out.push_vertex(p, at)?;
        self.map.insert(key, i);
        Ok(i)
    }

    fn finish(self, out: &mut Parsed) {
        out.vertices_welded = self.corners - out.positions.len() as u64;
    }
}

/// Whether `bytes` is a binary STL by its size (84 + 50 × count).
fn binary_size_matches(bytes: &[u8]) -> bool {
    bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        84 + 50 * n == bytes.len() as u64
    }
}

/// Parses STL bytes, ASCII or binary.
pub(crate) fn parse(bytes: &[u8]) -> Result<Parsed, MeshError> {
    let head = &bytes[..bytes.len().min(512)];
    let is_ascii = !binary_size_matches(bytes)
        && bytes.len() >= 5
        && bytes[..5].eq_ignore_ascii_case(b"solid")
        && !head.contains(&0);
    if is_ascii {
        parse_ascii(bytes)
    } else {
        parse_binary(bytes)
    }
}

fn parse_binary(bytes: &[u8]) -> Result<Parsed, MeshError> {
    if bytes.len() < 84 {
        return Err(MeshError::truncated(
            Location::Byte(bytes.len()),
            format!(
                "a binary STL needs an 84-byte header, the file has {} bytes",
                bytes.len()
            ),
        ));
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
    let bytes_left = bytes.len() as u64 - 84;
    super::check_claim(
        Location::Byte(80),
        "triangles",
        n,
        MAX_TRIANGLES,
        50,
        bytes_left,
    )?;
    if bytes_left != 50 * n {
        return Err(MeshError::CountMismatch {
            at: Location::Byte(84 + 50 * n as usize),
            msg: format!(
                "header claims {n} triangles (50 bytes each) but {} bytes follow the header",
                bytes_left
            ),
        });
    }
    let mut out = Parsed::default();
    out.triangles.reserve(n as usize);
    let mut welder = Welder::new();
    for (t, rec) in bytes[84..].as_chunks::<50>().0.iter().enumerate() {
        let mut tri = [0u32; 3];
        for (k, idx) in tri.iter_mut().enumerate() {
            let mut p = [0.0f64; 3];
            for (c, v) in p.iter_mut().enumerate() {
                let o = 12 + k * 12 + c * 4;
                *v = f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]) as f64;
            }
            *idx = welder.vertex(p, Location::Byte(84 + t * 50 + 12 + k * 12), &mut out)?;
        }
        out.triangles.push(tri);
    }
    welder.finish(&mut out);
    Ok(out)
}

fn parse_ascii(bytes: &[u8]) -> Result<Parsed, MeshError> {
    let mut out = Parsed::default();
    let mut welder = Welder::new();
    let mut lines = Lines::new(bytes);
    let mut loop_corners: Vec<u32> = Vec::new();
    let mut in_loop = false;
    let mut loop_line = 0;
    let mut ended = false;
    while let Some(next) = lines.next_line() {
        let (n, line) = next?;
        let at = Location::Line(n);
        let mut toks = tokens(strip_comment(line));
        let Some(word) = toks.next() else { continue };
        match word.to_ascii_lowercase().as_slice() {
            b"solid" => ended = false,
            b"facet" | b"endfacet" => {}
            b"outer" => {
                if in_loop {
                    return Err(MeshError::syntax(at, "`outer loop` inside another loop"));
                }
                in_loop = true;
                loop_line = n;
                loop_corners.clear();
            }
            b"vertex" => {
                if !in_loop {
                    return Err(MeshError::syntax(at, "`vertex` outside `outer loop`"));
                }
                let mut p = [0.0f64; 3];
                for (k, c) in p.iter_mut().enumerate() {
                    let tok = toks.next().ok_or_else(|| {
                        MeshError::syntax(at, format!("vertex needs 3 coordinates, found {k}"))
                    })?;
                    *c = parse_f64(tok, at, "a vertex coordinate")?;
                }
                loop_corners.push(welder.vertex(p, at, &mut out)?);
            }
            b"endloop" => {
                if !in_loop {
                    return Err(MeshError::syntax(at, "`endloop` without `outer loop`"));
                }
                in_loop = false;
                out.push_polygon(&loop_corners, Location::Line(loop_line))?;
            }
            b"endsolid" => ended = true,
            other => {
                return Err(MeshError::syntax(
                    at,
                    format!("unexpected `{}` in an ASCII STL", show(other)),
                ));
            }
        }
    }
    if in_loop {
        return Err(MeshError::truncated(
            Location::Line(loop_line),
            "the last `outer loop` has no `endloop`",
        ));
    }
    if !ended {
        out.warnings
            .push("ASCII STL has no `endsolid` line (file may be truncated)".into());
    }
    welder.finish(&mut out);
    Ok(out)
}
