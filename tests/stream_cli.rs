//! `fpalab stream` (issue 17): its stride events equal `fpalab analyze --out` row for row (the CSV column
//! names, FPAs within 1e-9°), standard input gives the same strides as the file, `--report` states the
//! latency per method, and bad input names the line and column.
#![cfg(feature = "cli")]

use serde_json::Value;
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fpalab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fpalab")).args(args).current_dir(root()).output().expect("run fpalab")
}

fn with_stdin(args: &[&str], input: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fpalab"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn fpalab");
    // Write from a thread (the child's output must be read while it reads), and accept a broken pipe: a
    // child that refuses its input exits without reading all of it; the caller checks its output.
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_vec();
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&input);
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

fn events(out: &Output, kind: &str) -> Vec<Value> {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}")))
        .filter(|v| v["event"] == kind)
        .collect()
}

/// The `analyze --out` CSV as JSON-like rows keyed by column name.
fn analyze_rows(args: &[&str]) -> Vec<std::collections::HashMap<String, String>> {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("strides.csv");
    let mut a: Vec<&str> = vec!["analyze"];
    a.extend(args);
    let o = out.to_str().unwrap();
    a.extend(["--out", o]);
    let r = fpalab(&a);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let body: String = text.lines().filter(|l| !l.starts_with('#')).map(|l| format!("{l}\n")).collect();
    let mut rd = csv::Reader::from_reader(body.as_bytes());
    let head: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    rd.records().map(|r| head.iter().cloned().zip(r.unwrap().iter().map(String::from)).collect()).collect()
}

fn num(s: &str) -> Option<f64> {
    (!s.is_empty()).then(|| s.parse().unwrap())
}

/// Every stride of a session trial and of a single file: the stream's `stride` events hold the analyze
/// CSV's columns with the same values (FPAs within 1e-9°, times and flags exact). Also with fpalab's own
/// orientation of the DOT's increments (`orientation.source = "strapdown"`), which the stream computes
/// causally (it says so).
#[test]
fn jsonl_strides_equal_analyze_rows() {
    let dir = tempfile::tempdir().unwrap();
    let sd = dir.path().join("strapdown.toml");
    let mut p = fpalab::params::Params::default();
    p.orientation.source = fpalab::params::OrientationSource::Strapdown;
    std::fs::write(&sd, p.to_toml()).unwrap();
    let sd = sd.to_str().unwrap();
    for args in [
        vec!["sample_sessions/P01", "--trial", "NW"],
        vec!["sample_sessions/P02", "--trial", "TO", "--params", "fpalab"],
        vec!["tests/data/xio/short_walk.csv", "--preset", "xio", "--side", "right", "--calibration", "fixture"],
        vec!["sample_sessions/P01", "--trial", "TO", "--params", sd],
        vec!["sample_sessions/P02/nw.csv", "--side", "right", "--calibration", "none", "--params", sd],
    ] {
        let rows = analyze_rows(&args);
        let mut s: Vec<&str> = vec!["stream"];
        s.extend(&args);
        s.extend(["--jsonl", "--packet", "8"]);
        let o = fpalab(&s);
        if args.contains(&sd) {
            let w = events(&o, "warning");
            assert!(
                w.iter().any(|v| v["warning"].as_str().unwrap().contains("causally, by the strapdown")),
                "{args:?}: {w:?}"
            );
        }
        let strides = events(&o, "stride");
        assert_eq!(rows.len(), strides.len(), "{args:?}");
        assert!(rows.len() > 10, "{args:?}: {} strides", rows.len());
        for (r, j) in rows.iter().zip(&strides) {
            for col in ["participant", "trial", "condition", "side", "calibration", "flags", "source", "excluded"] {
                assert_eq!(r[col], j[col].as_str().unwrap(), "{args:?} stride {}: {col}", r["stride"]);
            }
            assert_eq!(r["stride"], j["stride"].to_string());
            for col in ["t_start_s", "t_end_s", "duration_s", "stride_length_m", "pdp_t_s", "heading_l_deg"] {
                let (a, b) = (num(&r[col]), j[col].as_f64());
                assert!(
                    a == b || (a.unwrap() - b.unwrap()).abs() < 1e-9,
                    "{args:?} stride {}: {col} {a:?} {b:?}",
                    r["stride"]
                );
            }
            for col in ["fpa_pdp_deg", "fpa_traj_deg"] {
                let (a, b) = (num(&r[col]), j[col].as_f64());
                match (a, b) {
                    (Some(a), Some(b)) => {
                        assert!((a - b).abs() <= 1e-9, "{args:?} stride {}: {col} {a} {b}", r["stride"])
                    }
                    (None, None) => {}
                    _ => panic!("{args:?} stride {}: {col} {a:?} vs {b:?}", r["stride"]),
                }
            }
        }
    }
}

