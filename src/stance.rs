//! Mid-stance (zero-velocity) detection, thesis §6.1 — the four conditions of Wouda et al. (2021):
//! 1. ‖a‖ within `[acc_norm_min_mps2, acc_norm_max_mps2]`;
//! 2. local variance of ‖a‖ over ±`acc_var_half_window_s` below `acc_var_max`;
//! 3. ‖ω‖ below `gyr_norm_max_dps`;
//! 4. the still run lasts at least `min_duration_s`.
//!
//! Real foot stances are short and never fully still: a stance that misses one condition merges two
//! strides into one. With `stance.recover_missed` on, [`recover_missed`] searches every stride longer than
//! `stride_duration_ratio` × the median (and whose swing is as long) for the missed mid-stance with
//! relaxed thresholds and marks what it finds [`Stance::recovered`].

use crate::params::Params;
use crate::signal::window::moving_variance_into;
use nalgebra::Vector3;

/// One detected mid-stance phase, sample indices inclusive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stance {
    pub start: usize,
    pub end: usize,
    /// Midpoint sample: where strides start and end.
    pub mid: usize,
    /// Separated from the previous stance by less than `stance.merge_gap_s` (one stance split in two).
    pub split_from_previous: bool,
    /// Found by [`recover_missed`] with relaxed thresholds inside a stride that was too long, not by the
    /// four conditions.
    pub recovered: bool,
}

impl Stance {
    pub fn len(&self) -> usize {
        self.end + 1 - self.start
    }
    pub fn is_empty(&self) -> bool {
        false
    }
    pub fn contains(&self, i: usize) -> bool {
        i >= self.start && i <= self.end
    }
}

/// Per-sample detector signals and the detected phases.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StanceDetection {
    /// ‖a‖ of the mean specific force over the last `stance.signal_mean_s` ([`trailing_mean`]), m/s².
    pub acc_norm_mps2: Vec<f64>,
    /// Local variance of ‖a‖, (m/s²)².
    pub acc_var: Vec<f64>,
    /// ‖ω‖ of the mean angular rate over the last `stance.signal_mean_s`, deg/s.
    pub gyr_norm_dps: Vec<f64>,
    /// All three per-sample conditions hold.
    pub still: Vec<bool>,
    /// Still runs of at least the minimum duration, in time order.
    pub stances: Vec<Stance>,
    /// The local-variance half window used, samples.
    pub half_window: usize,
    /// The minimum duration used, samples.
    pub min_samples: usize,
}

impl StanceDetection {
    /// Is sample `i` inside a detected mid-stance?
    pub fn in_stance(&self, i: usize) -> bool {
        // stances are sorted: binary search on start.
        let k = self.stances.partition_point(|s| s.start <= i);
        k > 0 && self.stances[k - 1].contains(i)
    }
}

/// Run the detector on specific force (m/s², any frame) and angular rate (rad/s) at `rate_hz`.
/// Samples with `valid[i] == false` never count as still.
pub fn detect(
    acc_mps2: &[Vector3<f64>],
    gyr_radps: &[Vector3<f64>],
    valid: &[bool],
    rate_hz: f64,
    params: &Params,
) -> StanceDetection {
    let mut d = StanceDetection::default();
    detect_into(acc_mps2, gyr_radps, valid, rate_hz, params, &mut d);
    d
}

/// As [`detect`], reusing `out`'s buffers.
pub fn detect_into(
    acc_mps2: &[Vector3<f64>],
    gyr_radps: &[Vector3<f64>],
    valid: &[bool],
    rate_hz: f64,
    params: &Params,
    out: &mut StanceDetection,
) {
    let p = &params.stance;
    let c = params.samples(rate_hz);
    let n = acc_mps2.len().min(gyr_radps.len());
    out.acc_norm_mps2.clear();
    out.gyr_norm_dps.clear();
    if c.signal_mean <= 1 {
        out.acc_norm_mps2.extend(acc_mps2[..n].iter().map(|a| a.norm()));
        out.gyr_norm_dps.extend(gyr_radps[..n].iter().map(|w| w.norm().to_degrees()));
    } else {
        let w = c.signal_mean;
        out.acc_norm_mps2.extend((0..n).map(|i| trailing_mean(&acc_mps2[i.saturating_sub(w - 1)..=i]).norm()));
        out.gyr_norm_dps
            .extend((0..n).map(|i| trailing_mean(&gyr_radps[i.saturating_sub(w - 1)..=i]).norm().to_degrees()));
    }
    moving_variance_into(&out.acc_norm_mps2, c.acc_var_half_window, &mut out.acc_var);
    let (acc_norm, acc_var, gyr_norm_dps) = (&out.acc_norm_mps2, &out.acc_var, &out.gyr_norm_dps);
    out.still.clear();
    out.still.extend(
        (0..n).map(|i| is_still(valid.get(i).copied().unwrap_or(true), acc_norm[i], acc_var[i], gyr_norm_dps[i], p)),
    );
    runs_into(&out.still, c.min_stance, c.merge_gap, &mut out.stances);
    out.half_window = c.acc_var_half_window;
    out.min_samples = c.min_stance;
    if p.recover_missed {
        recover_missed(out, valid, rate_hz, params);
    }
}

