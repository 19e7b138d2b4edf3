//! Table 10.1 / D.2 rows and the repeated-measures ANOVA, computed from the step table alone (so that
//! `summary.csv` can be recomputed from `steps.csv`).
//!
//! Per trial: mean difference (algorithm − optical), MAE, RMSE over its straight strides; then mean and SD
//! over trials per calibration × method × condition. `p_steps` is the paired t-test of algorithm vs
//! optical over all strides of the cell; `p_trials` the one-sample t-test of the per-trial mean
//! differences (it treats trials, not strides, as the independent units). R², regression and Bland–Altman
//! are over strides. Condition `walking` pools natural, toe-in and toe-out.

use super::stats::{self, Agreement};
use super::StrideRow;
use std::collections::BTreeMap;

/// The two FPA methods as they appear in the outputs.
pub const METHODS: [&str; 2] = ["pdp", "trajectory"];

/// The algorithm's FPA of a step for `method` (`pdp` | `trajectory`).
pub fn alg_fpa(s: &StrideRow, method: &str) -> Option<f64> {
    match method {
        "pdp" => s.fpa_pdp_deg,
        _ => s.fpa_traj_deg,
    }
}

/// One row of `summary.csv`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SummaryRow {
    pub calibration: String,
    pub method: String,
    pub condition: String,
    pub n_trials: usize,
    pub n_steps: usize,
    pub mean_diff_deg: f64,
    /// SD over trials of the per-trial mean differences, degrees.
    pub mean_diff_sd_deg: f64,
    /// SD over strides of the stride differences (algorithm − optical), degrees (the Bland–Altman SD).
    pub diff_sd_steps_deg: Option<f64>,
    pub mae_deg: f64,
    pub mae_sd_deg: f64,
    pub rmse_deg: f64,
    pub rmse_sd_deg: f64,
    pub p_steps: Option<f64>,
    pub p_trials: Option<f64>,
    pub r_squared: Option<f64>,
    pub slope: Option<f64>,
    pub intercept_deg: Option<f64>,
    pub ba_bias_deg: Option<f64>,
    pub ba_loa_low_deg: Option<f64>,
    pub ba_loa_high_deg: Option<f64>,
}

/// Pairs (algorithm, optical) of the straight strides of a step set for `method`.
pub fn pairs<'a>(steps: impl Iterator<Item = &'a StrideRow>, method: &str) -> Vec<(f64, f64)> {
    steps.filter(|s| s.excluded.is_empty()).filter_map(|s| Some((alg_fpa(s, method)?, s.fpa_optical_deg?))).collect()
}

fn conditions_of(cond: &str) -> Vec<&str> {
    if cond == "walking" {
        vec!["natural", "toe-in", "toe-out"]
    } else {
        vec![cond]
    }
}

