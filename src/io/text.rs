//! Shared helpers of the text readers: decoding, line iteration with 1-based line numbers, field splitting
//! that keeps byte offsets (for 1-based column numbers in error messages), and number parsing without
//! allocating a `String` per field.

use crate::error::{Error, Result};
use std::borrow::Cow;
use std::path::Path;

/// A decoded text file.
pub(crate) struct Text<'a> {
    /// The text without a leading UTF-8 byte-order mark.
    pub text: Cow<'a, str>,
    /// The file started with a UTF-8 BOM.
    pub had_bom: bool,
    /// The file was not valid UTF-8 and was decoded lossily (invalid bytes became U+FFFD).
    pub lossy: bool,
    /// At least one line ended in CRLF.
    pub crlf: bool,
    /// The last line has no final newline.
    pub no_final_newline: bool,
}

/// Decode file bytes: strip a UTF-8 BOM, decode UTF-8 (lossily if needed). An empty (or whitespace-only)
/// file is an error naming the file.
pub(crate) fn decode<'a>(path: &Path, bytes: &'a [u8]) -> Result<Text<'a>> {
    let (body, had_bom) = match bytes.strip_prefix(b"\xEF\xBB\xBF") {
        Some(rest) => (rest, true),
        None => (bytes, false),
    };
    if body.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(Error::parse(path, 1, 1, "the file is empty: expected a header row and data rows"));
    }
    let (text, lossy) = match std::str::from_utf8(body) {
        Ok(s) => (Cow::Borrowed(s), false),
        Err(_) => (String::from_utf8_lossy(body), true),
    };
    let crlf = has_crlf(text.as_bytes());
    let no_final_newline = !text.ends_with('\n');
    Ok(Text { text, had_bom, lossy, crlf, no_final_newline })
}

/// Whether a `\r\n` starts within the first 64 KiB of `b` (how [`decode`] sets [`Text::crlf`]).
pub(crate) fn has_crlf(b: &[u8]) -> bool {
    b.windows(2).take(1 << 16).any(|w| w == b"\r\n")
}

/// Lines of a text with 1-based line numbers, line terminators (`\n`, `\r\n`) removed.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let body = text.strip_suffix('\n').unwrap_or(text);
    body.split('\n').enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
}

/// Split `line` at `sep`, trimming spaces and tabs around every field (not the separator itself).
/// Each field comes with its byte offset in the line (of the trimmed start). Reuses `out`.
pub(crate) fn split_fields<'a>(line: &'a str, sep: u8, out: &mut Vec<(usize, &'a str)>) {
    out.clear();
    let bytes = line.as_bytes();
    let mut start = 0usize;
    loop {
        let end = match bytes[start..].iter().position(|&b| b == sep) {
            Some(p) => start + p,
            None => bytes.len(),
        };
        // Trim ASCII spaces (and tabs when they are not the separator) on both ends.
        let mut s = start;
        let mut e = end;
        while s < e && is_pad(bytes[s], sep) {
            s += 1;
        }
        while e > s && is_pad(bytes[e - 1], sep) {
            e -= 1;
        }
        // `s..e` lies on ASCII boundaries, so the slice is valid UTF-8.
        out.push((s, &line[s..e]));
        if end == bytes.len() {
            break;
        }
        start = end + 1;
    }
}

#[inline]
fn is_pad(b: u8, sep: u8) -> bool {
    b != sep && (b == b' ' || b == b'\t' || b == b'\r')
}

/// 1-based character column of byte offset `byte` in `line`.
pub(crate) fn column_of(line: &str, byte: usize) -> usize {
    let byte = byte.min(line.len());
    let mut b = byte;
    while b > 0 && !line.is_char_boundary(b) {
        b -= 1;
    }
    line[..b].chars().count() + 1
}

