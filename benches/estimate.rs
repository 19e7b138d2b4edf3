//! The whole estimator on a 10-minute 60 Hz walk (36 000 samples, ≈ 545 strides): stance detection,
//! heading reset, PDP and trajectory with one calibration — what the GUI re-runs on every slider move.

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use fpalab::calibration::SensorToFoot;
use fpalab::params::{CalibrationMode, Method, Params};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let w = common::Walk {
        strides: 545,
        r_fs: fpalab::calibration::from_angles(0.3, -0.4, 1.0),
        ..common::Walk::default()
    };
    let sig = w.signals();
    assert!(sig.len() >= 36_000, "{} samples", sig.len());
    let cal = SensorToFoot { r_fs: w.r_fs, mode: CalibrationMode::Optical, ..SensorToFoot::identity() };
    let mut g = c.benchmark_group("estimate_10min_60hz");
    for method in [Method::Both, Method::Pdp, Method::Trajectory] {
        let p = Params { method, ..Params::default() };
        g.bench_function(method.as_str(), |b| {
            b.iter(|| fpalab::estimate::run(black_box(&sig), black_box(&cal), w.side, &p).unwrap())
        });
    }
    let p = Params::default();
    let mut reuse = fpalab::estimate::Estimate::empty();
    g.bench_function("both_reusing_buffers", |b| {
        b.iter(|| {
            let input = fpalab::estimate::EstimateInput {
                signals: black_box(&sig),
                sensor_to_foot: &cal,
                side: w.side,
                params: &p,
            };
            fpalab::estimate::estimate_into(input, &mut reuse).unwrap();
            reuse.strides.len()
        })
    });
    g.bench_function("stance_only", |b| {
        b.iter(|| fpalab::stance::detect(black_box(&sig.acc_s_mps2), &sig.gyr_s_radps, &sig.valid, 60.0, &p))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
