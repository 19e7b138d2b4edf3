//! Qualisys Track Manager TSV export (QTM 2014–2026): `KEY<TAB>value` header lines (all optional),
//! `EVENT` lines, `MARKER_NAMES` (names may contain spaces), optional `TRAJECTORY_TYPES`, the optional
//! `Frame<TAB>Time<TAB>M1 X…` column line (often with a trailing TAB), CRLF or LF.
//!
//! After reading: positions in metres, lab frame (the file's mm × 0.001); a marker is missing (`None`)
//! where the file writes `0 0 0`, an empty cell, `NaN` or `NA`; QTM's clock is `(Frame − 1) / FREQUENCY` s, and
//! times are counted from the first frame of the data like every recording's (the same for the usual export
//! that starts at frame 1; `metadata["first_frame"]` and `metadata["start_time_s"]` keep a later start).

use super::blocks;
use super::text::{self, column_of, parse_f64, show, Text};
use crate::error::{Error, Result};
use crate::model::{MarkerTrajectory, MocapEvent, MocapRecording, SourceInfo};
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::path::Path;

/// Format name shown to users.
pub const FORMAT: &str = "Qualisys TSV";

/// What to assume for a file that does not say it itself (a TSV exported without its header).
#[derive(Debug, Clone, Default)]
pub struct QtmOptions {
    /// Marker names, in column order. Override `MARKER_NAMES` if the file has it.
    pub marker_names: Option<Vec<String>>,
    /// Frame rate, Hz. Used when the file has no `FREQUENCY` line (overrides it if given).
    pub rate_hz: Option<f64>,
    /// Refuse an export cut short (`NO_OF_FRAMES` larger than the rows present, a last row cut in the
    /// middle). Without it such a file is read up to its last complete row and the recording carries a
    /// `warning.truncated` metadata entry (shown by `fpalab inspect`).
    pub strict: bool,
}

/// Read a QTM TSV export.
pub fn read(path: &Path) -> Result<MocapRecording> {
    read_with_options(path, &QtmOptions::default())
}

/// Read a QTM TSV export whose header lacks (or should not be trusted for) the marker names. The frame rate
/// still comes from the file (`FREQUENCY`, or the step of the `Time` column): a file exported without any
/// header has neither, and then this fails with an error that says how to pass the rate — use
/// [`read_headerless`] (or [`read_with_options`] with `rate_hz`), or on the command line
/// `fpalab inspect FILE --marker-names A,B,C --rate-hz 300`.
pub fn read_with_marker_names<S: AsRef<str>>(path: &Path, names: &[S]) -> Result<MocapRecording> {
    let opts = QtmOptions {
        marker_names: Some(names.iter().map(|s| s.as_ref().to_string()).collect()),
        rate_hz: None,
        strict: false,
    };
    read_with_options(path, &opts)
}

/// Read a QTM TSV exported without its header (the TSV export options off): no `MARKER_NAMES`, no
/// `FREQUENCY`, often no Frame/Time columns. The caller gives the marker names (in column order) and the
/// frame rate in Hz, as QTM showed them; the CLI equivalent is
/// `fpalab inspect FILE --marker-names A,B,C --rate-hz 300`.
pub fn read_headerless<S: AsRef<str>>(path: &Path, names: &[S], rate_hz: f64) -> Result<MocapRecording> {
    let opts = QtmOptions {
        marker_names: Some(names.iter().map(|s| s.as_ref().to_string()).collect()),
        rate_hz: Some(rate_hz),
        strict: false,
    };
    read_with_options(path, &opts)
}

/// Read a QTM TSV export with explicit marker names and/or rate. The file is read in parts of
/// [`BLOCK_BYTES`], each in line-aligned pieces read from the file and parsed on the thread pool
/// ([`super::blocks`]), so its text is never held whole beside the positions (an hour of 6 markers at 100 Hz is
/// 58 MB of text). A row that is not plain, or anything odd, sends the file to [`parse`] of the whole text, so
/// the recording, and every message with its line and column, are exactly [`parse`]'s.
pub fn read_with_options(path: &Path, opts: &QtmOptions) -> Result<MocapRecording> {
    if let Some(rec) = read_in_blocks(path, opts, BLOCK_BYTES) {
        return Ok(rec);
    }
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read the file: {e}")))?;
    parse(path, &bytes, opts)
}

/// The part size of [`read_with_options`], bytes: one part's rows are added in order while the next is read.
pub const BLOCK_BYTES: usize = 2 << 20;

/// [`read_with_options`] without the fallback: the header and column line from the first
/// [`blocks::HEAD_BYTES`], then the body in parts of `block` bytes, each read in line-aligned pieces on the
/// thread pool by [`fast_rows_chunk`] while the previous part's rows are appended. `None` when the data rows
/// do not start in the head, the file has no Frame column, a row is not plain (or blank), frames do not
/// increase, the text is not UTF-8, or any phase would give an error: [`parse`] then says exactly what.
fn read_in_blocks(path: &Path, opts: &QtmOptions, block: usize) -> Option<MocapRecording> {
    let f = std::fs::File::open(path).ok()?;
    let head = blocks::read_head(&f)?;
    let head_text = std::str::from_utf8(head.text()).ok()?;
    let mut rec = MocapRecording {
        source: SourceInfo { path: path.to_path_buf(), format: FORMAT.into(), dialect: Vec::new() },
        ..Default::default()
    };
    let mut lines = text::LineCursor::new(head_text);
    let mut fields: Vec<(usize, &str)> = Vec::with_capacity(64);
    let h = parse_header(path, &mut lines, &mut fields, &mut rec.metadata).ok()?;
    let c = parse_column_line(path, &mut lines, &mut fields).ok()?;
    let names = marker_names(path, opts, &h, &c).ok()?;
    let lead = match c.lead {
        Some(l @ (Lead::Frame | Lead::FrameTime)) => l,
        _ => return None,
    };
    // The first data row must start inside the head (a header longer than the head goes to `parse`).
    if lines.pos() >= head_text.len() {
        return None;
    }
    let first_data_line = lines.line_number() + 1;
    let n_markers = names.len();
    let body_off = head.off + lines.pos();
    let sample = &head_text.as_bytes()[lines.pos()..];
    // Rows expected from the head's line lengths (a wrong guess only costs a reallocation).
    let sample_lines = sample.iter().filter(|&&b| b == b'\n').count().max(1);
    let expected =
        ((head.len - body_off) as f64 * sample_lines as f64 / sample.len().max(1) as f64 * 1.01) as usize + 64;
    let reserve = h.n_frames_stated.map_or(expected, |(k, _)| k.min(2 * expected));
    let mut all = ParallelRows {
        frames: Vec::with_capacity(reserve),
        times: Vec::with_capacity(if lead == Lead::FrameTime { reserve } else { 0 }),
        positions: (0..n_markers).map(|_| Vec::with_capacity(reserve)).collect(),
        missing: 0,
    };
    let (crlf, had_bom) = (text::has_crlf(&head.buf[head.off..]), head.off > 0);
    drop(head);
    let piece = |lines: &[u8]| fast_rows_chunk(lines, lead, n_markers);
    let take = |all: &mut ParallelRows, chunks: Vec<ParallelRows>| -> Option<()> {
        for c in chunks {
            if let (Some(a), Some(b)) = (all.frames.last(), c.frames.first()) {
                if b <= a {
                    return None;
                }
            }
            all.frames.extend_from_slice(&c.frames);
            all.times.extend_from_slice(&c.times);
            for (a, p) in all.positions.iter_mut().zip(&c.positions) {
                a.extend_from_slice(p);
            }
            all.missing += c.missing;
        }
        Some(())
    };
    blocks::read_body(&f, body_off, block, &piece, &mut all, &take)?;
    if all.frames.is_empty() {
        return None;
    }
    let rows = Rows {
        frames: all.frames,
        file_times: all.times,
        positions: all.positions,
        missing_points: all.missing,
        first_data_line: Some(first_data_line),
        cut_last_row: None,
        lead: Some(lead),
    };
    finish(path, rec, h, &c, names, rows, opts, crlf, had_bom).ok()
}

