//! Generic CSV importers for raw IMU data and marker trajectories, driven by an explicit column mapping.
//!
//! Labs without a Movella DOT bring raw accelerometer + gyroscope exports (x-io NGIMU, NilsPod, Shimmer,
//! APDM, MTw in rate mode …). [`ImuLayout`] says which columns hold what and in which unit; it
//! deserialises from a small TOML block so a manifest can carry it. [`Preset`] names the layouts of the
//! real files under `tests/data/` so they load with one flag (`gaitmap-left`, `gaitmap-right`, `xio`).
//!
//! Headers: one row (x-io: `Time (s),Gyroscope X (deg/s),…`) or two rows (gaitmap: a `sensor` row with
//! `left_sensor`/`right_sensor` and an `axis` row with `acc_x`…`gyr_z`). With two rows a column is named
//! `row1/row2`, e.g. `left_sensor/acc_x`; the first column of gaitmap's file (the sample index) is
//! `sensor/axis`. Names are matched after trimming, exactly first, then case-insensitively.
//!
//! Everything is converted to SI on reading: specific force m/s² (sensor frame S, +9.81 up at rest),
//! angular rate rad/s (S), time s since the first sample.

use crate::error::{Error, Result};
use crate::model::{ImuRecording, MarkerTrajectory, MocapRecording, SourceInfo};
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::path::Path;

/// Standard gravity used to convert accelerations given in g, m/s².
pub const G0_MPS2: f64 = 9.80665;

// The layout types (units, time source, IMU and marker layouts, presets, the manifest formats) are plain
// data in `model::csv_layout`, below every stage; the readers here implement them.
pub use crate::model::csv_layout::{
    AccUnit, GyrUnit, ImuCsvFormat, ImuLayout, MarkerCsvFormat, MarkerLayout, Preset, TimeSource, TimeUnit,
};

/// Recognise a preset layout from the first two lines of a file: x-io's `Time (s),Gyroscope X (deg/s),…`
/// header, or gaitmap's `sensor` / `axis` rows with `left_sensor`/`right_sensor` (then `side` picks the
/// sensor; without it the left one when only it is present, else `None`). `None` if nothing matches.
pub fn detect_preset(path: &Path, side: Option<crate::model::Side>) -> Option<Preset> {
    use std::io::BufRead;
    let f = std::fs::File::open(path).ok()?;
    let mut lines = std::io::BufReader::new(f).lines();
    let l1 = lines.next()?.ok()?;
    let l1 = l1.trim_start_matches('\u{feff}');
    if l1.starts_with("Time (s),Gyroscope X (deg/s)") {
        return Some(Preset::Xio);
    }
    let l2 = lines.next()?.ok()?;
    if l1.starts_with("sensor,") && l2.starts_with("axis,") && l2.contains("acc_x") && l2.contains("gyr_x") {
        let (has_l, has_r) = (l1.contains("left_sensor"), l1.contains("right_sensor"));
        return match side {
            Some(crate::model::Side::Left) if has_l => Some(Preset::GaitmapLeft),
            Some(crate::model::Side::Right) if has_r => Some(Preset::GaitmapRight),
            None if has_l && !has_r => Some(Preset::GaitmapLeft),
            None if has_r && !has_l => Some(Preset::GaitmapRight),
            _ => None,
        };
    }
    None
}

/// Read a raw IMU CSV with a named preset.
pub fn read_with_preset(path: &Path, preset: Preset) -> Result<ImuRecording> {
    let mut rec = read_imu_csv(path, &preset.layout())?;
    rec.metadata.insert("preset".into(), preset.name().into());
    Ok(rec)
}

/// The text of a file, with a file error naming it (a UTF-8 byte-order mark is dropped).
fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read: {e}")))?;
    text_of(path, bytes)
}

/// The file's bytes as text without a UTF-8 byte-order mark; `path` names the file in the error.
fn text_of(path: &Path, bytes: Vec<u8>) -> Result<String> {
    let mut text = String::from_utf8(bytes).map_err(|e| Error::file(path, format!("not UTF-8 text: {e}")))?;
    if text.starts_with('\u{feff}') {
        text.drain(..'\u{feff}'.len_utf8());
    }
    Ok(text)
}

