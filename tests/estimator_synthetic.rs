//! The estimator against hand-checkable synthetic walks with a known FPA (issue 3, "Correctness").

mod common;

use common::Walk;
use fpalab::calibration::{self, SensorToFoot};
use fpalab::estimate;
use fpalab::model::Side;
use fpalab::params::{CalibrationMode, Params};
use nalgebra::{Rotation3, UnitQuaternion, Vector3};

fn cal(r_fs: Rotation3<f64>) -> SensorToFoot {
    SensorToFoot { r_fs, mode: CalibrationMode::Optical, ..SensorToFoot::identity() }
}

const MOUNTS: [(f64, f64, f64); 4] = [(0.0, 0.0, 0.0), (0.3, -0.5, 1.2), (3.0, 0.2, -2.5), (-1.4, 0.9, 0.4)];

#[test]
fn both_methods_exact_for_any_fpa_side_mount_heading() {
    let p = Params::default();
    let mut worst: f64 = 0.0;
    for &fpa in &[-40.0, -25.0, -10.0, 0.0, 5.0, 15.0, 30.0, 50.0] {
        for side in [Side::Right, Side::Left] {
            for (mi, &(r, pi, y)) in MOUNTS.iter().enumerate() {
                let heading = -2.8 + 1.7 * mi as f64 + fpa * 0.01;
                let w = Walk {
                    fpa_deg: fpa,
                    side,
                    walk_heading_rad: heading,
                    r_fs: calibration::from_angles(r, pi, y),
                    ..Walk::default()
                };
                let e = estimate::run(&w.signals(), &cal(w.r_fs), side, &p).unwrap();
                assert_eq!(e.strides.len(), w.strides, "fpa {fpa} {side:?} mount {mi}");
                for s in &e.strides {
                    assert!(s.flags.is_empty(), "flags {:?}", s.flags);
                    let dt = (s.fpa_traj_deg.unwrap() - fpa).abs();
                    let dp = (s.fpa_pdp_deg.unwrap() - fpa).abs();
                    worst = worst.max(dt).max(dp);
                    assert!(dt < 0.1, "trajectory {:?} vs {fpa} ({side:?}, mount {mi})", s.fpa_traj_deg);
                    assert!(dp < 0.1, "pdp {:?} vs {fpa} ({side:?}, mount {mi})", s.fpa_pdp_deg);
                    assert!((s.stride_length_m - w.stride_m).abs() < 0.02 * w.stride_m, "{}", s.stride_length_m);
                    // the PDP lies in the second half of the swing and decelerates along the foot's walk
                    let pdp = s.pdp_sample.unwrap();
                    assert!(pdp > s.start && pdp < s.end);
                    let acc = s.pdp_acc_f_mps2.unwrap();
                    assert!(acc.x < 0.0 || fpa.abs() > 89.0, "{acc}");
                }
            }
        }
    }
    eprintln!("worst error {worst:.2e} deg");
}

#[test]
fn stride_timing_is_midstance_to_midstance() {
    let w = Walk::default();
    let e = estimate::run(&w.signals(), &cal(w.r_fs), w.side, &Params::default()).unwrap();
    let period = w.swing_s + w.stance_s;
    for pair in e.strides[1..].windows(2) {
        assert!(((pair[1].t_start_s - pair[0].t_start_s) - period).abs() < 2.0 / w.rate_hz);
        assert_eq!(pair[0].end, pair[1].start);
    }
    // every stride start lies in a detected mid-stance
    for s in &e.strides {
        assert!(e.stance.in_stance(s.start));
        let tr = e.traces.stride(s.index).unwrap();
        assert_eq!(tr.pos_f_m.len(), s.end - s.start + 1);
        // drift-corrected velocity is zero at both ends (eq. 6.5–6.7)
        assert!(tr.vel_f_mps[0].norm() < 1e-12 && tr.vel_f_mps.last().unwrap().norm() < 1e-9);
    }
}

#[test]
fn dynamic_calibration_end_to_end_any_mount() {
    let p = Params::default();
    for &(r, pi, y) in &MOUNTS {
        for side in [Side::Right, Side::Left] {
            let truth = calibration::from_angles(r, pi, y);
            let w = Walk { fpa_deg: 22.0, side, r_fs: truth, ..Walk::default() };
            let sig = w.signals();
            let static_acc = &sig.acc_s_mps2[..30];
            let flex: Vec<Vector3<f64>> = (0..420)
                .map(|i| {
                    let t = i as f64 / 60.0;
                    truth.inverse() * Vector3::new(0.0, 3.0 * (2.0 * std::f64::consts::PI * t / 1.0).sin(), 0.0)
                })
                .collect();
            let c = calibration::dynamic(static_acc, &flex).unwrap();
            let c = estimate::resolve_forward(&sig, &c, side, &p).unwrap();
            assert!(calibration::angle_between(&c.r_fs, &truth) < 1e-6, "mount {r} {pi} {y}");
            let e = estimate::run(&sig, &c, side, &p).unwrap();
            for s in &e.strides {
                assert!((s.fpa_traj_deg.unwrap() - 22.0).abs() < 0.1);
                assert!((s.fpa_pdp_deg.unwrap() - 22.0).abs() < 0.1);
            }
        }
    }
}

