//! The bytes of a mesh file, read front to back through a window: from memory (the
//! window is all of the rest) or from a reader (a buffer refilled in chunks: a file,
//! or a gzip stream as it decompresses), so no parser needs the whole decompressed
//! file at once and memory stays bounded by what the parser keeps.

use std::io::Read;
use std::ops::Range;

use crate::error::MeshError;

/// Bytes asked of a reader at a time.
pub(crate) const CHUNK: usize = 256 * 1024;

/// Where the bytes come from.
enum Source<'a> {
    /// All of the file, in memory.
    Memory(&'a [u8]),
    /// A reader; its errors carry a [`MeshError`] or become [`MeshError::Io`].
    Reader(Box<dyn Read + 'a>),
}

/// A forward-only window over a file's bytes.
///
/// Bytes are addressed two ways: by file offset ([`Input::offset`]) for messages, and
/// by index into the backing store ([`Input::take_range`], [`Input::slice`]) for
/// slices that stay valid until the next [`Input::fill`].
pub(crate) struct Input<'a> {
    source: Source<'a>,
    /// The reader's buffer; `buf[pos..end]` is the window.
    buf: Vec<u8>,
    /// Start of the window in the backing store (the slice or `buf`).
    pos: usize,
    /// End of the valid bytes in `buf` (readers only).
    end: usize,
    /// File offset of the backing store's first byte.
    base: u64,
    /// Whether the source has no more bytes beyond the window.
    eof: bool,
    /// Total length in bytes, when known before reading (memory, plain files).
    len: Option<u64>,
    /// A guess at the total length (for format detection only).
    len_hint: Option<u64>,
}

impl<'a> Input<'a> {
    /// All of `bytes`.
    pub fn from_slice(bytes: &'a [u8]) -> Self {
        Input {
            source: Source::Memory(bytes),
            buf: Vec::new(),
            pos: 0,
            end: 0,
            base: 0,
            eof: true,
            len: Some(bytes.len() as u64),
            len_hint: Some(bytes.len() as u64),
        }
    }

    /// The bytes of `reader`, `len` long when known; `len_hint` is a guess used only to
    /// recognise a binary STL by its size.
    pub fn from_reader(reader: impl Read + 'a, len: Option<u64>, len_hint: Option<u64>) -> Self {
        Input {
            source: Source::Reader(Box::new(reader)),
            buf: Vec::new(),
            pos: 0,
            end: 0,
            base: 0,
            eof: false,
            len,
            len_hint: len.or(len_hint),
        }
    }

    /// The unread bytes available now (see [`Input::fill`]).
    #[inline]
    pub fn window(&self) -> &[u8] {
        match &self.source {
            Source::Memory(s) => &s[self.pos..],
            Source::Reader(_) => &self.buf[self.pos..self.end],
        }
    }

    /// Makes at least `want` bytes available in the window, unless the file ends
    /// first. Invalidates earlier ranges from [`Input::take_range`].
    #[inline]
    pub fn fill(&mut self, want: usize) -> Result<(), MeshError> {
        if self.eof || self.end - self.pos >= want {
            return Ok(());
        }
        self.refill(want)
    }

    fn refill(&mut self, want: usize) -> Result<(), MeshError> {
        let Source::Reader(reader) = &mut self.source else {
            return Ok(());
        };
        if self.pos > 0 {
            self.buf.copy_within(self.pos..self.end, 0);
            self.base += self.pos as u64;
            self.end -= self.pos;
            self.pos = 0;
        }
        let size = want.max(CHUNK);
        if self.buf.len() < size {
            self.buf.resize(size, 0);
        }
        while self.end < want {
            match reader.read(&mut self.buf[self.end..]) {
                Ok(0) => {
                    self.eof = true;
                    // The length is known now: it replaces a guess (a gzip stream of
                    // several members records only the last one's size).
                    let len = self.base + self.end as u64;
                    self.len = Some(len);
                    self.len_hint = Some(len);
                    break;
                }
                Ok(n) => self.end += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(read_error(e)),
            }
        }
        Ok(())
    }

    /// Whether the source has nothing beyond the window.
    #[inline]
    pub fn is_eof(&self) -> bool {
        self.eof
    }

