//! Raw IMUs in the stream (issue 17): recordings with accelerometer + gyroscope and no device
//! orientation, oriented causally in the stream, give `analyze`'s strides (FPAs within 1e-9°):
//! - `orientation.source = "vqf"`: `stream::raw::RawStream` runs the 6D VQF sample by sample (gaitmap);
//! - `"strapdown"` (what `auto` picks for a raw file): the estimator integrates the gyroscope itself and
//!   spreads each stance's tilt correction over the stride before it when that stance ends
//!   (`StreamConfig::strapdown`; gaitmap and x-io).
//!
//! What is taken from the whole file, given up front: the gyroscope bias, and for x-io the resampling
//! onto the file's mean rate (the stream gets the batch's resampled samples).

use fpalab::analysis;
use fpalab::model::Side;
use fpalab::params::{CalibrationMode, OrientationSource, Params};
use fpalab::stream::raw::RawStream;
use fpalab::stream::{StreamConfig, StreamEstimator, StreamEvent, StreamSample};
use std::path::PathBuf;
mod streamcommon;
use streamcommon::assert_same_strides;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn raw_gaitmap_streams_with_a_causal_vqf_equal_to_the_batch() {
    let path = root().join("tests/data/gaitmap/imu_sample.csv");
    for (preset, side) in [("gaitmap-left", Side::Left), ("gaitmap-right", Side::Right)] {
        let mut p = Params::default();
        p.orientation.source = OrientationSource::Vqf;
        p.calibration = CalibrationMode::Fixture;
        p.stance.recover_missed = false;
        let batch = analysis::analyze_raw_file(&path, Some(preset), side, &p).unwrap();
        let rec = fpalab::io::generic::read_with_preset(&path, fpalab::io::generic::Preset::from_name(preset).unwrap())
            .unwrap();
        let raw = fpalab::orientation::signals_from_raw(&rec, &p).unwrap();
        assert!(raw.resampled_from_hz.is_none(), "gaitmap is on a regular grid");
        let bias = raw.gyr_bias_radps.unwrap_or_default();
        let (acc, gyr) = (rec.acc_s_mps2.as_ref().unwrap(), rec.gyr_s_radps.as_ref().unwrap());
        let sig = &batch.signals;
        assert_eq!(sig.len(), rec.len());
        let mut orient = RawStream::new(sig.rate_hz, &p, bias);
        let cfg = StreamConfig::new(sig.rate_hz, side, batch.estimate.sensor_to_foot.clone(), p.clone(), false);
        let mut est = StreamEstimator::new(cfg).unwrap();
        let mut events = Vec::new();
        let mut max_q = 0.0f64;
        for i in 0..rec.len() {
            let s = orient.sample(rec.time_s[i], acc[i], gyr[i], rec.valid.get(i).copied().unwrap_or(true), 0);
            max_q = max_q.max(s.quat_ls.angle_to(&sig.quat_ls[i]));
            est.push(&s, &mut events);
        }
        est.finish(&mut events);
        assert!(max_q < 1e-12, "{preset}: orientation {max_q:e} rad from the batch's");
        let strides: Vec<_> = events
            .iter()
            .filter_map(|e| if let StreamEvent::Stride { stride, .. } = e { Some(stride) } else { None })
            .collect();
        let b = &batch.estimate.strides;
        assert!(b.len() > 5, "{preset}: {} strides", b.len());
        assert_eq!(strides.len(), b.len(), "{preset}");
        for (x, y) in strides.iter().zip(b) {
            assert_eq!((x.start, x.end, &x.flags), (y.start, y.end, &y.flags), "{preset}");
            for (u, v) in [(x.fpa_pdp_deg, y.fpa_pdp_deg), (x.fpa_traj_deg, y.fpa_traj_deg)] {
                match (u, v) {
                    (Some(u), Some(v)) => assert!((u - v).abs() <= 1e-9, "{preset} stride {}: {u} vs {v}", y.index),
                    (u, v) => assert_eq!(u, v),
                }
            }
        }
        eprintln!("{preset}: {} strides equal, orientation within {max_q:e} rad", b.len());
    }
}

