//! Builders of the thesis's figures from a [`Validation`] (the same numbers as the tables).
//!
//! Each returns a [`Figure`] spec; [`all`] lists every figure `fpalab validate` writes with its file stem.

use super::{Figure, HLine, Legend, Panel, Rgb, Series, VSpan};
use crate::validate::stats;
use crate::validate::summary::{alg_fpa, METHODS};
use crate::validate::{RepresentativeStride, StrideRow, Validation};

const CONDITIONS: [&str; 3] = ["natural", "toe-in", "toe-out"];

fn footer(v: &Validation) -> String {
    format!("fpalab {} · parameter set {}", env!("CARGO_PKG_VERSION"), v.params.hash_hex())
}

fn cond_color(c: &str) -> Rgb {
    match c {
        "toe-in" => Rgb::BLUE,
        "toe-out" => Rgb::GREEN,
        _ => Rgb::ORANGE,
    }
}

/// Thesis colours per calibration: optical dark blue, dynamic light blue, fixture orange.
pub fn calibration_color(c: &str) -> Rgb {
    match c {
        "optical" => Rgb::DARK_BLUE,
        "dynamic" => Rgb::LIGHT_BLUE,
        "fixture" => Rgb::ORANGE,
        _ => Rgb::PURPLE,
    }
}

fn method_name(m: &str) -> &'static str {
    if m == "pdp" {
        "Peak deceleration point"
    } else {
        "Trajectory estimation"
    }
}

fn calibrations(steps: &[StrideRow]) -> Vec<String> {
    let order = ["optical", "dynamic", "fixture", "none"];
    let mut c: Vec<String> = steps.iter().map(|s| s.calibration.clone()).collect();
    c.sort_by_key(|x| order.iter().position(|o| o == x).unwrap_or(9));
    c.dedup();
    c
}

fn participants(steps: &[StrideRow]) -> Vec<String> {
    let mut p: Vec<String> = steps.iter().map(|s| s.participant.clone()).collect();
    p.sort();
    p.dedup();
    p
}

fn straight<'a>(steps: &'a [StrideRow], cal: &'a str) -> impl Iterator<Item = &'a StrideRow> + 'a {
    steps.iter().filter(move |s| s.calibration == cal && s.is_straight())
}

/// Fig. 10.1: optical FPA of every straight stride per participant and condition, with each condition's
/// mean and ± 2 SD lines.
pub fn fpa_per_participant(v: &Validation) -> Figure {
    let cal = calibrations(&v.steps).into_iter().next().unwrap_or_default();
    let parts = participants(&v.steps);
    let mut p = Panel::new("", "participant", "optical FPA (°), toe-out positive");
    p.x_categories = parts.clone();
    p.legend = Legend::UpperRight;
    for (ci, c) in CONDITIONS.iter().enumerate() {
        let mut pts = Vec::new();
        let mut vals = Vec::new();
        for s in straight(&v.steps, &cal).filter(|s| s.condition == *c) {
            let Some(i) = parts.iter().position(|x| *x == s.participant) else { continue };
            let f = s.fpa_optical_deg.unwrap_or(f64::NAN);
            // spread the three conditions side by side, with a small deterministic jitter
            let jitter = ((s.stride * 37) % 11) as f64 / 11.0 * 0.12 - 0.06;
            pts.push([i as f64 + (ci as f64 - 1.0) * 0.22 + jitter, f]);
            vals.push(f);
        }
        if vals.is_empty() {
            continue;
        }
        let (m, sd) = (stats::mean(&vals), stats::sd(&vals));
        let col = cond_color(c);
        p.series.push(Series::points(format!("{c} (mean {m:.2}°)"), col, pts));
        p.hlines.push(HLine { y: m, color: col, dashed: false, label: String::new() });
        if sd.is_finite() {
            p.hlines.push(HLine { y: m + 2.0 * sd, color: col, dashed: true, label: String::new() });
            p.hlines.push(HLine { y: m - 2.0 * sd, color: col, dashed: true, label: String::new() });
        }
    }
    p.notes.push("solid: mean, dashed: ± 2 SD".into());
    let mut f = Figure::single("Fig. 10.1 — FPA per participant and walking condition (optical reference)", p)
        .with_footer(footer(v));
    f.width_px = 1300;
    f
}