/// A delimited text table read with the `csv` crate (quotes, trimming): header names, the header's line,
/// and the data records, each with its real position in the file so errors name line and column.
struct Table<'a> {
    path: &'a Path,
    text: &'a str,
    delimiter: char,
    /// Column names; with two header rows `row1/row2`.
    names: Vec<String>,
    /// 1-based line of the first header row.
    header_line: usize,
    rows: Vec<csv::StringRecord>,
    /// Byte offset where each line starts (the csv crate's line count skips comment lines; its byte
    /// offsets do not).
    line_starts: Vec<usize>,
}

impl<'a> Table<'a> {
    /// Parse `text`: lines starting with `#` and blank lines are skipped, then `header_rows` (1 or 2)
    /// header rows, then the data rows.
    fn parse(path: &'a Path, text: &'a str, header_rows: usize, delimiter: char) -> Result<Table<'a>> {
        if !(1..=2).contains(&header_rows) {
            return Err(Error::file(path, format!("header_rows must be 1 or 2, got {header_rows}")));
        }
        let delim = u8::try_from(delimiter)
            .ok()
            .filter(|b| b.is_ascii() && *b != b'"' && *b != b'#' && *b != b'\n' && *b != b'\r')
            .ok_or_else(|| {
                Error::file(path, format!("the delimiter must be one ASCII character, got `{delimiter}`"))
            })?;
        let line_starts: Vec<usize> = std::iter::once(0)
            .chain(text.bytes().enumerate().filter(|(_, b)| *b == b'\n').map(|(i, _)| i + 1))
            .collect();
        let line_at = |byte: u64| line_starts.partition_point(|&s| s <= record_start(text, byte as usize));
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .delimiter(delim)
            .from_reader(text.as_bytes());
        let mut headers: Vec<csv::StringRecord> = Vec::new();
        let mut rows = Vec::new();
        for rec in reader.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map(|p| line_at(p.byte())).unwrap_or(0);
                Error::parse(path, line, 0, format!("malformed CSV: {e}"))
            })?;
            if rec.iter().all(str::is_empty) {
                continue; // a blank (or whitespace-only) line
            }
            if headers.len() < header_rows {
                headers.push(rec);
            } else {
                rows.push(rec);
            }
        }
        if headers.len() < header_rows {
            return Err(Error::file(
                path,
                format!("expected {header_rows} header row(s), the file has {}", headers.len()),
            ));
        }
        let names: Vec<String> = if header_rows == 1 {
            headers[0].iter().map(str::to_string).collect()
        } else {
            let w = headers[0].len().max(headers[1].len());
            (0..w).map(|i| format!("{}/{}", headers[0].get(i).unwrap_or(""), headers[1].get(i).unwrap_or(""))).collect()
        };
        let header_line = headers[0].position().map(|p| line_at(p.byte())).unwrap_or(0);
        Ok(Table { path, text, delimiter, names, header_line, rows, line_starts })
    }

    /// Index of the column called `want` (trimmed; exact match first, then case-insensitive).
    fn column(&self, want: &str) -> Result<usize> {
        let w = want.trim();
        let names = &self.names;
        names.iter().position(|n| n == w).or_else(|| names.iter().position(|n| n.eq_ignore_ascii_case(w))).ok_or_else(
            || {
                Error::parse(
                    self.path,
                    self.header_line,
                    0,
                    format!("no column `{w}` in the header (columns: {})", names.join(", ")),
                )
            },
        )
    }

    /// 1-based column, in characters, where field `k` of `rec` starts in the file; for a field the row
    /// does not have, one past the row's last character.
    fn char_column(&self, rec: &csv::StringRecord, k: usize) -> usize {
        let Some(start) = rec.position().map(|p| record_start(self.text, p.byte() as usize)) else { return 0 };
        let Some(raw) = self.text.get(start..) else { return 0 };
        let (mut col, mut field, mut quoted) = (1, 0, false);
        for ch in raw.chars() {
            if field == k {
                return col;
            }
            if (ch == '\n' || ch == '\r') && !quoted {
                break;
            }
            if ch == '"' {
                quoted = !quoted;
            } else if ch == self.delimiter && !quoted {
                field += 1;
            }
            col += 1;
        }
        if field == k {
            col
        } else {
            col.max(1)
        }
    }

    /// 1-based line where `rec` starts.
    fn line(&self, rec: &csv::StringRecord) -> usize {
        rec.position()
            .map(|p| self.line_starts.partition_point(|&s| s <= record_start(self.text, p.byte() as usize)))
            .unwrap_or(0)
    }

    /// A parse error at field `k` of `rec`.
    fn error(&self, rec: &csv::StringRecord, k: usize, message: String) -> Error {
        Error::parse(self.path, self.line(rec), self.char_column(rec, k), message)
    }

    /// Field `k` of `rec` as text; a row too short for it is a "truncated row" error.
    fn text_field<'r>(&self, rec: &'r csv::StringRecord, k: usize, what: &str) -> Result<&'r str> {
        rec.get(k).ok_or_else(|| {
            self.error(
                rec,
                k,
                format!(
                    "truncated row: {} field(s), the header has {}; expected {what} in column {}",
                    rec.len(),
                    self.names.len(),
                    k + 1
                ),
            )
        })
    }

    /// Field `k` of `rec` as a finite number.
    fn number(&self, rec: &csv::StringRecord, k: usize, what: &str) -> Result<f64> {
        let f = self.text_field(rec, k, what)?;
        let v: f64 = f.parse().map_err(|_| self.error(rec, k, format!("expected a number ({what}), found `{f}`")))?;
        if !v.is_finite() {
            return Err(self.error(rec, k, format!("expected a finite number ({what}), found `{f}`")));
        }
        Ok(v)
    }
}

