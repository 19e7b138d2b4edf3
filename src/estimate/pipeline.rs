//! The estimator itself. One pass over the recording, no allocation per sample beyond the traces.

use super::{Estimate, EstimateInput, Stride, StrideFlag};
use crate::error::{Error, Result};
use crate::signal::inertial::SampleSource;
use crate::signal::window::hann_smooth_vectors;
use crate::stance::{self, Stance};
use nalgebra::{Rotation3, Vector3};

/// Run the whole estimator (thesis §6.1–6.3) on one trial.
///
/// Frames: the specific force `a_S` is rotated into the local frame by the file's orientation `q_LS`
/// and the calibration `R_FS` (`R_LF(t) = R_LS(t)·R_FS⁻¹`, the foot's orientation in L); at each stride
/// start the heading reset rotates L about z so that the foot's x axis points along x: that is the
/// foot-flat frame F of the stride (`R_F,L = Rz(−ψ₀)`). With `heading_reset = false`, ψ₀ of the first
/// stride is used for every stride, so heading drift of the orientation output is not removed.
pub fn estimate(input: EstimateInput<'_>) -> Result<Estimate> {
    let mut out = Estimate::empty();
    estimate_into(input, &mut out)?;
    Ok(out)
}

/// As [`estimate`], without the per-sample traces: [`Estimate::traces`] is left empty, everything else
/// is the same to the bit. What `fpalab analyze` needs, without the fresh memory the traces take
/// (120 bytes a sample).
pub fn estimate_strides(input: EstimateInput<'_>) -> Result<Estimate> {
    let mut out = Estimate::empty();
    estimate_impl(input, &mut out, false)?;
    Ok(out)
}

/// As [`estimate`], reusing `out`'s buffers (no allocation once warm): what the GUI calls on every
/// parameter change.
pub fn estimate_into(input: EstimateInput<'_>, out: &mut Estimate) -> Result<()> {
    estimate_impl(input, out, true)
}

