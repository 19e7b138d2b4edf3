//! The workbench's state and the commands that change it. Pure: no UI, no I/O, unit-tested alone.
//!
//! Every user action becomes a [`Command`]; [`apply`] changes the [`AppState`] and names the side effects
//! that have to follow ([`Effect`]: estimator, background validation, review file, loads, writes), which
//! [`super::Core`] executes. The estimator itself runs in [`recompute`] on the signals already loaded —
//! the library's `estimate::run`, a few milliseconds for a 10-minute trial, so it runs within the call.

use super::load::Request;
use crate::analysis::{self, CalibrationData};
use crate::calibration::SensorToFoot;
use crate::estimate::{Estimate, Stride};
use crate::model::{Cohort, Condition, Session, Side};
use crate::params::{CalibrationMode, Params};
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
    /// The same trial through the streaming estimator (its FPA events, with the estimate's calibration
    /// and parameters): what the feedback lane acts on ([`super::feedback::feedback_lane`]). Replayed
    /// off the recompute, on the core's worker thread, or when first asked for
    /// ([`super::feedback::LaneStream`]); `None` without an estimate.
    pub stream: Option<Arc<super::feedback::LaneStream>>,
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
    /// All views at once in a grid instead of one view per tab.
    pub dashboard: bool,
    /// Parameter set "A" pinned for comparison; the current parameters are "B".
    pub pinned: Option<Pinned>,
    /// The dynamic calibration kept between parameter changes.
    pub cal_cache: Option<DynamicCalCache>,
    /// Full calibrations done by [`recompute`] (with the dynamic PCA sign resolved on the walking trial).
    pub calibration_runs: u64,
    /// Reviewer exclusions of the open session or file (`review.toml`, see [`crate::review`]); `None`
    /// when nothing that can hold one is open (the demo) or the file could not be read.
    pub review: Option<crate::review::ReviewFile>,
    /// Files an export would overwrite, waiting for the user's answer.
    pub pending_write: Option<PendingWrite>,
    /// The optical reference strides are from a validation with other parameters and a new one is on
    /// its way: strides it does not cover yet are drawn as they are, not as "no optical stride".
    pub reference_pending: bool,
    /// Condition changes of the open trial, s on the IMU clock: for a mixed (10-minute) trial from its
    /// validation (mocap events naming a condition, else change points of the optical FPA); empty for a
    /// single-condition trial or before the validation has run.
    pub condition_changes_s: Vec<f64>,
    /// Fixture calibration of a single file (no calibration trials): the fixture's yaw offset, degrees
    /// about the foot's vertical (a session takes it from `session.toml` `[calibration]`).
    pub fixture_yaw_deg: f64,
    /// The sensors of the open Movella DOT Server file when it holds several (empty otherwise).
    pub imu_sensors: Vec<crate::io::dot_server::SensorSummary>,
    /// The sensor of that file being looked at (its address); `None` until one is chosen.
    pub imu_sensor: Option<String>,
    /// The feedback lane's setting (band, rule, method, gating; [`super::feedback::feedback_lane`]).
    pub feedback: super::feedback::FeedbackSetting,
}

/// A parameter set pinned as "A" and its estimate on the loaded trial.
#[derive(Debug, Clone)]
pub struct Pinned {
    pub params: Params,
    pub estimate: Option<Arc<Estimate>>,
    /// Why "A" has no estimate on this trial, if it has none.
    pub error: Option<String>,
    /// The signals, side and single-file fixture yaw the estimate was made on (re-estimated when they change).
    signals: Option<Arc<InertialSignals>>,
    side: Side,
    fixture_yaw_deg: f64,
}

