//! `fpalab mocap`: optical FPA per stride from a mocap file alone; on a synthetic walk with a known FPA, and on
//! the real Vicon Plug-in Gait C3D beside Vicon's own foot progression angles (docs/formats.md).
#![cfg(feature = "cli")]

use fpalab::cli::analyze::FileArgs;
use fpalab::cli::mocap::{self, Args};
use fpalab::model::{MarkerTrajectory, MocapRecording, Side};
use fpalab::params::Params;
use nalgebra::{Rotation3, Vector3};
use std::path::{Path, PathBuf};

fn pig() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/c3d/BTKData_PiG_Motion-FlatFoot-Full.c3d")
}

/// A right foot walking 6 strides of 1.3 m along `heading_deg` from the lab y axis, toe out by `fpa_deg`:
/// 0.6 s flat on the floor, 0.5 s swing (smooth step), 100 Hz; then a 180° turn on the spot over 1.5 s.
fn walk(fpa_deg: f64, heading_deg: f64) -> MocapRecording {
    let rate = 100.0;
    let dir = Rotation3::from_axis_angle(&Vector3::z_axis(), heading_deg.to_radians()) * Vector3::y();
    // Right foot toe-out: the foot turns clockwise (towards −z rotation) from the walking direction.
    let foot = Rotation3::from_axis_angle(&Vector3::z_axis(), -fpa_deg.to_radians()) * dir * 0.2;
    let (mut heel, mut toe) = (Vec::new(), Vec::new());
    let push = |h: Vector3<f64>, f: Vector3<f64>, heel: &mut Vec<_>, toe: &mut Vec<_>| {
        heel.push(Some(h + Vector3::new(0.0, 0.0, 0.05)));
        toe.push(Some(h + f + Vector3::new(0.0, 0.0, 0.03)));
    };
    let start = Vector3::new(0.3, -1.0, 0.0);
    for k in 0..7 {
        let p = start + dir * (1.3 * k as f64);
        for _ in 0..60 {
            push(p, foot, &mut heel, &mut toe);
        }
        if k < 6 {
            for i in 0..50 {
                let s = (i as f64 + 1.0) / 50.0;
                let s = s * s * (3.0 - 2.0 * s);
                push(
                    p + dir * (1.3 * s) + Vector3::new(0.0, 0.0, 0.1 * (s * std::f64::consts::PI).sin()),
                    foot,
                    &mut heel,
                    &mut toe,
                );
            }
        }
    }
    // Turn on the spot at the end, then stand.
    let p = start + dir * (1.3 * 6.0);
    for i in 0..150 {
        let a = std::f64::consts::PI * (i as f64 + 1.0) / 150.0;
        push(p, Rotation3::from_axis_angle(&Vector3::z_axis(), a) * foot, &mut heel, &mut toe);
    }
    let n = heel.len();
    MocapRecording {
        rate_hz: rate,
        time_s: (0..n).map(|i| i as f64 / rate).collect(),
        markers: vec![
            MarkerTrajectory { name: "RHEE".into(), positions_m: heel },
            MarkerTrajectory { name: "RTOE".into(), positions_m: toe },
        ],
        ..Default::default()
    }
}

#[test]
fn a_synthetic_walk_gives_its_fpa_and_the_lab_axis_angle_shows_the_heading() {
    // Toe-out 8°, walking 5° off the lab y axis (towards −x for a positive rotation about z).
    let rec = walk(8.0, 5.0);
    let feet = mocap::analyze(&rec, None, None, None, None, &Params::default()).unwrap();
    assert_eq!(feet.len(), 1, "only right-foot markers");
    let f = &feet[0];
    assert_eq!(f.markers.side, Side::Right);
    assert_eq!(f.markers.described, "heel RHEE → toe RTOE");
    assert_eq!(f.belt_mps, None, "over ground a standing foot does not move");
    let straight: Vec<_> = f.strides.iter().filter(|s| s.excluded.is_empty()).collect();
    // 7 foot-flat phases → 6 strides; the last foot-flat phase ends in the turn.
    assert!(straight.len() >= 4, "{:?}", f.strides);
    for s in &straight {
        // The markers are exact and the foot is still at mid-stance: the Butterworth filter leaves a flat
        // phase unchanged, so the angle is exact to well below 0.01°.
        assert!((s.fpa_deg.unwrap() - 8.0).abs() < 0.01, "{s:?}");
        // Against the lab y axis the foot is turned by the heading too: 8° toe-out + 5° heading to the left
        // gives 8 − 5 = 3° for a right foot (its toe-out is clockwise).
        assert!((s.fpa_lab_axis_deg.unwrap() - 3.0).abs() < 0.01, "{s:?}");
        // The zero-phase filter's ringing from the swing reaches the mid-stance as well below a millimetre.
        assert!((s.length_m.unwrap() - 1.3).abs() < 1e-3, "{s:?}");
    }
    // The stride into the turn is flagged.
    assert!(
        f.strides.iter().any(|s| s.excluded.contains(&"turning") || s.excluded.contains(&"before-turn")),
        "{:?}",
        f.strides
    );
    // Walkway limits along y: strides whose heel lies beyond 4 m are outside.
    let lab = fpalab::model::LabSettings::fixed(-2.0, 4.0, 1);
    let feet = mocap::analyze(&rec, Some(Side::Right), None, None, Some(&lab), &Params::default()).unwrap();
    assert!(feet[0].strides.iter().any(|s| s.excluded.contains(&"outside-walkway")));
    assert!(feet[0].strides.iter().any(|s| !s.excluded.contains(&"outside-walkway")));
}

