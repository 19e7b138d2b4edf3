//! Validation against optical motion capture (thesis chapters 8 and 10): synchronisation, stride
//! matching, straight-line selection, Table 10.1 statistics, the 10-minute drift curve.
//!
//! [`validate_session`] runs one participant: per trial it reads the IMU file once, estimates the FPA of
//! every stride for each requested calibration (`analysis::calibrate` + `estimate::run`), reads and
//! filters the markers, synchronises the clocks ([`sync`]), matches strides to mocap stances and applies
//! the straight-line selection ([`matching`]). [`validate_cohort`] does that for every session in
//! parallel (rayon) and computes the statistics ([`summary`], [`drift`]). [`report`] writes the files.
//! See `docs/validation.md` for the choices made where the thesis leaves room.

pub mod drift;
pub mod matching;
pub mod report;
pub mod reviewer;
pub mod sensor_on_shoe;
pub mod stats;
pub mod summary;
pub mod sync;
pub mod table;
pub mod walkway;

use crate::analysis::{self, CalibrationData};
use crate::error::Result;
use crate::estimate::{self, Estimate};
use crate::mocap;
use crate::model::{Cohort, LabSettings, MarkerNames, MarkerTrajectory, MocapRecording, Session, TrialSpec};
use crate::params::{CalibrationMode, Params};
use matching::{Exclusion, MocapContext};
use rayon::prelude::*;

/// One row of `steps.csv`: one stride of one trial with one calibration — the crate's one stride-table
/// row, [`crate::export::stride_table::StrideRow`].
pub use crate::export::stride_table::StrideRow;

/// What happened to one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialReport {
    pub participant: String,
    pub trial: String,
    pub condition: String,
    pub sync: Option<sync::SyncResult>,
    pub sync_error: Option<String>,
    /// IMU strides.
    pub n_strides: usize,
    /// Strides whose start lies in a mocap stance (the synchronisation check).
    pub n_start_in_stance: usize,
    /// Straight strides with an optical FPA.
    pub n_straight: usize,
    /// Mocap foot-flat phases found.
    pub n_mocap_stances: usize,
    /// Mixed trial: condition-change times, s since the first IMU sample.
    pub change_times_s: Vec<f64>,
    /// The walkway limits the strides were matched with (the session's fixed `[lab]` limits, or the
    /// trial's own with `walkway = "auto"`); `None` without mocap.
    pub walkway: Option<crate::model::LabSettings>,
    /// Strides excluded by the walkway limits alone (straight otherwise).
    pub n_outside_walkway_only: usize,
    /// The calibrations whose estimate was computed for this trial, in the order asked for: what the
    /// `calibration` column of its step rows says (`walking` where an asked one fell back).
    pub calibrations: Vec<CalibrationMode>,
    /// Calibrations asked for that this trial's session cannot do (its calibration trials are missing)
    /// and that the walking calibration replaced ([`analysis::fallback_note`] says why).
    pub fallbacks: Vec<CalibrationMode>,
    pub warnings: Vec<String>,
}

impl TrialReport {
    /// The trial was synchronised but the offset's check failed: its strides are excluded
    /// (`sync-unverified`).
    pub fn sync_excluded(&self) -> Option<&str> {
        self.sync.as_ref().and_then(|s| s.excluded.as_deref())
    }
}

/// One stride's traces for Figs. 6.4 and 6.5.
#[derive(Debug, Clone, PartialEq)]
pub struct RepresentativeStride {
    pub participant: String,
    pub trial: String,
    pub condition: String,
    pub calibration: String,
    pub stride: usize,
    /// s from the stride start.
    pub time_s: Vec<f64>,
    pub vel_raw_f_mps: Vec<[f64; 3]>,
    pub vel_f_mps: Vec<[f64; 3]>,
    pub acc_smooth_f_mps2: Vec<[f64; 3]>,
    /// Sample of the PDP from the stride start.
    pub pdp_index: Option<usize>,
    pub fpa_pdp_deg: Option<f64>,
    pub fpa_traj_deg: Option<f64>,
}

