//! IMU-only turn detection (thesis §11.2.2, §12) and step-to-step smoothing (Tan et al. 2021).
//!
//! **Turns.** The thesis left turns out with the motion capture (§8.1: the foot's yaw changes by more
//! than 45° within 1.5 s). Without mocap the IMU's own orientation gives the same information: the foot's
//! heading in the local frame L at each mid-stance. A stride is `turning` when the heading changes by
//! more than `turns.stride_yaw_deg` between its two mid-stances, or by more than `turns.window_yaw_deg`
//! from the start of the previous stride to the end of the next one, or when it follows a stride whose
//! heading changed by more than `turns.after_turn_yaw_deg` (it starts from the turn). The heading comes
//! from the orientation output (or fpalab's strapdown), not from the heading reset, and the rule needs
//! nothing after the next mid-stance except the window rule's next stride.
//!
//! **Smoothing.** `FPA_k ← α·FPA_k + (1 − α)·FPA_{k−1}` (the smoothed previous value) over consecutive
//! strides that have a value, restarting after a turning stride or a gap between strides.

use super::{Stride, StrideFlag};
use crate::params::Params;
use crate::signal::inertial::SampleSource;
use crate::signal::InertialSignals;
use nalgebra::Vector3;

/// Wrap an angle to (−180°, 180°], degrees.
pub fn wrap_deg(a: f64) -> f64 {
    let r = (a + 180.0).rem_euclid(360.0) - 180.0;
    if r == -180.0 {
        180.0
    } else {
        r
    }
}

/// The foot's heading in L (yaw of its x axis about z from east) at sample `i`, degrees;
/// `foot_x_in_s` is the foot's x axis in the sensor frame.
pub fn foot_heading_deg<S: SampleSource + ?Sized>(sig: &S, foot_x_in_s: &Vector3<f64>, i: usize) -> f64 {
    let x = sig.quat_ls(i) * foot_x_in_s;
    x.y.atan2(x.x).to_degrees()
}

/// Circular mean of `heading(i)` (rad) over the samples `range`, rad: the stance-averaged heading.
pub fn mean_heading_rad(range: std::ops::RangeInclusive<usize>, heading: &dyn Fn(usize) -> f64) -> f64 {
    let (mut c, mut s) = (0.0, 0.0);
    for i in range {
        let h = heading(i);
        c += h.cos();
        s += h.sin();
    }
    s.atan2(c)
}

/// Heading change of the foot over each stride (end − start mid-stance), degrees, wrapped.
pub fn stride_yaw_changes_deg(sig: &InertialSignals, foot_x_in_s: &Vector3<f64>, strides: &[Stride]) -> Vec<f64> {
    strides
        .iter()
        .map(|s| wrap_deg(foot_heading_deg(sig, foot_x_in_s, s.end) - foot_heading_deg(sig, foot_x_in_s, s.start)))
        .collect()
}

/// Which strides are turning (see the module documentation).
pub fn detect(yaw_change_deg: &[f64], strides: &[Stride], params: &Params) -> Vec<bool> {
    let n = strides.len();
    (0..n)
        .map(|k| {
            // Window: previous + this + next stride when they are contiguous.
            let prev = (k > 0 && strides[k - 1].end == strides[k].start).then(|| yaw_change_deg[k - 1]);
            let next = (k + 1 < n && strides[k].end == strides[k + 1].start).then(|| yaw_change_deg[k + 1]);
            is_turning(prev, yaw_change_deg[k], next, params)
        })
        .collect()
}

/// Whether a stride is turning from its heading change `this_deg` and those of the previous and the next
/// stride (`None` when that stride does not exist or is not contiguous with it), degrees: the rule of
/// [`detect`] for one stride. A stream knows it one stride later.
pub fn is_turning(prev_deg: Option<f64>, this_deg: f64, next_deg: Option<f64>, params: &Params) -> bool {
    let t = &params.turns;
    if this_deg.abs() > t.stride_yaw_deg {
        return true;
    }
    let mut sum = this_deg;
    if let Some(p) = prev_deg {
        sum += p;
    }
    if let Some(n) = next_deg {
        sum += n;
    }
    // The stride after a sharp turn starts from the turn's last footfall (thesis §8.1 excluded
    // the time around turns for the same reason).
    let after_turn = prev_deg.is_some_and(|p| p.abs() > t.after_turn_yaw_deg);
    after_turn || sum.abs() > t.window_yaw_deg
}

