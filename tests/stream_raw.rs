//! Raw IMUs in the stream (issue 17): the gaitmap recordings (accelerometer + gyroscope, no device
//! orientation), oriented sample by sample by `stream::raw::RawStream` (6D VQF) and streamed, give
//! `analyze`'s strides with `orientation.source = "vqf"`: the same orientation, so the same strides and
//! FPAs within 1e-9°. The one thing taken from the whole file is the gyroscope bias, given up front.

use fpalab::analysis;
use fpalab::model::Side;
use fpalab::params::{CalibrationMode, OrientationSource, Params};
use fpalab::stream::raw::RawStream;
use fpalab::stream::{StreamConfig, StreamEstimator, StreamEvent};
use std::path::PathBuf;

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

/// `fpalab stream FILE` on a raw file with `orientation.source = "vqf"` orients it sample by sample and
/// says so; its stride rows equal `fpalab analyze --out`'s (same parameters); with the default (strapdown)
/// orientation a warning says the orientation is replayed from the whole file.
#[cfg(feature = "cli")]
#[test]
fn fpalab_stream_on_a_raw_file_with_vqf_is_causal_and_equals_analyze() {
    use serde_json::Value;
    let run = |args: &[&str]| {
        let o =
            std::process::Command::new(env!("CARGO_BIN_EXE_fpalab")).args(args).current_dir(root()).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        o
    };
    let dir = tempfile::tempdir().unwrap();
    let toml = dir.path().join("vqf.toml");
    let mut p = Params::default();
    p.orientation.source = OrientationSource::Vqf;
    p.calibration = CalibrationMode::Fixture;
    std::fs::write(&toml, p.to_toml()).unwrap();
    let file = "tests/data/gaitmap/imu_sample.csv";
    let t = toml.to_str().unwrap();
    let o = run(&["stream", file, "--preset", "gaitmap-left", "--params", t, "--jsonl"]);
    let lines: Vec<Value> =
        String::from_utf8_lossy(&o.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert!(
        lines.iter().any(|v| v["event"] == "warning"
            && v["warning"].as_str().unwrap_or("").contains("oriented sample by sample (6D VQF, causal)")),
        "no causal-orientation note"
    );
    let strides: Vec<&Value> = lines.iter().filter(|v| v["event"] == "stride").collect();
    let csv = dir.path().join("a.csv");
    run(&["analyze", file, "--preset", "gaitmap-left", "--params", t, "--out", csv.to_str().unwrap()]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut rows = text.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<&str> = rows.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = rows.map(|l| l.split(',').collect()).collect();
    assert!(rows.len() > 5);
    assert_eq!(rows.len(), strides.len());
    for (r, s) in rows.iter().zip(&strides) {
        for col in ["t_start_s", "t_end_s", "fpa_pdp_deg", "fpa_traj_deg", "flags"] {
            let k = head.iter().position(|h| *h == col).unwrap();
            let (a, b) = (r[k], &s[col]);
            match (a.parse::<f64>(), b.as_f64()) {
                (Ok(x), Some(y)) => assert!((x - y).abs() <= 1e-9, "{col}: {x} vs {y}"),
                _ => assert_eq!(a, b.as_str().unwrap_or(""), "{col}"),
            }
        }
    }
    // The default orientation (strapdown) is replayed, and the stream says so.
    let o = run(&["stream", file, "--preset", "gaitmap-left"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("computed from the whole file and replayed"));
}
