//! Plausibility checks on an estimate (issue 11): warnings that say when a trial's result cannot be
//! trusted and name the likely cause, so a recording from another lab does not give confident wrong
//! numbers. Every threshold is a parameter ([`crate::params::PlausibilityParams`]).
//!
//! The per-stride check (PDP and trajectory FPA more than `max_pdp_traj_diff_deg` apart) is a stride flag
//! set by the estimator ([`super::StrideFlag::PdpTrajDisagree`]); [`check`] adds the trial warnings:
//!
//! - **backwards**: more than `max_backward_share` of the strides end behind the foot (walking vector
//!   x < 0 in the stride's foot-flat frame F) — the foot's forward axis points to the heel;
//! - **forward axis** (calibrations `fixture` and `none` only, which take the sensor's +x as the foot's
//!   forward axis): the median angle between the walking direction and that axis, or the angle of the
//!   sensor's +x from horizontal, exceeds `max_forward_axis_deg` — the sensor is mounted with another axis
//!   forward (e.g. +x up);
//! - **median |FPA|** above `max_median_abs_fpa_deg` — not a walking FPA;
//! - **disagreement**: more than `max_disagree_share` of the strides not flagged `turning` are flagged
//!   `pdp-traj-disagree` (in a turn the two methods disagree with a right foot frame too).
//!
//! - **stances**: more than `max_recovered_share` of the strides are `recovered` — the four stance
//!   conditions miss most mid-stances, so the thresholds do not fit the recording;
//! - **flagged**: more than `max_flagged_share` of the strides that are not turns carry a flag that leaves
//!   them out of the summary (not the informative `recovered`, nor `pdp-traj-disagree`, which has its own
//!   warning) — the warning names the most common flag and what it points to.
//!
//! The checks use the strides with a walking vector of at least 0.1 m (as the trajectory FPA does) and
//! need `min_strides` of them (the last two: of all strides, of the strides that are not turns). Each warning starts with `plausibility:`.

use super::{Estimate, StrideFlag};
use crate::params::{CalibrationMode, Params};

