//! Table 10.1 as the thesis lays it out: one block per calibration, one line per method × condition, the
//! columns mean difference, SD, MAE, SD, RMSE, SD and p (significant when p < 0.05), from the rows of
//! [`super::summary::summarize`]. The cells are formatted here once: `stats.txt`
//! ([`super::report::stats_text`]) prints [`text`], the workbenches draw the same [`Table101Row::cells`].
//!
//! Which statistic each column is (the thesis does not say; see `docs/validation.md`):
//! - mean diff: mean over trials of the per-trial mean of (algorithm − optical), degrees;
//! - SD beside it: SD over strides of the stride differences (the Bland–Altman SD), degrees;
//! - MAE, RMSE: mean over trials of the per-trial MAE / RMSE; their SD is over trials ("n/a" for one trial);
//! - p: the paired t-test of algorithm vs optical over the strides of the cell.

use super::summary::SummaryRow;
use std::fmt::Write as _;

/// The column headings, in order ([`Table101Row::cells`] gives the values).
pub const COLUMNS: [&str; 9] = ["method", "condition", "n", "mean diff", "SD", "MAE", "SD", "RMSE", "SD"];

/// The significance level at which a p value is marked.
pub const ALPHA: f64 = 0.05;

/// What the condition names of the table mean.
pub const CONDITION_NOTE: &str = "walking = natural, toe-in and toe-out pooled; mixed = the 10-minute trial. \
     n = strides (trials). Degrees; algorithm − optical.";

/// One line of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table101Row {
    /// `pdp` | `trajectory`.
    pub method: String,
    /// natural | toe-in | toe-out | mixed | walking.
    pub condition: String,
    pub n_trials: usize,
    pub n_steps: usize,
    /// Mean over trials of the per-trial mean difference, degrees.
    pub mean_diff_deg: f64,
    /// SD over strides of the stride differences, degrees.
    pub diff_sd_deg: Option<f64>,
    pub mae_deg: f64,
    /// SD over trials, degrees (NaN for one trial).
    pub mae_sd_deg: f64,
    pub rmse_deg: f64,
    /// SD over trials, degrees (NaN for one trial).
    pub rmse_sd_deg: f64,
    /// Paired t-test over strides.
    pub p: Option<f64>,
}

impl Table101Row {
    /// Is the difference significant at [`ALPHA`]?
    pub fn significant(&self) -> bool {
        self.p.is_some_and(|p| p < ALPHA)
    }

    /// The method as the thesis names it.
    pub fn method_name(&self) -> &str {
        match self.method.as_str() {
            "pdp" => "Peak deceleration point",
            "trajectory" => "Trajectory estimation",
            m => m,
        }
    }

    /// The cells of [`COLUMNS`] followed by the p cell: two decimals, `n/a` where undefined.
    pub fn cells(&self) -> [String; 10] {
        [
            self.method_name().to_string(),
            self.condition.clone(),
            format!("{} ({})", self.n_steps, self.n_trials),
            two(self.mean_diff_deg),
            self.diff_sd_deg.map_or("n/a".into(), two),
            two(self.mae_deg),
            two(self.mae_sd_deg),
            two(self.rmse_deg),
            two(self.rmse_sd_deg),
            p_cell(self.p),
        ]
    }
}

/// One calibration's block.
#[derive(Debug, Clone, PartialEq)]
pub struct Table101Block {
    pub calibration: String,
    pub rows: Vec<Table101Row>,
}

impl Table101Block {
    /// The block's heading, as in the thesis ("Optical Calibration Method").
    pub fn heading(&self) -> String {
        let mut c = self.calibration.chars();
        let cap = c.next().map(|f| f.to_uppercase().collect::<String>() + c.as_str()).unwrap_or_default();
        format!("{cap} Calibration Method")
    }
}

fn two(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else {
        "n/a".into()
    }
}

/// The p cell: four decimals, `<0.0001` below that.
pub fn p_cell(p: Option<f64>) -> String {
    match p {
        None => "n/a".into(),
        Some(p) if p < 0.0001 => "<0.0001".into(),
        Some(p) => format!("{p:.4}"),
    }
}

