//! What the views draw, derived from the state: per-stride optical FPA and exclusion reasons, the
//! stride rows, the live summary (Table 10.1 rows by `validate::summary`) and the drift curve (by
//! `validate::drift`), A/B parameter differences. Shared by the egui and the terminal front ends.

use super::state::{self, AppState};
use crate::estimate::{flags_to_string, Estimate, Stride, StrideFlag};
use crate::export::stride_table::{StrideRow, TrialMeta};
use crate::validate::drift::{DriftBin, DriftFit};
use crate::validate::summary::SummaryRow;
use std::sync::Arc;

/// The pinned set "A" with its estimate, when comparing.
pub fn pinned_estimate(s: &AppState) -> Option<Arc<Estimate>> {
    s.pinned.as_ref()?.estimate.clone()
}

/// The parameters in which two sets differ, `key a -> b`, every row of the parameter table
/// ([`super::param_edit::differences`]).
pub fn param_differences(a: &crate::Params, b: &crate::Params) -> Vec<String> {
    super::param_edit::differences(a, b)
}

/// The stride whose time span contains `t` (s), else the nearest by midpoint.
pub fn stride_at(strides: &[Stride], t: f64) -> Option<usize> {
    if strides.is_empty() {
        return None;
    }
    let k = strides.partition_point(|s| s.t_end_s < t);
    if k < strides.len() && strides[k].t_start_s <= t {
        return Some(k);
    }
    let mid = |s: &Stride| 0.5 * (s.t_start_s + s.t_end_s);
    let cand = [k.saturating_sub(1), k.min(strides.len() - 1)];
    cand.into_iter().min_by(|&a, &b| (mid(&strides[a]) - t).abs().total_cmp(&(mid(&strides[b]) - t).abs()))
}

/// Per-stride values the per-step view and exports share: optical FPA (deg) and exclusion reason.
pub fn per_stride_reference(s: &AppState) -> (Vec<Option<f64>>, Vec<Option<String>>) {
    match &s.results.estimate {
        Some(e) => reference_of(s, e),
        None => (Vec::new(), Vec::new()),
    }
}

/// Optical FPA (deg, toe-out positive) and exclusion reason of every stride of `e` (the current results
/// or the pinned set "A"): the estimator's flags, the validation's reason, "no optical stride" when the
/// trial has a reference but not for this stride, and the reviewer's exclusion.
pub fn reference_of(s: &AppState, e: &Estimate) -> (Vec<Option<f64>>, Vec<Option<String>>) {
    let refs = s.dataset.as_ref().and_then(|d| d.reference.clone());
    let reviewed = state::review_match(s, e).0;
    let mut opt = Vec::with_capacity(e.strides.len());
    let mut exc = Vec::with_capacity(e.strides.len());
    for (k, st) in e.strides.iter().enumerate() {
        let r = refs.as_ref().and_then(|r| state::reference_for(r, st));
        opt.push(r.and_then(|r| r.fpa_deg));
        let mut why: Vec<String> = Vec::new();
        if !st.is_clean() {
            // `recovered` is informative (validate keeps such strides): not a reason to leave one out.
            let flags: Vec<StrideFlag> = st.flags.iter().copied().filter(|f| *f != StrideFlag::Recovered).collect();
            why.push(flags_to_string(&flags));
        }
        if let Some(x) = r.and_then(|r| r.excluded.clone()) {
            why.push(x);
        }
        if refs.is_some() && r.is_none() {
            why.push("no optical stride".into());
        }
        if let Some(x) = reviewed.get(k).cloned().flatten() {
            why.push(x);
        }
        exc.push(if why.is_empty() { None } else { Some(why.join("; ")) });
    }
    (opt, exc)
}

/// The stride table of `e` on the current trial (the rows `validate` and the CSV export use), with the
/// optical FPA and the exclusion reasons of [`reference_of`] filled in.
pub fn stride_rows(s: &AppState, e: &Estimate) -> Vec<StrideRow> {
    let d = s.dataset.as_ref();
    let meta = TrialMeta {
        participant: d.map(|d| d.participant.clone()).unwrap_or_default(),
        trial: d.map(|d| d.trial.clone()).unwrap_or_default(),
        condition: d.map(|d| d.condition).unwrap_or_default(),
        source: d.map(|d| d.imu_path.display().to_string()).unwrap_or_default(),
    };
    let (opt, exc) = reference_of(s, e);
    let mut rows = StrideRow::all(&meta, e);
    for (k, r) in rows.iter_mut().enumerate() {
        r.fpa_optical_deg = opt.get(k).copied().flatten();
        r.excluded = exc.get(k).cloned().flatten().unwrap_or_default();
    }
    rows
}

/// The Table 10.1 rows of one trial's strides (`validate::summary::summarize`: n, mean difference, SD,
/// MAE, RMSE of IMU − optical over the straight strides, per calibration and method), without the pooled
/// `walking` row (for one trial it repeats the trial's own condition row).
pub fn trial_summary(rows: &[StrideRow]) -> Vec<SummaryRow> {
    let mut out = crate::validate::summary::summarize(rows);
    out.retain(|r| r.condition != "walking");
    out
}

/// The live Table 10.1 rows of an estimate on the current trial (current results or pinned "A").
pub fn live_summary(s: &AppState, e: &Estimate) -> Vec<SummaryRow> {
    trial_summary(&stride_rows(s, e))
}

