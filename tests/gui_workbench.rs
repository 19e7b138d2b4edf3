//! The workbench driven as a user would, through AccessKit queries (egui_kittest, no GPU).
#![cfg(feature = "gui")]

mod guicommon;

use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT, Queryable};
use fpalab::gui::state::{self, View};
use fpalab::gui::{load, Persisted, Workbench};

fn demo_app(duration_s: f64) -> Workbench {
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Demo { duration_s });
    app.wait_for_load();
    app
}

#[test]
fn changing_a_threshold_changes_the_step_count() {
    let app = demo_app(60.0);
    let n0 = state::stride_count(&app.core.state);
    assert!(n0 > 40, "demo should give ~53 strides, got {n0}");
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    h.get_by_label(&format!("strides: {n0}"));
    // A gyroscope threshold below the stance noise: nothing is still, the single file cannot be levelled —
    // the error is shown in the app and the last good results stay.
    h.get_by_role_and_label(Role::SpinButton, "|ω| max").set_value_accesskit(0.01);
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.params.stance.gyr_norm_max_dps, 0.01);
    h.get_all_by_label_contains("still period").next().expect("the error is shown");
    h.get_by_label("reset all").click();
    guicommon::settle(&mut h);
    // Minimum stance longer than the demo's 0.6 s stances: only the still lead-in is left, no strides.
    h.get_by_role_and_label(Role::SpinButton, "min stance duration").set_value_accesskit(0.7);
    guicommon::settle(&mut h);
    let n1 = state::stride_count(&h.state().core.state);
    assert!(n1 < n0, "{n1} !< {n0}");
    h.get_by_label(&format!("strides: {n1}"));
    assert!(state::title(&h.state().core.state).ends_with('*'), "title shows unsaved changes");
    // Reset restores the default and the count.
    h.get_by_label("reset all").click();
    guicommon::settle(&mut h);
    assert_eq!(state::stride_count(&h.state().core.state), n0);
    assert!(!state::title(&h.state().core.state).ends_with('*'));
}

#[test]
fn selecting_a_stride_shows_it_in_the_inspector() {
    let mut h = guicommon::harness(demo_app(60.0));
    guicommon::settle(&mut h);
    h.get_by_label("Step inspector").click();
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.view, View::Inspector);
    // Opening the inspector selects the first stride; "next" and the arrow key move on.
    assert_eq!(h.state().core.state.selected, Some(0));
    h.get_by_label("next >").click();
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.selected, Some(1));
    h.key_press(egui::Key::ArrowRight);
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.selected, Some(2));
    let n = state::stride_count(&h.state().core.state);
    h.get_by_label(&format!("stride 2 of {n}"));
    h.get_by_label("FPA PDP");
    // The selection is shared: the per-step view and the status bar show the same stride.
    h.get_by_label("Per-step FPA").click();
    guicommon::settle(&mut h);
    h.get_by_label_contains("selected stride 2");
}

#[test]
fn export_writes_step_table_and_params_and_never_overwrites() {
    let dir = tempfile::tempdir().unwrap();
    let mut app = demo_app(60.0);
    app.export_dir = Some(dir.path().to_path_buf());
    let n = state::stride_count(&app.core.state);
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    h.get_by_label("Export step table").click();
    guicommon::settle(&mut h);
    let csv_path = dir.path().join("demo_walking_steps.csv");
    let toml_path = dir.path().join("demo_walking_params.toml");
    let text = std::fs::read_to_string(&csv_path).expect("step table written");
    assert!(text.starts_with("# fpalab"), "parameters stamped as # lines");
    let body: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert!(body[0].starts_with("participant,trial,condition,side,stride,"), "{}", body[0]);
    assert_eq!(body.len() - 1, n, "one row per stride");
    let params = std::fs::read_to_string(&toml_path).expect("params written");
    let p = fpalab::Params::from_toml_str(&params).expect("the params file reads back");
    assert_eq!(p, h.state().core.state.params);
    // Exporting again asks; "Cancel" keeps the files.
    std::fs::write(&toml_path, "# mine\n").unwrap();
    h.get_by_label("Export step table").click();
    guicommon::settle(&mut h);
    assert!(h.state().pending_overwrite().is_some());
    h.get_by_label("Cancel").click();
    guicommon::settle(&mut h);
    assert_eq!(std::fs::read_to_string(&toml_path).unwrap(), "# mine\n");
    assert!(h.state().pending_overwrite().is_none());
}

