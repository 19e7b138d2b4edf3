//! Orientation estimation for recordings without a (trusted) vendor orientation (issue 7).
//!
//! [`signals_from_raw`] turns an [`ImuRecording`] with raw accelerometer + gyroscope data (or DOT `dv`/`dq`)
//! into the estimator's [`InertialSignals`], with `q_LS` from the source chosen in
//! `params.orientation.source`:
//! - `vendor`: the file's quaternion (as [`crate::signal::inertial::from_recording`]);
//! - `strapdown`: [`strapdown`], gyroscope integration from each mid-stance with a tilt reset from gravity
//!   at every stance (Wouda 2021, Tan 2021), no magnetometer;
//! - `vqf`: 6D VQF ([`vqf::Vqf`]) with rest detection and gyroscope-bias estimation at rest (motion bias
//!   estimation off), no magnetometer;
//! - `auto`: `vendor` if the file has a quaternion, else `strapdown`.
//!
//! L is a local level frame with z up; without a magnetometer its heading is arbitrary (the estimator's
//! heading reset at every stride start removes it) but continuous, so strides can be chained.
//!
//! Irregular timestamps (x-io) are resampled first ([`crate::signal::resample`]): to
//! `params.orientation.resample_hz` when that is > 0, else to the recording's mean rate when the sample
//! interval jitters by more than 1 % or repeats.

pub mod bias;
pub mod strapdown;
pub mod vqf;

use crate::calibration::{self, SensorToFoot};
use crate::error::{Error, Result};
use crate::model::ImuRecording;
use crate::params::{GyroBias, OrientationSource, Params};
use crate::signal::inertial::{self, InertialSignals};
use crate::signal::resample;
use nalgebra::Vector3;

impl std::str::FromStr for OrientationSource {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "auto" => Ok(OrientationSource::Auto),
            "vendor" | "file" => Ok(OrientationSource::Vendor),
            "strapdown" => Ok(OrientationSource::Strapdown),
            "vqf" => Ok(OrientationSource::Vqf),
            o => Err(format!("orientation must be auto | vendor | strapdown | vqf, got `{o}`")),
        }
    }
}

impl OrientationSource {
    pub fn as_str(self) -> &'static str {
        match self {
            OrientationSource::Auto => "auto",
            OrientationSource::Vendor => "vendor",
            OrientationSource::Strapdown => "strapdown",
            OrientationSource::Vqf => "vqf",
        }
    }
}

/// Estimator inputs from a raw recording, with what was done to get them.
#[derive(Debug, Clone)]
pub struct RawSignals {
    /// The estimator's inputs (`q_LS` from `source`).
    pub signals: InertialSignals,
    /// The recording the signals were made from (the resampled one where resampling happened).
    pub recording: ImuRecording,
    /// The orientation source actually used (never `Auto`).
    pub source: OrientationSource,
    /// Input rate before resampling, Hz, if the recording was resampled.
    pub resampled_from_hz: Option<f64>,
    /// Gyroscope bias removed before the orientation ([`rest_gyro_bias`], else [`still_gyro_bias`]), rad/s, S.
    /// With `orientation.gyro_bias = "causal"`: the causal estimate at the last sample (each sample had the
    /// one known then removed, [`bias::remove_causal`]), `None` when it never settled.
    pub gyr_bias_radps: Option<Vector3<f64>>,
    /// `orientation.gyro_bias = "causal"`: when the bias was first known (`None`: never, or whole-file).
    pub gyr_bias_settled: Option<bias::BiasSettled>,
    /// Strapdown only: tilt correction at each stance after the first, degrees.
    pub tilt_corrections_deg: Vec<f64>,
    /// What was done, in words (for the step inspector and warnings).
    pub notes: Vec<String>,
}

/// Acc (m/s²) and gyr (rad/s) in S from a recording: the `Acc`/`Gyr` columns, else `dv`/`dq`.
pub type AccGyr = (Vec<Vector3<f64>>, Vec<Vector3<f64>>);

