//! The streaming estimator (issue 17), per sample: P01's 10-minute sample trial (60 Hz DOT, ≈ 36 000
//! samples, ≈ 500 strides) pushed one sample at a time, and in packets of 8; the batch estimator on the
//! same signals beside it. Criterion's throughput gives the time per sample (target < 5 µs).
//! Raw IMUs: the gaitmap left foot (204.8 Hz) oriented in the stream by the causal strapdown and by the
//! 6D VQF, and x-io (≈ 400 Hz, irregular) resampled as it comes and then the strapdown, per input sample.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fpalab::params::Params;
use fpalab::stream::replay;
use fpalab::stream::{StreamConfig, StreamEstimator};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let s = fpalab::io::manifest::load_session(&root.join("sample_sessions/P01/session.toml")).unwrap();
    let data = fpalab::analysis::load_calibration_data(&s).unwrap();
    let p = Params::default();
    let trial = s.trials.iter().find(|t| t.name == "10MIN").unwrap();
    let inputs = fpalab::analysis::trial_inputs(&s, trial, &data, &p).unwrap();
    let sig = &inputs.signals;
    let miss = replay::missing_before(sig);
    let samples: Vec<_> = (0..sig.len()).map(|i| replay::sample_of(sig, i, miss[i])).collect();
    let cfg = StreamConfig::new(
        sig.rate_hz,
        inputs.side,
        inputs.sensor_to_foot.clone(),
        inputs.params.clone(),
        sig.acc_from_increments,
    );
    let mut g = c.benchmark_group("stream_10min_60hz");
    g.throughput(Throughput::Elements(samples.len() as u64));
    g.sample_size(20);
    for packet in [1usize, 8] {
        g.bench_function(format!("packets_of_{packet}"), |b| {
            let mut ev = Vec::with_capacity(64);
            b.iter(|| {
                let mut est = StreamEstimator::new(cfg.clone()).unwrap();
                let mut n = 0;
                for chunk in samples.chunks(packet) {
                    est.push_all(black_box(chunk), &mut ev);
                    n += ev.len();
                    ev.clear();
                }
                est.finish(&mut ev);
                n + ev.len()
            })
        });
    }
    g.bench_function("batch_estimate", |b| {
        b.iter(|| fpalab::estimate::run(black_box(sig), &inputs.sensor_to_foot, inputs.side, &inputs.params).unwrap())
    });
    g.finish();
    raw(c, &root);
}

/// Raw IMU files through the whole causal chain of `fpalab stream FILE`.
fn raw(c: &mut Criterion, root: &std::path::Path) {
    use fpalab::model::Side;
    use fpalab::params::{CalibrationMode, OrientationSource};
    use fpalab::stream::raw::{RawStream, Resampler};
    let mut g = c.benchmark_group("stream_raw");
    g.sample_size(20);
    for (file, preset, side, src) in [
        ("gaitmap/imu_sample.csv", "gaitmap-left", Side::Left, OrientationSource::Strapdown),
        ("gaitmap/imu_sample.csv", "gaitmap-left", Side::Left, OrientationSource::Vqf),
        ("xio/short_walk.csv", "xio", Side::Right, OrientationSource::Strapdown),
    ] {
        let path = root.join("tests/data").join(file);
        let mut p = Params::default();
        p.orientation.source = src;
        p.calibration = CalibrationMode::Fixture;
        let batch = fpalab::analysis::analyze_raw_file(&path, Some(preset), side, &p).unwrap();
        let rec = fpalab::io::generic::read_with_preset(&path, fpalab::io::generic::Preset::from_name(preset).unwrap())
            .unwrap();
        let raw = fpalab::orientation::signals_from_raw(&rec, &p).unwrap();
        let bias = raw.gyr_bias_radps.unwrap_or_default();
        let (acc, gyr) = (rec.acc_s_mps2.clone().unwrap(), rec.gyr_s_radps.clone().unwrap());
        let rate = raw.signals.rate_hz;
        let strapdown = src == OrientationSource::Strapdown;
        let mut cfg = StreamConfig::new(rate, side, batch.estimate.sensor_to_foot.clone(), p.clone(), false);
        cfg.strapdown = strapdown;
        let resample = raw.resampled_from_hz.is_some();
        g.throughput(Throughput::Elements(rec.len() as u64));
        g.bench_function(format!("{preset}_{}", src.as_str()), |b| {
            let (mut ev, mut grid) = (Vec::with_capacity(64), Vec::with_capacity(8));
            b.iter(|| {
                let mut est = StreamEstimator::new(cfg.clone()).unwrap();
                let mut o = if strapdown { RawStream::strapdown(bias) } else { RawStream::new(rate, &p, bias) };
                let mut res = Resampler::new(rate);
                let mut n = 0;
                for i in 0..rec.len() {
                    if resample {
                        res.push(rec.time_s[i], acc[i], gyr[i], true, &mut grid);
                        for s in grid.drain(..) {
                            est.push(
                                &o.sample(s.time_s, s.acc_s_mps2, s.gyr_s_radps, s.valid, s.missing_before),
                                &mut ev,
                            );
                        }
                    } else {
                        est.push(&o.sample(rec.time_s[i], black_box(acc[i]), gyr[i], true, 0), &mut ev);
                    }
                    n += ev.len();
                    ev.clear();
                }
                est.finish(&mut ev);
                n + ev.len()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
