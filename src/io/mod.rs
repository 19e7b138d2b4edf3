//! Readers for the files labs bring (reading only): Movella DOT CSV, Movella DOT Server CSV (several
//! sensors in one file), Xsens MT Manager text, Qualisys TSV, C3D, and the `session.toml` manifest.
//!
//! Entry points: [`read_imu`] and [`read_mocap`] detect the format from the content; [`load_path`] opens a
//! manifest, a session folder, a cohort folder or a single IMU file. Every error names the file, the line and
//! the column ([`crate::Error::Parse`]) and says what was expected; no reader panics on input.

pub(crate) mod blocks;
pub mod c3d;
pub mod dot;
pub mod dot_server;
pub mod manifest;
pub mod mtmanager;
pub mod qtm;
pub(crate) mod text;
pub(crate) mod xsens;

pub use manifest::{load_cohort, load_session};
pub use xsens::{MATRIX_ORTHONORMAL_TOLERANCE, QUAT_NORM_TOLERANCE, RATE_MISMATCH_FRACTION};

use crate::error::{Error, Result};
use crate::model::{Cohort, ImuRecording, MocapRecording, Session};
use std::path::Path;

/// IMU file formats fpalab reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImuFormat {
    /// Movella DOT CSV (app or SDK export).
    Dot,
    /// Movella DOT Server CSV (several sensors interleaved, `Timestamp,Address,…`).
    DotServer,
    /// Xsens MT Manager `.txt` export.
    MtManager,
}

/// Mocap file formats fpalab reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MocapFormat {
    /// Qualisys Track Manager TSV.
    Qtm,
    /// C3D (Intel, DEC or SGI/MIPS processor formats, integer or float storage).
    C3d,
}

/// Detect the IMU format from the file's first lines. `None` when neither a DOT nor an MT Manager header
/// row is found.
pub fn detect_imu_format(bytes: &[u8]) -> Option<ImuFormat> {
    let head = &bytes[..bytes.len().min(1 << 16)];
    let text = String::from_utf8_lossy(head);
    for line in text.lines().take(80) {
        let l = line.trim_start_matches('\u{feff}').trim();
        if l.is_empty() {
            continue;
        }
        if l.starts_with("//") {
            return Some(ImuFormat::MtManager);
        }
        if dot_server::is_header_line(l) {
            return Some(ImuFormat::DotServer);
        }
        if dot::is_header_line(l) {
            return Some(if l.contains('\t') && !l.contains(',') { ImuFormat::MtManager } else { ImuFormat::Dot });
        }
    }
    None
}

/// Detect the mocap format: C3D by its header (parameter-block pointer and the `0x50` key), else QTM TSV.
pub fn detect_mocap_format(bytes: &[u8]) -> Option<MocapFormat> {
    if c3d::looks_like_c3d(bytes) {
        return Some(MocapFormat::C3d);
    }
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(1 << 16)]);
    if qtm::looks_like_qtm(&head) || head.lines().next().is_some_and(|l| l.contains('\t')) {
        return Some(MocapFormat::Qtm);
    }
    None
}

/// Read an IMU file (Movella DOT CSV or Xsens MT Manager text), detecting its format from its content.
/// Everything is in SI units and the frames documented on [`ImuRecording`].
///
/// A raw IMU CSV that is no vendor format but matches a layout preset (`generic::detect_preset`: gaitmap,
/// x-io) is read with that preset; a gaitmap file holding both feet gives the right sensor (the preset
/// name is in `metadata["preset"]`; use `generic::read_with_preset` for the other foot).
pub fn read_imu(path: &Path) -> Result<ImuRecording> {
    read_imu_sensor(path, None)
}

/// As [`read_imu`], picking one sensor of a file that holds several (a Movella DOT Server CSV) by its
/// address (`--sensor`, `[imu] sensor` in session.toml). A file with several sensors needs one; naming a
/// sensor for a file of any other format (one device per file) is an error.
pub fn read_imu_sensor(path: &Path, sensor: Option<&str>) -> Result<ImuRecording> {
    // The format from the first 64 KiB; a DOT CSV is then read in blocks ([`dot::read`]).
    let format = detect_imu_format(&read_head(path, 1 << 16)?);
    if format == Some(ImuFormat::Dot) && sensor.is_none() {
        return dot::read(path);
    }
    let bytes = read_bytes(path)?;
    if c3d::looks_like_c3d(&bytes) && sensor.is_none() {
        // An IMU exported to a C3D file's analog channels (Vicon Blue Trident through Nexus).
        return c3d::parse_imu(path, &bytes);
    }
    if detect_imu_format(&bytes) == Some(ImuFormat::DotServer) {
        return dot_server::parse(path, &bytes, sensor);
    }
    if let Some(s) = sensor {
        return Err(Error::file(
            path,
            format!(
                "sensor `{s}` was asked for, but this is not a Movella DOT Server CSV (the one format that holds \
                 several sensors in a file); remove --sensor / `[imu] sensor`"
            ),
        ));
    }
    if detect_imu_format(&bytes).is_none() {
        let preset = generic::detect_preset(path, None)
            .or_else(|| generic::detect_preset(path, Some(crate::model::Side::Right)));
        if let Some(p) = preset {
            return generic::read_with_preset(path, p);
        }
    }
    parse_imu(path, &bytes)
}

