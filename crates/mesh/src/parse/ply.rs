//! PLY reader: ASCII, binary little-endian and binary big-endian; any scalar type for
//! any property; faces from a `vertex_indices` or `vertex_index` list; `tristrips`
//! (with `-1` restarts); unknown elements and properties skipped.

use super::Parsed;
use super::text::{Lines, TokenStream, parse_f64, parse_i64, show, tokens};
use super::{check_claim, check_index};
use crate::error::{Location, MeshError};
use crate::limits::{MAX_TRIANGLES, MAX_VERTICES};

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &[u8]) -> Option<Scalar> {
        Some(match name {
            b"char" | b"int8" => Scalar::I8,
            b"uchar" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"ushort" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"uint" | b"uint32" => Scalar::U32,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Size in bytes in the binary encodings.
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }
}

/// A property: a scalar or a list (count type, item type).
#[derive(Clone, Debug)]
enum Kind {
    Scalar(Scalar),
    List(Scalar, Scalar),
}

#[derive(Clone, Debug)]
struct Property {
    name: Vec<u8>,
    kind: Kind,
}

#[derive(Clone, Debug)]
struct Element {
    name: Vec<u8>,
    count: u64,
    props: Vec<Property>,
    /// Header line of the `element` statement.
    line: usize,
}

impl Element {
    /// Least bytes one record occupies in a binary encoding.
    fn min_binary_size(&self) -> u64 {
        self.props
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => s.size() as u64,
                Kind::List(c, _) => c.size() as u64,
            })
            .sum()
    }

    /// Fixed record size when there are no lists.
    fn fixed_size(&self) -> Option<usize> {
        self.props
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => Some(s.size()),
                Kind::List(..) => None,
            })
            .sum()
    }

    fn prop(&self, name: &[u8]) -> Option<usize> {
        self.props.iter().position(|p| p.name == name)
    }

    /// Index of the face index list property, if this element is a face/strip element.
    fn index_list(&self) -> Result<Option<usize>, MeshError> {
        let Some(i) = self
            .prop(b"vertex_indices")
            .or_else(|| self.prop(b"vertex_index"))
        else {
            return Ok(None);
        };
        match self.props[i].kind {
            Kind::List(_, item) if !item.is_float() => Ok(Some(i)),
            Kind::List(..) => Err(MeshError::syntax(
                Location::Line(self.line),
                "the face index list must have an integer item type",
            )),
            Kind::Scalar(_) => Err(MeshError::syntax(
                Location::Line(self.line),
                "the face `vertex_indices` property must be a list",
            )),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

/// The parsed header: encoding, elements, and the byte offset where the data starts.
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    data_start: usize,
    data_line: usize,
}

fn parse_header(bytes: &[u8]) -> Result<Header, MeshError> {
    let mut lines = Lines::new(bytes);
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut magic_seen = false;
    loop {
        let Some(next) = lines.next_line() else {
            return Err(MeshError::truncated(
                Location::File,
                "the PLY header has no `end_header` line",
            ));
        };
        let (n, line) = next?;
        let at = Location::Line(n);
        let mut toks = tokens(line);
        let Some(word) = toks.next() else { continue };
        if !magic_seen {
            if word != b"ply" {
                return Err(MeshError::syntax(at, "a PLY file must start with `ply`"));
            }
            magic_seen = true;
            continue;
        }
        match word {
            b"format" => {
                encoding = Some(match toks.next() {
                    Some(b"ascii") => Encoding::Ascii,
                    Some(b"binary_little_endian") => Encoding::LittleEndian,
                    Some(b"binary_big_endian") => Encoding::BigEndian,
                    other => {
                        return Err(MeshError::syntax(
                            at,
                            format!("unknown PLY format `{}`", show(other.unwrap_or(b""))),
                        ));
                    }
                });
            }
            b"comment" | b"obj_info" => {}
            b"element" => {
                let name = toks
                    .next()
                    .ok_or_else(|| MeshError::syntax(at, "`element` needs a name and a count"))?;
                let count_tok = toks
                    .next()
                    .ok_or_else(|| MeshError::syntax(at, "`element` needs a name and a count"))?;
                let count = parse_i64(count_tok, at, "an element count")?;
                if elements.iter().any(|e| e.name == name) {
                    return Err(MeshError::syntax(
                        at,
                        format!("element `{}` is declared twice", show(name)),
                    ));
                }
                if count < 0 {
                    return Err(MeshError::syntax(
                        at,
                        format!("negative element count {count}"),
                    ));
                }
                elements.push(Element {
                    name: name.to_vec(),
                    count: count as u64,
                    props: Vec::new(),
                    line: n,
                });
            }
            b"property" => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| MeshError::syntax(at, "`property` before any `element`"))?;
                let t = toks
                    .next()
                    .ok_or_else(|| MeshError::syntax(at, "`property` needs a type and a name"))?;
                let bad_type =
                    |t: &[u8]| MeshError::syntax(at, format!("unknown PLY type `{}`", show(t)));
                let kind = if t == b"list" {
                    let c = toks
                        .next()
                        .ok_or_else(|| MeshError::syntax(at, "list property needs two types"))?;
                    let i = toks
                        .next()
                        .ok_or_else(|| MeshError::syntax(at, "list property needs two types"))?;
                    let c = Scalar::parse(c).ok_or_else(|| bad_type(c))?;
                    let i = Scalar::parse(i).ok_or_else(|| bad_type(i))?;
                    if c.is_float() {
                        return Err(MeshError::syntax(
                            at,
                            "a list count type must be an integer",
                        ));
                    }
                    Kind::List(c, i)
                } else {
                    Kind::Scalar(Scalar::parse(t).ok_or_else(|| bad_type(t))?)
                };
                let name = toks
                    .next()
                    .ok_or_else(|| MeshError::syntax(at, "`property` needs a name"))?;
                el.props.push(Property {
                    name: name.to_vec(),
                    kind,
                });
            }
            b"end_header" => {
                let encoding = encoding
                    .ok_or_else(|| MeshError::syntax(at, "the PLY header has no `format` line"))?;
                return Ok(Header {
                    encoding,
                    elements,
                    data_start: bytes.len() - lines.remaining(),
                    data_line: n + 1,
                });
            }
            other => {
                return Err(MeshError::syntax(
                    at,
                    format!("unknown PLY header keyword `{}`", show(other)),
                ));
            }
        }
    }
}

