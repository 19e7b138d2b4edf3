//! Validation speed (issue 5: "validating the 13-participant thesis-protocol cohort made by the simulator must
//! take under 5 s"). The cohort is simulated once into a temporary folder (realistic errors, seed 1); each
//! iteration then loads the manifests from disk and validates every session with the thesis's three
//! calibrations — reading every IMU and mocap file, as `fpalab validate` does. A second benchmark adds writing
//! every output file and figure (what `fpalab validate` does in total).

use criterion::{criterion_group, criterion_main, Criterion};
use fpalab::io::{self, Loaded};
use fpalab::model::Cohort;
use fpalab::params::Params;
use fpalab::simulate::{self, DvFrame, Protocol, SimConfig, SimErrors, TenMinute};
use fpalab::validate;
use std::path::Path;
use std::time::Duration;

fn load(root: &Path) -> Cohort {
    match io::load_path(root).expect("load cohort") {
        Loaded::Cohort(c) => c,
        other => panic!("expected a cohort, got {other:?}"),
    }
}

fn bench(c: &mut Criterion) {
    let cfg = SimConfig {
        participants: 13,
        seed: 1,
        protocol: Protocol::Thesis,
        errors: SimErrors::realistic(),
        ten_minute: TenMinute::All,
        dv_frame: DvFrame::Start,
        dot_dialects: Default::default(),
        ..Default::default()
    };
    let dir = tempfile::tempdir().expect("temp dir");
    simulate::write_cohort(dir.path(), &cfg, false, &|| {}).expect("simulate the cohort");
    let params = Params::default();
    let cals = validate::DEFAULT_CALIBRATIONS;

    let mut g = c.benchmark_group("validate");
    g.sample_size(10).measurement_time(Duration::from_secs(40)).warm_up_time(Duration::from_secs(3));
    g.bench_function("13 participants, thesis protocol: load + validate", |b| {
        b.iter(|| {
            let cohort = load(dir.path());
            let v = validate::validate_cohort(&cohort, &cals, &params, &|| {}).expect("validate");
            v.steps.len()
        })
    });
    let out = tempfile::tempdir().expect("temp dir");
    g.bench_function("13 participants, thesis protocol: load + validate + write all files and figures", |b| {
        b.iter(|| {
            let cohort = load(dir.path());
            let v = validate::validate_cohort(&cohort, &cals, &params, &|| {}).expect("validate");
            validate::report::write_all(&v, out.path(), true).expect("write").len()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
