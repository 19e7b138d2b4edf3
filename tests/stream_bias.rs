//! The causal gyroscope bias (issue 17, `orientation.gyro_bias = "causal"`,
//! `fpalab::orientation::bias::CausalGyroBias`): the batch removes, from each sample, the estimate known
//! after it, and the stream (`RawStream::with_causal_bias`) estimates it as the samples come, so the two
//! stay equal stride for stride; and what it costs against the whole-file bias (docs/streaming.md).

mod realdata_common;
mod simcommon;
mod streamcommon;

use fpalab::analysis;
use fpalab::model::{ImuRecording, Side};
use fpalab::orientation::bias::BiasFrom;
use fpalab::params::{CalibrationMode, GyroBias, OrientationSource, Params};
use fpalab::simulate::{self, protocol::TrialKind, SimConfig};
use fpalab::stream::raw::{RawStream, Resampler};
use fpalab::stream::{StreamConfig, StreamEstimator, StreamEvent, StreamSample};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use streamcommon::assert_same_strides;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A simulated DOT walking trial as a raw IMU file would give it: specific force and angular rate (from
/// its `dv`/`dq`), no orientation.
fn simulated_raw(trial: &simulate::TrialSim) -> ImuRecording {
    let mut rec = simulate::to_recording(&trial.imu);
    let (a, g) = fpalab::orientation::raw_acc_gyr(&rec).unwrap();
    (rec.acc_s_mps2, rec.gyr_s_radps) = (Some(a), Some(g));
    (rec.quat_ls, rec.dq, rec.dv_mps, rec.free_acc_l_mps2) = (None, None, None, None);
    rec
}

fn raw_file(file: &str, preset: &str) -> ImuRecording {
    let p = fpalab::io::generic::Preset::from_name(preset).unwrap();
    fpalab::io::generic::read_with_preset(&root().join(file), p).unwrap()
}

fn params(src: OrientationSource, bias: GyroBias) -> Params {
    let mut p = Params::default();
    p.orientation.source = src;
    p.orientation.gyro_bias = bias;
    p.calibration = CalibrationMode::Fixture;
    p
}

/// The recording's samples as a device gives them, through `RawStream` with the causal bias: resampled
/// as they come first when the batch resampled it (at the batch's rate), the lost packets marked.
fn stream_samples(rec: &ImuRecording, rate_hz: f64, resample: bool, p: &Params) -> (Vec<StreamSample>, RawStream) {
    let (acc, gyr) = fpalab::orientation::raw_acc_gyr(rec).unwrap();
    let valid = |i: usize| rec.valid.get(i).copied().unwrap_or(true);
    let strapdown = p.orientation.source != OrientationSource::Vqf;
    let o =
        if strapdown { RawStream::strapdown(Vector3::zeros()) } else { RawStream::new(rate_hz, p, Vector3::zeros()) };
    let mut o = o.with_causal_bias(rate_hz, p);
    let mut out = Vec::new();
    if resample {
        let mut r = Resampler::new(rate_hz);
        let mut grid = Vec::new();
        for i in 0..rec.len() {
            for g in rec.gaps.iter().filter(|g| g.before_index + 1 == i) {
                r.lost_before(g.t_before_s, g.t_after_s);
            }
            r.push(rec.time_s[i], acc[i], gyr[i], valid(i), &mut grid);
        }
        r.finish(&mut grid);
        for g in grid {
            out.push(o.sample(g.time_s, g.acc_s_mps2, g.gyr_s_radps, g.valid, g.missing_before));
        }
    } else {
        let mut missing = vec![0u64; rec.len()];
        for g in &rec.gaps {
            missing[g.before_index + 1] += g.missing_samples;
        }
        for i in 0..rec.len() {
            out.push(o.sample(rec.time_s[i], acc[i], gyr[i], valid(i), missing[i]));
        }
    }
    (out, o)
}

/// With `orientation.gyro_bias = "causal"` the stream (the bias estimated in `RawStream` as the samples
/// come) equals `analyze` (the same causal estimate removed sample by sample): the bias-free rate of every
/// sample to the last bit, the VQF's `q_LS` within 1e-12 rad, every stride (samples, flags, PDP sample,
/// FPAs within 1e-9°), on both gaitmap feet, x-io (resampled as it comes) and simulated raw files (the
/// 3 walking trials of a simulated participant, with lost packets), with the strapdown and the VQF. Where
/// it settles: x-io and the simulator in their first standing (from its first still second, then from
/// VQF's rest once 1 s of rest counts), before the first stride ends; gaitmap only in its final standing
/// (it starts walking after 0.9 s), after its last stride started. At x-io's end the causal rest mean is
/// the whole-file bias (the same samples, the same sums).
#[test]
fn causal_bias_streams_equal_to_the_batch() {
    let sim = simulate::simulate_participant(&SimConfig { participants: 1, ..Default::default() }, 0);
    let mut cases: Vec<(String, ImuRecording, Side, Option<BiasFrom>)> = vec![
        ("gaitmap left".into(), raw_file("tests/data/gaitmap/imu_sample.csv", "gaitmap-left"), Side::Left, None),
        ("gaitmap right".into(), raw_file("tests/data/gaitmap/imu_sample.csv", "gaitmap-right"), Side::Right, None),
        ("x-io".into(), raw_file("tests/data/xio/short_walk.csv", "xio"), Side::Right, Some(BiasFrom::Rest)),
    ];
    for t in sim.trials.iter().filter(|t| t.plan.kind == TrialKind::Walking) {
        cases.push((
            format!("simulated {}", t.plan.name),
            simulated_raw(t),
            sim.participant.side,
            Some(BiasFrom::Rest),
        ));
    }
    assert!(cases.len() >= 6);
    for (name, rec, side, from) in &cases {
        for src in [OrientationSource::Strapdown, OrientationSource::Vqf] {
            let what = format!("{name} {}", src.as_str());
            let p = params(src, GyroBias::Causal);
            let batch = analysis::analyze_raw(Path::new(name), rec.clone(), *side, &p).unwrap();
            let raw = fpalab::orientation::signals_from_raw(rec, &p).unwrap();
            let sig = &batch.signals;
            let (samples, orient) = stream_samples(rec, sig.rate_hz, raw.resampled_from_hz.is_some(), &p);
            assert_eq!(samples.len(), sig.len(), "{what}");
            for (k, s) in samples.iter().enumerate() {
                assert_eq!(s.gyr_s_radps, sig.gyr_s_radps[k], "{what}: sample {k}'s rate");
                if src == OrientationSource::Vqf {
                    assert!(s.quat_ls.angle_to(&sig.quat_ls[k]) < 1e-12, "{what}: sample {k}'s orientation");
                }
            }
            assert_eq!(orient.bias_settled(), raw.gyr_bias_settled.as_ref(), "{what}");
            let settled = raw.gyr_bias_settled.unwrap_or_else(|| panic!("{what}: the bias never settled"));
            let b = &batch.estimate.strides;
            assert!(b.len() > 5, "{what}: {} strides", b.len());
            let last_from = orient.causal_bias().and_then(|c| c.from());
            match from {
                Some(f) => {
                    // first from the standing's first second, then from VQF's rest once it counts
                    assert_eq!(settled.from, BiasFrom::StillPeriod, "{what}");
                    assert_eq!(last_from, Some(*f), "{what}");
                    assert!(settled.time_s < b[0].t_end_s, "{what}: settled at {} s", settled.time_s);
                }
                None => {
                    assert_eq!(settled.from, BiasFrom::StillPeriod, "{what}");
                    assert!(settled.time_s > b[b.len() - 1].t_start_s, "{what}: settled at {} s", settled.time_s);
                }
            }
            assert!(batch.warnings.iter().any(|w| w.contains("gyroscope bias causal")), "{what}: {:?}", batch.warnings);
            let mut cfg =
                StreamConfig::new(sig.rate_hz, *side, batch.estimate.sensor_to_foot.clone(), p.clone(), false);
            cfg.strapdown = src == OrientationSource::Strapdown;
            let mut est = StreamEstimator::new(cfg).unwrap();
            let mut events = Vec::new();
            est.push_all(&samples, &mut events);
            est.finish(&mut events);
            let strides: Vec<_> = events
                .into_iter()
                .filter_map(|e| if let StreamEvent::Stride { stride, .. } = e { Some(stride) } else { None })
                .collect();
            assert_same_strides(&what, &strides, b);
            if name == "x-io" {
                let whole = fpalab::orientation::signals_from_raw(rec, &params(src, GyroBias::WholeFile)).unwrap();
                let (c, w) = (raw.gyr_bias_radps.unwrap(), whole.gyr_bias_radps.unwrap());
                assert!((c - w).norm() <= 1e-15, "{what}: causal {c:?} at the end vs whole-file {w:?}");
            }
            eprintln!(
                "{what}: {} strides equal; bias known from {:.2} s ({}), {} strides start before",
                b.len(),
                settled.time_s,
                settled.from.as_str(),
                b.iter().filter(|s| s.t_start_s < settled.time_s).count()
            );
        }
    }
}

/// Error figures (MAE of the trajectory and PDP FPA, degrees) of `est` against the simulator's truth for
/// the straight truth strides of `trial`, and the number compared.
fn sim_errors(trial: &simulate::TrialSim, est: &fpalab::estimate::Estimate) -> (Vec<f64>, Vec<f64>) {
    let (mut traj, mut pdp) = (Vec::new(), Vec::new());
    for st in trial.plan.strides.iter().filter(|st| !st.turning) {
        let m = est
            .strides
            .iter()
            .find(|x| (x.t_start_s - st.t_start_s).abs() < 0.3 && (x.t_end_s - st.t_end_s).abs() < 0.3);
        if let Some(x) = m {
            traj.extend(x.fpa_traj_deg.map(|f| f - st.fpa_deg));
            pdp.extend(x.fpa_pdp_deg.map(|f| f - st.fpa_deg));
        }
    }
    (traj, pdp)
}

fn mae(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64
}

/// What the causal bias costs against the whole-file one (docs/streaming.md, "The gyroscope bias"):
/// - gaitmap (both feet, fixture calibration, strapdown and VQF; against the foot markers after one offset
///   per foot, as tests/realdata_presets.rs): the causal bias is known only in the final standing, after
///   the walk, so every stride has none removed;
/// - the simulator (3 participants × NW / TI / TO / 10MIN, realistic errors with a 0.2 °/s gyroscope
///   bias, and the same with 1 °/s; raw acc + gyr, strapdown, the optical calibration; against the truth):
///   the bias is known 1 s into the first standing, before the first stride.
///
/// Bounds: the measured MAEs (2026-12-20) + 0.1°, and causal ≤ whole-file + 0.1°.
#[test]
fn what_the_causal_bias_costs() {
    use realdata_common::{data, figures, marker_strides, pair};
    for (preset, side, bound) in
        [("gaitmap-left", Side::Left, [1.13, 1.37]), ("gaitmap-right", Side::Right, [0.97, 1.77])]
    {
        let foot = fpalab::io::generic::Preset::from_name(preset).unwrap();
        let rec = fpalab::io::generic::read_with_preset(&data("gaitmap/imu_sample.csv"), foot).unwrap();
        let (layout, names) = foot.markers().unwrap();
        let mocap = fpalab::io::generic::read_marker_csv(&data("gaitmap/mocap_sample.csv"), &layout).unwrap();
        let ms = marker_strides(&mocap, &names.heel, names.toe.as_deref().unwrap(), side);
        for src in [OrientationSource::Strapdown, OrientationSource::Vqf] {
            let mut out = Vec::new();
            for bias in [GyroBias::WholeFile, GyroBias::Causal] {
                let p = params(src, bias);
                let a = analysis::analyze_raw(&data("gaitmap/imu_sample.csv"), rec.clone(), side, &p).unwrap();
                let (t, d) = (figures(&pair(&a.estimate, &ms, false)), figures(&pair(&a.estimate, &ms, true)));
                out.push((t.mae_deg, d.mae_deg, t.n));
            }
            eprintln!(
                "{preset} {}: trajectory MAE {:.3}° whole-file, {:.3}° causal; PDP {:.3}° / {:.3}° ({} straight strides)",
                src.as_str(),
                out[0].0,
                out[1].0,
                out[0].1,
                out[1].1,
                out[0].2
            );
            assert_eq!(out[0].2, out[1].2, "{preset}: the same strides compared");
            assert!(out[1].0 <= out[0].0 + 0.1 && out[1].1 <= out[0].1 + 0.1, "{preset} {}: {out:?}", src.as_str());
            if src == OrientationSource::Strapdown {
                assert!(out[1].0 <= bound[0] && out[1].1 <= bound[1], "{preset}: {out:?}");
            }
        }
    }
    for (bias_dps, bound) in [(0.2, [1.58, 2.93]), (1.0, [1.58, 2.93])] {
        let mut cfg = SimConfig { participants: 3, ..Default::default() };
        cfg.errors.gyro_bias_dps = bias_dps;
        let mut errs = [(Vec::new(), Vec::new()), (Vec::new(), Vec::new())];
        let (mut before, mut known) = (0usize, Vec::new());
        for k in 0..cfg.participants {
            let s = simulate::simulate_participant(&cfg, k);
            let cal = simcommon::optical(&s);
            for t in s.trials.iter().filter(|t| t.plan.kind == TrialKind::Walking) {
                let rec = simulated_raw(t);
                for (j, bias) in [GyroBias::WholeFile, GyroBias::Causal].into_iter().enumerate() {
                    let p = params(OrientationSource::Strapdown, bias);
                    let raw = fpalab::orientation::signals_from_raw(&rec, &p).unwrap();
                    let e = fpalab::estimate::run(&raw.signals, &cal, s.participant.side, &p).unwrap();
                    let (tr, pd) = sim_errors(t, &e);
                    errs[j].0.extend(tr);
                    errs[j].1.extend(pd);
                    if let Some(st) = raw.gyr_bias_settled {
                        before += e.strides.iter().filter(|x| x.t_start_s < st.time_s).count();
                        known.push(st.time_s);
                    }
                }
            }
        }
        let (w, c) = (&errs[0], &errs[1]);
        eprintln!(
            "simulator, gyroscope bias {bias_dps} °/s (3 × NW/TI/TO/10MIN): trajectory − truth MAE {:.3}° whole-file, \
             {:.3}° causal; PDP {:.3}° / {:.3}° ({} straight strides; the causal bias known after {:.2}–{:.2} s, {before} \
             strides start before)",
            mae(&w.0),
            mae(&c.0),
            mae(&w.1),
            mae(&c.1),
            w.0.len(),
            known.iter().copied().fold(f64::INFINITY, f64::min),
            known.iter().copied().fold(0.0, f64::max),
        );
        assert_eq!(w.0.len(), c.0.len(), "the same strides compared");
        assert_eq!(before, 0, "every simulated trial starts standing");
        assert!(mae(&c.0) <= mae(&w.0) + 0.1 && mae(&c.1) <= mae(&w.1) + 0.1);
        assert!(mae(&c.0) <= bound[0] && mae(&c.1) <= bound[1], "{bias_dps} °/s");
    }
}

/// `fpalab stream FILE` with `orientation.gyro_bias = "causal"` estimates the bias as the samples come,
/// says so in its header and in `--report`, marks the FPAs of strides that started before the bias was
/// known (`before_gyro_bias`), and its stride rows equal `fpalab analyze --out`'s with the same
/// parameters; with the default (`whole-file`) the report says the bias was given up front.
#[cfg(feature = "cli")]
#[test]
fn fpalab_stream_says_which_bias_and_equals_analyze() {
    use serde_json::Value;
    let run = |args: &[&str]| {
        let o =
            std::process::Command::new(env!("CARGO_BIN_EXE_fpalab")).args(args).current_dir(root()).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let dir = tempfile::tempdir().unwrap();
    let toml = |name: &str, bias: GyroBias| {
        let f = dir.path().join(format!("{name}.toml"));
        std::fs::write(&f, params(OrientationSource::Auto, bias).to_toml()).unwrap();
        f.to_str().unwrap().to_string()
    };
    let (causal, whole) = (toml("causal", GyroBias::Causal), toml("whole", GyroBias::WholeFile));
    for (k, (file, preset, side, all_before)) in [
        ("tests/data/gaitmap/imu_sample.csv", "gaitmap-left", "left", true),
        ("tests/data/xio/short_walk.csv", "xio", "right", false),
    ]
    .into_iter()
    .enumerate()
    {
        let out =
            run(&["stream", file, "--preset", preset, "--side", side, "--params", &causal, "--jsonl", "--report"]);
        let lines: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
        let warnings: Vec<&str> =
            lines.iter().filter(|v| v["event"] == "warning").filter_map(|v| v["warning"].as_str()).collect();
        assert!(
            warnings.iter().any(|w| w.contains("the gyroscope bias estimated as the samples come")),
            "{warnings:?}"
        );
        assert!(warnings.iter().any(|w| w.starts_with("gyroscope bias causal")), "{warnings:?}");
        let fpas: Vec<&Value> = lines.iter().filter(|v| v["event"] == "fpa").collect();
        let before = fpas.iter().filter(|v| v["before_gyro_bias"] == true).count();
        assert!(fpas.iter().all(|v| v["before_gyro_bias"].is_boolean()));
        assert_eq!(before, if all_before { fpas.len() } else { 0 }, "{preset}");
        let report = lines.iter().find(|v| v["event"] == "report").unwrap();
        assert_eq!(report["before_gyro_bias"], before);
        assert!(report["gyro_bias"][0]["bias"].as_str().unwrap().starts_with("gyroscope bias causal"), "{report}");
        let strides: Vec<&Value> = lines.iter().filter(|v| v["event"] == "stride").collect();
        let csv = dir.path().join(format!("{k}.csv"));
        run(&[
            "analyze",
            file,
            "--preset",
            preset,
            "--side",
            side,
            "--params",
            &causal,
            "--out",
            csv.to_str().unwrap(),
        ]);
        let text = std::fs::read_to_string(&csv).unwrap();
        assert!(text.contains("gyroscope bias causal"), "the CSV header says which bias");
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
        let text = run(&["stream", file, "--preset", preset, "--side", side, "--params", &whole, "--report"]);
        assert!(text.contains("whole recording's, given up front"), "{text}");
        assert!(!text.contains("before the gyroscope bias was known"), "{text}");
    }
}
