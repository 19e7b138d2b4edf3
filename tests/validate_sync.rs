//! Issue 11, items 7 and 8 on simulated cohorts: the synchronisation checks itself (disturbed sync lifts
//! are either synchronised within one IMU sample or excluded, never used mis-synchronised), another
//! lab's walkway is found from the heel path or warned about, and every output states what was computed.
use fpalab::io::{self, Loaded};
use fpalab::model::{Cohort, LabSettings};
use fpalab::params::{CalibrationMode, Params};
use fpalab::simulate::protocol::{LabVariant, LiftKind};
use fpalab::simulate::{self, Protocol, SimConfig, SimErrors, TenMinute};
use fpalab::validate::{self, report, Validation};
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

fn f(m: &BTreeMap<String, String>, k: &str) -> f64 {
    m.get(k).and_then(|v| v.parse().ok()).unwrap()
}

fn load(dir: &Path) -> Cohort {
    match io::load_path(dir).unwrap() {
        Loaded::Cohort(c) => c,
        _ => panic!("not a cohort"),
    }
}

fn simulate(dir: &Path, cfg: &SimConfig) -> Cohort {
    simulate::write_cohort(dir, cfg, false, &|| {}).unwrap();
    load(dir)
}

/// The true offset of every walking trial (truth/<TRIAL>.csv: mocap time − IMU time of a stride).
fn true_offsets(c: &Cohort) -> BTreeMap<(String, String), f64> {
    let mut out = BTreeMap::new();
    for s in &c.sessions {
        for t in &s.trials {
            let truth = read_rows(&s.root().join("truth").join(format!("{}.csv", t.name)));
            out.insert(
                (s.participant.clone(), t.name.clone()),
                f(&truth[0], "t_start_mocap_s") - f(&truth[0], "t_start_s"),
            );
        }
    }
    out
}

/// (synchronised within one IMU sample, excluded, used mis-synchronised) over all trials.
fn tally(v: &Validation, truth: &BTreeMap<(String, String), f64>) -> (usize, usize, Vec<String>) {
    let (mut ok, mut excluded, mut wrong) = (0, 0, Vec::new());
    for t in v.sessions.iter().flat_map(|s| s.trials.iter()) {
        let true_off = truth[&(t.participant.clone(), t.trial.clone())];
        let steps: Vec<_> = v.steps.iter().filter(|r| r.participant == t.participant && r.trial == t.trial).collect();
        match (&t.sync, t.sync_excluded()) {
            (Some(_), Some(_)) | (None, _) => {
                excluded += 1;
                // an excluded trial contributes no stride to the statistics
                assert!(steps.iter().all(|r| !r.is_straight()), "{} {}: excluded but used", t.participant, t.trial);
            }
            // one IMU sample at 60 Hz
            (Some(s), None) if (s.offset_s - true_off).abs() <= 1.0 / 60.0 => ok += 1,
            (Some(s), None) => wrong.push(format!(
                "{} {}: offset {:.4} s, truth {true_off:.4} s ({}, agreement {:?})",
                t.participant,
                t.trial,
                s.offset_s,
                s.method.as_str(),
                s.agreement
            )),
        }
    }
    (ok, excluded, wrong)
}

/// Disturbed lifts (weight shifts and small steps before it, a weak lift, a second lift) with the
/// realistic sensor and marker noise: every trial is synchronised within one IMU sample (1/60 s) or
/// excluded, never used mis-synchronised; and the disturbances are real: the first-peak rule alone
/// (the check switched off) gets some of the same trials wrong.
#[test]
fn disturbed_lifts_are_found_or_excluded() {
    let mut total = (0, 0);
    let mut first_peak_wrong = 0;
    let mut n_trials = 0;
    for (k, lift) in [LiftKind::Weak, LiftKind::Shifts, LiftKind::Steps, LiftKind::Double, LiftKind::Disturbed]
        .into_iter()
        .enumerate()
    {
        let tmp = tempfile::tempdir().unwrap();
        let cfg = SimConfig {
            participants: 2,
            seed: 40 + k as u64,
            protocol: Protocol::Short,
            errors: SimErrors::realistic(),
            ten_minute: TenMinute::None,
            variant: LabVariant { lift, ..Default::default() },
            ..Default::default()
        };
        let c = simulate(tmp.path(), &cfg);
        let truth = true_offsets(&c);
        let v = validate::validate_cohort(&c, &[CalibrationMode::Optical], &Params::default(), &|| {}).unwrap();
        let (ok, excluded, wrong) = tally(&v, &truth);
        assert!(wrong.is_empty(), "{lift:?}: used mis-synchronised: {wrong:?}");
        total.0 += ok;
        total.1 += excluded;
        n_trials += ok + excluded;
        let mut p = Params::default();
        p.validation.sync_check_window_s = 0.0;
        p.validation.sync_min_agreement = 0.0;
        let v0 = validate::validate_cohort(&c, &[CalibrationMode::Optical], &p, &|| {}).unwrap();
        first_peak_wrong += tally(&v0, &truth).2.len();
    }
    // Exclusion is the exception: at most one trial in five (a check that excluded everything would
    // pass the test above).
    assert!(total.0 * 5 >= n_trials * 4, "only {} of {n_trials} trials synchronised ({} excluded)", total.0, total.1);
    assert!(first_peak_wrong > 0, "the disturbed lifts did not disturb the first-peak rule");
}

