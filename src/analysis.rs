//! Load a session's files and run one trial end to end: read → signals → calibration → estimate.
//! This is what `fpalab analyze`, `fpalab validate` and the GUI call.

use crate::calibration::{self, SensorToFoot};
use crate::error::{Error, Result};
use crate::estimate::{self, Estimate};
use crate::io;
use crate::model::{Condition, ImuRecording, Session, Side, TrialSpec};
use crate::orientation::LEVEL_STILL_S;
use crate::params::{CalibrationMode, Params};
use crate::signal::{self, InertialSignals};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// One analysed trial with everything that went into it.
#[derive(Debug, Clone)]
pub struct TrialAnalysis {
    pub participant: String,
    pub trial: String,
    pub condition: Condition,
    pub side: Side,
    pub imu_path: PathBuf,
    pub recording: ImuRecording,
    pub signals: InertialSignals,
    pub estimate: Estimate,
    /// Non-fatal problems worth showing (e.g. calibration fallbacks).
    pub warnings: Vec<String>,
    /// Per stride (same order as `estimate.strides`), why a reviewer excluded it (`reviewer: <note>`,
    /// from `review.toml`, see [`crate::review`]); empty or shorter when no review was applied.
    pub excluded: Vec<Option<String>>,
}

impl TrialAnalysis {
    /// Whether stride `k` was excluded by a reviewer.
    pub fn is_excluded(&self, k: usize) -> bool {
        self.excluded.get(k).is_some_and(|x| x.is_some())
    }
}

/// Loaded calibration inputs of a session, read once and reused for every trial and mode.
#[derive(Debug, Clone, Default)]
pub struct CalibrationData {
    /// Specific force of the static trial, S, m/s² (still samples only).
    pub static_acc_s_mps2: Option<Vec<Vector3<f64>>>,
    /// Angular rate of the dynamic (flexion) trial, S, rad/s.
    pub flexion_gyr_s_radps: Option<Vec<Vector3<f64>>>,
    /// Optical calibration result (needs the static mocap trial and the cluster geometry).
    pub optical: Option<std::result::Result<SensorToFoot, String>>,
    pub fixture_yaw_offset_deg: f64,
    /// The manifest's `[calibration] sensor_position_in_foot_m` (foot frame, heel origin, m).
    pub sensor_position_in_foot_m: Option<[f64; 3]>,
    /// The sensor position in the foot measured by mocap in the static trial (cluster fit vs HEE/FMV,
    /// [`calibration::optical_sensor_position_in_foot`]), m; `None` without a usable static mocap trial.
    pub optical_sensor_position_in_foot_m: Option<[f64; 3]>,
    /// The readers' warnings about the calibration files ([`io::reader_warnings`]: a static mocap trial
    /// cut short, clipping, units), each naming its file: carried into every trial's warnings.
    pub warnings: Vec<String>,
}

impl CalibrationData {
    /// Whether this session's calibration trials allow `mode` (the files it needs are present; the optical
    /// fit succeeded). [`calibrate`] still checks the data itself.
    pub fn supports(&self, mode: CalibrationMode) -> bool {
        match mode {
            CalibrationMode::None | CalibrationMode::Walking => true,
            CalibrationMode::Fixture => self.static_acc_s_mps2.is_some(),
            CalibrationMode::Dynamic => self.static_acc_s_mps2.is_some() && self.flexion_gyr_s_radps.is_some(),
            CalibrationMode::Optical => matches!(self.optical, Some(Ok(_))),
        }
    }

    /// `mode` if this session supports it, else `walking` (the calibration from the walking trial itself,
    /// which needs no calibration trials): a session without a flexion trial, like the gaitmap example,
    /// falls back to it. [`fallback_note`] says so in words.
    pub fn supported_mode(&self, mode: CalibrationMode) -> CalibrationMode {
        if self.supports(mode) {
            mode
        } else {
            CalibrationMode::Walking
        }
    }

