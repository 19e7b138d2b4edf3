//! The walking calibration settling during a stream (issue 17: "for the walking calibration, settles
//! after the first strides and says when"): `StreamConfig::walking` estimates it stride by stride as
//! `calibration = "walking"` does over the whole trial, says when it settled (`CalibrationSettled`), and
//! from then on gives FPAs with it. Checked against the batch walking calibration on every sample trial
//! and against the simulator's truth.

use fpalab::analysis;
use fpalab::calibration::{self, SensorToFoot};
use fpalab::estimate::Estimate;
use fpalab::model::Side;
use fpalab::params::{CalibrationMode, Params};
use fpalab::signal::InertialSignals;
use fpalab::simulate::{self, Protocol, SessionSim, SimConfig, SimErrors, TenMinute};
use fpalab::stream::{
    replay, SettledCalibration, StreamConfig, StreamEstimator, StreamEvent, StrideFpa, WalkingSettle,
};
use std::path::PathBuf;

mod simcommon;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

struct Streamed {
    events: Vec<StreamEvent>,
    fpas: Vec<StrideFpa>,
    settled: Option<SettledCalibration>,
    /// The walking calibration from every swing sample at the end (its forward sign not fixed).
    at_end: Option<SensorToFoot>,
}

/// Stream `sig` from sample `from` on (times shifted to start at 0) with the walking calibration settling.
fn stream(sig: &InertialSignals, side: Side, params: &Params, settle: WalkingSettle, from: usize) -> Streamed {
    stream_range(sig, side, params, settle, from, sig.len())
}

/// [`stream`] of the samples `from..to` only.
fn stream_range(
    sig: &InertialSignals,
    side: Side,
    params: &Params,
    settle: WalkingSettle,
    from: usize,
    to: usize,
) -> Streamed {
    let cfg = StreamConfig::new(sig.rate_hz, side, SensorToFoot::identity(), params.clone(), sig.acc_from_increments)
        .with_walking(settle);
    let mut est = StreamEstimator::new(cfg).unwrap();
    let missing = replay::missing_before(sig);
    let t0 = sig.time_s[from];
    let mut events = Vec::new();
    for (i, &m) in missing.iter().enumerate().take(to).skip(from) {
        let mut s = replay::sample_of(sig, i, if i == from { 0 } else { m });
        s.time_s -= t0;
        est.push(&s, &mut events);
    }
    est.finish(&mut events);
    let fpas = events.iter().filter_map(|e| if let StreamEvent::Fpa(f) = e { Some(f.clone()) } else { None }).collect();
    Streamed { fpas, settled: est.settled_calibration().cloned(), at_end: est.walking_estimate(), events }
}

/// Order of events: nothing but mid-stances before the calibration settled; it settled once.
fn check_order(s: &Streamed, who: &str) {
    let k = s.events.iter().position(|e| matches!(e, StreamEvent::CalibrationSettled(_))).expect("settled");
    assert!(s.events[..k].iter().all(|e| matches!(e, StreamEvent::MidStance { .. })), "{who}: events before settling");
    assert_eq!(s.events.iter().filter(|e| matches!(e, StreamEvent::CalibrationSettled(_))).count(), 1);
    let c = s.settled.as_ref().unwrap();
    assert!(s.fpas.iter().all(|f| f.known_at_s >= c.known_at_s), "{who}: an FPA before the calibration settled");
}

/// The batch's walking calibration as the stream's end estimate, with the batch's forward sign.
fn with_sign(c: &SensorToFoot, batch: &SensorToFoot) -> SensorToFoot {
    if batch.forward_flipped {
        c.turned_half()
    } else {
        c.clone()
    }
}

