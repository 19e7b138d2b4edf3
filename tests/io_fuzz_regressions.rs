//! Robustness of the readers on hostile input: property tests that feed random bytes and mutated real files to
//! the DOT, DOT Server, MT Manager, generic raw-IMU and marker CSV, QTM, C3D, manifest and review.toml parsers and require a `Result` (never a panic), plus inputs
//! that panicked (or would have) an earlier version, kept as regression tests.
//!
//! The number of cases per property is `PROPTEST_CASES` (default 256 here); a long run:
//! `PROPTEST_CASES=20000 cargo test --release --no-default-features --test io_fuzz_regressions`.

use fpalab::io;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn real(sub: &str) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(sub);
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            !p.file_name().unwrap().to_str().unwrap().to_ascii_lowercase().starts_with("licen")
                && !p.file_name().unwrap().to_str().unwrap().starts_with("Copyright")
        })
        .collect();
    v.sort();
    v.into_iter().map(|p| std::fs::read(p).unwrap()).collect()
}

const MANIFEST: &str = r#"participant = "P01"
side = "right"
[calibration]
static_imu = "static.csv"
static_mocap = "static.tsv"
dynamic_imu = "dynamic.csv"
fixture_yaw_offset_deg = 0.0
[markers]
heel = "HEE"
first_metatarsal = "FM1"
[markers.sensor_cluster]
CL1 = [25.0, 18.0, 20.0]
[lab]
walkway_min_m = -0.6
walkway_max_m = 1.5
[[trial]]
name = "NW"
condition = "natural"
imu = "nw.csv"
mocap = "nw.tsv"
sync_offset_s = 0.1
"#;

/// Tokens that tend to hit edge cases of the text formats.
const TOKENS: &[&str] = &[
    ",",
    ", ",
    "\t",
    "\n",
    "\r\n",
    "",
    "NaN",
    "-nan",
    "inf",
    "-1",
    "0",
    "00000",
    "4294967295",
    "4294967296",
    "18446744073709551615",
    "-9223372036854775808",
    "1e308",
    "4.77E-5",
    "PacketCounter",
    "SampleTimeFine",
    "Quat_W",
    "dv[1]",
    "Mat[1][1]",
    "MARKER_NAMES",
    "FREQUENCY\t",
    "EVENT\t",
    "NO_OF_FRAMES\t",
    "Frame\tTime",
    "// Update Rate:",
    "OutputRate:,",
    "sep=,",
    "\u{feff}",
    "©",
    "\"",
    "[",
    "]",
    "=",
    "[[trial]]",
    "é",
];

#[derive(Debug, Clone)]
enum Mutation {
    Flip(usize, u8),
    Insert(usize, usize),
    Delete(usize, usize),
    Truncate(usize),
    DuplicateLine(usize),
    Overwrite(usize, u8),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::Flip(p, b)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(p, t)| Mutation::Insert(p, t)),
        (any::<usize>(), 1usize..64).prop_map(|(p, n)| Mutation::Delete(p, n)),
        any::<usize>().prop_map(Mutation::Truncate),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::Overwrite(p, b)),
    ]
}

fn apply(mut b: Vec<u8>, ms: &[Mutation]) -> Vec<u8> {
    for m in ms {
        let n = b.len().max(1);
        match *m {
            Mutation::Flip(p, x) => {
                if !b.is_empty() {
                    b[p % n] ^= x | 1;
                }
            }
            Mutation::Overwrite(p, x) => {
                if !b.is_empty() {
                    b[p % n] = x;
                }
            }
            Mutation::Insert(p, t) => {
                let at = p % (b.len() + 1);
                b.splice(at..at, TOKENS[t].bytes());
            }
            Mutation::Delete(p, k) => {
                let at = p % n;
                let end = (at + k).min(b.len());
                if at < end {
                    b.drain(at..end);
                }
            }
            Mutation::Truncate(p) => b.truncate(p % n),
            Mutation::DuplicateLine(p) => {
                let at = p % n;
                let start = b[..at.min(b.len())].iter().rposition(|&c| c == b'\n').map(|i| i + 1).unwrap_or(0);
                let end = b[start..].iter().position(|&c| c == b'\n').map(|i| start + i + 1).unwrap_or(b.len());
                let line = b[start..end].to_vec();
                b.splice(start..start, line);
            }
        }
    }
    b
}

