//! PLY reader: ASCII, binary little-endian and binary big-endian; any scalar type for
//! any property; faces from a `vertex_indices` or `vertex_index` list; `tristrips`
//! (with `-1` restarts); unknown elements and properties skipped.

use std::collections::HashSet;

use super::Parsed;
use super::lines::Lines;
use super::text::{TokenStream, parse_i64, show, tokens};
use super::{check_claim, check_index};
use crate::error::{Location, MeshError};
use crate::input::{CHUNK, Input};
use crate::limits::Limits;

/// Longest PLY header accepted, in bytes: real ones take a few hundred.
const MAX_HEADER_BYTES: u64 = 1 << 20;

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

/// The parsed header: encoding and elements.
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
}

/// Reads the header from `lines`, leaving them just after `end_header`.
fn parse_header(lines: &mut Lines) -> Result<Header, MeshError> {
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut names: HashSet<Vec<u8>> = HashSet::new();
    let mut magic_seen = false;
    let mut header_bytes = 0u64;
    loop {
        let Some((n, line)) = lines.next_line()? else {
            return Err(MeshError::truncated(
                Location::File,
                "the PLY header has no `end_header` line",
            ));
        };
        let at = Location::Line(n);
        header_bytes += line.len() as u64 + 1;
        if header_bytes > MAX_HEADER_BYTES {
            return Err(MeshError::syntax(
                at,
                format!("the PLY header runs past {MAX_HEADER_BYTES} bytes without `end_header`"),
            ));
        }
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
                if !names.insert(name.to_vec()) {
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
                return Ok(Header { encoding, elements });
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

/// Parses PLY data.
pub(crate) fn parse(input: Input, limits: &Limits) -> Result<Parsed, MeshError> {
    let mut lines = Lines::new(input, limits.max_line_bytes)?;
    let header = parse_header(&mut lines)?;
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
    let bytes_left = lines.bytes_left();
    // Cumulative claim check: every record occupies at least its fixed part (binary)
    // or one byte per property (ASCII: a digit or a separator).
    let mut min_total = 0u64;
    let mut face_count = 0u64;
    for (el, role) in header.elements.iter().zip(&roles) {
        let limit = match role {
            Role::Vertex(_) => (limits.max_vertices, "max_vertices"),
            Role::Faces(_) | Role::Strips(_) => (limits.max_triangles, "max_triangles"),
            Role::Skip => (u64::MAX, ""),
        };
        let min_each = match header.encoding {
            Encoding::Ascii => el.props.len() as u64,
            _ => el.min_binary_size(),
        };
        let name = String::from_utf8_lossy(&el.name);
        let what = match role {
            Role::Vertex(_) => "vertices".to_string(),
            Role::Faces(_) => {
                face_count = face_count.saturating_add(el.count);
                "faces".to_string()
            }
            _ => format!("`{name}` elements"),
        };
        check_claim(
            Location::Line(el.line),
            &what,
            el.count,
            limit,
            min_each,
            bytes_left.map(|b| b.saturating_sub(min_total)),
        )?;
        min_total = min_total.saturating_add(el.count.saturating_mul(min_each));
    }
    let mut out = Parsed::new(limits);
    out.reserve(Location::Line(vertex_el.line), nv, face_count)?;
    match header.encoding {
        Encoding::Ascii => read_ascii(&header, &roles, TokenStream::new(lines), nv, &mut out)?,
        enc => {
            let mut cur = Cursor {
                input: lines.into_input(),
                big: enc == Encoding::BigEndian,
            };
            read_binary(&header, &roles, &mut cur, nv, &mut out)?
        }
    }
    Ok(out)
}

/// The triangles of a triangle strip, index by index: `-1` restarts it, and
/// triangles with a repeated index (which strips use as swaps) are skipped.
struct Strip {
    /// The last two indices of the current run.
    prev: [u32; 2],
    /// Indices in the current run so far.
    run: usize,
}

impl Strip {
    fn new() -> Self {
        Strip {
            prev: [0; 2],
            run: 0,
        }
    }

    /// Adds the next index of the strip, pushing the triangle it closes.
    fn push(
        &mut self,
        index: i64,
        nv: u64,
        at: Location,
        out: &mut Parsed,
    ) -> Result<(), MeshError> {
        if index == -1 {
            self.run = 0;
            return Ok(());
        }
        let c = check_index(index, nv, at)?;
        if self.run >= 2 {
            let [a, b] = self.prev;
            let t = if self.run.is_multiple_of(2) {
                [a, b, c]
            } else {
                [b, a, c]
            };
            if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                out.push_polygon(&t, at)?;
            }
        }
        self.prev = [self.prev[1], c];
        self.run += 1;
        Ok(())
    }
}

/// Where the fields of one record come from: ASCII tokens or binary data. Each read
/// fails as truncation of the record's element when the data ends.
trait Fields {
    /// The next scalar of type `s`, as a vertex coordinate.
    fn coordinate(&mut self, s: Scalar) -> Result<f64, MeshError>;
    /// Skips the next scalar of type `s`.
    fn skip_scalar(&mut self, s: Scalar) -> Result<(), MeshError>;
    /// The next integer of type `s` (`what` names it: a list length, an index).
    fn int(&mut self, s: Scalar, what: &str) -> Result<i64, MeshError>;
    /// Skips `n` list items of type `s`.
    fn skip_items(&mut self, s: Scalar, n: u64) -> Result<(), MeshError>;
    /// Where a list length of type `len` just read is (for a negative one).
    fn list_len_at(&self, len: Scalar) -> Location;
    /// Where the record is, for a face, a strip triangle or a vertex it pushes.
    fn at(&self) -> Location;
}

/// Reads one record of `el` (its role `role`) from `f`, pushing its vertex or faces.
/// `list` and `corners` are scratch buffers.
fn read_record(
    el: &Element,
    role: &Role,
    f: &mut impl Fields,
    nv: u64,
    out: &mut Parsed,
    list: &mut Vec<i64>,
    corners: &mut Vec<u32>,
) -> Result<(), MeshError> {
    let mut xyz = [0.0f64; 3];
    for (pi, prop) in el.props.iter().enumerate() {
        match prop.kind {
            Kind::Scalar(s) => {
                if let Role::Vertex(ix) = role
                    && let Some(k) = ix.iter().position(|&i| i == pi)
                {
                    xyz[k] = f.coordinate(s)?;
                } else {
                    f.skip_scalar(s)?;
                }
            }
            Kind::List(cs, is) => {
                let n = f.int(cs, "a list length")?;
                if n < 0 {
                    return Err(MeshError::syntax(
                        f.list_len_at(cs),
                        format!("negative list length {n}"),
                    ));
                }
                match role {
                    Role::Faces(i) if *i == pi => {
                        if n as u64 > out.limits.max_face_corners {
                            return Err(out.too_many_corners(f.at(), n as u64));
                        }
                        list.clear();
                        for _ in 0..n {
                            list.push(f.int(is, "a face vertex index")?);
                        }
                        push_face(list, nv, f.at(), corners, out)?;
                    }
                    Role::Strips(i) if *i == pi => {
                        let mut strip = Strip::new();
                        for _ in 0..n {
                            let v = f.int(is, "a face vertex index")?;
                            strip.push(v, nv, f.at(), out)?;
                        }
                    }
                    _ => f.skip_items(is, n as u64)?,
                }
            }
        }
    }
    if let Role::Vertex(_) = role {
        out.push_vertex(xyz, f.at())?;
    }
    Ok(())
}

/// The fields of record `r` of an ASCII element: whitespace-separated tokens; messages
/// at the current line.
struct AsciiFields<'t, 'a> {
    ts: &'t mut TokenStream<'a>,
    elname: &'t str,
    count: u64,
    r: u64,
}

impl<'t> AsciiFields<'t, '_> {
    /// The error at the end of the data (formatted only then).
    fn need(&self) -> impl FnOnce(Location) -> MeshError + use<'t> {
        let (count, elname, r) = (self.count, self.elname, self.r);
        move |at| {
            MeshError::truncated(
                at,
                format!(
                    "header claims {count} `{elname}` elements but the data ends in element {r}"
                ),
            )
        }
    }
}

