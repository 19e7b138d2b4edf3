//! Writing a [`Validation`] to a folder: `steps.csv`, `summary.csv`, `drift.csv`, `sync.csv`,
//! `mount_static.csv`, `mount_walking.csv`, `stats.txt` and the figures (`figures/*.svg|png`).
//!
//! Every CSV starts with the parameter set as `#` comment lines (`Params::as_comment_block`), then one
//! header row (pandas: `pd.read_csv(f, comment="#")`; R: `read.csv(f, comment.char="#")`). Files are never
//! overwritten unless `overwrite` is set.

use super::{stats, Validation};
use crate::error::{Error, Result};
use crate::export;
use crate::figures::{self, Format};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn csv_bytes<T: serde::Serialize>(header_comment: &str, rows: &[T], empty_header: &[&str]) -> Result<Vec<u8>> {
    let mut w = csv::WriterBuilder::new().has_headers(true).from_writer(Vec::new());
    if rows.is_empty() {
        w.write_record(empty_header).map_err(|e| Error::Other(format!("CSV: {e}")))?;
    }
    for r in rows {
        w.serialize(r).map_err(|e| Error::Other(format!("CSV: {e}")))?;
    }
    let body = w.into_inner().map_err(|e| Error::Other(format!("CSV: {e}")))?;
    let mut out = header_comment.as_bytes().to_vec();
    out.extend_from_slice(&body);
    Ok(out)
}

#[derive(serde::Serialize)]
struct SyncRow<'a> {
    participant: &'a str,
    trial: &'a str,
    condition: &'a str,
    sync_method: &'a str,
    offset_s: Option<f64>,
    imu_peak_s: Option<f64>,
    mocap_peak_s: Option<f64>,
    peak_offset_s: Option<f64>,
    correlation: Option<f64>,
    /// Agreement of the IMU mid-stances with the mocap stances at `offset_s` (0–1).
    stance_agreement: Option<f64>,
    /// The first-peak offset and its agreement when the check replaced it.
    first_peak_offset_s: Option<f64>,
    first_peak_agreement: Option<f64>,
    n_strides: usize,
    n_start_in_mocap_stance: usize,
    n_straight: usize,
    n_mocap_stances: usize,
    /// The walkway limits used: `fixed` ([lab]) or `auto` (from this trial's heel path).
    walkway: &'static str,
    walkway_axis: &'static str,
    walkway_min_m: Option<f64>,
    walkway_max_m: Option<f64>,
    n_outside_walkway_only: usize,
    /// Why the trial's strides are not used: no synchronisation, or an offset that failed its check.
    error: String,
}

#[derive(serde::Serialize)]
struct StaticRow<'a> {
    participant: &'a str,
    /// `static` (the calibration trial) or `attachment-N` (the N-th fixture attachment, Table D.1).
    trial: String,
    source: &'a str,
    roll_deg: f64,
    pitch_deg: f64,
    yaw_deg: f64,
    cluster_residual_mm: f64,
}

#[derive(serde::Serialize)]
struct ChangeRow<'a> {
    participant: &'a str,
    trial: &'a str,
    condition: &'a str,
    step: usize,
    roll_deg: f64,
    pitch_deg: f64,
    yaw_deg: f64,
}

