//! The time-series and per-step views (egui_plot). They read the state and push commands.

use super::decimate;
use super::state::{self, AppState, Command};
use crate::estimate::{flags_to_string, Estimate, Stride};
pub use crate::workbench::derived::{
    param_differences, per_stride_reference, pinned_estimate, reference_of, stride_at,
};
use egui::Color32;
use egui_plot::{HLine, Legend, Line, LineStyle, Plot, PlotPoint, Points, Span, VLine};

/// Colours shared by every view (and the exports' legends).
pub const PDP: Color32 = Color32::from_rgb(31, 119, 180);
pub const TRAJ: Color32 = Color32::from_rgb(255, 127, 14);
pub const OPTICAL: Color32 = Color32::from_rgb(44, 160, 44);
pub const EXCLUDED: Color32 = Color32::from_gray(150);
/// Translucent fills (premultiplied: colour × alpha / 255, so they blend instead of adding light).
pub const STANCE_FILL: Color32 = Color32::from_rgba_premultiplied(12, 31, 12, 50);
pub const SELECTED_FILL: Color32 = Color32::from_rgba_premultiplied(39, 12, 39, 50);

/// The plot's legend, left out where the plot is small (the all-views grid) so it does not cover the data.
pub fn legend_if_room<'a>(plot: Plot<'a>, ui: &egui::Ui) -> Plot<'a> {
    legend_if(plot, ui.available_width() >= 600.0)
}

fn legend_if(plot: Plot<'_>, show: bool) -> Plot<'_> {
    if show {
        // In the order the items are added (the same in every panel), not alphabetical.
        plot.legend(Legend::default().follow_insertion_order(true))
    } else {
        plot
    }
}
/// Axis labels and tick spacing that fit the plot: x tick labels from 30 px apart (egui_plot's default
/// wants 60 px, which leaves a small plot with a single "0" tick; a label wider than its spacing is still
/// skipped, so they never overlap) and the short y label when the full one is longer than the plot is
/// high (a rotated label longer than its plot runs into the neighbouring plot's).
pub fn axes<'a>(plot: Plot<'a>, x: &str, y: &str, y_short: &str, height: f32) -> Plot<'a> {
    // ~7 px per character of the default 14 px proportional font.
    let y = if text_fits(y, height) { y } else { y_short };
    plot.custom_x_axes(vec![egui_plot::AxisHints::new_x()
        .label_spacing(30.0..=50.0)
        .formatter(|m, _| tick_label(m.value, m.step_size))])
        .x_grid_spacer(egui_plot::uniform_grid_spacer(steps_125))
        // y likewise, labels from 18 px apart: egui_plot's powers of ten left a 100 px FPA plot of −25…35°
        // with the "0" tick alone (10° steps are 17 px there, the next, 100°, is off the plot).
        .custom_y_axes(vec![egui_plot::AxisHints::new_y()
            .label_spacing(16.0..=22.0)
            .formatter(|m, _| tick_label(m.value, m.step_size))])
        .y_grid_spacer(egui_plot::uniform_grid_spacer(steps_125_y))
        .x_axis_label(x.to_string())
        .y_axis_label(y.to_string())
        .y_axis_min_width(48.0)
}

/// A tick label with as many decimals as its grid step needs: 0.5 → "0.5", 0.05 → "0.05", 2 → "2".
/// egui_plot's default rounds the step's decimals (0.5 → 0 decimals), which on the 1-2-5 ladder of
/// [`steps_125`] printed 0, 0, 1, 1, 2, 2 for ticks 0.5 s apart.
pub fn tick_label(value: f64, step: f64) -> String {
    let decimals = if step.is_finite() && step > 0.0 { (-step.log10() - 1e-9).ceil().max(0.0) as usize } else { 0 };
    let v = if value.abs() < step.abs() * 1e-6 { 0.0 } else { value };
    format!("{v:.decimals$}")
}

/// The smallest of 1, 2, 5 × 10ⁿ that is ≥ `x` (> 0).
pub fn nice_ge(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * p).find(|v| *v >= x * (1.0 - 1e-12)).unwrap_or(10.0 * p)
}

/// Grid steps on a 1-2-5 ladder: the finest ≥ 8 px apart (egui_plot's minimum), the labelled ones ≥ 40 px
/// (egui_plot's own powers of ten jump from 20 px to 200 px, so a 130 px plot of 60 s got one label).
fn steps_125(input: egui_plot::GridInput) -> [f64; 3] {
    steps_125_from(input, 40.0)
}

/// The y axis's: labelled steps from 18 px apart (a label is one line high, not a number wide).
fn steps_125_y(input: egui_plot::GridInput) -> [f64; 3] {
    steps_125_from(input, 18.0)
}

/// The finest step ≥ 8 px (`base_step_size`), one ≥ `label_px`, and one 4 × that.
fn steps_125_from(input: egui_plot::GridInput, label_px: f64) -> [f64; 3] {
    let s0 = nice_ge(input.base_step_size);
    let s1 = nice_ge(input.base_step_size * label_px / 8.0);
    let s2 = nice_ge(s1 * 4.0);
    [s0, s1, s2]
}

/// Whether `text` in the default font (~7 px a character) fits in `px` points with a little margin.
pub fn text_fits(text: &str, px: f32) -> bool {
    (text.chars().count() as f32) * 7.0 + 16.0 <= px
}

pub const THRESHOLD: Color32 = Color32::from_rgb(214, 39, 40);
/// The pinned parameter set "A" (hollow markers, dashed lines): PDP and trajectory.
pub const PDP_A: Color32 = Color32::from_rgb(148, 103, 189);
pub const TRAJ_A: Color32 = Color32::from_rgb(140, 86, 75);