/// The mean of the last samples up to and including the current one (`window`: the last
/// `SampleCounts::signal_mean` samples, fewer at the start), summed oldest first. The batch detector and the
/// stream ([`crate::stream`]) both call this, so their ‖a‖ and ‖ω‖ are the same to the bit. With one sample
/// it is that sample unchanged.
pub fn trailing_mean<'a>(window: impl IntoIterator<Item = &'a Vector3<f64>>) -> Vector3<f64> {
    let mut sum = Vector3::zeros();
    let mut k = 0usize;
    for v in window {
        sum += v;
        k += 1;
    }
    if k <= 1 {
        sum
    } else {
        sum / k as f64
    }
}

/// Conditions 1–3 of one sample: valid, ‖a‖ (m/s²) within the band, the local variance of ‖a‖
/// ((m/s²)²) and ‖ω‖ (deg/s) below their limits.
pub fn is_still(
    valid: bool,
    acc_norm_mps2: f64,
    acc_var: f64,
    gyr_norm_dps: f64,
    p: &crate::params::StanceParams,
) -> bool {
    valid
        && acc_norm_mps2 >= p.acc_norm_min_mps2
        && acc_norm_mps2 <= p.acc_norm_max_mps2
        && acc_var < p.acc_var_max
        && gyr_norm_dps < p.gyr_norm_max_dps
}

fn median_usize(mut v: Vec<usize>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_unstable();
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2] as f64
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2]) as f64
    }
}

/// Stance recovery (issue 11): in every stride whose mid-stance-to-mid-stance time is longer than
/// `stride_duration_ratio` × the median and whose swing (the samples between its two stances) is longer
/// than `stride_duration_ratio` × the median swing — two strides merged because their middle stance was
/// missed, not a standing period — find the quietest window (lowest mean ‖ω‖) of `min_duration_s /
/// recovery_relax` seconds whose mean ‖ω‖, mean ‖a‖ and mean local variance meet the thresholds relaxed by
/// `recovery_relax` (‖ω‖ and variance limits × relax, the ‖a‖ band widened about its centre × relax), with
/// both new swings at least the median swing / ratio long. The window is grown while single samples meet
/// the relaxed thresholds, and inserted as a [`Stance::recovered`] stance. Repeated (up to 3 passes) for
/// strides that merged more than two. Needs ≥ 4 detected stances for the medians.
pub fn recover_missed(out: &mut StanceDetection, valid: &[bool], rate_hz: f64, params: &Params) {
    let rec = Recovery::new(params, rate_hz);
    let n = out.gyr_norm_dps.len();
    for _pass in 0..3 {
        let st = &out.stances;
        if st.len() < 4 {
            return;
        }
        let d_med = median_usize(st.windows(2).map(|x| x[1].mid - x[0].mid).collect());
        let g_med = median_usize(st.windows(2).map(|x| x[1].start - x[0].end - 1).collect());
        if d_med <= 0.0 || g_med <= 0.0 {
            return;
        }
        let (gyr, acc, var) = (&out.gyr_norm_dps, &out.acc_norm_mps2, &out.acc_var);
        let found: Vec<Stance> = st
            .windows(2)
            .filter_map(|pair| {
                rec.in_pair(
                    &pair[0],
                    &pair[1],
                    d_med,
                    g_med,
                    n,
                    |j| gyr[j],
                    |j| acc[j],
                    |j| var[j],
                    |j| valid.get(j).copied().unwrap_or(true),
                )
            })
            .collect();
        if found.is_empty() {
            return;
        }
        out.stances.extend(found);
        out.stances.sort_by_key(|s| s.start);
    }
}

/// The relaxed thresholds of [`recover_missed`] at one sample rate, and its search inside one stride.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recovery {
    /// Window length, samples.
    pub w: usize,
    /// ‖a‖ band, m/s².
    pub acc_lo_mps2: f64,
    pub acc_hi_mps2: f64,
    /// ‖ω‖ limit, deg/s.
    pub gyr_max_dps: f64,
    /// Local-variance limit, (m/s²)².
    pub var_max: f64,
    /// `stance.stride_duration_ratio`.
    pub ratio: f64,
}

