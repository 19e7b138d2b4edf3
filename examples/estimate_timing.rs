//! Times the estimator's stages on a 10-minute walk (a quick look; the figures in the README come from
//! `cargo bench --bench estimate`).
#[path = "../tests/common/mod.rs"]
mod common;
use fpalab::calibration::SensorToFoot;
use fpalab::params::{CalibrationMode, Params};
use std::time::Instant;

fn main() {
    let w = common::Walk {
        strides: 545,
        r_fs: fpalab::calibration::from_angles(0.3, -0.4, 1.0),
        ..common::Walk::default()
    };
    let sig = w.signals();
    let cal = SensorToFoot { r_fs: w.r_fs, mode: CalibrationMode::Optical, ..SensorToFoot::identity() };
    let p = Params::default();
    let mut e = fpalab::estimate::Estimate::empty();
    let n = 50;
    let t = Instant::now();
    for _ in 0..n {
        let d = fpalab::stance::detect(&sig.acc_s_mps2, &sig.gyr_s_radps, &sig.valid, 60.0, &p);
        std::hint::black_box(d);
    }
    println!("stance   {:?}", t.elapsed() / n);
    let t = Instant::now();
    for _ in 0..n {
        let input = fpalab::estimate::EstimateInput { signals: &sig, sensor_to_foot: &cal, side: w.side, params: &p };
        fpalab::estimate::estimate_into(input, &mut e).unwrap();
    }
    println!("estimate {:?} ({} strides, {} samples)", t.elapsed() / n, e.strides.len(), sig.len());
    pieces(&sig);
}

#[allow(dead_code)]
fn pieces(sig: &fpalab::signal::InertialSignals) {
    let n = 50;
    let t = Instant::now();
    for _ in 0..n {
        let v: Vec<f64> = sig.acc_s_mps2.iter().map(|a| a.norm()).collect();
        std::hint::black_box(v);
    }
    println!("  norm      {:?}", t.elapsed() / n);
    let x: Vec<f64> = sig.acc_s_mps2.iter().map(|a| a.norm()).collect();
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(fpalab::signal::window::moving_variance(&x, 3));
    }
    println!("  variance  {:?}", t.elapsed() / n);
    let t = Instant::now();
    for _ in 0..n {
        let v: Vec<nalgebra::Vector3<f64>> = sig.quat_ls.iter().zip(&sig.acc_s_mps2).map(|(q, a)| q * a).collect();
        std::hint::black_box(v);
    }
    println!("  rotate    {:?}", t.elapsed() / n);
}
