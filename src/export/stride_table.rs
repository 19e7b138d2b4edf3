//! The per-stride table: one row type ([`StrideRow`]) and one CSV writer ([`csv`]) for every per-stride
//! output — `fpalab analyze --out`, `fpalab validate` (`steps.csv`) and the workbench's step export.
//!
//! The file is tidy: the parameter set as `#` comment lines, one header row ([`STRIDE_COLUMNS`]), one row
//! a stride, every column always present (an empty cell is a missing value: pandas `NaN`, R `NA`). Read it
//! with `pandas.read_csv(path, comment="#")` or `read.csv(path, comment.char = "#")`. Numbers are written
//! in full (shortest round-trip) precision, so statistics recomputed from the file match fpalab's.

use crate::analysis::TrialAnalysis;
use crate::error::{Error, Result};
use crate::estimate::{flags_to_string, Estimate};
use crate::model::{Condition, Side};
use crate::params::Params;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// One stride of one trial, estimated with one calibration; optical columns filled by `validate`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StrideRow {
    pub participant: String,
    pub trial: String,
    /// natural | toe-in | toe-out | mixed.
    pub condition: String,
    /// Instrumented foot: left | right.
    pub side: String,
    /// 0-based stride number in the trial.
    pub stride: usize,
    /// Sensor-to-foot calibration: optical | dynamic | fixture | none.
    pub calibration: String,
    /// Stride start (mid-stance), s since the first sample of the IMU file.
    pub t_start_s: f64,
    /// Stride end (next mid-stance), s since the first sample of the IMU file.
    pub t_end_s: f64,
    /// `t_end_s − t_start_s`, s.
    pub duration_s: f64,
    /// Stride start in the mocap clock, s since its first frame (validation only).
    pub t_start_mocap_s: Option<f64>,
    /// FPA by the peak-deceleration point, degrees, toe-out positive.
    pub fpa_pdp_deg: Option<f64>,
    /// FPA by the drift-corrected trajectory, degrees, toe-out positive.
    pub fpa_traj_deg: Option<f64>,
    /// Optical reference FPA, degrees, toe-out positive (validation only).
    pub fpa_optical_deg: Option<f64>,
    /// Horizontal stride length from the trajectory, m.
    pub stride_length_m: Option<f64>,
    /// Time of the peak-deceleration point, s since the first sample of the IMU file.
    pub pdp_t_s: Option<f64>,
    /// Sample index of the peak-deceleration point in the IMU file.
    pub pdp_sample: Option<usize>,
    /// Heading of the foot in the local frame L at the stride start, degrees.
    pub heading_l_deg: Option<f64>,
    /// The estimator's flags (`;`-separated), informative only.
    pub flags: String,
    /// The IMU file the stride comes from.
    pub source: String,
    /// Validation: empty for a straight stride used in the statistics, else the reasons (`;`-separated).
    /// `fpalab analyze` (no optical reference): empty, or a reviewer's exclusion (`reviewer: <note>`).
    /// The last column.
    pub excluded: String,
}

/// Column names of the table, in order (the fields of [`StrideRow`]).
pub const STRIDE_COLUMNS: [&str; 20] = [
    "participant",
    "trial",
    "condition",
    "side",
    "stride",
    "calibration",
    "t_start_s",
    "t_end_s",
    "duration_s",
    "t_start_mocap_s",
    "fpa_pdp_deg",
    "fpa_traj_deg",
    "fpa_optical_deg",
    "stride_length_m",
    "pdp_t_s",
    "pdp_sample",
    "heading_l_deg",
    "flags",
    "source",
    "excluded",
];

