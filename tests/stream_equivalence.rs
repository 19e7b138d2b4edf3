//! The streaming estimator (issue 17) against the batch `analyze`: on every trial of the sample sessions
//! and the real recordings in tests/data, the same strides (samples, times, flags) and the same FPAs
//! within 1e-9°, sample by sample and in packets, with and without lost packets, for each named parameter
//! set; and the stance recovery, the one step that needs the whole trial, compared stride by stride.

use fpalab::analysis::{self, TrialAnalysis};
use fpalab::estimate::{self, Stride};
use fpalab::model::{Gap, ImuRecording, Side};
use fpalab::params::{self, Params};
use fpalab::signal::{self, InertialSignals};
use fpalab::stream::replay::{self, Replay};
use fpalab::stream::{StreamConfig, StreamEvent};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every trial of every sample session, analysed as `fpalab analyze` does, with `params`.
fn sample_trials(params: &Params) -> Vec<(TrialAnalysis, Params)> {
    let cohort = fpalab::io::manifest::load_cohort(&root().join("sample_sessions")).unwrap();
    assert!(cohort.sessions.len() >= 3, "the sample cohort");
    let mut out = Vec::new();
    for s in &cohort.sessions {
        let data = analysis::load_calibration_data(s).unwrap();
        let p = analysis::session_params(&data, params).into_owned();
        for t in &s.trials {
            out.push((analysis::analyze_trial(s, t, &data, params).unwrap(), p.clone()));
        }
    }
    out
}

/// The real recordings of tests/data that `analyze` reads (raw IMUs with a preset, DOT files).
fn real_trials(params: &Params) -> Vec<(TrialAnalysis, Params)> {
    let d = root().join("tests/data");
    let mut out = Vec::new();
    for (file, preset, side) in [
        ("gaitmap/imu_sample.csv", "gaitmap-left", Side::Left),
        ("gaitmap/imu_sample.csv", "gaitmap-right", Side::Right),
        ("xio/short_walk.csv", "xio", Side::Right),
    ] {
        let mut p = params.clone();
        p.calibration = params::CalibrationMode::Fixture;
        out.push((analysis::analyze_raw_file(&d.join(file), Some(preset), side, &p).unwrap(), p));
    }
    for file in [
        "dot/allwillcome_bei_D4CA6EF17860_20210830_170505_recording_euler_acc_gyr_first300.csv",
        "dot/mtmanager_opensense_MT_012005D6_009-001_00B421E6_first200.txt",
    ] {
        let mut p = params.clone();
        p.calibration = params::CalibrationMode::None;
        match analysis::analyze_file(&d.join(file), Side::Right, &p) {
            Ok(t) => out.push((t, p)),
            Err(e) => eprintln!("{file}: not analysable ({e}), skipped"),
        }
    }
    out
}

fn config(t: &TrialAnalysis, params: &Params) -> StreamConfig {
    StreamConfig::new(
        t.signals.rate_hz,
        t.side,
        t.estimate.sensor_to_foot.clone(),
        params.clone(),
        t.signals.acc_from_increments,
    )
}

fn close(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(x), Some(y)) => (x - y).abs() <= 1e-9,
        (None, None) => true,
        _ => false,
    }
}

/// The first difference between the batch and the stream strides, in words; `None` when equal.
fn difference(batch: &[Stride], stream: &[Stride]) -> Option<String> {
    if batch.len() != stream.len() {
        let k = batch.iter().zip(stream).position(|(b, s)| b.start != s.start || b.end != s.end).unwrap_or(0);
        let show = |v: &[Stride]| -> String {
            v.iter()
                .skip(k.saturating_sub(1))
                .take(4)
                .map(|s| format!("  {} {}..{} {:?}\n", s.index, s.start, s.end, s.flags))
                .collect()
        };
        return Some(format!(
            "{} batch strides, {} stream strides; from stride {k}:\n batch\n{} stream\n{}",
            batch.len(),
            stream.len(),
            show(batch),
            show(stream)
        ));
    }
    for (b, s) in batch.iter().zip(stream) {
        let same = b.index == s.index
            && b.start == s.start
            && b.end == s.end
            && b.t_start_s == s.t_start_s
            && b.t_end_s == s.t_end_s
            && b.pdp_sample == s.pdp_sample
            && b.flags == s.flags
            && close(b.fpa_pdp_deg, s.fpa_pdp_deg)
            && close(b.fpa_traj_deg, s.fpa_traj_deg)
            && (b.stride_length_m - s.stride_length_m).abs() <= 1e-12
            && (b.heading_l_deg - s.heading_l_deg).abs() <= 1e-9;
        if !same {
            return Some(format!("stride {}:\n batch  {b:?}\n stream {s:?}", b.index));
        }
    }
    None
}

