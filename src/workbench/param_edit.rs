//! Reading and writing any parameter of [`crate::params::PARAMS`] by its dotted key, for front ends that
//! edit parameters as text (the terminal workbench). Numbers go through the table's accessors; flags,
//! choices and lists through the TOML form of [`Params`], so the serde names are the only spelling.

use crate::params::{spec, Kind, ParamError, ParamSpec, Params, PARAMS};

fn lookup<'a>(v: &'a toml::Value, key: &str) -> Option<&'a toml::Value> {
    key.split('.').try_fold(v, |v, k| v.get(k))
}

/// The value of `key` in `p` as text (`2.5`, `dynamic`, `true`, `[-30, 45]`, `none`).
pub fn value_text(p: &Params, spec: &ParamSpec) -> String {
    if let Kind::Number(n) = &spec.kind {
        let v = (n.get)(p);
        return if n.integer { format!("{v:.0}") } else { format!("{v}") };
    }
    let v: toml::Value = match toml::from_str(&p.to_toml()) {
        Ok(v) => v,
        Err(_) => return "?".into(),
    };
    match lookup(&v, spec.key) {
        None => "none".into(),
        Some(toml::Value::String(s)) => s.clone(),
        Some(toml::Value::Array(a)) => {
            let items: Vec<String> = a.iter().map(|x| x.to_string()).collect();
            items.join(", ")
        }
        Some(x) => x.to_string(),
    }
}

/// The default value of `key` as text.
pub fn default_text(spec: &ParamSpec) -> String {
    value_text(&Params::default(), spec)
}

/// `p` with `key` set from `text`; an error in words when the text is not a value of that parameter
/// (the range check itself is `Params::validate`'s, after the change).
pub fn with_value(p: &Params, spec: &ParamSpec, text: &str) -> Result<Params, String> {
    let text = text.trim();
    let mut out = p.clone();
    match &spec.kind {
        Kind::Number(n) => {
            let v: f64 = text.parse().map_err(|_| format!("{}: `{text}` is not a number", spec.key))?;
            if !v.is_finite() {
                return Err(format!("{}: `{text}` is not a finite number", spec.key));
            }
            (n.set)(&mut out, v);
            return Ok(out);
        }
        Kind::Flag => {
            let b = match text {
                "true" | "on" | "yes" | "1" => true,
                "false" | "off" | "no" | "0" => false,
                _ => return Err(format!("{}: expected true or false, got `{text}`", spec.key)),
            };
            return set_toml(p, spec.key, Some(toml::Value::Boolean(b)));
        }
        Kind::Choice(options) => {
            if !options.contains(&text) {
                return Err(format!("{}: expected one of {}, got `{text}`", spec.key, options.join(" | ")));
            }
            return set_toml(p, spec.key, Some(toml::Value::String(text.to_string())));
        }
        Kind::List { .. } => {
            if text.is_empty() || text == "none" {
                return set_toml(p, spec.key, None);
            }
            let items: Result<Vec<f64>, _> =
                text.trim_matches(['[', ']']).split(',').map(|x| x.trim().parse()).collect();
            let items =
                items.map_err(|_| format!("{}: expected numbers separated by commas, got `{text}`", spec.key))?;
            let arr = toml::Value::Array(items.into_iter().map(toml::Value::Float).collect());
            out = set_toml(p, spec.key, Some(arr))?;
        }
    }
    Ok(out)
}

/// The next (`step` = 1) or previous (−1) value of a flag or choice; `None` for numbers and lists.
pub fn cycled(p: &Params, spec: &ParamSpec, step: i32) -> Option<Params> {
    let now = value_text(p, spec);
    let next = match &spec.kind {
        Kind::Flag => if now == "true" { "false" } else { "true" }.to_string(),
        Kind::Choice(options) => {
            let k = options.iter().position(|o| *o == now).unwrap_or(0) as i32;
            let n = options.len() as i32;
            options[((k + step).rem_euclid(n)) as usize].to_string()
        }
        _ => return None,
    };
    with_value(p, spec, &next).ok()
}

