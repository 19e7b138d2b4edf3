//! The egui_kittest harness the workbench tests share.
#![allow(dead_code)]

use egui_kittest::Harness;
use fpalab::gui::Workbench;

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
