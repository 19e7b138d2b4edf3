//! Every tunable number of the pipeline, in one serde struct with the thesis defaults.
//!
//! Values that depend on the sample rate are given in **seconds** and converted to samples once,
//! by [`Params::samples`]. `fpalab params` prints the defaults as commented TOML; `--params FILE` loads
//! them; every export echoes the parameter set (and its [`Params::hash_hex`]) so a result can be re-made.
//!
//! # One declaration per parameter
//!
//! [`Params`] and its sections are plain serde structs. Everything else about a parameter is written
//! once, in one row of [`PARAMS`]: its dotted key, label, unit, valid range, documentation and thesis
//! section. From that table come the commented TOML of `fpalab params`
//! ([`Params::defaults_commented_toml`]), the range checks of [`Params::validate`] and the parameter
//! panels of the workbenches. The default is written only in the section's `Default` impl (the TOML
//! prints what serde serialises).
//!
//! ## How to add a parameter
//!
//! 1. Add the field to its section struct (e.g. [`StanceParams`]) with a one-line doc comment that names
//!    the unit (and put the unit in the name: `_s`, `_hz`, `_deg`, `_mps2`, …).
//! 2. Write its default in that struct's `Default` impl — the only place a default is written.
//! 3. Add one row to [`PARAMS`], next to its section's other rows:
//!    - a number (`f64`, `usize`): `num!(section.field, "unit", Range::gt(0.0).le(5.0), SPEED, "label", "§thesis", "doc")`
//!      (`SPEED` is the workbench's drag step per pixel; append `samples = FIELD` when [`SampleCounts`]
//!      has the value in samples);
//!    - a `bool`: `flag!(section.field, "label", "§thesis", "doc")`;
//!    - an enum: `choice!(section.field, ["a", "b"], "label", "§thesis", "doc")` with its serde names;
//!    - an `Option<[f64; N]>`: `list!(section.field, "unit", Range::ANY, "[1.0, 2.0]", "label", "§thesis", "doc")`
//!      with an example value that `fpalab params` prints commented out.
//!
//!    Use `""` for the thesis section when the parameter is fpalab's own. A rule that relates two
//!    parameters (max > min) goes in [`Params::validate`] after the table's checks.
//!
//! The test `printed_toml_holds_exactly_the_serialised_keys` fails when a field has no row (or a row no
//! field), so a parameter cannot be left out of `fpalab params` or the workbench.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// Sensor-to-foot calibration mode (thesis §5.1.4, §2.1.1, §8.3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CalibrationMode {
    /// Tilt from the static trial, yaw = the fixture offset.
    Fixture,
    /// Tilt from the static trial, medio-lateral axis from the PCA of the gyroscope during flexions.
    #[default]
    Dynamic,
    /// Sensor-in-foot rotation measured by mocap in the static trial.
    Optical,
    /// The sensor frame is the foot frame.
    None,
    /// From the walking trial itself (no calibration trials): tilt from a still period (the static trial
    /// when the session has one), the medio-lateral axis from the PCA of the gyroscope over the walking
    /// strides, the forward sign from the stride displacement. The fallback when the chosen calibration's
    /// trials are missing. Its yaw is confounded with the FPA (docs/calibration.md).
    Walking,
}

impl CalibrationMode {
    pub const ALL: [CalibrationMode; 5] = [
        CalibrationMode::Fixture,
        CalibrationMode::Dynamic,
        CalibrationMode::Optical,
        CalibrationMode::None,
        CalibrationMode::Walking,
    ];
    pub fn as_str(self) -> &'static str {
        match self {
            CalibrationMode::Fixture => "fixture",
            CalibrationMode::Dynamic => "dynamic",
            CalibrationMode::Optical => "optical",
            CalibrationMode::None => "none",
            CalibrationMode::Walking => "walking",
        }
    }
}

impl std::str::FromStr for CalibrationMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "fixture" => Ok(Self::Fixture),
            "dynamic" => Ok(Self::Dynamic),
            "optical" => Ok(Self::Optical),
            "none" => Ok(Self::None),
            "walking" => Ok(Self::Walking),
            o => Err(format!("calibration must be fixture | dynamic | optical | walking | none, got `{o}`")),
        }
    }
}

/// FPA method (thesis §6.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Peak deceleration point (§6.3.2).
    Pdp,
    /// Drift-corrected trajectory end point (§6.3.1).
    Trajectory,
    #[default]
    Both,
}

impl Method {
    pub fn pdp(self) -> bool {
        matches!(self, Method::Pdp | Method::Both)
    }
    pub fn trajectory(self) -> bool {
        matches!(self, Method::Trajectory | Method::Both)
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Pdp => "pdp",
            Method::Trajectory => "trajectory",
            Method::Both => "both",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "pdp" => Ok(Self::Pdp),
            "trajectory" | "traj" => Ok(Self::Trajectory),
            "both" => Ok(Self::Both),
            o => Err(format!("method must be pdp | trajectory | both, got `{o}`")),
        }
    }
}

/// Orientation source when estimating (issue 7): the vendor's quaternion or one fpalab computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum OrientationSource {
    /// Use the file's orientation if it has one, else the strapdown integration.
    #[default]
    Auto,
    /// The file's quaternion (DOT `Quat_*`).
    Vendor,
    /// Magnetometer-free strapdown integration of the gyroscope from each mid-stance, tilt reset from gravity.
    Strapdown,
    /// The VQF orientation filter (Laidig & Seel 2023), 6D.
    Vqf,
}

/// Where the gyroscope bias removed before fpalab's own orientation comes from (issue 17).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GyroBias {
    /// The whole recording's: the mean over every rest VQF's rest detection finds, else over the longest
    /// still period (needs the whole file).
    #[default]
    WholeFile,
    /// Causal ([`crate::orientation::bias::CausalGyroBias`]): at each sample the estimate from the samples
    /// up to it (the rests seen so far); none before the first rest. What a live stream can do.
    Causal,
}

/// Mid-stance (zero-velocity) detection, thesis §6.1 (Wouda et al. 2021). Units and ranges: [`PARAMS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StanceParams {
    /// Lower bound of ‖a‖, m/s².
    pub acc_norm_min_mps2: f64,
    /// Upper bound of ‖a‖, m/s².
    pub acc_norm_max_mps2: f64,
    /// Upper bound of the local variance of ‖a‖, (m/s²)².
    pub acc_var_max: f64,
    /// Half-width of the local-variance window, s.
    pub acc_var_half_window_s: f64,
    /// The detector's ‖a‖ and ‖ω‖ are those of the mean specific force and angular rate over the last this
    /// long, s (the DOT's 60 Hz sample interval, over which its `dv` and `dq` are integrals: 1 sample at
    /// 60 Hz, 20 at 1200 Hz).
    pub signal_mean_s: f64,
    /// Upper bound of ‖ω‖, deg/s.
    pub gyr_norm_max_dps: f64,
    /// Minimum mid-stance duration, s.
    pub min_duration_s: f64,
    /// Stances closer than this gap are flagged as one stance split in two, s.
    pub merge_gap_s: f64,
    /// Stride-duration outlier factor against the neighbours' median (dimensionless, > 1).
    pub stride_duration_ratio: f64,
    /// Longest stride lead into a stance, s (0 = off: strides run midpoint to midpoint).
    pub max_stance_lead_s: f64,
    /// Search too-long strides for a missed mid-stance with relaxed thresholds ([`crate::stance::recover_missed`]).
    pub recover_missed: bool,
    /// Relaxation factor of that search (dimensionless, > 1).
    pub recovery_relax: f64,
}

impl Default for StanceParams {
    fn default() -> Self {
        StanceParams {
            acc_norm_min_mps2: 9.0,
            acc_norm_max_mps2: 11.0,
            acc_var_max: 3.0,
            acc_var_half_window_s: 0.05,
            signal_mean_s: 0.0167,
            gyr_norm_max_dps: 50.0,
            min_duration_s: 0.167,
            merge_gap_s: 0.1,
            stride_duration_ratio: 1.5,
            max_stance_lead_s: 0.0,
            recover_missed: true,
            recovery_relax: 1.5,
        }
    }
}