/// Everything validated for one session.
#[derive(Debug, Clone, Default)]
pub struct SessionValidation {
    pub participant: String,
    pub steps: Vec<StrideRow>,
    pub trials: Vec<TrialReport>,
    pub static_mount: Option<sensor_on_shoe::StaticMount>,
    /// Sensor-in-foot angles of each fixture-attachment static trial (`calibration.attachment_mocap`,
    /// Table D.1), in manifest order.
    pub attachment_mounts: Vec<sensor_on_shoe::StaticMount>,
    pub mount_changes: Vec<sensor_on_shoe::MountChange>,
    pub representative: Option<RepresentativeStride>,
    pub warnings: Vec<String>,
}

impl SessionValidation {
    /// The session's warnings, then every trial's prefixed by its name (walkway limits that exclude
    /// most strides, offsets that failed the stance check, calibration fallbacks, …).
    pub fn all_warnings(&self) -> Vec<String> {
        self.warnings
            .iter()
            .cloned()
            .chain(self.trials.iter().flat_map(|t| t.warnings.iter().map(move |w| format!("{}: {w}", t.trial))))
            .collect()
    }
}

/// A validated cohort (or one session) with its statistics.
#[derive(Debug, Clone)]
pub struct Validation {
    /// The parameters used; `calibration` is the first calibration computed (see `calibrations`).
    pub params: Params,
    /// The calibrations asked for, in order.
    pub asked: Vec<CalibrationMode>,
    /// The calibrations computed in at least one trial, in order: what the step rows' `calibration`
    /// column holds (`walking` where an asked one fell back; which trials: `TrialReport::calibrations`
    /// and `TrialReport::fallbacks`).
    pub calibrations: Vec<CalibrationMode>,
    pub sessions: Vec<SessionValidation>,
    pub steps: Vec<StrideRow>,
    pub summary: Vec<summary::SummaryRow>,
    pub anovas: Vec<summary::AnovaResult>,
    pub drift_bins: Vec<drift::DriftBin>,
    pub drift_fits: Vec<drift::DriftFit>,
    /// Condition-change intervals of the mixed trials across participants, s since the first IMU sample.
    pub change_intervals_s: Vec<[f64; 2]>,
}

/// The calibrations validated when none are asked for: the thesis's three.
pub const DEFAULT_CALIBRATIONS: [CalibrationMode; 3] =
    [CalibrationMode::Optical, CalibrationMode::Dynamic, CalibrationMode::Fixture];

/// Validate a cohort: sessions in parallel, `progress` called once per finished session. Each session's
/// reviewer exclusions (`review.toml`, [`crate::review`]) are honoured; see [`validate_cohort_with`].
pub fn validate_cohort(
    cohort: &Cohort,
    calibrations: &[CalibrationMode],
    params: &Params,
    progress: &(dyn Fn() + Sync),
) -> Result<Validation> {
    validate_cohort_with(cohort, calibrations, params, progress, &Options::default())
}

/// How [`validate_cohort_with`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Leave out the reviewer exclusions of `review.toml` (`fpalab validate --ignore-review`).
    pub ignore_review: bool,
}

/// As [`validate_cohort`], with [`Options`]. Reviewer exclusions add `reviewer: <note>` to a step's
/// `excluded` (so it leaves the summary, drift and statistics); exclusions that name no stride become
/// session warnings. A malformed `review.toml` is an error naming its line and column.
pub fn validate_cohort_with(
    cohort: &Cohort,
    calibrations: &[CalibrationMode],
    params: &Params,
    progress: &(dyn Fn() + Sync),
    options: &Options,
) -> Result<Validation> {
    params.validate()?;
    let sessions: Vec<SessionValidation> = cohort
        .sessions
        .par_iter()
        .map(|s| {
            let r = validate_session(s, calibrations, params).and_then(|mut v| {
                if !options.ignore_review {
                    reviewer::apply_to_session_validation(s, &mut v)?;
                }
                Ok(v)
            });
            progress();
            r
        })
        .collect::<Result<Vec<_>>>()?;
    let mut v = finish(sessions, params);
    v.asked = calibrations.to_vec();
    // The echoed parameter set states what was computed: its `calibration` is the first one computed
    // (the first one asked for when none was).
    if let Some(&c) = v.calibrations.first().or(calibrations.first()) {
        v.params.calibration = c;
    }
    Ok(v)
}