/// [`estimate_into`]; `keep_traces`: keep every stride's traces (else each stride's are dropped once it
/// is computed, and [`Estimate::traces`] is left empty).
fn estimate_impl(input: EstimateInput<'_>, out: &mut Estimate, keep_traces: bool) -> Result<()> {
    let EstimateInput { signals: sig, sensor_to_foot, side, params } = input;
    params.validate()?;
    let n = sig.len();
    if n < 2 || sig.acc_s_mps2.len() != n || sig.gyr_s_radps.len() != n || sig.quat_ls.len() != n {
        return Err(Error::CannotEstimate(format!(
            "inconsistent signal lengths (time {}, acc {}, gyr {}, quat {})",
            n,
            sig.acc_s_mps2.len(),
            sig.gyr_s_radps.len(),
            sig.quat_ls.len()
        )));
    }
    let rate = sig.rate_hz;
    let setup = StrideSetup::new(rate, sensor_to_foot, side, params);
    let counts = setup.counts;
    let pdp_options = setup.pdp_options(params);
    // The corrected PDP works on the traces of every stride.
    let keep = keep_traces || pdp_options.is_some();
    let mut det = std::mem::take(&mut out.stance);
    stance::detect_into(&sig.acc_s_mps2, &sig.gyr_s_radps, &sig.valid, rate, params, &mut det);

    let stances = &det.stances;
    let n_strides = stances.len().saturating_sub(1);
    let mut strides = std::mem::take(&mut out.strides);
    strides.clear();
    strides.reserve(n_strides);
    let mut tr = std::mem::take(&mut out.traces);
    tr.clear();
    tr.offsets.push(0);
    let mut scratch = std::mem::take(&mut out.scratch);
    let psi_first =
        stances.first().map(|s| setup.heading_rad(sig, s.mid.max(s.end.saturating_sub(counts.max_stance_lead))));
    let mut durations = std::mem::take(&mut scratch.durations);
    durations.clear();
    // Every stride's traces hold its samples `a..=b`: reserve them all at once (no growth copies).
    let mut trace_len = 0;
    durations.extend(stances.windows(2).map(|w| {
        let (a, b) = setup.span(&w[0], &w[1]);
        trace_len += b + 1 - a;
        sig.time_s[b] - sig.time_s[a]
    }));
    if keep {
        tr.reserve(trace_len, n_strides);
    }
    let in_stance = |i: usize| det.in_stance(i);
    let run_strides = |ks: std::ops::Range<usize>,
                       tr: &mut super::Traces,
                       hann: &mut crate::signal::window::HannScratch,
                       strides: &mut Vec<Stride>| {
        for k in ks {
            let mut stride = compute_stride(
                sig,
                &sig.gaps,
                &setup,
                params,
                StridePair { k, s0: &stances[k], s1: &stances[k + 1], psi_first_rad: psi_first.unwrap_or(0.0) },
                &in_stance,
                tr,
                hann,
            );
            stride.flags.extend(duration_flag(&durations, k, params.stance.stride_duration_ratio));
            stride.flags.sort();
            stride.flags.dedup();
            strides.push(stride);
            if keep {
                tr.offsets.push(tr.free_acc_f_mps2.len());
            } else {
                tr.clear();
            }
        }
    };
    if n_strides >= PARALLEL_MIN_STRIDES && rayon::current_thread_index().is_some() {
        // Two halves on two threads: every stride depends on its own samples only, so the strides and
        // their traces are the same to the bit as one after the other. The second half goes to buffers
        // of its own (kept in `scratch`), then to the end of the first's. Only on a thread of a rayon
        // pool (`analyze`, `validate`): a thread outside one (the workbench's UI) never waits for a pool.
        let half = n_strides / 2;
        let mut tr2 = std::mem::take(&mut scratch.traces2);
        let mut strides2 = std::mem::take(&mut scratch.strides2);
        let mut hann2 = std::mem::take(&mut scratch.hann2);
        tr2.clear();
        tr2.offsets.push(0);
        strides2.clear();
        strides2.reserve(n_strides - half);
        rayon::join(
            || run_strides(0..half, &mut tr, &mut scratch.hann, &mut strides),
            || {
                if keep {
                    let len2: usize = (half..n_strides).map(|k| tr_span(&setup, &stances[k], &stances[k + 1])).sum();
                    tr2.reserve(len2, n_strides - half);
                }
                run_strides(half..n_strides, &mut tr2, &mut hann2, &mut strides2)
            },
        );
        if keep {
            tr.append_after(&tr2);
        }
        strides.append(&mut strides2);
        scratch.traces2 = tr2;
        scratch.strides2 = strides2;
        scratch.hann2 = hann2;
    } else {
        run_strides(0..n_strides, &mut tr, &mut scratch.hann, &mut strides);
    }
    scratch.durations = durations;
    // fpalab's additions to the thesis (each off in the thesis parameter set): the corrected PDP and
    // the published search window, turn flags, step-to-step smoothing.
    if let Some(opts) = pdp_options {
        super::pdp_corrected::apply(sig, &det, &mut strides, &mut tr, setup.sgn, &opts);
    }
    if !keep_traces {
        tr.clear();
    }
    if params.turns.detect {
        super::turns::flag(sig, &setup.foot_x_in_s, &mut strides, params);
    }
    super::turns::smooth_steps(&mut strides, params.step_smoothing_alpha);
    out.side = side;
    out.rate_hz = rate;
    out.time_s.clear();
    out.time_s.extend_from_slice(&sig.time_s);
    out.stance = det;
    out.strides = strides;
    out.traces = tr;
    out.scratch = scratch;
    out.sensor_to_foot = sensor_to_foot.clone();
    Ok(())
}

/// Below this many strides [`estimate_into`] computes them on one thread (a second costs more than it
/// saves on a short trial). Above, on two, when it runs on a rayon pool's thread.
const PARALLEL_MIN_STRIDES: usize = 64;

/// The number of samples of the stride between stances `s0` and `s1` (its traces' length).
fn tr_span(setup: &StrideSetup, s0: &Stance, s1: &Stance) -> usize {
    let (a, b) = setup.span(s0, s1);
    b + 1 - a
}

/// What every stride of a run shares: the rate-dependent sample counts, the calibration's foot axes,
/// the lever arms and the toe-out sign. Built once per trial (batch) or per stream.
#[derive(Debug, Clone, Copy)]
pub struct StrideSetup {
    pub counts: crate::params::SampleCounts,
    /// `R_SF`: foot-frame vectors into the sensor frame.
    pub r_sf: Rotation3<f64>,
    /// The foot's x axis in the sensor frame S.
    pub foot_x_in_s: Vector3<f64>,
    /// The sensor position in the foot frame F used by the lever-arm corrections, m.
    pub sensor_f_m: Vector3<f64>,
    /// Trajectory lever-arm correction: heel → sensor in S (`R_SF·r_F`), m; `None` when off.
    pub lever_s_m: Option<Vector3<f64>>,
    /// `+1` right foot, `−1` left (toe-out positive).
    pub sgn: f64,
    /// Gravity removed in F, m/s².
    pub g_mps2: f64,
    /// Sample interval, s.
    pub dt_s: f64,
}