/// Every parser on the same bytes; each must return, not panic. Errors must name the file.
fn all_parsers(bytes: &[u8]) {
    let p = Path::new("fuzz-input");
    for r in [
        io::dot::parse(p, bytes).map(|_| ()),
        io::mtmanager::parse(p, bytes).map(|_| ()),
        io::parse_imu(p, bytes).map(|_| ()),
        io::qtm::parse(p, bytes, &io::qtm::QtmOptions::default()).map(|_| ()),
        io::qtm::parse(
            p,
            bytes,
            &io::qtm::QtmOptions {
                marker_names: Some(vec!["A".into(), "B C".into()]),
                rate_hz: Some(100.0),
                ..Default::default()
            },
        )
        .map(|_| ()),
        io::c3d::parse(p, bytes).map(|_| ()),
        io::parse_mocap(p, bytes).map(|_| ()),
        io::manifest::parse_session(Path::new("/nonexistent/session.toml"), bytes, false).map(|_| ()),
        io::dot_server::parse(p, bytes, None).map(|_| ()),
        io::generic::parse_imu_csv(p, bytes, &io::generic::Preset::GaitmapLeft.layout()).map(|_| ()),
        io::generic::parse_imu_csv(p, bytes, &io::generic::Preset::Xio.layout()).map(|_| ()),
        io::generic::parse_marker_csv(p, bytes, &io::generic::MarkerLayout::gaitmap()).map(|_| ()),
        fpalab::review::parse(p, bytes).map(|_| ()),
    ] {
        if let Err(e) = r {
            let s = e.to_string();
            assert!(s.contains("fuzz-input") || s.contains("session.toml"), "message without the file: {s}");
        }
    }
}

fn cases(default: u32) -> ProptestConfig {
    let n = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default);
    ProptestConfig { cases: n, failure_persistence: None, ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(cases(256))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        all_parsers(&bytes);
    }

    #[test]
    fn random_token_soup_never_panics(toks in proptest::collection::vec(0..TOKENS.len(), 0..200)) {
        let s: String = toks.iter().map(|&t| TOKENS[t]).collect();
        all_parsers(s.as_bytes());
    }

    #[test]
    fn mutated_dot_and_mtmanager_never_panic(k in 0usize..3, ms in proptest::collection::vec(mutation(), 1..8)) {
        let files = real("dot");
        let b = apply(files[k % files.len()].clone(), &ms);
        let _ = io::parse_imu(Path::new("m.csv"), &b);
        let _ = io::dot::parse(Path::new("m.csv"), &b);
        let _ = io::mtmanager::parse(Path::new("m.txt"), &b);
    }

    #[test]
    fn mutated_qtm_never_panics(k in 0usize..4, ms in proptest::collection::vec(mutation(), 1..8)) {
        let files = real("qtm");
        let b = apply(files[k % files.len()].clone(), &ms);
        let _ = io::parse_mocap(Path::new("m.tsv"), &b);
        let _ = io::qtm::parse(Path::new("m.tsv"), &b, &io::qtm::QtmOptions { marker_names: Some((0..31).map(|i| format!("M{i}")).collect()), rate_hz: None, ..Default::default() });
    }

    #[test]
    fn mutated_c3d_never_panics(k in 0usize..2, ms in proptest::collection::vec(mutation(), 1..6), hdr in proptest::collection::vec((0usize..3072, any::<u8>()), 0..12)) {
        let files = real("c3d");
        let mut b = files[k % files.len()].clone();
        // Most damage in the header and parameter blocks, where the structure is.
        for (p, v) in hdr {
            if p < b.len() { b[p] = v; }
        }
        let b = apply(b, &ms);
        let _ = io::c3d::parse(Path::new("m.c3d"), &b);
    }

    #[test]
    fn mutated_manifest_never_panics(ms in proptest::collection::vec(mutation(), 1..8)) {
        let b = apply(MANIFEST.as_bytes().to_vec(), &ms);
        let _ = io::manifest::parse_session(Path::new("/nonexistent/session.toml"), &b, false);
    }
}

// ---- regressions: overflow panics found by reviewing the readers for the fuzz targets (kept as tests) ----

#[test]
fn regression_packet_counter_near_u64_max() {
    // Accumulating the unwrapped counter overflowed when the first value was near u64::MAX.
    let s =
        "PacketCounter,SampleTimeFine,Acc_X,Acc_Y,Acc_Z\n18446744073709551615,0,0,0,1\n18446744071562067968,10,0,0,1\n";
    let e = io::parse_imu(Path::new("r.csv"), s.as_bytes()).unwrap_err().to_string();
    assert!(e.contains("r.csv:2:1") && e.contains("PacketCounter"), "{e}");
}