fn set_toml(p: &Params, key: &str, value: Option<toml::Value>) -> Result<Params, String> {
    let mut v: toml::Value = toml::from_str(&p.to_toml()).map_err(|e| e.to_string())?;
    let (path, field) = key.rsplit_once('.').map_or((None, key), |(a, b)| (Some(a), b));
    let mut table = v.as_table_mut().ok_or("parameters are not a table")?;
    if let Some(path) = path {
        for k in path.split('.') {
            table = table
                .entry(k.to_string())
                .or_insert_with(|| toml::Value::Table(Default::default()))
                .as_table_mut()
                .ok_or_else(|| format!("{k} is not a section"))?;
        }
    }
    match value {
        Some(x) => {
            table.insert(field.to_string(), x);
        }
        None => {
            table.remove(field);
        }
    }
    let text = toml::to_string(&v).map_err(|e| e.to_string())?;
    Params::from_toml_str(&text).map_err(|e| format!("{key}: {e}"))
}

/// Every invalid field of `p`, the first problem of each: [`Params::validate`] names the first bad field;
/// that field is set back to its default and the set checked again, until it passes. Both workbenches
/// mark these fields (the egui panel beside the field, the terminal list with `!`).
pub fn field_errors(p: &Params) -> Vec<ParamError> {
    let mut p = p.clone();
    let d = Params::default();
    let mut out: Vec<ParamError> = Vec::new();
    while let Err(e) = p.validate() {
        if out.iter().any(|x| x.field == e.field) {
            break; // resetting did not help (a bound that depends on another field): stop here
        }
        match spec(e.field) {
            // Any kind of parameter goes back to its default through its TOML form.
            Some(s) => match with_value(&p, s, &value_text(&d, s)) {
                Ok(q) => p = q,
                Err(_) => {
                    out.push(e);
                    break;
                }
            },
            None => {
                out.push(e);
                break;
            }
        }
        out.push(e);
    }
    out
}

/// What each named parameter set of [`crate::params::PRESETS`] is, in one line (the preset menus).
pub fn preset_about(name: &str) -> &'static str {
    match name {
        "heijs2023" => "the thesis exactly (chapter 6, §8.1): the defaults",
        "tan2021" => "SageMotion (Tan et al. 2021): Hanning 0.29 s, peak search from 56 %, smoothing α 0.8",
        "fpalab" => "most accurate here (docs/accuracy.md): lever-arm corrected trajectory and PDP",
        _ => "",
    }
}

/// `p` turned into the named parameter set `name` ([`crate::params::preset`]), keeping what is chosen per
/// run and not part of a preset (calibration, method, orientation source, validation settings and the
/// sensor position a session supplies — what [`Params::preset_name`] ignores); `None` for an unknown name.
/// The preset menus of both workbenches apply it with `Command::SetParams`.
pub fn with_preset(p: &Params, name: &str) -> Option<Params> {
    let mut q = crate::params::preset(name)?;
    q.calibration = p.calibration;
    q.method = p.method;
    q.orientation = p.orientation.clone();
    q.validation = p.validation.clone();
    q.trajectory.sensor_position_in_foot_m = p.trajectory.sensor_position_in_foot_m;
    Some(q)
}

/// The parameters in which `a` and `b` differ, every row of [`PARAMS`] (numbers, flags, choices, lists),
/// as `key a -> b` in the table's order (the A/B compare of both workbenches).
pub fn differences(a: &Params, b: &Params) -> Vec<String> {
    if a == b {
        return Vec::new();
    }
    let (Ok(ta), Ok(tb)) = (toml::from_str::<toml::Value>(&a.to_toml()), toml::from_str::<toml::Value>(&b.to_toml()))
    else {
        return vec!["parameters differ".into()];
    };
    let text = |p: &Params, t: &toml::Value, s: &ParamSpec| -> String {
        if let Kind::Number(_) = s.kind {
            return value_text(p, s);
        }
        match lookup(t, s.key) {
            None => "none".into(),
            Some(toml::Value::String(x)) => x.clone(),
            Some(x) => x.to_string(),
        }
    };
    PARAMS
        .iter()
        .filter_map(|s| {
            let (x, y) = (text(a, &ta, s), text(b, &tb, s));
            (x != y).then(|| format!("{} {x} -> {y}", s.key))
        })
        .collect()
}