/// Peak-deceleration-point method, thesis §6.3.2. Units and ranges: [`PARAMS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PdpParams {
    /// Span of the Hanning smoothing window, s.
    pub hanning_span_s: f64,
    /// Peak search start: 0 = the thesis (second half of the swing), else this fraction of the stride.
    pub search_start_fraction: f64,
    /// Corrected PDP: the specific force carried from the sensor to `foot_point_m` (docs/accuracy.md).
    pub lever_arm_correction: bool,
    /// The corrected PDP's foot point in the foot frame F, m; absent = [`DEFAULT_PDP_FOOT_POINT_M`].
    pub foot_point_m: Option<[f64; 3]>,
    /// Heading-change correction: the PDP's direction (that of the followed point's path) turned into the
    /// heel's walking direction with the foot's heading change between the two mid-stances
    /// (`estimate::pdp_corrected::HeadingChange`, docs/accuracy.md).
    pub heading_change_correction: bool,
    /// Drift correction: the trajectory's per-stride linear de-drift (the mean acceleration error that
    /// leaves a velocity at the next mid-stance) removed from the PDP's horizontal accelerations too
    /// (`estimate::pdp_corrected::PdpOptions::drift_correction`, docs/accuracy.md).
    pub drift_correction: bool,
}

impl Default for PdpParams {
    fn default() -> Self {
        PdpParams {
            hanning_span_s: 0.5,
            search_start_fraction: 0.0,
            lever_arm_correction: false,
            foot_point_m: None,
            heading_change_correction: false,
            drift_correction: false,
        }
    }
}

/// The sensor position in the foot frame F (heel origin, x forward, y left, z up), m, used by the
/// lever-arm corrections when neither the parameters, the manifest nor a static mocap trial give one:
/// a DOT on the instep of an adult shoe (42 % of a 0.265 m foot ahead of the heel, 7 cm up).
pub const DEFAULT_SENSOR_POSITION_IN_FOOT_M: [f64; 3] = [0.11, 0.0, 0.07];

/// The corrected PDP's foot point when `pdp.foot_point_m` is absent, foot frame F, m: the metatarsal
/// heads of a 0.265 m foot (72 % of its length), the pivot of push-off (docs/accuracy.md).
pub const DEFAULT_PDP_FOOT_POINT_M: [f64; 3] = [0.19, 0.0, 0.0];

/// Which foot heading a stride's foot-flat frame F takes (the heading reset, §6.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum HeadingReference {
    /// The foot's heading at the stride's first sample, the mid-stance midpoint (the thesis).
    #[default]
    Midpoint,
    /// The mean foot heading over the whole mid-stance the stride starts in (stance-averaged FPA,
    /// Huang et al. 2016; thesis §11.2.2, §12).
    StanceMean,
}

/// IMU-only turn detection (thesis §11.2.2, §12; `estimate::turns`). Units and ranges: [`PARAMS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TurnParams {
    /// Flag turning strides (flags only; no FPA changes).
    pub detect: bool,
    /// Heading change between a stride's two mid-stances above which it is turning, degrees.
    pub stride_yaw_deg: f64,
    /// Heading change over three strides (previous, this, next) above which the middle one is turning, degrees.
    pub window_yaw_deg: f64,
    /// A stride after one whose heading changed by more than this is turning, degrees.
    pub after_turn_yaw_deg: f64,
}

impl Default for TurnParams {
    fn default() -> Self {
        TurnParams { detect: true, stride_yaw_deg: 20.0, window_yaw_deg: 60.0, after_turn_yaw_deg: 45.0 }
    }
}

/// Trajectory method, thesis §6.3.1. Units and ranges: [`PARAMS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrajectoryParams {
    /// Gravity removed from the foot-flat-frame specific force, m/s².
    pub gravity_mps2: f64,
    /// Walking vector of the heel (`p_sensor − R_LF·r_F`) instead of the sensor's displacement.
    pub lever_arm_correction: bool,
    /// Sensor origin in the foot frame F (heel origin, x forward, y left, z up), m.
    pub sensor_position_in_foot_m: Option<[f64; 3]>,
}

impl Default for TrajectoryParams {
    fn default() -> Self {
        TrajectoryParams { gravity_mps2: 9.81, lever_arm_correction: false, sensor_position_in_foot_m: None }
    }
}

/// Mocap processing and validation, thesis §8.1–8.3. Units and ranges: [`PARAMS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ValidationParams {
    /// Low-pass cut-off of the zero-phase Butterworth filter on marker trajectories, Hz.
    pub lowpass_cutoff_hz: f64,
    /// Butterworth order (applied forwards and backwards).
    pub butterworth_order: usize,
    /// Longest marker gap filled linearly before filtering, s.
    pub max_gap_fill_s: f64,
    /// Turn detection: yaw change within `turn_window_s` that marks turning frames, degrees.
    pub turn_yaw_change_deg: f64,
    /// Turn detection window, s.
    pub turn_window_s: f64,
    /// Exclusion before turning frames, s.
    pub turn_pre_exclude_s: f64,
    /// Optional range filter on the optical FPA, [min, max] degrees.
    pub fpa_range_deg: Option<[f64; 2]>,
    /// Bin width of the drift curve, s.
    pub drift_bin_s: f64,
    /// Mocap foot-flat: heel and FMV both slower than this, m/s.
    pub mocap_stance_speed_mps: f64,
    /// Mocap foot-flat phases shorter than this are ignored, s.
    pub mocap_stance_min_s: f64,
    /// Synchronisation: foot-lift peak threshold on the acceleration norm, m/s².
    pub sync_threshold_mps2: f64,
    /// Synchronisation: search window from the start of each file, s.
    pub sync_search_s: f64,
    /// Synchronisation: cross-correlation window around the peak, s (0 = peaks only).
    pub sync_xcorr_window_s: f64,
    /// Synchronisation check: exclude a trial whose stance agreement stays below this, 0–1.
    pub sync_min_agreement: f64,
    /// Synchronisation check: search offsets within this of the first-peak offset, s (0 = check only).
    pub sync_check_window_s: f64,
    /// Warn when the walkway limits exclude more than this share of otherwise straight strides, 0–1.
    pub walkway_warn_fraction: f64,
    /// Look for a treadmill belt in every walking trial's mocap (`mocap::treadmill_belt_velocity_mps`).
    pub treadmill_detection: bool,
    /// A foot on the ground moving at least this fast (horizontal, lab frame) is on a treadmill belt, m/s.
    pub treadmill_min_belt_speed_mps: f64,
}

impl Default for ValidationParams {
    fn default() -> Self {
        ValidationParams {
            lowpass_cutoff_hz: 7.0,
            butterworth_order: 4,
            max_gap_fill_s: 0.0,
            turn_yaw_change_deg: 45.0,
            turn_window_s: 1.5,
            turn_pre_exclude_s: 1.0,
            fpa_range_deg: None,
            drift_bin_s: 10.0,
            mocap_stance_speed_mps: 0.2,
            mocap_stance_min_s: 0.1,
            sync_threshold_mps2: 2.0,
            sync_search_s: 20.0,
            sync_xcorr_window_s: 3.0,
            sync_min_agreement: 0.8,
            sync_check_window_s: 20.0,
            walkway_warn_fraction: 0.5,
            treadmill_detection: true,
            treadmill_min_belt_speed_mps: 0.25,
        }
    }
}

/// Lost samples (Bluetooth packets, USB drop-outs) judged by their effect on a stride: one rule for
/// `analyze`, `validate` and the workbench ([`crate::estimate::gap_matters`]). Units and ranges: [`PARAMS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GapParams {
    /// Longest time lost to gaps within a stride while the foot moved before it is flagged, s.
    pub max_lost_s: f64,
}

impl Default for GapParams {
    fn default() -> Self {
        GapParams { max_lost_s: 0.04 }
    }
}

