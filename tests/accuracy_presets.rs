//! The three named parameter sets (`heijs2023`, `tan2021`, `fpalab`) against the simulator's true FPA,
//! per walking condition, with the error sources off and at their realistic magnitude; and the IMU-only
//! turn detector against the simulator's `turning` truth. The README accuracy table and
//! docs/accuracy.md print these numbers (`cargo test --test accuracy_presets -- --nocapture`).
//!
//! Every bound below is the first measured value plus 0.1° (the "worse by more than 0.1°"
//! rule), unless it is one of the targets, which are stricter where noted.

use fpalab::estimate;
use fpalab::params::{self, Params};
use fpalab::simulate::{self, DvFrame, Protocol, SessionSim, SimConfig, SimErrors, TenMinute};

mod simcommon;
use simcommon::{optical, signals};

/// Per preset, per condition (NW, TI, TO): PDP errors and trajectory errors (estimate − truth, °).
#[derive(Default, Clone)]
struct Cell {
    pdp: Vec<f64>,
    traj: Vec<f64>,
}

/// Turn detection counts against the truth.
#[derive(Default, Debug)]
struct Turns {
    tp: usize,
    fp: usize,
    fn_: usize,
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}
fn mae(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum::<f64>() / v.len().max(1) as f64
}

fn cfg(errors: SimErrors) -> SimConfig {
    SimConfig {
        participants: 4,
        seed: 21,
        protocol: Protocol::Thesis,
        errors,
        ten_minute: TenMinute::None,
        dv_frame: DvFrame::Start,
        ..Default::default()
    }
}

/// The named sets, then two method options measured beside them.
const SETS: [&str; 8] = [
    "heijs2023",
    "tan2021",
    "fpalab",
    "heijs2023 + stance-mean",
    "fpalab + stance-mean",
    "fpalab + no-heading-change",
    "fpalab + no-drift",
    "heijs2023 + drift",
];

fn params_for(name: &str, cfg: &SimConfig, s: &SessionSim) -> Params {
    let mut parts = name.split(" + ");
    let mut p = params::preset(parts.next().unwrap()).unwrap();
    for option in parts {
        match option {
            "stance-mean" => p.heading_reference = fpalab::params::HeadingReference::StanceMean,
            "no-heading-change" => p.pdp.heading_change_correction = false,
            "drift" => p.pdp.drift_correction = true,
            "no-drift" => p.pdp.drift_correction = false,
            o => panic!("unknown option {o}"),
        }
    }
    p.calibration = fpalab::params::CalibrationMode::Optical;
    // What a session supplies: the manifest's sensor position (tape-measured, with its error).
    p.trajectory.sensor_position_in_foot_m = Some(simulate::measured_sensor_position(cfg, &s.participant));
    p
}

/// Straight strides (truth not turning) inside the walkway, clean apart from the turn flag, optical
/// calibration. Returns per preset the three condition cells, and the turn counts of the default set.
fn run(cfg: &SimConfig) -> (Vec<[Cell; 3]>, Turns) {
    run_sets(cfg, &SETS)
}

