//! Helpers shared by the text parsers: tokens, numbers and a token stream.

use std::ops::Range;

use super::lines::Lines;
use crate::error::{Location, MeshError};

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
    int_value(tok)
        .ok_or_else(|| MeshError::syntax(at, format!("expected {what}, found `{}`", show(tok))))
}

/// The integer `tok` writes, as `str::parse::<i64>` reads it (an optional sign, then
/// ASCII digits; `None` when malformed or out of range), without the UTF-8 check.
fn int_value(tok: &[u8]) -> Option<i64> {
    let (negative, digits) = match tok.first()? {
        b'-' => (true, &tok[1..]),
        b'+' => (false, &tok[1..]),
        _ => (false, tok),
    };
    if digits.is_empty() {
        return None;
    }
    // Accumulated negatively, so that i64::MIN fits.
    let mut v: i64 = 0;
    for &d in digits {
        let d = d.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v.checked_mul(10)?.checked_sub(d as i64)?;
    }
    if negative { Some(v) } else { v.checked_neg() }
}

/// A token stream over text lines with `#` comments removed, that can also drop the
/// rest of the current line (for per-line extra data such as colours).
pub(crate) struct TokenStream<'a> {
    lines: Lines<'a>,
    line_no: usize,
    /// The rest of the current line (a range for [`Lines::get`]).
    current: Range<usize>,
}

impl<'a> TokenStream<'a> {
    /// Tokens of the lines after the last one `lines` has read.
    pub fn new(lines: Lines<'a>) -> Self {
        Self {
            line_no: lines.line() + 1,
            lines,
            current: 0..0,
        }
    }

    /// Where the last token came from (or the line after the last one read, before
    /// any token).
    pub fn at(&self) -> Location {
        Location::Line(self.line_no)
    }

    /// The next token as a range for [`TokenStream::get`], `Ok(None)` at the end of the
    /// input.
    pub fn next_token(&mut self) -> Result<Option<Range<usize>>, MeshError> {
        loop {
            let rest = self.lines.get(self.current.clone());
            if let Some(s) = rest.iter().position(|b| !b.is_ascii_whitespace()) {
                let end = rest[s..]
                    .iter()
                    .position(|b| b.is_ascii_whitespace())
                    .map_or(rest.len(), |e| s + e);
                let token = self.current.start + s..self.current.start + end;
                self.current.start = token.end;
                return Ok(Some(token));
            }
            match self.lines.next_range()? {
                None => return Ok(None),
                Some((n, line)) => {
                    self.line_no = n;
                    let kept = strip_comment(self.lines.get(line.clone())).len();
                    self.current = line.start..line.start + kept;
                }
            }
        }
    }

    /// The bytes of a token from [`TokenStream::next_token`] (valid until the next
    /// call).
    #[inline]
    pub fn get(&self, token: Range<usize>) -> &[u8] {
        self.lines.get(token)
    }

    /// The next token as a number (`what` names it in the error); at the end of the
    /// input, the error `missing` makes from the current location.
    pub fn f64(
        &mut self,
        what: &str,
        missing: impl FnOnce(Location) -> MeshError,
    ) -> Result<f64, MeshError> {
        let token = self.expect(missing)?;
        parse_f64(self.get(token), self.at(), what)
    }

    /// Like [`TokenStream::f64`], for an integer.
    pub fn i64(
        &mut self,
        what: &str,
        missing: impl FnOnce(Location) -> MeshError,
    ) -> Result<i64, MeshError> {
        let token = self.expect(missing)?;
        parse_i64(self.get(token), self.at(), what)
    }

    /// The next token, or the error `missing` makes at the end of the input.
    pub fn expect(
        &mut self,
        missing: impl FnOnce(Location) -> MeshError,
    ) -> Result<Range<usize>, MeshError> {
        match self.next_token()? {
            Some(token) => Ok(token),
            None => Err(missing(self.at())),
        }
    }

    /// Drops the rest of the current line.
    pub fn skip_line(&mut self) {
        self.current.start = self.current.end;
    }

    /// Bytes not yet consumed (upper bound on what the rest of the file can hold),
    /// when the length is known.
    pub fn bytes_left(&self) -> Option<u64> {
        self.lines
            .bytes_left()
            .map(|b| b + self.current.len() as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::int_value;

    #[test]
    fn integers_read_as_the_standard_library_reads_them() {
        let cases = [
            "0",
            "7",
            "-7",
            "+7",
            "0012",
            "-0",
            "9223372036854775807",
            "-9223372036854775808",
            "9223372036854775808",
            "-9223372036854775809",
            "",
            "-",
            "+",
            "+-1",
            "1.0",
            "1e3",
            " 1",
            "1 ",
            "0x10",
            "١",
            "99999999999999999999999",
        ];
        for c in cases {
            assert_eq!(int_value(c.as_bytes()), c.parse::<i64>().ok(), "{c:?}");
        }
    }
}
