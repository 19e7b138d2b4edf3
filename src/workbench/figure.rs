//! Every view as a figure spec for the library's renderer (`figures::render`, SVG and PNG, the same code
//! the CLI uses): the same numbers the view draws, the parameter hash in the footer.

use super::decimate;
use super::derived;
use super::state::{self, AppState, View};
use crate::estimate::Estimate;
use crate::figures::{Figure, HLine, Panel, Rgb, Series, VSpan};
use nalgebra::{Point3, Rotation3, Vector3};

/// Which frame the strides' trajectories are drawn in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Frame3d {
    /// Every stride from the origin in its own foot-flat frame F (the FPA plane is the x–y plane).
    #[default]
    FootFlat,
    /// Strides chained in the local frame L by their heading at the start.
    Chained,
}

/// The polyline of every stride in the chosen frame, world metres; at most `max_points` points in all.
pub fn stride_polylines(e: &Estimate, frame: Frame3d, max_points: usize) -> Vec<Vec<Point3<f64>>> {
    let total = e.traces.pos_f_m.len().max(1);
    let step = total.div_ceil(max_points.max(1)).max(1);
    let mut origin = Vector3::zeros();
    let mut out = Vec::with_capacity(e.strides.len());
    let psi0 = e.strides.first().map_or(0.0, |s| s.heading_l_deg.to_radians());
    for (k, st) in e.strides.iter().enumerate() {
        let Some(tr) = e.traces.stride(k) else { continue };
        let rot = match frame {
            Frame3d::FootFlat => Rotation3::identity(),
            // Relative to the first stride's heading, so the walk starts along +x.
            Frame3d::Chained => Rotation3::from_axis_angle(&Vector3::z_axis(), st.heading_l_deg.to_radians() - psi0),
        };
        let base = if frame == Frame3d::Chained { origin } else { Vector3::zeros() };
        let n = tr.pos_f_m.len();
        let mut line: Vec<Point3<f64>> =
            (0..n).step_by(step).map(|i| Point3::from(base + rot * tr.pos_f_m[i])).collect();
        if let Some(last) = tr.pos_f_m.last() {
            line.push(Point3::from(base + rot * last));
            if frame == Frame3d::Chained {
                origin = base + rot * last;
                origin.z = 0.0;
            }
        }
        out.push(line);
    }
    out
}

const STANCE: Rgb = Rgb(170, 220, 170);
const SELECTED: Rgb = Rgb(230, 180, 230);

fn footer(s: &AppState) -> String {
    let what = s.dataset.as_ref().map_or(String::new(), |d| d.label.clone());
    format!(
        "fpalab {} · {} · calibration {} · params {}",
        env!("CARGO_PKG_VERSION"),
        what,
        s.params.calibration.as_str(),
        s.params.hash_hex()
    )
}

fn grid(title: String, s: &AppState, columns: usize, panels: Vec<Panel>, w: u32, h: u32) -> Figure {
    Figure { title, footer: footer(s), width_px: w, height_px: h, columns, panels }
}