fn stream_of(t: &TrialAnalysis, params: &Params, packet: usize) -> Replay {
    let r = replay::replay(&t.signals, config(t, params), packet).unwrap();
    assert_eq!(r.lost, 0, "{}: no stride is longer than the window", t.trial);
    r
}

fn who(t: &TrialAnalysis) -> String {
    format!("{} {} ({})", t.participant, t.trial, t.imu_path.display())
}

/// Recovery off: nothing needs the whole trial, every stride equals the batch's, on every sample trial and
/// real recording, for every named parameter set, sample by sample and in packets of 20.
#[test]
fn equals_batch_without_recovery() {
    let mut total = 0;
    for preset in params::PRESETS {
        let mut p = params::preset(preset).unwrap();
        p.stance.recover_missed = false;
        let trials: Vec<_> = sample_trials(&p).into_iter().chain(real_trials(&p)).collect();
        assert!(trials.len() >= 15, "{} trials", trials.len());
        for (t, tp) in &trials {
            for packet in [1, 20] {
                let r = stream_of(t, tp, packet);
                if let Some(d) = difference(&t.estimate.strides, &r.strides) {
                    panic!("{preset}, {}, packets of {packet}: {d}", who(t));
                }
                total += r.strides.len();
            }
        }
    }
    assert!(total > 3000, "{total} strides compared");
}

/// Where the batch and the stream differ only by the stance recovery's median: the strides with the same
/// samples must be equal (FPAs within 1e-9°, the same PDP sample); every other stride must be a recovered
/// one (`recovered` flag) or overlap a recovered stride of the other side. Returns the number of strides
/// of the batch that the stream has too, and of those it has not; `Err` names a difference the median
/// does not explain.
fn recovery_differences(batch: &[Stride], stream: &[Stride]) -> Result<(usize, usize), String> {
    use fpalab::estimate::StrideFlag::Recovered;
    let find = |v: &[Stride], s: &Stride| v.iter().position(|x| x.start == s.start && x.end == s.end);
    let overlaps_recovered =
        |v: &[Stride], s: &Stride| v.iter().any(|x| x.start < s.end && s.start < x.end && x.flags.contains(&Recovered));
    let (mut same, mut other) = (0, 0);
    for b in batch {
        match find(stream, b) {
            Some(j) => {
                let s = &stream[j];
                if !(close(b.fpa_pdp_deg, s.fpa_pdp_deg) && close(b.fpa_traj_deg, s.fpa_traj_deg))
                    || b.pdp_sample != s.pdp_sample
                {
                    return Err(format!("stride {}..{}: batch {b:?}\n stream {s:?}", b.start, b.end));
                }
                same += 1;
            }
            None if b.flags.contains(&Recovered) || overlaps_recovered(stream, b) => other += 1,
            None => {
                return Err(format!("batch stride {}..{} {:?} not in the stream, no recovery", b.start, b.end, b.flags))
            }
        }
    }
    for s in stream {
        if find(batch, s).is_none() && !(s.flags.contains(&Recovered) || overlaps_recovered(batch, s)) {
            return Err(format!("stream stride {}..{} {:?} not in the batch, no recovery", s.start, s.end, s.flags));
        }
    }
    Ok((same, other))
}

/// With the stance recovery (the default), the stream takes its medians from the strides so far instead
/// of the whole trial. Every stride equals the batch's except where the two medians decide differently
/// ([`recovery_differences`]), and the recovery does fire on these data.
#[test]
fn equals_batch_with_recovery_but_for_the_median() {
    for preset in params::PRESETS {
        let p = params::preset(preset).unwrap();
        let trials: Vec<_> = sample_trials(&p).into_iter().chain(real_trials(&p)).collect();
        let (mut equal, mut recovered, mut same, mut other) = (0, 0, 0, 0);
        for (t, tp) in &trials {
            let r = stream_of(t, tp, 1);
            recovered +=
                t.estimate.strides.iter().filter(|s| s.flags.contains(&estimate::StrideFlag::Recovered)).count();
            if difference(&t.estimate.strides, &r.strides).is_none() {
                equal += 1;
            }
            let (a, b) = recovery_differences(&t.estimate.strides, &r.strides)
                .unwrap_or_else(|e| panic!("{preset}, {}: {e}", who(t)));
            same += a;
            other += b;
        }
        eprintln!(
            "{preset}: {equal} of {} trials equal stride for stride; {same} batch strides in the stream, {other} \
             not (recovery median); {recovered} recovered strides in the batch",
            trials.len()
        );
        assert!(recovered > 0, "{preset}: the recovery fires on these data");
        assert!(other * 50 <= same, "{preset}: {other} strides differ by the recovery, {same} equal");
    }
}