impl StrideSetup {
    pub fn new(
        rate_hz: f64,
        sensor_to_foot: &crate::calibration::SensorToFoot,
        side: crate::model::Side,
        params: &crate::params::Params,
    ) -> Self {
        let counts = params.samples(rate_hz);
        // Foot-in-L rotation per sample is needed only inside strides; the specific force in L is
        // computed once per sample: f_L = R_LS · a_S. The foot's x axis in L at stride starts comes from
        // R_LS · R_SF · e_x.
        let r_sf = sensor_to_foot.r_fs.inverse();
        let foot_x_in_s = r_sf * Vector3::x();
        // Lever-arm correction: the heel→sensor vector in S (R_SF·r_F); R_LF(i)·r_F = R_LS(i)·(R_SF·r_F).
        // Without a known position the lever-arm corrections use the default one (analysis warns).
        let sensor_f_m = {
            let r =
                params.trajectory.sensor_position_in_foot_m.unwrap_or(crate::params::DEFAULT_SENSOR_POSITION_IN_FOOT_M);
            Vector3::new(r[0], r[1], r[2])
        };
        let lever_s_m =
            (params.trajectory.lever_arm_correction && params.method.trajectory()).then(|| r_sf * sensor_f_m);
        StrideSetup {
            counts,
            r_sf,
            foot_x_in_s,
            sensor_f_m,
            lever_s_m,
            sgn: side.sign(),
            g_mps2: params.trajectory.gravity_mps2,
            dt_s: 1.0 / rate_hz,
        }
    }

    /// The foot's heading in L at sample `i` (yaw of its x axis from east), rad.
    pub fn heading_rad<S: SampleSource + ?Sized>(&self, sig: &S, i: usize) -> f64 {
        let x_l = sig.quat_ls(i) * self.foot_x_in_s;
        x_l.y.atan2(x_l.x)
    }

    /// A stride's first and last sample between two consecutive stances: the mid-stance midpoints, but no
    /// more than `max_stance_lead` samples into a (standing) stance.
    pub fn span(&self, s0: &Stance, s1: &Stance) -> (usize, usize) {
        let lead = self.counts.max_stance_lead;
        (s0.mid.max(s0.end.saturating_sub(lead)), s1.mid.min(s1.start + lead))
    }

    /// The corrected-PDP options, `None` when the parameters ask for the thesis PDP.
    pub fn pdp_options(&self, params: &crate::params::Params) -> Option<super::pdp_corrected::PdpOptions> {
        let pp = &params.pdp;
        if !(params.method.pdp()
            && (pp.lever_arm_correction
                || pp.search_start_fraction > 0.0
                || pp.heading_change_correction
                || pp.drift_correction))
        {
            return None;
        }
        let p = pp.foot_point_m.unwrap_or(crate::params::DEFAULT_PDP_FOOT_POINT_M);
        // The point the PDP follows: the foot point when the acceleration is carried there, else the sensor.
        let point = if pp.lever_arm_correction { [p[0], p[1]] } else { [self.sensor_f_m.x, self.sensor_f_m.y] };
        Some(super::pdp_corrected::PdpOptions {
            hanning_len: self.counts.hanning_len,
            search: if params.pdp.search_start_fraction > 0.0 {
                super::pdp_corrected::PdpSearch::FromStrideFraction(params.pdp.search_start_fraction)
            } else {
                super::pdp_corrected::PdpSearch::SecondHalfOfSwing
            },
            lever_s_m: params
                .pdp
                .lever_arm_correction
                .then(|| self.r_sf * (self.sensor_f_m - Vector3::new(p[0], p[1], p[2]))),
            gravity_mps2: self.g_mps2,
            heading_change: pp
                .heading_change_correction
                .then_some(super::pdp_corrected::HeadingChange { foot_x_in_s: self.foot_x_in_s, point_f_m: point }),
            max_pdp_traj_diff_deg: params.plausibility.max_pdp_traj_diff_deg,
            drift_correction: pp.drift_correction,
        })
    }
}

/// One stride to compute: its number `k`, its two bounding stances and the heading of the first stride
/// (used for every stride when `heading_reset` is off), rad.
#[derive(Debug, Clone, Copy)]
pub struct StridePair<'a> {
    pub k: usize,
    pub s0: &'a Stance,
    pub s1: &'a Stance,
    pub psi_first_rad: f64,
}