/// [`run`] for the sets `sets` (names as in [`SETS`]).
fn run_sets(cfg: &SimConfig, sets: &[&str]) -> (Vec<[Cell; 3]>, Turns) {
    let mut cells: Vec<[Cell; 3]> = sets.iter().map(|_| Default::default()).collect();
    let mut turns = Turns::default();
    let lab = simulate::protocol::lab_settings();
    let inside = |y: f64| y >= lab.walkway_min_m && y <= lab.walkway_max_m;
    for i in 0..cfg.participants {
        let s = simulate::simulate_participant(cfg, i);
        let oc = optical(&s);
        for (ci, trial) in ["NW", "TI", "TO"].into_iter().enumerate() {
            let sig = signals(&s, trial);
            let t = s.trials.iter().find(|t| t.plan.name == trial).unwrap();
            for (pi, name) in sets.iter().enumerate() {
                let p = params_for(name, cfg, &s);
                let e = estimate::run(&sig, &oc, s.participant.side, &p).unwrap();
                for st in &t.plan.strides {
                    let Some(x) = e
                        .strides
                        .iter()
                        .find(|x| (x.t_start_s - st.t_start_s).abs() < 0.3 && (x.t_end_s - st.t_end_s).abs() < 0.3)
                    else {
                        continue;
                    };
                    let flagged = x.flags.contains(&estimate::StrideFlag::Turning);
                    if pi == 0 {
                        match (flagged, st.turning) {
                            (true, true) => turns.tp += 1,
                            (true, false) => turns.fp += 1,
                            (false, true) => turns.fn_ += 1,
                            _ => {}
                        }
                    }
                    let clean = x.flags.iter().all(|f| *f == estimate::StrideFlag::Turning);
                    if st.turning || !clean || !(inside(st.heel_start_m.y) && inside(st.heel_end_m.y)) {
                        continue;
                    }
                    if let Some(f) = x.fpa_pdp_deg {
                        cells[pi][ci].pdp.push(f - st.fpa_deg);
                    }
                    if let Some(f) = x.fpa_traj_deg {
                        cells[pi][ci].traj.push(f - st.fpa_deg);
                    }
                }
            }
        }
    }
    (cells, turns)
}

fn print(title: &str, cells: &[[Cell; 3]]) {
    println!("{title}");
    println!("| parameter set | method | natural mean / MAE | toe-in mean / MAE | toe-out mean / MAE |");
    println!("|---|---|---|---|---|");
    for (name, c) in SETS.iter().zip(cells) {
        for (m, get) in [("PDP", (|c: &Cell| &c.pdp) as fn(&Cell) -> &Vec<f64>), ("trajectory", |c: &Cell| &c.traj)] {
            let f: Vec<String> =
                c.iter().map(|c| format!("{:+.2}° / {:.2}° (n {})", mean(get(c)), mae(get(c)), get(c).len())).collect();
            println!("| {name} | {m} | {} | {} | {} |", f[0], f[1], f[2]);
        }
    }
}

/// Errors off, optical calibration: the targets for the `fpalab` set — PDP |mean| ≤ 0.5° and
/// MAE ≤ 1.0° in every condition, trajectory MAE ≤ 0.2° — and the thesis set keeps its overshoot
/// (the measurement the correction is judged against).
#[test]
fn errors_off_presets_against_truth() {
    let (cells, turns) = run(&cfg(SimErrors::none()));
    print("errors off, optical calibration, straight walkway strides", &cells);
    check_turns("errors off, thesis protocol", &turns);
    let f = &cells[2];
    // Measured 2026-12-20 (docs/accuracy.md §3), natural / toe-in / toe-out: fpalab PDP mean +0.05 / −0.14 /
    // +0.14°, MAE 0.13 / 0.20 / 0.28°; trajectory MAE 0.00°. Bounds: those + 0.1° (the rule), all
    // inside the targets (|mean| ≤ 0.5°, PDP MAE ≤ 1.0°, trajectory MAE ≤ 0.2°).
    let pdp_mean_bound: [f64; 3] = [0.15, 0.24, 0.24];
    let pdp_mae_bound: [f64; 3] = [0.23, 0.30, 0.38];
    for (ci, (c, cond)) in f.iter().zip(["natural", "toe-in", "toe-out"]).enumerate() {
        assert!(c.pdp.len() >= 30 && c.traj.len() >= 30, "{cond}: too few strides");
        assert!(mean(&c.pdp).abs() <= pdp_mean_bound[ci].min(0.5), "{cond}: corrected PDP mean {}", mean(&c.pdp));
        assert!(mae(&c.pdp) <= pdp_mae_bound[ci].min(1.0), "{cond}: corrected PDP MAE {}", mae(&c.pdp));
        assert!(mae(&c.traj) <= 0.1, "{cond}: trajectory MAE {}", mae(&c.traj));
        // The heading-change and drift corrections are adopted only while no worse than without (+0.1°).
        assert!(mae(&c.pdp) <= mae(&cells[5][ci].pdp) + 0.1, "{cond}: heading-change correction worse");
        assert!(mae(&c.pdp) <= mae(&cells[6][ci].pdp) + 0.1, "{cond}: drift correction worse");
    }
    check_readme(&cells, 0..3);
    // The thesis PDP overshoots toe-out walking by ≈ 4° here; if it did not, the comparison is void.
    assert!(mean(&cells[0][2].pdp) > 2.0, "thesis PDP toe-out mean {}", mean(&cells[0][2].pdp));
}

