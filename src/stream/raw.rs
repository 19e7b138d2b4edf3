//! Raw IMUs in the stream (issue 17): recordings with accelerometer and gyroscope but no device
//! orientation (x-io, gaitmap, the generic CSV), oriented causally, one sample at a time, before the
//! streaming estimator.
//!
//! The batch ([`crate::orientation::signals_from_raw`]) orients such a file with the whole file at hand:
//! it resamples irregular timestamps at the file's mean rate, removes a gyroscope bias averaged over every
//! rest period of the file, and then runs either the 6D VQF (a forward filter) or the strapdown
//! integration with a tilt reset at every mid-stance (which spreads each stance's correction over the
//! stride before it). [`RawStream`] is the VQF path sample by sample: with the same bias, given up front,
//! every `q_LS` it gives is the batch's (the same filter updates in the same order), so the stream's
//! strides equal `analyze`'s with `orientation.source = "vqf"` (`tests/stream_raw.rs`). What it needs up
//! front and what stays non-causal is in docs/streaming.md ("Raw IMUs").

use super::StreamSample;
use crate::orientation::vqf::Vqf;
use crate::params::Params;
use nalgebra::Vector3;

/// Orients raw samples as they come: 6D VQF (rest detection and rest bias estimation on, motion bias
/// estimation off, `orientation.vqf_tau_acc_s`), after removing a gyroscope bias given up front.
#[derive(Debug, Clone)]
pub struct RawStream {
    vqf: Vqf,
    gyr_bias_radps: Vector3<f64>,
}

impl RawStream {
    /// A stream at `rate_hz` (Hz, a regular grid) with the gyroscope bias `gyr_bias_radps` (rad/s, sensor
    /// frame S; the batch's value for a replayed file, or one from a standing period before the walk).
    pub fn new(rate_hz: f64, params: &Params, gyr_bias_radps: Vector3<f64>) -> Self {
        RawStream { vqf: Vqf::new(1.0 / rate_hz, crate::orientation::vqf_params(params)), gyr_bias_radps }
    }

    /// The stream sample of one raw sample: specific force `acc_s_mps2` (m/s², S), angular rate
    /// `gyr_s_radps` (rad/s, S, bias not removed), with `q_LS` from the filter after this sample.
    pub fn sample(
        &mut self,
        time_s: f64,
        acc_s_mps2: Vector3<f64>,
        gyr_s_radps: Vector3<f64>,
        valid: bool,
        missing_before: u64,
    ) -> StreamSample {
        let gyr = gyr_s_radps - self.gyr_bias_radps;
        self.vqf.update(&gyr, &acc_s_mps2);
        StreamSample { time_s, acc_s_mps2, gyr_s_radps: gyr, quat_ls: self.vqf.quat_6d(), valid, missing_before }
    }

    /// The filter's gyroscope bias estimate now (on top of the given one), rad/s, S.
    pub fn filter_bias_radps(&self) -> Vector3<f64> {
        self.vqf.bias_radps()
    }
}