impl Recovery {
    pub fn new(params: &Params, rate_hz: f64) -> Recovery {
        let p = &params.stance;
        let relax = p.recovery_relax;
        let centre = 0.5 * (p.acc_norm_min_mps2 + p.acc_norm_max_mps2);
        let half = 0.5 * (p.acc_norm_max_mps2 - p.acc_norm_min_mps2) * relax;
        Recovery {
            w: ((p.min_duration_s / relax) * rate_hz).round().max(1.0) as usize,
            acc_lo_mps2: centre - half,
            acc_hi_mps2: centre + half,
            gyr_max_dps: p.gyr_norm_max_dps * relax,
            var_max: p.acc_var_max * relax,
            ratio: p.stride_duration_ratio,
        }
    }

    /// The missed mid-stance between the consecutive stances `s0` and `s1`, given the medians of the
    /// midpoint-to-midpoint distance `d_med` and of the swing length `g_med` (samples), the signal length
    /// `n` (samples known) and the per-sample ‖ω‖ (deg/s), ‖a‖ (m/s²), local variance and validity: `None`
    /// when the stride is not too long or no window meets the relaxed thresholds ([`recover_missed`]).
    #[allow(clippy::too_many_arguments)]
    pub fn in_pair(
        &self,
        s0: &Stance,
        s1: &Stance,
        d_med: f64,
        g_med: f64,
        n: usize,
        gyr_dps: impl Fn(usize) -> f64,
        acc_norm_mps2: impl Fn(usize) -> f64,
        acc_var: impl Fn(usize) -> f64,
        valid: impl Fn(usize) -> bool,
    ) -> Option<Stance> {
        let Recovery { w, acc_lo_mps2: a_lo, acc_hi_mps2: a_hi, gyr_max_dps: gyr_max, var_max, ratio } = *self;
        let min_swing = (g_med / ratio).ceil() as usize;
        let min_half = (d_med / ratio).ceil() as usize;
        let (s0, s1) = (*s0, *s1);
        if ((s1.mid - s0.mid) as f64) <= ratio * d_med || ((s1.start - s0.end - 1) as f64) <= ratio * g_med {
            return None;
        }
        let lo = (s0.end + 1 + min_swing).max(s0.mid + min_half);
        let hi = (s1.start.saturating_sub(min_swing)).min(s1.mid.saturating_sub(min_half)).min(n);
        if hi < lo + w {
            return None;
        }
        let ok = |i: usize| -> bool {
            valid(i)
                && gyr_dps(i) < gyr_max
                && acc_norm_mps2(i) >= a_lo
                && acc_norm_mps2(i) <= a_hi
                && acc_var(i) < var_max
        };
        // Sliding sums over [i, i + w).
        let (mut sg, mut sa, mut sv) = (0.0, 0.0, 0.0);
        for j in lo..lo + w {
            sg += gyr_dps(j);
            sa += acc_norm_mps2(j);
            sv += acc_var(j);
        }
        let wf = w as f64;
        let mut best: Option<(usize, f64)> = None;
        let mut i = lo;
        loop {
            let (mg, ma, mv) = (sg / wf, sa / wf, sv / wf);
            let all_valid = (i..i + w).all(&valid);
            if mg < gyr_max && ma >= a_lo && ma <= a_hi && mv < var_max && all_valid && best.is_none_or(|(_, b)| mg < b)
            {
                best = Some((i, mg));
            }
            if i + w >= hi {
                break;
            }
            sg += gyr_dps(i + w) - gyr_dps(i);
            sa += acc_norm_mps2(i + w) - acc_norm_mps2(i);
            sv += acc_var(i + w) - acc_var(i);
            i += 1;
        }
        let (i, _) = best?;
        let (mut a, mut b) = (i, i + w - 1);
        while a > lo && ok(a - 1) {
            a -= 1;
        }
        while b + 1 < hi && ok(b + 1) {
            b += 1;
        }
        Some(Stance { start: a, end: b, mid: (a + b) / 2, split_from_previous: false, recovered: true })
    }
}

/// Runs of `true` at least `min_len` long; a run starting fewer than `merge_gap` samples after the
/// previous one is marked `split_from_previous`.
pub fn runs(still: &[bool], min_len: usize, merge_gap: usize) -> Vec<Stance> {
    let mut out = Vec::new();
    runs_into(still, min_len, merge_gap, &mut out);
    out
}

