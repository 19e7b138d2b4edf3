//! The drift-curve and statistics views, the parameter-set menu, the single-file fixture yaw and the DOT
//! Server sensor picker, driven through AccessKit queries (egui_kittest, no GPU) on the bundled sample
//! session P01 (simulated, with mocap), the gaitmap raw file and a two-sensor DOT Server file.
#![cfg(feature = "gui")]

mod guicommon;

use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT, Queryable};
use fpalab::gui::state::{self, Command, View};
use fpalab::gui::{load, Persisted, Workbench};
use fpalab::model::Condition;
use fpalab::params::CalibrationMode;
use fpalab::workbench::derived;
use guicommon::{p01, repo};

fn view(h: &mut egui_kittest::Harness<'_, Workbench>, v: View) {
    h.get_by_label(v.label()).click();
    guicommon::settle(h);
    assert_eq!(h.state().core.state.view, v);
}

#[test]
fn drift_curve_marks_the_trials_condition_changes_and_fits_each_condition() {
    let app = p01("10MIN");
    let s = &app.core.state;
    assert_eq!(s.dataset.as_ref().unwrap().condition, Condition::Mixed);
    // The change lines are the validation's condition changes of this trial, not jumps in the optical FPA.
    let v = app.core.stats.validation.clone().unwrap();
    let report = v.trials.iter().find(|t| t.trial == "10MIN").unwrap();
    assert_eq!(s.condition_changes_s, report.change_times_s);
    assert_eq!(s.condition_changes_s.len(), 2, "three conditions in the 10-minute trial: {:?}", report.change_times_s);
    let e = s.results.estimate.clone().unwrap();
    let d = derived::trial_drift_of(s, &e);
    // A trend per method and condition segment, each through enough bins, inside its segment.
    assert_eq!(d.trends.len(), 6, "{:?} {:?}", d.trends, d.notes);
    let mut edges = vec![f64::NEG_INFINITY];
    edges.extend(&s.condition_changes_s);
    edges.push(f64::INFINITY);
    for t in &d.trends {
        assert!(t.n_bins >= derived::MIN_TREND_BINS, "{t:?}");
        assert!(edges.windows(2).any(|w| t.t0_s >= w[0] - 1e-9 && t.t1_s <= w[1] + 1e-9), "{t:?} crosses a change");
    }
    let bins0 = d.bins.clone();
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    view(&mut h, View::Drift);
    // One legend entry per series: the curve, its bins and its three trends share one; the two change
    // lines share one.
    for name in ["PDP", "trajectory", "condition change"] {
        let n = h.query_all_by_role_and_label(Role::CheckBox, name).count();
        assert_eq!(n, 1, "legend entries named {name}");
    }
    let t0 = &d.trends[0];
    h.get_by_label_contains(&format!("PDP {:.0}–{:.0} s: {:+.4} °/s", t0.t0_s, t0.t1_s, t0.slope_deg_per_s));
    // It follows the parameters: another PDP window changes the PDP bins at once.
    let mut p = h.state().core.state.params.clone();
    p.pdp.hanning_span_s = 0.3;
    h.state_mut().send(Command::SetParams(p));
    guicommon::settle(&mut h);
    let s = &h.state().core.state;
    let d1 = derived::trial_drift_of(s, s.results.estimate.as_ref().unwrap());
    assert_ne!(derived::drift_points(&d1.bins, "pdp"), derived::drift_points(&bins0, "pdp"));
    // Exported like the other views, with the change lines and the per-condition trends.
    let dir = tempfile::tempdir().unwrap();
    h.state_mut().export_dir = Some(dir.path().to_path_buf());
    h.get_by_label("Export view").click();
    guicommon::settle(&mut h);
    let svg = std::fs::read_to_string(dir.path().join("P01_10MIN_drift-curve.svg")).unwrap();
    assert!(svg.contains("condition change") && svg.contains("PDP trend per condition"));
    assert!(dir.path().join("P01_10MIN_drift-curve.png").exists());
}