/// Statistics over already validated sessions (`asked` = the calibrations computed; `params` echoed as
/// given).
pub fn finish(sessions: Vec<SessionValidation>, params: &Params) -> Validation {
    let steps: Vec<StrideRow> = sessions.iter().flat_map(|s| s.steps.iter().cloned()).collect();
    let summary = summary::summarize(&steps);
    let anovas = summary::anovas(&steps);
    let (drift_bins, drift_fits) = drift::drift_curve(&steps, params.validation.drift_bin_s);
    let per_trial: Vec<Vec<f64>> = sessions
        .iter()
        .flat_map(|s| s.trials.iter().filter(|t| t.condition == "mixed").map(|t| t.change_times_s.clone()))
        .collect();
    let mut calibrations: Vec<CalibrationMode> =
        sessions.iter().flat_map(|s| s.trials.iter().flat_map(|t| t.calibrations.iter().copied())).collect();
    calibrations.dedup();
    let mut seen = Vec::new();
    calibrations.retain(|c| {
        if seen.contains(c) {
            false
        } else {
            seen.push(*c);
            true
        }
    });
    Validation {
        params: params.clone(),
        asked: calibrations.clone(),
        calibrations,
        sessions,
        steps,
        summary,
        anovas,
        drift_bins,
        drift_fits,
        change_intervals_s: drift::change_intervals(&per_trial, 60.0),
    }
}

/// Validate one session with each of `calibrations`. A calibration whose trials the session lacks falls
/// back to the walking calibration (rows labelled `walking`, a session warning saying why, computed once
/// when `walking` is asked for too); one that fails on a trial is skipped there with a warning. Errors only when a named file cannot be read. The trials run in parallel (rayon);
/// the result is the same as one after the other.
pub fn validate_session(
    session: &Session,
    calibrations: &[CalibrationMode],
    params: &Params,
) -> Result<SessionValidation> {
    let data = analysis::load_calibration_data(session)?;
    let mut out = SessionValidation { participant: session.participant.clone(), ..Default::default() };
    out.warnings.extend(data.warnings.iter().cloned());
    out.warnings.extend(calibrations.iter().filter_map(|&c| analysis::fallback_note(&data, c)));
    let static_rec = match &session.calibration.static_mocap {
        Some(p) => Some(analysis::read_session_mocap(session, p)?),
        None => None,
    };
    let fmv_ab = match &static_rec {
        Some(r) => mocap::fmv_weights_from_static(r, &session.markers).unwrap_or_else(|e| {
            out.warnings.push(format!("FMV weights: {e}; using 0.5/0.5"));
            (0.5, 0.5)
        }),
        None => (0.5, 0.5),
    };
    if let Some(r) = &static_rec {
        if !session.markers.sensor_cluster.is_empty() {
            match sensor_on_shoe::static_mount(&session.participant, r, &session.markers, fmv_ab) {
                Ok(m) => out.static_mount = Some(m),
                Err(e) => out.warnings.push(format!("static sensor-in-foot angles: {e}")),
            }
        }
    }
    if !session.calibration.attachment_mocap.is_empty() && session.markers.sensor_cluster.is_empty() {
        out.warnings.push("attachment trials need [markers.sensor_cluster]; not analysed".into());
    } else {
        // A file that cannot be read is an error; a trial whose markers do not allow the fit is a warning.
        type Mount = (std::path::PathBuf, Vec<String>, std::result::Result<sensor_on_shoe::StaticMount, String>);
        let mounts: Vec<Mount> = session
            .calibration
            .attachment_mocap
            .par_iter()
            .map(|p| {
                let r = analysis::read_session_mocap(session, p)?;
                let warned = crate::io::reader_warnings(&r.source, &r.metadata);
                Ok((
                    p.clone(),
                    warned,
                    sensor_on_shoe::static_mount(&session.participant, &r, &session.markers, fmv_ab),
                ))
            })
            .collect::<Result<_>>()?;
        for (p, warned, m) in mounts {
            out.warnings.extend(warned);
            match m {
                Ok(m) => out.attachment_mounts.push(m),
                Err(e) => out.warnings.push(format!("attachment trial {}: {e}", p.display())),
            }
        }
    }
    let trials: Vec<TrialOutput> = session
        .trials
        .par_iter()
        .map(|trial| validate_trial(session, trial, &data, calibrations, params, fmv_ab))
        .collect::<Result<Vec<_>>>()?;
    // Figs. 6.4/6.5: the first natural-walking trial's stride, else the first trial that has one.
    let natural = trials.iter().find(|t| t.report.condition == "natural" && t.representative.is_some());
    out.representative =
        natural.or_else(|| trials.iter().find(|t| t.representative.is_some())).and_then(|t| t.representative.clone());
    for t in trials {
        out.steps.extend(t.steps);
        out.mount_changes.extend(t.mount_changes);
        out.trials.push(t.report);
    }
    Ok(out)
}