/// Figs. 10.2–10.4: per-step difference (algorithm − optical) against the optical FPA for one condition,
/// one panel per method, one colour per calibration, each with its mean and ± 2 SD lines.
pub fn difference_vs_optical(v: &Validation, condition: &str) -> Figure {
    let mut panels = Vec::new();
    for m in METHODS {
        let mut p = Panel::new(method_name(m), "optical FPA (°)", "algorithm − optical (°)");
        for cal in calibrations(&v.steps) {
            let pts: Vec<[f64; 2]> = straight(&v.steps, &cal)
                .filter(|s| s.condition == condition)
                .filter_map(|s| Some([s.fpa_optical_deg?, alg_fpa(s, m)? - s.fpa_optical_deg?]))
                .collect();
            if pts.is_empty() {
                continue;
            }
            let d: Vec<f64> = pts.iter().map(|q| q[1]).collect();
            let (mu, sd) = (stats::mean(&d), stats::sd(&d));
            let col = calibration_color(&cal);
            p.series.push(Series::points(format!("{cal}: {mu:.2} ± {:.2}°", 2.0 * sd), col, pts));
            p.hlines.push(HLine { y: mu, color: col, dashed: false, label: String::new() });
            if sd.is_finite() {
                p.hlines.push(HLine { y: mu + 2.0 * sd, color: col, dashed: true, label: String::new() });
                p.hlines.push(HLine { y: mu - 2.0 * sd, color: col, dashed: true, label: String::new() });
            }
        }
        panels.push(p);
    }
    let num = match condition {
        "natural" => "10.2",
        "toe-in" => "10.3",
        _ => "10.4",
    };
    Figure {
        title: format!("Fig. {num} — difference to the optical FPA, {condition} walking (mean and ± 2 SD lines)"),
        footer: footer(v),
        width_px: 1100,
        height_px: 1000,
        columns: 1,
        panels,
    }
}

/// Fig. D.1: algorithm vs optical FPA, one panel per calibration, both methods, with R² and the identity.
pub fn scatter(v: &Validation) -> Figure {
    let mut panels = Vec::new();
    for cal in calibrations(&v.steps) {
        let mut p = Panel::new(format!("{cal} calibration"), "optical FPA (°)", "algorithm FPA (°)");
        p.legend = Legend::LowerRight;
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for (m, col) in METHODS.iter().zip([Rgb::BLUE, Rgb::ORANGE]) {
            let pts: Vec<[f64; 2]> = straight(&v.steps, &cal)
                .filter(|s| s.condition != "mixed")
                .filter_map(|s| Some([s.fpa_optical_deg?, alg_fpa(s, m)?]))
                .collect();
            if pts.is_empty() {
                continue;
            }
            let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().map(|q| (q[0], q[1])).unzip();
            for q in &pts {
                lo = lo.min(q[0]).min(q[1]);
                hi = hi.max(q[0]).max(q[1]);
            }
            if let Some(fit) = stats::linear_fit(&x, &y) {
                p.notes.push(format!("{}: R² = {:.4}, slope {:.3}", method_name(m), fit.r_squared, fit.slope));
            }
            p.series.push(Series::points(method_name(m), col, pts));
        }
        if lo.is_finite() {
            p.series.push(Series::dashed("identity", Rgb::GREY, vec![[lo, lo], [hi, hi]]));
        }
        panels.push(p);
    }
    let n = panels.len().max(1);
    Figure {
        title: "Fig. D.1 — algorithm vs optical FPA (straight strides of the natural, toe-in and toe-out trials)"
            .into(),
        footer: footer(v),
        width_px: 620 * n as u32,
        height_px: 640,
        columns: n,
        panels,
    }
}