/// Realistic errors, optical calibration: in every condition the corrected PDP's MAE is within 0.5° of
/// the trajectory method's, and neither method of `fpalab` is worse than `heijs2023`.
#[test]
fn realistic_errors_presets_against_truth() {
    let (cells, turns) = run(&cfg(SimErrors::realistic()));
    print("realistic errors, optical calibration, straight walkway strides", &cells);
    check_turns("realistic errors, thesis protocol", &turns);
    check_readme(&cells, 3..6);
    // Measured 2026-12-20 (docs/accuracy.md §3), natural / toe-in / toe-out MAE: fpalab PDP 1.24 / 1.23 /
    // 1.24°, trajectory 1.22 / 1.12 / 1.30°. Bounds: those + 0.1°.
    let pdp_bound = [1.34, 1.33, 1.34];
    let traj_bound = [1.32, 1.22, 1.40];
    for (ci, (h, f)) in cells[0].iter().zip(&cells[2]).enumerate() {
        assert!(f.pdp.len() >= 20, "condition {ci}: too few strides");
        assert!(mae(&f.pdp) <= pdp_bound[ci], "condition {ci}: corrected PDP MAE {}", mae(&f.pdp));
        assert!(mae(&f.traj) <= traj_bound[ci], "condition {ci}: trajectory MAE {}", mae(&f.traj));
        assert!(mae(&f.pdp) <= mae(&cells[5][ci].pdp) + 0.1, "condition {ci}: heading-change correction worse");
        assert!(mae(&f.pdp) <= mae(&cells[6][ci].pdp) + 0.1, "condition {ci}: drift correction worse");
        assert!(
            mae(&f.pdp) <= mae(&f.traj) + 0.5,
            "condition {ci}: PDP {} vs trajectory {}",
            mae(&f.pdp),
            mae(&f.traj)
        );
        assert!(mae(&f.pdp) <= mae(&h.pdp), "condition {ci}: corrected PDP {} vs thesis {}", mae(&f.pdp), mae(&h.pdp));
        // 0.01°: the lever-arm corrected trajectory ties the thesis one under realistic errors (toe-out
        // 1.2979° vs 1.2977° after the stance recovery and the gap rule landed); worse by more fails.
        assert!(
            mae(&f.traj) <= mae(&h.traj) + 0.01,
            "condition {ci}: trajectory {} vs thesis {}",
            mae(&f.traj),
            mae(&h.traj)
        );
    }
}

/// The PDP drift correction (`pdp.drift_correction`) against each simulated error source alone, at its
/// realistic magnitude (docs/accuracy.md §7): PDP MAE per condition of `fpalab` without and with it.
/// `cargo test --test accuracy_presets -- --ignored --nocapture drift_correction_by_error_source`.
#[test]
#[ignore = "prints the per-error-source table of docs/accuracy.md"]
fn drift_correction_by_error_source() {
    let sets = ["fpalab + no-drift", "fpalab"];
    println!("| error source | fpalab PDP MAE (SD) natural / toe-in / toe-out | + drift correction |");
    println!("|---|---|---|");
    let mut all: Vec<(&str, SimErrors)> =
        simulate::errors::SOURCES.iter().map(|s| (*s, SimErrors::only(s).unwrap())).collect();
    all.push(("all (realistic)", SimErrors::realistic()));
    all.push(("all but marker placement", SimErrors { marker_placement_mm: 0.0, ..SimErrors::realistic() }));
    let sd = |v: &[f64]| (v.iter().map(|x| (x - mean(v)).powi(2)).sum::<f64>() / (v.len().max(2) - 1) as f64).sqrt();
    for (name, e) in all {
        let (cells, _) = run_sets(&cfg(e), &sets);
        let f = |c: &[Cell; 3]| {
            c.iter().map(|c| format!("{:.2} (SD {:.2})", mae(&c.pdp), sd(&c.pdp))).collect::<Vec<_>>().join(" / ")
        };
        println!("| {name} | {} | {} |", f(&cells[0]), f(&cells[1]));
    }
}

