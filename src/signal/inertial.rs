//! Inertial signals in the sensor frame S, derived from what the file holds (thesis eq. 6.3–6.4).

use crate::error::{Error, Result};
use crate::model::{Gap, ImuRecording};
use nalgebra::{UnitQuaternion, Vector3};

/// Per-sample inputs of the estimator, all the same length.
#[derive(Debug, Clone, Default)]
pub struct InertialSignals {
    /// s since the first sample.
    pub time_s: Vec<f64>,
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Specific force, sensor frame S, m/s².
    pub acc_s_mps2: Vec<Vector3<f64>>,
    /// Angular rate, sensor frame S, rad/s.
    pub gyr_s_radps: Vec<Vector3<f64>>,
    /// Orientation of S in the local frame L (`q_LS`).
    pub quat_ls: Vec<UnitQuaternion<f64>>,
    /// Device validity flag per sample.
    pub valid: Vec<bool>,
    pub gaps: Vec<Gap>,
    /// `acc_s_mps2[k]` is a strapdown increment `dv_k/Δt` over `(t_{k−1}, t_k]`, expressed in the sensor
    /// frame at `t_{k−1}` (DOT `dv`), rather than an instantaneous specific force. The trajectory method
    /// then integrates `v_k = v_{k−1} + R_LS(t_{k−1})·dv_k − g·Δt`, exact for such increments.
    pub acc_from_increments: bool,
}

impl InertialSignals {
    pub fn len(&self) -> usize {
        self.time_s.len()
    }
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
}

/// Per-sample access to the estimator's inputs by sample index (the index in the recording, counting
/// received samples only). The batch estimator reads a whole [`InertialSignals`]; the streaming estimator
/// ([`crate::stream`]) a window of the most recent samples: the per-stride code is written once against
/// this trait, so both compute the same numbers.
pub trait SampleSource {
    /// Sample rate, Hz.
    fn rate_hz(&self) -> f64;
    /// `acc_s` holds strapdown increments `dv/Δt` (see [`InertialSignals::acc_from_increments`]).
    fn acc_from_increments(&self) -> bool;
    /// Samples known: the recording's length (batch) or the samples received so far (stream).
    fn len_known(&self) -> usize;
    /// Time of sample `i`, s since the first sample.
    fn time_s(&self, i: usize) -> f64;
    /// Specific force of sample `i`, sensor frame S, m/s².
    fn acc_s(&self, i: usize) -> Vector3<f64>;
    /// Angular rate of sample `i`, sensor frame S, rad/s.
    fn gyr_s(&self, i: usize) -> Vector3<f64>;
    /// Orientation `q_LS` of sample `i`.
    fn quat_ls(&self, i: usize) -> UnitQuaternion<f64>;
    /// Device validity flag of sample `i`.
    fn valid(&self, i: usize) -> bool;
}

impl SampleSource for InertialSignals {
    fn rate_hz(&self) -> f64 {
        self.rate_hz
    }
    fn acc_from_increments(&self) -> bool {
        self.acc_from_increments
    }
    fn len_known(&self) -> usize {
        self.gyr_s_radps.len()
    }
    fn time_s(&self, i: usize) -> f64 {
        self.time_s[i]
    }
    fn acc_s(&self, i: usize) -> Vector3<f64> {
        self.acc_s_mps2[i]
    }
    fn gyr_s(&self, i: usize) -> Vector3<f64> {
        self.gyr_s_radps[i]
    }
    fn quat_ls(&self, i: usize) -> UnitQuaternion<f64> {
        self.quat_ls[i]
    }
    fn valid(&self, i: usize) -> bool {
        self.valid[i]
    }
}

/// Angular rate from a DOT orientation increment over `dt_s`: ω = 2·vec(dq)/dt (eq. 6.4), rad/s.
pub fn gyr_from_dq(dq: &UnitQuaternion<f64>, dt_s: f64) -> Vector3<f64> {
    // Sign-canonicalise so w ≥ 0 (q and −q are the same rotation).
    let q = dq.quaternion();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    q.imag() * (2.0 * s / dt_s)
}

/// Gravity added back to a free acceleration (`FreeAcc`, L, gravity removed) to recover the specific force,
/// m/s². Equal to the default `trajectory.gravity_mps2`, so that the trajectory method, which removes that
/// gravity again, integrates exactly the device's free acceleration (whatever local gravity the device
/// subtracted); the stance detector's |a| − g condition sees the device's own free-acceleration norm.
pub const FREE_ACC_GRAVITY_MPS2: f64 = 9.81;

