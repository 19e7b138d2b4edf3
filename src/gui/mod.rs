//! The fpalab workbench (egui/eframe): a thin layer of views over the library. The only module that imports egui.
//!
//! The state, commands, effects, loading and background validation live in [`crate::workbench`] (no
//! egui; the terminal workbench shares them). This module only draws and maps input to commands:
//! - one file per view: [`views`] (signals, per-step, inspector), [`traj3d`], [`stats`] (statistics, drift);
//! - [`params_ui`] with [`param_spec`], the table of every numeric parameter.
//!
//! [`Workbench::ui`] draws one frame; the eframe app and the kittest tests both call it.

pub mod feedback;
pub mod params_ui;
pub mod path_prompt;
pub mod stats;
pub mod traj3d;
pub mod views;

/// The egui-free core these views draw (moved to [`crate::workbench`]; re-exported for old paths).
pub use crate::workbench::{decimate, demo, figure as export_fig, load, param_spec, state};

use state::{AppState, Command, Message, Source, View};
use std::path::{Path, PathBuf};

/// Open the workbench on `path` (a session, cohort or IMU file; the demo if it does not exist).
pub fn run(path: PathBuf) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([1400.0, 900.0]).with_drag_and_drop(true),
        persist_window: true,
        ..Default::default()
    };
    eframe::run_native(
        "fpalab",
        options,
        Box::new(move |cc| {
            let persisted: Persisted =
                cc.storage.and_then(|s| eframe::get_value(s, eframe::APP_KEY)).unwrap_or_default();
            let mut app = Workbench::new(persisted);
            app.dialogs = true;
            let ctx = cc.egui_ctx.clone();
            app.core.waker = Some(std::sync::Arc::new(move || ctx.request_repaint()));
            if path.exists() {
                app.open(load::Request::Path(path));
            } else {
                app.send(Command::Notify(Message::info(format!(
                    "{} does not exist; showing the synthetic demo instead",
                    path.display()
                ))));
                app.open(load::Request::Demo { duration_s: 120.0 });
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot start the window: {e}"))
}

/// What eframe persists between runs (`#[serde(default)]` so old saves still load). eframe also keeps
/// the window size and position (`persist_window`) and egui's memory (collapsed headers, plot zoom).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Persisted {
    /// Recently opened sessions, cohorts and files, newest first.
    pub recent: Vec<PathBuf>,
    /// The tab shown in the one-view layout.
    pub view: View,
    /// All views at once (the grid) instead of one tab.
    pub dashboard: bool,
    /// Width of the side panel (tree and parameters), points.
    pub side_width: Option<f32>,
    pub params_path: Option<PathBuf>,
    /// Theme: `Some(true)` dark, `Some(false)` light, `None` follow the system.
    pub dark: Option<bool>,
    pub view3d: traj3d::View3d,
}

/// The keyboard shortcuts (shown in Help > Keyboard shortcuts and handled in [`Workbench::ui`]).
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Ctrl+O", "open an IMU file or session.toml"),
    ("Ctrl+S", "save the parameters (TOML)"),
    ("Ctrl+E", "export the step table (CSV) and the parameters"),
    ("Ctrl+Shift+E", "export the current view as SVG + PNG"),
    ("Right arrow or N", "next stride"),
    ("Left arrow or P", "previous stride"),
    ("Ctrl+1 … Ctrl+6", "show one view (Signals … Statistics)"),
    ("Ctrl+D", "all views at once / one view per tab"),
    ("Ctrl+T", "light / dark theme"),
    ("F1", "this list"),
    ("Escape", "close this list"),
];

/// The workbench: the shared core (state, background jobs) and per-view UI state.
pub struct Workbench {
    pub core: crate::workbench::Core,
    pub view3d: traj3d::View3d,
    /// Folder exports go to without a dialog (tests set it; the app asks with a dialog when `None`).
    pub export_dir: Option<PathBuf>,
    /// Use native file dialogs (never in tests).
    pub dialogs: bool,
    dark: Option<bool>,
    side_width: Option<f32>,
    /// The keyboard-shortcut window is open.
    pub show_help: bool,
    /// Duration of the last `ui` call, ms (shown in the status bar).
    pub last_frame_ms: f64,
    title_sent: String,
    /// Estimator warnings the user closed (shown again when they stop and recur).
    dismissed_warnings: std::collections::HashSet<String>,
    /// The in-app path field, when open (no native dialog, or in tests).
    pub path_prompt: Option<path_prompt::PathPrompt>,
    /// A native dialog returned at once with nothing: none can open here; use the path field from now on.
    pub no_dialog: bool,
}

impl Workbench {
    /// A workbench with nothing loaded.
    pub fn new(p: Persisted) -> Self {
        let mut state = AppState { recent: p.recent, view: p.view, dashboard: p.dashboard, ..Default::default() };
        if let Some(path) = p.params_path.filter(|p| p.exists()) {
            if let Ok(params) = crate::Params::load(&path) {
                state.params = params.clone();
                state.saved_params = params;
                state.params_path = Some(path);
            }
        }
        Workbench {
            core: crate::workbench::Core::new(state),
            view3d: p.view3d,
            export_dir: None,
            dialogs: false,
            dark: p.dark,
            side_width: p.side_width,
            show_help: false,
            last_frame_ms: 0.0,
            title_sent: String::new(),
            dismissed_warnings: Default::default(),
            path_prompt: None,
            no_dialog: false,
        }
    }

    /// The persisted part of the state.
    pub fn persisted(&self) -> Persisted {
        Persisted {
            recent: self.core.state.recent.clone(),
            view: self.core.state.view,
            dashboard: self.core.state.dashboard,
            side_width: self.side_width,
            params_path: self.core.state.params_path.clone(),
            dark: self.dark,
            view3d: traj3d::View3d { refit: false, fitted_for: None, viewport: None, ..self.view3d.clone() },
        }
    }

    /// Apply a command; the core runs what it asks for (estimator within the frame, statistics in the background).
    pub fn send(&mut self, cmd: Command) {
        self.core.send(cmd);
    }

    /// Start loading in the background (replaces a running load).
    pub fn open(&mut self, req: load::Request) {
        self.core.open(req);
    }

    /// Wait for the running load to finish (tests and benches; the UI polls instead).
    pub fn wait_for_load(&mut self) {
        self.core.wait_for_load();
    }

    /// Wait for the background validation/statistics too (tests and benches).
    pub fn wait_for_background(&mut self) {
        self.core.wait_for_background();
    }

    /// Is a load or a background statistics job running?
    pub fn busy(&self) -> bool {
        self.core.busy()
    }

    fn poll_jobs(&mut self, ctx: &egui::Context) {
        if self.core.poll() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
    }

    /// One frame of the whole workbench.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let t0 = std::time::Instant::now();
        let ctx = ui.ctx().clone();
        if let Some(dark) = self.dark {
            ctx.set_theme(if dark { egui::Theme::Dark } else { egui::Theme::Light });
        }
        self.poll_jobs(&ctx);
        let mut out = Vec::new();
        self.shortcuts(ui, &mut out);
        self.dropped_files(ui);

        egui::Panel::top("menu").show(ui, |ui| self.menu_ui(ui, &mut out));
        egui::Panel::bottom("status").show(ui, |ui| self.status_ui(ui, &mut out));
        let side =
            egui::Panel::left("side").default_size(self.side_width.unwrap_or(390.0)).resizable(true).show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.tree_ui(ui);
                    ui.separator();
                    self.params_file_ui(ui, &mut out);
                    params_ui::params_ui(ui, &self.core.state, &mut out);
                });
            });
        self.side_width = Some(side.response.rect.width());
        egui::CentralPanel::default().show(ui, |ui| {
            views::banners_ui(ui, &self.core.state);
            views::compare_bar_ui(ui, &self.core.state, &mut out);
            // Wrapped: at 1100 px the last tabs would otherwise run off the right edge.
            ui.horizontal_wrapped(|ui| {
                for v in View::ALL {
                    if ui.selectable_label(!self.core.state.dashboard && self.core.state.view == v, v.label()).clicked()
                    {
                        out.push(Command::SetView(v));
                        out.push(Command::SetDashboard(false));
                    }
                }
                ui.separator();
                if ui
                    .selectable_label(self.core.state.dashboard, "All views")
                    .on_hover_text("every view at once (Ctrl+D)")
                    .clicked()
                {
                    out.push(Command::SetDashboard(!self.core.state.dashboard));
                }
            });
            ui.separator();
            if self.core.state.dashboard {
                self.dashboard_ui(ui, &mut out);
            } else {
                self.view_ui(ui, self.core.state.view, &mut out);
            }
        });
        self.help_ui(&ctx);
        self.path_prompt_ui(&ctx);
        self.overwrite_modal_ui(&ctx);
        for c in out {
            self.send(c);
        }
        let title = state::title(&self.core.state);
        if title != self.title_sent {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title_sent = title;
        }
        self.last_frame_ms = t0.elapsed().as_secs_f64() * 1e3;
    }

    /// One view in the space `ui` offers.
    fn view_ui(&mut self, ui: &mut egui::Ui, v: View, out: &mut Vec<Command>) {
        match v {
            View::Signals => views::signals_ui(ui, &self.core.state, out),
            View::Steps => views::steps_ui(ui, &self.core.state, out),
            View::Inspector => views::inspector_ui(ui, &self.core.state, out),
            View::Trajectories => traj3d::traj3d_ui(ui, &self.core.state, &mut self.view3d, out),
            View::Drift => stats::drift_ui(ui, &self.core.state, out),
            View::Statistics => {
                // Solid scroll bars, beside the tables: egui's floating ones are drawn over the content, and
                // the last column (the limits of agreement) was cut under the vertical bar.
                ui.scope(|ui| {
                    ui.spacing_mut().scroll = egui::style::ScrollStyle::solid();
                    egui::ScrollArea::both()
                        .id_salt("stats_cell")
                        .show(ui, |ui| stats::stats_ui(ui, &self.core.state, &self.core.stats))
                        .inner
                })
                .inner
            }
        }
    }

    /// Every view at once: a 3 × 2 grid, each cell clipped to its rectangle.
    fn dashboard_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Command>) {
        let area = ui.available_rect_before_wrap();
        let gap = 6.0;
        let (cols, rows) = (3usize, 2usize);
        let w = (area.width() - gap * (cols - 1) as f32) / cols as f32;
        let h = (area.height() - gap * (rows - 1) as f32) / rows as f32;
        for (i, v) in View::ALL.into_iter().enumerate() {
            let (c, r) = (i % cols, i / cols);
            let min = area.min + egui::vec2(c as f32 * (w + gap), r as f32 * (h + gap));
            let cell = egui::Rect::from_min_size(min, egui::vec2(w, h));
            let mut child = ui.new_child(egui::UiBuilder::new().max_rect(cell).id_salt(("dashboard", i)));
            child.set_clip_rect(cell.intersect(ui.clip_rect()));
            egui::Frame::group(child.style()).inner_margin(4.0).show(&mut child, |ui| {
                ui.set_min_size(ui.available_size());
                if ui
                    .add(egui::Button::new(egui::RichText::new(v.label()).strong()).frame(false))
                    .on_hover_text("show this view alone")
                    .clicked()
                {
                    out.push(Command::SetView(v));
                    out.push(Command::SetDashboard(false));
                }
                if v == View::Inspector {
                    // Its numbers go below the plots in a cell: let them scroll.
                    egui::ScrollArea::vertical().id_salt("inspector_cell").show(ui, |ui| self.view_ui(ui, v, out));
                } else {
                    self.view_ui(ui, v, out);
                }
            });
        }
        ui.allocate_rect(area, egui::Sense::hover());
    }

    fn help_ui(&mut self, ctx: &egui::Context) {
        let mut open = self.show_help;
        egui::Window::new("Keyboard shortcuts").open(&mut open).resizable(false).collapsible(false).show(ctx, |ui| {
            egui::Grid::new("shortcuts").num_columns(2).striped(true).show(ui, |ui| {
                for (k, what) in SHORTCUTS {
                    ui.monospace(*k);
                    ui.label(*what);
                    ui.end_row();
                }
            });
            ui.weak("Stride keys are ignored while a text field has focus. Escape closes this window.");
        });
        self.show_help = open;
    }

    /// Toggle between the light and the dark theme.
    pub fn toggle_theme(&mut self, ctx: &egui::Context) {
        let dark = self.dark.unwrap_or(ctx.global_style().visuals.dark_mode);
        self.dark = Some(!dark);
    }

    fn shortcuts(&mut self, ui: &mut egui::Ui, out: &mut Vec<Command>) {
        let typing = ui.memory(|m| m.focused().is_some());
        let cmd = egui::Modifiers::COMMAND;
        const VIEW_KEYS: [egui::Key; 6] =
            [egui::Key::Num1, egui::Key::Num2, egui::Key::Num3, egui::Key::Num4, egui::Key::Num5, egui::Key::Num6];
        // Consume the Ctrl combinations first so that Ctrl+P or Ctrl+N do not also move the stride.
        let (export_view, open, save, export, dashboard, theme, help, view) = ui.input_mut(|i| {
            (
                i.consume_key(cmd | egui::Modifiers::SHIFT, egui::Key::E),
                i.consume_key(cmd, egui::Key::O),
                i.consume_key(cmd, egui::Key::S),
                i.consume_key(cmd, egui::Key::E),
                i.consume_key(cmd, egui::Key::D),
                i.consume_key(cmd, egui::Key::T),
                i.consume_key(egui::Modifiers::NONE, egui::Key::F1),
                VIEW_KEYS.iter().position(|&k| i.consume_key(cmd, k)),
            )
        });
        let (next, prev) = ui.input(|i| {
            let plain = !typing && !i.modifiers.command && !i.modifiers.alt;
            (
                plain && (i.key_pressed(egui::Key::ArrowRight) || i.key_pressed(egui::Key::N)),
                plain && (i.key_pressed(egui::Key::ArrowLeft) || i.key_pressed(egui::Key::P)),
            )
        });
        if next {
            out.push(Command::SelectNext);
        }
        if prev {
            out.push(Command::SelectPrev);
        }
        if let Some(k) = view {
            out.push(Command::SetView(View::ALL[k]));
            out.push(Command::SetDashboard(false));
        }
        if dashboard {
            out.push(Command::SetDashboard(!self.core.state.dashboard));
        }
        if theme {
            self.toggle_theme(ui.ctx());
        }
        if help {
            self.show_help = !self.show_help;
        }
        if self.show_help && ui.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Escape)) {
            self.show_help = false;
        }
        if open {
            self.open_dialog(false);
        }
        if save {
            self.save_params(false);
        }
        if export {
            self.export_steps();
        }
        if export_view {
            self.export_view();
        }
    }

    fn dropped_files(&mut self, ui: &egui::Ui) {
        let dropped: Vec<PathBuf> = ui.input(|i| i.raw.dropped_files.iter().map(|f| f.path().to_path_buf()).collect());
        if let Some(p) = dropped.into_iter().next() {
            self.open(load::Request::Path(p));
        }
    }

    fn open_dialog(&mut self, folder: bool) {
        let purpose = if folder { path_prompt::Purpose::OpenFolder } else { path_prompt::Purpose::OpenFile };
        if let Some(p) = self.ask_path(purpose) {
            self.finish_path(purpose, p);
        }
    }

    /// A path for `purpose`: from the native dialog when one can open, else `None` and the in-app path
    /// field opens (prefilled) and finishes the action itself. rfd returns `None` both when the user
    /// cancels and when no dialog can open (no xdg desktop portal): an answer within 300 ms cannot be a
    /// user's, so it is taken as "no dialog here", said in the app, and the path field is used from then on.
    fn ask_path(&mut self, purpose: path_prompt::Purpose) -> Option<PathBuf> {
        use path_prompt::Purpose as P;
        if self.dialogs && !self.no_dialog {
            let t0 = std::time::Instant::now();
            let start = self.default_path(purpose);
            let start_dir = if matches!(purpose, P::SaveParams | P::LoadParams | P::OpenFile) {
                start.parent().map(Path::to_path_buf).unwrap_or_default()
            } else {
                start.clone()
            };
            let d = rfd::FileDialog::new().set_title(purpose.question()).set_directory(&start_dir);
            let picked = match purpose {
                P::OpenFile => d.pick_file(),
                P::OpenFolder | P::ExportSteps | P::ExportView => d.pick_folder(),
                P::LoadParams => d.add_filter("parameters", &["toml"]).pick_file(),
                P::SaveParams => d.add_filter("parameters", &["toml"]).set_file_name("params.toml").save_file(),
            };
            if picked.is_some() || t0.elapsed() > std::time::Duration::from_millis(300) {
                return picked;
            }
            self.no_dialog = true;
        }
        let note = if self.dialogs {
            "No file dialog can open here (no xdg desktop portal); type the path instead."
        } else {
            "Type the path (Tab completes)."
        };
        if self.dialogs {
            self.send(Command::Notify(Message::info(note)));
        }
        let text = self.default_path(purpose).display().to_string();
        self.path_prompt = Some(path_prompt::PathPrompt { purpose, text, note: note.to_string() });
        None
    }

    /// Where the path field starts: exports go to `fpalab-export/` beside the session (or the file, or the
    /// current folder for the demo); parameters beside their file; opening starts in the open folder.
    pub fn default_path(&self, purpose: path_prompt::Purpose) -> PathBuf {
        use path_prompt::Purpose as P;
        let cwd = std::env::current_dir().unwrap_or_default();
        let base = crate::workbench::default_dir(&self.core.state).unwrap_or(cwd);
        match purpose {
            P::ExportSteps | P::ExportView => self.export_dir.clone().unwrap_or_else(|| base.join("fpalab-export")),
            P::SaveParams | P::LoadParams => {
                self.core.state.params_path.clone().unwrap_or_else(|| base.join("params.toml"))
            }
            P::OpenFile | P::OpenFolder => {
                let mut s = base.display().to_string();
                s.push(std::path::MAIN_SEPARATOR);
                PathBuf::from(s)
            }
        }
    }

    /// Do what the path was asked for.
    fn finish_path(&mut self, purpose: path_prompt::Purpose, path: PathBuf) {
        use path_prompt::Purpose as P;
        match purpose {
            P::OpenFile | P::OpenFolder => self.open(load::Request::Path(path)),
            P::LoadParams => self.load_params(&path),
            P::SaveParams => self.send(Command::SaveParamsTo(path)),
            P::ExportSteps | P::ExportView => {
                if let Err(e) = std::fs::create_dir_all(&path) {
                    let text = format!("cannot create the export folder {}: {e}", path.display());
                    return self.send(Command::Notify(Message::error(text)));
                }
                self.export_dir = Some(path);
                if purpose == P::ExportSteps {
                    self.export_steps();
                } else {
                    self.export_view();
                }
            }
        }
    }

    fn path_prompt_ui(&mut self, ctx: &egui::Context) {
        let Some(p) = &mut self.path_prompt else { return };
        let purpose = p.purpose;
        match path_prompt::prompt_ui(ctx, p) {
            Some(Some(path)) => {
                self.path_prompt = None;
                self.finish_path(purpose, path);
            }
            Some(None) => self.path_prompt = None,
            None => {}
        }
    }

    fn menu_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Command>) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open file…  (Ctrl+O)").clicked() {
                    self.open_dialog(false);
                }
                if ui.button("Open folder…").clicked() {
                    self.open_dialog(true);
                }
                ui.menu_button("Recent", |ui| {
                    if self.core.state.recent.is_empty() {
                        ui.weak("nothing yet");
                    }
                    for p in self.core.state.recent.clone() {
                        if ui.button(p.display().to_string()).clicked() {
                            self.open(load::Request::Path(p));
                        }
                    }
                });
                if ui.button("Open demo (synthetic, 2 min)").clicked() {
                    self.open(load::Request::Demo { duration_s: 120.0 });
                }
                if ui.button("Open demo (synthetic, 10 min)").clicked() {
                    self.open(load::Request::Demo { duration_s: 600.0 });
                }
                ui.separator();
                if ui.button("Load parameters…").clicked() {
                    self.load_params_dialog();
                }
                if ui.button("Save parameters  (Ctrl+S)").clicked() {
                    self.save_params(false);
                }
                if ui.button("Save parameters as…").clicked() {
                    self.save_params(true);
                }
                ui.separator();
                if ui.button("Export step table CSV  (Ctrl+E)").clicked() {
                    self.export_steps();
                }
                if ui.button("Export view as SVG + PNG  (Ctrl+Shift+E)").clicked() {
                    self.export_view();
                }
            });
            ui.menu_button("View", |ui| {
                for (k, v) in View::ALL.into_iter().enumerate() {
                    if ui.button(format!("{}  (Ctrl+{})", v.label(), k + 1)).clicked() {
                        out.push(Command::SetView(v));
                        out.push(Command::SetDashboard(false));
                    }
                }
                if ui.button("All views  (Ctrl+D)").clicked() {
                    out.push(Command::SetDashboard(!self.core.state.dashboard));
                }
                ui.separator();
                let dark = self.dark.unwrap_or(ui.visuals().dark_mode);
                if ui.button(if dark { "Light theme  (Ctrl+T)" } else { "Dark theme  (Ctrl+T)" }).clicked() {
                    self.dark = Some(!dark);
                }
            });
            ui.menu_button("Compare", |ui| {
                if ui.button("Pin current parameters as A").clicked() {
                    out.push(Command::PinA);
                }
                if ui.add_enabled(self.core.state.pinned.is_some(), egui::Button::new("Restore A")).clicked() {
                    out.push(Command::RestoreA);
                }
                if ui.add_enabled(self.core.state.pinned.is_some(), egui::Button::new("Unpin A")).clicked() {
                    out.push(Command::UnpinA);
                }
            });
            ui.menu_button("Help", |ui| {
                if ui.button("Keyboard shortcuts  (F1)").clicked() {
                    self.show_help = true;
                }
            });
            if ui.button("Export step table").clicked() {
                self.export_steps();
            }
            if ui.button("Export view").on_hover_text("SVG + PNG of the current view, parameters stamped").clicked() {
                self.export_view();
            }
        });
    }

    fn status_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Command>) {
        ui.horizontal(|ui| {
            if let Some(job) = &self.core.job {
                ui.spinner();
                ui.add(egui::ProgressBar::new(job.progress.fraction()).desired_width(160.0).text(job.progress.stage()));
                ui.label(format!("loading {}", job.what));
            }
            // A slot of fixed width for the background state, so nothing after it moves when it changes.
            let fresh = self.core.stats.freshness(&self.core.state);
            let slot = egui::vec2(130.0, ui.spacing().interact_size.y);
            ui.allocate_ui_with_layout(slot, egui::Layout::left_to_right(egui::Align::Center), |ui| {
                ui.set_min_size(slot);
                match fresh {
                    stats::Freshness::Recomputing => {
                        ui.spinner();
                        ui.label(egui::RichText::new("recomputing").color(ui.visuals().warn_fg_color))
                            .on_hover_text("validation against mocap is running in the background");
                    }
                    stats::Freshness::LastValid => {
                        ui.label(egui::RichText::new("last valid results").color(ui.visuals().error_fg_color))
                            .on_hover_text(format!(
                                "the parameters are invalid: nothing is recomputed; the statistics are those of \
                                 parameters {}",
                                self.core.stats.params_hash
                            ));
                    }
                    stats::Freshness::Current => {
                        ui.weak("up to date").on_hover_text("the background validation matches these parameters");
                    }
                }
            });
            ui.separator();
            let n = state::stride_count(&self.core.state);
            ui.label(format!("strides: {n}"));
            ui.separator();
            let est = if self.core.state.results.error.is_some() {
                "estimator: not run (invalid parameters)".to_string()
            } else {
                format!("estimator {:.2} ms", self.core.state.results.compute_ms)
            };
            ui.label(format!("{est} · frame {:.1} ms", self.last_frame_ms));
            if let Some(st) = state::selected_stride(&self.core.state) {
                ui.separator();
                ui.label(format!("selected stride {} ({:.2} s)", st.index, st.t_start_s));
            }
        });
        self.notifications_ui(ui, out);
    }

    /// The newest message on one line (errors in red), with "dismiss" and, when there are more, a
    /// button listing them all; the estimator's warnings in the same way. One line each at most, so
    /// notifications never take the plots' height.
    fn notifications_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Command>) {
        let msgs = self.core.state.messages.clone();
        if let Some((i, m)) = msgs.iter().enumerate().next_back() {
            ui.horizontal(|ui| {
                if ui.small_button("x").on_hover_text("dismiss this message").clicked() {
                    out.push(Command::DismissMessage(i));
                }
                if msgs.len() > 1 {
                    ui.menu_button(format!("{} more", msgs.len() - 1), |ui| {
                        for (k, m) in msgs.iter().enumerate().rev().skip(1) {
                            ui.horizontal(|ui| {
                                if ui.small_button("x").on_hover_text("dismiss").clicked() {
                                    out.push(Command::DismissMessage(k));
                                }
                                let color =
                                    if m.error { ui.visuals().error_fg_color } else { ui.visuals().text_color() };
                                ui.colored_label(color, &m.text);
                            });
                        }
                        if ui.button("dismiss all").clicked() {
                            for k in (0..msgs.len()).rev() {
                                out.push(Command::DismissMessage(k));
                            }
                        }
                    });
                }
                let color = if m.error { ui.visuals().error_fg_color } else { ui.visuals().text_color() };
                ui.add(egui::Label::new(egui::RichText::new(&m.text).color(color)).truncate()).on_hover_text(&m.text);
            });
        }
        let current = &self.core.state.results.warnings;
        self.dismissed_warnings.retain(|w| current.contains(w));
        let warnings: Vec<String> = self
            .core
            .state
            .results
            .warnings
            .iter()
            .filter(|w| !self.dismissed_warnings.contains(*w))
            .cloned()
            .collect();
        if let Some(w) = warnings.first() {
            ui.horizontal(|ui| {
                if ui
                    .small_button("x")
                    .on_hover_text("hide this warning (it comes back if the results change)")
                    .clicked()
                {
                    self.dismissed_warnings.insert(w.clone());
                }
                if warnings.len() > 1 {
                    ui.menu_button(format!("{} more warnings", warnings.len() - 1), |ui| {
                        for w in &warnings[1..] {
                            ui.colored_label(ui.visuals().warn_fg_color, w);
                        }
                    });
                }
                ui.add(egui::Label::new(egui::RichText::new(w).color(ui.visuals().warn_fg_color)).truncate())
                    .on_hover_text(w);
            });
        }
    }

    fn tree_ui(&mut self, ui: &mut egui::Ui) {
        let current = self.core.state.dataset.as_ref().map(|d| (d.participant.clone(), d.trial.clone()));
        let mut req = None;
        let trial_buttons = |ui: &mut egui::Ui, s: &crate::model::Session, req: &mut Option<load::Request>| {
            for t in &s.trials {
                let sel = current.as_ref().is_some_and(|(p, tr)| p == &s.participant && tr == &t.name);
                let text = format!("{} ({})", t.name, t.condition.as_str());
                if ui.selectable_label(sel, text).clicked() && !sel {
                    *req = Some(load::Request::Trial { session: Box::new(s.clone()), trial: t.name.clone() });
                }
            }
        };
        match &self.core.state.source {
            Source::Nothing => {
                ui.label("Nothing open. Drop a file or folder here, or use File > Open.");
            }
            Source::Demo => {
                ui.label(egui::RichText::new("Synthetic demo recording").strong());
            }
            Source::Single(p) => {
                ui.label(egui::RichText::new(p.display().to_string()).strong());
                if let Some(r) = self.sensor_picker_ui(ui, p) {
                    req = Some(r);
                }
            }
            Source::Session(s) => {
                ui.strong(format!("Session {} ({} foot)", s.participant, s.side.as_str()));
                trial_buttons(ui, s, &mut req);
            }
            Source::Cohort(c) => {
                ui.strong(format!("Cohort {} ({} participants)", c.root.display(), c.sessions.len()));
                for s in &c.sessions {
                    egui::CollapsingHeader::new(format!("{} ({})", s.participant, s.side.as_str()))
                        .default_open(current.as_ref().is_some_and(|(p, _)| p == &s.participant))
                        .show(ui, |ui| trial_buttons(ui, s, &mut req));
                }
            }
        }
        if let Some(r) = req {
            self.open(r);
        }
    }

    /// The sensor of a Movella DOT Server file that holds several: which one is shown, and the others to
    /// switch to (nothing is loaded until one is chosen).
    fn sensor_picker_ui(&self, ui: &mut egui::Ui, path: &Path) -> Option<load::Request> {
        let s = &self.core.state;
        if s.imu_sensors.is_empty() {
            return None;
        }
        let mut req = None;
        ui.horizontal(|ui| {
            let lbl = ui.label("sensor");
            let same = |a: &str| s.imu_sensor.as_deref().is_some_and(|b| crate::io::dot_server::same_address(a, b));
            let shown = s.imu_sensor.clone().unwrap_or_else(|| format!("choose one of {}…", s.imu_sensors.len()));
            egui::ComboBox::from_id_salt("imu_sensor")
                .selected_text(shown)
                .show_ui(ui, |ui| {
                    for x in &s.imu_sensors {
                        let text = format!(
                            "{} · {} rows · {:.0} Hz · {:.0} s{}",
                            x.address,
                            x.rows,
                            x.rate_hz,
                            x.duration_s,
                            if x.gaps > 0 { format!(" · {} gaps", x.gaps) } else { String::new() }
                        );
                        if ui.selectable_label(same(&x.address), text).clicked() && !same(&x.address) {
                            req =
                                Some(load::Request::ImuSensor { path: path.to_path_buf(), sensor: x.address.clone() });
                        }
                    }
                })
                .response
                .labelled_by(lbl.id)
                .on_hover_text("this Movella DOT Server file holds several sensors (`--sensor` on the command line)");
        });
        if s.imu_sensor.is_none() {
            ui.weak(format!("{} sensors in this file: choose the one to analyse", s.imu_sensors.len()));
        }
        req
    }

    fn params_file_ui(&mut self, ui: &mut egui::Ui, out: &mut Vec<Command>) {
        let _ = out;
        ui.horizontal(|ui| {
            if ui.button("Load TOML…").clicked() {
                self.load_params_dialog();
            }
            if ui.button("Save TOML").clicked() {
                self.save_params(false);
            }
            if ui.button("Save as…").clicked() {
                self.save_params(true);
            }
        });
        match &self.core.state.params_path {
            Some(p) => ui.weak(format!("file: {}", p.display())),
            None => ui.weak("not saved yet (same format as `fpalab --params FILE`)"),
        };
    }

    fn load_params_dialog(&mut self) {
        if let Some(p) = self.ask_path(path_prompt::Purpose::LoadParams) {
            self.load_params(&p);
        }
    }

    /// Load a parameter TOML file (errors go to the message bar).
    pub fn load_params(&mut self, path: &Path) {
        self.send(Command::LoadParamsFile(path.to_path_buf()));
    }

    fn save_params(&mut self, ask_path: bool) {
        let path = match (&self.core.state.params_path, ask_path) {
            (Some(p), false) => Some(p.clone()),
            _ => match &self.export_dir {
                // Tests: straight into their folder.
                Some(d) if !self.dialogs => Some(d.join("params.toml")),
                _ => self.ask_path(path_prompt::Purpose::SaveParams),
            },
        };
        if let Some(p) = path {
            self.send(Command::SaveParamsTo(p));
        }
    }

    /// The first file a pending write would overwrite (tests answer with [`Workbench::answer_overwrite`]).
    pub fn pending_overwrite(&self) -> Option<&Path> {
        self.core.pending_overwrite()
    }

    /// Answer the pending "overwrite?" question.
    pub fn answer_overwrite(&mut self, yes: bool) {
        self.send(Command::AnswerOverwrite(yes));
    }

    fn overwrite_modal_ui(&mut self, ctx: &egui::Context) {
        let Some(w) = &self.core.state.pending_write else { return };
        let existing: Vec<String> = w.existing().iter().map(|p| p.display().to_string()).collect();
        let mut answer = None;
        egui::Modal::new(egui::Id::unique("overwrite")).show(ctx, |ui| {
            ui.label("These files exist already:");
            for e in &existing {
                ui.monospace(e);
            }
            ui.label("Overwrite them?");
            ui.horizontal(|ui| {
                if ui.button("Overwrite").clicked() {
                    answer = Some(true);
                }
                if ui.button("Cancel").clicked() {
                    answer = Some(false);
                }
            });
        });
        if let Some(a) = answer {
            self.answer_overwrite(a);
        }
    }

    /// Where exports go: the folder chosen before (or the tests'), else one the user picks (dialog or
    /// the in-app path field, which then finishes the export itself).
    fn export_folder(&mut self, purpose: path_prompt::Purpose) -> Option<PathBuf> {
        if let Some(d) = &self.export_dir {
            return Some(d.clone());
        }
        let picked = self.ask_path(purpose);
        if picked.is_some() {
            self.export_dir = picked.clone();
        }
        picked
    }

    /// Export the step table (CSV, parameters in `#` lines) and the parameter set (TOML) of the current trial.
    pub fn export_steps(&mut self) {
        if self.core.state.results.estimate.is_none() {
            self.send(Command::Notify(Message::error("nothing to export: no results")));
            return;
        }
        let Some(dir) = self.export_folder(path_prompt::Purpose::ExportSteps) else { return };
        self.send(Command::ExportSteps { dir });
    }

    /// Export the current view as SVG and PNG through the library's figure renderer, plus the parameters.
    pub fn export_view(&mut self) {
        let view = self.core.state.view;
        if crate::workbench::figure::view_figure(&self.core.state, view, self.view3d.camera.frame).is_none() {
            self.send(Command::Notify(Message::error(format!("nothing to export in the {} view", view.label()))));
            return;
        }
        let Some(dir) = self.export_folder(path_prompt::Purpose::ExportView) else { return };
        self.send(Command::ExportFigure { dir, view, frame: self.view3d.camera.frame });
    }
}

impl eframe::App for Workbench {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        Workbench::ui(self, ui);
    }
    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.persisted());
    }
}