/// Parse a decimal or scientific number (`4.77E-5`, Java's `1.0E-4`). Accepts `NaN`/`inf` as Rust does.
#[inline]
pub(crate) fn parse_f64(s: &str) -> Option<f64> {
    fast_decimal(s.as_bytes()).or_else(|| s.parse::<f64>().ok())
}

/// Fast path for plain decimals (`-1234.567`): with at most 15 significant digits and 15 decimals the
/// mantissa and the power of ten are exact in f64, so one division gives the correctly rounded value
/// (the same as `str::parse`). Anything else (exponents, NaN, long digit strings) returns `None`.
#[inline]
fn fast_decimal(b: &[u8]) -> Option<f64> {
    const POW10: [f64; 16] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15];
    let (neg, digits) = match b.first()? {
        b'-' => (true, &b[1..]),
        b'+' => (false, &b[1..]),
        _ => (false, b),
    };
    if digits.is_empty() || digits.len() > 17 {
        return None;
    }
    let mut mant: u64 = 0;
    let mut n_digits = 0usize;
    let mut frac: Option<usize> = None;
    for &c in digits {
        match c {
            b'0'..=b'9' => {
                mant = mant * 10 + (c - b'0') as u64;
                n_digits += 1;
                if let Some(f) = frac.as_mut() {
                    *f += 1;
                }
            }
            b'.' if frac.is_none() => frac = Some(0),
            _ => return None,
        }
    }
    let f = frac.unwrap_or(0);
    if n_digits == 0 || n_digits > 15 || f > 15 {
        return None;
    }
    let v = mant as f64 / POW10[f];
    Some(if neg { -v } else { v })
}

/// Number of leading ASCII digits in the 8 bytes of `chunk` (first byte in the lowest bits), and their
/// digit values (`byte - b'0'`, valid for those leading bytes only).
#[inline(always)]
fn leading_digits(chunk: u64) -> (usize, u64) {
    let sub = chunk.wrapping_sub(0x3030_3030_3030_3030);
    // A byte's high bit is set where it is below b'0' (the subtraction borrows) or above b'9' (the addition
    // reaches 0x80). Borrows and carries only move to higher bytes, so the lowest flagged byte is exactly the
    // first non-digit.
    let flags = (chunk.wrapping_add(0x4646_4646_4646_4646) | sub) & 0x8080_8080_8080_8080;
    ((flags.trailing_zeros() / 8) as usize, sub)
}

/// The value of `k` (1..=8) digit values in the lowest bytes of `d` (first digit lowest).
#[inline(always)]
fn digits_value(d: u64, k: usize) -> u64 {
    // Move the k digits to the top; the bytes below become leading zeros of an eight-digit number.
    let mut v = d << (8 * (8 - k));
    v = v.wrapping_mul(10).wrapping_add(v >> 8);
    let lo = (v & 0x0000_00FF_0000_00FF).wrapping_mul(100 + (1_000_000 << 32));
    let hi = ((v >> 16) & 0x0000_00FF_0000_00FF).wrapping_mul(1 + (10_000 << 32));
    lo.wrapping_add(hi) >> 32
}

