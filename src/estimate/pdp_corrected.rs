//! The peak-deceleration point (thesis §6.3.2) with the lever arm removed, and the search-window and
//! smoothing choices of the published variants (Tan et al. 2021).
//!
//! **Why.** The thesis takes the FPA from the direction of the sensor's smoothed horizontal
//! acceleration at its peak deceleration in late swing. The sensor sits on the instep, a vector `r`
//! (≈ 0.11 m forward, ≈ 0.07 m up) from the heel, and the foot is still pitching toes-up then (from
//! ≈ 46° toes-down at toe-off to ≈ 17° toes-up at heel strike), so the sensor's acceleration holds
//! `α × r + ω × (ω × r)` on top of the foot's: for a pitch rate `ω_y` and pitch acceleration `α_y`
//! about the foot's medio-lateral axis that is `(α_y r_z − ω_y² r_x)` along the foot's own long axis
//! (and a vertical part). A term along the foot axis (FPA φ away from the walking direction) turns the
//! measured direction away from the walking direction, by a fixed fraction of φ: the overshoot that
//! grows with |FPA| (docs/accuracy.md has the measurements).
//!
//! **What.** The specific force is transported from the sensor to a point P of the foot before the
//! rotation into the foot-flat frame F: `f_P = f_S − α × r_PS − ω × (ω × r_PS)` (sensor frame S; ω the
//! gyroscope, α its central difference, `r_PS` the vector from P to the sensor in S, from the sensor
//! position in the foot frame and the sensor-to-foot rotation). P is `pdp.foot_point_m`, by default the
//! metatarsal heads (the pivot of push-off, which starts the swing at rest). The rest is the thesis
//! method: Hanning smoothing, strongest deceleration along x in the search window, `FPA = atan(a_y / a_x)`.
//! With `pdp.heading_change_correction` the direction of P's path is then turned into the heel's walking
//! direction ([`HeadingChange`]).
//!
//! **Causal.** Everything used lies between the stride's first mid-stance and the first sample of the
//! next mid-stance plus half a Hanning window (α uses one sample either side): the FPA is known when
//! the foot has landed, before the next mid-stance ends. The heading-change correction uses the heading
//! at the next mid-stance midpoint and the stride length, known at the stride's end.

use super::{Stride, Traces};
use crate::signal::inertial::SampleSource;
use crate::signal::window::{hann_smooth_vectors, HannScratch};
use crate::signal::InertialSignals;
use crate::stance::StanceDetection;
use nalgebra::{Rotation3, Vector3};

/// Where the peak deceleration is searched within a stride.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PdpSearch {
    /// The thesis: the second half of the swing (samples between the two mid-stances).
    SecondHalfOfSwing,
    /// From this fraction of the stride (0 = its first mid-stance midpoint, 1 = the next) to the next
    /// mid-stance (Tan et al. 2021: 0.56).
    FromStrideFraction(f64),
}

/// How one PDP run is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdpOptions {
    /// Hanning window length, samples (odd).
    pub hanning_len: usize,
    pub search: PdpSearch,
    /// Vector from the foot point P to the sensor origin, sensor frame S, m; `None` = no transport
    /// (the thesis: the sensor's own acceleration).
    pub lever_s_m: Option<Vector3<f64>>,
    /// Gravity removed in F, m/s².
    pub gravity_mps2: f64,
    /// The heading-change correction (`pdp.heading_change_correction`); `None` = off.
    pub heading_change: Option<HeadingChange>,
    /// `plausibility.max_pdp_traj_diff_deg`: the `pdp-traj-disagree` flag is re-decided with the PDP
    /// this pass gives, degrees.
    pub max_pdp_traj_diff_deg: f64,
    /// `pdp.drift_correction`: subtract the stride's de-drift acceleration ([`drift_acceleration_f`])
    /// from the horizontal free accelerations before the smoothing and the peak search.
    pub drift_correction: bool,
}

