//! Reading a text file in parts and line-aligned pieces straight from the file (`pread`), so that its text is
//! never held whole beside what is parsed from it: the DOT CSV reader ([`super::dot::read`]) and the Qualisys
//! TSV reader ([`super::qtm::read_with_options`]) read their bodies this way on the thread pool. A piece holds
//! the lines that *start* in its byte range; together the pieces of a body hold every line exactly once.

/// The bytes a block reader reads first for the preamble and the header (they must be in it).
pub(crate) const HEAD_BYTES: usize = 1 << 17;

/// The longest line read in pieces, bytes (a longer one sends the file to the reader of the whole text).
pub(crate) const MAX_LINE_BYTES: usize = 1 << 20;

/// The start of a file read in blocks: its first [`HEAD_BYTES`] (all of a shorter file).
pub(crate) struct Head {
    /// The bytes read.
    pub buf: Vec<u8>,
    /// 3 after a UTF-8 byte-order mark, else 0: where the text starts in `buf`.
    pub off: usize,
    /// The end of the last whole line in `buf` (its length when the file ends there).
    pub end: usize,
    /// The file's length, bytes.
    pub len: usize,
    /// The file's last byte (`\n` when it ends in a newline).
    pub last_byte: u8,
}

impl Head {
    /// The whole lines of the head, without a byte-order mark.
    pub(crate) fn text(&self) -> &[u8] {
        &self.buf[self.off..self.end]
    }
}

/// Read the [`Head`] of `f`. `None` for an empty file, a folder, a read error, or a head with no line end in
/// a file longer than it.
pub(crate) fn read_head(f: &std::fs::File) -> Option<Head> {
    let meta = f.metadata().ok()?;
    let len = usize::try_from(meta.len()).ok()?;
    if len == 0 || !meta.is_file() {
        return None;
    }
    let mut last = [0u8; 1];
    (read_at(f, &mut last, len - 1)? == 1).then_some(())?;
    let mut buf = vec![0u8; len.min(HEAD_BYTES)];
    (read_at(f, &mut buf, 0)? == buf.len()).then_some(())?;
    let off = if buf.starts_with(b"\xEF\xBB\xBF") { 3 } else { 0 };
    let end = if buf.len() == len { buf.len() } else { off + buf.get(off..)?.iter().rposition(|&b| b == b'\n')? + 1 };
    Some(Head { buf, off, end, len, last_byte: last[0] })
}

/// Read the lines of `f` from byte `body_off` (a line start) to its end in parts of `part` bytes (at least
/// [`HEAD_BYTES`]), each cut into line-aligned pieces that the thread pool reads and parses with `piece`
/// (one piece of a part under 256 KiB, else 4 per thread). Each part's results, in file order, go to
/// `take(acc, …)` while the next part is being read, so the in-order merge overlaps the reading. `None`
/// as soon as a read, a piece or `take` fails.
pub(crate) fn read_body<T: Send, A: Send>(
    f: &std::fs::File,
    body_off: usize,
    part: usize,
    piece: &(dyn Fn(&[u8]) -> Option<T> + Sync),
    acc: &mut A,
    take: &(dyn Fn(&mut A, Vec<T>) -> Option<()> + Sync),
) -> Option<()> {
    use rayon::prelude::*;
    let len = usize::try_from(f.metadata().ok()?.len()).ok()?;
    let part = part.max(HEAD_BYTES);
    let threads = rayon::current_num_threads();
    let (mut a, mut pending): (usize, Vec<T>) = (body_off, Vec::new());
    loop {
        let b = (a + part).min(len);
        let n = match b - a {
            0 => 0,
            k if k < 1 << 18 => 1,
            _ => 4 * threads,
        };
        let step = (b - a).div_ceil(n.max(1));
        let (taken, read) = rayon::join(
            || take(acc, std::mem::take(&mut pending)),
            || {
                (0..n)
                    .into_par_iter()
                    .map(|k| {
                        let pa = a + k * step;
                        let pb = (pa + step).min(b);
                        read_piece(f, pa, pb, pa == body_off, len, piece)
                    })
                    .collect::<Option<Vec<T>>>()
            },
        );
        taken?;
        pending = read?;
        if n == 0 {
            return Some(());
        }
        a = b;
    }
}

