//! The README's "Simulator, realistic errors" table (per-condition MAE per method × calibration next to
//! the thesis Table 10.1) is what `fpalab validate` gives on the simulated cohort the README names.
//!
//! The test runs the README's two commands through the library (`simulate::write_cohort`, then
//! `validate::validate_cohort` + `validate::report::write_all`, as `fpalab validate` does), reads the
//! written `steps.csv` back, recomputes each cell (per trial: MAE of algorithm − optical over the
//! straight strides; then the mean over trials, as the thesis), and checks every README number within
//! ±0.02° (the README rounds to 0.01°). It also checks the thesis values in the table against
//! Table 10.1 as transcribed below from `/work/shared/reference/thesis.txt`.

use fpalab::io::{self, Loaded};
use fpalab::params::Params;
use fpalab::simulate::{self, DvFrame, Protocol, SimConfig, SimErrors, TenMinute};
use fpalab::validate;
use std::collections::BTreeMap;
use std::path::Path;

/// The cohort of the README command
/// `fpalab simulate sim13 --participants 13 --seed 2023 --protocol thesis --errors realistic --ten-minute none`.
fn readme_cohort() -> SimConfig {
    SimConfig {
        participants: 13,
        seed: 2023,
        protocol: Protocol::Thesis,
        errors: SimErrors::realistic(),
        ten_minute: TenMinute::None,
        dv_frame: DvFrame::Start,
        dot_dialects: Default::default(),
        ..Default::default()
    }
}

const SIM_CMD: &str =
    "fpalab simulate sim13 --participants 13 --seed 2023 --protocol thesis --errors realistic --ten-minute none";
const VAL_CMD: &str = "fpalab validate sim13 --out-dir sim13-validation";

/// Thesis Table 10.1, MAE (°) natural / toe-in / toe-out, keyed by (fpalab calibration, method).
const THESIS_MAE: [(&str, &str, [f64; 3]); 6] = [
    ("optical", "pdp", [2.92, 3.60, 3.22]),
    ("optical", "trajectory", [2.92, 3.18, 3.69]),
    ("dynamic", "pdp", [2.59, 3.36, 3.04]),
    ("dynamic", "trajectory", [2.51, 2.94, 2.60]),
    ("fixture", "pdp", [2.74, 3.43, 2.98]),
    ("fixture", "trajectory", [2.47, 3.10, 3.34]),
];

/// (calibration, method, condition).
type Cell = (String, String, String);

/// Per (calibration, method, condition): mean over trials of the per-trial MAE, and the step count.
fn recompute(steps_csv: &Path) -> BTreeMap<Cell, (f64, usize)> {
    let text = std::fs::read_to_string(steps_csv).unwrap();
    let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).from_reader(text.as_bytes());
    let h = rdr.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap_or_else(|| panic!("steps.csv has no column {n}"));
    let (cp, ct, cc, ccal, cpdp, ctraj, copt, cex) = (
        col("participant"),
        col("trial"),
        col("condition"),
        col("calibration"),
        col("fpa_pdp_deg"),
        col("fpa_traj_deg"),
        col("fpa_optical_deg"),
        col("excluded"),
    );
    // (cal, method, cond) -> trial -> |alg − optical|
    let mut per: BTreeMap<Cell, BTreeMap<(String, String), Vec<f64>>> = BTreeMap::new();
    for r in rdr.records() {
        let r = r.unwrap();
        if !r[cex].is_empty() || r[copt].is_empty() {
            continue;
        }
        let opt: f64 = r[copt].parse().unwrap();
        for (method, c) in [("pdp", cpdp), ("trajectory", ctraj)] {
            if r[c].is_empty() {
                continue;
            }
            let a: f64 = r[c].parse().unwrap();
            per.entry((r[ccal].to_string(), method.to_string(), r[cc].to_string()))
                .or_default()
                .entry((r[cp].to_string(), r[ct].to_string()))
                .or_default()
                .push((a - opt).abs());
        }
    }
    per.into_iter()
        .map(|(k, trials)| {
            let maes: Vec<f64> = trials.values().map(|v| v.iter().sum::<f64>() / v.len() as f64).collect();
            let n: usize = trials.values().map(|v| v.len()).sum();
            (k, (maes.iter().sum::<f64>() / maes.len() as f64, n))
        })
        .collect()
}

/// The README table rows: `| method | calibration | nat | in | out | mean | thesis nat | in | out | mean |`.
fn readme_rows() -> Vec<(String, String, Vec<f64>)> {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    assert!(readme.contains(SIM_CMD), "README does not give the simulate command `{SIM_CMD}`");
    assert!(readme.contains(VAL_CMD), "README does not give the validate command `{VAL_CMD}`");
    let a = readme.find("<!-- table10-sim -->").expect("README has no <!-- table10-sim --> table");
    let b = readme.find("<!-- /table10-sim -->").expect("README table10-sim is not closed");
    readme[a..b]
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| method") && !l.starts_with("|---"))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split('|').map(|c| c.trim()).collect();
            let method = cells[0].to_string();
            let cal = cells[1].split_whitespace().next().unwrap_or("").to_string();
            let nums = cells[2..].iter().map(|c| c.trim_end_matches('°').parse::<f64>().unwrap()).collect();
            (method, cal, nums)
        })
        .collect()
}