    /// What the `mode` calibration needs that this session lacks (e.g. `calibration.dynamic_imu`), `None`
    /// when it has everything.
    pub fn missing_for(&self, mode: CalibrationMode) -> Option<String> {
        if self.supports(mode) {
            return None;
        }
        Some(match mode {
            CalibrationMode::Fixture => "a static trial (calibration.static_imu)".into(),
            CalibrationMode::Dynamic if self.static_acc_s_mps2.is_none() && self.flexion_gyr_s_radps.is_none() => {
                "a static and a flexion trial (calibration.static_imu, calibration.dynamic_imu)".into()
            }
            CalibrationMode::Dynamic if self.static_acc_s_mps2.is_none() => {
                "a static trial (calibration.static_imu)".into()
            }
            CalibrationMode::Dynamic => "a flexion trial (calibration.dynamic_imu)".into(),
            CalibrationMode::Optical => match &self.optical {
                Some(Err(e)) => format!("a usable static mocap trial ({e})"),
                _ => "a static mocap trial (calibration.static_mocap)".into(),
            },
            CalibrationMode::None | CalibrationMode::Walking => return None,
        })
    }
}

/// The message when a session cannot do the chosen calibration `asked` and falls back to `walking`
/// (what `analyze` prints, the `#` header holds and the workbench shows).
pub fn fallback_note(data: &CalibrationData, asked: CalibrationMode) -> Option<String> {
    data.missing_for(asked).map(|missing| {
        format!(
            "calibration: {} needs {missing}, which this session lacks; using the walking calibration (from the walk \
             itself; its yaw is confounded with the FPA, so absolute FPAs lean towards 0°: docs/calibration.md)",
            asked.as_str()
        )
    })
}

/// The walking calibration of a trial (`calibration = "walking"`, [`calibration::walking`]): tilt from
/// `static_acc_s_mps2` (a session's static trial, m/s² in S) when given, else from the first still period
/// of ≥ 1 s of the walk (the stance detector's); the medio-lateral axis from the PCA of the gyroscope over
/// the swing samples (outside mid-stance, |ω| above `stance.gyr_norm_max_dps`); the forward sign from the
/// strides ([`estimate::resolve_forward`]). Returns the calibration and a note saying where the tilt came
/// from.
pub fn walking_calibration(
    static_acc_s_mps2: Option<&[Vector3<f64>]>,
    walking: &InertialSignals,
    side: Side,
    params: &Params,
) -> Result<(SensorToFoot, String)> {
    let det = crate::stance::detect(&walking.acc_s_mps2, &walking.gyr_s_radps, &walking.valid, walking.rate_hz, params);
    let (still, note): (&[Vector3<f64>], String) = match static_acc_s_mps2 {
        Some(a) => (a, "tilt from the static trial".into()),
        None => {
            let need = (walking.rate_hz * LEVEL_STILL_S).round() as usize;
            let st = det.stances.iter().find(|s| s.len() >= need).ok_or_else(|| {
                Error::CannotEstimate(
                    "walking calibration: no still period of ≥ 1 s in the walk to find gravity (stand still for a \
                     second at the start)"
                        .into(),
                )
            })?;
            (
                &walking.acc_s_mps2[st.start..=st.end],
                format!("tilt from the still period {:.2}–{:.2} s", walking.time_s[st.start], walking.time_s[st.end]),
            )
        }
    };
    let swing: Vec<Vector3<f64>> = (0..walking.len())
        .filter(|&i| !det.in_stance(i) && det.gyr_norm_dps[i] > params.stance.gyr_norm_max_dps)
        .map(|i| walking.gyr_s_radps[i])
        .collect();
    let c = calibration::walking(still, &swing)?;
    let c = estimate::resolve_forward(walking, &c, side, params)?;
    let note = format!(
        "walking calibration: {note}, medio-lateral axis from the PCA of {} swing samples ({:.0} % of their \
         variance on it), forward sign from the strides",
        swing.len(),
        100.0 * c.quality.unwrap_or(0.0)
    );
    Ok((c, note))
}

