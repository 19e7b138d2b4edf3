//! The FPA estimator (thesis chapter 6): signals → mid-stance → strides → heading reset →
//! peak-deceleration point and drift-corrected trajectory.
//!
//! [`estimate`] is a pure function of a recording's inertial signals, the sensor-to-foot rotation and
//! the parameters. Every intermediate result is kept in [`Estimate`] so the GUI and figures can draw it.

use crate::calibration::SensorToFoot;
use crate::error::Result;
use crate::model::Side;
use crate::params::Params;
use crate::signal::InertialSignals;
use crate::stance::StanceDetection;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub mod pdp_corrected;
mod pipeline;
pub mod plausibility;
pub mod turns;
pub use pipeline::{
    compute_stride, duration_flag, duration_flag_at, early_pdp, early_pdp_needs, estimate, estimate_into,
    estimate_strides, PdpPoint, StridePair, StrideSetup,
};

/// Why a stride is suspicious. Flagged strides stay in the output; `flags` says why.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum StrideFlag {
    /// One of its bounding stances was split in two (a short gap between two still phases).
    SplitStance,
    /// Much shorter than its neighbours (`stance.stride_duration_ratio`).
    Short,
    /// Much longer than its neighbours.
    Long,
    /// Samples were lost within the stride and it matters (the rule of [`crate::params::GapParams`]: more
    /// than `gaps.max_lost_s` lost, or a gap touching a sample the FPA is computed from).
    AcrossGap,
    /// The device marked samples invalid within the stride.
    InvalidSamples,
    /// No peak-deceleration point could be found (swing too short after excluding stances).
    NoPdp,
    /// The trajectory end point is too short for a heading (< 0.1 m).
    NoDisplacement,
    /// The PDP and trajectory FPA differ by more than `plausibility.max_pdp_traj_diff_deg`: at least one
    /// of them is wrong (see [`plausibility`] for the likely causes).
    PdpTrajDisagree,
    /// One of its bounding mid-stances was recovered with relaxed thresholds inside a stride that was too
    /// long ([`crate::stance::recover_missed`]). Informative: the stride is counted as clean.
    Recovered,
    /// Part of a turn, from the IMU's heading ([`turns`], `turns.*` parameters).
    Turning,
}

impl StrideFlag {
    pub fn as_str(self) -> &'static str {
        match self {
            StrideFlag::SplitStance => "split-stance",
            StrideFlag::Short => "short",
            StrideFlag::Long => "long",
            StrideFlag::AcrossGap => "across-gap",
            StrideFlag::InvalidSamples => "invalid-samples",
            StrideFlag::NoPdp => "no-pdp",
            StrideFlag::NoDisplacement => "no-displacement",
            StrideFlag::PdpTrajDisagree => "pdp-traj-disagree",
            StrideFlag::Recovered => "recovered",
            StrideFlag::Turning => "turning",
        }
    }
}

/// Join flags as `a;b` for CSV (empty for a clean stride).
pub fn flags_to_string(flags: &[StrideFlag]) -> String {
    flags.iter().map(|f| f.as_str()).collect::<Vec<_>>().join(";")
}

/// One stride: from the midpoint of one mid-stance to the midpoint of the next (thesis Fig. 6.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stride {
    /// 0-based stride number in the trial.
    pub index: usize,
    /// First sample: midpoint of the mid-stance that starts it (at most `stance.max_stance_lead_s`
    /// before that stance ends).
    pub start: usize,
    /// Last sample, inclusive: midpoint of the next mid-stance (at most `stance.max_stance_lead_s` after
    /// it begins). Equals the next stride's `start` unless that stance is a long standing period.
    pub end: usize,
    /// Stride start, s since the first sample of the IMU file.
    pub t_start_s: f64,
    /// Stride end, s since the first sample of the IMU file.
    pub t_end_s: f64,
    /// FPA by the peak-deceleration point, degrees, toe-out positive.
    pub fpa_pdp_deg: Option<f64>,
    /// FPA by the trajectory end point, degrees, toe-out positive.
    pub fpa_traj_deg: Option<f64>,
    /// Sample of the peak deceleration point.
    pub pdp_sample: Option<usize>,
    /// Smoothed specific force minus gravity at the PDP, foot-flat frame F, m/s².
    pub pdp_acc_f_mps2: Option<Vector3<f64>>,
    /// Stride end point in the foot-flat frame F, m.
    pub end_pos_f_m: Vector3<f64>,
    /// Horizontal length of the stride's walking vector (the sensor's displacement, or the heel's with
    /// `trajectory.lever_arm_correction`), m.
    pub stride_length_m: f64,
    /// Heading of the foot's x axis in L at the stride start (yaw about z from east), degrees.
    pub heading_l_deg: f64,
    pub flags: Vec<StrideFlag>,
}

