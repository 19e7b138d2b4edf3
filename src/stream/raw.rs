//! Raw IMUs in the stream (issue 17): recordings with accelerometer and gyroscope but no device
//! orientation (x-io, gaitmap, the generic CSV), oriented causally, one sample at a time, before the
//! streaming estimator.
//!
//! The batch ([`crate::orientation::signals_from_raw`]) orients such a file with the whole file at hand:
//! it resamples irregular timestamps at the file's mean rate, removes a gyroscope bias averaged over every
//! rest period of the file, and then runs either the 6D VQF (a forward filter) or the strapdown
//! integration with a tilt reset at every mid-stance (which spreads each stance's correction over the
//! stride before it). [`Resampler`] is the resampling as the samples come (at a rate given up front),
//! [`RawStream`] removes the bias (given up front) and runs the VQF sample by sample, or leaves the
//! orientation to the estimator's causal strapdown ([`super::StreamConfig::strapdown`]). With the batch's
//! rate and bias every sample and `q_LS` is the batch's (the same operations in the same order), so the
//! stream's strides equal `analyze`'s (`tests/stream_raw.rs`). What it needs up front and what stays
//! non-causal is in docs/streaming.md ("Raw IMUs").

use super::StreamSample;
use crate::orientation::bias::{BiasSettled, CausalGyroBias};
use crate::orientation::vqf::Vqf;
use crate::params::Params;
use nalgebra::Vector3;

/// Raw samples as they come, before the streaming estimator: the gyroscope bias given up front removed,
/// then either oriented here by the 6D VQF ([`RawStream::new`]: rest detection and rest bias estimation
/// on, motion bias estimation off, `orientation.vqf_tau_acc_s`), or left for the estimator's causal
/// strapdown ([`RawStream::strapdown`] with [`super::StreamConfig::strapdown`]).
#[derive(Debug, Clone)]
pub struct RawStream {
    vqf: Option<Vqf>,
    gyr_bias_radps: Vector3<f64>,
    /// The bias estimated here, causally ([`RawStream::with_causal_bias`]), instead of the given one.
    causal: Option<CausalGyroBias>,
}

impl RawStream {
    /// A 6D VQF stream at `rate_hz` (Hz, a regular grid) with the gyroscope bias `gyr_bias_radps` (rad/s,
    /// sensor frame S; the batch's value for a replayed file, or one from a standing period before the
    /// walk).
    pub fn new(rate_hz: f64, params: &Params, gyr_bias_radps: Vector3<f64>) -> Self {
        RawStream {
            vqf: Some(Vqf::new(1.0 / rate_hz, crate::orientation::vqf_params(params))),
            gyr_bias_radps,
            causal: None,
        }
    }

    /// For the estimator's strapdown ([`super::StreamConfig::with_strapdown`]): the bias `gyr_bias_radps`
    /// (rad/s, S) removed, `quat_ls` left as the identity (the estimator orients the samples itself).
    pub fn strapdown(gyr_bias_radps: Vector3<f64>) -> Self {
        RawStream { vqf: None, gyr_bias_radps, causal: None }
    }

    /// The same, with the gyroscope bias estimated here, causally, instead of the given one
    /// ([`CausalGyroBias`] at `rate_hz`, Hz, the samples' rate, with `params`' stance detector): each
    /// sample has the estimate after it removed, as `orientation.gyro_bias = "causal"` removes it in the
    /// batch; zero before it is first known ([`Self::bias_settled`]).
    pub fn with_causal_bias(mut self, rate_hz: f64, params: &Params) -> Self {
        self.causal = Some(CausalGyroBias::new(rate_hz, params));
        self.gyr_bias_radps = Vector3::zeros();
        self
    }

    /// The causal bias estimator, when [`Self::with_causal_bias`] made one.
    pub fn causal_bias(&self) -> Option<&CausalGyroBias> {
        self.causal.as_ref()
    }

    /// When the causal bias was first known (`None`: not yet, or the bias was given).
    pub fn bias_settled(&self) -> Option<&BiasSettled> {
        self.causal.as_ref()?.settled()
    }

    /// The stream sample of one raw sample: specific force `acc_s_mps2` (m/s², S), angular rate
    /// `gyr_s_radps` (rad/s, S, bias not removed), with `q_LS` from the filter after this sample (the
    /// identity for the strapdown).
    pub fn sample(
        &mut self,
        time_s: f64,
        acc_s_mps2: Vector3<f64>,
        gyr_s_radps: Vector3<f64>,
        valid: bool,
        missing_before: u64,
    ) -> StreamSample {
        if let Some(c) = &mut self.causal {
            self.gyr_bias_radps = c.update(time_s, &acc_s_mps2, &gyr_s_radps, valid);
        }
        let gyr = gyr_s_radps - self.gyr_bias_radps;
        let quat_ls = match &mut self.vqf {
            Some(v) => {
                v.update(&gyr, &acc_s_mps2);
                v.quat_6d()
            }
            None => nalgebra::UnitQuaternion::identity(),
        };
        StreamSample { time_s, acc_s_mps2, gyr_s_radps: gyr, quat_ls, valid, missing_before }
    }