/// The file's first line looks like a QTM TSV (header key or numeric TAB-separated data).
pub(crate) fn looks_like_qtm(text: &str) -> bool {
    let first = text.trim_start_matches('\u{feff}').lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    let key = first.split('\t').next().unwrap_or("").trim();
    (is_header_key(key) && first.contains('\t')) || key.eq_ignore_ascii_case("Frame")
}

fn is_header_key(s: &str) -> bool {
    // `NA` is a missing coordinate in a headerless export, not a key.
    s != "NA"
        && !s.is_empty()
        && s.as_bytes()[0].is_ascii_uppercase()
        && s.bytes().all(|b| b.is_ascii_uppercase() || b.is_ascii_digit() || b == b'_')
}

fn is_missing_text(s: &str) -> bool {
    s.is_empty()
        || s.eq_ignore_ascii_case("nan")
        || s.eq_ignore_ascii_case("na")
        || s.eq_ignore_ascii_case("-nan")
        || s.eq_ignore_ascii_case("null")
}

/// How the data columns start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Lead {
    None,
    Frame,
    FrameTime,
}

impl Lead {
    fn width(self) -> usize {
        match self {
            Lead::None => 0,
            Lead::Frame => 1,
            Lead::FrameTime => 2,
        }
    }
}

/// Parse QTM TSV bytes; `path` is used in messages only.
pub fn parse(path: &Path, bytes: &[u8], opts: &QtmOptions) -> Result<MocapRecording> {
    parse_impl(path, bytes, opts, true)
}

/// One data row read by the fast path: frame number, file time, positions in mm (NaN = empty cell).
struct FastRow {
    frame: i64,
    time_s: f64,
    mm: Vec<f64>,
}

/// Read the data row that starts at byte `start` of `b` when it holds only plain cells (the common case),
/// straight from the text without splitting it into fields. Returns the start of the next line, or `None`
/// when the row holds anything else (spaces, `NaN`, exponents, a wrong field count, frames that do not
/// increase, a blank line, …): the field-by-field path then reads it, with its exact error messages.
/// Kept out of line so its loop gets the registers to itself.
#[inline(never)]
fn fast_row(
    b: &[u8],
    start: usize,
    lead: Lead,
    n_markers: usize,
    prev_frame: Option<i64>,
    n_rows: usize,
    row: &mut FastRow,
) -> Option<usize> {
    let tab = |p: usize| -> Option<usize> { (b.get(p) == Some(&b'\t')).then_some(p + 1) };
    let mut p = start;
    row.frame = match lead {
        Lead::None => n_rows as i64 + 1,
        Lead::Frame | Lead::FrameTime => {
            let (f, q) = text::whole_at(b, p)?;
            p = tab(q)?;
            f
        }
    };
    if prev_frame.is_some_and(|prev| row.frame <= prev) {
        return None;
    }
    if lead == Lead::FrameTime {
        let (t, q) = text::decimal_at(b, p)?;
        if !t.is_finite() {
            return None;
        }
        row.time_s = t;
        p = tab(q)?;
    }
    row.mm.clear();
    let n_cells = 3 * n_markers;
    for k in 0..n_cells {
        let (v, q) = text::decimal_at(b, p)?;
        row.mm.push(v);
        p = if k + 1 < n_cells { tab(q)? } else { q };
    }
    // Only empty trailing fields, then the line end.
    while p < b.len() && (b[p] == b'\t' || b[p] == b' ') {
        p += 1;
    }
    if b.get(p) == Some(&b'\r') && b.get(p + 1) == Some(&b'\n') {
        p += 1;
    }
    match b.get(p) {
        None => Some(p),
        Some(b'\n') => Some(p + 1),
        Some(_) => None,
    }
}

/// The data rows of a file whose rows are all plain, read by [`fast_row`] in line-aligned chunks in parallel.
struct ParallelRows {
    frames: Vec<i64>,
    times: Vec<f64>,
    positions: Vec<Vec<Option<Vector3<f64>>>>,
    missing: usize,
}