/// The overground `walk` seen in a treadmill lab: every position minus the distance the belt has carried the
/// walker, ∫ v(t) dt along the walking direction, with a belt speed fluctuating by ±`ripple` (a real belt's
/// speed varies by a few per cent with each foot strike).
fn on_treadmill(rec: &MocapRecording, heading_deg: f64, ripple: f64) -> (MocapRecording, f64) {
    let dir = Rotation3::from_axis_angle(&Vector3::z_axis(), heading_deg.to_radians()) * Vector3::y();
    // The walker's mean speed over the six strides: 1.3 m every 1.1 s.
    let speed = 1.3 / 1.1;
    let mut out = rec.clone();
    let dt = 1.0 / rec.rate_hz;
    let mut carried = Vec::with_capacity(rec.len());
    let mut d = 0.0;
    for &t in &rec.time_s {
        carried.push(d);
        d += speed * (1.0 + ripple * (2.0 * std::f64::consts::PI * t / 0.55).sin()) * dt;
    }
    for m in &mut out.markers {
        for (p, d) in m.positions_m.iter_mut().zip(&carried) {
            if let Some(p) = p {
                *p -= dir * *d;
            }
        }
    }
    (out, speed)
}

#[test]
fn a_treadmill_walk_is_measured_over_the_belt() {
    for (heading, ripple) in [(0.0, 0.0), (5.0, 0.0), (0.0, 0.04), (-30.0, 0.03)] {
        let (rec, speed) = on_treadmill(&walk(8.0, heading), heading, ripple);
        let feet = mocap::analyze(&rec, None, None, None, None, &Params::default()).unwrap();
        let f = &feet[0];
        // The belt carries the standing foot backwards at the walking speed.
        let belt = f.belt_mps.unwrap_or_else(|| panic!("heading {heading}, ripple {ripple}: no treadmill found"));
        let dir = Rotation3::from_axis_angle(&Vector3::z_axis(), heading.to_radians()) * Vector3::y();
        assert!((belt + dir * speed).norm() < 0.03 + ripple * speed, "{heading} {ripple}: belt {belt:?}");
        let straight: Vec<_> = f.strides.iter().filter(|s| s.excluded.is_empty()).collect();
        assert!(straight.len() >= 4, "{heading} {ripple}: {:?}", f.strides);
        for s in &straight {
            // The belt's ripple runs along the walking direction: it changes a stride's length over the belt,
            // not its direction, so the FPA is as exact as over ground.
            assert!((s.fpa_deg.unwrap() - 8.0).abs() < 0.05, "{heading} {ripple}: {s:?}");
            assert!((s.length_m.unwrap() - 1.3).abs() < 0.05 + ripple, "{heading} {ripple}: {s:?}");
        }
        let text = mocap::text_report(&rec, &feet, true);
        assert!(text.contains("treadmill:") && text.contains("--walkway is not applied"), "{text}");
    }
    // Detection off: the same file gives no strides (the heel never stands still).
    let (rec, _) = on_treadmill(&walk(8.0, 0.0), 0.0, 0.0);
    let mut p = Params::default();
    p.validation.treadmill_detection = false;
    let feet = mocap::analyze(&rec, None, None, None, None, &p).unwrap();
    assert_eq!(feet[0].belt_mps, None);
    assert!(feet[0].strides.iter().all(|s| !s.excluded.is_empty()), "{:?}", feet[0].strides);
}