/// The stream's strides (`Stride` events), the samples at which their FPAs were known, its tilt
/// corrections; panics on an early PDP when `no_early`.
fn run_stream(
    cfg: StreamConfig,
    samples: &[StreamSample],
    no_early: bool,
) -> (Vec<fpalab::estimate::Stride>, Vec<usize>, Vec<f64>) {
    let mut est = StreamEstimator::new(cfg).unwrap();
    let mut events = Vec::new();
    let mut corr = Vec::new();
    let take_new = |est: &StreamEstimator, corr: &mut Vec<f64>| {
        let (n, recent) = est.tilt_corrections();
        let recent: Vec<f64> = recent.collect();
        let new = n - corr.len();
        assert!(new <= recent.len(), "{new} new tilt corrections, {} kept", recent.len());
        corr.extend_from_slice(&recent[recent.len() - new..]);
    };
    for s in samples {
        est.push(s, &mut events);
        take_new(&est, &mut corr);
    }
    est.finish(&mut events);
    take_new(&est, &mut corr);
    let mut strides = Vec::new();
    let mut known = Vec::new();
    for e in events {
        match e {
            StreamEvent::Stride { stride, .. } => strides.push(stride),
            StreamEvent::Fpa(f) => known.push(f.known_at_sample),
            StreamEvent::EarlyPdp(_) => assert!(!no_early, "no early PDP with the strapdown"),
            _ => {}
        }
    }
    (strides, known, corr)
}

