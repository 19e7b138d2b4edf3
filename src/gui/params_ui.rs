//! The parameter panel: every `Params` field with unit, default, reset button and derived sample count.

use super::param_spec::{section, SPECS};
use super::state::{self, AppState, Command};
use crate::model::Side;
use crate::params::{CalibrationMode, Kind, ParamError, Params, PARAMS, PRESETS};
use crate::workbench::param_edit;

/// Draw the panel; edits come back as commands.
pub fn params_ui(ui: &mut egui::Ui, s: &AppState, out: &mut Vec<Command>) {
    let mut p = s.params.clone();
    let d = Params::default();
    let rate = s.dataset.as_ref().map(|d| d.signals.rate_hz);
    let counts = rate.map(|r| p.samples(r));

    ui.horizontal(|ui| {
        ui.strong("Parameters");
        if state::is_dirty(s) {
            ui.label(egui::RichText::new("unsaved").italics()).on_hover_text("differs from the saved parameter file");
        }
        if ui.small_button("reset all").on_hover_text("restore every parameter to its thesis default").clicked() {
            out.push(Command::ResetAllParams);
        }
    });
    // Errors are shown beside their fields (below) and in the banner over the views, never above the list:
    // a line appearing here would push every field down under the pointer.
    let errors = field_errors(&s.params);
    let error_of = |key: &str| errors.iter().find(|e| e.field == key);

    egui::Grid::new("params_top").num_columns(3).striped(true).show(ui, |ui| {
        // A named parameter set (`--params NAME`): what the current set is, and a menu to apply one.
        let lbl = ui.label("parameter set").on_hover_text(
            "heijs2023: the thesis; tan2021: Tan et al. 2021 (Hanning 0.29 s, search from 56 %, smoothing 0.8); \
             fpalab: lever-arm corrected trajectory and PDP. Applying one keeps the calibration, method, \
             orientation source and validation settings.",
        );
        let current = s.params.preset_name().unwrap_or("custom");
        egui::ComboBox::from_id_salt("preset")
            .selected_text(current)
            .show_ui(ui, |ui| {
                for name in PRESETS {
                    if ui.selectable_label(current == name, name).clicked() && current != name {
                        out.push(Command::ApplyPreset(name.to_string()));
                    }
                }
            })
            .response
            .labelled_by(lbl.id);
        ui.label("");
        ui.end_row();

        let lbl = ui.label("calibration");
        // What each mode runs as on what is open (a single file has no calibration trials: dynamic runs the
        // walking calibration, optical is impossible; a session may lack some trials).
        let used = |m: CalibrationMode| state::calibration_used(s, m);
        egui::ComboBox::from_id_salt("calibration")
            .selected_text(used(p.calibration))
            .show_ui(ui, |ui| {
                for m in CalibrationMode::ALL {
                    ui.selectable_value(&mut p.calibration, m, used(m));
                }
            })
            .response
            .labelled_by(lbl.id);
        reset_button(ui, p.calibration == d.calibration, "calibration", d.calibration.as_str(), out);
        ui.end_row();

        // The fixture's yaw offset: set here for a single file, from session.toml for a session.
        if let Some(ds) = &s.dataset {
            let lbl = ui.label("fixture yaw").on_hover_text(
                "yaw of the sensor in the fixture about the foot's vertical, degrees: the fixture calibration's \
                 only angle besides the tilt",
            );
            match &ds.calibration {
                None => {
                    let mut yaw = s.fixture_yaw_deg;
                    let r = ui
                        .horizontal(|ui| {
                            let r = number_field(ui, "fixture_yaw_deg", &mut yaw, 0.5, false, false);
                            ui.label("deg");
                            r
                        })
                        .inner
                        .labelled_by(lbl.id)
                        .on_hover_text(
                            "used by the fixture calibration of this file (no calibration trials); \
                             type a value and press Enter",
                        );
                    if r.changed() && yaw != s.fixture_yaw_deg {
                        out.push(Command::SetFixtureYaw(yaw));
                    }
                    if ui
                        .add_enabled(s.fixture_yaw_deg != 0.0, egui::Button::new("reset").small())
                        .on_hover_text("reset to 0°")
                        .clicked()
                    {
                        out.push(Command::SetFixtureYaw(0.0));
                    }
                }
                Some(data) => {
                    ui.label(format!("{:.1}° (session.toml)", data.fixture_yaw_offset_deg))
                        .labelled_by(lbl.id)
                        .on_hover_text("set in the session's [calibration] fixture_yaw_offset_deg");
                    ui.label("");
                }
            }
            ui.end_row();
        }

        // Who the side is taken from (not a parameter: the session's manifest, or the file's preset).
        let lbl = ui.label("side");
        let mut side = s.side_override;
        // Where the side comes from when not set here: the session's manifest, or for a single file its
        // preset (gaitmap-left …), else right.
        let has_session = s.dataset.as_ref().is_some_and(|d| d.session.is_some());
        let auto = if has_session { "from session" } else { "from file" };
        let side_text = match side {
            None => format!("{auto} ({})", state::side(s).as_str()),
            Some(x) => x.as_str().to_string(),
        };
        egui::ComboBox::from_id_salt("side")
            .selected_text(side_text)
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut side, None, auto).on_hover_text(if has_session {
                    "the foot named in session.toml"
                } else {
                    "the side of the file's preset (e.g. gaitmap-left), else right"
                });
                ui.selectable_value(&mut side, Some(Side::Left), "left");
                ui.selectable_value(&mut side, Some(Side::Right), "right");
            })
            .response
            .labelled_by(lbl.id);
        if side != s.side_override {
            out.push(Command::SetSide(side));
        }
        ui.label("");
        ui.end_row();

        // Every other parameter that is not a plain number, in the order of the PARAMS table (a row added
        // there appears here by its kind: a checkbox, a menu of its serde names or a list field).
        // The values as their TOML form: made again only when the parameters change (the defaults once).
        let cache_id = egui::Id::unique("fpalab_params_toml");
        let cached: Option<(Params, Option<toml::Value>)> = ui.data(|d| d.get_temp(cache_id));
        let now = match cached {
            Some((q, v)) if q == p => v,
            _ => {
                let v = toml_value(&p);
                ui.data_mut(|d| d.insert_temp(cache_id, (p.clone(), v.clone())));
                v
            }
        };
        for spec in PARAMS.iter().filter(|r| r.number().is_none() && !BELOW_THE_TABLE.contains(&r.key)) {
            if spec.key == "calibration" {
                continue; // drawn first, above, with what each mode runs as
            }
            let value = now.as_ref().and_then(|v| lookup(v, spec.key)).cloned();
            let default = DEFAULTS.as_ref().and_then(|v| lookup(v, spec.key));
            let is_default = value.as_ref() == default;
            let lbl = row_label(ui, spec.label).on_hover_text(format!("{} ({}): {}", spec.label, spec.key, spec.doc));
            let edited = match spec.kind {
                Kind::Flag => {
                    let mut on = value.as_ref().and_then(|v| v.as_bool()).unwrap_or(false);
                    let r = ui.checkbox(&mut on, flag_text(spec.key)).on_hover_text(spec.doc);
                    r.changed().then(|| on.to_string())
                }
                Kind::Choice(options) => {
                    let current = value.as_ref().and_then(|v| v.as_str()).unwrap_or("").to_string();
                    let mut picked = None;
                    egui::ComboBox::from_id_salt(spec.key)
                        .selected_text(current.as_str())
                        .show_ui(ui, |ui| {
                            for o in options {
                                if ui.selectable_label(current == *o, *o).clicked() && current != *o {
                                    picked = Some(o.to_string());
                                }
                            }
                        })
                        .response
                        .labelled_by(lbl.id)
                        .on_hover_text(spec.doc);
                    picked
                }
                Kind::List { example, .. } => {
                    list_field(ui, spec.key, &value_text(value.as_ref()), example, lbl.id, error_of(spec.key).is_some())
                }
                Kind::Number(_) => None,
            };
            if let Some(text) = edited {
                match param_edit::with_value(&p, spec, &text) {
                    Ok(q) => p = q,
                    Err(e) => out.push(Command::Notify(state::Message::error(e))),
                }
            }
            if ui
                .add_enabled(!is_default, egui::Button::new("reset").small())
                .on_hover_text(format!("reset to {}", value_text(default)))
                .clicked()
            {
                if let Ok(q) = param_edit::with_value(&p, spec, &value_text(default)) {
                    p = q;
                }
            }
            ui.end_row();
        }
    });

    let mut sections: Vec<&str> = SPECS.iter().map(|s| section(s.key)).collect();
    sections.dedup();
    // One grid for every section, so the columns line up from [stance] to [validation].
    egui::Grid::new("params").num_columns(5).striped(true).show(ui, |ui| {
        for sec in sections {
            // Root keys (before any section in the TOML) have no section name.
            let head = if sec.is_empty() { "(top level)".to_string() } else { format!("[{sec}]") };
            ui.label(egui::RichText::new(head).monospace().strong());
            ui.end_row();
            for spec in SPECS.iter().filter(|s| section(s.key) == sec) {
                // Labels keep to a fixed width (cut, whole on hover) so the panel fits a 1100 px window.
                let label = ui
                    .allocate_ui_with_layout(
                        egui::vec2(LABEL_COL_W, ui.spacing().interact_size.y),
                        egui::Layout::left_to_right(egui::Align::Center),
                        |ui| {
                            ui.set_max_width(LABEL_COL_W);
                            ui.add(egui::Label::new(spec.label).truncate())
                        },
                    )
                    .inner
                    .on_hover_text(format!("{} ({}): {}", spec.label, spec.key, spec.doc));
                let mut v = (spec.get)(&p);
                let integer = spec.integer;
                let err = error_of(spec.key);
                let resp = number_field(ui, spec.key, &mut v, spec.speed, integer, err.is_some())
                    .labelled_by(label.id)
                    .on_hover_text(format!(
                        "{} ({}), default {}. Type a value and press Enter (or click elsewhere) to apply it; \
                         drag or use the arrow keys to change it live.",
                        spec.key,
                        spec.unit,
                        spec.default_value()
                    ));
                if resp.changed() {
                    (spec.set)(&mut p, v);
                }
                ui.label(spec.unit);
                derived_or_error_cell(ui, err, spec.samples.zip(counts).map(|(f, c)| f(&c)));
                let is_def = spec.is_default(&p);
                if ui
                    .add_enabled(!is_def, egui::Button::new("reset").small())
                    .on_hover_text(format!("reset to {} {}", spec.default_value(), spec.unit))
                    .clicked()
                {
                    out.push(Command::ResetParam(spec.key));
                }
                ui.end_row();
            }
        }
    });
    ui.horizontal(|ui| {
        let mut on = p.validation.fpa_range_deg.is_some();
        ui.checkbox(&mut on, "optical FPA range");
        match (on, p.validation.fpa_range_deg) {
            (true, None) => p.validation.fpa_range_deg = Some([-30.0, 45.0]),
            (false, Some(_)) => p.validation.fpa_range_deg = None,
            _ => {}
        }
        let err = error_of("validation.fpa_range_deg");
        if let Some(r) = &mut p.validation.fpa_range_deg {
            number_field(ui, "fpa_range_min", &mut r[0], 0.5, false, err.is_some());
            ui.label("…");
            number_field(ui, "fpa_range_max", &mut r[1], 0.5, false, err.is_some());
            ui.label("deg");
        }
        if let Some(e) = err {
            ui.colored_label(ui.visuals().error_fg_color, e.expected.as_str()).on_hover_text(e.to_string());
        }
    });
    if p != s.params {
        out.push(Command::SetParams(p));
    }
}