#[test]
fn a_single_condition_trial_has_no_change_lines_and_offers_the_ten_minute_trial() {
    let mut h = guicommon::harness(p01("NW"));
    guicommon::settle(&mut h);
    assert!(h.state().core.state.condition_changes_s.is_empty());
    view(&mut h, View::Drift);
    assert_eq!(h.query_all_by_role_and_label(Role::CheckBox, "condition change").count(), 0);
    h.get_by_label_contains("meant for the 10-minute trial");
    h.get_by_label("open 10MIN").click();
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.dataset.as_ref().unwrap().trial, "10MIN");
    assert_eq!(h.state().core.state.condition_changes_s.len(), 2);
}

#[test]
fn statistics_are_table_10_1_with_validates_numbers_and_cells() {
    let app = p01("NW");
    let s = &app.core.state;
    let e = s.results.estimate.clone().unwrap();
    let v = app.core.stats.validation.clone().unwrap();
    // The live rows of the trial are `validate`'s rows of the same strides: same n, same numbers (the
    // live table used to leave out every flagged stride, `validate` only across-gap / invalid samples).
    let cal = s.params.calibration.as_str();
    let trial_steps: Vec<_> = v.steps.iter().filter(|r| r.trial == "NW" && r.calibration == cal).cloned().collect();
    let want = derived::trial_summary(&trial_steps);
    let live = derived::live_summary(s, &e);
    assert!(!live.is_empty());
    let key = |r: &fpalab::validate::summary::SummaryRow| (r.method.clone(), r.condition.clone(), r.n_steps);
    assert_eq!(live.iter().map(key).collect::<Vec<_>>(), want.iter().map(key).collect::<Vec<_>>());
    for (a, b) in live.iter().zip(&want) {
        assert!((a.mean_diff_deg - b.mean_diff_deg).abs() < 1e-12 && (a.rmse_deg - b.rmse_deg).abs() < 1e-12);
    }
    // The session table's cells are the ones `stats.txt` prints (one computation, validate::table).
    let validation = fpalab::validate::finish(vec![(*v).clone()], &s.params);
    let txt = fpalab::validate::report::stats_text(&validation);
    let blocks = fpalab::validate::table::table_10_1(&app.core.stats.summary);
    assert!(blocks.len() >= 3, "optical, dynamic, fixture");
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    view(&mut h, View::Statistics);
    // A block per calibration, in the trial's live table and in the session's.
    assert_eq!(h.query_all_by_label("Dynamic Calibration Method").count(), 2);
    h.get_by_label_contains("walking = natural, toe-in and toe-out pooled");
    let row = &blocks[1].rows[0];
    let cells = row.cells();
    assert!(txt.contains(&cells[0]) && txt.contains(&cells[2]), "{txt}");
    let line = txt.lines().find(|l| l.contains(&cells[0]) && l.contains(&cells[2]) && l.contains(&cells[3]));
    assert!(line.is_some(), "a stats.txt line with {cells:?}");
    for c in &cells[2..] {
        assert!(h.query_all_by_label(c).next().is_some(), "cell {c} shown");
    }
}

#[test]
fn without_an_optical_reference_the_statistics_give_imu_only_figures() {
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Path(repo("tests/data/gaitmap/imu_sample.csv")));
    app.wait_for_background();
    let s = &app.core.state;
    let e = s.results.estimate.clone().unwrap();
    let rows = derived::imu_only_summary(s, &e);
    let clean = e.strides.iter().filter(|st| st.flags.is_empty() && st.fpa_pdp_deg.is_some()).count();
    assert_eq!(rows[0].method, "pdp");
    assert_eq!(rows[0].n, clean);
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    view(&mut h, View::Statistics);
    h.get_by_label_contains("IMU only");
    assert!(h.query_all_by_label(&rows[0].n.to_string()).next().is_some());
    assert!(h.query_all_by_label(&format!("{:.2}", rows[0].mean_deg)).next().is_some());
    assert!(h.query_by_label_contains("load a session with mocap").is_none());
}

