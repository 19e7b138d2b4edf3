//! Reading and writing any parameter of [`crate::params::PARAMS`] by its dotted key, for front ends that
//! edit parameters as text (the terminal workbench). Numbers go through the table's accessors; flags,
//! choices and lists through the TOML form of [`Params`], so the serde names are the only spelling.

use crate::params::{Kind, ParamSpec, Params, PARAMS};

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
        let cal = crate::params::spec("calibration").unwrap();
        let q = cycled(&p, cal, 1).unwrap();
        assert_ne!(q.calibration, p.calibration);
        assert_eq!(cycled(&q, cal, -1).unwrap().calibration, p.calibration);
        let hr = crate::params::spec("heading_reset").unwrap();
        assert_eq!(cycled(&p, hr, 1).unwrap().heading_reset, !p.heading_reset);
        let r = crate::params::spec("validation.fpa_range_deg").unwrap();
        let q = with_value(&p, r, "-30, 45").unwrap();
        assert_eq!(q.validation.fpa_range_deg, Some([-30.0, 45.0]));
        assert_eq!(with_value(&q, r, "none").unwrap().validation.fpa_range_deg, None);
        assert!(with_value(&p, cal, "sideways").unwrap_err().contains("fixture | dynamic"));
        let n = crate::params::spec("stance.gyr_norm_max_dps").unwrap();
        assert!(with_value(&p, n, "abc").is_err());
        assert_eq!(with_value(&p, n, "42").unwrap().stance.gyr_norm_max_dps, 42.0);
    }
}
