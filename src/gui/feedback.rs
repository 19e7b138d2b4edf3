//! The feedback lane under the per-step plot (issue 17, gait retraining): what a device running the
//! streaming estimator would have told the walker after each stride, and whether the optical FPA agrees.
//! Everything it shows comes from [`crate::workbench::feedback::feedback_lane`] (the rule of
//! [`crate::stream::feedback`], the one `fpalab stream --feedback` runs); this file draws it and maps the
//! controls to [`Command::SetFeedback`].

use super::params_ui::number_field;
use super::state::{AppState, Command};
use super::views::{self, axes, data_key, time_link, time_range};
use crate::stream::feedback::{FeedbackRule, Verdict};
use crate::workbench::feedback::{feedback_lane, lane_pending, FeedbackLane, FeedbackSetting, LaneCue};
use egui::Color32;
use egui_plot::{MarkerShape, Plot, Points, Span};

/// "toe out more" (the value is below the band): blue, pointing up.
pub const CUE_OUT: Color32 = views::PDP;
/// "toe in more" (above the band): orange, pointing down.
pub const CUE_IN: Color32 = views::TRAJ;
/// In the band: no cue.
pub const CUE_NONE: Color32 = views::OPTICAL;
/// A cue the optical FPA contradicts, and a stride the optical FPA says needed one.
pub const WRONG: Color32 = views::THRESHOLD;
pub const MISSED: Color32 = Color32::from_rgb(230, 190, 40);
/// The target band, a translucent fill (premultiplied).
const BAND_FILL: Color32 = Color32::from_rgba_premultiplied(12, 31, 12, 40);

/// The lane's one-line summary: fired of given, wrong of the fired cues with an optical reference, missed,
/// gated, lost. The same counts as `fpalab stream --feedback`'s report.
pub fn summary_text(lane: &FeedbackLane) -> String {
    let s = &lane.summary;
    let pct = |p: Option<f64>| p.map_or("–".to_string(), |x| format!("{x:.0} %"));
    let mut parts = vec![format!("fired {} of {} given ({})", s.fired, s.given, pct(s.fired_pct()))];
    if lane.judged {
        parts.push(format!("wrong {} of {} judged ({})", s.wrong, s.fired_compared, pct(s.wrong_pct())));
        parts.push(format!("missed {}", s.missed));
    } else {
        parts.push("no optical reference: not judged".into());
    }
    parts.push(format!("gated {}", s.gated));
    if lane.lost > 0 {
        parts.push(format!("lost {}", lane.lost));
    }
    parts.join(" · ")
}

/// Whether the lane is shown (a toggle kept in egui's memory; on at first).
fn lane_visible(ui: &egui::Ui) -> bool {
    ui.data(|d| d.get_temp(lane_toggle_id())).unwrap_or(true)
}

fn lane_toggle_id() -> egui::Id {
    egui::Id::unique("fpalab_feedback_lane_shown")
}

/// The lane plot's height in a view `available` points high.
pub fn lane_plot_height(available: f32) -> f32 {
    (available * 0.22).clamp(70.0, 160.0)
}

/// The height the lane takes below the per-step plots with a plot `plot_h` high, points (0 when there
/// is none; the header alone when hidden).
pub fn lane_height(ui: &egui::Ui, s: &AppState, plot_h: f32) -> f32 {
    if s.results.stream.is_none() {
        return 0.0;
    }
    // The header (toggle, summary) and, when shown, the controls, the key and the plot.
    let head = ui.spacing().interact_size.y + ui.spacing().item_spacing.y + 4.0;
    if lane_visible(ui) {
        head * 3.0 + plot_h + 4.0
    } else {
        head
    }
}

