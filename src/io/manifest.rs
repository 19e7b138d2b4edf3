//! The session manifest `session.toml` and cohorts (a folder whose sub-folders hold one `session.toml` each).
//!
//! ```toml
//! participant = "P01"
//! side = "right"                 # instrumented foot: left | right
//! [calibration]
//! static_imu = "static.csv"
//! static_mocap = "static.tsv"
//! dynamic_imu = "dynamic.csv"
//! fixture_yaw_offset_deg = 0.0
//! attachment_mocap = ["att1.tsv", "att2.tsv"]  # optional: a static trial after each fixture attachment
//! [markers]
//! heel = "HEE"
//! first_metatarsal = "FM1"
//! fifth_metatarsal = "FM5"
//! second_metatarsal = "FM2"
//! between_metatarsals = "FMM"
//! toe = "TOE"                     # optional
//! [markers.sensor_cluster]        # sensor frame S, mm
//! CL1 = [25.0, 18.0, 20.0]
//! [lab]                           # optional, see model::LabSettings; without it: walkway = "auto"
//! walkway_min_m = -0.6            # fixed limits on the walking axis, m …
//! walkway_max_m = 1.5
//! walkway_axis = 1                # … 0 = x, 1 = y (default)
//! # walkway = "auto"              # … or: limits where each trial's mocap heel path turns
//! [[trial]]
//! name = "NW"
//! condition = "natural"           # natural | toe-in | toe-out | mixed
//! imu = "nw.csv"
//! mocap = "nw.tsv"                # optional
//! sync_offset_s = 0.0             # optional: mocap time = IMU time + offset
//! ```
//!
//! Optional tables for raw IMU CSVs and generic marker CSVs (issue 7; see `docs/realdata.md`):
//!
//! ```toml
//! [imu]                           # every IMU file of the session is a raw CSV read with …
//! preset = "gaitmap-left"         # … a named layout (gaitmap-left | gaitmap-right | xio), or
//! # layout = { header_rows = 1, time = { column = { name = "t", unit = "ms" } }, acc = ["ax", "ay", "az"],
//! #            acc_unit = "g", gyr = ["gx", "gy", "gz"], gyr_unit = "dps" }   # (io::generic::ImuLayout)
//! # [imu]
//! # sensor = "D4:22:CD:00:05:E2"  # … or: every IMU file is a Movella DOT Server CSV; read this sensor of it
//! [mocap]                         # every mocap file is a marker CSV (two header rows: marker, axis)
//! format = "marker-csv"
//! rate_hz = 100.0
//! unit = "mm"                     # mm | cm | m
//! rename = { L_FCC = "HEE" }      # optional: file name → name used in [markers]
//! [calibration]
//! static_imu_window_s = [0.0, 0.8]  # optional: only this part of static_imu is the standing (s)
//! ```
//!
//! Paths are relative to the manifest's folder. Unknown keys are errors that name the key; a named file
//! that does not exist is an error naming the manifest, the line and the key.

use crate::error::{Error, Result};
use crate::io::text::{line_col, toml_text};
use crate::model::{CalibrationFiles, Cohort, Condition, LabSettings, MarkerNames, Session, Side, TrialSpec};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// The manifest's file name inside a session folder.
pub const MANIFEST_NAME: &str = "session.toml";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSession {
    participant: String,
    side: Spanned<String>,
    #[serde(default)]
    calibration: Option<RawCalibration>,
    #[serde(default)]
    markers: Option<RawMarkers>,
    #[serde(default)]
    lab: Option<Spanned<RawLab>>,
    #[serde(default, rename = "trial")]
    trials: Vec<RawTrial>,
    #[serde(default)]
    imu: Option<Spanned<RawImuFormat>>,
    #[serde(default)]
    mocap: Option<Spanned<RawMocapFormat>>,
}

