//! The gaitmap example as sessions (`tests/data/gaitmap/{left,right}/session.toml`): raw IMU CSV through
//! the manifest's `[imu]` preset, the marker CSV through `[mocap]` (generic marker importer), heel → toe
//! reference foot vector (no FM1). `fpalab validate` runs on them; the bounds are the figures first
//! achieved plus 0.3° (docs/realdata.md, "gaitmap as a session").

mod realdata_common;
use fpalab::io::{self, generic};
use fpalab::model::{Session, Side};
use fpalab::params::{CalibrationMode, OrientationSource, Params};
use fpalab::validate::{self, StrideRow};
use realdata_common::*;
use std::path::Path;

fn session(side: &str) -> Session {
    match io::load_path(&data(&format!("gaitmap/{side}"))).unwrap() {
        io::Loaded::Session(s) => s,
        other => panic!("expected a session, got {other:?}"),
    }
}

/// Straight strides of one calibration with both FPAs.
fn straight<'a>(steps: &'a [StrideRow], cal: &str) -> Vec<&'a StrideRow> {
    steps
        .iter()
        .filter(|r| r.calibration == cal && r.excluded.is_empty())
        .filter(|r| r.fpa_optical_deg.is_some() && r.fpa_traj_deg.is_some() && r.fpa_pdp_deg.is_some())
        .collect()
}

/// The error figures of `validate`'s rows (algorithm − optical), as `realdata_common::figures`.
fn figs(rows: &[&StrideRow], pdp: bool) -> Figures {
    let pairs: Vec<Pair> = rows
        .iter()
        .map(|r| Pair {
            t_start_s: r.t_start_s,
            imu_deg: if pdp { r.fpa_pdp_deg.unwrap() } else { r.fpa_traj_deg.unwrap() },
            marker_deg: r.fpa_optical_deg.unwrap(),
            turn: false,
        })
        .collect();
    figures(&pairs)
}

fn run(side: &str, src: OrientationSource, resample_hz: f64) -> (Figures, Figures, validate::SessionValidation) {
    let s = session(side);
    let mut p = Params::default();
    p.orientation.source = src;
    p.orientation.resample_hz = resample_hz;
    let v = validate::validate_session(&s, &[CalibrationMode::Fixture], &p).unwrap();
    let rows = straight(&v.steps, "fixture");
    let (t, d) = (figs(&rows, false), figs(&rows, true));
    eprintln!(
        "session {side} {src:?} {resample_hz} Hz: {} rows, {} straight | trajectory offset {:.2} SD {:.2} MAE {:.2} first-3 MAE {:.2} bias {:.2} | PDP offset {:.2} SD {:.2} MAE {:.2} first-3 MAE {:.2} bias {:.2} | optical mean {:.2}",
        v.steps.len(), t.n, t.offset_deg, t.sd_deg, t.mae_deg, t.mae_cal3_deg, t.bias_cal3_deg,
        d.offset_deg, d.sd_deg, d.mae_deg, d.mae_cal3_deg, d.bias_cal3_deg, t.marker_mean_deg
    );
    (t, d, v)
}

/// Bounds (SD, MAE, first-3 MAE) for the trajectory and PDP methods, degrees.
/// `bias3`: bounds of |first-3 bias| (trajectory, PDP), degrees.
fn check(r: &(Figures, Figures, validate::SessionValidation), traj: [f64; 3], pdp: [f64; 3], bias3: [f64; 2]) {
    for (name, f, b) in [("trajectory", &r.0, traj), ("pdp", &r.1, pdp)] {
        let g = [f.sd_deg, f.mae_deg, f.mae_cal3_deg];
        for (k, what) in ["SD", "MAE", "first-3 MAE"].iter().enumerate() {
            assert!(g[k] <= b[k], "{name} {what} {:.2}° exceeds its bound {:.2}°", g[k], b[k]);
        }
    }
    for (name, f, b) in [("trajectory", &r.0, bias3[0]), ("pdp", &r.1, bias3[1])] {
        assert!(f.bias_cal3_deg.abs() <= b, "{name} |first-3 bias| {:.2}° exceeds its bound {b:.2}°", f.bias_cal3_deg);
    }
    assert!(r.0.n >= 20, "only {} straight strides", r.0.n);
    let turning = r.2.steps.iter().filter(|s| s.excluded.contains("turning")).count();
    assert!(turning >= 2, "the 180° turn was not excluded ({turning} turning strides)");
}