/// Read a session's calibration trials. Missing optional files are left `None`; IMU files that are named
/// but unreadable are errors. A static mocap trial that cannot be read or fitted leaves the optical
/// calibration unsupported (`optical: Some(Err(…))`, the reason in the fallback note), except with
/// `session.strict`, where a file the reader refuses (cut short) is an error.
pub fn load_calibration_data(session: &Session) -> Result<CalibrationData> {
    let c = &session.calibration;
    let mut out = CalibrationData {
        fixture_yaw_offset_deg: c.fixture_yaw_offset_deg,
        sensor_position_in_foot_m: c.sensor_position_in_foot_m,
        ..Default::default()
    };
    if let Some(p) = &c.static_imu {
        let rec = read_session_imu(session, p)?;
        out.warnings.extend(io::reader_warnings(&rec.source, &rec.metadata));
        let (acc, _) = sensor_acc_gyr(&rec)?;
        out.static_acc_s_mps2 = Some(match c.static_imu_window_s {
            None => acc,
            Some([t0, t1]) => {
                let w: Vec<Vector3<f64>> =
                    rec.time_s.iter().zip(acc).filter(|(t, _)| **t >= t0 && **t <= t1).map(|(_, a)| a).collect();
                if w.len() < 2 {
                    return Err(Error::file(
                        p,
                        format!("calibration.static_imu_window_s [{t0}, {t1}] s holds {} sample(s)", w.len()),
                    ));
                }
                w
            }
        });
    }
    if let Some(p) = &c.dynamic_imu {
        let rec = read_session_imu(session, p)?;
        out.warnings.extend(io::reader_warnings(&rec.source, &rec.metadata));
        out.flexion_gyr_s_radps = Some(sensor_acc_gyr(&rec)?.1);
    }
    if let Some(p) = &c.static_mocap {
        let (cal, pos) = match read_session_mocap(session, p) {
            Ok(rec) => {
                out.warnings.extend(io::reader_warnings(&rec.source, &rec.metadata));
                optical_from_static(session, &rec)
            }
            Err(e) if session.strict => return Err(e),
            Err(e) => (Err(e.to_string()), None),
        };
        out.optical = Some(cal);
        out.optical_sensor_position_in_foot_m = pos;
    }
    Ok(out)
}

/// Specific force (m/s²) and angular rate (rad/s) in S of a calibration recording: as
/// `signal::inertial::from_recording` when the file has an orientation, else the raw columns (`Acc`/`Gyr`,
/// or `dv`/`dq` over the sample interval).
fn sensor_acc_gyr(rec: &ImuRecording) -> Result<crate::orientation::AccGyr> {
    if rec.quat_ls.is_some() {
        let sig = signal::inertial::from_recording(rec)?;
        return Ok((sig.acc_s_mps2, sig.gyr_s_radps));
    }
    crate::orientation::raw_acc_gyr(rec)
}

/// Read one of a session's IMU files: with the manifest's `[imu]` format when it has one
/// ([`Session::imu_format`]), else [`io::read_imu`] (format detected from the file).
pub fn read_session_imu(session: &Session, path: &Path) -> Result<ImuRecording> {
    match &session.imu_format {
        Some(f) => f.read(path),
        None => io::read_imu_sensor(path, session.imu_sensor.as_deref()),
    }
}

/// Read one of a session's mocap files: as a generic marker CSV when the manifest has a `[mocap]` table
/// ([`Session::mocap_format`]), else [`io::read_mocap_with`] (Qualisys TSV or C3D, detected; a file cut
/// short is read with a `warning.truncated` entry, or refused when [`Session::strict`]). Metres, lab frame.
pub fn read_session_mocap(session: &Session, path: &Path) -> Result<crate::model::MocapRecording> {
    match &session.mocap_format {
        Some(f) => f.read(path),
        None => io::read_mocap_with(path, session.strict),
    }
}

/// The estimator's inputs from a recording, as a session trial is analysed everywhere (validate, GUI,
/// analyze): with the file's orientation (`signal::inertial::from_recording`) when it has one and
/// `params.orientation.source` is `auto` or `vendor`; otherwise fpalab's own orientation
/// ([`crate::orientation::signals_from_raw`], resampling irregular timestamps). Returns the recording the
/// signals were made from (resampled where that happened) and notes saying what was done (empty for
/// the vendor orientation).
pub fn recording_signals(
    recording: ImuRecording,
    params: &Params,
) -> Result<(ImuRecording, InertialSignals, Vec<String>)> {
    use crate::params::OrientationSource;
    let own = matches!(params.orientation.source, OrientationSource::Strapdown | OrientationSource::Vqf);
    let mut notes = io::reader_warnings(&recording.source, &recording.metadata);
    if recording.quat_ls.is_none() || own {
        let raw = crate::orientation::signals_from_raw(&recording, params)?;
        notes.extend(raw.notes);
        return Ok((raw.recording, raw.signals, notes));
    }
    let signals = signal::inertial::from_recording(&recording)?;
    notes.extend(signal::inertial::derived_inputs(&recording));
    Ok((recording, signals, notes))
}

