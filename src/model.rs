//! The plain data structs every stage shares: IMU and mocap recordings, sessions, cohorts.
//!
//! Frames (see `docs/frames.md`):
//! - **S**, sensor frame: the IMU case axes as the vendor defines them.
//! - **L**, local earth frame: x east, y north, z up (ENU), the frame of the vendor's orientation output.
//! - **F**, foot(-flat) frame: x forward along the foot, y to the left, z up.
//! - **lab** frame: the optical system's frame, z up, positions in metres after reading.
//!
//! Times are seconds since the first sample of the file (`time_s`), rotations are unit quaternions,
//! accelerations m/s², angular rates rad/s, positions metres, unless a field's name says otherwise.

pub mod csv_layout;

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Which foot carries the sensor. FPA is toe-out positive for both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Left,
    #[default]
    Right,
}

impl Side {
    /// `+1` for the right foot, `-1` for the left: multiply a foot-frame lateral (y) component by
    /// `-sign` to get "toe-out positive" angles (a right foot toes out towards −y, a left one towards +y).
    pub fn sign(self) -> f64 {
        match self {
            Side::Right => 1.0,
            Side::Left => -1.0,
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

impl std::str::FromStr for Side {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "left" | "l" => Ok(Side::Left),
            "right" | "r" => Ok(Side::Right),
            other => Err(format!("side must be `left` or `right`, got `{other}`")),
        }
    }
}

/// Walking condition of a trial (thesis §7.2–7.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum Condition {
    #[default]
    Natural,
    ToeIn,
    ToeOut,
    /// The 10-minute trial that switches condition every few minutes.
    Mixed,
}

impl Condition {
    pub fn as_str(self) -> &'static str {
        match self {
            Condition::Natural => "natural",
            Condition::ToeIn => "toe-in",
            Condition::ToeOut => "toe-out",
            Condition::Mixed => "mixed",
        }
    }
    pub const WALKING: [Condition; 3] = [Condition::Natural, Condition::ToeIn, Condition::ToeOut];
}

impl std::str::FromStr for Condition {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "natural" => Ok(Condition::Natural),
            "toe-in" | "toein" | "toe_in" => Ok(Condition::ToeIn),
            "toe-out" | "toeout" | "toe_out" => Ok(Condition::ToeOut),
            "mixed" => Ok(Condition::Mixed),
            other => Err(format!("condition must be natural | toe-in | toe-out | mixed, got `{other}`")),
        }
    }
}

/// What file format (and dialect) a recording was read from.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SourceInfo {
    /// The file it came from (empty for in-memory / simulated data).
    pub path: PathBuf,
    /// Human-readable format name, e.g. `Movella DOT CSV`, `Xsens MT Manager`, `Qualisys TSV`, `C3D`.
    pub format: String,
    /// Dialect details worth showing a user (preamble lines, separator, line endings, …).
    pub dialect: Vec<String>,
}

/// A run of lost samples between two received ones (packet loss). Never closed silently.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gap {
    /// Index of the last sample received before the gap.
    pub before_index: usize,
    /// Number of samples (packets) missing.
    pub missing_samples: u64,
    /// Time of the sample before the gap, s since the first sample.
    pub t_before_s: f64,
    /// Time of the sample after the gap, s since the first sample.
    pub t_after_s: f64,
}

