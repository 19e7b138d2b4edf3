//! The 10-minute drift curve (thesis §8.3.2, Fig. 10.5): RMSE of (algorithm − optical) over all
//! participants' straight strides of the `mixed` trials in consecutive bins of `validation.drift_bin_s`
//! (by stride start, s since the first IMU sample), a least-squares line through the bin RMSEs (slope °/s),
//! and the intervals in which participants changed condition.

use super::stats;
use super::summary::{alg_fpa, METHODS};
use super::StrideRow;
use std::collections::BTreeMap;

/// One bin of `drift.csv`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DriftBin {
    pub calibration: String,
    pub method: String,
    pub bin_start_s: f64,
    pub bin_end_s: f64,
    pub n_steps: usize,
    pub n_participants: usize,
    pub rmse_deg: f64,
}

/// The line `rmse = slope·t + intercept` through the bins of one calibration × method.
#[derive(Debug, Clone, PartialEq)]
pub struct DriftFit {
    pub calibration: String,
    pub method: String,
    pub slope_deg_per_s: f64,
    pub intercept_deg: f64,
    pub r_squared: f64,
    pub n_bins: usize,
}

/// Bins and fits from the step table (condition `mixed` only).
pub fn drift_curve(steps: &[StrideRow], bin_s: f64) -> (Vec<DriftBin>, Vec<DriftFit>) {
    drift_curve_of(steps, bin_s, Some("mixed"))
}

/// Bins and fits of the steps of `condition` (every step when `None`: the workbench's drift view of
/// whatever trial is open).
pub fn drift_curve_of(steps: &[StrideRow], bin_s: f64, condition: Option<&str>) -> (Vec<DriftBin>, Vec<DriftFit>) {
    let mut bins = Vec::new();
    let mut fits = Vec::new();
    let of_cond = |s: &StrideRow| condition.is_none_or(|c| s.condition == c);
    let mut cals: Vec<&str> = steps.iter().filter(|s| of_cond(s)).map(|s| s.calibration.as_str()).collect();
    cals.sort();
    cals.dedup();
    for cal in cals {
        for method in METHODS {
            let mut acc: BTreeMap<i64, (Vec<f64>, Vec<&str>)> = BTreeMap::new();
            for s in steps.iter().filter(|s| of_cond(s) && s.calibration == cal && s.excluded.is_empty()) {
                if let (Some(a), Some(o)) = (alg_fpa(s, method), s.fpa_optical_deg) {
                    let k = (s.t_start_s / bin_s).floor() as i64;
                    let e = acc.entry(k).or_default();
                    e.0.push(a - o);
                    e.1.push(s.participant.as_str());
                }
            }
            let mut xs = Vec::new();
            let mut ys = Vec::new();
            for (k, (d, parts)) in &acc {
                let mut p = parts.clone();
                p.sort();
                p.dedup();
                let b = DriftBin {
                    calibration: cal.to_string(),
                    method: method.to_string(),
                    bin_start_s: *k as f64 * bin_s,
                    bin_end_s: (*k + 1) as f64 * bin_s,
                    n_steps: d.len(),
                    n_participants: p.len(),
                    rmse_deg: stats::rmse(d),
                };
                xs.push((b.bin_start_s + b.bin_end_s) / 2.0);
                ys.push(b.rmse_deg);
                bins.push(b);
            }
            if let Some(f) = stats::linear_fit(&xs, &ys) {
                fits.push(DriftFit {
                    calibration: cal.to_string(),
                    method: method.to_string(),
                    slope_deg_per_s: f.slope,
                    intercept_deg: f.intercept,
                    r_squared: f.r_squared,
                    n_bins: xs.len(),
                });
            }
        }
    }
    (bins, fits)
}