/// The feedback lane: the toggle and summary, the controls (band, rule, method, gating), and a plot on the
/// per-step time axis with the rule's value per stride against the band, a marker per cue, gated strides,
/// and the cues the optical FPA contradicts ringed. `plot_h`: the plot's height, points.
pub fn lane_ui(ui: &mut egui::Ui, s: &AppState, plot_h: f32, out: &mut Vec<Command>) {
    if s.results.stream.is_none() {
        return;
    }
    // The stream replay runs on the core's worker thread after a parameter change: the frame does not
    // wait for it (the next frame after it is done draws the lane; the plots above keep their size).
    let pending = lane_pending(s);
    let lane = if pending { None } else { feedback_lane(s) };
    let mut shown = lane_visible(ui);
    ui.horizontal(|ui| {
        ui.checkbox(&mut shown, egui::RichText::new("Feedback lane").strong()).on_hover_text(
            "what a device running the streaming estimator would tell the walker after each stride \
             (fpalab stream --feedback), judged against the optical FPA when there is one",
        );
        match &lane {
            Some(l) => {
                ui.add(egui::Label::new(summary_text(l)).truncate()).on_hover_text(format!(
                    "{}\nmedian delay from the stride's end to the cue: {:.2} s",
                    l.setting.describe(),
                    l.summary.median_delay_s
                ));
            }
            None if pending => {
                ui.weak("replaying the trial through the streaming estimator…");
            }
            None => {
                ui.weak("no lane: the streaming estimator gave no FPA with these parameters");
            }
        }
    });
    ui.data_mut(|d| d.insert_temp(lane_toggle_id(), shown));
    if !shown {
        return;
    }
    controls_ui(ui, s.feedback, out);
    let Some(lane) = lane else { return };
    let Some(e) = s.results.estimate.as_ref() else { return };
    let [lo, hi] = lane.setting.band_deg;
    let (t_lo, t_hi) = time_range(&e.time_s);
    let mid = 0.5 * (lo + hi);
    let of = |want: LaneCue| -> Vec<[f64; 2]> {
        lane.strides.iter().filter(|l| l.cue == want).map(|l| [l.t_s, l.value_deg.unwrap_or(mid)]).collect()
    };
    let with_verdict = |v: Verdict| -> Vec<[f64; 2]> {
        lane.strides.iter().filter(|l| l.verdict == Some(v)).map(|l| [l.t_s, l.value_deg.unwrap_or(mid)]).collect()
    };
    key_ui(ui, lane.judged);
    // What is left of the view (the controls and the key wrap to two lines each in a narrow window).
    let plot_h = plot_h.min(ui.available_height() - 4.0).max(40.0);
    // No plot legend: seven entries would cover the lane's right end; the key above says the same.
    let plot = Plot::new(("feedback_lane", data_key(s)))
        .height(plot_h)
        .default_x_bounds(t_lo, t_hi)
        .link_axis(time_link(s), [true, false])
        .link_cursor(time_link(s), [true, false])
        .include_y(lo)
        .include_y(hi);
    let resp = axes(plot, "time (s): when the cue is given", "rule value (deg)", "cue (deg)", plot_h).show(ui, |pu| {
        // Unnamed: a span draws its name inside it, cut to "t…" in a lane this low (the key names it).
        pu.span(Span::new("", lo..=hi).axis(egui_plot::Axis::Y).fill(BAND_FILL));
        pu.points(
            Points::new("toe out more", of(LaneCue::ToeOutMore)).color(CUE_OUT).shape(MarkerShape::Up).radius(4.0),
        );
        pu.points(
            Points::new("toe in more", of(LaneCue::ToeInMore)).color(CUE_IN).shape(MarkerShape::Down).radius(4.0),
        );
        pu.points(Points::new("in band (no cue)", of(LaneCue::None)).color(CUE_NONE).radius(2.0));
        pu.points(
            Points::new("gated (turning)", of(LaneCue::Gated))
                .color(views::EXCLUDED)
                .shape(MarkerShape::Cross)
                .radius(3.0),
        );
        if lane.judged {
            pu.points(
                Points::new("wrong vs optical", with_verdict(Verdict::Wrong)).color(WRONG).radius(7.0).filled(false),
            );
            pu.points(
                Points::new("missed vs optical", with_verdict(Verdict::Missed)).color(MISSED).radius(7.0).filled(false),
            );
        }
        if let Some(k) = s.selected {
            if let Some(l) = lane.strides.iter().find(|l| l.stride == Some(k)) {
                pu.points(
                    Points::new("selected stride", vec![[l.t_s, l.value_deg.unwrap_or(mid)]])
                        .color(views::SELECTED_RING)
                        .radius(9.0)
                        .filled(false),
                );
            }
        }
    });
    // Hover: the cue nearest the pointer; a click selects its stride.
    let Some(pos) = resp.response.hover_pos() else { return };
    let pts: Vec<views::StepPoint> = lane
        .strides
        .iter()
        .enumerate()
        .map(|(q, l)| views::StepPoint { stride: q, series: l.cue.as_str(), x: l.t_s, y: l.value_deg.unwrap_or(mid) })
        .collect();
    let Some(p) = views::nearest_point(&resp.transform, &pts, pos, 12.0) else { return };
    let l = &lane.strides[p.stride];
    let verdict = match (lane.judged, l.verdict) {
        (false, _) => "not judged (no optical reference)",
        (true, Some(Verdict::Right)) => "right: the optical FPA gives the same cue",
        (true, Some(Verdict::Wrong)) => "wrong: the optical FPA says otherwise",
        (true, Some(Verdict::Missed)) => "missed: the optical FPA is outside the band",
        (true, None) => "not judged (no cue, or a stride of the window has no optical FPA)",
    };
    let what = match l.stride {
        Some(k) => format!("stride {k}"),
        None => "a streamed stride the batch split otherwise".into(),
    };
    let value = l.value_deg.map_or("–".to_string(), |v| format!("{v:.1}°"));
    resp.response.clone().on_hover_text_at_pointer(format!(
        "{what} ({:.2}–{:.2} s), cue at {:.2} s: {} (rule value {value})\n{verdict}",
        l.t_start_s,
        l.t_end_s,
        l.t_s,
        l.cue.as_str()
    ));
    if resp.response.clicked() {
        if let Some(k) = l.stride {
            out.push(Command::Select(Some(k)));
        }
    }
}

