//! Replaying a recording through the streaming estimator: the samples of an [`InertialSignals`] as a
//! device would deliver them (lost packets as `missing_before`), and the events collected with their
//! latencies. What `fpalab stream` and the equivalence tests run.

use super::{
    EarlyPdp, LatencySummary, StreamConfig, StreamEstimator, StreamEvent, StreamSample, StrideFpa, StrideLatency,
};
use crate::error::Result;
use crate::estimate::Stride;
use crate::signal::InertialSignals;

/// Sample `i` of `signals` as the stream receives it; `missing_before` from the recording's gaps.
pub fn sample_of(signals: &InertialSignals, i: usize, missing_before: u64) -> StreamSample {
    StreamSample {
        time_s: signals.time_s[i],
        acc_s_mps2: signals.acc_s_mps2[i],
        gyr_s_radps: signals.gyr_s_radps[i],
        quat_ls: signals.quat_ls[i],
        valid: signals.valid.get(i).copied().unwrap_or(true),
        missing_before,
    }
}

/// Packets lost before each sample (`len` samples), from the gaps (`before_index` = the sample before).
pub fn missing_before(signals: &InertialSignals) -> Vec<u64> {
    let mut m = vec![0u64; signals.len()];
    for g in &signals.gaps {
        if let Some(x) = m.get_mut(g.before_index + 1) {
            *x += g.missing_samples;
        }
    }
    m
}

/// The stream configuration for a recording's signals.
pub fn config_for(signals: &InertialSignals, base: StreamConfig) -> StreamConfig {
    StreamConfig { rate_hz: signals.rate_hz, acc_from_increments: signals.acc_from_increments, ..base }
}

/// Everything a replay reported.
#[derive(Debug, Clone, Default)]
pub struct Replay {
    /// Every event in the order it came.
    pub events: Vec<StreamEvent>,
    /// The final strides (as the batch's `Estimate::strides`).
    pub strides: Vec<Stride>,
    /// The FPA events.
    pub fpas: Vec<StrideFpa>,
    /// The early PDP events (before the next stance ends).
    pub early: Vec<EarlyPdp>,
    /// Strides the window could not hold.
    pub lost: usize,
    /// Per stride, the latencies.
    pub latencies: Vec<StrideLatency>,
    /// The local-variance delay, samples.
    pub variance_delay_samples: usize,
}

impl Replay {
    /// The latencies of the PDP FPA (from the PDP sample), the trajectory FPA (from the next mid-stance,
    /// the stride's last sample) and the final flags, s; without the strides held back for the walking
    /// calibration ([`StrideLatency::held_back`]: their latency is the wait for it).
    pub fn latency_summaries(&self) -> (LatencySummary, LatencySummary, LatencySummary) {
        let pick = |f: fn(&StrideLatency) -> Option<f64>| -> Vec<f64> {
            self.latencies.iter().filter(|l| !l.held_back).filter_map(f).collect()
        };
        (
            LatencySummary::of(&pick(|l| l.pdp_s)),
            LatencySummary::of(&pick(|l| l.traj_s)),
            LatencySummary::of(&pick(|l| l.final_s)),
        )
    }

    /// The latency of the early PDP (from the PDP sample to the early event), s; and how many early PDPs
    /// equal their stride's final PDP (same stride start, same sample, FPA within 1e-9°), of how many.
    pub fn early_summary(&self) -> (LatencySummary, usize, usize) {
        let lat: Vec<f64> = self.early.iter().map(|p| p.known_at_s - p.pdp_t_s).collect();
        let same = self.early.iter().filter(|p| self.fpas.iter().any(|f| early_equals_final(p, f))).count();
        (LatencySummary::of(&lat), same, self.early.len())
    }
}

/// Replay `signals` through a stream estimator made from `cfg` (rate and increments taken from the
/// signals), `packet` samples at a time (as Bluetooth delivers them; 1 = sample by sample).
pub fn replay(signals: &InertialSignals, cfg: StreamConfig, packet: usize) -> Result<Replay> {
    let mut est = StreamEstimator::new(config_for(signals, cfg))?;
    let missing = missing_before(signals);
    let mut out = Replay { variance_delay_samples: est.variance_delay_samples(), ..Default::default() };
    let mut buf = Vec::with_capacity(packet.max(1));
    let mut ev = Vec::with_capacity(16);
    let n = signals.len();
    let mut i = 0;
    while i < n {
        buf.clear();
        let hi = (i + packet.max(1)).min(n);
        buf.extend((i..hi).map(|j| sample_of(signals, j, missing[j])));
        est.push_all(&buf, &mut ev);
        out.events.append(&mut ev);
        i = hi;
    }
    est.finish(&mut ev);
    out.events.append(&mut ev);
    out.lost = est.lost_strides();
    collect(&mut out);
    Ok(out)
}

/// The early PDP is its stride's final one: same stride start, same sample, FPA within 1e-9°.
pub fn early_equals_final(p: &EarlyPdp, f: &StrideFpa) -> bool {
    f.start == p.start
        && f.pdp_sample == Some(p.pdp_sample)
        && f.fpa_pdp_deg.is_some_and(|x| (x - p.fpa_pdp_deg).abs() <= 1e-9)
}

/// Fill `strides`, `fpas`, `early` and `latencies` from `events`.
pub fn collect(out: &mut Replay) {
    out.strides.clear();
    out.fpas.clear();
    out.early.clear();
    out.latencies.clear();
    for e in &out.events {
        match e {
            StreamEvent::Fpa(f) => out.fpas.push(f.clone()),
            StreamEvent::EarlyPdp(p) => out.early.push(*p),
            StreamEvent::Stride { stride, known_at_s, .. } => {
                let fpa = out.fpas.iter().rev().find(|f| f.stride == stride.index);
                out.latencies.push(StrideLatency {
                    stride: stride.index,
                    pdp_s: fpa.and_then(|f| f.pdp_t_s.filter(|_| f.fpa_pdp_deg.is_some()).map(|t| f.known_at_s - t)),
                    traj_s: fpa.and_then(|f| f.fpa_traj_deg.map(|_| f.known_at_s - f.t_end_s)),
                    final_s: Some(known_at_s - stride.t_end_s),
                    held_back: fpa.is_some_and(|f| f.held_back),
                });
                out.strides.push(stride.clone());
            }
            _ => {}
        }
    }
}