#[test]
fn invalid_parameters_keep_the_last_validation_and_say_so() {
    let mut h = guicommon::harness(p01("NW"));
    guicommon::settle(&mut h);
    let before = h.state().core.stats.validation.clone().unwrap();
    let hash0 = h.state().core.stats.params_hash.clone();
    assert_eq!(hash0, h.state().core.state.params.hash_hex());
    let mut p = h.state().core.state.params.clone();
    p.pdp.hanning_span_s = 0.0;
    h.state_mut().send(Command::SetParams(p));
    assert!(h.state().core.stats.job.is_none(), "no validation starts on invalid parameters");
    guicommon::settle(&mut h);
    let after = h.state().core.stats.validation.clone().unwrap();
    assert!(std::sync::Arc::ptr_eq(&before, &after), "the last valid validation stays");
    h.get_by_label("last valid results");
    view(&mut h, View::Statistics);
    h.get_by_label_contains(&format!("The tables show the last valid results (parameters {hash0}"));
    // Fixed: it runs again.
    h.get_by_label("reset all").click();
    guicommon::settle(&mut h);
    assert!(!std::sync::Arc::ptr_eq(&before, h.state().core.stats.validation.as_ref().unwrap()));
    h.get_by_label("up to date");
}

#[test]
fn points_keep_their_colour_while_a_new_validation_is_pending() {
    let app = p01("NW");
    let n_excluded = |s: &state::AppState| derived::per_stride_reference(s).1.iter().filter(|x| x.is_some()).count();
    let before = n_excluded(&app.core.state);
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    // The walking calibration is not in the validation made before (optical, dynamic, fixture): until the
    // new one arrives the strides keep the reference they had instead of all turning "no optical stride".
    // #12 item 13: the status bar's items keep their place when "recomputing" appears.
    let strides_at = |h: &egui_kittest::Harness<'_, Workbench>| {
        h.get_by_label(&format!("strides: {}", state::stride_count(&h.state().core.state))).rect().left()
    };
    let x0 = strides_at(&h);
    h.get_by_label("up to date");
    let mut p = h.state().core.state.params.clone();
    p.calibration = CalibrationMode::Walking;
    h.state_mut().send(Command::SetParams(p));
    assert!(h.state().core.stats.job.is_some());
    h.run_steps(2);
    h.get_by_label("recomputing");
    assert_eq!(strides_at(&h), x0, "the stride count moved when 'recomputing' appeared");
    let s = &h.state().core.state;
    assert!(s.reference_pending);
    let (_, exc) = derived::per_stride_reference(s);
    assert!(exc.iter().flatten().all(|x| !x.contains("no optical stride")), "{exc:?}");
    assert!(n_excluded(s) <= before + 2, "{} excluded while pending, {before} before", n_excluded(s));
    guicommon::settle(&mut h);
    let s = &h.state().core.state;
    assert!(!s.reference_pending);
    assert!(s.dataset.as_ref().unwrap().reference.as_ref().is_some_and(|r| r.iter().any(|r| r.fpa_deg.is_some())));
}

#[test]
fn a_parameter_set_applies_from_the_menu_and_keeps_the_run_choices() {
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Demo { duration_s: 30.0 });
    app.wait_for_load();
    app.core.state.params.calibration = CalibrationMode::Walking;
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    let shown =
        |h: &egui_kittest::Harness<'_, Workbench>| h.get_by_role_and_label(Role::ComboBox, "parameter set").value();
    assert_eq!(shown(&h).as_deref(), Some("heijs2023"));
    for name in ["fpalab", "tan2021"] {
        h.get_by_role_and_label(Role::ComboBox, "parameter set").click();
        h.run();
        h.get_by_label(name).click();
        guicommon::settle(&mut h);
        let p = &h.state().core.state.params;
        assert_eq!(p.preset_name(), Some(name));
        assert_eq!(p.calibration, CalibrationMode::Walking, "the calibration chosen stays");
        assert_eq!(shown(&h).as_deref(), Some(name));
    }
    assert_eq!(h.state().core.state.params.pdp.hanning_span_s, 0.29);
    // An edit makes it "custom".
    let mut p = h.state().core.state.params.clone();
    p.stance.gyr_norm_max_dps = 77.0;
    h.state_mut().send(Command::SetParams(p));
    guicommon::settle(&mut h);
    assert_eq!(shown(&h).as_deref(), Some("custom"));
    // The fpalab set's corrected PDP has its own control.
    h.get_by_role_and_label(Role::ComboBox, "parameter set").click();
    h.run();
    h.get_by_label("fpalab").click();
    guicommon::settle(&mut h);
    assert_eq!(
        h.get_by_label("at the metatarsal heads").accesskit_node().toggled(),
        Some(egui::accesskit::Toggled::True)
    );
}