fn runs_into(still: &[bool], min_len: usize, merge_gap: usize, out: &mut Vec<Stance>) {
    out.clear();
    let mut t = RunTracker::default();
    for (i, &s) in still.iter().enumerate() {
        out.extend(t.push(i, s, min_len, merge_gap));
    }
    out.extend(t.finish(still.len(), min_len, merge_gap));
}

/// Condition 4 one sample at a time: the still runs of at least `min_len` samples, each returned when it
/// ends (by [`Self::push`] at the first sample that is not still, by [`Self::finish`] at the end of the
/// signal), marked `split_from_previous` when it starts fewer than `merge_gap` samples after the previous
/// stance ([`runs`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RunTracker {
    /// First sample of the still run in progress.
    run_start: Option<usize>,
    /// Last sample of the previous stance.
    prev_end: Option<usize>,
}

impl RunTracker {
    /// Feed sample `i` (0, 1, 2, …) and whether it is still; returns the stance that ended at `i − 1`.
    pub fn push(&mut self, i: usize, still: bool, min_len: usize, merge_gap: usize) -> Option<Stance> {
        match (still, self.run_start) {
            (true, None) => {
                self.run_start = Some(i);
                None
            }
            (false, Some(start)) => {
                self.run_start = None;
                self.close(start, i - 1, min_len, merge_gap)
            }
            _ => None,
        }
    }

    /// The signal ended after `n` samples: the stance running to its last sample, if any.
    pub fn finish(&mut self, n: usize, min_len: usize, merge_gap: usize) -> Option<Stance> {
        let start = self.run_start.take()?;
        self.close(start, n - 1, min_len, merge_gap)
    }

    /// First sample of the still run in progress.
    pub fn current_start(&self) -> Option<usize> {
        self.run_start
    }

    /// Last sample of the previous stance.
    pub fn prev_end(&self) -> Option<usize> {
        self.prev_end
    }

    fn close(&mut self, start: usize, end: usize, min_len: usize, merge_gap: usize) -> Option<Stance> {
        if end + 1 - start < min_len {
            return None;
        }
        let split = self.prev_end.is_some_and(|pe| start - pe - 1 < merge_gap);
        self.prev_end = Some(end);
        Some(Stance { start, end, mid: (start + end) / 2, split_from_previous: split, recovered: false })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stationary_signal_is_one_stance() {
        let n = 600;
        let acc = vec![Vector3::new(0.1, -0.2, 9.81); n];
        let gyr = vec![Vector3::new(0.01, 0.0, 0.0); n];
        let d = detect(&acc, &gyr, &[], 60.0, &Params::default());
        assert_eq!(d.stances.len(), 1);
        assert_eq!((d.stances[0].start, d.stances[0].end), (0, n - 1));
    }

    #[test]
    fn short_run_rejected_and_split_marked() {
        let mut s = vec![false; 60];
        for v in &mut s[5..20] {
            *v = true;
        }
        for v in &mut s[22..40] {
            *v = true;
        }
        for v in &mut s[45..48] {
            *v = true;
        }
        let r = runs(&s, 10, 6);
        assert_eq!(r.len(), 2);
        assert_eq!((r[0].start, r[0].end, r[0].mid), (5, 19, 12));
        assert!(r[1].split_from_previous);
    }

    #[test]
    fn each_condition_can_reject() {
        let p = Params::default();
        let n = 100;
        let gyr = vec![Vector3::zeros(); n];
        // |a| = 12 > 11 → never still
        let acc = vec![Vector3::new(0.0, 0.0, 12.0); n];
        assert!(detect(&acc, &gyr, &[], 60.0, &p).stances.is_empty());
        // rotating at 60 deg/s → never still
        let acc = vec![Vector3::new(0.0, 0.0, 9.8); n];
        let gyr2 = vec![Vector3::new(0.0, 0.0, 60f64.to_radians()); n];
        assert!(detect(&acc, &gyr2, &[], 60.0, &p).stances.is_empty());
        // alternating |a| 9.1 / 10.9: inside the band but local variance ≈ 0.81 < 3 → still;
        // alternating 6/14 is outside the band; 9.0/11.0 ± with jumps of 4 → var 4 > 3
        let acc3: Vec<_> = (0..n).map(|i| Vector3::new(0.0, 0.0, if i % 2 == 0 { 9.0 } else { 11.0 })).collect();
        let mut p3 = p.clone();
        p3.stance.acc_var_max = 0.5; // var of ±1 alternation ≈ 1.0
        assert!(detect(&acc3, &gyr, &[], 60.0, &p3).stances.is_empty());
        assert_eq!(detect(&acc3, &gyr, &[], 60.0, &p).stances.len(), 1);
    }
}
