//! The workbench core's commands applied without any UI (no feature needed).

use fpalab::workbench::load;
use fpalab::workbench::state::{self, apply, recompute, AppState, Command};

fn loaded(duration_s: f64) -> AppState {
    let mut s = AppState::default();
    let d = load::demo_dataset(duration_s);
    let e = apply(&mut s, Command::Opened { path: None, source: state::Source::Demo, dataset: Some(Box::new(d)) });
    assert!(e.recompute());
    recompute(&mut s);
    s
}

#[test]
fn demo_fpa_close_to_truth() {
    let s = loaded(60.0);
    let est = s.results.estimate.as_ref().unwrap();
    let refs = s.dataset.as_ref().unwrap().reference.clone().unwrap();
    let mut n = 0;
    let mut worst = (0.0f64, 0.0f64);
    for st in est.strides.iter().filter(|st| st.is_clean()) {
        let r = state::reference_for(&refs, st).expect("every demo stride has a reference");
        let truth = r.fpa_deg.unwrap();
        let pdp = st.fpa_pdp_deg.unwrap();
        let traj = st.fpa_traj_deg.unwrap();
        worst.0 = f64::max(worst.0, (traj - truth).abs());
        worst.1 = f64::max(worst.1, (pdp - truth).abs());
        n += 1;
    }
    eprintln!("{n} clean strides, worst |traj − truth| {:.4}°, |pdp − truth| {:.4}°", worst.0, worst.1);
    // The demo (src/workbench/demo.rs) is exact but for white noise of ±0.05 m/s² and ±0.005 rad/s on a
    // fixed orientation: the foot moves along its FPA direction with no lever arm and no yaw change, so
    // both methods should see the true direction. Measured: worst 0.12° (trajectory, the velocity-drift
    // correction acting on the integrated noise) and 0.05° (PDP) over 51 strides. Bound 0.3° for both, a
    // tenth of the earlier 2°/3°: a real error (a frame, a sign, a stride boundary) costs degrees.
    assert!(worst.0 < 0.3, "trajectory off the demo's true FPA by {}°", worst.0);
    assert!(worst.1 < 0.3, "PDP off the demo's true FPA by {}°", worst.1);
    // 60 s: 2 s still lead-in, then 52 strides of 1.1 s; the first and the last cannot be complete.
    assert!(n >= 48, "{n} clean strides");
}

#[test]
fn param_change_recomputes_and_selection_follows_time() {
    let mut s = loaded(60.0);
    apply(&mut s, Command::Select(Some(10)));
    let t = state::selected_stride(&s).map(|st| st.t_start_s).unwrap();
    let mut p = s.params.clone();
    p.pdp.hanning_span_s = 0.3;
    let e = apply(&mut s, Command::SetParams(p));
    assert!(e.recompute());
    let g = s.generation;
    recompute(&mut s);
    assert_eq!(s.generation, g + 1);
    let t2 = state::selected_stride(&s).map(|st| st.t_start_s).unwrap();
    assert!((t - t2).abs() < 0.2, "selection kept: {t} vs {t2}");
    // A validation-only change does not re-run the estimator.
    let mut p = s.params.clone();
    p.validation.drift_bin_s = 20.0;
    let e = apply(&mut s, Command::SetParams(p));
    assert!(!e.recompute() && e.revalidate());
}

#[test]
fn invalid_params_keep_old_results_and_say_why() {
    let mut s = loaded(30.0);
    let n = state::stride_count(&s);
    let mut p = s.params.clone();
    p.stance.acc_norm_max_mps2 = 1.0; // below the minimum
    apply(&mut s, Command::SetParams(p));
    recompute(&mut s);
    assert_eq!(state::stride_count(&s), n);
    assert!(s.results.error.as_deref().unwrap().contains("stance.acc_norm_max_mps2"));
    apply(&mut s, Command::ResetParam("stance.acc_norm_max_mps2"));
    recompute(&mut s);
    assert!(s.results.error.is_none());
}

#[test]
fn next_prev_clamp_and_recent_list_dedups() {
    let mut s = loaded(30.0);
    let n = state::stride_count(&s);
    apply(&mut s, Command::SelectPrev);
    assert_eq!(s.selected, Some(n - 1));
    apply(&mut s, Command::SelectNext);
    assert_eq!(s.selected, Some(n - 1));
    apply(&mut s, Command::Select(Some(0)));
    apply(&mut s, Command::SelectPrev);
    assert_eq!(s.selected, Some(0));
    apply(&mut s, Command::Select(Some(n + 5)));
    assert_eq!(s.selected, None);
    for p in ["a", "b", "a"] {
        apply(&mut s, Command::Opened { path: Some(p.into()), source: state::Source::Nothing, dataset: None });
    }
    assert_eq!(s.recent, vec![std::path::PathBuf::from("a"), "b".into()]);
}

#[test]
fn pinned_a_and_current_b_differ_after_a_threshold_change() {
    let mut s = loaded(60.0);
    let n0 = state::stride_count(&s);
    apply(&mut s, Command::PinA);
    let a = s.pinned.clone().expect("pinned");
    assert_eq!(a.estimate.as_ref().unwrap().strides.len(), n0);
    // B: a minimum stance longer than the demo's 0.6 s stances leaves fewer strides; A keeps its own.
    let mut p = s.params.clone();
    p.stance.min_duration_s = 0.7;
    apply(&mut s, Command::SetParams(p));
    recompute(&mut s);
    let nb = state::stride_count(&s);
    let na = s.pinned.as_ref().unwrap().estimate.as_ref().unwrap().strides.len();
    assert_eq!(na, n0);
    assert!(nb < na, "B {nb} vs A {na}");
    let diff = fpalab::workbench::derived::param_differences(&a.params, &s.params);
    assert_eq!(diff.len(), 1, "{diff:?}");
    assert!(diff[0].starts_with("stance.min_duration_s"), "{diff:?}");
    // Statistics rows of A and B (the demo's truth is the reference) differ in n.
    let rows = |e: &fpalab::estimate::Estimate| fpalab::workbench::derived::live_summary(&s, e);
    let ra = rows(s.pinned.as_ref().unwrap().estimate.as_ref().unwrap());
    let rb = rows(s.results.estimate.as_ref().unwrap());
    assert!(!ra.is_empty());
    assert_ne!(ra.first().map(|r| r.n_steps), rb.first().map(|r| r.n_steps));
    // Restore A brings back A's parameters and count; Unpin ends the comparison.
    let e = apply(&mut s, Command::RestoreA);
    assert!(e.recompute());
    recompute(&mut s);
    assert_eq!(state::stride_count(&s), n0);
    apply(&mut s, Command::UnpinA);
    assert!(s.pinned.is_none());
}

#[test]
fn pinned_a_is_re_estimated_on_another_trial() {
    let mut s = loaded(30.0);
    apply(&mut s, Command::PinA);
    let na = s.pinned.as_ref().unwrap().estimate.as_ref().unwrap().strides.len();
    let d = load::demo_dataset(60.0);
    apply(&mut s, Command::TrialLoaded(Box::new(d)));
    recompute(&mut s);
    let na2 = s.pinned.as_ref().unwrap().estimate.as_ref().unwrap().strides.len();
    assert!(na2 > na, "A on the 60 s trial ({na2}) vs the 30 s one ({na})");
    assert_eq!(na2, state::stride_count(&s), "same parameters, same trial");
}
