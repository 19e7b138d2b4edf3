//! The simulator's files through the real readers: the DOT CSV and QTM TSV read back to what was
//! simulated, the manifest loads, `analysis::analyze_trial` on the written session recovers the truth,
//! and `sample_sessions/` is byte-identical to a fresh run of the command in its README.

use fpalab::analysis;
use fpalab::io::{self, Loaded};
use fpalab::params::{CalibrationMode, Method, Params};
use fpalab::simulate::{self, DotDialect, DvFrame, MocapFileFormat, Protocol, SimConfig, SimErrors, TenMinute};
use std::path::Path;

fn read_truth(path: &Path) -> Vec<(f64, f64, f64, bool, bool)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).from_reader(text.as_bytes());
    let h = rdr.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let (ts, f, fs, tu, w) =
        (col("t_start_s"), col("fpa_deg"), col("fpa_sensor_deg"), col("turning"), col("in_walkway"));
    rdr.records()
        .map(|r| {
            let r = r.unwrap();
            (r[ts].parse().unwrap(), r[f].parse().unwrap(), r[fs].parse().unwrap(), &r[tu] == "true", &r[w] == "true")
        })
        .collect()
}

#[test]
fn written_files_read_back_and_analyse_to_the_truth() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = SimConfig {
        participants: 2,
        seed: 3,
        protocol: Protocol::Short,
        errors: SimErrors::none(),
        ten_minute: TenMinute::First,
        dv_frame: DvFrame::Start,
        dot_dialects: Default::default(),
        ..Default::default()
    };
    simulate::write_cohort(dir.path(), &cfg, false, &|| {}).unwrap();
    // Refuses to overwrite.
    let again = simulate::write_cohort(dir.path(), &cfg, false, &|| {}).unwrap_err().to_string();
    assert!(again.contains("exist already"), "{again}");
    // The DOT file reads back to the in-memory recording.
    let s = simulate::simulate_participant(&cfg, 0);
    let nw = s.trials.iter().find(|t| t.plan.name == "NW").unwrap();
    let rec = io::read_imu(&dir.path().join("P01/nw.csv")).unwrap();
    let mem = simulate::to_recording(&nw.imu);
    assert_eq!(rec.len(), mem.len());
    assert!((rec.sample_rate_hz - mem.sample_rate_hz).abs() < 1e-6, "{} vs {}", rec.sample_rate_hz, mem.sample_rate_hz);
    for i in [0, rec.len() / 2, rec.len() - 1] {
        assert!((rec.time_s[i] - mem.time_s[i]).abs() < 1e-9);
        let (a, b) = (rec.dv_mps.as_ref().unwrap()[i], mem.dv_mps.as_ref().unwrap()[i]);
        assert!((a - b).norm() < 1e-6);
        assert!(rec.quat_ls.as_ref().unwrap()[i].angle_to(&mem.quat_ls.as_ref().unwrap()[i]) < 1e-5);
    }
    let mo = io::read_mocap(&dir.path().join("P01/nw.tsv")).unwrap();
    assert!((mo.rate_hz - 100.0).abs() < 1e-9);
    assert!(mo.marker("HEE").is_some() && mo.marker("CL4").is_some());
    // The cohort loads and the analysis recovers the truth (optical and dynamic calibration).
    let Loaded::Cohort(cohort) = io::load_path(dir.path()).unwrap() else { panic!("not a cohort") };
    assert_eq!(cohort.sessions.len(), 2);
    for session in &cohort.sessions {
        let data = analysis::load_calibration_data(session).unwrap();
        for mode in [CalibrationMode::Optical, CalibrationMode::Dynamic] {
            let params = Params { calibration: mode, method: Method::Both, ..Default::default() };
            // The lever-arm correction with the sensor position from the manifest: heel-to-heel truth.
            let mut lever = params.clone();
            lever.trajectory.lever_arm_correction = true;
            for trial in &session.trials {
                let truth = read_truth(&session.root().join("truth").join(format!("{}.csv", trial.name)));
                let b = analysis::analyze_trial(session, trial, &data, &lever).unwrap();
                for (t0, fpa, ..) in truth.iter().filter(|t| !t.3) {
                    let st = b.estimate.strides.iter().find(|x| (x.t_start_s - t0).abs() < 0.3).expect("stride found");
                    let f = st.fpa_traj_deg.unwrap();
                    assert!(
                        (f - fpa).abs() < 0.2,
                        "{} {} {:?} lever arm: {f} vs heel truth {fpa}",
                        session.participant,
                        trial.name,
                        mode
                    );
                }
                let a = analysis::analyze_trial(session, trial, &data, &params).unwrap();
                let truth = read_truth(&session.root().join("truth").join(format!("{}.csv", trial.name)));
                let mut n = 0;
                for (t0, fpa, fpa_s, turning, _) in truth.iter().filter(|t| !t.3) {
                    let _ = turning;
                    let st = a.estimate.strides.iter().find(|x| (x.t_start_s - t0).abs() < 0.3).expect("stride found");
                    let f = st.fpa_traj_deg.unwrap();
                    assert!(
                        (f - fpa_s).abs() < 0.05,
                        "{} {} {:?}: {f} vs sensor-path truth {fpa_s}",
                        session.participant,
                        trial.name,
                        mode
                    );
                    assert!((f - fpa).abs() < 1.0, "{f} vs {fpa}");
                    n += 1;
                }
                assert!(n >= 3, "{}: {n} straight strides", trial.name);
            }
        }
    }
}