/// Remove the samples `drop[i]` from a DOT recording and record them as gaps, as the reader does from
/// the packet counter.
fn drop_packets(rec: &ImuRecording, drop: &[bool]) -> ImuRecording {
    fn keep<T: Clone>(v: &[T], drop: &[bool]) -> Vec<T> {
        v.iter().zip(drop).filter(|(_, d)| !**d).map(|(x, _)| x.clone()).collect()
    }
    let mut r = rec.clone();
    r.time_s = keep(&rec.time_s, drop);
    r.packet_counter = rec.packet_counter.as_ref().map(|v| keep(v, drop));
    r.quat_ls = rec.quat_ls.as_ref().map(|v| keep(v, drop));
    r.dq = rec.dq.as_ref().map(|v| keep(v, drop));
    r.dv_mps = rec.dv_mps.as_ref().map(|v| keep(v, drop));
    r.acc_s_mps2 = rec.acc_s_mps2.as_ref().map(|v| keep(v, drop));
    r.gyr_s_radps = rec.gyr_s_radps.as_ref().map(|v| keep(v, drop));
    r.free_acc_l_mps2 = rec.free_acc_l_mps2.as_ref().map(|v| keep(v, drop));
    r.mag_s = rec.mag_s.as_ref().map(|v| keep(v, drop));
    r.euler_deg = rec.euler_deg.as_ref().map(|v| keep(v, drop));
    r.valid = keep(&rec.valid, drop);
    // The gaps: every run of dropped samples after a kept one.
    r.gaps.clear();
    let mut kept = 0usize;
    let mut run = 0u64;
    for (i, d) in drop.iter().enumerate() {
        if *d {
            run += 1;
            continue;
        }
        if run > 0 && kept > 0 {
            r.gaps.push(Gap {
                before_index: kept - 1,
                missing_samples: run,
                t_before_s: r.time_s[kept - 1],
                t_after_s: rec.time_s[i],
            });
        }
        run = 0;
        kept += 1;
    }
    r
}