/// A real treadmill trial (gaitalytics' test file, Vicon Plug-in Gait markers and outputs, 100 Hz, 12 s; MIT,
/// `tests/data/c3d/LICENSE-gaitalytics`): fpalab's FPA over the belt beside Vicon's own foot progression angle.
#[test]
fn real_treadmill_c3d_beside_vicons_foot_progression() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/c3d/gaitalytics_treadmill_events.c3d");
    let rec = mocap::read(&path, false, None, "mm").unwrap();
    let feet = mocap::analyze(&rec, None, None, None, None, &Params::default()).unwrap();
    assert_eq!(feet.len(), 2);
    for f in &feet {
        let side = f.markers.side.as_str();
        let belt = f.belt_mps.unwrap_or_else(|| panic!("{side}: the treadmill is not found"));
        // Seen: 1.09 / 1.08 m/s along +y (the walker faces −y).
        assert!(belt.y > 1.0 && belt.y < 1.2 && belt.x.abs() < 0.05, "{side}: {belt:?}");
        let (_, pig) = f.pig.as_ref().expect("the file holds PiG foot progression angles");
        let pairs: Vec<(f64, f64)> = f
            .strides
            .iter()
            .zip(pig)
            .filter(|(s, _)| s.excluded.is_empty())
            .filter_map(|(s, p)| Some((s.fpa_deg?, (*p)?)))
            .collect();
        // 12 s at 1.1 s a stride: 9 left and 10 right strides seen, all straight.
        assert!(pairs.len() >= 8, "{side}: {:?}", f.strides);
        for s in &f.strides {
            assert!(s.length_m.is_some_and(|l| (1.1..1.4).contains(&l)), "{side}: {s:?}");
        }
        let d: Vec<f64> = pairs.iter().map(|(a, b)| a - b).collect();
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let sd = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (d.len() - 1) as f64).sqrt();
        println!("{side}: {} strides, fpalab − PiG mean {mean:.2}° SD {sd:.2}°, belt {belt:?}", d.len());
        // Seen: −0.75 ± 0.95° (left), −0.41 ± 1.47° (right); both toe out by 10–21°. Measured in the lab frame
        // (no belt frame) the strides are never found, and a wrong belt direction would turn every FPA by the
        // error's angle.
        assert!(mean.abs() < 1.5 && sd < 2.5, "{side}: {d:?}");
        assert!(pairs.iter().all(|(a, b)| *a > 5.0 && *b > 5.0), "{side}: {pairs:?}");
    }
}

#[test]
fn a_left_foot_toeing_out_is_positive_too() {
    // Mirror the right-foot walk in x: a left foot toeing out by 8°, walking 5° to the right of +y.
    let mut rec = walk(8.0, 5.0);
    for m in &mut rec.markers {
        m.name = m.name.replacen('R', "L", 1);
        for p in m.positions_m.iter_mut().flatten() {
            p.x = -p.x;
        }
    }
    let feet = mocap::analyze(&rec, Some(Side::Left), None, None, None, &Params::default()).unwrap();
    let s = feet[0].strides.iter().find(|s| s.excluded.is_empty()).unwrap();
    assert!((s.fpa_deg.unwrap() - 8.0).abs() < 0.01 && (s.fpa_lab_axis_deg.unwrap() - 3.0).abs() < 0.01, "{s:?}");
    let e = mocap::analyze(&rec, Some(Side::Right), None, None, None, &Params::default()).unwrap_err().to_string();
    assert!(e.contains("no right heel marker") && e.contains("--heel"), "{e}");
    let e = mocap::analyze(&rec, Some(Side::Left), Some("LHEE"), Some("NOPE"), None, &Params::default()).unwrap_err();
    assert!(e.to_string().contains("no toe marker `NOPE`") && e.to_string().contains("LTOE"), "{e}");
}

