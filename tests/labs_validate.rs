//! Issue 11 on `validate` and `analyze`: a calibration whose trials a session lacks falls back to the walking
//! calibration in `validate` too (as in `analyze` and the workbench) and every output says so; `--strict`
//! refuses mocap files cut short, and without it they are read with a warning that reaches every output.
use fpalab::io::{self, Loaded};
use fpalab::model::Cohort;
use fpalab::params::{CalibrationMode, Params};
use fpalab::simulate::{self, Protocol, SimConfig, TenMinute};
use fpalab::validate::{self, report, Validation};
use std::path::Path;
use std::process::{Command, Output};

fn load(dir: &Path) -> Cohort {
    match io::load_path(dir).unwrap() {
        Loaded::Cohort(c) => c,
        _ => panic!("not a cohort"),
    }
}

/// One simulated participant (short protocol: static, flexion, NW/TI/TO trials with mocap) in `dir`.
fn simulate_one(dir: &Path, seed: u64) -> Cohort {
    let cfg = SimConfig {
        participants: 1,
        seed,
        protocol: Protocol::Short,
        ten_minute: TenMinute::None,
        ..Default::default()
    };
    simulate::write_cohort(dir, &cfg, false, &|| {}).unwrap();
    load(dir)
}

/// The manifest of the cohort's only session, edited by `f`.
fn edit_manifest(c: &Cohort, f: impl Fn(&str) -> String) {
    let p = &c.sessions[0].manifest_path;
    let text = std::fs::read_to_string(p).unwrap();
    let new = f(&text);
    assert_ne!(new, text, "the edit changed nothing");
    std::fs::write(p, new).unwrap();
}

fn header(text: &str) -> Vec<&str> {
    text.lines().take_while(|l| l.starts_with('#')).collect()
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fpalab")).args(args).output().unwrap()
}

fn rows_of(v: &Validation, cal: &str) -> Vec<(String, usize, Option<f64>)> {
    v.steps.iter().filter(|r| r.calibration == cal).map(|r| (r.trial.clone(), r.stride, r.fpa_traj_deg)).collect()
}