const SD: OrientationSource = OrientationSource::Strapdown;
const VQF: OrientationSource = OrientationSource::Vqf;

#[test]
fn manifest_reads_raw_imu_and_marker_csv() {
    for (side, foot, pfx) in [("left", Side::Left, "L_"), ("right", Side::Right, "R_")] {
        let s = session(side);
        assert_eq!(s.side, foot);
        let f = s.imu_format.as_ref().expect("[imu] table");
        assert_eq!(f.preset.and_then(|p| p.side()), Some(foot));
        let m = s.mocap_format.as_ref().expect("[mocap] table");
        assert_eq!(m.layout.rate_hz, 100.0);
        assert_eq!(m.layout.unit_m, 0.001);
        assert_eq!(s.markers.heel, format!("{pfx}FCC"));
        assert_eq!(s.markers.first_metatarsal, None);
        assert_eq!(s.calibration.static_imu_window_s, Some([0.0, 0.8]));
        let t = &s.trials[0];
        let rec = fpalab::analysis::read_session_imu(&s, &t.imu).unwrap();
        assert!((rec.sample_rate_hz - 204.8).abs() < 1e-9 && rec.quat_ls.is_none());
        // the session reads the foot it names: same samples as the preset read directly
        let direct = generic::read_with_preset(&t.imu, f.preset.unwrap()).unwrap();
        assert_eq!(rec.gyr_s_radps, direct.gyr_s_radps);
        let moc = fpalab::analysis::read_session_mocap(&s, t.mocap.as_ref().unwrap()).unwrap();
        let heel = moc.marker(&s.markers.heel).unwrap();
        // lab frame in metres (the file is in mm): the walkway is at x ≈ 13…33 m
        let xs: Vec<f64> = heel.positions_m.iter().flatten().map(|p| p.x).collect();
        let (lo, hi) = xs.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(lo > 12.0 && hi < 34.5 && hi - lo > 19.0, "{lo} .. {hi}");
    }
}

/// The optical FPA of `validate` (filtered markers, foot-flat mid-stances, heel → toe foot vector) agrees
/// with the independent marker FPA of `realdata_common` (unfiltered, heel–toe midpoint speed) stride by
/// stride on the straight strides.
#[test]
fn validate_optical_fpa_matches_the_marker_fpa() {
    for (side, foot) in [("left", Side::Left), ("right", Side::Right)] {
        let s = session(side);
        let v = validate::validate_session(&s, &[CalibrationMode::Fixture], &Params::default()).unwrap();
        let moc =
            generic::read_marker_csv(s.trials[0].mocap.as_ref().unwrap(), &generic::MarkerLayout::gaitmap()).unwrap();
        let ms = marker_strides(&moc, &s.markers.heel, s.markers.toe.as_deref().unwrap(), foot);
        let mut d = Vec::new();
        for r in straight(&v.steps, "fixture") {
            if let Some(m) = ms.iter().find(|m| !m.turn && (m.t_start_s - r.t_start_s).abs() < 0.25) {
                d.push(r.fpa_optical_deg.unwrap() - m.fpa_deg);
            }
        }
        let mean_abs = d.iter().map(|x| x.abs()).sum::<f64>() / d.len() as f64;
        let worst = d.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        eprintln!("{side}: {} strides, optical − marker: mean |d| {mean_abs:.2}°, worst {worst:.2}°", d.len());
        assert!(d.len() >= 18, "{side}: only {} strides compared", d.len());
        assert!(mean_abs < 1.0 && worst < 3.0, "{side}: mean |d| {mean_abs}, worst {worst}");
        // both feet toe out in the optical reference and in fpalab (fixture calibration, yaw 0)
        let rows = straight(&v.steps, "fixture");
        let opt = rows.iter().map(|r| r.fpa_optical_deg.unwrap()).sum::<f64>() / rows.len() as f64;
        let imu = rows.iter().map(|r| r.fpa_traj_deg.unwrap()).sum::<f64>() / rows.len() as f64;
        assert!(opt > 3.0 && imu > 3.0, "{side}: optical {opt}, fpalab {imu}");
    }
}

#[test]
fn left_strapdown_native_and_60hz() {
    check(&run("left", SD, 0.0), [1.66, 1.39, 2.25], [1.85, 1.55, 2.76], [2.24, 2.63]);
    check(&run("left", SD, 60.0), [1.71, 1.43, 2.34], [1.93, 1.65, 3.01], [2.34, 2.90]);
}

