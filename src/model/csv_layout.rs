//! The column layouts of raw CSV files (plain data, no reading): units, the time source, the IMU and marker
//! layouts, the named presets of real files and the formats a session manifest gives (`[imu]`, `[mocap]`).
//! They sit in the model, below every stage, so the session model can hold them; `io::generic` reads files
//! with them (`ImuCsvFormat::read`, `MarkerCsvFormat::read`, `read_imu_csv`, `read_marker_csv`).

use crate::error::{Error, Result};
use crate::model::MarkerNames;
use serde::{Deserialize, Serialize};

/// Unit of the accelerometer columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum AccUnit {
    /// m/s² (specific force).
    #[default]
    Mps2,
    /// Multiples of standard gravity (9.80665 m/s²).
    G,
}

/// Unit of the gyroscope columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum GyrUnit {
    /// Degrees per second.
    #[default]
    Dps,
    /// Radians per second.
    Radps,
}

/// Unit of a time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum TimeUnit {
    #[default]
    S,
    Ms,
    Us,
}

impl TimeUnit {
    /// Seconds per unit.
    pub fn to_s(self) -> f64 {
        match self {
            TimeUnit::S => 1.0,
            TimeUnit::Ms => 1e-3,
            TimeUnit::Us => 1e-6,
        }
    }
}

/// Where the sample times come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum TimeSource {
    /// A time column (its name and unit). Times are made relative to the first sample.
    Column { name: String, unit: TimeUnit },
    /// No usable time column: sample `i` is at `i / rate_hz` s.
    Rate { rate_hz: f64 },
}

/// The column mapping of a raw IMU CSV file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuLayout {
    /// Number of header rows (1 or 2). With 2, columns are named `row1/row2`.
    #[serde(default = "one")]
    pub header_rows: usize,
    /// Field separator (default `,`).
    #[serde(default = "comma")]
    pub delimiter: char,
    pub time: TimeSource,
    /// Accelerometer x, y, z column names.
    pub acc: [String; 3],
    pub acc_unit: AccUnit,
    /// Gyroscope x, y, z column names.
    pub gyr: [String; 3],
    pub gyr_unit: GyrUnit,
    /// Optional magnetometer x, y, z column names (kept in the file's unit).
    #[serde(default)]
    pub mag: Option<[String; 3]>,
    /// Human-readable format name for `inspect` and the GUI.
    #[serde(default = "generic_name")]
    pub format_name: String,
}

fn one() -> usize {
    1
}
fn comma() -> char {
    ','
}
fn generic_name() -> String {
    "generic IMU CSV".into()
}

/// Named layouts of real files (see `tests/data/` and `docs/realdata.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Preset {
    /// gaitmap `example_data/imu_sample.csv`, the `left_sensor` columns (NilsPod, 204.8 Hz, m/s², deg/s).
    GaitmapLeft,
    /// gaitmap `example_data/imu_sample.csv`, the `right_sensor` columns.
    GaitmapRight,
    /// x-io Gait-Tracking `short_walk.csv` (NGIMU: `Time (s)`, gyro deg/s, acc g).
    Xio,
}

