//! Drawing one frame of the terminal workbench from [`Tui`] (no state changes here except the remembered
//! pane rectangles and scroll offsets the mouse and the lists need).

use super::app::{param_rows, trials, ChartKind, Column, Focus, Input, Tui, KEYS};
use crate::stream::feedback::Verdict;
use crate::validate::summary::SummaryRow;
use crate::workbench::feedback::{self, FeedbackLane, LaneCue, LaneStride};
use crate::workbench::{decimate, derived, param_edit, state};
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Cell, Chart, Clear, Dataset, GraphType, Paragraph, Row, Table, Wrap};
use ratatui::Frame;

/// Series colours (ignored with `NO_COLOR`, where the markers and legends tell them apart).
const PDP: Color = Color::Rgb(31, 119, 180);
const TRAJ: Color = Color::Rgb(255, 127, 14);
const OPTICAL: Color = Color::Rgb(44, 160, 44);
const THRESHOLD: Color = Color::Rgb(214, 39, 40);
const PINNED: Color = Color::Rgb(148, 103, 189);

impl Tui {
    fn fg(&self, c: Color) -> Style {
        if self.no_color {
            Style::default()
        } else {
            Style::default().fg(c)
        }
    }
    fn sel_style(&self) -> Style {
        Style::default().add_modifier(Modifier::REVERSED)
    }
    fn pane(&self, title: String, focus: Focus) -> Block<'static> {
        let b = Block::bordered().title(title);
        if self.focus == focus {
            b.border_style(Style::default().add_modifier(Modifier::BOLD)).title_style(Modifier::BOLD)
        } else {
            b
        }
    }
}

/// Draw the whole screen.
pub fn draw(t: &mut Tui, f: &mut Frame) {
    let area = f.area();
    let summary_h = summary_height(t).min(area.height / 6).max(2);
    let [header, body, summary, msg, footer] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(6),
        Constraint::Length(summary_h),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(area);
    draw_header(t, f, header);
    let left_w = if area.width >= 140 {
        44
    } else if area.width >= 100 {
        34
    } else {
        26
    };
    let [left, right] = Layout::horizontal([Constraint::Length(left_w), Constraint::Min(20)]).areas(body);
    let n_trials = trials(&t.core.state).len() as u16;
    let trials_h = if n_trials == 0 { 3 } else { (n_trials + 2).min(left.height / 3).max(3) };
    let [tr, pa] = Layout::vertical([Constraint::Length(trials_h), Constraint::Min(3)]).areas(left);
    draw_trials(t, f, tr);
    draw_params(t, f, pa);
    let [table, chart] = Layout::vertical([Constraint::Percentage(45), Constraint::Percentage(55)]).areas(right);
    draw_table(t, f, table);
    draw_chart(t, f, chart);
    draw_summary(t, f, summary);
    draw_message(t, f, msg);
    draw_footer(t, f, footer);
    if t.help {
        draw_help(t, f, area);
    } else if t.show_messages {
        draw_messages(t, f, area);
    } else if t.preset_menu.is_some() {
        draw_preset_menu(t, f, area);
    }
    if t.core.state.pending_write.is_some() {
        draw_overwrite(t, f, area);
    }
}

fn draw_header(t: &Tui, f: &mut Frame, a: Rect) {
    let s = &t.core.state;
    let what = s.dataset.as_ref().map_or("nothing open".to_string(), |d| {
        format!("{} ({}, {})", d.label, d.condition.as_str(), state::side(s).as_str())
    });
    let file = s.params_path.as_ref().and_then(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned());
    let file = match (file, s.params.preset_name()) {
        (Some(f), Some(p)) => format!("{f} = {p}"),
        (Some(f), None) => f,
        (None, Some(p)) => format!("preset {p}"),
        (None, None) => "custom parameters".to_string(),
    };
    let dirty = if state::is_dirty(s) { " *unsaved" } else { "" };
    let busy = if t.core.job.is_some() {
        " · loading…"
    } else if t.core.stats.is_stale(s) {
        " · validating…"
    } else {
        ""
    };
    let text = format!(
        " fpalab · {} strides · {file}{dirty} · {what}{busy} · {} · estimator {:.1} ms",
        state::stride_count(s),
        s.params.hash_hex().chars().take(8).collect::<String>(),
        s.results.compute_ms
    );
    f.render_widget(Paragraph::new(text).style(Style::default().add_modifier(Modifier::REVERSED)), a);
}

fn draw_trials(t: &mut Tui, f: &mut Frame, a: Rect) {
    t.areas.trials = a;
    let s = &t.core.state;
    let list = trials(s);
    let current = s.dataset.as_ref().map(|d| (d.participant.clone(), d.trial.clone()));
    let inner_h = a.height.saturating_sub(2) as usize;
    if t.trial_sel >= list.len() {
        t.trial_sel = list.len().saturating_sub(1);
    }
    t.trial_offset = scroll(t.trial_offset, t.trial_sel, inner_h);
    let lines: Vec<Line> = if list.is_empty() {
        vec![Line::from(match &s.source {
            state::Source::Single(p) => p.file_name().map_or("one file".into(), |n| n.to_string_lossy().into_owned()),
            state::Source::Demo => "synthetic demo".into(),
            _ => "press o to open".into(),
        })]
    } else {
        list.iter()
            .enumerate()
            .skip(t.trial_offset)
            .take(inner_h)
            .map(|(i, (sess, tr))| {
                let open = current.as_ref().is_some_and(|(p, n)| *p == sess.participant && *n == tr.name);
                let text = format!(
                    "{}{} {} ({})",
                    if open { "▶" } else { " " },
                    sess.participant,
                    tr.name,
                    tr.condition.as_str()
                );
                let st = if i == t.trial_sel && t.focus == Focus::Trials { t.sel_style() } else { Style::default() };
                Line::styled(text, st)
            })
            .collect()
    };
    let title = format!(
        "trials {}",
        if list.is_empty() { String::new() } else { format!("{}/{}", t.trial_sel + 1, list.len()) }
    );
    f.render_widget(Paragraph::new(lines).block(t.pane(title, Focus::Trials)), a);
}