/// What an element is used for.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    /// Vertex positions, with property indices of x, y, z.
    Vertex([usize; 3]),
    /// Polygons from the list at this property index.
    Faces(usize),
    /// Triangle strips from the list at this property index.
    Strips(usize),
    Skip,
}

/// Parses PLY bytes.
pub(crate) fn parse(bytes: &[u8]) -> Result<Parsed, MeshError> {
    let header = parse_header(bytes)?;
    let vertex_el = header
        .elements
        .iter()
        .find(|e| e.name == b"vertex")
        .ok_or_else(|| {
            MeshError::syntax(Location::File, "the PLY header has no `vertex` element")
        })?;
    let nv = vertex_el.count;
    let mut roles = Vec::with_capacity(header.elements.len());
    for el in &header.elements {
        let role = match el.name.as_slice() {
            b"vertex" => {
                let find = |n: &[u8]| {
                    el.prop(n).ok_or_else(|| {
                        MeshError::syntax(
                            Location::Line(el.line),
                            format!("the vertex element has no `{}` property", show(n)),
                        )
                    })
                };
                let xyz = [find(b"x")?, find(b"y")?, find(b"z")?];
                for &i in &xyz {
                    if let Kind::List(..) = el.props[i].kind {
                        return Err(MeshError::syntax(
                            Location::Line(el.line),
                            "vertex coordinates must be scalars, not lists",
                        ));
                    }
                }
                Role::Vertex(xyz)
            }
            b"face" => match el.index_list()? {
                Some(i) => Role::Faces(i),
                None => {
                    return Err(MeshError::syntax(
                        Location::Line(el.line),
                        "the face element has no `vertex_indices` list",
                    ));
                }
            },
            b"tristrips" => match el.index_list()? {
                Some(i) => Role::Strips(i),
                None => Role::Skip,
            },
            _ => Role::Skip,
        };
        roles.push(role);
    }
    let bytes_left = (bytes.len() - header.data_start) as u64;
    // Cumulative claim check: every record occupies at least its fixed part (binary)
    // or one byte per property (ASCII: a digit or a separator).
    let mut min_total = 0u64;
    for (el, role) in header.elements.iter().zip(&roles) {
        let limit = match role {
            Role::Vertex(_) => MAX_VERTICES,
            Role::Faces(_) | Role::Strips(_) => MAX_TRIANGLES,
            Role::Skip => u64::MAX,
        };
        let min_each = match header.encoding {
            Encoding::Ascii => el.props.len() as u64,
            _ => el.min_binary_size(),
        };
        let name = String::from_utf8_lossy(&el.name);
        let what = match role {
            Role::Vertex(_) => "vertices".to_string(),
            Role::Faces(_) => "faces".to_string(),
            _ => format!("`{name}` elements"),
        };
        check_claim(
            Location::Line(el.line),
            &what,
            el.count,
            limit,
            min_each,
            bytes_left.saturating_sub(min_total),
        )?;
        min_total = min_total.saturating_add(el.count.saturating_mul(min_each));
    }
    let mut out = Parsed::default();
    out.positions.reserve(nv as usize);
    let data = &bytes[header.data_start..];
    match header.encoding {
        Encoding::Ascii => read_ascii(&header, &roles, data, nv, &mut out)?,
        enc => read_binary(
            &header,
            &roles,
            data,
            nv,
            enc == Encoding::BigEndian,
            &mut out,
        )?,
    }
    Ok(out)
}