/// Whether [`from_recording`] derives the angular rate and/or the specific force from the orientation and
/// the free acceleration (a recording with `q_LS` and `FreeAcc` but no `dv`/`dq` and no `Acc`/`Gyr`, as the
/// DOT *Extended (Quaternion)* mode writes), and what it derives, in words; `None` when nothing is derived.
pub fn derived_inputs(rec: &ImuRecording) -> Option<String> {
    if rec.dv_mps.is_some() && rec.dq.is_some() || rec.quat_ls.is_none() {
        return None;
    }
    let acc = rec.acc_s_mps2.is_none() && rec.free_acc_l_mps2.is_some();
    let gyr = rec.gyr_s_radps.is_none();
    if rec.acc_s_mps2.is_none() && !acc {
        return None;
    }
    let mut v = Vec::new();
    if gyr {
        v.push(
            "angular rate from the change of the file's orientation between samples (ω = 2·vec(q_{k−1}⁻¹ q_k)/Δt, S)",
        );
    }
    if acc {
        v.push("specific force from the free acceleration (a_S = q_LS⁻¹ (FreeAcc + 9.81 m/s² ẑ))");
    }
    (!v.is_empty()).then(|| {
        format!(
            "no raw accelerometer/gyroscope in the file (no dv/dq): {} — the vendor's sensor fusion is trusted as is \
             (no own orientation, no gyroscope-bias estimate)",
            v.join("; ")
        )
    })
}

/// Angular rate in S from consecutive orientations `q_LS`: `ω_k = 2·vec(q_{k−1}⁻¹ q_k)/(t_k − t_{k−1})`
/// (sign-canonicalised, the DOT `dq` convention: the rate over `(t_{k−1}, t_k]`), rad/s; `ω_0 = ω_1`.
pub fn gyr_from_orientation(quat_ls: &[UnitQuaternion<f64>], time_s: &[f64]) -> Vec<Vector3<f64>> {
    let n = quat_ls.len().min(time_s.len());
    let mut out = Vec::with_capacity(n);
    for k in 1..n {
        let dt = time_s[k] - time_s[k - 1];
        let dq = quat_ls[k - 1].inverse() * quat_ls[k];
        out.push(if dt > 0.0 { gyr_from_dq(&dq, dt) } else { Vector3::zeros() });
    }
    if let Some(&first) = out.first() {
        out.insert(0, first);
    } else if n == 1 {
        out.push(Vector3::zeros());
    }
    out
}

/// Derive the estimator inputs from a recording: `Acc`/`Gyr` columns where present, else `dv`/`dq`
/// (a = dv/dt, ω = 2·vec(dq)/dt with dt = 1/rate). Needs an orientation (`Quat_*`). A recording with the
/// orientation and the free acceleration only (DOT *Extended (Quaternion)*, no dq/dv) gets its inputs
/// derived from them ([`derived_inputs`] says what; [`gyr_from_orientation`], [`FREE_ACC_GRAVITY_MPS2`]);
/// a sample next to an invalid orientation is then invalid too.
pub fn from_recording(rec: &ImuRecording) -> Result<InertialSignals> {
    let n = rec.len();
    if n < 2 {
        return Err(Error::CannotEstimate(format!("{}: the recording has {n} sample(s)", rec.source.path.display())));
    }
    let rate = rec.sample_rate_hz;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(Error::CannotEstimate(format!("{}: no valid sample rate", rec.source.path.display())));
    }
    let dt = 1.0 / rate;
    // Fresh memory for every vector (page faults) is most of the cost: on a long recording, on a rayon
    // pool's thread (`analyze`, `validate`; not the workbench's UI), the specific force and angular rate
    // are made on one thread while the orientation, times and validity are copied on another. Errors
    // come in the same order as one after the other.
    let copies = || (rec.quat_ls.clone(), rec.time_s.clone(), valid_of(rec, n));
    let (acc_gyr, (quat, time_s, valid)) = if n >= PARALLEL_MIN_SAMPLES && rayon::current_thread_index().is_some() {
        rayon::join(|| acc_gyr_of(rec, dt), copies)
    } else {
        (acc_gyr_of(rec, dt), copies())
    };
    let (acc, gyr, increments) = acc_gyr?;
    let quat = match quat {
        Some(q) => q,
        None => {
            return Err(Error::CannotEstimate(format!(
                "{}: no orientation (Quat_*) in the file; use an orientation source (--orientation strapdown|vqf)",
                rec.source.path.display()
            )))
        }
    };
    Ok(InertialSignals {
        time_s,
        rate_hz: rate,
        acc_s_mps2: acc,
        gyr_s_radps: gyr,
        quat_ls: quat,
        valid,
        gaps: rec.gaps.clone(),
        acc_from_increments: increments,
    })
}

