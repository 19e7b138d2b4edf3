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
    let crlf = memchr_crlf(text.as_bytes());
    let no_final_newline = !text.ends_with('\n');
    Ok(Text { text, had_bom, lossy, crlf, no_final_newline })
}

fn memchr_crlf(b: &[u8]) -> bool {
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
    fn numbers() {
        assert_eq!(parse_f64("4.77E-5"), Some(4.77e-5));
        assert_eq!(parse_u64("00472"), Some(472));
        assert_eq!(parse_u64("-1"), None);
        assert_eq!(leading_number("60Hz"), Some(60.0));
        assert_eq!(leading_number(" 100.0Hz"), Some(100.0));
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
    }
}