#[test]
fn readme_table10_matches_validate_on_the_simulated_cohort() {
    let dir = tempfile::tempdir().unwrap();
    let cohort_dir = dir.path().join("sim13");
    let cfg = readme_cohort();
    simulate::write_cohort(&cohort_dir, &cfg, false, &|| {}).unwrap();
    let Loaded::Cohort(cohort) = io::load_path(&cohort_dir).unwrap() else { panic!("not a cohort") };
    let v = validate::validate_cohort(&cohort, &validate::DEFAULT_CALIBRATIONS, &Params::default(), &|| {}).unwrap();
    let out = dir.path().join("sim13-validation");
    validate::report::write_all(&v, &out, false).unwrap();
    let cells = recompute(&out.join("steps.csv"));
    let conds = ["natural", "toe-in", "toe-out"];
    // The table as the pipeline gives it, in the README's layout.
    let mut want: Vec<(String, String, [f64; 8])> = Vec::new();
    let mut printed = String::new();
    for (cal, method, thesis) in THESIS_MAE {
        let mut sim = [0.0; 3];
        for (i, c) in conds.iter().enumerate() {
            let (mae, n) = cells[&(cal.to_string(), method.to_string(), c.to_string())];
            assert!(n >= 100, "{cal} {method} {c}: only {n} straight steps");
            // The summary the CLI writes agrees with the recomputation from steps.csv.
            let s = v.summary.iter().find(|r| r.calibration == cal && r.method == method && r.condition == *c).unwrap();
            assert!((s.mae_deg - mae).abs() < 1e-9, "summary {} vs steps.csv {mae}", s.mae_deg);
            assert_eq!(s.n_steps, n);
            sim[i] = mae;
        }
        let sim_mean = sim.iter().sum::<f64>() / 3.0;
        let th_mean = thesis.iter().sum::<f64>() / 3.0;
        let n: Vec<usize> =
            conds.iter().map(|c| cells[&(cal.to_string(), method.to_string(), c.to_string())].1).collect();
        printed.push_str(&format!(
            "| {method} | {cal} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |   steps {n:?}\n",
            sim[0], sim[1], sim[2], sim_mean, thesis[0], thesis[1], thesis[2], th_mean
        ));
        want.push((
            method.to_string(),
            cal.to_string(),
            [sim[0], sim[1], sim[2], sim_mean, thesis[0], thesis[1], thesis[2], th_mean],
        ));
    }
    eprintln!("{printed}");
    // What the README claims of these numbers against the thesis's Table 10.1, checked here so the claims
    // cannot go stale: [natural, toe-in, toe-out, mean, thesis natural, toe-in, toe-out, thesis mean].
    for (method, cal, w) in &want {
        let (sim_mean, th_mean) = (w[3], w[7]);
        if cal == "fixture" {
            // "The simulated fixture calibration (true yaw on the foot N(0, 4°), unknown to it) lands near the
            // thesis": its mean MAE within 1° of the thesis mean (the thesis's own calibrations differ by 0.3°).
            assert!(
                (sim_mean - th_mean).abs() < 1.0,
                "{method} fixture: mean MAE {sim_mean:.2}° vs thesis {th_mean:.2}°"
            );
        } else if method == "trajectory" {
            // "The trajectory method with the optical or dynamic calibration is better than the thesis
            // participants" (the realistic error set is milder than the real lab).
            assert!(sim_mean < th_mean, "trajectory {cal}: mean MAE {sim_mean:.2}° not below the thesis {th_mean:.2}°");
        }
        if method == "pdp" {
            // "The PDP method's error grows with |FPA|": toe-out (the largest |FPA|) above natural walking.
            assert!(w[2] > w[0], "pdp {cal}: toe-out MAE {:.2}° not above natural {:.2}°", w[2], w[0]);
        }
    }
    let rows = readme_rows();
    assert_eq!(rows.len(), 6, "README table10-sim: expected 6 rows (2 methods × 3 calibrations)");
    for (method, cal, nums) in &rows {
        let w = &want
            .iter()
            .find(|w| &w.0 == method && &w.1 == cal)
            .unwrap_or_else(|| panic!("README row {method} {cal}"))
            .2;
        assert_eq!(nums.len(), 8, "{method} {cal}: 8 numbers");
        for (k, (got, w)) in nums.iter().zip(w).enumerate() {
            assert!(
                (got - w).abs() <= 0.02,
                "README {method} {cal} column {k}: {got} but the pipeline gives {w:.3}. If the simulator or the \
                 validation changed on purpose, paste the rows printed above (`cargo test --no-default-features \
                 --test simulate_table10 -- --nocapture`) into the README table"
            );
        }
    }
}
