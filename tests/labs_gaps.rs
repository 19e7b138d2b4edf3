//! Gaps judged by their effect (issue 11 item 3): one rule for `analyze` and `validate`
//! (`params::GapParams`): a stride is flagged `across-gap` only when more than `gaps.max_lost_s` is lost
//! within it or a gap touches its mid-stance or peak-deceleration samples.

use fpalab::analysis::{self, TrialAnalysis};
use fpalab::estimate::StrideFlag;
use fpalab::io::generic::{self, Preset};
use fpalab::model::{ImuRecording, Side};
use fpalab::params::{CalibrationMode, Params};
use std::path::{Path, PathBuf};

fn xio() -> (PathBuf, ImuRecording) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/xio/short_walk.csv");
    let rec = generic::read_with_preset(&p, Preset::Xio).unwrap();
    (p, rec)
}

/// Remove the samples `drop[i] == true` from a raw recording (a gap in the timestamps).
fn remove(rec: &ImuRecording, drop: &[bool]) -> ImuRecording {
    fn keep<T: Copy>(v: &[T], drop: &[bool]) -> Vec<T> {
        v.iter().zip(drop).filter(|(_, d)| !**d).map(|(x, _)| *x).collect()
    }
    let mut r = rec.clone();
    r.time_s = keep(&rec.time_s, drop);
    r.acc_s_mps2 = rec.acc_s_mps2.as_ref().map(|v| keep(v, drop));
    r.gyr_s_radps = rec.gyr_s_radps.as_ref().map(|v| keep(v, drop));
    r.valid = keep(&rec.valid, drop);
    r
}

/// A tiny deterministic generator (the test must not depend on a crate's RNG version).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Runs of 1–3 lost samples at random, `per_s` runs a second on average (the 400 Hz walk lost 193
/// runs of 1–3 samples, 2.5–10 ms, in 70 s: 2.8 a second).
fn random_gaps(rec: &ImuRecording, per_s: f64, seed: u64) -> (Vec<bool>, usize) {
    let n = rec.len();
    let mut drop = vec![false; n];
    let mut rng = Lcg(seed);
    let p = per_s / rec.sample_rate_hz;
    let mut runs = 0;
    let mut i = 10;
    while i + 10 < n {
        if rng.next() < p {
            let len = 1 + (rng.next() * 3.0) as usize;
            for d in drop.iter_mut().skip(i).take(len) {
                *d = true;
            }
            runs += 1;
            i += len + 1;
        } else {
            i += 1;
        }
    }
    (drop, runs)
}

fn analyse(path: &Path, rec: ImuRecording) -> TrialAnalysis {
    let p = Params { calibration: CalibrationMode::Fixture, ..Default::default() };
    analysis::analyze_raw(path, rec, Side::Right, &p).unwrap()
}