#[test]
fn regression_qtm_frame_i64_min() {
    // `(frame - 1)` overflowed for frame i64::MIN; so would `frame - first_frame` from i64::MIN to i64::MAX.
    let s = "FREQUENCY\t100\nMARKER_NAMES\tA\nEVENT\te\t-9223372036854775808\t0\nFrame\tTime\tA X\tA Y\tA Z\n\
             -9223372036854775808\t0\t1\t2\t3\n9223372036854775807\t1\t1\t2\t3\n";
    let r = io::qtm::parse(Path::new("r.tsv"), s.as_bytes(), &Default::default()).unwrap();
    assert_eq!(r.time_s[0], 0.0);
    assert!(r.time_s[1].is_finite() && r.time_s[1] > 0.0);
    assert!(r.metadata["start_time_s"].parse::<f64>().unwrap() < 0.0);
    assert_eq!(r.events[0].time_s, 0.0);
}

#[test]
fn regression_c3d_huge_dimensions_and_event_time() {
    let base = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/c3d/Eb015pi.c3d")).unwrap();
    // Header event time 1e30 s: the frame number saturates instead of overflowing.
    let mut b = base.clone();
    b[304..308].copy_from_slice(&1e30f32.to_le_bytes());
    let r = io::c3d::parse(Path::new("r.c3d"), &b).unwrap();
    assert_eq!(r.events[0].frame, Some(i64::MAX));
    // POINT:USED = 0 would let a huge frame count allocate without reading any bytes.
    let mut b = base;
    b[2] = 0;
    b[3] = 0;
    let _ = io::c3d::parse(Path::new("r.c3d"), &b);
}

#[test]
fn regression_c3d_parameter_dimensions_overflow() {
    // Found by `mutated_c3d_never_panics`: the product of a parameter's dimensions overflowed usize
    // (9 dimensions of 255). Now a bounds error; the parameter section stops there and the error that follows
    // (no data start) says so.
    let mut b = vec![0u8; 1536];
    b[0] = 2;
    b[1] = 0x50;
    b[20..24].copy_from_slice(&100f32.to_le_bytes());
    let p = 512;
    b[p..p + 4].copy_from_slice(&[0, 0x50, 1, 84]);
    let mut e = vec![5u8, (-1i8) as u8];
    e.extend_from_slice(b"POINT");
    e.extend_from_slice(&3u16.to_le_bytes());
    e.push(0);
    e.extend_from_slice(&[4u8, 1]);
    e.extend_from_slice(b"USED");
    e.extend_from_slice(&20u16.to_le_bytes());
    e.extend_from_slice(&[2u8, 9]);
    e.extend_from_slice(&[255u8; 9]);
    b[p + 4..p + 4 + e.len()].copy_from_slice(&e);
    let err = io::c3d::parse(Path::new("dims.c3d"), &b).unwrap_err().to_string();
    assert!(err.contains("dims.c3d") && err.contains("USED") && err.contains("stopped early"), "{err}");
}

/// What the fuzz target named `target` (`fuzz/fuzz_targets/<target>.rs`) does with its input, in a test build
/// (overflow checks on): the same parser, options picked by the same leading byte, the same follow-up call.
fn as_fuzz_target(target: &str, data: &[u8]) {
    match target {
        "dot" => drop(io::dot::parse(Path::new("fuzz.csv"), data)),
        "mtmanager" => drop(io::mtmanager::parse(Path::new("fuzz.txt"), data)),
        "c3d" => drop(io::c3d::parse(Path::new("fuzz.c3d"), data)),
        "manifest" => drop(io::manifest::parse_session(Path::new("/nonexistent/session.toml"), data, false)),
        "review" => drop(fpalab::review::parse(Path::new("review.toml"), data)),
        "dot_server" => {
            let p = Path::new("fuzz.csv");
            let _ = io::dot_server::sensors(p, data);
            if let Ok(r) = io::dot_server::parse(p, data, None) {
                let _ = fpalab::signal::inertial::from_recording(&r);
            }
        }
        "generic" => {
            let Some((&pick, rest)) = data.split_first() else { return };
            let p = Path::new("fuzz.csv");
            let (preset, _) = io::generic::Preset::ALL[pick as usize % io::generic::Preset::ALL.len()];
            if let Ok(r) = io::generic::parse_imu_csv(p, rest, &preset.layout()) {
                let _ = fpalab::signal::inertial::from_recording(&r);
            }
            let _ = io::generic::parse_marker_csv(p, rest, &io::generic::MarkerLayout::gaitmap());
        }
        "qtm" => {
            let (opts, body) = match data.split_first() {
                Some((&b, rest)) if b & 1 == 1 => (
                    io::qtm::QtmOptions {
                        marker_names: Some(vec!["A".into(), "B c".into()]),
                        rate_hz: Some(100.0),
                        strict: b & 2 == 2,
                    },
                    rest,
                ),
                Some((&b, rest)) => (io::qtm::QtmOptions { strict: b & 2 == 2, ..Default::default() }, rest),
                None => (io::qtm::QtmOptions::default(), data),
            };
            let _ = io::qtm::parse(Path::new("fuzz.tsv"), body, &opts);
        }
        other => panic!("no fuzz target named {other}"),
    }
}