#[test]
fn save_params_clears_the_unsaved_mark_and_load_restores() {
    let dir = tempfile::tempdir().unwrap();
    let mut app = demo_app(30.0);
    app.export_dir = Some(dir.path().to_path_buf());
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    h.get_by_role_and_label(Role::SpinButton, "Hanning span").set_value_accesskit(0.3);
    guicommon::settle(&mut h);
    h.get_by_label("19 samples"); // 0.3 s at 60 Hz, odd
    assert!(state::is_dirty(&h.state().core.state));
    h.get_by_label("Save TOML").click();
    guicommon::settle(&mut h);
    assert!(!state::is_dirty(&h.state().core.state));
    let saved = fpalab::Params::load(&dir.path().join("params.toml")).unwrap();
    assert_eq!(saved.pdp.hanning_span_s, 0.3);
    // A bad file gives a readable message, not a panic.
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[pdp]\nhanning_span_s = -2.0\n").unwrap();
    h.state_mut().load_params(&bad);
    guicommon::settle(&mut h);
    h.get_by_label_contains("pdp.hanning_span_s");
}

#[test]
fn every_view_draws_with_data_and_without() {
    let mut h = guicommon::harness(Workbench::new(Persisted::default()));
    guicommon::settle(&mut h);
    for v in View::ALL {
        h.get_by_label(v.label()).click();
        guicommon::settle(&mut h);
        assert_eq!(h.state().core.state.view, v);
    }
    h.get_by_label_contains("Nothing loaded");
    let mut h = guicommon::harness(demo_app(60.0));
    guicommon::settle(&mut h);
    for v in View::ALL {
        h.get_by_label(v.label()).click();
        guicommon::settle(&mut h);
    }
    h.get_by_label_contains("Table 10.1");
}

#[test]
fn a_missing_file_is_a_message_not_a_panic() {
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Path("/no/such/file.csv".into()));
    app.wait_for_load();
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    h.get_by_label_contains("no such file");
}

#[test]
fn every_view_exports_as_svg_and_png_with_params() {
    let dir = tempfile::tempdir().unwrap();
    let mut app = demo_app(40.0);
    app.export_dir = Some(dir.path().to_path_buf());
    let hash = app.core.state.params.hash_hex();
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    for v in View::ALL {
        h.get_by_label(v.label()).click();
        guicommon::settle(&mut h);
        h.get_by_label("Export view").click();
        guicommon::settle(&mut h);
        let stem = format!("demo_walking_{}", v.label().to_lowercase().replace(' ', "-"));
        let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg")))
            .unwrap_or_else(|e| panic!("{stem}.svg: {e}"));
        assert!(svg.contains("<svg") && svg.contains(&hash), "{stem}: SVG with the params hash in the footer");
        let png = std::fs::read(dir.path().join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..4], b"\x89PNG", "{stem}");
        assert!(dir.path().join(format!("{stem}_params.toml")).exists());
    }
    // No temporary files left behind.
    assert!(std::fs::read_dir(dir.path()).unwrap().all(|f| !f.unwrap().file_name().to_string_lossy().contains(".tmp")));
    if std::env::var_os("FPALAB_KEEP_EXPORTS").is_some() {
        eprintln!("exports kept in {}", dir.keep().display());
    }
}