/// The constant acceleration the trajectory method's linear de-drift (thesis eq. 6.6–6.7) removes from
/// a stride, foot-flat frame F, m/s²: the velocity integrated from rest over the stride's free
/// accelerations `free_f` (sample `a..=b`; the trajectory's rule: a plain sum for strapdown increments,
/// the trapezoidal rule otherwise) divided by the stride's duration `(b − a)·dt_s`.
///
/// **Why.** The foot is still at both mid-stance midpoints, so a velocity left at the second is the
/// integral of an acceleration error. Subtracting `v_end / T` from every sample is what the trajectory
/// method does (its velocity correction `v_end·i/(m − 1)` is that constant integrated); a tilt error ε
/// adds `g·ε` to the horizontal free acceleration and an accelerometer bias adds itself, both nearly
/// constant over one stride, and both turn the PDP's direction `atan(a_y / a_x)` by the ratio of their
/// cross component to the peak deceleration (1° of tilt: ≈ 0.17 m/s² against a 13–18 m/s² peak, 0.6°).
/// With the corrected PDP, `free_f` is the foot point's, which is at rest at both midpoints too (its
/// integral differs from the sensor's by the lever's rotational velocity there, `ω × r ≈ 0`).
///
/// **Causal.** It needs the samples up to the next mid-stance midpoint, as the trajectory FPA and the
/// heading-change correction do.
pub fn drift_acceleration_f(free_f: &[Vector3<f64>], increments: bool, dt_s: f64) -> Vector3<f64> {
    let m = free_f.len();
    if m < 2 || dt_s <= 0.0 {
        return Vector3::zeros();
    }
    let mut v = Vector3::zeros();
    for i in 1..m {
        v += if increments { free_f[i] * dt_s } else { (free_f[i - 1] + free_f[i]) * (0.5 * dt_s) };
    }
    v / ((m - 1) as f64 * dt_s)
}

/// What the heading-change correction needs: the foot's x axis in S (for the foot heading at the two
/// mid-stances) and the horizontal position of the point whose deceleration the PDP follows.
///
/// **Why.** The PDP reads the direction of the point P's deceleration in late swing, which is the
/// direction of P's own path from its rest at this mid-stance to its rest at the next. The FPA's walking
/// vector is the heel's (heel → heel). When the foot's heading changes by Δψ from one mid-stance to the
/// next, P (a distance `p_x` ahead of the heel) travels `R(ψ₁)·p − R(ψ₀)·p` more than the heel, sideways:
/// its path turns from the heel's by ≈ `p_x·Δψ / L` (L the stride length). The correction subtracts that
/// displacement: `w = L·d − (R(ψ₁ − ψ_F)·p − R(ψ₀ − ψ_F)·p)` in F (d the PDP's unit direction of travel,
/// ψ_F the heading of F), `FPA = atan2(±w_y, w_x)`. No free coefficient: p is the foot point (or the
/// sensor position for the uncorrected PDP), Δψ the orientation's, L the trajectory's.
///
/// **Causal.** ψ₁ is the heading at the next mid-stance midpoint and L the stride's trajectory length,
/// both known at the stride's end, before the PDP itself (which waits half a Hanning window longer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingChange {
    /// The foot's x axis in the sensor frame S.
    pub foot_x_in_s: Vector3<f64>,
    /// The point P in the foot frame F, horizontal part (x forward, y left), m.
    pub point_f_m: [f64; 2],
}

impl HeadingChange {
    /// The FPA (degrees, toe-out positive with `sgn`) of the walking vector of the heel from the PDP's
    /// FPA `fpa_pdp_deg` of point P: F has heading `psi_f_rad`, the foot has headings `psi0_rad` and
    /// `psi1_rad` at the stride's two mid-stance midpoints, and the stride is `length_m` long.
    pub fn heel_fpa_deg(
        &self,
        fpa_pdp_deg: f64,
        sgn: f64,
        psi_f_rad: f64,
        psi0_rad: f64,
        psi1_rad: f64,
        length_m: f64,
    ) -> f64 {
        let theta = sgn * fpa_pdp_deg.to_radians();
        let rot = |a: f64| {
            let (s, c) = a.sin_cos();
            let [x, y] = self.point_f_m;
            (c * x - s * y, s * x + c * y)
        };
        let (x1, y1) = rot(psi1_rad - psi_f_rad);
        let (x0, y0) = rot(psi0_rad - psi_f_rad);
        let wx = length_m * theta.cos() - (x1 - x0);
        let wy = length_m * theta.sin() - (y1 - y0);
        sgn * wy.atan2(wx).to_degrees()
    }
}

/// The PDP of one stride.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdpResult {
    pub sample: usize,
    /// Smoothed free acceleration at the PDP, foot-flat frame F, m/s².
    pub acc_f_mps2: Vector3<f64>,
    /// FPA, degrees, toe-out positive.
    pub fpa_deg: f64,
}

/// Angular acceleration of the sensor, S, rad/s²: central difference of the gyroscope (one-sided at
/// the ends of the recording).
pub fn angular_acceleration_s(gyr_s_radps: &[Vector3<f64>], rate_hz: f64, i: usize) -> Vector3<f64> {
    let n = gyr_s_radps.len();
    if n < 2 {
        return Vector3::zeros();
    }
    let lo = i.saturating_sub(1);
    let hi = (i + 1).min(n - 1);
    (gyr_s_radps[hi] - gyr_s_radps[lo]) * (rate_hz / (hi - lo) as f64)
}

