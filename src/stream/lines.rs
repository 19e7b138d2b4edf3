//! Samples from CSV lines as they arrive (`fpalab stream -`, a device bridge piping into it): the Movella
//! DOT export layout, one line at a time, without reading ahead.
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

#[cfg(test)]
mod tests {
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