/// Replays every file of `root/<target>/` through its fuzz target's code and through every parser; returns
/// the number of files per target and the files that panicked.
fn replay_corpora(root: &Path) -> (Vec<(String, usize)>, Vec<PathBuf>) {
    let mut counts = Vec::new();
    let mut failed = Vec::new();
    let mut dirs: Vec<_> = std::fs::read_dir(root).expect("corpus folder").map(|d| d.unwrap().path()).collect();
    dirs.sort();
    for dir in dirs {
        let target = dir.file_name().unwrap().to_string_lossy().into_owned();
        let mut n = 0;
        for f in std::fs::read_dir(&dir).unwrap() {
            let path = f.unwrap().path();
            let b = std::fs::read(&path).unwrap();
            let ok = std::panic::catch_unwind(|| {
                as_fuzz_target(&target, &b);
                all_parsers(&b);
            });
            if ok.is_err() {
                failed.push(path);
            }
            n += 1;
        }
        counts.push((target, n));
    }
    (counts, failed)
}

/// The minimised corpora of all eight fuzz targets (`tests/data/fuzz_corpus/<target>/`, made with
/// `cargo fuzz cmin` after the runs `fuzz/README.md` lists) replayed in this test build, where integer
/// overflow panics: the fuzz builds run without debug assertions, so an overflow there wraps silently.
/// Runs in every `cargo test`.
#[test]
fn replay_committed_fuzz_corpora_with_overflow_checks() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz_corpus");
    let (counts, failed) = replay_corpora(&root);
    eprintln!("replayed {counts:?}");
    let names: Vec<&str> = counts.iter().map(|(t, _)| t.as_str()).collect();
    assert_eq!(names, ["c3d", "dot", "dot_server", "generic", "manifest", "mtmanager", "qtm", "review"]);
    assert!(counts.iter().all(|(_, n)| *n > 0), "an empty corpus: {counts:?}");
    assert!(failed.is_empty(), "panicked on {failed:?}");
}

/// The same for a local, unminimised corpus (`fuzz/corpus/<target>/`, not in git: made by `cargo fuzz run`).
/// `cargo test --no-default-features --test io_fuzz_regressions -- --ignored`.
#[test]
#[ignore = "needs fuzz/corpus from a local cargo fuzz run"]
fn replay_local_fuzz_corpora_with_overflow_checks() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    let (counts, failed) = replay_corpora(&root);
    eprintln!("replayed {counts:?}");
    assert!(counts.iter().any(|(_, n)| *n > 0));
    assert!(failed.is_empty(), "panicked on {failed:?}");
}

#[test]
fn regression_c3d_group_id_minus_128() {
    // Found by `cargo fuzz run c3d` (replayed with overflow checks): a parameter-section entry with group id
    // −128 made `-gid` overflow i8. The file (2.6 kB, a mutated Eb015pi) now reads or fails with a message.
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz/c3d_group_id_minus_128.c3d");
    let b = std::fs::read(&p).unwrap();
    all_parsers(&b);
    match io::c3d::parse(&p, &b) {
        Ok(r) => assert!(!r.markers.is_empty()),
        Err(e) => assert!(e.to_string().contains("c3d_group_id_minus_128.c3d"), "{e}"),
    }
    // The same entry built by hand: group −128 named `G`, then a parameter of it.
    let mut b = vec![0u8; 1536];
    b[0] = 2;
    b[1] = 0x50;
    b[20..24].copy_from_slice(&100f32.to_le_bytes());
    b[512..516].copy_from_slice(&[0, 0x50, 1, 84]);
    let mut e = vec![1u8, 0x80, b'G'];
    e.extend_from_slice(&3u16.to_le_bytes());
    e.push(0);
    b[516..516 + e.len()].copy_from_slice(&e);
    let err = io::c3d::parse(Path::new("g.c3d"), &b).unwrap_err().to_string();
    assert!(err.starts_with("g.c3d"), "{err}");
}