/// The compare bar: pin the current parameters as "A"; when pinned, A and B's stride counts and differences.
pub fn compare_bar_ui(ui: &mut egui::Ui, s: &AppState, out: &mut Vec<Command>) {
    ui.horizontal_wrapped(|ui| match &s.pinned {
        None => {
            if ui
                .button("Pin as A")
                .on_hover_text("compare two parameter sets: pin these as A, then change the parameters (B = current)")
                .clicked()
            {
                out.push(Command::PinA);
            }
            ui.weak("compare: pin the current parameters, change them, see A and B overlaid");
        }
        Some(a) => {
            let na = a.estimate.as_ref().map_or(0, |e| e.strides.len());
            let nb = state::stride_count(s);
            ui.strong("A vs B");
            ui.label(format!("A (pinned): {na} strides · B (current): {nb} strides"));
            if let Some(e) = &a.error {
                ui.colored_label(ui.visuals().error_fg_color, format!("A: {e}"));
            }
            let d = param_differences(&a.params, &s.params);
            let text = if d.is_empty() { "same parameters".to_string() } else { d.join(", ") };
            ui.add(egui::Label::new(egui::RichText::new(text).weak()).truncate()).on_hover_text(d.join("\n"));
            if ui.button("Restore A").on_hover_text("make A the current parameters").clicked() {
                out.push(Command::RestoreA);
            }
            if ui.button("Unpin A").clicked() {
                out.push(Command::UnpinA);
            }
        }
    });
}

/// Id linking the x axes and cursors of every time plot of what is open. It names the recording, so the
/// plots of another trial start on that trial's whole time range (with one id for all, opening the 10-minute
/// trial after a 60 s one kept showing 0–65 s: egui remembers a plot's bounds by its id).
pub fn time_link(s: &AppState) -> egui::Id {
    egui::Id::unique(("fpalab_time_axis", data_key(s)))
}

/// What is open, as a key for plot ids: the recording's path, its label (trial, sensor) and its length.
pub fn data_key(s: &AppState) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    if let Some(d) = &s.dataset {
        (&d.imu_path, &d.label, d.signals.time_s.len()).hash(&mut h);
    }
    h.finish()
}

/// Shown where a view has nothing to draw, saying why.
pub fn empty_ui(ui: &mut egui::Ui, s: &AppState) {
    ui.centered_and_justified(|ui| {
        let text = if let Some(err) = &s.results.error {
            format!("No results: {err}")
        } else if s.dataset.is_none() {
            "Nothing loaded. Open a session, a cohort or an IMU file (File > Open, drag and drop, or File > Open demo)."
                .to_string()
        } else {
            "No strides detected with these parameters.".to_string()
        };
        ui.label(text);
    });
}

/// The exclusion reasons counted and explained (moved to the shared core: the terminal workbench uses them).
pub use crate::workbench::derived::{exclusion_counts, exclusion_hint};

/// The banners over the views: the parameters are invalid or the estimator failed (the views then
/// show the last valid results), the result is implausible (the cause named), and most strides are left
/// out (with the reasons counted).
pub fn banners_ui(ui: &mut egui::Ui, s: &AppState) {
    if let Some(err) = &s.results.error {
        let invalid = !super::params_ui::field_errors(&s.params).is_empty();
        let head = if invalid { "Invalid parameters" } else { "The estimator could not run" };
        let tail = match &s.results.estimate {
            Some(_) => format!(
                "The views show the last valid results (parameters {}); fix the field marked in red or reset it.",
                s.results.params_hash
            ),
            None => "No results to show.".to_string(),
        };
        banner(ui, ui.visuals().error_fg_color, head, &format!("{err}. {tail}"));
    }
    // The plausibility checks (estimate::plausibility): a result that cannot be trusted, with its likely
    // cause, over every view (in the status bar's one line they were easy to miss among the other warnings).
    let implausible: Vec<&str> =
        s.results.warnings.iter().filter_map(|w| w.strip_prefix("plausibility:")).map(str::trim).collect();
    if let Some(first) = implausible.first() {
        let more = match implausible.len() {
            1 => String::new(),
            n => format!(" (and {} more: hover)", n - 1),
        };
        banner(ui, ui.visuals().warn_fg_color, "Results may not be trusted", &format!("{first}{more}"))
            .on_hover_text(implausible.join("\n"));
        ui.add_space(2.0);
    }
    if let Some((head, counts)) = crate::workbench::derived::exclusion_note(s) {
        let hints: Vec<String> =
            counts.iter().filter_map(|(r, _)| exclusion_hint(r).map(|h| format!("{r}: {h}"))).collect();
        banner(ui, ui.visuals().warn_fg_color, &head, &crate::workbench::derived::reasons_text(&counts))
            .on_hover_text(hints.join("\n"));
        ui.add_space(2.0);
    }
}

/// One line, framed in `color`: the headline, then the details cut at the right edge (whole on hover),
/// so a banner never takes more than a line of the plots' height.
fn banner(ui: &mut egui::Ui, color: Color32, head: &str, text: &str) -> egui::Response {
    let r = egui::Frame::new()
        .stroke(egui::Stroke::new(1.0, color))
        .corner_radius(3.0)
        .inner_margin(egui::Margin::symmetric(6, 3))
        .show(ui, |ui| {
            ui.set_width(ui.available_width());
            ui.horizontal(|ui| {
                ui.label(egui::RichText::new(head).color(color).strong());
                ui.add(egui::Label::new(text).truncate());
            });
        })
        .response;
    r.on_hover_text(format!("{head}: {text}"))
}

/// The time range of a trial's samples, s (a 1 s range when there are none).
pub fn time_range(t: &[f64]) -> (f64, f64) {
    match (t.first(), t.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b),
        (Some(&a), _) => (a, a + 1.0),
        _ => (0.0, 1.0),
    }
}

fn visible_x(pu: &egui_plot::PlotUi<'_>, t: &[f64]) -> (f64, f64, usize) {
    let b = pu.plot_bounds();
    let (mut x0, mut x1) = (b.min()[0], b.max()[0]);
    // While the plot fits its bounds to the data, draw all of it (else the fit would shrink to the first guess).
    if pu.auto_bounds().x || !(x0.is_finite() && x1.is_finite() && x1 > x0) {
        x0 = t.first().copied().unwrap_or(0.0);
        x1 = t.last().copied().unwrap_or(1.0);
    }
    let cols = pu.response().rect.width().max(100.0) as usize;
    (x0, x1, cols)
}