/// Plausibility checks on a trial's result (issue 11, [`crate::estimate::plausibility`]). Units and
/// ranges: [`PARAMS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlausibilityParams {
    /// Per stride: PDP vs trajectory FPA difference that flags `pdp-traj-disagree`, degrees.
    pub max_pdp_traj_diff_deg: f64,
    /// Share of disagreeing strides above which the trial is warned about (0–1).
    pub max_disagree_share: f64,
    /// Median |FPA| above which the trial is warned about, degrees.
    pub max_median_abs_fpa_deg: f64,
    /// Share of strides moving backwards in F above which the trial is warned about (0–1).
    pub max_backward_share: f64,
    /// `fixture`/`none`: walking direction (or the sensor's +x elevation) limit against the sensor's +x, degrees.
    pub max_forward_axis_deg: f64,
    /// Strides with a walking vector the checks need, count.
    pub min_strides: usize,
    /// Share of `recovered` strides above which the stance thresholds are warned about (0–1).
    pub max_recovered_share: f64,
    /// Share of the strides that are not turns carrying a flag, above which the trial is warned about (0–1).
    pub max_flagged_share: f64,
}

impl Default for PlausibilityParams {
    fn default() -> Self {
        PlausibilityParams {
            max_pdp_traj_diff_deg: 20.0,
            max_disagree_share: 0.25,
            max_median_abs_fpa_deg: 45.0,
            max_backward_share: 0.25,
            max_forward_axis_deg: 45.0,
            min_strides: 3,
            max_recovered_share: 0.5,
            max_flagged_share: 0.5,
        }
    }
}

/// Orientation estimation when a file has no (trusted) orientation, issue 7. Units and ranges: [`PARAMS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrientationParams {
    /// Where the orientation comes from.
    pub source: OrientationSource,
    /// Resample irregular raw recordings to this rate, Hz (0 = keep the native rate).
    pub resample_hz: f64,
    /// VQF accelerometer time constant τ_acc, s.
    pub vqf_tau_acc_s: f64,
    /// Where the gyroscope bias comes from (the whole recording, or causal).
    pub gyro_bias: GyroBias,
}

impl Default for OrientationParams {
    fn default() -> Self {
        OrientationParams {
            source: OrientationSource::Auto,
            resample_hz: 0.0,
            vqf_tau_acc_s: 3.0,
            gyro_bias: GyroBias::WholeFile,
        }
    }
}

/// The whole parameter set. Every field is described, with unit and range, in [`PARAMS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// Sensor-to-foot calibration mode.
    pub calibration: CalibrationMode,
    /// FPA method(s) to run.
    pub method: Method,
    /// Rotate L about z at every stride start into the foot-flat frame F (§6.2).
    pub heading_reset: bool,
    /// Foot heading of the foot-flat frame: mid-stance midpoint (thesis) or stance mean (Huang 2016).
    pub heading_reference: HeadingReference,
    /// Step-to-step smoothing weight of the current stride (1 = off).
    pub step_smoothing_alpha: f64,
    pub stance: StanceParams,
    pub pdp: PdpParams,
    pub trajectory: TrajectoryParams,
    pub turns: TurnParams,
    pub orientation: OrientationParams,
    pub gaps: GapParams,
    pub plausibility: PlausibilityParams,
    pub validation: ValidationParams,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            calibration: CalibrationMode::Dynamic,
            method: Method::Both,
            heading_reset: true,
            heading_reference: HeadingReference::Midpoint,
            step_smoothing_alpha: 1.0,
            stance: StanceParams::default(),
            pdp: PdpParams::default(),
            trajectory: TrajectoryParams::default(),
            turns: TurnParams::default(),
            orientation: OrientationParams::default(),
            gaps: GapParams::default(),
            plausibility: PlausibilityParams::default(),
            validation: ValidationParams::default(),
        }
    }
}

/// Valid values of a numeric parameter: an optional lower and an optional upper bound (finite values only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower bound and whether it is included.
    pub min: Option<(f64, bool)>,
    /// Upper bound and whether it is included.
    pub max: Option<(f64, bool)>,
}

impl Range {
    /// Any finite value.
    pub const ANY: Range = Range { min: None, max: None };
    /// `> x`.
    pub const fn gt(x: f64) -> Range {
        Range { min: Some((x, false)), max: None }
    }
    /// `≥ x`.
    pub const fn ge(x: f64) -> Range {
        Range { min: Some((x, true)), max: None }
    }
    /// This range and `< x`.
    pub const fn lt(self, x: f64) -> Range {
        Range { max: Some((x, false)), ..self }
    }
    /// This range and `≤ x`.
    pub const fn le(self, x: f64) -> Range {
        Range { max: Some((x, true)), ..self }
    }
    /// Whether `v` is finite and within the bounds.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && self.min.is_none_or(|(m, incl)| if incl { v >= m } else { v > m })
            && self.max.is_none_or(|(m, incl)| if incl { v <= m } else { v < m })
    }
    /// The bounds in words, with the unit: `> 0 and ≤ 5 s`; `any finite value` when unbounded.
    pub fn describe(&self, unit: &str) -> String {
        let mut parts = Vec::new();
        if let Some((m, incl)) = self.min {
            parts.push(format!("{} {m}", if incl { "≥" } else { ">" }));
        }
        if let Some((m, incl)) = self.max {
            parts.push(format!("{} {m}", if incl { "≤" } else { "<" }));
        }
        let mut s = if parts.is_empty() { "any finite value".to_string() } else { parts.join(" and ") };
        if !unit.is_empty() {
            s.push(' ');
            s.push_str(unit);
        }
        s
    }
}

/// A numeric parameter (`f64` or `usize`): how to read and write it as `f64`, its range, workbench step.
#[derive(Clone, Copy)]
pub struct Number {
    pub get: fn(&Params) -> f64,
    pub set: fn(&mut Params, f64),
    pub range: Range,
    /// Drag step of the workbench's value widget, units per pixel.
    pub speed: f64,
    /// The value in samples at the recording's rate, where the estimator works in samples.
    pub samples: Option<fn(&SampleCounts) -> usize>,
    /// An integer field (`usize`): shown without decimals.
    pub integer: bool,
}

/// What kind of value a parameter holds.
#[derive(Clone, Copy)]
pub enum Kind {
    Number(Number),
    /// `true | false`.
    Flag,
    /// One of these serde names.
    Choice(&'static [&'static str]),
    /// An optional list of numbers (`Option<[f64; N]>`), absent by default; `example` is printed commented out.
    List {
        get: fn(&Params) -> Option<Vec<f64>>,
        each: Range,
        example: &'static str,
    },
}

/// One parameter, declared once. See the module documentation for how to add one.
#[derive(Clone, Copy)]
pub struct ParamSpec {
    /// Dotted TOML key, e.g. `stance.acc_norm_min_mps2` (section, then field; root fields have no dot).
    pub key: &'static str,
    /// Short label for the workbench panels.
    pub label: &'static str,
    /// Unit (`""` for dimensionless, flags and choices).
    pub unit: &'static str,
    /// Thesis section the value comes from (`""` when the parameter is fpalab's own).
    pub thesis: &'static str,
    /// What the parameter does; the comment above it in `fpalab params` and the panel's hover text.
    pub doc: &'static str,
    pub kind: Kind,
}

