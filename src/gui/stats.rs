//! Statistics (Table 10.1 rows) and drift-curve views. The rows for every calibration mode are computed
//! in the background by the core ([`crate::workbench::background`]); the current mode's rows update within
//! the frame. Every number comes from `validate::summary` and `validate::drift` (through
//! [`crate::workbench::derived`]); this file only draws them.

use super::state::AppState;
use super::views;
use crate::validate::summary::SummaryRow;
pub use crate::workbench::background::{Background, StatsCache, StatsJob};
use crate::workbench::derived;
use egui_plot::{Line, Plot, Points};

/// Statistics view: the Table 10.1 rows of what is loaded.
pub fn stats_ui(ui: &mut egui::Ui, s: &AppState, cache: &StatsCache) {
    let Some(e) = s.results.estimate.clone() else { return views::empty_ui(ui, s) };
    let live = derived::live_summary(s, &e);
    ui.heading("Table 10.1 — IMU vs optical FPA (degrees)");
    if live.is_empty() {
        ui.label("No optical reference for this trial: load a session with mocap (or the demo) to see the rows.");
    }
    match views::pinned_estimate(s) {
        None => {
            ui.label(format!("Current calibration ({}), updated live:", s.params.calibration.as_str()));
            table_ui(ui, "stats_live", &[("", &live)]);
        }
        Some(ea) => {
            let rows_a = derived::live_summary(s, &ea);
            ui.label("A (pinned) and B (current parameters), updated live:");
            table_ui(ui, "stats_live", &[("A", &rows_a), ("B", &live)]);
        }
    }
    ui.add_space(10.0);
    let stale = cache.is_stale(s);
    ui.horizontal(|ui| {
        ui.label("Every calibration mode (background):");
        if stale {
            ui.spinner();
            ui.label("recomputing");
        }
    });
    if let Some(e) = &cache.error {
        ui.colored_label(ui.visuals().error_fg_color, format!("validation: {e}"));
    }
    // The validation's warnings (walkway limits, trials excluded by the sync check, fallbacks).
    if let Some(v) = &cache.validation {
        for w in v.all_warnings() {
            ui.colored_label(ui.visuals().warn_fg_color, format!("⚠ {w}"));
        }
    }
    if cache.summary.is_empty() {
        table_ui(ui, "stats_all", &[("", &cache.rows)]);
    } else {
        library_table_ui(ui, &cache.summary);
    }
}

/// The session's Table 10.1 rows from `validate::summary` (every trial, calibration, method).
fn library_table_ui(ui: &mut egui::Ui, rows: &[SummaryRow]) {
    let f = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.3}"));
    egui::ScrollArea::vertical().id_salt("summary_scroll").show(ui, |ui| {
        egui::Grid::new("stats_lib").striped(true).num_columns(10).show(ui, |ui| {
            for h in ["calibration", "method", "condition", "steps", "mean diff", "SD", "MAE", "RMSE", "R²", "LoA"] {
                ui.strong(h);
            }
            ui.end_row();
            for r in rows {
                ui.label(&r.calibration);
                ui.label(&r.method);
                ui.label(&r.condition);
                ui.label(r.n_steps.to_string());
                ui.label(format!("{:.2}", r.mean_diff_deg));
                ui.label(num(r.mean_diff_sd_deg));
                ui.label(format!("{:.2}", r.mae_deg));
                ui.label(format!("{:.2}", r.rmse_deg));
                ui.label(f(r.r_squared));
                ui.label(match (r.ba_loa_low_deg, r.ba_loa_high_deg) {
                    (Some(a), Some(b)) => format!("{a:.1} … {b:.1}"),
                    _ => "–".into(),
                });
                ui.end_row();
            }
        });
    });
}

/// A table cell: two decimals, "n/a" where the value is undefined (an SD over one trial or stride).
fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "n/a".into()
    }
}