/// Signals view: |a|, local variance, |ω| with thresholds, mid-stance spans, linked time axes.
pub fn signals_ui(ui: &mut egui::Ui, s: &AppState, out: &mut Vec<Command>) {
    let Some(e) = s.results.estimate.clone() else { return empty_ui(ui, s) };
    let det = &e.stance;
    let p = &s.params.stance;
    let t = &e.time_s;
    let small = ui.available_width() < 500.0;
    let h = ((ui.available_height() - if small { 4.0 } else { 30.0 }) / 3.0).max(if small { 40.0 } else { 80.0 });
    let info = format!(
        "{} samples at {:.1} Hz · {} mid-stances (green) · {} strides · estimator {:.2} ms · click: select stride, drag: pan, scroll/ctrl: zoom, double-click: fit",
        t.len(),
        e.rate_hz,
        det.stances.len(),
        e.strides.len(),
        s.results.compute_ms
    );
    if !small {
        ui.add(egui::Label::new(info).truncate());
    }
    type Row<'a> = (&'a str, &'a str, &'a str, &'a [f64], Vec<(&'a str, f64)>);
    let rows: [Row<'_>; 3] = [
        (
            "|a|",
            "|a| (m/s²)",
            "|a|",
            &det.acc_norm_mps2,
            vec![("threshold", p.acc_norm_min_mps2), ("threshold", p.acc_norm_max_mps2)],
        ),
        ("local variance", "var |a| ((m/s²)²)", "var", &det.acc_var, vec![("threshold", p.acc_var_max)]),
        ("|ω|", "|ω| (deg/s)", "|ω|", &det.gyr_norm_dps, vec![("threshold", p.gyr_norm_max_dps)]),
    ];
    let selected = state::selected_stride(s).map(|st| (st.t_start_s, st.t_end_s));
    let (t_lo, t_hi) = time_range(t);
    for (k, (name, axis, short, y, lines)) in rows.into_iter().enumerate() {
        let x_label = if k == 2 && !small { "time (s)" } else { "" };
        let resp = axes(legend_if_room(Plot::new(("signals", k, data_key(s))), ui), x_label, axis, short, h)
            .height(h)
            .default_x_bounds(t_lo, t_hi)
            .link_axis(time_link(s), [true, false])
            .link_cursor(time_link(s), [true, false])
            .allow_double_click_reset(true)
            .show(ui, |pu| {
                let (x0, x1, cols) = visible_x(pu, t);
                // Legend order, the same in the three panels: signal, threshold(s), selected stride, cursor.
                pu.line(Line::new(name, decimate::min_max(t, y, x0, x1, cols)).color(PDP).width(1.0));
                for (lname, v) in lines {
                    pu.hline(HLine::new(lname, v).color(THRESHOLD).style(LineStyle::dashed_dense()));
                }
                if let Some((a, b)) = selected {
                    selected_span(pu, a, b);
                    // Its edges, in the ring colour of the per-step plots: the legend entry (the span is unnamed).
                    for t in [a, b] {
                        pu.vline(VLine::new(SELECTED_NAME, t).color(SELECTED_RING).width(1.0));
                    }
                }
                if let Some(c) = s.cursor_s {
                    pu.vline(VLine::new("cursor", c).color(Color32::GRAY));
                }
                pu.pointer_coordinate()
            });
        paint_stances(ui, &resp.transform, t, &det.stances);
        click_selects(&resp.response, resp.inner, &e, out);
    }
}

/// Shade the mid-stance phases over a plot: one rectangle per visible stance, neighbours closer than a
/// pixel merged (what a `Span` per stance would show, without hundreds of plot items per frame). When the
/// stances are too dense to tell apart (fewer than 6 pixels each, e.g. a whole 10-minute trial) they are
/// drawn as a strip along the bottom of the plot instead, so the signal stays readable; zoom in for the
/// full-height shading.
fn paint_stances(ui: &egui::Ui, tr: &egui_plot::PlotTransform, t: &[f64], stances: &[crate::stance::Stance]) {
    let frame = *tr.frame();
    let (x0, x1) = (tr.bounds().min()[0], tr.bounds().max()[0]);
    let visible = stances
        .iter()
        .filter(|st| t.get(st.end).is_some_and(|&b| b >= x0) && t.get(st.start).is_some_and(|&a| a <= x1))
        .count();
    let dense = visible > 0 && frame.width() / (visible as f32) < 6.0;
    let y_range = if dense { egui::Rangef::new(frame.bottom() - 6.0, frame.bottom()) } else { frame.y_range() };
    let fill = if dense { Color32::from_rgba_premultiplied(36, 96, 36, 150) } else { STANCE_FILL };
    let painter = ui.painter_at(frame);
    let mut run: Option<(f32, f32)> = None;
    let flush = |r: (f32, f32)| {
        let rect = egui::Rect::from_x_y_ranges(r.0.max(frame.left())..=r.1.min(frame.right()), y_range);
        if rect.width() > 0.0 {
            painter.rect_filled(rect, 0.0, fill);
        }
    };
    for st in stances {
        let (Some(&a), Some(&b)) = (t.get(st.start), t.get(st.end)) else { continue };
        if b < x0 || a > x1 {
            continue;
        }
        let (pa, pb) =
            (tr.position_from_point_x(a), tr.position_from_point_x(b).max(tr.position_from_point_x(a) + 1.0));
        run = match run {
            Some((ra, rb)) if pa - rb < 1.0 => Some((ra, pb.max(rb))),
            Some(r) => {
                flush(r);
                Some((pa, pb))
            }
            None => Some((pa, pb)),
        };
    }
    if let Some(r) = run {
        flush(r);
    }
}

fn click_selects(r: &egui::Response, pointer: Option<PlotPoint>, e: &Estimate, out: &mut Vec<Command>) {
    if r.clicked() {
        if let Some(pt) = pointer {
            out.push(Command::SetCursor(Some(pt.x)));
            out.push(Command::Select(stride_at(&e.strides, pt.x)));
        }
    }
}

/// One drawn point of the per-step plots: the stride it belongs to, its series and where it is.
#[derive(Debug, Clone, Copy)]
pub struct StepPoint {
    pub stride: usize,
    pub series: &'static str,
    pub x: f64,
    pub y: f64,
}

/// The point nearest to `pointer` on screen (both axes), if within `max_px`.
pub fn nearest_point(
    tr: &egui_plot::PlotTransform,
    pts: &[StepPoint],
    pointer: egui::Pos2,
    max_px: f32,
) -> Option<StepPoint> {
    pts.iter()
        .map(|p| (p, tr.position_from_point(&PlotPoint::new(p.x, p.y)).distance(pointer)))
        .filter(|(_, d)| *d <= max_px)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(p, _)| *p)
}

/// The y range that holds every point of `ys` with a 8 % margin (at least ±1°), if any.
pub fn fit_range(ys: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) =
        ys.filter(|y| y.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    let m = ((hi - lo) * 0.08).max(1.0);
    Some((lo - m, hi + m))
}