/// Read a raw IMU CSV with an explicit layout. Exact duplicate rows (same time, same values — x-io writes
/// some) are dropped and counted in `metadata["duplicate_rows_dropped"]`; times must not go backwards.
pub fn read_imu_csv(path: &Path, layout: &ImuLayout) -> Result<ImuRecording> {
    parse_imu_csv_text(path, read_text(path)?, layout)
}

/// [`read_imu_csv`] on bytes already in memory (`path` names the file in errors): the fuzz target's entry.
pub fn parse_imu_csv(path: &Path, bytes: &[u8], layout: &ImuLayout) -> Result<ImuRecording> {
    parse_imu_csv_text(path, text_of(path, bytes.to_vec())?, layout)
}

fn parse_imu_csv_text(path: &Path, text: String, layout: &ImuLayout) -> Result<ImuRecording> {
    let table = Table::parse(path, &text, layout.header_rows, layout.delimiter)?;
    let rows = &table.rows;
    let cols3 = |c: &[String; 3]| -> Result<[usize; 3]> {
        Ok([table.column(&c[0])?, table.column(&c[1])?, table.column(&c[2])?])
    };
    let acc_c = cols3(&layout.acc)?;
    let gyr_c = cols3(&layout.gyr)?;
    let mag_c = match &layout.mag {
        Some(m) => Some(cols3(m)?),
        None => None,
    };
    let (time_c, time_scale, fixed_rate) = match &layout.time {
        TimeSource::Column { name, unit } => (Some(table.column(name)?), unit.to_s(), None),
        TimeSource::Rate { rate_hz } => {
            if !(rate_hz.is_finite() && *rate_hz > 0.0) {
                return Err(Error::file(path, format!("layout rate_hz must be > 0, got {rate_hz}")));
            }
            (None, 1.0, Some(*rate_hz))
        }
    };
    let acc_scale = match layout.acc_unit {
        AccUnit::Mps2 => 1.0,
        AccUnit::G => G0_MPS2,
    };
    let gyr_scale = match layout.gyr_unit {
        GyrUnit::Dps => std::f64::consts::PI / 180.0,
        GyrUnit::Radps => 1.0,
    };
    let mut t_raw = Vec::with_capacity(rows.len());
    let mut acc = Vec::with_capacity(rows.len());
    let mut gyr = Vec::with_capacity(rows.len());
    let mut mag = mag_c.map(|_| Vec::with_capacity(rows.len()));
    let mut dropped = 0usize;
    let mut prev: Option<&csv::StringRecord> = None;
    for f in rows {
        if prev.is_some_and(|p| p == f) && time_c.is_some() {
            dropped += 1;
            continue;
        }
        let v3 = |c: [usize; 3], what: &str| -> Result<Vector3<f64>> {
            Ok(Vector3::new(table.number(f, c[0], what)?, table.number(f, c[1], what)?, table.number(f, c[2], what)?))
        };
        let t = match time_c {
            Some(c) => table.number(f, c, "time")? * time_scale,
            None => t_raw.len() as f64 / fixed_rate.unwrap_or(1.0),
        };
        if let Some(&tp) = t_raw.last() {
            if t < tp {
                let c = time_c.unwrap_or(0);
                return Err(table.error(f, c, format!("time goes backwards ({t} s after {tp} s)")));
            }
        }
        t_raw.push(t);
        acc.push(v3(acc_c, "acceleration")? * acc_scale);
        gyr.push(v3(gyr_c, "angular rate")? * gyr_scale);
        if let (Some(m), Some(c)) = (mag.as_mut(), mag_c) {
            m.push(v3(c, "magnetic field")?);
        }
        prev = Some(f);
    }
    let n = t_raw.len();
    if n < 2 {
        return Err(Error::file(path, format!("expected at least 2 data rows, found {n}")));
    }
    let t0 = t_raw[0];
    let time_s: Vec<f64> = t_raw.iter().map(|t| t - t0).collect();
    let dur = time_s[n - 1];
    if dur <= 0.0 {
        return Err(Error::file(path, "all samples have the same time"));
    }
    let mut metadata = BTreeMap::new();
    let mut dialect = vec![format!("{} header row(s)", layout.header_rows)];
    if dropped > 0 {
        metadata.insert("duplicate_rows_dropped".into(), dropped.to_string());
        dialect.push(format!("{dropped} exact duplicate rows dropped"));
    }
    let jitter = crate::model::timing_jitter(&time_s);
    if time_c.is_some() {
        dialect.push(format!("timestamps: relative SD of the sample interval {:.1} %", jitter * 100.0));
    }
    Ok(ImuRecording {
        source: SourceInfo { path: path.to_path_buf(), format: layout.format_name.clone(), dialect },
        sample_rate_hz: fixed_rate.unwrap_or((n - 1) as f64 / dur),
        stated_rate_hz: fixed_rate,
        time_s,
        acc_s_mps2: Some(acc),
        gyr_s_radps: Some(gyr),
        mag_s: mag,
        valid: vec![true; n],
        metadata,
        ..Default::default()
    })
}