#[test]
fn a_simulated_cohort_opens_with_tree_optical_reference_and_table() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("cohort");
    // What `fpalab simulate --participants 1 --protocol short --seed 3` writes (the library call: this
    // test needs no `cli` feature).
    let cfg = fpalab::simulate::SimConfig {
        participants: 1,
        seed: 3,
        protocol: fpalab::simulate::Protocol::Short,
        ..Default::default()
    };
    fpalab::simulate::write_cohort(&root, &cfg, false, &|| {}).unwrap();
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Path(root.clone()));
    app.wait_for_background();
    assert!(app.core.state.results.error.is_none(), "{:?}", app.core.state.results.error);
    assert!(state::stride_count(&app.core.state) > 5);
    let reference = app.core.state.dataset.as_ref().unwrap().reference.clone();
    assert!(reference.is_some_and(|r| r.iter().any(|s| s.fpa_deg.is_some())), "optical FPA from validate_session");
    let v = app.core.stats.validation.clone().expect("validate_session ran in the background");
    assert!(!v.steps.is_empty());
    // The background's Table 10.1 rows are those `fpalab validate` gives for the cohort (the same
    // calibrations), row for row.
    let cli = fpalab::validate::validate_cohort(
        &fpalab::io::load_cohort(&root).unwrap(),
        &fpalab::validate::DEFAULT_CALIBRATIONS,
        &app.core.state.params,
        &|| {},
    )
    .unwrap();
    let key = |r: &fpalab::validate::summary::SummaryRow| {
        (r.calibration.clone(), r.method.clone(), r.condition.clone(), r.n_steps, r.mean_diff_deg, r.rmse_deg)
    };
    let ours: Vec<_> = app.core.stats.summary.iter().map(key).collect();
    let theirs: Vec<_> = cli.summary.iter().map(key).collect();
    assert_eq!(ours, theirs);
    let used = v.steps.iter().filter(|s| s.is_straight()).count();
    assert_eq!(ours.is_empty(), used == 0, "rows exactly when a stride is used");
    let refs = app.core.state.dataset.as_ref().unwrap().reference.clone().unwrap();
    assert!(refs.iter().any(|r| r.excluded.is_some()), "exclusion reasons reach the per-step view");
    assert_eq!(app.core.state.recent.first(), Some(&root));
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    h.get_by_label_contains("Cohort");
    h.get_by_label_contains("P01");
    h.get_by_label("Statistics").click();
    guicommon::settle(&mut h);
    h.get_by_label_contains("The whole session, every calibration");
    h.get_by_label("Per-step FPA").click();
    guicommon::settle(&mut h);
    h.get_by_label_contains("excluded or flagged (grey");
    // When most strides are left out of the statistics (validate's rule, the stride table's `excluded`) a
    // banner says so, with the count and each reason counted.
    let st = &h.state().core.state;
    let est = st.results.estimate.as_ref().unwrap();
    let exc: Vec<Option<String>> = fpalab::workbench::derived::statistics_exclusions(st, est)
        .into_iter()
        .map(|x| (!x.is_empty()).then_some(x))
        .collect();
    let n_excl = exc.iter().filter(|x| x.is_some()).count();
    let rows = fpalab::workbench::derived::stride_rows(st, est);
    assert_eq!(n_excl, rows.iter().filter(|r| !r.excluded.is_empty()).count(), "banner and stride table disagree");
    if 2 * n_excl > exc.len() {
        let counts = fpalab::gui::views::exclusion_counts(&exc);
        let (reason, c) = counts[0].clone();
        let n = exc.len();
        h.get_by_label_contains(&format!("{c} {reason}"));
        let head = if n_excl == n {
            format!("All {n} strides are left out of the statistics")
        } else {
            format!("{n_excl} of {n} strides are left out of the statistics")
        };
        h.get_by_label_contains(&head);
    } else {
        assert!(h.query_by_label_contains("left out of the statistics").is_none());
    }
}

#[test]
fn a_raw_imu_file_opens_like_any_other() {
    // gaitmap's raw acc/gyr CSV (no orientation output): read through its preset, orientation by strapdown.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gaitmap/imu_sample.csv");
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Path(path));
    app.wait_for_load();
    let e = app.core.state.results.estimate.clone().expect("an estimate for the raw file");
    assert!(e.strides.len() > 20, "{} strides", e.strides.len());
    assert!(e.strides.iter().filter(|s| s.fpa_traj_deg.is_some()).count() > 20);
    // The controls show what is used: a single file has no calibration trials, so the default dynamic
    // calibration runs as fixture; the side comes from the file (its preset), not from a session.
    assert_eq!(app.core.state.params.calibration, fpalab::params::CalibrationMode::Dynamic);
    let side = fpalab::gui::state::side(&app.core.state).as_str();
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    let shown = |label: &str| h.get_by_role_and_label(Role::ComboBox, label).value();
    assert_eq!(shown("calibration").as_deref(), Some("dynamic (walking used: no calibration trials)"));
    // … and that is what ran: the estimator's warning names the walking calibration.
    let w = &h.state().core.state.results.warnings;
    assert!(w.iter().any(|w| w.contains("using the walking calibration")), "{w:?}");
    assert_eq!(shown("side"), Some(format!("from file ({side})")));
}

