//! Recordings from other labs (issue 11): the walking calibration (item 1) on the simulator against the
//! dynamic calibration and on another sensor mount, and the plausibility warnings (item 2), one test per
//! warning, each also checked silent on a correct result.

use fpalab::analysis;
use fpalab::calibration::{self, SensorToFoot};
use fpalab::estimate::{self, plausibility, StrideFlag};
use fpalab::params::{CalibrationMode, Params};
use fpalab::signal::InertialSignals;
use fpalab::simulate::{self, Protocol, SessionSim, SimConfig, SimErrors, TenMinute};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::path::Path;

mod simcommon;
use simcommon::{dynamic, optical, signals};

fn cohort(errors: SimErrors, n: usize, seed: u64) -> Vec<SessionSim> {
    let cfg = SimConfig {
        participants: n,
        seed,
        protocol: Protocol::Short,
        errors,
        ten_minute: TenMinute::None,
        ..Default::default()
    };
    (0..n).map(|i| simulate::simulate_participant(&cfg, i)).collect()
}

/// The same recording seen by a sensor mounted as `r_fs_new` (sensor frame S' in the foot frame F)
/// instead of the simulated mount `r_fs` (both `R_FS`): every vector rotated into S', the orientation
/// composed with the change of frame.
fn remount(sig: &InertialSignals, r_fs: &Rotation3<f64>, r_fs_new: &Rotation3<f64>) -> InertialSignals {
    let r_new_old = r_fs_new.inverse() * r_fs; // S → S'
    let q = UnitQuaternion::from_rotation_matrix(&r_new_old.inverse()); // S' → S
    let mut out = sig.clone();
    out.acc_s_mps2 = sig.acc_s_mps2.iter().map(|a| r_new_old * a).collect();
    out.gyr_s_radps = sig.gyr_s_radps.iter().map(|w| r_new_old * w).collect();
    out.quat_ls = sig.quat_ls.iter().map(|ql| ql * q).collect();
    out
}

/// The DOT PC-SDK case of the issue: the sensor's +X up, +Z lateral (to the left), +Y = Z × X forward.
fn x_up_mount() -> Rotation3<f64> {
    // Columns: the sensor axes in F.
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[Vector3::z(), Vector3::x(), Vector3::y()]))
}

