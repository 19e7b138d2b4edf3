//! Movella (Xsens) DOT CSV, every dialect seen in the wild: 0–11 preamble lines (`sep=,`, `DeviceTag:,…`,
//! `StartTime: ,…`, padded with commas or not), `,` or `, ` separators, trailing separators, fixed or Java
//! float text, LF or CRLF, a UTF-8 BOM, no final newline. Columns are mapped by name.
//!
//! Units after reading: `Acc_*` m/s² (specific force, S), `Gyr_*` deg/s → rad/s (S), `dv[1..3]` m/s per
//! sample interval (S), `dq_*` and `Quat_*` unit quaternions (`Quat` = `q_LS`, scalar first), `Mag_*` a.u.,
//! `FreeAcc_*` m/s² (L), `Euler_*` degrees (ZYX roll, pitch, yaw). Time from `SampleTimeFine` (µs, u32,
//! unwrapped at the 2^32 wrap), s since the first sample.

use super::blocks;
use super::text::{self, Text};
use super::xsens::{self, PreambleLine, Table, Vendor};
use crate::error::{Error, Result};
use crate::model::{ImuRecording, SourceInfo};
use std::path::Path;

/// Format name shown to users.
pub const FORMAT: &str = "Movella DOT CSV";

/// Read a Movella DOT CSV file. The file is read in parts of [`BLOCK_BYTES`], each in line-aligned pieces
/// read from the file and parsed on the thread pool, so its text is never held whole beside the samples
/// (an hour at 120 Hz in full precision is 135 MB of text, 56 MB of samples) and no thread reads the file
/// while the others wait. The first row that is not plain (or any error) sends it to [`parse`] of the whole
/// file, so the recording, and every message with its line and column, are exactly [`parse`]'s.
pub fn read(path: &Path) -> Result<ImuRecording> {
    if let Some(rec) = read_in_blocks(path, BLOCK_BYTES) {
        return Ok(rec);
    }
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read the file: {e}")))?;
    parse(path, &bytes)
}

/// The part size of [`read`], bytes: the rows of one part are added in order while the next part is read.
pub const BLOCK_BYTES: usize = 2 << 20;

/// Whether `line` is the DOT column-header row (first field `PacketCounter` or `SampleTimeFine`).
pub(crate) fn is_header_line(line: &str) -> bool {
    let first = line.trim_start_matches('\u{feff}').split([',', '\t']).next().unwrap_or("").trim();
    first.eq_ignore_ascii_case("PacketCounter") || first.eq_ignore_ascii_case("SampleTimeFine")
}

/// Parse DOT CSV bytes; `path` is used in messages only.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<ImuRecording> {
    parse_impl(path, bytes, true)
}

/// What the file's text is like, for the dialect notes ([`text::Text`]'s flags).
struct TextFlags {
    had_bom: bool,
    lossy: bool,
    crlf: bool,
    no_final_newline: bool,
}

/// The preamble and the header row: the recording with its source, dialect notes and metadata, the
/// header (line number and text) and where the body starts (byte offset in `text`).
struct Head<'a> {
    rec: ImuRecording,
    stated_rate: Option<f64>,
    sep: u8,
    header_ln: usize,
    header_line: &'a str,
    body_start: usize,
}

impl Head<'_> {
    fn table(&self) -> Table<'_> {
        Table {
            vendor: Vendor::Dot,
            sep: self.sep,
            header_line_no: self.header_ln,
            header: self.header_line,
            stated_rate_hz: self.stated_rate,
        }
    }
}

/// `allow_fast`: read plain rows straight from the text in parallel (the result is the same either way;
/// the tests compare both).
fn parse_impl(path: &Path, bytes: &[u8], allow_fast: bool) -> Result<ImuRecording> {
    let t: Text = text::decode(path, bytes)?;
    let flags = TextFlags { had_bom: t.had_bom, lossy: t.lossy, crlf: t.crlf, no_final_newline: t.no_final_newline };
    let mut head = read_head(path, &t.text, &flags)?;
    let mut rec = std::mem::take(&mut head.rec);
    let table = head.table();
    xsens::parse_body_text(path, &table, &t.text, head.body_start, head.header_ln + 1, allow_fast, &mut rec)?;
    Ok(rec)
}

/// The preamble and header of `text` (the file's text, or its first whole lines).
fn read_head<'a>(path: &Path, text: &'a str, t: &TextFlags) -> Result<Head<'a>> {
    let mut lines = text::LineCursor::new(text);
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
    Ok(Head { rec, stated_rate, sep, header_ln, header_line, body_start: lines.pos() })
}

/// [`read`] without the fallback: the preamble and header from the first [`blocks::HEAD_BYTES`], then the body in
/// parts of `block` bytes, each read straight from the file in line-aligned pieces on the thread pool
/// (reading, UTF-8 check and rows in each piece's thread) while the previous part's rows are added in
/// order. A line longer than [`blocks::MAX_LINE_BYTES`], a file that is not UTF-8, a row that is not plain or any
/// error gives `None`.
fn read_in_blocks(path: &Path, block: usize) -> Option<ImuRecording> {
    let f = std::fs::File::open(path).ok()?;
    // The head must hold the first 64 KiB (where `text::decode` looks for CRLF) and the header.
    let hb = blocks::read_head(&f)?;
    let (buf, off, head_end, len) = (&hb.buf, hb.off, hb.end, hb.len);
    let head_text = std::str::from_utf8(hb.text()).ok()?;
    let flags = TextFlags {
        had_bom: off > 0,
        lossy: false,
        crlf: text::has_crlf(&buf[off..]),
        no_final_newline: hb.last_byte != b'\n',
    };
    let head = read_head(path, head_text, &flags).ok()?;
    let header = head.header_line.to_string();
    let (stated_rate, sep, header_ln, body_start) = (head.stated_rate, head.sep, head.header_ln, head.body_start);
    let mut rec = head.rec;
    let table =
        Table { vendor: Vendor::Dot, sep, header_line_no: header_ln, header: &header, stated_rate_hz: stated_rate };
    // Rows expected from the head's line lengths (more only cost a reallocation).
    let sample = &buf[off + body_start..head_end];
    let lines = sample.iter().filter(|&&b| b == b'\n').count().max(1);
    let expected = (len as f64 * lines as f64 / sample.len().max(1) as f64 * 1.01) as usize + 64;
    drop(hb);
    let mut body = xsens::BodyBlocks::new(path, &table, expected)?;
    body.read_body(&f, off + body_start, block)?;
    body.finish(path, &table, &mut rec)?;
    Some(rec)
}

