//! End to end on simulated cohorts: with errors off (but an unknown clock offset) the optical reference
//! equals the simulator's truth, the offset is found within one IMU sample and turns are excluded; with
//! realistic errors every output is written and summary.csv / drift.csv are recomputed from steps.csv.
use fpalab::io::{self, Loaded};
use fpalab::model::Cohort;
use fpalab::params::{CalibrationMode, Params};
use fpalab::simulate::{self, Protocol, SimConfig, SimErrors};
use fpalab::validate::{self, report};
use std::collections::BTreeMap;
use std::path::Path;

fn read_rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let body: String = text.lines().filter(|l| !l.starts_with('#')).map(|l| format!("{l}\n")).collect();
    let mut r = csv::Reader::from_reader(body.as_bytes());
    let h = r.headers().unwrap().clone();
    r.records()
        .map(|rec| h.iter().zip(rec.unwrap().iter()).map(|(a, b)| (a.to_string(), b.to_string())).collect())
        .collect()
}

fn cohort(dir: &Path, errors: SimErrors, participants: usize, seed: u64) -> Cohort {
    let cfg = SimConfig { participants, seed, protocol: Protocol::Short, errors, ..Default::default() };
    simulate::write_cohort(dir, &cfg, false, &|| {}).unwrap();
    match io::load_path(dir).unwrap() {
        Loaded::Cohort(c) => c,
        _ => panic!("not a cohort"),
    }
}

fn f(m: &BTreeMap<String, String>, k: &str) -> Option<f64> {
    m.get(k).and_then(|v| v.parse().ok())
}

#[test]
fn errors_off_optical_equals_truth_sync_and_turns() {
    let tmp = tempfile::tempdir().unwrap();
    let mut errors = SimErrors::none();
    errors.sync_offset_max_s = 1.5; // an unknown clock offset, everything else off
    let mut c = cohort(tmp.path(), errors, 2, 7);
    // Open the walkway limits wide so that the turns must be caught by the yaw criterion alone.
    for s in &mut c.sessions {
        s.lab.walkway_min_m = -5.0;
        s.lab.walkway_max_m = 5.0;
    }
    let v = validate::validate_cohort(&c, &[CalibrationMode::Optical], &Params::default(), &|| {}).unwrap();
    let mut checked_offsets = 0;
    let mut used = 0;
    let mut max_err: f64 = 0.0;
    let mut turning_seen = 0;
    for s in &c.sessions {
        let sv = v.sessions.iter().find(|x| x.participant == s.participant).unwrap();
        for t in &s.trials {
            let truth = read_rows(&s.root().join("truth").join(format!("{}.csv", t.name)));
            let tr = sv.trials.iter().find(|x| x.trial == t.name).unwrap();
            let true_off = f(&truth[0], "t_start_mocap_s").unwrap() - f(&truth[0], "t_start_s").unwrap();
            let found = tr.sync.as_ref().expect("synchronised").offset_s;
            assert!(
                (found - true_off).abs() < 1.0 / 60.0,
                "{} {}: offset {found} vs {true_off}",
                s.participant,
                t.name
            );
            checked_offsets += 1;
            assert_eq!(
                tr.n_start_in_stance, tr.n_strides,
                "{} {}: an IMU stride start outside mocap stance",
                s.participant, t.name
            );
            for step in sv.steps.iter().filter(|x| x.trial == t.name) {
                let Some(row) = truth.iter().find(|r| (f(r, "t_start_s").unwrap() - step.t_start_s).abs() < 0.03)
                else {
                    continue;
                };
                let turning = row["turning"] == "true";
                if turning {
                    turning_seen += 1;
                    assert!(
                        !step.excluded.is_empty(),
                        "{} {} stride {}: a turning stride was used",
                        s.participant,
                        t.name,
                        step.stride
                    );
                }
                if step.excluded.is_empty() {
                    used += 1;
                    let e = step.fpa_optical_deg.unwrap() - f(row, "fpa_deg").unwrap();
                    max_err = max_err.max(e.abs());
                }
            }
        }
    }
    assert!(checked_offsets >= 8);
    assert!(turning_seen > 10, "the simulated trials have turns");
    assert!(used >= 20, "only {used} straight strides");
    assert!(max_err < 0.3, "optical reference differs from the truth by up to {max_err}°");
    eprintln!("errors off: {used} straight strides, max |optical − truth| = {max_err:.5}°");
}