impl Stride {
    pub fn duration_s(&self) -> f64 {
        self.t_end_s - self.t_start_s
    }
    /// No flag other than the informative [`StrideFlag::Recovered`].
    pub fn is_clean(&self) -> bool {
        self.flags.iter().all(|f| *f == StrideFlag::Recovered)
    }
}

/// Per-sample traces of every stride, in that stride's foot-flat frame F.
///
/// Stride `k` covers `offsets[k]..offsets[k + 1]` of every vector, i.e. samples `start..=end`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Traces {
    pub offsets: Vec<usize>,
    /// Free acceleration (specific force rotated into F, gravity removed), m/s².
    pub free_acc_f_mps2: Vec<Vector3<f64>>,
    /// The same, Hanning-smoothed (PDP method), m/s².
    pub free_acc_smooth_f_mps2: Vec<Vector3<f64>>,
    /// Velocity integrated from rest before drift correction (eq. 6.5), m/s.
    pub vel_raw_f_mps: Vec<Vector3<f64>>,
    /// Velocity after the linear drift correction (eq. 6.7), m/s.
    pub vel_f_mps: Vec<Vector3<f64>>,
    /// Position from the stride start, m.
    pub pos_f_m: Vec<Vector3<f64>>,
}

/// One stride's slice of the traces.
#[derive(Debug, Clone, Copy)]
pub struct StrideTrace<'a> {
    pub free_acc_f_mps2: &'a [Vector3<f64>],
    pub free_acc_smooth_f_mps2: &'a [Vector3<f64>],
    pub vel_raw_f_mps: &'a [Vector3<f64>],
    pub vel_f_mps: &'a [Vector3<f64>],
    pub pos_f_m: &'a [Vector3<f64>],
}

impl Traces {
    /// Empty every vector, keeping the allocations.
    pub fn clear(&mut self) {
        self.offsets.clear();
        self.free_acc_f_mps2.clear();
        self.free_acc_smooth_f_mps2.clear();
        self.vel_raw_f_mps.clear();
        self.vel_f_mps.clear();
        self.pos_f_m.clear();
    }

    /// Reserve room for `samples` more samples in every trace and `strides` more strides.
    pub fn reserve(&mut self, samples: usize, strides: usize) {
        self.offsets.reserve(strides + 1);
        self.free_acc_f_mps2.reserve(samples);
        self.free_acc_smooth_f_mps2.reserve(samples);
        self.vel_raw_f_mps.reserve(samples);
        self.vel_f_mps.reserve(samples);
        self.pos_f_m.reserve(samples);
    }

    /// Add the strides of `other` (traces of the strides that follow this one's, with offsets from 0)
    /// after this one's.
    pub fn append_after(&mut self, other: &Traces) {
        let base = self.free_acc_f_mps2.len();
        debug_assert_eq!(self.offsets.last().copied(), Some(base));
        self.offsets.extend(other.offsets.iter().skip(1).map(|o| base + o));
        self.free_acc_f_mps2.extend_from_slice(&other.free_acc_f_mps2);
        self.free_acc_smooth_f_mps2.extend_from_slice(&other.free_acc_smooth_f_mps2);
        self.vel_raw_f_mps.extend_from_slice(&other.vel_raw_f_mps);
        self.vel_f_mps.extend_from_slice(&other.vel_f_mps);
        self.pos_f_m.extend_from_slice(&other.pos_f_m);
    }

