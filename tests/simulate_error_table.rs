//! `cargo test --no-default-features --test simulate_error_table -- --ignored --nocapture` prints the
//! table in docs/simulator.md: each error source alone (realistic magnitude), its effect on both methods
//! with the optical and the dynamic calibration, on straight strides inside the walkway.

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

#[test]
#[ignore = "prints the docs/simulator.md table (about a minute)"]
fn error_source_table() {
    println!("| error source (alone) | strides | traj optical mean / MAE | PDP optical mean / MAE | traj dynamic mean / MAE | PDP dynamic mean / MAE |");
    println!("|---|---|---|---|---|---|");
    let mut rows: Vec<(String, SimErrors)> = vec![("none".into(), SimErrors::none())];
    rows.extend(SOURCES.iter().map(|s| (s.to_string(), SimErrors::only(s).unwrap())));
    rows.push(("all (realistic)".into(), SimErrors::realistic()));
    for (name, e) in rows {
        let r = run(e);
        println!(
            "| {name} | {} | {:+.2}° / {:.2}° | {:+.2}° / {:.2}° | {:+.2}° / {:.2}° | {:+.2}° / {:.2}° |",
            r[0].2, r[0].0, r[0].1, r[1].0, r[1].1, r[2].0, r[2].1, r[3].0, r[3].1
        );
    }
}