/// Rows of one or more parameter sets (one trial: n strides, mean difference, SD over strides, MAE,
/// RMSE); the "set" column appears when a set is named (A/B compare).
fn table_ui(ui: &mut egui::Ui, id: &str, sets: &[(&str, &[SummaryRow])]) {
    let named = sets.iter().any(|(n, _)| !n.is_empty());
    egui::Grid::new(id).striped(true).num_columns(8 + named as usize).show(ui, |ui| {
        if named {
            ui.strong("set");
        }
        for h in ["method", "calibration", "condition", "n", "mean diff", "SD diff", "MAE", "RMSE"] {
            ui.strong(h);
        }
        ui.end_row();
        for (set, r) in sets.iter().flat_map(|(n, rows)| rows.iter().map(move |r| (*n, r))) {
            if named {
                ui.strong(set);
            }
            ui.label(&r.method);
            ui.label(&r.calibration);
            ui.label(&r.condition);
            ui.label(r.n_steps.to_string());
            for v in [r.mean_diff_deg, r.diff_sd_steps_deg.unwrap_or(f64::NAN), r.mae_deg, r.rmse_deg] {
                ui.label(num(v));
            }
            ui.end_row();
        }
    });
}

/// Drift view: RMSE per bin against time for both methods, with the slope.
pub fn drift_ui(ui: &mut egui::Ui, s: &AppState) {
    let Some(e) = s.results.estimate.clone() else { return views::empty_ui(ui, s) };
    let bin = s.params.validation.drift_bin_s;
    let a = views::pinned_estimate(s);
    let b = if a.is_some() { "B " } else { "" };
    let curve = |e: &crate::estimate::Estimate| derived::trial_drift(&derived::stride_rows(s, e), bin);
    let one = |(bins, fits): &(Vec<_>, Vec<crate::validate::drift::DriftFit>), method: &str| {
        let slope = fits.iter().find(|f| f.method == method).map(|f| (f.slope_deg_per_s, f.intercept_deg));
        (derived::drift_points(bins, method), slope)
    };
    let cb = curve(&e);
    let mut curves: Vec<_> = [("pdp", "PDP", views::PDP), ("trajectory", "trajectory", views::TRAJ)]
        .into_iter()
        .map(|(m, name, c)| (format!("{b}{name}"), c, one(&cb, m), false))
        .collect();
    if let Some(ea) = &a {
        let ca = curve(ea);
        for (m, name, c) in [("pdp", "A PDP", views::PDP_A), ("trajectory", "A trajectory", views::TRAJ_A)] {
            curves.push((name.to_string(), c, one(&ca, m), true));
        }
    }
    if curves.iter().all(|c| c.2 .0.is_empty()) {
        ui.label("The drift curve needs an optical reference (a session with mocap, or the demo).");
        return;
    }
    ui.horizontal_wrapped(|ui| {
        for (name, _, (_, slope), _) in &curves {
            ui.label(format!(
                "{name}: slope {}",
                slope.map_or("–".into(), |(v, _)| format!("{:.4} °/s ({:.2} °/min)", v, v * 60.0))
            ));
            ui.separator();
        }
        ui.label(format!("bins of {bin} s by stride start"));
    });
    // Condition changes: where the trial's reference FPA level changes (the demo) — marked as vertical lines.
    let refs = s.dataset.as_ref().and_then(|d| d.reference.clone());
    views::legend_if_room(Plot::new("drift"), ui)
        .x_axis_label("time (s)")
        .y_axis_label("RMSE IMU − optical (deg)")
        .show(ui, |pu| {
            for (name, c, (pts, slope), is_a) in &curves {
                if pts.is_empty() {
                    continue;
                }
                let style = if *is_a { egui_plot::LineStyle::dashed_dense() } else { egui_plot::LineStyle::Solid };
                pu.line(Line::new(name.as_str(), pts.clone()).color(*c).width(2.0).style(style));
                pu.points(Points::new(format!("{name} bins"), pts.clone()).color(*c).radius(2.5).filled(!is_a));
                if let Some((b, a0)) = slope {
                    let (x0, x1) = (pts[0][0], pts[pts.len() - 1][0]);
                    pu.line(
                        Line::new(format!("{name} trend"), vec![[x0, a0 + b * x0], [x1, a0 + b * x1]])
                            .color(*c)
                            .style(egui_plot::LineStyle::dashed_loose()),
                    );
                }
            }
            if let Some(r) = refs {
                for w in r.windows(2) {
                    if let (Some(a), Some(b)) = (w[0].fpa_deg, w[1].fpa_deg) {
                        if (a - b).abs() > 5.0 {
                            pu.vline(
                                egui_plot::VLine::new("condition change", w[1].t_start_s).color(egui::Color32::GRAY),
                            );
                        }
                    }
                }
            }
        });
}
