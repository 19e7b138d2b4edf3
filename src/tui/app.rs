//! The terminal workbench's own UI state (focus, sort, scroll, text fields) and the key/mouse map onto
//! [`crate::workbench::state::Command`]s. Everything else is the shared [`Core`].

use crate::params::{ParamSpec, PARAMS, PRESETS};
use crate::workbench::feedback::FeedbackSetting;
use crate::workbench::figure::Frame3d;
use crate::workbench::state::{self, Command, Message, Source, View};
use crate::workbench::{derived, load, param_edit, Core};
use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers, MouseButton, MouseEvent, MouseEventKind};
use ratatui::layout::{Position, Rect};
use std::path::PathBuf;

/// Every key binding, as the help overlay (`?`) lists it.
pub const KEYS: &[(&str, &str)] = &[
    ("q / Ctrl+C", "quit (Esc closes an overlay or cancels an edit)"),
    ("?", "this help"),
    ("Tab / Shift+Tab", "next / previous pane: trials, strides, parameters, chart"),
    ("↑ ↓ / k j", "move in the focused list (PgUp/PgDn, Home/End jump)"),
    ("Enter", "open the trial / edit the parameter / confirm"),
    ("← → / h l", "scroll the signals window; parameters: previous / next choice"),
    ("n / p", "next / previous stride"),
    ("1 … 8", "strides pane: sort by that column (again: reverse)"),
    ("w", "jump to the worst stride (largest |IMU − optical|)"),
    ("c", "next chart: FPA + feedback lane, signals, drift, stride"),
    ("+ / -", "signals chart: zoom the time window in / out"),
    ("x / R", "exclude the stride with a note / un-exclude; R: reload review"),
    ("f F g t", "feedback lane: band (f), rule (F), gating (g), method (t)"),
    ("d / D", "reset the selected / every parameter to its default"),
    ("P", "parameter set heijs2023 | tan2021 | fpalab (menu)"),
    ("a / u / r", "pin the current parameters as A / unpin A / restore A"),
    ("s / S", "save the parameters (TOML) / save under another name"),
    ("L", "load a parameter TOML file"),
    ("e / E", "export the stride table CSV / the chart as SVG + PNG"),
    ("o", "open another session, cohort or IMU file"),
    ("m", "all messages and warnings"),
    ("mouse", "click a trial, stride, parameter or chart tab; wheel scrolls"),
];

/// The panes keyboard focus moves between.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Focus {
    Trials,
    Strides,
    Params,
    Chart,
}

/// The charts of the chart pane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChartKind {
    Fpa,
    Signals,
    Drift,
    Stride,
}

impl ChartKind {
    pub const ALL: [ChartKind; 4] = [ChartKind::Fpa, ChartKind::Signals, ChartKind::Drift, ChartKind::Stride];
    pub fn label(self) -> &'static str {
        match self {
            ChartKind::Fpa => "FPA",
            ChartKind::Signals => "signals",
            ChartKind::Drift => "drift",
            ChartKind::Stride => "stride",
        }
    }
    /// The workbench view whose figure `E` exports.
    pub fn view(self) -> View {
        match self {
            ChartKind::Fpa => View::Steps,
            ChartKind::Signals => View::Signals,
            ChartKind::Drift => View::Drift,
            ChartKind::Stride => View::Inspector,
        }
    }
}

/// Columns of the stride table (sortable with keys 1…8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    Stride,
    Start,
    Pdp,
    Traj,
    Optical,
    DiffPdp,
    DiffTraj,
    Flags,
}

impl Column {
    pub const ALL: [Column; 8] = [
        Column::Stride,
        Column::Start,
        Column::Pdp,
        Column::Traj,
        Column::Optical,
        Column::DiffPdp,
        Column::DiffTraj,
        Column::Flags,
    ];
    /// The header in an 80-column terminal.
    pub fn short_header(self) -> &'static str {
        match self {
            Column::Start => "t s",
            Column::Traj => "trj°",
            Column::DiffTraj => "Δtrj",
            Column::Flags => "flags",
            c => c.header(),
        }
    }
    pub fn header(self) -> &'static str {
        match self {
            Column::Stride => "#",
            Column::Start => "start s",
            Column::Pdp => "PDP°",
            Column::Traj => "traj°",
            Column::Optical => "opt°",
            Column::DiffPdp => "ΔPDP",
            Column::DiffTraj => "Δtraj",
            Column::Flags => "flags / excluded",
        }
    }
}