/// The drift curve of one trial's strides (`validate::drift`, any condition): RMSE of IMU − optical per
/// bin of `bin_s` seconds by stride start, and the least-squares line per method (slope °/s).
pub fn trial_drift(rows: &[StrideRow], bin_s: f64) -> (Vec<DriftBin>, Vec<DriftFit>) {
    if bin_s.is_nan() || bin_s <= 0.0 {
        return (Vec::new(), Vec::new());
    }
    crate::validate::drift::drift_curve_of(rows, bin_s, None)
}

/// Bin centres (s) and RMSEs (deg) of the bins of one method.
pub fn drift_points(bins: &[DriftBin], method: &str) -> Vec<[f64; 2]> {
    bins.iter().filter(|b| b.method == method).map(|b| [0.5 * (b.bin_start_s + b.bin_end_s), b.rmse_deg]).collect()
}

/// (IMU, optical) FPA pairs (deg) of the straight strides of `rows` for `method` (`pdp` | `trajectory`).
pub fn pairs(rows: &[StrideRow], method: &str) -> Vec<(f64, f64)> {
    crate::validate::summary::pairs(rows.iter(), method)
}

/// The reasons strides are left out, counted (a stride with two reasons counts under both), most
/// frequent first. Reasons are grouped by their name: the text before a `:` or ` (` detail.
pub fn exclusion_counts(exc: &[Option<String>]) -> Vec<(String, usize)> {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for why in exc.iter().flatten() {
        let mut seen: Vec<&str> = Vec::new();
        for r in why.split(';').map(str::trim).filter(|r| !r.is_empty()) {
            let name = r.split([':', '(']).next().unwrap_or(r).trim();
            if seen.contains(&name) {
                continue;
            }
            seen.push(name);
            match counts.iter_mut().find(|(n, _)| n == name) {
                Some((_, c)) => *c += 1,
                None => counts.push((name.to_string(), 1)),
            }
        }
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    counts
}

/// What an exclusion reason means and what to try, for the common ones (estimator flags and the
/// validation's exclusions by their CSV names).
pub fn exclusion_hint(reason: &str) -> Option<&'static str> {
    Some(match reason {
        "across-gap" | "imu-gap" => {
            "the stride lost samples while the foot moved, or at the samples its FPA uses (gaps.max_lost_s)"
        }
        "invalid-samples" | "imu-invalid-samples" => "the device marked samples invalid within the stride",
        "long" | "short" => {
            "much longer/shorter than its neighbours (stance.stride_duration_ratio): standing, turns or a missed stance"
        }
        "split-stance" => "a stance was split in two (stance.merge_gap_s)",
        "no-pdp" => "no peak deceleration found (swing too short)",
        "no-displacement" => "the foot moved < 0.1 m (standing, or a wrong calibration)",
        "pdp-traj-disagree" => {
            "PDP and trajectory FPA disagree by more than plausibility allows (calibration or PDP search)"
        }
        "no optical stride" => "no optical stride matched it (outside the mocap volume or synchronisation)",
        "turning" | "before-turn" => "during or just before a turn (turn.* for the IMU, validation.turn_* for mocap)",
        "outside-walkway" => "the optical stride is outside the lab's walkway ([lab] in session.toml)",
        "reviewer" => "left out by a reviewer (review.toml)",
        _ => return None,
    })
}

/// When most strides of the current results are left out of the statistics: the headline
/// (`31 of 47 strides are left out of the statistics`) and the reasons counted (`20 long, 11 turning`).
/// `None` when at most half are left out. Both workbenches show it over their views.
pub fn exclusion_note(s: &AppState) -> Option<(String, String)> {
    let e = s.results.estimate.as_ref()?;
    let (_, exc) = reference_of(s, e);
    let n = e.strides.len();
    let n_excl = exc.iter().filter(|x| x.is_some()).count();
    if n == 0 || 2 * n_excl <= n {
        return None;
    }
    let counts = exclusion_counts(&exc);
    let text: Vec<String> = counts.iter().map(|(r, c)| format!("{c} {r}")).collect();
    let head = if n_excl == n {
        format!("All {n} strides are left out of the statistics")
    } else {
        format!("{n_excl} of {n} strides are left out of the statistics")
    };
    Some((head, format!("reasons: {}", text.join(", "))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exclusions_are_counted_by_reason_once_per_stride() {
        let exc = vec![
            Some("across-gap".to_string()),
            Some("long;across-gap; no optical stride".to_string()),
            None,
            Some("reviewer: shoe untied; outside-walkway (y > 1.50 m)".to_string()),
            Some("across-gap;across-gap".to_string()),
        ];
        let c = exclusion_counts(&exc);
        assert_eq!(c[0], ("across-gap".to_string(), 3));
        assert!(c.contains(&("reviewer".to_string(), 1)) && c.contains(&("outside-walkway".to_string(), 1)));
        assert!(c.contains(&("long".to_string(), 1)) && c.contains(&("no optical stride".to_string(), 1)));
        assert_eq!(c.iter().map(|x| x.1).sum::<usize>(), 7);
        // Every estimator flag that leaves a stride out has a hint; the informative `recovered` has none.
        use crate::estimate::StrideFlag::*;
        for f in [SplitStance, Short, Long, AcrossGap, InvalidSamples, NoPdp, NoDisplacement, PdpTrajDisagree, Turning]
        {
            assert!(exclusion_hint(f.as_str()).is_some(), "{}", f.as_str());
        }
    }
}