#[test]
fn a_single_files_fixture_yaw_is_set_in_the_panel_and_used() {
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Path(repo("tests/data/gaitmap/imu_sample.csv")));
    app.wait_for_load();
    let mut p = app.core.state.params.clone();
    p.calibration = CalibrationMode::Fixture;
    app.send(Command::SetParams(p));
    let traj = |s: &state::AppState| -> Vec<f64> {
        s.results.estimate.as_ref().unwrap().strides.iter().filter_map(|st| st.fpa_traj_deg).collect()
    };
    let fpa0 = traj(&app.core.state);
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    let shown =
        |h: &egui_kittest::Harness<'_, Workbench>| h.get_by_role_and_label(Role::ComboBox, "calibration").value();
    assert_eq!(shown(&h).as_deref(), Some("fixture (yaw 0.0°, tilt from a still period)"));
    h.get_by_role_and_label(Role::SpinButton, "fixture yaw").click();
    h.run();
    for c in "10".chars() {
        h.event(egui::Event::Text(c.to_string()));
        h.run();
    }
    h.key_press(egui::Key::Enter);
    guicommon::settle(&mut h);
    let s = &h.state().core.state;
    assert_eq!(s.fixture_yaw_deg, 10.0);
    assert!(
        s.results.warnings.iter().any(|w| w.contains("fixture calibration (yaw 10.0°)")),
        "{:?}",
        s.results.warnings
    );
    assert_eq!(shown(&h).as_deref(), Some("fixture (yaw 10.0°, tilt from a still period)"));
    // A yaw of the sensor in the foot turns every stride's FPA by about that much.
    let fpa1 = traj(&h.state().core.state);
    assert_eq!(fpa0.len(), fpa1.len());
    let shift: Vec<f64> = fpa0.iter().zip(&fpa1).map(|(a, b)| (b - a).abs()).collect();
    let mean = shift.iter().sum::<f64>() / shift.len() as f64;
    assert!((mean - 10.0).abs() < 1.0, "mean |ΔFPA| {mean}°");
}

#[test]
fn a_dot_server_file_with_two_sensors_asks_which_and_switches() {
    let path = repo("tests/data/dot_server/two_sensors_extended_quaternion.csv");
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Path(path.clone()));
    app.wait_for_load();
    // Nothing is loaded until a sensor is chosen; both are listed.
    assert!(app.core.state.dataset.is_none());
    assert_eq!(app.core.state.imu_sensors.len(), 2);
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    h.get_by_label_contains("2 sensors in this file: choose");
    h.get_by_role_and_label(Role::ComboBox, "sensor").click();
    h.run();
    h.get_by_label_contains("D4:22:CD:00:06:1A").click();
    guicommon::settle(&mut h);
    let s = &h.state().core.state;
    assert_eq!(s.imu_sensor.as_deref(), Some("D4:22:CD:00:06:1A"));
    let d = s.dataset.as_ref().expect("the chosen sensor is open");
    assert!(d.label.contains("sensor D4:22:CD:00:06:1A"), "{}", d.label);
    assert_eq!(d.signals.time_s.len(), 110);
    assert_eq!(h.get_by_role_and_label(Role::ComboBox, "sensor").value().as_deref(), Some("D4:22:CD:00:06:1A"));
    // Switch to the other one.
    h.get_by_role_and_label(Role::ComboBox, "sensor").click();
    h.run();
    h.get_by_label_contains("D4:22:CD:00:05:E2").click();
    guicommon::settle(&mut h);
    let s = &h.state().core.state;
    assert_eq!(s.imu_sensor.as_deref(), Some("D4:22:CD:00:05:E2"));
    assert_eq!(s.imu_sensors.len(), 2);
    assert!(s.dataset.as_ref().unwrap().signals.time_s.len() >= 120);
}