/// Read a marker CSV with two header rows (marker names; axes `x`, `y`, `z`). Columns whose axis is not
/// x/y/z (an index column) are ignored. Empty or NaN fields are "not seen".
pub fn read_marker_csv(path: &Path, layout: &MarkerLayout) -> Result<MocapRecording> {
    parse_marker_csv_text(path, read_text(path)?, layout)
}

/// [`read_marker_csv`] on bytes already in memory (`path` names the file in errors): the fuzz target's entry.
pub fn parse_marker_csv(path: &Path, bytes: &[u8], layout: &MarkerLayout) -> Result<MocapRecording> {
    parse_marker_csv_text(path, text_of(path, bytes.to_vec())?, layout)
}

fn parse_marker_csv_text(path: &Path, text: String, layout: &MarkerLayout) -> Result<MocapRecording> {
    if layout.header_rows != 2 {
        return Err(Error::file(path, "the generic marker reader needs 2 header rows (marker, axis)"));
    }
    if !(layout.rate_hz.is_finite() && layout.rate_hz > 0.0 && layout.unit_m > 0.0) {
        return Err(Error::file(path, "marker layout needs rate_hz > 0 and unit_m > 0"));
    }
    let table = Table::parse(path, &text, 2, layout.delimiter)?;
    let (names, rows) = (&table.names, &table.rows);
    // marker name → [col x, col y, col z]
    let mut order: Vec<String> = Vec::new();
    let mut cols: BTreeMap<String, [Option<usize>; 3]> = BTreeMap::new();
    for (i, n) in names.iter().enumerate() {
        let (m, ax) = n.split_once('/').unwrap_or((n.as_str(), ""));
        let k = match ax.to_ascii_lowercase().as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => continue,
        };
        if m.is_empty() {
            return Err(Error::parse(path, table.header_line, 0, format!("axis column {} has no marker name", i + 1)));
        }
        if !cols.contains_key(m) {
            order.push(m.to_string());
        }
        cols.entry(m.to_string()).or_insert([None; 3])[k] = Some(i);
    }
    let mut markers = Vec::new();
    let mut idx = Vec::new();
    for m in &order {
        let c = cols[m];
        match c {
            [Some(x), Some(y), Some(z)] => {
                idx.push([x, y, z]);
                markers.push(MarkerTrajectory { name: m.clone(), positions_m: Vec::with_capacity(rows.len()) });
            }
            _ => {
                return Err(Error::parse(
                    path,
                    table.header_line,
                    0,
                    format!("marker `{m}` lacks one of the x, y, z columns"),
                ))
            }
        }
    }
    if markers.is_empty() {
        return Err(Error::file(path, "no marker columns (expected a marker-name row and an x/y/z axis row)"));
    }
    for f in rows {
        for (m, c) in markers.iter_mut().zip(&idx) {
            let mut v = [0.0; 3];
            let mut seen = true;
            for k in 0..3 {
                let s = table.text_field(f, c[k], "a coordinate")?;
                if s.is_empty() || s.eq_ignore_ascii_case("nan") {
                    seen = false;
                    continue;
                }
                v[k] = s
                    .parse::<f64>()
                    .map_err(|_| table.error(f, c[k], format!("expected a coordinate, found `{s}`")))?;
                if !v[k].is_finite() {
                    seen = false;
                }
            }
            m.positions_m.push(seen.then(|| Vector3::new(v[0], v[1], v[2]) * layout.unit_m));
        }
    }
    let n = rows.len();
    Ok(MocapRecording {
        source: SourceInfo {
            path: path.to_path_buf(),
            format: "marker CSV (two header rows)".into(),
            dialect: vec![format!("{} markers, unit {} m", markers.len(), layout.unit_m)],
        },
        rate_hz: layout.rate_hz,
        time_s: (0..n).map(|i| i as f64 / layout.rate_hz).collect(),
        markers,
        events: Vec::new(),
        metadata: BTreeMap::new(),
    })
}

