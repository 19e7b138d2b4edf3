//! The workbench core, shared by the egui workbench (`gui`, feature `gui`) and the terminal one (`tui`,
//! feature `tui`). No UI toolkit here: front ends draw [`Core::state`] and send [`state::Command`]s.
//!
//! - [`state`]: the app state, the commands that change it and the [`state::Effect`]s they name;
//! - [`Core`]: executes those effects (estimator, background validation, review file, loads, writes with
//!   the "overwrite?" question) — the one controller both front ends share;
//! - [`load`]: reading sessions, cohorts and files off the UI thread; [`demo`]: the synthetic recording;
//! - [`background`]: the validation / statistics job; [`derived`]: what the views draw (stride rows,
//!   summary by `validate::summary`, drift by `validate::drift`);
//! - [`feedback`]: the feedback lane (per-stride cues of `stream::feedback` on the streamed FPAs);
//! - [`param_spec`]: the table of every numeric parameter; [`figure`]: each view as a `figures` figure.

pub mod background;
pub mod decimate;
pub mod demo;
pub mod derived;
pub mod feedback;
pub mod figure;
pub mod load;
pub mod param_edit;
pub mod param_spec;
pub mod state;

use state::{AppState, Command, Effect, Message, PendingWrite, Source};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The workbench core: the state, the running load and the background validation.
#[derive(Default)]
pub struct Core {
    pub state: AppState,
    /// The running load, if any.
    pub job: Option<load::Job>,
    /// The background validation / statistics and its latest results.
    pub stats: background::StatsCache,
    /// Wakes the front end when a background job finishes (the egui app repaints; `None` polls).
    pub waker: Option<Arc<dyn Fn() + Send + Sync>>,
}

impl Core {
    /// A core with nothing loaded, starting from `state` (recent files, parameters …).
    pub fn new(state: AppState) -> Core {
        Core { state, ..Default::default() }
    }

    /// Apply a command and execute the effects it names, in order.
    pub fn send(&mut self, cmd: Command) {
        let effects = state::apply(&mut self.state, cmd);
        for e in effects.0 {
            self.execute(e);
        }
    }

    /// Execute one side effect.
    pub fn execute(&mut self, e: Effect) {
        match e {
            Effect::LoadReview => self.load_review(),
            Effect::SaveReview { before } => self.save_review(before),
            Effect::Recompute => {
                state::recompute(&mut self.state);
                self.start_stream();
            }
            Effect::Revalidate => {
                self.start_background();
                // The validation at hand and the review file did not change: the summary stands.
                self.refresh_reference(false);
            }
            Effect::Load(req) => {
                let wake = self.wake_fn();
                self.job = Some(load::Job::spawn(req, wake));
            }
            Effect::ReadParams(path) => match crate::Params::load(&path) {
                Ok(p) => self.send(Command::ParamsLoaded { path, params: Box::new(p) }),
                Err(e) => self.send(Command::Notify(Message::error(e))),
            },
            Effect::WriteParams(path) => {
                let bytes = self.state.params.to_toml().into_bytes();
                let then = Some(Box::new(Command::ParamsSaved(path.clone())));
                self.execute(Effect::Write { files: vec![(path, bytes)], then, overwrite: false });
            }
            Effect::ExportSteps(dir) => self.export_steps(&dir),
            Effect::ExportFigure { dir, view, frame } => self.export_figure(&dir, view, frame),
            Effect::Write { files, then, overwrite } => {
                if !overwrite && files.iter().any(|(p, _)| p.exists()) {
                    self.state.pending_write = Some(PendingWrite { files, then });
                    return;
                }
                for (path, bytes) in files {
                    if let Err(e) = crate::export::write_file(&path, &bytes, overwrite) {
                        self.send(Command::Notify(Message::error(e.to_string())));
                        return;
                    }
                }
                if let Some(c) = then {
                    self.send(*c);
                }
            }
        }
    }

    /// Read the review file of what is open. A malformed file is shown as an error and marking is off.
    fn load_review(&mut self) {
        let review = match (&self.state.dataset, &self.state.source) {
            (Some(d), Source::Session(_) | Source::Cohort(_) | Source::Single(_)) => {
                match crate::review::load_file(&state::review_path(d)) {
                    Ok(r) => Some(r),
                    Err(e) => {
                        self.state.messages.push(Message::error(format!("reviewer exclusions not loaded: {e}")));
                        None
                    }
                }
            }
            _ => None,
        };
        let _ = state::apply(&mut self.state, Command::ReviewLoaded(review));
        self.resummarize();
    }