/// #12 item 12, small windows: at 1100 × 700 the drift view's trend lines wrap inside the window (a grid of
/// three condition segments ran past the right edge and pushed the plot out with it), and in the all-views
/// grid the step inspector's "next" button lies inside its cell and works.
#[test]
fn at_1100_by_700_the_drift_trends_and_the_inspector_buttons_stay_inside() {
    let app = p01("10MIN");
    let n = state::stride_count(&app.core.state);
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1100.0, 700.0))
        .build_ui_state(|ui, app: &mut Workbench| app.ui(ui), app);
    guicommon::settle(&mut h);
    // #12 item 6 on a fixed input: most of the 10-minute trial's strides are left out of the statistics
    // (turns and the walkway), and the banner says how many, with the reasons counted, in a line that fits.
    let st = &h.state().core.state;
    let exc = derived::statistics_exclusions(st, st.results.estimate.as_ref().unwrap());
    let n_excl = exc.iter().filter(|x| !x.is_empty()).count();
    assert!(2 * n_excl > n, "{n_excl} of {n} left out: the banner's case");
    let head = format!("{n_excl} of {n} strides are left out of the statistics");
    assert!(h.get_by_label(&head).rect().right() <= 1100.0);
    h.get_by_label_contains("turning");
    view(&mut h, View::Drift);
    let window = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1100.0, 700.0));
    let trends: Vec<_> = h.query_all_by_label_contains(" s: ").collect();
    assert!(trends.len() >= 6, "three segments × two methods: {} trend labels", trends.len());
    for t in &trends {
        assert!(
            window.contains_rect(t.rect()),
            "{:?} at {:?} runs off the window",
            t.accesskit_node().label(),
            t.rect()
        );
    }
    drop(trends);
    h.state_mut().send(Command::SetDashboard(true));
    guicommon::settle(&mut h);
    let next = h.get_by_label("next >");
    // The cell's title (below the tab of the same name).
    let cell =
        h.query_all_by_label("Step inspector").map(|n| n.rect()).max_by(|a, b| a.top().total_cmp(&b.top())).unwrap();
    let r = next.rect();
    assert!(window.contains_rect(r), "next at {r:?}");
    // In the inspector's cell: right of its title's left edge, within the grid's last column.
    assert!(r.left() >= cell.left() && r.right() <= 1100.0, "next at {r:?}, cell title at {cell:?}");
    h.get_by_label(&format!("0 / {n}"));
    next.click();
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.selected, Some(1));
    h.get_by_label(&format!("1 / {n}"));
}

/// Type `text` into the number field labelled `label` (click, one key event per character, Enter).
fn type_number(h: &mut egui_kittest::Harness<'_, Workbench>, label: &str, text: &str) {
    h.get_by_role_and_label(Role::SpinButton, label).click();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run();
    for c in text.chars() {
        h.event(egui::Event::Text(c.to_string()));
        h.run();
    }
    h.key_press(egui::Key::Enter);
    guicommon::settle(h);
}

