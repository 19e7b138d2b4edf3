//! IMU–mocap clock synchronisation from the foot lift at the start of each trial (thesis §8.1).
//!
//! Both clocks start at different moments. Each trial starts with the participant standing still and
//! lifting the instrumented foot once. The foot's acceleration norm is computed on both sides:
//! - mocap: the sensor-cluster centroid differentiated twice, the HEE–FMV midpoint's where the cluster is
//!   not seen ([`mocap_acc_norm`]; markers already low-pass filtered);
//! - IMU: the free acceleration `‖R_LS·a_S − g·z‖`, filtered with the same zero-phase Butterworth.
//!
//! The first local maximum above `validation.sync_threshold_mps2` within `validation.sync_search_s` of
//! each file's start is the lift peak (refined to sub-sample time by a parabola through the three
//! samples around it). The offset `mocap time = IMU time + offset` is the difference of the peak times,
//! then refined by maximising the correlation of the two acceleration-norm curves over
//! `validation.sync_xcorr_window_s` around the peak (±0.15 s around the peak offset, 0.5 ms steps),
//! which uses the whole lift rather than one sample of each signal. A manual offset in the manifest
//! (`TrialSpec::sync_offset_s`) replaces all of this.

use crate::mocap::{self, FootTrack, MocapStance};
use crate::params::Params;
use crate::signal::{filter, InertialSignals};
use nalgebra::Vector3;

/// How the offset was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SyncMethod {
    /// From the manifest (`sync_offset_s`).
    Manual,
    /// First acceleration peaks only.
    Peaks,
    /// Peaks refined by cross-correlation.
    PeaksXcorr,
    /// The first-peak offset disagreed with the stances; the offset that maximises the agreement of
    /// the IMU mid-stances with the mocap stances, refined by cross-correlation ([`synchronise_checked`]).
    StancesXcorr,
}

impl SyncMethod {
    pub fn as_str(self) -> &'static str {
        match self {
            SyncMethod::Manual => "manual",
            SyncMethod::Peaks => "peaks",
            SyncMethod::PeaksXcorr => "peaks+xcorr",
            SyncMethod::StancesXcorr => "stances+xcorr",
        }
    }
}

/// Result of synchronising one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct SyncResult {
    /// mocap time = IMU time + `offset_s`, s.
    pub offset_s: f64,
    pub method: SyncMethod,
    /// Lift peak in the IMU file, s since its first sample.
    pub imu_peak_s: Option<f64>,
    /// Lift peak in the mocap file, s since its first frame.
    pub mocap_peak_s: Option<f64>,
    /// Offset from the peaks alone, s.
    pub peak_offset_s: Option<f64>,
    /// Correlation of the two curves at the chosen offset (xcorr refinement only).
    pub correlation: Option<f64>,
    /// Agreement of the IMU mid-stances with the mocap stances over the whole trial at `offset_s`
    /// ([`StanceAgreement::score`], 0–1; `None` when not checked).
    pub agreement: Option<f64>,
    /// The offset of the first-peak rule (peaks + xcorr) when the check replaced it, s.
    pub first_peak_offset_s: Option<f64>,
    /// The agreement at the first-peak offset when the check replaced it.
    pub first_peak_agreement: Option<f64>,
    /// Why the trial is not used: the agreement stayed below `validation.sync_min_agreement`.
    pub excluded: Option<String>,
    /// What the check found that a reader should know (a manual offset that disagrees, too few stances).
    pub warning: Option<String>,
}

impl SyncResult {
    /// An offset found by `method` with nothing else known yet (no peaks, no correlation, not checked).
    fn bare(offset_s: f64, method: SyncMethod) -> SyncResult {
        SyncResult {
            offset_s,
            method,
            imu_peak_s: None,
            mocap_peak_s: None,
            peak_offset_s: None,
            correlation: None,
            agreement: None,
            first_peak_offset_s: None,
            first_peak_agreement: None,
            excluded: None,
            warning: None,
        }
    }
}

/// IMU free-acceleration norm per sample, m/s²: each component of `R_LS·a_S − g·z` zero-phase filtered
/// like the markers, then the norm (the same order as on the mocap side: filter, differentiate, norm).
pub fn imu_acc_norm(sig: &InertialSignals, params: &Params) -> Vec<f64> {
    imu_acc_norm_prefix(sig, params, sig.len())
}