/// State changes. Built by the UI, applied by [`apply`].
#[allow(clippy::large_enum_variant)] // a few commands per frame; boxing `Params` buys nothing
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
    /// Switch between one view per tab and all views at once.
    SetDashboard(bool),
    /// Pin the current parameters and results as "A" for comparison.
    PinA,
    /// Stop comparing.
    UnpinA,
    /// Make "A" the current parameter set again (the pin stays).
    RestoreA,
    /// The review file of what is open was read (or there is none: `None`).
    ReviewLoaded(Option<crate::review::ReviewFile>),
    /// A reviewer excludes stride `stride` (index into the current strides) with a note. The workbench
    /// saves `review.toml` at once.
    MarkExcluded {
        stride: usize,
        note: String,
    },
    /// Un-exclude stride `stride` (saved at once).
    Unexclude {
        stride: usize,
    },
    /// Read the review file again from disk (after it changed there).
    ReloadReview,
    /// Open something (in the background; `Opened` or `TrialLoaded` follows).
    Open(Request),
    /// Read the parameters from a TOML file (`ParamsLoaded` follows, or an error message).
    LoadParamsFile(PathBuf),
    /// Save the parameters to a TOML file (asking before overwriting; `ParamsSaved` follows).
    SaveParamsTo(PathBuf),
    /// Export the stride table CSV and the parameters of the current trial into `dir`.
    ExportSteps {
        dir: PathBuf,
    },
    /// Export the figure of `view` (SVG + PNG through `figures`) and the parameters into `dir`;
    /// `frame` is the frame the 3D view draws the trajectories in.
    ExportFigure {
        dir: PathBuf,
        view: View,
        frame: super::figure::Frame3d,
    },
    /// The user's answer to the pending "overwrite?" question ([`AppState::pending_write`]).
    AnswerOverwrite(bool),
    /// Apply the named parameter set (`params::PRESETS`), keeping the per-run choices (see
    /// [`super::param_edit::with_preset`]).
    ApplyPreset(String),
    /// The fixture's yaw offset for a single file, degrees ([`AppState::fixture_yaw_deg`]).
    SetFixtureYaw(f64),
    /// A Movella DOT Server file holding several sensors was opened: its sensors, the one chosen (`None`:
    /// the user is asked to choose) and what was opened with it.
    Sensors {
        path: PathBuf,
        sensors: Vec<crate::io::dot_server::SensorSummary>,
        chosen: Option<String>,
        opened: Option<Box<Command>>,
    },
    /// The feedback lane's setting (refused with a message when [`super::feedback::FeedbackSetting::validate`]
    /// says no). No estimator run: the lane is derived from the stored stream events.
    SetFeedback(super::feedback::FeedbackSetting),
}

/// A side effect a command asks for. [`apply`] only decides; [`crate::workbench::Core::send`] executes
/// them, in order, for every front end (the egui workbench and the terminal one).
#[derive(Debug, Clone)]
pub enum Effect {
    /// Read the review file of what is open (`review.toml` beside the session, `<file>.review.toml` for a
    /// single file, none for the demo) and recompute the summary with it.
    LoadReview,
    /// Save the review file after an edit; when saving fails, restore `before` and say why.
    SaveReview { before: Option<crate::review::ReviewFile> },
    /// Re-run calibration and the estimator on the loaded signals ([`recompute`]), within the call.
    Recompute,
    /// Re-run the validation against mocap / the statistics of every calibration mode on a worker thread
    /// (at most one at a time), then take the trial's optical strides from it.
    Revalidate,
    /// Load a session, cohort, IMU file, trial or the demo on a worker thread.
    Load(Request),
    /// Read a parameter TOML file (errors go to the message bar).
    ReadParams(PathBuf),
    /// Write the current parameters as TOML to the path (asking before overwriting).
    WriteParams(PathBuf),
    /// Write the stride table CSV and the parameters of the current trial into the folder (asking first).
    ExportSteps(PathBuf),
    /// Write the figure of a view as SVG + PNG and the parameters into the folder (asking first).
    ExportFigure { dir: PathBuf, view: View, frame: super::figure::Frame3d },
    /// Write files; when one exists and `overwrite` is false, keep them in [`AppState::pending_write`] and
    /// ask (nothing is written until [`Command::AnswerOverwrite`]).
    Write { files: Vec<(PathBuf, Vec<u8>)>, then: Option<Box<Command>>, overwrite: bool },
}

/// The effects of one command, in the order they are executed.
#[derive(Debug, Clone, Default)]
pub struct Effects(pub Vec<Effect>);

impl Effects {
    /// No side effect.
    pub fn none() -> Effects {
        Effects(Vec::new())
    }
    /// Does it re-run the estimator?
    pub fn recompute(&self) -> bool {
        self.0.iter().any(|e| matches!(e, Effect::Recompute))
    }
    /// Does it re-run the background validation?
    pub fn revalidate(&self) -> bool {
        self.0.iter().any(|e| matches!(e, Effect::Revalidate))
    }
    fn with_first(mut self, e: Effect) -> Effects {
        self.0.insert(0, e);
        self
    }
}

/// Files waiting for the user's "overwrite?" answer (all or none), and the command sent once written.
#[derive(Debug, Clone)]
pub struct PendingWrite {
    pub files: Vec<(PathBuf, Vec<u8>)>,
    pub then: Option<Box<Command>>,
}