/// Deterministic: runs of 1–5 lost packets, `per_s` runs a second.
fn random_drops(n: usize, rate_hz: f64, per_s: f64, seed: u64) -> Vec<bool> {
    let mut x = seed;
    let mut next = || {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut drop = vec![false; n];
    let mut i = 5;
    while i + 5 < n {
        if next() < per_s / rate_hz {
            let len = 1 + (next() * 5.0) as usize;
            for d in drop.iter_mut().skip(i).take(len) {
                *d = true;
            }
            i += len + 1;
        } else {
            i += 1;
        }
    }
    drop
}

/// Packet loss: lost packets dropped from the DOT sample trials (1 and 2 runs of 1–5 packets a second,
/// two seeds), the batch run on the same data, the stream given the loss per packet. Recovery off: the
/// same strides (including every `across-gap` flag) and FPAs. Recovery on: the same but for the recovery
/// median ([`recovery_differences`]).
#[test]
fn equals_batch_with_packet_loss() {
    let mut p = Params::default();
    let (mut strides, mut gap_flags, mut trials_n, mut other) = (0, 0, 0, 0);
    for recover in [false, true] {
        p.stance.recover_missed = recover;
        for (t, tp) in sample_trials(&p) {
            if t.trial == "10MIN" {
                continue; // the long trial adds time, not cases
            }
            for (per_s, seed) in [(1.0, 3u64), (2.0, 11)] {
                let drop = random_drops(t.recording.len(), t.recording.sample_rate_hz, per_s, seed);
                let rec = drop_packets(&t.recording, &drop);
                assert!(!rec.gaps.is_empty());
                let sig: InertialSignals = signal::inertial::from_recording(&rec).unwrap();
                let batch = estimate::run(&sig, &t.estimate.sensor_to_foot, t.side, &tp).unwrap();
                let cfg = StreamConfig::new(sig.rate_hz, t.side, t.estimate.sensor_to_foot.clone(), tp.clone(), true);
                let r = replay::replay(&sig, cfg, 7).unwrap();
                if recover {
                    other += recovery_differences(&batch.strides, &r.strides)
                        .unwrap_or_else(|e| panic!("{} with {per_s} gaps/s seed {seed}: {e}", who(&t)))
                        .1;
                } else if let Some(d) = difference(&batch.strides, &r.strides) {
                    panic!("{} with {per_s} gaps/s seed {seed}: {d}", who(&t));
                }
                strides += r.strides.len();
                gap_flags += r.strides.iter().filter(|s| s.flags.contains(&estimate::StrideFlag::AcrossGap)).count();
                trials_n += 1;
            }
        }
    }
    eprintln!(
        "{trials_n} trials with packet loss, {strides} strides, {gap_flags} flagged across-gap; with the recovery \
         {other} batch strides differ by its median"
    );
    assert!(strides > 1500, "{strides}");
    assert!(gap_flags > 40, "the loss matters to some strides: {gap_flags}");
}

/// The events come in time order, each stride's FPA before its final flags, and no FPA is known before
/// the stride's last sample (causality).
#[test]
fn events_are_causal_and_ordered() {
    let p = Params::default();
    let trials = sample_trials(&p);
    let (t, tp) = trials.iter().find(|(t, _)| t.participant == "P01" && t.trial == "NW").unwrap();
    let r = stream_of(t, tp, 1);
    let mut last_known = 0usize;
    let mut fpa_seen = std::collections::HashSet::new();
    for e in &r.events {
        let k = match e {
            StreamEvent::MidStance { stance, known_at_sample, .. } => {
                assert!(*known_at_sample >= stance.end, "a stance is known when it has ended");
                *known_at_sample
            }
            StreamEvent::Fpa(f) => {
                assert!(
                    f.known_at_sample >= f.end,
                    "stride {} known at {} < its end {}",
                    f.stride,
                    f.known_at_sample,
                    f.end
                );
                if let Some(i) = f.pdp_sample {
                    assert!(f.known_at_sample > i);
                }
                fpa_seen.insert(f.stride);
                f.known_at_sample
            }
            StreamEvent::Stride { stride, known_at_sample, .. } => {
                assert!(fpa_seen.contains(&stride.index), "stride {}: FPA first", stride.index);
                *known_at_sample
            }
            StreamEvent::EarlyPdp(p) => {
                assert!(p.known_at_sample > p.pdp_sample && p.known_at_sample > p.next_stance_start);
                p.known_at_sample
            }
            StreamEvent::Lost { .. } => panic!("nothing lost"),
            StreamEvent::CalibrationSettled(_) => panic!("the calibration was given up front"),
        };
        assert!(k >= last_known, "events in time order");
        last_known = k;
    }
    // Each stride's FPAs are known exactly when the stance it ends in has ended: the first sample after it
    // that is not still, whose stillness needs the variance half window after it.
    let stances: Vec<_> = r
        .events
        .iter()
        .filter_map(|e| match e {
            StreamEvent::MidStance { stance, .. } => Some(*stance),
            _ => None,
        })
        .collect();
    let mut checked = 0;
    for f in &r.fpas {
        let s1 = stances.iter().find(|s| s.contains(f.end)).expect("the stride ends in a stance");
        if !s1.recovered && s1.end + 1 + r.variance_delay_samples < t.signals.len() {
            assert_eq!(f.known_at_sample, s1.end + 1 + r.variance_delay_samples, "stride {}", f.stride);
            checked += 1;
        }
    }
    assert!(checked > 30, "{checked}");
    let (pdp, traj, fin) = r.latency_summaries();
    assert!(pdp.n > 30 && traj.n > 30, "{pdp:?} {traj:?}");
    // The trajectory FPA waits for the end of the next stance (about half a stance, plus the variance
    // window): well under a stride when walking; the final flags wait 3 strides.
    assert!(traj.median_s > 0.0 && traj.p90_s < 0.5, "{traj:?}");
    assert!(pdp.median_s > traj.median_s, "the PDP lies before the stride's end: {pdp:?} vs {traj:?}");
    assert!(fin.median_s > 2.0, "{fin:?}");
}

/// A stream of any length keeps its buffers: the 10-minute trial replayed, then the window's bytes are
/// what they were after the first minute, and the window is far smaller than the recording.
#[test]
fn memory_is_bounded() {
    let p = Params::default();
    let trials = sample_trials(&p);
    let (t, tp) = trials.iter().find(|(t, _)| t.trial == "10MIN").unwrap();
    let mut est = fpalab::stream::StreamEstimator::new(config(t, tp)).unwrap();
    let miss = replay::missing_before(&t.signals);
    let mut ev = Vec::new();
    let n = t.signals.len();
    let mut after_minute = 0;
    for (i, &m) in miss.iter().enumerate() {
        est.push(&replay::sample_of(&t.signals, i, m), &mut ev);
        if i == (60.0 * t.signals.rate_hz) as usize {
            after_minute = est.buffer_bytes();
        }
        ev.clear();
    }
    est.finish(&mut ev);
    assert!(est.strides() > 400, "{}", est.strides());
    assert_eq!(est.buffer_bytes(), after_minute, "no buffer grew after the first minute");
    assert!(est.capacity_samples() < n / 10, "window {} of {n} samples", est.capacity_samples());
}

/// The early PDP (issue 17: "the PDP FPA in the late swing, before the next stance ends"): with the
/// thesis PDP (heijs2023; the corrected PDP of tan2021 / fpalab needs the stride's end and gives none), on
/// every sample trial and real recording, recovery off and on:
/// - every early PDP comes before its stride's FPA event and after its PDP sample and the next stance's
///   start;
/// - it equals the final PDP (same stride start, same sample, FPA within 1e-9°) wherever the stride's last
///   sample reaches the swing's end plus the Hanning half window (`b ≥ early_pdp_needs`); elsewhere, and
///   where the recovery later split the stride, it may differ — each differing one is checked to be such
///   a case, and they are counted;
/// - every final PDP where the half window fits had an early one.
#[test]
fn the_early_pdp_equals_the_final_one_where_the_half_window_fits() {
    use fpalab::stream::replay::early_equals_final;
    for recover in [false, true] {
        for preset in params::PRESETS {
            let mut p = params::preset(preset).unwrap();
            p.stance.recover_missed = recover;
            let trials: Vec<_> = sample_trials(&p).into_iter().chain(real_trials(&p)).collect();
            let (mut early, mut same, mut short_half, mut split, mut lead_s) = (0, 0, 0, 0, Vec::new());
            for (t, tp) in &trials {
                let r = stream_of(t, tp, 1);
                let setup = estimate::StrideSetup::new(t.signals.rate_hz, &t.estimate.sensor_to_foot, t.side, tp);
                if setup.pdp_options(tp).is_some() {
                    assert!(r.early.is_empty(), "{preset}: the corrected PDP has no early event");
                    continue;
                }
                let pos = |f: &dyn Fn(&StreamEvent) -> bool| r.events.iter().position(f);
                for e in &r.early {
                    early += 1;
                    assert!(e.known_at_sample > e.pdp_sample && e.known_at_sample > e.next_stance_start);
                    let f = r.fpas.iter().find(|f| f.start == e.start);
                    let final_at = f.and_then(|f| pos(&|x| matches!(x, StreamEvent::Fpa(y) if y.start == f.start)));
                    let early_at = pos(&|x| matches!(x, StreamEvent::EarlyPdp(y) if y == e)).unwrap();
                    match f {
                        Some(f) if early_equals_final(e, f) => {
                            same += 1;
                            assert!(early_at < final_at.unwrap(), "{}: early after final", who(t));
                            lead_s.push(f.known_at_s - e.known_at_s);
                        }
                        // The same stride, the next stance's first half shorter than the half window.
                        Some(f)
                            if f.end >= e.next_stance_start
                                && f.end < estimate::early_pdp_needs(&setup, e.next_stance_start) =>
                        {
                            short_half += 1
                        }
                        // The recovery found a stance in the swing: the stride ended earlier.
                        Some(f) if recover && f.end < e.next_stance_start => split += 1,
                        None if recover => split += 1,
                        other => panic!("{}: early {e:?} vs final {other:?}", who(t)),
                    }
                }
                // Completeness: a final PDP whose half window fits had an early one.
                let stances: Vec<_> = r
                    .events
                    .iter()
                    .filter_map(|e| if let StreamEvent::MidStance { stance, .. } = e { Some(*stance) } else { None })
                    .collect();
                for f in r.fpas.iter().filter(|f| f.fpa_pdp_deg.is_some()) {
                    let Some(s1) = stances.iter().find(|s| s.contains(f.end)) else { continue };
                    if f.end >= estimate::early_pdp_needs(&setup, s1.start) && !s1.recovered {
                        assert!(
                            r.early.iter().any(|e| early_equals_final(e, f)),
                            "{} stride {}: no early PDP though the half window fits",
                            who(t),
                            f.stride
                        );
                    }
                }
            }
            if early > 0 {
                lead_s.sort_by(f64::total_cmp);
                eprintln!(
                    "{preset}, recovery {recover}: {early} early PDPs, {same} equal to the final, {short_half} with the \
                     next stance's first half shorter than the half window, {split} in strides the recovery split; \
                     the early one came a median {:.0} ms before the final",
                    1000.0 * lead_s[lead_s.len() / 2]
                );
                assert!(same * 10 > early * 8, "{preset}: only {same} of {early} early PDPs are final");
            } else {
                assert_ne!(preset, "heijs2023", "the thesis PDP gives early PDPs");
            }
        }
    }
}