/// Write everything into `dir` (created if needed). Returns the paths written.
pub fn write_all(v: &Validation, dir: &Path, overwrite: bool) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, format!("cannot create folder: {e}")))?;
    let head = header(v);
    let mut written = Vec::new();
    let mut put = |name: &str, bytes: Vec<u8>| -> Result<()> {
        let p = dir.join(name);
        export::write_file(&p, &bytes, overwrite)?;
        written.push(p);
        Ok(())
    };
    let mut steps = head.clone().into_bytes();
    let table = export::stride_table::csv(&v.steps, &v.params)?;
    // the stride table's own header is the parameter block (the first lines of `head`)
    steps.extend_from_slice(&table[v.params.as_comment_block().len()..]);
    put("steps.csv", steps)?;
    put("summary.csv", csv_bytes(&head, &v.summary, &["calibration", "method", "condition", "n_trials", "n_steps"])?)?;
    put(
        "drift.csv",
        csv_bytes(&head, &v.drift_bins, &["calibration", "method", "bin_start_s", "bin_end_s", "n_steps"])?,
    )?;
    let sync_rows: Vec<SyncRow> = v
        .sessions
        .iter()
        .flat_map(|s| s.trials.iter())
        .map(|t| SyncRow {
            participant: &t.participant,
            trial: &t.trial,
            condition: &t.condition,
            sync_method: t.sync.as_ref().map(|s| s.method.as_str()).unwrap_or(""),
            offset_s: t.sync.as_ref().map(|s| s.offset_s),
            imu_peak_s: t.sync.as_ref().and_then(|s| s.imu_peak_s),
            mocap_peak_s: t.sync.as_ref().and_then(|s| s.mocap_peak_s),
            peak_offset_s: t.sync.as_ref().and_then(|s| s.peak_offset_s),
            correlation: t.sync.as_ref().and_then(|s| s.correlation),
            stance_agreement: t.sync.as_ref().and_then(|s| s.agreement),
            first_peak_offset_s: t.sync.as_ref().and_then(|s| s.first_peak_offset_s),
            first_peak_agreement: t.sync.as_ref().and_then(|s| s.first_peak_agreement),
            n_strides: t.n_strides,
            n_start_in_mocap_stance: t.n_start_in_stance,
            n_straight: t.n_straight,
            n_mocap_stances: t.n_mocap_stances,
            walkway: match &t.walkway {
                Some(l) if l.walkway_auto => "auto",
                Some(_) => "fixed",
                None => "",
            },
            walkway_axis: t.walkway.map(|l| ["x", "y", "z"][l.walkway_axis.min(2)]).unwrap_or(""),
            walkway_min_m: t.walkway.map(|l| l.walkway_min_m).filter(|x| x.is_finite()),
            walkway_max_m: t.walkway.map(|l| l.walkway_max_m).filter(|x| x.is_finite()),
            n_outside_walkway_only: t.n_outside_walkway_only,
            error: t.sync_error.clone().or_else(|| t.sync_excluded().map(|x| x.to_string())).unwrap_or_default(),
        })
        .collect();
    put("sync.csv", csv_bytes(&head, &sync_rows, &["participant", "trial"])?)?;
    let static_rows: Vec<StaticRow> = v
        .sessions
        .iter()
        .flat_map(|s| {
            let att = s.attachment_mounts.iter().enumerate().map(|(k, m)| (format!("attachment-{}", k + 1), m));
            s.static_mount.iter().map(|m| ("static".to_string(), m)).chain(att)
        })
        .map(|(trial, m)| StaticRow {
            participant: &m.participant,
            trial,
            source: &m.source,
            roll_deg: m.roll_deg,
            pitch_deg: m.pitch_deg,
            yaw_deg: m.yaw_deg,
            cluster_residual_mm: m.residual_mm,
        })
        .collect();
    put(
        "mount_static.csv",
        csv_bytes(&head, &static_rows, &["participant", "trial", "source", "roll_deg", "pitch_deg", "yaw_deg"])?,
    )?;
    let change_rows: Vec<ChangeRow> = v
        .sessions
        .iter()
        .flat_map(|s| s.mount_changes.iter())
        .map(|m| ChangeRow {
            participant: &m.participant,
            trial: &m.trial,
            condition: &m.condition,
            step: m.step,
            roll_deg: m.roll_deg,
            pitch_deg: m.pitch_deg,
            yaw_deg: m.yaw_deg,
        })
        .collect();
    put("mount_walking.csv", csv_bytes(&head, &change_rows, &["participant", "trial", "condition", "step"])?)?;
    put("stats.txt", stats_text(v).into_bytes())?;
    let fig_dir = dir.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|e| Error::file(&fig_dir, format!("cannot create folder: {e}")))?;
    // Every figure in both formats, rendered in parallel (rayon); the list keeps the figures' order.
    use rayon::prelude::*;
    let jobs: Vec<(PathBuf, Format, figures::Figure)> = figures::thesis::all(v)
        .into_iter()
        .flat_map(|(name, fig)| {
            [Format::Svg, Format::Png]
                .map(|fmt| (fig_dir.join(format!("{name}.{}", fmt.extension())), fmt, fig.clone()))
        })
        .collect();
    let figs: Vec<PathBuf> = jobs
        .into_par_iter()
        .map(|(p, fmt, fig)| figures::render(&fig, &p, fmt, overwrite).map(|_| p))
        .collect::<Result<_>>()?;
    written.extend(figs);
    Ok(written)
}

