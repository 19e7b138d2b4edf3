//! The workbench's state and the commands that change it. Pure: no egui, unit-tested without a UI.
//!
//! Every user action becomes a [`Command`]; [`apply`] changes the [`AppState`] and says what has to be
//! recomputed ([`Effect`]). The estimator itself runs in [`recompute`] on the signals already loaded —
//! the library's `estimate::run`, a few milliseconds for a 10-minute trial, so it runs within the frame.

use crate::analysis::{self, CalibrationData};
use crate::estimate::{Estimate, Stride};
use crate::model::{Cohort, Condition, Session, Side};
use crate::params::Params;
use crate::signal::InertialSignals;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// What was opened: a single file, a session, a cohort or the built-in demo.
#[derive(Debug, Clone, Default)]
pub enum Source {
    #[default]
    Nothing,
    Single(PathBuf),
    Session(Box<Session>),
    Cohort(Box<Cohort>),
    Demo,
}

/// One reference (optical) stride: its time span on the IMU clock and its FPA, or why it is excluded.
#[derive(Debug, Clone, PartialEq)]
pub struct RefStride {
    /// Start, s on the IMU clock.
    pub t_start_s: f64,
    /// End, s on the IMU clock.
    pub t_end_s: f64,
    /// Optical FPA, degrees, toe-out positive.
    pub fpa_deg: Option<f64>,
    /// Why the stride is left out of the statistics (turning, gap, range), if it is.
    pub excluded: Option<String>,
}

/// The trial being looked at, with everything the estimator needs (read once, off the UI thread).
#[derive(Debug, Clone)]
pub struct Dataset {
    /// Shown in the title and the tree, e.g. `P03 / toe-out`.
    pub label: String,
    pub participant: String,
    pub trial: String,
    pub imu_path: PathBuf,
    pub condition: Condition,
    /// The instrumented foot from the manifest (a single file defaults to right).
    pub side: Side,
    pub signals: Arc<InertialSignals>,
    /// Calibration inputs of the session; `None` for a single file (the library then levels the sensor
    /// from the first still second).
    pub calibration: Option<Arc<CalibrationData>>,
    /// Reference strides (optical or simulated truth), if any.
    pub reference: Option<Arc<Vec<RefStride>>>,
    /// The session the trial belongs to (validation against mocap runs on it in the background).
    pub session: Option<Arc<Session>>,
    /// Problems met while loading, shown in the message bar.
    pub warnings: Vec<String>,
}

/// Result of the last estimator run.
#[derive(Debug, Clone, Default)]
pub struct Results {
    pub estimate: Option<Arc<Estimate>>,
    /// The estimator's or calibration's error, in words.
    pub error: Option<String>,
    pub warnings: Vec<String>,
    /// Wall time of the last run, ms.
    pub compute_ms: f64,
    /// Hash of the parameter set the results were made with.
    pub params_hash: String,
}

/// The views of the central area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum View {
    #[default]
    Signals,
    Steps,
    Inspector,
    Trajectories,
    Drift,
    Statistics,
}

impl View {
    pub const ALL: [View; 6] =
        [View::Signals, View::Steps, View::Inspector, View::Trajectories, View::Drift, View::Statistics];
    pub fn label(self) -> &'static str {
        match self {
            View::Signals => "Signals",
            View::Steps => "Per-step FPA",
            View::Inspector => "Step inspector",
            View::Trajectories => "3D trajectories",
            View::Drift => "Drift curve",
            View::Statistics => "Statistics",
        }
    }
}

/// A message shown to the user in the app (errors are never only logged).
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    pub error: bool,
    pub text: String,
}

impl Message {
    pub fn error(text: impl Into<String>) -> Self {
        Message { error: true, text: text.into() }
    }
    pub fn info(text: impl Into<String>) -> Self {
        Message { error: false, text: text.into() }
    }
}

/// Everything the UI shows and edits.
#[derive(Debug, Clone, Default)]
pub struct AppState {
    /// The parameter set being edited (what the estimator runs with).
    pub params: Params,
    /// The parameter set as last saved or loaded (the title shows `*` when `params` differs).
    pub saved_params: Params,
    /// The TOML file the parameters were last saved to or loaded from.
    pub params_path: Option<PathBuf>,
    /// Side override; `None` uses the manifest's side.
    pub side_override: Option<Side>,
    pub source: Source,
    pub dataset: Option<Dataset>,
    pub results: Results,
    /// Selected stride (index into `results.estimate.strides`).
    pub selected: Option<usize>,
    pub view: View,
    /// Shared time cursor of the time plots, s.
    pub cursor_s: Option<f64>,
    pub messages: Vec<Message>,
    /// Recently opened paths, newest first (persisted by eframe).
    pub recent: Vec<PathBuf>,
    /// Counts estimator runs (tests and the "recomputing" badge use it).
    pub generation: u64,
}