/// From this many samples on, [`from_recording`] makes its vectors on two threads (on a rayon pool's thread).
const PARALLEL_MIN_SAMPLES: usize = 1 << 14;

/// The specific force (m/s², S), the angular rate (rad/s, S) and whether the force comes from increments.
type AccGyrIncrements = (Vec<Vector3<f64>>, Vec<Vector3<f64>>, bool);

/// The specific force and angular rate of [`from_recording`] (`dt`: the sample interval, s).
fn acc_gyr_of(rec: &ImuRecording, dt: f64) -> Result<AccGyrIncrements> {
    Ok(match (&rec.acc_s_mps2, &rec.gyr_s_radps, &rec.dv_mps, &rec.dq) {
        (_, _, Some(dv), Some(dq)) => {
            (dv.iter().map(|v| v / dt).collect(), dq.iter().map(|q| gyr_from_dq(q, dt)).collect(), true)
        }
        (Some(a), Some(g), _, _) => (a.clone(), g.clone(), false),
        (a, g, _, _) if derived_inputs(rec).is_some() => {
            let q = rec.quat_ls.as_deref().unwrap_or_default();
            let acc = match (a, &rec.free_acc_l_mps2) {
                (Some(a), _) => a.clone(),
                (None, Some(f)) => q
                    .iter()
                    .zip(f)
                    .map(|(q, f)| q.inverse_transform_vector(&(f + Vector3::z() * FREE_ACC_GRAVITY_MPS2)))
                    .collect(),
                (None, None) => {
                    return Err(Error::CannotEstimate(format!(
                        "{}: no acceleration (Acc, dv or FreeAcc) in the file",
                        rec.source.path.display()
                    )))
                }
            };
            let gyr = match g {
                Some(g) => g.clone(),
                None => gyr_from_orientation(q, &rec.time_s),
            };
            (acc, gyr, false)
        }
        _ => {
            return Err(Error::CannotEstimate(format!(
                "{}: needs dv/dq or Acc/Gyr (this file has {})",
                rec.source.path.display(),
                describe_content(rec)
            )))
        }
    })
}

/// The validity of [`from_recording`]'s samples (`n`: the recording's length).
fn valid_of(rec: &ImuRecording, n: usize) -> Vec<bool> {
    let mut v = if rec.valid.len() == n { rec.valid.clone() } else { vec![true; n] };
    if rec.gyr_s_radps.is_none() && derived_inputs(rec).is_some() {
        // A rate from an invalid orientation is invalid: sample k uses q_{k−1} and q_k.
        for k in (1..n).rev() {
            if !v[k - 1] {
                v[k] = false;
            }
        }
    }
    v
}

/// What data columns a recording has, in words.
pub fn describe_content(rec: &ImuRecording) -> String {
    let mut v = Vec::new();
    if rec.quat_ls.is_some() {
        v.push("quaternion");
    }
    if rec.euler_deg.is_some() {
        v.push("Euler angles");
    }
    if rec.dq.is_some() {
        v.push("dq");
    }
    if rec.dv_mps.is_some() {
        v.push("dv");
    }
    if rec.acc_s_mps2.is_some() {
        v.push("Acc");
    }
    if rec.gyr_s_radps.is_some() {
        v.push("Gyr");
    }
    if rec.free_acc_l_mps2.is_some() {
        v.push("FreeAcc");
    }
    if rec.mag_s.is_some() {
        v.push("Mag");
    }
    if v.is_empty() {
        "no data columns".into()
    } else {
        v.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dq_to_rate_hand_case() {
        // 90 deg/s about z for 1/60 s: dq = rotation of 1.5° about z.
        let dt = 1.0 / 60.0;
        let w = 90f64.to_radians();
        let dq = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), w * dt);
        let g = gyr_from_dq(&dq, dt);
        assert!((g.z - w).abs() < 1e-4 * w, "{g}");
        let neg = UnitQuaternion::new_unchecked(-*dq.quaternion());
        assert!((gyr_from_dq(&neg, dt) - g).norm() < 1e-12);
    }
}