#[test]
fn plug_in_gait_c3d_beside_vicons_foot_progression() {
    let rec = mocap::read(&pig(), false, None, "mm").unwrap();
    assert!(
        rec.metadata.get("POINT:ANGLES").is_some_and(|a| a.contains("LFootProgressAngles")),
        "{:?}",
        rec.metadata.get("POINT:ANGLES")
    );
    let feet = mocap::analyze(&rec, None, None, None, None, &Params::default()).unwrap();
    assert_eq!(feet.len(), 2);
    let mut diffs = Vec::new();
    for f in &feet {
        assert_eq!(f.belt_mps, None, "an overground walk is no treadmill");
        let s = if f.markers.side == Side::Left { "L" } else { "R" };
        assert_eq!(f.markers.described, format!("heel {s}HEE → toe {s}TOE"));
        let (name, pig) = f.pig.as_ref().expect("the file holds PiG foot progression angles");
        assert_eq!(name, &format!("{s}FootProgressAngles"));
        assert!(!f.strides.is_empty(), "{} foot", f.markers.side.as_str());
        for (st, p) in f.strides.iter().zip(pig) {
            let (a, b, lab) = (st.fpa_deg.unwrap(), p.unwrap(), st.fpa_lab_axis_deg.unwrap());
            println!(
                "{} stride {} {:.2}–{:.2} s: fpalab {a:.2}°, lab axis {lab:.2}°, PiG {b:.2}° (toe-out +), diff {:.2}°",
                f.markers.side.as_str(),
                st.index,
                st.t_start_s,
                st.t_end_s,
                a - b
            );
            // This participant toes out by 17–22° on both feet (a flat-foot trial): both measures say toe-out.
            assert!(a > 5.0 && b > 5.0, "{a} {b}");
            diffs.push((a - b, lab - b));
        }
    }
    assert_eq!(diffs.len(), 4, "two strides a foot in this 3.1 s walk");
    // What the numbers show (docs/formats.md): against the same lab axis, fpalab's heel→toe vector and PiG's
    // ankle-centre→toe foot (with the static trial's offsets) agree within 1.5° (0.1–1.5° seen); against each
    // stride's own direction fpalab differs from PiG by up to 3.7°, because this walk's strides deviate from the
    // lab axis by 0.1–3.1°. Bounds with margin over what is seen; a sign error (≈ 35–45°) or a wrong component
    // fails them.
    for (d, dl) in &diffs {
        assert!(dl.abs() < 2.5 && d.abs() < 5.0, "{diffs:?}");
    }
}

#[test]
fn cli_writes_a_tidy_csv_and_never_overwrites_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pig.csv");
    let args = |force: bool| Args {
        path: pig(),
        side: None,
        heel: None,
        toe: None,
        walkway: None,
        walkway_axis: 1,
        files: FileArgs { params: None, out: Some(out.clone()), force, strict: false },
        rate_hz: None,
        unit: "mm".into(),
    };
    mocap::run(&args(false)).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("# fpalab mocap"), "{text}");
    assert!(text.contains("# left foot: heel LHEE → toe LTOE") && text.contains("# pig_deg: Vicon Plug-in Gait"));
    let body: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert!(body[0].starts_with("side,stride,t_start_s"), "{}", body[0]);
    let cols = body[0].split(',').count();
    assert!(body.len() > 2 && body.iter().all(|l| l.split(',').count() == cols), "{body:?}");
    let e = mocap::run(&args(false)).unwrap_err().to_string();
    assert!(e.contains("exists") || e.contains("--force"), "{e}");
    mocap::run(&args(true)).unwrap();
}

/// The bundled simulated session's walking trial (Qualisys TSV, unsided thesis markers HEE/FM1/FM5) against the
/// simulator's ground truth per stride (`truth/NW.csv`: heel-to-heel FPA at the first mid-stance).
/// The same for P02 (left foot) and P03, whose trials are C3D files with integer storage.
#[test]
fn qtm_trial_of_the_sample_session_against_the_simulated_truth() {
    for (p, file, side) in
        [("P01", "nw.tsv", Side::Right), ("P02", "nw.c3d", Side::Left), ("P03", "nw.c3d", Side::Right)]
    {
        sample_trial_against_truth(p, file, side);
    }
}

fn sample_trial_against_truth(participant: &str, file: &str, side: Side) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("sample_sessions").join(participant);
    let rec = mocap::read(&root.join(file), true, None, "mm").unwrap();
    let feet = mocap::analyze(&rec, Some(side), Some("HEE"), None, None, &Params::default()).unwrap();
    assert_eq!(feet[0].markers.described, "heel HEE → midpoint of FM1 and FM5");
    assert_eq!(feet[0].belt_mps, None, "an overground walkway with turns is no treadmill");
    let truth = std::fs::read_to_string(root.join("truth/NW.csv")).unwrap();
    let rows: Vec<Vec<&str>> =
        truth.lines().filter(|l| !l.starts_with('#')).skip(1).map(|l| l.split(',').collect()).collect();
    let mut errs = Vec::new();
    for st in feet[0].strides.iter().filter(|s| s.excluded.is_empty()) {
        // Columns: stride, t_start_s, t_end_s, fpa_deg, fpa_sensor_deg, turning, condition, in_walkway, …, t_start_mocap_s (12).
        let Some(r) = rows.iter().find(|r| (r[12].parse::<f64>().unwrap() - st.t_start_s).abs() < 0.3) else {
            continue;
        };
        if r[5] == "true" {
            continue;
        }
        errs.push(st.fpa_deg.unwrap() - r[3].parse::<f64>().unwrap());
    }
    let (mean, sd, n) = fpalab::export::stride_table::mean_sd(errs.iter().copied()).unwrap();
    println!("{participant} {file}: {n} straight strides: fpalab mocap − truth mean {mean:.2}°, SD {sd:.2}°");
    // The sample cohort has the simulator's realistic marker errors: marker placement (a few mm) turns the
    // heel → FM1/FM5-midpoint vector by a constant angle for the trial (seen: +1.9°; `validate` corrects part of
    // it with the static trial's FMM marker, which a mocap file alone does not have), noise 0.5 mm adds a little
    // scatter (seen SD 0.08°). Bounds: the bias of a few-mm placement over a ~19 cm foot vector (≤ 3°), the
    // scatter well below a degree.
    assert!(n >= 10, "{participant}: {n} strides matched");
    assert!(mean.abs() < 3.0 && sd < 0.5, "{participant}: mean {mean}, SD {sd}: {errs:?}");
}

