//! Xsens MT Manager text export (`.txt`): a `//` preamble (`// Update Rate: 100.0Hz`, …), TAB-separated
//! columns, empty fields, zero-padded `PacketCounter`.
//!
//! Its units differ from the DOT's under the same names: `Gyr_*` is already rad/s, and `SampleTimeFine`
//! counts 100 µs ticks. Orientation comes from `Quat_q0..q3` / `Quat_W..Z`, else from the rotation matrix
//! `Mat[r][c]` (`R_LS`, mapping sensor-frame vectors to the local frame), else from `Roll/Pitch/Yaw` or
//! `Euler_*` (ZYX degrees). When `SampleTimeFine` is empty on every row (common), time is
//! `PacketCounter / Update Rate`.

use super::text::{self, Text};
use super::xsens::{self, Table, Vendor};
use crate::error::{Error, Result};
use crate::model::{ImuRecording, SourceInfo};
use std::path::Path;

/// Format name shown to users.
pub const FORMAT: &str = "Xsens MT Manager text";

/// Read an MT Manager export.
pub fn read(path: &Path) -> Result<ImuRecording> {
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read the file: {e}")))?;
    parse(path, &bytes)
}

/// Parse MT Manager bytes; `path` is used in messages only.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<ImuRecording> {
    let t: Text = text::decode(path, bytes)?;
    let mut rec = ImuRecording {
        source: SourceInfo { path: path.to_path_buf(), format: FORMAT.into(), dialect: Vec::new() },
        ..Default::default()
    };
    let mut lines = text::lines(&t.text).peekable();
    let mut preamble = 0usize;
    let mut stated_rate = None;
    while let Some(&(ln, line)) = lines.peek() {
        let l = line.trim();
        if !(l.starts_with("//") || l.is_empty()) {
            break;
        }
        lines.next();
        preamble += 1;
        let body = l.trim_start_matches('/').trim();
        if let Some((k, v)) = body.split_once(':') {
            let key = k.trim().to_string();
            let value = v.trim().to_string();
            if key.eq_ignore_ascii_case("Update Rate") {
                stated_rate = text::leading_number(&value);
                if stated_rate.is_none() {
                    return Err(Error::parse(
                        path,
                        ln,
                        1,
                        format!("// Update Rate: expected a rate such as `100.0Hz`, found {}", text::show(&value)),
                    ));
                }
            }
            rec.metadata.insert(key, value);
        }
    }
    let Some((header_ln, header_line)) = lines.next() else {
        return Err(Error::parse(
            path,
            preamble + 1,
            1,
            "no header row after the `//` preamble: expected a TAB-separated line starting with `PacketCounter`",
        ));
    };
    let sep = if header_line.contains('\t') { b'\t' } else { b',' };
    let d = &mut rec.source.dialect;
    d.push(format!("`//` preamble: {preamble} line(s)"));
    d.push(if sep == b'\t' { "separator TAB".into() } else { "separator `,`".into() });
    d.push(if t.crlf { "CRLF line endings".into() } else { "LF line endings".into() });
    if t.had_bom {
        d.push("UTF-8 BOM".into());
    }
    if t.no_final_newline {
        d.push("no final newline".into());
    }
    // Columns that are empty on every row (UTC_*, SampleTimeFine in many exports) carry no data: drop them
    // from the header so that the table body treats them as absent. One pass over the rows to find them.
    let rows: Vec<(usize, &str)> = lines.collect();
    let mut hdr_fields = Vec::new();
    text::split_fields(header_line, sep, &mut hdr_fields);
    let mut has_value = vec![false; hdr_fields.len()];
    let mut f = Vec::new();
    for &(_, line) in &rows {
        if line.trim().is_empty() {
            continue;
        }
        text::split_fields(line, sep, &mut f);
        for (i, (_, cell)) in f.iter().enumerate().take(has_value.len()) {
            if !cell.is_empty() {
                has_value[i] = true;
            }
        }
    }
    let mut empty_cols = Vec::new();
    let kept_header: String = hdr_fields
        .iter()
        .enumerate()
        .map(|(i, (_, name))| {
            if has_value[i] || rows.is_empty() {
                name.to_string()
            } else {
                if !name.is_empty() {
                    empty_cols.push(name.to_string());
                }
                // An unused placeholder keeps the positions of the other columns.
                format!("~empty{i}")
            }
        })
        .collect::<Vec<_>>()
        .join(if sep == b'\t' { "\t" } else { "," });
    if !empty_cols.is_empty() {
        rec.metadata.insert("empty_columns".into(), empty_cols.join(", "));
        rec.source.dialect.push(format!("{} column(s) empty on every row", empty_cols.len()));
    }
    let table = Table {
        vendor: Vendor::MtManager,
        sep,
        header_line_no: header_ln,
        header: &kept_header,
        stated_rate_hz: stated_rate,
    };
    xsens::parse_body(path, &table, rows.into_iter(), &mut rec)?;
    // The placeholders are internal; show the real names.
    rec.metadata.insert("columns".into(), hdr_fields.iter().map(|f| f.1).collect::<Vec<_>>().join(", "));
    if let Some(ign) = rec.metadata.get("ignored_columns").cloned() {
        let kept: Vec<&str> = ign.split(", ").filter(|s| !s.starts_with("~empty")).collect();
        if kept.is_empty() {
            rec.metadata.remove("ignored_columns");
        } else {
            rec.metadata.insert("ignored_columns".into(), kept.join(", "));
        }
    }
    Ok(rec)
}