/// The optical calibration of the static mocap trial, and the sensor position in the foot from the same
/// markers (when the fit works).
fn optical_from_static(
    session: &Session,
    rec: &crate::model::MocapRecording,
) -> (std::result::Result<SensorToFoot, String>, Option<[f64; 3]>) {
    let fit = || -> std::result::Result<(SensorToFoot, Option<[f64; 3]>), String> {
        let mk = &session.markers;
        if mk.sensor_cluster.len() < 3 {
            return Err("optical calibration needs ≥ 3 [markers.sensor_cluster] entries in the manifest".into());
        }
        let mut in_s = Vec::new();
        let mut in_lab = Vec::new();
        for (name, xyz) in &mk.sensor_cluster {
            in_s.push(Vector3::new(xyz[0], xyz[1], xyz[2]));
            in_lab.push(crate::mocap::mean_marker(rec, name)?);
        }
        let heel = crate::mocap::mean_marker(rec, &mk.heel)?;
        let fm1 = mk.first_metatarsal.as_deref().ok_or("manifest has no markers.first_metatarsal")?;
        let fm5 = mk.fifth_metatarsal.as_deref().ok_or("manifest has no markers.fifth_metatarsal")?;
        let (fm1, fm5) = (crate::mocap::mean_marker(rec, fm1)?, crate::mocap::mean_marker(rec, fm5)?);
        let (a, b) = match mk.between_metatarsals.as_deref() {
            Some(n) => crate::mocap::fmv_weights(&fm1, &fm5, &crate::mocap::mean_marker(rec, n)?),
            None => (0.5, 0.5),
        };
        let fmv = crate::mocap::fmv(&fm1, &fm5, a, b);
        let cal = calibration::optical(&in_s, &in_lab, &heel, &fmv).map_err(|e| e.to_string())?;
        let pos =
            calibration::optical_sensor_position_in_foot(&in_s, &in_lab, &heel, &fmv).ok().map(|r| [r.x, r.y, r.z]);
        Ok((cal, pos))
    };
    match fit() {
        Ok((cal, pos)) => (Ok(cal), pos),
        Err(e) => (Err(e), None),
    }
}

/// The sensor-to-foot rotation for `mode`, from a session's calibration data; `walking` resolves the
/// dynamic calibration's forward sign.
pub fn calibrate(
    mode: CalibrationMode,
    data: &CalibrationData,
    walking: &InertialSignals,
    side: Side,
    params: &Params,
) -> Result<SensorToFoot> {
    match mode {
        CalibrationMode::None => Ok(SensorToFoot::identity()),
        CalibrationMode::Fixture => {
            let acc = data
                .static_acc_s_mps2
                .as_ref()
                .ok_or_else(|| Error::Other("fixture calibration needs calibration.static_imu".into()))?;
            calibration::fixture(acc, data.fixture_yaw_offset_deg)
        }
        CalibrationMode::Dynamic => {
            let acc = data
                .static_acc_s_mps2
                .as_ref()
                .ok_or_else(|| Error::Other("dynamic calibration needs calibration.static_imu".into()))?;
            let gyr = data
                .flexion_gyr_s_radps
                .as_ref()
                .ok_or_else(|| Error::Other("dynamic calibration needs calibration.dynamic_imu".into()))?;
            let c = calibration::dynamic(acc, gyr)?;
            estimate::resolve_forward(walking, &c, side, params)
        }
        CalibrationMode::Optical => match &data.optical {
            Some(Ok(c)) => Ok(c.clone()),
            Some(Err(e)) => Err(Error::Other(format!("optical calibration: {e}"))),
            None => Err(Error::Other("optical calibration needs calibration.static_mocap".into())),
        },
        CalibrationMode::Walking => {
            walking_calibration(data.static_acc_s_mps2.as_deref(), walking, side, params).map(|(c, _)| c)
        }
    }
}