/// Read a plain decimal (`-123.456`: optional `-`, digits, optional `.` and digits; at most 15 digits in all
/// and 15 decimals) starting at byte `p` of `b`, or nothing (an empty cell, NaN). Returns the value and the
/// position of the first byte after it, which the caller checks is a separator or a line end. The value is
/// exactly what `str::parse::<f64>` gives: the mantissa and the power of ten are exact in f64, so one
/// division rounds correctly. `None` for what this path does not read (a lone `-` or `.`, more digits, a
/// digit string that goes on); callers then read the row field by field for their exact error messages.
#[inline(always)]
pub(crate) fn decimal_at(b: &[u8], mut p: usize) -> Option<(f64, usize)> {
    const POW10: [f64; 16] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15];
    let n = b.len();
    let neg = p < n && b[p] == b'-';
    p += neg as usize;
    // The common short cell (`841.471`, `-12.5`, `300`): digits, dot and digits within eight bytes, read with
    // one load and no loop.
    if let Some(c) = b.get(p..p + 8) {
        if let Some((v, len)) = short_decimal(u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])) {
            if len < 8 || !b.get(p + 8).is_some_and(|x| x.is_ascii_digit()) {
                return Some((if neg { -v } else { v }, p + len));
            }
        }
    }
    let int_start = p;
    let mut mant = digits_at(b, &mut p, 0);
    let n_int = p - int_start;
    let dot = p < n && b[p] == b'.';
    let mut n_frac = 0usize;
    if dot {
        p += 1;
        let frac_start = p;
        mant = digits_at(b, &mut p, mant);
        n_frac = p - frac_start;
    }
    let n_digits = n_int + n_frac;
    if n_digits == 0 {
        return if neg || dot { None } else { Some((f64::NAN, p)) };
    }
    if n_digits > 15 || (p < n && b[p].is_ascii_digit()) {
        return None;
    }
    // `mant < 10^15` fits an i64, whose conversion is one instruction (u64 needs several).
    let v = (mant as i64) as f64 / POW10[n_frac];
    Some((if neg { -v } else { v }, p))
}

/// A plain unsigned decimal (`841.471`, `300`, `5.`, `.5`) at the start of the eight bytes `chunk` (first
/// byte lowest) that ends inside them or exactly at their end: its value and length in bytes. `None` when
/// the chunk starts otherwise or holds no digit. Exact (at most 7 digits, so mantissa and power of ten are
/// exact in f64).
#[inline(always)]
fn short_decimal(chunk: u64) -> Option<(f64, usize)> {
    const POW10: [f64; 8] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7];
    let (k_int, d) = leading_digits(chunk);
    if k_int == 8 {
        return None;
    }
    if (chunk >> (8 * k_int)) as u8 != b'.' {
        return (k_int > 0).then(|| (digits_value(d & ((1u64 << (8 * k_int)) - 1), k_int) as f64, k_int));
    }
    // Read the dot as a `0` so the digits run on, then move the digits after it down one byte.
    let dot = 2u64 << (8 * k_int);
    let (k_end, d) = leading_digits(chunk.wrapping_add(dot));
    let n_digits = k_end - 1;
    if n_digits == 0 {
        return None;
    }
    let below = (1u64 << (8 * k_int)) - 1;
    let squeezed = (d & below) | ((d >> 8) & !below);
    Some((digits_value(squeezed, n_digits) as f64 / POW10[k_end - k_int - 1], k_end))
}

/// Accumulate the ASCII digits at `*p` into `mant` (eight at a time while eight bytes are left), at most
/// 16 of them; `*p` moves past them.
#[inline(always)]
fn digits_at(b: &[u8], p: &mut usize, mut mant: u64) -> u64 {
    const POW10_U: [u64; 9] = [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000, 100_000_000];
    let start = *p;
    loop {
        match b.get(*p..*p + 8) {
            Some(c) => {
                let (k, d) = leading_digits(u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]));
                if k == 0 {
                    return mant;
                }
                mant = mant.wrapping_mul(POW10_U[k]).wrapping_add(digits_value(d, k));
                *p += k;
                if k < 8 || *p - start > 8 {
                    return mant;
                }
            }
            None => {
                while *p < b.len() && b[*p].is_ascii_digit() && *p - start <= 16 {
                    mant = mant.wrapping_mul(10).wrapping_add((b[*p] - b'0') as u64);
                    *p += 1;
                }
                return mant;
            }
        }
    }
}

/// A plain whole number (ASCII digits only, at most 15) at byte `p` of `b`: the value and the position after it.
#[inline(always)]
pub(crate) fn whole_at(b: &[u8], p: usize) -> Option<(i64, usize)> {
    let mut q = p;
    let v = digits_at(b, &mut q, 0);
    if q == p || q - p > 15 || (q < b.len() && b[q].is_ascii_digit()) {
        return None;
    }
    Some((v as i64, q))
}