/// Every trial of the sample sessions, `calibration = "walking"` with the tilt from the static trial:
/// 1. at the end of the stream its running estimate is the batch's walking calibration (the same sums in
///    the same order: within 1e-9 rad);
/// 2. it settled (criterion met) within the first 20 strides, with the batch's forward sign;
/// 3. the strides are the batch's, and each FPA differs from the batch's by the settled calibration's
///    rotation δ from the batch one: the two share their tilt, so δ is a turn about the foot's vertical,
///    which turns the foot frame of every heading reset, and so every trajectory FPA, by δ. Tolerance
///    ||ΔFPA| − δ| ≤ 0.01° (measured ≤ 0.0005°, printed). The PDP turns by δ too where its sample stays;
///    turning F by δ can move the argmin of the smoothed forward acceleration by a sample (then the PDP
///    FPA differs by up to ~1°): fewer than 1 stride in 10 may (measured 38 of 899);
/// 4. δ ≤ 2.5°: what the criterion (≤ 1° of movement over 5 strides after ≥ 10) costs against the whole
///    trial on this data (measured max printed; the criterion bounds the recent movement, not the distance
///    to the whole-trial value, so this is a measured figure, not a guarantee).
#[test]
fn the_walking_calibration_settles_and_ends_at_the_batch_one_on_the_sample_trials() {
    let p = Params { calibration: CalibrationMode::Walking, ..Params::default() };
    let cohort = fpalab::io::manifest::load_cohort(&root().join("sample_sessions")).unwrap();
    let (mut deltas, mut resid, mut settle_strides, mut settle_s, mut n_trials) = (vec![], vec![], vec![], vec![], 0);
    let mut pdp_moved = (0, 0);
    for s in &cohort.sessions {
        let data = analysis::load_calibration_data(s).unwrap();
        let up = calibration::gravity_direction(data.static_acc_s_mps2.as_deref().unwrap()).unwrap().0;
        let pp = analysis::session_params(&data, &p).into_owned();
        for t in &s.trials {
            let who = format!("{} {}", s.participant, t.name);
            let batch = analysis::analyze_trial(s, t, &data, &p).unwrap();
            let bcal = &batch.estimate.sensor_to_foot;
            assert_eq!(bcal.mode, CalibrationMode::Walking);
            let st = stream(&batch.signals, batch.side, &pp, WalkingSettle { up_s: Some(up), ..Default::default() }, 0);
            check_order(&st, &who);
            let end = with_sign(st.at_end.as_ref().unwrap(), bcal);
            let end_diff = calibration::angle_between(&end.r_fs, &bcal.r_fs);
            assert!(end_diff < 1e-9, "{who}: the end estimate is {end_diff:e} rad from the batch's");
            let c = st.settled.as_ref().unwrap();
            assert!(c.criterion_met && c.strides <= 20, "{who}: settled after {} strides", c.strides);
            assert_eq!(c.forward_flipped, bcal.forward_flipped, "{who}: forward sign");
            assert!(c.spread_deg <= 1.0);
            let delta = calibration::angle_between(&c.sensor_to_foot.r_fs, &bcal.r_fs).to_degrees();
            deltas.push(delta);
            settle_strides.push(c.strides as f64);
            settle_s.push(c.known_at_s);
            same_strides_fpa_within(&batch.estimate, &st.fpas, delta, &who, &mut resid, &mut pdp_moved);
            n_trials += 1;
        }
    }
    let max = |v: &[f64]| v.iter().copied().fold(0.0f64, f64::max);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    eprintln!(
        "{n_trials} trials: settled after {:.1} strides on average (max {:.0}), at {:.1} s (max {:.1} s); settled vs \
         whole-trial calibration δ mean {:.2}°, max {:.2}°; | |ΔFPA| − δ | max {:.4}°; PDP sample moved in {} of {} \
         strides",
        mean(&settle_strides),
        max(&settle_strides),
        mean(&settle_s),
        max(&settle_s),
        mean(&deltas),
        max(&deltas),
        max(&resid),
        pdp_moved.0,
        pdp_moved.1
    );
    assert!(n_trials >= 10);
    assert!(pdp_moved.0 * 10 < pdp_moved.1, "the PDP sample moved in {} of {} strides", pdp_moved.0, pdp_moved.1);
    assert!(max(&deltas) <= 2.5, "δ max {}", max(&deltas));
}