/// Up to `max_changes` condition-change times in one trial's optical FPA series `(t_s, fpa_deg)` (time
/// order), by binary segmentation on the squared error: a split is kept when both sides have at least
/// `min_side` strides and their means differ by more than `min_jump_deg`. Returns change times
/// (midway between the two strides around the split), sorted.
pub fn change_points(series: &[(f64, f64)], max_changes: usize, min_side: usize, min_jump_deg: f64) -> Vec<f64> {
    fn best_split(v: &[(f64, f64)], min_side: usize) -> Option<(usize, f64, f64)> {
        let n = v.len();
        if n < 2 * min_side {
            return None;
        }
        let mut pre = vec![0.0; n + 1];
        let mut pre2 = vec![0.0; n + 1];
        for (i, (_, y)) in v.iter().enumerate() {
            pre[i + 1] = pre[i] + y;
            pre2[i + 1] = pre2[i] + y * y;
        }
        let sse = |a: usize, b: usize| {
            let m = (b - a) as f64;
            let s = pre[b] - pre[a];
            pre2[b] - pre2[a] - s * s / m
        };
        let total = sse(0, n);
        let mut best: Option<(usize, f64, f64)> = None;
        for k in min_side..=n - min_side {
            let gain = total - sse(0, k) - sse(k, n);
            let jump = ((pre[n] - pre[k]) / (n - k) as f64 - pre[k] / k as f64).abs();
            if best.is_none_or(|(_, g, _)| gain > g) {
                best = Some((k, gain, jump));
            }
        }
        best
    }
    let mut segments = vec![(0usize, series.len())];
    let mut cuts = Vec::new();
    while cuts.len() < max_changes {
        let mut cand: Option<(usize, usize, f64)> = None; // (segment idx, cut, gain)
        for (si, &(a, b)) in segments.iter().enumerate() {
            if let Some((k, gain, jump)) = best_split(&series[a..b], min_side) {
                if jump > min_jump_deg && cand.is_none_or(|(_, _, g)| gain > g) {
                    cand = Some((si, a + k, gain));
                }
            }
        }
        let Some((si, cut, _)) = cand else { break };
        let (a, b) = segments.remove(si);
        segments.push((a, cut));
        segments.push((cut, b));
        cuts.push(cut);
    }
    let mut t: Vec<f64> = cuts.iter().map(|&c| (series[c - 1].0 + series[c].0) / 2.0).collect();
    t.sort_by(f64::total_cmp);
    t
}

/// Condition-change intervals across trials: all trials' change times pooled, sorted and split where
/// consecutive times are more than `gap_s` apart; each group gives one interval (min to max), s.
pub fn change_intervals(per_trial: &[Vec<f64>], gap_s: f64) -> Vec<[f64; 2]> {
    let mut t: Vec<f64> = per_trial.iter().flatten().copied().filter(|x| x.is_finite()).collect();
    t.sort_by(f64::total_cmp);
    let mut out: Vec<[f64; 2]> = Vec::new();
    for x in t {
        match out.last_mut() {
            Some(iv) if x - iv[1] <= gap_s => iv[1] = x,
            _ => out.push([x, x]),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_two_condition_changes() {
        let mut s = Vec::new();
        for i in 0..300 {
            let t = i as f64 * 2.0;
            let base = if t < 200.0 {
                6.0
            } else if t < 410.0 {
                -18.0
            } else {
                31.0
            };
            s.push((t, base + ((i * 37 % 11) as f64 - 5.0) * 0.6));
        }
        let c = change_points(&s, 2, 10, 4.0);
        assert_eq!(c.len(), 2, "{c:?}");
        assert!((c[0] - 199.0).abs() < 3.0 && (c[1] - 409.0).abs() < 3.0, "{c:?}");
        // a constant series has no change
        let flat: Vec<(f64, f64)> = (0..100).map(|i| (i as f64, 5.0 + ((i * 7 % 5) as f64 - 2.0) * 0.5)).collect();
        assert!(change_points(&flat, 2, 10, 4.0).is_empty());
        assert_eq!(
            change_intervals(&[vec![10.0, 50.0], vec![12.0, 47.0], vec![48.5]], 20.0),
            vec![[10.0, 12.0], [47.0, 50.0]]
        );
    }
}
