//! Statistics (Table 10.1) and drift-curve views. The rows for every calibration mode are computed in the
//! background by the core ([`crate::workbench::background`]); the current mode's rows update within the
//! frame. Every number comes from `validate::summary`, `validate::table` (the cells `stats.txt` prints)
//! and `validate::drift` (through [`crate::workbench::derived`]); this file only draws them.

use super::state::{AppState, Command};
use super::views;
use crate::validate::summary::SummaryRow;
use crate::validate::table::{self, Table101Block};
pub use crate::workbench::background::{Background, Freshness, StatsCache, StatsJob};
use crate::workbench::derived;
use egui_plot::{Line, Plot, Points};

/// Statistics view: the Table 10.1 rows of what is loaded (this trial live, then the session or every
/// calibration mode from the background), or the IMU-only figures when there is no optical reference.
pub fn stats_ui(ui: &mut egui::Ui, s: &AppState, cache: &StatsCache) {
    let Some(e) = s.results.estimate.clone() else { return views::empty_ui(ui, s) };
    let live = derived::live_summary(s, &e);
    let fresh = cache.freshness(s);
    if fresh == Freshness::LastValid {
        let last = if cache.params_hash.is_empty() { "none yet".to_string() } else { cache.params_hash.clone() };
        ui.colored_label(
            ui.visuals().error_fg_color,
            format!(
                "Invalid parameters: nothing was recomputed. The tables show the last valid results \
                 (parameters {last}; live rows: {}).",
                s.results.params_hash
            ),
        );
    }
    ui.heading("Table 10.1 — IMU vs optical FPA (degrees)");
    let has_ref = s.dataset.as_ref().is_some_and(|d| d.reference.is_some());
    let pinned = views::pinned_estimate(s).map(|ea| derived::live_summary(s, &ea));
    if live.is_empty() && pinned.as_ref().is_none_or(|a| a.is_empty()) {
        let has_session = s.dataset.as_ref().is_some_and(|d| d.session.is_some());
        let why = if has_ref {
            "This trial has an optical reference, but no stride is used (see the exclusions in the per-step view)."
        } else if has_session && cache.is_stale(s) {
            "The optical reference of this trial is being computed (validation against mocap in the background)."
        } else if has_session {
            "This trial has no optical reference (no mocap, or it could not be synchronised)."
        } else {
            "No optical reference for this file: IMU-only figures below. Open a session with mocap (or the demo) \
             for the Table 10.1 rows."
        };
        ui.label(why);
        imu_only_ui(ui, s, &e);
    } else {
        match pinned {
            None => {
                ui.label(format!("This trial, {} calibration, updated live:", s.params.calibration.as_str()));
                table101_ui(ui, "stats_live", &[("", table::table_10_1(&live))]);
            }
            Some(rows_a) => {
                ui.label("This trial, A (pinned) and B (current parameters), updated live:");
                table101_ui(ui, "stats_live", &[("A", table::table_10_1(&rows_a)), ("B", table::table_10_1(&live))]);
            }
        }
        if s.reference_pending {
            ui.weak("The optical strides are from the last validation; the new one is running.");
        }
    }
    ui.add_space(10.0);
    ui.horizontal(|ui| {
        let what = if cache.summary.is_empty() {
            "Every calibration mode (background):"
        } else {
            "The whole session, every calibration (background, as `fpalab validate` computes it):"
        };
        ui.strong(what);
        match fresh {
            Freshness::Recomputing => {
                ui.spinner();
                ui.label("recomputing");
            }
            Freshness::LastValid => {
                ui.colored_label(ui.visuals().warn_fg_color, "last valid results");
            }
            Freshness::Current => {}
        }
    });
    if let Some(e) = &cache.error {
        ui.colored_label(ui.visuals().error_fg_color, format!("validation: {e}"));
    }
    // The validation's warnings (walkway limits, trials excluded by the sync check, fallbacks).
    if let Some(v) = &cache.validation {
        for w in v.all_warnings() {
            ui.colored_label(ui.visuals().warn_fg_color, format!("! {w}"));
        }
    }
    let rows: &[SummaryRow] = if cache.summary.is_empty() { &cache.rows } else { &cache.summary };
    if rows.is_empty() {
        ui.weak("no rows: no straight stride with an optical FPA");
    } else {
        table101_ui(ui, "stats_all", &[("", table::table_10_1(rows))]);
        agreement_ui(ui, rows);
    }
    ui.add_space(6.0);
    ui.weak(table::CONDITION_NOTE);
    ui.weak(
        "Strides are counted as `fpalab validate` counts them: straight strides with an optical FPA; of the \
         estimator's flags only across-gap and invalid samples exclude (the per-step view greys every flagged \
         stride). p: paired t-test over strides, bold below 0.05. SD beside the mean difference: over strides; \
         SD of MAE and RMSE: over trials.",
    );
}