/// [`imu_acc_norm`] of the first `n` samples only (the filter sees only those samples).
fn imu_acc_norm_prefix(sig: &InertialSignals, params: &Params, n: usize) -> Vec<f64> {
    let g = params.trajectory.gravity_mps2;
    let free: Vec<Vector3<f64>> =
        sig.quat_ls.iter().zip(&sig.acc_s_mps2).take(n).map(|(q, a)| q * a - Vector3::new(0.0, 0.0, g)).collect();
    let v = &params.validation;
    let Some(tf) = filter::butter_lowpass(v.butterworth_order, v.lowpass_cutoff_hz, sig.rate_hz) else {
        return free.iter().map(|a| a.norm()).collect();
    };
    let c: Vec<Vec<f64>> =
        (0..3).map(|k| filter::filtfilt(&tf, &free.iter().map(|a| a[k]).collect::<Vec<_>>())).collect();
    (0..free.len()).map(|i| (c[0][i].powi(2) + c[1][i].powi(2) + c[2][i].powi(2)).sqrt()).collect()
}

/// Mocap foot acceleration norm over the first `n` frames, m/s²: the sensor-cluster centroid (closest
/// to the IMU) differentiated twice where it is seen on three consecutive frames, else the HEE–FMV
/// midpoint's. Each value comes from one point only: a centre that switched between the two points at a
/// cluster-marker gap would jump by centimetres from one frame to the next, and that jump, differentiated
/// twice, is a spike of hundreds of m/s² taken for the lift.
pub fn mocap_acc_norm(track: &FootTrack, n: usize) -> Vec<Option<f64>> {
    let n = n.min(track.len());
    let cluster: Vec<Option<Vector3<f64>>> = (0..n).map(|i| track.cluster_m.get(i).copied().flatten()).collect();
    let mid: Vec<Option<Vector3<f64>>> = (0..n)
        .map(|i| match (track.heel_m[i], track.fmv_m[i]) {
            (Some(h), Some(f)) => Some((h + f) / 2.0),
            _ => None,
        })
        .collect();
    let a = mocap::acceleration_norm_mps2(&cluster, track.rate_hz);
    let b = mocap::acceleration_norm_mps2(&mid, track.rate_hz);
    a.into_iter().zip(b).map(|(a, b)| a.or(b)).collect()
}

/// How much of each recording [`synchronise`] looks at, s from its start: the peak search, the
/// cross-correlation window with its ±0.15 s lags, and 4 s more so that the zero-phase filter's end
/// transient (a 7 Hz Butterworth decays by e⁻⁵⁰ in 3 s) cannot reach the samples used. Computing the
/// accelerations of this prefix only gives the same offset as the whole file, at a fraction of the cost
/// on a 10-minute trial.
pub fn sync_span_s(params: &Params) -> f64 {
    let v = &params.validation;
    v.sync_search_s + v.sync_xcorr_window_s.max(0.0) + 4.0
}

/// Time of the first local maximum above `threshold` within `[0, search_s]`, refined by a parabola;
/// `values[i]` is at `times[i]` (uniform spacing `1/rate_hz`).
pub fn first_peak_s(times: &[f64], values: &[Option<f64>], threshold: f64, search_s: f64, rate_hz: f64) -> Option<f64> {
    let n = values.len().min(times.len());
    let t0 = *times.first()?;
    let mut i =
        (0..n).take_while(|&i| times[i] - t0 <= search_s).find(|&i| values[i].is_some_and(|v| v > threshold))?;
    while i + 1 < n {
        match (values[i], values[i + 1]) {
            (Some(a), Some(b)) if b >= a => i += 1,
            _ => break,
        }
    }
    let mut t = times[i];
    if i > 0 && i + 1 < n {
        if let (Some(a), Some(b), Some(c)) = (values[i - 1], values[i], values[i + 1]) {
            let den = a - 2.0 * b + c;
            if den < 0.0 {
                let d = (0.5 * (a - c) / den).clamp(-0.5, 0.5);
                t += d / rate_hz;
            }
        }
    }
    Some(t)
}