/// What this validation computed, one line each (without the `# ` prefix): the calibrations asked for
/// and computed per trial, the methods, the walkway limits, the synchronisation check.
pub fn stamp_lines(v: &Validation) -> Vec<String> {
    let trials: Vec<&super::TrialReport> = v.sessions.iter().flat_map(|x| x.trials.iter()).collect();
    let mut out = Vec::new();
    let asked: Vec<&str> = v.asked.iter().map(|c| c.as_str()).collect();
    let computed: Vec<String> = v
        .calibrations
        .iter()
        .map(|c| {
            let n = trials.iter().filter(|t| t.calibrations.contains(c)).count();
            format!("{} in {n} of {} trials", c.as_str(), trials.len())
        })
        .collect();
    let fell_back: Vec<String> = v
        .asked
        .iter()
        .filter_map(|a| {
            let n = trials.iter().filter(|t| t.fallbacks.contains(a)).count();
            (n > 0).then(|| format!("{} in {n}", a.as_str()))
        })
        .collect();
    let fell_back = if fell_back.is_empty() {
        String::new()
    } else {
        format!(
            " (walking in place of {} trials: their sessions lack that calibration's trials, see the warnings)",
            fell_back.join(", ")
        )
    };
    out.push(format!(
        "validated: calibration {} (asked for); computed: {}{fell_back}; method {}",
        asked.join(", "),
        if computed.is_empty() { "none".to_string() } else { computed.join(", ") },
        v.params.method.as_str()
    ));
    let with_mocap: Vec<&&super::TrialReport> = trials.iter().filter(|t| t.walkway.is_some()).collect();
    let n_auto = with_mocap.iter().filter(|t| t.walkway.is_some_and(|l| l.walkway_auto)).count();
    // A treadmill trial has no walkway: its limits are ±∞ (validate, "A treadmill").
    let unbounded =
        |l: &crate::model::LabSettings| !l.walkway_auto && !l.walkway_min_m.is_finite() && !l.walkway_max_m.is_finite();
    let n_belt = with_mocap.iter().filter(|t| t.walkway.is_some_and(|l| unbounded(&l))).count();
    let mut fixed: Vec<String> = with_mocap
        .iter()
        .filter_map(|t| t.walkway.filter(|l| !l.walkway_auto && !unbounded(l)).map(|l| l.describe()))
        .collect();
    fixed.sort();
    fixed.dedup();
    out.push(format!(
        "walkway: fixed [lab] limits in {} trials ({}), found from the heel path (auto) in {n_auto}{}; {} strides excluded by the walkway alone",
        with_mocap.len() - n_auto - n_belt,
        if fixed.is_empty() { "none".to_string() } else { fixed.join("; ") },
        if n_belt > 0 { format!(", none on a treadmill in {n_belt}") } else { String::new() },
        trials.iter().map(|t| t.n_outside_walkway_only).sum::<usize>()
    ));
    let synced: Vec<&&super::TrialReport> = trials.iter().filter(|t| t.sync.is_some()).collect();
    let excluded = synced.iter().filter(|t| t.sync_excluded().is_some()).count();
    let replaced = synced.iter().filter(|t| t.sync.as_ref().is_some_and(|s| s.first_peak_offset_s.is_some())).count();
    out.push(format!(
        "synchronisation: {} trials synchronised, {replaced} offsets replaced by the stance check, {excluded} trials excluded (stance agreement < {}), {} not synchronised",
        synced.len(),
        v.params.validation.sync_min_agreement,
        trials.iter().filter(|t| t.sync_error.is_some()).count()
    ));
    out
}

/// The `#` header of every CSV: the parameter set, what was computed ([`stamp_lines`]) and every
/// warning.
pub fn header(v: &Validation) -> String {
    let mut s = v.params.as_comment_block();
    for line in stamp_lines(v) {
        let _ = writeln!(s, "# {line}");
    }
    s.push_str(&export::warning_lines(&all_warnings(v)));
    s
}

fn p_words(p: Option<f64>) -> String {
    match p {
        None => "n/a".into(),
        Some(p) if p < 0.0001 => "p < 0.0001".into(),
        Some(p) => format!("p = {p:.4}"),
    }
}