/// The blocks of `rows` (Table 10.1 / D.2 rows): calibrations in the thesis order (optical, dynamic,
/// fixture, then any other), within each the rows in the order `summarize` gives them (method, then
/// natural, toe-in, toe-out, mixed, walking).
pub fn table_10_1(rows: &[SummaryRow]) -> Vec<Table101Block> {
    let rank = |c: &str| ["optical", "dynamic", "fixture", "walking", "none"].iter().position(|x| *x == c).unwrap_or(9);
    let mut cals: Vec<&str> = rows.iter().map(|r| r.calibration.as_str()).collect();
    cals.sort_by_key(|c| (rank(c), c.to_string()));
    cals.dedup();
    cals.into_iter()
        .map(|cal| Table101Block {
            calibration: cal.to_string(),
            rows: rows
                .iter()
                .filter(|r| r.calibration == cal)
                .map(|r| Table101Row {
                    method: r.method.clone(),
                    condition: r.condition.clone(),
                    n_trials: r.n_trials,
                    n_steps: r.n_steps,
                    mean_diff_deg: r.mean_diff_deg,
                    diff_sd_deg: r.diff_sd_steps_deg,
                    mae_deg: r.mae_deg,
                    mae_sd_deg: r.mae_sd_deg,
                    rmse_deg: r.rmse_deg,
                    rmse_sd_deg: r.rmse_sd_deg,
                    p: r.p_steps,
                })
                .collect(),
        })
        .collect()
}

/// The table as fixed-width text (`stats.txt`): a heading per block, significant p values marked `*`.
pub fn text(blocks: &[Table101Block]) -> String {
    let mut s = String::new();
    if blocks.is_empty() {
        return s;
    }
    let _ = writeln!(s, "\nTable 10.1 ({CONDITION_NOTE} * = p < {ALPHA}):");
    let head: Vec<&str> = COLUMNS.iter().copied().chain(["p"]).collect();
    let widths = [24, 9, 10, 9, 6, 6, 6, 6, 6, 8];
    let line = |cells: &[String]| {
        let mut l = String::from("  ");
        for (k, (c, w)) in cells.iter().zip(widths).enumerate() {
            if k < 2 {
                let _ = write!(l, "{c:<w$} ");
            } else {
                let _ = write!(l, "{c:>w$} ");
            }
        }
        l.trim_end().to_string()
    };
    for b in blocks {
        let _ = writeln!(s, "  {}", b.heading());
        let _ = writeln!(s, "{}", line(&head.iter().map(|h| h.to_string()).collect::<Vec<_>>()));
        for r in &b.rows {
            let mut c = r.cells().to_vec();
            if r.significant() {
                c[9].push('*');
            }
            let _ = writeln!(s, "{}", line(&c));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(cal: &str, method: &str, cond: &str, p: Option<f64>) -> SummaryRow {
        SummaryRow {
            calibration: cal.into(),
            method: method.into(),
            condition: cond.into(),
            n_trials: 1,
            n_steps: 12,
            mean_diff_deg: 1.234,
            mean_diff_sd_deg: f64::NAN,
            diff_sd_steps_deg: Some(2.5),
            mae_deg: 2.0,
            mae_sd_deg: f64::NAN,
            rmse_deg: 3.0,
            rmse_sd_deg: f64::NAN,
            p_steps: p,
            p_trials: None,
            r_squared: None,
            slope: None,
            intercept_deg: None,
            ba_bias_deg: None,
            ba_loa_low_deg: None,
            ba_loa_high_deg: None,
        }
    }

    #[test]
    fn blocks_follow_the_thesis_order_and_cells_mark_what_is_undefined() {
        let rows = vec![
            row("dynamic", "pdp", "natural", Some(0.2)),
            row("fixture", "pdp", "natural", Some(0.00001)),
            row("optical", "pdp", "natural", Some(0.03)),
            row("optical", "trajectory", "toe-in", None),
        ];
        let t = table_10_1(&rows);
        let cals: Vec<&str> = t.iter().map(|b| b.calibration.as_str()).collect();
        assert_eq!(cals, ["optical", "dynamic", "fixture"]);
        assert_eq!(t[0].heading(), "Optical Calibration Method");
        assert_eq!(t[0].rows.len(), 2);
        let c = t[0].rows[0].cells();
        assert_eq!(c[0], "Peak deceleration point");
        assert_eq!(&c[2..], ["12 (1)", "1.23", "2.50", "2.00", "n/a", "3.00", "n/a", "0.0300"]);
        assert!(t[0].rows[0].significant() && !t[1].rows[0].significant() && !t[0].rows[1].significant());
        assert_eq!(t[2].rows[0].cells()[9], "<0.0001");
        let txt = text(&t);
        assert!(txt.contains("0.0300*") && txt.contains("<0.0001*") && !txt.contains("0.2000*"), "{txt}");
        assert!(txt.contains("Dynamic Calibration Method"));
        assert!(text(&[]).is_empty());
    }
}