impl Preset {
    /// All presets with their CLI names.
    pub const ALL: [(Preset, &'static str); 3] =
        [(Preset::GaitmapLeft, "gaitmap-left"), (Preset::GaitmapRight, "gaitmap-right"), (Preset::Xio, "xio")];

    /// The preset called `name` (`gaitmap-left`, `gaitmap-right`, `xio`; case-insensitive, `x-io` too).
    pub fn from_name(name: &str) -> Result<Preset> {
        let n = name.trim().to_ascii_lowercase();
        let n = if n == "x-io" || n == "ngimu" { "xio".to_string() } else { n };
        Preset::ALL.iter().find(|(_, s)| *s == n).map(|(p, _)| *p).ok_or_else(|| {
            Error::Other(format!(
                "unknown IMU preset `{name}`; expected one of: {}",
                Preset::ALL.iter().map(|(_, s)| *s).collect::<Vec<_>>().join(", ")
            ))
        })
    }

    pub fn name(self) -> &'static str {
        Preset::ALL.iter().find(|(p, _)| *p == self).map(|(_, s)| *s).unwrap_or("")
    }

    /// The foot the preset's columns belong to, where the file says so.
    pub fn side(self) -> Option<crate::model::Side> {
        match self {
            Preset::GaitmapLeft => Some(crate::model::Side::Left),
            Preset::GaitmapRight => Some(crate::model::Side::Right),
            Preset::Xio => None,
        }
    }

    /// The column mapping.
    pub fn layout(self) -> ImuLayout {
        match self {
            Preset::GaitmapLeft | Preset::GaitmapRight => {
                let s = if self == Preset::GaitmapLeft { "left_sensor" } else { "right_sensor" };
                let c = |a: &str| format!("{s}/{a}");
                ImuLayout {
                    header_rows: 2,
                    delimiter: ',',
                    time: TimeSource::Rate { rate_hz: 204.8 },
                    acc: [c("acc_x"), c("acc_y"), c("acc_z")],
                    acc_unit: AccUnit::Mps2,
                    gyr: [c("gyr_x"), c("gyr_y"), c("gyr_z")],
                    gyr_unit: GyrUnit::Dps,
                    mag: None,
                    format_name: format!("gaitmap IMU CSV ({s})"),
                }
            }
            Preset::Xio => ImuLayout {
                header_rows: 1,
                delimiter: ',',
                time: TimeSource::Column { name: "Time (s)".into(), unit: TimeUnit::S },
                acc: ["Accelerometer X (g)".into(), "Accelerometer Y (g)".into(), "Accelerometer Z (g)".into()],
                acc_unit: AccUnit::G,
                gyr: ["Gyroscope X (deg/s)".into(), "Gyroscope Y (deg/s)".into(), "Gyroscope Z (deg/s)".into()],
                gyr_unit: GyrUnit::Dps,
                mag: None,
                format_name: "x-io NGIMU CSV".into(),
            },
        }
    }

    /// Marker layout and names of the mocap file that goes with the preset, if there is one
    /// (gaitmap: `mocap_sample.csv`, heel = `FCC`, toe = `TOE`, fifth metatarsal = `FM5`, no FM1).
    pub fn markers(self) -> Option<(MarkerLayout, MarkerNames)> {
        let p = match self {
            Preset::GaitmapLeft => "L_",
            Preset::GaitmapRight => "R_",
            Preset::Xio => return None,
        };
        let names = MarkerNames {
            heel: format!("{p}FCC"),
            toe: Some(format!("{p}TOE")),
            fifth_metatarsal: Some(format!("{p}FM5")),
            ..Default::default()
        };
        Some((MarkerLayout::gaitmap(), names))
    }
}

/// The layout of a marker CSV: header rows, unit, rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerLayout {
    /// Header rows: 2 = marker-name row + axis row (`x`/`y`/`z`), the gaitmap layout.
    pub header_rows: usize,
    /// Metres per file unit (mm → 0.001).
    pub unit_m: f64,
    /// Frame rate, Hz (the file has no time column).
    pub rate_hz: f64,
    #[serde(default = "comma")]
    pub delimiter: char,
}

impl MarkerLayout {
    /// gaitmap's `mocap_sample.csv`: two header rows (marker, axis), an index column, mm, 100 Hz.
    pub fn gaitmap() -> Self {
        MarkerLayout { header_rows: 2, unit_m: 0.001, rate_hz: 100.0, delimiter: ',' }
    }
}

/// How a session reads its raw IMU CSV files (manifest table `[imu]`): a named [`Preset`] or an explicit
/// [`ImuLayout`]. Applies to every IMU file of the session (trials and calibration trials).
#[derive(Debug, Clone, PartialEq)]
pub struct ImuCsvFormat {
    /// The preset it came from, if any (recorded in `metadata["preset"]`).
    pub preset: Option<Preset>,
    pub layout: ImuLayout,
}

/// How a session reads its mocap files when they are generic marker CSVs (manifest table `[mocap]`):
/// the layout (header rows, unit, frame rate) and an optional renaming of the file's marker names.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerCsvFormat {
    pub layout: MarkerLayout,
    /// `(name in the file, name used in [markers])` pairs, applied after reading ([`rename_markers`]).
    pub rename: Vec<(String, String)>,
}