/// Parse IMU file bytes (format detected); `path` is used in messages.
pub fn parse_imu(path: &Path, bytes: &[u8]) -> Result<ImuRecording> {
    if c3d::looks_like_c3d(bytes) {
        return c3d::parse_imu(path, bytes);
    }
    match detect_imu_format(bytes) {
        Some(ImuFormat::Dot) => dot::parse(path, bytes),
        Some(ImuFormat::DotServer) => dot_server::parse(path, bytes, None),
        Some(ImuFormat::MtManager) => mtmanager::parse(path, bytes),
        None => {
            // Let the DOT reader word the error (empty file, no header row, …).
            dot::parse(path, bytes).and(Err(Error::parse(path, 1, 1, "not a recognised IMU file")))
        }
    }
}

/// Read a mocap file (Qualisys TSV or C3D), detecting its format from its content. Positions in metres,
/// lab frame; missing samples are `None`.
pub fn read_mocap(path: &Path) -> Result<MocapRecording> {
    read_mocap_with(path, false)
}

/// As [`read_mocap`]; with `strict`, a file cut short (a Qualisys TSV with fewer rows than `NO_OF_FRAMES`, a
/// C3D whose data ends before its last frame) or a C3D with unknown `POINT:UNITS` is an error instead of
/// being read with a `warning.*` metadata entry.
pub fn read_mocap_with(path: &Path, strict: bool) -> Result<MocapRecording> {
    // The format from the first 64 KiB; a Qualisys TSV is then read in blocks ([`qtm::read_with_options`]).
    let head = read_head(path, 1 << 16)?;
    if detect_mocap_format(&head) == Some(MocapFormat::Qtm) {
        return qtm::read_with_options(path, &qtm::QtmOptions { strict, ..Default::default() });
    }
    let bytes = read_bytes(path)?;
    parse_mocap_with(path, &bytes, strict)
}

/// Parse mocap file bytes (format detected); `path` is used in messages.
pub fn parse_mocap(path: &Path, bytes: &[u8]) -> Result<MocapRecording> {
    parse_mocap_with(path, bytes, false)
}

/// As [`parse_mocap`], refusing files cut short with `strict` (see [`read_mocap_with`]).
pub fn parse_mocap_with(path: &Path, bytes: &[u8], strict: bool) -> Result<MocapRecording> {
    match detect_mocap_format(bytes) {
        Some(MocapFormat::C3d) => c3d::parse_with(path, bytes, &c3d::C3dOptions { strict }),
        Some(MocapFormat::Qtm) => qtm::parse(path, bytes, &qtm::QtmOptions { strict, ..Default::default() }),
        None => {
            if bytes.iter().all(|b| b.is_ascii_whitespace()) {
                return Err(Error::parse(path, 1, 1, "the file is empty: expected a Qualisys TSV or C3D file"));
            }
            Err(Error::parse(path, 1, 1, "not a recognised mocap file: expected a Qualisys TSV export or a C3D file"))
        }
    }
}

/// The readers' warnings about a file (the `warning.*` metadata entries: cut short, clipping, units, a rate
/// that disagrees with the header), as sentences naming the file, for CLI summaries and output headers.
pub fn reader_warnings(
    source: &crate::model::SourceInfo,
    metadata: &std::collections::BTreeMap<String, String>,
) -> Vec<String> {
    let name = source.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    metadata.iter().filter_map(|(k, v)| k.strip_prefix("warning.").map(|what| format!("{name}: {what}: {v}"))).collect()
}

/// The first `n` bytes of a file (all of a shorter one).
fn read_head(path: &Path, n: u64) -> Result<Vec<u8>> {
    use std::io::Read;
    if path.is_dir() {
        return Err(Error::file(path, "is a folder, expected a file"));
    }
    let f = std::fs::File::open(path).map_err(|e| Error::file(path, format!("cannot read the file: {e}")))?;
    let mut head = Vec::new();
    f.take(n).read_to_end(&mut head).map_err(|e| Error::file(path, format!("cannot read the file: {e}")))?;
    Ok(head)
}

fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    if path.is_dir() {
        return Err(Error::file(path, "is a folder, expected a file"));
    }
    std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read the file: {e}")))
}

/// What a path given on the command line or in the GUI holds.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // made once per user action; boxing would only make matching clumsier
pub enum Loaded {
    /// A `session.toml`, or a folder holding one.
    Session(Session),
    /// A folder whose sub-folders hold one `session.toml` each.
    Cohort(Cohort),
    /// A single IMU file without a manifest (the side comes from the command line).
    ImuFile(ImuRecording),
}

/// Open a manifest, a session folder, a cohort folder or a single IMU file.
pub fn load_path(path: &Path) -> Result<Loaded> {
    if !path.exists() {
        return Err(Error::file(path, "does not exist"));
    }
    if path.is_dir() {
        let manifest = path.join(manifest::MANIFEST_NAME);
        if manifest.is_file() {
            return load_session(&manifest).map(Loaded::Session);
        }
        return load_cohort(path).map(Loaded::Cohort);
    }
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        return load_session(path).map(Loaded::Session);
    }
    read_imu(path).map(Loaded::ImuFile)
}
pub mod generic;