/// State changes. Built by the UI, applied by [`apply`].
#[derive(Debug, Clone)]
pub enum Command {
    /// Replace the parameter set (the panel edits a copy and sends it).
    SetParams(Params),
    /// Reset one numeric parameter (dotted key) or one of `calibration`, `method`, `heading_reset`, … to its default.
    ResetParam(&'static str),
    ResetAllParams,
    /// Parameters read from a TOML file.
    ParamsLoaded {
        path: PathBuf,
        params: Box<Params>,
    },
    /// Parameters written to a TOML file.
    ParamsSaved(PathBuf),
    SetSide(Option<Side>),
    Select(Option<usize>),
    SelectNext,
    SelectPrev,
    SetView(View),
    SetCursor(Option<f64>),
    /// Something was opened; `dataset` is the first (or only) trial.
    Opened {
        path: Option<PathBuf>,
        source: Source,
        dataset: Option<Box<Dataset>>,
    },
    /// A trial of the open session/cohort was loaded.
    TrialLoaded(Box<Dataset>),
    SetReference(Option<Arc<Vec<RefStride>>>),
    Notify(Message),
    DismissMessage(usize),
}

/// What [`apply`] asks the caller to do next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Effect {
    /// Re-run the estimator ([`recompute`]).
    pub recompute: bool,
    /// Re-run the validation (background).
    pub revalidate: bool,
}

const MAX_RECENT: usize = 8;

/// Apply one command. Pure apart from the state it changes.
pub fn apply(s: &mut AppState, cmd: Command) -> Effect {
    let estimate_changed = Effect { recompute: true, revalidate: true };
    match cmd {
        Command::SetParams(p) => {
            if p == s.params {
                return Effect::default();
            }
            let only_validation = p.stance == s.params.stance
                && p.pdp == s.params.pdp
                && p.trajectory == s.params.trajectory
                && p.orientation == s.params.orientation
                && p.calibration == s.params.calibration
                && p.method == s.params.method
                && p.heading_reset == s.params.heading_reset;
            s.params = p;
            if only_validation {
                Effect { recompute: false, revalidate: true }
            } else {
                estimate_changed
            }
        }
        Command::ResetParam(key) => {
            let d = Params::default();
            let mut p = s.params.clone();
            match key {
                "calibration" => p.calibration = d.calibration,
                "method" => p.method = d.method,
                "heading_reset" => p.heading_reset = d.heading_reset,
                "orientation.source" => p.orientation.source = d.orientation.source,
                "validation.fpa_range_deg" => p.validation.fpa_range_deg = d.validation.fpa_range_deg,
                k => match super::param_spec::spec(k) {
                    Some(spec) => (spec.set)(&mut p, spec.default_value()),
                    None => {
                        s.messages.push(Message::error(format!("unknown parameter `{k}`")));
                        return Effect::default();
                    }
                },
            }
            apply(s, Command::SetParams(p))
        }
        Command::ResetAllParams => apply(s, Command::SetParams(Params::default())),
        Command::ParamsLoaded { path, params } => {
            s.params_path = Some(path.clone());
            s.saved_params = (*params).clone();
            s.messages.push(Message::info(format!("parameters loaded from {}", path.display())));
            let e = apply(s, Command::SetParams(*params));
            Effect { recompute: e.recompute, revalidate: e.revalidate }
        }
        Command::ParamsSaved(path) => {
            s.saved_params = s.params.clone();
            s.messages.push(Message::info(format!("parameters saved to {}", path.display())));
            s.params_path = Some(path);
            Effect::default()
        }
        Command::SetSide(side) => {
            if side == s.side_override {
                return Effect::default();
            }
            s.side_override = side;
            estimate_changed
        }
        Command::Select(k) => {
            s.selected = k.filter(|&k| k < stride_count(s));
            if let Some(st) = selected_stride(s) {
                s.cursor_s = Some(0.5 * (st.t_start_s + st.t_end_s));
            }
            Effect::default()
        }
        Command::SelectNext => {
            let n = stride_count(s);
            if n > 0 {
                let k = s.selected.map_or(0, |k| (k + 1).min(n - 1));
                apply(s, Command::Select(Some(k)));
            }
            Effect::default()
        }
        Command::SelectPrev => {
            let n = stride_count(s);
            if n > 0 {
                let k = s.selected.map_or(n - 1, |k| k.saturating_sub(1));
                apply(s, Command::Select(Some(k)));
            }
            Effect::default()
        }
        Command::SetView(v) => {
            s.view = v;
            Effect::default()
        }
        Command::SetCursor(t) => {
            s.cursor_s = t;
            Effect::default()
        }
        Command::Opened { path, source, dataset } => {
            if let Some(p) = path {
                s.recent.retain(|r| r != &p);
                s.recent.insert(0, p);
                s.recent.truncate(MAX_RECENT);
            }
            s.source = source;
            s.selected = None;
            s.cursor_s = None;
            s.results = Results::default();
            match dataset {
                Some(d) => apply(s, Command::TrialLoaded(d)),
                None => {
                    s.dataset = None;
                    Effect::default()
                }
            }
        }
        Command::TrialLoaded(d) => {
            for w in &d.warnings {
                s.messages.push(Message::info(w.clone()));
            }
            s.dataset = Some(*d);
            s.selected = None;
            s.cursor_s = None;
            estimate_changed
        }
        Command::SetReference(r) => {
            if let Some(d) = &mut s.dataset {
                d.reference = r;
            }
            Effect::default()
        }
        Command::Notify(m) => {
            s.messages.push(m);
            Effect::default()
        }
        Command::DismissMessage(i) => {
            if i < s.messages.len() {
                s.messages.remove(i);
            }
            Effect::default()
        }
    }
}