/// Per straight stride of `trial`: estimated trajectory FPA − truth, degrees.
fn traj_errors(s: &SessionSim, trial: &str, sig: &InertialSignals, cal: &SensorToFoot, p: &Params) -> Vec<f64> {
    let t = s.trials.iter().find(|t| t.plan.name == trial).unwrap();
    let e = estimate::run(sig, cal, s.participant.side, p).unwrap();
    t.plan
        .strides
        .iter()
        .filter(|st| !st.turning)
        .filter_map(|st| {
            e.strides
                .iter()
                .find(|x| (x.t_start_s - st.t_start_s).abs() < 0.3 && (x.t_end_s - st.t_end_s).abs() < 0.3)
                .and_then(|x| x.fpa_traj_deg)
                .map(|f| f - st.fpa_deg)
        })
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Item 1 on the simulator (realistic errors): the walking calibration of each walking trial against the
/// dynamic calibration of the session's flexion trial. In the simulator the swing rotates the foot about
/// its own medio-lateral axis, so the PCA finds the foot's axis and the two calibrations agree; real
/// walking does not (the gaitmap test in `realdata_gaitmap.rs` shows the yaw/FPA confound). Bounds: the
/// values first measured + about 0.5° (printed).
#[test]
fn walking_calibration_matches_dynamic_on_the_simulator() {
    let p = Params::default();
    let (mut yaw_diff, mut walk_err, mut dyn_err) = (Vec::new(), Vec::new(), Vec::new());
    for s in cohort(SimErrors::realistic(), 3, 11) {
        for trial in ["NW", "TI", "TO"] {
            let sig = signals(&s, trial);
            let (w, note) = analysis::walking_calibration(None, &sig, s.participant.side, &p).unwrap();
            assert_eq!(w.mode, CalibrationMode::Walking);
            assert!(note.contains("tilt from the still period"), "{note}");
            let d = dynamic(&s, &sig, &p);
            yaw_diff.push(calibration::angle_between(&w.r_fs, &d.r_fs).to_degrees());
            let ew = traj_errors(&s, trial, &sig, &w, &p);
            let ed = traj_errors(&s, trial, &sig, &d, &p);
            walk_err.push(mean(&ew));
            dyn_err.push(mean(&ed));
            let e = estimate::run(&sig, &w, s.participant.side, &p).unwrap();
            // No warning about the foot frame. (The simulator's lost packets can flag most strides of a short
            // trial `across-gap`, and the "flagged" warning then says so rightly: not about the calibration.)
            let warn = estimate::plausibility::check(&e, &p);
            assert!(warn.iter().all(|w| w.contains("leaves them out of the summary")), "{trial}: {warn:?}");
        }
    }
    let max_rot = yaw_diff.iter().fold(0.0f64, |m, x| m.max(*x));
    let mae_w = walk_err.iter().map(|x| x.abs()).sum::<f64>() / walk_err.len() as f64;
    let mae_d = dyn_err.iter().map(|x| x.abs()).sum::<f64>() / dyn_err.len() as f64;
    eprintln!(
        "walking vs dynamic: rotation between them max {max_rot:.2}° (mean {:.2}°); per-trial mean FPA error: walking MAE {mae_w:.2}°, dynamic {mae_d:.2}°",
        mean(&yaw_diff)
    );
    assert!(max_rot < WALK_VS_DYN_MAX_DEG, "{max_rot}");
    assert!(mae_w < mae_d + WALK_EXTRA_MAE_DEG, "{mae_w} vs {mae_d}");
}
// First measured: max 4.26°, walking MAE 2.89° vs dynamic 1.32° (the swing's yaw and roll wander and the
// turns spread the gyroscope off the flexion axis); bounds + ~0.5°.
const WALK_VS_DYN_MAX_DEG: f64 = 4.8;
const WALK_EXTRA_MAE_DEG: f64 = 2.1;

/// Item 1 with another mount: the DOT with +X up and +Z lateral, simulated by turning the sensor
/// frame of a simulated recording (errors off). The fixture calibration (sensor +x taken as forward)
/// cannot work and the plausibility check says so, naming the cause and `--calibration walking`; the
/// walking calibration finds the mount (within 3°) and the FPA within 3° of the truth on average, with no
/// warning.
#[test]
fn another_mount_fixture_warns_and_walking_works() {
    let s = &cohort(SimErrors::none(), 1, 3)[0];
    let side = s.participant.side;
    let truth = Rotation3::from(s.participant.r_fs);
    let mount = x_up_mount();
    let sig = remount(&signals(s, "NW"), &truth, &mount);
    let p = Params::default();
    // Fixture: tilt from the still period, yaw 0.
    let fix = Params { calibration: CalibrationMode::Fixture, ..p.clone() };
    let a = analysis::analyze_signals(Path::new("x_up.csv"), Default::default(), sig.clone(), side, &fix).unwrap();
    let warned: Vec<&String> = a.warnings.iter().filter(|w| w.starts_with("plausibility:")).collect();
    assert!(
        warned.iter().any(|w| w.contains("sensor's +x") && w.contains("--calibration walking")),
        "no forward-axis warning: {:?}",
        a.warnings
    );
    // Walking: the mount and the FPA.
    let walk = Params { calibration: CalibrationMode::Walking, ..p.clone() };
    let a = analysis::analyze_signals(Path::new("x_up.csv"), Default::default(), sig.clone(), side, &walk).unwrap();
    assert!(a.warnings.iter().all(|w| !w.starts_with("plausibility:")), "{:?}", a.warnings);
    let err = calibration::angle_between(&a.estimate.sensor_to_foot.r_fs, &mount).to_degrees();
    let e = traj_errors(s, "NW", &sig, &a.estimate.sensor_to_foot, &p);
    eprintln!("+X-up mount: walking calibration {err:.2}° from the true mount, mean FPA error {:.2}°", mean(&e));
    // First measured 2.16° and the matching mean FPA error (printed): the swing's yaw and roll wander spread the
    // gyroscope off the flexion axis even in the simulator. Bounds + ~0.8°.
    assert!(err < 3.0, "walking calibration {err}° from the true mount");
    assert!(e.len() >= 5 && mean(&e).abs() < 3.0, "{e:?}");
    // The default (dynamic) on a single file falls back to walking and says so.
    let a = analysis::analyze_signals(Path::new("x_up.csv"), Default::default(), sig, side, &p).unwrap();
    assert_eq!(a.estimate.sensor_to_foot.mode, CalibrationMode::Walking);
    assert!(a.warnings.iter().any(|w| w.contains("dynamic needs calibration trials")), "{:?}", a.warnings);
}

/// The simulated walk with the optical calibration: the correct result every warning test starts from.
fn base() -> (SessionSim, InertialSignals, SensorToFoot) {
    let s = cohort(SimErrors::realistic(), 1, 7).remove(0);
    let sig = signals(&s, "NW");
    let oc = optical(&s);
    (s, sig, oc)
}

fn warnings(
    sig: &InertialSignals,
    cal: &SensorToFoot,
    s: &SessionSim,
    p: &Params,
) -> (estimate::Estimate, Vec<String>) {
    let e = estimate::run(sig, cal, s.participant.side, p).unwrap();
    let w = plausibility::check(&e, p);
    (e, w)
}

/// The correct result raises nothing, so each warning below is caused by what the test changes.
#[test]
fn correct_calibration_raises_no_warning() {
    let (s, sig, oc) = base();
    let p = Params::default();
    let (e, w) = warnings(&sig, &oc, &s, &p);
    assert!(w.is_empty(), "{w:?}");
    assert!(!e.strides.iter().any(|st| st.flags.contains(&StrideFlag::PdpTrajDisagree)));
}

/// A mount turned by 180° (sensor +x to the heel): every stride goes backwards, the trajectory FPA is
/// near ±180° while the PDP (atan of a ratio) is not, so the strides are flagged `pdp-traj-disagree`
/// (the left foot: PDP 17.5°, trajectory −155°) and both trial warnings name the cause.
#[test]
fn backwards_and_disagreement_warnings() {
    let (s, sig, oc) = base();
    let p = Params::default();
    let (e, w) = warnings(&sig, &oc.turned_half(), &s, &p);
    let flagged = e.strides.iter().filter(|st| st.flags.contains(&StrideFlag::PdpTrajDisagree)).count();
    assert!(flagged * 2 > e.strides.len(), "{flagged} of {}", e.strides.len());
    assert!(w.iter().any(|x| x.contains("move backwards") && x.contains("turned by 180°")), "{w:?}");
    assert!(w.iter().any(|x| x.contains("PDP and trajectory FPAs more than 20° apart")), "{w:?}");
    // The threshold is a parameter: at 179° nothing disagrees.
    let mut q = p.clone();
    q.plausibility.max_pdp_traj_diff_deg = 179.9;
    let (e, _) = warnings(&sig, &oc.turned_half(), &s, &q);
    assert!(!e.strides.iter().any(|st| st.flags.contains(&StrideFlag::PdpTrajDisagree)));
    let mut q = p.clone();
    q.plausibility.max_backward_share = 1.0;
    assert!(!warnings(&sig, &oc.turned_half(), &s, &q).1.iter().any(|x| x.contains("backwards")));
}

/// A calibration 60° off in yaw (a wrong flexion trial, say): the median |FPA| is implausible.
#[test]
fn median_fpa_warning() {
    let (s, sig, oc) = base();
    let p = Params::default();
    let mut bad = oc.clone();
    bad.r_fs = Rotation3::from_axis_angle(&Vector3::z_axis(), 60f64.to_radians()) * oc.r_fs;
    let (_, w) = warnings(&sig, &bad, &s, &p);
    assert!(w.iter().any(|x| x.contains("median |FPA|") && x.contains("--side")), "{w:?}");
    let mut q = p.clone();
    q.plausibility.max_median_abs_fpa_deg = 80.0;
    assert!(warnings(&sig, &bad, &s, &q).1.is_empty());
}

/// The fixture / none calibrations take the sensor's +x as forward: with the sensor turned 90° on the
/// foot the walking direction is far from it and the warning names the mount; the optical calibration
/// of the same mount raises nothing.
#[test]
fn forward_axis_warning() {
    let (s, sig, oc) = base();
    let p = Params::default();
    let truth = Rotation3::from(s.participant.r_fs);
    // The sensor turned by 90° about the foot's vertical (its +x to the side).
    let side_mount = Rotation3::from_axis_angle(&Vector3::z_axis(), 90f64.to_radians()) * truth;
    let sig2 = remount(&sig, &truth, &side_mount);
    let mut none = SensorToFoot::identity();
    none.mode = CalibrationMode::None;
    let (_, w) = warnings(&sig2, &none, &s, &p);
    assert!(w.iter().any(|x| x.contains("from the sensor's +x axis") && x.contains("none calibration")), "{w:?}");
    let mut good = oc.clone();
    good.r_fs = Rotation3::from_axis_angle(&Vector3::z_axis(), 90f64.to_radians()) * oc.r_fs;
    let (_, w) = warnings(&sig2, &good, &s, &p);
    assert!(w.is_empty(), "{w:?}");
    let mut q = p.clone();
    q.plausibility.max_forward_axis_deg = 120.0;
    q.plausibility.max_median_abs_fpa_deg = 120.0;
    assert!(warnings(&sig2, &none, &s, &q).1.is_empty());
}

/// The warnings reach the `#` header of `fpalab analyze --out` and standard error, and the calibration
/// column says what was computed.
#[test]
fn warnings_reach_the_csv_header_and_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("strides.csv");
    let exe = env!("CARGO_BIN_EXE_fpalab");
    let xio = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/xio/short_walk.csv");
    let o = std::process::Command::new(exe)
        .args(["analyze", xio.to_str().unwrap(), "--preset", "xio", "--side", "right", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    // The default calibration (dynamic) has no trials in a single file: the walking fallback, said three times.
    assert!(text.contains("# warning: short_walk: calibration: dynamic needs calibration trials"), "{text}");
    assert!(err.contains("warning: short_walk: calibration: dynamic needs calibration trials"), "{err}");
    let body: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert!(body.len() > 10 && body[1..].iter().all(|l| l.contains(",walking,")), "{:?}", &body[..2]);
    let o = std::process::Command::new(exe)
        .args(["analyze", xio.to_str().unwrap(), "--preset", "xio", "--side", "right"])
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("calibration walking") && table.contains("warning: calibration: dynamic needs"), "{table}");
}