impl ParamSpec {
    /// Section of the key (`stance` for `stance.acc_var_max`, `""` for a root key).
    pub fn section(&self) -> &'static str {
        section(self.key)
    }
    /// Field name within the section (`acc_var_max`).
    pub fn field(&self) -> &'static str {
        self.key.rsplit_once('.').map(|(_, f)| f).unwrap_or(self.key)
    }
    /// The numeric accessors, for numbers.
    pub fn number(&self) -> Option<&Number> {
        match &self.kind {
            Kind::Number(n) => Some(n),
            _ => None,
        }
    }
    /// Whether the parameter only affects validation against mocap (the `validation` section).
    pub fn validation_only(&self) -> bool {
        self.section() == "validation"
    }
    /// Type, range, unit and thesis section in one line (the second comment line in `fpalab params`).
    pub fn summary(&self) -> String {
        let mut s = match &self.kind {
            Kind::Number(n) => {
                format!("{}{}", if n.integer { "integer " } else { "" }, n.range.describe(self.unit))
            }
            Kind::Flag => "true | false".to_string(),
            Kind::Choice(options) => options.join(" | "),
            Kind::List { each, .. } if *each == Range::ANY => format!("optional list of numbers, {}", self.unit),
            Kind::List { each, .. } => format!("optional list, each {}", each.describe(self.unit)),
        };
        if !self.thesis.is_empty() {
            s.push_str("; thesis ");
            s.push_str(self.thesis);
        }
        s
    }
}

/// Section name of a dotted key (`stance` for `stance.acc_var_max`, `""` for a root key).
pub fn section(key: &str) -> &str {
    key.rsplit_once('.').map(|(a, _)| a).unwrap_or("")
}

/// The row of `key`, if it is a parameter.
pub fn spec(key: &str) -> Option<&'static ParamSpec> {
    PARAMS.iter().find(|s| s.key == key)
}

macro_rules! key {
    ($sec:ident . $f:ident) => {
        concat!(stringify!($sec), ".", stringify!($f))
    };
    ($f:ident) => {
        stringify!($f)
    };
}

macro_rules! samples {
    () => {
        None
    };
    ($s:ident) => {
        Some(|c: &SampleCounts| c.$s)
    };
}

/// A row for an `f64` field.
macro_rules! num {
    ($($path:ident).+, $unit:literal, $range:expr, $speed:expr, $label:literal, $thesis:literal, $doc:literal
     $(, samples = $s:ident)?) => {
        ParamSpec {
            key: key!($($path).+),
            label: $label,
            unit: $unit,
            thesis: $thesis,
            doc: $doc,
            kind: Kind::Number(Number {
                get: |p: &Params| p.$($path).+,
                set: |p: &mut Params, v: f64| p.$($path).+ = v,
                range: $range,
                speed: $speed,
                samples: samples!($($s)?),
                integer: false,
            }),
        }
    };
}

/// A row for a `usize` field (set from the workbench rounded, clamped at 0).
macro_rules! int {
    ($($path:ident).+, $unit:literal, $range:expr, $speed:expr, $label:literal, $thesis:literal, $doc:literal) => {
        ParamSpec {
            key: key!($($path).+),
            label: $label,
            unit: $unit,
            thesis: $thesis,
            doc: $doc,
            kind: Kind::Number(Number {
                get: |p: &Params| p.$($path).+ as f64,
                set: |p: &mut Params, v: f64| p.$($path).+ = v.round().max(0.0) as usize,
                range: $range,
                speed: $speed,
                samples: None,
                integer: true,
            }),
        }
    };
}

/// A row for a `bool` field.
macro_rules! flag {
    ($($path:ident).+, $label:literal, $thesis:literal, $doc:literal) => {
        ParamSpec { key: key!($($path).+), label: $label, unit: "", thesis: $thesis, doc: $doc, kind: Kind::Flag }
    };
}

/// A row for an enum field, with its serde names.
macro_rules! choice {
    ($($path:ident).+, [$($o:literal),+], $label:literal, $thesis:literal, $doc:literal) => {
        ParamSpec {
            key: key!($($path).+),
            label: $label,
            unit: "",
            thesis: $thesis,
            doc: $doc,
            kind: Kind::Choice(&[$($o),+]),
        }
    };
}

/// A row for an `Option<[f64; N]>` field.
macro_rules! list {
    ($($path:ident).+, $unit:literal, $each:expr, $example:literal, $label:literal, $thesis:literal, $doc:literal) => {
        ParamSpec {
            key: key!($($path).+),
            label: $label,
            unit: $unit,
            thesis: $thesis,
            doc: $doc,
            kind: Kind::List { get: |p: &Params| p.$($path).+.map(|a| a.to_vec()), each: $each, example: $example },
        }
    };
}