/// Read every row from byte `start` of `b` to the end with [`fast_row`], in parallel chunks of whole lines.
/// `None` when any row is not plain (or a blank line, or frames that do not increase across a seam): the
/// caller then reads row by row, with the exact messages.
fn fast_rows_parallel(b: &[u8], start: usize, lead: Lead, n_markers: usize) -> Option<ParallelRows> {
    use rayon::prelude::*;
    let body = &b[start..];
    if body.is_empty() {
        return None;
    }
    let pieces = if body.len() < (1 << 18) { 1 } else { 4 * rayon::current_num_threads() };
    let chunks: Vec<ParallelRows> = text::line_chunks(body, pieces)
        .into_par_iter()
        .map(|r| fast_rows_chunk(&body[r], lead, n_markers))
        .collect::<Option<Vec<_>>>()?;
    // Frames increase across the seams too.
    for w in chunks.windows(2) {
        if let (Some(a), Some(b)) = (w[0].frames.last(), w[1].frames.first()) {
            if b <= a {
                return None;
            }
        }
    }
    let mut it = chunks.into_iter();
    let mut all = it.next()?;
    if all.frames.is_empty() {
        return None;
    }
    for c in it {
        all.frames.extend_from_slice(&c.frames);
        all.times.extend_from_slice(&c.times);
        for (a, p) in all.positions.iter_mut().zip(&c.positions) {
            a.extend_from_slice(p);
        }
        all.missing += c.missing;
    }
    Some(all)
}

/// The rows of `c` (whole lines) read by [`fast_row`]; `None` when one is not plain (see [`fast_row`]).
fn fast_rows_chunk(c: &[u8], lead: Lead, n_markers: usize) -> Option<ParallelRows> {
    let est = c.len() / (8 * (3 * n_markers + lead.width())) + 1;
    let mut out = ParallelRows {
        frames: Vec::with_capacity(est),
        times: Vec::with_capacity(if lead == Lead::FrameTime { est } else { 0 }),
        positions: (0..n_markers).map(|_| Vec::with_capacity(est)).collect(),
        missing: 0,
    };
    let mut row = FastRow { frame: 0, time_s: 0.0, mm: Vec::with_capacity(3 * n_markers) };
    let mut p = 0;
    while p < c.len() {
        p = fast_row(c, p, lead, n_markers, out.frames.last().copied(), out.frames.len(), &mut row)?;
        out.frames.push(row.frame);
        if lead == Lead::FrameTime {
            out.times.push(row.time_s);
        }
        for (pos, xyz) in out.positions.iter_mut().zip(row.mm.chunks_exact(3)) {
            // An empty cell (NaN) or `0 0 0` is a missing marker.
            if xyz.iter().any(|v| v.is_nan()) || (xyz[0] == 0.0 && xyz[1] == 0.0 && xyz[2] == 0.0) {
                out.missing += 1;
                pos.push(None);
            } else {
                pos.push(Some(Vector3::new(xyz[0], xyz[1], xyz[2]) * 1e-3));
            }
        }
    }
    Some(out)
}

/// What the header lines (`KEY<TAB>value…` before the data) state.
#[derive(Default)]
struct Header {
    /// Number of header lines.
    header_keys: usize,
    /// `NO_OF_FRAMES` and its line.
    n_frames_stated: Option<(usize, usize)>,
    /// `NO_OF_MARKERS` and its line.
    n_markers_stated: Option<(usize, usize)>,
    /// `FREQUENCY`, Hz.
    frequency: Option<f64>,
    /// `MARKER_NAMES` and its line.
    names_from_header: Option<(Vec<String>, usize)>,
    /// `EVENT` lines: label, frame, line.
    raw_events: Vec<(String, i64, usize)>,
    had_types: bool,
}

/// Phase 1: the header lines. Other keys go to `metadata` as they are.
fn parse_header<'a>(
    path: &Path,
    lines: &mut text::LineCursor<'a>,
    f: &mut Vec<(usize, &'a str)>,
    metadata: &mut BTreeMap<String, String>,
) -> Result<Header> {
    let mut h = Header::default();
    while let Some((ln, line)) = lines.peek() {
        if line.trim().is_empty() {
            lines.next();
            continue;
        }
        text::split_fields(line, b'\t', f);
        let key = f[0].1;
        if !is_header_key(key) {
            break;
        }
        lines.next();
        h.header_keys += 1;
        let mut values: Vec<&str> = f[1..].iter().map(|x| x.1).collect();
        while values.last().is_some_and(|v| v.is_empty()) {
            values.pop();
        }
        let value_col = f.get(1).map(|x| column_of(line, x.0)).unwrap_or(column_of(line, line.len()));
        let int_value = |what: &str| -> Result<usize> {
            values.first().and_then(|v| v.parse::<usize>().ok()).ok_or_else(|| {
                Error::parse(
                    path,
                    ln,
                    value_col,
                    format!("{what}: expected a whole number, found {}", show(values.first().unwrap_or(&""))),
                )
            })
        };
        match key {
            "NO_OF_FRAMES" => h.n_frames_stated = Some((int_value(key)?, ln)),
            "NO_OF_MARKERS" => h.n_markers_stated = Some((int_value(key)?, ln)),
            "FREQUENCY" => {
                let v = values.first().and_then(|v| parse_f64(v)).filter(|v| v.is_finite() && *v > 0.0);
                h.frequency = Some(v.ok_or_else(|| {
                    Error::parse(
                        path,
                        ln,
                        value_col,
                        format!(
                            "FREQUENCY: expected a positive rate in Hz, found {}",
                            show(values.first().unwrap_or(&""))
                        ),
                    )
                })?);
            }
            "MARKER_NAMES" => {
                h.names_from_header = Some((values.iter().map(|s| s.to_string()).collect(), ln));
            }
            "TRAJECTORY_TYPES" => h.had_types = true,
            "EVENT" => {
                // EVENT <label> <frame> <time>
                let frame = values.get(1).and_then(|v| v.parse::<i64>().ok());
                match (values.first(), frame) {
                    (Some(label), Some(frame)) => h.raw_events.push((label.to_string(), frame, ln)),
                    _ => {
                        return Err(Error::parse(
                            path,
                            ln,
                            value_col,
                            "EVENT: expected `EVENT<TAB>label<TAB>frame<TAB>time` with a whole frame number",
                        ))
                    }
                }
            }
            "DATA_INCLUDED" => {
                let v = values.first().copied().unwrap_or("");
                if !v.eq_ignore_ascii_case("3D") {
                    return Err(Error::parse(
                        path,
                        ln,
                        value_col,
                        format!("DATA_INCLUDED: expected `3D` marker data, found {}", show(v)),
                    ));
                }
                metadata.insert(key.to_string(), v.to_string());
            }
            _ => {
                metadata.insert(key.to_string(), values.join(" "));
            }
        }
    }

    Ok(h)
}

