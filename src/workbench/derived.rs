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
        // A recovered stride is a clean one (`Stride::is_clean`); the other flags grey it.
        let flags: Vec<StrideFlag> = st.flags.iter().copied().filter(|f| *f != StrideFlag::Recovered).collect();
        if !flags.is_empty() {
            why.push(flags_to_string(&flags));
        }
        // The validation's reasons, less the ones that repeat the stride's own flags, under another name or
        // the same (the validation's `turning` beside the IMU's `turning` flag read "turning; turning").
        let repeats = crate::validate::matching::flag_exclusions(&flags);
        if let Some(x) = r.and_then(|r| r.excluded.as_deref()) {
            let rest: Vec<&str> = x
                .split(';')
                .filter(|w| !w.is_empty() && !repeats.iter().any(|e| e.as_str() == *w))
                .filter(|w| !flags.iter().any(|f| f.as_str() == *w))
                .collect();
            if !rest.is_empty() {
                why.push(rest.join(";"));
            }
        }
        // While a new validation is on its way the reference may not cover a changed stride yet: no
        // reason then (the stride is drawn as it is, the view says the reference is updating).
        if refs.is_some() && r.is_none() && !s.reference_pending {
            why.push("no optical stride".into());
        }
        if let Some(x) = reviewed.get(k).cloned().flatten() {
            why.push(x);
        }
        exc.push(if why.is_empty() { None } else { Some(why.join("; ")) });
    }
    (opt, exc)
}

/// Why each stride of `e` is left out of the statistics, by `fpalab validate`'s rule (`steps.csv`'s
/// `excluded`): the validation's reasons for the optical stride it matches, the exclusions the stride's
/// own flags give (`validate::matching::flag_exclusions`: across-gap and invalid samples; short, long,
/// no-pdp … stay in, as in `validate`), `no-optical-stride` when the trial has a reference that does not
/// cover it, and the reviewer's exclusion. Empty = used.
pub fn statistics_exclusions(s: &AppState, e: &Estimate) -> Vec<String> {
    use crate::validate::matching::{flag_exclusions, Exclusion};
    let refs = s.dataset.as_ref().and_then(|d| d.reference.clone());
    let reviewed = state::review_match(s, e).0;
    let from_flags = [Exclusion::ImuGap.as_str(), Exclusion::ImuInvalidSamples.as_str()];
    e.strides
        .iter()
        .enumerate()
        .map(|(k, st)| {
            let r = refs.as_ref().and_then(|r| state::reference_for(r, st));
            // The reference's own reasons, less those from the flags of the stride it was made from.
            let mut why: Vec<String> = r
                .and_then(|r| r.excluded.as_deref())
                .map(|x| x.split(';').filter(|w| !w.is_empty() && !from_flags.contains(w)).map(String::from).collect())
                .unwrap_or_default();
            why.extend(flag_exclusions(&st.flags).into_iter().map(|x| x.as_str().to_string()));
            if refs.is_some() && r.is_none() {
                why.push("no-optical-stride".into());
            }
            if let Some(x) = reviewed.get(k).cloned().flatten() {
                why.push(x);
            }
            why.join(";")
        })
        .collect()
}