/// The MAE cells (°) of the README accuracy table's row for `set` and `method` ("PDP" or "trajectory"):
/// errors off natural / toe-in / toe-out, realistic natural / toe-in / toe-out, gaitmap left / right.
fn readme_row(set: &str, method: &str) -> Vec<f64> {
    let readme = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let line = readme
        .lines()
        .find(|l| l.starts_with(&format!("| {set} | {method}")))
        .unwrap_or_else(|| panic!("README has no accuracy row `{set} | {method}`"));
    line.split('|')
        .skip(3)
        .filter(|c| !c.trim().is_empty())
        .map(|c| c.split_whitespace().next().unwrap().parse::<f64>().unwrap())
        .collect()
}

/// The README accuracy table holds what the test measured (it rounds to 0.01°): columns `cols` of the rows
/// of heijs2023, tan2021 and fpalab.
fn check_readme(cells: &[[Cell; 3]], cols: std::ops::Range<usize>) {
    for (pi, set) in ["heijs2023", "tan2021", "fpalab"].iter().enumerate() {
        for (m, get) in [("PDP", (|c: &Cell| &c.pdp) as fn(&Cell) -> &Vec<f64>), ("trajectory", |c: &Cell| &c.traj)] {
            let row = readme_row(set, m);
            for (ci, col) in cols.clone().enumerate() {
                let got = mae(get(&cells[pi][ci]));
                assert!(
                    (row[col] - got).abs() <= 0.005 + 1e-9,
                    "README {set} {m} column {col}: {} but measured {got:.3}",
                    row[col]
                );
            }
        }
    }
}

/// The bounds for the IMU-only turn flags against the simulator's truth: recall ≥ 95 %,
/// precision ≥ 90 % (measured 2026-12-19 on the thesis protocol: TP 292, FP 19, FN 0 with and without
/// the sensor errors — 100 % / 93.9 %).
fn check_turns(what: &str, t: &Turns) {
    let recall = t.tp as f64 / (t.tp + t.fn_) as f64;
    let precision = t.tp as f64 / (t.tp + t.fp) as f64;
    eprintln!("turns ({what}): {t:?}, recall {recall:.3}, precision {precision:.3}");
    assert!(t.tp >= 100, "{what}: too few turning strides ({t:?})");
    assert!(recall >= 0.95 && precision >= 0.90, "{what}: recall {recall:.3}, precision {precision:.3}");
}