#[test]
fn pin_a_then_change_b_shows_both() {
    let mut h = guicommon::harness(demo_app(60.0));
    guicommon::settle(&mut h);
    let n0 = state::stride_count(&h.state().core.state);
    h.get_by_label("Pin as A").click();
    guicommon::settle(&mut h);
    h.get_by_role_and_label(Role::SpinButton, "min stance duration").set_value_accesskit(0.7);
    guicommon::settle(&mut h);
    let nb = state::stride_count(&h.state().core.state);
    assert!(nb < n0);
    h.get_by_label(&format!("A (pinned): {n0} strides · B (current): {nb} strides"));
    h.get_by_label_contains("stance.min_duration_s");
    h.get_by_label("Statistics").click();
    guicommon::settle(&mut h);
    h.get_by_label_contains("A (pinned) and B");
    // Every view draws the overlay, the grid too.
    for v in View::ALL {
        h.state_mut().send(fpalab::gui::state::Command::SetView(v));
        guicommon::settle(&mut h);
    }
    h.get_by_label("All views").click();
    guicommon::settle(&mut h);
    assert!(h.state().core.state.dashboard);
    h.get_by_label("Unpin A").click();
    guicommon::settle(&mut h);
    assert!(h.state().core.state.pinned.is_none());
}

#[test]
fn keyboard_shortcuts_export_toggle_layout_theme_and_help() {
    let dir = tempfile::tempdir().unwrap();
    let mut app = demo_app(30.0);
    app.export_dir = Some(dir.path().to_path_buf());
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    // Ctrl+E exports the step table.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::E);
    guicommon::settle(&mut h);
    assert!(dir.path().join("demo_walking_steps.csv").exists(), "Ctrl+E wrote the step table");
    // Ctrl+3 shows the inspector, N / P move the selection.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Num3);
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.view, View::Inspector);
    h.key_press(egui::Key::N);
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.selected, Some(1));
    h.key_press(egui::Key::P);
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.selected, Some(0));
    // Ctrl+D: every view at once, and back.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::D);
    guicommon::settle(&mut h);
    assert!(h.state().core.state.dashboard);
    h.get_by_label_contains("Table 10.1");
    h.get_by_label("FPA PDP");
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::D);
    guicommon::settle(&mut h);
    assert!(!h.state().core.state.dashboard);
    // Ctrl+T switches the theme.
    let dark0 = h.ctx.global_style().visuals.dark_mode;
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::T);
    guicommon::settle(&mut h);
    assert_ne!(h.ctx.global_style().visuals.dark_mode, dark0);
    assert_eq!(h.state().persisted().dark, Some(!dark0));
    // F1 opens the list of shortcuts.
    assert!(h.query_by_label("Keyboard shortcuts").is_none());
    h.key_press(egui::Key::F1);
    guicommon::settle(&mut h);
    h.get_by_label("Keyboard shortcuts");
    h.get_by_label("export the step table (CSV) and the parameters");
    // Escape closes it again.
    h.key_press(egui::Key::Escape);
    guicommon::settle(&mut h);
    assert!(!h.state().show_help);
    assert!(h.query_by_label("Keyboard shortcuts").is_none());
}

/// An in-memory eframe storage: the same `set_value`/`get_value` (RON) path the app uses.
#[derive(Default)]
struct MemStorage(std::collections::HashMap<String, String>);

impl eframe::Storage for MemStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_string(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

#[test]
fn layout_round_trips_through_eframe_storage() {
    let mut h = guicommon::harness(demo_app(30.0));
    guicommon::settle(&mut h);
    h.get_by_label("Drift curve").click();
    guicommon::settle(&mut h);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::T);
    guicommon::settle(&mut h);
    h.get_by_label("All views").click();
    guicommon::settle(&mut h);
    let mut app = h.into_state();
    app.core.state.recent = vec!["/data/P03/session.toml".into(), "/data/cohort".into()];
    let saved = app.persisted();
    assert_eq!(saved.view, View::Drift);
    assert!(saved.dashboard);
    assert!(saved.dark.is_some());
    assert!(saved.side_width.is_some_and(|w| w > 100.0), "{:?}", saved.side_width);
    let mut storage = MemStorage::default();
    eframe::App::save(&mut app, &mut storage);
    let back: Persisted = eframe::get_value(&storage, eframe::APP_KEY).expect("reads back");
    assert_eq!(back, saved);
    // A new workbench from it persists the same layout again.
    assert_eq!(Workbench::new(back).persisted(), saved);
    // Old saves without the new fields still load (serde defaults).
    eframe::Storage::set_string(&mut storage, eframe::APP_KEY, "(recent: [\"/x\"], view: Steps)".into());
    let old: Persisted = eframe::get_value(&storage, eframe::APP_KEY).expect("old format");
    assert_eq!(old.view, View::Steps);
    assert!(!old.dashboard);
}