/// The stride table of `e` on the current trial (the rows `validate` and the CSV export use), with the
/// optical FPA of [`reference_of`] and the exclusions of [`statistics_exclusions`] filled in, so that its
/// Table 10.1 rows are those `validate` gives for the same strides.
pub fn stride_rows(s: &AppState, e: &Estimate) -> Vec<StrideRow> {
    let d = s.dataset.as_ref();
    let meta = TrialMeta {
        participant: d.map(|d| d.participant.clone()).unwrap_or_default(),
        trial: d.map(|d| d.trial.clone()).unwrap_or_default(),
        condition: d.map(|d| d.condition).unwrap_or_default(),
        source: d.map(|d| d.imu_path.display().to_string()).unwrap_or_default(),
    };
    let (opt, _) = reference_of(s, e);
    let exc = statistics_exclusions(s, e);
    let mut rows = StrideRow::all(&meta, e);
    for (k, r) in rows.iter_mut().enumerate() {
        r.fpa_optical_deg = opt.get(k).copied().flatten();
        r.excluded = exc.get(k).cloned().unwrap_or_default();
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

/// When most strides of the current results are left out of the statistics, by the rule the statistics
/// use ([`statistics_exclusions`], `fpalab validate`'s): the headline (`31 of 47 strides are left out of
/// the statistics`) and each reason counted, most frequent first ([`exclusion_counts`]). `None` when at
/// most half are left out. Both workbenches show it over their views; the stride table's "excluded" count
/// is the same number.
pub fn exclusion_note(s: &AppState) -> Option<(String, Vec<(String, usize)>)> {
    let e = s.results.estimate.as_ref()?;
    let exc: Vec<Option<String>> =
        statistics_exclusions(s, e).into_iter().map(|x| (!x.is_empty()).then_some(x)).collect();
    let n = e.strides.len();
    let n_excl = exc.iter().filter(|x| x.is_some()).count();
    if n == 0 || 2 * n_excl <= n {
        return None;
    }
    let head = if n_excl == n {
        format!("All {n} strides are left out of the statistics")
    } else {
        format!("{n_excl} of {n} strides are left out of the statistics")
    };
    Some((head, exclusion_counts(&exc)))
}

/// The reasons of [`exclusion_note`] as one line: `reasons: 28 turning, 12 outside-walkway`.
pub fn reasons_text(counts: &[(String, usize)]) -> String {
    let text: Vec<String> = counts.iter().map(|(r, c)| format!("{c} {r}")).collect();
    format!("reasons: {}", text.join(", "))
}

/// The drift curve of one estimate on the open trial, as every front end draws and exports it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrialDrift {
    /// RMSE of IMU − optical per `validation.drift_bin_s` bin of stride start, both methods.
    pub bins: Vec<DriftBin>,
    /// One line per method per condition segment ([`drift_trends`]).
    pub trends: Vec<DriftTrend>,
    /// Segments left without a trend, and why.
    pub notes: Vec<String>,
    /// The trial's condition changes, s ([`AppState::condition_changes_s`](super::state::AppState)).
    pub changes_s: Vec<f64>,
}

/// [`TrialDrift`] of `e` (the current results or the pinned "A") on the open trial.
pub fn trial_drift_of(s: &AppState, e: &Estimate) -> TrialDrift {
    let (bins, _) = trial_drift(&stride_rows(s, e), s.params.validation.drift_bin_s);
    let changes_s = s.condition_changes_s.clone();
    let (trends, notes) = drift_trends(&bins, &changes_s, MIN_TREND_BINS);
    TrialDrift { bins, trends, notes, changes_s }
}

/// Fewest drift bins a trend line is fitted through (with 10 s bins: a minute of walking).
pub const MIN_TREND_BINS: usize = 6;

/// A least-squares line through the drift bins of one method within one condition segment of a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct DriftTrend {
    /// `pdp` | `trajectory`.
    pub method: String,
    /// The segment, s on the IMU clock (from the first bin's start or the condition change before it, to
    /// the change after it or the last bin's end).
    pub t0_s: f64,
    pub t1_s: f64,
    /// Slope of the RMSE, degrees per second.
    pub slope_deg_per_s: f64,
    /// RMSE at t = 0, degrees.
    pub intercept_deg: f64,
    pub n_bins: usize,
}

/// The drift trends of one trial: one line per method per condition segment (the segments between the
/// trial's condition changes `changes_s`, s), each through the bins whose centre lies in it, fitted only
/// when at least `min_bins` bins do (a line through a handful of bins says nothing). Returns the trends
/// and, for each segment and method left without one, why (`"pdp 0–40 s: 4 bins, too few for a trend"`).
pub fn drift_trends(bins: &[DriftBin], changes_s: &[f64], min_bins: usize) -> (Vec<DriftTrend>, Vec<String>) {
    let mut cuts: Vec<f64> = changes_s.iter().copied().filter(|t| t.is_finite()).collect();
    cuts.sort_by(f64::total_cmp);
    let mut trends = Vec::new();
    let mut notes = Vec::new();
    for method in crate::validate::summary::METHODS {
        let mine: Vec<&DriftBin> = bins.iter().filter(|b| b.method == method).collect();
        let (Some(first), Some(last)) = (mine.first(), mine.last()) else { continue };
        let mut edges = vec![first.bin_start_s];
        edges.extend(cuts.iter().copied().filter(|&c| c > first.bin_start_s && c < last.bin_end_s));
        edges.push(last.bin_end_s);
        for w in edges.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            let (xs, ys): (Vec<f64>, Vec<f64>) = mine
                .iter()
                .map(|b| (0.5 * (b.bin_start_s + b.bin_end_s), b.rmse_deg))
                .filter(|(x, _)| *x >= t0 && *x < t1)
                .unzip();
            let fit = (xs.len() >= min_bins).then(|| crate::validate::stats::linear_fit(&xs, &ys)).flatten();
            match fit {
                Some(f) => trends.push(DriftTrend {
                    method: method.to_string(),
                    t0_s: t0,
                    t1_s: t1,
                    slope_deg_per_s: f.slope,
                    intercept_deg: f.intercept,
                    n_bins: xs.len(),
                }),
                None => notes.push(format!(
                    "{method} {t0:.0}–{t1:.0} s: {} bin{}, too few for a trend (≥ {min_bins})",
                    xs.len(),
                    if xs.len() == 1 { "" } else { "s" }
                )),
            }
        }
    }
    (trends, notes)
}