impl Fields for AsciiFields<'_, '_> {
    fn coordinate(&mut self, _: Scalar) -> Result<f64, MeshError> {
        let need = self.need();
        self.ts.f64("a vertex coordinate", need)
    }
    fn skip_scalar(&mut self, _: Scalar) -> Result<(), MeshError> {
        let need = self.need();
        self.ts.expect(need).map(drop)
    }
    fn int(&mut self, _: Scalar, what: &str) -> Result<i64, MeshError> {
        let need = self.need();
        self.ts.i64(what, need)
    }
    fn skip_items(&mut self, _: Scalar, n: u64) -> Result<(), MeshError> {
        for _ in 0..n {
            let need = self.need();
            self.ts.expect(need)?;
        }
        Ok(())
    }
    fn list_len_at(&self, _: Scalar) -> Location {
        self.ts.at()
    }
    fn at(&self) -> Location {
        self.ts.at()
    }
}

fn read_ascii(
    header: &Header,
    roles: &[Role],
    mut ts: TokenStream,
    nv: u64,
    out: &mut Parsed,
) -> Result<(), MeshError> {
    let mut list: Vec<i64> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    for (el, role) in header.elements.iter().zip(roles) {
        let elname = String::from_utf8_lossy(&el.name).into_owned();
        if el.props.is_empty() {
            // Records without properties occupy no tokens.
            continue;
        }
        for r in 0..el.count {
            let mut fields = AsciiFields {
                ts: &mut ts,
                elname: &elname,
                count: el.count,
                r,
            };
            read_record(el, role, &mut fields, nv, out, &mut list, &mut corners)?;
        }
    }
    if let Some(tok) = ts.next_token()? {
        return Err(MeshError::CountMismatch {
            at: ts.at(),
            msg: format!(
                "data `{}` after all the elements the header declares",
                show(ts.get(tok))
            ),
        });
    }
    Ok(())
}