/// Every parameter row, in the table's order.
pub fn all() -> &'static [ParamSpec] {
    PARAMS
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_round_trips_through_its_text() {
        let p = Params::default();
        for s in PARAMS {
            let t = value_text(&p, s);
            let q = with_value(&p, s, &t).unwrap_or_else(|e| panic!("{}: {e}", s.key));
            assert_eq!(q, p, "{} = {t}", s.key);
        }
    }

    #[test]
    fn choices_flags_and_lists_change_the_params() {
        let p = Params::default();
        let cal = spec("calibration").unwrap();
        let q = cycled(&p, cal, 1).unwrap();
        assert_ne!(q.calibration, p.calibration);
        assert_eq!(cycled(&q, cal, -1).unwrap().calibration, p.calibration);
        let hr = spec("heading_reset").unwrap();
        assert_eq!(cycled(&p, hr, 1).unwrap().heading_reset, !p.heading_reset);
        let r = spec("validation.fpa_range_deg").unwrap();
        let q = with_value(&p, r, "-30, 45").unwrap();
        assert_eq!(q.validation.fpa_range_deg, Some([-30.0, 45.0]));
        assert_eq!(with_value(&q, r, "none").unwrap().validation.fpa_range_deg, None);
        assert!(with_value(&p, cal, "sideways").unwrap_err().contains("fixture | dynamic"));
        let n = spec("stance.gyr_norm_max_dps").unwrap();
        assert!(with_value(&p, n, "abc").is_err());
        assert_eq!(with_value(&p, n, "42").unwrap().stance.gyr_norm_max_dps, 42.0);
    }

    #[test]
    fn field_errors_name_every_bad_field_once() {
        let mut p = Params::default();
        assert!(field_errors(&p).is_empty());
        p.pdp.hanning_span_s = 0.0;
        p.stance.gyr_norm_max_dps = -1.0;
        p.validation.fpa_range_deg = Some([10.0, -10.0]);
        let keys: Vec<&str> = field_errors(&p).iter().map(|e| e.field).collect();
        assert_eq!(keys, ["stance.gyr_norm_max_dps", "pdp.hanning_span_s", "validation.fpa_range_deg"]);
        // A bound that depends on another field: |a| max below the default |a| min.
        let mut p = Params::default();
        p.stance.acc_norm_max_mps2 = 1.0;
        let e = field_errors(&p);
        assert_eq!(e.len(), 1);
        assert_eq!(e[0].field, "stance.acc_norm_max_mps2");
        // A list parameter out of its range is named too (and then reset through its text).
        let mut p = Params::default();
        p.pdp.foot_point_m = Some([5.0, 0.0, 0.0]);
        p.stance.gyr_norm_max_dps = -1.0;
        let keys: Vec<&str> = field_errors(&p).iter().map(|e| e.field).collect();
        assert!(keys.contains(&"pdp.foot_point_m") && keys.contains(&"stance.gyr_norm_max_dps"), "{keys:?}");
    }

    #[test]
    fn a_preset_keeps_the_choices_made_per_run_and_is_named() {
        let mut p = Params {
            calibration: crate::params::CalibrationMode::Fixture,
            method: crate::params::Method::Trajectory,
            ..Default::default()
        };
        p.stance.gyr_norm_max_dps = 42.0;
        for name in crate::params::PRESETS {
            let q = with_preset(&p, name).unwrap();
            assert_eq!(q.preset_name(), Some(name));
            assert_eq!((q.calibration, q.method), (p.calibration, p.method));
            assert_eq!(q.stance.gyr_norm_max_dps, Params::default().stance.gyr_norm_max_dps, "{name}");
            assert!(!preset_about(name).is_empty());
        }
        assert!(with_preset(&p, "nope").is_none());
        let t = with_preset(&p, "tan2021").unwrap();
        let d = differences(&p, &t);
        assert!(d.iter().any(|x| x.starts_with("pdp.hanning_span_s 0.5 -> 0.29")), "{d:?}");
        assert!(d.iter().any(|x| x.starts_with("stance.gyr_norm_max_dps 42 -> ")), "{d:?}");
        assert!(!d.iter().any(|x| x.starts_with("calibration")), "{d:?}");
        let f = with_preset(&p, "fpalab").unwrap();
        assert!(differences(&t, &f).contains(&"pdp.lever_arm_correction false -> true".to_string()));
        assert!(differences(&p, &p).is_empty());
    }
}