fn draw_params(t: &mut Tui, f: &mut Frame, a: Rect) {
    t.areas.params = a;
    let s = &t.core.state;
    let rows = param_rows();
    let inner_h = a.height.saturating_sub(2) as usize;
    t.param_offset = scroll(t.param_offset, t.param_sel, inner_h);
    let counts = s.dataset.as_ref().map(|d| s.params.samples(d.signals.rate_hz));
    let width = a.width.saturating_sub(2) as usize;
    let errors = param_edit::field_errors(&s.params);
    let mut lines = Vec::new();
    for (i, row) in rows.iter().enumerate().skip(t.param_offset).take(inner_h) {
        let (label, value, unit, is_default) = match row {
            Some(spec) => {
                let v = param_edit::value_text(&s.params, spec);
                let d = param_edit::default_text(spec);
                let n = spec.number().and_then(|n| n.samples).zip(counts.as_ref()).map(|(f, c)| f(c));
                let unit = match n {
                    Some(n) => format!("{} ({n} smp)", spec.unit),
                    None => spec.unit.to_string(),
                };
                let same = v == d;
                (spec.label.to_string(), v, if same { unit } else { format!("{unit} [{d}]") }, same)
            }
            None => {
                let v = match s.side_override {
                    None => format!("{} (manifest)", state::side(s).as_str()),
                    Some(x) => x.as_str().to_string(),
                };
                ("side".to_string(), v, String::new(), s.side_override.is_none())
            }
        };
        let editing = match (&t.input, row) {
            (Some(Input::Param { key, text }), Some(spec)) if *key == spec.key => Some(text.clone()),
            _ => None,
        };
        let invalid = row.is_some_and(|spec| errors.iter().any(|e| e.field == spec.key));
        let mark = if invalid {
            "!"
        } else if is_default {
            " "
        } else {
            "•"
        };
        let value = editing.map_or(value, |e| format!("{e}▏"));
        let text = format!("{mark}{label}: {value} {unit}");
        let text: String = text.chars().take(width).collect();
        let st = if i == t.param_sel && t.focus == Focus::Params { t.sel_style() } else { Style::default() };
        lines.push(Line::styled(text, st));
    }
    let title = format!(
        "parameters {} (• changed, ! invalid, [default]) {}/{}",
        s.params.preset_name().unwrap_or("custom"),
        t.param_sel + 1,
        rows.len()
    );
    f.render_widget(Paragraph::new(lines).block(t.pane(title, Focus::Params)), a);
}

fn fmt(v: Option<f64>, d: usize) -> String {
    v.filter(|x| x.is_finite()).map_or("–".into(), |x| format!("{x:.d$}"))
}

fn draw_table(t: &mut Tui, f: &mut Frame, a: Rect) {
    t.areas.strides = a;
    let s = &t.core.state;
    let Some(e) = s.results.estimate.clone() else {
        let text = s.results.error.clone().unwrap_or_else(|| "no results yet".into());
        f.render_widget(
            Paragraph::new(text).wrap(Wrap { trim: true }).block(t.pane("strides".into(), Focus::Strides)),
            a,
        );
        return;
    };
    let rows = derived::stride_rows(s, &e);
    let order = t.order();
    let inner_h = a.height.saturating_sub(3) as usize;
    let sel_row = t.selected_row();
    t.stride_offset = scroll(t.stride_offset, sel_row.unwrap_or(t.stride_offset), inner_h);
    let arrow = if t.sort_desc { "↓" } else { "↑" };
    // Below 72 columns (an 80-column terminal): one decimal and short headers, so no column is cut.
    let narrow = a.width < 72;
    let dec = if narrow { 1 } else { 2 };
    let header = Row::new(Column::ALL.iter().enumerate().map(|(i, c)| {
        let h = format!(
            "{}{}",
            c.header(),
            if *c == t.sort {
                if t.sort_abs {
                    "|↓|"
                } else {
                    arrow
                }
            } else {
                ""
            }
        );
        let h = if narrow { format!("{}{}", c.short_header(), &h[c.header().len()..]) } else { h };
        Cell::from(format!("{}{h}", i + 1)).style(Style::default().add_modifier(Modifier::BOLD))
    }));
    let body: Vec<Row> = order
        .iter()
        .enumerate()
        .skip(t.stride_offset)
        .take(inner_h)
        .map(|(i, &k)| {
            let r = &rows[k];
            let d = |x: Option<f64>| fmt(x.zip(r.fpa_optical_deg).map(|(a, b)| a - b), dec);
            let why = if r.excluded.is_empty() { r.flags.clone() } else { r.excluded.clone() };
            let st = if Some(i) == sel_row {
                t.sel_style()
            } else if !r.excluded.is_empty() {
                Style::default().add_modifier(Modifier::DIM)
            } else {
                Style::default()
            };
            Row::new(vec![
                Cell::from(k.to_string()),
                Cell::from(format!("{:.dec$}", r.t_start_s)),
                Cell::from(fmt(r.fpa_pdp_deg, dec)),
                Cell::from(fmt(r.fpa_traj_deg, dec)),
                Cell::from(fmt(r.fpa_optical_deg, dec)),
                Cell::from(d(r.fpa_pdp_deg)),
                Cell::from(d(r.fpa_traj_deg)),
                Cell::from(if why.is_empty() { "ok".to_string() } else { why }),
            ])
            .style(st)
        })
        .collect();
    let widths = if narrow {
        [3, 5, 5, 5, 5, 5, 5].map(Constraint::Length).into_iter().chain([Constraint::Min(6)]).collect::<Vec<_>>()
    } else {
        vec![
            Constraint::Length(4),
            Constraint::Length(8),
            Constraint::Length(7),
            Constraint::Length(7),
            Constraint::Length(7),
            Constraint::Length(7),
            Constraint::Length(7),
            Constraint::Min(10),
        ]
    };
    let n_exc = rows.iter().filter(|r| !r.excluded.is_empty()).count();
    let title = format!(
        "strides: {} ({} excluded) · sort {}{}",
        rows.len(),
        n_exc,
        t.sort.header(),
        if t.sort_abs { " |worst first|" } else { arrow }
    );
    f.render_widget(Table::new(body, widths).header(header).column_spacing(1).block(t.pane(title, Focus::Strides)), a);
}