/// Specific force (m/s², S) and angular rate (rad/s, S) of a recording: its `Acc`/`Gyr` columns, else
/// DOT `dv`/`dq` over the sample interval (what [`signals_from_raw`] orients).
pub fn raw_acc_gyr(rec: &ImuRecording) -> Result<AccGyr> {
    let n = rec.len();
    match (&rec.acc_s_mps2, &rec.gyr_s_radps, &rec.dv_mps, &rec.dq) {
        (Some(a), Some(g), _, _) if a.len() == n && g.len() == n => Ok((a.clone(), g.clone())),
        (_, _, Some(dv), Some(dq)) if dv.len() == n && dq.len() == n && rec.sample_rate_hz > 0.0 => {
            let dt = 1.0 / rec.sample_rate_hz;
            Ok((dv.iter().map(|v| v / dt).collect(), dq.iter().map(|q| inertial::gyr_from_dq(q, dt)).collect()))
        }
        _ => Err(Error::CannotEstimate(format!(
            "{}: orientation estimation needs Acc + Gyr (or dv + dq) columns; the file has {}{}",
            rec.source.path.display(),
            inertial::describe_content(rec),
            if rec.quat_ls.is_some() && rec.free_acc_l_mps2.is_some() {
                " (the sensor-fusion output only, as the DOT Extended (Quaternion) mode records: fpalab cannot \
                 compute its own orientation from it; use the file's orientation, --orientation vendor or auto)"
            } else {
                ""
            }
        ))),
    }
}

