//! The terminal workbench's answer to a key press on P01's 10-minute trial (sample_sessions/P01, trial
//! `10MIN`): a stance-threshold change (the estimator re-runs on the loaded signals) and one frame drawn
//! into ratatui's `TestBackend`, at 80×24 and 160×50, for each chart. The background validation is not
//! part of it (it runs on a worker thread; the frame does not wait for it).

use criterion::{criterion_group, criterion_main, Criterion};
use fpalab::tui::app::ChartKind;
use fpalab::tui::{draw, Tui};
use fpalab::workbench::load::{self, Progress, Request};
use fpalab::workbench::state::Command;
use fpalab::workbench::Core;
use ratatui::backend::TestBackend;
use ratatui::Terminal;

fn p01_10min() -> Tui {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sample_sessions/P01");
    let session = fpalab::io::load_session(&dir.join("session.toml")).expect("P01");
    let cmd = load::run(Request::Trial { session: Box::new(session), trial: "10MIN".into() }, &Progress::default())
        .expect("the 10-minute trial loads");
    let mut t = Tui::new(Core::default());
    t.send(cmd);
    t.core.wait_for_background();
    assert!(t.core.state.results.error.is_none(), "{:?}", t.core.state.results.error);
    assert!(fpalab::workbench::state::stride_count(&t.core.state) > 400);
    t
}

fn bench(c: &mut Criterion) {
    let mut t = p01_10min();
    let mut g = c.benchmark_group("tui_key_to_frame_p01_10min");
    g.sample_size(20);
    for (w, h) in [(80u16, 24u16), (160, 50)] {
        let mut term = Terminal::new(TestBackend::new(w, h)).unwrap();
        for chart in ChartKind::ALL {
            t.chart = chart;
            let mut flip = false;
            g.bench_function(format!("{w}x{h}_{}", chart.label()), |b| {
                b.iter(|| {
                    flip = !flip;
                    let mut p = t.core.state.params.clone();
                    p.stance.gyr_norm_max_dps = if flip { 45.0 } else { 50.0 };
                    t.send(Command::SetParams(p));
                    term.draw(|f| draw::draw(&mut t, f)).unwrap();
                })
            });
            // The frame alone, without the parameter change.
            g.bench_function(format!("{w}x{h}_{}_frame_only", chart.label()), |b| {
                b.iter(|| {
                    term.draw(|f| draw::draw(&mut t, f)).unwrap();
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