/// The lane's key on one wrapped line, each marker drawn as the plot draws it.
fn key_ui(ui: &mut egui::Ui, judged: bool) {
    #[derive(Clone, Copy)]
    enum Glyph {
        Up,
        Down,
        Dot,
        Cross,
        Ring,
        Band,
    }
    let mut items = vec![
        (Glyph::Band, BAND_FILL.gamma_multiply(3.0), "target band"),
        (Glyph::Up, CUE_OUT, "toe out more"),
        (Glyph::Down, CUE_IN, "toe in more"),
        (Glyph::Dot, CUE_NONE, "in band (no cue)"),
        (Glyph::Cross, views::EXCLUDED, "gated (turning), drawn in the band"),
    ];
    if judged {
        items.push((Glyph::Ring, WRONG, "wrong vs optical"));
        items.push((Glyph::Ring, MISSED, "missed vs optical"));
    }
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 4.0;
        for (glyph, color, text) in items {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
            let (c, r) = (rect.center(), 4.5);
            let p = ui.painter();
            match glyph {
                Glyph::Up => {
                    p.add(egui::Shape::convex_polygon(
                        vec![c + egui::vec2(0.0, -r), c + egui::vec2(r, r), c + egui::vec2(-r, r)],
                        color,
                        egui::Stroke::NONE,
                    ));
                }
                Glyph::Down => {
                    p.add(egui::Shape::convex_polygon(
                        vec![c + egui::vec2(-r, -r), c + egui::vec2(r, -r), c + egui::vec2(0.0, r)],
                        color,
                        egui::Stroke::NONE,
                    ));
                }
                Glyph::Dot => {
                    p.circle_filled(c, 2.5, color);
                }
                Glyph::Cross => {
                    let st = egui::Stroke::new(1.5, color);
                    p.line_segment([c + egui::vec2(-r, -r), c + egui::vec2(r, r)], st);
                    p.line_segment([c + egui::vec2(-r, r), c + egui::vec2(r, -r)], st);
                }
                Glyph::Ring => {
                    p.circle_stroke(c, r + 1.0, egui::Stroke::new(1.5, color));
                }
                Glyph::Band => {
                    p.rect_filled(rect.shrink(1.0), 1.0, color);
                }
            }
            ui.weak(text);
            ui.add_space(8.0);
        }
    });
}

/// Band, rule, method and gating; each change is one [`Command::SetFeedback`] (an invalid one is refused
/// by the core with a message). Numbers apply on Enter or focus loss, as the parameter fields.
fn controls_ui(ui: &mut egui::Ui, cur: FeedbackSetting, out: &mut Vec<Command>) {
    let mut f = cur;
    ui.horizontal_wrapped(|ui| {
        let lbl = ui.label("band");
        number_field(ui, "feedback_band_low", &mut f.band_deg[0], 0.5, false, false)
            .labelled_by(lbl.id)
            .on_hover_text("the band's low end, degrees (toe-out +); below it: \"toe out more\"");
        let lbl_hi = ui.label("to");
        number_field(ui, "feedback_band_high", &mut f.band_deg[1], 0.5, false, false)
            .labelled_by(lbl_hi.id)
            .on_hover_text("the band's high end, degrees; above it: \"toe in more\"");
        ui.label("deg");
        ui.separator();
        let lbl = ui.label("rule");
        let n_of = |r: FeedbackRule| match r {
            FeedbackRule::LastStride => None,
            FeedbackRule::MeanOfLast(n) => Some(n),
        };
        let rule_text = match f.rule {
            FeedbackRule::LastStride => "last stride".to_string(),
            FeedbackRule::MeanOfLast(n) => format!("mean of last {n}"),
        };
        egui::ComboBox::from_id_salt("feedback_rule")
            .selected_text(rule_text)
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut f.rule, FeedbackRule::LastStride, "last stride");
                let n = n_of(cur.rule).unwrap_or(3);
                ui.selectable_value(&mut f.rule, FeedbackRule::MeanOfLast(n), format!("mean of last {n}"));
            })
            .response
            .labelled_by(lbl.id);
        if let Some(n) = n_of(f.rule) {
            let mut v = n as f64;
            let lbl = ui.label("N");
            if number_field(ui, "feedback_rule_n", &mut v, 0.1, true, false).labelled_by(lbl.id).changed() {
                f.rule = FeedbackRule::MeanOfLast(v.round().max(0.0) as usize);
            }
        }
        ui.separator();
        let lbl = ui.label("FPA method");
        egui::ComboBox::from_id_salt("feedback_method")
            .selected_text(if f.trajectory { "trajectory" } else { "PDP" })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut f.trajectory, true, "trajectory");
                ui.selectable_value(&mut f.trajectory, false, "PDP");
            })
            .response
            .labelled_by(lbl.id);
        ui.checkbox(&mut f.gating, "gate on turns")
            .on_hover_text("no feedback while the walking direction changes (thesis §11.2.2)");
        if f != FeedbackSetting::default() && ui.small_button("defaults").clicked() {
            f = FeedbackSetting::default();
        }
    });
    if f != cur {
        out.push(Command::SetFeedback(f));
    }
}
