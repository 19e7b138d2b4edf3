//! Real walking without a reference: x-io's short walk (NGIMU on a foot, ~400 Hz with jittering and
//! repeated timestamps, gyro deg/s, acc g). The walk returns to its start, so the drift-corrected
//! trajectory chained stride by stride must close the loop.

mod realdata_common;
use fpalab::analysis;
use fpalab::io::generic::{self, Preset};
use fpalab::model::Side;
use fpalab::orientation;
use fpalab::params::{CalibrationMode, OrientationSource, Params};
use realdata_common::*;

fn closure(resample_hz: f64, src: OrientationSource, trim: bool) -> (f64, f64, usize) {
    closure_with(resample_hz, src, trim, 0.0)
}

/// As [`closure`], with `stance.max_stance_lead_s = lead_s` (0 = off, the default).
fn closure_with(resample_hz: f64, src: OrientationSource, trim: bool, lead_s: f64) -> (f64, f64, usize) {
    let path = data("xio/short_walk.csv");
    let mut rec = generic::read_with_preset(&path, Preset::Xio).unwrap();
    let mut p = Params::default();
    p.stance.max_stance_lead_s = lead_s;
    p.orientation.resample_hz = resample_hz;
    p.orientation.source = src;
    p.calibration = CalibrationMode::Fixture;
    let a = analysis::analyze_raw(&path, rec.clone(), Side::Right, &p).unwrap();
    let a = if trim {
        // keep 1.5 s of the standing periods before the first and after the last step
        let st = &a.estimate.stance.stances;
        let (first, last) = (st[0], st[st.len() - 1]);
        let t = &a.estimate.time_s;
        rec = fpalab::signal::resample::crop(&rec, t[first.end] - 1.5, t[last.start] + 1.5);
        analysis::analyze_raw(&path, rec, Side::Right, &p).unwrap()
    } else {
        a
    };
    let chain = orientation::chain_strides(&a.estimate);
    let end = chain.last().copied().unwrap_or_default();
    let path_len: f64 = a.estimate.strides.iter().map(|s| s.stride_length_m).sum();
    let err = (end.x * end.x + end.y * end.y).sqrt();
    if std::env::var("XIO_DEBUG").is_ok() {
        for (s, c) in a.estimate.strides.iter().zip(&chain) {
            eprintln!(
                "  {:6.2}-{:6.2} s psi {:8.2} pF ({:6.3},{:6.3},{:6.3}) chain ({:6.2},{:6.2})",
                s.t_start_s, s.t_end_s, s.heading_l_deg, s.end_pos_f_m.x, s.end_pos_f_m.y, s.end_pos_f_m.z, c.x, c.y
            );
        }
    }
    eprintln!("x-io {resample_hz} Hz {src:?} trim {trim} lead {lead_s}: {} strides, path {path_len:.2} m, end ({:.3}, {:.3}, {:.3}) m, horizontal error {err:.3} m; {:?}", a.estimate.strides.len(), end.x, end.y, end.z, a.warnings);
    (err, path_len, a.estimate.strides.len())
}

/// Untrimmed, the first stride runs from the middle of 15 s of standing to the first step and is
/// integrated over ~9 s: the loop does not close (1.60 m first achieved with the VQF-rest bias; 1.76 m
/// with the earlier still-period bias). A better gyroscope bias alone does not fix this.
#[test]
fn loop_untrimmed() {
    let (err, len, n) = closure(0.0, OrientationSource::Strapdown, false);
    assert!(n >= 15 && len > 20.0, "{n} strides, {len} m");
    assert!(err < 1.8, "{err}");
}

/// Untrimmed with the stride lead limited to 0.5 s into a stance (`stance.max_stance_lead_s`): the first
/// stride starts 0.5 s before the first step instead of in the middle of the standing, and the loop
/// closes (0.163 m native, 0.116 m at 100 Hz, 0.094 m at 60 Hz first achieved).
#[test]
fn loop_closes_untrimmed_with_lead_limit() {
    let (e_native, len, _) = closure_with(0.0, OrientationSource::Strapdown, false, 0.5);
    assert!(len > 20.0 && len < 26.0, "path {len} m");
    assert!(e_native < 0.25, "native rate: {e_native} m");
    let (e100, _, _) = closure_with(100.0, OrientationSource::Strapdown, false, 0.5);
    assert!(e100 < 0.2, "100 Hz: {e100} m");
    let (e60, _, _) = closure_with(60.0, OrientationSource::Strapdown, false, 0.5);
    assert!(e60 < 0.2, "60 Hz: {e60} m");
}