/// The optional column line `Frame Time M1 X M1 Y M1 Z …`.
struct ColumnLine {
    lead: Option<Lead>,
    /// Marker names from the `… X` columns.
    names: Option<Vec<String>>,
    trailing_tab: bool,
}

/// Phase 2: the column line, if the next line is one.
fn parse_column_line<'a>(
    path: &Path,
    lines: &mut text::LineCursor<'a>,
    f: &mut Vec<(usize, &'a str)>,
) -> Result<ColumnLine> {
    let mut c = ColumnLine { lead: None, names: None, trailing_tab: false };
    if let Some((ln, line)) = lines.peek() {
        text::split_fields(line, b'\t', f);
        let first = f[0].1;
        if first.eq_ignore_ascii_case("Frame") || first.eq_ignore_ascii_case("Time") {
            lines.next();
            c.trailing_tab = line.ends_with('\t');
            let mut cols: Vec<&str> = f.iter().map(|x| x.1).collect();
            while cols.last().is_some_and(|c| c.is_empty()) {
                cols.pop();
            }
            let l = if first.eq_ignore_ascii_case("Frame") {
                if cols.get(1).is_some_and(|c| c.eq_ignore_ascii_case("Time")) {
                    Lead::FrameTime
                } else {
                    Lead::Frame
                }
            } else {
                return Err(Error::parse(path, ln, 1, "column header: expected `Frame` as the first column"));
            };
            let rest = &cols[l.width()..];
            if !rest.len().is_multiple_of(3) {
                return Err(Error::parse(
                    path,
                    ln,
                    1,
                    format!(
                        "column header: expected three columns (X, Y, Z) per marker after Frame/Time, found {}",
                        rest.len()
                    ),
                ));
            }
            let mut names = Vec::with_capacity(rest.len() / 3);
            for tri in rest.chunks_exact(3) {
                let base = tri[0].strip_suffix(" X").unwrap_or(tri[0]);
                names.push(base.trim().to_string());
            }
            c.names = Some(names);
            c.lead = Some(l);
        }
    }

    Ok(c)
}

/// Phase 3: the marker names — the caller's, `MARKER_NAMES`, the column line — or a clear error; the
/// three must agree where several are given.
fn marker_names(path: &Path, opts: &QtmOptions, h: &Header, c: &ColumnLine) -> Result<Vec<String>> {
    let names: Vec<String> = if let Some(n) = &opts.marker_names {
        n.clone()
    } else if let Some((n, _)) = &h.names_from_header {
        n.clone()
    } else if let Some(n) = &c.names {
        n.clone()
    } else {
        return Err(Error::parse(
            path,
            1,
            1,
            "no QTM header: the file has no MARKER_NAMES line and no `Frame Time …` column line, so the marker \
             names are unknown (it was exported with the TSV header options off). Re-export from QTM with the \
             header included, or pass the names and the frame rate: `fpalab inspect FILE --marker-names A,B,C \
             --rate-hz 300`, or in code `fpalab::io::qtm::read_headerless(path, &names, 300.0)` \
             (`read_with_marker_names(path, &names)` only when the file still states its rate)",
        ));
    };
    if names.is_empty() {
        return Err(Error::parse(
            path,
            h.names_from_header.as_ref().map(|x| x.1).unwrap_or(1),
            1,
            "MARKER_NAMES: expected at least one marker name",
        ));
    }
    if let (Some((k, ln)), Some((hn, _))) = (h.n_markers_stated, &h.names_from_header) {
        if k != hn.len() {
            return Err(Error::parse(
                path,
                ln,
                1,
                format!("NO_OF_MARKERS says {k} but MARKER_NAMES lists {} name(s)", hn.len()),
            ));
        }
    }
    if let Some(cn) = &c.names {
        if cn.len() != names.len() {
            return Err(Error::parse(
                path,
                1,
                1,
                format!("the column line has {} marker(s) but {} marker name(s) are given", cn.len(), names.len()),
            ));
        }
    }
    Ok(names)
}

/// The data rows: frame numbers, the file's times (with a Time column), positions per marker (m, lab frame).
struct Rows {
    frames: Vec<i64>,
    file_times: Vec<f64>,
    positions: Vec<Vec<Option<Vector3<f64>>>>,
    missing_points: usize,
    first_data_line: Option<usize>,
    /// Line of a last row cut short (dropped).
    cut_last_row: Option<usize>,
    /// How the rows start (from the column line, or inferred from the first row).
    lead: Option<Lead>,
}