/// `[lab]`: fixed walkway limits, or `walkway = "auto"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLab {
    walkway: Option<Spanned<String>>,
    walkway_min_m: Option<f64>,
    walkway_max_m: Option<f64>,
    walkway_axis: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawImuFormat {
    preset: Option<Spanned<String>>,
    layout: Option<crate::io::generic::ImuLayout>,
    /// The sensor (Bluetooth address) to read from files holding several (Movella DOT Server CSV).
    sensor: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMocapFormat {
    format: Spanned<String>,
    rate_hz: Spanned<f64>,
    unit: Spanned<String>,
    #[serde(default)]
    header_rows: Option<Spanned<usize>>,
    #[serde(default)]
    delimiter: Option<char>,
    #[serde(default)]
    rename: BTreeMap<String, String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCalibration {
    static_imu: Option<Spanned<String>>,
    static_mocap: Option<Spanned<String>>,
    dynamic_imu: Option<Spanned<String>>,
    #[serde(default)]
    fixture_yaw_offset_deg: Option<Spanned<f64>>,
    #[serde(default)]
    static_imu_window_s: Option<Spanned<[f64; 2]>>,
    sensor_position_in_foot_m: Option<Spanned<[f64; 3]>>,
    #[serde(default)]
    attachment_mocap: Vec<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMarkers {
    #[serde(default)]
    heel: Option<String>,
    first_metatarsal: Option<String>,
    fifth_metatarsal: Option<String>,
    second_metatarsal: Option<String>,
    between_metatarsals: Option<String>,
    toe: Option<String>,
    #[serde(default)]
    sensor_cluster: BTreeMap<String, Spanned<[f64; 3]>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrial {
    name: Spanned<String>,
    #[serde(default)]
    condition: Option<Spanned<String>>,
    imu: Spanned<String>,
    mocap: Option<Spanned<String>>,
    sync_offset_s: Option<Spanned<f64>>,
}

/// Read and check a `session.toml`; paths become absolute (joined to the manifest's folder) and must exist.
pub fn load_session(path: &Path) -> Result<Session> {
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read the manifest: {e}")))?;
    parse_session(path, &bytes, true)
}

/// Parse manifest bytes; `path` names the manifest in messages and its folder resolves relative paths.
/// With `check_files`, every named file must exist.
pub fn parse_session(path: &Path, bytes: &[u8], check_files: bool) -> Result<Session> {
    let text = toml_text(path, bytes, "the manifest")?;
    let raw: RawSession = toml::from_str(text).map_err(|e| {
        let (l, c) = e.span().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
        Error::parse(path, l, c, e.message().trim().to_string())
    })?;
    let at = |span: std::ops::Range<usize>, msg: String| {
        let (l, c) = line_col(text, span.start);
        Error::parse(path, l, c, msg)
    };
    let root = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let resolve = |key: &str, v: &Spanned<String>| -> Result<PathBuf> {
        let s = v.get_ref();
        if s.trim().is_empty() {
            return Err(at(v.span(), format!("{key}: expected a file path, found an empty string")));
        }
        let p = Path::new(s);
        let full = if p.is_absolute() { p.to_path_buf() } else { root.join(p) };
        if check_files && !full.is_file() {
            return Err(at(
                v.span(),
                format!(
                    "{key} = \"{s}\": the file does not exist (looked for {}; paths are relative to the manifest)",
                    full.display()
                ),
            ));
        }
        Ok(full)
    };

    let side: Side = raw.side.get_ref().parse().map_err(|m: String| at(raw.side.span(), format!("side: {m}")))?;
    if raw.participant.trim().is_empty() {
        return Err(Error::parse(path, 1, 1, "participant: expected a non-empty participant id"));
    }

    let mut calibration = CalibrationFiles::default();
    if let Some(c) = &raw.calibration {
        calibration.static_imu = c.static_imu.as_ref().map(|v| resolve("calibration.static_imu", v)).transpose()?;
        calibration.static_mocap =
            c.static_mocap.as_ref().map(|v| resolve("calibration.static_mocap", v)).transpose()?;
        calibration.dynamic_imu = c.dynamic_imu.as_ref().map(|v| resolve("calibration.dynamic_imu", v)).transpose()?;
        calibration.attachment_mocap =
            c.attachment_mocap.iter().map(|v| resolve("calibration.attachment_mocap", v)).collect::<Result<_>>()?;
        if let Some(y) = &c.fixture_yaw_offset_deg {
            if !y.get_ref().is_finite() || y.get_ref().abs() > 180.0 {
                return Err(at(
                    y.span(),
                    format!(
                        "calibration.fixture_yaw_offset_deg: expected degrees in [-180, 180], found {}",
                        y.get_ref()
                    ),
                ));
            }
            calibration.fixture_yaw_offset_deg = *y.get_ref();
        }
        if let Some(w) = &c.static_imu_window_s {
            let [a, b] = *w.get_ref();
            if !(a.is_finite() && b.is_finite() && a >= 0.0 && b > a) {
                return Err(at(
                    w.span(),
                    format!("calibration.static_imu_window_s: expected [start, end] in s with 0 ≤ start < end, found [{a}, {b}]"),
                ));
            }
            if c.static_imu.is_none() {
                return Err(at(w.span(), "calibration.static_imu_window_s needs calibration.static_imu".into()));
            }
            calibration.static_imu_window_s = Some([a, b]);
        }
        if let Some(r) = &c.sensor_position_in_foot_m {
            if r.get_ref().iter().any(|v| !v.is_finite() || v.abs() > 1.0) {
                return Err(at(
                    r.span(),
                    format!(
                        "calibration.sensor_position_in_foot_m: expected [x, y, z] in metres within ±1, found {:?}",
                        r.get_ref()
                    ),
                ));
            }
            calibration.sensor_position_in_foot_m = Some(*r.get_ref());
        }
    }

    let imu_sensor = match raw.imu.as_ref().and_then(|f| f.get_ref().sensor.as_ref()) {
        Some(v) if v.get_ref().trim().is_empty() => {
            return Err(at(v.span(), "imu.sensor: expected a sensor address such as \"D4:22:CD:00:05:E2\"".into()))
        }
        Some(v) => Some(v.get_ref().trim().to_string()),
        None => None,
    };
    let imu_format =
        match &raw.imu {
            None => None,
            Some(f) if imu_sensor.is_some() && f.get_ref().preset.is_none() && f.get_ref().layout.is_none() => None,
            Some(f) if imu_sensor.is_some() => return Err(at(
                f.span(),
                "[imu]: `sensor` picks one sensor of a Movella DOT Server CSV; it cannot go with `preset` or `layout` \
                 (raw CSV layouts hold one sensor per file)"
                    .into(),
            )),
            Some(f) => {
                use crate::io::generic::{ImuCsvFormat, Preset};
                match (&f.get_ref().preset, &f.get_ref().layout) {
                (Some(p), None) => {
                    let preset =
                        Preset::from_name(p.get_ref()).map_err(|e| at(p.span(), format!("imu.preset: {e}")))?;
                    Some(ImuCsvFormat { preset: Some(preset), layout: preset.layout() })
                }
                (None, Some(l)) => Some(ImuCsvFormat { preset: None, layout: l.clone() }),
                _ => return Err(at(
                    f.span(),
                    "[imu]: expected exactly one of `preset = \"NAME\"`, `layout = { … }` or `sensor = \"ADDRESS\"`"
                        .into(),
                )),
            }
            }
        };
    let mocap_format = match &raw.mocap {
        None => None,
        Some(f) => {
            let m = f.get_ref();
            if !m.format.get_ref().eq_ignore_ascii_case("marker-csv") {
                return Err(at(
                    m.format.span(),
                    format!("mocap.format: expected \"marker-csv\", found \"{}\"", m.format.get_ref()),
                ));
            }
            let rate = *m.rate_hz.get_ref();
            if !(rate.is_finite() && rate > 0.0) {
                return Err(at(m.rate_hz.span(), format!("mocap.rate_hz: expected a frame rate > 0 Hz, found {rate}")));
            }
            let unit_m = crate::io::generic::length_unit_m(m.unit.get_ref()).ok_or_else(|| {
                at(m.unit.span(), format!("mocap.unit: expected mm | cm | m, found \"{}\"", m.unit.get_ref()))
            })?;
            if let Some(h) = &m.header_rows {
                if *h.get_ref() != 2 {
                    return Err(at(
                        h.span(),
                        format!(
                            "mocap.header_rows: the marker CSV reader needs 2 (marker, axis), found {}",
                            h.get_ref()
                        ),
                    ));
                }
            }
            Some(crate::io::generic::MarkerCsvFormat {
                layout: crate::io::generic::MarkerLayout {
                    header_rows: 2,
                    unit_m,
                    rate_hz: rate,
                    delimiter: m.delimiter.unwrap_or(','),
                },
                rename: m.rename.iter().map(|(a, b)| (a.clone(), b.clone())).collect(),
            })
        }
    };

    let mut markers = MarkerNames::default();
    if let Some(m) = raw.markers {
        markers.heel = m.heel.unwrap_or_default();
        markers.first_metatarsal = m.first_metatarsal;
        markers.fifth_metatarsal = m.fifth_metatarsal;
        markers.second_metatarsal = m.second_metatarsal;
        markers.between_metatarsals = m.between_metatarsals;
        markers.toe = m.toe;
        for (name, xyz) in m.sensor_cluster {
            if xyz.get_ref().iter().any(|v| !v.is_finite()) {
                return Err(at(
                    xyz.span(),
                    format!("markers.sensor_cluster.{name}: expected three finite numbers (mm)"),
                ));
            }
            markers.sensor_cluster.insert(name, *xyz.get_ref());
        }
    }

    // No [lab]: the limits come from each trial's heel path (walkway = "auto"; docs/validation.md
    // says why this, not the thesis lab's floor plan, is the default).
    let lab = match raw.lab {
        None => LabSettings::auto(),
        Some(l) => {
            let span = l.span();
            let l = l.into_inner();
            let auto = match &l.walkway {
                None => false,
                Some(w) if w.get_ref() == "auto" => true,
                Some(w) if w.get_ref() == "fixed" => false,
                Some(w) => {
                    return Err(at(
                        w.span(),
                        format!("lab.walkway: expected \"auto\" or \"fixed\", found \"{}\"", w.get_ref()),
                    ))
                }
            };
            if auto {
                if l.walkway_min_m.is_some() || l.walkway_max_m.is_some() || l.walkway_axis.is_some() {
                    return Err(at(
                        span,
                        "lab: walkway = \"auto\" finds the limits and the axis from the heel path; remove walkway_min_m, walkway_max_m and walkway_axis (or set walkway = \"fixed\")".to_string(),
                    ));
                }
                LabSettings::auto()
            } else {
                let (Some(lo), Some(hi)) = (l.walkway_min_m, l.walkway_max_m) else {
                    return Err(at(
                        span,
                        "lab: expected walkway_min_m and walkway_max_m (m), or walkway = \"auto\"".to_string(),
                    ));
                };
                let axis = l.walkway_axis.unwrap_or(1);
                if !(lo.is_finite() && hi.is_finite() && lo < hi) || axis > 1 {
                    return Err(at(
                        span,
                        format!(
                            "lab: expected walkway_min_m < walkway_max_m (finite, m) and walkway_axis 0 (x) or 1 (y), found {lo} .. {hi}, axis {axis}"
                        ),
                    ));
                }
                LabSettings::fixed(lo, hi, axis)
            }
        }
    };

    let mut trials = Vec::with_capacity(raw.trials.len());
    for (i, t) in raw.trials.iter().enumerate() {
        let name = t.name.get_ref().clone();
        if name.trim().is_empty() {
            return Err(at(t.name.span(), format!("trial #{}: name must not be empty", i + 1)));
        }
        if trials.iter().any(|x: &TrialSpec| x.name == name) {
            return Err(at(t.name.span(), format!("trial name \"{name}\" appears twice; trial names must be unique")));
        }
        let condition = match &t.condition {
            Some(c) => c.get_ref().parse::<Condition>().map_err(|m| at(c.span(), format!("trial \"{name}\": {m}")))?,
            None => Condition::Natural,
        };
        let imu = resolve(&format!("trial \"{name}\" imu"), &t.imu)?;
        let mocap = t.mocap.as_ref().map(|v| resolve(&format!("trial \"{name}\" mocap"), v)).transpose()?;
        let sync_offset_s = match &t.sync_offset_s {
            Some(v) if !v.get_ref().is_finite() => {
                return Err(at(v.span(), format!("trial \"{name}\" sync_offset_s: expected a finite number of s")))
            }
            Some(v) => Some(*v.get_ref()),
            None => None,
        };
        trials.push(TrialSpec { name, condition, imu, mocap, sync_offset_s });
    }

    Ok(Session {
        manifest_path: path.to_path_buf(),
        participant: raw.participant,
        side,
        calibration,
        markers,
        lab,
        trials,
        imu_format,
        imu_sensor,
        mocap_format,
        strict: false,
    })
}

/// Load every `<dir>/<sub>/session.toml`, sub-folders in name order. Sub-folders without a manifest are
/// skipped; a folder with none is an error, and so are two sessions of the same participant.
pub fn load_cohort(dir: &Path) -> Result<Cohort> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| Error::file(dir, format!("cannot list the cohort folder: {e}")))?;
    let mut subs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir() && p.join(MANIFEST_NAME).is_file())
        .collect();
    subs.sort();
    if subs.is_empty() {
        return Err(Error::file(
            dir,
            format!("not a cohort: no sub-folder holds a {MANIFEST_NAME} (and the folder itself has none)"),
        ));
    }
    let mut sessions: Vec<Session> = Vec::with_capacity(subs.len());
    for s in subs {
        let session = load_session(&s.join(MANIFEST_NAME))?;
        if let Some(other) = sessions.iter().find(|o| o.participant == session.participant) {
            return Err(Error::file(
                &session.manifest_path,
                format!(
                    "participant \"{}\" also appears in {}; each session folder must hold a different participant",
                    session.participant,
                    other.manifest_path.display()
                ),
            ));
        }
        sessions.push(session);
    }
    Ok(Cohort { root: dir.to_path_buf(), sessions })
}