    /// Marks the first `n` bytes of the window read.
    #[inline]
    pub fn consume(&mut self, n: usize) {
        debug_assert!(n <= self.window().len());
        self.pos += n;
    }

    /// Consumes the first `n` bytes of the window and returns where they are in the
    /// backing store (valid until the next [`Input::fill`]).
    #[inline]
    pub fn take_range(&mut self, n: usize) -> Range<usize> {
        let start = self.pos;
        self.consume(n);
        start..start + n
    }

    /// Consumes and returns the first `n` bytes of the window.
    #[inline]
    pub fn take(&mut self, n: usize) -> &[u8] {
        let r = self.take_range(n);
        self.slice(r)
    }

    /// Bytes of the backing store from [`Input::take_range`].
    #[inline]
    pub fn slice(&self, r: Range<usize>) -> &[u8] {
        match &self.source {
            Source::Memory(s) => &s[r],
            Source::Reader(_) => &self.buf[r],
        }
    }

    /// File offset of the window's first byte.
    #[inline]
    pub fn offset(&self) -> u64 {
        self.base + self.pos as u64
    }

    /// Bytes left from the window's start to the end of the file, when the length is
    /// known.
    pub fn bytes_left(&self) -> Option<u64> {
        self.len.map(|l| l.saturating_sub(self.offset()))
    }

    /// The file's total length when known, else a guess at it.
    pub fn len_hint(&self) -> Option<u64> {
        self.len_hint
    }

    /// Reads and drops the rest of the file; returns how many bytes it held and
    /// whether any was not ASCII whitespace.
    pub fn drain(&mut self) -> Result<(u64, bool), MeshError> {
        let (mut n, mut junk) = (0u64, false);
        loop {
            self.fill(CHUNK)?;
            let w = self.window();
            if w.is_empty() {
                return Ok((n, junk));
            }
            junk = junk || w.iter().any(|b| !b.is_ascii_whitespace());
            n += w.len() as u64;
            let len = w.len();
            self.consume(len);
        }
    }
}

/// The [`MeshError`] a reader's error carries, else [`MeshError::Io`].
fn read_error(e: std::io::Error) -> MeshError {
    match e
        .get_ref()
        .and_then(|inner| inner.downcast_ref::<MeshError>())
    {
        Some(mesh_error) => mesh_error.clone(),
        None => MeshError::Io { msg: e.to_string() },
    }
}

/// A reader that hands out at most 3 bytes per call, so that windows end everywhere.
#[cfg(test)]
pub(crate) struct Trickle<'a>(pub &'a [u8]);

#[cfg(test)]
impl Read for Trickle<'_> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let n = out.len().min(3).min(self.0.len());
        out[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trickling_reader_fills_the_window_it_is_asked_for() {
        let data: Vec<u8> = (0..=255u8).cycle().take(1000).collect();
        let mut input = Input::from_reader(Trickle(&data), None, None);
        input.fill(10).unwrap();
        assert!(input.window().len() >= 10);
        assert_eq!(input.take(4), &data[..4]);
        assert_eq!(input.offset(), 4);
        input.fill(900).unwrap();
        assert_eq!(&input.window()[..900], &data[4..904]);
        input.consume(900);
        input.fill(1000).unwrap();
        assert!(input.is_eof());
        assert_eq!(input.window(), &data[904..]);
        assert_eq!(input.drain().unwrap(), (96, true));
        assert!(input.window().is_empty());
        assert_eq!(input.offset(), 1000);
    }

    #[test]
    fn memory_input_knows_its_length() {
        let mut input = Input::from_slice(b"  \n abc");
        assert_eq!(input.bytes_left(), Some(7));
        input.consume(3);
        assert_eq!(input.bytes_left(), Some(4));
        assert_eq!(input.drain().unwrap(), (4, true));
    }

    #[test]
    fn reader_errors_keep_a_mesh_error() {
        struct Failing;
        impl Read for Failing {
            fn read(&mut self, _: &mut [u8]) -> std::io::Result<usize> {
                Err(std::io::Error::other(MeshError::Empty))
            }
        }
        let mut input = Input::from_reader(Failing, None, None);
        assert_eq!(input.fill(1), Err(MeshError::Empty));
    }
}