/// #17's feedback lane under the per-step plot: it shows the core's lane (fired of given, wrong of the
/// judged cues against the demo's truth), and its controls (band, rule, FPA method, gating) change the
/// setting the core computes it with; an inverted band is refused with a message; the toggle hides it.
#[test]
fn the_feedback_lane_shows_the_cores_counts_and_its_controls_change_them() {
    use fpalab::stream::feedback::FeedbackRule;
    use fpalab::workbench::feedback::{feedback_lane, FeedbackSetting};
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Demo { duration_s: 90.0 });
    app.wait_for_background();
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    view(&mut h, View::Steps);
    let lane = |h: &egui_kittest::Harness<'_, Workbench>| feedback_lane(&h.state().core.state).expect("a lane");
    let shows = |h: &egui_kittest::Harness<'_, Workbench>| {
        let l = lane(h);
        assert!(l.judged, "the demo's truth is its reference");
        h.get_by_label_contains(&fpalab::gui::feedback::summary_text(&l));
        l
    };
    let l0 = shows(&h);
    assert_eq!(l0.setting, FeedbackSetting::default());
    assert!(l0.summary.fired > 0 && l0.summary.fired_compared > 0, "{:?}", l0.summary);
    h.get_by_label_contains(&format!("fired {} of {} given", l0.summary.fired, l0.summary.given));
    h.get_by_label_contains(&format!("wrong {} of {} judged", l0.summary.wrong, l0.summary.fired_compared));
    // A band that holds every FPA: nothing fires.
    type_number(&mut h, "band", "-60");
    type_number(&mut h, "to", "60");
    assert_eq!(h.state().core.state.feedback.band_deg, [-60.0, 60.0]);
    let l1 = shows(&h);
    assert_eq!(l1.summary.fired, 0);
    h.get_by_label_contains(&format!("fired 0 of {} given", l1.summary.given));
    // An inverted band is refused, with a message; the setting stays.
    type_number(&mut h, "band", "70");
    assert_eq!(h.state().core.state.feedback.band_deg, [-60.0, 60.0]);
    h.get_by_label_contains("the low end must be below the high end");
    // Rule, method, gating.
    h.get_by_role_and_label(Role::ComboBox, "rule").click();
    h.run();
    h.get_by_label("last stride").click();
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.feedback.rule, FeedbackRule::LastStride);
    h.get_by_role_and_label(Role::ComboBox, "FPA method").click();
    h.run();
    // The dropdown's entry (the plot legend has a "PDP" too, a check box).
    h.query_all_by_label("PDP").find(|n| n.accesskit_node().role() != Role::CheckBox).unwrap().click();
    guicommon::settle(&mut h);
    assert!(!h.state().core.state.feedback.trajectory);
    h.get_by_label("gate on turns").click();
    guicommon::settle(&mut h);
    assert!(!h.state().core.state.feedback.gating);
    let l2 = shows(&h);
    assert_eq!(l2.summary.gated, 0);
    // Back to the defaults; the toggle hides the controls and keeps the summary.
    h.get_by_label("defaults").click();
    guicommon::settle(&mut h);
    assert_eq!(h.state().core.state.feedback, FeedbackSetting::default());
    shows(&h);
    h.get_by_label("Feedback lane").click();
    guicommon::settle(&mut h);
    assert!(h.query_by_label("gate on turns").is_none());
    shows(&h);
}