/// Highlight colour of the selected stride's points (a ring around each).
pub const SELECTED_RING: Color32 = Color32::from_rgb(200, 40, 200);
/// Radius of that ring, points (the points themselves are 2.5).
pub const SELECTED_RING_RADIUS: f32 = 6.0;
/// The selection's legend entry.
const SELECTED_NAME: &str = "selected stride";

/// The selected stride's time span, shaded. Unnamed: egui_plot writes a span's name inside it, cut to
/// "s…" in a stride a few pixels wide; the legend entry comes from the ring (or the span's edges) instead.
fn selected_span(pu: &mut egui_plot::PlotUi<'_>, t0_s: f64, t1_s: f64) {
    pu.span(Span::new("", t0_s..=t1_s).fill(SELECTED_FILL));
}

/// The id of a per-step plot (the FPA plot, or with `lower` the IMU − optical one) for what is open and
/// the y-range choice (`fit_used`): a fixed id, so its bounds can be read back from egui_plot's memory.
pub fn steps_plot_id(s: &AppState, lower: bool, fit_used: bool) -> egui::Id {
    egui::Id::unique(("fpalab_steps_plot", lower, fit_used, data_key(s)))
}

/// The y range of the per-step plots: fitted to the strides used in the statistics, or to every stride.
fn y_fit_ui(ui: &mut egui::Ui, small: bool) -> bool {
    let id = egui::Id::unique("fpalab_steps_fit_used");
    let mut fit_used: bool = ui.data(|d| d.get_temp(id)).unwrap_or(true);
    if small {
        return fit_used;
    }
    ui.horizontal(|ui| {
        ui.label("y range:");
        ui.selectable_value(&mut fit_used, true, "used strides")
            .on_hover_text("fit the y axis to the strides used in the statistics (outliers may fall outside)");
        ui.selectable_value(&mut fit_used, false, "all strides").on_hover_text("fit the y axis to every stride");
        ui.weak("double-click a plot to fit it again");
    });
    ui.data_mut(|d| d.insert_temp(id, fit_used));
    fit_used
}

/// Per-step FPA view: PDP, trajectory and optical FPA against time; the difference to optical below.
/// The two plots share their time axis (with each other and the signals); hover shows the point nearest
/// the pointer, a click selects its stride, and the selected stride's points are ringed.
pub fn steps_ui(ui: &mut egui::Ui, s: &AppState, out: &mut Vec<Command>) {
    let Some(e) = s.results.estimate.clone() else { return empty_ui(ui, s) };
    if e.strides.is_empty() {
        return empty_ui(ui, s);
    }
    let (opt, exc) = per_stride_reference(s);
    let has_ref = opt.iter().any(|o| o.is_some());
    let n_excl = exc.iter().filter(|x| x.is_some()).count();
    let small = ui.available_width() < 500.0;
    let counts =
        format!("{} strides: {} used, {} excluded or flagged", e.strides.len(), e.strides.len() - n_excl, n_excl);
    if small {
        ui.add(egui::Label::new(counts).truncate());
    } else {
        ui.horizontal_wrapped(|ui| {
            ui.label(format!("{counts} (grey; hover a point for the reason). Click a point to select its stride."));
        });
    }
    let fit_used = y_fit_ui(ui, small);
    // The feedback lane below the plots (not in a small all-views cell), its height kept first.
    let lane_plot_h = super::feedback::lane_plot_height(ui.available_height());
    let lane_h = if small { 0.0 } else { super::feedback::lane_height(ui, s, lane_plot_h) };
    let avail = ui.available_height() - lane_h;
    let h = if has_ref { (avail - 10.0) * 0.6 } else { avail - 4.0 };
    let mid = |st: &Stride| 0.5 * (st.t_start_s + st.t_end_s);
    let sel = s.selected.and_then(|k| e.strides.get(k).map(|st| (k, st)));
    // The pinned set "A": its clean strides, with their optical match.
    let a = pinned_estimate(s).map(|ea| {
        let (oa, xa) = reference_of(s, &ea);
        (ea, oa, xa)
    });
    let b = if a.is_some() { "B " } else { "" };
    let a_series = |f: &dyn Fn(&Stride) -> Option<f64>, minus_optical: bool| -> Vec<[f64; 2]> {
        let Some((ea, oa, xa)) = &a else { return Vec::new() };
        ea.strides
            .iter()
            .enumerate()
            .filter(|(k, _)| xa[*k].is_none())
            .filter_map(|(k, st)| {
                let v = f(st)?;
                let v = if minus_optical { v - oa[k]? } else { v };
                Some([mid(st), v])
            })
            .collect()
    };
    // Every point of the upper plot (FPA) and the lower one (IMU − optical), for hover and fit.
    type Value<'a> = &'a dyn Fn(usize, &Stride) -> Option<f64>;
    let collect = |series: &[(&'static str, Value<'_>)]| -> Vec<StepPoint> {
        let mut pts = Vec::new();
        for (name, f) in series {
            for (k, st) in e.strides.iter().enumerate() {
                if let Some(y) = f(k, st) {
                    pts.push(StepPoint { stride: k, series: name, x: mid(st), y });
                }
            }
        }
        pts
    };
    let pdp = |_: usize, st: &Stride| st.fpa_pdp_deg;
    let traj = |_: usize, st: &Stride| st.fpa_traj_deg;
    let optical = |k: usize, _: &Stride| opt[k];
    let pdp_d = |k: usize, st: &Stride| Some(st.fpa_pdp_deg? - opt[k]?);
    let traj_d = |k: usize, st: &Stride| Some(st.fpa_traj_deg? - opt[k]?);
    let mut upper = collect(&[("PDP", &pdp), ("trajectory", &traj), ("optical", &optical)]);
    // Optical FPAs of excluded strides are not drawn (nor hovered).
    upper.retain(|p| p.series != "optical" || exc[p.stride].is_none());
    let lower = collect(&[("PDP − optical", &pdp_d), ("trajectory − optical", &traj_d)]);
    let used = |p: &&StepPoint| exc[p.stride].is_none();
    let fit_of = |pts: &[StepPoint]| fit_range(pts.iter().filter(|p| !fit_used || used(p)).map(|p| p.y));
    let draw = |pu: &mut egui_plot::PlotUi<'_>, pts: &[StepPoint], names: &[(&'static str, Color32)]| {
        let of = |name: &str, clean: bool| -> Vec<[f64; 2]> {
            pts.iter().filter(|p| p.series == name && used(p) == clean).map(|p| [p.x, p.y]).collect()
        };
        let marker = |name: &str| {
            if name == "optical" {
                egui_plot::MarkerShape::Diamond
            } else {
                egui_plot::MarkerShape::Circle
            }
        };
        // Legend order: the used series, then the excluded points (one entry), then the selection.
        for (name, c) in names {
            pu.points(Points::new(format!("{b}{name}"), of(name, true)).color(*c).radius(2.5).shape(marker(name)));
        }
        for (name, _) in names.iter().filter(|(n, _)| *n != "optical") {
            pu.points(Points::new("excluded or flagged", of(name, false)).color(EXCLUDED).radius(2.0));
        }
        if let Some((k, st)) = sel {
            selected_span(pu, st.t_start_s, st.t_end_s);
            let ring: Vec<[f64; 2]> = pts.iter().filter(|p| p.stride == k).map(|p| [p.x, p.y]).collect();
            pu.points(Points::new(SELECTED_NAME, ring).color(SELECTED_RING).radius(SELECTED_RING_RADIUS).filled(false));
        }
    };
    let with_fit = |plot: Plot<'static>, pts: &[StepPoint]| match fit_of(pts) {
        Some((lo, hi)) => plot.default_y_bounds(lo, hi),
        None => plot,
    };
    // Both plots start on the same time range (the trial's), so linked they show the same span.
    let (t_lo, t_hi) = time_range(&e.time_s);
    let plot = axes(
        legend_if_room(Plot::new("steps_fpa").id(steps_plot_id(s, false, fit_used)), ui),
        "time (s)",
        "FPA (deg, toe-out +)",
        "FPA (deg)",
        h,
    )
    .height(h)
    .default_x_bounds(t_lo, t_hi)
    .link_axis(time_link(s), [true, false])
    .link_cursor(time_link(s), [true, false]);
    let resp = with_fit(plot, &upper).show(ui, |pu| {
        draw(pu, &upper, &[("PDP", PDP), ("trajectory", TRAJ), ("optical", OPTICAL)]);
        if a.is_some() {
            pu.points(
                Points::new("A PDP", a_series(&|st| st.fpa_pdp_deg, false)).color(PDP_A).radius(3.5).filled(false),
            );
            pu.points(
                Points::new("A trajectory", a_series(&|st| st.fpa_traj_deg, false))
                    .color(TRAJ_A)
                    .radius(3.5)
                    .filled(false),
            );
        }
    });
    hover_and_click(&resp, &upper, &e, &exc, &opt, out);
    if has_ref {
        let h2 = ui.available_height() - lane_h - 4.0;
        let plot = axes(
            legend_if_room(Plot::new("steps_diff").id(steps_plot_id(s, true, fit_used)), ui),
            "time (s)",
            "IMU − optical (deg)",
            "diff (deg)",
            h2,
        )
        .height(h2)
        .default_x_bounds(t_lo, t_hi)
        .link_axis(time_link(s), [true, false])
        .link_cursor(time_link(s), [true, false]);
        let resp = with_fit(plot, &lower).show(ui, |pu| {
            pu.hline(HLine::new("", 0.0).color(Color32::GRAY));
            draw(pu, &lower, &[("PDP − optical", PDP), ("trajectory − optical", TRAJ)]);
            if a.is_some() {
                pu.points(
                    Points::new("A PDP − optical", a_series(&|st| st.fpa_pdp_deg, true))
                        .color(PDP_A)
                        .radius(3.5)
                        .filled(false),
                );
                pu.points(
                    Points::new("A trajectory − optical", a_series(&|st| st.fpa_traj_deg, true))
                        .color(TRAJ_A)
                        .radius(3.5)
                        .filled(false),
                );
            }
        });
        hover_and_click(&resp, &lower, &e, &exc, &opt, out);
    }
    if !small {
        super::feedback::lane_ui(ui, s, lane_plot_h, out);
    }
}