#[test]
fn realistic_outputs_agree_with_steps_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let c = cohort(&tmp.path().join("cohort"), SimErrors::realistic(), 3, 3);
    let params = Params::default();
    let v = validate::validate_cohort(&c, &validate::DEFAULT_CALIBRATIONS, &params, &|| {}).unwrap();
    let out = tmp.path().join("out");
    let written = report::write_all(&v, &out, false).unwrap();
    assert!(report::write_all(&v, &out, false).is_err(), "must not overwrite without force");
    for name in
        ["steps.csv", "summary.csv", "drift.csv", "sync.csv", "stats.txt", "mount_static.csv", "mount_walking.csv"]
    {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    let figs = written.iter().filter(|p| p.extension().is_some_and(|e| e == "png")).count();
    assert!(figs >= 16, "only {figs} PNG figures");
    assert!(
        out.join("figures/fig10_5_drift.svg").is_file() && out.join("figures/fig6_4_stride_velocity.png").is_file()
    );
    let head = std::fs::read_to_string(out.join("steps.csv")).unwrap();
    // the echoed parameter set names the first calibration validated (what was computed)
    let echoed = Params { calibration: validate::DEFAULT_CALIBRATIONS[0], ..params.clone() };
    assert!(head.starts_with("# fpalab") && head.contains(&echoed.hash_hex()));

    // Synchronisation with realistic errors (marker gaps, noise): nearly every IMU stride start of nearly
    // every trial lies in a mocap stance.
    let sync = read_rows(&out.join("sync.csv"));
    let good =
        sync.iter().filter(|r| f(r, "n_start_in_mocap_stance").unwrap() >= 0.9 * f(r, "n_strides").unwrap()).count();
    assert!(good + 1 >= sync.len(), "only {good} of {} trials synchronised", sync.len());
    // Recompute summary.csv from steps.csv with plain code.
    let steps = read_rows(&out.join("steps.csv"));
    let summary = read_rows(&out.join("summary.csv"));
    assert!(!summary.is_empty());
    for row in &summary {
        let (cal, method, cond) = (&row["calibration"], &row["method"], &row["condition"]);
        let col = if method == "pdp" { "fpa_pdp_deg" } else { "fpa_traj_deg" };
        let conds: Vec<&str> =
            if cond == "walking" { vec!["natural", "toe-in", "toe-out"] } else { vec![cond.as_str()] };
        let mut per_trial: BTreeMap<(String, String), Vec<f64>> = BTreeMap::new();
        for s in &steps {
            if &s["calibration"] != cal || !conds.contains(&s["condition"].as_str()) || !s["excluded"].is_empty() {
                continue;
            }
            if let (Some(a), Some(o)) = (f(s, col), f(s, "fpa_optical_deg")) {
                per_trial.entry((s["participant"].clone(), s["trial"].clone())).or_default().push(a - o);
            }
        }
        let n_steps: usize = per_trial.values().map(|d| d.len()).sum();
        assert_eq!(n_steps.to_string(), row["n_steps"], "{cal} {method} {cond}");
        assert_eq!(per_trial.len().to_string(), row["n_trials"]);
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let md: Vec<f64> = per_trial.values().map(|d| mean(d)).collect();
        let mae: Vec<f64> = per_trial.values().map(|d| mean(&d.iter().map(|x| x.abs()).collect::<Vec<_>>())).collect();
        let rmse: Vec<f64> =
            per_trial.values().map(|d| mean(&d.iter().map(|x| x * x).collect::<Vec<_>>()).sqrt()).collect();
        let all: Vec<f64> = per_trial.values().flatten().copied().collect();
        let sd_steps = if all.len() > 1 {
            (all.iter().map(|x| (x - mean(&all)).powi(2)).sum::<f64>() / (all.len() - 1) as f64).sqrt()
        } else {
            f64::NAN
        };
        if all.len() > 1 {
            let got = f(row, "diff_sd_steps_deg").unwrap();
            assert!((got - sd_steps).abs() < 1e-9 * sd_steps.max(1.0), "{cal} {method} {cond}: {got} vs {sd_steps}");
        }
        for (k, val) in [("mean_diff_deg", mean(&md)), ("mae_deg", mean(&mae)), ("rmse_deg", mean(&rmse))] {
            let got = f(row, k).unwrap();
            assert!((got - val).abs() < 1e-9 * val.abs().max(1.0), "{cal} {method} {cond} {k}: {got} vs {val}");
        }
    }
    // Recompute drift.csv.
    let drift = read_rows(&out.join("drift.csv"));
    assert!(!drift.is_empty(), "the short protocol has a mixed trial");
    let bin = params.validation.drift_bin_s;
    for row in &drift {
        let col = if row["method"] == "pdp" { "fpa_pdp_deg" } else { "fpa_traj_deg" };
        let lo = f(row, "bin_start_s").unwrap();
        let d: Vec<f64> = steps
            .iter()
            .filter(|s| s["calibration"] == row["calibration"] && s["condition"] == "mixed" && s["excluded"].is_empty())
            .filter(|s| {
                let t = f(s, "t_start_s").unwrap();
                t >= lo && t < lo + bin
            })
            .filter_map(|s| Some(f(s, col)? - f(s, "fpa_optical_deg")?))
            .collect();
        assert_eq!(d.len().to_string(), row["n_steps"]);
        let rmse = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        assert!((rmse - f(row, "rmse_deg").unwrap()).abs() < 1e-9 * rmse.max(1.0));
    }
    // The figures are drawn from the same numbers: Fig. D.1's points are steps.csv's straight strides,
    // Fig. 10.5's points are drift.csv's bins, Appendix E's box medians are steps.csv's per participant.
    let figs = fpalab::figures::thesis::all(&v);
    let fig = |stem: &str| &figs.iter().find(|(n, _)| n == stem).unwrap_or_else(|| panic!("no {stem}")).1;
    let sorted = |mut x: Vec<[f64; 2]>| {
        x.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        x
    };
    let close = |a: &[[f64; 2]], b: &[[f64; 2]]| {
        a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9)
    };
    fn straight<'a>(
        steps: &'a [BTreeMap<String, String>],
        cal: &'a str,
    ) -> impl Iterator<Item = &'a BTreeMap<String, String>> + 'a {
        steps
            .iter()
            .filter(move |s| s["calibration"] == cal && s["excluded"].is_empty() && f(s, "fpa_optical_deg").is_some())
    }
    for panel in &fig("figD_1_scatter").panels {
        let cal = panel.title.trim_end_matches(" calibration");
        let series = panel.series.iter().find(|x| x.label.to_lowercase().contains("peak")).expect("PDP series");
        let want: Vec<[f64; 2]> = straight(&steps, cal)
            .filter(|s| s["condition"] != "mixed")
            .filter_map(|s| Some([f(s, "fpa_optical_deg")?, f(s, "fpa_pdp_deg")?]))
            .collect();
        assert!(!want.is_empty());
        assert!(close(&sorted(series.points.clone()), &sorted(want)), "Fig. D.1 {cal}");
    }
    for panel in &fig("fig10_5_drift").panels {
        let cal = panel.title.trim_end_matches(" calibration");
        let series = panel.series.iter().find(|x| x.label.to_lowercase().contains("peak")).expect("PDP series");
        let want: Vec<[f64; 2]> = drift
            .iter()
            .filter(|r| r["calibration"] == cal && r["method"] == "pdp")
            .map(|r| [(f(r, "bin_start_s").unwrap() + f(r, "bin_end_s").unwrap()) / 2.0, f(r, "rmse_deg").unwrap()])
            .collect();
        assert!(close(&sorted(series.points.clone()), &sorted(want)), "Fig. 10.5 {cal}");
    }
    let boxes = fig("figE_boxes_optical_natural");
    let parts = &boxes.panels[0].x_categories;
    assert!(!boxes.panels[0].series[0].boxes.is_empty(), "no boxes");
    for (x, b) in &boxes.panels[0].series[0].boxes {
        let part = &parts[*x as usize];
        let mut d: Vec<f64> = straight(&steps, "optical")
            .filter(|s| s["condition"] == "natural" && &s["participant"] == part)
            .filter_map(|s| Some(f(s, "fpa_pdp_deg")? - f(s, "fpa_optical_deg")?))
            .collect();
        d.sort_by(f64::total_cmp);
        let median = if d.len() % 2 == 1 { d[d.len() / 2] } else { (d[d.len() / 2 - 1] + d[d.len() / 2]) / 2.0 };
        assert_eq!(b.n, d.len(), "{part}");
        assert!((b.median - median).abs() < 1e-9, "{part}: box median {} vs {median}", b.median);
    }
    let stats = std::fs::read_to_string(out.join("stats.txt")).unwrap();
    assert!(stats.contains("paired t-test") && stats.contains("limits of agreement"));
    // Fig. 10.1's numbers: the optical FPA per condition over the straight strides of steps.csv.
    let cal0 = steps.iter().find(|s| f(s, "fpa_optical_deg").is_some()).map(|s| s["calibration"].clone()).unwrap();
    for cond in ["natural", "toe-in", "toe-out"] {
        let x: Vec<f64> = steps
            .iter()
            .filter(|s| s["calibration"] == cal0 && s["condition"] == cond && s["excluded"].is_empty())
            .filter_map(|s| f(s, "fpa_optical_deg"))
            .collect();
        if x.is_empty() {
            continue;
        }
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let line = stats.lines().find(|l| l.trim_start().starts_with(&format!("{cond}: "))).expect(cond);
        assert!(line.contains(&format!("{} steps", x.len())) && line.contains(&format!("mean {m:.2}°")), "{line}");
    }
    assert!(!stats.contains("NaN"), "stats.txt must say n/a rather than print NaN:\n{stats}");
    // Table 9.1 in stats.txt: per condition and step, the yaw change mean ± SD of mount_walking.csv.
    let mount = read_rows(&out.join("mount_walking.csv"));
    let t91 = &stats[stats.find("(Table 9.1)").expect("Table 9.1 section")..];
    let mut checked = 0;
    for cond in ["natural", "toe-in", "toe-out"] {
        let sec = &t91[t91.find(&format!("  {cond}:\n")).map(|i| i + cond.len() + 4).unwrap_or(t91.len())..];
        for step in [2, 12] {
            let y: Vec<f64> = mount
                .iter()
                .filter(|r| r["condition"] == cond && f(r, "step") == Some(step as f64))
                .map(|r| f(r, "yaw_deg").unwrap())
                .collect();
            if y.len() < 2 {
                continue;
            }
            let m = y.iter().sum::<f64>() / y.len() as f64;
            let sd = (y.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (y.len() - 1) as f64).sqrt();
            let line = sec.lines().find(|l| l.trim_start().starts_with(&format!("step {step:2}:"))).expect("step line");
            assert!(line.contains(&format!("yaw {m:.3} ± {sd:.3} ({} trials)", y.len())), "{cond} {line}");
            checked += 1;
        }
    }
    assert!(checked >= 2, "Table 9.1 lines checked: {checked}");
}