    /// Save the review file after a change; on failure keep what was there before and say why.
    fn save_review(&mut self, before: Option<crate::review::ReviewFile>) {
        let Some(r) = &mut self.state.review else { return };
        if before.as_ref() == Some(&*r) {
            return;
        }
        match r.save() {
            Ok(()) => {
                let text = format!("reviewer exclusions saved to {}", r.path.display());
                self.state.messages.push(Message::info(text));
                // Without a session the background rows come from the estimator per mode: run them again.
                if self.state.dataset.as_ref().is_some_and(|d| d.session.is_none()) {
                    self.start_background();
                }
            }
            Err(e) => {
                self.state.review = before;
                self.state.messages.push(Message::error(format!("exclusion not saved: {e}")));
            }
        }
        self.resummarize();
    }

    /// The session's Table 10.1 rows from its validation with the reviewer exclusions applied.
    fn resummarize(&mut self) {
        let session = self.state.dataset.as_ref().and_then(|d| d.session.clone());
        self.stats.resummarize(session.as_deref(), self.state.review.as_ref());
    }

    /// Start the background validation/statistics, or ask for a restart when the running job finishes.
    /// Never on invalid parameters: the last valid results stay ([`background::Freshness::LastValid`]).
    fn start_background(&mut self) {
        if self.state.params.validate().is_err() {
            self.stats.wanted = false;
            return;
        }
        if self.stats.job.is_some() {
            self.stats.wanted = true;
        } else {
            self.stats.wanted = false;
            let wake = self.wake_fn();
            self.stats.start(&self.state, wake);
        }
    }

    /// Take finished background results; restart if the state changed meanwhile. Returns "still running".
    fn poll_background(&mut self) -> bool {
        let (running, validated) = self.stats.poll();
        if validated {
            self.refresh_reference(true);
        }
        if !running && self.stats.wanted {
            self.start_background();
            return true;
        }
        running
    }

    /// Take the current trial's optical strides from the session validation (for the current calibration).
    /// While a validation for other parameters is running or due, the reference is marked pending (the
    /// views then draw the strides it does not cover as they are, not as "no optical stride"); and when
    /// the validation at hand has no strides for the current calibration (made before it was chosen) the
    /// reference already shown stays until the new one arrives. `resummarize`: a new validation arrived,
    /// so its Table 10.1 rows are made again with the reviewer exclusions (the summary of the validation
    /// at hand is kept otherwise: it changes only with the validation or the review file, whose loading
    /// and saving resummarize themselves).
    fn refresh_reference(&mut self, resummarize: bool) {
        if resummarize {
            self.resummarize();
        }
        let pending = self.stats.is_stale(&self.state);
        self.state.reference_pending = pending;
        let Some(d) = &self.state.dataset else { return };
        if d.session.is_none() {
            return;
        }
        let (participant, trial, has_ref) = (d.participant.clone(), d.trial.clone(), d.reference.is_some());
        if d.condition == crate::model::Condition::Mixed {
            if let Some(c) = self.stats.change_times(&participant, &trial) {
                self.state.condition_changes_s = c;
            }
        }
        let r = self.stats.reference_for(&participant, &trial, self.state.params.calibration.as_str());
        if pending && r.as_ref().is_none_or(|r| r.is_empty()) && has_ref {
            return;
        }
        let _ = state::apply(&mut self.state, Command::SetReference(r.map(Arc::new)));
    }

    /// Replay the new results' trial through the streaming estimator for the feedback lane on a worker
    /// thread (not on the parameter change's path; [`feedback::LaneStream`]), waking the front end when
    /// done. A replay whose results are replaced meanwhile stops early.
    fn start_stream(&mut self) {
        let Some(lane) = self.state.results.stream.clone() else { return };
        if lane.is_ready() {
            return;
        }
        let wake = self.wake_fn();
        let worker = lane.clone();
        let spawned = std::thread::Builder::new().name("fpalab-lane".into()).spawn(move || {
            feedback::LaneStream::run_worker(worker);
            wake();
        });
        if spawned.is_err() {
            // No thread to be had: replay here rather than leave the lane pending.
            let _ = lane.fpas();
        }
    }