#[test]
fn right_strapdown_native_and_60hz() {
    check(&run("right", SD, 0.0), [1.40, 1.18, 1.51], [2.41, 2.03, 2.01], [1.29, 0.93]);
    check(&run("right", SD, 60.0), [1.42, 1.16, 1.51], [2.28, 1.95, 1.93], [1.25, 0.75]);
}

#[test]
fn left_vqf_native_and_60hz() {
    check(&run("left", VQF, 0.0), [1.91, 1.59, 2.67], [1.94, 1.67, 1.97], [2.53, 1.52]);
    check(&run("left", VQF, 60.0), [1.92, 1.59, 2.69], [1.99, 1.65, 1.96], [2.56, 1.43]);
}

#[test]
fn right_vqf_native_and_60hz() {
    check(&run("right", VQF, 0.0), [1.34, 1.11, 1.38], [2.22, 1.78, 2.15], [1.07, 1.77]);
    check(&run("right", VQF, 60.0), [1.34, 1.10, 1.33], [2.16, 1.79, 2.00], [0.94, 1.58]);
}

/// `fpalab validate <session>` writes steps.csv with per-stride optical FPA and the statistics.
#[cfg(feature = "cli")]
#[test]
fn validate_cli_writes_steps_and_stats() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("v");
    let exe = env!("CARGO_BIN_EXE_fpalab");
    let st = std::process::Command::new(exe)
        .args(["validate", data("gaitmap/left").to_str().unwrap(), "--calibration", "fixture", "--out-dir"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let steps = std::fs::read_to_string(dir.join("steps.csv")).unwrap();
    let mut lines = steps.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let opt = header.iter().position(|h| *h == "fpa_optical_deg").unwrap();
    let n_opt = lines.filter(|l| l.split(',').nth(opt).is_some_and(|v| v.parse::<f64>().is_ok())).count();
    assert!(n_opt >= 25, "{n_opt} strides with an optical FPA");
    let stats = std::fs::read_to_string(dir.join("stats.txt")).unwrap();
    assert!(stats.contains("fixture"), "{stats}");
    assert!(Path::new(&dir.join("summary.csv")).is_file());
}

/// Unknown keys in the new tables are errors naming them; `[imu]` takes a preset or a layout.
#[test]
fn manifest_imu_and_mocap_tables() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("session.toml");
    let parse = |body: &str| {
        io::manifest::parse_session(&m, format!("participant = \"P\"\nside = \"left\"\n{body}").as_bytes(), false)
    };
    let ok = parse(
        "[imu]\nlayout = { header_rows = 1, time = { rate = { rate_hz = 100.0 } }, acc = [\"ax\", \"ay\", \"az\"], acc_unit = \"g\", gyr = [\"gx\", \"gy\", \"gz\"], gyr_unit = \"radps\" }\n[mocap]\nformat = \"marker-csv\"\nrate_hz = 200.0\nunit = \"cm\"\nrename = { A = \"HEE\" }\n",
    )
    .unwrap();
    let f = ok.imu_format.unwrap();
    assert!(f.preset.is_none() && f.layout.acc_unit == generic::AccUnit::G);
    let mf = ok.mocap_format.unwrap();
    assert_eq!((mf.layout.rate_hz, mf.layout.unit_m), (200.0, 0.01));
    assert_eq!(mf.rename, vec![("A".to_string(), "HEE".to_string())]);
    for (body, want) in [
        ("[imu]\npreset = \"gaitmap-left\"\ncolumns = 3\n", "columns"),
        ("[imu]\n", "exactly one of"),
        ("[imu]\npreset = \"nilspod\"\n", "unknown IMU preset"),
        ("[mocap]\nformat = \"marker-csv\"\nrate_hz = 100.0\nunit = \"mm\"\nfps = 100\n", "fps"),
        ("[mocap]\nformat = \"qtm\"\nrate_hz = 100.0\nunit = \"mm\"\n", "marker-csv"),
        ("[mocap]\nformat = \"marker-csv\"\nrate_hz = 0.0\nunit = \"mm\"\n", "rate_hz"),
        ("[mocap]\nformat = \"marker-csv\"\nrate_hz = 100.0\nunit = \"inch\"\n", "mm | cm | m"),
        ("[mocap]\nformat = \"marker-csv\"\nunit = \"mm\"\n", "rate_hz"),
        ("[calibration]\nstatic_imu_window_s = [0.0, 1.0]\n", "needs calibration.static_imu"),
        ("[calibration]\nstatic_imu = \"s.csv\"\nstatic_imu_window_s = [1.0, 0.5]\n", "0 ≤ start < end"),
    ] {
        let e = parse(body).unwrap_err().to_string();
        assert!(e.contains(want), "{body:?}: {e}");
        assert!(e.contains("session.toml:"), "names the manifest: {e}");
    }
}