impl PendingWrite {
    /// The files that exist already (what the question lists).
    pub fn existing(&self) -> Vec<&std::path::Path> {
        self.files.iter().map(|(p, _)| p.as_path()).filter(|p| p.exists()).collect()
    }
}

const MAX_RECENT: usize = 8;

/// Apply one command. Pure apart from the state it changes.
pub fn apply(s: &mut AppState, cmd: Command) -> Effects {
    let estimate_changed = || Effects(vec![Effect::Recompute, Effect::Revalidate]);
    match cmd {
        Command::SetParams(p) => {
            if p == s.params {
                return Effects::none();
            }
            // Only the validation settings changed: the estimate stands (every other section feeds it:
            // stance, pdp, trajectory, turns, gaps, plausibility, orientation and the root choices).
            let only_validation = {
                let mut q = p.clone();
                q.validation = s.params.validation.clone();
                q == s.params
            };
            s.params = p;
            if only_validation {
                Effects(vec![Effect::Revalidate])
            } else {
                estimate_changed()
            }
        }
        Command::ResetParam(key) => {
            let d = Params::default();
            let mut p = s.params.clone();
            match key {
                "calibration" => p.calibration = d.calibration,
                "method" => p.method = d.method,
                "heading_reset" => p.heading_reset = d.heading_reset,
                "trajectory.lever_arm_correction" => {
                    p.trajectory.lever_arm_correction = d.trajectory.lever_arm_correction
                }
                "orientation.source" => p.orientation.source = d.orientation.source,
                "stance.recover_missed" => p.stance.recover_missed = d.stance.recover_missed,
                "heading_reference" => p.heading_reference = d.heading_reference,
                "pdp.lever_arm_correction" => p.pdp.lever_arm_correction = d.pdp.lever_arm_correction,
                "turns.detect" => p.turns.detect = d.turns.detect,
                "validation.fpa_range_deg" => p.validation.fpa_range_deg = d.validation.fpa_range_deg,
                k => match super::param_spec::spec(k) {
                    Some(spec) => (spec.set)(&mut p, spec.default_value()),
                    None => {
                        s.messages.push(Message::error(format!("unknown parameter `{k}`")));
                        return Effects::none();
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
            apply(s, Command::SetParams(*params))
        }
        Command::ParamsSaved(path) => {
            s.saved_params = s.params.clone();
            s.messages.push(Message::info(format!("parameters saved to {}", path.display())));
            s.params_path = Some(path);
            Effects::none()
        }
        Command::SetSide(side) => {
            if side == s.side_override {
                return Effects::none();
            }
            s.side_override = side;
            estimate_changed()
        }
        Command::Select(k) => {
            s.selected = k.filter(|&k| k < stride_count(s));
            if let Some(st) = selected_stride(s) {
                s.cursor_s = Some(0.5 * (st.t_start_s + st.t_end_s));
            }
            Effects::none()
        }
        Command::SelectNext => {
            let n = stride_count(s);
            if n > 0 {
                let k = s.selected.map_or(0, |k| (k + 1).min(n - 1));
                apply(s, Command::Select(Some(k)));
            }
            Effects::none()
        }
        Command::SelectPrev => {
            let n = stride_count(s);
            if n > 0 {
                let k = s.selected.map_or(n - 1, |k| k.saturating_sub(1));
                apply(s, Command::Select(Some(k)));
            }
            Effects::none()
        }
        Command::SetView(v) => {
            s.view = v;
            Effects::none()
        }
        Command::SetCursor(t) => {
            s.cursor_s = t;
            Effects::none()
        }
        Command::Opened { path, source, dataset } => {
            s.imu_sensors.clear();
            s.imu_sensor = None;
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
                    Effects(vec![Effect::LoadReview])
                }
            }
        }
        Command::TrialLoaded(d) => {
            for w in &d.warnings {
                s.messages.push(Message::info(w.clone()));
            }
            if let Some(data) = &d.calibration {
                let mode = data.supported_mode(s.params.calibration);
                if mode != s.params.calibration {
                    let why = analysis::fallback_note(data, s.params.calibration).unwrap_or_default();
                    s.messages.push(Message::info(format!(
                        "this session cannot do the {} calibration; using {} (change it in the parameter panel). {why}",
                        s.params.calibration.as_str(),
                        mode.as_str()
                    )));
                    s.params.calibration = mode;
                }
            }
            s.dataset = Some(*d);
            s.selected = None;
            s.cursor_s = None;
            s.condition_changes_s.clear();
            estimate_changed().with_first(Effect::LoadReview)
        }
        Command::SetReference(r) => {
            if let Some(d) = &mut s.dataset {
                d.reference = r;
            }
            Effects::none()
        }
        Command::Notify(m) => {
            s.messages.push(m);
            Effects::none()
        }
        Command::DismissMessage(i) => {
            if i < s.messages.len() {
                s.messages.remove(i);
            }
            Effects::none()
        }
        Command::SetDashboard(on) => {
            s.dashboard = on;
            Effects::none()
        }
        Command::PinA => {
            let (Some(e), None, Some(d)) = (&s.results.estimate, &s.results.error, &s.dataset) else {
                s.messages.push(Message::error("nothing to pin: the current parameters have no results"));
                return Effects::none();
            };
            s.pinned = Some(Pinned {
                params: s.params.clone(),
                estimate: Some(e.clone()),
                error: None,
                signals: Some(d.signals.clone()),
                side: side(s),
                fixture_yaw_deg: s.fixture_yaw_deg,
            });
            Effects::none()
        }
        Command::UnpinA => {
            s.pinned = None;
            Effects::none()
        }
        Command::RestoreA => match &s.pinned {
            Some(a) => {
                let p = a.params.clone();
                apply(s, Command::SetParams(p))
            }
            None => Effects::none(),
        },
        Command::ReviewLoaded(r) => {
            s.review = r;
            Effects::none()
        }
        // The core reads the file (I/O) and sends `ReviewLoaded`.
        Command::ReloadReview => Effects(vec![Effect::LoadReview]),
        Command::MarkExcluded { stride, note } => {
            let (Some(st), Some(trial)) = (stride_at_index(s, stride), review_trial(s)) else {
                return Effects::none();
            };
            let t = st.t_start_s;
            let before = s.review.clone();
            match &mut s.review {
                Some(r) => {
                    r.add(crate::review::ReviewerExclusion::new(trial, t, note, None));
                }
                None => s.messages.push(Message::error(
                    "exclusions are kept beside a session or file: open one (the demo cannot hold them)",
                )),
            }
            review_saved(s, before)
        }
        Command::Unexclude { stride } => {
            let (Some(st), Some(trial)) = (stride_at_index(s, stride), review_trial(s)) else {
                return Effects::none();
            };
            let t = st.t_start_s;
            let before = s.review.clone();
            if let Some(r) = &mut s.review {
                r.remove(&trial, t);
            }
            review_saved(s, before)
        }
        Command::Open(req) => Effects(vec![Effect::Load(req)]),
        Command::LoadParamsFile(path) => Effects(vec![Effect::ReadParams(path)]),
        Command::SaveParamsTo(path) => Effects(vec![Effect::WriteParams(path)]),
        Command::ExportSteps { dir } => Effects(vec![Effect::ExportSteps(dir)]),
        Command::ExportFigure { dir, view, frame } => Effects(vec![Effect::ExportFigure { dir, view, frame }]),
        Command::SetFeedback(f) => {
            match f.validate() {
                Ok(()) => s.feedback = f,
                Err(e) => s.messages.push(Message::error(e)),
            }
            Effects::none()
        }
        Command::ApplyPreset(name) => match super::param_edit::with_preset(&s.params, &name) {
            Some(p) => {
                s.messages.push(Message::info(format!("parameter set {name} applied")));
                apply(s, Command::SetParams(p))
            }
            None => {
                s.messages.push(Message::error(format!(
                    "no parameter set `{name}`; there are {}",
                    crate::params::PRESETS.join(", ")
                )));
                Effects::none()
            }
        },
        Command::SetFixtureYaw(yaw) => {
            if yaw == s.fixture_yaw_deg {
                return Effects::none();
            }
            if !(yaw.is_finite() && (-180.0..=180.0).contains(&yaw)) {
                s.messages.push(Message::error(format!("fixture yaw {yaw}°: expected degrees in [-180, 180]")));
                return Effects::none();
            }
            s.fixture_yaw_deg = yaw;
            // Only the fixture calibration of a single file uses it.
            let used = s.params.calibration == CalibrationMode::Fixture
                && s.dataset.as_ref().is_some_and(|d| d.calibration.is_none());
            if used {
                estimate_changed()
            } else {
                Effects::none()
            }
        }
        Command::Sensors { path, sensors, chosen, opened } => {
            let fx = match opened {
                Some(c) => apply(s, *c),
                None => {
                    // Nothing opened yet: the user picks a sensor first.
                    let _ = apply(
                        s,
                        Command::Opened {
                            path: Some(path.clone()),
                            source: Source::Single(path.clone()),
                            dataset: None,
                        },
                    );
                    s.messages.push(Message::info(format!(
                        "{} holds {} sensors: choose one (the sensor list beside the file name)",
                        path.display(),
                        sensors.len()
                    )));
                    Effects::none()
                }
            };
            s.imu_sensors = sensors;
            s.imu_sensor = chosen;
            fx
        }
        Command::AnswerOverwrite(yes) => match s.pending_write.take() {
            Some(w) if yes => Effects(vec![Effect::Write { files: w.files, then: w.then, overwrite: true }]),
            Some(_) => {
                s.messages.push(Message::info("export cancelled; existing files kept"));
                Effects::none()
            }
            None => Effects::none(),
        },
    }
}

/// What the calibration control shows for `mode` on the open dataset: the mode, and what is used
/// instead when the dataset cannot do it (a single file has no calibration trials; a session may lack
/// some). The estimator runs what this says.
pub fn calibration_used(s: &AppState, mode: CalibrationMode) -> String {
    let name = mode.as_str();
    match s.dataset.as_ref().map(|d| d.calibration.as_ref()) {
        None => name.to_string(),
        Some(None) => match mode {
            CalibrationMode::Dynamic => format!("{name} (walking used: no calibration trials)"),
            CalibrationMode::Optical => format!("{name} (not possible: no mocap)"),
            CalibrationMode::Fixture => format!("{name} (yaw {:.1}°, tilt from a still period)", s.fixture_yaw_deg),
            CalibrationMode::Walking => format!("{name} (from the walk itself)"),
            CalibrationMode::None => name.to_string(),
        },
        Some(Some(data)) => {
            let used = data.supported_mode(mode);
            if used == mode {
                match mode {
                    CalibrationMode::Fixture => {
                        format!("{name} (yaw {:.1}°, session.toml)", data.fixture_yaw_offset_deg)
                    }
                    _ => name.to_string(),
                }
            } else {
                format!("{name} ({} used: trials missing)", used.as_str())
            }
        }
    }
}

/// Save the review file when an edit changed it.
fn review_saved(s: &AppState, before: Option<crate::review::ReviewFile>) -> Effects {
    if s.review == before {
        Effects::none()
    } else {
        Effects(vec![Effect::SaveReview { before }])
    }
}

fn stride_at_index(s: &AppState, k: usize) -> Option<Stride> {
    s.results.estimate.as_ref()?.strides.get(k).cloned()
}

/// The trial name reviewer exclusions of the current dataset use: the manifest's trial name, or for a
/// single file its file stem (as `fpalab analyze` and `fpalab review` name it).
pub fn review_trial(s: &AppState) -> Option<String> {
    let d = s.dataset.as_ref()?;
    Some(if d.session.is_some() { d.trial.clone() } else { crate::review::trial_of_file(&d.imu_path) })
}

/// Per stride of the current results, why a reviewer excluded it (`reviewer: <note>`), if so.
pub fn review_reasons(s: &AppState) -> Vec<Option<String>> {
    s.results.estimate.as_ref().map_or(Vec::new(), |e| review_match(s, e).0)
}

/// Per stride of `e`, the reviewer's reason if excluded; and the exclusions of the trial that name no
/// stride of `e` (stale).
pub fn review_match(s: &AppState, e: &Estimate) -> (Vec<Option<String>>, Vec<crate::review::StaleExclusion>) {
    let (Some(r), Some(trial)) = (s.review.as_ref(), review_trial(s)) else {
        return (Vec::new(), Vec::new());
    };
    let starts: Vec<f64> = e.strides.iter().map(|st| st.t_start_s).collect();
    let m = r.match_trial(&trial, &starts);
    (m.reasons(r), m.stale)
}

/// Where the review file of a dataset lives: beside the session's `session.toml`, or `<file>.review.toml`.
pub fn review_path(d: &Dataset) -> std::path::PathBuf {
    match &d.session {
        Some(sess) => crate::review::path_for_session_dir(&sess.root()),
        None => crate::review::path_for_imu_file(&d.imu_path),
    }
}

/// The side the estimator runs with.
pub fn side(s: &AppState) -> Side {
    side_of(s.side_override, s.dataset.as_ref())
}

fn side_of(over: Option<Side>, d: Option<&Dataset>) -> Side {
    over.or(d.map(|d| d.side)).unwrap_or_default()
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

/// The dynamic calibration of the loaded trial, kept between parameter changes.
///
/// `analysis::calibrate(Dynamic, …)` does a PCA of the flexion trial and resolves the sign of its forward
/// axis on the walking trial (`estimate::resolve_forward`, one extra estimator run). The cache keeps the
/// resolved calibration for one (calibration data, walking signals, side). On a parameter change the
/// estimator runs once with it and the sign rule of `resolve_forward` (median stride end point ahead of the
/// foot, x ≥ 0 in F) is checked on the strides of that run: stride end points in F do not depend on
/// `method`, and the 180° turn about z only negates their x and y. If the rule still picks the cached sign
/// the results stand; otherwise the calibration is resolved afresh and the estimate re-run — the results are
/// exactly those of the uncached path. Invalidated by: another trial or session (other signals or
/// calibration data) and the side; only the dynamic mode uses it.
#[derive(Debug, Clone)]
pub struct DynamicCalCache {
    data: Arc<CalibrationData>,
    signals: Arc<InertialSignals>,
    side: Side,
    resolved: SensorToFoot,
}

impl DynamicCalCache {
    fn get(&self, data: &Arc<CalibrationData>, signals: &Arc<InertialSignals>, side: Side) -> Option<&SensorToFoot> {
        (Arc::ptr_eq(&self.data, data) && Arc::ptr_eq(&self.signals, signals) && self.side == side)
            .then_some(&self.resolved)
    }
}

/// Would `estimate::resolve_forward` pick the same sign as `cal`, judged on an estimate made with `cal`?
///
/// `resolve_forward` keeps the PCA axis when the median end point x of its strides is ≥ 0 (or there are
/// none) and turns it otherwise. With `cal` unturned its rule is applied as is. With `cal` turned, the
/// unturned end points are the negated ones here: the turn stands when more than half of them are < 0,
/// i.e. more than half of these are > 0 (a small margin keeps rounding from deciding a tie).
pub fn forward_sign_holds(e: &Estimate, cal: &SensorToFoot) -> bool {
    let n = e.strides.len();
    if n == 0 {
        return !cal.forward_flipped;
    }
    if cal.forward_flipped {
        e.strides.iter().filter(|s| s.end_pos_f_m.x > 1e-9).count() > n / 2
    } else {
        let mut xs: Vec<f64> = e.strides.iter().map(|s| s.end_pos_f_m.x).collect();
        xs.sort_by(f64::total_cmp);
        xs[n / 2] >= 0.0
    }
}

/// Calibrate and estimate one dataset with `params` (the results' buffers in `buf` are reused).
/// `cache` is the dynamic-calibration cache (see [`DynamicCalCache`]); `cal_runs` counts full calibrations.
#[allow(clippy::too_many_arguments)]
fn estimate_dataset(
    d: &Dataset,
    params: &Params,
    side: Side,
    fixture_yaw_deg: f64,
    buf: &mut Estimate,
    cache: &mut Option<DynamicCalCache>,
    cal_runs: &mut u64,
) -> crate::Result<Vec<String>> {
    let Some(data) = &d.calibration else {
        let a = analysis::analyze_signals_with_fixture_yaw(
            &d.imu_path,
            Default::default(),
            (*d.signals).clone(),
            side,
            params,
            fixture_yaw_deg,
        )?;
        *buf = a.estimate;
        return Ok(a.warnings);
    };
    // The manifest's sensor position for the lever-arm correction, when that is on.
    let params = &*analysis::session_params(data, params);
    let run = |cal: &SensorToFoot, buf: &mut Estimate| {
        let input = crate::estimate::EstimateInput { signals: &d.signals, sensor_to_foot: cal, side, params };
        crate::estimate::estimate_into(input, buf)
    };
    let fresh = |cal_runs: &mut u64| {
        *cal_runs += 1;
        analysis::calibrate(params.calibration, data, &d.signals, side, params)
    };
    if params.calibration != CalibrationMode::Dynamic {
        let cal = fresh(cal_runs)?;
        run(&cal, buf)?;
        let mut warnings = crate::estimate::plausibility::check(buf, params);
        warnings.extend(analysis::default_sensor_position_warning(params));
        return Ok(warnings);
    }
    let cached = cache.as_ref().and_then(|c| c.get(data, &d.signals, side)).cloned();
    let cal = match cached {
        Some(cal) => {
            run(&cal, buf)?;
            if forward_sign_holds(buf, &cal) {
                cal
            } else {
                let cal2 = fresh(cal_runs)?;
                if cal2 != cal {
                    run(&cal2, buf)?;
                }
                cal2
            }
        }
        None => {
            let cal = fresh(cal_runs)?;
            run(&cal, buf)?;
            cal
        }
    };
    *cache = Some(DynamicCalCache { data: data.clone(), signals: d.signals.clone(), side, resolved: cal });
    let mut warnings = crate::estimate::plausibility::check(buf, params);
    warnings.extend(analysis::default_sensor_position_warning(params));
    Ok(warnings)
}

/// Re-run calibration and the estimator on the loaded signals with the current parameters
/// (library calls only: `analysis::calibrate` + `estimate::estimate_into`, or `analysis::analyze_signals`
/// for a single file; the dynamic calibration is cached, see [`DynamicCalCache`]). The selection follows
/// the stride under the old selection's midpoint time. The pinned parameter set "A", if any, is
/// re-estimated when the trial or side changed.
pub fn recompute(s: &mut AppState) {
    s.generation += 1;
    let Some(d) = &s.dataset else {
        s.results = Results::default();
        return;
    };
    let t0 = Instant::now();
    let side = side(s);
    let old_sel_t = selected_stride(s).map(|st| 0.5 * (st.t_start_s + st.t_end_s));
    let result = match s.params.validate() {
        Err(e) => Err(e.to_string()),
        Ok(()) => {
            // Reuse the previous estimate's buffers when no view still holds it (no allocation).
            let old = s.results.estimate.take();
            let (mut buf, kept) = match old.map(Arc::try_unwrap) {
                Some(Ok(e)) => (e, None),
                Some(Err(shared)) => (Estimate::empty(), Some(shared)),
                None => (Estimate::empty(), None),
            };
            let yaw = s.fixture_yaw_deg;
            match estimate_dataset(d, &s.params, side, yaw, &mut buf, &mut s.cal_cache, &mut s.calibration_runs) {
                Ok(w) => Ok((buf, w)),
                Err(e) => {
                    // Put the old result back (estimate_into fails before touching the buffers).
                    s.results.estimate = kept.or_else(|| (!buf.strides.is_empty()).then(|| Arc::new(buf)));
                    Err(e.to_string())
                }
            }
        }
    };
    let compute_ms = t0.elapsed().as_secs_f64() * 1e3;
    let params_hash = s.params.hash_hex();
    match result {
        Ok((e, warnings)) => {
            s.selected = old_sel_t.and_then(|t| e.strides.iter().position(|st| st.t_start_s <= t && t <= st.t_end_s));
            // The feedback lane's stream, with the calibration and parameters of this estimate: its inputs
            // only (the replay runs on the core's worker thread, or when the lane is first asked for).
            let params = match d.calibration.as_deref() {
                Some(data) => analysis::session_params(data, &s.params),
                None => std::borrow::Cow::Borrowed(&s.params),
            };
            let stream = Some(Arc::new(super::feedback::LaneStream::new(d, &e, &params)));
            s.results = Results { estimate: Some(Arc::new(e)), error: None, warnings, compute_ms, params_hash, stream };
        }
        Err(msg) => {
            // Keep the old estimate on screen, greyed by the error banner, so a typo does not blank the views.
            s.results.error = Some(msg);
            s.results.compute_ms = compute_ms;
        }
    }
    refresh_pinned(s);
}

/// Re-estimate the pinned set "A" if it was made on another trial or side than what is loaded now.
fn refresh_pinned(s: &mut AppState) {
    let (Some(d), Some(a)) = (&s.dataset, &mut s.pinned) else { return };
    let side = side_of(s.side_override, Some(d));
    if a.signals.as_ref().is_some_and(|sig| Arc::ptr_eq(sig, &d.signals))
        && a.side == side
        && a.fixture_yaw_deg == s.fixture_yaw_deg
    {
        return;
    }
    let mut buf = Estimate::empty();
    let mut cache = None;
    let mut runs = 0;
    let r = match a.params.validate() {
        Ok(()) => estimate_dataset(d, &a.params, side, s.fixture_yaw_deg, &mut buf, &mut cache, &mut runs)
            .map_err(|e| e.to_string()),
        Err(e) => Err(e.to_string()),
    };
    a.signals = Some(d.signals.clone());
    a.side = side;
    a.fixture_yaw_deg = s.fixture_yaw_deg;
    match r {
        Ok(_) => {
            a.estimate = Some(Arc::new(buf));
            a.error = None;
        }
        Err(e) => {
            a.estimate = None;
            a.error = Some(e);
        }
    }
}

/// The reference stride whose span contains stride `st`'s midpoint.
pub fn reference_for<'a>(refs: &'a [RefStride], st: &Stride) -> Option<&'a RefStride> {
    let t = 0.5 * (st.t_start_s + st.t_end_s);
    let k = refs.partition_point(|r| r.t_end_s < t);
    refs.get(k).filter(|r| r.t_start_s <= t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// The demo trial with calibration trials: a still static trial and flexions about the lateral axis.
    fn dynamic_state() -> AppState {
        let mut d = super::super::load::demo_dataset(60.0);
        let mut seed = 7u64;
        let mut noise = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.02
        };
        let static_acc = (0..120).map(|_| Vector3::new(noise(), noise(), 9.81 + noise())).collect();
        let flexion =
            (0..300).map(|i| Vector3::new(noise(), 2.0 * (i as f64 * 0.1).sin() + noise(), noise())).collect();
        d.calibration = Some(Arc::new(CalibrationData {
            static_acc_s_mps2: Some(static_acc),
            flexion_gyr_s_radps: Some(flexion),
            optical: None,
            fixture_yaw_offset_deg: 0.0,
            sensor_position_in_foot_m: None,
            optical_sensor_position_in_foot_m: None,
            warnings: Vec::new(),
        }));
        let mut s = AppState::default();
        s.params.calibration = CalibrationMode::Dynamic;
        apply(&mut s, Command::TrialLoaded(Box::new(d)));
        recompute(&mut s);
        assert!(s.results.error.is_none(), "{:?}", s.results.error);
        s
    }

    /// The same estimate without any cache (a fresh state, one full calibration).
    fn uncached(s: &AppState) -> Estimate {
        let mut t = AppState {
            params: s.params.clone(),
            dataset: s.dataset.clone(),
            side_override: s.side_override,
            ..Default::default()
        };
        recompute(&mut t);
        assert_eq!(t.calibration_runs, 1);
        t.results.estimate.as_deref().cloned().unwrap()
    }

    fn same(a: &Estimate, b: &Estimate) {
        assert_eq!(a.strides.len(), b.strides.len());
        assert_eq!(a.sensor_to_foot, b.sensor_to_foot);
        for (x, y) in a.strides.iter().zip(&b.strides) {
            assert_eq!((x.fpa_pdp_deg, x.fpa_traj_deg), (y.fpa_pdp_deg, y.fpa_traj_deg));
        }
    }

    #[test]
    fn stance_threshold_change_reuses_the_dynamic_calibration() {
        let mut s = dynamic_state();
        assert_eq!(s.calibration_runs, 1);
        let n0 = stride_count(&s);
        assert!(n0 > 40, "{n0}");
        for (gyr, dur) in [(60.0, 0.12), (45.0, 0.15), (80.0, 0.2)] {
            let mut p = s.params.clone();
            p.stance.gyr_norm_max_dps = gyr;
            p.stance.min_duration_s = dur;
            apply(&mut s, Command::SetParams(p));
            recompute(&mut s);
            same(s.results.estimate.as_ref().unwrap(), &uncached(&s));
        }
        assert_eq!(s.calibration_runs, 1, "no parameter change redid the calibration");
        // Another side invalidates it.
        apply(&mut s, Command::SetSide(Some(Side::Left)));
        recompute(&mut s);
        assert_eq!(s.calibration_runs, 2);
        same(s.results.estimate.as_ref().unwrap(), &uncached(&s));
    }

    #[test]
    fn a_cached_sign_that_no_longer_holds_is_resolved_again() {
        let mut s = dynamic_state();
        // Pretend the cached sign was resolved the other way (as parameters that made most strides run
        // backwards would): the check on the next estimate catches it and the result equals the uncached one.
        let c = s.cal_cache.as_mut().unwrap();
        c.resolved = c.resolved.turned_half();
        let mut p = s.params.clone();
        p.stance.gyr_norm_max_dps = 60.0;
        apply(&mut s, Command::SetParams(p));
        recompute(&mut s);
        assert_eq!(s.calibration_runs, 2);
        same(s.results.estimate.as_ref().unwrap(), &uncached(&s));
    }
}