/// A session without its flexion trial, validated with `dynamic`: the walking calibration is computed in
/// its place (the same rows as asking for `walking`), the rows say `walking`, and the CLI summary, every
/// `#` header and stats.txt say that it fell back and why. Asking for both computes `walking` once; a
/// session that has the trials does not fall back.
#[test]
fn validate_falls_back_to_the_walking_calibration_and_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let full = simulate_one(tmp.path(), 4);
    let p = Params::default();
    let v_full = validate::validate_cohort(&full, &[CalibrationMode::Dynamic], &p, &|| {}).unwrap();
    assert!(!rows_of(&v_full, "dynamic").is_empty() && rows_of(&v_full, "walking").is_empty());
    assert!(v_full.sessions[0].trials.iter().all(|t| t.fallbacks.is_empty()));
    assert!(report::all_warnings(&v_full).iter().all(|w| !w.contains("using the walking calibration")));

    edit_manifest(&full, |t| t.lines().filter(|l| !l.starts_with("dynamic_imu")).map(|l| format!("{l}\n")).collect());
    let c = load(tmp.path());
    assert!(c.sessions[0].calibration.dynamic_imu.is_none());
    let v = validate::validate_cohort(&c, &[CalibrationMode::Dynamic], &p, &|| {}).unwrap();
    let walking = rows_of(&v, "walking");
    assert!(rows_of(&v, "dynamic").is_empty(), "rows labelled dynamic hold no dynamic estimate");
    assert!(walking.iter().filter(|r| r.2.is_some()).count() >= 20, "{} walking rows", walking.len());
    for t in &v.sessions[0].trials {
        assert_eq!(t.fallbacks, [CalibrationMode::Dynamic], "{}", t.trial);
        assert_eq!(t.calibrations, [CalibrationMode::Walking], "{}", t.trial);
    }
    assert_eq!(
        (v.asked.as_slice(), v.calibrations.as_slice()),
        (&[CalibrationMode::Dynamic][..], &[CalibrationMode::Walking][..])
    );
    assert_eq!(v.params.calibration, CalibrationMode::Walking, "the echoed parameters state what was computed");
    let note: Vec<String> =
        report::all_warnings(&v).into_iter().filter(|w| w.contains("using the walking calibration")).collect();
    assert_eq!(note.len(), 1, "one note per session: {note:?}");
    assert!(note[0].contains("dynamic needs a flexion trial (calibration.dynamic_imu)"), "{}", note[0]);
    // It is the walking calibration: the same strides and FPAs as asking for it.
    let v_walk = validate::validate_cohort(&c, &[CalibrationMode::Walking], &p, &|| {}).unwrap();
    assert_eq!(walking, rows_of(&v_walk, "walking"));
    assert!(v_walk.sessions[0].trials.iter().all(|t| t.fallbacks.is_empty()));
    // Both asked for: walking computed once, dynamic's fallback noted.
    let v_both =
        validate::validate_cohort(&c, &[CalibrationMode::Walking, CalibrationMode::Dynamic], &p, &|| {}).unwrap();
    assert_eq!(rows_of(&v_both, "walking"), walking);
    assert_eq!(v_both.steps.len(), walking.len());
    assert_eq!(v_both.calibrations, [CalibrationMode::Walking]);

    // The CLI: summary (stdout), warnings (stderr), every `#` header, stats.txt.
    let out = tmp.path().join("v");
    let o = run(&[
        "validate",
        tmp.path().to_str().unwrap(),
        "--calibration",
        "dynamic",
        "--out-dir",
        out.to_str().unwrap(),
    ]);
    let (stdout, stderr) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{stderr}");
    assert!(stdout.contains("computed: walking in 3 of 3 trials (walking in place of dynamic in 3 trials"), "{stdout}");
    assert!(stdout.lines().any(|l| l.trim_start().starts_with("walking ")), "no walking summary row: {stdout}");
    assert!(
        stderr.lines().any(|l| l.starts_with("warning: P01: calibration: dynamic needs a flexion trial")),
        "{stderr}"
    );
    for f in ["steps.csv", "summary.csv", "sync.csv", "drift.csv"] {
        let text = std::fs::read_to_string(out.join(f)).unwrap();
        let head = header(&text);
        assert!(head.contains(&"# calibration = \"walking\""), "{f}: {head:?}");
        assert!(
            head.iter().any(|l| l.starts_with("# validated: calibration dynamic (asked for); computed: walking")),
            "{f}"
        );
        assert!(head.iter().any(|l| l.starts_with("# warning:") && l.contains("using the walking calibration")), "{f}");
    }
    let steps = std::fs::read_to_string(out.join("steps.csv")).unwrap();
    let body: Vec<&str> = steps.lines().filter(|l| !l.starts_with('#')).collect();
    let col = body[0].split(',').position(|h| h == "calibration").unwrap();
    assert!(body[1..].iter().all(|l| l.split(',').nth(col) == Some("walking")));
    let stats = std::fs::read_to_string(out.join("stats.txt")).unwrap();
    assert!(stats.contains("walking in place of dynamic in 3 trials"), "{stats}");
    assert!(stats.contains("dynamic needs a flexion trial"), "{stats}");
    assert!(stats.contains("walking calibration, trajectory method"), "{stats}");
}

/// Drop the last `n` lines of a file (a Qualisys export cut short: fewer rows than NO_OF_FRAMES).
fn cut_short(path: &Path, n: usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(text.starts_with("NO_OF_FRAMES") && lines.len() > n + 20);
    std::fs::write(path, lines[..lines.len() - n].join("\n") + "\n").unwrap();
}