fn bounds(pts: &[&[(f64, f64)]]) -> ([f64; 2], [f64; 2]) {
    let mut x = [f64::INFINITY, f64::NEG_INFINITY];
    let mut y = x;
    for p in pts.iter().flat_map(|p| p.iter()) {
        if p.0.is_finite() && p.1.is_finite() {
            x = [x[0].min(p.0), x[1].max(p.0)];
            y = [y[0].min(p.1), y[1].max(p.1)];
        }
    }
    if !x[0].is_finite() {
        return ([0.0, 1.0], [0.0, 1.0]);
    }
    if x[1] - x[0] < 1e-9 {
        x = [x[0] - 0.5, x[1] + 0.5];
    }
    let pad = ((y[1] - y[0]) * 0.05).max(1e-6);
    ([x[0], x[1]], [y[0] - pad, y[1] + pad])
}

fn labels(b: [f64; 2], d: usize) -> Vec<Line<'static>> {
    // Enough decimals that the three labels differ (a range of 0.1 m/s² needs two).
    let span = (b[1] - b[0]).abs();
    let d =
        if span > 0.0 && span.is_finite() { d.max((-(span / 2.0).log10()).ceil().clamp(0.0, 4.0) as usize) } else { d };
    vec![
        Line::from(format!("{:.d$}", b[0])),
        Line::from(format!("{:.d$}", 0.5 * (b[0] + b[1]))),
        Line::from(format!("{:.d$}", b[1])),
    ]
}