/// Split `b` into about `n` pieces of whole lines: each range but the last ends just after a `\n`.
pub(crate) fn line_chunks(b: &[u8], n: usize) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::with_capacity(n.max(1));
    let step = b.len() / n.max(1) + 1;
    let mut start = 0;
    while start < b.len() {
        let target = (start + step).min(b.len());
        let end = match b[target..].iter().position(|&c| c == b'\n') {
            Some(k) => target + k + 1,
            None => b.len(),
        };
        out.push(start..end);
        start = end;
    }
    out
}

/// An unsigned integer (ASCII digits, leading zeros allowed) at byte `p` of `b`: the value and the position
/// after it, as [`parse_u64`] reads the cell. `None` without a digit or when it overflows u64.
#[inline]
pub(crate) fn uint_at(b: &[u8], p: usize) -> Option<(u64, usize)> {
    let mut q = p;
    let mut v: u64 = 0;
    while q < b.len() && b[q].is_ascii_digit() {
        v = v.checked_mul(10)?.checked_add((b[q] - b'0') as u64)?;
        q += 1;
    }
    (q > p).then_some((v, q))
}

/// A decimal or scientific number (`0.42926186323165894`, `-2.0E-4`, `1.0`) at byte `p` of `b`, correctly
/// rounded like `str::parse::<f64>` (Eisel–Lemire, `fast-float2`): the value and the position after it.
/// The caller checks that a separator or the line end follows, and that the value is finite.
#[inline]
pub(crate) fn float_at(b: &[u8], p: usize) -> Option<(f64, usize)> {
    // The digits, dot, sign and exponent characters std accepts; `inf`/`nan` are left to the slow path.
    let first = *b.get(p)?;
    if !(first.is_ascii_digit() || first == b'-' || first == b'.' || first == b'+') {
        return None;
    }
    let (v, n) = fast_float2::parse_partial::<f64, _>(&b[p..]).ok()?;
    Some((v, p + n))
}

/// Lines of a text with 1-based numbers, terminators (`\n`, `\r\n`) removed, like [`lines`], but it also
/// tells the byte offset of the next line so a reader can parse rows straight from the text and skip them.
pub(crate) struct LineCursor<'a> {
    text: &'a str,
    pos: usize,
    /// Number of the last line returned (0 before the first).
    ln: usize,
}

impl<'a> LineCursor<'a> {
    pub(crate) fn new(text: &'a str) -> Self {
        LineCursor { text, pos: 0, ln: 0 }
    }

    /// Byte offset of the next line; `text.len()` at the end.
    pub(crate) fn pos(&self) -> usize {
        self.pos
    }

    /// Number of the last line returned or skipped (0 before the first).
    pub(crate) fn line_number(&self) -> usize {
        self.ln
    }

    /// The next line without moving on.
    pub(crate) fn peek(&self) -> Option<(usize, &'a str)> {
        self.line_at(self.pos).map(|(l, _)| (self.ln + 1, l))
    }

    /// Move past one line that ends at byte `next` (the start of the line after it).
    pub(crate) fn skip_line_to(&mut self, next: usize) {
        debug_assert!(next > self.pos && next <= self.text.len());
        self.pos = next;
        self.ln += 1;
    }

    /// Move past `count` lines that end at byte `next` (the start of the line after them).
    pub(crate) fn skip_lines_to(&mut self, next: usize, count: usize) {
        debug_assert!(next >= self.pos && next <= self.text.len());
        self.pos = next;
        self.ln += count;
    }

    fn line_at(&self, pos: usize) -> Option<(&'a str, usize)> {
        if pos >= self.text.len() {
            return None;
        }
        let rest = &self.text[pos..];
        let (line, next) = match rest.as_bytes().iter().position(|&c| c == b'\n') {
            Some(k) => (&rest[..k], pos + k + 1),
            None => (rest, self.text.len()),
        };
        Some((line.strip_suffix('\r').unwrap_or(line), next))
    }
}