#[test]
fn fixture_calibration_with_yaw_offset() {
    // A mount with a 7° yaw: the fixture calibration with α = 7° recovers it, with α = 0 the FPA is off by 7°.
    let truth = calibration::from_angles(0.1, -0.2, 7f64.to_radians());
    let w = Walk { fpa_deg: 10.0, r_fs: truth, ..Walk::default() };
    let sig = w.signals();
    let p = Params::default();
    let ok = calibration::fixture(&sig.acc_s_mps2[..30], 7.0).unwrap();
    let off = calibration::fixture(&sig.acc_s_mps2[..30], 0.0).unwrap();
    let e_ok = estimate::run(&sig, &ok, w.side, &p).unwrap();
    let e_off = estimate::run(&sig, &off, w.side, &p).unwrap();
    for (a, b) in e_ok.strides.iter().zip(&e_off.strides) {
        assert!((a.fpa_traj_deg.unwrap() - 10.0).abs() < 0.1);
        // the sensor's x axis points 7° to the left of the foot's: taken as the foot axis (α = 0), a right
        // foot looks 7° more toed-in, so the FPA reads 10° − 7° = 3°
        assert!((b.fpa_traj_deg.unwrap() - 3.0).abs() < 0.1, "{:?}", b.fpa_traj_deg);
    }
}

#[test]
fn heading_reset_removes_orientation_heading_drift() {
    // The orientation output drifts in heading by 3°/s (magnetic disturbance): with the reset the FPA stays
    // close to the truth, without it the error grows with time.
    let w = Walk { fpa_deg: 8.0, strides: 10, ..Walk::default() };
    let mut sig = w.signals();
    let rate = 3f64.to_radians();
    for (q, t) in sig.quat_ls.iter_mut().zip(&sig.time_s) {
        *q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rate * t) * *q;
    }
    let mut p = Params::default();
    let on = estimate::run(&sig, &cal(w.r_fs), w.side, &p).unwrap();
    p.heading_reset = false;
    let off = estimate::run(&sig, &cal(w.r_fs), w.side, &p).unwrap();
    let last_on = (on.strides.last().unwrap().fpa_traj_deg.unwrap() - 8.0).abs();
    let last_off = (off.strides.last().unwrap().fpa_traj_deg.unwrap() - 8.0).abs();
    // drift within one stride (≈1.1 s × 3°/s) is all that remains with the reset
    assert!(last_on < 3.5, "with reset: {last_on}");
    assert!(last_off > 20.0, "without reset: {last_off}");
}

#[test]
fn gaps_and_invalid_samples_are_flagged_not_dropped() {
    let w = Walk::default();
    let mut sig = w.signals();
    let s3 = (w.first_stance_s + 3.2 * (w.swing_s + w.stance_s)) * w.rate_hz;
    sig.gaps.push(fpalab::model::Gap {
        before_index: s3 as usize,
        missing_samples: 4,
        t_before_s: 0.0,
        t_after_s: 0.0,
    });
    sig.valid[(s3 as usize) + 20] = false;
    let e = estimate::run(&sig, &cal(w.r_fs), w.side, &Params::default()).unwrap();
    assert_eq!(e.strides.len(), w.strides);
    let flagged: Vec<_> = e.strides.iter().filter(|s| !s.flags.is_empty()).collect();
    assert!(flagged.iter().any(|s| s.flags.contains(&estimate::StrideFlag::AcrossGap)));
    assert!(flagged.iter().any(|s| s.flags.contains(&estimate::StrideFlag::InvalidSamples)));
}

#[test]
fn long_stride_is_flagged() {
    let w = Walk { strides: 7, ..Walk::default() };
    let mut sig = w.signals();
    // Make stance 4 (between strides 3 and 4) vanish by spinning the sensor during it: strides merge.
    let period = w.swing_s + w.stance_s;
    let a = ((w.first_stance_s + 4.0 * period - w.stance_s + 0.05) * w.rate_hz) as usize;
    let b = ((w.first_stance_s + 4.0 * period - 0.05) * w.rate_hz) as usize;
    for g in &mut sig.gyr_s_radps[a..b] {
        *g = Vector3::new(0.0, 0.0, 2.0);
    }
    let e = estimate::run(&sig, &cal(w.r_fs), w.side, &Params::default()).unwrap();
    assert_eq!(e.strides.len(), w.strides - 1);
    assert!(e.strides.iter().any(|s| s.flags.contains(&estimate::StrideFlag::Long)));
}

#[test]
fn standing_periods_can_be_kept_out_of_strides() {
    // A 6 s standing start: by default the first stride starts at its midpoint (3 s); with
    // max_stance_lead_s = 0.5 it starts 0.5 s before the foot leaves the ground, with the same FPA.
    let w = Walk { first_stance_s: 6.0, fpa_deg: 12.0, ..Walk::default() };
    let sig = w.signals();
    let mut p = Params::default();
    let a = estimate::run(&sig, &cal(w.r_fs), w.side, &p).unwrap();
    p.stance.max_stance_lead_s = 0.5;
    let b = estimate::run(&sig, &cal(w.r_fs), w.side, &p).unwrap();
    assert_eq!(a.strides.len(), b.strides.len());
    assert!((a.strides[0].t_start_s - 3.0).abs() < 0.05, "{}", a.strides[0].t_start_s);
    assert!((b.strides[0].t_start_s - 5.5).abs() < 0.05, "{}", b.strides[0].t_start_s);
    assert!((b.strides[0].fpa_traj_deg.unwrap() - 12.0).abs() < 0.1);
    assert_eq!(a.strides[1].start, b.strides[1].start);
}