fn draw_chart(t: &mut Tui, f: &mut Frame, a: Rect) {
    t.areas.chart = a;
    let block = t.pane(String::new(), Focus::Chart);
    let inner = block.inner(a);
    // Tabs in the title row.
    let mut spans = vec![Span::raw(" ")];
    let mut x = a.x + 2;
    t.areas.tabs.clear();
    for c in ChartKind::ALL {
        let label = format!("[{}]", c.label());
        let w = label.chars().count() as u16;
        t.areas.tabs.push((Rect::new(x, a.y, w, 1), c));
        x += w + 1;
        let st = if c == t.chart {
            Style::default().add_modifier(Modifier::REVERSED | Modifier::BOLD)
        } else {
            Style::default()
        };
        spans.push(Span::styled(label, st));
        spans.push(Span::raw(" "));
    }
    f.render_widget(block.title(Line::from(spans)), a);
    let s = &t.core.state;
    let Some(e) = s.results.estimate.clone() else { return };
    match t.chart {
        ChartKind::Fpa => {
            let rows = derived::stride_rows(s, &e);
            let mid = |r: &crate::export::stride_table::StrideRow| 0.5 * (r.t_start_s + r.t_end_s);
            let pick = |g: &dyn Fn(&crate::export::stride_table::StrideRow) -> Option<f64>| -> Vec<(f64, f64)> {
                rows.iter().filter_map(|r| g(r).map(|v| (mid(r), v))).collect()
            };
            let pdp = pick(&|r| r.fpa_pdp_deg);
            let traj = pick(&|r| r.fpa_traj_deg);
            let opt = pick(&|r| r.fpa_optical_deg);
            let sel: Vec<(f64, f64)> =
                s.selected.and_then(|k| rows.get(k)).and_then(|r| Some((mid(r), r.fpa_pdp_deg?))).into_iter().collect();
            let a_pts: Vec<(f64, f64)> = derived::pinned_estimate(s)
                .map(|ea| {
                    ea.strides
                        .iter()
                        .filter_map(|st| Some((0.5 * (st.t_start_s + st.t_end_s), st.fpa_pdp_deg?)))
                        .collect()
                })
                .unwrap_or_default();
            let (xb, yb) = bounds(&[&pdp, &traj, &opt, &a_pts]);
            let mut ds = vec![
                Dataset::default()
                    .name("PDP ⠂")
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Scatter)
                    .style(t.fg(PDP))
                    .data(&pdp),
                Dataset::default()
                    .name("traj •")
                    .marker(Marker::Dot)
                    .graph_type(GraphType::Scatter)
                    .style(t.fg(TRAJ))
                    .data(&traj),
            ];
            if !opt.is_empty() {
                ds.push(
                    Dataset::default()
                        .name("optical ▪")
                        .marker(Marker::HalfBlock)
                        .graph_type(GraphType::Scatter)
                        .style(t.fg(OPTICAL))
                        .data(&opt),
                );
            }
            if !a_pts.is_empty() {
                ds.push(
                    Dataset::default()
                        .name("A PDP ×")
                        .marker(Marker::Braille)
                        .graph_type(GraphType::Scatter)
                        .style(t.fg(PINNED))
                        .data(&a_pts),
                );
            }
            ds.push(
                Dataset::default()
                    .name("selected █")
                    .marker(Marker::Block)
                    .graph_type(GraphType::Scatter)
                    .style(Style::default().add_modifier(Modifier::BOLD))
                    .data(&sel),
            );
            // The feedback lane under the plot, on the same time axis.
            let lane = feedback::feedback_lane(s);
            let lane_h = lane.as_ref().map_or(0, |l| lane_height(l, inner.height));
            let [plot, lane_area] = Layout::vertical([Constraint::Min(3), Constraint::Length(lane_h)]).areas(inner);
            let (xl, yl) = (labels(xb, 0), labels(yb, 1));
            let cols = plot_columns(plot, &yl, &xl);
            let chart = Chart::new(ds)
                .x_axis(Axis::default().title("time s").bounds(xb).labels(xl))
                .y_axis(Axis::default().title("FPA °").bounds(yb).labels(yl))
                .hidden_legend_constraints((Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)));
            f.render_widget(chart, plot);
            if let Some(lane) = &lane {
                draw_lane(t, f, lane_area, lane, cols, xb);
            }
        }
        ChartKind::Signals => draw_signals(t, f, inner, &e),
        ChartKind::Drift => {
            let rows = derived::stride_rows(s, &e);
            let (bins, fits) = derived::trial_drift(&rows, s.params.validation.drift_bin_s);
            let conv = |m: &str| -> Vec<(f64, f64)> {
                derived::drift_points(&bins, m).into_iter().map(|p| (p[0], p[1])).collect()
            };
            let p = conv("pdp");
            let q = conv("trajectory");
            if p.is_empty() && q.is_empty() {
                f.render_widget(
                    Paragraph::new("The drift curve needs an optical reference (a session with mocap, or the demo)."),
                    inner,
                );
                return;
            }
            let slope = |m: &str| {
                fits.iter()
                    .find(|f| f.method == m)
                    .map_or("–".into(), |f| format!("{:.2} °/min", f.slope_deg_per_s * 60.0))
            };
            let [txt, ch] = Layout::vertical([Constraint::Length(1), Constraint::Min(3)]).areas(inner);
            f.render_widget(
                Paragraph::new(format!(
                    "RMSE per {} s bin · slope PDP {} · traj {}",
                    s.params.validation.drift_bin_s,
                    slope("pdp"),
                    slope("trajectory")
                )),
                txt,
            );
            let (xb, yb) = bounds(&[&p, &q]);
            let yb = [yb[0].min(0.0), yb[1]];
            let chart = Chart::new(vec![
                Dataset::default()
                    .name("PDP")
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(t.fg(PDP))
                    .data(&p),
                Dataset::default()
                    .name("traj")
                    .marker(Marker::Dot)
                    .graph_type(GraphType::Scatter)
                    .style(t.fg(TRAJ))
                    .data(&q),
            ])
            .x_axis(Axis::default().title("time s").bounds(xb).labels(labels(xb, 0)))
            .y_axis(Axis::default().title("RMSE °").bounds(yb).labels(labels(yb, 2)));
            f.render_widget(chart, ch);
        }
        ChartKind::Stride => {
            // The selected stride, else the first one used in the statistics (else the first).
            let first_clean = e.strides.iter().position(|st| st.is_clean() && st.pdp_sample.is_some());
            let Some(k) = s.selected.or(first_clean).or((!e.strides.is_empty()).then_some(0)) else { return };
            let (Some(st), Some(tr)) = (e.strides.get(k), e.traces.stride(k)) else { return };
            let dt = 1.0 / e.rate_hz;
            let comp = |c: usize| -> Vec<(f64, f64)> {
                tr.free_acc_smooth_f_mps2
                    .iter()
                    .enumerate()
                    .map(|(i, v)| (st.t_start_s + i as f64 * dt, v[c]))
                    .collect()
            };
            let ax = comp(0);
            let ay = comp(1);
            let (xb, yb) = bounds(&[&ax, &ay]);
            let pdp: Vec<(f64, f64)> = st
                .pdp_sample
                .and_then(|i| e.time_s.get(i))
                .map(|&tp| vec![(tp, yb[0]), (tp, yb[1])])
                .unwrap_or_default();
            let [txt, ch] = Layout::vertical([Constraint::Length(1), Constraint::Min(3)]).areas(inner);
            f.render_widget(
                Paragraph::new(format!(
                    "stride {k}: foot-flat free acceleration in F (smoothed), PDP {} · FPA PDP {}° traj {}°",
                    pdp.first().map_or("none".into(), |p| format!("at {:.2} s", p.0)),
                    fmt(st.fpa_pdp_deg, 2),
                    fmt(st.fpa_traj_deg, 2)
                )),
                txt,
            );
            let chart = Chart::new(vec![
                Dataset::default()
                    .name("a_x")
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(t.fg(PDP))
                    .data(&ax),
                Dataset::default()
                    .name("a_y")
                    .marker(Marker::Dot)
                    .graph_type(GraphType::Line)
                    .style(t.fg(TRAJ))
                    .data(&ay),
                Dataset::default()
                    .name("PDP │")
                    .marker(Marker::Block)
                    .graph_type(GraphType::Line)
                    .style(t.fg(THRESHOLD))
                    .data(&pdp),
            ])
            .x_axis(Axis::default().title("time s").bounds(xb).labels(labels(xb, 2)))
            .y_axis(Axis::default().title("m/s²").bounds(yb).labels(labels(yb, 1)));
            f.render_widget(chart, ch);
        }
    }
}