/// The side the estimator runs with.
pub fn side(s: &AppState) -> Side {
    s.side_override.or(s.dataset.as_ref().map(|d| d.side)).unwrap_or_default()
}

/// Number of strides in the current results.
pub fn stride_count(s: &AppState) -> usize {
    s.results.estimate.as_ref().map_or(0, |e| e.strides.len())
}

/// The selected stride, if any.
pub fn selected_stride(s: &AppState) -> Option<&Stride> {
    s.results.estimate.as_ref()?.strides.get(s.selected?)
}

/// Params differ from what was saved/loaded (the title shows it).
pub fn is_dirty(s: &AppState) -> bool {
    s.params != s.saved_params
}

/// The window title: trial, parameter file, `*` when unsaved.
pub fn title(s: &AppState) -> String {
    let trial = s.dataset.as_ref().map_or("no data".to_string(), |d| d.label.clone());
    let file = s
        .params_path
        .as_ref()
        .and_then(|p| p.file_name())
        .map_or("default parameters".to_string(), |f| f.to_string_lossy().into_owned());
    format!("fpalab — {trial} — {file}{}", if is_dirty(s) { " *" } else { "" })
}

/// Re-run calibration and the estimator on the loaded signals with the current parameters
/// (library calls only: `analysis::calibrate` + `estimate::run`, or `analysis::analyze_signals` for a
/// single file). The selection follows the stride under the old selection's midpoint time.
pub fn recompute(s: &mut AppState) {
    s.generation += 1;
    let Some(d) = &s.dataset else {
        s.results = Results::default();
        return;
    };
    let t0 = Instant::now();
    let side = side(s);
    let old_sel_t = selected_stride(s).map(|st| 0.5 * (st.t_start_s + st.t_end_s));
    let mut warnings = Vec::new();
    let result = match s.params.validate() {
        Err(e) => Err(e.to_string()),
        Ok(()) => match &d.calibration {
            Some(cal) => analysis::calibrate(s.params.calibration, cal, &d.signals, side, &s.params)
                .and_then(|c| {
                    // Reuse the previous estimate's buffers when no view still holds it (no allocation).
                    let old = s.results.estimate.take();
                    let (mut buf, kept) = match old.map(Arc::try_unwrap) {
                        Some(Ok(e)) => (e, None),
                        Some(Err(shared)) => (Estimate::empty(), Some(shared)),
                        None => (Estimate::empty(), None),
                    };
                    let input = crate::estimate::EstimateInput {
                        signals: &d.signals,
                        sensor_to_foot: &c,
                        side,
                        params: &s.params,
                    };
                    match crate::estimate::estimate_into(input, &mut buf) {
                        Ok(()) => Ok(buf),
                        Err(e) => {
                            // estimate_into fails before touching the buffers: put the old result back
                            s.results.estimate = kept.or_else(|| Some(Arc::new(buf)));
                            Err(e)
                        }
                    }
                })
                .map_err(|e| e.to_string()),
            None => analysis::analyze_signals(&d.imu_path, Default::default(), (*d.signals).clone(), side, &s.params)
                .map(|a| {
                    warnings = a.warnings;
                    a.estimate
                })
                .map_err(|e| e.to_string()),
        },
    };
    let compute_ms = t0.elapsed().as_secs_f64() * 1e3;
    let params_hash = s.params.hash_hex();
    match result {
        Ok(e) => {
            s.selected = old_sel_t.and_then(|t| e.strides.iter().position(|st| st.t_start_s <= t && t <= st.t_end_s));
            s.results = Results { estimate: Some(Arc::new(e)), error: None, warnings, compute_ms, params_hash };
        }
        Err(msg) => {
            // Keep the old estimate on screen, greyed by the error banner, so a typo does not blank the views.
            s.results.error = Some(msg);
            s.results.compute_ms = compute_ms;
        }
    }
}

/// The reference stride whose span contains stride `st`'s midpoint.
pub fn reference_for<'a>(refs: &'a [RefStride], st: &Stride) -> Option<&'a RefStride> {
    let t = 0.5 * (st.t_start_s + st.t_end_s);
    let k = refs.partition_point(|r| r.t_end_s < t);
    refs.get(k).filter(|r| r.t_start_s <= t)
}