/// The corrected PDP's post-pass with no transport and the thesis search window gives back the
/// thesis PDP exactly (same sample, same angle), so the corrected variant changes only what it says.
#[test]
fn pdp_post_pass_without_correction_is_the_thesis_pdp() {
    let c = SimConfig { participants: 1, protocol: Protocol::Short, ..cfg(SimErrors::realistic()) };
    let s = simulate::simulate_participant(&c, 0);
    let sig = signals(&s, "NW");
    let p = Params::default();
    let e = estimate::run(&sig, &optical(&s), s.participant.side, &p).unwrap();
    let mut again = e.clone();
    let opts = estimate::pdp_corrected::PdpOptions {
        hanning_len: p.samples(sig.rate_hz).hanning_len,
        search: estimate::pdp_corrected::PdpSearch::SecondHalfOfSwing,
        lever_s_m: None,
        gravity_mps2: p.trajectory.gravity_mps2,
        heading_change: None,
        max_pdp_traj_diff_deg: p.plausibility.max_pdp_traj_diff_deg,
        drift_correction: false,
    };
    estimate::pdp_corrected::apply(
        &sig,
        &e.stance,
        &mut again.strides,
        &mut again.traces,
        s.participant.side.sign(),
        &opts,
    );
    assert!(e.strides.len() > 10);
    for (a, b) in e.strides.iter().zip(&again.strides) {
        assert_eq!(a.pdp_sample, b.pdp_sample);
        // The heading goes through degrees and back: rounding only.
        assert!((a.fpa_pdp_deg.unwrap() - b.fpa_pdp_deg.unwrap()).abs() < 1e-9);
    }
    let worst = e
        .traces
        .free_acc_smooth_f_mps2
        .iter()
        .zip(&again.traces.free_acc_smooth_f_mps2)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).norm()));
    assert!(worst < 1e-9, "smoothed trace differs by {worst} m/s²");
    // The stance-averaged heading differs from the midpoint's only by what the orientation output does
    // while the foot is flat (realistic errors: slow heading and tilt processes, so little).
    let mut q = p.clone();
    q.heading_reference = fpalab::params::HeadingReference::StanceMean;
    let m = estimate::run(&sig, &optical(&s), s.participant.side, &q).unwrap();
    let d: Vec<f64> =
        e.strides.iter().zip(&m.strides).map(|(a, b)| (a.heading_l_deg - b.heading_l_deg).abs()).collect();
    let dmax = d.iter().fold(0.0f64, |a, &b| a.max(b));
    eprintln!("stance-mean vs midpoint heading: max {dmax:.4}°, mean {:.4}°", d.iter().sum::<f64>() / d.len() as f64);
    assert!(dmax > 0.0 && dmax < 2.0, "stance-mean heading change {dmax}°");
}

/// The PDP drift correction removes what it is for: a constant tilt error of the orientation output (2°
/// about north, every sample; the simulated walkway runs roughly north–south, so it is a roll of the foot) leaks `g·ε` into the horizontal free acceleration and turns the corrected PDP's
/// direction; with `pdp.drift_correction` the leak is the stride's de-drift acceleration and comes out.
/// What stays is the tilt's rotation of the true acceleration (its vertical part leaks sideways by
/// `a_z·sin ε`), which no per-stride constant can remove. Errors off otherwise, one participant, natural,
/// toe-in and toe-out walking, the straight walking strides.
#[test]
fn drift_correction_removes_a_constant_tilt_error() {
    let c = SimConfig { participants: 1, protocol: Protocol::Short, ..cfg(SimErrors::none()) };
    let s = simulate::simulate_participant(&c, 0);
    let tilt = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::y_axis(), 2f64.to_radians());
    let mut shift = [Vec::new(), Vec::new()];
    for trial in ["NW", "TI", "TO"] {
        let sig = signals(&s, trial);
        let mut tilted = sig.clone();
        for q in &mut tilted.quat_ls {
            *q = tilt * *q;
        }
        for (k, drift) in [false, true].into_iter().enumerate() {
            let mut p = params::preset("fpalab").unwrap();
            p.calibration = fpalab::params::CalibrationMode::Optical;
            p.pdp.drift_correction = drift;
            let e0 = estimate::run(&sig, &optical(&s), s.participant.side, &p).unwrap();
            let e1 = estimate::run(&tilted, &optical(&s), s.participant.side, &p).unwrap();
            assert_eq!(e0.strides.len(), e1.strides.len(), "the stances do not depend on the orientation");
            for (a, b) in e0.strides.iter().zip(&e1.strides) {
                // Walking strides only: a standing foot has no deceleration to take a direction from.
                let walking = a.stride_length_m > 0.5 && !a.flags.contains(&estimate::StrideFlag::Turning);
                if let (Some(x), Some(y), true) = (a.fpa_pdp_deg, b.fpa_pdp_deg, walking) {
                    shift[k].push((y - x).abs());
                }
            }
        }
    }
    let (without, with) = (mean(&shift[0]), mean(&shift[1]));
    eprintln!(
        "2° tilt: PDP moves by {without:.3}° without the drift correction, {with:.3}° with it (n {})",
        shift[1].len()
    );
    assert!(shift[1].len() >= 15);
    assert!(without > 0.3, "the tilt should move the uncorrected PDP: {without:.3}°");
    assert!(with < 0.5 * without, "drift correction: {with:.3}° vs {without:.3}° without");
}