/// A text field being typed into.
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    /// A parameter's new value.
    Param { key: &'static str, text: String },
    /// The note of an exclusion of stride `stride`.
    Note { stride: usize, text: String },
    /// A path: what it is for.
    Path { purpose: PathPurpose, text: String },
    /// The feedback lane's target band, `low:high` in degrees.
    Band { text: String },
    /// The feedback lane's rule, `last` or `mean:N`.
    Rule { text: String },
}

impl Input {
    /// The text typed so far.
    pub fn text(&self) -> &str {
        match self {
            Input::Param { text, .. }
            | Input::Note { text, .. }
            | Input::Path { text, .. }
            | Input::Band { text }
            | Input::Rule { text } => text,
        }
    }
}

/// The feedback band as typed: `low:high` (also `low high`, `low,high` or `low–high`), degrees.
pub fn parse_band(text: &str) -> Result<[f64; 2], String> {
    let t = text.replace(['–', ','], ":");
    let parts: Vec<&str> =
        if t.contains(':') { t.split(':').map(str::trim).collect() } else { t.split_whitespace().collect() };
    let num = |x: &str| x.parse::<f64>().map_err(|_| format!("feedback band: `{x}` is not a number of degrees"));
    match parts.as_slice() {
        [lo, hi] => Ok([num(lo)?, num(hi)?]),
        _ => Err(format!("feedback band: type low:high in degrees (e.g. 10:20), got `{text}`")),
    }
}

/// The feedback rule as [`parse`](std::str::FromStr) reads it back: `last` or `mean:N`.
pub fn rule_text(r: crate::stream::feedback::FeedbackRule) -> String {
    match r {
        crate::stream::feedback::FeedbackRule::LastStride => "last".into(),
        crate::stream::feedback::FeedbackRule::MeanOfLast(n) => format!("mean:{n}"),
    }
}

/// What a typed path is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathPurpose {
    Open,
    LoadParams,
    SaveParams,
    ExportSteps,
    ExportFigure,
}

impl PathPurpose {
    pub fn prompt(self) -> &'static str {
        match self {
            PathPurpose::Open => "open (session, cohort or IMU file)",
            PathPurpose::LoadParams => "load parameters from",
            PathPurpose::SaveParams => "save parameters to",
            PathPurpose::ExportSteps => "export the stride table into folder",
            PathPurpose::ExportFigure => "export the chart into folder",
        }
    }
}

/// Where the last frame drew what (for the mouse).
#[derive(Debug, Clone, Default)]
pub struct Areas {
    pub trials: Rect,
    pub strides: Rect,
    pub params: Rect,
    pub chart: Rect,
    pub tabs: Vec<(Rect, ChartKind)>,
}

/// The terminal workbench.
pub struct Tui {
    pub core: Core,
    pub focus: Focus,
    pub chart: ChartKind,
    pub sort: Column,
    pub sort_desc: bool,
    /// Sort by absolute value (the "worst first" order of `w`).
    pub sort_abs: bool,
    pub trial_sel: usize,
    pub param_sel: usize,
    /// First visible row of the stride table / parameter list / trial list.
    pub stride_offset: usize,
    pub param_offset: usize,
    pub trial_offset: usize,
    pub input: Option<Input>,
    pub help: bool,
    pub show_messages: bool,
    /// The preset menu is open at this row of [`crate::params::PRESETS`].
    pub preset_menu: Option<usize>,
    /// Start and length of the signals window, s.
    pub window_start_s: f64,
    pub window_s: f64,
    /// No colours (`NO_COLOR` set): meaning is carried by text and markers alone.
    pub no_color: bool,
    /// Folder exports go to unless typed otherwise.
    pub export_dir: PathBuf,
    pub quit: bool,
    pub areas: Areas,
}