/// A trial's QTM file and the static mocap trial cut short: `validate` and `analyze` read them with a
/// warning naming the file in the summary, the `#` headers and stats.txt; with `--strict` both refuse,
/// naming the file, and write nothing.
#[test]
fn strict_refuses_mocap_files_cut_short_in_validate_and_analyze() {
    let tmp = tempfile::tempdir().unwrap();
    let c = simulate_one(tmp.path(), 6);
    let s = &c.sessions[0];
    let trial = s.trials.iter().find(|t| t.name == "NW").unwrap().mocap.clone().unwrap();
    let static_tsv = s.calibration.static_mocap.clone().unwrap();
    cut_short(&trial, 150);
    cut_short(&static_tsv, 100);
    let name = |p: &Path| p.file_name().unwrap().to_string_lossy().into_owned();
    let (trial_name, static_name) = (name(&trial), name(&static_tsv));
    let dir = tmp.path().to_str().unwrap();

    // validate: read with a warning.
    let out = tmp.path().join("v");
    let o = run(&["validate", dir, "--calibration", "optical", "--out-dir", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    for f in [&trial_name, &static_name] {
        assert!(
            stderr.lines().any(|l| l.starts_with("warning:") && l.contains(&format!("{f}: truncated"))),
            "{f}: {stderr}"
        );
    }
    for f in ["steps.csv", "summary.csv", "sync.csv", "stats.txt"] {
        let text = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(text.contains(&format!("{trial_name}: truncated")), "{f} does not say {trial_name} is cut short");
        assert!(text.contains(&format!("{static_name}: truncated")), "{f} does not say {static_name} is cut short");
    }
    // The trial itself is still validated from the rows present.
    let sync = std::fs::read_to_string(out.join("sync.csv")).unwrap();
    assert!(sync.lines().any(|l| l.contains(",NW,") && !l.contains("not verified")), "{sync}");

    // validate --strict: refused, naming the file.
    let out_s = tmp.path().join("vs");
    let o = run(&["validate", dir, "--calibration", "optical", "--strict", "--out-dir", out_s.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "--strict accepted a file cut short");
    assert!(stderr.contains("strict") && (stderr.contains(&static_name) || stderr.contains(&trial_name)), "{stderr}");
    assert!(!out_s.join("steps.csv").exists(), "--strict wrote results");

    // analyze (the static mocap trial gives the optical calibration): a warning, then --strict refuses.
    let csv = tmp.path().join("a.csv");
    let o = run(&["analyze", dir, "--calibration", "optical", "--out", csv.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains(&format!("{static_name}: truncated")), "{stderr}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(header(&text)
        .iter()
        .any(|l| l.starts_with("# warning:") && l.contains(&format!("{static_name}: truncated"))));
    let csv_s = tmp.path().join("as.csv");
    let o = run(&["analyze", dir, "--calibration", "optical", "--strict", "--out", csv_s.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && stderr.contains(&static_name) && stderr.contains("strict"), "{stderr}");
    assert!(!csv_s.exists());
}

/// Issue 11 item 2 in `validate`: a session whose fixture yaw is off by 180° (the sensor's +x taken as
/// pointing to the heel) gets the plausibility warning that names the likely cause, prefixed by the
/// calibration it concerns, in the validation's warnings, the CLI's stderr, every `#` header and stats.txt.
/// The same session with its true yaw, and the walking calibration (which takes the forward sign from the
/// strides) on the wrong one, raise no plausibility warning: the check is about the calibration, not the file.
#[test]
fn validate_warns_when_the_fixture_mount_points_backwards() {
    let tmp = tempfile::tempdir().unwrap();
    let c = simulate_one(tmp.path(), 6);
    let p = Params::default();
    let plausibility = |v: &Validation| -> Vec<String> {
        report::all_warnings(v).into_iter().filter(|w| w.contains("plausibility:")).collect()
    };
    let right = validate::validate_cohort(&c, &[CalibrationMode::Fixture], &p, &|| {}).unwrap();
    assert_eq!(plausibility(&right), Vec::<String>::new(), "the simulated mount is the fixture's");

    edit_manifest(&c, |t| {
        t.lines()
            .map(|l| {
                if l.trim_start().starts_with("fixture_yaw_offset_deg") {
                    "fixture_yaw_offset_deg = 180.0\n".to_string()
                } else {
                    format!("{l}\n")
                }
            })
            .collect()
    });
    let c = load(tmp.path());
    let v = validate::validate_cohort(&c, &[CalibrationMode::Fixture, CalibrationMode::Walking], &p, &|| {}).unwrap();
    let w = plausibility(&v);
    // The three walking trials of the short protocol each get it, for the fixture only.
    let backwards: Vec<&String> =
        w.iter().filter(|w| w.contains("fixture: plausibility") && w.contains("move backwards")).collect();
    assert_eq!(backwards.len(), 3, "{w:#?}");
    assert!(backwards.iter().all(|w| w.contains("Likely cause") && w.contains("--calibration walking")), "{w:#?}");
    assert!(w.iter().all(|w| !w.contains("walking: plausibility")), "{w:#?}");
    // The disagreeing strides are warned about once, by the disagreement check, not again as "flagged".
    assert!(w.iter().all(|w| !w.contains("leaves them out of the summary")), "{w:#?}");

    let out = tmp.path().join("v");
    let o = run(&[
        "validate",
        tmp.path().to_str().unwrap(),
        "--calibration",
        "fixture",
        "--out-dir",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.lines().any(|l| l.starts_with("warning:") && l.contains("move backwards")), "{stderr}");
    for f in ["steps.csv", "summary.csv", "sync.csv", "drift.csv"] {
        let text = std::fs::read_to_string(out.join(f)).unwrap();
        let head = header(&text);
        assert!(head.iter().any(|l| l.starts_with("# warning:") && l.contains("move backwards")), "{f}: {head:?}");
    }
    let stats = std::fs::read_to_string(out.join("stats.txt")).unwrap();
    assert!(stats.contains("move backwards in the foot frame"), "{stats}");
}

/// Every walking trial's QTM file of `dir` rewritten as if recorded on a treadmill: each marker position plus
/// `belt_mps` × t (the belt carries the standing foot; over the belt the walk is the simulated one). The static
/// trial stays as it is (standing beside the belt).
fn put_on_treadmill(dir: &Path, belt_mps: [f64; 2]) -> usize {
    let mut n = 0;
    for e in walk_files(dir) {
        if e.file_name().is_some_and(|f| f.to_string_lossy().starts_with("static")) {
            continue;
        }
        let text = std::fs::read_to_string(&e).unwrap();
        let mut out = String::with_capacity(text.len());
        for line in text.lines() {
            let cells: Vec<&str> = line.split('\t').collect();
            match cells.first().and_then(|c| c.parse::<u64>().ok()) {
                Some(_) => {
                    let t: f64 = cells[1].parse().unwrap();
                    let mut row: Vec<String> = cells[..2].iter().map(|c| c.to_string()).collect();
                    for (k, c) in cells[2..].iter().enumerate() {
                        row.push(match (c.parse::<f64>(), k % 3) {
                            (Ok(v), axis @ (0 | 1)) if v != 0.0 => format!("{:.3}", v + belt_mps[axis] * t * 1000.0),
                            _ => c.to_string(),
                        });
                    }
                    out.push_str(&row.join("\t"));
                }
                None => out.push_str(line),
            }
            out.push('\n');
        }
        std::fs::write(&e, out).unwrap();
        n += 1;
    }
    n
}

/// The QTM files under `dir`.
fn walk_files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk_files(&p));
        } else if p.extension().is_some_and(|x| x == "tsv") {
            v.push(p);
        }
    }
    v
}

/// A session recorded on a treadmill: the IMU cannot tell a uniformly moving belt from still ground, so its
/// strides are the overground ones; the mocap sees the standing foot move with the belt. `validate` finds
/// the belt, says so, measures the reference over the belt, and gets the overground reference back.
#[test]
fn validate_measures_a_treadmill_trial_over_the_belt() {
    let tmp = tempfile::tempdir().unwrap();
    let c = simulate_one(tmp.path(), 8);
    let p = Params::default();
    let cals = [CalibrationMode::Optical];
    let ground = validate::validate_cohort(&c, &cals, &p, &|| {}).unwrap();
    assert!(report::all_warnings(&ground).iter().all(|w| !w.contains("treadmill")), "over ground");
    assert_eq!(put_on_treadmill(tmp.path(), [0.05, -1.1]), 3, "the NW, TI and TO trials");
    let belt = validate::validate_cohort(&load(tmp.path()), &cals, &p, &|| {}).unwrap();
    let w: Vec<String> = report::all_warnings(&belt).into_iter().filter(|w| w.contains("treadmill:")).collect();
    assert_eq!(w.len(), 3, "{w:#?}");
    assert!(w.iter().all(|w| w.contains("1.10 m/s") && w.contains("−y") && w.contains("walkway")), "{w:#?}");
    let key = |r: &fpalab::export::stride_table::StrideRow| (r.trial.clone(), r.stride);
    let (mut same, mut straight_g, mut straight_b) = (0, 0, 0);
    for g in &ground.steps {
        let b = belt.steps.iter().find(|b| key(b) == key(g)).expect("the same IMU strides");
        straight_g += g.excluded.is_empty() as usize;
        straight_b += b.excluded.is_empty() as usize;
        if let (true, true, Some(x), Some(y)) =
            (g.excluded.is_empty(), b.excluded.is_empty(), g.fpa_optical_deg, b.fpa_optical_deg)
        {
            // The marker filter is linear: filtering p + v·t gives the filtered p + v·t, so over the belt the
            // reference is the overground one up to the filter's edges and the 1 µm rounding of the file.
            assert!((x - y).abs() < 0.05, "{} stride {}: {x} vs {y}", g.trial, g.stride);
            same += 1;
        }
    }
    assert_eq!(ground.steps.len(), belt.steps.len());
    // No walkway on a treadmill: every stride straight over ground is straight on the belt.
    assert!(same >= 6 && same == straight_g && straight_b >= straight_g, "{same} {straight_g} {straight_b}");
    // … and the summary says so rather than listing "fixed limits y ∈ [−∞, +∞]".
    let stamp = report::stamp_lines(&belt).join("\n");
    assert!(stamp.contains("none on a treadmill in 3") && !stamp.contains("[−∞, +∞]"), "{stamp}");
}