/// The IMU-only turn detector against the simulator's `turning` truth (a stride that is part of a turn
/// or whose foot yaws > 20°), realistic errors (magnetic disturbance at the turns, heading lag): the
/// issue's bounds, recall ≥ 95 % and precision ≥ 90 %.
#[test]
fn turn_detector_against_truth() {
    let c = SimConfig { participants: 3, protocol: Protocol::Short, ..cfg(SimErrors::realistic()) };
    let mut turns = Turns::default();
    for i in 0..c.participants {
        let s = simulate::simulate_participant(&c, i);
        let oc = optical(&s);
        for t in s.trials.iter().filter(|t| !t.plan.strides.is_empty()) {
            let sig = signals(&s, &t.plan.name);
            let e = estimate::run(&sig, &oc, s.participant.side, &Params::default()).unwrap();
            for st in &t.plan.strides {
                let Some(x) = e.strides.iter().find(|x| (x.t_start_s - st.t_start_s).abs() < 0.3) else {
                    continue;
                };
                match (x.flags.contains(&estimate::StrideFlag::Turning), st.turning) {
                    (true, true) => turns.tp += 1,
                    (true, false) => turns.fp += 1,
                    (false, true) => turns.fn_ += 1,
                    _ => {}
                }
            }
        }
    }
    let recall = turns.tp as f64 / (turns.tp + turns.fn_) as f64;
    let precision = turns.tp as f64 / (turns.tp + turns.fp) as f64;
    eprintln!("turns: {turns:?}, recall {recall:.3}, precision {precision:.3}");
    assert!(turns.tp >= 20, "too few turning strides to judge ({turns:?})");
    assert!(recall >= 0.95 && precision >= 0.90, "recall {recall:.3}, precision {precision:.3}");
}

/// The IMU-only turn flags against the motion-capture exclusion `fpalab validate` makes (thesis §8.1:
/// `turning` and `before-turn`) on the bundled sample cohort, optical calibration, every stride
/// `validate` matched. Measured: TP 541, FP 18, FN 20 — recall 96.4 %, precision 96.8 %; the issue's
/// bounds are 95 % / 90 %.
#[test]
fn turn_detector_against_mocap_exclusion() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sample_sessions");
    let cohort = fpalab::io::manifest::load_cohort(&dir).unwrap();
    let v = fpalab::validate::validate_cohort(
        &cohort,
        &[fpalab::params::CalibrationMode::Optical],
        &Params::default(),
        &|| {},
    )
    .unwrap();
    let mut t = Turns::default();
    for r in &v.steps {
        let flagged = r.flags.split(';').any(|f| f == "turning");
        let mocap = r.excluded.split(';').any(|e| e.starts_with("turning") || e.starts_with("before-turn"));
        match (flagged, mocap) {
            (true, true) => t.tp += 1,
            (true, false) => t.fp += 1,
            (false, true) => t.fn_ += 1,
            _ => {}
        }
    }
    let recall = t.tp as f64 / (t.tp + t.fn_) as f64;
    let precision = t.tp as f64 / (t.tp + t.fp) as f64;
    eprintln!("turns vs mocap exclusion: {t:?}, recall {recall:.3}, precision {precision:.3}");
    assert!(t.tp >= 100, "too few turning strides ({t:?})");
    assert!(recall >= 0.95 && precision >= 0.90, "recall {recall:.3}, precision {precision:.3}");
}