/// The plot columns (first, count) of a ratatui `Chart` drawn into `area` with these axis labels, as its
/// layout places them: the y labels and the part of the first x label left of the axis share a margin of
/// at most a third of the width, then the y axis line. A row drawn under the chart lines up with it.
fn plot_columns(area: Rect, y_labels: &[Line], x_labels: &[Line]) -> (u16, u16) {
    let yw = y_labels.iter().map(Line::width).max().unwrap_or(0) as u16;
    let xw = x_labels.first().map_or(0, |l| (l.width() as u16).saturating_sub(1));
    let x = area.x + yw.max(xw).min(area.width / 3) + 1;
    (x, area.right().saturating_sub(x))
}

/// Rows of the feedback lane in a chart pane `h` rows high: none below 6; the cue row and the summary
/// line; from 12 rows a row of verdicts against the optical FPA (when there is one) and the glyph legend.
fn lane_height(lane: &FeedbackLane, h: u16) -> u16 {
    match h {
        0..=5 => 0,
        6..=11 => 2,
        _ => 3 + u16::from(lane.judged),
    }
}

/// What one lane row shows of a stride.
#[derive(Clone, Copy, PartialEq)]
enum LaneRow {
    /// The cue: ▲ toe out more, ▼ toe in more, · in band, ⊘ gated (blank: no FPA).
    Cue,
    /// Against the optical FPA: ✓ right, ✗ wrong, ○ missed.
    Verdict,
    /// One row for both (small panes): ✗ and ○ replace the cue they judge.
    Both,
}

/// The glyph of stride `l` in row `row`, with its rank (the highest-ranked stride of a column is drawn).
fn lane_glyph(l: &LaneStride, row: LaneRow) -> Option<(&'static str, u8)> {
    let cue = || match l.cue {
        LaneCue::ToeOutMore => Some(("▲", 3)),
        LaneCue::ToeInMore => Some(("▼", 3)),
        LaneCue::None => Some(("·", 2)),
        LaneCue::Gated => Some(("⊘", 1)),
        LaneCue::NoFpa => None,
    };
    let verdict = || match l.verdict? {
        Verdict::Wrong => Some(("✗", 6)),
        Verdict::Missed => Some(("○", 5)),
        Verdict::Right => Some(("✓", 4)),
    };
    match row {
        LaneRow::Cue => cue(),
        LaneRow::Verdict => verdict(),
        LaneRow::Both => verdict().filter(|v| v.1 > 4).or_else(cue),
    }
}