impl ImuCsvFormat {
    /// Read one file with this format.
    pub fn read(&self, path: &Path) -> Result<ImuRecording> {
        match self.preset {
            Some(p) => read_with_preset(path, p),
            None => read_imu_csv(path, &self.layout),
        }
    }
}

impl MarkerCsvFormat {
    /// Read one file with this format; positions in metres, lab frame.
    pub fn read(&self, path: &Path) -> Result<MocapRecording> {
        let mut rec = read_marker_csv(path, &self.layout)?;
        let pairs: Vec<(&str, &str)> = self.rename.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
        rename_markers(&mut rec, &pairs)?;
        Ok(rec)
    }
}

/// Metres per unit for a marker-CSV unit name (`mm`, `cm`, `m`).
pub fn length_unit_m(unit: &str) -> Option<f64> {
    match unit.trim().to_ascii_lowercase().as_str() {
        "mm" => Some(0.001),
        "cm" => Some(0.01),
        "m" => Some(1.0),
        _ => None,
    }
}

/// Rename markers: every `(from, to)` pair renames marker `from` to `to` (e.g. `("L_FCC", "heel")`).
/// Returns an error naming a `from` that the recording does not have.
pub fn rename_markers(rec: &mut MocapRecording, map: &[(&str, &str)]) -> Result<()> {
    for (from, to) in map {
        let m = rec.markers.iter_mut().find(|m| m.name == *from).ok_or_else(|| {
            Error::Other(format!("{}: no marker `{from}` to rename to `{to}`", rec.source.path.display()))
        })?;
        m.name = to.to_string();
    }
    Ok(())
}