/// Linear interpolation of a gappy uniformly sampled signal at time `t_s`.
fn interp(values: &[Option<f64>], rate_hz: f64, t_s: f64) -> Option<f64> {
    let f = t_s * rate_hz;
    if f < 0.0 {
        return None;
    }
    let i = f.floor() as usize;
    let w = f - i as f64;
    let a = values.get(i).copied().flatten()?;
    if w == 0.0 {
        return Some(a);
    }
    let b = values.get(i + 1).copied().flatten()?;
    Some(a + (b - a) * w)
}

fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len();
    if n < 3 {
        return None;
    }
    let (ma, mb) = (a.iter().sum::<f64>() / n as f64, b.iter().sum::<f64>() / n as f64);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    (saa > 0.0 && sbb > 0.0).then(|| sab / (saa * sbb).sqrt())
}

/// Synchronise one trial. `manual` (the manifest's `sync_offset_s`) wins when given.
///
/// `imu_time_shift_s` is added to the IMU sample times before the peaks are compared: accelerations
/// derived from velocity increments (`a = dv/dt`, DOT custom mode 4) are the mean over the interval
/// *ending* at the sample, i.e. centred half a sample earlier, so pass `−0.5/rate` for those and 0 for
/// files with instantaneous `Acc` columns (see [`imu_time_shift_s`]).
pub fn synchronise(
    sig: &InertialSignals,
    track: &FootTrack,
    params: &Params,
    manual: Option<f64>,
    imu_time_shift_s: f64,
) -> Result<SyncResult, String> {
    if let Some(off) = manual {
        return Ok(SyncResult::bare(off, SyncMethod::Manual));
    }
    let v = &params.validation;
    let span_s = sync_span_s(params);
    let n_imu = ((span_s * sig.rate_hz).ceil() as usize).min(sig.len());
    let n_moc = ((span_s * track.rate_hz).ceil() as usize).min(track.len());
    let imu = imu_acc_norm_prefix(sig, params, n_imu);
    let imu_opt: Vec<Option<f64>> = imu.iter().map(|x| Some(*x)).collect();
    let moc = mocap_acc_norm(track, n_moc);
    let imu_t: Vec<f64> = sig.time_s.iter().take(n_imu).map(|t| t + imu_time_shift_s).collect();
    let ti = first_peak_s(&imu_t, &imu_opt, v.sync_threshold_mps2, v.sync_search_s, sig.rate_hz).ok_or_else(|| {
        format!(
            "no IMU acceleration peak above {} m/s² in the first {} s (no foot lift to synchronise on; set sync_offset_s)",
            v.sync_threshold_mps2, v.sync_search_s
        )
    })?;
    let tm = first_peak_s(&track.time_s, &moc, v.sync_threshold_mps2, v.sync_search_s, track.rate_hz).ok_or_else(|| {
        format!(
            "no mocap foot acceleration peak above {} m/s² in the first {} s (no foot lift to synchronise on; set sync_offset_s)",
            v.sync_threshold_mps2, v.sync_search_s
        )
    })?;
    let coarse = tm - ti;
    let mut out = SyncResult {
        imu_peak_s: Some(ti),
        mocap_peak_s: Some(tm),
        peak_offset_s: Some(coarse),
        ..SyncResult::bare(coarse, SyncMethod::Peaks)
    };
    if v.sync_xcorr_window_s > 0.0 {
        let lo = ti - 0.25 * v.sync_xcorr_window_s;
        let hi = ti + 0.75 * v.sync_xcorr_window_s;
        let idx: Vec<usize> = (0..imu_t.len()).filter(|&k| imu_t[k] >= lo && imu_t[k] <= hi).collect();
        let mut best: Option<(f64, f64)> = None;
        let steps = 600; // ±0.15 s in 0.5 ms steps
        for s in 0..=steps {
            let lag = coarse - 0.15 + 0.3 * s as f64 / steps as f64;
            let mut a = Vec::with_capacity(idx.len());
            let mut b = Vec::with_capacity(idx.len());
            for &k in &idx {
                if let Some(m) = interp(&moc, track.rate_hz, imu_t[k] + lag) {
                    a.push(imu[k]);
                    b.push(m);
                }
            }
            if a.len() * 10 < idx.len() * 9 {
                continue;
            }
            if let Some(r) = pearson(&a, &b) {
                if best.is_none_or(|(_, br)| r > br) {
                    best = Some((lag, r));
                }
            }
        }
        if let Some((lag, r)) = best {
            out.offset_s = lag;
            out.correlation = Some(r);
            out.method = SyncMethod::PeaksXcorr;
        }
    }
    Ok(out)
}