/// One stride of the thesis estimator (§6.2–6.3) from the samples `a..=b` between two consecutive
/// stances: heading reset, free acceleration in F, velocity with the linear drift removal, position,
/// Hanning-smoothed acceleration (appended to `tr`, without an offset), the thesis PDP, the trajectory
/// FPA and every flag that needs this stride alone. The neighbour-relative duration flags
/// ([`duration_flag`]) and the post passes (corrected PDP, turns, smoothing) are added by the caller;
/// the flags are not yet sorted. `in_stance(i)` must be right for every sample of the stride.
#[allow(clippy::too_many_arguments)]
pub fn compute_stride<S: SampleSource + ?Sized>(
    sig: &S,
    gaps: &[crate::model::Gap],
    setup: &StrideSetup,
    params: &crate::params::Params,
    pair: StridePair<'_>,
    in_stance: &dyn Fn(usize) -> bool,
    tr: &mut super::Traces,
    hann: &mut crate::signal::window::HannScratch,
) -> Stride {
    let StridePair { k, s0, s1, psi_first_rad: psi_first } = pair;
    let rate = sig.rate_hz();
    let (g, dt, sgn, counts) = (setup.g_mps2, setup.dt_s, setup.sgn, setup.counts);
    let (a, b) = setup.span(s0, s1);
    let psi = stride_heading_rad(sig, setup, params, s0, a, psi_first);
    let r_fl = Rotation3::from_axis_angle(&Vector3::z_axis(), -psi);
    let base = tr.free_acc_f_mps2.len();
    push_free_acc_f(sig, &r_fl, g, a, b, &mut tr.free_acc_f_mps2);
    let increments = sig.acc_from_increments();
    let m = b + 1 - a;
    // Velocity from rest, eq. 6.5 (increments: exact strapdown sum; instantaneous specific force:
    // trapezoidal rule), then the linear drift removal of eq. 6.6–6.7.
    let mut v = Vector3::zeros();
    tr.vel_raw_f_mps.push(v);
    for i in 1..m {
        if increments {
            v += tr.free_acc_f_mps2[base + i] * dt;
        } else {
            v += (tr.free_acc_f_mps2[base + i - 1] + tr.free_acc_f_mps2[base + i]) * (0.5 * dt);
        }
        tr.vel_raw_f_mps.push(v);
    }
    let v0 = tr.vel_raw_f_mps[base];
    let vd = (tr.vel_raw_f_mps[base + m - 1] - v0) / (m - 1).max(1) as f64;
    let mut p = Vector3::zeros();
    let mut prev = Vector3::zeros();
    for i in 0..m {
        let vc = tr.vel_raw_f_mps[base + i] - v0 - vd * i as f64;
        if i > 0 {
            p += (prev + vc) * (0.5 * dt);
        }
        prev = vc;
        tr.vel_f_mps.push(vc);
        tr.pos_f_m.push(p);
    }
    // Hanning-smoothed free acceleration over the stride (edge-renormalised).
    hann_smooth_vectors(&tr.free_acc_f_mps2[base..base + m], counts.hanning_len, hann, &mut tr.free_acc_smooth_f_mps2);

    // PDP: swing = samples between the two stances; second half; strongest deceleration along x.
    let swing_lo = s0.end.max(a) + 1;
    let swing_hi = s1.start.min(b); // exclusive
    let mut flags = Vec::new();
    let (mut pdp_sample, mut pdp_acc, mut fpa_pdp) = (None, None, None);
    if params.method.pdp() {
        if let Some(p) = pdp_search(&tr.free_acc_smooth_f_mps2[base..], a, swing_lo, swing_hi, in_stance, sgn) {
            (pdp_sample, pdp_acc, fpa_pdp) = (Some(p.sample), Some(p.acc_f_mps2), Some(p.fpa_deg));
        }
        if fpa_pdp.is_none() {
            flags.push(StrideFlag::NoPdp);
        }
    }
    let end = tr.pos_f_m[base + m - 1];
    // The walking vector: the sensor's displacement, or the heel's with the lever-arm correction.
    let walk = match &setup.lever_s_m {
        Some(ls) => super::heel_walking_vector_f(&end, &r_fl, &(sig.quat_ls(a) * ls), &(sig.quat_ls(b) * ls)),
        None => end,
    };
    let len = (walk.x * walk.x + walk.y * walk.y).sqrt();
    let fpa_traj = if params.method.trajectory() {
        if len >= 0.1 {
            Some((sgn * walk.y).atan2(walk.x).to_degrees())
        } else {
            flags.push(StrideFlag::NoDisplacement);
            None
        }
    } else {
        None
    };
    if s0.recovered || s1.recovered {
        flags.push(StrideFlag::Recovered);
    }
    if s1.split_from_previous || s0.split_from_previous && k == 0 {
        flags.push(StrideFlag::SplitStance);
    }
    if super::gap_matters(gaps, a, b, pdp_sample, rate, in_stance, params) {
        flags.push(StrideFlag::AcrossGap);
    }
    if let (Some(p), Some(t)) = (fpa_pdp, fpa_traj) {
        if super::plausibility::angle_diff_deg(p, t).abs() > params.plausibility.max_pdp_traj_diff_deg {
            flags.push(StrideFlag::PdpTrajDisagree);
        }
    }
    if (a..=b).any(|i| !sig.valid(i)) {
        flags.push(StrideFlag::InvalidSamples);
    }
    Stride {
        index: k,
        start: a,
        end: b,
        t_start_s: sig.time_s(a),
        t_end_s: sig.time_s(b),
        fpa_pdp_deg: fpa_pdp,
        fpa_traj_deg: fpa_traj,
        pdp_sample,
        pdp_acc_f_mps2: pdp_acc,
        end_pos_f_m: end,
        stride_length_m: len,
        heading_l_deg: psi.to_degrees(),
        flags,
    }
}

