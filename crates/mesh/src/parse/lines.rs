//! The lines of a text file, read from an [`Input`] one at a time, each at most
//! [`Limits::max_line_bytes`](crate::Limits::max_line_bytes) long.

use std::ops::Range;

use crate::error::{Location, MeshError};
use crate::input::{CHUNK, Input};

/// Iterates over the lines of an input as `(1-based line number, line without the
/// line ending)`. A NUL byte makes the line an error: text formats never hold one,
/// so it means binary data.
pub(crate) struct Lines<'a> {
    input: Input<'a>,
    line: usize,
    max_line: u64,
}

impl<'a> Lines<'a> {
    /// Lines of `input` from its start, line 1 first (a UTF-8 byte order mark is
    /// skipped).
    pub fn new(mut input: Input<'a>, max_line_bytes: u64) -> Result<Self, MeshError> {
        input.fill(3)?;
        if input.window().starts_with(b"\xEF\xBB\xBF") {
            input.consume(3);
        }
        Ok(Self {
            input,
            line: 0,
            max_line: max_line_bytes,
        })
    }

    /// The next line, `None` at the end, or an error on binary data or a line past
    /// the length limit. The line stays valid until the next call.
    pub fn next_line(&mut self) -> Result<Option<(usize, &[u8])>, MeshError> {
        Ok(self.next_range()?.map(|(n, r)| (n, self.input.slice(r))))
    }

    /// Like [`Lines::next_line`], as a range for [`Lines::get`].
    pub fn next_range(&mut self) -> Result<Option<(usize, Range<usize>)>, MeshError> {
        let mut scanned = 0;
        let (len, used) = loop {
            let w = self.input.window();
            if let Some(p) = find_newline_or_nul(&w[scanned..]) {
                let p = scanned + p;
                if w[p] == 0 {
                    return Err(MeshError::syntax(
                        Location::Line(self.line + 1),
                        format!(
                            "binary data (NUL byte at byte offset {}) in a text file",
                            self.input.offset() + p as u64
                        ),
                    ));
                }
                break (p, p + 1);
            }
            if self.input.is_eof() {
                if w.is_empty() {
                    return Ok(None);
                }
                break (w.len(), w.len());
            }
            scanned = w.len();
            if scanned as u64 > self.max_line {
                return Err(self.too_long(scanned));
            }
            self.input.fill(scanned + CHUNK)?;
        };
        if len as u64 > self.max_line {
            return Err(self.too_long(len));
        }
        self.line += 1;
        let mut r = self.input.take_range(used);
        r.end = r.start + len;
        if self.input.slice(r.clone()).last() == Some(&b'\r') {
            r.end -= 1;
        }
        Ok(Some((self.line, r)))
    }

    fn too_long(&self, len: usize) -> MeshError {
        MeshError::LimitExceeded {
            at: Location::Line(self.line + 1),
            what: "line length in bytes".into(),
            value: len as u64,
            limit: self.max_line,
            setting: "max_line_bytes",
        }
    }

    /// Bytes of a range from [`Lines::next_range`] (valid until the next line is read).
    #[inline]
    pub fn get(&self, r: Range<usize>) -> &[u8] {
        self.input.slice(r)
    }

    /// Number of the last line read (0 before the first).
    pub fn line(&self) -> usize {
        self.line
    }

    /// Bytes after the last line read, when the length is known.
    pub fn bytes_left(&self) -> Option<u64> {
        self.input.bytes_left()
    }

    /// The input, positioned just after the last line read.
    pub fn into_input(self) -> Input<'a> {
        self.input
    }
}

/// Index of the first `\n` or NUL byte in `s`, eight bytes at a time.
fn find_newline_or_nul(s: &[u8]) -> Option<usize> {
    const ONES: u64 = u64::from_le_bytes([1; 8]);
    const HIGHS: u64 = u64::from_le_bytes([0x80; 8]);
    // High bit set in the lowest zero byte of x (and maybe above it: only the
    // lowest is used).
    let zero_byte = |x: u64| x.wrapping_sub(ONES) & !x & HIGHS;
    let (chunks, rest) = s.as_chunks::<8>();
    for (i, c) in chunks.iter().enumerate() {
        let x = u64::from_le_bytes(*c);
        let hits = zero_byte(x) | zero_byte(x ^ (ONES * b'\n' as u64));
        if hits != 0 {
            return Some(8 * i + (hits.trailing_zeros() / 8) as usize);
        }
    }
    let done = 8 * chunks.len();
    rest.iter()
        .position(|&b| b == b'\n' || b == 0)
        .map(|p| done + p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_search_finds_the_first_newline_or_nul_anywhere() {
        for len in 0..40 {
            for at in 0..len {
                for b in [b'\n', 0] {
                    let mut s = vec![b'a'; len];
                    s[at] = b;
                    if at + 1 < len {
                        s[len - 1] = b'\n';
                    }
                    assert_eq!(find_newline_or_nul(&s), Some(at), "{len} {at} {b}");
                }
            }
            assert_eq!(find_newline_or_nul(&vec![0xff; len]), None);
        }
        // Bytes next to the targets (0x01, 0x0b, 0x8a, 0x80) do not match.
        assert_eq!(
            find_newline_or_nul(&[1, 0x0b, 0x8a, 0x80, 9, 0x0b, 1, 0x8a, 0x0a]),
            Some(8)
        );
    }

    fn collect(input: Input, max: u64) -> Result<Vec<(usize, Vec<u8>)>, MeshError> {
        let mut lines = Lines::new(input, max)?;
        let mut out = Vec::new();
        while let Some((n, l)) = lines.next_line()? {
            out.push((n, l.to_vec()));
        }
        Ok(out)
    }

    #[test]
    fn lines_split_strip_cr_and_skip_a_bom() {
        let text = b"\xEF\xBB\xBFv 1\r\n\nlast";
        let want = vec![(1, b"v 1".to_vec()), (2, vec![]), (3, b"last".to_vec())];
        assert_eq!(collect(Input::from_slice(text), 100).unwrap(), want);
        assert_eq!(
            collect(Input::from_reader(&text[..], None, None), 100).unwrap(),
            want
        );
    }

    #[test]
    fn lines_across_chunks_come_back_whole() {
        let mut text = Vec::new();
        for i in 0..100_000 {
            text.extend_from_slice(format!("line {i}\n").as_bytes());
        }
        let lines = collect(Input::from_reader(&text[..], None, None), 100).unwrap();
        assert_eq!(lines.len(), 100_000);
        assert_eq!(lines[76_543], (76_544, b"line 76543".to_vec()));
    }

    #[test]
    fn a_line_past_the_limit_is_refused_before_it_is_read_whole() {
        let text = vec![b'x'; 10 * CHUNK];
        let e = collect(Input::from_reader(&text[..], None, None), CHUNK as u64).unwrap_err();
        match e {
            MeshError::LimitExceeded {
                at: Location::Line(1),
                value,
                setting: "max_line_bytes",
                ..
            } => assert!(value <= 3 * CHUNK as u64, "{value}"),
            other => panic!("{other:?}"),
        }
        assert!(collect(Input::from_slice(&text), CHUNK as u64).is_err());
    }

    #[test]
    fn nul_bytes_are_binary_data_at_their_file_offset() {
        let e = collect(Input::from_slice(b"v 0\nab\0c\n"), 100).unwrap_err();
        assert!(
            e.to_string()
                .contains("line 2: binary data (NUL byte at byte offset 6)"),
            "{e}"
        );
    }
}