/// Every parameter of [`Params`], in the order `fpalab params` prints them and the panels show them.
pub const PARAMS: &[ParamSpec] = &[
    choice!(calibration, ["fixture", "dynamic", "optical", "none", "walking"], "calibration", "§5.1.4, §8.3.2",
        "Sensor-to-foot calibration: tilt from the static trial and yaw from the fixture (fixture), from the PCA of the gyroscope during flexions (dynamic, the most accurate in the thesis), the rotation measured by mocap in the static trial (optical), the sensor frame as the foot frame (none), or from the walk itself (walking: tilt from a still period, PCA of the walking gyroscope; its yaw is confounded with the FPA, docs/calibration.md). Without the chosen calibration's trials fpalab uses walking and says so."),
    choice!(method, ["pdp", "trajectory", "both"], "method", "§6.3",
        "FPA method(s): peak deceleration point, drift-corrected trajectory, or both."),
    flag!(heading_reset, "heading reset", "§6.2",
        "Rotate the local frame L about z into the foot-flat frame F at every stride start."),
    choice!(heading_reference, ["midpoint", "stance-mean"], "heading reference", "§11.2.2, §12",
        "Foot heading of each stride's foot-flat frame: at the mid-stance midpoint (midpoint, the thesis) or the circular mean over the whole mid-stance the stride starts in (stance-mean: the stance-averaged FPA of Huang et al. 2016)."),
    num!(step_smoothing_alpha, "", Range::gt(0.0).le(1.0), 0.01, "step smoothing α (1 = off)", "",
        "Step-to-step smoothing of both FPAs, FPA_k ← α·FPA_k + (1 − α)·FPA_(k−1) over consecutive strides, restarting after a turning stride; 1 = off (the thesis), 0.8 = Tan et al. 2021."),
    // [stance]
    num!(stance.acc_norm_min_mps2, "m/s²", Range::ge(0.0), 0.05, "|a| min", "§6.1",
        "Mid-stance: lower bound of the acceleration norm |a|."),
    num!(stance.acc_norm_max_mps2, "m/s²", Range::ge(0.0), 0.05, "|a| max", "§6.1",
        "Mid-stance: upper bound of |a| (must be above acc_norm_min_mps2)."),
    num!(stance.acc_var_max, "(m/s²)²", Range::gt(0.0), 0.05, "var(|a|) max", "§6.1",
        "Mid-stance: upper bound of the local variance of |a|."),
    num!(stance.acc_var_half_window_s, "s", Range::ge(0.0).le(2.0), 0.005, "variance half window", "§6.1",
        "Half width of the local-variance window (the thesis' s = 3 samples at 60 Hz).",
        samples = acc_var_half_window),
    num!(stance.signal_mean_s, "s", Range::ge(0.0).le(0.5), 0.001, "signal mean window", "",
        "The four conditions look at the mean acceleration and angular rate over the last this long, as the thesis's 60 Hz DOT samples are (its dv and dq integrate over the 1/60 s interval): 1 sample at 60 Hz, so the thresholds mean the same at 200 or 1200 Hz, where single samples carry more noise and impacts.",
        samples = signal_mean),
    num!(stance.gyr_norm_max_dps, "deg/s", Range::gt(0.0), 0.5, "|ω| max", "§6.1",
        "Mid-stance: upper bound of the angular rate norm |ω|."),
    num!(stance.min_duration_s, "s", Range::ge(0.0).lt(10.0), 0.005, "min stance duration", "§6.1",
        "Minimum mid-stance duration.", samples = min_stance),
    num!(stance.merge_gap_s, "s", Range::ge(0.0), 0.005, "split-stance gap", "",
        "Two stances separated by a gap shorter than this are flagged as one stance split in two.",
        samples = merge_gap),
    num!(stance.stride_duration_ratio, "", Range::gt(1.0), 0.01, "stride duration ratio", "",
        "A stride whose duration is outside [1/ratio, ratio] × the median of its neighbours is flagged."),
    num!(stance.max_stance_lead_s, "s", Range::ge(0.0), 0.01, "max lead into stance (0 = off)", "",
        "If > 0, a stride starts at its mid-stance midpoint but at most this long before that stance ends, and ends at most this long after the next stance begins, so standing periods are not integrated (useful for raw IMUs whose bias drifts, e.g. 0.5); 0 = midpoint to midpoint, as in the thesis."),
    flag!(stance.recover_missed, "stance recovery", "",
        "Search every stride longer than stride_duration_ratio × the median (whose swing is as long) for the mid-stance the four conditions missed, with thresholds relaxed by recovery_relax; split it there and flag both halves recovered (informative: they stay clean)."),
    num!(stance.recovery_relax, "", Range::gt(1.0).le(5.0), 0.01, "recovery relaxation", "",
        "How much the stance recovery relaxes the thresholds: the |ω| and variance limits × this, the |a| band widened about its centre × this, the minimum duration ÷ this."),
    // [pdp]
    num!(pdp.hanning_span_s, "s", Range::gt(0.0).le(5.0), 0.01, "Hanning span", "§6.3.2",
        "Span of the Hanning window that smooths the acceleration before the peak-deceleration search.",
        samples = hanning_len),
    num!(pdp.search_start_fraction, "", Range::ge(0.0).lt(1.0), 0.01, "search start (0 = 2nd half of swing)", "§6.3.2",
        "Where the peak deceleration is searched: 0 = the second half of the swing (the thesis); otherwise from this fraction of the stride (mid-stance to mid-stance) to the next mid-stance (Tan et al. 2021: 0.56)."),
    flag!(pdp.lever_arm_correction, "corrected PDP", "",
        "Carry the sensor's specific force to foot_point_m with the gyroscope, f_P = f_S − α×r − ω×(ω×r), before the peak search: removes the overshoot that grows with |FPA| (docs/accuracy.md). The sensor position is trajectory.sensor_position_in_foot_m, else the manifest's, else the static mocap trial's, else the default [0.11, 0, 0.07] m with a warning (false = the thesis)."),
    list!(pdp.foot_point_m, "m", Range::ge(-1.0).le(1.0), "[0.19, 0.0, 0.0]", "corrected PDP foot point", "",
        "The foot point [x, y, z] the corrected PDP follows, foot frame F (heel origin, x forward, y left, z up). Absent = [0.19, 0, 0], the metatarsal heads of a 0.265 m foot (the pivot of push-off: it starts the swing at rest)."),
    flag!(pdp.heading_change_correction, "PDP heading-change correction", "",
        "Turn the PDP's direction (that of the followed point's path: foot_point_m with the corrected PDP, else the sensor) into the heel's walking direction: when the foot's heading changes by Δψ from one mid-stance to the next, that point moves sideways by R(ψ₁)·p − R(ψ₀)·p more than the heel (≈ p_x·Δψ/L of direction); subtracted with the stride length L of the trajectory. Causal (known at the next mid-stance midpoint); false = the thesis."),
    flag!(pdp.drift_correction, "PDP drift correction", "",
        "Subtract from the PDP's horizontal accelerations (foot-flat frame F) the constant acceleration the trajectory method's linear de-drift removes (eq. 6.6–6.7): the velocity integrated from rest at this mid-stance midpoint to the next, over the stride's duration. A tilt error's gravity leak g·ε or an accelerometer bias adds such a constant to every sample of the stride; the velocity at the next mid-stance, where the foot is still, measures it. Causal (known at the next mid-stance midpoint); false = the thesis."),
    // [trajectory]
    num!(trajectory.gravity_mps2, "m/s²", Range::gt(9.0).lt(10.5), 0.001, "gravity", "§6.3.1",
        "Gravity removed from the specific force in the foot-flat frame."),
    flag!(trajectory.lever_arm_correction, "lever-arm correction", "",
        "Walking vector of the heel, p_heel = p_sensor − R_LF·r_F, instead of the sensor's displacement between the two mid-stances (false = the thesis). r_F is sensor_position_in_foot_m, else the manifest's [calibration] sensor_position_in_foot_m, else the static mocap trial's (sensor cluster against HEE/FMV), else the default [0.11, 0, 0.07] m with a warning."),
    list!(trajectory.sensor_position_in_foot_m, "m", Range::ge(-1.0).le(1.0), "[0.11, 0.0, 0.07]",
        "sensor position in foot", "",
        "Sensor origin [x, y, z] in the foot frame F (origin at the heel's ground contact, x forward, y left, z up) for the lever-arm correction; overrides the manifest's value. Absent = none."),
    // [turns]
    flag!(turns.detect, "detect turns", "§11.2.2, §12",
        "Flag strides during turns from the IMU's heading alone (flag `turning`: summaries without mocap leave them out; no FPA changes)."),
    num!(turns.stride_yaw_deg, "deg", Range::gt(0.0), 0.5, "turn: stride yaw change", "",
        "A stride is turning when the foot's heading changes by more than this between its two mid-stances (the simulator's truth rule: 20)."),
    num!(turns.window_yaw_deg, "deg", Range::gt(0.0), 0.5, "turn: 3-stride yaw change", "",
        "… or when it changes by more than this from the start of the previous stride to the end of the next."),
    num!(turns.after_turn_yaw_deg, "deg", Range::gt(0.0), 0.5, "turn: after a sharp turn", "§8.1",
        "… or when it follows a stride whose heading changed by more than this (it starts from the turn's last footfall). 20 / 60 / 45: recall 96 %, precision 97 % against the mocap exclusion of the sample cohort (docs/accuracy.md)."),
    // [orientation]
    choice!(orientation.source, ["auto", "vendor", "strapdown", "vqf"], "orientation source", "",
        "Orientation source: the file's quaternion if it has one, else strapdown (auto); the file's quaternion (vendor); magnetometer-free strapdown integration from each mid-stance (strapdown); the VQF filter, 6D (vqf)."),
    num!(orientation.resample_hz, "Hz", Range::ge(0.0), 1.0, "resample rate (0 = native)", "",
        "Resample irregular raw recordings to this rate (0 = keep the native rate)."),
    num!(orientation.vqf_tau_acc_s, "s", Range::gt(0.0), 0.05, "VQF τ_acc", "",
        "VQF accelerometer time constant τ_acc (Laidig & Seel 2023)."),
    choice!(orientation.gyro_bias, ["whole-file", "causal"], "gyroscope bias", "",
        "Gyroscope bias removed before fpalab's own orientation (strapdown, vqf): the mean over every rest of the whole recording (VQF rest detection), else over its longest still period (whole-file); or causal, as a live stream can: at each sample the mean over the rests seen so far (VQF rest detection, ≥ 1 s at rest), else the longest still period so far (≥ 1 s), none before either (causal; docs/streaming.md gives its cost)."),
    // [gaps]
    num!(gaps.max_lost_s, "s", Range::ge(0.0), 0.005, "max time lost in a stride", "",
        "A stride is flagged across-gap (validate: imu-gap) when more than this is lost to gaps within it while the foot moved (gaps inside a mid-stance lose nothing), or when a gap touches its mid-stance or peak-deceleration sample. Seconds, so the same at 60 and 400 Hz. 0.04 = two packets at 60 Hz: on a simulated cohort, up to two lost packets left the trajectory error unchanged, longer gaps raised its 90th percentile from 1.1° to 2.7–8.7°."),
    // [plausibility]
    num!(plausibility.max_pdp_traj_diff_deg, "deg", Range::gt(0.0).le(180.0), 0.5, "PDP vs trajectory max", "",
        "A stride whose PDP and trajectory FPA differ by more than this is flagged pdp-traj-disagree (the PDP's own model error reaches 6.3° on the simulator)."),
    num!(plausibility.max_disagree_share, "", Range::ge(0.0).le(1.0), 0.01, "disagreeing strides max", "",
        "Warn when more than this share of a trial's strides are flagged pdp-traj-disagree."),
    num!(plausibility.max_median_abs_fpa_deg, "deg", Range::gt(0.0).le(180.0), 0.5, "median |FPA| max", "",
        "Warn when a trial's median |FPA| exceeds this (walking FPAs lie within about −20…+40°)."),
    num!(plausibility.max_backward_share, "", Range::ge(0.0).le(1.0), 0.01, "backward strides max", "",
        "Warn when more than this share of the strides move backwards in the foot frame (walking vector x < 0)."),
    num!(plausibility.max_forward_axis_deg, "deg", Range::gt(0.0).le(180.0), 0.5, "walking vs sensor +x max", "",
        "Calibrations that take the sensor's +x as the foot's forward axis (fixture, none): warn when the median angle between the walking direction and that axis, or the angle of the sensor's +x from horizontal, exceeds this."),
    int!(plausibility.min_strides, "", Range::ge(1.0), 0.05, "strides for the checks", "",
        "The plausibility checks need at least this many strides with a walking vector of ≥ 0.1 m."),
    num!(plausibility.max_recovered_share, "", Range::ge(0.0).le(1.0), 0.01, "recovered share max", "",
        "Warn that the stance thresholds do not fit the recording when more than this share of the strides start or end at a recovered mid-stance."),
    num!(plausibility.max_flagged_share, "", Range::ge(0.0).le(1.0), 0.01, "flagged share max", "",
        "Warn when more than this share of the strides that are not turns carry a flag that leaves them out of the summary (the warning names the most common flag and its likely cause)."),
    // [validation]
    num!(validation.lowpass_cutoff_hz, "Hz", Range::gt(0.0), 0.1, "marker low-pass", "§8.1",
        "Cut-off of the zero-phase Butterworth low-pass filter on the marker trajectories."),
    int!(validation.butterworth_order, "", Range::ge(1.0).le(12.0), 0.05, "Butterworth order", "§8.1",
        "Order of the Butterworth filter (applied forwards and backwards)."),
    num!(validation.max_gap_fill_s, "s", Range::ge(0.0), 0.01, "max gap fill", "",
        "Marker gaps up to this long are filled linearly before filtering; longer ones stay gaps (0 = never)."),
    num!(validation.turn_yaw_change_deg, "deg", Range::gt(0.0), 0.5, "turn yaw change", "§8.1",
        "Turn: a foot yaw change above this within turn_window_s marks turning frames."),
    num!(validation.turn_window_s, "s", Range::gt(0.0), 0.05, "turn window", "§8.1",
        "Turn detection window (the thesis' 150 frames at 100 Hz)."),
    num!(validation.turn_pre_exclude_s, "s", Range::ge(0.0), 0.05, "pre-turn exclusion", "§8.1",
        "Also exclude this long before turning frames (the thesis' 100 frames)."),
    list!(validation.fpa_range_deg, "deg", Range::ANY, "[-30.0, 45.0]", "optical FPA range", "Table D.2",
        "Optional range filter [min, max] on the optical FPA (Table D.2 used −30…45). Absent = none."),
    num!(validation.drift_bin_s, "s", Range::gt(0.0), 0.5, "drift bin", "",
        "Bin width of the drift curve."),
    num!(validation.mocap_stance_speed_mps, "m/s", Range::gt(0.0), 0.01, "mocap foot-flat speed", "",
        "Mocap foot-flat: heel and FMV markers both slower than this."),
    num!(validation.mocap_stance_min_s, "s", Range::ge(0.0), 0.01, "mocap foot-flat min", "",
        "Mocap foot-flat phases shorter than this are ignored."),
    num!(validation.sync_threshold_mps2, "m/s²", Range::gt(0.0), 0.1, "sync lift threshold", "§8.1",
        "Synchronisation: the first foot-lift peak is the first local maximum of the foot acceleration norm above this."),
    num!(validation.sync_search_s, "s", Range::gt(0.0), 0.5, "sync search window", "§8.1",
        "Synchronisation: look for the foot lift within this long from the start of each file."),
    num!(validation.sync_xcorr_window_s, "s", Range::ge(0.0), 0.1, "sync xcorr window", "",
        "Synchronisation: refine the peak offset by cross-correlating the acceleration norms over this window around the peak (0 = peaks only)."),
    num!(validation.sync_min_agreement, "", Range::ge(0.0).le(1.0), 0.01, "sync min stance agreement", "",
        "Synchronisation check: a trial whose IMU mid-stances agree with the mocap stances less than this (the smaller of the share of IMU mid-stances inside a mocap stance and the share of mocap stances holding one) after the search is excluded (sync-unverified). 0.8: on simulated cohorts correct offsets agree 0.93–1.0, offsets off by the lift-to-step time 0.0–0.7."),
    num!(validation.sync_check_window_s, "s", Range::ge(0.0), 0.5, "sync check window", "",
        "Synchronisation check: search offsets within this of the first-peak offset (and ±0.5 s around every pair of acceleration peaks) for a better stance agreement (0 = check only)."),
    num!(validation.walkway_warn_fraction, "", Range::ge(0.0).le(1.0), 0.01, "walkway warning share", "",
        "Warn when the walkway limits alone exclude more than this share of a trial's otherwise straight strides."),
    flag!(validation.treadmill_detection, "treadmill detection", "",
        "Look for a treadmill belt in the mocap of every walking trial: when a foot standing on the ground moves (its heel's median horizontal velocity over its lowest 30 % of frames), the markers are seen from the belt (positions − belt velocity × t), so stances, strides and the reference FPA are measured over the belt as the IMU sees them; the walkway limits are then not applied."),
    num!(validation.treadmill_min_belt_speed_mps, "m/s", Range::gt(0.0), 0.01, "treadmill min belt speed", "",
        "A foot on the ground moving at least this fast (horizontal, lab frame) is on a treadmill belt; slower is overground."),
];

