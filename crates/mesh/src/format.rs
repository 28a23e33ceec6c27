//! Mesh file formats and detecting them from content.

use serde::Serialize;

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Wavefront OBJ (text).
    Obj,
    /// Object File Format, including COFF/NOFF/STOFF variants (text).
    Off,
    /// Stanford PLY (ASCII, binary little- or big-endian).
    Ply,
    /// STL (ASCII or binary).
    Stl,
}

impl Format {
    /// All formats, in a fixed order.
    pub const ALL: [Format; 4] = [Format::Obj, Format::Off, Format::Ply, Format::Stl];

    /// The format a file extension names (`"obj"`, `"OFF"`, ...; no dot), if any.
    pub fn from_extension(ext: &str) -> Option<Format> {
        match ext.to_ascii_lowercase().as_str() {
            "obj" => Some(Format::Obj),
            "off" => Some(Format::Off),
            "ply" => Some(Format::Ply),
            "stl" => Some(Format::Stl),
            _ => None,
        }
    }

    /// The format named by a file name's extension, looking through a trailing `.gz`.
    pub fn from_file_name(name: &str) -> Option<Format> {
        let lower = name.to_ascii_lowercase();
        let stem = lower.strip_suffix(".gz").unwrap_or(&lower);
        let ext = stem.rsplit_once('.')?.1;
        Format::from_extension(ext)
    }

    /// Lower-case short name, also the usual extension: `"obj"`, `"off"`, `"ply"`, `"stl"`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Obj => "obj",
            Format::Off => "off",
            Format::Ply => "ply",
            Format::Stl => "stl",
        }
    }

    /// Whether [`crate::write`] can write this format (STL cannot).
    pub fn writable(self) -> bool {
        !matches!(self, Format::Stl)
    }
}

impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Whether `bytes` start with the gzip magic number.
pub fn is_gzip(bytes: &[u8]) -> bool {
    bytes.starts_with(&[0x1f, 0x8b])
}

/// Detects the format from the content of (already decompressed) `bytes`.
///
/// Checks, in order: the PLY magic, an OFF header keyword, a binary STL whose size
/// matches its triangle count, an ASCII STL `solid` header, and OBJ keywords in the
/// first lines. Returns `None` when nothing matches; callers then fall back to the
/// extension.
pub fn detect(bytes: &[u8]) -> Option<Format> {
    detect_head(bytes, Some(bytes.len() as u64))
}

/// [`detect`] from the first bytes of a file (`head`: all of it, or at least its first
/// 64 KiB) and its length when known or guessed (`len`, for binary STL).
pub(crate) fn detect_head(head: &[u8], len: Option<u64>) -> Option<Format> {
    let text = skip_bom(head);
    if text.starts_with(b"ply\n") || text.starts_with(b"ply\r\n") || text == b"ply" {
        return Some(Format::Ply);
    }
    if let Some(word) = first_word(text)
        && is_off_keyword(word)
    {
        return Some(Format::Off);
    }
    if crate::parse::stl::binary_size_matches(head, len) {
        return Some(Format::Stl);
    }
    if text.len() >= 5 && text[..5].eq_ignore_ascii_case(b"solid") {
        return Some(Format::Stl);
    }
    if looks_like_obj(text) {
        return Some(Format::Obj);
    }
    None
}

/// Bytes of a file's start that [`detect_head`] looks at, at most.
pub(crate) const DETECT_BYTES: usize = 64 * 1024;

/// Skips a UTF-8 byte order mark.
fn skip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
}

/// The first whitespace-separated word, skipping `#` comment lines.
fn first_word(text: &[u8]) -> Option<&[u8]> {
    let mut rest = text;
    loop {
        let start = rest.iter().position(|b| !b.is_ascii_whitespace())?;
        rest = &rest[start..];
        if rest[0] == b'#' {
            let end = rest.iter().position(|&b| b == b'\n')?;
            rest = &rest[end..];
            continue;
        }
        let end = rest
            .iter()
            .position(|b| b.is_ascii_whitespace() || *b == b'#')
            .unwrap_or(rest.len());
        return Some(&rest[..end]);
    }
}

/// `OFF`, `COFF`, `NOFF`, `CNOFF`, `STOFF`, `STCNOFF`, ... (also lower case).
pub(crate) fn is_off_keyword(word: &[u8]) -> bool {
    let upper = word.to_ascii_uppercase();
    let Some(prefix) = upper.strip_suffix(b"OFF") else {
        return false;
    };
    let mut p = prefix;
    p = p.strip_prefix(b"ST").unwrap_or(p);
    p = p.strip_prefix(b"C").unwrap_or(p);
    p = p.strip_prefix(b"N").unwrap_or(p);
    p.is_empty()
}

/// Whether the first 64 KiB hold an OBJ `v` or `f` line and no NUL byte.
fn looks_like_obj(text: &[u8]) -> bool {
    let head = &text[..text.len().min(DETECT_BYTES)];
    if head.contains(&0) {
        return false;
    }
    head.split(|&b| b == b'\n').any(|line| {
        let line = line.trim_ascii_start();
        (line.starts_with(b"v ") || line.starts_with(b"v\t") || line.starts_with(b"f "))
            && line.len() > 2
    })
}