    /// The VQF's gyroscope bias estimate now (on top of the given one), rad/s, S; `None` for the strapdown.
    pub fn filter_bias_radps(&self) -> Option<Vector3<f64>> {
        self.vqf.as_ref().map(|v| v.bias_radps())
    }
}

/// One sample of the regular grid a [`Resampler`] makes: time (s, `k / rate_hz`), specific force (m/s²,
/// S), angular rate (rad/s, S, bias not removed), validity, and the samples the batch counts as lost
/// right before it (an input interval longer than two grid periods).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSample {
    pub time_s: f64,
    pub acc_s_mps2: Vector3<f64>,
    pub gyr_s_radps: Vector3<f64>,
    pub valid: bool,
    pub missing_before: u64,
}

/// An input sample kept for the interval means: time (s), the two channels, and their cumulative
/// trapezoidal integrals from the first sample.
#[derive(Debug, Clone, Copy)]
struct Held {
    t: f64,
    acc: Vector3<f64>,
    gyr: Vector3<f64>,
    c_acc: Vector3<f64>,
    c_gyr: Vector3<f64>,
}

/// Irregular raw samples (x-io) onto a regular grid as they come, with the batch's resampling
/// ([`crate::signal::resample::resample_recording`]: the mean of the linear interpolant over
/// `[t_k − T/2, t_k + T/2]`, `t_k = k·T`, from the cumulative trapezoidal integral; validity and the
/// lost samples of intervals longer than `2T` as it marks them), at a rate **given up front**. Grid
/// sample `k` is given as soon as an input sample later than `t_k + T/2` has arrived (a latency of
/// `T/2` plus one input interval), and equals the batch's to the last bit when the rate is the same
/// (`tests/stream_raw.rs`). The batch's rate for an irregular file is the whole file's mean rate, which
/// no stream knows at its start: a replay is given it (`fpalab stream` does), a live stream the device's
/// rate or `orientation.resample_hz` (which the batch then uses too). Input times must not decrease.
#[derive(Debug, Clone)]
pub struct Resampler {
    rate_hz: f64,
    period_s: f64,
    /// Input samples from the older of the two cursors on.
    held: std::collections::VecDeque<Held>,
    /// Input index of `held[0]`; input samples so far.
    first: usize,
    n_in: usize,
    t0: f64,
    /// Cursors (input indices) of the window's two ends, as the batch's.
    j_lo: usize,
    j_hi: usize,
    /// The next grid sample to give.
    next_k: usize,
    /// Grid ranges `lo..=hi` made invalid by invalid input samples, in order.
    invalid: std::collections::VecDeque<(usize, usize)>,
    /// Lost samples after grid sample `before` (`(before, missing)`, in order, one per `before`).
    gaps: std::collections::VecDeque<(usize, u64)>,
    /// Packets lost before the next input sample ([`Resampler::lost_before`]): the times either side, s.
    lost: Option<(f64, f64)>,
}

impl Resampler {
    /// A resampler onto `rate_hz` (Hz, > 0). Every buffer grows only to the samples of one grid period
    /// and a few pending gaps.
    pub fn new(rate_hz: f64) -> Self {
        Resampler {
            rate_hz,
            period_s: 1.0 / rate_hz,
            held: std::collections::VecDeque::with_capacity(64),
            first: 0,
            n_in: 0,
            t0: 0.0,
            j_lo: 0,
            j_hi: 0,
            next_k: 0,
            invalid: std::collections::VecDeque::with_capacity(8),
            gaps: std::collections::VecDeque::with_capacity(8),
            lost: None,
        }
    }

    /// Packets were lost before the next input sample (the device's packet counter says so), between the
    /// samples at `t_before_s` and `t_after_s` (s): marked on the grid as the batch marks a recording's
    /// gaps, unless the interval itself is longer than two periods (then that mark counts, as in the batch).
    pub fn lost_before(&mut self, t_before_s: f64, t_after_s: f64) {
        self.lost = Some((t_before_s, t_after_s));
    }