/// IMU-only statistics of one method: the strides drawn in colour (not flagged, not excluded by a
/// reviewer), for a trial without an optical reference.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuOnlyRow {
    /// `pdp` | `trajectory`.
    pub method: &'static str,
    /// Strides with an FPA for this method.
    pub n: usize,
    /// Mean and SD (over strides) of the FPA, degrees, toe-out positive (SD NaN for one stride).
    pub mean_deg: f64,
    pub sd_deg: f64,
    pub min_deg: f64,
    pub max_deg: f64,
}

/// [`ImuOnlyRow`]s of `e` on the current trial: the strides [`reference_of`] gives no reason for.
pub fn imu_only_summary(s: &AppState, e: &Estimate) -> Vec<ImuOnlyRow> {
    let (_, exc) = reference_of(s, e);
    let mut out = Vec::new();
    for method in crate::validate::summary::METHODS {
        let v: Vec<f64> = e
            .strides
            .iter()
            .zip(&exc)
            .filter(|(_, x)| x.is_none())
            .filter_map(|(st, _)| if method == "pdp" { st.fpa_pdp_deg } else { st.fpa_traj_deg })
            .collect();
        if v.is_empty() {
            continue;
        }
        out.push(ImuOnlyRow {
            method,
            n: v.len(),
            mean_deg: crate::validate::stats::mean(&v),
            sd_deg: crate::validate::stats::sd(&v),
            min_deg: v.iter().copied().fold(f64::INFINITY, f64::min),
            max_deg: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        });
    }
    out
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

    /// A stride flagged `turning` by the IMU whose validation also says `turning` shows the reason once.
    #[test]
    fn a_reason_the_stride_is_flagged_with_is_not_repeated() {
        use super::super::state::{apply, recompute, Command};
        let mut s = AppState::default();
        apply(&mut s, Command::TrialLoaded(Box::new(super::super::load::demo_dataset(40.0))));
        recompute(&mut s);
        let mut e = (**s.results.estimate.as_ref().unwrap()).clone();
        let k = 5;
        e.strides[k].flags = vec![StrideFlag::Turning];
        let refs = s.dataset.as_ref().unwrap().reference.clone().unwrap();
        let mut refs = (*refs).clone();
        let t = 0.5 * (e.strides[k].t_start_s + e.strides[k].t_end_s);
        let i = refs.iter().position(|r| r.t_start_s <= t && t <= r.t_end_s).expect("the demo stride has a reference");
        refs[i].excluded = Some("turning;outside-walkway (y > 1.50 m)".into());
        s.dataset.as_mut().unwrap().reference = Some(Arc::new(refs));
        let (_, exc) = reference_of(&s, &e);
        assert_eq!(exc[k].as_deref(), Some("turning; outside-walkway (y > 1.50 m)"));
    }

    fn bin(method: &str, k: usize, rmse: f64) -> DriftBin {
        DriftBin {
            calibration: "dynamic".into(),
            method: method.into(),
            bin_start_s: 10.0 * k as f64,
            bin_end_s: 10.0 * (k + 1) as f64,
            n_steps: 5,
            n_participants: 1,
            rmse_deg: rmse,
        }
    }

    #[test]
    fn drift_trends_are_fitted_per_condition_segment_and_not_through_a_few_bins() {
        // 30 bins (0–300 s): RMSE 2 + 0.01·t before the change at 200 s, a flat 5 after it.
        let bins: Vec<DriftBin> =
            (0..30).map(|k| bin("pdp", k, if k < 20 { 2.0 + 0.01 * (10.0 * k as f64 + 5.0) } else { 5.0 })).collect();
        let (t, notes) = drift_trends(&bins, &[200.0], MIN_TREND_BINS);
        assert_eq!(t.len(), 2, "{t:?} {notes:?}");
        assert!((t[0].slope_deg_per_s - 0.01).abs() < 1e-9 && (t[0].intercept_deg - 2.0).abs() < 1e-9);
        assert_eq!((t[0].t0_s, t[0].t1_s, t[0].n_bins), (0.0, 200.0, 20));
        assert!(t[1].slope_deg_per_s.abs() < 1e-9 && t[1].n_bins == 10);
        assert!(notes.is_empty());
        // One fit over everything would mix the two: its slope is neither.
        let (one, _) = drift_trends(&bins, &[], MIN_TREND_BINS);
        assert_eq!(one.len(), 1);
        assert!((one[0].slope_deg_per_s - 0.01).abs() > 1e-3);
        // A change 30 s before the end leaves 3 bins: no line, a note saying why.
        let (t, notes) = drift_trends(&bins, &[270.0], MIN_TREND_BINS);
        assert_eq!(t.len(), 1);
        assert_eq!(notes, ["pdp 270–300 s: 3 bins, too few for a trend (≥ 6)"]);
    }
}