/// Same strides as the batch; each trajectory FPA, and each PDP FPA at the same sample, turned by δ from
/// the batch's (||ΔFPA| − δ| ≤ 0.01°, pushed to `resid`); PDP samples that moved counted in `pdp_moved`
/// (moved, PDP strides).
fn same_strides_fpa_within(
    batch: &Estimate,
    fpas: &[StrideFpa],
    delta: f64,
    who: &str,
    resid: &mut Vec<f64>,
    pdp_moved: &mut (usize, usize),
) {
    assert_eq!(fpas.len(), batch.strides.len(), "{who}: strides");
    for (f, b) in fpas.iter().zip(&batch.strides) {
        assert_eq!((f.start, f.end), (b.start, b.end), "{who}: stride {}", b.index);
        // The batch's FPAs after step smoothing equal the unsmoothed ones at the default α = 1.
        if let (Some(x), Some(y)) = (f.fpa_traj_deg, b.fpa_traj_deg) {
            let r = ((x - y).abs() - delta).abs();
            assert!(r <= 0.01, "{who} stride {}: trajectory ΔFPA {:.4}° with δ {delta:.4}°", b.index, x - y);
            resid.push(r);
        }
        if let (Some(x), Some(y)) = (f.fpa_pdp_deg, b.fpa_pdp_deg) {
            pdp_moved.1 += 1;
            if f.pdp_sample == b.pdp_sample {
                let r = ((x - y).abs() - delta).abs();
                assert!(r <= 0.01, "{who} stride {}: PDP ΔFPA {:.4}° with δ {delta:.4}°", b.index, x - y);
                resid.push(r);
            } else {
                pdp_moved.0 += 1;
            }
        }
    }
}

fn sim_cohort(n: usize, seed: u64) -> Vec<SessionSim> {
    let cfg = SimConfig {
        participants: n,
        seed,
        protocol: Protocol::Thesis,
        errors: SimErrors::realistic(),
        ten_minute: TenMinute::None,
        ..Default::default()
    };
    (0..n).map(|i| simulate::simulate_participant(&cfg, i)).collect()
}