/// Rows of [`PARAMS`] drawn below the numeric table rather than in the top grid.
const BELOW_THE_TABLE: [&str; 1] = ["validation.fpa_range_deg"];

/// The value at a dotted key of a parameter set's TOML form.
fn lookup<'a>(v: &'a toml::Value, key: &str) -> Option<&'a toml::Value> {
    key.split('.').try_fold(v, |v, k| v.get(k))
}

/// A parameter set as its TOML form (what `param_edit` reads and writes flags, choices and lists through).
fn toml_value(p: &Params) -> Option<toml::Value> {
    toml::from_str(&p.to_toml()).ok()
}

/// The defaults' TOML form.
static DEFAULTS: std::sync::LazyLock<Option<toml::Value>> = std::sync::LazyLock::new(|| toml_value(&Params::default()));

/// A value as `param_edit::value_text` writes it (`dynamic`, `true`, `0.19, 0, 0`; absent: `none`).
fn value_text(v: Option<&toml::Value>) -> String {
    match v {
        None => "none".into(),
        Some(toml::Value::String(s)) => s.clone(),
        Some(toml::Value::Array(a)) => a.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", "),
        Some(x) => x.to_string(),
    }
}

/// A row's name in the top grid, cut to the names' column width (whole on hover).
fn row_label(ui: &mut egui::Ui, text: &str) -> egui::Response {
    ui.allocate_ui_with_layout(
        egui::vec2(LABEL_COL_W, ui.spacing().interact_size.y),
        egui::Layout::left_to_right(egui::Align::Center),
        |ui| {
            ui.set_max_width(LABEL_COL_W);
            ui.add(egui::Label::new(text).truncate())
        },
    )
    .inner
}