/// Type `text` into the number field labelled `label` as a user does: click it (its text is selected),
/// one key event per character with a frame after each, then Enter.
/// Hover over `pos`, then press and release the primary button there (a click on whatever is drawn there,
/// found by position rather than by label).
fn click_at(h: &mut egui_kittest::Harness<'_, Workbench>, pos: egui::Pos2) {
    h.hover_at(pos);
    h.run();
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: Default::default(),
        });
    }
}

fn type_into(h: &mut egui_kittest::Harness<'_, Workbench>, label: &str, text: &str) {
    // Into view first: the panel scrolls, and a row more above the field can push it below the window.
    h.get_by_role_and_label(Role::SpinButton, label).scroll_to_me();
    h.run();
    h.get_by_role_and_label(Role::SpinButton, label).click();
    h.run();
    for c in text.chars() {
        h.event(egui::Event::Text(c.to_string()));
        h.run();
    }
    h.key_press(egui::Key::Enter);
    guicommon::settle(h);
}

#[test]
fn typing_a_number_character_by_character_applies_it_on_enter() {
    let mut h = guicommon::harness(demo_app(30.0));
    guicommon::settle(&mut h);
    let n0 = state::stride_count(&h.state().core.state);
    // Nothing is applied while typing: "1" of "12.5" would be an invalid |a| max (below |a| min).
    h.get_by_role_and_label(Role::SpinButton, "|a| max").click();
    h.run();
    h.event(egui::Event::Text("1".into()));
    h.run();
    assert_eq!(h.state().core.state.params, fpalab::Params::default(), "a half-typed value is not applied");
    assert!(h.state().core.state.results.error.is_none());
    h.key_press(egui::Key::Escape);
    guicommon::settle(&mut h);
    for (label, text, want) in [("|a| max", "12.5", 12.5), ("Hanning span", "0.3", 0.3), ("|ω| max", "45", 45.0)] {
        type_into(&mut h, label, text);
        let p = &h.state().core.state.params;
        let got = [p.stance.acc_norm_max_mps2, p.pdp.hanning_span_s, p.stance.gyr_norm_max_dps];
        assert!(got.contains(&want), "{label}: typed {text}, parameters {got:?}");
        assert!(h.state().core.state.results.error.is_none(), "{:?}", h.state().core.state.results.error);
    }
    assert_eq!(h.state().core.state.params.stance.acc_norm_max_mps2, 12.5);
    assert_eq!(h.state().core.state.params.pdp.hanning_span_s, 0.3);
    assert!(state::stride_count(&h.state().core.state) > n0 / 2);
}

#[test]
fn an_invalid_value_is_shown_beside_its_field_and_the_last_results_stay() {
    let mut h = guicommon::harness(demo_app(30.0));
    guicommon::settle(&mut h);
    let n0 = state::stride_count(&h.state().core.state);
    let hash0 = h.state().core.state.params.hash_hex();
    type_into(&mut h, "Hanning span", "0");
    assert_eq!(h.state().core.state.params.pdp.hanning_span_s, 0.0);
    // The error says what is expected, in the row of the field (the text the check really applies).
    h.get_by_label("> 0 and ≤ 5 s");
    // The banner says the results are the last valid ones, with their parameter hash; they stay on screen.
    h.get_by_label("Invalid parameters");
    h.get_by_label_contains(&format!("last valid results (parameters {hash0})"));
    assert_eq!(state::stride_count(&h.state().core.state), n0);
    h.get_by_label_contains("estimator: not run (invalid parameters)");
}

#[test]
fn without_a_file_dialog_the_path_field_appears_and_the_export_is_written_and_confirmed() {
    let dir = tempfile::tempdir().unwrap();
    // No native dialog (as in every test) and no export folder yet.
    let mut h = guicommon::harness(demo_app(30.0));
    guicommon::settle(&mut h);
    h.get_by_label("Export step table").click();
    guicommon::settle(&mut h);
    let p = h.state().path_prompt.clone().expect("the in-app path field opens");
    // Prefilled with the default export folder beside what is open (the demo: the current folder).
    assert!(p.text.ends_with("fpalab-export"), "{}", p.text);
    h.get_by_label_contains("Export the step table into the folder");
    // Type another folder (it does not exist yet: it is created) and press Enter.
    let target = dir.path().join("exports");
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run();
    h.event(egui::Event::Text(target.display().to_string()));
    h.run();
    assert_eq!(h.state().path_prompt.as_ref().map(|p| p.text.clone()), Some(target.display().to_string()));
    h.key_press(egui::Key::Enter);
    guicommon::settle(&mut h);
    assert!(h.state().path_prompt.is_none());
    assert!(target.join("demo_walking_steps.csv").exists() && target.join("demo_walking_params.toml").exists());
    // The app says what was written where.
    h.get_by_label_contains(&format!("demo_walking_steps.csv and demo_walking_params.toml in {}", target.display()));
    // The next export goes to the same folder without asking.
    h.get_by_label("Export view").click();
    guicommon::settle(&mut h);
    assert!(h.state().path_prompt.is_none());
    assert!(target.join("demo_walking_signals.svg").exists());
}

