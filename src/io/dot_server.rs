//! Movella (Xsens) **DOT Server** CSV: the file the DOT Server (the PC program that streams several DOT
//! sensors over Bluetooth) writes, every sensor's packets interleaved in one file.
//!
//! ```text
//! sep=,
//! Measurement Mode:,Extended (Quaternion)
//! StartTime:,Fri, 18 Dec 2026 03:16:42 GMT
//! © Xsens Technologies B. V. 2005-2026
//!
//! Timestamp,Address,Quaternion_w,Quaternion_x,Quaternion_y,Quaternion_z,FreeAcc_x,FreeAcc_y,FreeAcc_z,Status,ClipCountAcc,ClipCountGyr
//! 3012345678.125,D4:22:CD:00:05:E2,0.707,0,0,0.707,0.01,-0.02,0.03,0,0,0
//! 3012345680.500,D4:22:CD:00:06:1A,…
//! ```
//!
//! `Timestamp` is in µs with a fractional part (the server's PC clock, corrected per sensor from the sensor's
//! own clock), `Address` is the sensor's Bluetooth address. Columns are mapped by name, so the other
//! measurement modes read too (`Euler_*` deg, `Acc_*` m/s², `Gyr_*` deg/s, `Mag_*` a.u.); columns fpalab
//! does not use are listed in `metadata["ignored_columns"]`, and extra unnamed fields at the end of a row (a
//! trigger column some set-ups append) are ignored and counted.
//!
//! One recording is one sensor: [`parse`] picks it by address ([`same_address`]: case, `:` and `-` do not
//! matter); a file with several sensors and no address given is an error that lists them ([`sensors`]).
//!
//! After reading (the same units as [`crate::model::ImuRecording`]): `Quaternion_*` = `q_LS` (scalar first),
//! `FreeAcc_*` m/s² in L (gravity removed), time in s since the sensor's first row. There is no packet counter:
//! lost packets are found from time steps longer than 1.5 sample intervals. What the *Extended (Quaternion)*
//! mode can and cannot support is said in `docs/realdata.md` (no `dq`/`dv`, no raw accelerometer or gyroscope;
//! [`crate::signal::inertial::from_recording`] derives the estimator's inputs from the orientation and the
//! free acceleration).

use super::text::{self, column_of, parse_f64, show, Text};
use super::xsens::{self, CellValue, GroupLayout, GroupRows, PreambleLine, RowError};
use super::xsens::{ACC, EULER, FREE_ACC as FREE, GYR, MAG, N_GROUPS, QUAT, WIDTH};
use crate::error::{Error, Result};
use crate::model::{Gap, ImuRecording, SourceInfo};
use std::path::Path;

/// Format name shown to users.
pub const FORMAT: &str = "Movella DOT Server CSV";

/// A quaternion whose norm differs from 1 by more than this is an error (as for the DOT app's CSV).
pub const QUAT_NORM_TOLERANCE: f64 = super::xsens::QUAT_NORM_TOLERANCE;

/// Whether `line` is the DOT Server column-header row (`Timestamp,Address,…`).
pub(crate) fn is_header_line(line: &str) -> bool {
    let mut f = line.trim_start_matches('\u{feff}').split(',').map(str::trim);
    f.next().is_some_and(|a| a.eq_ignore_ascii_case("Timestamp"))
        && f.next().is_some_and(|b| b.eq_ignore_ascii_case("Address"))
}

/// Whether two sensor addresses are the same: case, `:`, `-` and spaces ignored (`D4:22:CD:00:05:E2`,
/// `d422cd0005e2` and `D4-22-CD-00-05-E2` are one sensor).
pub fn same_address(a: &str, b: &str) -> bool {
    let norm = |s: &str| -> String {
        s.chars().filter(|c| !matches!(c, ':' | '-' | ' ')).map(|c| c.to_ascii_lowercase()).collect()
    };
    norm(a) == norm(b)
}

/// One sensor of a DOT Server file, as `fpalab inspect` lists them.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorSummary {
    /// Bluetooth address as the file writes it.
    pub address: String,
    /// Data rows of this sensor.
    pub rows: usize,
    /// Line of its first row (1-based).
    pub first_line: usize,
    /// Sample rate from the median timestamp step, Hz.
    pub rate_hz: f64,
    /// Last minus first timestamp, s.
    pub duration_s: f64,
    /// Lost packets (time steps longer than 1.5 sample intervals) and the samples they lost.
    pub gaps: usize,
    pub lost_samples: u64,
}