/// Tooltip for the point nearest the pointer (within 12 px, both axes); a click selects its stride, or
/// the stride nearest in time when no point is that close.
fn hover_and_click(
    resp: &egui_plot::PlotResponse<()>,
    pts: &[StepPoint],
    e: &Estimate,
    exc: &[Option<String>],
    opt: &[Option<f64>],
    out: &mut Vec<Command>,
) {
    let Some(pos) = resp.response.hover_pos() else { return };
    let near = nearest_point(&resp.transform, pts, pos, 12.0);
    if let Some(p) = near {
        let k = p.stride;
        let st = &e.strides[k];
        let f = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.1}°"));
        let text = format!(
            "{}: {:.1}° — stride {k} ({:.2}–{:.2} s)\nPDP {} · trajectory {} · optical {}\n{}",
            p.series,
            p.y,
            st.t_start_s,
            st.t_end_s,
            f(st.fpa_pdp_deg),
            f(st.fpa_traj_deg),
            f(opt.get(k).copied().flatten()),
            exc.get(k).cloned().flatten().map_or("used in the statistics".to_string(), |r| format!("excluded: {r}"))
        );
        resp.response.clone().on_hover_text_at_pointer(text);
    }
    if resp.response.clicked() {
        let t = resp.transform.value_from_position(pos).x;
        out.push(Command::SetCursor(Some(t)));
        out.push(Command::Select(near.map(|p| p.stride).or_else(|| stride_at(&e.strides, t))));
    }
}

