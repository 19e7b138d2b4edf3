//! # fpalab — Foot Progression Angle from a single foot-worn IMU
//!
//! The pipeline, one module a stage (see `ARCHITECTURE.md`):
//!
//! | stage | module |
//! |---|---|
//! | read vendor files and the session manifest | [`io`] |
//! | the shared data structs | [`model`] |
//! | every tunable number | [`params`] |
//! | signals from increments, windows, filters | [`signal`] |
//! | mid-stance detection | [`stance`] |
//! | the same estimator, causal and incremental (real time) | [`stream`] |
//! | sensor-to-foot calibration | [`calibration`] |
//! | stride FPA by PDP and trajectory | [`estimate`] |
//! | load a session and run a trial end to end | [`analysis`] |
//! | FPA from markers | [`mocap`] |
//! | orientation from raw acc + gyro (strapdown, VQF) | [`orientation`] |
//! | sync, turn exclusion, statistics, drift | [`validate`] |
//! | gait and sensor simulator with ground truth | [`simulate`] |
//! | CSV and text outputs | [`export`] |
//! | reviewer exclusions (`review.toml`) | [`review`] |
//! | publication figures (SVG/PNG) | [`figures`] |
//! | the workbench core: state, commands, effects (shared by `gui` and `tui`) | [`workbench`] |
//!
//! The library never imports egui; the desktop app lives in `gui` behind the `gui` feature.

pub mod analysis;
pub mod calibration;
pub mod error;
pub mod estimate;
pub mod export;
pub mod figures;
pub mod io;
pub mod mocap;
pub mod model;
pub mod orientation;
pub mod params;
pub mod review;
pub mod signal;
pub mod simulate;
pub mod stance;
pub mod stream;
pub mod validate;
pub mod workbench;

#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "gui")]
pub mod gui;
#[cfg(feature = "tui")]
pub mod tui;

pub use error::{Error, Result};
pub use params::Params;