/// Triangulates a strip with `-1` restarts into `out` (repeated-index triangles, used
/// by strips as swaps, are skipped).
fn push_strip(strip: &[i64], nv: u64, at: Location, out: &mut Parsed) -> Result<(), MeshError> {
    for run in strip.split(|&i| i == -1) {
        let mut idx = Vec::with_capacity(run.len());
        for &i in run {
            idx.push(check_index(i, nv, at)?);
        }
        for (k, w) in idx.windows(3).enumerate() {
            let t = if k % 2 == 0 {
                [w[0], w[1], w[2]]
            } else {
                [w[1], w[0], w[2]]
            };
            if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                out.push_polygon(&t, at)?;
            }
        }
    }
    Ok(())
}

fn read_ascii(
    header: &Header,
    roles: &[Role],
    data: &[u8],
    nv: u64,
    out: &mut Parsed,
) -> Result<(), MeshError> {
    let mut ts = TokenStream::new(data);
    let line_of = |ts: &TokenStream| match ts.at() {
        Location::Line(n) => Location::Line(n + header.data_line - 1),
        other => other,
    };
    let mut list: Vec<i64> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    for (el, role) in header.elements.iter().zip(roles) {
        let elname = String::from_utf8_lossy(&el.name).into_owned();
        if el.props.is_empty() {
            // Records without properties occupy no tokens.
            continue;
        }
        for r in 0..el.count {
            let mut xyz = [0.0f64; 3];
            for (pi, prop) in el.props.iter().enumerate() {
                let need = |ts: &TokenStream| {
                    MeshError::truncated(
                        line_of(ts),
                        format!(
                            "header claims {} `{elname}` elements but the data ends in element {r}",
                            el.count
                        ),
                    )
                };
                match prop.kind {
                    Kind::Scalar(_) => {
                        let tok = ts.next_token()?.ok_or_else(|| need(&ts))?;
                        if let Role::Vertex(ix) = role
                            && let Some(k) = ix.iter().position(|&i| i == pi)
                        {
                            xyz[k] = parse_f64(tok, line_of(&ts), "a vertex coordinate")?;
                        }
                    }
                    Kind::List(..) => {
                        let tok = ts.next_token()?.ok_or_else(|| need(&ts))?;
                        let n = parse_i64(tok, line_of(&ts), "a list length")?;
                        if n < 0 {
                            return Err(MeshError::syntax(
                                line_of(&ts),
                                format!("negative list length {n}"),
                            ));
                        }
                        let used = matches!(role, Role::Faces(i) | Role::Strips(i) if *i == pi);
                        list.clear();
                        for _ in 0..n {
                            let tok = ts.next_token()?.ok_or_else(|| need(&ts))?;
                            if used {
                                list.push(parse_i64(tok, line_of(&ts), "a face vertex index")?);
                            }
                        }
                        let at = line_of(&ts);
                        match role {
                            Role::Faces(i) if *i == pi => {
                                corners.clear();
                                for &v in &list {
                                    corners.push(check_index(v, nv, at)?);
                                }
                                out.push_polygon(&corners, at)?;
                            }
                            Role::Strips(i) if *i == pi => push_strip(&list, nv, at, out)?,
                            _ => {}
                        }
                    }
                }
            }
            if let Role::Vertex(_) = role {
                out.push_vertex(xyz, line_of(&ts))?;
            }
        }
    }
    if let Some(tok) = ts.next_token()? {
        return Err(MeshError::CountMismatch {
            at: line_of(&ts),
            msg: format!(
                "data `{}` after all the elements the header declares",
                show(tok)
            ),
        });
    }
    Ok(())
}