    /// Push one input sample (time s, specific force m/s², angular rate rad/s, validity); the grid
    /// samples it completes are appended to `out`.
    pub fn push(&mut self, t: f64, acc: Vector3<f64>, gyr: Vector3<f64>, valid: bool, out: &mut Vec<GridSample>) {
        let rate = self.rate_hz;
        let s = match self.held.back() {
            None => {
                self.t0 = t;
                Held { t, acc, gyr, c_acc: Vector3::zeros(), c_gyr: Vector3::zeros() }
            }
            Some(p) => {
                let h = t - p.t;
                if h > 2.0 * self.period_s {
                    let before = (p.t * rate).floor() as usize;
                    if self.gaps.back().is_none_or(|g| g.0 != before) {
                        self.gaps.push_back((before, ((h * rate).round() as u64).saturating_sub(1)));
                    }
                }
                if let Some((t0, t1)) = self.lost.take() {
                    let before = (t0 * rate).floor() as usize;
                    if self.gaps.back().is_none_or(|g| g.0 != before) {
                        self.gaps.push_back((before, (((t1 - t0) * rate).round() as u64).saturating_sub(1)));
                    }
                }
                Held {
                    t,
                    acc,
                    gyr,
                    c_acc: p.c_acc + (p.acc + acc) * (0.5 * h),
                    c_gyr: p.c_gyr + (p.gyr + gyr) * (0.5 * h),
                }
            }
        };
        self.held.push_back(s);
        self.n_in += 1;
        if !valid {
            let lo = ((t * rate) - 0.5).ceil().max(0.0) as usize;
            let hi = ((t * rate) + 0.5).floor().max(0.0) as usize;
            self.invalid.push_back((lo, hi));
        }
        while self.n_in >= 2 && self.grid_time(self.next_k) + 0.5 * self.period_s < t {
            let g = self.grid(self.next_k, t);
            out.push(g);
            self.next_k += 1;
        }
        let keep = self.j_lo.min(self.j_hi);
        while self.first < keep && self.held.len() > 2 {
            self.held.pop_front();
            self.first += 1;
        }
    }

    /// The input ended: the grid samples up to its last time (the batch's grid `0, T, …` up to it).
    pub fn finish(&mut self, out: &mut Vec<GridSample>) {
        let Some(last) = self.held.back() else { return };
        let t1 = last.t;
        if self.n_in < 2 {
            return;
        }
        let n = (t1 * self.rate_hz + 1e-9).floor() as usize + 1;
        while self.next_k < n {
            let g = self.grid(self.next_k, t1);
            out.push(g);
            self.next_k += 1;
        }
    }

    fn grid_time(&self, k: usize) -> f64 {
        k as f64 / self.rate_hz
    }

    fn at(&self, j: usize) -> &Held {
        &self.held[j - self.first]
    }

    /// Grid sample `k`, the input known up to time `t1` (its last sample's).
    fn grid(&mut self, k: usize, t1: f64) -> GridSample {
        let g = self.grid_time(k);
        let lo = (g - 0.5 * self.period_s).clamp(self.t0, t1);
        let hi = (g + 0.5 * self.period_s).clamp(self.t0, t1);
        let (acc, gyr) = if hi - lo <= 1e-12 * self.period_s.max(1e-12) {
            // Degenerate window (the recording shorter than a fraction of T): the nearest sample.
            let j = (self.first..self.first + self.held.len()).find(|&j| self.at(j).t >= g).unwrap_or(self.n_in - 1);
            (self.at(j).acc, self.at(j).gyr)
        } else {
            let mut j = self.j_lo;
            let (a_acc, a_gyr) = self.integral_at(&mut j, lo);
            self.j_lo = j;
            let mut j = self.j_hi;
            let (b_acc, b_gyr) = self.integral_at(&mut j, hi);
            self.j_hi = j;
            ((b_acc - a_acc) / (hi - lo), (b_gyr - a_gyr) / (hi - lo))
        };
        let valid = {
            while self.invalid.front().is_some_and(|r| r.1 < k) {
                self.invalid.pop_front();
            }
            !self.invalid.iter().any(|&(a, b)| a <= k && k <= b)
        };
        let mut missing_before = 0;
        while let Some(&(before, m)) = self.gaps.front() {
            if before + 1 > k {
                break;
            }
            self.gaps.pop_front();
            if before + 1 == k {
                missing_before = m;
            }
        }
        GridSample { time_s: g, acc_s_mps2: acc, gyr_s_radps: gyr, valid, missing_before }
    }

    /// The integral of the linear interpolant from the first sample to `t` (both channels), with a cursor
    /// `j` that only moves forward: the batch's `integral_at`, the same operations in the same order.
    fn integral_at(&self, j: &mut usize, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let n = self.n_in;
        if t <= self.t0 {
            return (Vector3::zeros(), Vector3::zeros());
        }
        let last = self.at(n - 1);
        if t >= last.t {
            return (last.c_acc, last.c_gyr);
        }
        while *j + 1 < n - 1 && self.at(*j + 1).t <= t {
            *j += 1;
        }
        let (p, q) = (self.at(*j), self.at(*j + 1));
        let h = q.t - p.t;
        let u = t - p.t;
        if h <= 0.0 {
            return (p.c_acc, p.c_gyr);
        }
        let f = |c: Vector3<f64>, x0: Vector3<f64>, x1: Vector3<f64>| c + x0 * u + (x1 - x0) * (u * u / (2.0 * h));
        (f(p.c_acc, p.acc, q.acc), f(p.c_gyr, p.gyr, q.gyr))
    }
}