/// What a flag's checkbox says it does when ticked (the row's name is the parameter's label).
fn flag_text(key: &str) -> &'static str {
    match key {
        "heading_reset" => "at every stride start",
        "stance.recover_missed" => "split long strides",
        "pdp.lever_arm_correction" => "at the metatarsal heads",
        "pdp.heading_change_correction" => "to the heel's direction",
        "pdp.drift_correction" => "the trajectory's de-drift",
        "trajectory.lever_arm_correction" => "heel-to-heel walking vector",
        "turns.detect" => "from the IMU",
        "validation.treadmill_detection" => "from the mocap",
        _ => "on",
    }
}

/// A list parameter as text (`0.19, 0, 0`; empty = absent, the default): like the number fields, what is
/// typed is applied on Enter or when the field loses focus. Returns the text to apply.
fn list_field(
    ui: &mut egui::Ui,
    key: &str,
    current: &str,
    example: &str,
    label: egui::Id,
    invalid: bool,
) -> Option<String> {
    let id = egui::Id::unique(("fpalab_list_field", key));
    let shown = if current == "none" { String::new() } else { current.to_string() };
    let mut text: String = ui.data(|d| d.get_temp(id)).unwrap_or_else(|| shown.clone());
    let r = ui
        .add(
            egui::TextEdit::singleline(&mut text)
                .id(id.with("edit"))
                .desired_width(110.0)
                .hint_text(format!("none, e.g. {}", example.trim_matches(['[', ']']))),
        )
        .labelled_by(label)
        .on_hover_text("numbers separated by commas, metres; empty for none. Press Enter to apply.");
    if invalid {
        let stroke = egui::Stroke::new(1.5, ui.visuals().error_fg_color);
        ui.painter().rect_stroke(r.rect.expand(1.0), 2.0, stroke, egui::StrokeKind::Outside);
    }
    if r.has_focus() {
        ui.data_mut(|d| d.insert_temp(id, text));
        None
    } else {
        ui.data_mut(|d| d.remove_temp::<String>(id));
        (r.lost_focus() && text.trim() != shown).then_some(text)
    }
}