/// #11 in the workbench: a recording whose sensor axes are not along the foot (the demo walk with the
/// sensor turned to +X up, +Z lateral, as a DOT in the PC-SDK's orientation) under the fixture calibration
/// (sensor +x taken as forward) gives a result that cannot be trusted: a banner over the views says so and
/// names the likely cause and the fix; with the walking calibration (which finds the mount) it goes away.
#[test]
fn an_implausible_result_gets_a_banner_naming_the_cause() {
    use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
    let mut d = fpalab::workbench::load::demo_dataset(60.0);
    // Columns: the sensor axes in the foot frame F (the demo's sensor is aligned with F).
    let mount = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[Vector3::z(), Vector3::x(), Vector3::y()]));
    let r_new_old = mount.inverse(); // S → S'
    let q = UnitQuaternion::from_rotation_matrix(&mount); // S' → S
    let mut sig = (*d.signals).clone();
    sig.acc_s_mps2 = sig.acc_s_mps2.iter().map(|a| r_new_old * a).collect();
    sig.gyr_s_radps = sig.gyr_s_radps.iter().map(|w| r_new_old * w).collect();
    sig.quat_ls = sig.quat_ls.iter().map(|ql| ql * q).collect();
    d.signals = std::sync::Arc::new(sig);
    let mut app = Workbench::new(Persisted::default());
    app.core.state.params.calibration = CalibrationMode::Fixture;
    app.send(Command::TrialLoaded(Box::new(d)));
    app.wait_for_background();
    let w: Vec<String> =
        app.core.state.results.warnings.iter().filter(|w| w.starts_with("plausibility:")).cloned().collect();
    assert!(w.iter().any(|w| w.contains("sensor's +x")), "{:?}", app.core.state.results.warnings);
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    // Over the views, whichever is shown, with the cause and the remedy in the text.
    for v in [View::Steps, View::Statistics] {
        view(&mut h, v);
        h.get_by_label("Results may not be trusted");
        h.get_by_label_contains("sensor's +x");
        h.get_by_label_contains("--calibration walking");
    }
    // The walking calibration finds the mount: no warning, no banner.
    let mut p = h.state().core.state.params.clone();
    p.calibration = CalibrationMode::Walking;
    h.state_mut().send(Command::SetParams(p));
    guicommon::settle(&mut h);
    let s = &h.state().core.state;
    assert!(s.results.warnings.iter().all(|w| !w.starts_with("plausibility:")), "{:?}", s.results.warnings);
    assert!(h.query_by_label("Results may not be trusted").is_none());
}

/// #12 item 8: the Bland–Altman table's last column (the 95 % limits of agreement) is not cut under the
/// vertical scroll bar: scrolled into view, each cell of it ends left of the space the bar takes, in the
/// Statistics view at 1600 × 1000 and 1100 × 700 and in the all-views grid at 1100 × 700 (the view now
/// has solid scroll bars beside the content; egui's default floating ones are drawn over it).
#[test]
fn the_limits_of_agreement_column_is_not_under_the_scroll_bar() {
    for (w, hh, grid) in [(1600.0, 1000.0, false), (1100.0, 700.0, false), (1100.0, 700.0, true)] {
        let mut h = guicommon::harness_sized(p01("NW"), w, hh);
        guicommon::settle(&mut h);
        view(&mut h, View::Statistics);
        if grid {
            h.state_mut().send(Command::SetDashboard(true));
            guicommon::settle(&mut h);
        }
        // Scrolled into view, then opened.
        h.get_by_label("R², Bland–Altman limits of agreement").scroll_to_me();
        h.run();
        h.get_by_label("R², Bland–Altman limits of agreement").click();
        guicommon::settle(&mut h);
        let rows = &h.state().core.stats.summary;
        let loa: Vec<String> = rows
            .iter()
            .filter_map(|r| Some(format!("{:.2} to {:.2}", r.ba_loa_low_deg?, r.ba_loa_high_deg?)))
            .collect();
        assert!(loa.len() >= 6, "{} rows with limits of agreement", loa.len());
        // The statistics' right edge (the window's, less the central panel's margin; in the grid the
        // statistics cell is the last column, inside a group frame), less the room of a vertical bar.
        let style = h.ctx.global_style();
        let mut right = w - egui::Frame::central_panel(&style).inner_margin.right as f32;
        if grid {
            right -= 4.0 + style.visuals.widgets.noninteractive.bg_stroke.width;
        }
        right -= egui::style::ScrollStyle::solid().allocated_width();
        // The first, a middle and the last row's cell.
        for text in [&loa[0], &loa[loa.len() / 2], &loa[loa.len() - 1]] {
            h.get_all_by_label(text).next().unwrap().scroll_to_me();
            h.run();
            let r = h.get_all_by_label(text).next().unwrap().rect();
            assert!(r.left() >= 0.0 && r.bottom() <= hh, "{text} at {r:?} is not in view");
            let at = if grid { "all views" } else { "Statistics" };
            assert!(
                r.right() <= right + 0.5,
                "{at} {w}x{hh}: `{text}` ends at {:.1}, under the scroll bar (from {right:.1})",
                r.right()
            );
        }
    }
}