/// A reader of binary PLY data whose reads fail as truncation at their file offset.
struct Cursor<'a> {
    input: Input<'a>,
    big: bool,
}

impl Cursor<'_> {
    fn take(&mut self, n: usize, what: &dyn Fn() -> String) -> Result<&[u8], MeshError> {
        self.input.fill(n)?;
        if self.input.window().len() < n {
            return Err(MeshError::truncated(Location::Byte(self.offset()), what()));
        }
        Ok(self.input.take(n))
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

    /// Skips `n` bytes; fails at the offset where the skip began when fewer are left.
    fn skip(&mut self, n: u64, what: &dyn Fn() -> String) -> Result<(), MeshError> {
        let at = Location::Byte(self.offset());
        if self.input.bytes_left().is_some_and(|left| n > left) {
            return Err(MeshError::truncated(at, what()));
        }
        let mut left = n;
        while left > 0 {
            self.input.fill(CHUNK)?;
            let step = (self.input.window().len() as u64).min(left);
            if step == 0 {
                return Err(MeshError::truncated(at, what()));
            }
            self.input.consume(step as usize);
            left -= step;
        }
        Ok(())
    }

    /// File offset of the next byte (for messages).
    fn offset(&self) -> usize {
        self.input.offset() as usize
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

/// Where x, y and z sit in a fixed-size vertex record, and their types.
fn xyz_layout(el: &Element, ix: [usize; 3]) -> ([usize; 3], [Scalar; 3]) {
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
    (offs, types)
}

/// Reads `el.count` records of `stride` bytes (no lists), decoding vertices when `role`
/// is [`Role::Vertex`]: whole windows at a time.
fn read_fixed(
    el: &Element,
    role: &Role,
    stride: usize,
    cur: &mut Cursor,
    out: &mut Parsed,
) -> Result<(), MeshError> {
    let elname = String::from_utf8_lossy(&el.name);
    let truncated = |end: u64, have: u64| {
        MeshError::truncated(
            Location::Byte(end as usize),
            format!(
                "header claims {} `{elname}` elements of {stride} bytes but only {have} fit in the rest of the file",
                el.count
            ),
        )
    };
    // With the length known, a block that cannot fit fails before anything is decoded.
    if let Some(left) = cur.input.bytes_left()
        && (stride as u64).saturating_mul(el.count) > left
    {
        return Err(truncated(cur.input.offset() + left, left / stride as u64));
    }
    let layout = match role {
        Role::Vertex(ix) => Some(xyz_layout(el, *ix)),
        _ => None,
    };
    let big = cur.big;
    let mut done = 0u64;
    while done < el.count {
        if cur.input.window().len() < stride {
            cur.input.fill(CHUNK.max(stride))?;
        }
        let start = cur.input.offset() as usize;
        let w = cur.input.window();
        let whole = ((w.len() / stride) as u64).min(el.count - done) as usize;
        if whole == 0 {
            return Err(truncated(cur.input.offset() + w.len() as u64, done));
        }
        if let Some((offs, types)) = layout {
            for (r, rec) in w[..whole * stride].chunks_exact(stride).enumerate() {
                let mut p = [0.0f64; 3];
                for k in 0..3 {
                    let s = types[k];
                    p[k] = decode_f64(s, &rec[offs[k]..offs[k] + s.size()], big);
                }
                out.push_vertex(p, Location::Byte(start + r * stride))?;
            }
        }
        cur.input.consume(whole * stride);
        done += whole as u64;
    }
    Ok(())
}

/// Decodes the record of `el` at the start of `w` when `w` holds all of it and
/// nothing in it needs a message (a negative list length, a list past `max_list`):
/// returns its length and its x, y, z, with its index list (faces, strips) in `list`.
/// `None` leaves the record to the field-by-field path, which reports what is wrong.
fn record_in(
    el: &Element,
    role: &Role,
    w: &[u8],
    big: bool,
    max_list: u64,
    list: &mut Vec<i64>,
) -> Option<(usize, [f64; 3])> {
    let mut pos = 0usize;
    let mut xyz = [0.0f64; 3];
    list.clear();
    for (pi, prop) in el.props.iter().enumerate() {
        match prop.kind {
            Kind::Scalar(s) => {
                let b = w.get(pos..pos + s.size())?;
                if let Role::Vertex(ix) = role
                    && let Some(k) = ix.iter().position(|&i| i == pi)
                {
                    xyz[k] = decode_f64(s, b, big);
                }
                pos += s.size();
            }
            Kind::List(cs, is) => {
                let n = decode_i64(cs, w.get(pos..pos + cs.size())?, big);
                pos += cs.size();
                let n = u64::try_from(n).ok()?;
                let bytes = usize::try_from(n).ok()?.checked_mul(is.size())?;
                let items = w.get(pos..pos.checked_add(bytes)?)?;
                if matches!(role, Role::Faces(i) | Role::Strips(i) if *i == pi) {
                    if n > max_list {
                        return None;
                    }
                    list.extend(
                        items
                            .chunks_exact(is.size())
                            .map(|b| decode_i64(is, b, big)),
                    );
                }
                pos += bytes;
            }
        }
    }
    Some((pos, xyz))
}

/// Checks a face's indices and pushes it.
fn push_face(
    list: &[i64],
    nv: u64,
    at: Location,
    corners: &mut Vec<u32>,
    out: &mut Parsed,
) -> Result<(), MeshError> {
    corners.clear();
    for &v in list {
        corners.push(check_index(v, nv, at)?);
    }
    out.push_polygon(corners, at)
}

/// The fields of record `r` of a binary element, which starts at byte `rec_at`;
/// messages at the record (a negative list length at itself).
struct BinaryFields<'c, 'a> {
    cur: &'c mut Cursor<'a>,
    rec_at: usize,
    elname: &'c str,
    count: u64,
    r: u64,
}

impl<'c> BinaryFields<'c, '_> {
    /// The message at the end of the data (formatted only then).
    fn what(&self) -> impl Fn() -> String + use<'c> {
        let (count, elname, r) = (self.count, self.elname, self.r);
        move || {
            format!("header claims {count} `{elname}` elements but the data ends in element {r}")
        }
    }
}