/// A clean lift: the check keeps the first-peak offset (same offset as without the check) and says
/// how well it agrees.
#[test]
fn clean_lift_keeps_the_first_peak_offset() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = SimConfig {
        participants: 1,
        seed: 3,
        protocol: Protocol::Short,
        ten_minute: TenMinute::None,
        ..Default::default()
    };
    let c = simulate(tmp.path(), &cfg);
    let v = validate::validate_cohort(&c, &[CalibrationMode::Optical], &Params::default(), &|| {}).unwrap();
    let mut p = Params::default();
    p.validation.sync_check_window_s = 0.0;
    p.validation.sync_min_agreement = 0.0;
    let v0 = validate::validate_cohort(&c, &[CalibrationMode::Optical], &p, &|| {}).unwrap();
    for (a, b) in v.sessions[0].trials.iter().zip(&v0.sessions[0].trials) {
        let (sa, sb) = (a.sync.as_ref().unwrap(), b.sync.as_ref().unwrap());
        assert_eq!(sa.offset_s, sb.offset_s, "{}", a.trial);
        assert!(sa.first_peak_offset_s.is_none() && sa.excluded.is_none(), "{}: {sa:?}", a.trial);
        // correct offsets agree ≥ 0.9 on the simulator (docs/validation.md)
        assert!(sa.agreement.is_some_and(|x| x >= 0.9), "{}: agreement {:?}", a.trial, sa.agreement);
    }
}

/// A trial whose offset cannot be made to agree (its mocap file is another participant's: the lifts are
/// alike, the walking is not) is excluded with its reason in sync.csv, stats.txt and every `#` header,
/// and its strides carry `sync-unverified`. (The same participant's other trial of the same protocol
/// can agree by chance — 0.83 on the simulator, where every pass is alike: the check is about the
/// offset, not about which file it is.)
#[test]
fn an_unverified_trial_is_excluded_with_its_reason_everywhere() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = SimConfig { participants: 2, seed: 5, ten_minute: TenMinute::None, ..Default::default() };
    let mut c = simulate(tmp.path(), &cfg);
    let (a, b) = (c.sessions[0].trials[0].mocap.clone(), c.sessions[1].trials[0].mocap.clone());
    c.sessions[0].trials[0].mocap = b;
    c.sessions[1].trials[0].mocap = a;
    let swapped: Vec<(String, String)> =
        c.sessions.iter().map(|s| (s.participant.clone(), s.trials[0].name.clone())).collect();
    let v = validate::validate_cohort(&c, &[CalibrationMode::Optical], &Params::default(), &|| {}).unwrap();
    let out = tmp.path().join("validation");
    report::write_all(&v, &out, false).unwrap();
    let sync = read_rows(&out.join("sync.csv"));
    let stats = std::fs::read_to_string(out.join("stats.txt")).unwrap();
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    for (p, name) in &swapped {
        let t =
            v.sessions.iter().flat_map(|s| s.trials.iter()).find(|t| &t.participant == p && &t.trial == name).unwrap();
        assert!(t.sync_excluded().is_some(), "{p} {name}: used with another participant's mocap: {:?}", t.sync);
        let row = sync.iter().find(|r| &r["participant"] == p && &r["trial"] == name).unwrap();
        assert!(row["error"].contains("sync not verified"), "{row:?}");
        let line = stats.lines().find(|l| l.contains(&format!("{p} {name}: offset"))).unwrap();
        assert!(line.contains("EXCLUDED: sync not verified"), "{line}");
        assert!(summary
            .lines()
            .any(|l| l.starts_with(&format!("# warning: {p} {name}:")) && l.contains("sync not verified")));
        for r in v.steps.iter().filter(|r| &r.participant == p && &r.trial == name) {
            assert!(r.excluded.contains("sync-unverified") && !r.is_straight(), "{}", r.excluded);
        }
    }
    // the other trials keep their own files and are used
    for t in v.sessions.iter().flat_map(|s| s.trials.iter().skip(1)) {
        assert!(t.sync_excluded().is_none() && t.n_straight > 0, "{} {}: {:?}", t.participant, t.trial, t.sync);
    }
}

