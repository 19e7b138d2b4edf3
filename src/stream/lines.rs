//! Samples from CSV lines as they arrive (`fpalab stream -`, a device bridge piping into it): the Movella
//! DOT export layout ([`LineReader`]) or a raw IMU CSV layout ([`RawLineReader`], e.g. a preset's), one line
//! at a time, without reading ahead.
//!
//! Lines before the header row are the preamble (`OutputRate:,60Hz` gives the rate). The header row
//! starts with `PacketCounter` or `SampleTimeFine`. Needed columns: `SampleTimeFine` (µs, u32, the wrap is
//! undone), `Quat_W/X/Y/Z` (`q_LS`), and either `dq_W/X/Y/Z` + `dv[1]/[2]/[3]` (increments over the
//! sample interval, m/s) or `Acc_X/Y/Z` (m/s²) + `Gyr_X/Y/Z` (deg/s). `PacketCounter` (u16 or u32, wraps
//! undone) gives the lost packets; `Status` is ignored.
//!
//! **Rate.** The file reader derives the rate from the median interval of the whole file; a live stream
//! cannot, so the rate here is the one given (`--rate`) or stated (`OutputRate:`). dv/Δt and the
//! increments then differ from the file reader's by the ratio of the two rates (docs/streaming.md has
//! the effect on the FPA).

use super::StreamSample;
use crate::signal::inertial::gyr_from_dq;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Where each needed column is.
#[derive(Debug, Clone, Copy, Default)]
struct Columns {
    stf: usize,
    pc: Option<usize>,
    quat: [usize; 4],
    /// dq W..Z and dv 1..3.
    inc: Option<([usize; 4], [usize; 3])>,
    /// Acc X..Z and Gyr X..Z.
    raw: Option<([usize; 3], [usize; 3])>,
    width: usize,
}

/// An incremental reader of DOT CSV lines.
#[derive(Debug, Clone, Default)]
pub struct LineReader {
    rate_hz: Option<f64>,
    cols: Option<Columns>,
    line_no: usize,
    stf0: Option<u64>,
    stf_prev: u64,
    stf_acc: u64,
    pc_prev: Option<u64>,
}

impl LineReader {
    /// A reader; `rate_hz` overrides an `OutputRate:` line.
    pub fn new(rate_hz: Option<f64>) -> Self {
        LineReader { rate_hz, ..Default::default() }
    }

    /// The rate, Hz, once known (given, or from the preamble).
    pub fn rate_hz(&self) -> Option<f64> {
        self.rate_hz
    }

    /// Whether the header row has been read.
    pub fn has_header(&self) -> bool {
        self.cols.is_some()
    }

    /// Whether the samples are increments (dq/dv) rather than Acc/Gyr.
    pub fn increments(&self) -> bool {
        self.cols.as_ref().is_some_and(|c| c.inc.is_some())
    }

