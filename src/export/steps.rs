//! The per-step table as tidy CSV: `#` lines with the parameter set, one header row, one row a stride.

use crate::estimate::{flags_to_string, Estimate};
use crate::model::Condition;
use crate::params::Params;

/// Who and what the rows belong to.
#[derive(Debug, Clone, Default)]
pub struct StepMeta {
    pub participant: String,
    pub trial: String,
    pub condition: Condition,
}

/// Column names of [`steps_csv`], in order.
pub const STEP_COLUMNS: [&str; 16] = [
    "participant",
    "trial",
    "condition",
    "side",
    "stride",
    "t_start_s",
    "t_end_s",
    "duration_s",
    "fpa_pdp_deg",
    "fpa_traj_deg",
    "fpa_optical_deg",
    "stride_length_m",
    "pdp_sample",
    "heading_l_deg",
    "flags",
    "excluded",
];

/// The step table of one trial. `optical_deg[k]` and `excluded[k]` belong to stride `k` (shorter slices
/// leave the cells empty). Empty cells are missing values (pandas `NaN`, R `NA`).
pub fn steps_csv(
    meta: &StepMeta,
    estimate: &Estimate,
    optical_deg: &[Option<f64>],
    excluded: &[Option<String>],
    params: &Params,
) -> String {
    let mut out = params.as_comment_block();
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    let opt = |v: Option<f64>, prec: usize| v.map_or(String::new(), |x| format!("{x:.prec$}"));
    let _ = w.write_record(STEP_COLUMNS);
    for (k, s) in estimate.strides.iter().enumerate() {
        let rec = [
            meta.participant.clone(),
            meta.trial.clone(),
            meta.condition.as_str().to_string(),
            estimate.side.as_str().to_string(),
            s.index.to_string(),
            format!("{:.4}", s.t_start_s),
            format!("{:.4}", s.t_end_s),
            format!("{:.4}", s.duration_s()),
            opt(s.fpa_pdp_deg, 3),
            opt(s.fpa_traj_deg, 3),
            opt(optical_deg.get(k).copied().flatten(), 3),
            format!("{:.4}", s.stride_length_m),
            s.pdp_sample.map_or(String::new(), |i| i.to_string()),
            format!("{:.3}", s.heading_l_deg),
            flags_to_string(&s.flags),
            excluded.get(k).cloned().flatten().unwrap_or_default(),
        ];
        let _ = w.write_record(&rec);
    }
    let body = w.into_inner().map(|b| String::from_utf8_lossy(&b).into_owned()).unwrap_or_default();
    out.push_str(&body);
    out
}
