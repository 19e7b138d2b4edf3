//! Every real DOT / MT Manager file in tests/data runs through the estimator, or is refused with the clear
//! "cannot estimate: needs dv/dq or Acc/Gyr" error when it has neither (issue 3, "Correctness").

use fpalab::calibration::SensorToFoot;
use fpalab::params::Params;
use fpalab::{estimate, io, signal};
use std::path::Path;

#[test]
fn every_real_imu_file_estimates_or_says_why_not() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dot");
    let mut estimated = 0;
    let mut refused = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !(ext == "csv" || ext == "txt") {
            continue;
        }
        let rec = io::read_imu(&path).unwrap_or_else(|e| panic!("{e}"));
        let has_inertial =
            (rec.dq.is_some() && rec.dv_mps.is_some()) || (rec.acc_s_mps2.is_some() && rec.gyr_s_radps.is_some());
        // An orientation with FreeAcc or Acc but no inertial pair: rate (and force) derived (docs/formats.md).
        let derived = signal::inertial::derived_inputs(&rec).is_some();
        match signal::inertial::from_recording(&rec) {
            Ok(sig) => {
                assert!((has_inertial || derived) && rec.quat_ls.is_some());
                let e = estimate::run(&sig, &SensorToFoot::identity(), fpalab::model::Side::Right, &Params::default())
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                assert_eq!(e.time_s.len(), rec.len());
                assert_eq!(e.stance.still.len(), rec.len());
                estimated += 1;
            }
            Err(err) => {
                let msg = err.to_string();
                assert!(!has_inertial && !derived, "{}: has inertial data but was refused: {msg}", path.display());
                assert!(msg.contains("cannot estimate") && msg.contains("needs dv/dq or Acc/Gyr"), "{msg}");
                assert!(msg.contains(path.file_name().unwrap().to_str().unwrap()), "message names the file: {msg}");
                refused += 1;
            }
        }
    }
    // The Euler + Acc + Gyr recording export estimates (orientation from its Euler angles); the
    // extended-quaternion real-time export (Quat + FreeAcc) and the MT Manager file (Acc + matrix, no Gyr)
    // have no inertial pair: their angular rate comes from the orientation's change, the specific force from
    // the free acceleration (signal::inertial::derived_inputs), so they estimate too.
    assert_eq!(estimated, 3, "estimated");
    assert_eq!(refused, 0, "refused");
}

/// The values the estimator starts from, on the real files: the specific force rotated into the earth frame L
/// by the recording's own orientation must hold gravity (+z, 9.81 m/s²) on average, and where a file holds
/// both an orientation and a gyroscope, the rate derived from the orientation must follow the gyroscope.
#[test]
fn real_imu_inputs_hold_gravity_and_a_consistent_rate() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dot");
    let mut checked_rate = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !(ext == "csv" || ext == "txt") {
            continue;
        }
        let rec = io::read_imu(&path).unwrap();
        let sig = signal::inertial::from_recording(&rec).unwrap();
        let n = sig.len() as f64;
        let mean_l =
            sig.acc_s_mps2.iter().zip(&sig.quat_ls).fold(nalgebra::Vector3::zeros(), |s, (a, q)| s + q * a) / n;
        eprintln!("{}: mean specific force in L {mean_l:?}", path.display());
        // The three snippets are of a sensor at rest or nearly (their gyroscope median is 0.005 rad/s): the
        // specific force in L is gravity. Measured: z 9.61 / 9.95 / 9.81 m/s², horizontal ≤ 0.05 m/s². The
        // bounds allow a device's accelerometer scale error (DOT: ±2 %, 0.2 m/s²) twice over; a wrong frame
        // (S instead of L, a transposed rotation) on a tilted sensor moves gravity off the vertical by metres
        // per second squared.
        assert!((mean_l.z - 9.81).abs() < 0.5, "{}: vertical {:.2} m/s²", path.display(), mean_l.z);
        assert!(mean_l.xy().norm() < 0.3, "{}: horizontal {:.2} m/s²", path.display(), mean_l.xy().norm());
        if let (Some(q), Some(g)) = (&rec.quat_ls, &rec.gyr_s_radps) {
            let derived = signal::inertial::gyr_from_orientation(q, &rec.time_s);
            let mut d: Vec<f64> = derived.iter().zip(g).map(|(a, b)| (a - b).norm()).collect();
            d.sort_by(f64::total_cmp);
            let median = d[d.len() / 2];
            let typical = {
                let mut m: Vec<f64> = g.iter().map(|v| v.norm()).collect();
                m.sort_by(f64::total_cmp);
                m[m.len() / 2]
            };
            eprintln!("{}: |derived − gyro| median {median:.4} rad/s, |gyro| median {typical:.4}", path.display());
            // At rest the rate derived from the device's own orientation equals the gyroscope to the fusion
            // filter's bias estimate and the export's rounding: measured 0.015 rad/s. 0.05 rad/s (3 °/s) is
            // the DOT gyroscope's zero-rate tolerance; a scale or unit slip (degrees taken as radians, a wrong
            // dt) in the derivation multiplies the rounding noise far beyond it.
            assert!(median < 0.05, "{}: derived rate off the gyroscope by {median} rad/s", path.display());
            checked_rate += 1;
        }
    }
    assert!(checked_rate >= 1, "no file holds both an orientation and a gyroscope");
}
