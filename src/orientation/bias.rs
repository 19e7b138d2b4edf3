//! The gyroscope bias estimated causally (issue 17): at each sample from the samples up to it, as a live
//! device has them (`orientation.gyro_bias = "causal"`).
//!
//! The whole-file estimate ([`super::rest_gyro_bias`], else [`super::still_gyro_bias`]) averages the
//! angular rate over every rest of the recording, or over its longest still period. [`CausalGyroBias`]
//! does the same with what has been seen so far:
//! - **rests** by VQF's own rest detection ([`super::vqf::RestDetector`], reference thresholds, on the
//!   rate with no bias removed; it looks back only): once at least 1 s of samples has been flagged at rest
//!   (VQF flags a rest after 1.5 s of standing, so after about 2.5 s of standing) the bias is the mean rate
//!   over every sample flagged so far, updated with each new rest sample;
//! - else **still periods** of the stance detector ([`crate::stance::is_still`] on the trailing mean of a
//!   and ω over `stance.signal_mean_s`, as the detector looks at them, and the centred local
//!   variance, runs as [`crate::stance::RunTracker`] makes them: a sample's stillness is known
//!   `stance.acc_var_half_window_s` after it): the mean rate over the longest still period of ≥ 1 s whose
//!   mean rate is below 3 °/s seen so far (the whole-file fallback's rule), counted while it lasts (from
//!   its first second on, over its samples so far).
//!
//! Before either, the bias is **zero** (not known): [`CausalGyroBias::settled`] says when it first was,
//! from what. The estimate at a sample uses that sample and the ones before it only, so removing it
//! sample by sample in the batch and in the stream gives the same numbers (`tests/stream_bias.rs`).
//! Bounded memory: a ring of `2·half + 2` samples for the local variance, allocated in [`CausalGyroBias::new`].

use super::vqf::{RestDetector, VqfParams};
use crate::params::{Params, StanceParams};
use crate::signal::window::MovingVariance;
use crate::stance::RunTracker;
use nalgebra::Vector3;

/// Seconds of samples flagged at rest before the rest mean counts (the whole-file estimate's minimum).
pub const MIN_REST_S: f64 = 1.0;

/// Where a bias estimate comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BiasFrom {
    /// The mean over the samples VQF's rest detection flagged.
    Rest,
    /// The mean over the longest still period of the stance detector.
    StillPeriod,
}

impl BiasFrom {
    pub fn as_str(self) -> &'static str {
        match self {
            BiasFrom::Rest => "VQF rest detection",
            BiasFrom::StillPeriod => "the longest still period",
        }
    }
}

/// When the causal bias was first known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiasSettled {
    /// The sample (0-based, of the rate the estimator runs at) after which it was first known, and its time, s.
    pub sample: usize,
    pub time_s: f64,
    /// From what.
    pub from: BiasFrom,
    /// Its value then, rad/s, S.
    pub bias_radps: Vector3<f64>,
}

/// The causal gyroscope-bias estimator (module docs), one sample at a time.
#[derive(Debug, Clone)]
pub struct CausalGyroBias {
    rest: RestDetector,
    rest_sum: Vector3<f64>,
    rest_n: usize,
    min_rest_n: usize,
    stance: StanceParams,
    half: usize,
    min_stance: usize,
    merge_gap: usize,
    min_still_n: usize,
    /// Samples in the stance detector's trailing mean (`stance.signal_mean_s`, ≥ 1).
    signal_mean: usize,
    mv: MovingVariance,
    runs: RunTracker,
    /// The last `ring` samples' a (m/s²), rate (rad/s), validity, and the norms of their trailing means
    /// (‖a‖ m/s², ‖ω‖ °/s: what the stance detector tests), by sample index mod `ring`.
    ring: usize,
    acc: Vec<Vector3<f64>>,
    acc_norm: Vec<f64>,
    gyr: Vec<Vector3<f64>>,
    gyr_norm_dps: Vec<f64>,
    valid: Vec<bool>,
    n: usize,
    /// Sum of the rate over the still run in progress.
    run_sum: Vector3<f64>,
    /// The longest qualifying still period so far: its length (samples) and mean rate.
    best: Option<(usize, Vector3<f64>)>,
    bias: Vector3<f64>,
    from: Option<BiasFrom>,
    settled: Option<BiasSettled>,
}