/// The parameters for estimating a trial of a session: `params`, with the sensor position in the foot
/// filled in when `trajectory.lever_arm_correction` or `pdp.lever_arm_correction` is on and the parameters give no position of their
/// own: the manifest's `[calibration] sensor_position_in_foot_m`, else the one the static mocap trial
/// measured (cluster fit against HEE/FMV, [`calibration::optical_sensor_position_in_foot`]).
pub fn session_params<'a>(data: &CalibrationData, params: &'a Params) -> std::borrow::Cow<'a, Params> {
    let t = &params.trajectory;
    match data.sensor_position_in_foot_m.or(data.optical_sensor_position_in_foot_m) {
        Some(r)
            if (t.lever_arm_correction || params.pdp.lever_arm_correction) && t.sensor_position_in_foot_m.is_none() =>
        {
            let mut p = params.clone();
            p.trajectory.sensor_position_in_foot_m = Some(r);
            std::borrow::Cow::Owned(p)
        }
        _ => std::borrow::Cow::Borrowed(params),
    }
}

/// The warning for a lever-arm correction (`trajectory.` or `pdp.lever_arm_correction`) that has no sensor
/// position in the foot (no parameter, manifest value or static mocap trial) and so uses
/// [`crate::params::DEFAULT_SENSOR_POSITION_IN_FOOT_M`].
pub fn default_sensor_position_warning(params: &Params) -> Option<String> {
    let on = params.trajectory.lever_arm_correction || params.pdp.lever_arm_correction;
    (on && params.trajectory.sensor_position_in_foot_m.is_none()).then(|| {
        let d = crate::params::DEFAULT_SENSOR_POSITION_IN_FOOT_M;
        format!(
            "the sensor position in the foot is unknown (no trajectory.sensor_position_in_foot_m, manifest value or \
             static mocap trial): the lever-arm corrections use the default [{}, {}, {}] m (an instep DOT); an \
             error of 3 cm changes the corrected PDP by ≈ 0.4° at 30° toe-out",
            d[0], d[1], d[2]
        )
    })
}

/// What the estimator needs for one trial, before it runs: the signals, the calibration and the
/// parameters, as `analyze` makes them (the streaming estimator, [`crate::stream`], gets the same).
#[derive(Debug, Clone)]
pub struct TrialInputs {
    /// The recording the signals were made from (resampled where that happened).
    pub recording: ImuRecording,
    pub signals: InertialSignals,
    /// The sensor-to-foot calibration (computed from the calibration trials, or from the walk).
    pub sensor_to_foot: SensorToFoot,
    pub side: Side,
    /// The parameters the estimator runs with (with the manifest's sensor position, see [`session_params`]).
    pub params: Params,
    /// What was done to get them (readers, orientation, calibration fallbacks), before the estimate.
    pub warnings: Vec<String>,
}

/// The inputs of one trial of a session with `params.calibration` ([`analyze_trial`] without the estimate).
pub fn trial_inputs(
    session: &Session,
    trial: &TrialSpec,
    data: &CalibrationData,
    params: &Params,
) -> Result<TrialInputs> {
    trial_inputs_read(session, data, params, read_session_imu(session, &trial.imu))
}

/// [`trial_inputs`] with the trial's IMU file already read (`recording`: [`read_session_imu`] of the
/// trial's `imu`, e.g. read while the calibration trials were).
pub fn trial_inputs_read(
    session: &Session,
    data: &CalibrationData,
    params: &Params,
    recording: Result<ImuRecording>,
) -> Result<TrialInputs> {
    let params = &*session_params(data, params);
    let (recording, signals, mut warnings) = recording_signals(recording?, params)?;
    warnings.extend(default_sensor_position_warning(params));
    warnings.extend(data.warnings.iter().cloned());
    let mode = data.supported_mode(params.calibration);
    let cal = if mode == CalibrationMode::Walking {
        warnings.extend(fallback_note(data, params.calibration));
        let (c, note) = walking_calibration(data.static_acc_s_mps2.as_deref(), &signals, session.side, params)?;
        warnings.push(note);
        c
    } else {
        calibrate(mode, data, &signals, session.side, params)?
    };
    Ok(TrialInputs { recording, signals, sensor_to_foot: cal, side: session.side, params: params.clone(), warnings })
}

/// Analyse one trial of a session with `params.calibration` (and the manifest's sensor position, see
/// [`session_params`]).
pub fn analyze_trial(
    session: &Session,
    trial: &TrialSpec,
    data: &CalibrationData,
    params: &Params,
) -> Result<TrialAnalysis> {
    analyze_trial_read(session, trial, data, params, read_session_imu(session, &trial.imu), true)
}