/// The feedback lane (issue 17): per stride under its point of the FPA plot, what a device running the
/// streaming estimator would have cued (by [`feedback::feedback_lane`], the library's rule), the verdict
/// against the optical FPA when the trial has one, and the counts; the selected stride in reverse video.
fn draw_lane(t: &Tui, f: &mut Frame, a: Rect, lane: &FeedbackLane, (x0, w): (u16, u16), xb: [f64; 2]) {
    if a.height == 0 || w == 0 {
        return;
    }
    let rows: Vec<(LaneRow, &str)> = match a.height {
        2 => vec![(LaneRow::Both, "cue")],
        _ if lane.judged => vec![(LaneRow::Cue, "cue"), (LaneRow::Verdict, "opt")],
        _ => vec![(LaneRow::Cue, "cue")],
    };
    let col = |ts: f64| -> Option<u16> {
        let u = (ts - xb[0]) / (xb[1] - xb[0]);
        (0.0..=1.0).contains(&u).then(|| x0 + (u * f64::from(w - 1)).round() as u16)
    };
    let selected = t.core.state.selected;
    for (i, (row, label)) in rows.iter().enumerate() {
        let y = a.y + i as u16;
        let margin = x0.saturating_sub(a.x + 1);
        if margin as usize >= label.chars().count() {
            f.render_widget(Paragraph::new(*label), Rect::new(a.x, y, margin, 1));
        }
        // Per column: the glyph, its rank, whether it is (or covers) the selected stride.
        let mut best: Vec<Option<(&str, u8, bool)>> = vec![None; w as usize];
        for l in &lane.strides {
            let (Some((g, rank)), Some(x)) = (lane_glyph(l, *row), col(0.5 * (l.t_start_s + l.t_end_s))) else {
                continue;
            };
            let slot = &mut best[(x - x0) as usize];
            let sel = selected.is_some() && l.stride == selected;
            if slot.is_none_or(|b| rank >= b.1 || sel) {
                *slot = Some((g, rank, sel || slot.is_some_and(|b| b.2)));
            }
        }
        let buf = f.buffer_mut();
        for (k, b) in best.iter().enumerate() {
            let Some((g, rank, sel)) = *b else { continue };
            let colour = match rank {
                6 => THRESHOLD,
                5 | 3 => Color::Yellow,
                4 => OPTICAL,
                _ => Color::Reset,
            };
            let mut st = if colour == Color::Reset { Style::default() } else { t.fg(colour) };
            if sel {
                st = st.add_modifier(Modifier::REVERSED);
            }
            buf[(x0 + k as u16, y)].set_symbol(g).set_style(st);
        }
    }
    let sm = &lane.summary;
    let pct = |p: Option<f64>| p.map_or("–".into(), |p| format!("{p:.0}%"));
    let set = &lane.setting;
    let setting = format!(
        "{}–{}° {} {}{}",
        set.band_deg[0],
        set.band_deg[1],
        super::app::rule_text(set.rule),
        if set.trajectory { "traj" } else { "PDP" },
        if set.gating { "" } else { " no gating" }
    );
    // The pieces by importance (the rank); as many as fit, shown in reading order.
    let mut pieces: Vec<(usize, String)> = vec![
        (2, "feedback:".into()),
        (0, format!("fired {}/{} ({})", sm.fired, sm.given, pct(sm.fired_pct()))),
        (
            1,
            if lane.judged {
                format!("wrong {}/{} ({}) vs optical", sm.wrong, sm.fired_compared, pct(sm.wrong_pct()))
            } else {
                "no optical: not judged".into()
            },
        ),
        (3, setting),
        (4, format!("gated {}", sm.gated)),
    ];
    if lane.judged {
        pieces.push((5, format!("missed {}", sm.missed)));
    }
    if lane.lost > 0 {
        pieces.push((6, format!("{} lost by the stream", lane.lost)));
    }
    let mut by_rank: Vec<&(usize, String)> = pieces.iter().collect();
    by_rank.sort_by_key(|p| p.0);
    let mut keep = [false; 7];
    let mut used = 0;
    for (rank, text) in by_rank {
        let n = text.chars().count() + if used == 0 { 0 } else { 3 };
        if used + n <= a.width as usize {
            used += n;
            keep[*rank] = true;
        }
    }
    let text: Vec<&str> = pieces.iter().filter(|(r, _)| keep[*r]).map(|(_, s)| s.as_str()).collect();
    let line = text.join(" · ").replacen("feedback: · ", "feedback: ", 1);
    f.render_widget(Paragraph::new(line), Rect::new(a.x, a.y + rows.len() as u16, a.width, 1));
    if a.height as usize > rows.len() + 1 {
        let legend = "▲ toe out more ▼ toe in more · in band ⊘ gated │ vs optical: ✓ right ✗ wrong ○ missed";
        let legend = if lane.judged { legend } else { "▲ toe out more ▼ toe in more · in band ⊘ gated" };
        f.render_widget(
            Paragraph::new(legend).style(Style::default().add_modifier(Modifier::DIM)),
            Rect::new(a.x, a.y + rows.len() as u16 + 1, a.width, 1),
        );
    }
}

fn draw_signals(t: &Tui, f: &mut Frame, a: Rect, e: &crate::estimate::Estimate) {
    let s = &t.core.state;
    let time = &e.time_s;
    let (Some(&t_first), Some(&t_last)) = (time.first(), time.last()) else { return };
    let w = t.window_s.min(t_last - t_first).max(1e-3);
    let t0 = t.window_start_s.clamp(t_first, (t_last - w).max(t_first));
    let t1 = t0 + w;
    let det = &e.stance;
    let p = &s.params.stance;
    let cols = (a.width as usize * 2).max(50);
    let [txt, c1, c2, c3] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Ratio(1, 3),
        Constraint::Ratio(1, 3),
        Constraint::Ratio(1, 3),
    ])
    .areas(a);
    f.render_widget(
        Paragraph::new(format!("{t0:.1}–{t1:.1} s of {t_last:.0} s (← → scroll, + - zoom) · ▁ mid-stance")),
        txt,
    );
    let panel = |f: &mut Frame, area: Rect, name: &str, y: &[f64], th: &[f64]| {
        let pts: Vec<(f64, f64)> = decimate::min_max(time, y, t0, t1, cols).into_iter().map(|p| (p[0], p[1])).collect();
        let (_, mut yb) = bounds(&[&pts]);
        for &v in th {
            yb = [yb[0].min(v), yb[1].max(v)];
        }
        let xb = [t0, t1];
        let lines: Vec<Vec<(f64, f64)>> = th.iter().map(|&v| vec![(t0, v), (t1, v)]).collect();
        // Mid-stances: marks along the bottom of the panel across each stance span in the window.
        let step = (w / cols as f64).max(1e-3);
        let mut stance = Vec::new();
        for st in &det.stances {
            let (a0, a1) = (time[st.start.min(time.len() - 1)], time[st.end.min(time.len() - 1)]);
            if a1 < t0 || a0 > t1 {
                continue;
            }
            let mut x = a0.max(t0);
            while x <= a1.min(t1) {
                stance.push((x, yb[0]));
                x += step;
            }
        }
        let mut ds = vec![Dataset::default()
            .name(name.to_string())
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(t.fg(PDP))
            .data(&pts)];
        for l in &lines {
            ds.push(
                Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(t.fg(THRESHOLD)).data(l),
            );
        }
        ds.push(
            Dataset::default().marker(Marker::Bar).graph_type(GraphType::Scatter).style(t.fg(OPTICAL)).data(&stance),
        );
        let th_text: Vec<String> = th.iter().map(|v| format!("{v}")).collect();
        let chart = Chart::new(ds).x_axis(Axis::default().bounds(xb)).y_axis(
            Axis::default().title(format!("{name} (thr {})", th_text.join(", "))).bounds(yb).labels(labels(yb, 1)),
        );
        f.render_widget(chart, area);
    };
    panel(f, c1, "|a| m/s²", &det.acc_norm_mps2, &[p.acc_norm_min_mps2, p.acc_norm_max_mps2]);
    panel(f, c2, "var (m/s²)²", &det.acc_var, &[p.acc_var_max]);
    panel(f, c3, "|ω| deg/s", &det.gyr_norm_dps, &[p.gyr_norm_max_dps]);
}