/// Byte offset where the record the csv crate reports at `byte` really starts: its position is where
/// it began reading, before the blank lines and `#` comment lines it skipped.
fn record_start(text: &str, mut byte: usize) -> usize {
    let b = text.as_bytes();
    while byte < b.len() {
        match b[byte] {
            b'\n' => byte += 1,
            b'\r' if b.get(byte + 1) == Some(&b'\n') => byte += 2,
            b'#' => match b[byte..].iter().position(|&c| c == b'\n') {
                Some(k) => byte += k + 1,
                None => return b.len(),
            },
            _ => break,
        }
    }
    byte
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn tmp(text: &str) -> tempfile::NamedTempFile {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        f.write_all(text.as_bytes()).unwrap();
        f
    }

    #[test]
    fn two_row_header_and_units() {
        let f =
            tmp("sensor,l,l,l,l,l,l\naxis,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z\n0,1,0,9.8,180,0,0\n1,1,0,9.8,0,90,0\n");
        let layout = ImuLayout {
            header_rows: 2,
            delimiter: ',',
            time: TimeSource::Rate { rate_hz: 100.0 },
            acc: ["l/acc_x".into(), "l/acc_y".into(), "l/acc_z".into()],
            acc_unit: AccUnit::Mps2,
            gyr: ["l/gyr_x".into(), "l/gyr_y".into(), "l/gyr_z".into()],
            gyr_unit: GyrUnit::Dps,
            mag: None,
            format_name: "t".into(),
        };
        let r = read_imu_csv(f.path(), &layout).unwrap();
        assert_eq!(r.len(), 2);
        assert!((r.gyr_s_radps.as_ref().unwrap()[0].x - std::f64::consts::PI).abs() < 1e-12);
        assert!((r.time_s[1] - 0.01).abs() < 1e-12);
    }

    #[test]
    fn xio_units_duplicates_and_bad_field() {
        let h = "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)\n";
        let f = tmp(&format!(
            "{h}0,0,0,0,0,0,1\n0.0025,0,0,0,0,0,1\n0.0025,0,0,0,0,0,1\n0.005,0,0,57.29577951308232,0,0,1\n"
        ));
        let r = read_with_preset(f.path(), Preset::Xio).unwrap();
        assert_eq!(r.len(), 3);
        assert_eq!(r.metadata["duplicate_rows_dropped"], "1");
        assert!((r.acc_s_mps2.as_ref().unwrap()[0].z - G0_MPS2).abs() < 1e-12);
        assert!((r.gyr_s_radps.as_ref().unwrap()[2].z - 1.0).abs() < 1e-9);
        let f = tmp(&format!("{h}0,0,0,0,0,0,1\n0.0025,0,x,0,0,0,1\n"));
        let e = read_with_preset(f.path(), Preset::Xio).unwrap_err().to_string();
        assert!(e.contains(":3:10:") && e.contains("`x`"), "{e}");
        let f = tmp("a,b\n1,2\n");
        let e = read_with_preset(f.path(), Preset::Xio).unwrap_err().to_string();
        assert!(e.contains("no column `Accelerometer X (g)`"), "{e}");
    }

    #[test]
    fn detects_layouts() {
        use crate::model::Side;
        let f = tmp("sensor,left_sensor,right_sensor\naxis,acc_x,acc_x,gyr_x\n0,1,2,3\n");
        assert_eq!(detect_preset(f.path(), Some(Side::Right)), Some(Preset::GaitmapRight));
        assert_eq!(detect_preset(f.path(), Some(Side::Left)), Some(Preset::GaitmapLeft));
        assert_eq!(detect_preset(f.path(), None), None);
        let f = tmp("Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s)\n0,0,0\n");
        assert_eq!(detect_preset(f.path(), None), Some(Preset::Xio));
        let f = tmp("PacketCounter,SampleTimeFine\n1,2\n");
        assert_eq!(detect_preset(f.path(), None), None);
    }

    #[test]
    fn presets_by_name() {
        assert_eq!(Preset::from_name("GAITMAP-left").unwrap(), Preset::GaitmapLeft);
        assert_eq!(Preset::from_name("x-io").unwrap(), Preset::Xio);
        assert!(Preset::from_name("dot").unwrap_err().to_string().contains("gaitmap-right"));
        for (p, n) in Preset::ALL {
            assert_eq!(p.name(), n);
        }
    }

    #[test]
    fn layout_from_toml() {
        let t = r#"
header_rows = 1
time = { column = { name = "t_ms", unit = "ms" } }
acc = ["ax", "ay", "az"]
acc_unit = "g"
gyr = ["gx", "gy", "gz"]
gyr_unit = "radps"
"#;
        let l: ImuLayout = toml::from_str(t).unwrap();
        let f = tmp("t_ms,ax,ay,az,gx,gy,gz\n1000,0,0,1,0,0,1\n1010,0,0,1,0,0,1\n");
        let r = read_imu_csv(f.path(), &l).unwrap();
        assert!((r.time_s[1] - 0.01).abs() < 1e-12 && (r.sample_rate_hz - 100.0).abs() < 1e-6);
    }

    #[test]
    fn markers_two_rows_missing_and_rename() {
        let f = tmp(",A,A,A,B,B,B\n,x,y,z,x,y,z\n0,1000,0,0,,,\n1,1000,10,0,5,5,5\n");
        let mut r = read_marker_csv(f.path(), &MarkerLayout::gaitmap()).unwrap();
        assert_eq!(r.markers.len(), 2);
        assert!(r.markers[1].positions_m[0].is_none());
        assert!((r.markers[0].positions_m[1].unwrap() - Vector3::new(1.0, 0.01, 0.0)).norm() < 1e-12);
        rename_markers(&mut r, &[("A", "heel")]).unwrap();
        assert!(r.marker("heel").is_some());
        assert!(rename_markers(&mut r, &[("Z", "toe")]).is_err());
    }

    #[test]
    fn errors_name_the_real_line_and_the_column_in_characters() {
        let layout = Preset::Xio.layout();
        let h = "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)\n";
        // Two comment lines and a blank line before the header: the header is line 4.
        let f = tmp("# exported\n# by hand\n\nTime (s),a\n0,1\n");
        let e = read_imu_csv(f.path(), &layout).unwrap_err().to_string();
        assert!(e.contains(":4:0: no column `Accelerometer X (g)`"), "{e}");
        // A bad field after multi-byte characters and a quoted comma: the column counts characters.
        let f = tmp(&format!("{h}0,0,0,0,0,0,1\n0.01,\"0\",0,0,0,0,1\n0.02,0,\"1,5\",0,0,0,1\n"));
        let e = read_imu_csv(f.path(), &layout).unwrap_err().to_string();
        assert!(e.contains(":4:8:") && e.contains("`1,5`"), "{e}");
        let f = tmp(&format!("{h}0,0,0,0,0,0,1\n0.01,0,0,0,0,é,1\n"));
        let e = read_imu_csv(f.path(), &layout).unwrap_err().to_string();
        assert!(e.contains(":3:14:") && e.contains("`é`"), "{e}");
        // A short row is a truncated row, at the end of the line.
        let f = tmp(&format!("{h}0,0,0,0,0,0,1\n0.01,0,0,0\n"));
        let e = read_imu_csv(f.path(), &layout).unwrap_err().to_string();
        assert!(e.contains(":3:11: truncated row: 4 field(s), the header has 7"), "{e}");
    }

    #[test]
    fn marker_short_row_is_truncated_not_missing() {
        let f = tmp(",A,A,A,B,B,B\n,x,y,z,x,y,z\n0,1000,0,0,5,5,5\n1,1000,10,0\n");
        let e = read_marker_csv(f.path(), &MarkerLayout::gaitmap()).unwrap_err().to_string();
        assert!(e.contains(":4:12: truncated row: 4 field(s), the header has 7"), "{e}");
        let f = tmp(",A,A\n,x,y\n0,1,2\n");
        let e = read_marker_csv(f.path(), &MarkerLayout::gaitmap()).unwrap_err().to_string();
        assert!(e.contains(":1:0: marker `A` lacks one of the x, y, z columns"), "{e}");
    }
}