/// Estimator inputs from a recording, estimating `q_LS` when asked or needed (module docs).
pub fn signals_from_raw(rec: &ImuRecording, params: &Params) -> Result<RawSignals> {
    params.validate()?;
    let path = rec.source.path.display().to_string();
    let src = match params.orientation.source {
        OrientationSource::Auto if rec.quat_ls.is_some() => OrientationSource::Vendor,
        OrientationSource::Auto => OrientationSource::Strapdown,
        s => s,
    };
    let mut notes = Vec::new();
    if src == OrientationSource::Vendor {
        if rec.quat_ls.is_none() {
            return Err(Error::CannotEstimate(format!(
                "{path}: orientation source `vendor` but the file has no quaternion; use strapdown or vqf"
            )));
        }
        if params.orientation.resample_hz > 0.0 {
            notes.push("resample_hz ignored: the vendor orientation is used on the file's own grid".into());
        }
        let signals = inertial::from_recording(rec)?;
        notes.push("orientation: the file's quaternion (vendor)".into());
        return Ok(RawSignals {
            signals,
            recording: rec.clone(),
            source: src,
            resampled_from_hz: None,
            gyr_bias_radps: None,
            gyr_bias_settled: None,
            tilt_corrections_deg: Vec::new(),
            notes,
        });
    }
    if rec.len() < 2 {
        return Err(Error::CannotEstimate(format!("{path}: the recording has {} sample(s)", rec.len())));
    }
    // Work on acc/gyr columns (derive them from dv/dq if needed), then resample if asked or irregular.
    let (acc, gyr) = raw_acc_gyr(rec)?;
    // dv/dq increments (no Acc/Gyr columns) stay increments only on the file's own grid
    let mut from_increments = rec.acc_s_mps2.is_none() || rec.gyr_s_radps.is_none();
    let mut work = rec.clone();
    work.acc_s_mps2 = Some(acc);
    work.gyr_s_radps = Some(gyr);
    work.quat_ls = None;
    let target = if params.orientation.resample_hz > 0.0 {
        Some(params.orientation.resample_hz)
    } else if resample::is_irregular(&rec.time_s) {
        let r = (rec.len() - 1) as f64 / rec.duration_s().max(1e-9);
        notes.push(format!(
            "irregular timestamps: resampled onto a regular grid at their mean rate {r:.2} Hz (interval means)"
        ));
        Some(r)
    } else {
        None
    };
    let mut resampled_from_hz = None;
    if let Some(r) = target {
        work = resample::resample_recording(&work, r)?;
        resampled_from_hz = Some(rec.sample_rate_hz);
        from_increments = false;
        // The irregular case said so above; an explicit rate says from what to what.
        if params.orientation.resample_hz > 0.0 {
            notes.push(format!("resampled {:.2} Hz to {r:.2} Hz (interval means)", rec.sample_rate_hz));
        }
    }
    let rate = work.sample_rate_hz;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(Error::CannotEstimate(format!("{path}: no valid sample rate")));
    }
    let acc = work.acc_s_mps2.clone().unwrap_or_default();
    let mut gyr = work.gyr_s_radps.clone().unwrap_or_default();
    let n = work.len();
    let valid = if work.valid.len() == n { work.valid.clone() } else { vec![true; n] };
    let (gyr_bias_radps, gyr_bias_settled) = match params.orientation.gyro_bias {
        GyroBias::WholeFile => {
            // Bias from real standing (VQF's rest detection); a recording without ≥ 1.5 s of rest falls back
            // to the longest still period of the stance detector (gaitmap: 0.85 s of standing).
            let rest_bias = rest_gyro_bias(&acc, &gyr, rate, bias::MIN_REST_S);
            let bias_from = if rest_bias.is_some() { "VQF rest detection" } else { "the longest still period" };
            let b = rest_bias.or_else(|| still_gyro_bias(&acc, &gyr, &valid, rate, params));
            if let Some(b) = b {
                for g in &mut gyr {
                    *g -= b;
                }
                let bd = b.map(f64::to_degrees);
                notes.push(format!(
                    "gyroscope bias ({:.3}, {:.3}, {:.3}) °/s from {bias_from} removed",
                    bd.x, bd.y, bd.z
                ));
            }
            (b, None)
        }
        GyroBias::Causal => {
            let est = bias::remove_causal(&work.time_s, &acc, &mut gyr, &valid, rate, params);
            notes.push(causal_bias_note(&est));
            (est.settled().map(|_| est.bias_radps()), est.settled().copied())
        }
    };
    let mut tilt_corrections_deg = Vec::new();
    let quat = match src {
        OrientationSource::Vqf => {
            // Rest detection and rest bias estimation on; motion bias estimation off (on the gaitmap
            // example it makes the PDP figures worse by up to 0.3°; see docs/realdata.md).
            let p = vqf_params(params);
            let out = vqf::run_full(&acc, &gyr, rate, p);
            let rest = out.iter().filter(|s| s.rest).count();
            let b = out.last().map(|s| s.bias_radps.map(f64::to_degrees)).unwrap_or_default();
            notes.push(format!(
                "orientation: 6D VQF with rest detection and rest gyroscope-bias estimation, τ_acc = {} s; at rest {:.1} s; remaining bias ({:.3}, {:.3}, {:.3}) °/s",
                p.tau_acc_s,
                rest as f64 / rate,
                b.x,
                b.y,
                b.z
            ));
            out.into_iter().map(|s| s.quat_ls).collect()
        }
        _ => {
            let det = crate::stance::detect(&acc, &gyr, &valid, rate, params);
            if det.stances.is_empty() {
                notes.push("strapdown: no mid-stance found, pure gyroscope integration (tilt will drift)".into());
            }
            let sd = strapdown::integrate(&acc, &gyr, rate, &det.stances);
            notes.push(format!(
                "orientation: strapdown with tilt reset at {} mid-stances (median correction {:.2}°)",
                det.stances.len(),
                median(&sd.tilt_corrections_deg).unwrap_or(0.0)
            ));
            tilt_corrections_deg = sd.tilt_corrections_deg;
            sd.quat_ls
        }
    };
    work.quat_ls = Some(quat.clone());
    work.gyr_s_radps = Some(gyr.clone());
    work.metadata.insert("orientation_source".into(), src.as_str().into());
    let signals = InertialSignals {
        time_s: work.time_s.clone(),
        rate_hz: rate,
        acc_s_mps2: acc,
        gyr_s_radps: gyr,
        quat_ls: quat,
        valid,
        gaps: work.gaps.clone(),
        acc_from_increments: from_increments,
    };
    Ok(RawSignals {
        signals,
        recording: work,
        source: src,
        resampled_from_hz,
        tilt_corrections_deg,
        gyr_bias_radps,
        gyr_bias_settled,
        notes,
    })
}