/// One IMU recording as read from a file. Per-sample vectors all have `len()` samples where present.
///
/// Everything is in SI units after reading (the readers convert deg/s, g, µs ticks, …).
#[derive(Debug, Clone, Default)]
pub struct ImuRecording {
    pub source: SourceInfo,
    /// Sample rate derived from the timestamps, Hz.
    pub sample_rate_hz: f64,
    /// Rate the file header states (`OutputRate:`, `// Update Rate:`), Hz, if any.
    pub stated_rate_hz: Option<f64>,
    /// Sample times, s since the first sample (from `SampleTimeFine` unwrapped, or the file's time column).
    pub time_s: Vec<f64>,
    /// Packet counter per sample (unwrapped), if the file has one.
    pub packet_counter: Option<Vec<u64>>,
    /// Orientation of S in L (`q_LS`: rotates sensor-frame vectors into the local ENU frame).
    pub quat_ls: Option<Vec<UnitQuaternion<f64>>>,
    /// Orientation increment over each sample interval (DOT `dq`), sensor frame.
    pub dq: Option<Vec<UnitQuaternion<f64>>>,
    /// Velocity increment over each sample interval (DOT `dv`), m/s, sensor frame (includes gravity reaction).
    pub dv_mps: Option<Vec<Vector3<f64>>>,
    /// Specific force, m/s², sensor frame (+9.8 along the up-pointing axis at rest).
    pub acc_s_mps2: Option<Vec<Vector3<f64>>>,
    /// Angular rate, rad/s, sensor frame.
    pub gyr_s_radps: Option<Vec<Vector3<f64>>>,
    /// Magnetic field, sensor frame, in the file's units (DOT: a.u., ≈ 40 µT per unit).
    pub mag_s: Option<Vec<Vector3<f64>>>,
    /// Free acceleration (gravity removed), m/s², local frame, where the file has it.
    pub free_acc_l_mps2: Option<Vec<Vector3<f64>>>,
    /// Euler angles (roll, pitch, yaw), degrees, as the file gives them (ZYX convention).
    pub euler_deg: Option<Vec<Vector3<f64>>>,
    /// `false` for samples the device marked invalid (e.g. row 0 of a DOT recording export with zero Acc/Gyr).
    pub valid: Vec<bool>,
    /// Lost packets, in time order.
    pub gaps: Vec<Gap>,
    /// Header key/value pairs (DeviceTag, FirmwareVersion, …) and notes.
    pub metadata: BTreeMap<String, String>,
}

impl ImuRecording {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
    /// Duration, s (last sample time).
    pub fn duration_s(&self) -> f64 {
        self.time_s.last().copied().unwrap_or(0.0)
    }
    /// The analyses this recording can support, for `inspect` and the GUI.
    pub fn capabilities(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        let has_orient = self.quat_ls.is_some();
        let has_inertial =
            (self.dq.is_some() && self.dv_mps.is_some()) || (self.acc_s_mps2.is_some() && self.gyr_s_radps.is_some());
        // Orientation + free acceleration only (DOT Extended (Quaternion)): the estimator's inputs are derived
        // from them (`signal::inertial::derived_inputs`).
        let derived = has_orient && !has_inertial && (self.free_acc_l_mps2.is_some() || self.acc_s_mps2.is_some());
        if has_orient && has_inertial {
            v.push("FPA estimation (vendor orientation)");
        } else if has_inertial {
            v.push("FPA estimation (orientation estimated by fpalab)");
        } else if derived {
            v.push(
                "FPA estimation (vendor orientation; angular rate and specific force derived from the orientation \
                 and the free acceleration: no dq/dv, no raw gyroscope)",
            );
            v.push("stance detection (on the derived signals)");
            v.push("not: fpalab's own orientation (strapdown/VQF) or gyroscope-bias estimation (no raw IMU data)");
        }
        if has_inertial {
            v.push("stance detection");
        }
        if !has_inertial && !derived {
            v.push("display only: cannot estimate FPA (needs dv/dq, Acc/Gyr, or an orientation with FreeAcc)");
        }
        v
    }
}

/// One marker's trajectory, lab frame, metres; `None` where the marker was not seen.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MarkerTrajectory {
    pub name: String,
    pub positions_m: Vec<Option<Vector3<f64>>>,
}

/// An event stored in a mocap file (QTM `EVENT` line, C3D `EVENT` group).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MocapEvent {
    pub label: String,
    /// s since the first frame of the recording (the origin of [`MocapRecording::time_s`]).
    pub time_s: f64,
    /// Frame number as the file numbers its frames, if any (1-based; QTM: the `Frame` column's numbering,
    /// C3D: the absolute frame number, `metadata["first_frame"]` for the first frame of the data).
    pub frame: Option<i64>,
}

/// A marker recording from an optical system, lab frame, metres.
#[derive(Debug, Clone, Default)]
pub struct MocapRecording {
    pub source: SourceInfo,
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Frame times, s since the first frame of the data (`time_s[0] == 0`): `(Frame − first Frame) / rate` for
    /// QTM, `index / rate` for C3D. Where the file numbers its frames from later than 1 (a cropped C3D trial),
    /// the absolute start stays in `metadata["first_frame"]` (1-based) and `metadata["start_time_s"]`.
    pub time_s: Vec<f64>,
    pub markers: Vec<MarkerTrajectory>,
    pub events: Vec<MocapEvent>,
    pub metadata: BTreeMap<String, String>,
}