// The column groups of this format (the DOT readers' groups, `io::xsens`), as its header names them.
const GROUPS: [(usize, &str); 6] = [
    (QUAT, "Quaternion_w..z"),
    (EULER, "Euler_x..z"),
    (FREE, "FreeAcc_x..z"),
    (ACC, "Acc_x..z"),
    (GYR, "Gyr_x..z"),
    (MAG, "Mag_x..z"),
];

fn group_name(g: usize) -> &'static str {
    GROUPS.iter().find(|x| x.0 == g).map_or("?", |x| x.1)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Col {
    Timestamp,
    Address,
    Status,
    ClipAcc,
    ClipGyr,
    Group(usize, usize),
}

fn map_name(name: &str) -> Option<Col> {
    let n = name.trim().to_ascii_lowercase();
    let xyz = |s: &str| match s {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        _ => None,
    };
    Some(match n.as_str() {
        "timestamp" => Col::Timestamp,
        "address" => Col::Address,
        "status" => Col::Status,
        "clipcountacc" => Col::ClipAcc,
        "clipcountgyr" | "clipcountgyro" => Col::ClipGyr,
        _ => {
            let (prefix, rest) = n.split_once('_')?;
            match prefix {
                "quaternion" | "quat" => Col::Group(
                    QUAT,
                    match rest {
                        "w" => 0,
                        "x" => 1,
                        "y" => 2,
                        "z" => 3,
                        _ => return None,
                    },
                ),
                "euler" => Col::Group(EULER, xyz(rest)?),
                "freeacc" => Col::Group(FREE, xyz(rest)?),
                "acc" => Col::Group(ACC, xyz(rest)?),
                "gyr" | "gyro" => Col::Group(GYR, xyz(rest)?),
                "mag" => Col::Group(MAG, xyz(rest)?),
                _ => return None,
            }
        }
    })
}

/// The rows of one sensor while reading.
#[derive(Default)]
struct Sensor {
    address: String,
    first_line: usize,
    /// Timestamp, µs, and the line it came from.
    ts_us: Vec<f64>,
    last_line: usize,
    /// The data groups, built as the DOT readers build them.
    rows: GroupRows,
    clip_acc_samples: usize,
    clip_gyr_samples: usize,
    status_nonzero: usize,
}

/// Everything read from a file: preamble metadata, dialect notes, the columns, every sensor.
struct Parsed {
    metadata: Vec<(String, String)>,
    dialect: Vec<String>,
    header_line: usize,
    address_col: usize,
    names: Vec<String>,
    ignored: Vec<String>,
    groups: GroupLayout,
    has_clip: bool,
    has_status: bool,
    extra_field_rows: usize,
    sensors: Vec<Sensor>,
}

