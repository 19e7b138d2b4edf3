//! C3D marker trajectories.

use crate::error::{Error, Result};
use crate::model::MocapRecording;
use std::path::Path;

/// Format name shown to users.
pub const FORMAT: &str = "C3D";

/// Whether the bytes start like a C3D file (parameter block pointer, key byte 0x50).
pub fn looks_like_c3d(bytes: &[u8]) -> bool {
    bytes.len() >= 512 && bytes[1] == 0x50 && bytes[0] >= 2
}

/// Parse C3D bytes.
pub fn parse(path: &Path, _bytes: &[u8]) -> Result<MocapRecording> {
    Err(Error::file(path, "C3D reading is being implemented"))
}
