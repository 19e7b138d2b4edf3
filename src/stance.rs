//! Mid-stance (zero-velocity) detection, thesis §6.1 — the four conditions of Wouda et al. (2021):
//! 1. ‖a‖ within `[acc_norm_min_mps2, acc_norm_max_mps2]`;
//! 2. local variance of ‖a‖ over ±`acc_var_half_window_s` below `acc_var_max`;
//! 3. ‖ω‖ below `gyr_norm_max_dps`;
//! 4. the still run lasts at least `min_duration_s`.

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
    /// ‖a‖, m/s².
    pub acc_norm_mps2: Vec<f64>,
    /// Local variance of ‖a‖, (m/s²)².
    pub acc_var: Vec<f64>,
    /// ‖ω‖, deg/s.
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
    out.acc_norm_mps2.extend(acc_mps2[..n].iter().map(|a| a.norm()));
    out.gyr_norm_dps.clear();
    out.gyr_norm_dps.extend(gyr_radps[..n].iter().map(|w| w.norm().to_degrees()));
    moving_variance_into(&out.acc_norm_mps2, c.acc_var_half_window, &mut out.acc_var);
    let (acc_norm, acc_var, gyr_norm_dps) = (&out.acc_norm_mps2, &out.acc_var, &out.gyr_norm_dps);
    out.still.clear();
    out.still.extend((0..n).map(|i| {
        valid.get(i).copied().unwrap_or(true)
            && acc_norm[i] >= p.acc_norm_min_mps2
            && acc_norm[i] <= p.acc_norm_max_mps2
            && acc_var[i] < p.acc_var_max
            && gyr_norm_dps[i] < p.gyr_norm_max_dps
    }));
    runs_into(&out.still, c.min_stance, c.merge_gap, &mut out.stances);
    out.half_window = c.acc_var_half_window;
    out.min_samples = c.min_stance;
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
    let mut i = 0;
    let n = still.len();
    while i < n {
        if !still[i] {
            i += 1;
            continue;
        }
        let start = i;
        while i < n && still[i] {
            i += 1;
        }
        let end = i - 1;
        if end + 1 - start >= min_len {
            let split = out.last().is_some_and(|prev| start - prev.end - 1 < merge_gap);
            out.push(Stance { start, end, mid: (start + end) / 2, split_from_previous: split });
        }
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