thread_local! {
    /// The bytes of the piece [`read_piece`] reads on this thread (kept: no fresh pages for every piece).
    static PIECE: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// The lines of the file `f` (`len` bytes) that start in `pa..pb`, read from the file, checked to be UTF-8
/// and given to `read` (whole lines; nothing when no line starts there). `first`: `pa` is a line start (the
/// body's first byte). `None`: the file could not be read, is not UTF-8 there, a line is longer than
/// [`MAX_LINE_BYTES`], or `read` refused the lines.
pub(crate) fn read_piece<T>(
    f: &std::fs::File,
    pa: usize,
    pb: usize,
    first: bool,
    len: usize,
    read: &dyn Fn(&[u8]) -> Option<T>,
) -> Option<T> {
    if pa >= pb {
        return read(&[]);
    }
    PIECE.with_borrow_mut(|buf| {
        // From the byte before `pa` (a `\n` there makes `pa` a line start) to a little past `pb`. The first
        // line starting in `pa..pb` is after the first `\n` in `pa - 1..pb - 1`.
        let from = if first { pa } else { pa - 1 };
        let mut to = (pb + 4096).min(len);
        buf.resize(to - from, 0);
        (read_at(f, buf, from)? == buf.len()).then_some(())?;
        let start = if first {
            0
        } else {
            match buf[..pb - 1 - from].iter().position(|&c| c == b'\n') {
                Some(p) => p + 1,
                None => return read(&[]),
            }
        };
        // The last line starting before `pb` ends at the first `\n` from `pb - 1` on (or at the file's end).
        let mut seek = (pb - 1 - from).max(start);
        let end = loop {
            if let Some(q) = buf[seek..].iter().position(|&c| c == b'\n') {
                break seek + q + 1;
            }
            if to == len {
                break buf.len();
            }
            if to - pb > MAX_LINE_BYTES {
                return None;
            }
            seek = buf.len();
            let more = (to - from).min(len - to);
            buf.resize(to - from + more, 0);
            (read_at(f, &mut buf[seek..], to)? == more).then_some(())?;
            to += more;
        };
        let lines = &buf[start..end];
        std::str::from_utf8(lines).ok()?;
        read(lines)
    })
}

/// Read from `f` at byte `at` into `buf` until it is full or the file ends: the bytes read.
pub(crate) fn read_at(f: &std::fs::File, buf: &mut [u8], at: usize) -> Option<usize> {
    #[cfg(unix)]
    use std::os::unix::fs::FileExt;
    #[cfg(windows)]
    use std::os::windows::fs::FileExt;
    let mut filled = 0;
    while filled < buf.len() {
        #[cfg(unix)]
        let r = f.read_at(&mut buf[filled..], (at + filled) as u64);
        #[cfg(windows)]
        let r = f.seek_read(&mut buf[filled..], (at + filled) as u64);
        #[cfg(not(any(unix, windows)))]
        let r: std::io::Result<usize> = Err(std::io::ErrorKind::Unsupported.into());
        match r {
            Ok(0) => break,
            Ok(k) => filled += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(_) => return None,
        }
    }
    Some(filled)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_hold_every_line_once() {
        // Any cut of the body into pieces gives back the body, each line in the piece where it starts:
        // cuts at every byte (line starts, line ends, `\r`, blank lines), the file with and without a
        // final newline, lines longer than the 4 KiB read past a piece's end.
        let dir = tempfile::tempdir().unwrap();
        let mut body = String::new();
        for k in 0..40 {
            body.push_str(&format!("{k}, {}\n", "7".repeat((k * 37) % 50)));
            if k % 9 == 0 {
                body.push_str("\n  \r\n");
            }
            if k == 20 {
                body.push_str(&format!("{}\r\n", "8".repeat(9000)));
            }
        }
        for text in [format!("head\n{body}"), format!("head\n{}", body.trim_end())] {
            let path = dir.path().join("p.csv");
            std::fs::write(&path, &text).unwrap();
            let f = std::fs::File::open(&path).unwrap();
            let (start, len) = (5, text.len());
            let copy = |b: &[u8]| Some(b.to_vec());
            let pieces = |cuts: &[usize]| -> Vec<u8> {
                let mut got = Vec::new();
                for w in cuts.windows(2) {
                    got.extend(read_piece(&f, w[0], w[1], w[0] == start, len, &copy).unwrap());
                }
                got
            };
            for c in start..=len {
                assert_eq!(pieces(&[start, c, len]), text.as_bytes()[start..], "cut at {c}");
            }
            // Pieces of 1, 2, 3, 50 and 301 bytes: most inside a line, many ending at a line's end.
            for w in [1, 2, 3, 50, 301] {
                let cuts: Vec<usize> = (start..len).step_by(w).chain([len]).collect();
                assert_eq!(pieces(&cuts), text.as_bytes()[start..], "pieces of {w} B");
            }
            let mut seed = 7u64;
            for _ in 0..200 {
                let mut cuts = vec![start, len];
                for _ in 0..6 {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    cuts.push(start + (seed as usize) % (len - start));
                }
                cuts.sort_unstable();
                assert_eq!(pieces(&cuts), text.as_bytes()[start..], "cuts {cuts:?}");
            }
        }
        // A line longer than MAX_LINE_BYTES: no pieces (the caller reads the whole file).
        let path = dir.path().join("long.csv");
        std::fs::write(&path, format!("head\n1\n{}\n2\n", "9".repeat(MAX_LINE_BYTES + 5000))).unwrap();
        let f = std::fs::File::open(&path).unwrap();
        assert!(
            read_piece(&f, 5, 9, true, std::fs::metadata(&path).unwrap().len() as usize, &|b| Some(b.len())).is_none()
        );
    }
}