/// Standing trimmed to 1.5 s at both ends: the chained strides close the loop (first achieved: 0.310 m
/// native, 0.013 m at 100 Hz, 0.092 m at 60 Hz; with `stance.signal_mean_s`, 2026-12-20: 0.019 m native,
/// where single samples split a stance, 0.015 m at 100 Hz).
#[test]
fn loop_closes_strapdown() {
    let (e_native, len, _) = closure(0.0, OrientationSource::Strapdown, true);
    assert!(len > 20.0 && len < 26.0, "path {len} m");
    assert!(e_native < 0.1, "native rate: {e_native} m");
    let (e100, _, _) = closure(100.0, OrientationSource::Strapdown, true);
    assert!(e100 < 0.15, "100 Hz: {e100} m");
    let (e60, _, _) = closure(60.0, OrientationSource::Strapdown, true);
    assert!(e60 < 0.2, "60 Hz: {e60} m");
}

/// VQF with rest detection and rest bias estimation (first achieved: 0.533 m native, 0.105 m at 60 Hz; with
/// `stance.signal_mean_s`: 0.162 m native).
#[test]
fn loop_closes_vqf() {
    let (e_native, _, _) = closure(0.0, OrientationSource::Vqf, true);
    assert!(e_native < 0.3, "native rate: {e_native} m");
    let (e60, _, _) = closure(60.0, OrientationSource::Vqf, true);
    assert!(e60 < 0.25, "60 Hz: {e60} m");
}

/// The strict still detector (VQF's rest detection) finds x-io's standing at both ends (12.4 s and 2.7 s at
/// 100 Hz) and gives a
/// small bias; walking foot-flats (gaitmap, 0.85 s of standing) never count as rest.
#[test]
fn rest_detection_for_the_gyroscope_bias() {
    use fpalab::orientation::vqf::{run_full, VqfParams};
    let raw = generic::read_with_preset(&data("xio/short_walk.csv"), Preset::Xio).unwrap();
    let rec = fpalab::signal::resample::resample_recording(&raw, 100.0).unwrap();
    let (acc, gyr) = (rec.acc_s_mps2.as_ref().unwrap(), rec.gyr_s_radps.as_ref().unwrap());
    let p = VqfParams { motion_bias_est: false, ..Default::default() };
    let rest: Vec<bool> = run_full(acc, gyr, 100.0, p).iter().map(|s| s.rest).collect();
    let at_rest_s = rest.iter().filter(|r| **r).count() as f64 / 100.0;
    let first_half = rest[..rest.len() / 2].iter().filter(|r| **r).count() as f64 / 100.0;
    eprintln!("x-io: at rest {at_rest_s:.1} s, {first_half:.1} s in the first half");
    assert!(at_rest_s > 12.0 && first_half > 10.0 && at_rest_s - first_half > 1.0, "{at_rest_s} {first_half}");
    let b = orientation::rest_gyro_bias(acc, gyr, 100.0, 1.0).expect("a rest bias").map(f64::to_degrees);
    eprintln!("x-io rest bias ({:.3}, {:.3}, {:.3}) °/s", b.x, b.y, b.z);
    assert!(b.amax() < 0.2, "{b:?}");
    let g = generic::read_with_preset(&data("gaitmap/imu_sample.csv"), Preset::GaitmapRight).unwrap();
    let (ga, gg) = (g.acc_s_mps2.as_ref().unwrap(), g.gyr_s_radps.as_ref().unwrap());
    assert!(orientation::rest_gyro_bias(ga, gg, g.sample_rate_hz, 0.01).is_none());
}

/// The reader drops x-io's repeated rows and the resampler makes a uniform grid.
#[test]
fn xio_timestamps() {
    let rec = generic::read_with_preset(&data("xio/short_walk.csv"), Preset::Xio).unwrap();
    assert_eq!(rec.metadata["duplicate_rows_dropped"], "205");
    assert!(fpalab::signal::resample::is_irregular(&rec.time_s));
    let r = fpalab::signal::resample::resample_recording(&rec, 100.0).unwrap();
    assert!(!fpalab::signal::resample::is_irregular(&r.time_s));
    assert!((r.duration_s() - rec.duration_s()).abs() < 0.01);
}
