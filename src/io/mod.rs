//! Readers for the files labs bring (reading only): Movella DOT CSV, Xsens MT Manager text,
//! Qualisys TSV, C3D, and the `session.toml` manifest.

use crate::error::{Error, Result};
use crate::model::{ImuRecording, MocapRecording};
use std::path::Path;

/// Read an IMU file, detecting its format from its content.
pub fn read_imu(path: &Path) -> Result<ImuRecording> {
    Err(Error::file(path, "IMU reader not implemented yet"))
}

/// Read a mocap file (Qualisys TSV or C3D), detecting its format.
pub fn read_mocap(path: &Path) -> Result<MocapRecording> {
    Err(Error::file(path, "mocap reader not implemented yet"))
}
