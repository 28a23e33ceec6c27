//! Helpers shared by the text parsers: lines with numbers, tokens and numbers.

use crate::error::{Location, MeshError};

/// Iterates over the lines of `bytes` as `(1-based line number, line without the
/// line ending)`. A NUL byte makes the line an error: text formats never hold one,
/// so it means binary data.
pub(crate) struct Lines<'a> {
    rest: &'a [u8],
    line: usize,
    offset: usize,
}

impl<'a> Lines<'a> {
    /// Lines of `bytes`, starting at line 1 (a UTF-8 byte order mark is skipped).
    pub fn new(bytes: &'a [u8]) -> Self {
        let (rest, offset) = match bytes.strip_prefix(b"\xEF\xBB\xBF") {
            Some(rest) => (rest, 3),
            None => (bytes, 0),
        };
        Self {
            rest,
            line: 0,
            offset,
        }
    }

    /// The next line, `None` at the end, or an error on binary data.
    pub fn next_line(&mut self) -> Option<Result<(usize, &'a [u8]), MeshError>> {
        if self.rest.is_empty() {
            return None;
        }
        self.line += 1;
        let end = self
            .rest
            .iter()
            .position(|&b| b == b'\n')
            .unwrap_or(self.rest.len());
        let mut line = &self.rest[..end];
        let start_offset = self.offset;
        self.rest = self.rest.get(end + 1..).unwrap_or(&[]);
        self.offset += end + 1;
        if let Some(stripped) = line.strip_suffix(b"\r") {
            line = stripped;
        }
        if let Some(pos) = line.iter().position(|&b| b == 0) {
            return Some(Err(MeshError::syntax(
                Location::Line(self.line),
                format!(
                    "binary data (NUL byte at byte offset {}) in a text file",
                    start_offset + pos
                ),
            )));
        }
        Some(Ok((self.line, line)))
    }

    /// Bytes not yet returned.
    pub fn remaining(&self) -> usize {
        self.rest.len()
    }
}

/// Whitespace-separated tokens of `line`.
pub(crate) fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
}

/// `line` up to a `#` comment.
pub(crate) fn strip_comment(line: &[u8]) -> &[u8] {
    match line.iter().position(|&b| b == b'#') {
        Some(p) => &line[..p],
        None => line,
    }
}

/// A token shown in a message: lossy UTF-8, at most 40 characters.
pub(crate) fn show(tok: &[u8]) -> String {
    let s = String::from_utf8_lossy(&tok[..tok.len().min(40)]).into_owned();
    if tok.len() > 40 { format!("{s}...") } else { s }
}

/// Parses a floating-point token (`what` names it in the error).
pub(crate) fn parse_f64(tok: &[u8], at: Location, what: &str) -> Result<f64, MeshError> {
    std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .ok_or_else(|| MeshError::syntax(at, format!("expected {what}, found `{}`", show(tok))))
}

/// Parses an integer token (`what` names it in the error).
pub(crate) fn parse_i64(tok: &[u8], at: Location, what: &str) -> Result<i64, MeshError> {
    std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse::<i64>().ok())
        .ok_or_else(|| MeshError::syntax(at, format!("expected {what}, found `{}`", show(tok))))
}

/// A token stream over text lines with `#` comments removed, that can also drop the
/// rest of the current line (for per-line extra data such as colours).
pub(crate) struct TokenStream<'a> {
    lines: Lines<'a>,
    line_no: usize,
    current: &'a [u8],
}

impl<'a> TokenStream<'a> {
    /// Tokens of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self {
            lines: Lines::new(bytes),
            line_no: 0,
            current: &[],
        }
    }

    /// Where the last token came from (or the last line read).
    pub fn at(&self) -> Location {
        Location::Line(self.line_no.max(1))
    }

    /// The next token, `Ok(None)` at the end of the input.
    pub fn next_token(&mut self) -> Result<Option<&'a [u8]>, MeshError> {
        loop {
            let start = self.current.iter().position(|b| !b.is_ascii_whitespace());
            if let Some(s) = start {
                let rest = &self.current[s..];
                let end = rest
                    .iter()
                    .position(|b| b.is_ascii_whitespace())
                    .unwrap_or(rest.len());
                self.current = &rest[end..];
                return Ok(Some(&rest[..end]));
            }
            match self.lines.next_line() {
                None => return Ok(None),
                Some(r) => {
                    let (n, line) = r?;
                    self.line_no = n;
                    self.current = strip_comment(line);
                }
            }
        }
    }

    /// Drops the rest of the current line.
    pub fn skip_line(&mut self) {
        self.current = &[];
    }

    /// Bytes not yet consumed (upper bound on what the rest of the file can hold).
    pub fn bytes_left(&self) -> u64 {
        (self.current.len() + self.lines.remaining()) as u64
    }
}
