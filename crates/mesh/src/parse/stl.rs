//! STL reader (ASCII and binary). STL stores every triangle's corners separately;
//! corners with bit-identical coordinates are welded into one vertex (`-0.0` counts as
//! `0.0`), in order of first appearance.

use std::collections::HashMap;

use super::Parsed;
use super::lines::Lines;
use super::text::{parse_f64, show, strip_comment, tokens};
use crate::error::{Location, MeshError};
use crate::input::{CHUNK, Input};
use crate::limits::Limits;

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

/// Whether a file of `len` bytes starting with `head` is a binary STL by its size
/// (84 + 50 × the count in bytes 80..84).
pub(crate) fn binary_size_matches(head: &[u8], len: Option<u64>) -> bool {
    match (head.get(80..84), len) {
        (Some(count), Some(len)) => {
            let n = u32::from_le_bytes([count[0], count[1], count[2], count[3]]) as u64;
            84 + 50 * n == len
        }
        _ => false,
    }
}

/// Parses STL data, ASCII or binary.
pub(crate) fn parse(mut input: Input, limits: &Limits) -> Result<Parsed, MeshError> {
    input.fill(512)?;
    let head = input.window();
    let head = &head[..head.len().min(512)];
    let is_ascii = !binary_size_matches(head, input.len_hint())
        && head.len() >= 5
        && head[..5].eq_ignore_ascii_case(b"solid")
        && !head.contains(&0);
    if is_ascii {
        parse_ascii(input, limits)
    } else {
        parse_binary(input, limits)
    }
}

fn parse_binary(mut input: Input, limits: &Limits) -> Result<Parsed, MeshError> {
    input.fill(84)?;
    if input.window().len() < 84 {
        let len = input.window().len();
        return Err(MeshError::truncated(
            Location::Byte(len),
            format!("a binary STL needs an 84-byte header, the file has {len} bytes"),
        ));
    }
    let h = input.take(84);
    let n = u32::from_le_bytes([h[80], h[81], h[82], h[83]]) as u64;
    let bytes_left = input.bytes_left();
    super::check_claim(
        Location::Byte(80),
        "triangles",
        n,
        (limits.max_triangles, "max_triangles"),
        50,
        bytes_left,
    )?;
    let mismatch = |follow: u64| MeshError::CountMismatch {
        at: Location::Byte(84 + 50 * n as usize),
        msg: format!(
            "header claims {n} triangles (50 bytes each) but {follow} bytes follow the header"
        ),
    };
    if let Some(left) = bytes_left
        && left != 50 * n
    {
        return Err(mismatch(left));
    }
    let mut out = Parsed::new(limits);
    // A closed mesh has half as many vertices as triangles.
    out.reserve(Location::Byte(80), n / 2, n)?;
    let mut welder = Welder::new();
    let mut t = 0u64;
    while t < n {
        if input.window().len() < 50 {
            input.fill(CHUNK)?;
        }
        let w = input.window();
        let whole = ((w.len() / 50) as u64).min(n - t) as usize;
        if whole == 0 {
            return Err(mismatch(50 * t + w.len() as u64));
        }
        for (i, rec) in w[..50 * whole].as_chunks::<50>().0.iter().enumerate() {
            let rec_at = 84 + (t as usize + i) * 50;
            let mut tri = [0u32; 3];
            for (k, idx) in tri.iter_mut().enumerate() {
                let mut p = [0.0f64; 3];
                for (c, v) in p.iter_mut().enumerate() {
                    let o = 12 + k * 12 + c * 4;
                    *v = f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]) as f64;
                }
                *idx = welder.vertex(p, Location::Byte(rec_at + 12 + k * 12), &mut out)?;
            }
            out.push_polygon(&tri, Location::Byte(rec_at))?;
        }
        input.consume(50 * whole);
        t += whole as u64;
    }
    let (extra, _) = input.drain()?;
    if extra > 0 {
        return Err(mismatch(50 * n + extra));
    }
    welder.finish(&mut out);
    Ok(out)
}

fn parse_ascii(input: Input, limits: &Limits) -> Result<Parsed, MeshError> {
    let mut out = Parsed::new(limits);
    let mut welder = Welder::new();
    let mut lines = Lines::new(input, limits.max_line_bytes)?;
    let mut loop_corners: Vec<u32> = Vec::new();
    let mut in_loop = false;
    let mut loop_line = 0;
    let mut ended = false;
    while let Some((n, line)) = lines.next_line()? {
        let at = Location::Line(n);
        let mut toks = tokens(strip_comment(line));
        let Some(word) = toks.next() else { continue };
        match keyword(word) {
            Some(Keyword::Solid) => ended = false,
            Some(Keyword::Facet | Keyword::EndFacet) => {}
            Some(Keyword::Outer) => {
                if in_loop {
                    return Err(MeshError::syntax(at, "`outer loop` inside another loop"));
                }
                in_loop = true;
                loop_line = n;
                loop_corners.clear();
            }
            Some(Keyword::Vertex) => {
                if !in_loop {
                    return Err(MeshError::syntax(at, "`vertex` outside `outer loop`"));
                }
                if loop_corners.len() as u64 >= limits.max_face_corners {
                    return Err(out.too_many_corners(
                        Location::Line(loop_line),
                        loop_corners.len() as u64 + 1,
                    ));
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
            Some(Keyword::EndLoop) => {
                if !in_loop {
                    return Err(MeshError::syntax(at, "`endloop` without `outer loop`"));
                }
                in_loop = false;
                out.push_polygon(&loop_corners, Location::Line(loop_line))?;
            }
            Some(Keyword::EndSolid) => ended = true,
            None => {
                return Err(MeshError::syntax(
                    at,
                    format!("unexpected `{}` in an ASCII STL", show(word)),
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

/// The first word of an ASCII STL line.
#[derive(Clone, Copy)]
enum Keyword {
    Solid,
    Facet,
    Outer,
    Vertex,
    EndLoop,
    EndFacet,
    EndSolid,
}

/// The keyword `word` is, in any case.
fn keyword(word: &[u8]) -> Option<Keyword> {
    const ALL: [(&[u8], Keyword); 7] = [
        (b"vertex", Keyword::Vertex),
        (b"facet", Keyword::Facet),
        (b"outer", Keyword::Outer),
        (b"endloop", Keyword::EndLoop),
        (b"endfacet", Keyword::EndFacet),
        (b"solid", Keyword::Solid),
        (b"endsolid", Keyword::EndSolid),
    ];
    ALL.iter()
        .find(|(name, _)| word.eq_ignore_ascii_case(name))
        .map(|&(_, k)| k)
}