/// [`analyze_trial`] with the trial's IMU file already read (`recording`: [`read_session_imu`] of
/// `trial.imu`; `fpalab analyze` reads it while it reads the calibration trials). `traces`: keep the
/// estimate's per-sample traces (else `estimate.traces` is empty, [`estimate::estimate_strides`]; the
/// strides are the same to the bit).
pub fn analyze_trial_read(
    session: &Session,
    trial: &TrialSpec,
    data: &CalibrationData,
    params: &Params,
    recording: Result<ImuRecording>,
    traces: bool,
) -> Result<TrialAnalysis> {
    let TrialInputs { recording, signals, sensor_to_foot: cal, params, mut warnings, .. } =
        trial_inputs_read(session, data, params, recording)?;
    let params = &params;
    let estimate = if traces {
        estimate::run(&signals, &cal, session.side, params)?
    } else {
        estimate::run_strides(&signals, &cal, session.side, params)?
    };
    warnings.extend(estimate::plausibility::check(&estimate, params));
    Ok(TrialAnalysis {
        participant: session.participant.clone(),
        trial: trial.name.clone(),
        condition: trial.condition,
        side: session.side,
        imu_path: trial.imu.clone(),
        recording,
        signals,
        estimate,
        warnings,
        excluded: Vec::new(),
    })
}

/// Analyse a single IMU file without a manifest. Calibration: `none` as asked; `fixture` is a fixture
/// calibration from the first still second of the file with yaw 0 (the sensor's +x taken as the foot's
/// forward axis), with a warning; `dynamic` (no flexion trial) falls back to `walking`
/// ([`walking_calibration`]) and says so; `optical` is an error. The plausibility warnings
/// ([`estimate::plausibility::check`]) are added to `warnings`.
///
/// A file without an orientation output (raw acc + gyr), or with `params.orientation.source` set to
/// `strapdown` or `vqf`, goes through [`analyze_raw`].
pub fn analyze_file(path: &Path, side: Side, params: &Params) -> Result<TrialAnalysis> {
    analyze_recording(path, io::read_imu(path)?, side, params)
}

/// As [`analyze_file`], on a recording already read (e.g. with an `io::generic` preset).
pub fn analyze_recording(path: &Path, recording: ImuRecording, side: Side, params: &Params) -> Result<TrialAnalysis> {
    use crate::params::OrientationSource;
    let own_orientation = matches!(params.orientation.source, OrientationSource::Strapdown | OrientationSource::Vqf);
    if recording.quat_ls.is_none() || own_orientation {
        return analyze_raw(path, recording, side, params);
    }
    let signals = signal::inertial::from_recording(&recording)?;
    analyze_signals(path, recording, signals, side, params)
}

/// The inputs of a single file's analysis ([`analyze_recording`] without the estimate; the warnings
/// without the default sensor position's, which the analysis adds last).
pub fn recording_inputs(path: &Path, recording: ImuRecording, side: Side, params: &Params) -> Result<TrialInputs> {
    use crate::params::OrientationSource;
    let own_orientation = matches!(params.orientation.source, OrientationSource::Strapdown | OrientationSource::Vqf);
    if recording.quat_ls.is_none() || own_orientation {
        return raw_inputs(path, recording, side, params);
    }
    let signals = signal::inertial::from_recording(&recording)?;
    signals_inputs(path, recording, signals, side, params, 0.0)
}

/// A single-file analysis result (no participant, trial named after the file).
fn single_file_analysis(
    path: &Path,
    recording: ImuRecording,
    signals: InertialSignals,
    estimate: Estimate,
    side: Side,
    mut warnings: Vec<String>,
    params: &Params,
) -> TrialAnalysis {
    warnings.extend(default_sensor_position_warning(params));
    TrialAnalysis {
        participant: String::new(),
        trial: path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        condition: Condition::Natural,
        side,
        imu_path: path.to_path_buf(),
        recording,
        signals,
        estimate,
        warnings,
        excluded: Vec::new(),
    }
}

/// As [`analyze_file`], on signals already read.
pub fn analyze_signals(
    path: &Path,
    recording: ImuRecording,
    signals: InertialSignals,
    side: Side,
    params: &Params,
) -> Result<TrialAnalysis> {
    analyze_signals_with_fixture_yaw(path, recording, signals, side, params, 0.0)
}