/// Add [`StrideFlag::Turning`] to the turning strides.
pub fn flag(sig: &InertialSignals, foot_x_in_s: &Vector3<f64>, strides: &mut [Stride], params: &Params) {
    let dy = stride_yaw_changes_deg(sig, foot_x_in_s, strides);
    let turning = detect(&dy, strides, params);
    for (s, t) in strides.iter_mut().zip(turning) {
        if t && !s.flags.contains(&StrideFlag::Turning) {
            s.flags.push(StrideFlag::Turning);
            s.flags.sort();
        }
    }
}

/// Step-to-step smoothing of both FPAs with weight `alpha` on the current stride (1 = off).
pub fn smooth_steps(strides: &mut [Stride], alpha: f64) {
    if alpha >= 1.0 {
        return;
    }
    let (mut pdp, mut traj) = (StepSmoother::default(), StepSmoother::default());
    for s in strides.iter_mut() {
        let turning = s.flags.contains(&StrideFlag::Turning);
        pdp.step(s.start, s.end, turning, alpha, &mut s.fpa_pdp_deg);
        traj.step(s.start, s.end, turning, alpha, &mut s.fpa_traj_deg);
    }
}

/// The state of [`smooth_steps`] for one FPA, one stride at a time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepSmoother {
    prev: Option<f64>,
    prev_end: Option<usize>,
}

impl StepSmoother {
    /// Smooth the FPA `v` (degrees) of the stride `start..=end` (samples) with weight `alpha` (1 = off:
    /// `v` is left alone); `turning` restarts the filter.
    pub fn step(&mut self, start: usize, end: usize, turning: bool, alpha: f64, v: &mut Option<f64>) {
        if alpha >= 1.0 {
            return;
        }
        let contiguous = self.prev_end == Some(start);
        self.prev_end = Some(end);
        match (*v, self.prev) {
            (Some(x), Some(p)) if contiguous && !turning => {
                let y = alpha * x + (1.0 - alpha) * p;
                *v = Some(y);
                self.prev = Some(y);
            }
            (Some(x), _) if !turning => self.prev = Some(x),
            _ => self.prev = None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stride(k: usize) -> Stride {
        Stride {
            index: k,
            start: 10 * k,
            end: 10 * (k + 1),
            t_start_s: k as f64,
            t_end_s: k as f64 + 1.0,
            fpa_pdp_deg: Some(10.0 * k as f64),
            fpa_traj_deg: None,
            pdp_sample: None,
            pdp_acc_f_mps2: None,
            end_pos_f_m: Vector3::zeros(),
            stride_length_m: 1.3,
            heading_l_deg: 0.0,
            flags: Vec::new(),
        }
    }

    #[test]
    fn wrap_is_half_open() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert!((wrap_deg(359.5) + 0.5).abs() < 1e-12);
    }

    /// Hand case: yaw changes 2, 3, 30, 70, 1, 1, 15, 16, 17 degrees per stride. 20° per stride flags the
    /// 30 and 70; the stride after the 70 follows a sharp turn (> 45°); the 60° window over three
    /// strides flags neither the one before (2 + 3 + 30 = 35) nor the slow curve (15 + 16 + 17 = 48); a
    /// 45° window flags the curve's middle stride too.
    #[test]
    fn detects_turns_and_slow_curves() {
        let strides: Vec<Stride> = (0..9).map(stride).collect();
        let dy = [2.0, 3.0, 30.0, 70.0, 1.0, 1.0, 15.0, 16.0, 17.0];
        let t = detect(&dy, &strides, &Params::default());
        assert_eq!(t, [false, false, true, true, true, false, false, false, false]);
        let mut p = Params::default();
        p.turns.after_turn_yaw_deg = 90.0;
        assert_eq!(
            detect(&dy, &strides, &p),
            [false, false, true, true, true, false, false, false, false],
            "72° window"
        );
        p.turns.window_yaw_deg = 80.0;
        assert_eq!(detect(&dy, &strides, &p), [false, false, true, true, false, false, false, false, false]);
        p.turns.window_yaw_deg = 45.0;
        assert_eq!(detect(&dy, &strides, &p), [false, false, true, true, true, false, false, true, false]);
    }

    /// α = 0.8 on 0, 10, 20 (contiguous): 0, 8, 17.6; a turning stride restarts the filter.
    #[test]
    fn smoothing_by_hand() {
        let mut s: Vec<Stride> = (0..5).map(stride).collect();
        s[3].flags.push(StrideFlag::Turning);
        smooth_steps(&mut s, 0.8);
        let v: Vec<f64> = s.iter().map(|s| s.fpa_pdp_deg.unwrap()).collect();
        assert!((v[0] - 0.0).abs() < 1e-12 && (v[1] - 8.0).abs() < 1e-12 && (v[2] - 17.6).abs() < 1e-12);
        assert_eq!(v[3], 30.0, "the turning stride keeps its own value");
        assert_eq!(v[4], 40.0, "and the next stride restarts");
    }
}