    /// Stride `k`'s traces (sample `i` of the slice is recording sample `stride.start + i`).
    pub fn stride(&self, k: usize) -> Option<StrideTrace<'_>> {
        let (a, b) = (*self.offsets.get(k)?, *self.offsets.get(k + 1)?);
        Some(StrideTrace {
            free_acc_f_mps2: &self.free_acc_f_mps2[a..b],
            free_acc_smooth_f_mps2: &self.free_acc_smooth_f_mps2[a..b],
            vel_raw_f_mps: &self.vel_raw_f_mps[a..b],
            vel_f_mps: &self.vel_f_mps[a..b],
            pos_f_m: &self.pos_f_m[a..b],
        })
    }
}

/// Everything the estimator computed for one trial.
#[derive(Debug, Clone)]
pub struct Estimate {
    pub side: Side,
    pub rate_hz: f64,
    /// Sample times, s since the first sample.
    pub time_s: Vec<f64>,
    pub stance: StanceDetection,
    pub strides: Vec<Stride>,
    /// Every stride's per-sample traces; empty from [`estimate_strides`] and [`run_strides`].
    pub traces: Traces,
    /// Sensor-to-foot rotation used.
    pub sensor_to_foot: SensorToFoot,
    /// Reusable working buffers (not results).
    pub scratch: Scratch,
}

/// Working buffers kept between [`estimate_into`] runs.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    hann: crate::signal::window::HannScratch,
    durations: Vec<f64>,
    /// The second half of the strides and their traces, computed on a second thread.
    hann2: crate::signal::window::HannScratch,
    traces2: Traces,
    strides2: Vec<Stride>,
}

impl Estimate {
    /// An estimate with no strides, to be filled by [`estimate_into`].
    pub fn empty() -> Self {
        Estimate {
            side: Side::Right,
            rate_hz: 0.0,
            time_s: Vec::new(),
            stance: StanceDetection::default(),
            strides: Vec::new(),
            traces: Traces::default(),
            sensor_to_foot: SensorToFoot::identity(),
            scratch: Scratch::default(),
        }
    }
}

/// Inputs of one estimator run, borrowed.
#[derive(Debug, Clone, Copy)]
pub struct EstimateInput<'a> {
    pub signals: &'a InertialSignals,
    pub sensor_to_foot: &'a SensorToFoot,
    pub side: Side,
    pub params: &'a Params,
}

/// Convenience: estimate with the arguments spelled out.
pub fn run(signals: &InertialSignals, sensor_to_foot: &SensorToFoot, side: Side, params: &Params) -> Result<Estimate> {
    estimate(EstimateInput { signals, sensor_to_foot, side, params })
}

/// As [`run`], without the per-sample traces ([`estimate_strides`]).
pub fn run_strides(
    signals: &InertialSignals,
    sensor_to_foot: &SensorToFoot,
    side: Side,
    params: &Params,
) -> Result<Estimate> {
    estimate_strides(EstimateInput { signals, sensor_to_foot, side, params })
}

/// Time lost to gaps between samples `a` and `b` (a stride's first and last sample) while the foot moved,
/// s: the missing samples of every gap that lies between them, over the sample rate (`rate_hz`), except gaps
/// with a mid-stance sample on both sides (`in_stance`): the foot is still there and nothing is lost.
pub fn lost_time_s(
    gaps: &[crate::model::Gap],
    a: usize,
    b: usize,
    rate_hz: f64,
    in_stance: impl Fn(usize) -> bool,
) -> f64 {
    let missing: u64 = gaps
        .iter()
        .filter(|g| g.before_index >= a && g.before_index < b)
        .filter(|g| !(in_stance(g.before_index) && in_stance(g.before_index + 1)))
        .map(|g| g.missing_samples)
        .sum();
    missing as f64 / rate_hz
}

/// Whether a gap touches sample `i`: it lies right before or right after it (the sample was bridged).
pub fn gap_touches(gaps: &[crate::model::Gap], i: usize) -> bool {
    gaps.iter().any(|g| g.before_index == i || g.before_index + 1 == i)
}