#[cfg(test)]
mod tests {
    use super::super::blocks::MAX_LINE_BYTES;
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
        let h = DotHeader {
            device_tag: "T".into(),
            start_time: "2023-03-14_10:21:13_804 GMT+1".into(),
            output_rate_hz: 60,
        };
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
        let h = DotHeader {
            device_tag: "T".into(),
            start_time: "2023-03-14_10:21:13_804 GMT+1".into(),
            output_rate_hz: 60,
        };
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

    /// [`read`] with blocks of `block` bytes: the blocks, else the whole file.
    fn read_blocks(path: &Path, block: usize) -> Result<ImuRecording> {
        match read_in_blocks(path, block) {
            Some(r) => Ok(r),
            None => parse(path, &std::fs::read(path).unwrap()),
        }
    }

    #[test]
    fn blocks_read_exactly_like_the_whole_text() {
        // Small parts (128 and 256 KiB) over files of 3000 and 9000 rows (0.3–3 MB): many part and piece seams, in
        // every dialect, with CRLF, a BOM, no final newline, blank lines; then errors and odd rows at
        // random places (the blocks give up and the whole file is read: the same message).
        let dir = tempfile::tempdir().unwrap();
        let h = DotHeader {
            device_tag: "T".into(),
            start_time: "2023-03-14_10:21:13_804 GMT+1".into(),
            output_rate_hz: 120,
        };
        let rows = |n: u64| -> Vec<DotRow> {
            (0..n)
                .map(|k| {
                    let a = k as f64 * 0.013;
                    DotRow {
                        packet_counter: k + 1 + k / 1001,
                        sample_time_fine_us: (4_294_000_000u64 + 8_333 * k) as u32,
                        quat: [a.cos(), 0.0, 1e-3 * a, a.sin()],
                        dq: [1.0, 1e-4 * a.sin(), -2e-4, 3e-7],
                        dv: [0.001 * a.cos(), -0.0021, 0.1634],
                        mag: [0.5, 0.1, -0.8],
                    }
                })
                .collect()
        };
        let mut files: Vec<(String, Vec<u8>, bool)> = Vec::new();
        for (n, d) in [(3000, DotDialect::App2021), (9000, DotDialect::App2023), (3000, DotDialect::Sdk)] {
            let text = vendor::dot_csv_dialect(d, &h, &rows(n));
            files.push((format!("{d:?}"), text.clone().into_bytes(), true));
            files.push((format!("{d:?} crlf"), text.replace('\n', "\r\n").into_bytes(), true));
            files.push((format!("{d:?} bom, final newline"), format!("\u{feff}{text}\n").into_bytes(), true));
            let blank = text.replacen("\n2000,", "\n\n  \n2000,", 1).replacen("\n2000, ", "\n\n\n2000, ", 1);
            files.push((format!("{d:?} blank lines"), blank.into_bytes(), true));
            // A row 200 kB long (spaces after its last cell) spans several pieces of a part; one longer than
            // MAX_LINE_BYTES sends the file to the whole-text reader (the same recording).
            for (pad, plain) in [(200_000, true), (MAX_LINE_BYTES + 10, false)] {
                let at = text.find("\n1500,").unwrap();
                let long = format!("{}{}{}", &text[..at], " ".repeat(pad), &text[at..]);
                files.push((format!("{d:?} a row of {pad} B"), long.into_bytes(), plain));
            }
            let mut seed = 0x2545_f491_4f6c_dd1du64 ^ n;
            for k in 0..12 {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                let mut m = text.clone().into_bytes();
                let at = (seed as usize) % m.len();
                m[at] = b", \n-.0e9E+N\t\xff"[(seed >> 40) as usize % 13];
                files.push((format!("{d:?} mutation {k} at byte {at}"), m, false));
            }
        }
        let dot_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dot");
        for e in std::fs::read_dir(dot_dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "csv") {
                files.push((p.display().to_string(), std::fs::read(&p).unwrap(), false));
            }
        }
        for (k, (what, bytes, plain)) in files.iter().enumerate() {
            let path = dir.path().join(format!("f{k}.csv"));
            std::fs::write(&path, bytes).unwrap();
            let want = summary(&parse_impl(&path, bytes, false));
            if *plain {
                assert!(read_in_blocks(&path, 1 << 17).is_some(), "{what}: not read in blocks");
            }
            // Parts of one piece (128 KiB), of 8 pieces of 32 KiB (256 KiB), and the default.
            for block in [1 << 17, 1 << 18, BLOCK_BYTES] {
                let got = summary(&read_blocks(&path, block));
                assert!(got == want, "{what}, blocks of {block} B: differs from the whole text");
            }
        }
    }
}