/// DOT lines piped into `fpalab stream -` give the strides and flags of the same file streamed from disk;
/// the FPAs differ only by the rate (stated 60 Hz on stdin, 59.999 Hz from the file's timestamps).
#[test]
fn stdin_gives_the_file_strides() {
    let file = "sample_sessions/P01/nw.csv";
    let common = ["--side", "right", "--calibration", "none", "--jsonl"];
    let mut a = vec!["stream", file];
    a.extend(common);
    let from_file = events(&fpalab(&a), "stride");
    let mut b = vec!["stream", "-"];
    b.extend(common);
    let from_stdin = events(&with_stdin(&b, &std::fs::read(root().join(file)).unwrap()), "stride");
    assert_eq!(from_file.len(), from_stdin.len());
    assert!(from_file.len() > 30);
    let mut worst: f64 = 0.0;
    for (x, y) in from_file.iter().zip(&from_stdin) {
        assert_eq!(x["t_start_s"], y["t_start_s"]);
        assert_eq!(x["flags"], y["flags"]);
        for col in ["fpa_pdp_deg", "fpa_traj_deg"] {
            if let (Some(p), Some(q)) = (x[col].as_f64(), y[col].as_f64()) {
                worst = worst.max((p - q).abs());
            }
        }
    }
    eprintln!("stdin vs file: largest FPA difference {worst:.2e}°");
    assert!(worst > 0.0 && worst < 0.01, "{worst}");
}