/// Appendix E: per-participant box-and-whisker plots of (algorithm − optical) for one calibration and
/// condition, one panel per method.
pub fn boxes(v: &Validation, calibration: &str, condition: &str) -> Figure {
    let parts = participants(&v.steps);
    let mut panels = Vec::new();
    for (m, col) in METHODS.iter().zip([Rgb::BLUE, Rgb::ORANGE]) {
        let mut p = Panel::new(method_name(m), "participant", "algorithm − optical (°)");
        p.x_categories = parts.clone();
        p.legend = Legend::None;
        let mut b = Vec::new();
        for (i, part) in parts.iter().enumerate() {
            let d: Vec<f64> = straight(&v.steps, calibration)
                .filter(|s| s.condition == condition && s.participant == *part)
                .filter_map(|s| Some(alg_fpa(s, m)? - s.fpa_optical_deg?))
                .collect();
            if let Some(bs) = stats::box_stats(&d) {
                b.push((i as f64, bs));
            }
        }
        p.series.push(Series::boxes(method_name(m), col, 0.3, b));
        p.hlines.push(HLine { y: 0.0, color: Rgb::GREY, dashed: true, label: String::new() });
        panels.push(p);
    }
    Figure {
        title: format!("Appendix E — difference to the optical FPA per participant, {calibration} calibration, {condition} walking"),
        footer: footer(v),
        width_px: 1200,
        height_px: 900,
        columns: 1,
        panels,
    }
}

/// Fig. 10.5: RMSE per bin over the 10-minute trials, both methods, with the linear fits and the
/// condition-change intervals; one panel per calibration.
pub fn drift(v: &Validation) -> Figure {
    let mut cals: Vec<String> = v.drift_bins.iter().map(|b| b.calibration.clone()).collect();
    let order = ["optical", "dynamic", "fixture", "none"];
    cals.sort_by_key(|x| order.iter().position(|o| o == x).unwrap_or(9));
    cals.dedup();
    let mut panels = Vec::new();
    for cal in &cals {
        let mut p = Panel::new(format!("{cal} calibration"), "time since the start of the trial (s)", "RMSE (°)");
        for (k, iv) in v.change_intervals_s.iter().enumerate() {
            p.vspans.push(VSpan {
                x0: iv[0],
                x1: iv[1].max(iv[0] + v.params.validation.drift_bin_s / 2.0),
                color: Rgb::ORANGE,
                label: if k == 0 { "condition change".into() } else { String::new() },
            });
        }
        for (m, col) in METHODS.iter().zip([Rgb::BLUE, Rgb::GREEN]) {
            let pts: Vec<[f64; 2]> = v
                .drift_bins
                .iter()
                .filter(|b| &b.calibration == cal && b.method == *m)
                .map(|b| [(b.bin_start_s + b.bin_end_s) / 2.0, b.rmse_deg])
                .collect();
            if pts.is_empty() {
                continue;
            }
            let (x0, x1) = (pts.first().map(|q| q[0]).unwrap_or(0.0), pts.last().map(|q| q[0]).unwrap_or(0.0));
            p.series.push(Series::points(method_name(m), col, pts));
            if let Some(f) = v.drift_fits.iter().find(|f| &f.calibration == cal && f.method == *m) {
                p.series.push(Series::dashed(
                    format!("{}: {:.4}°/s", if *m == "pdp" { "PDP fit" } else { "trajectory fit" }, f.slope_deg_per_s),
                    col,
                    vec![
                        [x0, f.intercept_deg + f.slope_deg_per_s * x0],
                        [x1, f.intercept_deg + f.slope_deg_per_s * x1],
                    ],
                ));
            }
        }
        p.legend = Legend::UpperLeft;
        panels.push(p);
    }
    if panels.is_empty() {
        let mut p = Panel::new("no mixed-condition trial", "time since the start of the trial (s)", "RMSE (°)");
        p.notes.push("no 10-minute (condition = mixed) trial with straight strides".into());
        panels.push(p);
    }
    let n = panels.len();
    Figure {
        title: format!(
            "Fig. 10.5 — RMSE of (algorithm − optical) over all participants per {} s, 10-minute trial",
            v.params.validation.drift_bin_s
        ),
        footer: footer(v),
        width_px: 1200,
        height_px: (420 * n as u32).max(560),
        columns: 1,
        panels,
    }
}