/// Phase 4: the data rows. Reserves for the stated frame count, but never more rows than the text could
/// hold (a header may lie). Files of plain rows only (the usual export) are read in line-aligned chunks in
/// parallel when `allow_fast`; anything else goes row by row, with the same result.
#[allow(clippy::too_many_arguments)]
fn read_rows<'a>(
    path: &Path,
    text_all: &'a str,
    lines: &mut text::LineCursor<'a>,
    f: &mut Vec<(usize, &'a str)>,
    opts: &QtmOptions,
    names: &[String],
    mut lead: Option<Lead>,
    n_frames_stated: Option<usize>,
    allow_fast: bool,
) -> Result<Rows> {
    let n_markers = names.len();
    let reserve = n_frames_stated.unwrap_or(0).min(text_all.len() / (3 * n_markers) + 1);
    let mut positions: Vec<Vec<Option<Vector3<f64>>>> = (0..n_markers).map(|_| Vec::with_capacity(reserve)).collect();
    let mut frames: Vec<i64> = Vec::with_capacity(reserve);
    let mut file_times: Vec<f64> = Vec::with_capacity(if lead == Some(Lead::FrameTime) { reserve } else { 0 });
    let mut first_data_line = None;
    let mut missing_points = 0usize;
    let mut row = FastRow { frame: 0, time_s: 0.0, mm: Vec::with_capacity(3 * n_markers) };
    let mut cut_last_row: Option<usize> = None; // line of a last row cut short, dropped
    let bytes = text_all.as_bytes();
    if let (Some(l @ (Lead::Frame | Lead::FrameTime)), true) = (lead, allow_fast) {
        if let Some(par) = fast_rows_parallel(bytes, lines.pos(), l, n_markers) {
            first_data_line = Some(lines.line_number() + 1);
            lines.skip_lines_to(bytes.len(), par.frames.len());
            frames = par.frames;
            file_times = par.times;
            positions = par.positions;
            missing_points = par.missing;
        }
    }
    loop {
        if let (Some(l), true) = (lead, allow_fast) {
            let start = lines.pos();
            if let Some(next) = fast_row(bytes, start, l, n_markers, frames.last().copied(), frames.len(), &mut row) {
                lines.skip_line_to(next);
                first_data_line.get_or_insert(lines.line_number());
                frames.push(row.frame);
                if l == Lead::FrameTime {
                    file_times.push(row.time_s);
                }
                for (pos, xyz) in positions.iter_mut().zip(row.mm.chunks_exact(3)) {
                    // An empty cell (NaN) or `0 0 0` is a missing marker.
                    if xyz.iter().any(|v| v.is_nan()) || (xyz[0] == 0.0 && xyz[1] == 0.0 && xyz[2] == 0.0) {
                        missing_points += 1;
                        pos.push(None);
                    } else {
                        pos.push(Some(Vector3::new(xyz[0], xyz[1], xyz[2]) * 1e-3));
                    }
                }
                continue;
            }
        }
        let Some((ln, line)) = lines.next() else { break };
        if line.trim().is_empty() {
            continue;
        }
        text::split_fields(line, b'\t', f);
        let l = match lead {
            Some(l) => l,
            None => {
                // No column line: infer Frame/Time from the field count of the first row.
                let mut nf = f.len();
                while nf > 0 && f[nf - 1].1.is_empty() && nf > 3 * n_markers {
                    nf -= 1;
                }
                let l = match nf.checked_sub(3 * n_markers) {
                    Some(0) => Lead::None,
                    Some(1) => Lead::Frame,
                    Some(2) => Lead::FrameTime,
                    _ => {
                        return Err(Error::parse(
                            path,
                            ln,
                            1,
                            format!(
                                "expected {} fields (3 per marker for {n_markers} marker(s), optionally preceded by \
                                 Frame and Time), found {}",
                                3 * n_markers,
                                f.len()
                            ),
                        ))
                    }
                };
                lead = Some(l);
                l
            }
        };
        first_data_line.get_or_insert(ln);
        let want = l.width() + 3 * n_markers;
        if f.len() < want && !opts.strict && text_all[lines.pos()..].trim().is_empty() {
            // The last line of an export cut short (the writer stopped mid-row): keep the complete rows.
            cut_last_row = Some(ln);
            break;
        }
        if f.len() < want {
            return Err(Error::parse(
                path,
                ln,
                column_of(line, line.len()),
                format!(
                    "truncated row: {} field(s), expected {want} ({}3 per marker for {n_markers} marker(s))",
                    f.len(),
                    match l {
                        Lead::None => "",
                        Lead::Frame => "Frame, ",
                        Lead::FrameTime => "Frame, Time, ",
                    }
                ),
            ));
        }
        if let Some(extra) = f[want..].iter().find(|x| !x.1.is_empty()) {
            return Err(Error::parse(
                path,
                ln,
                column_of(line, extra.0),
                format!("expected {want} fields, found more: {}", show(extra.1)),
            ));
        }
        if l != Lead::None {
            let (off, cell) = f[0];
            let frame = cell
                .parse::<i64>()
                .ok()
                .or_else(|| parse_f64(cell).filter(|v| v.fract() == 0.0 && v.abs() < 1e15).map(|v| v as i64))
                .ok_or_else(|| {
                    Error::parse(
                        path,
                        ln,
                        column_of(line, off),
                        format!("Frame: expected a whole frame number, found {}", show(cell)),
                    )
                })?;
            if let Some(&prev) = frames.last() {
                if frame <= prev {
                    return Err(Error::parse(
                        path,
                        ln,
                        column_of(line, off),
                        format!("frame numbers go backwards: frame {frame} follows frame {prev}; expected increasing frames"),
                    ));
                }
            }
            frames.push(frame);
            if l == Lead::FrameTime {
                let (off, cell) = f[1];
                let t = parse_f64(cell).filter(|v| v.is_finite()).ok_or_else(|| {
                    Error::parse(
                        path,
                        ln,
                        column_of(line, off),
                        format!("Time: expected a time in s, found {}", show(cell)),
                    )
                })?;
                file_times.push(t);
            }
        } else {
            frames.push(frames.len() as i64 + 1);
        }
        let base = l.width();
        for (m, pos) in positions.iter_mut().enumerate() {
            let mut xyz = [0.0f64; 3];
            let mut missing = false;
            for (k, v) in xyz.iter_mut().enumerate() {
                let (off, cell) = f[base + 3 * m + k];
                if is_missing_text(cell) {
                    missing = true;
                    continue;
                }
                let x = parse_f64(cell).ok_or_else(|| {
                    Error::parse(
                        path,
                        ln,
                        column_of(line, off),
                        format!(
                            "marker {} {}: expected a position in mm (or empty / NaN / NA for a missing marker), found {}",
                            show(&names[m]),
                            ["X", "Y", "Z"][k],
                            show(cell)
                        ),
                    )
                })?;
                if !x.is_finite() {
                    missing = true;
                }
                *v = x;
            }
            if missing || (xyz[0] == 0.0 && xyz[1] == 0.0 && xyz[2] == 0.0) {
                missing_points += 1;
                pos.push(None);
            } else {
                pos.push(Some(Vector3::new(xyz[0], xyz[1], xyz[2]) * 1e-3));
            }
        }
    }

    Ok(Rows { frames, file_times, positions, missing_points, first_data_line, cut_last_row, lead })
}

