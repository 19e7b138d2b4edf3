//! Movella (Xsens) DOT CSV, every dialect seen in the wild: 0–11 preamble lines (`sep=,`, `DeviceTag:,…`,
//! `StartTime: ,…`, padded with commas or not), `,` or `, ` separators, trailing separators, fixed or Java
//! float text, LF or CRLF, a UTF-8 BOM, no final newline. Columns are mapped by name.
//!
//! Units after reading: `Acc_*` m/s² (specific force, S), `Gyr_*` deg/s → rad/s (S), `dv[1..3]` m/s per
//! sample interval (S), `dq_*` and `Quat_*` unit quaternions (`Quat` = `q_LS`, scalar first), `Mag_*` a.u.,
//! `FreeAcc_*` m/s² (L), `Euler_*` degrees (ZYX roll, pitch, yaw). Time from `SampleTimeFine` (µs, u32,
//! unwrapped at the 2^32 wrap), s since the first sample.

use super::text::{self, Text};
use super::xsens::{self, PreambleLine, Table, Vendor};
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
    parse_impl(path, bytes, true)
}

/// `allow_fast`: read plain rows straight from the text in parallel (the result is the same either way;
/// the tests compare both).
fn parse_impl(path: &Path, bytes: &[u8], allow_fast: bool) -> Result<ImuRecording> {
    let t: Text = text::decode(path, bytes)?;
    let mut lines = text::LineCursor::new(&t.text);
    let mut rec = ImuRecording {
        source: SourceInfo { path: path.to_path_buf(), format: FORMAT.into(), dialect: Vec::new() },
        ..Default::default()
    };
    let mut stated_rate = None;
    let mut sep_line = None;
    let (preamble, header) = xsens::read_preamble(lines.by_ref(), is_header_line, |ln, line, kind| {
        match kind {
            PreambleLine::Sep(s) => sep_line = Some(s.to_string()),
            PreambleLine::Blank => {}
            PreambleLine::KeyValue(key, value) => {
                if key.eq_ignore_ascii_case("OutputRate") {
                    stated_rate = text::leading_number(value);
                    if stated_rate.is_none() {
                        return Err(Error::parse(
                            path,
                            ln,
                            line.find(':').map(|p| text::column_of(line, p + 1)).unwrap_or(1),
                            format!("OutputRate: expected a rate such as `60Hz`, found {}", text::show(value)),
                        ));
                    }
                }
                rec.metadata.insert(key.to_string(), value.to_string());
            }
            PreambleLine::Note(key, note) => {
                rec.metadata.entry(key.to_string()).or_insert_with(|| note.to_string());
            }
        }
        Ok(())
    })?;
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
    xsens::parse_body_text(path, &table, &t.text, lines.pos(), header_ln + 1, allow_fast, &mut rec)?;
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::vendor::{self, DotDialect, DotHeader};
    use crate::simulate::sensor::DotRow;

    /// Everything a reader returns, floats as bits (NaN-safe), or the error message.
    fn summary(r: &Result<ImuRecording>) -> String {
        match r {
            Ok(r) => {
                let bits = |v: &[f64]| v.iter().map(|x| format!("{:x}", x.to_bits())).collect::<Vec<_>>().join(",");
                let mut s = format!(
                    "{:x} {:?} {:?} {:?} {:?} {:?} {:?}|{}",
                    r.sample_rate_hz.to_bits(),
                    r.stated_rate_hz,
                    r.source,
                    r.metadata,
                    r.gaps,
                    r.valid,
                    r.packet_counter,
                    bits(&r.time_s)
                );
                for q in [&r.quat_ls, &r.dq].into_iter().flatten() {
                    for q in q {
                        s.push_str(&format!("|{}", bits(q.as_ref().coords.as_slice())));
                    }
                }
                for v in [&r.dv_mps, &r.acc_s_mps2, &r.gyr_s_radps, &r.mag_s, &r.free_acc_l_mps2, &r.euler_deg]
                    .into_iter()
                    .flatten()
                {
                    for v in v {
                        s.push_str(&format!("|{}", bits(v.as_slice())));
                    }
                }
                s
            }
            Err(e) => format!("error: {e}"),
        }
    }

    fn same_both_ways(bytes: &[u8]) {
        let p = Path::new("t.csv");
        let fast = summary(&parse_impl(p, bytes, true));
        let slow = summary(&parse_impl(p, bytes, false));
        if fast != slow {
            let at = fast.bytes().zip(slow.bytes()).position(|(a, b)| a != b).unwrap_or(fast.len().min(slow.len()));
            let from = at.saturating_sub(150);
            panic!(
                "fast and field-by-field differ at byte {at}:\n fast: {}\n slow: {}\ninput: {:?}",
                &fast[from..(at + 150).min(fast.len())],
                &slow[from..(at + 150).min(slow.len())],
                String::from_utf8_lossy(&bytes[..bytes.len().min(3000)])
            );
        }
    }

    /// A simulated-looking recording in every dialect the simulator writes.
    fn dialect_files() -> Vec<Vec<u8>> {
        let h = DotHeader { device_tag: "T".into(), start_time: "2023-03-14_10:21:13_804 GMT+1".into() };
        let mut t: u64 = 4_294_900_000;
        let rows: Vec<DotRow> = (0..400u64)
            .map(|k| {
                let a = k as f64 * 0.05;
                let (sn, cs) = (0.5 * a).sin_cos();
                t += 16_667;
                DotRow {
                    packet_counter: k + 1 + k / 97, // a few lost packets
                    sample_time_fine_us: (t % (1u64 << 32)) as u32,
                    quat: [cs, 0.0, 1e-5 * a, sn],
                    dq: [1.0, 1e-4 * a.sin(), -2e-4, 3e-7],
                    dv: [0.001 * a.cos(), -0.0021, 0.1634],
                    mag: [0.51, -0.23, 0.88],
                }
            })
            .collect();
        [DotDialect::App2021, DotDialect::App2023, DotDialect::Sdk]
            .into_iter()
            .map(|d| vendor::dot_csv_dialect(d, &h, &rows).into_bytes())
            .collect()
    }

    #[test]
    fn fast_rows_read_exactly_like_the_field_path() {
        let mut files = dialect_files();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dot");
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "csv") {
                files.push(std::fs::read(&p).unwrap());
            }
        }
        assert!(files.len() >= 5);
        // Hand-written odd rows: blank lines, CRLF, empty cells, NaN, exponents, extra and missing fields,
        // backwards time, a bad quaternion, status text, spaces, `+`, a lone `.`.
        let head = "PacketCounter,SampleTimeFine,Quat_W,Quat_X,Quat_Y,Quat_Z,Acc_X,Acc_Y,Acc_Z,Status\n";
        for rows in [
            "1,100,1,0,0,0,0.1,0.2,9.8,0\n2,200,1,0,0,0,0.1,0.2,9.8,0\n",
            "1,100,1,0,0,0,0.1,0.2,9.8,0\r\n\r\n2,200,1,0,0,0,0.1,0.2,9.8,3\r\n",
            "1, 100, 1.0, 0.0, 0.0, 0.0, 1.0E-4, -2.5e-3, 9.8, 0\n2, 200, 1.0, 0.0, 0.0, 0.0, +1, .5, 5., 0",
            "1,100,1,0,0,0,,0.2,9.8,0\n2,200,1,0,0,0,NaN,0.2,9.8,0\n3,300,1,0,0,0,inf,1,1,0\n",
            "1,100,1,0,0,0,0.1,0.2,9.8\n2,200,1,0,0,0,0.1,0.2\n",
            "1,100,1,0,0,0,0.1,0.2,9.8,0,extra,more\n2,200,1,0,0,0,0.1,0.2,9.8,0,x\n",
            "1,200,1,0,0,0,0.1,0.2,9.8,0\n2,100,1,0,0,0,0.1,0.2,9.8,0\n",
            "1,100,1,0,0,0,0.1,0.2,9.8,0\n1,200,1,0,0,0,0.1,0.2,9.8,0\n",
            "1,100,0.5,0,0,0,0.1,0.2,9.8,0\n2,200,0,0,0,0,0.1,0.2,9.8,0\n",
            "1,100,1,0,0,0,0.1,0.2,9.8, ok \n2,200,1,0,0,0,0.1,0.2,9.8, 0 \n",
            "1,100,1,0,0,0,.,0.2,9.8,0\n",
            "1,100,1,0,0,0,1.5.3,0.2,9.8,0\n",
            "1,4294967296,1,0,0,0,0.1,0.2,9.8,0\n",
            "1,99999999999999999999999,1,0,0,0,0.1,0.2,9.8,0\n",
            "0001,00100,1,0,0,0,0.1,0.2,9.8,0\n2,200,1,0,0,0,0,0,0,0\n",
            "1,100,1,0,0,0,0.1,0.2,9.8,0\n   \n\t\n2,200,1,0,0,0,0.1,0.2,9.8,0",
            "",
            "\n\n",
        ] {
            files.push(format!("OutputRate:,60Hz\n{head}{rows}").into_bytes());
        }
        for f in &files {
            same_both_ways(f);
            // Overwrite single bytes with characters that matter to the fast path.
            let mut seed = 0x9e37_79b9_7f4a_7c15u64 ^ f.len() as u64;
            for _ in 0..150 {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                let mut m = f.clone();
                if m.is_empty() {
                    break;
                }
                let at = (seed as usize) % m.len();
                m[at] = b", \n\r-.0e9E+N\t"[(seed >> 40) as usize % 13];
                same_both_ways(&m);
            }
        }
    }

    #[test]
    fn big_files_are_read_in_chunks_like_small_ones() {
        // Larger than the one-piece limit, so the parallel chunks are used and their seams are tested.
        let h = DotHeader { device_tag: "T".into(), start_time: "2023-03-14_10:21:13_804 GMT+1".into() };
        let rows: Vec<DotRow> = (0..3000u64)
            .map(|k| {
                let a = k as f64 * 0.01;
                DotRow {
                    packet_counter: k + 1,
                    sample_time_fine_us: (16_667 * k) as u32,
                    quat: [a.cos(), 0.0, 0.0, a.sin()],
                    dq: [1.0, 1e-4, 0.0, 0.0],
                    dv: [0.0, 0.0, 0.1634],
                    mag: [0.5, 0.1, -0.8],
                }
            })
            .collect();
        for d in [DotDialect::App2021, DotDialect::App2023, DotDialect::Sdk] {
            let text = vendor::dot_csv_dialect(d, &h, &rows);
            assert!(text.len() > 1 << 18, "{d:?}: {} bytes", text.len());
            same_both_ways(text.as_bytes());
            // An error in the last chunk keeps its line number.
            let mut bad = text.clone();
            bad.insert(text.find("\n2999,").unwrap() + 6, 'x');
            let e = parse_impl(Path::new("t.csv"), bad.as_bytes(), true).unwrap_err().to_string();
            assert!(e.contains(&format!(":{}:", 12 + 2999)), "{d:?}: {e}");
            same_both_ways(bad.as_bytes());
        }
    }
}