/// The live Table 10.1 rows (A and B when pinned) and the session's rows for the current calibration.
fn summary_rows(t: &Tui) -> Vec<(String, SummaryRow)> {
    let s = &t.core.state;
    let mut out = Vec::new();
    if let Some(e) = &s.results.estimate {
        let b = if s.pinned.is_some() { "B" } else { "trial" };
        out.extend(derived::live_summary(s, e).into_iter().map(|r| (b.to_string(), r)));
    }
    if let Some(ea) = derived::pinned_estimate(s) {
        out.extend(derived::live_summary(s, &ea).into_iter().map(|r| ("A".to_string(), r)));
    }
    let cal = s.params.calibration.as_str();
    out.extend(
        t.core.stats.summary.iter().filter(|r| r.calibration == cal).map(|r| ("session".to_string(), r.clone())),
    );
    out
}

fn summary_height(t: &Tui) -> u16 {
    summary_rows(t).len() as u16 + 1 + u16::from(t.core.state.pinned.is_some())
}

/// When "A" is pinned: what differs between A and B (the current parameters), on one line.
fn compare_line(t: &Tui) -> Option<String> {
    let s = &t.core.state;
    let a = s.pinned.as_ref()?;
    let d = derived::param_differences(&a.params, &s.params);
    let n =
        |e: Option<&std::sync::Arc<crate::estimate::Estimate>>| e.map_or("–".into(), |e| e.strides.len().to_string());
    let what = if d.is_empty() { "same parameters".to_string() } else { d.join(", ") };
    Some(format!(
        " A (pinned) {} · B (current) {} strides · {what}",
        n(a.estimate.as_ref()),
        n(s.results.estimate.as_ref())
    ))
}

fn draw_summary(t: &Tui, f: &mut Frame, a: Rect) {
    let a = match compare_line(t) {
        Some(line) => {
            let [top, rest] = Layout::vertical([Constraint::Length(1), Constraint::Min(0)]).areas(a);
            f.render_widget(Paragraph::new(line).style(t.fg(PINNED).add_modifier(Modifier::BOLD)), top);
            rest
        }
        None => a,
    };
    let rows = summary_rows(t);
    if rows.is_empty() {
        f.render_widget(
            Paragraph::new(" summary: no optical reference for this trial (open a session with mocap, or the demo)"),
            a,
        );
        return;
    }
    let header = Row::new(["set", "cal", "method", "condition", "n", "mean Δ°", "MAE°", "RMSE°"])
        .style(Style::default().add_modifier(Modifier::BOLD));
    let body: Vec<Row> = rows
        .iter()
        .map(|(set, r)| {
            Row::new(vec![
                set.clone(),
                r.calibration.clone(),
                r.method.clone(),
                r.condition.clone(),
                r.n_steps.to_string(),
                format!("{:+.2}", r.mean_diff_deg),
                format!("{:.2}", r.mae_deg),
                format!("{:.2}", r.rmse_deg),
            ])
        })
        .collect();
    let widths = [7, 8, 10, 9, 5, 8, 6, 6].map(Constraint::Length);
    f.render_widget(Table::new(body, widths).header(header), a);
}

/// Every warning about what is on screen (the core's list, shared with the egui workbench).
pub fn warnings(t: &Tui) -> Vec<String> {
    t.core.warnings()
}