/// Phase 5: `n` rows against `NO_OF_FRAMES`. An export cut short is read with a loud warning in `rec`
/// (`warning.truncated`, a dialect note); `strict` refuses it; more rows than stated is an edited file.
fn check_frame_count(
    path: &Path,
    h: &Header,
    n: usize,
    cut_last_row: Option<usize>,
    opts: &QtmOptions,
    rate_given: Option<f64>,
    rec: &mut MocapRecording,
) -> Result<()> {
    if n == 0 {
        return Err(Error::parse(
            path,
            h.header_keys.max(1),
            1,
            "header but no data rows: expected one row of marker positions per frame",
        ));
    }
    // An export cut short: NO_OF_FRAMES above the rows present (or a last row cut in the middle). Read what is
    // there and say so loudly; `strict` refuses. More rows than NO_OF_FRAMES says is an edited file: an error.
    let mut truncated = Vec::new();
    if let Some((k, ln)) = h.n_frames_stated {
        if k < n || (k > n && opts.strict) {
            return Err(Error::parse(
                path,
                ln,
                1,
                format!(
                    "NO_OF_FRAMES says {k} but the file has {n} data row(s): the file is {}",
                    if k > n {
                        "truncated (refused in strict mode; without --strict it is read with a warning)"
                    } else {
                        "edited (more rows than the header declares)"
                    }
                ),
            ));
        }
        if k > n {
            truncated.push(format!(
                "NO_OF_FRAMES (line {ln}) says {k} frames but the file holds {n} complete row(s): the export was cut short \
                 ({} frame(s){} missing at the end)",
                k - n,
                rate_given.map(|r| format!(", {:.3} s,", (k - n) as f64 / r)).unwrap_or_default()
            ));
        }
    }
    if let Some(ln) = cut_last_row {
        truncated.push(format!("the last row (line {ln}) is cut in the middle and was dropped"));
    }
    if !truncated.is_empty() {
        rec.metadata.insert("warning.truncated".into(), truncated.join("; "));
        rec.source.dialect.push("cut short (see warning.truncated)".into());
    }
    Ok(())
}

/// Phase 6: the frame rate, Hz: the caller's, `FREQUENCY`, or the median step of the Time column.
fn frame_rate(
    path: &Path,
    rate_given: Option<f64>,
    file_times: &[f64],
    first_data_line: Option<usize>,
    opts: &QtmOptions,
    metadata: &mut BTreeMap<String, String>,
) -> Result<f64> {
    Ok(match rate_given {
        Some(r) if r.is_finite() && r > 0.0 => r,
        Some(r) => return Err(Error::parse(path, 1, 1, format!("rate must be a positive number of Hz, got {r}"))),
        None => {
            let dts: Vec<f64> = file_times.windows(2).map(|w| w[1] - w[0]).collect();
            match text::median(&dts) {
                Some(dt) if dt > 0.0 => {
                    metadata.insert("rate_source".into(), "median step of the Time column".into());
                    1.0 / dt
                }
                _ => {
                    return Err(Error::parse(
                        path,
                        first_data_line.unwrap_or(1),
                        1,
                        format!(
                            "no FREQUENCY line and no Time column: the frame rate is unknown{}; pass it: \
                             `fpalab inspect FILE --marker-names A,B,C --rate-hz 300` on the command line, or in \
                             code `fpalab::io::qtm::read_headerless(path, &names, 300.0)` (or `QtmOptions {{ \
                             rate_hz: Some(300.0), .. }}` with `qtm::read_with_options`). A session manifest reads \
                             QTM files with their header only: re-export the file from QTM with the header included",
                            if opts.marker_names.is_some() {
                                " (the marker names were given, the rate was not)"
                            } else {
                                ""
                            }
                        ),
                    ))
                }
            }
        }
    })
}

/// Parse QTM TSV text in phases: header lines, the column line, the marker names, the data rows, the frame
/// count, the frame rate, then the recording. `allow_fast` lets phase 4 take the fast paths (tests compare
/// both ways).
fn parse_impl(path: &Path, bytes: &[u8], opts: &QtmOptions, allow_fast: bool) -> Result<MocapRecording> {
    let t: Text = text::decode(path, bytes)?;
    let mut rec = MocapRecording {
        source: SourceInfo { path: path.to_path_buf(), format: FORMAT.into(), dialect: Vec::new() },
        ..Default::default()
    };
    let mut lines = text::LineCursor::new(&t.text);
    let mut f: Vec<(usize, &str)> = Vec::with_capacity(64);
    let h = parse_header(path, &mut lines, &mut f, &mut rec.metadata)?;
    let c = parse_column_line(path, &mut lines, &mut f)?;
    let names = marker_names(path, opts, &h, &c)?;
    let rows = read_rows(
        path,
        &t.text,
        &mut lines,
        &mut f,
        opts,
        &names,
        c.lead,
        h.n_frames_stated.map(|(k, _)| k),
        allow_fast,
    )?;
    finish(path, rec, h, &c, names, rows, opts, t.crlf, t.had_bom)
}