/// What one trial contributes to its [`SessionValidation`].
struct TrialOutput {
    steps: Vec<StrideRow>,
    report: TrialReport,
    mount_changes: Vec<sensor_on_shoe::MountChange>,
    /// The first calibration's representative straight stride, if any.
    representative: Option<RepresentativeStride>,
}

/// Frames `lo..hi` of the recording (clamped), only the markers for which `keep(name)` is true.
fn mocap_window(rec: &MocapRecording, lo: usize, hi: usize, keep: impl Fn(&str) -> bool) -> MocapRecording {
    let cut = |n: usize| -> std::ops::Range<usize> { lo.min(n)..hi.min(n).max(lo.min(n)) };
    MocapRecording {
        source: rec.source.clone(),
        rate_hz: rec.rate_hz,
        time_s: rec.time_s[cut(rec.time_s.len())].to_vec(),
        markers: rec
            .markers
            .iter()
            .filter(|m| keep(&m.name))
            .map(|m| MarkerTrajectory {
                name: m.name.clone(),
                positions_m: m.positions_m[cut(m.positions_m.len())].to_vec(),
            })
            .collect(),
        events: Vec::new(),
        metadata: Default::default(),
    }
}

/// Seconds of markers on each side of the frames used that a windowed zero-phase filter sees: the
/// 7 Hz Butterworth's transients from the window's ends have decayed below 1e-20 after 3 s, so the
/// window's filtered values equal the whole recording's where they are used.
const FILTER_MARGIN_S: f64 = 4.0;

/// Which markers of a session are the foot's (heel, metatarsals, toe) and which the sensor cluster's.
struct MarkerRoles<'a>(&'a MarkerNames);

impl MarkerRoles<'_> {
    fn foot(&self, n: &str) -> bool {
        let mk = self.0;
        let is = |m: &Option<String>| m.as_deref().is_some_and(|m| n.eq_ignore_ascii_case(m));
        n.eq_ignore_ascii_case(&mk.heel) || is(&mk.first_metatarsal) || is(&mk.fifth_metatarsal) || is(&mk.toe)
    }
    fn cluster(&self, n: &str) -> bool {
        !self.foot(n) && self.0.sensor_cluster.keys().any(|m| n.eq_ignore_ascii_case(m))
    }
}

/// The markers of a walking trial, low-pass filtered: the foot markers over the whole recording; the
/// sensor-cluster markers only over the first `cluster_frames` frames (the synchronisation needs them
/// at the start; the FPA never), so their trajectories are shorter than the recording's and read as not
/// seen after that.
fn filter_trial_markers(
    raw: &MocapRecording,
    mk: &MarkerNames,
    params: &Params,
    cluster_frames: usize,
) -> MocapRecording {
    let roles = MarkerRoles(mk);
    let mut out = mocap::filter_markers(raw, params, |n| roles.foot(n));
    if cluster_frames > 0 && !mk.sensor_cluster.is_empty() {
        let part = mocap::filter_markers(&mocap_window(raw, 0, cluster_frames, |n| roles.cluster(n)), params, |_| true);
        out.markers.extend(part.markers);
    }
    out
}