/// What a causal bias estimate did, in words (the batch's note and the stream's header say the same).
pub fn causal_bias_note(est: &bias::CausalGyroBias) -> String {
    match est.settled() {
        Some(s) => {
            let (b0, b1) = (s.bias_radps.map(f64::to_degrees), est.bias_radps().map(f64::to_degrees));
            format!(
                "gyroscope bias causal: none removed before {:.2} s (strides starting before it have none), then \
                 the estimate so far: first ({:.3}, {:.3}, {:.3}) °/s from {}, last ({:.3}, {:.3}, {:.3}) °/s from {}",
                s.time_s,
                b0.x,
                b0.y,
                b0.z,
                s.from.as_str(),
                b1.x,
                b1.y,
                b1.z,
                est.from().unwrap_or(s.from).as_str(),
            )
        }
        None => "gyroscope bias causal: never known (no rest of ≥ 2.5 s, no still period of ≥ 1 s): \
                 none removed, the orientation drifts with the whole bias"
            .into(),
    }
}

/// The 6D VQF settings of `orientation.source = "vqf"`: `orientation.vqf_tau_acc_s`, rest detection and
/// rest bias estimation on, motion bias estimation off (shared by [`signals_from_raw`] and the stream's
/// `stream::raw::RawStream`).
pub fn vqf_params(params: &Params) -> vqf::VqfParams {
    vqf::VqfParams { tau_acc_s: params.orientation.vqf_tau_acc_s, motion_bias_est: false, ..Default::default() }
}

/// Gyroscope bias, rad/s (S): the mean angular rate over the longest detected still period, if it lasts
/// ≥ 1 s and its mean rate is below 3 °/s (a standing period, not a slow foot roll).
pub fn still_gyro_bias(
    acc: &[Vector3<f64>],
    gyr: &[Vector3<f64>],
    valid: &[bool],
    rate_hz: f64,
    params: &Params,
) -> Option<Vector3<f64>> {
    let det = crate::stance::detect(acc, gyr, valid, rate_hz, params);
    let s = det.stances.iter().max_by_key(|s| s.len())?;
    if (s.len() as f64) < rate_hz {
        return None;
    }
    let m: Vector3<f64> = gyr[s.start..=s.end].iter().sum::<Vector3<f64>>() / s.len() as f64;
    (m.norm().to_degrees() < 3.0).then_some(m)
}

/// Gyroscope bias, rad/s (S), from the periods where VQF's rest detection ([`vqf::Vqf`], rest branch only,
/// reference thresholds: every sample within 2 °/s and 0.5 m/s² of its 0.5 s low-pass, the low-passed rate
/// within ±2 °/s, for ≥ 1.5 s) says the sensor is at rest: the mean angular rate over all samples flagged
/// at rest. `None` when less than `min_rest_s` seconds are at rest. Stricter than [`still_gyro_bias`]: a
/// foot-flat phase of walking is never 1.5 s long and steady, so only real standing counts.
pub fn rest_gyro_bias(
    acc: &[Vector3<f64>],
    gyr: &[Vector3<f64>],
    rate_hz: f64,
    min_rest_s: f64,
) -> Option<Vector3<f64>> {
    let p = vqf::VqfParams { motion_bias_est: false, ..Default::default() };
    let out = vqf::run_full(acc, gyr, rate_hz, p);
    let (mut sum, mut n) = (Vector3::zeros(), 0usize);
    for (s, g) in out.iter().zip(gyr) {
        if s.rest {
            sum += g;
            n += 1;
        }
    }
    (n > 0 && n as f64 >= min_rest_s * rate_hz).then(|| sum / n as f64)
}

fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    Some(s[s.len() / 2])
}

/// Seconds of uninterrupted mid-stance that level the sensor (tilt from gravity) when a recording comes
/// without a static trial. Fixed rather than a parameter: it asks for real standing, not a walking
/// mid-stance (those last 0.3–0.4 s and the foot still rolls), and averages ≥ 60 samples at 60 Hz, so
/// the accelerometer noise adds well under 0.1° of tilt; a longer period only fails on more files.
pub const LEVEL_STILL_S: f64 = 1.0;

/// The first detected mid-stance of at least `still_s` seconds, as sample indices `start..=end`.
pub fn first_still(signals: &InertialSignals, params: &Params, still_s: f64) -> Option<(usize, usize)> {
    let det = crate::stance::detect(&signals.acc_s_mps2, &signals.gyr_s_radps, &signals.valid, signals.rate_hz, params);
    let need = (signals.rate_hz * still_s).round() as usize;
    det.stances.iter().find(|s| s.len() >= need).map(|s| (s.start, s.end))
}