/// A bounds-checked reader over binary PLY data.
struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
    /// Offset of `data` in the whole file, for messages.
    base: usize,
    big: bool,
}

impl Cursor<'_> {
    fn take(&mut self, n: usize, what: &dyn Fn() -> String) -> Result<&[u8], MeshError> {
        if self.data.len() - self.pos < n {
            return Err(MeshError::truncated(
                Location::Byte(self.base + self.pos),
                what(),
            ));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn float(&mut self, s: Scalar, what: &dyn Fn() -> String) -> Result<f64, MeshError> {
        let big = self.big;
        let b = self.take(s.size(), what)?;
        Ok(decode_f64(s, b, big))
    }

    fn int(&mut self, s: Scalar, what: &dyn Fn() -> String) -> Result<i64, MeshError> {
        let big = self.big;
        let b = self.take(s.size(), what)?;
        Ok(decode_i64(s, b, big))
    }
}

macro_rules! from_bytes {
    ($t:ty, $b:expr, $big:expr) => {{
        let mut a = [0u8; std::mem::size_of::<$t>()];
        a.copy_from_slice($b);
        if $big {
            <$t>::from_be_bytes(a)
        } else {
            <$t>::from_le_bytes(a)
        }
    }};
}

/// Decodes one scalar of type `s` (`b.len() == s.size()`) as f64.
fn decode_f64(s: Scalar, b: &[u8], big: bool) -> f64 {
    match s {
        Scalar::I8 => b[0] as i8 as f64,
        Scalar::U8 => b[0] as f64,
        Scalar::I16 => from_bytes!(i16, b, big) as f64,
        Scalar::U16 => from_bytes!(u16, b, big) as f64,
        Scalar::I32 => from_bytes!(i32, b, big) as f64,
        Scalar::U32 => from_bytes!(u32, b, big) as f64,
        Scalar::F32 => from_bytes!(f32, b, big) as f64,
        Scalar::F64 => from_bytes!(f64, b, big),
    }
}

/// Decodes one integer scalar of type `s` as i64 (floats are truncated; callers only
/// pass integer types for indices and counts).
fn decode_i64(s: Scalar, b: &[u8], big: bool) -> i64 {
    match s {
        Scalar::I8 => b[0] as i8 as i64,
        Scalar::U8 => b[0] as i64,
        Scalar::I16 => from_bytes!(i16, b, big) as i64,
        Scalar::U16 => from_bytes!(u16, b, big) as i64,
        Scalar::I32 => from_bytes!(i32, b, big) as i64,
        Scalar::U32 => from_bytes!(u32, b, big) as i64,
        Scalar::F32 => from_bytes!(f32, b, big) as i64,
        Scalar::F64 => from_bytes!(f64, b, big) as i64,
    }
}

fn read_binary(
    header: &Header,
    roles: &[Role],
    data: &[u8],
    nv: u64,
    big: bool,
    out: &mut Parsed,
) -> Result<(), MeshError> {
    let mut cur = Cursor {
        data,
        pos: 0,
        base: header.data_start,
        big,
    };
    let mut list: Vec<i64> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    for (el, role) in header.elements.iter().zip(roles) {
        let elname = String::from_utf8_lossy(&el.name).into_owned();
        // Fast path: fixed-size records (vertices, skipped elements without lists).
        if let Some(stride) = el.fixed_size() {
            let total = (stride as u64).saturating_mul(el.count);
            if total > (data.len() - cur.pos) as u64 {
                let have = (data.len() - cur.pos) / stride.max(1);
                return Err(MeshError::truncated(
                    Location::Byte(cur.base + data.len()),
                    format!(
                        "header claims {} `{elname}` elements of {stride} bytes but only {have} fit in the rest of the file",
                        el.count
                    ),
                ));
            }
            let block = &data[cur.pos..cur.pos + total as usize];
            let start = cur.pos;
            cur.pos += total as usize;
            if let Role::Vertex(ix) = role {
                let mut offs = [0usize; 3];
                let mut types = [Scalar::F32; 3];
                for k in 0..3 {
                    offs[k] = el.props[..ix[k]]
                        .iter()
                        .map(|p| match p.kind {
                            Kind::Scalar(s) => s.size(),
                            Kind::List(..) => 0,
                        })
                        .sum();
                    if let Kind::Scalar(s) = el.props[ix[k]].kind {
                        types[k] = s;
                    }
                }
                for (r, rec) in block.chunks_exact(stride).enumerate() {
                    let mut p = [0.0f64; 3];
                    for k in 0..3 {
                        let s = types[k];
                        p[k] = decode_f64(s, &rec[offs[k]..offs[k] + s.size()], big);
                    }
                    out.push_vertex(p, Location::Byte(cur.base + start + r * stride))?;
                }
            }
            continue;
        }
        for r in 0..el.count {
            let rec_at = cur.base + cur.pos;
            let what = || {
                format!(
                    "header claims {} `{elname}` elements but the data ends in element {r}",
                    el.count
                )
            };
            let mut xyz = [0.0f64; 3];
            for (pi, prop) in el.props.iter().enumerate() {
                match prop.kind {
                    Kind::Scalar(s) => {
                        if let Role::Vertex(ix) = role
                            && let Some(k) = ix.iter().position(|&i| i == pi)
                        {
                            xyz[k] = cur.float(s, &what)?;
                        } else {
                            cur.take(s.size(), &what)?;
                        }
                    }
                    Kind::List(cs, is) => {
                        let n = cur.int(cs, &what)?;
                        if n < 0 {
                            return Err(MeshError::syntax(
                                Location::Byte(cur.base + cur.pos - cs.size()),
                                format!("negative list length {n}"),
                            ));
                        }
                        let used = matches!(role, Role::Faces(i) | Role::Strips(i) if *i == pi);
                        if !used {
                            let skip = (n as u64).saturating_mul(is.size() as u64);
                            if skip > (data.len() - cur.pos) as u64 {
                                return Err(MeshError::truncated(
                                    Location::Byte(cur.base + cur.pos),
                                    what(),
                                ));
                            }
                            cur.pos += skip as usize;
                            continue;
                        }
                        list.clear();
                        for _ in 0..n {
                            list.push(cur.int(is, &what)?);
                        }
                        let at = Location::Byte(rec_at);
                        if let Role::Faces(_) = role {
                            corners.clear();
                            for &v in &list {
                                corners.push(check_index(v, nv, at)?);
                            }
                            out.push_polygon(&corners, at)?;
                        } else {
                            push_strip(&list, nv, at, out)?;
                        }
                    }
                }
            }
            if let Role::Vertex(_) = role {
                out.push_vertex(xyz, Location::Byte(rec_at))?;
            }
        }
    }
    let trailing = data.len() - cur.pos;
    if trailing > 0 && data[cur.pos..].iter().any(|b| !b.is_ascii_whitespace()) {
        return Err(MeshError::CountMismatch {
            at: Location::Byte(cur.base + cur.pos),
            msg: format!("{trailing} bytes after all the elements the header declares"),
        });
    }
    Ok(())
}
