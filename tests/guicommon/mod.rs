//! The egui_kittest harness the workbench tests share.
#![allow(dead_code)]

use egui_kittest::Harness;
use fpalab::gui::{load, state, Persisted, Workbench};
use std::path::{Path, PathBuf};

/// A path inside the repository.
pub fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The sample session P01 with `trial` open and its background validation done.
pub fn p01(trial: &str) -> Workbench {
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Path(repo("sample_sessions/P01")));
    app.wait_for_background();
    if app.core.state.dataset.as_ref().is_some_and(|d| d.trial != trial) {
        let state::Source::Session(sess) = app.core.state.source.clone() else { panic!("not a session") };
        app.open(load::Request::Trial { session: sess, trial: trial.into() });
        app.wait_for_background();
    }
    assert_eq!(app.core.state.dataset.as_ref().unwrap().trial, trial);
    assert!(app.core.state.results.error.is_none(), "{:?}", app.core.state.results.error);
    app
}

/// The workbench in a headless window of `w` × `h` points.
pub fn harness_sized(app: Workbench, w: f32, h: f32) -> Harness<'static, Workbench> {
    Harness::builder().with_size(egui::vec2(w, h)).build_ui_state(|ui, app: &mut Workbench| app.ui(ui), app)
}

/// The workbench in a 1400 × 900 headless window.
pub fn harness(app: Workbench) -> Harness<'static, Workbench> {
    Harness::builder().with_size(egui::vec2(1400.0, 900.0)).build_ui_state(|ui, app: &mut Workbench| app.ui(ui), app)
}

/// Step until the background work (statistics on a thread) is done, then let the UI settle.
pub fn settle(h: &mut Harness<'_, Workbench>) {
    // Up to a minute: a session's validation in a debug build on a loaded machine takes seconds.
    let t0 = std::time::Instant::now();
    while t0.elapsed() < std::time::Duration::from_secs(60) {
        h.run_steps(1);
        if !h.state().busy() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    h.run();
}