/// The named parameter sets, selectable wherever a parameter file is (`--params NAME`):
///
/// - `heijs2023`: the thesis exactly (chapter 6, §8.1), for reproduction: [`Params::default`].
/// - `tan2021`: the published SageMotion settings (Tan et al. 2021): Hanning window 0.29 s, peak search
///   from 56 % of the stride, step-to-step smoothing α = 0.8.
/// - `fpalab`: the most accurate combination measured here (docs/accuracy.md): the lever-arm corrected
///   trajectory and the corrected PDP (acceleration carried to the metatarsal heads, the heading-change
///   correction from that point's path to the heel's, and the trajectory's per-stride de-drift removed
///   from its accelerations).
pub const PRESETS: [&str; 3] = ["heijs2023", "tan2021", "fpalab"];

/// The named parameter set `name` (see [`PRESETS`]); `None` for an unknown name. The front ends call
/// this for their preset menus.
pub fn preset(name: &str) -> Option<Params> {
    let mut p = Params::default();
    match name.to_ascii_lowercase().as_str() {
        "heijs2023" => {}
        "tan2021" => {
            p.pdp.hanning_span_s = 0.29;
            p.pdp.search_start_fraction = 0.56;
            p.step_smoothing_alpha = 0.8;
        }
        "fpalab" => {
            p.trajectory.lever_arm_correction = true;
            p.pdp.lever_arm_correction = true;
            p.pdp.heading_change_correction = true;
            p.pdp.drift_correction = true;
        }
        _ => return None,
    }
    Some(p)
}

/// A parameter file path or a preset name: the preset when `arg` names one and no such file exists.
pub fn load_file_or_preset(arg: &Path) -> Result<Params, String> {
    if !arg.exists() {
        if let Some(p) = arg.to_str().and_then(preset) {
            return Ok(p);
        }
        return Err(format!(
            "{}: no such parameter file, and not a preset name ({})",
            arg.display(),
            PRESETS.join(", ")
        ));
    }
    Params::load(arg)
}

/// A parameter that failed validation: names the field, the value and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter `{field}` = {value}: expected {expected}")]
pub struct ParamError {
    /// Dotted key.
    pub field: &'static str,
    /// The value as given.
    pub value: String,
    /// The valid values in words, with the unit (`> 0 and ≤ 5 s`).
    pub expected: String,
}