/// The causal strapdown in the stream (`StreamConfig::strapdown`) gives the batch's strides with
/// `orientation.source = "strapdown"` on both gaitmap feet (204.8 Hz) and x-io (resampled): the samples go
/// in with the gyroscope bias removed and a wrong `quat_ls` (which the strapdown must ignore). The tilt
/// corrections are the batch's, and every FPA is known at the same sample as with the batch's whole-file
/// orientation replayed: the causal tilt reset costs no latency.
#[test]
fn raw_files_stream_with_a_causal_strapdown_equal_to_the_batch() {
    let wrong = nalgebra::UnitQuaternion::from_euler_angles(0.4, -0.3, 1.2);
    for (file, preset, side) in [
        ("tests/data/gaitmap/imu_sample.csv", "gaitmap-left", Side::Left),
        ("tests/data/gaitmap/imu_sample.csv", "gaitmap-right", Side::Right),
        ("tests/data/xio/short_walk.csv", "xio", Side::Right),
    ] {
        for (set, recover) in [("heijs2023", true), ("heijs2023", false), ("fpalab", true)] {
            let mut p = fpalab::params::preset(set).unwrap();
            p.orientation.source = OrientationSource::Strapdown;
            p.calibration = CalibrationMode::Fixture;
            p.stance.recover_missed = recover;
            let what = format!("{preset} {set} recovery {recover}");
            let path = root().join(file);
            let batch = analysis::analyze_raw_file(&path, Some(preset), side, &p).unwrap();
            let rec =
                fpalab::io::generic::read_with_preset(&path, fpalab::io::generic::Preset::from_name(preset).unwrap())
                    .unwrap();
            let raw = fpalab::orientation::signals_from_raw(&rec, &p).unwrap();
            assert_eq!(raw.source, OrientationSource::Strapdown);
            let sig = &batch.signals;
            let miss = fpalab::stream::replay::missing_before(sig);
            let samples: Vec<StreamSample> = (0..sig.len())
                .map(|i| StreamSample { quat_ls: wrong, ..fpalab::stream::replay::sample_of(sig, i, miss[i]) })
                .collect();
            let cfg = StreamConfig::new(sig.rate_hz, side, batch.estimate.sensor_to_foot.clone(), p.clone(), false);
            let (strides, known, corr) = run_stream(cfg.clone().with_strapdown(), &samples, true);
            let b = &batch.estimate.strides;
            assert!(b.len() > 5, "{what}: {} strides", b.len());
            assert_same_strides(&what, &strides, b);
            assert_eq!(corr.len(), raw.tilt_corrections_deg.len(), "{what}: tilt resets");
            for (x, y) in corr.iter().zip(&raw.tilt_corrections_deg) {
                assert!((x - y).abs() <= 1e-12, "{what}: tilt correction {x} vs {y}");
            }
            // The same FPAs at the same moments as with the whole file's orientation replayed.
            let given: Vec<StreamSample> =
                (0..sig.len()).map(|i| fpalab::stream::replay::sample_of(sig, i, miss[i])).collect();
            let (s2, known2, _) = run_stream(cfg, &given, false);
            assert_same_strides(&what, &s2, b);
            assert_eq!(known, known2, "{what}: FPAs known at the same samples");
            let med = |v: &[f64]| {
                let mut v = v.to_vec();
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            eprintln!("{what}: {} strides equal, {} tilt resets (median {:.2}°)", b.len(), corr.len(), med(&corr));
        }
    }
}

/// `fpalab stream FILE` on a raw file resamples (x-io) and orients it causally and says so, and its stride
/// rows equal `fpalab analyze --out`'s (same parameters): gaitmap with the VQF and with the default
/// (`auto`: strapdown), x-io (resampled as it comes at the whole file's mean rate, given up front) with
/// both.
#[cfg(feature = "cli")]
#[test]
fn fpalab_stream_on_raw_files_is_causal_and_equals_analyze() {
    use serde_json::Value;
    let run = |args: &[&str]| {
        let o =
            std::process::Command::new(env!("CARGO_BIN_EXE_fpalab")).args(args).current_dir(root()).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        o
    };
    let dir = tempfile::tempdir().unwrap();
    let params = |name: &str, src: OrientationSource| {
        let toml = dir.path().join(format!("{name}.toml"));
        let mut p = Params::default();
        p.orientation.source = src;
        p.calibration = CalibrationMode::Fixture;
        std::fs::write(&toml, p.to_toml()).unwrap();
        toml.to_str().unwrap().to_string()
    };
    let (vqf, auto) = (params("vqf", OrientationSource::Vqf), params("auto", OrientationSource::Auto));
    for (k, (file, preset, p, note)) in [
        (
            "tests/data/gaitmap/imu_sample.csv",
            "gaitmap-left",
            &vqf,
            "oriented sample by sample, causally, by the 6D VQF",
        ),
        ("tests/data/gaitmap/imu_sample.csv", "gaitmap-right", &auto, "causally, by the strapdown"),
        ("tests/data/xio/short_walk.csv", "xio", &auto, "Hz (the whole recording's mean rate, given up front"),
        ("tests/data/xio/short_walk.csv", "xio", &vqf, "causally, by the 6D VQF"),
    ]
    .into_iter()
    .enumerate()
    {
        let side: &[&str] = if preset == "xio" { &["--side", "right"] } else { &[] };
        let o = run(&[&["stream", file, "--preset", preset, "--params", p, "--jsonl"], side].concat());
        let lines: Vec<Value> =
            String::from_utf8_lossy(&o.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
        let warnings: Vec<&str> =
            lines.iter().filter(|v| v["event"] == "warning").filter_map(|v| v["warning"].as_str()).collect();
        assert!(warnings.iter().any(|w| w.contains(note)), "{preset}: no `{note}` in {warnings:?}");
        assert!(!warnings.iter().any(|w| w.contains("replayed")), "{preset}: {warnings:?}");
        let strides: Vec<&Value> = lines.iter().filter(|v| v["event"] == "stride").collect();
        let csv = dir.path().join(format!("{k}.csv"));
        run(&[&["analyze", file, "--preset", preset, "--params", p, "--out", csv.to_str().unwrap()], side].concat());
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut rows = text.lines().filter(|l| !l.starts_with('#'));
        let head: Vec<&str> = rows.next().unwrap().split(',').collect();
        let rows: Vec<Vec<&str>> = rows.map(|l| l.split(',').collect()).collect();
        assert!(rows.len() > 5, "{preset}");
        assert_eq!(rows.len(), strides.len(), "{preset}");
        for (r, s) in rows.iter().zip(&strides) {
            for col in ["t_start_s", "t_end_s", "fpa_pdp_deg", "fpa_traj_deg", "flags"] {
                let k = head.iter().position(|h| *h == col).unwrap();
                let (a, b) = (r[k], &s[col]);
                match (a.parse::<f64>(), b.as_f64()) {
                    (Ok(x), Some(y)) => assert!((x - y).abs() <= 1e-9, "{preset} {col}: {x} vs {y}"),
                    _ => assert_eq!(a, b.as_str().unwrap_or(""), "{preset} {col}"),
                }
            }
        }
    }
}

/// x-io's irregular timestamps resampled as they come (`stream::raw::Resampler`) give the batch's
/// resampled samples to the last bit (times, both channels, validity, the lost samples of long
/// intervals) at the whole file's mean rate (the batch's for this file, given up front), at a nominal
/// 400 Hz and at 100 Hz; each grid sample is given within T/2 plus one input interval of its time. The
/// same for a DOT file with lost packets (P01 TO: `dv`/`dq`, the packets lost marked as the batch marks
/// them, at its mean rate and at 60 Hz). With
/// `orientation.resample_hz = 400` (a rate the batch takes too, so nothing comes from the whole file but
/// the bias) the whole chain — resampling, bias, causal strapdown, estimator — equals `analyze`.
#[test]
fn xio_resampled_as_it_comes_equals_the_batch() {
    use fpalab::stream::raw::{GridSample, Resampler};
    let path = root().join("tests/data/xio/short_walk.csv");
    let preset = fpalab::io::generic::Preset::from_name("xio").unwrap();
    let rec = fpalab::io::generic::read_with_preset(&path, preset).unwrap();
    let (acc, gyr) = (rec.acc_s_mps2.clone().unwrap(), rec.gyr_s_radps.clone().unwrap());
    let valid = if rec.valid.len() == rec.len() { rec.valid.clone() } else { vec![true; rec.len()] };
    let mean_rate = (rec.len() - 1) as f64 / rec.duration_s();
    let max_interval = rec.time_s.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    let stream = |rate: f64| -> (Vec<GridSample>, f64) {
        let mut r = Resampler::new(rate);
        let (mut out, mut buf, mut late) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..rec.len() {
            r.push(rec.time_s[i], acc[i], gyr[i], valid[i], &mut buf);
            for g in buf.drain(..) {
                late.push(rec.time_s[i] - g.time_s);
                out.push(g);
            }
        }
        r.finish(&mut out);
        late.sort_by(f64::total_cmp);
        eprintln!("{rate:.2} Hz: a grid sample given {:.1} ms (median) after its time", 1e3 * late[late.len() / 2]);
        (out, late[late.len() - 1])
    };
    for rate in [mean_rate, 400.0, 100.0] {
        let b = fpalab::signal::resample::resample_recording(&rec, rate).unwrap();
        let (s, late) = stream(rate);
        assert_eq!(s.len(), b.len(), "{rate} Hz");
        let mut missing = vec![0u64; b.len()];
        for g in &b.gaps {
            if let Some(m) = missing.get_mut(g.before_index + 1) {
                *m += g.missing_samples;
            }
        }
        let (ba, bg) = (b.acc_s_mps2.as_ref().unwrap(), b.gyr_s_radps.as_ref().unwrap());
        for (k, g) in s.iter().enumerate() {
            assert_eq!(g.time_s, b.time_s[k], "{rate} Hz, sample {k}: time");
            assert_eq!((g.acc_s_mps2, g.gyr_s_radps), (ba[k], bg[k]), "{rate} Hz, sample {k}");
            assert_eq!((g.valid, g.missing_before), (b.valid[k], missing[k]), "{rate} Hz, sample {k}");
        }
        let lost: u64 = missing.iter().sum();
        assert!(late <= 0.5 / rate + max_interval + 1e-12, "{rate} Hz: a grid sample came {late} s after its time");
        eprintln!(
            "{rate:.2} Hz: {} samples equal ({lost} lost samples marked), at most {:.1} ms late",
            s.len(),
            late * 1e3
        );
        if rate == mean_rate {
            assert!(lost > 0, "x-io has intervals longer than two periods");
        }
    }
    // A DOT trial with lost packets, from its increments.
    let dot = fpalab::io::read_imu(&root().join("sample_sessions/P01/to.csv")).unwrap();
    assert!(!dot.gaps.is_empty(), "P01 TO has lost packets");
    let (da, dg) = fpalab::orientation::raw_acc_gyr(&dot).unwrap();
    let mut work = dot.clone();
    (work.acc_s_mps2, work.gyr_s_radps) = (Some(da.clone()), Some(dg.clone()));
    let dv = if dot.valid.len() == dot.len() { dot.valid.clone() } else { vec![true; dot.len()] };
    for rate in [(dot.len() - 1) as f64 / dot.duration_s(), 60.0] {
        let b = fpalab::signal::resample::resample_recording(&work, rate).unwrap();
        let mut r = Resampler::new(rate);
        let mut s = Vec::new();
        for i in 0..dot.len() {
            for g in dot.gaps.iter().filter(|g| g.before_index + 1 == i) {
                r.lost_before(g.t_before_s, g.t_after_s);
            }
            r.push(dot.time_s[i], da[i], dg[i], dv[i], &mut s);
        }
        r.finish(&mut s);
        let mut missing = vec![0u64; b.len()];
        for g in &b.gaps {
            if let Some(m) = missing.get_mut(g.before_index + 1) {
                *m += g.missing_samples;
            }
        }
        assert_eq!(s.len(), b.len(), "P01 TO at {rate} Hz");
        let (ba, bg) = (b.acc_s_mps2.as_ref().unwrap(), b.gyr_s_radps.as_ref().unwrap());
        for (k, g) in s.iter().enumerate() {
            assert_eq!((g.time_s, g.acc_s_mps2, g.gyr_s_radps), (b.time_s[k], ba[k], bg[k]), "P01 TO {rate} Hz {k}");
            assert_eq!((g.valid, g.missing_before), (b.valid[k], missing[k]), "P01 TO {rate} Hz, sample {k}");
        }
        let lost: u64 = missing.iter().sum();
        assert!(lost > 0);
        eprintln!("P01 TO at {rate:.2} Hz: {} samples equal ({lost} lost samples marked)", s.len());
    }
    // The whole chain with a rate given in the parameters.
    let mut p = Params::default();
    p.orientation.source = OrientationSource::Strapdown;
    p.orientation.resample_hz = 400.0;
    p.calibration = CalibrationMode::Fixture;
    let batch = analysis::analyze_raw_file(&path, Some("xio"), Side::Right, &p).unwrap();
    let raw = fpalab::orientation::signals_from_raw(&rec, &p).unwrap();
    assert_eq!(raw.resampled_from_hz.map(|_| raw.signals.rate_hz), Some(400.0));
    let mut orient = RawStream::strapdown(raw.gyr_bias_radps.unwrap_or_default());
    let samples: Vec<StreamSample> = stream(400.0)
        .0
        .iter()
        .map(|g| orient.sample(g.time_s, g.acc_s_mps2, g.gyr_s_radps, g.valid, g.missing_before))
        .collect();
    let cfg = StreamConfig::new(400.0, Side::Right, batch.estimate.sensor_to_foot.clone(), p, false).with_strapdown();
    let (strides, _, _) = run_stream(cfg, &samples, true);
    assert!(batch.estimate.strides.len() > 5);
    assert_same_strides("x-io at 400 Hz", &strides, &batch.estimate.strides);
}