/// Phases 5 and 6, shared by [`parse`] and the block reader: the frame count against `NO_OF_FRAMES`, the
/// rate, times from the frame numbers (s since the first data frame), markers in m, events, dialect notes.
#[allow(clippy::too_many_arguments)]
fn finish(
    path: &Path,
    mut rec: MocapRecording,
    h: Header,
    c: &ColumnLine,
    names: Vec<String>,
    rows: Rows,
    opts: &QtmOptions,
    crlf: bool,
    had_bom: bool,
) -> Result<MocapRecording> {
    let rate_given = opts.rate_hz.or(h.frequency);
    check_frame_count(path, &h, rows.frames.len(), rows.cut_last_row, opts, rate_given, &mut rec)?;
    let rate = frame_rate(path, rate_given, &rows.file_times, rows.first_data_line, opts, &mut rec.metadata)?;
    rec.rate_hz = rate;
    // QTM's clock is (Frame − 1)/FREQUENCY; times here count from the first frame of the data (the same for
    // the usual export that starts at frame 1), the absolute start is kept in the metadata.
    let frames = &rows.frames;
    let first_frame = frames[0];
    rec.time_s = frames.iter().map(|&fr| fr.saturating_sub(first_frame) as f64 / rate).collect();
    rec.metadata.insert("first_frame".into(), first_frame.to_string());
    rec.metadata.insert("start_time_s".into(), ((first_frame as f64 - 1.0) / rate).to_string());
    rec.markers = names
        .into_iter()
        .zip(rows.positions)
        .map(|(name, positions_m)| MarkerTrajectory { name, positions_m })
        .collect();
    rec.events = h
        .raw_events
        .into_iter()
        .map(|(label, frame, _)| MocapEvent {
            label,
            time_s: frame.saturating_sub(first_frame) as f64 / rate,
            frame: Some(frame),
        })
        .collect();
    rec.metadata.insert("missing_points".into(), rows.missing_points.to_string());
    let d = &mut rec.source.dialect;
    if h.header_keys > 0 {
        d.push(format!("QTM header: {} line(s)", h.header_keys));
    } else {
        d.push("no QTM header (marker names given by the caller)".into());
    }
    if !rec.events.is_empty() {
        d.push(format!("{} EVENT line(s)", rec.events.len()));
    }
    if h.had_types {
        d.push("TRAJECTORY_TYPES line".into());
    }
    match rows.lead {
        Some(Lead::FrameTime) => d.push("Frame and Time columns".into()),
        Some(Lead::Frame) => d.push("Frame column, no Time column".into()),
        _ => d.push("no Frame/Time columns (frame = row number)".into()),
    }
    if c.names.is_some() {
        d.push(if c.trailing_tab { "column line with trailing TAB".into() } else { "column line".into() });
    }
    d.push(if crlf { "CRLF line endings".into() } else { "LF line endings".into() });
    if had_bom {
        d.push("UTF-8 BOM".into());
    }
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(r: &Result<MocapRecording>) -> String {
        match r {
            Ok(r) => {
                let mut s =
                    format!("{} {:?} {:?} {:?} {:?}", r.rate_hz, r.source.dialect, r.events, r.metadata, r.time_s);
                for m in &r.markers {
                    s.push_str(&m.name);
                    for p in &m.positions_m {
                        match p {
                            Some(v) => {
                                s.push_str(&format!("|{:x},{:x},{:x}", v.x.to_bits(), v.y.to_bits(), v.z.to_bits()))
                            }
                            None => s.push_str("|-"),
                        }
                    }
                }
                s
            }
            Err(e) => format!("error: {e}"),
        }
    }

    fn same_both_ways(bytes: &[u8], opts: &QtmOptions) {
        let p = Path::new("t.tsv");
        let fast = summary(&parse_impl(p, bytes, opts, true));
        let slow = summary(&parse_impl(p, bytes, opts, false));
        assert_eq!(fast, slow, "input: {:?}", String::from_utf8_lossy(bytes));
    }

    const HEAD: &str =
        "NO_OF_FRAMES\t3\nFREQUENCY\t100\nMARKER_NAMES\tA\tB c\nFrame\tTime\tA X\tA Y\tA Z\tB c X\tB c Y\tB c Z\t\n";

    #[test]
    fn fast_rows_read_exactly_like_the_field_path() {
        let rows = [
            "1\t0.000\t1.5\t-2.25\t3\t0.000\t0.000\t0.000\n2\t0.010\t4\t5\t6\t7\t8\t9\t\n3\t0.020\t\t\t\t1\t2\t3\n",
            "1\t0.000\t1.5\t-2.25\t3\t0\t0\t0\r\n2\t0.010\tNaN\t5\t6\t7\t8\t9\r\n3\t0.020\t1\t2\t3\t1e2\t2\t3\r\n",
            "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\n3\t0.02\t1\t2\t3\t4\t5\t6\n",
            "1\t0\t1\t2\t3\t4\t5\t6\t7\n2\t0.01\t1\t2\t3\t4\t5\t6\n3\t0.02\t1\t2\t3\t4\t5\t6\n",
            "1\t0\t1\t2\t3\t4\t5\t6\n1\t0.01\t1\t2\t3\t4\t5\t6\n3\t0.02\t1\t2\t3\t4\t5\t6\n",
            "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1 \t2\t3\t4\t5\t6\n3\t0.02\t1\t2\t-\t.\t-.5\t6.\n",
            "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1234567890123456\t2\t3\t4\t5\t6\n3\t0.02\t0.1234567890123456\t2\t3\t4\t5\t6\n",
            "1\t0\t1\t2\t3\t4\t5\t6\n2\tx\t1\t2\t3\t4\t5\t6\n3\t0.02\t1\t2\t3\t4\t5\t6\n",
            "1.0\t0\t1\t2\t3\t4\t5\t6\n\t\t\t\n2\t0.01\t1\t2\t3\t4\t5\t6\n3\t0.02\t1\t2\t3\t4\t5\t6\t\t \t\n",
            "1\t0\t1\t2\t3\t4\t5\t6\n99999999999999999999\t0.01\t1\t2\t3\t4\t5\t6\n3\t0.02\t1\t2\t3\t4\t5\t6\n",
        ];
        for r in rows {
            same_both_ways(format!("{HEAD}{r}").as_bytes(), &QtmOptions::default());
            // Without the column line (lead inferred from the first row), and without any header.
            let no_cols = HEAD.lines().take(3).collect::<Vec<_>>().join("\n") + "\n" + r;
            same_both_ways(no_cols.as_bytes(), &QtmOptions::default());
            let opts =
                QtmOptions { marker_names: Some(vec!["A".into(), "B".into()]), rate_hz: Some(50.0), strict: false };
            same_both_ways(r.as_bytes(), &opts);
        }
    }

    #[test]
    fn big_files_read_in_parallel_chunks_like_row_by_row() {
        // Larger than the one-piece limit (256 kB), so the chunks and their seams are used.
        let mut s = String::from("NO_OF_FRAMES\t6000\nFREQUENCY\t100\nMARKER_NAMES\tA\tB c\n");
        s.push_str("Frame\tTime\tA X\tA Y\tA Z\tB c X\tB c Y\tB c Z\t\n");
        for f in 0..6000 {
            let x = 1000.0 * (f as f64 * 0.01).sin();
            if f % 101 == 0 {
                s.push_str(&format!(
                    "{}\t{:.5}\t0.000\t0.000\t0.000\t{x:.3}\t-12.500\t{:.3}\n",
                    f + 1,
                    f as f64 / 100.0,
                    x.abs()
                ));
            } else {
                s.push_str(&format!(
                    "{}\t{:.5}\t{x:.3}\t2.000\t3.000\t{x:.3}\t-12.500\t{:.3}\n",
                    f + 1,
                    f as f64 / 100.0,
                    x.abs()
                ));
            }
        }
        assert!(s.len() > 1 << 18);
        same_both_ways(s.as_bytes(), &QtmOptions::default());
        let r = parse(Path::new("t.tsv"), s.as_bytes(), &QtmOptions::default()).unwrap();
        assert_eq!(r.len(), 6000);
        assert_eq!(r.metadata["missing_points"], "60");
        // A bad cell near the end, frames repeating at some seam, a blank line: row by row, same result.
        let line = |k: usize| format!("\n{}\t", k);
        for (at, what) in [(5990, "x"), (3000, "1e3"), (4500, "\n")] {
            let mut m = s.clone();
            let p = m.find(&line(at)).unwrap() + line(at).len();
            m.insert_str(p, what);
            same_both_ways(m.as_bytes(), &QtmOptions::default());
        }
        let repeated = s.replacen(&line(2999), &line(2998), 1);
        same_both_ways(repeated.as_bytes(), &QtmOptions::default());
        assert!(parse(Path::new("t.tsv"), repeated.as_bytes(), &QtmOptions::default()).is_err());
    }

    #[test]
    fn fast_rows_match_on_the_shared_files_and_their_mutations() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/qtm");
        let mut n = 0;
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.file_name().unwrap().to_string_lossy().starts_with("LICENSE") {
                continue;
            }
            let b = std::fs::read(&p).unwrap();
            same_both_ways(&b, &QtmOptions::default());
            same_both_ways(&b, &QtmOptions { marker_names: None, rate_hz: Some(300.0), strict: false });
            // Overwrite single bytes with characters that matter to the fast path.
            let mut seed = 0x9e37_79b9_7f4a_7c15u64;
            for _ in 0..300 {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                let mut m = b.clone();
                let at = (seed as usize) % m.len();
                m[at] = b"\t \n-.0e9N"[(seed >> 40) as usize % 9];
                same_both_ways(&m, &QtmOptions::default());
            }
            n += 1;
        }
        assert!(n >= 4);
    }

    /// [`read_with_options`] with parts of `block` bytes: the blocks, else the whole file.
    fn read_blocks(path: &Path, opts: &QtmOptions, block: usize) -> Result<MocapRecording> {
        match read_in_blocks(path, opts, block) {
            Some(r) => Ok(r),
            None => parse(path, &std::fs::read(path).unwrap(), opts),
        }
    }

    #[test]
    fn blocks_read_exactly_like_the_whole_text() {
        // Simulated QTM exports of 3000 and 20 000 frames (0.5–3 MB) read in parts of 128 KiB (one piece),
        // 256 KiB (8 pieces) and the default: with CRLF, a BOM, no final newline, gaps, events, a strict
        // frame count; then blank lines, a short last row and random byte mutations (the blocks give up, the
        // whole file is read: the same recording or message); and the real files in tests/data/qtm.
        use crate::export::vendor::{self, QtmHeader};
        use crate::simulate::sensor::MocapSim;
        let dir = tempfile::tempdir().unwrap();
        let h = QtmHeader { time_stamp: "2023-03-14, 10:21:12.500".into(), time_stamp_s: 1234.5, cameras: 12 };
        let sim = |n: usize| -> String {
            let frames = (0..n)
                .map(|f| {
                    (0..4)
                        .map(|k| {
                            let t = f as f64 * 0.01;
                            (!(k == 2 && f % 301 < 3)).then(|| {
                                [900.0 + 10.0 * k as f64 - t, 4000.0 * (0.3 * t).sin(), 40.0 + (7.0 * t).cos()]
                            })
                        })
                        .collect()
                })
                .collect();
            let m = MocapSim { names: vec!["HEE".into(), "FM1".into(), "FM5".into(), "CL1".into()], frames };
            vendor::qtm_tsv(&h, 100.0, &m)
        };
        let default = QtmOptions::default();
        let strict = QtmOptions { strict: true, ..Default::default() };
        let mut files: Vec<(String, Vec<u8>, QtmOptions, bool)> = Vec::new();
        for n in [3000, 20_000] {
            let text = sim(n);
            files.push((format!("{n}"), text.clone().into_bytes(), default.clone(), true));
            files.push((format!("{n} strict"), text.clone().into_bytes(), strict.clone(), true));
            files.push((format!("{n} crlf"), text.replace('\n', "\r\n").into_bytes(), default.clone(), true));
            files.push((format!("{n} bom"), format!("\u{feff}{text}").into_bytes(), default.clone(), true));
            files.push((format!("{n} no final newline"), text.trim_end().as_bytes().to_vec(), default.clone(), true));
            let ev = text.replacen("DATA_INCLUDED", "EVENT\tLHS\t120\t1.19000\nDATA_INCLUDED", 1);
            files.push((format!("{n} event"), ev.into_bytes(), default.clone(), true));
            let more = text.replacen(&format!("NO_OF_FRAMES\t{n}"), &format!("NO_OF_FRAMES\t{}", n + 5), 1);
            files.push((format!("{n} frames stated too many"), more.clone().into_bytes(), default.clone(), true));
            files.push((format!("{n} frames stated too many, strict"), more.into_bytes(), strict.clone(), false));
            let blank = text.replacen("\n1500\t", "\n\n1500\t", 1);
            files.push((format!("{n} blank line"), blank.into_bytes(), default.clone(), false));
            let cut = &text[..text.len() - 9];
            files.push((format!("{n} last row cut"), cut.as_bytes().to_vec(), default.clone(), false));
            let mut seed = 0x2545_f491_4f6c_dd1du64 ^ n as u64;
            for k in 0..12 {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                let mut m = text.clone().into_bytes();
                let at = (seed as usize) % m.len();
                m[at] = b"\t \n-.0e9N\xff"[(seed >> 40) as usize % 10];
                files.push((format!("{n} mutation {k} at byte {at}"), m, default.clone(), false));
            }
        }
        let qtm_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/qtm");
        for e in std::fs::read_dir(qtm_dir).unwrap() {
            let p = e.unwrap().path();
            if !p.file_name().unwrap().to_string_lossy().starts_with("LICENSE") {
                files.push((p.display().to_string(), std::fs::read(&p).unwrap(), default.clone(), false));
            }
        }
        let mut in_blocks = 0;
        for (k, (what, bytes, opts, plain)) in files.iter().enumerate() {
            let path = dir.path().join(format!("f{k}.tsv"));
            std::fs::write(&path, bytes).unwrap();
            let want = summary(&parse_impl(&path, bytes, opts, false));
            if *plain {
                assert!(read_in_blocks(&path, opts, 1 << 17).is_some(), "{what}: not read in blocks");
                in_blocks += 1;
            }
            for block in [1 << 17, 1 << 18, BLOCK_BYTES] {
                let got = summary(&read_blocks(&path, opts, block));
                assert!(got == want, "{what}, blocks of {block} B: differs from the whole text");
            }
        }
        assert_eq!(in_blocks, 14);
    }
}