/// The named sets on the bundled sample cohort (`fpalab validate sample_sessions`, optical calibration,
/// straight strides against the optical FPA; MAE per condition as `validate`'s summary computes it: the
/// mean over trials of each trial's MAE). Measured 2026-12-20 (docs/accuracy.md §3), fpalab PDP natural /
/// toe-in / toe-out / walking: 0.64 / 0.49 / 0.29 / 0.47°; bounds those + 0.1°, `fpalab` no worse than
/// `heijs2023` in any row, either method (+0.01° for the trajectory's ties), and its PDP no worse than
/// without the drift correction by more than 0.1°.
#[test]
fn presets_on_sample_cohort() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sample_sessions");
    let cohort = fpalab::io::manifest::load_cohort(&dir).unwrap();
    let names = ["heijs2023", "fpalab + no-heading-change", "fpalab", "fpalab + no-drift", "heijs2023 + drift"];
    let mut rows = Vec::new();
    for name in names {
        let mut parts = name.split(" + ");
        let mut p = params::preset(parts.next().unwrap()).unwrap();
        match parts.next() {
            Some("no-heading-change") => p.pdp.heading_change_correction = false,
            Some("drift") => p.pdp.drift_correction = true,
            Some("no-drift") => p.pdp.drift_correction = false,
            _ => {}
        }
        let v = fpalab::validate::validate_cohort(&cohort, &[fpalab::params::CalibrationMode::Optical], &p, &|| {})
            .unwrap();
        for r in &v.summary {
            println!(
                "| {name} | {} | {} | {} | {:.2}° ({:+.2}°) |",
                r.method, r.condition, r.n_steps, r.mae_deg, r.mean_diff_deg
            );
        }
        rows.push(v.summary);
    }
    let bound = [("natural", 0.74), ("toe-in", 0.59), ("toe-out", 0.39), ("walking", 0.57)];
    let mut checked = 0;
    for f in &rows[2] {
        let h = rows[0].iter().find(|h| h.method == f.method && h.condition == f.condition).unwrap();
        let slack = if f.method == "pdp" { 0.0 } else { 0.01 };
        assert!(
            f.mae_deg <= h.mae_deg + slack,
            "{} {}: fpalab {} vs heijs2023 {}",
            f.method,
            f.condition,
            f.mae_deg,
            h.mae_deg
        );
        if f.method == "pdp" {
            // The drift correction is adopted only while no worse than without it (+0.1°).
            let nd = rows[3].iter().find(|h| h.method == f.method && h.condition == f.condition).unwrap();
            assert!(
                f.mae_deg <= nd.mae_deg + 0.1,
                "pdp {}: drift correction {} vs {}",
                f.condition,
                f.mae_deg,
                nd.mae_deg
            );
            if let Some((_, b)) = bound.iter().find(|(c, _)| *c == f.condition) {
                assert!(f.mae_deg <= *b, "pdp {}: MAE {} above {b}", f.condition, f.mae_deg);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, bound.len());
}

/// The `pdp-traj-disagree` flag is decided with the PDP the stride ends up with: the corrected PDP's
/// post-pass re-decides it (it was the thesis PDP's before). Toe-out walking, where the thesis PDP
/// overshoots by ≈ 4° and the corrected one does not, with the threshold lowered to 2.5°.
#[test]
fn disagree_flag_follows_the_corrected_pdp() {
    let c = SimConfig { participants: 1, protocol: Protocol::Short, ..cfg(SimErrors::none()) };
    let s = simulate::simulate_participant(&c, 0);
    let sig = signals(&s, "TO");
    let mut flagged = Vec::new();
    for name in ["heijs2023", "fpalab"] {
        let mut p = params::preset(name).unwrap();
        p.calibration = fpalab::params::CalibrationMode::Optical;
        p.plausibility.max_pdp_traj_diff_deg = 2.5;
        let e = estimate::run(&sig, &optical(&s), s.participant.side, &p).unwrap();
        let mut n = 0;
        for x in &e.strides {
            let on = x.flags.contains(&estimate::StrideFlag::PdpTrajDisagree);
            if let (Some(a), Some(b)) = (x.fpa_pdp_deg, x.fpa_traj_deg) {
                let d = fpalab::estimate::plausibility::angle_diff_deg(a, b).abs();
                assert_eq!(on, d > 2.5, "{name} stride {}: PDP {a:.2}° trajectory {b:.2}° flag {on}", x.index);
            }
            n += usize::from(on);
        }
        flagged.push(n);
    }
    eprintln!("pdp-traj-disagree at 2.5°: heijs2023 {}, fpalab {}", flagged[0], flagged[1]);
    assert!(flagged[0] >= 10 && flagged[1] < flagged[0], "flagged strides {flagged:?}");
}