/// Table 10.1 blocks of one or more parameter sets (the "set" column appears when a set is named).
/// The cells are `validate::table`'s, the text `stats.txt` prints.
fn table101_ui(ui: &mut egui::Ui, id: &str, sets: &[(&str, Vec<Table101Block>)]) {
    let named = sets.iter().any(|(n, _)| !n.is_empty());
    let mut cals: Vec<String> = sets.iter().flat_map(|(_, b)| b.iter().map(|b| b.calibration.clone())).collect();
    cals.dedup();
    let mut seen = std::collections::HashSet::new();
    cals.retain(|c| seen.insert(c.clone()));
    egui::Grid::new(id).striped(true).num_columns(10 + named as usize).show(ui, |ui| {
        for cal in &cals {
            let heading = sets.iter().flat_map(|(_, b)| b.iter()).find(|b| &b.calibration == cal).map(|b| b.heading());
            ui.strong(heading.unwrap_or_default());
            ui.end_row();
            if named {
                ui.strong("set");
            }
            for h in table::COLUMNS.iter().chain(&["p"]) {
                ui.strong(*h);
            }
            ui.end_row();
            for (set, block) in
                sets.iter().flat_map(|(n, b)| b.iter().filter(|b| &b.calibration == cal).map(move |b| (*n, b)))
            {
                for r in &block.rows {
                    if named {
                        ui.strong(set);
                    }
                    let cells = r.cells();
                    for c in &cells[..9] {
                        ui.label(c);
                    }
                    let p = egui::RichText::new(&cells[9]);
                    if r.significant() {
                        ui.label(p.strong()).on_hover_text("significant difference (p < 0.05)");
                    } else {
                        ui.label(p);
                    }
                    ui.end_row();
                }
            }
        }
    });
}

/// R², regression and Bland–Altman of each row (summary.csv's other columns), beside Table 10.1.
fn agreement_ui(ui: &mut egui::Ui, rows: &[SummaryRow]) {
    egui::CollapsingHeader::new("R², Bland–Altman limits of agreement").id_salt("agreement").show(ui, |ui| {
        let f = |v: Option<f64>, d: usize| v.map_or("–".to_string(), |x| format!("{x:.d$}"));
        egui::Grid::new("stats_agreement").striped(true).num_columns(6).show(ui, |ui| {
            for h in ["calibration", "method", "condition", "R²", "bias", "95 % limits of agreement"] {
                ui.strong(h);
            }
            ui.end_row();
            for r in rows {
                ui.label(&r.calibration);
                ui.label(&r.method);
                ui.label(&r.condition);
                ui.label(f(r.r_squared, 4));
                ui.label(f(r.ba_bias_deg, 2));
                ui.label(match (r.ba_loa_low_deg, r.ba_loa_high_deg) {
                    (Some(a), Some(b)) => format!("{a:.2} to {b:.2}"),
                    _ => "–".into(),
                });
                ui.end_row();
            }
        });
    });
}