impl CausalGyroBias {
    /// An estimator for samples at `rate_hz` (Hz, > 0) with `params`' stance detector.
    pub fn new(rate_hz: f64, params: &Params) -> Self {
        let vp = VqfParams { motion_bias_est: false, ..Default::default() };
        let c = params.samples(rate_hz);
        let half = c.acc_var_half_window;
        let signal_mean = c.signal_mean.max(1);
        let ring = (2 * half + 2).max(signal_mean + 1);
        CausalGyroBias {
            rest: RestDetector::new(1.0 / rate_hz, &vp),
            rest_sum: Vector3::zeros(),
            rest_n: 0,
            min_rest_n: (MIN_REST_S * rate_hz).ceil() as usize,
            stance: params.stance.clone(),
            half,
            min_stance: c.min_stance,
            merge_gap: c.merge_gap,
            min_still_n: rate_hz.ceil() as usize,
            signal_mean,
            mv: MovingVariance::default(),
            runs: RunTracker::default(),
            ring,
            acc: vec![Vector3::zeros(); ring],
            acc_norm: vec![0.0; ring],
            gyr: vec![Vector3::zeros(); ring],
            gyr_norm_dps: vec![0.0; ring],
            valid: vec![true; ring],
            n: 0,
            run_sum: Vector3::zeros(),
            best: None,
            bias: Vector3::zeros(),
            from: None,
            settled: None,
        }
    }

    /// Feed one sample (time s, specific force m/s² S, angular rate rad/s S with no bias removed,
    /// validity); returns the bias estimate after it, rad/s, S (zero before [`Self::settled`]).
    pub fn update(&mut self, time_s: f64, acc: &Vector3<f64>, gyr: &Vector3<f64>, valid: bool) -> Vector3<f64> {
        let i = self.n;
        self.n += 1;
        let r = i % self.ring;
        self.acc[r] = *acc;
        self.gyr[r] = *gyr;
        self.valid[r] = valid;
        if self.signal_mean <= 1 {
            self.acc_norm[r] = acc.norm();
            self.gyr_norm_dps[r] = gyr.norm().to_degrees();
        } else {
            // The stance detector's trailing mean (oldest first, as `stance::detect_into` sums it).
            let ring = self.ring;
            let from = (i + 1).saturating_sub(self.signal_mean);
            let acc_mean = crate::stance::trailing_mean((from..=i).map(|k| &self.acc[k % ring]));
            let gyr_mean = crate::stance::trailing_mean((from..=i).map(|k| &self.gyr[k % ring]));
            self.acc_norm[r] = acc_mean.norm();
            self.gyr_norm_dps[r] = gyr_mean.norm().to_degrees();
        }
        self.rest.update(gyr, acc);
        if self.rest.detected() {
            self.rest_sum += gyr;
            self.rest_n += 1;
        }
        if self.rest_n >= self.min_rest_n {
            self.bias = self.rest_sum / self.rest_n as f64;
            self.from = Some(BiasFrom::Rest);
        } else {
            while self.mv.next_index() + self.half < self.n {
                self.still_next();
            }
        }
        if self.settled.is_none() {
            if let Some(from) = self.from {
                self.settled = Some(BiasSettled { sample: i, time_s, from, bias_radps: self.bias });
            }
        }
        self.bias
    }

    /// The stillness of the next sample whose variance window has arrived; the still period in progress
    /// becomes the estimate once it is the longest qualifying one so far (and no rest counts yet).
    fn still_next(&mut self) {
        let j = self.mv.next_index();
        let (ring, norms) = (self.ring, &self.acc_norm);
        let var = self.mv.step(|k| norms[k % ring], usize::MAX, self.half);
        let r = j % ring;
        let g = self.gyr[r];
        let still = crate::stance::is_still(self.valid[r], norms[r], var, self.gyr_norm_dps[r], &self.stance);
        let running = self.runs.current_start().is_some();
        // A run that ends here is final already: it was counted while it lasted (below).
        let _ = self.runs.push(j, still, self.min_stance, self.merge_gap);
        if still {
            if !running {
                self.run_sum = Vector3::zeros();
            }
            self.run_sum += g;
            let len = j + 1 - self.runs.current_start().unwrap_or(j);
            if len >= self.min_still_n && self.best.is_none_or(|(l, _)| len > l) {
                let m = self.run_sum / len as f64;
                if m.norm().to_degrees() < 3.0 {
                    self.best = Some((len, m));
                    if self.from != Some(BiasFrom::Rest) {
                        self.bias = m;
                        self.from = Some(BiasFrom::StillPeriod);
                    }
                }
            }
        }
    }