/// Step inspector: accelerations with the PDP (Fig. 6.5), velocities with/without drift correction
/// (Fig. 6.4), the top-view trajectory with the foot and walking vectors, and the numbers.
pub fn inspector_ui(ui: &mut egui::Ui, s: &AppState, out: &mut Vec<Command>) {
    let Some(e) = s.results.estimate.clone() else { return empty_ui(ui, s) };
    if e.strides.is_empty() {
        return empty_ui(ui, s);
    }
    let k = s.selected.unwrap_or(0).min(e.strides.len() - 1);
    if s.selected.is_none() {
        out.push(Command::Select(Some(k)));
    }
    let st = &e.strides[k];
    let Some(tr) = e.traces.stride(k) else { return empty_ui(ui, s) };
    let (opt, exc) = per_stride_reference(s);
    let avail = ui.available_size();
    // Narrow (the all-views grid): the plots one under the other at full width, the numbers below them.
    let narrow = avail.x < 700.0;
    // Both buttons first, so "next" is never the one pushed off a narrow cell's edge.
    ui.horizontal_wrapped(|ui| {
        if ui.button("< previous").on_hover_text("left arrow key").clicked() {
            out.push(Command::SelectPrev);
        }
        if ui.button("next >").on_hover_text("right arrow key").clicked() {
            out.push(Command::SelectNext);
        }
        // Short in a narrow cell, so the row stays one line.
        let n = e.strides.len();
        ui.strong(if narrow { format!("{k} / {n}") } else { format!("stride {k} of {n}") });
    });
    let dt = 1.0 / e.rate_hz;
    // Time since the stride's start: short tick labels (0.2, 0.4, …) instead of 523.2, 523.4, … so the
    // plots get several ticks.
    let tt = |i: usize| i as f64 * dt;
    let comp = |v: &[nalgebra::Vector3<f64>], c: usize| -> Vec<[f64; 2]> {
        v.iter().enumerate().map(|(i, x)| [tt(i), x[c]]).collect()
    };
    let plot_w = if narrow { avail.x - 4.0 } else { (avail.x - 280.0).max(300.0) };
    let layout =
        if narrow { egui::Layout::top_down(egui::Align::Min) } else { egui::Layout::left_to_right(egui::Align::Min) };
    let h = if narrow { (avail.y / 3.0).clamp(90.0, 140.0) } else { ((avail.y - 40.0) / 2.0).max(120.0) };
    let x_label = if narrow { "t (s)" } else { "time in stride (s)" };
    let acc_ui = |ui: &mut egui::Ui| {
        let acc = Plot::new(("insp_acc", k));
        axes(legend_if(acc, !narrow), x_label, "free acc in F (m/s²)", "acc (m/s²)", h).height(h).show(ui, |pu| {
            pu.line(Line::new("a_x", comp(tr.free_acc_f_mps2, 0)).color(PDP.gamma_multiply(0.4)).width(1.0));
            pu.line(Line::new("a_y", comp(tr.free_acc_f_mps2, 1)).color(TRAJ.gamma_multiply(0.4)).width(1.0));
            pu.line(Line::new("a_x smoothed", comp(tr.free_acc_smooth_f_mps2, 0)).color(PDP).width(2.0));
            pu.line(Line::new("a_y smoothed", comp(tr.free_acc_smooth_f_mps2, 1)).color(TRAJ).width(2.0));
            if let Some(i) = st.pdp_sample {
                let t = i.saturating_sub(st.start) as f64 * dt;
                pu.vline(VLine::new("PDP", t).color(THRESHOLD));
            }
        });
    };
    let vel_ui = |ui: &mut egui::Ui| {
        let vel = Plot::new(("insp_vel", k));
        axes(legend_if(vel, !narrow), x_label, "velocity in F (m/s)", "vel (m/s)", h).height(h).show(ui, |pu| {
            for (c, name, col) in [(0, "x", PDP), (1, "y", TRAJ), (2, "z", OPTICAL)] {
                pu.line(
                    Line::new(format!("v_{name} raw"), comp(tr.vel_raw_f_mps, c))
                        .color(col)
                        .style(LineStyle::dashed_loose())
                        .width(1.0),
                );
                pu.line(Line::new(format!("v_{name} corrected"), comp(tr.vel_f_mps, c)).color(col).width(2.0));
            }
        });
    };
    ui.with_layout(layout, |ui| {
        ui.vertical(|ui| {
            ui.set_width(plot_w);
            if narrow {
                acc_ui(ui);
                vel_ui(ui);
            } else {
                ui.columns(2, |cols| {
                    let [c0, c1] = cols else { return };
                    acc_ui(c0);
                    vel_ui(c1);
                });
            }
            let sgn = e.side.sign();
            let top_plot = Plot::new(("insp_top", k));
            let top_plot = if narrow {
                top_plot
            } else {
                // The legend sits top-left and the plot keeps room above the path for it (the legend's
                // height in metres at the plot's scale), so the walking vector (which ends at the right)
                // never runs under it.
                top_plot.legend(Legend::default().follow_insertion_order(true).position(egui_plot::Corner::LeftTop))
            };
            let pts: Vec<[f64; 2]> = tr.pos_f_m.iter().map(|p| [p.x, sgn * p.y]).collect();
            let end = st.end_pos_f_m;
            let len = st.stride_length_m.max(0.3) * 0.5;
            // egui_plot fits its bounds to lines and points, not to arrows: include the arrows' tips.
            let pdp_dir = st.pdp_acc_f_mps2.map(|a| {
                let n = (a.x * a.x + a.y * a.y).sqrt().max(1e-9);
                [-a.x / n * len, -sgn * a.y / n * len]
            });
            let tips: Vec<[f64; 2]> = [[end.x, sgn * end.y], [len, 0.0]].into_iter().chain(pdp_dir).collect();
            let top_plot = match top_view_room(&pts, &tips, plot_w, h, !narrow) {
                Some([x0, x1, y0, y1]) => top_plot.include_x(x0).include_x(x1).include_y(y0).include_y(y1),
                None => top_plot,
            };
            axes(top_plot, "x forward (m)", "toe-out (m)", "toe-out (m)", h).height(h).data_aspect(1.0).show(
                ui,
                |pu| {
                    // Top view in F with the lateral axis flipped for a right foot so toe-out is up for both feet.
                    pu.line(Line::new("trajectory", pts.clone()).color(PDP).width(2.0));
                    pu.arrows(
                        egui_plot::Arrows::new("walking vector", vec![[0.0, 0.0]], vec![[end.x, sgn * end.y]])
                            .color(TRAJ),
                    );
                    pu.arrows(
                        egui_plot::Arrows::new("foot vector (x of F)", vec![[0.0, 0.0]], vec![[len, 0.0]])
                            .color(Color32::GRAY),
                    );
                    if let Some(tip) = pdp_dir {
                        pu.arrows(egui_plot::Arrows::new("PDP direction", vec![[0.0, 0.0]], vec![tip]).color(OPTICAL));
                    }
                },
            );
        });
        ui.vertical(|ui| {
            // As wide as what is left of the view (long texts wrap instead of running off the edge).
            let w = (ui.clip_rect().right() - ui.cursor().left() - 8.0).max(160.0);
            ui.set_max_width(w);
            ui.strong("Numbers");
            let f = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.2}°"));
            egui::Grid::new("insp_numbers").num_columns(2).striped(true).show(ui, |ui| {
                let mut row = |a: &str, b: String| {
                    ui.label(a);
                    ui.add(egui::Label::new(b).wrap());
                    ui.end_row();
                };
                row("FPA PDP", f(st.fpa_pdp_deg));
                row("FPA trajectory", f(st.fpa_traj_deg));
                row("FPA optical", f(opt.get(k).copied().flatten()));
                row("time", format!("{:.2}–{:.2} s", st.t_start_s, st.t_end_s));
                row("duration", format!("{:.3} s", st.duration_s()));
                row("samples", format!("{}–{}", st.start, st.end));
                row("PDP sample", st.pdp_sample.map_or("–".into(), |i| i.to_string()));
                row("stride length", format!("{:.3} m", st.stride_length_m));
                row(
                    "end point F",
                    format!("({:.3}, {:.3}, {:.3}) m", st.end_pos_f_m.x, st.end_pos_f_m.y, st.end_pos_f_m.z),
                );
                row("heading in L", format!("{:.1}°", st.heading_l_deg));
                row("flags", if st.flags.is_empty() { "none".into() } else { flags_to_string(&st.flags) });
                row("status", exc.get(k).cloned().flatten().map_or("used".into(), |r| format!("excluded: {r}")));
            });
            ui.add_space(8.0);
            review_ui(ui, s, k, out);
        });
    });
}