impl<'a> Iterator for LineCursor<'a> {
    type Item = (usize, &'a str);
    fn next(&mut self) -> Option<Self::Item> {
        let (line, next) = self.line_at(self.pos)?;
        self.pos = next;
        self.ln += 1;
        Some((self.ln, line))
    }
}

/// Parse an unsigned integer (leading zeros allowed, as in MT Manager's `00472`).
#[inline]
pub(crate) fn parse_u64(s: &str) -> Option<u64> {
    if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    s.parse::<u64>().ok()
}

/// Show a cell in a message: quoted, shortened to 40 characters.
pub(crate) fn show(s: &str) -> String {
    let short: String = s.chars().take(40).collect();
    if short.len() < s.len() {
        format!("`{short}…`")
    } else {
        format!("`{short}`")
    }
}

/// The leading number of a text like `60Hz`, `100.0Hz`, ` 120 Hz`.
pub(crate) fn leading_number(s: &str) -> Option<f64> {
    let s = s.trim();
    let end = s.find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == '+')).unwrap_or(s.len());
    s[..end].parse::<f64>().ok()
}

/// Median of a slice (copied and sorted; NaNs last). `None` when empty.
pub(crate) fn median(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

/// [`median`] without the copy: reorders `values` (a selection, not a sort; the same value).
pub(crate) fn median_in_place(values: &mut [f64]) -> Option<f64> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let (lower, mid, _) = values.select_nth_unstable_by(n / 2, |a, b| a.total_cmp(b));
    let mid = *mid;
    Some(if n % 2 == 1 {
        mid
    } else {
        let below = lower.iter().copied().max_by(|a, b| a.total_cmp(b)).unwrap_or(mid);
        0.5 * (below + mid)
    })
}

/// 1-based (line, column) of byte offset `at` in `text` (columns count characters).
pub(crate) fn line_col(text: &str, at: usize) -> (usize, usize) {
    let mut b = at.min(text.len());
    while b > 0 && !text.is_char_boundary(b) {
        b -= 1;
    }
    let before = &text[..b];
    let line = before.bytes().filter(|&c| c == b'\n').count() + 1;
    let line_start = before.rfind('\n').map(|p| p + 1).unwrap_or(0);
    (line, before[line_start..].chars().count() + 1)
}