/// Rate-dependent values in samples, derived once from [`Params`] and the sample rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleCounts {
    /// Local-variance half window `s`, samples (thesis 3 at 60 Hz).
    pub acc_var_half_window: usize,
    /// Minimum mid-stance length, samples.
    pub min_stance: usize,
    /// Stance merge gap, samples.
    pub merge_gap: usize,
    /// Hanning window length, samples (odd, ≥ 1).
    pub hanning_len: usize,
    /// Length of the trailing mean the stance detector looks at, samples (≥ 1).
    pub signal_mean: usize,
    /// Maximum stride lead into a stance, samples (`usize::MAX / 4` when off).
    pub max_stance_lead: usize,
}

fn fmt_value(v: f64) -> String {
    v.to_string()
}

impl Params {
    /// Check every field against its row in [`PARAMS`], then the rules that relate two fields;
    /// the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        for spec in PARAMS {
            match &spec.kind {
                Kind::Number(n) => {
                    let v = (n.get)(self);
                    if !n.range.contains(v) {
                        return Err(ParamError {
                            field: spec.key,
                            value: fmt_value(v),
                            expected: n.range.describe(spec.unit),
                        });
                    }
                }
                Kind::List { get, each, .. } => {
                    if let Some(list) = get(self) {
                        if let Some(v) = list.iter().find(|v| !each.contains(**v)) {
                            return Err(ParamError {
                                field: spec.key,
                                value: format!("{list:?}"),
                                expected: format!("each value {} (found {})", each.describe(spec.unit), fmt_value(*v)),
                            });
                        }
                    }
                }
                Kind::Flag | Kind::Choice(_) => {} // serde accepts only valid values
            }
        }
        let s = &self.stance;
        if s.acc_norm_max_mps2 <= s.acc_norm_min_mps2 {
            return Err(ParamError {
                field: "stance.acc_norm_max_mps2",
                value: fmt_value(s.acc_norm_max_mps2),
                expected: format!("> stance.acc_norm_min_mps2 ({} m/s²)", s.acc_norm_min_mps2),
            });
        }
        if let Some([lo, hi]) = self.validation.fpa_range_deg {
            if hi <= lo {
                return Err(ParamError {
                    field: "validation.fpa_range_deg",
                    value: format!("[{lo}, {hi}]"),
                    expected: "[min, max] with max > min".into(),
                });
            }
        }
        Ok(())
    }

    /// Convert the second-valued parameters to sample counts at `rate_hz`.
    pub fn samples(&self, rate_hz: f64) -> SampleCounts {
        let n = |s: f64| (s * rate_hz).round().max(0.0) as usize;
        let mut hanning_len = n(self.pdp.hanning_span_s).max(1);
        if hanning_len % 2 == 0 {
            hanning_len += 1;
        }
        SampleCounts {
            acc_var_half_window: n(self.stance.acc_var_half_window_s),
            min_stance: n(self.stance.min_duration_s).max(1),
            merge_gap: n(self.stance.merge_gap_s),
            hanning_len,
            signal_mean: n(self.stance.signal_mean_s).max(1),
            max_stance_lead: if self.stance.max_stance_lead_s > 0.0 {
                n(self.stance.max_stance_lead_s).max(1)
            } else {
                usize::MAX / 4
            },
        }
    }

    /// Parse a TOML parameter file; unknown keys are an error.
    pub fn from_toml_str(text: &str) -> Result<Params, String> {
        let p: Params = toml::from_str(text).map_err(|e| {
            let m = e.to_string();
            if m.contains("max_imu_gap_s") {
                format!(
                    "{m}\n`validation.max_imu_gap_s` is now `gaps.max_lost_s` (one gap rule for analyze and validate)"
                )
            } else {
                m
            }
        })?;
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }

    /// Load and validate a TOML parameter file; the error names the file.
    pub fn load(path: &Path) -> Result<Params, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        Params::from_toml_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The parameter set as TOML (what `--params` reads back).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("parameters always serialise")
    }

    /// FNV-1a 64-bit hash of the TOML text, as 16 hex digits: printed in every export's footer.
    pub fn hash_hex(&self) -> String {
        let mut h: u64 = 0xcbf29ce484222325;
        for b in self.to_toml().bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
        format!("{h:016x}")
    }

    /// The preset this set is, apart from the choices made per run (calibration, method, orientation
    /// source, validation settings and the sensor position a session supplies); `None` when it differs.
    pub fn preset_name(&self) -> Option<&'static str> {
        PRESETS.into_iter().find(|name| {
            let mut p = preset(name).expect("PRESETS are presets");
            p.calibration = self.calibration;
            p.method = self.method;
            p.orientation = self.orientation.clone();
            p.validation = self.validation.clone();
            p.trajectory.sensor_position_in_foot_m = self.trajectory.sensor_position_in_foot_m;
            &p == self
        })
    }

    /// The parameter set as `# `-commented lines, for CSV headers; the first line names the preset
    /// (`preset=none` when the set is none of [`PRESETS`]).
    pub fn as_comment_block(&self) -> String {
        let mut s = format!(
            "# fpalab {} params_hash={} preset={}\n",
            env!("CARGO_PKG_VERSION"),
            self.hash_hex(),
            self.preset_name().unwrap_or("none")
        );
        for line in self.to_toml().lines() {
            s.push_str("# ");
            s.push_str(line);
            s.push('\n');
        }
        s
    }

    /// The defaults as TOML with the doc, unit, range and thesis section of each parameter above it
    /// (for `fpalab params`), made from [`PARAMS`] and the serialised [`Params::default`].
    pub fn defaults_commented_toml() -> String {
        commented_toml(&Params::default(), "defaults from the thesis (Chapter 6, §8.1)")
    }

    /// This parameter set as commented TOML, every key with its doc, unit, range and thesis section;
    /// `origin` says where the values come from (the first line of the file).
    pub fn commented_toml(&self, origin: &str) -> String {
        commented_toml(self, origin)
    }
}

/// `key = value` text of every key serde writes for `p`, by dotted key.
fn serialised_values(p: &Params) -> std::collections::HashMap<String, String> {
    let mut out = std::collections::HashMap::new();
    let mut sec = String::new();
    for line in p.to_toml().lines() {
        let line = line.trim();
        if let Some(h) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            sec = h.trim().to_string();
        } else if let Some((k, v)) = line.split_once(" = ") {
            let key = if sec.is_empty() { k.trim().to_string() } else { format!("{sec}.{}", k.trim()) };
            out.insert(key, v.trim().to_string());
        }
    }
    out
}