/// Who and what the rows of one trial belong to.
#[derive(Debug, Clone, Default)]
pub struct TrialMeta {
    pub participant: String,
    pub trial: String,
    pub condition: Condition,
    /// The IMU file.
    pub source: String,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl StrideRow {
    /// A straight stride used in the statistics: nothing excludes it and it has an optical FPA.
    pub fn is_straight(&self) -> bool {
        self.excluded.is_empty() && self.fpa_optical_deg.is_some()
    }

    /// The estimator's columns of stride `k` of `e` (optical columns and `excluded` empty).
    pub fn from_estimate(meta: &TrialMeta, e: &Estimate, k: usize) -> Option<StrideRow> {
        let s = e.strides.get(k)?;
        let pdp_t_s = s.pdp_sample.and_then(|i| e.time_s.get(i).copied());
        Some(StrideRow::from_stride(meta, e.side, e.sensor_to_foot.mode.as_str(), s, pdp_t_s))
    }

    /// The estimator's columns of one stride (optical columns and `excluded` empty): `calibration` names the
    /// sensor-to-foot calibration used, `pdp_t_s` the time of the stride's peak deceleration, s since the
    /// first IMU sample. [`StrideRow::from_estimate`] and the streaming estimator's rows (`fpalab stream`)
    /// are both made here, so their columns cannot drift apart.
    pub fn from_stride(
        meta: &TrialMeta,
        side: Side,
        calibration: &str,
        s: &crate::estimate::Stride,
        pdp_t_s: Option<f64>,
    ) -> StrideRow {
        StrideRow {
            participant: meta.participant.clone(),
            trial: meta.trial.clone(),
            condition: meta.condition.as_str().to_string(),
            side: side.as_str().to_string(),
            calibration: calibration.to_string(),
            stride: s.index,
            t_start_s: s.t_start_s,
            t_end_s: s.t_end_s,
            duration_s: s.duration_s(),
            t_start_mocap_s: None,
            fpa_pdp_deg: s.fpa_pdp_deg.and_then(finite),
            fpa_traj_deg: s.fpa_traj_deg.and_then(finite),
            fpa_optical_deg: None,
            stride_length_m: finite(s.stride_length_m),
            pdp_t_s,
            pdp_sample: s.pdp_sample,
            heading_l_deg: finite(s.heading_l_deg),
            flags: flags_to_string(&s.flags),
            excluded: String::new(),
            source: meta.source.clone(),
        }
    }

    /// Every stride of `e`.
    pub fn all(meta: &TrialMeta, e: &Estimate) -> Vec<StrideRow> {
        (0..e.strides.len()).filter_map(|k| StrideRow::from_estimate(meta, e, k)).collect()
    }

    /// The rows of an analysed trial (`fpalab analyze`).
    pub fn of_analysis(t: &TrialAnalysis) -> Vec<StrideRow> {
        let meta = TrialMeta {
            participant: t.participant.clone(),
            trial: t.trial.clone(),
            condition: t.condition,
            source: t.imu_path.display().to_string(),
        };
        let mut rows = StrideRow::all(&meta, &t.estimate);
        for (k, r) in rows.iter_mut().enumerate() {
            r.excluded = t.excluded.get(k).cloned().flatten().unwrap_or_default();
        }
        rows
    }
}

/// The table as CSV bytes: `params` as `#` lines, the header, one line a row.
pub fn csv(rows: &[StrideRow], params: &Params) -> Result<Vec<u8>> {
    csv_with_warnings(rows, params, &[])
}

/// As [`csv`], with `warnings` (calibration fallbacks, plausibility checks) as `# warning: …` lines after
/// the parameters, so a file says when its numbers cannot be trusted.
pub fn csv_with_warnings(rows: &[StrideRow], params: &Params, warnings: &[String]) -> Result<Vec<u8>> {
    let err = |e: &dyn std::fmt::Display| Error::Other(format!("writing the stride table: {e}"));
    let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
    w.write_record(STRIDE_COLUMNS).map_err(|e| err(&e))?;
    for r in rows {
        w.serialize(r).map_err(|e| err(&e))?;
    }
    let body = w.into_inner().map_err(|e| err(&e))?;
    let mut out = params.as_comment_block().into_bytes();
    out.extend_from_slice(crate::export::warning_lines(warnings).as_bytes());
    out.extend_from_slice(&body);
    Ok(out)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        _ => String::new(),
    }
}

/// Mean, SD (n − 1) and count of the finite values, `None` when there are none (SD 0 for one value).
pub fn mean_sd(values: impl Iterator<Item = f64>) -> Option<(f64, f64, usize)> {
    use crate::validate::stats;
    let v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let sd = if v.len() > 1 { stats::sd(&v) } else { 0.0 };
    Some((stats::mean(&v), sd, v.len()))
}