/// The optical FPA per walking condition over all straight strides (thesis §10.1, Fig. 10.1: the
/// average FPA of each condition, its range) and the steps analysed per condition.
fn optical_fpa_text(v: &Validation) -> String {
    let mut s = String::new();
    let Some(c0) = v.steps.iter().find(|r| r.fpa_optical_deg.is_some()).map(|r| r.calibration.clone()) else {
        return s;
    };
    let _ = writeln!(s, "\nOptical FPA of the straight strides (toe-out positive; Fig. 10.1):");
    for cond in ["natural", "toe-in", "toe-out", "mixed"] {
        let x: Vec<f64> = v
            .steps
            .iter()
            .filter(|r| r.calibration == c0 && r.condition == cond && r.excluded.is_empty())
            .filter_map(|r| r.fpa_optical_deg)
            .collect();
        if x.is_empty() {
            continue;
        }
        let n_p = {
            let mut p: Vec<&str> = v
                .steps
                .iter()
                .filter(|r| r.calibration == c0 && r.condition == cond && r.is_straight())
                .map(|r| r.participant.as_str())
                .collect();
            p.sort();
            p.dedup();
            p.len()
        };
        let sd = if x.len() > 1 { format!("{:.2}", stats::sd(&x)) } else { "n/a".into() };
        let _ = writeln!(
            s,
            "  {cond}: {} steps from {n_p} participants, mean {:.2}° (SD {sd}°), range {:.1}° to {:.1}°.",
            x.len(),
            stats::mean(&x),
            x.iter().copied().fold(f64::INFINITY, f64::min),
            x.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        );
    }
    s
}

/// Sensor-to-foot yaw from mocap over the static trials (thesis §9.1, Table D.1): over the
/// fixture-attachment trials when the manifests list them (`calibration.attachment_mocap`), else over the
/// participants' calibration static trials; mean ± SD, range and the Shapiro–Wilk normality test.
fn yaw_repeatability_text(v: &Validation) -> String {
    let att: Vec<f64> = v.sessions.iter().flat_map(|x| x.attachment_mounts.iter().map(|m| m.yaw_deg)).collect();
    let (yaws, what) = if att.is_empty() {
        (
            v.sessions.iter().filter_map(|x| x.static_mount.as_ref().map(|m| m.yaw_deg)).collect::<Vec<f64>>(),
            "Sensor-to-foot yaw in the static calibration trials (mocap)".to_string(),
        )
    } else {
        let n_p = v.sessions.iter().filter(|x| !x.attachment_mounts.is_empty()).count();
        (att, format!("Sensor-to-foot yaw after each fixture attachment (mocap, Table D.1; {n_p} participants)"))
    };
    if yaws.is_empty() {
        return String::new();
    }
    let sd = if yaws.len() > 1 { format!("{:.2}", stats::sd(&yaws)) } else { "n/a".into() };
    let mut s = format!(
        "\n{what}: {:.2} ± {sd}° (mean ± SD, n = {}), range {:.2}° to {:.2}°",
        stats::mean(&yaws),
        yaws.len(),
        yaws.iter().copied().fold(f64::INFINITY, f64::min),
        yaws.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    );
    match stats::shapiro_wilk(&yaws) {
        Some(t) => {
            let _ = writeln!(
                s,
                "; Shapiro–Wilk W = {:.4}, {} ({} at the 0.05 level).",
                t.w,
                p_words(Some(t.p)),
                if t.p < 0.05 { "not normally distributed" } else { "normality not rejected" }
            );
        }
        None => s.push_str("; Shapiro–Wilk test not computed (needs ≥ 3 different values).\n"),
    }
    s
}