fn draw_message(t: &Tui, f: &mut Frame, a: Rect) {
    if let Some(input) = &t.input {
        let (prompt, text) = match input {
            Input::Param { key, text } => (format!("{key} ="), text.clone()),
            Input::Note { stride, text } => (format!("exclude stride {stride}, note:"), text.clone()),
            Input::Path { purpose, text } => (format!("{}:", purpose.prompt()), text.clone()),
            Input::Band { text } => ("feedback band, low:high ° (toe-out +):".to_string(), text.clone()),
            Input::Rule { text } => ("feedback rule, last or mean:N:".to_string(), text.clone()),
        };
        let line = Line::from(vec![
            Span::styled(format!(" {prompt} "), Style::default().add_modifier(Modifier::BOLD)),
            Span::raw(format!("{text}▏")),
            Span::raw("  (Enter apply, Esc cancel)"),
        ]);
        f.render_widget(Paragraph::new(line), a);
        return;
    }
    let w = warnings(t);
    let last = t.core.state.messages.last();
    let (text, style) = match (last, w.first()) {
        (Some(m), _) if m.error => (format!(" error: {}", m.text), t.fg(THRESHOLD).add_modifier(Modifier::BOLD)),
        (_, Some(x)) => (
            format!(" ⚠ {x}{}", if w.len() > 1 { format!(" (+{} more: m)", w.len() - 1) } else { String::new() }),
            t.fg(Color::Yellow).add_modifier(Modifier::BOLD),
        ),
        (Some(m), None) => (format!(" {}", m.text), Style::default()),
        (None, None) => (String::new(), Style::default()),
    };
    f.render_widget(Paragraph::new(text).style(style), a);
}

fn draw_footer(t: &Tui, f: &mut Frame, a: Rect) {
    let hint = match t.focus {
        Focus::Trials => "↑↓ trial · Enter open",
        Focus::Strides => "↑↓/n p stride · 1-8 sort · w worst · x exclude",
        Focus::Params => "↑↓ param · Enter edit · ←→ choice · d default",
        Focus::Chart => "c chart · ←→ scroll · +- zoom",
    };
    let text = format!(" {hint} · Tab pane · a pin A · s save · e/E export · ? help · q quit");
    f.render_widget(Paragraph::new(text).style(Style::default().add_modifier(Modifier::DIM)), a);
}

fn centered(a: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(a.width);
    let h = h.min(a.height);
    Rect::new(a.x + (a.width - w) / 2, a.y + (a.height - h) / 2, w, h)
}

fn draw_help(_t: &Tui, f: &mut Frame, a: Rect) {
    let r = centered(a, 96, KEYS.len() as u16 + 2);
    let kw = 16usize;
    let lines: Vec<Line> = KEYS
        .iter()
        .map(|(k, what)| {
            Line::from(vec![
                Span::styled(format!("{k:<kw$}"), Style::default().add_modifier(Modifier::BOLD)),
                Span::raw(*what),
            ])
        })
        .collect();
    f.render_widget(Clear, r);
    f.render_widget(
        Paragraph::new(lines).wrap(Wrap { trim: false }).block(Block::bordered().title("keys (Esc closes)")),
        r,
    );
}

fn draw_messages(t: &Tui, f: &mut Frame, a: Rect) {
    let r = centered(a, a.width.saturating_sub(4), a.height.saturating_sub(4));
    let mut lines: Vec<Line> = warnings(t).into_iter().map(|w| Line::from(format!("⚠ {w}"))).collect();
    lines.extend(
        t.core
            .state
            .messages
            .iter()
            .rev()
            .map(|m| Line::from(format!("{} {}", if m.error { "error:" } else { "·" }, m.text))),
    );
    f.render_widget(Clear, r);
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title("warnings and messages, newest first (Esc closes)")),
        r,
    );
}

fn draw_preset_menu(t: &Tui, f: &mut Frame, a: Rect) {
    let Some(sel) = t.preset_menu else { return };
    let now = t.core.state.params.preset_name();
    let r = centered(a, a.width.saturating_sub(4).min(110), crate::params::PRESETS.len() as u16 + 4);
    let mut lines: Vec<Line> = crate::params::PRESETS
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let mark = if Some(*name) == now { "●" } else { " " };
            let text = format!("{mark} {name:<10} {}", param_edit::preset_about(name));
            let st = if i == sel { t.sel_style() } else { Style::default() };
            Line::styled(text, st)
        })
        .collect();
    lines.push(Line::from(""));
    lines.push(Line::from("keeps calibration, method, orientation and validation settings"));
    f.render_widget(Clear, r);
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title("parameter set (↑↓, Enter applies, Esc closes)")),
        r,
    );
}

fn draw_overwrite(t: &Tui, f: &mut Frame, a: Rect) {
    let Some(w) = &t.core.state.pending_write else { return };
    let existing = w.existing();
    let r = centered(a, a.width.saturating_sub(6).min(100), existing.len() as u16 + 4);
    let mut lines = vec![Line::from("These files exist already:")];
    lines.extend(existing.iter().map(|p| Line::from(format!("  {}", p.display()))));
    lines.push(Line::styled(
        "Overwrite them? y = overwrite, n / Esc = keep them",
        Style::default().add_modifier(Modifier::BOLD),
    ));
    f.render_widget(Clear, r);
    f.render_widget(Paragraph::new(lines).block(Block::bordered().title("overwrite?")), r);
}

/// The first visible row that keeps `sel` within `height` rows starting at `offset`.
fn scroll(offset: usize, sel: usize, height: usize) -> usize {
    if height == 0 {
        return sel;
    }
    if sel < offset {
        sel
    } else if sel >= offset + height {
        sel + 1 - height
    } else {
        offset
    }
}