/// `a − b` wrapped to (−180°, 180°], degrees.
pub fn angle_diff_deg(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    if d > 180.0 {
        d - 360.0
    } else {
        d
    }
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

/// The strides' walking-direction angles in their foot-flat frames F, degrees, toe-out positive
/// (−180…180; |angle| > 90° = the stride went backwards), of the strides with a walking vector ≥ 0.1 m.
pub fn walking_angles_deg(e: &Estimate) -> Vec<f64> {
    let sgn = e.side.sign();
    e.strides
        .iter()
        .filter(|s| s.end_pos_f_m.xy().norm() >= 0.1)
        .map(|s| (sgn * s.end_pos_f_m.y).atan2(s.end_pos_f_m.x).to_degrees())
        .collect()
}

/// The trial warnings for an estimate (module docs); empty when nothing looks wrong.
pub fn check(e: &Estimate, params: &Params) -> Vec<String> {
    let q = &params.plausibility;
    let mut out = Vec::new();
    let angles = walking_angles_deg(e);
    let n = angles.len();
    if n < q.min_strides.max(1) {
        return out;
    }
    let mode = e.sensor_to_foot.mode;
    let backward = angles.iter().filter(|a| a.abs() > 90.0).count();
    let backward_share = backward as f64 / n as f64;
    let mut axis_warned = false;
    if backward_share > q.max_backward_share {
        axis_warned = true;
        out.push(format!(
            "plausibility: {backward} of {n} strides move backwards in the foot frame (walking vector x < 0; more \
             than {:.0} %): the foot's forward axis points to the heel. Likely cause: the sensor is mounted turned \
             by 180° (its +x towards the heel) or the {} calibration's forward sign is wrong. What to do: use \
             --calibration walking (it takes the forward sign from the strides) or check the mount.",
            100.0 * q.max_backward_share,
            mode.as_str()
        ));
    }
    let abs_angle = median(angles.iter().map(|a| a.abs()).collect()).unwrap_or(0.0);
    // The sensor's +x in the foot frame: how far from horizontal it points (near ±90° the tilt-only
    // calibrations cannot make a forward axis of it at all).
    let x_f = e.sensor_to_foot.r_fs * nalgebra::Vector3::x();
    let elev = x_f.z.clamp(-1.0, 1.0).asin().to_degrees();
    if !axis_warned
        && matches!(mode, CalibrationMode::Fixture | CalibrationMode::None)
        && (abs_angle > q.max_forward_axis_deg || elev.abs() > q.max_forward_axis_deg)
    {
        axis_warned = true;
        out.push(format!(
            "plausibility: the walking direction is a median {abs_angle:.0}° from the sensor's +x axis (more than \
             {:.0}°), which the {} calibration takes as the foot's forward axis (the sensor's +x points {elev:.0}° \
             from horizontal). Likely cause: the sensor's axes are not along the foot (mounted with +x up, \
             sideways or backwards). What to do: use --calibration walking (the foot's axes from the walk itself) \
             or a session with a dynamic calibration trial.",
            q.max_forward_axis_deg,
            mode.as_str()
        ));
    }
    let fpas: Vec<f64> = e
        .strides
        .iter()
        .filter_map(|s| s.fpa_traj_deg.or(s.fpa_pdp_deg))
        .filter(|f| f.is_finite())
        .map(f64::abs)
        .collect();
    if let Some(m) = median(fpas).filter(|m| !axis_warned && *m > q.max_median_abs_fpa_deg) {
        out.push(format!(
            "plausibility: the median |FPA| is {m:.1}° (more than {:.0}°), not a walking FPA. Likely cause: the \
             sensor's axes are not along the foot, the wrong --side (toe-out is positive for the side given), or \
             a calibration that does not fit this recording ({}). What to do: check --side and the mount, or use \
             --calibration walking.",
            q.max_median_abs_fpa_deg,
            mode.as_str()
        ));
    }
    // Turning strides are left out: in a turn the foot's heading changes between the PDP sample and the
    // next mid-stance, so the two methods disagree there with a right foot frame (the sample cohort's toe-out
    // trials: every disagreeing stride with the true mount was a turn).
    let straight = || e.strides.iter().filter(|s| !s.flags.contains(&StrideFlag::Turning));
    let both = straight().filter(|s| s.fpa_pdp_deg.is_some() && s.fpa_traj_deg.is_some()).count();
    let disagree = straight().filter(|s| s.flags.contains(&StrideFlag::PdpTrajDisagree)).count();
    if both >= q.min_strides.max(1) && disagree as f64 / both as f64 > q.max_disagree_share {
        out.push(format!(
            "plausibility: {disagree} of {both} straight strides have PDP and trajectory FPAs more than {:.0}° \
             apart (pdp-traj-disagree; turns left out). Likely cause: the foot frame is wrong — the sensor's vertical axis (tilt taken \
             from a period that was not still) or its forward axis (trajectory FPA near ±180°) — or the strides \
             are turns the turn detector missed. What to do: check the calibration ({}; try --calibration walking) and the still period it \
             used.",
            q.max_pdp_traj_diff_deg,
            mode.as_str()
        ));
    }
    out.extend(stance_and_flag_checks(e, params));
    out
}

/// What a flag that leaves strides out points to, for the "flagged" warning.
fn flag_cause(f: StrideFlag) -> &'static str {
    match f {
        StrideFlag::AcrossGap => {
            "samples were lost inside the strides (Bluetooth packets; `fpalab inspect FILE` lists the gaps; \
             gaps.max_lost_s sets how much a stride may lose)"
        }
        StrideFlag::InvalidSamples => "the device marked samples invalid (its status column)",
        StrideFlag::Long | StrideFlag::Short | StrideFlag::SplitStance => {
            "the stance detection misses or splits mid-stances (stops, shuffling or an irregular gait, or \
             stance thresholds that do not fit the sensor: see the Signals view)"
        }
        StrideFlag::NoPdp => "no peak deceleration in the late swing (short or very slow strides)",
        StrideFlag::NoDisplacement => "the foot hardly moves between mid-stances (standing, stepping in place)",
        StrideFlag::PdpTrajDisagree | StrideFlag::Recovered | StrideFlag::Turning => "",
    }
}

