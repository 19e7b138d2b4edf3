//! Simulator speed: one participant's full thesis protocol in memory (simulate + format), and the
//! 13-participant thesis cohort written to disk (the issue's < 20 s target, on all cores via rayon).

use criterion::{criterion_group, criterion_main, Criterion};
use fpalab::simulate::{self, DvFrame, Protocol, SimConfig, SimErrors, TenMinute};
use std::time::Duration;

fn cfg(participants: usize) -> SimConfig {
    SimConfig {
        participants,
        seed: 1,
        protocol: Protocol::Thesis,
        errors: SimErrors::realistic(),
        ten_minute: TenMinute::All,
        dv_frame: DvFrame::Start,
        dot_dialects: Default::default(),
        ..Default::default()
    }
}

fn bench(c: &mut Criterion) {
    let one = cfg(1);
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("one participant, thesis protocol, simulate only", |b| {
        b.iter(|| simulate::simulate_participant(&one, 0))
    });
    g.bench_function("one participant, thesis protocol, simulate + format files", |b| {
        b.iter(|| {
            let s = simulate::simulate_participant(&one, 0);
            simulate::session_files(&one, &s).iter().map(|(_, c)| c.len()).sum::<usize>()
        })
    });
    g.sample_size(10).measurement_time(Duration::from_secs(60));
    let thirteen = cfg(13);
    g.bench_function("13 participants, thesis protocol, written to disk", |b| {
        b.iter(|| {
            let dir = tempfile::tempdir().expect("temp dir");
            simulate::write_cohort(dir.path(), &thirteen, false, &|| {}).expect("write cohort")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