impl Fields for BinaryFields<'_, '_> {
    fn coordinate(&mut self, s: Scalar) -> Result<f64, MeshError> {
        self.cur.float(s, &self.what())
    }
    fn skip_scalar(&mut self, s: Scalar) -> Result<(), MeshError> {
        self.cur.take(s.size(), &self.what()).map(drop)
    }
    fn int(&mut self, s: Scalar, _: &str) -> Result<i64, MeshError> {
        self.cur.int(s, &self.what())
    }
    fn skip_items(&mut self, s: Scalar, n: u64) -> Result<(), MeshError> {
        self.cur
            .skip(n.saturating_mul(s.size() as u64), &self.what())
    }
    fn list_len_at(&self, len: Scalar) -> Location {
        Location::Byte(self.cur.offset() - len.size())
    }
    fn at(&self) -> Location {
        Location::Byte(self.rec_at)
    }
}

fn read_binary(
    header: &Header,
    roles: &[Role],
    cur: &mut Cursor,
    nv: u64,
    out: &mut Parsed,
) -> Result<(), MeshError> {
    let mut list: Vec<i64> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    for (el, role) in header.elements.iter().zip(roles) {
        let elname = String::from_utf8_lossy(&el.name).into_owned();
        // Fast path: fixed-size records (vertices, skipped elements without lists).
        if let Some(stride) = el.fixed_size() {
            if stride > 0 {
                read_fixed(el, role, stride, cur, out)?;
            }
            continue;
        }
        let max_list = match role {
            Role::Faces(_) => out.limits.max_face_corners,
            _ => u64::MAX,
        };
        for r in 0..el.count {
            if cur.input.window().len() < 1 << 12 {
                cur.input.fill(CHUNK)?;
            }
            let rec_at = cur.offset();
            // Fast path: the whole record is in the window.
            if let Some((len, xyz)) =
                record_in(el, role, cur.input.window(), cur.big, max_list, &mut list)
            {
                cur.input.consume(len);
                let at = Location::Byte(rec_at);
                match role {
                    Role::Vertex(_) => out.push_vertex(xyz, at)?,
                    Role::Faces(_) => push_face(&list, nv, at, &mut corners, out)?,
                    Role::Strips(_) => {
                        let mut strip = Strip::new();
                        for &v in &list {
                            strip.push(v, nv, at, out)?;
                        }
                    }
                    Role::Skip => {}
                }
                continue;
            }
            let mut fields = BinaryFields {
                cur: &mut *cur,
                rec_at,
                elname: &elname,
                count: el.count,
                r,
            };
            read_record(el, role, &mut fields, nv, out, &mut list, &mut corners)?;
        }
    }
    let at = cur.offset();
    let (trailing, junk) = cur.input.drain()?;
    if trailing > 0 && junk {
        return Err(MeshError::CountMismatch {
            at: Location::Byte(at),
            msg: format!("{trailing} bytes after all the elements the header declares"),
        });
    }
    Ok(())
}