/// Append `text` as `# ` comment lines wrapped at about 100 columns.
fn push_comment(out: &mut String, text: &str) {
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.chars().count() + 1 + word.chars().count() > 100 && line != "#" {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
}

fn commented_toml(p: &Params, origin: &str) -> String {
    let values = serialised_values(p);
    let mut out = format!(
        "# fpalab parameter set — {origin}. Load with --params FILE.\n\
         # Above each key: what it does, then its type or range with the unit, and the thesis section.\n",
    );
    let mut sections: Vec<&str> = Vec::new();
    for s in PARAMS {
        if !sections.contains(&s.section()) {
            sections.push(s.section());
        }
    }
    for sec in sections {
        if !sec.is_empty() {
            out.push_str(&format!("\n[{sec}]\n"));
        } else {
            out.push('\n');
        }
        for spec in PARAMS.iter().filter(|s| s.section() == sec) {
            push_comment(&mut out, spec.doc);
            push_comment(&mut out, &spec.summary());
            match (values.get(spec.key), &spec.kind) {
                (Some(v), _) => out.push_str(&format!("{} = {v}\n", spec.field())),
                (None, Kind::List { example, .. }) => out.push_str(&format!("# {} = {example}\n", spec.field())),
                (None, _) => out.push_str(&format!("# {} (no value)\n", spec.field())),
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    #[test]
    fn presets_are_named_and_distinct() {
        assert_eq!(preset("heijs2023").unwrap(), Params::default(), "heijs2023 is exactly the thesis defaults");
        let t = preset("tan2021").unwrap();
        assert_eq!((t.pdp.hanning_span_s, t.pdp.search_start_fraction, t.step_smoothing_alpha), (0.29, 0.56, 0.8));
        let f = preset("fpalab").unwrap();
        assert!(f.pdp.lever_arm_correction && f.trajectory.lever_arm_correction && f.pdp.heading_change_correction);
        assert!(f.pdp.drift_correction && !Params::default().pdp.drift_correction);
        for name in PRESETS {
            let p = preset(name).unwrap();
            p.validate().unwrap();
            assert_eq!(p.preset_name(), Some(name));
            assert!(p.as_comment_block().lines().next().unwrap().ends_with(&format!("preset={name}")));
            assert_eq!(Params::from_toml_str(&p.to_toml()).unwrap().preset_name(), Some(name));
            // A per-run choice keeps the name; a changed estimator parameter drops it.
            let mut q = p.clone();
            q.calibration = CalibrationMode::Optical;
            assert_eq!(q.preset_name(), Some(name));
            q.pdp.hanning_span_s = 0.31;
            assert_eq!(q.preset_name(), None);
            assert!(q.as_comment_block().lines().next().unwrap().ends_with("preset=none"));
        }
        assert!(preset("nope").is_none());
        let e = load_file_or_preset(Path::new("nope")).unwrap_err();
        assert!(e.contains("heijs2023, tan2021, fpalab"), "{e}");
    }

    /// Dotted leaf keys of a JSON value (JSON keeps `None` as `null`, so optional keys are not hidden).
    fn leaf_keys(prefix: &str, v: &serde_json::Value, out: &mut BTreeSet<String>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, v) in m {
                    let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                    leaf_keys(&key, v, out);
                }
            }
            _ => {
                out.insert(prefix.to_string());
            }
        }
    }

    /// Keys the printed TOML sets or shows commented out (`# key = example`).
    fn printed_keys(text: &str) -> BTreeSet<String> {
        let mut sec = String::new();
        let mut keys = BTreeSet::new();
        for line in text.lines() {
            if let Some(h) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                sec = h.to_string();
                continue;
            }
            let body = line.strip_prefix("# ").unwrap_or(line);
            if let Some((k, _)) = body.split_once(" = ") {
                if !k.contains(' ') && !k.is_empty() {
                    keys.insert(if sec.is_empty() { k.to_string() } else { format!("{sec}.{k}") });
                }
            }
        }
        keys
    }

    #[test]
    fn printed_toml_holds_exactly_the_serialised_keys() {
        let mut serialised = BTreeSet::new();
        leaf_keys("", &serde_json::to_value(Params::default()).unwrap(), &mut serialised);
        let text = Params::defaults_commented_toml();
        assert_eq!(printed_keys(&text), serialised, "fpalab params vs the keys serde writes:\n{text}");
        let table: BTreeSet<String> = PARAMS.iter().map(|s| s.key.to_string()).collect();
        assert_eq!(table, serialised, "PARAMS rows vs Params fields");
        assert_eq!(table.len(), PARAMS.len(), "a key has two rows");
    }

    #[test]
    fn commented_defaults_parse_back_to_default() {
        let text = Params::defaults_commented_toml();
        assert_eq!(Params::from_toml_str(&text).unwrap(), Params::default());
        // The commented-out examples are valid too.
        let mut sec = String::new();
        let uncommented: String = text
            .lines()
            .map(|l| {
                if let Some(h) = l.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                    sec = h.to_string();
                }
                match l.strip_prefix("# ") {
                    Some(b) if b.split_once(" = ").is_some_and(|(k, _)| !k.contains(' ')) => format!("{b}\n"),
                    _ => format!("{l}\n"),
                }
            })
            .collect();
        let p = Params::from_toml_str(&uncommented).unwrap();
        assert!(p.validation.fpa_range_deg.is_some() && p.trajectory.sensor_position_in_foot_m.is_some());
    }

    #[test]
    fn every_default_is_in_range() {
        let d = Params::default();
        for s in PARAMS {
            if let Some(n) = s.number() {
                assert!(n.range.contains((n.get)(&d)), "{} default outside {}", s.key, n.range.describe(s.unit));
            }
        }
    }

    #[test]
    fn set_and_get_roundtrip_each_number() {
        for s in PARAMS {
            let Some(n) = s.number() else { continue };
            let mut p = Params::default();
            let v = (n.get)(&p) + 1.0;
            (n.set)(&mut p, v);
            assert_eq!((n.get)(&p), v, "{}", s.key);
            assert_ne!(p, Params::default(), "{} did not change Params", s.key);
        }
    }

    #[test]
    fn range_errors_read_honestly() {
        let e = Params::from_toml_str("[pdp]\nhanning_span_s = 0.0\n").unwrap_err();
        assert_eq!(e, "parameter `pdp.hanning_span_s` = 0: expected > 0 and ≤ 5 s");
        let e = Params::from_toml_str("[validation]\nbutterworth_order = 13\n").unwrap_err();
        assert_eq!(e, "parameter `validation.butterworth_order` = 13: expected ≥ 1 and ≤ 12");
        let e = Params::from_toml_str("[stance]\nacc_norm_max_mps2 = 8.0\n").unwrap_err();
        assert_eq!(e, "parameter `stance.acc_norm_max_mps2` = 8: expected > stance.acc_norm_min_mps2 (9 m/s²)");
        let e = Params::from_toml_str("[stance]\nacc_var_max = nan\n").unwrap_err();
        assert!(e.contains("`stance.acc_var_max` = NaN: expected > 0 (m/s²)²"), "{e}");
    }

    #[test]
    fn roundtrip_toml() {
        let mut p = Params::default();
        p.pdp.hanning_span_s = 0.3;
        p.validation.fpa_range_deg = Some([-30.0, 45.0]);
        assert_eq!(Params::from_toml_str(&p.to_toml()).unwrap(), p);
        assert_ne!(p.hash_hex(), Params::default().hash_hex());
    }

    #[test]
    fn sensor_position_round_trips_and_is_checked() {
        let p = Params::from_toml_str(
            "[trajectory]\nlever_arm_correction = true\nsensor_position_in_foot_m = [0.11, -0.01, 0.07]\n",
        )
        .unwrap();
        assert!(p.trajectory.lever_arm_correction);
        assert_eq!(p.trajectory.sensor_position_in_foot_m, Some([0.11, -0.01, 0.07]));
        assert_eq!(Params::from_toml_str(&p.to_toml()).unwrap(), p);
        let e = Params::from_toml_str("[trajectory]\nsensor_position_in_foot_m = [11.0, 0.0, 0.07]\n").unwrap_err();
        assert!(e.contains("trajectory.sensor_position_in_foot_m") && e.contains("≥ -1 and ≤ 1 m"), "{e}");
    }

    #[test]
    fn unknown_key_is_named() {
        let e = Params::from_toml_str("[stance]\nacc_nrom_min = 3\n").unwrap_err();
        assert!(e.contains("acc_nrom_min"), "{e}");
    }

    #[test]
    fn bad_value_names_field() {
        let e = Params::from_toml_str("[pdp]\nhanning_span_s = -1.0\n").unwrap_err();
        assert!(e.contains("pdp.hanning_span_s") && e.contains("-1"), "{e}");
    }

    #[test]
    fn sample_counts_match_thesis_at_60hz() {
        let c = Params::default().samples(60.0);
        assert_eq!(c.acc_var_half_window, 3);
        assert_eq!(c.min_stance, 10);
        assert_eq!(c.hanning_len, 31);
        let s = spec("pdp.hanning_span_s").unwrap().number().unwrap();
        assert_eq!((s.samples.unwrap())(&Params::default().samples(120.0)), 61);
    }
}
