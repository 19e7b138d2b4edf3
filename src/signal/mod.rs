//! Signal processing shared by the estimator and the validation: deriving inertial signals from a
//! recording, Hanning smoothing, moving variance, (issue 5) Butterworth filtering, (issue 7) resampling.

pub mod filter;
pub mod inertial;
pub mod resample;
pub mod window;

pub use inertial::InertialSignals;