/// Without an optical reference: n, mean, SD and range of the FPA of the strides drawn in colour.
fn imu_only_ui(ui: &mut egui::Ui, s: &AppState, e: &crate::estimate::Estimate) {
    let rows = derived::imu_only_summary(s, e);
    if rows.is_empty() {
        ui.label("No stride without a flag: nothing to summarise.");
        return;
    }
    ui.label(format!(
        "IMU only ({} calibration), strides not flagged, degrees (toe-out +):",
        s.params.calibration.as_str()
    ));
    let f = |x: f64| if x.is_finite() { format!("{x:.2}") } else { "n/a".into() };
    egui::Grid::new("stats_imu_only").striped(true).num_columns(5).show(ui, |ui| {
        for h in ["method", "n", "mean FPA", "SD", "range"] {
            ui.strong(h);
        }
        ui.end_row();
        for r in &rows {
            ui.label(if r.method == "pdp" { "Peak deceleration point" } else { "Trajectory estimation" });
            ui.label(r.n.to_string());
            ui.label(f(r.mean_deg));
            ui.label(f(r.sd_deg));
            ui.label(format!("{:.1} to {:.1}", r.min_deg, r.max_deg));
            ui.end_row();
        }
    });
}

/// Drift view: RMSE of IMU − optical per bin against time for both methods, a trend line per condition
/// segment, the trial's condition changes (A and B when comparing). One legend entry per series.
pub fn drift_ui(ui: &mut egui::Ui, s: &AppState, out: &mut Vec<Command>) {
    let Some(e) = s.results.estimate.clone() else { return views::empty_ui(ui, s) };
    let bin = s.params.validation.drift_bin_s;
    let a = views::pinned_estimate(s);
    let b = if a.is_some() { "B " } else { "" };
    let mut sets = vec![(b.to_string(), derived::trial_drift_of(s, &e), false)];
    if let Some(ea) = &a {
        sets.push(("A ".to_string(), derived::trial_drift_of(s, ea), true));
    }
    let mixed = s.dataset.as_ref().is_some_and(|d| d.condition == crate::model::Condition::Mixed);
    ui.horizontal_wrapped(|ui| {
        if !mixed {
            let cond = s.dataset.as_ref().map_or("", |d| d.condition.as_str());
            ui.label(format!(
                "The drift curve is meant for the 10-minute trial (mixed conditions); this is a {cond} trial."
            ));
            if let Some((sess, t)) = ten_minute_trial(s) {
                if ui.button(format!("open {}", t)).on_hover_text("the session's 10-minute trial").clicked() {
                    out.push(Command::Open(crate::workbench::load::Request::Trial {
                        session: Box::new(sess),
                        trial: t,
                    }));
                }
            }
        }
    });
    if sets.iter().all(|(_, d, _)| d.bins.is_empty()) {
        ui.label("The drift curve needs an optical reference (a session with mocap, or the demo).");
        return;
    }
    // The trends in words: one row per set and method, one cell per condition segment (in a small cell
    // of the all-views grid only on hover, so the plot keeps its height).
    let small = ui.available_width() < 600.0;
    if small {
        let text: Vec<String> = sets
            .iter()
            .flat_map(|(set, d, _)| {
                d.trends.iter().map(move |t| {
                    format!(
                        "{set}{} {:.0}–{:.0} s: {:+.2} °/min",
                        method_label(&t.method),
                        t.t0_s,
                        t.t1_s,
                        t.slope_deg_per_s * 60.0
                    )
                })
            })
            .collect();
        ui.weak(format!("{} trend lines (hover for slopes)", text.len())).on_hover_text(text.join("\n"));
    } else {
        // One wrapped row per set and method: never wider than the view (a grid of three segments ran
        // past the right edge of a 1100 px window and pushed the plot out with it).
        for (set, d, _) in &sets {
            for m in crate::validate::summary::METHODS {
                let mine: Vec<_> = d.trends.iter().filter(|t| t.method == m).collect();
                if mine.is_empty() {
                    continue;
                }
                ui.horizontal_wrapped(|ui| {
                    ui.spacing_mut().item_spacing.x = 16.0;
                    ui.strong(format!("{set}{} trend", method_label(m)));
                    for t in mine {
                        ui.label(format!(
                            "{} {:.0}–{:.0} s: {:+.4} °/s ({:+.2} °/min, {} bins)",
                            method_label(m),
                            t.t0_s,
                            t.t1_s,
                            t.slope_deg_per_s,
                            t.slope_deg_per_s * 60.0,
                            t.n_bins
                        ));
                    }
                });
            }
        }
        ui.weak(format!(
            "bins of {bin} s by stride start; a trend line per condition segment of ≥ {} bins",
            derived::MIN_TREND_BINS
        ));
        let notes: Vec<String> =
            sets.iter().flat_map(|(set, d, _)| d.notes.iter().map(move |n| format!("{set}{n}"))).collect();
        if !notes.is_empty() {
            ui.weak(notes.join(" · "));
        }
    }
    if mixed && s.condition_changes_s.is_empty() {
        ui.weak("condition changes: none found yet (they come from the validation: mocap events or the optical FPA)");
    }
    let changes = s.condition_changes_s.clone();
    // The shared axes: x ticks on the 1-2-5 ladder from 30 px apart (egui_plot's own left a cell of the
    // all-views grid with the single "0" tick), the short y label when the long one is taller than the plot.
    let h = ui.available_height();
    views::axes(views::legend_if_room(Plot::new("drift"), ui), "time (s)", "RMSE IMU − optical (deg)", "RMSE (deg)", h)
        .show(ui, |pu| {
            for (set, d, is_a) in &sets {
                for (m, c) in [
                    ("pdp", if *is_a { views::PDP_A } else { views::PDP }),
                    ("trajectory", if *is_a { views::TRAJ_A } else { views::TRAJ }),
                ] {
                    let pts = derived::drift_points(&d.bins, m);
                    if pts.is_empty() {
                        continue;
                    }
                    // Curve, bins and trends under one name: one legend entry (and one toggle) per series.
                    let name = format!("{set}{}", method_label(m));
                    let style = if *is_a { egui_plot::LineStyle::dashed_dense() } else { egui_plot::LineStyle::Solid };
                    pu.line(Line::new(name.as_str(), pts.clone()).color(c).width(1.5).style(style));
                    pu.points(Points::new(name.as_str(), pts).color(c).radius(2.5).filled(!is_a));
                    for t in d.trends.iter().filter(|t| t.method == m) {
                        let y = |x: f64| t.intercept_deg + t.slope_deg_per_s * x;
                        pu.line(
                            Line::new(name.as_str(), vec![[t.t0_s, y(t.t0_s)], [t.t1_s, y(t.t1_s)]])
                                .color(c)
                                .width(2.5)
                                .style(egui_plot::LineStyle::dashed_loose()),
                        );
                    }
                }
            }
            for t in &changes {
                pu.vline(egui_plot::VLine::new("condition change", *t).color(CHANGE).width(2.5));
            }
        });
}

/// The condition-change lines: a grey apart from the methods' colours (trajectory is orange).
const CHANGE: egui::Color32 = egui::Color32::from_rgb(170, 170, 190);

/// `PDP` | `trajectory`, as the legends name the methods.
fn method_label(m: &str) -> &'static str {
    if m == "pdp" {
        "PDP"
    } else {
        "trajectory"
    }
}

/// The open session's 10-minute (mixed) trial, if it has one and another trial is open.
fn ten_minute_trial(s: &AppState) -> Option<(crate::model::Session, String)> {
    let d = s.dataset.as_ref()?;
    let sess = d.session.as_ref()?;
    let t = sess.trials.iter().find(|t| t.condition == crate::model::Condition::Mixed)?;
    Some(((**sess).clone(), t.name.clone()))
}