/// On the simulator (realistic errors, 3 participants × NW/TI/TO, no static trial: the tilt from the first
/// still second, as the batch takes it for a single file): the settled stream's trajectory FPA against the
/// simulated truth is as good as the batch walking calibration's, within the δ between the two: per trial
/// |mean error(stream) − mean error(batch)| ≤ δ + 0.01° (every trajectory FPA turns by δ, above), and the
/// MAE over trials at most the largest δ worse.
#[test]
fn on_the_simulator_the_settled_stream_is_as_accurate_as_the_batch_walking_calibration() {
    let p = Params { calibration: CalibrationMode::Walking, ..Params::default() };
    let (mut e_stream, mut e_batch, mut deltas) = (vec![], vec![], vec![]);
    for s in sim_cohort(3, 11) {
        let side = s.participant.side;
        for trial in ["NW", "TI", "TO"] {
            let sig = simcommon::signals(&s, trial);
            let (bcal, _) = analysis::walking_calibration(None, &sig, side, &p).unwrap();
            let batch = fpalab::estimate::run(&sig, &bcal, side, &p).unwrap();
            let st = stream(&sig, side, &p, WalkingSettle::default(), 0);
            let who = format!("{} {trial}", s.participant.id);
            check_order(&st, &who);
            let c = st.settled.as_ref().unwrap();
            assert!(c.tilt.contains("still period"), "{}", c.tilt);
            let delta = calibration::angle_between(&c.sensor_to_foot.r_fs, &bcal.r_fs).to_degrees();
            deltas.push(delta);
            let plan = &s.trials.iter().find(|t| t.plan.name == trial).unwrap().plan;
            let err = |fpa: &dyn Fn(f64, f64) -> Option<f64>| -> f64 {
                let v: Vec<f64> = plan
                    .strides
                    .iter()
                    .filter(|x| !x.turning)
                    .filter_map(|x| fpa(x.t_start_s, x.t_end_s).map(|f| f - x.fpa_deg))
                    .collect();
                assert!(v.len() > 5, "{who}: {} strides matched the truth", v.len());
                v.iter().sum::<f64>() / v.len() as f64
            };
            let near = |a: f64, b: f64, t0: f64, t1: f64| (a - t0).abs() < 0.3 && (b - t1).abs() < 0.3;
            let ms = err(&|t0, t1| {
                st.fpas.iter().find(|f| near(f.t_start_s, f.t_end_s, t0, t1)).and_then(|f| f.fpa_traj_deg)
            });
            let mb = err(&|t0, t1| {
                batch.strides.iter().find(|f| near(f.t_start_s, f.t_end_s, t0, t1)).and_then(|f| f.fpa_traj_deg)
            });
            assert!(
                (ms - mb).abs() <= delta + 0.01,
                "{who}: mean error {ms:.2}° (stream) vs {mb:.2}° (batch), δ {delta:.2}°"
            );
            e_stream.push(ms);
            e_batch.push(mb);
        }
    }
    let mae = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64;
    let dmax = deltas.iter().copied().fold(0.0f64, f64::max);
    eprintln!(
        "simulator: per-trial mean trajectory error MAE {:.2}° (stream, settled) vs {:.2}° (batch walking); δ max {dmax:.2}°",
        mae(&e_stream),
        mae(&e_batch)
    );
    assert!(mae(&e_stream) <= mae(&e_batch) + dmax, "{} vs {}", mae(&e_stream), mae(&e_batch));
}

/// A stream that starts mid-walk has no still second for the tilt: it never settles, gives no FPA, and
/// every stride is reported lost with the reason. With the tilt given (a static trial) the same stream
/// settles.
#[test]
fn without_a_still_second_the_stream_says_why_it_never_settles() {
    let s = &sim_cohort(1, 5)[0];
    let side = s.participant.side;
    let sig = simcommon::signals(s, "NW");
    let p = Params { calibration: CalibrationMode::Walking, ..Params::default() };
    // From the end of a still second to half a second into the next one (the longest walk between two):
    // every stance the stream sees is shorter than a second.
    let det = fpalab::stance::detect(&sig.acc_s_mps2, &sig.gyr_s_radps, &sig.valid, sig.rate_hz, &p);
    let long: Vec<_> = det.stances.iter().filter(|st| st.len() as f64 >= sig.rate_hz).collect();
    assert!(long.len() >= 2, "{} still seconds", long.len());
    let k = (1..long.len()).max_by_key(|&k| long[k].start - long[k - 1].end).unwrap();
    let from = long[k - 1].end + 1;
    let to = long[k].start + (0.5 * sig.rate_hz) as usize;
    let st = stream_range(&sig, side, &p, WalkingSettle::default(), from, to);
    assert!(st.settled.is_none() && st.fpas.is_empty(), "{:?}", st.settled);
    let lost: Vec<&String> = st
        .events
        .iter()
        .filter_map(|e| if let StreamEvent::Lost { reason, .. } = e { Some(reason) } else { None })
        .collect();
    assert!(lost.len() > 5, "{} lost", lost.len());
    assert!(lost.iter().all(|r| r.contains("never settled") && r.contains("still period")), "{:?}", lost[0]);
    let up = calibration::gravity_direction(&simcommon::signals(s, "STATIC").acc_s_mps2).unwrap().0;
    let st = stream_range(&sig, side, &p, WalkingSettle { up_s: Some(up), ..Default::default() }, from, to);
    assert!(st.settled.as_ref().is_some_and(|c| c.tilt == "the static trial"), "{:?}", st.settled);
    assert!(!st.fpas.is_empty());
}