fn parse_all(path: &Path, bytes: &[u8]) -> Result<Parsed> {
    let t: Text = text::decode(path, bytes)?;
    let mut lines = text::lines(&t.text);
    let mut metadata = Vec::new();
    let mut dialect = Vec::new();
    let (preamble, header) = xsens::read_preamble(lines.by_ref(), is_header_line, |_, _, kind| {
        match kind {
            PreambleLine::Sep(s) => dialect.push(format!("`sep={s}` line")),
            PreambleLine::Blank => {}
            PreambleLine::KeyValue(k, v) | PreambleLine::Note(k, v) => metadata.push((k.to_string(), v.to_string())),
        }
        Ok(())
    })?;
    let Some((header_ln, header_line)) = header else {
        return Err(Error::parse(
            path,
            1,
            1,
            "no header row: expected a line starting with `Timestamp,Address` within the first lines (a Movella DOT \
             Server CSV)",
        ));
    };
    dialect.insert(0, format!("preamble: {preamble} line(s)"));
    dialect.push(if t.crlf { "CRLF line endings".into() } else { "LF line endings".into() });
    if t.had_bom {
        dialect.push("UTF-8 BOM".into());
    }
    if t.lossy {
        dialect.push("not valid UTF-8 (decoded lossily)".into());
    }

    let mut fields: Vec<(usize, &str)> = Vec::with_capacity(32);
    text::split_fields(header_line, b',', &mut fields);
    while fields.len() > 2 && fields.last().is_some_and(|f| f.1.is_empty()) {
        fields.pop();
    }
    let names: Vec<String> = fields.iter().map(|f| f.1.to_string()).collect();
    let hcol = |i: usize| column_of(header_line, fields.get(i).map(|f| f.0).unwrap_or(0));
    let (mut ts_idx, mut addr_idx, mut status_idx, mut clip_acc_idx, mut clip_gyr_idx) = (None, None, None, None, None);
    let mut slot = [[None::<usize>; 9]; N_GROUPS];
    let mut ignored = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let target = match map_name(name) {
            Some(Col::Timestamp) => &mut ts_idx,
            Some(Col::Address) => &mut addr_idx,
            Some(Col::Status) => &mut status_idx,
            Some(Col::ClipAcc) => &mut clip_acc_idx,
            Some(Col::ClipGyr) => &mut clip_gyr_idx,
            Some(Col::Group(g, k)) => &mut slot[g][k],
            None => {
                if !name.is_empty() {
                    ignored.push(name.clone());
                }
                continue;
            }
        };
        if target.replace(i).is_some() {
            return Err(Error::parse(
                path,
                header_ln,
                hcol(i),
                format!("column {} appears twice in the header", show(name)),
            ));
        }
    }
    let (Some(ts_idx), Some(addr_idx)) = (ts_idx, addr_idx) else {
        return Err(Error::parse(path, header_ln, 1, "missing required columns Timestamp and Address"));
    };
    let address_col = hcol(addr_idx);
    let mut present = [false; N_GROUPS];
    for (g, name) in GROUPS {
        let have = slot[g][..WIDTH[g]].iter().filter(|s| s.is_some()).count();
        if have == WIDTH[g] {
            present[g] = true;
        } else if have > 0 {
            return Err(Error::parse(
                path,
                header_ln,
                1,
                format!(
                    "missing required column(s) of the {name} group: the header has {have} of its {} columns",
                    WIDTH[g]
                ),
            ));
        }
    }
    let groups = GroupLayout { slot, present, gyr_scale: std::f64::consts::PI / 180.0 };
    if !present.iter().any(|&p| p) {
        return Err(Error::parse(
            path,
            header_ln,
            1,
            format!(
                "missing required columns: no data columns fpalab can use (found: {}); expected Quaternion_w..z, \
                 Euler_x..z, FreeAcc_x..z, Acc_x..z or Gyr_x..z",
                names.join(", ")
            ),
        ));
    }
    let required = [Some(ts_idx), Some(addr_idx)]
        .into_iter()
        .flatten()
        .chain(slot.iter().flatten().flatten().copied())
        .max()
        .unwrap_or(0)
        + 1;

    let mut sensors: Vec<Sensor> = Vec::new();
    let mut extra_field_rows = 0usize;
    for (ln, line) in lines {
        if line.trim().trim_matches(',').is_empty() {
            continue;
        }
        text::split_fields(line, b',', &mut fields);
        if fields.len() < required {
            let what = names.get(fields.len()).map(String::as_str).unwrap_or("?");
            return Err(Error::parse(
                path,
                ln,
                column_of(line, line.len()),
                format!(
                    "truncated row: {} field(s), the header has {}; expected a value for column {}",
                    fields.len(),
                    names.len(),
                    show(what)
                ),
            ));
        }
        if fields[names.len().min(fields.len())..].iter().any(|f| !f.1.is_empty()) {
            extra_field_rows += 1;
        }
        let cell_err = |i: usize, expected: &str| {
            let (off, cell) = fields[i];
            Error::parse(
                path,
                ln,
                column_of(line, off),
                format!("column {}: expected {expected}, found {}", show(&names[i]), show(cell)),
            )
        };
        let address = fields[addr_idx].1;
        if address.is_empty() {
            return Err(cell_err(addr_idx, "a sensor address (the Bluetooth address, e.g. D4:22:CD:00:05:E2)"));
        }
        let ts = parse_f64(fields[ts_idx].1)
            .filter(|v| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| cell_err(ts_idx, "a timestamp in µs (a non-negative number)"))?;
        let k = match sensors.iter().position(|s| s.address == address) {
            Some(k) => k,
            None => {
                sensors.push(Sensor { address: address.to_string(), first_line: ln, ..Default::default() });
                sensors.len() - 1
            }
        };
        let s = &mut sensors[k];
        if let Some(&prev) = s.ts_us.last() {
            if ts <= prev {
                let (off, _) = fields[ts_idx];
                return Err(Error::parse(
                    path,
                    ln,
                    column_of(line, off),
                    format!(
                        "timestamps of sensor {address} go backwards or repeat: {ts} µs follows {prev} µs (line {}); \
                         expected increasing times per sensor",
                        s.last_line
                    ),
                ));
            }
        }
        s.ts_us.push(ts);
        s.last_line = ln;
        let cell = |i: usize| {
            let c = fields[i].1;
            if c.is_empty() {
                CellValue::Empty
            } else {
                parse_f64(c).map_or(CellValue::Bad, CellValue::Number)
            }
        };
        s.rows.push(&groups, cell).map_err(|e| match e {
            RowError::QuatNorm { g, n } => Error::parse(
                path,
                ln,
                column_of(line, fields[groups.slot[g][0].unwrap_or(0)].0),
                format!(
                    "columns {}: expected a unit quaternion (norm 1 ± {QUAT_NORM_TOLERANCE}), found norm {n:.6}",
                    group_name(g)
                ),
            ),
            RowError::Cell(i, expected) => cell_err(i, expected),
            // No time or matrix columns are read through the groups here.
            _ => cell_err(ts_idx, "a valid row"),
        })?;
        let nonzero = |idx: Option<usize>| {
            idx.and_then(|i| fields.get(i)).is_some_and(|f| !f.1.is_empty() && parse_f64(f.1).is_some_and(|v| v != 0.0))
        };
        if nonzero(clip_acc_idx) {
            s.clip_acc_samples += 1;
        }
        if nonzero(clip_gyr_idx) {
            s.clip_gyr_samples += 1;
        }
        if nonzero(status_idx) {
            s.status_nonzero += 1;
        }
    }
    if sensors.is_empty() {
        return Err(Error::parse(
            path,
            header_ln,
            1,
            "header row but no data rows: expected at least one sample after the header",
        ));
    }
    Ok(Parsed {
        metadata,
        dialect,
        header_line: header_ln,
        address_col,
        names,
        ignored,
        groups,
        has_clip: clip_acc_idx.is_some() || clip_gyr_idx.is_some(),
        has_status: status_idx.is_some(),
        extra_field_rows,
        sensors,
    })
}