/// How well an offset puts the IMU mid-stances into the mocap foot-flat phases ([`stance_agreement`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StanceAgreement {
    /// IMU mid-stances compared: all but those on a mocap frame where heel or FMV is not seen (an
    /// occlusion says nothing about the offset). One that falls outside the mocap recording counts.
    pub n_imu: usize,
    /// Of those, the ones inside a mocap stance.
    pub n_imu_in_stance: usize,
    /// Mocap stances (all of the trial).
    pub n_mocap: usize,
    /// Of those, the ones that contain an IMU mid-stance.
    pub n_mocap_hit: usize,
}

impl StanceAgreement {
    /// The smaller of the two shares (IMU mid-stances inside a mocap stance; mocap stances holding an
    /// IMU mid-stance), 0–1; 0 when either side has nothing to compare. Both shares are needed, over
    /// the whole of both recordings: with only the first, an offset that puts every mid-stance into the
    /// long standing phase at one end would score well; with only the second, one that puts a few
    /// mid-stances into a few stances and the rest outside the recording would.
    pub fn score(&self) -> f64 {
        if self.n_imu == 0 || self.n_mocap == 0 {
            return 0.0;
        }
        (self.n_imu_in_stance as f64 / self.n_imu as f64).min(self.n_mocap_hit as f64 / self.n_mocap as f64)
    }
}

/// The agreement of the IMU mid-stances `imu_mid_s` (s since the IMU file's first sample) with the
/// mocap `stances` of `track` when mocap time = IMU time + `offset_s`, over the whole trial.
pub fn stance_agreement(
    imu_mid_s: &[f64],
    offset_s: f64,
    track: &FootTrack,
    stances: &[MocapStance],
) -> StanceAgreement {
    let mut a = StanceAgreement { n_mocap: stances.len(), ..Default::default() };
    let mut hit = vec![false; stances.len()];
    for &t in imu_mid_s {
        let Some(f) = track.frame_at(t + offset_s) else {
            a.n_imu += 1;
            continue;
        };
        if track.heel_m[f].is_none() || track.fmv_m[f].is_none() {
            continue;
        }
        a.n_imu += 1;
        let k = stances.partition_point(|s| s.start <= f);
        if k > 0 && stances[k - 1].contains(f) {
            a.n_imu_in_stance += 1;
            hit[k - 1] = true;
        }
    }
    a.n_mocap_hit = hit.iter().filter(|&&h| h).count();
    a
}

/// Times of every local maximum above `threshold` within `[0, search_s]` (not refined), s.
fn all_peaks_s(times: &[f64], values: &[Option<f64>], threshold: f64, search_s: f64) -> Vec<f64> {
    let n = values.len().min(times.len());
    let Some(&t0) = times.first() else { return Vec::new() };
    let mut out = Vec::new();
    for i in 1..n.saturating_sub(1) {
        if times[i] - t0 > search_s {
            break;
        }
        if let (Some(a), Some(b), Some(c)) = (values[i - 1], values[i], values[i + 1]) {
            if b > threshold && b > a && b >= c {
                out.push(times[i]);
            }
        }
    }
    out
}

/// The lag in `[lo, hi]` (0.5 ms steps) that maximises the correlation of the IMU and mocap
/// acceleration norms over all IMU samples `idx`; `None` when fewer than half of them have a mocap
/// value at some lag or the curves are flat.
fn best_lag(
    imu: &[f64],
    imu_t: &[f64],
    idx: &[usize],
    moc: &[Option<f64>],
    moc_rate_hz: f64,
    lo: f64,
    hi: f64,
) -> Option<(f64, f64)> {
    let steps = (((hi - lo) / 0.0005).ceil() as usize).max(1);
    let mut best: Option<(f64, f64)> = None;
    for s in 0..=steps {
        let lag = lo + (hi - lo) * s as f64 / steps as f64;
        let mut a = Vec::with_capacity(idx.len());
        let mut b = Vec::with_capacity(idx.len());
        for &k in idx {
            if let Some(m) = interp(moc, moc_rate_hz, imu_t[k] + lag) {
                a.push(imu[k]);
                b.push(m);
            }
        }
        if a.len() * 2 < idx.len() {
            continue;
        }
        if let Some(r) = pearson(&a, &b) {
            if best.is_none_or(|(_, br)| r > br) {
                best = Some((lag, r));
            }
        }
    }
    best
}