/// Without `[calibration] sensor_position_in_foot_m` in the manifest, the lever-arm correction takes the
/// sensor position from the static mocap trial (cluster against HEE/FMV) and still recovers the heel truth.
#[test]
fn lever_arm_from_the_static_mocap_when_the_manifest_has_none() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = SimConfig {
        participants: 2,
        seed: 8,
        protocol: Protocol::Short,
        errors: SimErrors::none(),
        ten_minute: TenMinute::None,
        dv_frame: DvFrame::Start,
        dot_dialects: Default::default(),
        ..Default::default()
    };
    simulate::write_cohort(dir.path(), &cfg, false, &|| {}).unwrap();
    for p in ["P01", "P02"] {
        let path = dir.path().join(p).join("session.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let kept: Vec<&str> = text.lines().filter(|l| !l.starts_with("sensor_position_in_foot_m")).collect();
        assert!(kept.len() < text.lines().count(), "the simulator wrote no sensor position");
        std::fs::write(&path, kept.join("\n") + "\n").unwrap();
        let Loaded::Session(session) = io::load_path(&path).unwrap() else { panic!("not a session") };
        assert!(session.calibration.sensor_position_in_foot_m.is_none());
        let data = analysis::load_calibration_data(&session).unwrap();
        assert!(data.optical_sensor_position_in_foot_m.is_some());
        let mut params = Params { calibration: CalibrationMode::Optical, method: Method::Both, ..Default::default() };
        params.trajectory.lever_arm_correction = true;
        let mut n = 0;
        for trial in &session.trials {
            let a = analysis::analyze_trial(&session, trial, &data, &params).unwrap();
            let truth = read_truth(&session.root().join("truth").join(format!("{}.csv", trial.name)));
            for (t0, fpa, ..) in truth.iter().filter(|t| !t.3) {
                let st = a.estimate.strides.iter().find(|x| (x.t_start_s - t0).abs() < 0.3).expect("stride found");
                let f = st.fpa_traj_deg.unwrap();
                assert!((f - fpa).abs() < 0.2, "{p} {}: {f} vs heel truth {fpa}", trial.name);
                n += 1;
            }
        }
        assert!(n >= 10, "{p}: {n} strides");
    }
}

/// The exact command in `sample_sessions/README.md`.
fn sample_config() -> SimConfig {
    SimConfig {
        participants: 3,
        seed: 1,
        protocol: Protocol::Thesis,
        errors: SimErrors::realistic(),
        ten_minute: TenMinute::First,
        dv_frame: DvFrame::Start,
        dot_dialects: vec![DotDialect::App2021, DotDialect::Sdk, DotDialect::App2023],
        mocap_formats: vec![MocapFileFormat::QtmTsv, MocapFileFormat::C3dInteger, MocapFileFormat::C3dInteger],
        ..Default::default()
    }
}

#[test]
fn sample_sessions_regenerate_byte_identical_and_load() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("sample_sessions");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert!(readme.contains(
        "fpalab simulate sample_sessions --participants 3 --seed 1 --protocol thesis --errors realistic --ten-minute first \\\n  --dialect app2021,sdk,app2023 --mocap-format qtm,c3d-int,c3d-int"
    ));
    let dir = tempfile::tempdir().unwrap();
    let cfg = sample_config();
    simulate::write_cohort(dir.path(), &cfg, false, &|| {}).unwrap();
    let files = simulate::planned_files(&cfg);
    let mut total = 0u64;
    for rel in &files {
        let fresh = std::fs::read(dir.path().join(rel)).unwrap();
        let committed = std::fs::read(root.join(rel)).unwrap_or_else(|e| panic!("{}: {e}", rel.display()));
        assert!(fresh == committed, "{} differs from a fresh simulation", rel.display());
        total += committed.len() as u64;
    }
    // Nothing else in the folder (a file left from an earlier layout, say a `.tsv` next to its `.c3d`), and
    // the whole folder, README included, within the 30 MB the repository allows it.
    fn walk(d: &Path, out: &mut Vec<(std::path::PathBuf, u64)>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else {
                out.push((p.clone(), std::fs::metadata(&p).unwrap().len()));
            }
        }
    }
    let mut present = Vec::new();
    walk(&root, &mut present);
    let planned: std::collections::BTreeSet<_> = files.iter().map(|f| root.join(f)).collect();
    for (p, _) in &present {
        assert!(
            planned.contains(p) || p == &root.join("README.md"),
            "{} is not made by the README's command",
            p.display()
        );
    }
    let folder: u64 = present.iter().map(|(_, n)| n).sum();
    assert!(folder >= total && folder < 30_000_000, "sample_sessions is {folder} bytes ({total} in its data files)");
    let Loaded::Cohort(c) = io::load_path(&root).unwrap() else { panic!("sample_sessions is not a cohort") };
    assert_eq!(c.sessions.len(), 3);
    assert!(c.sessions.iter().any(|s| s.side == fpalab::model::Side::Left));
    assert!(c.sessions.iter().any(|s| s.trials.iter().any(|t| t.condition == fpalab::model::Condition::Mixed)));
}

/// Regenerates `sample_sessions/` in place (run after changing the simulator):
/// `cargo test --no-default-features --test simulate_files -- --ignored write_sample_sessions`.
#[test]
#[ignore = "writes sample_sessions/ in the source tree"]
fn write_sample_sessions() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("sample_sessions");
    simulate::write_cohort(&root, &sample_config(), true, &|| {}).unwrap();
}
