//! Movella (Xsens) DOT CSV, every dialect seen in the wild: 0–11 preamble lines (`sep=,`, `DeviceTag:,…`,
//! `StartTime: ,…`, padded with commas or not), `,` or `, ` separators, trailing separators, fixed or Java
//! float text, LF or CRLF, a UTF-8 BOM, no final newline. Columns are mapped by name.
//!
//! Units after reading: `Acc_*` m/s² (specific force, S), `Gyr_*` deg/s → rad/s (S), `dv[1..3]` m/s per
//! sample interval (S), `dq_*` and `Quat_*` unit quaternions (`Quat` = `q_LS`, scalar first), `Mag_*` a.u.,
//! `FreeAcc_*` m/s² (L), `Euler_*` degrees (ZYX roll, pitch, yaw). Time from `SampleTimeFine` (µs, u32,
//! unwrapped at the 2^32 wrap), s since the first sample.

use super::text::{self, Text};
use super::xsens::{self, Table, Vendor};
use crate::error::{Error, Result};
use crate::model::{ImuRecording, SourceInfo};
use std::path::Path;

/// Format name shown to users.
pub const FORMAT: &str = "Movella DOT CSV";

/// Read a Movella DOT CSV file.
pub fn read(path: &Path) -> Result<ImuRecording> {
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read the file: {e}")))?;
    parse(path, &bytes)
}

/// Whether `line` is the DOT column-header row (first field `PacketCounter` or `SampleTimeFine`).
pub(crate) fn is_header_line(line: &str) -> bool {
    let first = line.trim_start_matches('\u{feff}').split([',', '\t']).next().unwrap_or("").trim();
    first.eq_ignore_ascii_case("PacketCounter") || first.eq_ignore_ascii_case("SampleTimeFine")
}

/// Parse DOT CSV bytes; `path` is used in messages only.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<ImuRecording> {
    let t: Text = text::decode(path, bytes)?;
    let mut lines = text::lines(&t.text);
    let mut rec = ImuRecording {
        source: SourceInfo { path: path.to_path_buf(), format: FORMAT.into(), dialect: Vec::new() },
        ..Default::default()
    };
    let mut preamble = 0usize;
    let mut stated_rate = None;
    let mut sep_line = None;
    let mut header = None;
    for (ln, line) in lines.by_ref() {
        if is_header_line(line) {
            header = Some((ln, line));
            break;
        }
        preamble += 1;
        let l = line.trim();
        if let Some(s) = l.strip_prefix("sep=") {
            sep_line = Some(s.to_string());
            continue;
        }
        if l.trim_matches(',').trim().is_empty() {
            continue;
        }
        match l.split_once(':') {
            Some((k, v)) if !k.trim().is_empty() && !k.contains(',') => {
                let key = k.trim().to_string();
                let value = v.trim().trim_matches(|c: char| c == ',' || c == ' ').to_string();
                if key.eq_ignore_ascii_case("OutputRate") {
                    stated_rate = text::leading_number(&value);
                    if stated_rate.is_none() {
                        return Err(Error::parse(
                            path,
                            ln,
                            line.find(':').map(|p| text::column_of(line, p + 1)).unwrap_or(1),
                            format!("OutputRate: expected a rate such as `60Hz`, found {}", text::show(&value)),
                        ));
                    }
                }
                rec.metadata.insert(key, value);
            }
            _ => {
                let key = if l.starts_with('©') || l.contains("Xsens") { "copyright" } else { "note" };
                rec.metadata.entry(key.to_string()).or_insert_with(|| l.trim_matches(',').to_string());
            }
        }
        if preamble > 64 {
            break;
        }
    }
    let Some((header_ln, header_line)) = header else {
        return Err(Error::parse(
            path,
            1,
            1,
            "no header row: expected a line starting with `PacketCounter` or `SampleTimeFine` within the first lines \
             (a Movella DOT CSV export)",
        ));
    };
    let sep = if header_line.contains(',') { b',' } else { b'\t' };
    let d = &mut rec.source.dialect;
    d.push(format!("preamble: {preamble} line(s)"));
    if let Some(s) = &sep_line {
        d.push(format!("`sep={s}` line"));
    }
    d.push(match (sep, header_line.contains(", ")) {
        (b',', true) => "separator `, `".into(),
        (b',', false) => "separator `,`".into(),
        _ => "separator TAB".into(),
    });
    if header_line.trim_end().ends_with(sep as char) {
        d.push("trailing separator".into());
    }
    d.push(if t.crlf { "CRLF line endings".into() } else { "LF line endings".into() });
    if t.had_bom {
        d.push("UTF-8 BOM".into());
    }
    if t.lossy {
        d.push("not valid UTF-8 (decoded lossily)".into());
    }
    if t.no_final_newline {
        d.push("no final newline".into());
    }
    let table =
        Table { vendor: Vendor::Dot, sep, header_line_no: header_ln, header: header_line, stated_rate_hz: stated_rate };
    xsens::parse_body(path, &table, lines, &mut rec)?;
    Ok(rec)
}