impl MocapRecording {
    pub fn len(&self) -> usize {
        self.time_s.len()
    }
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
    /// The marker with this name (exact match first, then case-insensitive).
    pub fn marker(&self, name: &str) -> Option<&MarkerTrajectory> {
        self.markers
            .iter()
            .find(|m| m.name == name)
            .or_else(|| self.markers.iter().find(|m| m.name.eq_ignore_ascii_case(name)))
    }
    pub fn duration_s(&self) -> f64 {
        self.time_s.last().copied().unwrap_or(0.0)
    }
}

/// Lab settings that the validation needs (walkway limits for turn exclusion, thesis §8.1).
///
/// Two kinds: fixed limits (`[lab] walkway_min_m`, `walkway_max_m`, `walkway_axis` in `session.toml`;
/// [`LabSettings::default`] is the thesis lab's −0.6…1.5 m on y), or `walkway = "auto"`
/// ([`LabSettings::auto`], also what a manifest without `[lab]` gets): the validation then puts the
/// limits of each trial where its mocap heel path turns (`validate::walkway`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabSettings {
    /// Lower walkway limit on the lab's walking axis, m (thesis: −0.6; −∞ = no lower limit).
    pub walkway_min_m: f64,
    /// Upper walkway limit on the lab's walking axis, m (thesis: 1.5; +∞ = no upper limit).
    pub walkway_max_m: f64,
    /// Which lab axis the walkway runs along: 0 = x, 1 = y (thesis: y).
    #[serde(default = "default_walk_axis")]
    pub walkway_axis: usize,
    /// `walkway = "auto"`: the limits (and the axis) are found per trial from the mocap heel path
    /// (where it turns) before the strides are matched; until then the limits are ±∞. After
    /// resolution (`validate::walkway::resolve`) this stays `true` to say the limits were computed.
    #[serde(default)]
    pub walkway_auto: bool,
}

fn default_walk_axis() -> usize {
    1
}

impl Default for LabSettings {
    /// The thesis lab: −0.6…1.5 m on the lab y axis, fixed.
    fn default() -> Self {
        LabSettings { walkway_min_m: -0.6, walkway_max_m: 1.5, walkway_axis: 1, walkway_auto: false }
    }
}

impl LabSettings {
    /// `walkway = "auto"`: limits from each trial's mocap heel path (unresolved: ±∞ on y).
    pub fn auto() -> Self {
        LabSettings {
            walkway_min_m: f64::NEG_INFINITY,
            walkway_max_m: f64::INFINITY,
            walkway_axis: 1,
            walkway_auto: true,
        }
    }
    /// Fixed limits `[min, max]` m on `axis` (0 = x, 1 = y).
    pub fn fixed(min_m: f64, max_m: f64, axis: usize) -> Self {
        LabSettings { walkway_min_m: min_m, walkway_max_m: max_m, walkway_axis: axis, walkway_auto: false }
    }
    /// `y ∈ [-0.60, 1.50] m`, with `−∞`/`+∞` for a side without a limit.
    pub fn describe(&self) -> String {
        let axis = ["x", "y", "z"][self.walkway_axis.min(2)];
        let f = |v: f64| {
            if v.is_finite() {
                format!("{v:.2}")
            } else if v < 0.0 {
                "−∞".into()
            } else {
                "+∞".into()
            }
        };
        format!("{axis} ∈ [{}, {}] m", f(self.walkway_min_m), f(self.walkway_max_m))
    }
}

/// Names of the foot markers in the mocap files, and the sensor-cluster geometry.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MarkerNames {
    pub heel: String,
    pub first_metatarsal: Option<String>,
    pub fifth_metatarsal: Option<String>,
    pub second_metatarsal: Option<String>,
    /// Static trial only: a marker between the metatarsal heads, sets the FMV weights.
    pub between_metatarsals: Option<String>,
    /// A toe marker, for labs without metatarsal markers (gaitmap: `TOE`). When `first_metatarsal` or
    /// `fifth_metatarsal` is missing, the reference foot vector is heel → toe instead of heel → FMV
    /// (`mocap::foot_track`).
    pub toe: Option<String>,
    /// Markers fixed on the sensor case: name → position in the sensor frame S, mm.
    pub sensor_cluster: BTreeMap<String, [f64; 3]>,
}

