//! The streaming estimator (issue 17), per sample: P01's 10-minute sample trial (60 Hz DOT, ≈ 36 000
//! samples, ≈ 500 strides) pushed one sample at a time, and in packets of 8; the batch estimator on the
//! same signals beside it. Criterion's throughput gives the time per sample (target < 5 µs).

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
}

criterion_group!(benches, bench);
criterion_main!(benches);