/// Rate (Hz) from the median timestamp step and the gaps of one sensor (time steps > 1.5 sample intervals).
fn rate_and_gaps(time_s: &[f64]) -> (f64, Vec<Gap>) {
    let dts: Vec<f64> = time_s.windows(2).map(|w| w[1] - w[0]).collect();
    let rate = match text::median(&dts) {
        Some(dt) if dt > 0.0 => 1.0 / dt,
        _ => 0.0,
    };
    let gaps = if rate > 0.0 { super::xsens::time_jump_gaps(time_s, rate) } else { Vec::new() };
    (rate, gaps)
}

fn summary(s: &Sensor) -> SensorSummary {
    let t0 = s.ts_us[0];
    let time: Vec<f64> = s.ts_us.iter().map(|t| (t - t0) * 1e-6).collect();
    let (rate_hz, gaps) = rate_and_gaps(&time);
    SensorSummary {
        address: s.address.clone(),
        rows: s.ts_us.len(),
        first_line: s.first_line,
        rate_hz,
        duration_s: time.last().copied().unwrap_or(0.0),
        gaps: gaps.len(),
        lost_samples: gaps.iter().map(|g| g.missing_samples).sum(),
    }
}

/// The sensors of a DOT Server file, in the order they first appear.
pub fn sensors(path: &Path, bytes: &[u8]) -> Result<Vec<SensorSummary>> {
    Ok(parse_all(path, bytes)?.sensors.iter().map(summary).collect())
}

fn list(sensors: &[Sensor]) -> String {
    sensors.iter().map(|s| format!("{} ({} rows)", s.address, s.ts_us.len())).collect::<Vec<_>>().join(", ")
}

