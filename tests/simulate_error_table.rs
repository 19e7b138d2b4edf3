//! The table in docs/simulator.md: each error source alone (realistic magnitude), its effect on both methods
//! with the optical and the dynamic calibration, on straight strides inside the walkway.
//! `cargo test --no-default-features --test simulate_error_table -- --nocapture` prints it; the test checks
//! what each source must and must not do, and that the table in the docs is the one the program prints.

use fpalab::estimate;
use fpalab::params::{Method, Params};
use fpalab::simulate::{self, errors::SOURCES, DvFrame, Protocol, SimConfig, SimErrors, TenMinute};

mod simcommon;
use simcommon::{dynamic, optical, signals};

fn run(errors: SimErrors) -> [(f64, f64, usize); 4] {
    let cfg = SimConfig {
        participants: 4,
        seed: 21,
        protocol: Protocol::Thesis,
        errors,
        ten_minute: TenMinute::None,
        dv_frame: DvFrame::Start,
        dot_dialects: Default::default(),
        ..Default::default()
    };
    let params = Params { method: Method::Both, ..Default::default() };
    let lab = simulate::protocol::lab_settings();
    let inside = |y: f64| y >= lab.walkway_min_m && y <= lab.walkway_max_m;
    // [optical traj, optical pdp, dynamic traj, dynamic pdp]: (mean, MAE, n)
    let mut acc: [Vec<f64>; 4] = Default::default();
    for i in 0..cfg.participants {
        let s = simulate::simulate_participant(&cfg, i);
        let oc = optical(&s);
        for trial in ["NW", "TI", "TO"] {
            let sig = signals(&s, trial);
            let dc = dynamic(&s, &sig, &params);
            let t = s.trials.iter().find(|t| t.plan.name == trial).unwrap();
            for (ci, cal) in [(0usize, &oc), (2, &dc)] {
                let e = estimate::run(&sig, cal, s.participant.side, &params).unwrap();
                for st in t.plan.strides.iter().filter(|st| !st.turning) {
                    let y_end = st.heel_end_m.y;
                    if !(inside(st.heel_start_m.y) && inside(y_end)) {
                        continue;
                    }
                    if let Some(x) =
                        e.strides.iter().find(|x| (x.t_start_s - st.t_start_s).abs() < 0.3 && x.flags.is_empty())
                    {
                        if let Some(f) = x.fpa_traj_deg {
                            acc[ci].push(f - st.fpa_deg);
                        }
                        if let Some(f) = x.fpa_pdp_deg {
                            acc[ci + 1].push(f - st.fpa_deg);
                        }
                    }
                }
            }
        }
    }
    acc.map(|v| {
        let n = v.len().max(1) as f64;
        (v.iter().sum::<f64>() / n, v.iter().map(|x| x.abs()).sum::<f64>() / n, v.len())
    })
}

type Row = [(f64, f64, usize); 4];

fn fmt_row(name: &str, r: &Row) -> String {
    format!(
        "| {name} | {} | {:+.2}° / {:.2}° | {:+.2}° / {:.2}° | {:+.2}° / {:.2}° | {:+.2}° / {:.2}° |",
        r[0].2, r[0].0, r[0].1, r[1].0, r[1].1, r[2].0, r[2].1, r[3].0, r[3].1
    )
    .replace("-0.00°", "+0.00°")
}

#[test]
fn error_source_table() {
    let mut rows: Vec<(String, SimErrors)> = vec![("none".into(), SimErrors::none())];
    rows.extend(SOURCES.iter().map(|s| (s.to_string(), SimErrors::only(s).unwrap())));
    rows.push(("all (realistic)".into(), SimErrors::realistic()));
    // The rows are independent: one per rayon task (about a minute on 2 cores in a debug build).
    use rayon::prelude::*;
    let results: Vec<(String, Row)> = rows.into_par_iter().map(|(name, e)| (name, run(e))).collect();
    let table: Vec<String> = results.iter().map(|(n, r)| fmt_row(n, r)).collect();
    println!("| error source (alone) | strides | traj optical mean / MAE | PDP optical mean / MAE | traj dynamic mean / MAE | PDP dynamic mean / MAE |");
    println!("|---|---|---|---|---|---|");
    for line in &table {
        println!("{line}");
    }
    let get = |name: &str| results.iter().find(|(n, _)| n == name).map(|(_, r)| *r).unwrap();
    let none = get("none");
    // [0] traj optical, [1] PDP optical, [2] traj dynamic, [3] PDP dynamic: (mean, MAE, n).
    // Errors off: the trajectory's only error is the lever arm (the sensor ≈ 0.11 m ahead of the heel, yaw
    // change between mid-stances of a few degrees: ≈ 0.1° SD, docs above); the PDP's model error is 15 % of
    // the FPA (docs/accuracy.md §1: MAE 2.49° on this cohort's strides).
    assert!(none[0].1 < 0.15 && none[2].1 < 0.15, "errors off, trajectory MAE {:.3}° / {:.3}°", none[0].1, none[2].1);
    assert!(none[1].1 < 3.0 && none[3].1 < 3.0, "errors off, PDP MAE {:.3}° / {:.3}°", none[1].1, none[3].1);
    assert!(none[0].2 >= 100, "errors off: only {} walkway strides", none[0].2);
    for (name, r) in &results {
        // Every source alone keeps most strides (packet loss flags the strides a gap touches: ≈ 20 %).
        assert!(r[0].2 * 10 >= none[0].2 * 7, "{name}: {} of {} strides left", r[0].2, none[0].2);
    }
    // What the methods are built to ignore: white noise and ringing average out within the Hanning window and
    // the stride integral; the time-stamp wrap and the sync offset are handled before the estimator; the
    // sensor position matters only with the lever-arm correction (off in the thesis defaults). Each may move a
    // trajectory MAE by at most 0.03° (rounding of 170 strides' scatter).
    for name in ["imu_noise", "heel_strike_ringing", "sample_time_wrap", "sync_offset", "sensor_position"] {
        let r = get(name);
        for c in [0, 2] {
            assert!(
                (r[c].1 - none[c].1).abs() < 0.03,
                "{name}: trajectory MAE {:.3}° vs {:.3}° errors off",
                r[c].1,
                none[c].1
            );
        }
    }
    // Marker placement moves the optical calibration only; the dynamic calibration's axis error the dynamic
    // only (each by a realistic 1–3° of misalignment: ≥ 0.3° MAE on the affected side).
    let mp = get("marker_placement");
    assert!(mp[0].1 > none[0].1 + 0.3 && (mp[2].1 - none[2].1).abs() < 0.03, "marker placement: {mp:?}");
    let dc = get("dynamic_calibration");
    assert!(dc[2].1 > none[2].1 + 0.3 && (dc[0].1 - none[0].1).abs() < 0.03, "dynamic calibration: {dc:?}");
    // The fixture turning on the shoe during the session biases both calibrations (toe-in: negative mean).
    let fd = get("fixture_drift");
    assert!(fd[0].0 < -0.1 && fd[2].0 < -0.1, "fixture drift: {fd:?}");
    // The docs hold the table this program prints (a stale table fails here: paste the printed one).
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/simulator.md")).unwrap();
    let doc_rows: Vec<String> = doc
        .lines()
        .skip_while(|l| !l.starts_with("| error source (alone)"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.replace("-0.00°", "+0.00°"))
        .collect();
    assert_eq!(doc_rows, table, "docs/simulator.md's error-source table is not what the program prints");
}