    /// The estimate now, rad/s, S (zero before [`Self::settled`]).
    pub fn bias_radps(&self) -> Vector3<f64> {
        self.bias
    }

    /// Where the estimate now comes from (`None`: not known yet).
    pub fn from(&self) -> Option<BiasFrom> {
        self.from
    }

    /// When the bias was first known (`None`: not yet).
    pub fn settled(&self) -> Option<&BiasSettled> {
        self.settled.as_ref()
    }

    /// Seconds flagged at rest so far (at the estimator's rate `rate_hz`).
    pub fn rest_s(&self, rate_hz: f64) -> f64 {
        self.rest_n as f64 / rate_hz
    }
}

/// The causal estimate removed from every sample of a recording, as the stream removes it: `gyr[i]`
/// (rad/s, S) becomes `gyr[i] − b_i`, `b_i` the estimate after sample `i`. Returns the estimator (its
/// final estimate, when it settled).
pub fn remove_causal(
    time_s: &[f64],
    acc: &[Vector3<f64>],
    gyr: &mut [Vector3<f64>],
    valid: &[bool],
    rate_hz: f64,
    params: &Params,
) -> CausalGyroBias {
    let mut est = CausalGyroBias::new(rate_hz, params);
    for i in 0..gyr.len().min(acc.len()) {
        let b = est.update(
            time_s.get(i).copied().unwrap_or(i as f64 / rate_hz),
            &acc[i],
            &gyr[i],
            valid.get(i).copied().unwrap_or(true),
        );
        gyr[i] -= b;
    }
    est
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_until_a_rest_then_the_rest_mean_and_only_from_the_past() {
        let rate = 100.0;
        let b = Vector3::new(0.01, -0.005, 0.003);
        let n = 1500;
        // moving for 5 s (a 1 Hz swing), standing 5 s, moving 5 s
        let gyr: Vec<_> = (0..n)
            .map(|i| {
                let t = i as f64 / rate;
                let moving = !(5.0..10.0).contains(&t);
                b + if moving { Vector3::x() * 3.0 * (std::f64::consts::TAU * t).sin() } else { Vector3::zeros() }
            })
            .collect();
        let acc: Vec<_> = (0..n)
            .map(|i| {
                let t = i as f64 / rate;
                let moving = !(5.0..10.0).contains(&t);
                Vector3::z() * 9.81
                    + if moving { Vector3::y() * 4.0 * (std::f64::consts::TAU * t).cos() } else { Vector3::zeros() }
            })
            .collect();
        let time: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
        let mut est = CausalGyroBias::new(rate, &Params::default());
        let (mut out, mut from) = (Vec::new(), Vec::new());
        for i in 0..n {
            out.push(est.update(time[i], &acc[i], &gyr[i], true));
            from.push(est.from());
        }
        let s = *est.settled().expect("a 5 s rest");
        // first from the still period, 1 s into the standing (+ the 50 ms variance delay) ...
        assert_eq!(s.from, BiasFrom::StillPeriod);
        assert!(s.time_s > 5.9 && s.time_s < 6.3, "settled at {} s", s.time_s);
        assert!(out[..s.sample].iter().all(|v| *v == Vector3::zeros()));
        // ... then from VQF's rest: flagged ≥ 1.5 s into the standing (once its low-passed rate has settled
        // after the swing), counted once 1 s of it is in, before the standing ends
        let k = from.iter().position(|f| *f == Some(BiasFrom::Rest)).expect("the rest mean");
        assert!(k as f64 / rate > 7.5 && (k as f64 / rate) < 10.0, "rest mean from {} s", k as f64 / rate);
        assert_eq!(est.from(), Some(BiasFrom::Rest));
        assert!((est.bias_radps() - b).norm() < 1e-12, "{:?}", est.bias_radps());
        // causal: the same samples followed by anything else give the same estimates up to there
        let mut est2 = CausalGyroBias::new(rate, &Params::default());
        for i in 0..n {
            let g = if i > 1000 { gyr[i] * 5.0 } else { gyr[i] };
            let v = est2.update(time[i], &acc[i], &g, true);
            if i <= 1000 {
                assert_eq!(v, out[i], "sample {i}");
            }
        }
        let mut g = gyr.clone();
        let e = remove_causal(&time, &acc, &mut g, &[], rate, &Params::default());
        assert_eq!(e.settled(), est.settled());
        for i in 0..n {
            assert_eq!(g[i], gyr[i] - out[i]);
        }
    }
}