/// One walking trial of a session, paths resolved against the manifest's folder.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSpec {
    pub name: String,
    pub condition: Condition,
    pub imu: PathBuf,
    pub mocap: Option<PathBuf>,
    /// Manual mocap–IMU clock offset override, s (mocap time = IMU time + offset).
    pub sync_offset_s: Option<f64>,
}

/// Calibration trials of a session.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CalibrationFiles {
    pub static_imu: Option<PathBuf>,
    pub static_mocap: Option<PathBuf>,
    pub dynamic_imu: Option<PathBuf>,
    /// Yaw of the sensor fixture relative to the foot, degrees (thesis α_offset, default 0).
    pub fixture_yaw_offset_deg: f64,
    /// Only this window of `static_imu` is the standing, s since its first sample (`[start, end]`);
    /// `None` = the whole file. Lets a walking file that starts with standing serve as the static trial.
    pub static_imu_window_s: Option<[f64; 2]>,
    /// Sensor origin in the foot frame F (heel ground-contact origin, x forward, y left, z up), m, as
    /// measured in the lab (`[calibration] sensor_position_in_foot_m`); used by the trajectory method's
    /// lever-arm correction (`trajectory.lever_arm_correction`).
    pub sensor_position_in_foot_m: Option<[f64; 3]>,
    /// Further static mocap trials, one after each attachment of the fixture to the shoe (thesis
    /// Experiment 1, §8.2.1, Table D.1), in the order recorded; empty when not recorded. Used for the
    /// sensor-to-foot yaw repeatability (not for calibration).
    pub attachment_mocap: Vec<PathBuf>,
}

/// Relative standard deviation of the sample interval of timestamps `time_s` (s), dimensionless: 0 for
/// a perfectly regular grid.
pub fn timing_jitter(time_s: &[f64]) -> f64 {
    if time_s.len() < 3 {
        return 0.0;
    }
    let dt: Vec<f64> = time_s.windows(2).map(|w| w[1] - w[0]).collect();
    let m = dt.iter().sum::<f64>() / dt.len() as f64;
    if m <= 0.0 {
        return 0.0;
    }
    let v = dt.iter().map(|d| (d - m).powi(2)).sum::<f64>() / dt.len() as f64;
    v.sqrt() / m
}

/// A participant's session: what `session.toml` describes, paths made absolute.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Session {
    /// The manifest file this came from.
    pub manifest_path: PathBuf,
    pub participant: String,
    /// Instrumented foot.
    pub side: Side,
    pub calibration: CalibrationFiles,
    pub markers: MarkerNames,
    pub lab: LabSettings,
    pub trials: Vec<TrialSpec>,
    /// How the session's IMU files are read when they are raw CSVs (manifest `[imu]`); `None` = detect
    /// the format from each file (DOT, MT Manager, the layout presets).
    pub imu_format: Option<csv_layout::ImuCsvFormat>,
    /// The sensor (Bluetooth address) to read from IMU files that hold several, a Movella DOT Server CSV
    /// (manifest `[imu] sensor`); `None` = the file's only sensor.
    pub imu_sensor: Option<String>,
    /// How the session's mocap files are read when they are generic marker CSVs (manifest `[mocap]`);
    /// `None` = detect the format from each file (Qualisys TSV, C3D).
    pub mocap_format: Option<csv_layout::MarkerCsvFormat>,
    /// Refuse mocap files cut short (a Qualisys TSV with fewer rows than `NO_OF_FRAMES`, a C3D whose data
    /// ends early or whose `POINT:UNITS` is unknown) instead of reading them with a warning: `--strict` on
    /// `analyze` and `validate`. Not a manifest key (`false` when loaded).
    pub strict: bool,
}

impl Session {
    pub fn trial(&self, name: &str) -> Option<&TrialSpec> {
        self.trials.iter().find(|t| t.name == name)
    }
    /// Folder holding the manifest.
    pub fn root(&self) -> PathBuf {
        self.manifest_path.parent().map(|p| p.to_path_buf()).unwrap_or_default()
    }
}

/// A folder whose sub-folders hold one `session.toml` each.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cohort {
    pub root: PathBuf,
    pub sessions: Vec<Session>,
}