fn reset_button(ui: &mut egui::Ui, is_default: bool, key: &'static str, default: &str, out: &mut Vec<Command>) {
    if ui
        .add_enabled(!is_default, egui::Button::new("reset").small())
        .on_hover_text(format!("reset to {default}"))
        .clicked()
    {
        out.push(Command::ResetParam(key));
    }
}

/// Width kept for the "derived / error" column, points: wide enough for "expected > 0 and ≤ 5 s" so an
/// error appearing there does not move the fields (longer texts are cut, the whole message is on hover).
const DERIVED_COL_W: f32 = 100.0;

/// Width of the parameter names, points (longer names are cut; the whole name is on hover).
const LABEL_COL_W: f32 = 140.0;

/// A number field: typing is applied on Enter or when the field loses focus (a half-typed `0.` of `0.3`
/// is never applied), dragging and the arrow keys stay live. Its id is the parameter key, so it keeps
/// focus whatever else appears in the panel. `invalid` outlines it in the error colour.
pub fn number_field(
    ui: &mut egui::Ui,
    key: &str,
    v: &mut f64,
    speed: f64,
    integer: bool,
    invalid: bool,
) -> egui::Response {
    let resp = ui
        .push_id(key, |ui| {
            let w = egui::DragValue::new(v).speed(speed).update_while_editing(false);
            ui.add(if integer { w.fixed_decimals(0) } else { w.max_decimals(4) })
        })
        .inner;
    if invalid {
        let stroke = egui::Stroke::new(1.5, ui.visuals().error_fg_color);
        ui.painter().rect_stroke(resp.rect.expand(1.0), 2.0, stroke, egui::StrokeKind::Outside);
    }
    resp
}

/// The third column of a parameter row: the field's error (what is expected), else the value in samples.
fn derived_or_error_cell(ui: &mut egui::Ui, err: Option<&ParamError>, samples: Option<usize>) {
    let h = ui.spacing().interact_size.y;
    let size = egui::vec2(DERIVED_COL_W, h);
    match (err, samples) {
        (Some(e), _) => {
            let text =
                egui::RichText::new(e.expected.trim_start_matches("expected ")).color(ui.visuals().error_fg_color);
            ui.add_sized(size, egui::Label::new(text).truncate()).on_hover_text(e.to_string())
        }
        (None, Some(n)) => {
            let text = if n == 1 { "1 sample".to_string() } else { format!("{n} samples") };
            ui.add_sized(size, egui::Label::new(egui::RichText::new(text).weak()))
        }
        (None, None) => ui.allocate_exact_size(size, egui::Sense::hover()).1,
    };
}

/// Every invalid field (moved to the shared core: the terminal workbench marks them too).
pub use crate::workbench::param_edit::field_errors;