/// Fewer IMU mid-stances than this on tracked mocap frames: the offset cannot be checked.
pub const MIN_STANCES_TO_CHECK: usize = 5;

/// [`synchronise`], then the check of the offset against the whole trial (issue 11, item 8).
///
/// The first-peak rule is fragile: a gentle lift that one system sees above
/// `sync_threshold_mps2` and the other not (noise, marker filtering) gives an offset that is off by
/// the time to the next movement (a weight shift, a step). So every offset is checked by the agreement
/// of the IMU mid-stances (`imu_mid_s`, IMU clock) with the mocap foot-flat phases (`stances`) over the
/// whole trial ([`stance_agreement`]), computed for every offset within `validation.sync_check_window_s`
/// of the first-peak offset (10 ms steps) and within ±0.5 s of the offset of every pair of acceleration
/// peaks (IMU, mocap) in the first `sync_search_s`. When another offset agrees better than the
/// first-peak one by more than one stance, the offsets that agree best (within one stance) around the
/// best one are searched for the cross-correlation maximum of the two acceleration norms over the
/// whole synchronisation span (the walking's heel strikes and swings, not only the lift); that offset
/// replaces the first-peak one ([`SyncMethod::StancesXcorr`]). A trial whose agreement stays below
/// `validation.sync_min_agreement` is excluded (`SyncResult::excluded`). A manual offset
/// (`sync_offset_s`) is checked too, but only warned about.
#[allow(clippy::too_many_arguments)]
pub fn synchronise_checked(
    sig: &InertialSignals,
    track: &FootTrack,
    params: &Params,
    manual: Option<f64>,
    imu_time_shift_s: f64,
    imu_mid_s: &[f64],
    stances: &[MocapStance],
) -> Result<SyncResult, String> {
    let v = &params.validation;
    let first = synchronise(sig, track, params, manual, imu_time_shift_s);
    let score_at = |off: f64| stance_agreement(imu_mid_s, off, track, stances);
    let mut out = match first {
        Ok(r) => r,
        Err(e) if manual.is_some() => return Err(e),
        // No lift found: the search below may still find the offset from the stances.
        Err(e) => {
            let r = SyncResult { excluded: Some(e), ..SyncResult::bare(0.0, SyncMethod::Peaks) };
            if v.sync_check_window_s <= 0.0 {
                return Err(r.excluded.unwrap_or_default());
            }
            r
        }
    };
    let a0 = score_at(out.offset_s);
    if a0.n_imu < MIN_STANCES_TO_CHECK && out.excluded.is_none() {
        out.agreement = (a0.n_imu > 0).then(|| a0.score());
        out.warning = Some(format!(
            "offset not checked: only {} IMU mid-stances fall on tracked mocap frames (fewer than {MIN_STANCES_TO_CHECK})",
            a0.n_imu
        ));
        return Ok(out);
    }
    let s0 = if out.excluded.is_some() { 0.0 } else { a0.score() };
    out.agreement = Some(s0);
    let describe = |a: &StanceAgreement| {
        format!(
            "{} of {} IMU mid-stances inside a mocap stance, {} of {} mocap stances hit",
            a.n_imu_in_stance, a.n_imu, a.n_mocap_hit, a.n_mocap
        )
    };
    if manual.is_some() {
        if s0 < v.sync_min_agreement {
            out.warning = Some(format!(
                "the manual sync_offset_s {:.4} s agrees poorly with the stances ({:.2} < sync_min_agreement {}: {}); check it",
                out.offset_s,
                s0,
                v.sync_min_agreement,
                describe(&a0)
            ));
        }
        return Ok(out);
    }
    if v.sync_check_window_s > 0.0 {
        // Candidate offsets on a 10 ms lattice.
        const STEP_S: f64 = 0.01;
        let mut ks: Vec<i64> = Vec::new();
        let mut span = |c: f64, w: f64| {
            let (lo, hi) = (((c - w) / STEP_S).floor() as i64, ((c + w) / STEP_S).ceil() as i64);
            ks.extend(lo..=hi);
        };
        if out.excluded.is_none() {
            span(out.offset_s, v.sync_check_window_s);
        }
        let span_s = sync_span_s(params);
        let n_imu = ((span_s * sig.rate_hz).ceil() as usize).min(sig.len());
        let n_moc = ((span_s * track.rate_hz).ceil() as usize).min(track.len());
        let imu = imu_acc_norm_prefix(sig, params, n_imu);
        let imu_opt: Vec<Option<f64>> = imu.iter().map(|x| Some(*x)).collect();
        let moc = mocap_acc_norm(track, n_moc);
        let imu_t: Vec<f64> = sig.time_s.iter().take(n_imu).map(|t| t + imu_time_shift_s).collect();
        let pi = all_peaks_s(&imu_t, &imu_opt, v.sync_threshold_mps2, v.sync_search_s);
        let pm = all_peaks_s(&track.time_s, &moc, v.sync_threshold_mps2, v.sync_search_s);
        // at most 30 peaks a side (the first ones): 900 pairs × 101 offsets
        for a in pi.iter().take(30) {
            for b in pm.iter().take(30) {
                span(b - a, 0.5);
            }
        }
        ks.sort_unstable();
        ks.dedup();
        let scores: Vec<(i64, f64)> = ks.iter().map(|&k| (k, score_at(k as f64 * STEP_S).score())).collect();
        let tol = 1.0 / a0.n_imu.max(1) as f64 + 1e-9;
        let best = scores.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
        if let Some((kbest, smax)) = best {
            // Replace the first-peak offset only by one that is far from it (beyond the ±0.3 s of one
            // foot-flat phase): near it, the lift's cross-correlation is the more precise of the two.
            let far = out.excluded.is_some() || (kbest as f64 * STEP_S - out.offset_s).abs() > 0.3;
            if smax > s0 + tol && far {
                // The run of lattice offsets around the best one that agree within one stance.
                let pos = scores.iter().position(|&(k, _)| k == kbest).unwrap_or(0);
                let good = |i: usize| scores[i].1 >= smax - tol;
                let (mut lo, mut hi) = (pos, pos);
                while lo > 0 && scores[lo - 1].0 == scores[lo].0 - 1 && good(lo - 1) {
                    lo -= 1;
                }
                while hi + 1 < scores.len() && scores[hi + 1].0 == scores[hi].0 + 1 && good(hi + 1) {
                    hi += 1;
                }
                let centre = 0.5 * (scores[lo].0 + scores[hi].0) as f64 * STEP_S;
                // never wider than ±0.3 s (well below a stride: the correlation of walking repeats
                // every stride) around the run's centre
                let half = (0.5 * (scores[hi].0 - scores[lo].0) as f64 * STEP_S + STEP_S).min(0.3);
                let t_end = imu_t.last().copied().unwrap_or(0.0) - 4.0;
                let idx: Vec<usize> = (0..imu_t.len()).filter(|&k| imu_t[k] <= t_end).collect();
                // A pair of acceleration peaks whose offset lies in the run: refine it as the first-peak
                // rule does (lift window, ±0.15 s); else correlate over the whole span within the run.
                let pair = pi
                    .iter()
                    .flat_map(|a| pm.iter().map(move |b| (*a, b - a)))
                    .find(|(_, o)| (o - centre).abs() <= half);
                let refined = pair.and_then(|(ti, o)| {
                    let lo = ti - 0.25 * v.sync_xcorr_window_s;
                    let hi = ti + 0.75 * v.sync_xcorr_window_s;
                    let w: Vec<usize> = (0..imu_t.len()).filter(|&k| imu_t[k] >= lo && imu_t[k] <= hi).collect();
                    best_lag(&imu, &imu_t, &w, &moc, track.rate_hz, o - 0.15, o + 0.15)
                });
                let (off, r) = match refined
                    .or_else(|| best_lag(&imu, &imu_t, &idx, &moc, track.rate_hz, centre - half, centre + half))
                {
                    Some((lag, r)) => (lag, Some(r)),
                    None => (centre, None),
                };
                if out.excluded.is_none() {
                    out.first_peak_offset_s = Some(out.offset_s);
                    out.first_peak_agreement = Some(s0);
                }
                let a1 = score_at(off);
                out.offset_s = off;
                out.correlation = r;
                out.method = SyncMethod::StancesXcorr;
                out.agreement = Some(a1.score());
                out.excluded = None;
                if a1.score() < v.sync_min_agreement {
                    out.excluded = Some(format!(
                        "sync not verified: the best offset {off:.4} s agrees with the stances {:.2} < sync_min_agreement {} ({})",
                        a1.score(),
                        v.sync_min_agreement,
                        describe(&a1)
                    ));
                }
                return Ok(out);
            }
        }
    }
    if out.excluded.is_none() && s0 < v.sync_min_agreement {
        out.excluded = Some(format!(
            "sync not verified: the offset {:.4} s agrees with the stances {s0:.2} < sync_min_agreement {} ({})",
            out.offset_s,
            v.sync_min_agreement,
            describe(&a0)
        ));
    }
    match (&out.excluded, out.imu_peak_s) {
        // no lift found and nothing better: the error as before
        (Some(e), None) => Err(e.clone()),
        _ => Ok(out),
    }
}