/// The figure of `view` for the current state, or `None` when there is nothing to draw.
/// `frame` is the frame of the 3D trajectories view.
pub fn view_figure(s: &AppState, view: View, frame: Frame3d) -> Option<Figure> {
    let e = s.results.estimate.clone()?;
    let label = s.dataset.as_ref().map_or("trial".to_string(), |d| d.label.clone());
    let mid = |st: &crate::estimate::Stride| 0.5 * (st.t_start_s + st.t_end_s);
    let (opt, exc) = derived::per_stride_reference(s);
    match view {
        View::Signals => {
            let t = &e.time_s;
            let (t0, t1) = (t.first().copied()?, t.last().copied()?);
            let p = &s.params.stance;
            let det = &e.stance;
            let mut spans: Vec<VSpan> = det
                .stances
                .iter()
                .enumerate()
                .map(|(k, st)| VSpan {
                    x0: t[st.start],
                    x1: t[st.end],
                    color: STANCE,
                    label: if k == 0 { "mid-stance".into() } else { String::new() },
                })
                .collect();
            if let Some(st) = state::selected_stride(s) {
                spans.push(VSpan {
                    x0: st.t_start_s,
                    x1: st.t_end_s,
                    color: SELECTED,
                    label: "selected stride".into(),
                });
            }
            let th = |y: f64, l: &str| HLine { y, color: Rgb::RED, dashed: true, label: l.into() };
            let mk = |title: &str, ylab: &str, y: &[f64], lines: Vec<HLine>| {
                let mut pnl = Panel::new(title, "time (s)", ylab);
                pnl.series.push(Series::line(title, Rgb::BLUE, decimate::min_max(t, y, t0, t1, 1500)));
                pnl.hlines = lines;
                pnl.vspans = spans.clone();
                pnl
            };
            Some(grid(
                format!("Stance detector signals — {label}"),
                s,
                1,
                vec![
                    mk(
                        "|a|",
                        "|a| (m/s²)",
                        &det.acc_norm_mps2,
                        vec![th(p.acc_norm_min_mps2, "thresholds"), th(p.acc_norm_max_mps2, "")],
                    ),
                    mk(
                        "local variance of |a|",
                        "variance ((m/s²)²)",
                        &det.acc_var,
                        vec![th(p.acc_var_max, "threshold")],
                    ),
                    mk("|ω|", "|ω| (deg/s)", &det.gyr_norm_dps, vec![th(p.gyr_norm_max_dps, "threshold")]),
                ],
                1400,
                1000,
            ))
        }
        View::Steps => {
            let clean = |k: usize| exc.get(k).is_some_and(|x| x.is_none());
            let pick = |f: &dyn Fn(usize) -> Option<f64>, want_clean: bool| -> Vec<[f64; 2]> {
                e.strides
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| clean(*k) == want_clean)
                    .filter_map(|(k, st)| f(k).map(|v| [mid(st), v]))
                    .collect()
            };
            let mut a = Panel::new("FPA per stride", "time (s)", "FPA (deg, toe-out +)");
            a.series.push(Series::points("PDP", Rgb::BLUE, pick(&|k| e.strides[k].fpa_pdp_deg, true)));
            a.series.push(Series::points("trajectory", Rgb::ORANGE, pick(&|k| e.strides[k].fpa_traj_deg, true)));
            a.series.push(Series::points("excluded", Rgb::GREY, pick(&|k| e.strides[k].fpa_pdp_deg, false)));
            let mut panels = vec![a];
            if opt.iter().any(|o| o.is_some()) {
                panels[0].series.push(Series::points("optical", Rgb::GREEN, pick(&|k| opt[k], true)));
                let mut b = Panel::new("Difference to optical", "time (s)", "IMU − optical (deg)");
                b.series.push(Series::points(
                    "PDP − optical",
                    Rgb::BLUE,
                    pick(&|k| Some(e.strides[k].fpa_pdp_deg? - opt[k]?), true),
                ));
                b.series.push(Series::points(
                    "trajectory − optical",
                    Rgb::ORANGE,
                    pick(&|k| Some(e.strides[k].fpa_traj_deg? - opt[k]?), true),
                ));
                b.hlines.push(HLine { y: 0.0, color: Rgb::BLACK, dashed: false, label: String::new() });
                panels.push(b);
            }
            let n = panels.len() as u32;
            Some(grid(format!("Per-step FPA — {label}"), s, 1, panels, 1200, 450 * n + 100))
        }
        View::Inspector => {
            let k = s.selected.unwrap_or(0).min(e.strides.len().checked_sub(1)?);
            let st = &e.strides[k];
            let tr = e.traces.stride(k)?;
            let dt = 1.0 / e.rate_hz;
            let comp = |v: &[nalgebra::Vector3<f64>], c: usize| -> Vec<[f64; 2]> {
                v.iter().enumerate().map(|(i, x)| [st.t_start_s + i as f64 * dt, x[c]]).collect()
            };
            let mut acc = Panel::new("Free acceleration in F (Fig. 6.5)", "time (s)", "acceleration (m/s²)");
            acc.series.push(Series::line("a_x", Rgb::LIGHT_BLUE, comp(tr.free_acc_f_mps2, 0)));
            acc.series.push(Series::line("a_y", Rgb(255, 190, 130), comp(tr.free_acc_f_mps2, 1)));
            acc.series.push(Series::line("a_x smoothed", Rgb::BLUE, comp(tr.free_acc_smooth_f_mps2, 0)));
            acc.series.push(Series::line("a_y smoothed", Rgb::ORANGE, comp(tr.free_acc_smooth_f_mps2, 1)));
            if let Some(i) = st.pdp_sample {
                let t = e.time_s.get(i).copied().unwrap_or(0.0);
                acc.vspans.push(VSpan { x0: t - 0.5 * dt, x1: t + 0.5 * dt, color: Rgb::RED, label: "PDP".into() });
            }
            let mut vel = Panel::new("Velocity in F (Fig. 6.4)", "time (s)", "velocity (m/s)");
            for (c, n, col) in [(0, "x", Rgb::BLUE), (1, "y", Rgb::ORANGE), (2, "z", Rgb::GREEN)] {
                vel.series.push(Series::dashed(format!("v_{n} raw"), col, comp(tr.vel_raw_f_mps, c)));
                vel.series.push(Series::line(format!("v_{n} corrected"), col, comp(tr.vel_f_mps, c)));
            }
            let sgn = e.side.sign();
            let mut top = Panel::new("Top view in F", "x forward (m)", "toe-out (m)");
            top.series.push(Series::line(
                "trajectory",
                Rgb::BLUE,
                tr.pos_f_m.iter().map(|p| [p.x, sgn * p.y]).collect(),
            ));
            top.series.push(Series::dashed(
                "walking vector",
                Rgb::ORANGE,
                vec![[0.0, 0.0], [st.end_pos_f_m.x, sgn * st.end_pos_f_m.y]],
            ));
            top.series.push(Series::dashed(
                "foot vector",
                Rgb::GREY,
                vec![[0.0, 0.0], [st.stride_length_m.max(0.3) * 0.5, 0.0]],
            ));
            let f = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.2}°"));
            top.notes = vec![
                format!(
                    "FPA PDP {} · trajectory {} · optical {}",
                    f(st.fpa_pdp_deg),
                    f(st.fpa_traj_deg),
                    f(opt.get(k).copied().flatten())
                ),
                format!(
                    "flags: {}",
                    if st.flags.is_empty() { "none".into() } else { crate::estimate::flags_to_string(&st.flags) }
                ),
            ];
            Some(grid(format!("Stride {k} — {label}"), s, 3, vec![acc, vel, top], 1800, 600))
        }
        View::Trajectories => {
            let lines = stride_polylines(&e, frame, 20_000);
            let mut top = Panel::new("Top view (x–y)", "x (m)", "y (m)");
            let mut side = Panel::new("Side view (x–z)", "x (m)", "z (m)");
            for (k, l) in lines.iter().enumerate() {
                let (c, lab) = if Some(k) == s.selected {
                    (Rgb::PURPLE, "selected stride")
                } else {
                    (Rgb::LIGHT_BLUE, if k == 0 { "strides" } else { "" })
                };
                top.series.push(Series::line(lab, c, l.iter().map(|p| [p.x, p.y]).collect()));
                side.series.push(Series::line(lab, c, l.iter().map(|p| [p.x, p.z]).collect()));
            }
            // Draw the selected stride last so it is on top.
            if let Some(k) = s.selected.filter(|&k| k < top.series.len()) {
                let a = top.series.remove(k);
                top.series.push(a);
                let b = side.series.remove(k);
                side.series.push(b);
            }
            let frame = match frame {
                Frame3d::FootFlat => "foot-flat frame F",
                Frame3d::Chained => "chained in L",
            };
            Some(grid(format!("Foot trajectories, {frame} — {label}"), s, 2, vec![top, side], 1600, 700))
        }
        View::Drift => {
            let d = derived::trial_drift_of(s, &e);
            let mut pnl = Panel::new("Drift curve", "time (s)", "RMSE IMU − optical (deg)");
            for (method, name, c) in [("pdp", "PDP", Rgb::BLUE), ("trajectory", "trajectory", Rgb::ORANGE)] {
                let pts = derived::drift_points(&d.bins, method);
                if pts.is_empty() {
                    continue;
                }
                pnl.series.push(Series::line(name, c, pts));
                for (k, t) in d.trends.iter().filter(|t| t.method == method).enumerate() {
                    let y = |x: f64| t.intercept_deg + t.slope_deg_per_s * x;
                    let label = if k == 0 { format!("{name} trend per condition") } else { String::new() };
                    pnl.series.push(Series::dashed(label, c, vec![[t.t0_s, y(t.t0_s)], [t.t1_s, y(t.t1_s)]]));
                    pnl.notes.push(format!(
                        "{name} {:.0}–{:.0} s: {:+.4} °/s ({} bins)",
                        t.t0_s, t.t1_s, t.slope_deg_per_s, t.n_bins
                    ));
                }
            }
            if pnl.series.is_empty() {
                return None;
            }
            // Condition changes as thin bands (the figure renderer has vertical spans, not lines).
            let w = (s.params.validation.drift_bin_s * 0.1).max(0.5);
            for (k, t) in d.changes_s.iter().enumerate() {
                pnl.vspans.push(VSpan {
                    x0: t - 0.5 * w,
                    x1: t + 0.5 * w,
                    color: Rgb(150, 150, 170),
                    label: if k == 0 { "condition change".into() } else { String::new() },
                });
            }
            pnl.notes.extend(d.notes.iter().cloned());
            Some(grid(format!("Drift — {label}"), s, 1, vec![pnl], 1200, 650))
        }
        View::Statistics => {
            let strides = derived::stride_rows(s, &e);
            let rows = derived::trial_summary(&strides);
            if rows.is_empty() {
                return None;
            }
            let mut pnl = Panel::new("IMU vs optical", "stride", "FPA (deg)");
            for (method, name, c) in [("pdp", "PDP", Rgb::BLUE), ("trajectory", "trajectory", Rgb::ORANGE)] {
                let p = derived::pairs(&strides, method);
                pnl.series.push(Series::points(name, c, p.iter().map(|x| [x.1, x.0]).collect()));
            }
            pnl.x_label = "optical FPA (deg)".into();
            pnl.y_label = "IMU FPA (deg)".into();
            // The cells of validate::table (what the view and stats.txt show).
            pnl.notes = crate::validate::table::table_10_1(&rows)
                .iter()
                .flat_map(|b| {
                    b.rows.iter().map(move |r| {
                        let c = r.cells();
                        format!(
                            "{} {} {}: n={} mean diff {}° SD {} MAE {}° RMSE {}° p {}",
                            b.calibration, r.method, c[1], c[2], c[3], c[4], c[5], c[7], c[9]
                        )
                    })
                })
                .collect();
            Some(grid(format!("Table 10.1 rows — {label}"), s, 1, vec![pnl], 1100, 750))
        }
    }
}