/// The walkway filter uses each session's `[lab]` limits from the manifest, and the reason in
/// `steps.csv` names the limit crossed.
#[test]
fn walkway_limits_come_from_the_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let c = cohort(tmp.path(), SimErrors::none(), 1, 11);
    let params = Params::default();
    let cals = [CalibrationMode::Optical];
    let count = |v: &validate::Validation| v.steps.iter().filter(|s| s.excluded.contains("outside-walkway")).count();
    let wide = validate::validate_cohort(&c, &cals, &params, &|| {}).unwrap();
    // a narrower walkway: 0.2…0.9 m on y
    let manifest = &c.sessions[0].manifest_path;
    let text = std::fs::read_to_string(manifest).unwrap();
    let text = match text.find("[lab]") {
        Some(i) => {
            let rest = &text[i + 5..];
            let end = rest.find("\n[").map(|j| i + 5 + j + 1).unwrap_or(text.len());
            format!("{}[lab]\nwalkway_min_m = 0.2\nwalkway_max_m = 0.9\nwalkway_axis = 1\n{}", &text[..i], &text[end..])
        }
        None => format!("{text}\n[lab]\nwalkway_min_m = 0.2\nwalkway_max_m = 0.9\nwalkway_axis = 1\n"),
    };
    std::fs::write(manifest, text).unwrap();
    let c2 = match io::load_path(tmp.path()).unwrap() {
        Loaded::Cohort(c) => c,
        _ => panic!("not a cohort"),
    };
    assert_eq!((c2.sessions[0].lab.walkway_min_m, c2.sessions[0].lab.walkway_max_m), (0.2, 0.9));
    let narrow = validate::validate_cohort(&c2, &cals, &params, &|| {}).unwrap();
    assert!(count(&narrow) > count(&wide), "narrower walkway: {} vs {} excluded", count(&narrow), count(&wide));
    for s in narrow.steps.iter().filter(|s| s.excluded.contains("outside-walkway")) {
        assert!(
            s.excluded.contains("outside-walkway(y<0.20m)") || s.excluded.contains("outside-walkway(y>0.90m)"),
            "{}",
            s.excluded
        );
    }
}