    /// Read one line: `Ok(Some(sample))` for a data row, `Ok(None)` for the preamble, the header or a blank
    /// line; `Err` names the line (1-based) and the column (1-based field) of what is wrong.
    pub fn line(&mut self, text: &str) -> Result<Option<StreamSample>, String> {
        self.line_no += 1;
        let ln = self.line_no;
        let text = text.trim_end_matches(['\r', '\n']);
        if text.trim().is_empty() {
            return Ok(None);
        }
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        let Some(cols) = self.cols else {
            let first = fields[0];
            if first.eq_ignore_ascii_case("PacketCounter") || first.eq_ignore_ascii_case("SampleTimeFine") {
                self.cols = Some(header(&fields).map_err(|e| format!("line {ln}: {e}"))?);
            } else if first.trim_end_matches(':').eq_ignore_ascii_case("OutputRate") && self.rate_hz.is_none() {
                let v = fields.get(1).map(|s| s.trim_end_matches("Hz").trim()).unwrap_or("");
                self.rate_hz = v.parse::<f64>().ok().filter(|r| r.is_finite() && *r > 0.0);
            }
            return Ok(None);
        };
        let rate = self.rate_hz.ok_or_else(|| {
            format!(
                "line {ln}: no sample rate: give --rate HZ (the stream has no `OutputRate:` line before its header)"
            )
        })?;
        if fields.len() < cols.width {
            return Err(format!("line {ln}: {} fields, the header has at least {}", fields.len(), cols.width));
        }
        let num = |i: usize| -> Result<f64, String> {
            fields[i]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("line {ln}, column {}: expected a number, found `{}`", i + 1, fields[i]))
        };
        let int = |i: usize| -> Result<u64, String> {
            fields[i].parse::<u64>().map_err(|_| {
                format!("line {ln}, column {}: expected an unsigned integer, found `{}`", i + 1, fields[i])
            })
        };
        let stf = int(cols.stf)?;
        match self.stf0 {
            None => {
                self.stf0 = Some(stf);
                self.stf_acc = 0;
            }
            Some(_) => {
                let mut d = stf as i64 - self.stf_prev as i64;
                if d < 0 && -d > (1i64 << 31) {
                    d += 1i64 << 32;
                }
                if d <= 0 {
                    return Err(format!(
                        "line {ln}, column {}: SampleTimeFine {stf} does not advance (previous {})",
                        cols.stf + 1,
                        self.stf_prev
                    ));
                }
                self.stf_acc += d as u64;
            }
        }
        self.stf_prev = stf;
        let mut missing = 0;
        if let Some(pc) = cols.pc {
            let raw = int(pc)?;
            if let Some(prev) = self.pc_prev {
                let mut d = raw as i128 - prev as i128;
                if d <= 0 {
                    if prev < 65536 && prev - raw > 32768 {
                        d += 65536;
                    } else if prev - raw > (1u64 << 31) {
                        d += 1i128 << 32;
                    }
                }
                if d <= 0 {
                    return Err(format!(
                        "line {ln}, column {}: PacketCounter {raw} does not advance (previous {prev})",
                        pc + 1
                    ));
                }
                missing = (d - 1) as u64;
            }
            self.pc_prev = Some(raw);
        }
        let q = |i: [usize; 4]| -> Result<UnitQuaternion<f64>, String> {
            Ok(UnitQuaternion::new_unchecked(Quaternion::new(num(i[0])?, num(i[1])?, num(i[2])?, num(i[3])?)))
        };
        let v3 =
            |i: [usize; 3]| -> Result<Vector3<f64>, String> { Ok(Vector3::new(num(i[0])?, num(i[1])?, num(i[2])?)) };
        let dt = 1.0 / rate;
        let (acc, gyr) = match (cols.inc, cols.raw) {
            (Some((dq, dv)), _) => (v3(dv)? / dt, gyr_from_dq(&q(dq)?, dt)),
            (None, Some((a, g))) => (v3(a)?, v3(g)?.map(f64::to_radians)),
            (None, None) => unreachable!("header() requires one"),
        };
        Ok(Some(StreamSample {
            time_s: self.stf_acc as f64 / 1e6,
            acc_s_mps2: acc,
            gyr_s_radps: gyr,
            quat_ls: q(cols.quat)?,
            valid: true,
            missing_before: missing,
        }))
    }
}