/// The statistics in sentences a reviewer can paste.
pub fn stats_text(v: &Validation) -> String {
    let mut s = String::new();
    let _ =
        writeln!(s, "fpalab validation — parameter set {} (fpalab {})", v.params.hash_hex(), env!("CARGO_PKG_VERSION"));
    for line in stamp_lines(v) {
        let _ = writeln!(s, "{line}");
    }
    let n_part = v.sessions.len();
    let _ = writeln!(s, "Participants: {n_part}. Strides per calibration (all trials): {}.\n", {
        let c0 = v.steps.first().map(|r| r.calibration.clone()).unwrap_or_default();
        v.steps.iter().filter(|r| r.calibration == c0).count()
    });
    let _ = writeln!(s, "Synchronisation (mocap time = IMU time + offset):");
    for t in v.sessions.iter().flat_map(|x| x.trials.iter()) {
        match (&t.sync, &t.sync_error) {
            (Some(sr), _) => {
                let agree = match sr.agreement {
                    Some(a) => format!(", stance agreement {a:.2}"),
                    None => String::new(),
                };
                let replaced = match (sr.first_peak_offset_s, sr.first_peak_agreement) {
                    (Some(o), Some(a)) => format!(" (replaces the first-peak offset {o:.4} s, agreement {a:.2})"),
                    _ => String::new(),
                };
                let _ = writeln!(
                    s,
                    "  {} {}: offset {:.4} s ({}{agree}){replaced}, {} of {} IMU stride starts inside a mocap stance, {} straight strides.{}",
                    t.participant,
                    t.trial,
                    sr.offset_s,
                    sr.method.as_str(),
                    t.n_start_in_stance,
                    t.n_strides,
                    t.n_straight,
                    match &sr.excluded {
                        Some(x) => format!(" EXCLUDED: {x}."),
                        None => String::new(),
                    }
                );
            }
            (None, Some(e)) => {
                let _ = writeln!(s, "  {} {}: not synchronised: {e}", t.participant, t.trial);
            }
            _ => {
                let _ = writeln!(s, "  {} {}: no mocap.", t.participant, t.trial);
            }
        }
    }
    // An SD over a single trial is undefined: say so instead of printing NaN.
    let sd_words = |x: f64| if x.is_finite() { format!("{x:.2}") } else { "n/a (one trial)".to_string() };
    s.push_str(&optical_fpa_text(v));
    let _ =
        writeln!(s, "\nAgreement with the optical reference (algorithm − optical, degrees; mean ± SD over trials):");
    for r in &v.summary {
        let _ = writeln!(
            s,
            "  {} calibration, {} method, {} ({} trials, {} strides): mean difference {:.2} ± {}° (SD over strides {}°), MAE {:.2} ± {}°, RMSE {:.2} ± {}°; paired t-test over strides {}, t-test of trial means {}; R² = {}; Bland–Altman bias {}°, 95% limits of agreement {} to {}°.",
            r.calibration,
            r.method,
            match r.condition.as_str() {
                "walking" => "natural, toe-in and toe-out walking pooled".to_string(),
                "mixed" => "10-minute mixed trial".to_string(),
                c => format!("{c} walking"),
            },
            r.n_trials,
            r.n_steps,
            r.mean_diff_deg,
            sd_words(r.mean_diff_sd_deg),
            r.diff_sd_steps_deg.map(|x| format!("{x:.2}")).unwrap_or_else(|| "n/a".into()),
            r.mae_deg,
            sd_words(r.mae_sd_deg),
            r.rmse_deg,
            sd_words(r.rmse_sd_deg),
            p_words(r.p_steps),
            p_words(r.p_trials),
            r.r_squared.map(|x| format!("{x:.4}")).unwrap_or_else(|| "n/a".into()),
            r.ba_bias_deg.map(|x| format!("{x:.2}")).unwrap_or_else(|| "n/a".into()),
            r.ba_loa_low_deg.map(|x| format!("{x:.2}")).unwrap_or_else(|| "n/a".into()),
            r.ba_loa_high_deg.map(|x| format!("{x:.2}")).unwrap_or_else(|| "n/a".into()),
        );
    }
    // The same cells the workbenches' Statistics view shows.
    s.push_str(&super::table::text(&super::table::table_10_1(&v.summary)));
    let _ = writeln!(
        s,
        "\nRepeated-measures one-way ANOVA over natural, toe-in and toe-out walking (per-participant mean FPA):"
    );
    for a in &v.anovas {
        let what = if a.measure == "optical" {
            "Optical FPA".to_string()
        } else {
            format!("{} method with {} calibration", a.measure, a.calibration)
        };
        match &a.anova {
            Some(r) => {
                let _ = writeln!(
                    s,
                    "  {what}: F({:.0}, {:.0}) = {:.2}, {} (Greenhouse–Geisser ε = {:.3}, corrected {}); n = {} participants; means {:.2}°, {:.2}°, {:.2}°.",
                    r.df1,
                    r.df2,
                    r.f,
                    p_words(Some(r.p)),
                    r.gg_epsilon,
                    p_words(Some(r.p_gg)),
                    r.n_subjects,
                    a.condition_means_deg[0],
                    a.condition_means_deg[1],
                    a.condition_means_deg[2]
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "  {what}: not computed ({} participants with all three conditions).",
                    a.participants.len()
                );
            }
        }
    }
    if !v.drift_fits.is_empty() {
        let _ = writeln!(
            s,
            "\nTen-minute trial (RMSE over all participants per {} s bin):",
            v.params.validation.drift_bin_s
        );
        let files = v
            .sessions
            .iter()
            .flat_map(|x| x.trials.iter())
            .filter(|t| t.condition == "mixed" && t.n_straight > 0)
            .count();
        let (c0, m0) = v.drift_fits.first().map(|f| (f.calibration.as_str(), f.method.as_str())).unwrap_or(("", ""));
        let n_steps: usize =
            v.drift_bins.iter().filter(|b| b.calibration == c0 && b.method == m0).map(|b| b.n_steps).sum();
        let _ = writeln!(
            s,
            "  {files} ten-minute files with straight strides; {n_steps} straight strides analysed ({m0} method, {c0} calibration)."
        );
        for f in &v.drift_fits {
            let _ = writeln!(
                s,
                "  {} method, {} calibration: linear drift {:.5}°/s ({:.2}° per 10 min), intercept {:.2}°, R² = {:.3} over {} bins.",
                f.method,
                f.calibration,
                f.slope_deg_per_s,
                f.slope_deg_per_s * 600.0,
                f.intercept_deg,
                f.r_squared,
                f.n_bins
            );
        }
        for (k, iv) in v.change_intervals_s.iter().enumerate() {
            let _ = writeln!(
                s,
                "  Condition change {}: between {:.0} s and {:.0} s across participants.",
                k + 1,
                iv[0],
                iv[1]
            );
        }
    }
    s.push_str(&yaw_repeatability_text(v));
    let ch: Vec<&super::sensor_on_shoe::MountChange> = v.sessions.iter().flat_map(|x| x.mount_changes.iter()).collect();
    if !ch.is_empty() {
        let _ = writeln!(
            s,
            "\nChange of the sensor's orientation in the foot relative to the first step (Table 9.1), degrees, mean ± SD over trials:"
        );
        let msd = |x: &[f64]| {
            if x.len() > 1 {
                format!("{:.3} ± {:.3}", stats::mean(x), stats::sd(x))
            } else {
                format!("{:.3} ± n/a", stats::mean(x))
            }
        };
        for cond in ["natural", "toe-in", "toe-out", "mixed"] {
            let of_cond: Vec<_> = ch.iter().filter(|c| c.condition == cond).collect();
            let Some(max_step) = of_cond.iter().map(|c| c.step).max() else { continue };
            let _ = writeln!(s, "  {cond}:");
            for step in 1..=max_step {
                let at: Vec<_> = of_cond.iter().filter(|c| c.step == step).collect();
                if at.is_empty() {
                    continue;
                }
                let col = |g: fn(&super::sensor_on_shoe::MountChange) -> f64| {
                    msd(&at.iter().map(|c| g(c)).collect::<Vec<_>>())
                };
                let _ = writeln!(
                    s,
                    "    step {step:2}: roll {}, pitch {}, yaw {} ({} trials)",
                    col(|c| c.roll_deg),
                    col(|c| c.pitch_deg),
                    col(|c| c.yaw_deg),
                    at.len()
                );
            }
        }
    }
    let warn = all_warnings(v);
    if !warn.is_empty() {
        let _ = writeln!(s, "\nWarnings:");
        for w in warn {
            let _ = writeln!(s, "  {w}");
        }
    }
    s
}

/// Every session's and trial's warnings, prefixed with the participant (and trial): what `stats.txt`
/// lists and every CSV's `#` header holds.
pub fn all_warnings(v: &Validation) -> Vec<String> {
    v.sessions
        .iter()
        .flat_map(|x| {
            x.warnings.iter().map(move |w| format!("{}: {w}", x.participant)).chain(
                x.trials
                    .iter()
                    .flat_map(|t| t.warnings.iter().map(move |w| format!("{} {}: {w}", t.participant, t.trial))),
            )
        })
        .collect()
}