/// The "stances" and "flagged" checks (module docs), on all strides.
fn stance_and_flag_checks(e: &Estimate, params: &Params) -> Vec<String> {
    let q = &params.plausibility;
    let mut out = Vec::new();
    let n = e.strides.len();
    if n < q.min_strides.max(1) {
        return out;
    }
    let recovered = e.strides.iter().filter(|s| s.flags.contains(&StrideFlag::Recovered)).count();
    if recovered as f64 / n as f64 > q.max_recovered_share {
        let st = &params.stance;
        out.push(format!(
            "plausibility: {recovered} of {n} strides start or end at a mid-stance the four stance conditions \
             missed (recovered, with relaxed thresholds; more than {:.0} %): the stance thresholds do not fit this \
             recording. Likely cause: a noisier or faster-sampling sensor, a fast or shuffling gait, or a sensor \
             that is not on the foot (in its stances |ω| above {} °/s, |a| outside {}–{} m/s² or var(|a|) above \
             {}). What to do: look at |a| and |ω| in the Signals view and fit stance.* to them (stance.signal_mean_s \
             averages a fast sensor's samples).",
            100.0 * q.max_recovered_share,
            st.gyr_norm_max_dps,
            st.acc_norm_min_mps2,
            st.acc_norm_max_mps2,
            st.acc_var_max
        ));
    }
    // Turns are a walk's own shape, not a fault: turning strides are not counted at all. A disagreement of
    // the two methods has its own warning above (with its cause, the foot frame): not counted again here.
    let faulty =
        |f: &StrideFlag| !matches!(f, StrideFlag::Recovered | StrideFlag::Turning | StrideFlag::PdpTrajDisagree);
    // The first and last strides start or end in the standing before and after the walk (long, no
    // displacement): a trial's own shape too, not counted.
    let walking: Vec<_> = e
        .strides
        .iter()
        .skip(1)
        .take(n.saturating_sub(2))
        .filter(|s| !s.flags.contains(&StrideFlag::Turning))
        .collect();
    let flagged: Vec<_> = walking.iter().filter(|s| s.flags.iter().any(faulty)).collect();
    if walking.len() >= q.min_strides.max(1) && flagged.len() as f64 / walking.len() as f64 > q.max_flagged_share {
        let mut counts: Vec<(StrideFlag, usize)> = Vec::new();
        for f in flagged.iter().flat_map(|s| s.flags.iter().copied()).filter(faulty) {
            match counts.iter_mut().find(|(g, _)| *g == f) {
                Some((_, c)) => *c += 1,
                None => counts.push((f, 1)),
            }
        }
        counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let list = counts.iter().map(|(f, c)| format!("{} {c}", f.as_str())).collect::<Vec<_>>().join(", ");
        let cause = counts.first().map(|(f, _)| flag_cause(*f)).unwrap_or("");
        out.push(format!(
            "plausibility: {} of {} strides that are not turns carry a flag that leaves them out of the summary \
             ({list}; the first and last strides not counted; more than {:.0} %). Likely cause of the most common flag: {cause}.",
            flagged.len(),
            walking.len(),
            100.0 * q.max_flagged_share,
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapped_difference() {
        assert!((angle_diff_deg(17.5, -155.0) - 172.5).abs() < 1e-12);
        assert!((angle_diff_deg(-170.0, 170.0) - 20.0).abs() < 1e-12);
        assert!((angle_diff_deg(5.0, 3.0) - 2.0).abs() < 1e-12);
    }
}