fn header(fields: &[&str]) -> Result<Columns, String> {
    let find = |name: &str| fields.iter().position(|f| f.eq_ignore_ascii_case(name));
    let need = |name: &str| find(name).ok_or_else(|| format!("the header has no `{name}` column"));
    let stf = need("SampleTimeFine")?;
    let quat = [need("Quat_W")?, need("Quat_X")?, need("Quat_Y")?, need("Quat_Z")?];
    let inc =
        match (find("dq_W"), find("dq_X"), find("dq_Y"), find("dq_Z"), find("dv[1]"), find("dv[2]"), find("dv[3]")) {
            (Some(a), Some(b), Some(c), Some(d), Some(e), Some(f), Some(g)) => Some(([a, b, c, d], [e, f, g])),
            _ => None,
        };
    let raw = match (find("Acc_X"), find("Acc_Y"), find("Acc_Z"), find("Gyr_X"), find("Gyr_Y"), find("Gyr_Z")) {
        (Some(a), Some(b), Some(c), Some(d), Some(e), Some(f)) => Some(([a, b, c], [d, e, f])),
        _ => None,
    };
    if inc.is_none() && raw.is_none() {
        return Err("the header needs dq_W..dq_Z and dv[1]..dv[3], or Acc_X..Acc_Z and Gyr_X..Gyr_Z".into());
    }
    let pc = find("PacketCounter");
    let mut width = stf.max(quat.into_iter().max().unwrap_or(0));
    if let Some((a, b)) = inc {
        width = width.max(a.into_iter().chain(b).max().unwrap_or(0));
    } else if let Some((a, b)) = raw {
        width = width.max(a.into_iter().chain(b).max().unwrap_or(0));
    }
    if let Some(p) = pc {
        width = width.max(p);
    }
    Ok(Columns { stf, pc, quat, inc, raw, width: width + 1 })
}

/// One sample of a raw IMU CSV line ([`RawLineReader`]): time (s from the first kept row), specific force
/// (m/s², S) and angular rate (rad/s, S), in the layout's units converted as the file reader converts them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawLine {
    pub time_s: f64,
    pub acc_s_mps2: Vector3<f64>,
    pub gyr_s_radps: Vector3<f64>,
}

/// Raw IMU CSV lines as they arrive (`fpalab stream - --preset NAME`): a column layout
/// ([`crate::model::csv_layout::ImuLayout`], e.g. a preset's), read one line at a time with the file
/// reader's rules ([`crate::io::generic::read_imu_csv`]): `#` comment lines and blank lines skipped, 1 or 2
/// header rows (named `row1/row2`), fields trimmed, columns found by name (exact, else case-insensitive),
/// the units converted the same way, exact duplicate rows dropped when the time comes from a column, times
/// that go backwards refused. Quoted fields are not supported (the presets' files have none).
#[derive(Debug, Clone)]
pub struct RawLineReader {
    layout: crate::model::csv_layout::ImuLayout,
    line_no: usize,
    headers: Vec<Vec<String>>,
    /// Acc, gyr and time columns once the header is read.
    cols: Option<([usize; 3], [usize; 3], Option<usize>)>,
    width: usize,
    t0: Option<f64>,
    t_prev: f64,
    rows: usize,
    prev: Vec<String>,
    dropped: usize,
}

impl RawLineReader {
    /// A reader of lines in `layout`.
    pub fn new(layout: crate::model::csv_layout::ImuLayout) -> Self {
        RawLineReader {
            layout,
            line_no: 0,
            headers: Vec::new(),
            cols: None,
            width: 0,
            t0: None,
            t_prev: 0.0,
            rows: 0,
            prev: Vec::new(),
            dropped: 0,
        }
    }

    /// The rate fixed by the layout (no time column), Hz.
    pub fn fixed_rate_hz(&self) -> Option<f64> {
        match self.layout.time {
            crate::model::csv_layout::TimeSource::Rate { rate_hz } => Some(rate_hz),
            crate::model::csv_layout::TimeSource::Column { .. } => None,
        }
    }

    /// The time column's name, when the times come from one.
    pub fn time_column(&self) -> Option<&str> {
        match &self.layout.time {
            crate::model::csv_layout::TimeSource::Column { name, .. } => Some(name),
            crate::model::csv_layout::TimeSource::Rate { .. } => None,
        }
    }

    /// Exact duplicate rows dropped so far.
    pub fn duplicates_dropped(&self) -> usize {
        self.dropped
    }