/// The workbench opens the sessions like any other: its loader (`workbench::load::run`, what the file
/// dialog, drag-and-drop, `fpalab gui PATH` and `fpalab tui PATH` call) reads the raw IMU through the manifest and estimates the
/// orientation; with the fixture calibration the estimator runs on it, and the statistics view's
/// `validate_session` gives optical FPAs.
#[test]
fn workbench_opens_the_sessions() {
    use fpalab::workbench::load::{self, Progress, Request};
    use fpalab::workbench::state::{self, apply, recompute, AppState, Command};
    for side in ["left", "right"] {
        let cmd = load::run(Request::Path(data(&format!("gaitmap/{side}"))), &Progress::default()).unwrap();
        let Command::Opened { dataset: Some(d), source: state::Source::Session(sess), .. } = &cmd else {
            panic!("{side}: expected an opened session with its first trial, got {cmd:?}")
        };
        assert_eq!(d.side, sess.side);
        assert!(d.calibration.is_some(), "{side}: calibration data not loaded: {:?}", d.warnings);
        assert!(d.warnings.iter().any(|w| w.contains("strapdown")), "{side}: {:?}", d.warnings);
        let sess = sess.clone();
        let mut s = AppState::default();
        assert_eq!(s.params.calibration, CalibrationMode::Dynamic, "the thesis default");
        apply(&mut s, cmd);
        // No flexion trial here: the workbench falls back to the walking calibration and says why.
        assert_eq!(s.params.calibration, CalibrationMode::Walking, "{side}: no fallback from dynamic");
        let notice = |m: &&state::Message| {
            let t = format!("{m:?}");
            t.contains("cannot do the dynamic") && t.contains("calibration.dynamic_imu")
        };
        assert!(s.messages.iter().any(|m| notice(&m)), "{side}: no notice: {:?}", s.messages);
        recompute(&mut s);
        assert!(s.results.error.is_none(), "{side}: {:?}", s.results.error);
        assert!(state::stride_count(&s) > 25, "{side}: {} strides", state::stride_count(&s));
        let v = validate::validate_session(&sess, &[CalibrationMode::Fixture], &s.params).unwrap();
        assert!(straight(&v.steps, "fixture").len() >= 20);
    }
}

/// `[mocap] rename` maps a lab's marker names onto the names `[markers]` uses, and a session reads its
/// marker CSV through it; renaming a marker the file lacks is an error naming it.
#[test]
fn manifest_mocap_rename_reads_through() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.csv"),
        ",FCC,FCC,FCC,TOE,TOE,TOE\n,x,y,z,x,y,z\n0,10,20,30,200,20,30\n1,11,20,30,201,20,30\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("imu.csv"), "t\n").unwrap();
    let body = |rename: &str| {
        format!(
            "participant = \"P\"\nside = \"right\"\n[mocap]\nformat = \"marker-csv\"\nrate_hz = 50.0\nunit = \"cm\"\nrename = {rename}\n[markers]\nheel = \"HEE\"\ntoe = \"TOE\"\n[[trial]]\nname = \"w\"\nimu = \"imu.csv\"\nmocap = \"m.csv\"\n"
        )
    };
    let m = dir.path().join("session.toml");
    std::fs::write(&m, body("{ FCC = \"HEE\" }")).unwrap();
    let s = io::load_session(&m).unwrap();
    let rec = fpalab::analysis::read_session_mocap(&s, s.trials[0].mocap.as_ref().unwrap()).unwrap();
    assert_eq!(rec.rate_hz, 50.0);
    let heel = rec.marker("HEE").expect("renamed heel");
    assert!((heel.positions_m[1].unwrap() - nalgebra::Vector3::new(0.11, 0.2, 0.3)).norm() < 1e-12);
    assert!((rec.time_s[1] - 0.02).abs() < 1e-12);
    std::fs::write(&m, body("{ CAL = \"HEE\" }")).unwrap();
    let s = io::load_session(&m).unwrap();
    let e = fpalab::analysis::read_session_mocap(&s, s.trials[0].mocap.as_ref().unwrap()).unwrap_err().to_string();
    assert!(e.contains("no marker `CAL`"), "{e}");
}