/// The trials of what is open: (session, trial name, condition).
pub fn trials(s: &state::AppState) -> Vec<(&crate::model::Session, &crate::model::TrialSpec)> {
    match &s.source {
        Source::Session(sess) => sess.trials.iter().map(|t| (&**sess, t)).collect(),
        Source::Cohort(c) => c.sessions.iter().flat_map(|s| s.trials.iter().map(move |t| (s, t))).collect(),
        _ => Vec::new(),
    }
}

/// The editable rows: every parameter of the table, then the instrumented side (not a parameter).
pub fn param_rows() -> Vec<Option<&'static ParamSpec>> {
    let mut v: Vec<Option<&'static ParamSpec>> = PARAMS.iter().map(Some).collect();
    v.push(None);
    v
}

impl Tui {
    /// A terminal workbench over `core` (nothing drawn yet).
    pub fn new(core: Core) -> Tui {
        Tui {
            core,
            focus: Focus::Strides,
            chart: ChartKind::Fpa,
            sort: Column::Stride,
            sort_desc: false,
            sort_abs: false,
            trial_sel: 0,
            param_sel: 0,
            stride_offset: 0,
            param_offset: 0,
            trial_offset: 0,
            input: None,
            help: false,
            show_messages: false,
            preset_menu: None,
            window_start_s: 0.0,
            window_s: 10.0,
            no_color: std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty()),
            export_dir: std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")),
            quit: false,
            areas: Areas::default(),
        }
    }

    /// Send a command to the core.
    pub fn send(&mut self, c: Command) {
        self.core.send(c);
    }

    /// Stride indices in table order (the current sort).
    pub fn order(&self) -> Vec<usize> {
        let s = &self.core.state;
        let Some(e) = &s.results.estimate else { return Vec::new() };
        let rows = derived::stride_rows(s, e);
        let key = |k: usize| -> Option<f64> {
            let r = &rows[k];
            let v = match self.sort {
                Column::Stride => Some(k as f64),
                Column::Start => Some(r.t_start_s),
                Column::Pdp => r.fpa_pdp_deg,
                Column::Traj => r.fpa_traj_deg,
                Column::Optical => r.fpa_optical_deg,
                Column::DiffPdp => Some(r.fpa_pdp_deg? - r.fpa_optical_deg?),
                Column::DiffTraj => Some(r.fpa_traj_deg? - r.fpa_optical_deg?),
                Column::Flags => Some(if r.excluded.is_empty() { 0.0 } else { 1.0 }),
            };
            v.map(|x| if self.sort_abs { x.abs() } else { x })
        };
        let mut idx: Vec<usize> = (0..rows.len()).collect();
        // Missing values last in either direction; ties by stride number.
        idx.sort_by(|&a, &b| match (key(a), key(b)) {
            (Some(x), Some(y)) => {
                let o = x.total_cmp(&y);
                (if self.sort_desc { o.reverse() } else { o }).then(a.cmp(&b))
            }
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => a.cmp(&b),
        });
        idx
    }

    /// Position of the selected stride in table order.
    pub fn selected_row(&self) -> Option<usize> {
        let k = self.core.state.selected?;
        self.order().iter().position(|&i| i == k)
    }

    fn move_stride(&mut self, delta: isize) {
        let order = self.order();
        if order.is_empty() {
            return;
        }
        let row = match self.selected_row() {
            Some(r) => (r as isize + delta).clamp(0, order.len() as isize - 1) as usize,
            None => 0,
        };
        self.send(Command::Select(Some(order[row])));
        self.follow_selection();
    }

    /// Scroll the signals window so the selected stride is in view.
    fn follow_selection(&mut self) {
        if let Some(st) = state::selected_stride(&self.core.state) {
            let mid = 0.5 * (st.t_start_s + st.t_end_s);
            if mid < self.window_start_s || mid > self.window_start_s + self.window_s {
                self.window_start_s = (mid - 0.5 * self.window_s).max(0.0);
            }
        }
    }

    /// Sort by `c`; the same column again reverses the order.
    pub fn sort_by(&mut self, c: Column) {
        if self.sort == c && !self.sort_abs {
            self.sort_desc = !self.sort_desc;
        } else {
            self.sort = c;
            self.sort_desc = false;
        }
        self.sort_abs = false;
        self.stride_offset = 0;
    }

    /// Sort by |IMU − optical| of the estimator's method, largest first, and select the worst stride.
    pub fn jump_to_worst(&mut self) {
        let traj_only = self.core.state.params.method == crate::params::Method::Trajectory;
        self.sort = if traj_only { Column::DiffTraj } else { Column::DiffPdp };
        self.sort_desc = true;
        self.sort_abs = true;
        self.stride_offset = 0;
        if let Some(&k) = self.order().first() {
            self.send(Command::Select(Some(k)));
            self.follow_selection();
        }
        if self.core.state.dataset.as_ref().and_then(|d| d.reference.as_ref()).is_none() {
            self.send(Command::Notify(Message::info("no optical reference for this trial: nothing to rank by")));
        }
    }

    fn param_spec_at(&self, row: usize) -> Option<&'static ParamSpec> {
        param_rows().get(row).copied().flatten()
    }

    fn set_param_text(&mut self, spec: &'static ParamSpec, text: &str) {
        match param_edit::with_value(&self.core.state.params, spec, text) {
            Ok(p) => self.send(Command::SetParams(p)),
            Err(e) => self.send(Command::Notify(Message::error(e))),
        }
    }

    fn cycle_param(&mut self, step: i32) {
        let row = self.param_sel;
        match self.param_spec_at(row) {
            Some(spec) => {
                if let Some(p) = param_edit::cycled(&self.core.state.params, spec, step) {
                    self.send(Command::SetParams(p));
                }
            }
            None => {
                use crate::model::Side;
                let opts = [None, Some(Side::Left), Some(Side::Right)];
                let k = opts.iter().position(|o| *o == self.core.state.side_override).unwrap_or(0) as i32;
                let next = opts[((k + step).rem_euclid(3)) as usize];
                self.send(Command::SetSide(next));
            }
        }
    }

    fn reset_param(&mut self) {
        match self.param_spec_at(self.param_sel) {
            Some(spec) => {
                let d = param_edit::default_text(spec);
                self.set_param_text(spec, &d);
            }
            None => self.send(Command::SetSide(None)),
        }
    }

    fn edit_param(&mut self) {
        let Some(spec) = self.param_spec_at(self.param_sel) else { return self.cycle_param(1) };
        match spec.kind {
            crate::params::Kind::Flag | crate::params::Kind::Choice(_) => self.cycle_param(1),
            _ => {
                let text = param_edit::value_text(&self.core.state.params, spec);
                let text = if text == "none" { String::new() } else { text };
                self.input = Some(Input::Param { key: spec.key, text });
            }
        }
    }

    fn open_trial(&mut self, row: usize) {
        let list = trials(&self.core.state);
        let Some((sess, t)) = list.get(row) else { return };
        let req = load::Request::Trial { session: Box::new((*sess).clone()), trial: t.name.clone() };
        self.trial_sel = row;
        self.send(Command::Open(req));
    }

    fn toggle_exclusion(&mut self) {
        let Some(k) = self.core.state.selected else {
            return self.send(Command::Notify(Message::error("select a stride first (n / p, or click it)")));
        };
        let reasons = state::review_reasons(&self.core.state);
        if reasons.get(k).is_some_and(|r| r.is_some()) {
            self.send(Command::Unexclude { stride: k });
        } else if self.core.state.review.is_none() {
            self.send(Command::Notify(Message::error(
                "exclusions are kept beside a session or file: open one (the demo cannot hold them)",
            )));
        } else {
            self.input = Some(Input::Note { stride: k, text: String::new() });
        }
    }

    fn ask_path(&mut self, purpose: PathPurpose) {
        let s = &self.core.state;
        let text = match purpose {
            PathPurpose::Open => s.recent.first().map(|p| p.display().to_string()).unwrap_or_default(),
            PathPurpose::LoadParams | PathPurpose::SaveParams => {
                s.params_path.clone().unwrap_or_else(|| self.export_dir.join("params.toml")).display().to_string()
            }
            PathPurpose::ExportSteps | PathPurpose::ExportFigure => self.export_dir.display().to_string(),
        };
        self.input = Some(Input::Path { purpose, text });
    }

    fn finish_path(&mut self, purpose: PathPurpose, text: &str) {
        if text.trim().is_empty() {
            return;
        }
        let path = PathBuf::from(text.trim());
        match purpose {
            PathPurpose::Open => self.send(Command::Open(load::Request::Path(path))),
            PathPurpose::LoadParams => self.send(Command::LoadParamsFile(path)),
            PathPurpose::SaveParams => self.send(Command::SaveParamsTo(path)),
            PathPurpose::ExportSteps => {
                self.export_dir = path.clone();
                self.send(Command::ExportSteps { dir: path });
            }
            PathPurpose::ExportFigure => {
                self.export_dir = path.clone();
                let view = self.chart.view();
                self.send(Command::ExportFigure { dir: path, view, frame: Frame3d::FootFlat });
            }
        }
    }

    /// Handle one key press.
    pub fn key(&mut self, k: KeyEvent) {
        if k.kind == KeyEventKind::Release {
            return;
        }
        let ctrl = k.modifiers.contains(KeyModifiers::CONTROL);
        if ctrl && k.code == KeyCode::Char('c') {
            self.quit = true;
            return;
        }
        // The "overwrite?" question comes first: nothing else happens until it is answered.
        if self.core.state.pending_write.is_some() {
            match k.code {
                KeyCode::Char('y') | KeyCode::Char('Y') => self.send(Command::AnswerOverwrite(true)),
                KeyCode::Char('n') | KeyCode::Char('N') | KeyCode::Esc => self.send(Command::AnswerOverwrite(false)),
                _ => {}
            }
            return;
        }
        if let Some(input) = self.input.take() {
            return self.key_input(input, k);
        }
        if let Some(row) = self.preset_menu {
            return self.key_preset_menu(row, k.code);
        }
        if self.help || self.show_messages {
            if matches!(k.code, KeyCode::Esc | KeyCode::Char('q') | KeyCode::Char('?') | KeyCode::Char('m')) {
                self.help = false;
                self.show_messages = false;
            }
            return;
        }
        let page = 10isize;
        match k.code {
            KeyCode::Char('q') | KeyCode::Esc => self.quit = true,
            KeyCode::Char('?') => self.help = true,
            KeyCode::Char('m') => self.show_messages = true,
            KeyCode::Tab => self.cycle_focus(1),
            KeyCode::BackTab => self.cycle_focus(-1),
            KeyCode::Up | KeyCode::Char('k') => self.move_in_focus(-1),
            KeyCode::Down | KeyCode::Char('j') => self.move_in_focus(1),
            KeyCode::PageUp => self.move_in_focus(-page),
            KeyCode::PageDown => self.move_in_focus(page),
            KeyCode::Home => self.move_in_focus(-100_000),
            KeyCode::End => self.move_in_focus(100_000),
            KeyCode::Left | KeyCode::Char('h') => self.left_right(-1),
            KeyCode::Right | KeyCode::Char('l') => self.left_right(1),
            KeyCode::Enter | KeyCode::Char(' ') => match self.focus {
                Focus::Trials => self.open_trial(self.trial_sel),
                Focus::Params => self.edit_param(),
                _ => {}
            },
            KeyCode::Char('n') => self.move_stride(1),
            KeyCode::Char('p') => self.move_stride(-1),
            KeyCode::Char(c @ '1'..='8') => self.sort_by(Column::ALL[(c as u8 - b'1') as usize]),
            KeyCode::Char('w') => self.jump_to_worst(),
            KeyCode::Char('c') => {
                let i = ChartKind::ALL.iter().position(|&c| c == self.chart).unwrap_or(0);
                self.chart = ChartKind::ALL[(i + 1) % ChartKind::ALL.len()];
            }
            KeyCode::Char('+') | KeyCode::Char('=') => self.window_s = (self.window_s / 2.0).max(1.0),
            KeyCode::Char('-') => self.window_s = (self.window_s * 2.0).min(3600.0),
            KeyCode::Char('x') => self.toggle_exclusion(),
            KeyCode::Char('f') => {
                let [lo, hi] = self.core.state.feedback.band_deg;
                self.input = Some(Input::Band { text: format!("{lo}:{hi}") });
            }
            KeyCode::Char('F') => self.input = Some(Input::Rule { text: rule_text(self.core.state.feedback.rule) }),
            KeyCode::Char('g') => {
                let mut f = self.core.state.feedback;
                f.gating = !f.gating;
                self.send(Command::SetFeedback(f));
            }
            KeyCode::Char('t') => {
                let mut f = self.core.state.feedback;
                f.trajectory = !f.trajectory;
                self.send(Command::SetFeedback(f));
            }
            KeyCode::Char('R') => self.send(Command::ReloadReview),
            KeyCode::Char('d') => self.reset_param(),
            KeyCode::Char('D') => self.send(Command::ResetAllParams),
            KeyCode::Char('P') => {
                let now = self.core.state.params.preset_name();
                self.preset_menu = Some(PRESETS.iter().position(|p| Some(*p) == now).unwrap_or(0));
            }
            KeyCode::Char('a') => self.send(Command::PinA),
            KeyCode::Char('u') => self.send(Command::UnpinA),
            KeyCode::Char('r') => self.send(Command::RestoreA),
            KeyCode::Char('s') => match self.core.state.params_path.clone() {
                Some(p) => self.send(Command::SaveParamsTo(p)),
                None => self.ask_path(PathPurpose::SaveParams),
            },
            KeyCode::Char('S') => self.ask_path(PathPurpose::SaveParams),
            KeyCode::Char('L') => self.ask_path(PathPurpose::LoadParams),
            KeyCode::Char('e') => self.ask_path(PathPurpose::ExportSteps),
            KeyCode::Char('E') => self.ask_path(PathPurpose::ExportFigure),
            KeyCode::Char('o') => self.ask_path(PathPurpose::Open),
            _ => {}
        }
    }

    /// The preset menu: ↑↓ choose, Enter applies the set (keeping calibration, method, orientation and
    /// validation settings, see [`param_edit::with_preset`]), Esc / q / P close it.
    fn key_preset_menu(&mut self, row: usize, code: KeyCode) {
        let n = PRESETS.len();
        match code {
            KeyCode::Up | KeyCode::Char('k') => self.preset_menu = Some((row + n - 1) % n),
            KeyCode::Down | KeyCode::Char('j') => self.preset_menu = Some((row + 1) % n),
            KeyCode::Enter | KeyCode::Char(' ') => {
                self.preset_menu = None;
                let name = PRESETS[row.min(n - 1)];
                if let Some(p) = param_edit::with_preset(&self.core.state.params, name) {
                    self.send(Command::SetParams(p));
                    self.send(Command::Notify(Message::info(format!(
                        "parameter set {name}: {}",
                        param_edit::preset_about(name)
                    ))));
                }
            }
            KeyCode::Esc | KeyCode::Char('q') | KeyCode::Char('P') => self.preset_menu = None,
            _ => {}
        }
    }

    fn key_input(&mut self, mut input: Input, k: KeyEvent) {
        let text = match &mut input {
            Input::Param { text, .. }
            | Input::Note { text, .. }
            | Input::Path { text, .. }
            | Input::Band { text }
            | Input::Rule { text } => text,
        };
        match k.code {
            KeyCode::Esc => return, // cancelled: the field is dropped
            KeyCode::Backspace => {
                text.pop();
            }
            KeyCode::Char(c) => text.push(c),
            KeyCode::Enter => {
                match input {
                    Input::Param { key, text } => {
                        if let Some(spec) = crate::params::spec(key) {
                            self.set_param_text(spec, &text);
                        }
                    }
                    Input::Note { stride, text } => {
                        self.send(Command::MarkExcluded { stride, note: text.trim().to_string() })
                    }
                    Input::Path { purpose, text } => self.finish_path(purpose, &text),
                    Input::Band { text } => match parse_band(&text) {
                        Ok(band_deg) => {
                            self.send(Command::SetFeedback(FeedbackSetting { band_deg, ..self.core.state.feedback }))
                        }
                        Err(e) => self.send(Command::Notify(Message::error(e))),
                    },
                    Input::Rule { text } => match text.trim().parse::<crate::stream::feedback::FeedbackRule>() {
                        Ok(rule) => {
                            self.send(Command::SetFeedback(FeedbackSetting { rule, ..self.core.state.feedback }))
                        }
                        Err(e) => self.send(Command::Notify(Message::error(e))),
                    },
                }
                return;
            }
            _ => {}
        }
        self.input = Some(input);
    }

    fn cycle_focus(&mut self, step: isize) {
        let all = [Focus::Trials, Focus::Strides, Focus::Params, Focus::Chart];
        let i = all.iter().position(|&f| f == self.focus).unwrap_or(0) as isize;
        self.focus = all[((i + step).rem_euclid(all.len() as isize)) as usize];
    }

    fn move_in_focus(&mut self, delta: isize) {
        match self.focus {
            Focus::Trials => {
                let n = trials(&self.core.state).len();
                if n > 0 {
                    self.trial_sel = (self.trial_sel as isize + delta).clamp(0, n as isize - 1) as usize;
                }
            }
            Focus::Strides | Focus::Chart => self.move_stride(delta),
            Focus::Params => {
                let n = param_rows().len() as isize;
                self.param_sel = (self.param_sel as isize + delta).clamp(0, n - 1) as usize;
            }
        }
    }

    fn left_right(&mut self, step: i32) {
        match self.focus {
            Focus::Params => self.cycle_param(step),
            _ => {
                if self.chart == ChartKind::Signals {
                    self.window_start_s = (self.window_start_s + step as f64 * 0.5 * self.window_s).max(0.0);
                } else {
                    self.move_stride(step as isize);
                }
            }
        }
    }

    /// Handle a mouse event (clicks select, the wheel scrolls).
    pub fn mouse(&mut self, m: MouseEvent) {
        let at = Position::new(m.column, m.row);
        let a = self.areas.clone();
        match m.kind {
            MouseEventKind::Down(MouseButton::Left) => {
                if let Some((_, c)) = a.tabs.iter().find(|(r, _)| r.contains(at)) {
                    self.chart = *c;
                    self.focus = Focus::Chart;
                } else if a.trials.contains(at) {
                    self.focus = Focus::Trials;
                    let row = (m.row.saturating_sub(a.trials.y + 1)) as usize + self.trial_offset;
                    if row < trials(&self.core.state).len() {
                        self.open_trial(row);
                    }
                } else if a.strides.contains(at) {
                    self.focus = Focus::Strides;
                    // Border and header rows above the first stride.
                    let Some(row) = m.row.checked_sub(a.strides.y + 2) else { return };
                    let row = row as usize + self.stride_offset;
                    if let Some(&k) = self.order().get(row) {
                        self.send(Command::Select(Some(k)));
                        self.follow_selection();
                    }
                } else if a.params.contains(at) {
                    self.focus = Focus::Params;
                    let row = (m.row.saturating_sub(a.params.y + 1)) as usize + self.param_offset;
                    if row < param_rows().len() {
                        self.param_sel = row;
                    }
                } else if a.chart.contains(at) {
                    self.focus = Focus::Chart;
                }
            }
            MouseEventKind::ScrollDown | MouseEventKind::ScrollUp => {
                let d = if m.kind == MouseEventKind::ScrollDown { 1 } else { -1 };
                if a.chart.contains(at) && self.chart == ChartKind::Signals {
                    self.window_start_s = (self.window_start_s + d as f64 * 0.25 * self.window_s).max(0.0);
                } else if a.params.contains(at) {
                    self.focus = Focus::Params;
                    self.move_in_focus(d);
                } else if a.trials.contains(at) {
                    self.focus = Focus::Trials;
                    self.move_in_focus(d);
                } else {
                    self.move_stride(d);
                }
            }
            _ => {}
        }
    }
}