    fn wake_fn(&self) -> impl Fn() + Send + 'static {
        let r = self.waker.clone();
        move || {
            if let Some(r) = &r {
                r()
            }
        }
    }

    /// Start loading in the background (replaces a running load).
    pub fn open(&mut self, req: load::Request) {
        self.send(Command::Open(req));
    }

    /// Take a finished load and finished background results. Returns "something is still running".
    pub fn poll(&mut self) -> bool {
        if let Some(job) = &self.job {
            if let Some(r) = job.poll() {
                self.job = None;
                self.finish_load(r);
            }
        }
        let bg = self.poll_background();
        bg || self.job.is_some() || feedback::lane_pending(&self.state)
    }

    /// Wait for the running load to finish (tests and benches; the UI polls instead).
    pub fn wait_for_load(&mut self) {
        while let Some(job) = &self.job {
            if let Some(r) = job.poll() {
                self.job = None;
                self.finish_load(r);
            } else {
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
        }
    }

    /// Wait for the background validation/statistics and the feedback lane's stream replay too (tests
    /// and benches).
    pub fn wait_for_background(&mut self) {
        self.wait_for_load();
        while self.poll_background() {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        if let Some(lane) = &self.state.results.stream {
            let _ = lane.fpas();
        }
    }

    /// Is a load, a background statistics job or the feedback lane's stream replay running?
    pub fn busy(&self) -> bool {
        self.job.is_some() || self.stats.job.is_some() || feedback::lane_pending(&self.state)
    }

    fn finish_load(&mut self, r: Result<Command, String>) {
        match r {
            Ok(cmd) => self.send(cmd),
            Err(e) => self.send(Command::Notify(Message::error(e))),
        }
    }

    /// Every warning about what is on screen, each once: first the estimator's error (the views show the
    /// last valid results meanwhile), then, sorted, its and the
    /// plausibility checks' warnings, the background validation's error, the open trial's synchronisation
    /// and validation warnings, the exclusions note when most strides are left out, and the review file's
    /// reviewer-excluded and stale exclusions. Both front ends list these (the CLI prints the same kinds).
    pub fn warnings(&self) -> Vec<String> {
        let s = &self.state;
        let mut w = Vec::new();
        let mut first = None;
        if let Some(e) = &s.results.error {
            let invalid = !param_edit::field_errors(&s.params).is_empty();
            let head = if invalid { "invalid parameters" } else { "the estimator could not run" };
            let tail = if s.results.estimate.is_some() {
                format!(" (the views show the last valid results, parameters {})", s.results.params_hash)
            } else {
                String::new()
            };
            first = Some(format!("{head}: {e}{tail}"));
        }
        w.extend(s.results.warnings.iter().cloned());
        w.extend(feedback::stream_error(s));
        if let Some(e) = &self.stats.error {
            w.push(format!("validation: {e}"));
        }
        if let (Some(v), Some(d)) = (&self.stats.validation, &s.dataset) {
            for r in v.trials.iter().filter(|r| r.participant == d.participant && r.trial == d.trial) {
                if let Some(e) = &r.sync_error {
                    w.push(format!("sync: {e}"));
                }
                w.extend(r.warnings.iter().map(|x| format!("{}: {x}", r.trial)));
            }
        }
        if let Some((head, counts)) = derived::exclusion_note(s) {
            w.push(format!("{head} ({})", derived::reasons_text(&counts)));
        }
        if let Some(e) = &s.results.estimate {
            let (reasons, stale) = state::review_match(s, e);
            let n = reasons.iter().filter(|r| r.is_some()).count();
            if n > 0 {
                w.push(format!("{n} stride(s) excluded by a reviewer (review.toml)"));
            }
            if !stale.is_empty() {
                w.push(format!("{} reviewer exclusion(s) name no stride of this trial (stale)", stale.len()));
            }
        }
        w.sort();
        w.dedup();
        // The estimator's error first: what the views show is stale until it is fixed.
        w.splice(0..0, first);
        w
    }

    /// The first file a pending write would overwrite (answer with `Command::AnswerOverwrite`).
    pub fn pending_overwrite(&self) -> Option<&Path> {
        let w = self.state.pending_write.as_ref()?;
        w.files.iter().map(|(p, _)| p.as_path()).find(|p| p.exists())
    }

    /// File stem of exports: `participant_trial`.
    pub fn export_stem(&self) -> String {
        let d = self.state.dataset.as_ref();
        sanitize(&format!(
            "{}_{}",
            d.map(|d| d.participant.as_str()).unwrap_or(""),
            d.map(|d| d.trial.as_str()).unwrap_or("")
        ))
    }

    /// The parameter TOML written beside every export, its hash in the first line.
    fn params_export(&self) -> Vec<u8> {
        format!("# fpalab params_hash={}\n{}", self.state.params.hash_hex(), self.state.params.to_toml()).into_bytes()
    }

    /// Export the step table (CSV, parameters in `#` lines) and the parameter set (TOML) of the current trial.
    fn export_steps(&mut self, dir: &Path) {
        let Some(e) = self.state.results.estimate.clone() else {
            self.send(Command::Notify(Message::error("nothing to export: no results")));
            return;
        };
        let rows = derived::stride_rows(&self.state, &e);
        let csv = match crate::export::stride_table::csv_with_warnings(
            &rows,
            &self.state.params,
            &self.state.results.warnings,
        ) {
            Ok(b) => b,
            Err(err) => {
                self.send(Command::Notify(Message::error(err.to_string())));
                return;
            }
        };
        let stem = self.export_stem();
        let csv_path = dir.join(format!("{stem}_steps.csv"));
        let toml_path = dir.join(format!("{stem}_params.toml"));
        let done = Command::Notify(Message::info(format!(
            "wrote {} and {} in {}",
            file_name(&csv_path),
            file_name(&toml_path),
            dir.display()
        )));
        let files = vec![(toml_path, self.params_export()), (csv_path, csv)];
        self.execute(Effect::Write { files, then: Some(Box::new(done)), overwrite: false });
    }

    /// Export the figure of `view` as SVG and PNG through the library's figure renderer, plus the parameters.
    fn export_figure(&mut self, dir: &Path, view: state::View, frame: figure::Frame3d) {
        let Some(fig) = figure::view_figure(&self.state, view, frame) else {
            self.send(Command::Notify(Message::error(format!("nothing to export in the {} view", view.label()))));
            return;
        };
        let name = format!("{}_{}", self.export_stem(), sanitize(&view.label().to_lowercase().replace(' ', "-")));
        let svg = match crate::figures::render_svg_string(&fig) {
            Ok(s) => s,
            Err(e) => return self.send(Command::Notify(Message::error(e.to_string()))),
        };
        // PNG: rendered to a temporary file next to the target, then written like the others.
        let tmp = dir.join(format!(".{name}.{}.tmp.png", std::process::id()));
        let png = crate::figures::render(&fig, &tmp, crate::figures::Format::Png, true)
            .map_err(|e| e.to_string())
            .and_then(|()| std::fs::read(&tmp).map_err(|e| e.to_string()));
        let _ = std::fs::remove_file(&tmp);
        let png = match png {
            Ok(b) => b,
            Err(e) => return self.send(Command::Notify(Message::error(format!("PNG export: {e}")))),
        };
        let svg_path = dir.join(format!("{name}.svg"));
        let png_path = dir.join(format!("{name}.png"));
        let toml_path = dir.join(format!("{name}_params.toml"));
        let done = Command::Notify(Message::info(format!(
            "wrote {}, {} and {} in {}",
            file_name(&svg_path),
            file_name(&png_path),
            file_name(&toml_path),
            dir.display()
        )));
        let files = vec![(svg_path, svg.into_bytes()), (png_path, png), (toml_path, self.params_export())];
        self.execute(Effect::Write { files, then: Some(Box::new(done)), overwrite: false });
    }
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(|| p.display().to_string(), |f| f.to_string_lossy().into_owned())
}

/// A file-name-safe version of `s` (letters, digits, `-`, `_`).
pub fn sanitize(s: &str) -> String {
    let t: String = s.chars().map(|c| if c.is_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
    t.trim_matches('_').to_string()
}

/// Where a front end's file dialog starts, or exports go without one: the folder of what is open.
pub fn default_dir(s: &AppState) -> Option<PathBuf> {
    match &s.source {
        Source::Session(sess) => Some(sess.root()),
        Source::Cohort(c) => Some(c.root.clone()),
        Source::Single(p) => p.parent().map(Path::to_path_buf),
        Source::Nothing | Source::Demo => None,
    }
}