/// The UTF-8 text of a small TOML file (a BOM dropped); `what` names the file in the error
/// (`the manifest`), which points at the first invalid byte.
pub(crate) fn toml_text<'a>(path: &Path, bytes: &'a [u8], what: &str) -> Result<&'a str> {
    std::str::from_utf8(bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)).map_err(|e| {
        let (l, c) = line_col(&String::from_utf8_lossy(bytes), e.valid_up_to());
        Error::parse(path, l, c, format!("{what} is not valid UTF-8 text"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_trims_and_keeps_offsets() {
        let mut v = Vec::new();
        split_fields("1, 2.5 ,x,", b',', &mut v);
        assert_eq!(v, vec![(0, "1"), (3, "2.5"), (8, "x"), (10, "")]);
        split_fields("a b\t c\t", b'\t', &mut v);
        assert_eq!(v, vec![(0, "a b"), (5, "c"), (7, "")]);
    }

    #[test]
    fn columns_count_characters() {
        assert_eq!(column_of("©,x", 3), 3);
        assert_eq!(column_of("abc", 0), 1);
    }

    #[test]
    fn lines_strip_crlf_and_final_newline() {
        let v: Vec<_> = lines("a\r\nb\n").collect();
        assert_eq!(v, vec![(1, "a"), (2, "b")]);
        let v: Vec<_> = lines("a\nb").collect();
        assert_eq!(v, vec![(1, "a"), (2, "b")]);
    }

    #[test]
    fn fast_decimal_matches_std() {
        for t in [
            "0",
            "-0",
            "1",
            "-1.5",
            "1440.857",
            "0.00833",
            "-535.172",
            "4294967295",
            "0.482713",
            "-0.706381",
            "179.99850463867188",
            "0.00000000000000",
            "123456789012345",
            ".5",
            "5.",
            "+2.25",
            "-9.65323448181152",
        ] {
            let want: f64 = t.parse().unwrap();
            let got = parse_f64(t).unwrap();
            assert_eq!(got.to_bits(), want.to_bits(), "{t}");
        }
        for t in ["", "-", ".", "1.2.3", "1e5x", "abc", "--1"] {
            assert_eq!(parse_f64(t), t.parse::<f64>().ok(), "{t}");
        }
        assert_eq!(fast_decimal(b"4.77E-5"), None);
    }

    #[test]
    fn decimals_match_std() {
        let cells = [
            "0",
            "-0",
            "1",
            "-1.5",
            "841.471",
            "-84.147",
            "12345678",
            "123456789",
            "1234567890123456",
            "123456789012345",
            "0.000",
            "-0.000",
            "0.12345678",
            "0.123456789012345",
            "0.1234567890123456",
            "99999999.9999999",
            "00000000000000001",
            "5.",
            ".5",
            "-.5",
            "7.25",
            "1e5",
            "1.5e3",
            "NaN",
            " 1",
            "1 ",
            "-",
            ".",
            "+1",
            "1.2.3",
            "12345678.12345678",
            "\u{e9}1",
            "18446744073709551616",
            "",
            "123456781234567812345678",
        ];
        for c in cells {
            for tail in ["", "\t", "\t9", "\t\t", "\n1234567890", "\tabcdefghijkl", "\r\n"] {
                let line = format!("{c}{tail}");
                let b = line.as_bytes();
                // What a reader accepts: the number, then a separator, a line end or the end of the text.
                let got = decimal_at(b, 0).filter(|&(_, q)| q == b.len() || matches!(b[q], b'\t' | b'\r' | b'\n'));
                let want: Option<f64> = if c.is_empty() {
                    Some(f64::NAN)
                } else if c.bytes().all(|b| b.is_ascii_digit() || b == b'.' || b == b'-') {
                    c.parse::<f64>().ok()
                } else {
                    None
                };
                match (got, want) {
                    (Some((g, q)), Some(w)) => {
                        assert_eq!(g.to_bits(), w.to_bits(), "{line:?}");
                        assert_eq!(q, c.len(), "{line:?}");
                    }
                    // The fast path may decline (long digit strings, `5.`), never accept something std rejects.
                    (None, _) => {}
                    (Some((g, _)), None) => panic!("{line:?}: accepted as {g}"),
                }
            }
        }
        // Everything up to 15 digits with a dot somewhere is accepted, with std's bits.
        let mut seed = 12345u64;
        for _ in 0..20000 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let n = 1 + (seed % 15) as usize;
            let digits: String = (0..n).map(|k| char::from(b'0' + ((seed >> (k * 4)) % 10) as u8)).collect();
            let at = ((seed >> 60) as usize) % (n + 1);
            let c = if at == n { digits.clone() } else { format!("{}.{}", &digits[..at], &digits[at..]) };
            let c = if seed & 1 == 1 { format!("-{c}") } else { c };
            for tail in ["\t1.0\t2.0", "", "\n"] {
                let line = format!("{c}{tail}");
                let (got, q) = decimal_at(line.as_bytes(), 0).unwrap_or_else(|| panic!("{c}"));
                assert_eq!(got.to_bits(), c.parse::<f64>().unwrap().to_bits(), "{c}");
                assert_eq!(q, c.len());
            }
        }
        assert_eq!(whole_at(b"123\t", 0), Some((123, 3)));
        assert_eq!(whole_at(b"x", 0), None);
        assert_eq!(whole_at(b"1234567890123456", 0), None);
        assert_eq!(whole_at(b"99999999999999999999999", 0), None);
    }

    #[test]
    fn float_at_reads_what_std_reads() {
        // Random cells of the characters numbers are made of: where the whole cell is taken (the number runs
        // to its end), the value has std's bits; where std accepts a finite value, float_at takes all of it.
        let alphabet = b"0123456789.eE+-";
        let mut seed = 99u64;
        for _ in 0..200_000 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let len = 1 + (seed % 22) as usize;
            let cell: Vec<u8> = (0..len).map(|k| alphabet[((seed >> (k * 3 % 60)) as usize + k) % 15]).collect();
            let c = std::str::from_utf8(&cell).unwrap();
            let std = c.parse::<f64>().ok();
            let got = float_at(&cell, 0).filter(|&(_, e)| e == cell.len()).map(|(v, _)| v);
            match (got, std) {
                (Some(g), Some(w)) => assert_eq!(g.to_bits(), w.to_bits(), "{c}"),
                (Some(g), None) => panic!("{c}: taken as {g}, std rejects it"),
                (None, Some(w)) if w.is_finite() => panic!("{c}: std reads {w}, float_at does not"),
                _ => {}
            }
        }
        for c in ["0.42926186323165894", "-2.0000000949949026E-4", "1.0", "1.0E7", "+.5", "5.", "1e-400", "1e400"] {
            let (v, e) = float_at(c.as_bytes(), 0).unwrap();
            assert_eq!((v.to_bits(), e), (c.parse::<f64>().unwrap().to_bits(), c.len()), "{c}");
        }
        for c in ["inf", "NaN", "", " 1", "x"] {
            assert!(float_at(c.as_bytes(), 0).is_none(), "{c}");
        }
        assert_eq!(uint_at(b"00472,", 0), Some((472, 5)));
        assert_eq!(uint_at(b"18446744073709551616", 0), None);
        assert_eq!(uint_at(b",", 0), None);
    }

    #[test]
    fn chunks_are_whole_lines() {
        let t = b"a\nbb\n\nccc\ndddd";
        for n in 1..8 {
            let c = line_chunks(t, n);
            assert_eq!(c.first().unwrap().start, 0);
            assert_eq!(c.last().unwrap().end, t.len());
            for w in c.windows(2) {
                assert_eq!(w[0].end, w[1].start);
                assert_eq!(t[w[0].end - 1], b'\n');
            }
        }
        assert!(line_chunks(b"", 4).is_empty());
        for v in [vec![3.0, 1.0, 2.0], vec![4.0, 1.0, 3.0, 2.0], vec![-0.0, 0.0], vec![5.0]] {
            assert_eq!(median_in_place(&mut v.clone()).map(f64::to_bits), median(&v).map(f64::to_bits));
        }
    }

    #[test]
    fn line_cursor_is_lines_with_offsets() {
        for t in ["a\r\nb\n", "a\nb", "\n\nx\r\n\r\n", "one", "a\rb\n"] {
            let want: Vec<_> = lines(t).filter(|(_, l)| !l.is_empty()).collect();
            let got: Vec<_> = LineCursor::new(t).filter(|(_, l)| !l.is_empty()).collect();
            assert_eq!(got, want, "{t:?}");
        }
        let mut c = LineCursor::new("h\n1\t2\nz");
        assert_eq!(c.next(), Some((1, "h")));
        assert_eq!(c.pos(), 2);
        c.skip_line_to(6);
        assert_eq!(c.peek(), Some((3, "z")));
        assert_eq!(c.next(), Some((3, "z")));
        assert_eq!(c.next(), None);
    }

    #[test]
    fn numbers() {
        assert_eq!(parse_f64("4.77E-5"), Some(4.77e-5));
        assert_eq!(parse_u64("00472"), Some(472));
        assert_eq!(parse_u64("-1"), None);
        assert_eq!(leading_number("60Hz"), Some(60.0));
        assert_eq!(leading_number(" 100.0Hz"), Some(100.0));
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
    }
}