/// The row of the parameter panel named `label`: the label itself (in the side panel, left of `side_right`).
fn panel_label<'h>(
    h: &'h egui_kittest::Harness<'_, Workbench>,
    label: &'h str,
    side_right: f32,
) -> Option<egui_kittest::Node<'h>> {
    h.query_all_by_label(label).find(|n| n.rect().right() <= side_right && n.accesskit_node().role() == Role::Label)
}

/// The control of `role` on the same row as `row` (its vertical centre inside the row's height).
fn beside<'h>(
    h: &'h egui_kittest::Harness<'_, Workbench>,
    row: egui::Rect,
    role: Role,
    side_right: f32,
) -> Option<egui_kittest::Node<'h>> {
    h.query_all_by_role(role).find(|n| {
        let r = n.rect();
        r.left() > row.left() && r.right() <= side_right && (r.center().y - row.center().y).abs() < row.height()
    })
}

/// Every row of the PARAMS table (src/params.rs, the one declaration of the parameters) has a control in
/// the parameter panel beside its name, showing its current value: a number field, a checkbox, a menu of
/// its serde names or a list field. Each flag's checkbox toggles its parameter and a list takes typed
/// numbers.
#[test]
fn every_parameter_has_a_control_beside_its_name_showing_its_value() {
    use fpalab::params::{Kind, PARAMS};
    use fpalab::workbench::param_edit::value_text;
    // Tall enough for the whole panel to be on screen.
    let mut h = guicommon::harness_sized(demo_app(30.0), 1400.0, 3000.0);
    guicommon::settle(&mut h);
    // The side panel ends where the view tabs begin.
    let side = h.get_by_label(View::Signals.label()).rect().left();
    let mut flags = Vec::new();
    for spec in PARAMS {
        let p = h.state().core.state.params.clone();
        let now = value_text(&p, spec);
        let what = format!("{} ({})", spec.key, spec.label);
        match &spec.kind {
            Kind::Number(n) => {
                let f = h.get_by_role_and_label(Role::SpinButton, spec.label);
                let shown = f.accesskit_node().numeric_value().unwrap_or(f64::NAN);
                assert!((shown - (n.get)(&p)).abs() <= 1e-9 * shown.abs().max(1.0), "{what}: shows {shown}, is {now}");
            }
            Kind::Flag => {
                let row = panel_label(&h, spec.label, side).unwrap_or_else(|| panic!("{what}: no row")).rect();
                let c = beside(&h, row, Role::CheckBox, side).unwrap_or_else(|| panic!("{what}: no checkbox"));
                let ticked = c.accesskit_node().toggled() == Some(egui::accesskit::Toggled::True);
                assert_eq!(ticked.to_string(), now, "{what}");
                flags.push((spec, row));
            }
            Kind::Choice(options) => {
                let c = h.get_by_role_and_label(Role::ComboBox, spec.label);
                let shown = c.value().unwrap_or_default();
                assert!(
                    options.contains(&now.as_str()) && shown.starts_with(&now),
                    "{what}: shows `{shown}`, is `{now}`"
                );
            }
            Kind::List { .. } if spec.key == "validation.fpa_range_deg" => {
                // Its checkbox is its name; the range fields appear when it is ticked.
                let c = h.get_by_role_and_label(Role::CheckBox, spec.label);
                let ticked = c.accesskit_node().toggled() == Some(egui::accesskit::Toggled::True);
                assert_eq!(ticked, now != "none", "{what}: `{now}`");
            }
            Kind::List { .. } => {
                let f = h.get_by_role_and_label(Role::TextInput, spec.label);
                let shown = f.value().unwrap_or_default();
                assert_eq!(if now == "none" { "" } else { now.as_str() }, shown, "{what}");
            }
        }
    }
    assert!(flags.iter().any(|(s, _)| s.key == "pdp.heading_change_correction"));
    // Each flag toggles from its checkbox (and back).
    let tick = |h: &mut egui_kittest::Harness<'_, Workbench>, row: egui::Rect| {
        beside(h, row, Role::CheckBox, side).unwrap().click();
        guicommon::settle(h);
    };
    for (spec, row) in &flags {
        let before = value_text(&h.state().core.state.params, spec);
        tick(&mut h, *row);
        assert_ne!(
            value_text(&h.state().core.state.params, spec),
            before,
            "{}: the checkbox did not toggle it",
            spec.key
        );
        tick(&mut h, *row);
        assert_eq!(value_text(&h.state().core.state.params, spec), before, "{}: back", spec.key);
    }
    // A list field takes typed numbers on Enter; emptied, it is absent again.
    h.get_by_role_and_label(Role::TextInput, "corrected PDP foot point").click();
    h.run();
    for c in "0.2, 0, 0.01".chars() {
        h.event(egui::Event::Text(c.to_string()));
        h.run();
    }
    assert_eq!(h.state().core.state.params.pdp.foot_point_m, None, "nothing applied while typing");
    h.key_press(egui::Key::Enter);
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.params.pdp.foot_point_m, Some([0.2, 0.0, 0.01]));
    h.get_by_role_and_label(Role::TextInput, "corrected PDP foot point").value().filter(|v| v.contains("0.2")).unwrap();
    h.get_by_label("reset all").click();
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.params.pdp.foot_point_m, None);
}