/// The time shift [`synchronise`] needs for a trial's signals: `−0.5/rate` when the accelerations come
/// from velocity increments (`InertialSignals::acc_from_increments`), else 0.
pub fn imu_time_shift_s(sig: &InertialSignals) -> f64 {
    if sig.acc_from_increments && sig.rate_hz > 0.0 {
        -0.5 / sig.rate_hz
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A gap in a cluster marker before the lift must not look like a lift: the centre may not switch
    /// between the cluster centroid and the HEE–FMV midpoint (5 cm apart here) inside one difference.
    #[test]
    fn cluster_gap_is_not_a_lift() {
        let rate = 100.0;
        let n = 1500;
        let lift = |t: f64| {
            if (8.0..=8.8).contains(&t) {
                0.04 * (1.0 - (std::f64::consts::TAU * (t - 8.0) / 0.8).cos())
            } else {
                0.0
            }
        };
        let time_s: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
        let heel_m: Vec<Option<Vector3<f64>>> =
            time_s.iter().map(|&t| Some(Vector3::new(0.0, 0.0, 0.05 + lift(t)))).collect();
        let fmv_m: Vec<Option<Vector3<f64>>> =
            time_s.iter().map(|&t| Some(Vector3::new(0.2, 0.0, 0.05 + lift(t)))).collect();
        let cluster_m: Vec<Option<Vector3<f64>>> =
            (0..n).map(|i| (!(300..330).contains(&i)).then(|| Vector3::new(0.1, 0.0, 0.1 + lift(time_s[i])))).collect();
        let track = FootTrack { rate_hz: rate, time_s: time_s.clone(), heel_m, fmv_m, cluster_m };
        let moc = mocap_acc_norm(&track, n);
        let t = first_peak_s(&time_s, &moc, 2.0, 20.0, rate).unwrap();
        assert!((7.95..8.9).contains(&t), "lift found at {t} s");
        // the old centre (cluster, else midpoint, frame by frame) took the gap for the lift
        let old = mocap::acceleration_norm_mps2(&track.centre_m(), rate);
        assert!(first_peak_s(&time_s, &old, 2.0, 20.0, rate).unwrap() < 3.5);
    }

    #[test]
    fn parabolic_peak_is_sub_sample() {
        let rate = 100.0;
        let times: Vec<f64> = (0..300).map(|i| i as f64 / rate).collect();
        let peak = 1.2345;
        let vals: Vec<Option<f64>> = times.iter().map(|t| Some(5.0 * (-(t - peak).powi(2) / 0.005).exp())).collect();
        let t = first_peak_s(&times, &vals, 2.0, 20.0, rate).unwrap();
        assert!((t - peak).abs() < 1e-3, "{t}");
        assert!(first_peak_s(&times, &vals, 6.0, 20.0, rate).is_none());
        assert!(first_peak_s(&times, &vals, 2.0, 1.0, rate).is_none());
    }
}
