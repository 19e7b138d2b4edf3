//! Invariants of the estimator (issue 3): turning the recording about the vertical, mirroring a foot.

mod common;

use common::{mirror, Walk};
use fpalab::calibration::{self, SensorToFoot};
use fpalab::estimate;
use fpalab::model::Side;
use fpalab::params::{CalibrationMode, Params};
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;

fn cal(r_fs: nalgebra::Rotation3<f64>) -> SensorToFoot {
    SensorToFoot { r_fs, mode: CalibrationMode::Optical, ..SensorToFoot::identity() }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn turning_about_vertical_leaves_fpa_unchanged(
        fpa in -40.0f64..50.0, yaw in -3.1f64..3.1, r in -3.0f64..3.0, p in -1.2f64..1.2, y in -3.0f64..3.0,
        lateral in 0.0f64..0.3,
    ) {
        let w = Walk { fpa_deg: fpa, r_fs: calibration::from_angles(r, p, y), strides: 4, ..Walk::default() };
        let mut sig = w.signals();
        // add some non-ideal content so the invariance is not trivially exact: a sideways acceleration burst
        for (i, a) in sig.acc_s_mps2.iter_mut().enumerate() {
            *a += Vector3::new(0.0, lateral * ((i as f64) * 0.37).sin(), 0.0);
        }
        let params = Params::default();
        let e0 = estimate::run(&sig, &cal(w.r_fs), w.side, &params).unwrap();
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        for q in &mut sig.quat_ls { *q = rz * *q; }
        let e1 = estimate::run(&sig, &cal(w.r_fs), w.side, &params).unwrap();
        prop_assert_eq!(e0.strides.len(), e1.strides.len());
        for (a, b) in e0.strides.iter().zip(&e1.strides) {
            prop_assert!((a.fpa_traj_deg.unwrap() - b.fpa_traj_deg.unwrap()).abs() < 1e-6);
            prop_assert!((a.fpa_pdp_deg.unwrap() - b.fpa_pdp_deg.unwrap()).abs() < 1e-6);
        }
    }

    #[test]
    fn mirroring_right_into_left_keeps_fpa(
        fpa in -40.0f64..50.0, heading in -3.1f64..3.1, r in -3.0f64..3.0, p in -1.2f64..1.2, y in -3.0f64..3.0,
    ) {
        let w = Walk { fpa_deg: fpa, walk_heading_rad: heading, r_fs: calibration::from_angles(r, p, y), strides: 4, ..Walk::default() };
        let sig = w.signals();
        let params = Params::default();
        let right = estimate::run(&sig, &cal(w.r_fs), Side::Right, &params).unwrap();
        let (msig, mr) = mirror(&sig, &w.r_fs);
        let left = estimate::run(&msig, &cal(mr), Side::Left, &params).unwrap();
        prop_assert_eq!(right.strides.len(), left.strides.len());
        for (a, b) in right.strides.iter().zip(&left.strides) {
            prop_assert!((a.fpa_traj_deg.unwrap() - b.fpa_traj_deg.unwrap()).abs() < 1e-6);
            prop_assert!((a.fpa_pdp_deg.unwrap() - b.fpa_pdp_deg.unwrap()).abs() < 1e-6);
            prop_assert!((a.fpa_traj_deg.unwrap() - fpa).abs() < 0.1);
        }
    }

    #[test]
    fn stationary_signal_gives_one_stance(
        tilt_r in -3.0f64..3.0, tilt_p in -1.5f64..1.5, n in 30usize..2000, noise in 0.0f64..0.05,
    ) {
        let r = calibration::from_angles(tilt_r, tilt_p, 0.0);
        let acc: Vec<_> = (0..n).map(|i| r * Vector3::new(0.0, 0.0, 9.81) + Vector3::repeat(noise * ((i as f64) * 1.3).sin())).collect();
        let gyr = vec![Vector3::new(0.001, -0.002, 0.0); n];
        let d = fpalab::stance::detect(&acc, &gyr, &[], 60.0, &Params::default());
        prop_assert_eq!(d.stances.len(), 1);
        prop_assert_eq!(d.stances[0].len(), n);
    }
}