/// The heading ψ₀ of the foot frame F of a stride starting at sample `a` in stance `s0`, rad
/// (`heading_reset` / `heading_reference`; `psi_first` when the reset is off).
fn stride_heading_rad<S: SampleSource + ?Sized>(
    sig: &S,
    setup: &StrideSetup,
    params: &crate::params::Params,
    s0: &Stance,
    a: usize,
    psi_first: f64,
) -> f64 {
    match (params.heading_reset, params.heading_reference) {
        (false, _) => psi_first,
        (true, crate::params::HeadingReference::Midpoint) => setup.heading_rad(sig, a),
        (true, crate::params::HeadingReference::StanceMean) => {
            super::turns::mean_heading_rad(s0.start..=s0.end, &|i| setup.heading_rad(sig, i))
        }
    }
}

/// Free acceleration in F (m/s², gravity `g_mps2` removed) of samples `a..=e`, appended to `out`.
/// Increments (DOT dv) are expressed in the sensor frame at the start of their interval.
fn push_free_acc_f<S: SampleSource + ?Sized>(
    sig: &S,
    r_fl: &Rotation3<f64>,
    g_mps2: f64,
    a: usize,
    e: usize,
    out: &mut Vec<Vector3<f64>>,
) {
    let q_lo = if sig.acc_from_increments() { a.max(1) - 1 } else { a };
    for i in a..=e {
        let mut af = r_fl * (sig.quat_ls(q_lo + (i - a)) * sig.acc_s(i));
        af.z -= g_mps2;
        out.push(af);
    }
}

/// The thesis PDP (§6.3.2) found in a swing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdpPoint {
    pub sample: usize,
    /// Smoothed free acceleration there, F, m/s².
    pub acc_f_mps2: Vector3<f64>,
    /// FPA, degrees, toe-out positive.
    pub fpa_deg: f64,
}

/// The strongest deceleration along x (F) in the second half of the swing `swing_lo..swing_hi`
/// (exclusive) of the smoothed free acceleration `smooth` (`smooth[0]` is sample `a`), skipping samples
/// `in_stance`; `None` when the swing is too short or the deceleration is 0.
fn pdp_search(
    smooth: &[Vector3<f64>],
    a: usize,
    swing_lo: usize,
    swing_hi: usize,
    in_stance: &dyn Fn(usize) -> bool,
    sgn: f64,
) -> Option<PdpPoint> {
    if swing_hi <= swing_lo + 1 {
        return None;
    }
    let half_lo = swing_lo + (swing_hi - swing_lo) / 2;
    let mut best: Option<(usize, f64)> = None;
    for i in half_lo..swing_hi {
        if in_stance(i) {
            continue;
        }
        let ax = smooth[i - a].x;
        if best.is_none_or(|(_, bx)| ax < bx) {
            best = Some((i, ax));
        }
    }
    let (i, _) = best?;
    let acc = smooth[i - a];
    (acc.x.abs() > 1e-9).then(|| PdpPoint {
        sample: i,
        acc_f_mps2: acc,
        fpa_deg: (sgn * acc.y / acc.x).atan().to_degrees(),
    })
}