/// The specific force of sample `i` carried from the sensor to the point P (`lever_s` = P → sensor in
/// S): `f_P = f_S − α × r − ω × (ω × r)`, S, m/s². α is the central difference of the gyroscope (one-sided
/// at the ends of the samples known), so sample `i + 1` must be known.
pub fn transported_specific_force_s<S: SampleSource + ?Sized>(
    sig: &S,
    i: usize,
    lever_s: &Vector3<f64>,
) -> Vector3<f64> {
    let w = sig.gyr_s(i);
    let n = sig.len_known();
    let al = if n < 2 {
        Vector3::zeros()
    } else {
        let lo = i.saturating_sub(1);
        let hi = (i + 1).min(n - 1);
        (sig.gyr_s(hi) - sig.gyr_s(lo)) * (sig.rate_hz() / (hi - lo) as f64)
    };
    sig.acc_s(i) - al.cross(lever_s) - w.cross(&w.cross(lever_s))
}

/// Working buffers for [`pdp_of_stride`].
#[derive(Debug, Clone, Default)]
pub struct PdpScratch {
    free: Vec<Vector3<f64>>,
    smooth: Vec<Vector3<f64>>,
    hann: HannScratch,
}

impl PdpScratch {
    /// The smoothed free acceleration of the last stride run, F, m/s² (sample `start..=end`).
    pub fn smoothed(&self) -> &[Vector3<f64>] {
        &self.smooth
    }
}

/// The stride's samples and stances: `a..=b` the stride, `swing_lo..swing_hi` the samples between the
/// two mid-stances.
#[derive(Debug, Clone, Copy)]
pub struct StrideSpan {
    pub a: usize,
    pub b: usize,
    pub swing_lo: usize,
    pub swing_hi: usize,
}

/// The PDP of one stride with heading `psi_rad` (the heading reset: F = Rz(−ψ)·L), toe-out sign `sgn`.
pub fn pdp_of_stride<S: SampleSource + ?Sized>(
    sig: &S,
    in_stance: &dyn Fn(usize) -> bool,
    span: StrideSpan,
    psi_rad: f64,
    sgn: f64,
    opts: &PdpOptions,
    scratch: &mut PdpScratch,
) -> Option<PdpResult> {
    let StrideSpan { a, b, swing_lo, swing_hi } = span;
    let r_fl = Rotation3::from_axis_angle(&Vector3::z_axis(), -psi_rad);
    scratch.free.clear();
    for i in a..=b {
        // Increments (DOT dv) are expressed in the sensor frame at the start of their interval.
        let q = if sig.acc_from_increments() { sig.quat_ls(i.max(1) - 1) } else { sig.quat_ls(i) };
        let f_s = match &opts.lever_s_m {
            Some(r) => transported_specific_force_s(sig, i, r),
            None => sig.acc_s(i),
        };
        let mut af = r_fl * (q * f_s);
        af.z -= opts.gravity_mps2;
        scratch.free.push(af);
    }
    if opts.drift_correction {
        let mut c = drift_acceleration_f(&scratch.free, sig.acc_from_increments(), 1.0 / sig.rate_hz());
        c.z = 0.0;
        for af in &mut scratch.free {
            *af -= c;
        }
    }
    scratch.smooth.clear();
    hann_smooth_vectors(&scratch.free, opts.hanning_len, &mut scratch.hann, &mut scratch.smooth);
    if swing_hi <= swing_lo + 1 {
        return None;
    }
    let lo = match opts.search {
        PdpSearch::SecondHalfOfSwing => swing_lo + (swing_hi - swing_lo) / 2,
        PdpSearch::FromStrideFraction(f) => (a + ((b - a) as f64 * f.clamp(0.0, 1.0)).round() as usize).max(swing_lo),
    };
    let mut best: Option<(usize, f64)> = None;
    for i in lo..swing_hi {
        if in_stance(i) {
            continue;
        }
        let ax = scratch.smooth[i - a].x;
        if best.is_none_or(|(_, bx)| ax < bx) {
            best = Some((i, ax));
        }
    }
    let (i, _) = best?;
    let acc = scratch.smooth[i - a];
    (acc.x.abs() > 1e-9).then(|| PdpResult {
        sample: i,
        acc_f_mps2: acc,
        fpa_deg: (sgn * acc.y / acc.x).atan().to_degrees(),
    })
}

/// Re-run the PDP of every stride of an estimate with `opts`, replacing its PDP fields and the
/// smoothed-acceleration trace (so what is drawn is what was used).
pub fn apply(
    sig: &InertialSignals,
    det: &StanceDetection,
    strides: &mut [Stride],
    traces: &mut Traces,
    sgn: f64,
    opts: &PdpOptions,
) {
    let mut scratch = PdpScratch::default();
    for (k, s) in strides.iter_mut().enumerate() {
        let (s0_end, s1_start) = bounding_stances(det, s.start, s.end);
        apply_to_stride(sig, &|i| det.in_stance(i), s0_end, s1_start, s, sgn, opts, &mut scratch);
        if let (Some(&o0), Some(&o1)) = (traces.offsets.get(k), traces.offsets.get(k + 1)) {
            if o1 - o0 == scratch.smooth.len() {
                traces.free_acc_smooth_f_mps2[o0..o1].copy_from_slice(&scratch.smooth);
            }
        }
    }
}