/// The gap rule (one for `analyze`, `validate` and the workbench, [`crate::params::GapParams`]): a stride
/// from sample `a` to `b` with its peak-deceleration sample `pdp` matters when more than
/// `gaps.max_lost_s` is lost within it while the foot moved ([`lost_time_s`]) or a gap touches `a`, `b`
/// or `pdp`.
pub fn gap_matters(
    gaps: &[crate::model::Gap],
    a: usize,
    b: usize,
    pdp: Option<usize>,
    rate_hz: f64,
    in_stance: impl Fn(usize) -> bool,
    params: &Params,
) -> bool {
    lost_time_s(gaps, a, b, rate_hz, in_stance) > params.gaps.max_lost_s
        || gap_touches(gaps, a)
        || gap_touches(gaps, b)
        || pdp.is_some_and(|i| gap_touches(gaps, i))
}

/// The lever-arm correction of the walking vector: the heel's displacement between two mid-stances in
/// the stride's foot-flat frame F, from the sensor's displacement `sensor_disp_f_m` (F, m), the heading
/// reset `r_fl` (L → F) and the heel→sensor vector in L at the start and end mid-stance,
/// `lever_l_start_m = R_LF(start)·r_F` and `lever_l_end_m = R_LF(end)·r_F` (m, `r_F` the sensor position
/// in the foot frame): `p_heel = p_sensor − R_LF·r_F` at both ends, so
/// `Δp_heel = Δp_sensor − R_FL·(lever_end − lever_start)`.
pub fn heel_walking_vector_f(
    sensor_disp_f_m: &Vector3<f64>,
    r_fl: &nalgebra::Rotation3<f64>,
    lever_l_start_m: &Vector3<f64>,
    lever_l_end_m: &Vector3<f64>,
) -> Vector3<f64> {
    sensor_disp_f_m - r_fl * (lever_l_end_m - lever_l_start_m)
}

/// Fix the forward sign of a calibration on walking data: if most strides end behind the foot (x < 0
/// in F), the mount is turned by 180° about z. Returns the (possibly turned) calibration.
///
/// This is how the dynamic calibration's PCA axis, which has no sign, is oriented: the foot walks forward.
pub fn resolve_forward(
    signals: &InertialSignals,
    cal: &SensorToFoot,
    side: Side,
    params: &Params,
) -> Result<SensorToFoot> {
    let mut p = params.clone();
    p.method = crate::params::Method::Trajectory;
    let e = run(signals, cal, side, &p)?;
    let mut xs: Vec<f64> = e.strides.iter().map(|s| s.end_pos_f_m.x).collect();
    if xs.is_empty() {
        return Ok(cal.clone());
    }
    xs.sort_by(f64::total_cmp);
    Ok(if xs[xs.len() / 2] < 0.0 { cal.turned_half() } else { cal.clone() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector3};

    /// Worked by hand: the heel steps 1.40 m straight ahead (FPA 0), the foot yaws from 0° to 10°
    /// between the mid-stances, the sensor sits 0.10 m in front of the heel. The sensor moves
    /// (1.40 + 0.10·(cos 10° − 1), 0.10·sin 10°) = (1.398481, 0.017365) m, i.e. 0.711° to the left;
    /// the correction gives back the heel's (1.40, 0).
    #[test]
    fn lever_arm_hand_case() {
        let r_f = Vector3::new(0.10, 0.0, 0.0);
        let yaw1 = 10f64.to_radians();
        let sensor = Vector3::new(1.40 + 0.10 * (yaw1.cos() - 1.0), 0.10 * yaw1.sin(), 0.0);
        assert!((sensor.x - 1.398481).abs() < 1e-6 && (sensor.y - 0.017365).abs() < 1e-6);
        assert!((sensor.y.atan2(sensor.x).to_degrees() - 0.7114).abs() < 1e-3);
        let lever0 = r_f;
        let lever1 = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw1) * r_f;
        let heel = heel_walking_vector_f(&sensor, &Rotation3::identity(), &lever0, &lever1);
        assert!((heel - Vector3::new(1.40, 0.0, 0.0)).norm() < 1e-12, "{heel}");
        // The same walk seen in a local frame turned by 30° (heading reset R_FL = Rz(−30°)).
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), 30f64.to_radians());
        let heel = heel_walking_vector_f(&sensor, &rz.inverse(), &(rz * lever0), &(rz * lever1));
        assert!((heel - Vector3::new(1.40, 0.0, 0.0)).norm() < 1e-12, "{heel}");
    }
}