/// The last sample [`early_pdp`] needs for the stride from stance `s0` into the stance starting at
/// `s1_start`: the swing's last sample plus the Hanning half window.
pub fn early_pdp_needs(setup: &StrideSetup, s1_start: usize) -> usize {
    s1_start - 1 + setup.counts.hanning_len.max(1) / 2
}

/// The thesis PDP of the stride from stance `s0` into the next stance, known as soon as that stance's
/// first sample `s1_start` is and the samples up to [`early_pdp_needs`] have arrived, before the stance
/// ends (a stream's early PDP). It runs [`compute_stride`]'s code on the samples `a..=e` (`a` the stride's
/// first sample, `e` = `early_pdp_needs`): the heading, the free acceleration, the Hanning smoothing
/// (edge-renormalised over `a..=e`) and the search in the second half of the swing `…s1_start`. The
/// smoothed value at a swing sample `i < s1_start` uses samples up to `i + h ≤ e`, so it equals
/// [`compute_stride`]'s (to the last bit: the same sliding sums) whenever the stride's last sample
/// `b ≥ e`; when the next stance's first half is shorter than the half window (`b < e`) the batch's
/// window is cut at `b` and the two may differ. `acc` and `smooth` are scratch buffers.
#[allow(clippy::too_many_arguments)]
pub fn early_pdp<S: SampleSource + ?Sized>(
    sig: &S,
    setup: &StrideSetup,
    params: &crate::params::Params,
    s0: &Stance,
    s1_start: usize,
    psi_first: f64,
    acc: &mut Vec<Vector3<f64>>,
    smooth: &mut Vec<Vector3<f64>>,
    hann: &mut crate::signal::window::HannScratch,
) -> Option<PdpPoint> {
    let lead = setup.counts.max_stance_lead;
    let a = s0.mid.max(s0.end.saturating_sub(lead));
    let e = early_pdp_needs(setup, s1_start);
    if e >= sig.len_known() || s1_start <= a {
        return None;
    }
    let psi = stride_heading_rad(sig, setup, params, s0, a, psi_first);
    let r_fl = Rotation3::from_axis_angle(&Vector3::z_axis(), -psi);
    acc.clear();
    smooth.clear();
    push_free_acc_f(sig, &r_fl, setup.g_mps2, a, e, acc);
    hann_smooth_vectors(acc, setup.counts.hanning_len, hann, smooth);
    let in_stance = |i: usize| s0.contains(i);
    pdp_search(smooth, a, s0.end.max(a) + 1, s1_start, &in_stance, setup.sgn)
}

/// The neighbour-relative duration flag of stride `k` ([`StrideFlag::Short`] or [`StrideFlag::Long`]):
/// its duration (s) against the median of up to 3 strides either side (`durations`, s, every stride of
/// the trial — or at least strides `k − 3 … k + 3` where they exist, as `durations[k − offset]` with the
/// first index `offset`), by the factor `ratio`. A stream knows it 3 strides after stride `k`.
pub fn duration_flag(durations: &[f64], k: usize, ratio: f64) -> Option<StrideFlag> {
    duration_flag_at(|j| durations[j], durations.len(), k, ratio)
}

/// As [`duration_flag`], with `duration(j)` for the strides `j < n` near `k` (`n` strides known).
pub fn duration_flag_at(duration: impl Fn(usize) -> f64, n: usize, k: usize, ratio: f64) -> Option<StrideFlag> {
    // Neighbour-relative duration check: median of up to 3 strides either side.
    let lo = k.saturating_sub(3);
    let hi = (k + 4).min(n);
    let mut nb = [0.0f64; 6];
    let mut cnt = 0;
    for j in (lo..hi).filter(|&j| j != k) {
        nb[cnt] = duration(j);
        cnt += 1;
    }
    if cnt == 0 {
        return None;
    }
    let nb = &mut nb[..cnt];
    nb.sort_by(f64::total_cmp);
    let med = if cnt % 2 == 1 { nb[cnt / 2] } else { 0.5 * (nb[cnt / 2 - 1] + nb[cnt / 2]) };
    let dk = duration(k);
    if dk < med / ratio {
        Some(StrideFlag::Short)
    } else if dk > med * ratio {
        Some(StrideFlag::Long)
    } else {
        None
    }
}