/// Raw IMU lines on standard input (`--preset`) are oriented causally as they come (the strapdown in the
/// estimator or the 6D VQF, the gyroscope bias estimated as the samples come, x-io resampled as it comes at
/// `orientation.resample_hz`) and give `fpalab analyze --out`'s rows with the same parameters: gaitmap left
/// (auto = strapdown) and right (VQF) at the layout's 204.8 Hz, x-io at 400 Hz; the header says how, the
/// strides before the bias was known are marked (all of gaitmap's, none of x-io's).
#[test]
fn stdin_raw_lines_are_oriented_causally_and_equal_analyze() {
    let dir = tempfile::tempdir().unwrap();
    let toml = |name: &str, body: &str| {
        let f = dir.path().join(format!("{name}.toml"));
        std::fs::write(&f, body).unwrap();
        f.to_str().unwrap().to_string()
    };
    let auto = toml("auto", "[orientation]\ngyro_bias = \"causal\"\n");
    let vqf = toml("vqf", "[orientation]\nsource = \"vqf\"\ngyro_bias = \"causal\"\n");
    let hz400 = toml("hz400", "[orientation]\ngyro_bias = \"causal\"\nresample_hz = 400.0\n");
    for (k, (file, preset, side, p, note, all_before)) in [
        ("tests/data/gaitmap/imu_sample.csv", "gaitmap-left", "left", &auto, "at the layout's 204.8 Hz", true),
        ("tests/data/gaitmap/imu_sample.csv", "gaitmap-right", "right", &vqf, "by the 6D VQF", true),
        ("tests/data/xio/short_walk.csv", "xio", "right", &hz400, "resampled as they come at 400 Hz", false),
    ]
    .into_iter()
    .enumerate()
    {
        let common = ["--preset", preset, "--side", side, "--calibration", "none", "--params", p];
        let o = with_stdin(
            &[&["stream", "-", "--jsonl", "--report"][..], &common[..]].concat(),
            &std::fs::read(root().join(file)).unwrap(),
        );
        assert!(o.status.success(), "{preset}: {}", String::from_utf8_lossy(&o.stderr));
        let warnings: Vec<String> =
            events(&o, "warning").iter().filter_map(|v| v["warning"].as_str().map(String::from)).collect();
        assert!(warnings.iter().any(|w| w.contains(note) && w.contains("causally")), "{preset}: {warnings:?}");
        let fpas = events(&o, "fpa");
        let before = fpas.iter().filter(|v| v["before_gyro_bias"] == true).count();
        assert_eq!(before, if all_before { fpas.len() } else { 0 }, "{preset}");
        let report = &events(&o, "report")[0];
        assert!(report["gyro_bias"][0]["bias"].as_str().unwrap().starts_with("gyroscope bias causal"), "{report}");
        let strides = events(&o, "stride");
        let csv = dir.path().join(format!("{k}.csv"));
        let a = fpalab(&[&["analyze", file, "--out", csv.to_str().unwrap()][..], &common[..]].concat());
        assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut rows = text.lines().filter(|l| !l.starts_with('#'));
        let head: Vec<&str> = rows.next().unwrap().split(',').collect();
        let rows: Vec<Vec<&str>> = rows.map(|l| l.split(',').collect()).collect();
        assert!(rows.len() > 10, "{preset}");
        assert_eq!(rows.len(), strides.len(), "{preset}");
        for (r, s) in rows.iter().zip(&strides) {
            for col in ["t_start_s", "t_end_s", "fpa_pdp_deg", "fpa_traj_deg", "stride_length_m", "flags"] {
                let k = head.iter().position(|h| *h == col).unwrap();
                let (a, b) = (r[k], &s[col]);
                match (a.parse::<f64>(), b.as_f64()) {
                    (Ok(x), Some(y)) => assert!((x - y).abs() <= 1e-9, "{preset} {col}: {x} vs {y}"),
                    _ => assert_eq!(a, b.as_str().unwrap_or(""), "{preset} {col}"),
                }
            }
        }
        eprintln!("{preset} from standard input: {} rows equal to analyze's", rows.len());
    }
}

/// What standard input still cannot do is refused with what to do, not streamed with other numbers than
/// `analyze` gives: fpalab's own orientation from DOT lines; raw lines with timestamps from a column (x-io)
/// and no rate given up front (`orientation.resample_hz` or `--rate`); the whole-file gyroscope bias; the
/// vendor orientation for raw lines. The DOT's own orientation still streams.
#[test]
fn stdin_refuses_what_it_cannot_compute() {
    let dir = tempfile::tempdir().unwrap();
    let toml = |name: &str, body: &str| {
        let f = dir.path().join(format!("{name}.toml"));
        std::fs::write(&f, body).unwrap();
        f.to_str().unwrap().to_string()
    };
    let refused = |args: &[&str], file: &str, needles: &[&str]| {
        let head: Vec<u8> = std::fs::read(root().join(file)).unwrap().into_iter().take(2000).collect();
        let o = with_stdin(&[&["stream", "-", "--calibration", "none"][..], args].concat(), &head);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "`{n}` in {err}");
        }
    };
    for source in ["strapdown", "vqf"] {
        let p = toml(source, &format!("[orientation]\nsource = \"{source}\"\n"));
        refused(
            &["--side", "right", "--params", &p],
            "sample_sessions/P01/nw.csv",
            &[&format!("orientation.source = \"{source}\""), "--preset", "fpalab stream FILE"],
        );
    }
    let causal = toml("causal", "[orientation]\ngyro_bias = \"causal\"\n");
    refused(
        &["--side", "right", "--preset", "xio", "--params", &causal],
        "tests/data/xio/short_walk.csv",
        &["column `Time (s)`", "orientation.resample_hz", "--rate HZ"],
    );
    refused(
        &["--side", "left", "--preset", "gaitmap-left"],
        "tests/data/gaitmap/imu_sample.csv",
        &["orientation.gyro_bias = \"whole-file\"", "orientation.gyro_bias = \"causal\""],
    );
    let vendor = toml("vendor", "[orientation]\nsource = \"vendor\"\ngyro_bias = \"causal\"\n");
    refused(
        &["--side", "left", "--preset", "gaitmap-left", "--params", &vendor],
        "tests/data/gaitmap/imu_sample.csv",
        &["no orientation", "orientation.source = \"vendor\""],
    );
    // The device's own orientation still streams.
    let p = toml("vendor-dot", "[orientation]\nsource = \"vendor\"\n");
    let file = std::fs::read(root().join("sample_sessions/P01/nw.csv")).unwrap();
    let o = with_stdin(&["stream", "-", "--side", "right", "--calibration", "none", "--jsonl", "--params", &p], &file);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(events(&o, "stride").len() > 30);
}