/// Another lab's walkway (passes moved by 3 m in x and 5 m in y): with the thesis lab's limits most
/// straight strides are dropped, and the CLI, the headers and stats.txt say so; without `[lab]`
/// (`walkway = "auto"`) about as many strides are used as on the thesis-placed walkway with its own
/// limits.
#[test]
fn another_labs_walkway_auto_limits_and_warning() {
    let base = SimConfig {
        participants: 2,
        seed: 11,
        protocol: Protocol::Short,
        ten_minute: TenMinute::None,
        ..Default::default()
    };
    let tmp_a = tempfile::tempdir().unwrap();
    let home = simulate(tmp_a.path(), &base);
    let tmp_b = tempfile::tempdir().unwrap();
    let moved = SimConfig {
        variant: LabVariant { walkway_shift_m: [3.0, 5.0], ..Default::default() },
        lab_in_manifest: false,
        ..base.clone()
    };
    let elsewhere = simulate(tmp_b.path(), &moved);
    assert!(elsewhere.sessions.iter().all(|s| s.lab.walkway_auto), "no [lab]: auto");
    let cal = [CalibrationMode::Optical];
    let p = Params::default();
    let straight = |v: &Validation| v.steps.iter().filter(|r| r.is_straight()).count();
    let v_home = validate::validate_cohort(&home, &cal, &p, &|| {}).unwrap();
    let v_auto = validate::validate_cohort(&elsewhere, &cal, &p, &|| {}).unwrap();
    let (n_home, n_auto) = (straight(&v_home), straight(&v_auto));
    assert!(n_home >= 10, "{n_home}");
    // The two cohorts walk the same strides (same seed, the walkway moved); the automatic limits sit
    // where the turns begin, the simulator's fixed ones 0.3–0.4 m inside the pass ends: allow a
    // quarter fewer or more.
    assert!(n_auto * 4 >= n_home * 3 && n_auto * 4 <= n_home * 5, "auto {n_auto} vs home {n_home}");
    // The thesis lab's limits on the moved walkway: y ∈ [−0.6, 1.5] m lies before the passes.
    let mut thesis = elsewhere.clone();
    for s in &mut thesis.sessions {
        s.lab = LabSettings::default();
    }
    let v_thesis = validate::validate_cohort(&thesis, &cal, &p, &|| {}).unwrap();
    assert!(straight(&v_thesis) * 2 < n_auto, "thesis limits kept {} of {n_auto}", straight(&v_thesis));
    let warned: Vec<String> =
        report::all_warnings(&v_thesis).into_iter().filter(|w| w.contains("walkway limits")).collect();
    assert!(!warned.is_empty(), "no walkway warning");
    assert!(warned[0].contains("y ∈ [-0.60, 1.50] m"), "{}", warned[0]);
    assert!(report::all_warnings(&v_auto).iter().all(|w| !w.contains("walkway limits")), "auto limits warned");
    let out = tmp_b.path().join("v");
    report::write_all(&v_thesis, &out, false).unwrap();
    for f in ["steps.csv", "summary.csv", "sync.csv", "drift.csv", "mount_walking.csv", "stats.txt"] {
        let text = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(text.contains("walkway limits y ∈ [-0.60, 1.50] m"), "{f} does not carry the warning");
    }
    // sync.csv says which limits each trial used
    let sync = read_rows(&tmp_b.path().join("v").join("sync.csv"));
    assert!(sync.iter().all(|r| r["walkway"] == "fixed" && r["walkway_min_m"] == "-0.6"));
    let out = tmp_b.path().join("va");
    report::write_all(&v_auto, &out, false).unwrap();
    let sync = read_rows(&out.join("sync.csv"));
    for r in &sync {
        assert_eq!((r["walkway"].as_str(), r["walkway_axis"].as_str()), ("auto", "y"), "{r:?}");
        // the moved passes run from y ≈ 4 to 9.3 m and turn at the far end only (the short protocol
        // walks there and back): a limit there, none at the near end
        assert_eq!(r["walkway_min_m"], "", "{r:?}");
        let hi = f(r, "walkway_max_m");
        // (the turn window reaches a stance or two into the pass: the limit lies in its far half)
        assert!((6.6..9.3).contains(&hi), "{hi}");
    }
}

/// `--calibration optical`: every header says optical, not the parameter file's default `dynamic`.
#[test]
fn stamps_state_the_calibration_computed() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = SimConfig {
        participants: 1,
        seed: 2,
        protocol: Protocol::Short,
        ten_minute: TenMinute::None,
        ..Default::default()
    };
    let c = simulate(tmp.path(), &cfg);
    let v = validate::validate_cohort(&c, &[CalibrationMode::Optical], &Params::default(), &|| {}).unwrap();
    let out = tmp.path().join("v");
    report::write_all(&v, &out, false).unwrap();
    for f in ["steps.csv", "summary.csv", "sync.csv", "drift.csv", "mount_static.csv", "mount_walking.csv"] {
        let text = std::fs::read_to_string(out.join(f)).unwrap();
        let head: Vec<&str> = text.lines().take_while(|l| l.starts_with('#')).collect();
        assert!(head.contains(&"# calibration = \"optical\""), "{f}: {head:?}");
        assert!(!head.iter().any(|l| l.contains("\"dynamic\"")), "{f} names dynamic");
        assert!(head.iter().any(|l| l.starts_with("# validated: calibration optical")), "{f}");
    }
    let stats = std::fs::read_to_string(out.join("stats.txt")).unwrap();
    assert!(
        stats.contains("validated: calibration optical (asked for); computed: optical in 3 of 3 trials"),
        "{stats}"
    );
    // the echoed hash is the hash of the parameters echoed
    let p = Params { calibration: CalibrationMode::Optical, ..Default::default() };
    assert!(stats.contains(&p.hash_hex()));
}