/// `R_FS` from the filtered markers at each of `frames`, each filtered over a window of
/// ±[`FILTER_MARGIN_S`] around its frame (Table 9.1 needs 12 frames, not the whole trial).
fn mounts_at_frames(
    raw: &MocapRecording,
    mk: &MarkerNames,
    params: &Params,
    fmv_ab: (f64, f64),
    frames: &[usize],
) -> Vec<nalgebra::Rotation3<f64>> {
    let roles = MarkerRoles(mk);
    let margin = (FILTER_MARGIN_S * raw.rate_hz).ceil() as usize;
    frames
        .iter()
        .filter_map(|&f| {
            let lo = f.saturating_sub(margin);
            let win = mocap_window(raw, lo, f + margin + 1, |n| roles.foot(n) || roles.cluster(n));
            sensor_on_shoe::mount_at(&mocap::filter_markers(&win, params, |_| true), mk, fmv_ab, f - lo)
        })
        .collect()
}

/// Count the strides the walkway limits alone exclude and warn when they are most of the otherwise
/// straight ones (`validation.walkway_warn_fraction`), naming where this trial's heel path turns.
fn walkway_check(
    report: &mut TrialReport,
    matches: &[matching::OpticalMatch],
    lab: &crate::model::LabSettings,
    track: &mocap::FootTrack,
    turning: &[bool],
    stances: &[mocap::MocapStance],
    params: &Params,
) {
    let only = matches.iter().filter(|m| m.excluded == [Exclusion::OutsideWalkway]).count();
    let ok = matches.iter().filter(|m| m.excluded.is_empty() && m.fpa_optical_deg.is_some()).count();
    report.n_outside_walkway_only = only;
    let frac = params.validation.walkway_warn_fraction;
    if only >= 3 && only as f64 > frac * (only + ok) as f64 {
        let auto = walkway::auto_limits(track, turning, stances);
        let what =
            if lab.walkway_auto { "found from the heel path (walkway = \"auto\")" } else { "[lab] in session.toml" };
        let fix = if lab.walkway_auto {
            "check the turn detection (validation.turn_*) or set fixed [lab] limits"
        } else {
            "set [lab] walkway_min_m/walkway_max_m/walkway_axis to this lab's walkway, or walkway = \"auto\""
        };
        report.warnings.push(format!(
            "the walkway limits {} ({what}) exclude {only} of {} otherwise straight strides ({:.0} %); this trial's heel path turns at {}: {fix}",
            lab.describe(),
            only + ok,
            100.0 * only as f64 / (only + ok) as f64,
            auto.describe()
        ));
    }
}

fn no_optical(n: usize, why: Exclusion) -> Vec<matching::OpticalMatch> {
    (0..n).map(|_| matching::OpticalMatch::none(why)).collect()
}