/// The x-io walk (≈ 400 Hz raw) with the gap density inserted at random keeps ≥ 90 % of its strides
/// (the old rule, any gap inside the stride, flagged most of them), and the kept strides' FPAs stay close to
/// those of the intact file. Three seeds.
#[test]
fn xio_with_random_short_gaps_keeps_its_strides() {
    let (path, rec) = xio();
    let clean = analyse(&path, rec.clone());
    let n0 = clean.estimate.strides.len();
    assert!(n0 > 12, "{n0} strides");
    // The file itself loses 2–3 samples about every 0.85 s (its timestamps jump), mostly while the foot is
    // still: none of its strides loses more than 0.04 s while moving.
    let flagged0 = clean.estimate.strides.iter().filter(|s| s.flags.contains(&StrideFlag::AcrossGap)).count();
    assert_eq!(flagged0, 0, "{flagged0} strides of the intact file flagged");
    eprintln!(
        "intact: {n0} strides, {flagged0} flagged across-gap, {} gaps after resampling",
        clean.signals.gaps.len()
    );
    for seed in [1, 2, 3] {
        let (drop, runs) = random_gaps(&rec, 193.0 / 70.0, seed);
        let a = analyse(&path, remove(&rec, &drop));
        let e = &a.estimate;
        let flagged = e.strides.iter().filter(|s| s.flags.contains(&StrideFlag::AcrossGap)).count();
        let with_any_gap = e
            .strides
            .iter()
            .filter(|s| a.signals.gaps.iter().any(|g| g.before_index >= s.start && g.before_index < s.end))
            .count();
        let kept = 1.0 - flagged as f64 / e.strides.len() as f64;
        for s in e.strides.iter().filter(|s| s.flags.contains(&StrideFlag::AcrossGap)) {
            let g = &a.signals.gaps;
            eprintln!(
                "  flagged {}: lost {:.4} s, touches start {} end {} pdp {}; dFPA {:?}",
                s.index,
                fpalab::estimate::lost_time_s(g, s.start, s.end, a.signals.rate_hz, |i| e.stance.in_stance(i)),
                fpalab::estimate::gap_touches(g, s.start),
                fpalab::estimate::gap_touches(g, s.end),
                s.pdp_sample.is_some_and(|i| fpalab::estimate::gap_touches(g, i)),
                s.fpa_traj_deg
                    .zip(
                        clean
                            .estimate
                            .strides
                            .iter()
                            .find(|c| (c.t_start_s - s.t_start_s).abs() < 0.05)
                            .and_then(|c| c.fpa_traj_deg)
                    )
                    .map(|(a, b)| a - b)
            );
        }
        // FPA change of the kept strides against the same stride of the intact file.
        let mut diffs = Vec::new();
        for s in e.strides.iter().filter(|s| !s.flags.contains(&StrideFlag::AcrossGap)) {
            if let (Some(f), Some(c)) = (
                s.fpa_traj_deg,
                clean
                    .estimate
                    .strides
                    .iter()
                    .find(|c| (c.t_start_s - s.t_start_s).abs() < 0.05)
                    .and_then(|c| c.fpa_traj_deg),
            ) {
                diffs.push((f - c).abs());
            }
        }
        diffs.sort_by(f64::total_cmp);
        let p90 = diffs[(diffs.len() * 9) / 10 - 1];
        eprintln!(
            "seed {seed}: {runs} runs removed, {} gaps after resampling; {} strides ({n0} intact), {with_any_gap} hold a gap, {flagged} flagged, kept {:.1} %; |ΔFPA| of kept strides: median {:.3}°, 90th pct {p90:.3}°",
            a.signals.gaps.len(),
            e.strides.len(),
            100.0 * kept,
            diffs[diffs.len() / 2]
        );
        assert!(kept >= 0.9, "seed {seed}: kept {kept}");
        assert!(a.warnings.iter().all(|w| !w.starts_with("plausibility:")), "seed {seed}: {:?}", a.warnings);
        assert!(with_any_gap * 2 > e.strides.len(), "the test needs most strides to hold a gap: {with_any_gap}");
        // Bound: the method's own stride-to-stride SD on real walking (≈ 1°, docs/realdata.md); first measured
        // 0.07–0.46° (printed): a lost run of a few ms changes a kept stride's FPA by less than that.
        assert!(p90 < 1.0, "seed {seed}: 90th percentile |ΔFPA| {p90}");
    }
}