/// Issue 12 item 13: notifications take one line each however many there are (the newest message with
/// "N more", the first warning with "N more warnings"), so the plots keep their height; the message's and
/// the orange warning's "x" close them.
#[test]
fn notifications_are_one_line_each_and_close() {
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Path(guicommon::repo("tests/data/gaitmap/imu_sample.csv")));
    app.wait_for_load();
    let warnings = app.core.state.results.warnings.clone();
    assert!(!warnings.is_empty(), "the raw gaitmap file runs the walking calibration, with a warning");
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    let status_top = |h: &egui_kittest::Harness<'_, Workbench>| h.get_by_label_contains("strides: ").rect().top();
    let x_beside = |h: &egui_kittest::Harness<'_, Workbench>, row: egui::Rect| {
        h.query_all_by_label("x")
            .filter(|n| (n.rect().center().y - row.center().y).abs() < row.height() && n.rect().right() <= row.left())
            .max_by(|a, b| a.rect().left().total_cmp(&b.rect().left()))
            .map(|n| n.rect().center())
            .expect("an x beside it")
    };
    let line_h = h.ctx.global_style().spacing.interact_size.y;
    // Clear every message, and the warning: nothing below the status bar.
    while !h.state().core.state.messages.is_empty() {
        h.state_mut().send(state::Command::DismissMessage(0));
    }
    guicommon::settle(&mut h);
    let w0 = h.get_by_label(&warnings[0]).rect();
    assert!(w0.height() < 1.5 * line_h, "the warning takes one line: {w0:?}");
    let c = x_beside(&h, w0);
    click_at(&mut h, c);
    guicommon::settle(&mut h);
    assert!(h.query_by_label(&warnings[0]).is_none(), "the orange warning closed");
    if let Some(w1) = warnings.get(1) {
        h.get_by_label(w1);
    }
    while h.query_by_label_contains("more warnings").is_some() || warnings.iter().any(|w| h.query_by_label(w).is_some())
    {
        let w = warnings.iter().find(|w| h.query_by_label(w).is_some()).unwrap().clone();
        let c = x_beside(&h, h.get_by_label(&w).rect());
        click_at(&mut h, c);
        guicommon::settle(&mut h);
    }
    let top_none = status_top(&h);
    // Five messages, the last an error: one line for all of them.
    for k in 1..=5 {
        let m =
            if k == 5 { state::Message::error(format!("note {k}")) } else { state::Message::info(format!("note {k}")) };
        h.state_mut().send(state::Command::Notify(m));
    }
    guicommon::settle(&mut h);
    let m5 = h.get_by_label("note 5").rect();
    assert!(m5.height() < 1.5 * line_h, "one line: {m5:?}");
    h.get_by_label("4 more");
    assert!(h.query_by_label("note 4").is_none(), "older messages are behind '4 more'");
    let top_five = status_top(&h);
    assert!(
        top_none - top_five < 1.5 * line_h + 8.0,
        "five messages took {:.0} px of the plots' height",
        top_none - top_five
    );
    // Its x dismisses the newest; the one before shows.
    let c = x_beside(&h, m5);
    click_at(&mut h, c);
    guicommon::settle(&mut h);
    assert!(h.query_by_label("note 5").is_none());
    h.get_by_label("note 4");
    h.get_by_label("3 more");
}