fn validate_trial(
    session: &Session,
    trial: &TrialSpec,
    data: &CalibrationData,
    calibrations: &[CalibrationMode],
    params: &Params,
    fmv_ab: (f64, f64),
) -> Result<TrialOutput> {
    let params = &*analysis::session_params(data, params);
    let (_, sig, notes) = analysis::recording_signals(analysis::read_session_imu(session, &trial.imu)?, params)?;
    let mut report = TrialReport {
        participant: session.participant.clone(),
        trial: trial.name.clone(),
        condition: trial.condition.as_str().to_string(),
        sync: None,
        sync_error: None,
        n_strides: 0,
        n_start_in_stance: 0,
        n_straight: 0,
        n_mocap_stances: 0,
        change_times_s: Vec::new(),
        walkway: None,
        n_outside_walkway_only: 0,
        calibrations: Vec::new(),
        fallbacks: Vec::new(),
        warnings: notes,
    };
    let mut out =
        TrialOutput { steps: Vec::new(), report: report.clone(), mount_changes: Vec::new(), representative: None };
    let mut estimates: Vec<(CalibrationMode, Estimate)> = Vec::new();
    for &asked in calibrations {
        // A calibration whose trials the session lacks falls back to the walking calibration, as in
        // `analyze` and the workbench (the session's warnings say why); its rows say `walking`. When
        // `walking` is computed anyway (asked for too, or another calibration's fallback) it is computed once.
        let mode = data.supported_mode(asked);
        if mode != asked {
            report.fallbacks.push(asked);
            if report.calibrations.contains(&mode) || calibrations.contains(&mode) {
                continue;
            }
        }
        let cal = match analysis::calibrate(mode, data, &sig, session.side, params) {
            Ok(c) => c,
            Err(e) => {
                report.warnings.push(format!("{}: {e}", mode.as_str()));
                continue;
            }
        };
        match estimate::run(&sig, &cal, session.side, params) {
            Ok(e) => {
                let checks = estimate::plausibility::check(&e, params);
                report.warnings.extend(checks.into_iter().map(|w| format!("{}: {w}", mode.as_str())));
                if e.sensor_to_foot.mode != mode {
                    report.warnings.push(format!(
                        "{} calibration asked for, {} computed (rows labelled {} hold the {} estimate)",
                        mode.as_str(),
                        e.sensor_to_foot.mode.as_str(),
                        mode.as_str(),
                        e.sensor_to_foot.mode.as_str()
                    ));
                }
                report.calibrations.push(mode);
                estimates.push((mode, e))
            }
            Err(e) => report.warnings.push(format!("{}: {e}", mode.as_str())),
        }
    }
    let Some((_, first)) = estimates.first() else {
        out.report = report;
        return Ok(out);
    };
    let strides = &first.strides;
    report.n_strides = strides.len();

    // Optical side.
    let matches: Vec<matching::OpticalMatch> = match &trial.mocap {
        None => no_optical(strides.len(), Exclusion::NoMocap),
        Some(path) => {
            let raw = analysis::read_session_mocap(session, path)?;
            report.warnings.extend(crate::io::reader_warnings(&raw.source, &raw.metadata));
            let mk = &session.markers;
            let sync_frames = if trial.sync_offset_s.is_some() {
                0
            } else {
                ((sync::sync_span_s(params) + FILTER_MARGIN_S) * raw.rate_hz).ceil() as usize
            };
            let filtered = filter_trial_markers(&raw, mk, params, sync_frames);
            match mocap::foot_track(&filtered, mk, fmv_ab) {
                Err(e) => {
                    report.warnings.push(e);
                    no_optical(strides.len(), Exclusion::MarkerGap)
                }
                Ok(track) => {
                    // A treadmill: the markers seen from the belt, as the IMU integrates them; no walkway.
                    let belt = mocap::treadmill_belt_velocity_mps(&track, params);
                    let track = match &belt {
                        Some(b) => {
                            report.warnings.push(format!(
                                "treadmill: the standing foot moves with a belt at {}; the mocap reference is \
measured over the belt (markers − belt velocity × t) and the walkway limits are not applied",
                                mocap::describe_belt(b)
                            ));
                            mocap::in_belt_frame(&track, b)
                        }
                        None => track,
                    };
                    let stances = mocap::mocap_stances(&track, params);
                    report.n_mocap_stances = stances.len();
                    let turning = mocap::turning_frames(&track, params);
                    let lab = match belt {
                        Some(_) => LabSettings::fixed(f64::NEG_INFINITY, f64::INFINITY, session.lab.walkway_axis),
                        None => walkway::resolve(&session.lab, &track, &turning, &stances),
                    };
                    // The IMU mid-stances: every stride's start and the last one's end.
                    let imu_mid_s: Vec<f64> =
                        strides.iter().map(|s| s.t_start_s).chain(strides.last().map(|s| s.t_end_s)).collect();
                    match sync::synchronise_checked(
                        &sig,
                        &track,
                        params,
                        trial.sync_offset_s,
                        sync::imu_time_shift_s(&sig),
                        &imu_mid_s,
                        &stances,
                    ) {
                        Err(e) => {
                            report.sync_error = Some(e);
                            no_optical(strides.len(), Exclusion::NoSync)
                        }
                        Ok(sr) => {
                            if let Some(w) = &sr.warning {
                                report.warnings.push(format!("sync: {w}"));
                            }
                            if let Some(x) = &sr.excluded {
                                report.warnings.push(format!("trial excluded from the statistics: {x}"));
                            }
                            let ctx = MocapContext {
                                track: &track,
                                stances: &stances,
                                turning: &turning,
                                lab: &lab,
                                side: session.side,
                                offset_s: sr.offset_s,
                                imu_rate_hz: sig.rate_hz,
                            };
                            let mut matches = matching::match_strides(strides, &ctx, params);
                            if sr.excluded.is_some() {
                                for m in &mut matches {
                                    m.excluded.push(Exclusion::SyncUnverified);
                                    m.excluded.sort();
                                }
                            }
                            report.sync = Some(sr.clone());
                            report.walkway = Some(lab);
                            walkway_check(&mut report, &matches, &lab, &track, &turning, &stances, params);
                            // Table 9.1: the first 12 straight strides' mocap mid-stances.
                            if !mk.sensor_cluster.is_empty() {
                                let frames: Vec<usize> = matches
                                    .iter()
                                    .filter(|m| m.excluded.is_empty())
                                    .filter_map(|m| m.start_stance.map(|s| s.mid))
                                    // markers seen (gaps stay gaps when filtered)
                                    .filter(|&f| sensor_on_shoe::mount_at(&raw, mk, fmv_ab, f).is_some())
                                    .take(MOUNT_STEPS)
                                    .collect();
                                out.mount_changes = sensor_on_shoe::changes_from_first(
                                    &session.participant,
                                    &trial.name,
                                    trial.condition.as_str(),
                                    &mounts_at_frames(&raw, mk, params, fmv_ab, &frames),
                                );
                            }
                            // Condition changes of the mixed trial: mocap events naming a condition,
                            // else change points of the optical FPA.
                            if trial.condition == crate::model::Condition::Mixed {
                                let ev: Vec<f64> = raw
                                    .events
                                    .iter()
                                    .filter(|e| e.label.parse::<crate::model::Condition>().is_ok())
                                    .map(|e| e.time_s - sr.offset_s)
                                    .filter(|t| *t > strides.first().map(|s| s.t_start_s).unwrap_or(0.0))
                                    .collect();
                                report.change_times_s = if ev.is_empty() {
                                    let series: Vec<(f64, f64)> = strides
                                        .iter()
                                        .zip(&matches)
                                        .filter(|(_, m)| m.excluded.is_empty())
                                        .filter_map(|(s, m)| Some((s.t_start_s, m.fpa_optical_deg?)))
                                        .collect();
                                    drift::change_points(&series, 2, 10, 5.0)
                                } else {
                                    ev
                                };
                            }
                            matches
                        }
                    }
                }
            }
        }
    };
    report.n_start_in_stance = matches.iter().filter(|m| m.start_stance.is_some()).count();
    report.n_straight = matches.iter().filter(|m| m.excluded.is_empty() && m.fpa_optical_deg.is_some()).count();

    let meta = crate::export::stride_table::TrialMeta {
        participant: session.participant.clone(),
        trial: trial.name.clone(),
        condition: trial.condition,
        source: trial.imu.display().to_string(),
    };
    for (mode, est) in &estimates {
        for k in 0..est.strides.len() {
            let Some(mut row) = StrideRow::from_estimate(&meta, est, k) else { continue };
            let m = matches.get(k);
            row.calibration = mode.as_str().to_string();
            row.t_start_mocap_s = m.and_then(|m| m.t_start_mocap_s);
            row.fpa_optical_deg = m.and_then(|m| m.fpa_optical_deg);
            row.excluded = m.map(|m| m.reasons()).unwrap_or_else(|| "no-match".into());
            out.steps.push(row);
        }
        if out.representative.is_none() {
            out.representative = representative(&session.participant, trial, *mode, est, &matches);
        }
    }
    out.report = report;
    Ok(out)
}