/// As [`analyze_signals`], with the fixture's yaw offset (degrees about the foot's vertical) that the
/// fixture calibration of a file without calibration trials uses (the workbench's single-file control;
/// a session's comes from `session.toml`). The warning naming the calibration says which yaw was used.
pub fn analyze_signals_with_fixture_yaw(
    path: &Path,
    recording: ImuRecording,
    signals: InertialSignals,
    side: Side,
    params: &Params,
    fixture_yaw_deg: f64,
) -> Result<TrialAnalysis> {
    let TrialInputs { recording, signals, sensor_to_foot: cal, mut warnings, .. } =
        signals_inputs(path, recording, signals, side, params, fixture_yaw_deg)?;
    let estimate = estimate::run(&signals, &cal, side, params)?;
    warnings.extend(estimate::plausibility::check(&estimate, params));
    Ok(single_file_analysis(path, recording, signals, estimate, side, warnings, params))
}

/// The inputs of [`analyze_signals_with_fixture_yaw`].
fn signals_inputs(
    path: &Path,
    recording: ImuRecording,
    signals: InertialSignals,
    side: Side,
    params: &Params,
    fixture_yaw_deg: f64,
) -> Result<TrialInputs> {
    let mut warnings = io::reader_warnings(&recording.source, &recording.metadata);
    warnings.extend(signal::inertial::derived_inputs(&recording));
    let cal = match params.calibration {
        CalibrationMode::None => SensorToFoot::identity(),
        CalibrationMode::Optical => {
            return Err(Error::Other(format!(
                "{}: optical calibration needs a session manifest with a static mocap trial",
                path.display()
            )))
        }
        CalibrationMode::Dynamic | CalibrationMode::Walking => {
            single_file_walking(params.calibration, &signals, side, params, &mut warnings)?
        }
        CalibrationMode::Fixture => {
            let (cal, [t0, t1]) =
                crate::orientation::still_fixture_calibration(&signals, params, LEVEL_STILL_S, fixture_yaw_deg)
                    .map_err(|e| {
                        Error::Other(format!("{}: {e}; use --calibration none or a session manifest", path.display()))
                    })?;
            warnings.push(format!(
                "no calibration trials: fixture calibration (yaw {}) from the still period {t0:.2}–{t1:.2} s",
                fmt_yaw(fixture_yaw_deg)
            ));
            cal
        }
    };
    Ok(TrialInputs { recording, signals, sensor_to_foot: cal, side, params: params.clone(), warnings })
}

/// A yaw in the calibration warnings: `0` as before, else with one decimal and the unit.
fn fmt_yaw(yaw_deg: f64) -> String {
    if yaw_deg == 0.0 {
        "0".into()
    } else {
        format!("{yaw_deg:.1}°")
    }
}

/// The walking calibration of a single file (no calibration trials), with the warnings that say so:
/// `asked` is the mode the parameters chose (`dynamic` falls back, `walking` was asked for).
fn single_file_walking(
    asked: CalibrationMode,
    signals: &InertialSignals,
    side: Side,
    params: &Params,
    warnings: &mut Vec<String>,
) -> Result<SensorToFoot> {
    if asked != CalibrationMode::Walking {
        warnings.push(format!(
            "calibration: {} needs calibration trials, which a single file lacks; using the walking calibration \
             (from the walk itself; its yaw is confounded with the FPA, so absolute FPAs lean towards 0°: \
             docs/calibration.md)",
            asked.as_str()
        ));
    }
    let (c, note) = walking_calibration(None, signals, side, params)?;
    warnings.push(note);
    Ok(c)
}

/// Analyse a raw IMU recording (acc + gyr, no or untrusted orientation; issue 7). The orientation comes
/// from `params.orientation.source` via [`crate::orientation::signals_from_raw`] (resampling irregular
/// timestamps first); the calibration from `params.calibration` on the walking trial alone:
/// `none` → identity; `fixture` → tilt from the first still second, yaw 0 (sensor x = foot forward);
/// `walking`, and `dynamic` (no flexion trial, falls back with a warning) → [`walking_calibration`];
/// `optical` → error (needs a manifest).
/// The returned `recording` is the one the signals were made from (resampled where that happened);
/// `warnings` say which orientation source and calibration were used.
pub fn analyze_raw(path: &Path, recording: ImuRecording, side: Side, params: &Params) -> Result<TrialAnalysis> {
    let TrialInputs { recording, signals, sensor_to_foot: cal, mut warnings, .. } =
        raw_inputs(path, recording, side, params)?;
    let estimate = estimate::run(&signals, &cal, side, params)?;
    warnings.extend(estimate::plausibility::check(&estimate, params));
    Ok(single_file_analysis(path, recording, signals, estimate, side, warnings, params))
}