/// The bounds of the step inspector's top view, m: `[x_min, x_max, y_min, y_max]` holding the trajectory
/// `pts` (x forward, y toe-out), the origin and the arrows' `tips`; with `legend`, room above the data for
/// the legend (four rows in the top-left corner). The plot has one scale for both axes
/// (`data_aspect(1.0)`), set by the width or by the height, so the room in metres is the legend's height
/// at whichever scale binds. `w_px` × `h_px`: the plot with its axes. `None` when there is nothing to fit.
pub fn top_view_room(pts: &[[f64; 2]], tips: &[[f64; 2]], w_px: f32, h_px: f32, legend: bool) -> Option<[f64; 4]> {
    let all = pts.iter().chain(tips).copied().chain([[0.0, 0.0]]);
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for [x, y] in all.filter(|p| p[0].is_finite() && p[1].is_finite()) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if x1.partial_cmp(&x0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    if !legend {
        return Some([x0, x1, y0, y1]);
    }
    // The data area: the y axis (48 px) and the x axis with its label (~34 px) off the plot's size.
    let (w, h) = (f64::from(w_px - 48.0).max(50.0), f64::from(h_px - 34.0).max(50.0));
    // Four legend rows of ~20 px and the frame's margins.
    let legend_px = (4.0 * 20.0 + 16.0_f64).min(h * 0.6);
    let (dx, dy) = (x1 - x0, (y1 - y0).max(1e-3));
    let room = (legend_px * dx / w).max(legend_px * dy / (h - legend_px));
    Some([x0, x1, y0, y1 + room * 1.1])
}

/// The reviewer's controls for stride `k` in the step inspector: "Mark excluded…" with a note, or
/// "Un-exclude"; the workbench saves `review.toml` at once.
pub fn review_ui(ui: &mut egui::Ui, s: &AppState, k: usize, out: &mut Vec<Command>) {
    // The numbers column is as wide as its longest row (it may run past the window): keep the review
    // block to a readable width inside what is visible, wrapping the note.
    let w = (ui.clip_rect().right() - ui.cursor().left() - 8.0).clamp(160.0, 280.0);
    ui.allocate_ui_with_layout(egui::vec2(w, 0.0), egui::Layout::top_down(egui::Align::Min), |ui| {
        ui.set_max_width(w);
        review_body_ui(ui, s, k, out);
    });
}

fn review_body_ui(ui: &mut egui::Ui, s: &AppState, k: usize, out: &mut Vec<Command>) {
    let Some(e) = s.results.estimate.clone() else { return };
    let (reasons, stale) = state::review_match(s, &e);
    ui.strong("Review");
    let Some(r) = &s.review else {
        ui.add(
            egui::Label::new(
                egui::RichText::new(
                    "Reviewer exclusions are saved beside a session or an IMU file; open one to mark strides.",
                )
                .weak(),
            )
            .wrap(),
        );
        return;
    };
    let draft_id = egui::Id::unique(("fpalab_review_note", k));
    match reasons.get(k).cloned().flatten() {
        Some(reason) => {
            let note = reason.trim_start_matches(crate::review::REASON_PREFIX).trim_start_matches(": ");
            let text = if note.is_empty() {
                "excluded by a reviewer (no note)".to_string()
            } else {
                format!("excluded by a reviewer ({note})")
            };
            ui.add(egui::Label::new(text).wrap()).on_hover_text(reason.clone());
            if ui.button("Un-exclude").on_hover_text(format!("remove it from {}", r.path.display())).clicked() {
                out.push(Command::Unexclude { stride: k });
            }
        }
        None => {
            let mut note: String = ui.data_mut(|d| d.get_temp::<String>(draft_id)).unwrap_or_default();
            let label = ui.label("note");
            ui.add(
                egui::TextEdit::singleline(&mut note)
                    .hint_text("why this stride is left out")
                    .desired_width(f32::INFINITY),
            )
            .labelled_by(label.id);
            let clicked = ui
                .button("Mark excluded…")
                .on_hover_text(format!("leave this stride out of the statistics; saved to {}", r.path.display()))
                .clicked();
            if clicked {
                out.push(Command::MarkExcluded { stride: k, note: note.trim().to_string() });
                note.clear();
            }
            ui.data_mut(|d| d.insert_temp(draft_id, note));
        }
    }
    let n = reasons.iter().filter(|x| x.is_some()).count();
    ui.add(
        egui::Label::new(egui::RichText::new(format!("{n} stride(s) of this trial excluded by a reviewer")).weak())
            .wrap(),
    );
    if ui.small_button("Reload").on_hover_text(format!("read {} again from disk", r.path.display())).clicked() {
        out.push(Command::ReloadReview);
    }
    if !stale.is_empty() {
        let text: Vec<String> = stale.iter().map(|x| x.to_string()).collect();
        ui.colored_label(ui.visuals().warn_fg_color, format!("{} exclusion(s) name no stride (stale)", stale.len()))
            .on_hover_text(text.join("\n"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_picks_the_point_nearest_on_screen_not_in_time() {
        // 100 s over 1000 px, −60…+60° over 600 px. Stride 0 at 10.0 s / 0°, stride 1 at 10.1 s / 30°:
        // the pointer at 10.1 s, 1° is nearest in time to stride 1 but on screen to stride 0.
        let frame = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1000.0, 600.0));
        let tr = egui_plot::PlotTransform::new(
            frame,
            egui_plot::PlotBounds::from_min_max([0.0, -60.0], [100.0, 60.0]),
            false,
        );
        let pts = [
            StepPoint { stride: 0, series: "PDP", x: 10.0, y: 0.0 },
            StepPoint { stride: 1, series: "PDP", x: 10.1, y: 30.0 },
        ];
        let pointer = tr.position_from_point(&PlotPoint::new(10.1, 1.0));
        assert_eq!(nearest_point(&tr, &pts, pointer, 12.0).map(|p| p.stride), Some(0));
        // Nothing within 12 px: no tooltip.
        let far = tr.position_from_point(&PlotPoint::new(50.0, 15.0));
        assert!(nearest_point(&tr, &pts, far, 12.0).is_none());
    }

    /// The x tick labels a plot prints are all different, for every step of the 1-2-5 ladder from 1 ms to
    /// 100 s (the inspector's 0.2 / 0.5 s steps printed "0 0 1 1 2 2" with egui_plot's default format).
    #[test]
    fn tick_labels_never_repeat() {
        for e in -3..=2 {
            for m in [1.0, 2.0, 5.0] {
                let step = m * 10f64.powi(e);
                let labels: Vec<String> = (-12..=12).map(|i| tick_label(i as f64 * step, step)).collect();
                let mut uniq = labels.clone();
                uniq.dedup();
                assert_eq!(uniq.len(), labels.len(), "step {step}: {labels:?}");
                // … and no more decimals than the step has.
                assert_eq!(tick_label(step, step).parse::<f64>().unwrap(), step, "step {step}");
            }
        }
        assert_eq!(tick_label(0.5, 0.5), "0.5");
        assert_eq!(tick_label(1.5, 0.5), "1.5");
        assert_eq!(tick_label(0.15, 0.05), "0.15");
        assert_eq!(tick_label(120.0, 20.0), "120");
        assert_eq!(tick_label(-1e-17, 0.1), "0.0");
        // A small plot gets several labels: a 100 px high FPA plot of −25…35° (egui_plot's powers of ten
        // labelled only 0) and a 130 px wide plot of 60 s, each step at least its label spacing apart.
        let labels = |lo: f64, hi: f64, px: f64, y: bool| {
            let inp = egui_plot::GridInput { bounds: (lo, hi), base_step_size: (hi - lo) * 8.0 / px };
            let step = if y { steps_125_y(inp)[1] } else { steps_125(inp)[1] };
            assert!(step * px / (hi - lo) >= if y { 16.0 } else { 30.0 }, "labels {step} apart crowd");
            ((hi / step).floor() - (lo / step).ceil()) as i64 + 1
        };
        assert!(labels(-25.0, 35.0, 100.0, true) >= 3);
        assert!(labels(0.0, 60.0, 130.0, false) >= 3);
        assert!(labels(0.0, 1.3, 150.0, false) >= 3);
        assert!(labels(-0.15, 0.15, 55.0, true) >= 3, "the inspector's acceleration in a grid cell");
        // The steps the grid spacer gives are on that ladder.
        let input = |b: f64| egui_plot::GridInput { bounds: (0.0, 3.0), base_step_size: b };
        for b in [0.003, 0.04, 0.07, 0.2, 0.9] {
            for s in steps_125(input(b)).into_iter().chain(steps_125_y(input(b))) {
                let mant = s / 10f64.powf(s.log10().floor());
                assert!([1.0, 2.0, 5.0].iter().any(|m| (m - mant).abs() < 1e-9), "{s}");
            }
        }
    }

    /// The legend's room above the top view: at the scale the plot will have, the band between the data's
    /// top and the plot's top is at least the legend's height, whether the width or the height sets the scale.
    #[test]
    fn the_top_view_keeps_the_legend_clear_of_the_data() {
        // A 1.3 m stride with 10 cm toe-out, drawn 900 × 300 px: a wide, flat plot (the height binds).
        let pts: Vec<[f64; 2]> = (0..=50).map(|i| [i as f64 * 0.026, 0.1 * (i as f64 / 50.0)]).collect();
        // The PDP direction's tip (−0.2, −0.6) lies outside the path: it is in the bounds too.
        let tips = [[1.3, 0.1], [0.65, 0.0], [-0.2, -0.6]];
        assert_eq!(top_view_room(&pts, &tips, 900.0, 300.0, false), Some([-0.2, 1.3, -0.6, 0.1]));
        for (w, h) in [(900.0_f32, 300.0_f32), (400.0, 420.0), (1200.0, 150.0)] {
            let [x0, x1, y0, top] = top_view_room(&pts, &tips, w, h, true).unwrap();
            assert_eq!([x0, x1, y0], [-0.2, 1.3, -0.6]);
            let (dx, dy) = (x1 - x0, top - y0);
            let (wd, hd) = (f64::from(w - 48.0), f64::from(h - 34.0));
            let px_per_m = (wd / dx).min(hd / dy);
            let band_px = (top - 0.1) * px_per_m;
            assert!(band_px >= 96.0_f64.min(hd * 0.6) - 1e-6, "{w}×{h}: {band_px:.0} px above the data");
        }
        assert!(top_view_room(&[], &[], 900.0, 300.0, true).is_none());
    }

    #[test]
    fn grid_steps_follow_1_2_5_and_y_range_fits_used_points() {
        assert_eq!(nice_ge(0.3), 0.5);
        assert_eq!(nice_ge(1.0), 1.0);
        assert_eq!(nice_ge(13.0), 20.0);
        assert_eq!(nice_ge(51.0), 100.0);
        let (lo, hi) = fit_range([-2.0, 4.0, f64::NAN, 1.0].into_iter()).unwrap();
        assert!(lo < -2.0 && hi > 4.0 && hi - lo <= 8.0, "{lo} {hi}"); // ≥ 1° margin each side
        assert!(fit_range(std::iter::empty()).is_none());
    }
}