/// `fpalab simulate --mocap-format` writes each participant's mocap in the listed format (cycled), the manifest
/// names those files and `validate` reads them; a format it does not know is refused with the choices.
#[test]
fn simulate_writes_the_mocap_format_asked_for() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("c");
    let bin = env!("CARGO_BIN_EXE_fpalab");
    let run = |args: &[&str]| std::process::Command::new(bin).args(args).output().unwrap();
    let o = run(&[
        "simulate",
        out.to_str().unwrap(),
        "--participants",
        "3",
        "--protocol",
        "short",
        "--ten-minute",
        "none",
        "--mocap-format",
        "c3d-float,qtm",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (p, ext) in [("P01", "c3d"), ("P02", "tsv"), ("P03", "c3d")] {
        let d = out.join(p);
        assert!(d.join(format!("nw.{ext}")).is_file() && d.join(format!("static.{ext}")).is_file(), "{p}");
        let other = if ext == "c3d" { "tsv" } else { "c3d" };
        assert!(!d.join(format!("nw.{other}")).exists(), "{p}");
        let toml = std::fs::read_to_string(d.join("session.toml")).unwrap();
        assert!(toml.contains(&format!("nw.{ext}")), "{p}: {toml}");
    }
    let head = std::fs::read(out.join("P01/nw.c3d")).unwrap();
    assert!(fpalab::io::c3d::looks_like_c3d(&head));
    let o = run(&["validate", out.to_str().unwrap(), "--out-dir", tmp.path().join("v").to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{text}");
    assert!(text.contains("9 trials synchronised"), "{text}");
    let o = run(&["simulate", tmp.path().join("d").to_str().unwrap(), "--mocap-format", "trc"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("qtm | c3d-int | c3d-float") && e.contains("`trc`"), "{e}");
}

/// A marker CSV (gaitmap's two header rows, 100 Hz, mm) with gaitmap's names (`L_FCC` heel, `L_TOE`): both feet
/// found, and the straight strides' FPA where the data's README says (6–14° left, 3–9° right).
#[test]
fn gaitmap_marker_csv_both_feet() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gaitmap/mocap_sample.csv");
    assert!(mocap::read(&p, false, None, "mm").unwrap_err().to_string().contains("--rate-hz"));
    let rec = mocap::read(&p, false, Some(100.0), "mm").unwrap();
    let feet = mocap::analyze(&rec, None, None, None, None, &Params::default()).unwrap();
    assert_eq!(feet.len(), 2);
    for (f, range) in feet.iter().zip([(6.0, 14.0), (3.0, 9.0)]) {
        let s = if f.markers.side == Side::Left { "L" } else { "R" };
        assert_eq!(f.markers.described, format!("heel {s}_FCC → toe {s}_TOE"));
        assert_eq!(f.belt_mps, None, "gaitmap's walk is overground");
        let mut v: Vec<f64> = f.strides.iter().filter(|s| s.excluded.is_empty()).filter_map(|s| s.fpa_deg).collect();
        v.sort_by(f64::total_cmp);
        assert!(v.len() >= 10, "{} straight strides", v.len());
        let median = v[v.len() / 2];
        println!("{} foot: {} straight strides, median {median:.2}°", f.markers.side.as_str(), v.len());
        assert!(median > range.0 && median < range.1, "{median}");
        // The 180° turn is excluded.
        assert!(f.strides.iter().any(|s| s.excluded.contains(&"turning")));
    }
}