/// Sensor-to-foot calibration from a walking trial alone (no calibration trials), `R_FS`:
/// z from the first still period of ≥ `still_s` seconds (gravity), the medio-lateral axis y from the
/// first principal component of the gyroscope over the swing samples (foot flexion dominates walking
/// rotation), x = y × z. This is the dynamic calibration of the thesis with the walking swing phases as
/// the flexion trial. The PCA axis has no sign: pass the result through
/// [`crate::estimate::resolve_forward`] so that strides go forward.
pub fn walking_pca_calibration(signals: &InertialSignals, params: &Params, still_s: f64) -> Result<SensorToFoot> {
    let det = crate::stance::detect(&signals.acc_s_mps2, &signals.gyr_s_radps, &signals.valid, signals.rate_hz, params);
    let (start, end) = first_still(signals, params, still_s).ok_or_else(|| {
        Error::CannotEstimate(format!("walking calibration: no still period of ≥ {still_s} s to find gravity"))
    })?;
    let still = &signals.acc_s_mps2[start..=end];
    let swing: Vec<Vector3<f64>> = (0..signals.len())
        .filter(|&i| !det.in_stance(i) && det.gyr_norm_dps[i] > params.stance.gyr_norm_max_dps)
        .map(|i| signals.gyr_s_radps[i])
        .collect();
    calibration::dynamic(still, &swing)
}

/// Fixture-style calibration from a walking trial: tilt from the first still period of ≥ `still_s` s,
/// yaw = `yaw_deg` (the sensor's x axis taken as the foot's forward axis when 0). Returns the
/// calibration and the still period used, `[start, end]` in s (the recording's time).
pub fn still_fixture_calibration(
    signals: &InertialSignals,
    params: &Params,
    still_s: f64,
    yaw_deg: f64,
) -> Result<(SensorToFoot, [f64; 2])> {
    let (start, end) = first_still(signals, params, still_s).ok_or_else(|| {
        Error::CannotEstimate(format!("fixture calibration: no still period of ≥ {still_s} s to level the sensor"))
    })?;
    let cal = calibration::fixture(&signals.acc_s_mps2[start..=end], yaw_deg)?;
    Ok((cal, [signals.time_s[start], signals.time_s[end]]))
}

/// Chain the strides of an estimate in L: stride `k`'s end point (F, m) is rotated back by its heading
/// ψ₀ (`p_L = Rz(ψ₀)·p_F`) and added to the sum of the previous ones. Returns the foot position at every
/// stride end, m, in L (horizontal components meaningful; z accumulates the vertical drift).
pub fn chain_strides(est: &crate::estimate::Estimate) -> Vec<Vector3<f64>> {
    let mut p = Vector3::zeros();
    est.strides
        .iter()
        .map(|s| {
            let r = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), s.heading_l_deg.to_radians());
            p += r * s.end_pos_f_m;
            p
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_sources() {
        assert_eq!("VQF".parse::<OrientationSource>().unwrap(), OrientationSource::Vqf);
        assert!("madgwick".parse::<OrientationSource>().unwrap_err().contains("strapdown"));
        for s in
            [OrientationSource::Auto, OrientationSource::Vendor, OrientationSource::Strapdown, OrientationSource::Vqf]
        {
            assert_eq!(s.as_str().parse::<OrientationSource>().unwrap(), s);
        }
    }

    #[test]
    fn vendor_without_quaternion_is_an_error() {
        let rec = ImuRecording {
            sample_rate_hz: 100.0,
            time_s: vec![0.0, 0.01, 0.02],
            acc_s_mps2: Some(vec![Vector3::z() * 9.81; 3]),
            gyr_s_radps: Some(vec![Vector3::zeros(); 3]),
            valid: vec![true; 3],
            ..Default::default()
        };
        let mut p = Params::default();
        p.orientation.source = OrientationSource::Vendor;
        assert!(signals_from_raw(&rec, &p).unwrap_err().to_string().contains("no quaternion"));
        p.orientation.source = OrientationSource::Auto;
        let r = signals_from_raw(&rec, &p).unwrap();
        assert_eq!(r.source, OrientationSource::Strapdown);
        let up = r.signals.quat_ls[1] * r.signals.acc_s_mps2[1];
        assert!((up.normalize() - Vector3::z()).norm() < 1e-9);
    }
}