/// A readable table of one trial's strides and a short summary, for the terminal.
pub fn text_table(t: &TrialAnalysis) -> String {
    let e = &t.estimate;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} {} ({}, {} foot, calibration {}): {} strides",
        if t.participant.is_empty() { "-" } else { &t.participant },
        t.trial,
        t.condition.as_str(),
        t.side.as_str(),
        e.sensor_to_foot.mode.as_str(),
        e.strides.len()
    );
    let a = e.sensor_to_foot.angles();
    let _ = writeln!(
        s,
        "  sensor in foot: roll {:.1}°, pitch {:.1}°, yaw {:.1}°{}",
        a.roll_deg,
        a.pitch_deg,
        a.yaw_deg,
        match e.sensor_to_foot.quality {
            Some(q) => format!("  ({} = {q:.3})", e.sensor_to_foot.quality_label),
            None => String::new(),
        }
    );
    for w in &t.warnings {
        let _ = writeln!(s, "  warning: {w}");
    }
    let _ = writeln!(
        s,
        "{:>6} {:>9} {:>9} {:>9} {:>9} {:>8}  flags",
        "stride", "start_s", "end_s", "pdp_deg", "traj_deg", "len_m"
    );
    for (k, st) in e.strides.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:>6} {:>9.3} {:>9.3} {:>9} {:>9} {:>8.3}  {}{}",
            st.index,
            st.t_start_s,
            st.t_end_s,
            opt(st.fpa_pdp_deg, 2),
            opt(st.fpa_traj_deg, 2),
            st.stride_length_m,
            flags_to_string(&st.flags),
            t.excluded.get(k).cloned().flatten().map_or(String::new(), |r| format!("  excluded ({r})"))
        );
    }
    let n_reviewed = (0..e.strides.len()).filter(|&k| t.is_excluded(k)).count();
    let clean = || e.strides.iter().enumerate().filter(|(k, s)| s.is_clean() && !t.is_excluded(*k)).map(|(_, s)| s);
    let n_clean = clean().count();
    let n_turning = e.strides.iter().filter(|s| s.flags.contains(&crate::estimate::StrideFlag::Turning)).count();
    let _ = writeln!(
        s,
        "summary: {} strides, {} clean{}{}",
        e.strides.len(),
        n_clean,
        if n_turning > 0 { format!(" ({n_turning} turning, left out)") } else { String::new() },
        if n_reviewed > 0 { format!(" ({n_reviewed} excluded by a reviewer)") } else { String::new() }
    );
    if let Some((m, sd, n)) = mean_sd(clean().filter_map(|s| s.fpa_pdp_deg)) {
        let _ = writeln!(s, "  FPA (peak deceleration): {m:.2} ± {sd:.2}° (n = {n})");
    }
    if let Some((m, sd, n)) = mean_sd(clean().filter_map(|s| s.fpa_traj_deg)) {
        let _ = writeln!(s, "  FPA (trajectory):        {m:.2} ± {sd:.2}° (n = {n})");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_the_row_fields_and_rows_round_trip() {
        let row = StrideRow {
            participant: "P01".into(),
            trial: "NW, take 2".into(),
            condition: "natural".into(),
            side: "left".into(),
            calibration: "dynamic".into(),
            stride: 3,
            t_start_s: 1.25,
            t_end_s: 2.5,
            duration_s: 1.25,
            fpa_pdp_deg: Some(-0.1 + 0.2),
            fpa_optical_deg: Some(4.0),
            pdp_sample: Some(120),
            flags: "short".into(),
            excluded: "turning;outside-walkway(y 1.62 m > 1.50 m)".into(),
            ..Default::default()
        };
        let params = Params::default();
        let bytes = csv(std::slice::from_ref(&row), &params).unwrap();
        let text = String::from_utf8(bytes).unwrap();
        assert!(text.starts_with(&params.as_comment_block()));
        let body: String = text.lines().filter(|l| !l.starts_with('#')).map(|l| format!("{l}\n")).collect();
        let mut r = csv::Reader::from_reader(body.as_bytes());
        let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header, STRIDE_COLUMNS);
        let back: Vec<StrideRow> = r.deserialize().collect::<std::result::Result<_, _>>().unwrap();
        assert_eq!(back, vec![row], "every column, missing values and exact floats survive the file");
        // The empty table still has its header.
        let empty = String::from_utf8(csv(&[], &params).unwrap()).unwrap();
        assert!(empty.trim_end().ends_with(&STRIDE_COLUMNS.join(",")));
    }
}