/// The inputs of [`analyze_raw`].
fn raw_inputs(path: &Path, recording: ImuRecording, side: Side, params: &Params) -> Result<TrialInputs> {
    let raw = crate::orientation::signals_from_raw(&recording, params)?;
    let mut warnings = io::reader_warnings(&recording.source, &recording.metadata);
    warnings.extend(raw.notes.iter().cloned());
    let cal = match params.calibration {
        CalibrationMode::None => SensorToFoot::identity(),
        CalibrationMode::Fixture => {
            warnings.push("calibration: fixture from the first still second, yaw 0".into());
            crate::orientation::still_fixture_calibration(&raw.signals, params, LEVEL_STILL_S, 0.0)?.0
        }
        CalibrationMode::Dynamic | CalibrationMode::Walking => {
            single_file_walking(params.calibration, &raw.signals, side, params, &mut warnings)?
        }
        CalibrationMode::Optical => {
            return Err(Error::Other(format!(
                "{}: optical calibration needs a session manifest with a static mocap trial",
                path.display()
            )))
        }
    };
    Ok(TrialInputs {
        recording: raw.recording,
        signals: raw.signals,
        sensor_to_foot: cal,
        side,
        params: params.clone(),
        warnings,
    })
}

/// Analyse a raw IMU CSV in one call (issue 7): the layout from the preset named `preset`
/// (`gaitmap-left`, `gaitmap-right`, `xio`; see [`crate::io::generic::Preset`]) or, when `None`, recognised
/// from the file's header ([`crate::io::generic::detect_preset`], `side` picking gaitmap's sensor), then
/// [`analyze_raw`]. This is what `fpalab analyze FILE --preset NAME --side SIDE` needs.
pub fn analyze_raw_file(path: &Path, preset: Option<&str>, side: Side, params: &Params) -> Result<TrialAnalysis> {
    let preset = match preset {
        Some(name) => crate::io::generic::Preset::from_name(name)?,
        None => crate::io::generic::detect_preset(path, Some(side)).ok_or_else(|| {
            Error::file(
                path,
                "not a known raw IMU layout; give --preset (gaitmap-left | gaitmap-right | xio) or a column mapping",
            )
        })?,
    };
    if let Some(ps) = preset.side() {
        if ps != side {
            return Err(Error::Other(format!(
                "preset `{}` holds the {} foot's sensor but --side is {}",
                preset.name(),
                ps.as_str(),
                side.as_str()
            )));
        }
    }
    let rec = crate::io::generic::read_with_preset(path, preset)?;
    analyze_raw(path, rec, side, params)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn supported_mode_falls_back_to_walking() {
        use CalibrationMode as M;
        let still = Some(vec![Vector3::new(0.0, 0.0, 9.81); 10]);
        let none = CalibrationData::default();
        assert_eq!(none.supported_mode(M::Dynamic), M::Walking);
        assert!(fallback_note(&none, M::Dynamic).unwrap().contains("a static and a flexion trial"));
        let fixture_only = CalibrationData { static_acc_s_mps2: still.clone(), ..Default::default() };
        assert_eq!(fixture_only.supported_mode(M::Dynamic), M::Walking);
        assert!(fallback_note(&fixture_only, M::Dynamic).unwrap().contains("calibration.dynamic_imu"));
        assert_eq!(fixture_only.supported_mode(M::Optical), M::Walking);
        assert_eq!(fixture_only.supported_mode(M::Fixture), M::Fixture);
        assert!(fallback_note(&fixture_only, M::Fixture).is_none());
        let failed_fit = CalibrationData { optical: Some(Err("no cluster".into())), ..Default::default() };
        assert!(!failed_fit.supports(M::Optical));
        assert!(fallback_note(&failed_fit, M::Optical).unwrap().contains("no cluster"));
        let full = CalibrationData {
            static_acc_s_mps2: still,
            flexion_gyr_s_radps: Some(vec![Vector3::zeros(); 10]),
            ..Default::default()
        };
        for m in [M::Dynamic, M::Fixture, M::None, M::Walking] {
            assert_eq!(full.supported_mode(m), m);
        }
    }
}