    /// Read one line: `Ok(Some(sample))` for a data row, `Ok(None)` for a comment, blank, header or dropped
    /// duplicate line; `Err` names the line (1-based) and the column (1-based, in characters).
    pub fn line(&mut self, text: &str) -> Result<Option<RawLine>, String> {
        use crate::model::csv_layout::{AccUnit, GyrUnit, TimeSource};
        self.line_no += 1;
        let ln = self.line_no;
        let text = text.trim_end_matches(['\r', '\n']);
        if text.starts_with('#') {
            return Ok(None);
        }
        let d = self.layout.delimiter;
        let fields: Vec<&str> = text.split(d).map(str::trim).collect();
        if fields.iter().all(|f| f.is_empty()) {
            return Ok(None);
        }
        let Some((acc_c, gyr_c, time_c)) = self.cols else {
            self.headers.push(fields.iter().map(|f| f.to_string()).collect());
            if self.headers.len() == self.layout.header_rows.clamp(1, 2) {
                let names: Vec<String> = if self.headers.len() == 1 {
                    self.headers[0].clone()
                } else {
                    let w = self.headers[0].len().max(self.headers[1].len());
                    let get = |r: &Vec<String>, i: usize| r.get(i).cloned().unwrap_or_default();
                    (0..w).map(|i| format!("{}/{}", get(&self.headers[0], i), get(&self.headers[1], i))).collect()
                };
                let col = |want: &str| -> Result<usize, String> {
                    let w = want.trim();
                    names
                        .iter()
                        .position(|n| n == w)
                        .or_else(|| names.iter().position(|n| n.eq_ignore_ascii_case(w)))
                        .ok_or_else(|| {
                            format!("line {ln}: no column `{w}` in the header (columns: {})", names.join(", "))
                        })
                };
                let c3 =
                    |c: &[String; 3]| -> Result<[usize; 3], String> { Ok([col(&c[0])?, col(&c[1])?, col(&c[2])?]) };
                let acc = c3(&self.layout.acc)?;
                let gyr = c3(&self.layout.gyr)?;
                let time = match &self.layout.time {
                    TimeSource::Column { name, .. } => Some(col(name)?),
                    TimeSource::Rate { rate_hz } if rate_hz.is_finite() && *rate_hz > 0.0 => None,
                    TimeSource::Rate { rate_hz } => return Err(format!("layout rate_hz must be > 0, got {rate_hz}")),
                };
                self.width = acc.iter().chain(&gyr).chain(time.iter()).copied().max().unwrap_or(0) + 1;
                self.cols = Some((acc, gyr, time));
            }
            return Ok(None);
        };
        // 1-based column, in characters, where field k starts
        let column = |k: usize| -> usize {
            let mut col = 1;
            for (i, f) in text.split(d).enumerate() {
                if i == k {
                    return col;
                }
                col += f.chars().count() + 1;
            }
            col
        };
        if fields.len() < self.width {
            return Err(format!(
                "line {ln}, column {}: truncated row: {} field(s), expected at least {}",
                column(fields.len()),
                fields.len(),
                self.width
            ));
        }
        if time_c.is_some()
            && self.rows > 0
            && self.prev.len() == fields.len()
            && self.prev.iter().zip(&fields).all(|(a, b)| a == b)
        {
            self.dropped += 1;
            return Ok(None);
        }
        let num = |k: usize, what: &str| -> Result<f64, String> {
            let v: f64 = fields[k].parse().map_err(|_| {
                format!("line {ln}, column {}: expected a number ({what}), found `{}`", column(k), fields[k])
            })?;
            if !v.is_finite() {
                return Err(format!(
                    "line {ln}, column {}: expected a finite number ({what}), found `{}`",
                    column(k),
                    fields[k]
                ));
            }
            Ok(v)
        };
        let v3 = |c: [usize; 3], what: &str| -> Result<Vector3<f64>, String> {
            Ok(Vector3::new(num(c[0], what)?, num(c[1], what)?, num(c[2], what)?))
        };
        let t = match (time_c, &self.layout.time) {
            (Some(c), TimeSource::Column { unit, .. }) => num(c, "time")? * unit.to_s(),
            (_, TimeSource::Rate { rate_hz }) => self.rows as f64 / rate_hz,
            _ => unreachable!("a time column has a column source"),
        };
        if self.rows > 0 && t < self.t_prev {
            return Err(format!(
                "line {ln}, column {}: time goes backwards ({t} s after {} s)",
                column(time_c.unwrap_or(0)),
                self.t_prev
            ));
        }
        let acc_scale = match self.layout.acc_unit {
            AccUnit::Mps2 => 1.0,
            AccUnit::G => crate::io::generic::G0_MPS2,
        };
        let gyr_scale = match self.layout.gyr_unit {
            GyrUnit::Dps => std::f64::consts::PI / 180.0,
            GyrUnit::Radps => 1.0,
        };
        let acc = v3(acc_c, "acceleration")? * acc_scale;
        let gyr = v3(gyr_c, "angular rate")? * gyr_scale;
        let t0 = *self.t0.get_or_insert(t);
        self.t_prev = t;
        self.rows += 1;
        self.prev.clear();
        self.prev.extend(fields.iter().map(|f| f.to_string()));
        Ok(Some(RawLine { time_s: t - t0, acc_s_mps2: acc, gyr_s_radps: gyr }))
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn raw_lines_as_the_file_reader_reads_them_and_bad_ones_named() {
        use crate::model::csv_layout::Preset;
        let text = "# exported\nTime (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)\n\n1.0,90,0,0,0,0,1\n1.0,90,0,0,0,0,1\n1.01,0,0,0,0,0,1\n";
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("x.csv");
        std::fs::write(&f, text).unwrap();
        let file = crate::io::generic::read_with_preset(&f, Preset::Xio).unwrap();
        let mut r = RawLineReader::new(Preset::Xio.layout());
        let got: Vec<RawLine> = text.lines().filter_map(|l| r.line(l).unwrap()).collect();
        assert_eq!(got.len(), file.len());
        assert_eq!(r.duplicates_dropped(), 1);
        for (k, g) in got.iter().enumerate() {
            assert_eq!(g.time_s, file.time_s[k]);
            assert_eq!(g.acc_s_mps2, file.acc_s_mps2.as_ref().unwrap()[k]);
            assert_eq!(g.gyr_s_radps, file.gyr_s_radps.as_ref().unwrap()[k]);
        }
        let e = r.line("1.02, 0,x,0,0,0,1").unwrap_err();
        assert!(e.starts_with("line 7, column 9:") && e.contains("`x`"), "{e}");
        let e = r.line("0.5,0,0,0,0,0,1").unwrap_err();
        assert!(e.contains("line 8, column 1") && e.contains("backwards"), "{e}");
        let mut r = RawLineReader::new(Preset::Xio.layout());
        assert!(r.line("a,b").unwrap_err().contains("no column `Accelerometer X (g)`"));
    }
    use super::*;

    #[test]
    fn reads_dot_lines_with_a_lost_packet() {
        let mut r = LineReader::new(None);
        assert_eq!(r.line("OutputRate:,60Hz").unwrap(), None);
        r.line("PacketCounter,SampleTimeFine,Quat_W,Quat_X,Quat_Y,Quat_Z,dq_W,dq_X,dq_Y,dq_Z,dv[1],dv[2],dv[3],Status")
            .unwrap();
        let a = r.line("1,4294960000,1,0,0,0,1,0,0,0,0,0,0.1635,0").unwrap().unwrap();
        assert_eq!(a.time_s, 0.0);
        assert!((a.acc_s_mps2.z - 9.81).abs() < 1e-9, "dv × rate");
        // the u32 time wraps, packet 2 is lost
        let b = r.line("3,26037,1,0,0,0,1,0,0,0,0,0,0.1635,0").unwrap().unwrap();
        assert_eq!(b.missing_before, 1);
        assert!((b.time_s - 0.033333).abs() < 1e-6, "{}", b.time_s);
        let e = r.line("4,42704,1,0,x,0,1,0,0,0,0,0,0.1635,0").unwrap_err();
        assert!(e.contains("line 5, column 5"), "{e}");
    }
}