/// Issue 12 item 13 ("→" drawn as a missing-glyph box): every text the workbench shows, in every view,
/// on the demo, a session with mocap and the x-io file (irregular timestamps, resampled), has a glyph for
/// each character in egui's fonts.
#[test]
fn every_text_shown_has_its_glyphs() {
    let x_io = || {
        let mut app = Workbench::new(Persisted::default());
        app.open(load::Request::Path(guicommon::repo("tests/data/xio/short_walk.csv")));
        app.wait_for_background();
        app
    };
    for (name, app) in [("demo", demo_app(30.0)), ("P01 NW", guicommon::p01("NW")), ("x-io", x_io())] {
        let mut h = guicommon::harness(app);
        guicommon::settle(&mut h);
        for v in View::ALL {
            h.get_by_label(v.label()).click();
            guicommon::settle(&mut h);
            let texts: Vec<String> = h
                .query_all_by_role(Role::Label)
                .chain(h.query_all_by_role(Role::Button))
                .filter_map(|n| n.accesskit_node().label())
                .collect();
            assert!(texts.len() > 10, "{name}, {}: {} texts", v.label(), texts.len());
            let mut missing = Vec::new();
            h.ctx.fonts_mut(|f| {
                // The check itself: the arrow of the old resampling note has no glyph in egui's fonts.
                assert!(!f.has_glyphs(&egui::FontId::proportional(14.0), "392.45 Hz → 392.45 Hz"));
                for t in &texts {
                    let ok = f.has_glyphs(&egui::FontId::proportional(14.0), t)
                        || f.has_glyphs(&egui::FontId::monospace(14.0), t);
                    if !ok {
                        missing.push(t.clone());
                    }
                }
            });
            assert!(missing.is_empty(), "{name}, {}: characters without a glyph in {missing:?}", v.label());
        }
        // The resampling note of the x-io file names no arrow and no no-op.
        if name == "x-io" {
            let s = &h.state().core.state;
            let all: Vec<&String> = s.results.warnings.iter().chain(s.messages.iter().map(|m| &m.text)).collect();
            assert!(all.iter().all(|t| !t.contains('→')), "{all:?}");
        }
    }
}

/// The PDP heading-change correction's checkbox reaches the estimator: on P01's walk with the corrected
/// PDP (the foot point 0.19 m ahead of the heel), ticking it moves the PDP FPAs of the strides whose
/// heading changes, and only the PDP's.
#[test]
fn the_heading_change_correction_checkbox_changes_the_pdp() {
    let mut h = guicommon::harness_sized(guicommon::p01("NW"), 1400.0, 3000.0);
    guicommon::settle(&mut h);
    let side = h.get_by_label(View::Signals.label()).rect().left();
    let tick = |h: &mut egui_kittest::Harness<'_, Workbench>, label: &str| {
        let row = panel_label(h, label, side).unwrap().rect();
        beside(h, row, Role::CheckBox, side).unwrap().click();
        guicommon::settle(h);
    };
    let fpas = |h: &egui_kittest::Harness<'_, Workbench>| -> Vec<(Option<f64>, Option<f64>)> {
        let e = h.state().core.state.results.estimate.as_ref().unwrap();
        e.strides.iter().map(|st| (st.fpa_pdp_deg, st.fpa_traj_deg)).collect()
    };
    tick(&mut h, "corrected PDP");
    let p = &h.state().core.state.params.pdp;
    assert!(p.lever_arm_correction && !p.heading_change_correction);
    let before = fpas(&h);
    tick(&mut h, "PDP heading-change correction");
    assert!(h.state().core.state.params.pdp.heading_change_correction);
    let after = fpas(&h);
    assert_eq!(before.len(), after.len());
    let moved = before
        .iter()
        .zip(&after)
        .filter(|(a, b)| matches!((a.0, b.0), (Some(x), Some(y)) if (x - y).abs() > 1e-6))
        .count();
    assert!(moved * 2 > before.len(), "{moved} of {} PDP FPAs moved", before.len());
    assert!(before.iter().zip(&after).all(|(a, b)| a.1 == b.1), "the trajectory FPAs stay");
}