/// A long gap (50 ms, more than `gaps.max_lost_s` = 40 ms) flags its stride, whatever the rate; a gap right at
/// a stride's start flags it even when short; a parameter of 0 s flags every stride that lost anything.
#[test]
fn long_gaps_and_gaps_at_the_fpa_samples_flag() {
    let (path, rec) = xio();
    let clean = analyse(&path, rec.clone());
    let s = &clean.estimate.strides[8];
    let t_mid = 0.5 * (s.t_start_s + s.t_end_s);
    // Remove 50 ms in the middle of stride 8.
    let drop: Vec<bool> = rec.time_s.iter().map(|t| (*t - t_mid).abs() < 0.025).collect();
    let a = analyse(&path, remove(&rec, &drop));
    let hit = a.estimate.strides.iter().find(|x| x.t_start_s <= t_mid && t_mid <= x.t_end_s).unwrap();
    assert!(hit.flags.contains(&StrideFlag::AcrossGap), "{:?}", hit.flags);
    let others = a.estimate.strides.iter().filter(|x| x.flags.contains(&StrideFlag::AcrossGap)).count();

    assert_eq!(others, 1, "only the stride with the gap");
    // A 3-sample gap (7.5 ms) at stride 12's start sample. The gap itself can move the detected mid-stance
    // by a sample (the detector's trailing mean, `stance.signal_mean_s`, spans 7 samples here), so it is put
    // at a few places around the clean start: wherever it touches the start sample of the stride there, that
    // stride is flagged, and at least one place does touch it.
    let s12 = &clean.estimate.strides[12];
    let t0 = s12.t_start_s;
    let first_after = rec.time_s.iter().position(|t| *t > t0 + 1e-6).unwrap();
    let mut touched = 0;
    for shift in 0..6 {
        let from = first_after + shift - 3;
        let drop: Vec<bool> = (0..rec.len()).map(|i| i >= from && i < from + 3).collect();
        let a = analyse(&path, remove(&rec, &drop));
        let hit = a.estimate.strides.iter().find(|x| (x.t_start_s - t0).abs() < 0.02).unwrap();
        if fpalab::estimate::gap_touches(&a.signals.gaps, hit.start) {
            touched += 1;
            assert!(hit.flags.contains(&StrideFlag::AcrossGap), "gap at the start sample: {:?}", hit.flags);
        }
    }
    assert!(touched >= 1, "no placement touched the start sample");
    // The rule in samples, on its own.
    use fpalab::estimate::{gap_matters, lost_time_s};
    use fpalab::model::Gap;
    let g = |before_index, missing_samples| Gap { before_index, missing_samples, t_before_s: 0.0, t_after_s: 0.0 };
    let p = Params::default();
    let gaps = [g(50, 10), g(70, 2)];
    let moving = |_: usize| false;
    assert!((lost_time_s(&gaps, 0, 100, 400.0, moving) - 0.03).abs() < 1e-12);
    assert!(!gap_matters(&gaps, 0, 100, Some(90), 400.0, moving, &p), "30 ms lost, nothing touched");
    assert!(gap_matters(&gaps, 0, 100, Some(90), 200.0, moving, &p), "60 ms lost at 200 Hz");
    // The same gaps inside a mid-stance (samples 40–80) lose nothing.
    assert!(!gap_matters(&gaps, 0, 100, Some(90), 200.0, |i| (40..=80).contains(&i), &p), "lost while still");
    assert!(gap_matters(&gaps, 0, 100, Some(71), 400.0, moving, &p), "the PDP sample follows a gap");
    assert!(gap_matters(&gaps, 50, 100, None, 400.0, moving, &p), "the start sample precedes a gap");
    let mut zero = p.clone();
    zero.gaps.max_lost_s = 0.0;
    assert!(gap_matters(&gaps, 0, 100, Some(90), 400.0, moving, &zero));
    assert!(!gap_matters(&gaps, 0, 40, Some(20), 400.0, moving, &zero), "no gap inside");
}

/// When most strides lose too much (here 50 ms in the middle of every stride of the gaitmap walk, 2 × 20 m
/// of straight walking), the result says so where the user looks, naming the flag and its likely cause.
#[test]
fn most_strides_across_gaps_is_warned_about() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gaitmap/imu_sample.csv");
    let rec = generic::read_with_preset(&path, Preset::GaitmapLeft).unwrap();
    let run = |rec: ImuRecording| {
        let p = Params { calibration: CalibrationMode::Fixture, ..Default::default() };
        analysis::analyze_raw(&path, rec, Side::Left, &p).unwrap()
    };
    let clean = run(rec.clone());
    assert!(clean.warnings.iter().all(|w| !w.starts_with("plausibility:")), "{:?}", clean.warnings);
    let mids: Vec<f64> = clean.estimate.strides.iter().map(|s| 0.5 * (s.t_start_s + s.t_end_s)).collect();
    let drop: Vec<bool> = rec.time_s.iter().map(|t| mids.iter().any(|m| (*t - m).abs() < 0.025)).collect();
    let a = run(remove(&rec, &drop));
    let flagged = a.estimate.strides.iter().filter(|s| s.flags.contains(&StrideFlag::AcrossGap)).count();
    assert!(flagged * 2 > a.estimate.strides.len(), "{flagged} of {}", a.estimate.strides.len());
    let w = a.warnings.iter().find(|w| w.starts_with("plausibility:") && w.contains("out of the summary"));
    let w = w.unwrap_or_else(|| panic!("no warning: {:?}", a.warnings));
    assert!(w.contains("across-gap") && w.contains("samples were lost"), "{w}");
}