/// `--report`: the latency of each method in ms and the processing time per sample; the JSON report has
/// the same fields, and the trajectory FPA comes within a stride of the next mid-stance.
#[test]
fn report_states_latencies() {
    let o = fpalab(&["stream", "sample_sessions/P01", "--trial", "TO", "--report"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in ["PDP FPA", "trajectory", "final flags", "µs per sample", "stillness known 3 samples (50 ms)"] {
        assert!(text.contains(needle), "`{needle}` in\n{text}");
    }
    let r = events(&fpalab(&["stream", "sample_sessions/P01", "--trial", "TO", "--report", "--jsonl"]), "report");
    assert_eq!(r.len(), 1);
    let traj = r[0]["latency_traj"]["median_ms"].as_f64().unwrap();
    let pdp = r[0]["latency_pdp"]["median_ms"].as_f64().unwrap();
    assert!(traj > 50.0 && traj < 600.0, "{traj}");
    assert!(pdp > traj, "{pdp} {traj}");
    assert!(r[0]["us_per_sample"].as_f64().unwrap() > 0.0);
    // The early PDP (heijs2023, the thesis PDP): sooner than the final one, and mostly equal to it.
    let early = r[0]["latency_pdp_early"]["median_ms"].as_f64().unwrap();
    assert!(early > 0.0 && early < pdp, "early {early} ms vs final {pdp} ms");
    let (same, n) = (r[0]["pdp_early_equal_final"].as_u64().unwrap(), r[0]["pdp_early_compared"].as_u64().unwrap());
    assert!(n > 20 && same * 10 >= n * 9, "{same} of {n}");
    assert!(text.contains("PDP early") && text.contains("equals the final one in"), "{text}");
    // Each `pdp-early` event comes before its stride's `fpa` event, with the same PDP where they agree.
    let o = fpalab(&["stream", "sample_sessions/P01", "--trial", "TO", "--jsonl"]);
    let all: Vec<Value> =
        String::from_utf8_lossy(&o.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let mut checked = 0;
    for (k, e) in all.iter().enumerate().filter(|(_, v)| v["event"] == "pdp-early") {
        let f =
            all[k..].iter().find(|v| v["event"] == "fpa" && v["t_start_s"] == e["t_start_s"]).expect("its fpa event");
        if f["pdp_sample"] == e["pdp_sample"] {
            assert!((f["fpa_pdp_deg"].as_f64().unwrap() - e["fpa_pdp_deg"].as_f64().unwrap()).abs() < 1e-9);
            assert!(f["known_at_s"].as_f64() > e["known_at_s"].as_f64());
            checked += 1;
        }
    }
    assert!(checked > 20, "{checked}");
    // tan2021's corrected PDP needs the stride's end: no early event.
    let o = fpalab(&["stream", "sample_sessions/P01", "--trial", "TO", "--jsonl", "--params", "tan2021"]);
    assert!(events(&o, "pdp-early").is_empty());
}

/// Bad input: a bad number on standard input names its line and column (exit 1); standard input without
/// --side, and a calibration that needs the whole walk, are refused with the reason; bad usage exits 2.
#[test]
fn bad_input_is_named() {
    let text = "OutputRate:,60Hz\nPacketCounter,SampleTimeFine,Quat_W,Quat_X,Quat_Y,Quat_Z,dq_W,dq_X,dq_Y,dq_Z,dv[1],dv[2],dv[3]\n\
                1,1000,1,0,0,0,1,0,0,0,0,0,0.16\n2,17667,1,0,zero,0,1,0,0,0,0,0,0.16\n";
    let o = with_stdin(&["stream", "-", "--side", "left", "--calibration", "none"], text.as_bytes());
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("line 4, column 5") && e.contains("zero"), "{e}");
    let o = with_stdin(&["stream", "-", "--calibration", "none"], text.as_bytes());
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--side"));
    let o = with_stdin(&["stream", "-", "--side", "left", "--calibration", "dynamic"], text.as_bytes());
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("whole walk"));
    assert_eq!(fpalab(&["stream", "sample_sessions/P01", "--packet", "many"]).status.code(), Some(2));
    let h = fpalab(&["stream", "--help"]);
    assert!(h.status.success() && String::from_utf8_lossy(&h.stdout).contains("--realtime"));
}

/// The feedback simulation: every `feedback` event follows its stride's `fpa` event; recomputed here from
/// the FPA events (mean of up to 3 straight strides, gated when this or the previous stride turns by more
/// than 20° or both together do) it gives the same cues; the summary counts them, and against the optical
/// FPA of the 10-minute trial some feedback is judged.
#[test]
fn feedback_simulation() {
    let o = fpalab(&["stream", "sample_sessions/P01", "--trial", "10MIN", "--feedback", "10:20", "--jsonl"]);
    let all: Vec<Value> = events(&o, "fpa").into_iter().chain(events(&o, "feedback")).collect();
    let fpas: Vec<&Value> = all.iter().filter(|v| v["event"] == "fpa").collect();
    let fbs: Vec<&Value> = all.iter().filter(|v| v["event"] == "feedback").collect();
    assert_eq!(fpas.len(), fbs.len());
    let (mut window, mut yaws): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let (mut given, mut fired, mut gated) = (0u64, 0u64, 0u64);
    for (f, d) in fpas.iter().zip(&fbs) {
        assert_eq!(f["stride"], d["stride"]);
        assert_eq!(f["known_at_s"], d["t_s"], "feedback when the FPA is known");
        let yaw = f["yaw_change_deg"].as_f64().unwrap();
        yaws.push(yaw);
        let last2 = &yaws[yaws.len().saturating_sub(2)..];
        let g = last2.iter().any(|y| y.abs() > 20.0) || last2.iter().sum::<f64>().abs() > 20.0;
        assert_eq!(d["gated"].as_bool().unwrap(), g, "stride {}", f["stride"]);
        if g {
            window.clear();
            gated += 1;
            assert!(d["cue"].is_null());
            continue;
        }
        let Some(v) = f["fpa_traj_deg"].as_f64() else {
            assert!(d["cue"].is_null());
            continue;
        };
        window.push(v);
        if window.len() > 3 {
            window.remove(0);
        }
        let m = window.iter().sum::<f64>() / window.len() as f64;
        let cue = if m < 10.0 {
            "toe-out-more"
        } else if m > 20.0 {
            "toe-in-more"
        } else {
            "in-band"
        };
        assert_eq!(d["cue"], cue, "stride {}", f["stride"]);
        assert!((d["value_deg"].as_f64().unwrap() - m).abs() < 1e-9);
        given += 1;
        fired += (cue != "in-band") as u64;
    }
    let s = events(&o, "feedback-summary");
    assert_eq!(s.len(), 1);
    let s = &s[0];
    assert_eq!(
        (s["given"].as_u64(), s["fired"].as_u64(), s["gated"].as_u64()),
        (Some(given), Some(fired), Some(gated))
    );
    assert!(given > 50 && gated > 50, "{given} given, {gated} gated");
    let (compared, wrong, missed) =
        (s["compared"].as_u64().unwrap(), s["wrong"].as_u64().unwrap(), s["missed"].as_u64().unwrap());
    assert!(s["optical"].as_bool().unwrap() && compared > 30, "{s}");
    assert!(wrong <= fired && wrong + missed < compared, "{s}");
    let text =
        fpalab(&["stream", "sample_sessions/P01", "--trial", "NW", "--feedback", "10:20", "--feedback-rule", "last"]);
    let t = String::from_utf8_lossy(&text.stdout);
    assert!(
        t.contains("feedback (band 10–20°, last stride, trajectory)") && t.contains("against the optical FPA"),
        "{t}"
    );
    assert_eq!(fpalab(&["stream", "sample_sessions/P01", "--feedback", "20:10"]).status.code(), Some(2));
}

/// `--calibration walking`: the stream says when the walking calibration settled (a `calibration-settled`
/// event before any FPA, within the first 20 strides), the report repeats it with its angle to the
/// whole-trial (batch) walking calibration, and standard input (a live stream, no whole walk to look at)
/// settles the same way, from the same samples, at the same stride.
#[test]
fn the_walking_calibration_settles_and_says_when() {
    let file = "sample_sessions/P01/10min.csv";
    let o = fpalab(&["stream", file, "--side", "right", "--calibration", "walking", "--jsonl", "--report"]);
    let all: Vec<Value> =
        String::from_utf8_lossy(&o.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let k = all.iter().position(|v| v["event"] == "calibration-settled").expect("a calibration-settled event");
    assert!(all[..k].iter().all(|v| v["event"] == "warning"), "nothing but warnings before it");
    let c = &all[k];
    assert_eq!(c["criterion_met"], true);
    let strides = c["strides"].as_u64().unwrap();
    assert!((5..=20).contains(&strides), "settled after {strides} strides");
    assert!(c["tilt"].as_str().unwrap().contains("still period"), "{c}");
    let fpas: Vec<&Value> = all.iter().filter(|v| v["event"] == "fpa").collect();
    assert!(fpas.len() > 400 && fpas.iter().all(|f| f["known_at_s"].as_f64() >= c["known_at_s"].as_f64()));
    let r = all.iter().find(|v| v["event"] == "report").unwrap();
    // The strides held back until it settled are reported apart: they are the strides that ended before
    // the settling moment, their FPAs came at it, and the latencies of the others do not include them.
    let t_settled = c["known_at_s"].as_f64().unwrap();
    let held: Vec<&&Value> = fpas.iter().filter(|f| f["held_back"] == true).collect();
    assert!(
        held.len() + 3 >= strides as usize && held.len() < strides as usize,
        "{} held back of {strides}",
        held.len()
    );
    for f in &fpas {
        let (end, known) = (f["t_end_s"].as_f64().unwrap(), f["known_at_s"].as_f64().unwrap());
        if f["held_back"] == true {
            assert_eq!(known, t_settled, "{f}");
            assert!(t_settled - end > 0.6, "{f}: a held-back stride ended well before the settling");
        } else {
            assert!(known - end < 2.0, "{f}: latency of a stride not held back");
        }
    }
    let ms = |k: &str, f: &str| r[k][f].as_f64().unwrap();
    assert_eq!(r["latency_held_back"]["n"].as_u64(), Some(held.len() as u64));
    assert_eq!(r["latency_traj"]["n"].as_u64(), Some((fpas.len() - held.len()) as u64));
    assert!(ms("latency_traj", "max_ms") < 2000.0 && ms("latency_held_back", "max_ms") > 5000.0, "{r}");
    let w = &r["walking_settled"][0];
    assert_eq!(w["strides"], c["strides"]);
    let deg = w["deg_from_whole_trial"].as_f64().unwrap();
    assert!(deg > 0.0 && deg < 5.0, "{deg}° from the whole trial's calibration");
    // Standard input: the same samples, the same settling.
    let b = ["stream", "-", "--side", "right", "--calibration", "walking", "--jsonl"];
    let s = events(&with_stdin(&b, &std::fs::read(root().join(file)).unwrap()), "calibration-settled");
    assert_eq!(s.len(), 1);
    assert_eq!(
        (s[0]["strides"].clone(), s[0]["swing_samples"].clone()),
        (c["strides"].clone(), c["swing_samples"].clone())
    );
    // Text: the line that says so.
    let t = fpalab(&["stream", "sample_sessions/P01", "--trial", "NW", "--calibration", "walking", "--report"]);
    let t = String::from_utf8_lossy(&t.stdout);
    assert!(t.contains("walking calibration settled after"), "{t}");
    assert!(t.contains("held back") && t.contains("(held back for the walking calibration)"), "{t}");
}