/// Read one sensor of a DOT Server file. `sensor` is its address ([`same_address`]); `None` is allowed when
/// the file holds one sensor only. `path` is used in messages.
pub fn parse(path: &Path, bytes: &[u8], sensor: Option<&str>) -> Result<ImuRecording> {
    let mut p = parse_all(path, bytes)?;
    let k = match sensor {
        Some(want) => p.sensors.iter().position(|s| same_address(&s.address, want)).ok_or_else(|| {
            Error::parse(
                path,
                p.header_line,
                p.address_col,
                format!("no sensor with address `{want}` in this file; it holds {}", list(&p.sensors)),
            )
        })?,
        None if p.sensors.len() == 1 => 0,
        None => {
            return Err(Error::parse(
                path,
                p.header_line,
                p.address_col,
                format!(
                    "the file holds {} sensors ({}): choose one with `--sensor ADDRESS` on the command line or \
                     `[imu] sensor = \"ADDRESS\"` in session.toml (`fpalab inspect FILE` lists them)",
                    p.sensors.len(),
                    list(&p.sensors)
                ),
            ))
        }
    };
    let n_sensors = p.sensors.len();
    let all = list(&p.sensors);
    let s = p.sensors.swap_remove(k);
    let t0 = s.ts_us[0];
    let time_s: Vec<f64> = s.ts_us.iter().map(|t| (t - t0) * 1e-6).collect();
    let (rate, gaps) = rate_and_gaps(&time_s);
    if rate.is_nan() || rate <= 0.0 {
        return Err(Error::parse(
            path,
            s.first_line,
            1,
            format!(
                "sensor {}: cannot derive the sample rate from {} row(s); expected at least two samples",
                s.address,
                s.ts_us.len()
            ),
        ));
    }
    let mut rec = ImuRecording {
        source: SourceInfo { path: path.to_path_buf(), format: FORMAT.into(), dialect: p.dialect },
        sample_rate_hz: rate,
        ..Default::default()
    };
    rec.source.dialect.push(format!("{n_sensors} sensor(s) interleaved"));
    if p.extra_field_rows > 0 {
        rec.source.dialect.push(format!("{} row(s) with unnamed extra fields (ignored)", p.extra_field_rows));
    }
    for (k, v) in p.metadata {
        rec.metadata.insert(k, v);
    }
    rec.metadata.insert("sensor".into(), s.address.clone());
    rec.metadata.insert("sensors_in_file".into(), all);
    rec.metadata.insert("columns".into(), p.names.join(", "));
    if !p.ignored.is_empty() {
        rec.metadata.insert("ignored_columns".into(), p.ignored.join(", "));
    }
    rec.metadata.insert(
        "time_source".into(),
        "Timestamp (µs, the DOT Server's PC clock per sensor; no packet counter: gaps from time steps > 1.5 intervals)"
            .into(),
    );
    if p.has_clip && (s.clip_acc_samples > 0 || s.clip_gyr_samples > 0) {
        rec.metadata.insert(
            "warning.clipping".into(),
            format!(
                "the sensor's range was exceeded: ClipCountAcc > 0 in {} sample(s), ClipCountGyr > 0 in {} sample(s); \
                 the sensor fusion (orientation, free acceleration) is less accurate around those samples",
                s.clip_acc_samples, s.clip_gyr_samples
            ),
        );
    }
    if p.has_status {
        rec.metadata.insert("status_nonzero_samples".into(), s.status_nonzero.to_string());
    }
    s.rows.note_invalid(&mut rec);
    s.rows.assemble(&p.groups.present, &mut rec);
    rec.time_s = time_s;
    rec.gaps = gaps;
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_and_names() {
        assert!(same_address("D4:22:CD:00:05:E2", "d422cd0005e2"));
        assert!(same_address("D4-22-CD-00-05-E2", "d4:22:cd:00:05:e2"));
        assert!(!same_address("D4:22:CD:00:05:E2", "D4:22:CD:00:05:E3"));
        assert_eq!(map_name("Quaternion_w"), Some(Col::Group(QUAT, 0)));
        assert_eq!(map_name("Gyr_y"), Some(Col::Group(GYR, 1)));
        assert_eq!(map_name("FreeAcc_z"), Some(Col::Group(FREE, 2)));
        assert_eq!(map_name("ClipCountGyr"), Some(Col::ClipGyr));
        assert_eq!(map_name("Trigger"), None);
        assert!(is_header_line("Timestamp,Address,Quaternion_w"));
        assert!(!is_header_line("PacketCounter,SampleTimeFine"));
    }
}
