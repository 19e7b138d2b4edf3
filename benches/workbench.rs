//! A parameter change in the workbench core (`workbench::Core`, no UI toolkit) on P01's 10-minute trial
//! (sample_sessions/P01, trial `10MIN`: 35 123 samples at 60 Hz over 596 s, 491 strides): what both workbenches do
//! when a parameter is edited, before the next frame is drawn. Each iteration flips the stance gyroscope
//! threshold (`stance.gyr_norm_max_dps` 45 ↔ 50 deg/s) and sends `Command::SetParams`: the parameter check,
//! the chosen calibration (`analysis::calibrate`; the dynamic one is cached per trial after its first run),
//! the estimator on the loaded signals (`estimate::estimate_into`, reusing the previous result's buffers),
//! the start of the background validation and of the feedback lane's stream replay (both on worker threads).
//! The background validation itself is not waited for (nothing polls it here, so after the first change
//! it is not restarted; in the workbench it runs while frames go on). Target (issue 16): within one 16 ms
//! frame.
//!
//! - `<calibration>`: `Core::send` alone, what the UI thread pays before the next frame;
//! - `<calibration>_and_lane`: the same and then the feedback lane (`workbench::feedback::feedback_lane`,
//!   which waits for the stream replay on its worker thread): until the lane can be drawn;
//! - `<calibration>_recompute`: `workbench::state::recompute` alone (calibration + estimator).
//!
//! Run: `cargo bench --no-default-features --bench workbench`.

use criterion::{criterion_group, criterion_main, Criterion};
use fpalab::params::CalibrationMode;
use fpalab::workbench::load::{self, Progress, Request};
use fpalab::workbench::state::Command;
use fpalab::workbench::Core;

fn p01_10min() -> Core {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sample_sessions/P01");
    let session = fpalab::io::load_session(&dir.join("session.toml")).expect("P01");
    let cmd = load::run(Request::Trial { session: Box::new(session), trial: "10MIN".into() }, &Progress::default())
        .expect("the 10-minute trial loads");
    let mut core = Core::default();
    core.send(cmd);
    core.wait_for_background();
    assert!(core.state.results.error.is_none(), "{:?}", core.state.results.error);
    assert!(fpalab::workbench::state::stride_count(&core.state) > 400);
    core
}

fn bench(c: &mut Criterion) {
    let mut core = p01_10min();
    let mut g = c.benchmark_group("workbench_param_change_p01_10min");
    g.sample_size(30);
    for cal in [CalibrationMode::Fixture, CalibrationMode::Dynamic, CalibrationMode::Optical] {
        let mut p = core.state.params.clone();
        p.calibration = cal;
        core.send(Command::SetParams(p));
        core.wait_for_background();
        assert!(core.state.results.error.is_none(), "{cal:?}: {:?}", core.state.results.error);
        let mut flip = false;
        let mut change = |core: &mut Core| {
            flip = !flip;
            let mut p = core.state.params.clone();
            p.stance.gyr_norm_max_dps = if flip { 45.0 } else { 50.0 };
            core.send(Command::SetParams(p));
            assert!(core.state.results.estimate.is_some());
        };
        g.bench_function(cal.as_str(), |b| b.iter(|| change(&mut core)));
        g.bench_function(format!("{}_and_lane", cal.as_str()), |b| {
            b.iter(|| {
                change(&mut core);
                assert!(fpalab::workbench::feedback::feedback_lane(&core.state).is_some());
            })
        });
        g.bench_function(format!("{}_recompute", cal.as_str()), |b| {
            b.iter(|| {
                flip = !flip;
                core.state.params.stance.gyr_norm_max_dps = if flip { 45.0 } else { 50.0 };
                fpalab::workbench::state::recompute(&mut core.state);
                assert!(core.state.results.error.is_none());
            })
        });
        core.wait_for_background();
        eprintln!(
            "{}: status bar `estimator {:.2} ms` after the last change",
            cal.as_str(),
            core.state.results.compute_ms
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