fn rep_title(r: &RepresentativeStride) -> String {
    format!("participant {}, trial {}, stride {}, {} calibration", r.participant, r.trial, r.stride, r.calibration)
}

const AXES: [(&str, Rgb); 3] = [("x", Rgb::BLUE), ("y", Rgb::ORANGE), ("z", Rgb::GREEN)];

/// Fig. 6.4: one stride's foot-flat-frame velocities with (solid) and without (dashed) the drift correction.
pub fn stride_velocity(r: &RepresentativeStride, footer_text: &str) -> Figure {
    let mut p = Panel::new(rep_title(r), "time from mid-stance (s)", "velocity in F (m/s)");
    for (k, (ax, col)) in AXES.iter().enumerate() {
        p.series.push(Series::line(
            format!("v_{ax}"),
            *col,
            r.time_s.iter().zip(&r.vel_f_mps).map(|(t, v)| [*t, v[k]]).collect(),
        ));
        p.series.push(Series::dashed(
            format!("v_{ax} without drift correction"),
            *col,
            r.time_s.iter().zip(&r.vel_raw_f_mps).map(|(t, v)| [*t, v[k]]).collect(),
        ));
    }
    p.hlines.push(HLine { y: 0.0, color: Rgb::GREY, dashed: false, label: String::new() });
    p.legend = Legend::UpperRight;
    Figure::single("Fig. 6.4 — foot velocity over one stride, with and without the ZUPT drift correction", p)
        .with_footer(footer_text)
}

/// Fig. 6.5: one stride's smoothed free accelerations in F with the peak deceleration point marked.
pub fn stride_acceleration(r: &RepresentativeStride, footer_text: &str) -> Figure {
    let mut p = Panel::new(rep_title(r), "time from mid-stance (s)", "free acceleration in F, Hanning-smoothed (m/s²)");
    for (k, (ax, col)) in AXES.iter().enumerate() {
        p.series.push(Series::line(
            format!("a_{ax}"),
            *col,
            r.time_s.iter().zip(&r.acc_smooth_f_mps2).map(|(t, a)| [*t, a[k]]).collect(),
        ));
    }
    if let Some(i) = r.pdp_index {
        if let (Some(t), Some(a)) = (r.time_s.get(i), r.acc_smooth_f_mps2.get(i)) {
            let mut s = Series::points("peak deceleration point", Rgb::RED, vec![[*t, a[0]], [*t, a[1]]]);
            s.mark = super::Mark::Points { radius_px: 6, filled: true };
            p.series.push(s);
        }
    }
    if let Some(f) = r.fpa_pdp_deg {
        p.notes.push(format!("FPA at the PDP = atan(a_y/a_x) = {f:.2}°"));
    }
    p.hlines.push(HLine { y: 0.0, color: Rgb::GREY, dashed: false, label: String::new() });
    Figure::single("Fig. 6.5 — foot accelerations over one stride, peak deceleration point marked", p)
        .with_footer(footer_text)
}

/// Every figure of a validation, with its file stem.
pub fn all(v: &Validation) -> Vec<(String, Figure)> {
    let mut out = vec![("fig10_1_fpa_per_participant".to_string(), fpa_per_participant(v))];
    for (c, n) in CONDITIONS.iter().zip(["fig10_2", "fig10_3", "fig10_4"]) {
        out.push((format!("{n}_difference_{}", c.replace('-', "_")), difference_vs_optical(v, c)));
    }
    out.push(("figD_1_scatter".into(), scatter(v)));
    for cal in calibrations(&v.steps) {
        for c in CONDITIONS {
            out.push((format!("figE_boxes_{cal}_{}", c.replace('-', "_")), boxes(v, &cal, c)));
        }
    }
    out.push(("fig10_5_drift".into(), drift(v)));
    if let Some(r) = v.sessions.iter().find_map(|s| s.representative.as_ref()) {
        out.push(("fig6_4_stride_velocity".into(), stride_velocity(r, &footer(v))));
        out.push(("fig6_5_stride_acceleration".into(), stride_acceleration(r, &footer(v))));
    }
    out
}