/// The corrected PDP of one stride (`s0_end`: the last sample of the stance it starts in, `s1_start` the
/// first of the stance it ends in), replacing its PDP fields and the `no-pdp` and `pdp-traj-disagree` flags; the smoothed
/// acceleration it used is left in `scratch` ([`PdpScratch::smoothed`]).
#[allow(clippy::too_many_arguments)]
pub fn apply_to_stride<S: SampleSource + ?Sized>(
    sig: &S,
    in_stance: &dyn Fn(usize) -> bool,
    s0_end: usize,
    s1_start: usize,
    s: &mut Stride,
    sgn: f64,
    opts: &PdpOptions,
    scratch: &mut PdpScratch,
) {
    let span = StrideSpan { a: s.start, b: s.end, swing_lo: s0_end.max(s.start) + 1, swing_hi: s1_start.min(s.end) };
    let psi_f = s.heading_l_deg.to_radians();
    let r = pdp_of_stride(sig, in_stance, span, psi_f, sgn, opts, scratch);
    s.pdp_sample = r.map(|r| r.sample);
    s.pdp_acc_f_mps2 = r.map(|r| r.acc_f_mps2);
    s.fpa_pdp_deg = r.map(|r| r.fpa_deg);
    if let (Some(h), Some(f)) = (&opts.heading_change, s.fpa_pdp_deg) {
        // Below 0.1 m the trajectory has no walking vector either (`no-displacement`).
        if s.stride_length_m >= 0.1 {
            let heading = |i: usize| {
                let x = sig.quat_ls(i) * h.foot_x_in_s;
                x.y.atan2(x.x)
            };
            s.fpa_pdp_deg = Some(h.heel_fpa_deg(f, sgn, psi_f, heading(s.start), heading(s.end), s.stride_length_m));
        }
    }
    set_flag(&mut s.flags, super::StrideFlag::NoPdp, r.is_none());
    let disagree = match (s.fpa_pdp_deg, s.fpa_traj_deg) {
        (Some(p), Some(t)) => super::plausibility::angle_diff_deg(p, t).abs() > opts.max_pdp_traj_diff_deg,
        _ => false,
    };
    set_flag(&mut s.flags, super::StrideFlag::PdpTrajDisagree, disagree);
}

/// Add `flag` to the sorted `flags` when `on`, remove it when not.
fn set_flag(flags: &mut Vec<super::StrideFlag>, flag: super::StrideFlag, on: bool) {
    let has = flags.contains(&flag);
    if on && !has {
        flags.push(flag);
        flags.sort();
    } else if !on && has {
        flags.retain(|f| *f != flag);
    }
}

/// The end of the stance a stride starts in and the start of the stance it ends in (samples).
fn bounding_stances(det: &StanceDetection, a: usize, b: usize) -> (usize, usize) {
    let containing = |i: usize| {
        let k = det.stances.partition_point(|s| s.start <= i);
        (k > 0 && det.stances[k - 1].contains(i)).then(|| det.stances[k - 1])
    };
    (containing(a).map_or(a, |s| s.end), containing(b).map_or(b, |s| s.start))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stride that starts and ends at rest (true acceleration: one full period of a sine along x and y,
    /// whose integral is 0) with a constant error c added to every sample: the de-drift acceleration is c,
    /// with either integration rule.
    #[test]
    fn drift_acceleration_is_the_constant_error() {
        let (m, dt) = (121, 1.0 / 60.0);
        let c = Vector3::new(0.12, -0.17, 0.05);
        let free: Vec<Vector3<f64>> = (0..m)
            .map(|i| {
                let ph = std::f64::consts::TAU * i as f64 / (m - 1) as f64;
                Vector3::new(-8.0 * ph.sin(), 2.0 * ph.sin(), 3.0 * (2.0 * ph).sin()) + c
            })
            .collect();
        let d = drift_acceleration_f(&free, false, dt);
        assert!((d - c).norm() < 1e-9, "trapezoid: {d} vs {c}");
        // The plain sum of samples 1..m leaves out sample 0, where the sine is 0: the same.
        let d = drift_acceleration_f(&free, true, dt);
        assert!((d - c).norm() < 1e-9, "increments: {d} vs {c}");
        assert_eq!(drift_acceleration_f(&free[..1], false, dt), Vector3::zeros());
    }
}