/// All rows, ordered calibration → method → condition (natural, toe-in, toe-out, mixed, walking);
/// cells without straight strides are left out.
pub fn summarize(steps: &[StrideRow]) -> Vec<SummaryRow> {
    let mut cals: Vec<&str> = steps.iter().map(|s| s.calibration.as_str()).collect();
    cals.sort();
    cals.dedup();
    let mut out = Vec::new();
    for cal in cals {
        for method in METHODS {
            for cond in ["natural", "toe-in", "toe-out", "mixed", "walking"] {
                let conds = conditions_of(cond);
                let cell: Vec<&StrideRow> =
                    steps.iter().filter(|s| s.calibration == cal && conds.contains(&s.condition.as_str())).collect();
                let p = pairs(cell.iter().copied(), method);
                if p.is_empty() {
                    continue;
                }
                // per trial
                let mut by_trial: BTreeMap<(&str, &str), Vec<f64>> = BTreeMap::new();
                for s in &cell {
                    if let (true, Some(a), Some(o)) = (s.excluded.is_empty(), alg_fpa(s, method), s.fpa_optical_deg) {
                        by_trial.entry((s.participant.as_str(), s.trial.as_str())).or_default().push(a - o);
                    }
                }
                let per: Vec<Agreement> = by_trial.values().map(|d| Agreement::of(d)).collect();
                let md: Vec<f64> = per.iter().map(|a| a.mean_diff).collect();
                let ma: Vec<f64> = per.iter().map(|a| a.mae).collect();
                let rm: Vec<f64> = per.iter().map(|a| a.rmse).collect();
                let (alg, opt): (Vec<f64>, Vec<f64>) = p.iter().copied().unzip();
                let fit = stats::linear_fit(&opt, &alg);
                let ba = stats::bland_altman(&alg, &opt);
                out.push(SummaryRow {
                    calibration: cal.to_string(),
                    method: method.to_string(),
                    condition: cond.to_string(),
                    n_trials: per.len(),
                    n_steps: p.len(),
                    mean_diff_deg: stats::mean(&md),
                    mean_diff_sd_deg: stats::sd(&md),
                    diff_sd_steps_deg: ba.map(|b| b.sd),
                    mae_deg: stats::mean(&ma),
                    mae_sd_deg: stats::sd(&ma),
                    rmse_deg: stats::mean(&rm),
                    rmse_sd_deg: stats::sd(&rm),
                    p_steps: stats::paired_t(&alg, &opt).map(|t| t.p),
                    p_trials: stats::one_sample_t(&md).map(|t| t.p),
                    r_squared: fit.map(|f| f.r_squared),
                    slope: fit.map(|f| f.slope),
                    intercept_deg: fit.map(|f| f.intercept),
                    ba_bias_deg: ba.map(|b| b.bias),
                    ba_loa_low_deg: ba.map(|b| b.loa_low),
                    ba_loa_high_deg: ba.map(|b| b.loa_high),
                });
            }
        }
    }
    out
}

/// One repeated-measures ANOVA over the three walking conditions (per participant: mean FPA of the
/// straight strides of each condition; participants lacking a condition are left out).
#[derive(Debug, Clone, PartialEq)]
pub struct AnovaResult {
    /// `optical`, or `<method>` with a calibration.
    pub measure: String,
    pub calibration: String,
    pub participants: Vec<String>,
    /// Per-condition means over participants (natural, toe-in, toe-out), degrees.
    pub condition_means_deg: [f64; 3],
    pub anova: Option<stats::RmAnova>,
}

type Getter = Box<dyn Fn(&StrideRow) -> Option<f64>>;

/// The ANOVAs: the optical FPA (once) and each calibration × method (thesis: 7 tests).
pub fn anovas(steps: &[StrideRow]) -> Vec<AnovaResult> {
    let mut cals: Vec<&str> = steps.iter().map(|s| s.calibration.as_str()).collect();
    cals.sort();
    cals.dedup();
    let mut out = Vec::new();
    let mut measures: Vec<(String, String, Getter)> = Vec::new();
    if let Some(first) = cals.first() {
        let c = first.to_string();
        measures.push(("optical".into(), c.clone(), Box::new(|s: &StrideRow| s.fpa_optical_deg)));
    }
    for cal in &cals {
        for m in METHODS {
            measures.push((m.to_string(), cal.to_string(), Box::new(move |s: &StrideRow| alg_fpa(s, m))));
        }
    }
    for (measure, cal, get) in measures {
        let mut cells: BTreeMap<&str, [Vec<f64>; 3]> = BTreeMap::new();
        for s in steps.iter().filter(|s| s.calibration == cal && s.is_straight()) {
            let Some(k) = ["natural", "toe-in", "toe-out"].iter().position(|c| *c == s.condition) else { continue };
            if let Some(v) = get(s) {
                cells.entry(s.participant.as_str()).or_default()[k].push(v);
            }
        }
        let mut participants = Vec::new();
        let mut rows = Vec::new();
        for (p, c) in &cells {
            if c.iter().all(|v| !v.is_empty()) {
                participants.push(p.to_string());
                rows.push(c.iter().map(|v| stats::mean(v)).collect::<Vec<f64>>());
            }
        }
        let means = [0, 1, 2].map(|k| stats::mean(&rows.iter().map(|r| r[k]).collect::<Vec<_>>()));
        out.push(AnovaResult {
            measure,
            calibration: cal,
            participants,
            condition_means_deg: means,
            anova: stats::rm_anova(&rows),
        });
    }
    out
}