/// Steps of each walking trial in the sensor-stability analysis (Table 9.1).
pub const MOUNT_STEPS: usize = 12;

fn representative(
    participant: &str,
    trial: &TrialSpec,
    mode: CalibrationMode,
    est: &Estimate,
    matches: &[matching::OpticalMatch],
) -> Option<RepresentativeStride> {
    let k = est.strides.iter().enumerate().position(|(k, s)| {
        s.is_clean() && s.fpa_pdp_deg.is_some() && matches.get(k).is_some_and(|m| m.excluded.is_empty())
    })?;
    stride_traces(participant, &trial.name, trial.condition.as_str(), mode, est, k)
}

/// The traces of stride `k` of an estimate, for Figs. 6.4 and 6.5.
pub fn stride_traces(
    participant: &str,
    trial: &str,
    condition: &str,
    mode: CalibrationMode,
    est: &Estimate,
    k: usize,
) -> Option<RepresentativeStride> {
    let s = est.strides.get(k)?;
    let tr = est.traces.stride(k)?;
    let arr = |v: &[nalgebra::Vector3<f64>]| v.iter().map(|x| [x.x, x.y, x.z]).collect::<Vec<_>>();
    Some(RepresentativeStride {
        participant: participant.to_string(),
        trial: trial.to_string(),
        condition: condition.to_string(),
        calibration: mode.as_str().to_string(),
        stride: s.index,
        time_s: (0..tr.vel_f_mps.len()).map(|i| i as f64 / est.rate_hz).collect(),
        vel_raw_f_mps: arr(tr.vel_raw_f_mps),
        vel_f_mps: arr(tr.vel_f_mps),
        acc_smooth_f_mps2: arr(tr.free_acc_smooth_f_mps2),
        pdp_index: s.pdp_sample.map(|p| p - s.start),
        fpa_pdp_deg: s.fpa_pdp_deg,
        fpa_traj_deg: s.fpa_traj_deg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io;
    use crate::simulate::{self, Protocol, SimConfig, SimErrors};

    /// The windowed filtering of the sensor-cluster markers (sync prefix, ±4 s around the Table 9.1
    /// frames) gives what filtering the whole recording gives.
    #[test]
    fn windowed_cluster_filtering_equals_the_whole_recording() {
        let tmp = tempfile::tempdir().unwrap();
        let cfg = SimConfig {
            participants: 1,
            seed: 5,
            protocol: Protocol::Short,
            errors: SimErrors::realistic(),
            ..Default::default()
        };
        simulate::write_cohort(tmp.path(), &cfg, false, &|| {}).unwrap();
        let session = match io::load_path(&tmp.path().join("P01")).unwrap() {
            io::Loaded::Session(s) => s,
            _ => panic!("not a session"),
        };
        let trial = session.trials.iter().find(|t| t.mocap.is_some()).unwrap();
        let raw = io::read_mocap(trial.mocap.as_ref().unwrap()).unwrap();
        let params = Params::default();
        let mk = &session.markers;
        let full = mocap::filter_recording(&raw, &params);
        let frames: Vec<usize> = (1..=40)
            .map(|k| k * raw.len() / 42)
            .filter(|&f| sensor_on_shoe::mount_at(&raw, mk, (0.5, 0.5), f).is_some())
            .take(12)
            .collect();
        let whole = sensor_on_shoe::walking_mount_changes("P01", "t", "natural", &full, mk, (0.5, 0.5), &frames, 12);
        let windowed = sensor_on_shoe::changes_from_first(
            "P01",
            "t",
            "natural",
            &mounts_at_frames(&raw, mk, &params, (0.5, 0.5), &frames),
        );
        assert_eq!(whole.len(), 12);
        assert_eq!(whole.len(), windowed.len());
        for (a, b) in whole.iter().zip(&windowed) {
            for (x, y) in [(a.roll_deg, b.roll_deg), (a.pitch_deg, b.pitch_deg), (a.yaw_deg, b.yaw_deg)] {
                assert!((x - y).abs() < 1e-9, "step {}: {x} vs {y}", a.step);
            }
        }
        // The sync prefix: cluster centroid over the first frames as from the whole recording.
        let n = ((sync::sync_span_s(&params) + FILTER_MARGIN_S) * raw.rate_hz).ceil() as usize;
        let part = mocap::foot_track(&filter_trial_markers(&raw, mk, &params, n), mk, (0.5, 0.5)).unwrap();
        let all = mocap::foot_track(&full, mk, (0.5, 0.5)).unwrap();
        let used = ((sync::sync_span_s(&params)) * raw.rate_hz) as usize;
        for i in 0..used.min(raw.len()) {
            match (part.cluster_m[i], all.cluster_m[i]) {
                (Some(a), Some(b)) => assert!((a - b).norm() < 1e-12, "frame {i}"),
                (a, b) => assert_eq!(a.is_some(), b.is_some(), "frame {i}"),
            }
            assert_eq!(part.heel_m[i], all.heel_m[i]);
        }
    }
}
