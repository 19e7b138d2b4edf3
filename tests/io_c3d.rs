//! C3D reader: the real files in tests/data/c3d (checked against c3dio where c3dio reads them), and
//! synthetic files in the three processor formats with integer and float storage.

use fpalab::io;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/c3d").join(name)
}

/// Our reader and c3dio agree on every marker of every frame (positions and the missing pattern).
fn same_as_c3dio(path: &Path, r: &fpalab::model::MocapRecording) {
    let c = c3dio::C3d::load(path.to_str().unwrap()).unwrap();
    assert_eq!(c.points.frame_rate as f64, r.rate_hz);
    for (k, m) in r.markers.iter().enumerate() {
        assert_eq!(c.points.labels[k].trim(), m.name);
        for (f, p) in m.positions_m.iter().enumerate() {
            let q = c.points.points.get(f, k).unwrap();
            match p {
                None => assert!(q.residual < 0.0, "{} frame {f}", m.name),
                Some(p) => {
                    assert!(q.residual >= 0.0);
                    for i in 0..3 {
                        assert!((p[i] * 1000.0 - q.point[i] as f64).abs() < 1e-3, "{} frame {f}", m.name);
                    }
                }
            }
        }
    }
}

#[test]
fn eb015pi_integer_storage_residual_flags() {
    let p = data("Eb015pi.c3d");
    let r = io::read_mocap(&p).unwrap();
    assert_eq!(r.source.format, "C3D");
    assert_eq!(r.len(), 450);
    assert_eq!(r.rate_hz, 50.0);
    assert_eq!(r.markers.len(), 26, "POINT:USED, not the 48 POINT:LABELS");
    assert_eq!(r.markers[0].name, "RFT1");
    assert_eq!(r.markers[25].name, "pv4");
    // Raw int16 (2983, 2722, 449) × scale 0.0833333358 mm.
    let p0 = r.markers[0].positions_m[0].unwrap();
    let s = 0.0833333358168602f64 * 1e-3;
    assert!((p0.x - 2983.0 * s).abs() < 1e-12 && (p0.y - 2722.0 * s).abs() < 1e-12 && (p0.z - 449.0 * s).abs() < 1e-12);
    let missing: usize = r.markers.iter().map(|m| m.positions_m.iter().filter(|p| p.is_none()).count()).sum();
    assert_eq!(missing, 226, "points with residual < 0");
    // The file starts at frame 1: its clock and the recording's time agree.
    assert_eq!(r.time_s[0], 0.0);
    assert!((r.time_s[449] - 449.0 / 50.0).abs() < 1e-12);
    assert_eq!(r.metadata["first_frame"], "1");
    assert_eq!(r.metadata["start_time_s"].parse::<f64>().unwrap(), 0.0);
    let labels: Vec<&str> = r.events.iter().map(|e| e.label.as_str()).collect();
    assert_eq!(labels, ["RIC", "RHS", "RTO"]);
    assert!((r.events[1].time_s - 5.4).abs() < 1e-6);
    // Event frame numbers and times agree on the same origin.
    for e in &r.events {
        let f = e.frame.unwrap();
        assert!((e.time_s - (f - 1) as f64 / 50.0).abs() <= 0.5 / 50.0, "{e:?}");
    }
    assert!(r.source.dialect.iter().any(|d| d.contains("integer storage")));
    same_as_c3dio(&p, &r);
}

#[test]
fn qualisys_float_storage_with_events() {
    let p = data("Qualisys_ezc3d.c3d");
    let r = io::read_mocap(&p).unwrap();
    assert_eq!(r.len(), 340);
    assert_eq!(r.rate_hz, 200.0);
    assert_eq!(r.markers.len(), 55);
    for m in ["L_FCC", "L_FM1", "L_FM5", "R_FCC", "R_FM1", "R_FM5"] {
        assert!(r.marker(m).is_some(), "{m}");
    }
    let p0 = r.markers[0].positions_m[0].unwrap();
    assert!((p0.x + 0.22012261962890625).abs() < 1e-12 && (p0.z - 0.8463361206054688).abs() < 1e-12);
    let last = r.markers[54].positions_m[339].unwrap();
    assert!((last.x - 2.198347412109375).abs() < 1e-12);
    // The trial starts at frame 705 (TRIAL:ACTUAL_START_FIELD): times count from that first frame, as for every
    // recording, and the absolute start is kept in the metadata.
    assert_eq!(r.time_s[0], 0.0);
    assert!((r.time_s[339] - 339.0 / 200.0).abs() < 1e-12);
    assert_eq!(r.metadata["first_frame"], "705");
    assert!((r.metadata["start_time_s"].parse::<f64>().unwrap() - 704.0 / 200.0).abs() < 1e-12);
    assert_eq!(r.events.len(), 7, "EVENT:TIMES read (c3dio reports them as 0)");
    assert_eq!(r.events[0].label, "LHS");
    // EVENT:TIMES says 3.59 s on the file's clock (0 at frame 1): 0.07 s after the first frame (3.52 s).
    assert!((r.events[0].time_s - (3.59 - 3.52)).abs() < 1e-6, "{}", r.events[0].time_s);
    assert_eq!(r.events[0].frame, Some(719), "the file's absolute frame number");
    let start = r.metadata["first_frame"].parse::<i64>().unwrap();
    for e in &r.events {
        assert!(e.time_s >= 0.0 && e.time_s <= r.duration_s(), "{e:?} inside the recording");
        // The event's frame, counted from the first frame of the data, is at the event's time.
        let k = e.frame.unwrap() - start;
        assert!((r.time_s[k as usize] - e.time_s).abs() <= 0.5 / 200.0, "{e:?}");
    }
    same_as_c3dio(&p, &r);
}

// ---- a minimal C3D writer for the processor formats the real files do not cover ----

#[derive(Clone, Copy, PartialEq)]
enum Proc {
    Intel,
    Dec,
    Mips,
}

fn i16b(p: Proc, v: i16) -> [u8; 2] {
    if p == Proc::Mips {
        v.to_be_bytes()
    } else {
        v.to_le_bytes()
    }
}

fn f32b(p: Proc, v: f32) -> [u8; 4] {
    match p {
        Proc::Intel => v.to_le_bytes(),
        Proc::Mips => v.to_be_bytes(),
        Proc::Dec => {
            if v == 0.0 {
                return [0; 4];
            }
            let a = (v * 4.0).to_le_bytes();
            [a[2], a[3], a[0], a[1]]
        }
    }
}

fn param(p: Proc, gid: i8, name: &str, ty: i8, dims: &[u8], data: &[u8]) -> Vec<u8> {
    let mut rest = vec![ty as u8, dims.len() as u8];
    rest.extend_from_slice(dims);
    rest.extend_from_slice(data);
    rest.push(0); // description length
    let mut e = vec![name.len() as u8, gid as u8];
    e.extend_from_slice(name.as_bytes());
    e.extend_from_slice(&i16b(p, (rest.len() + 2) as i16));
    e.extend(rest);
    e
}

fn group(p: Proc, gid: i8, name: &str) -> Vec<u8> {
    let mut e = vec![name.len() as u8, (-gid) as u8];
    e.extend_from_slice(name.as_bytes());
    e.extend_from_slice(&i16b(p, 3));
    e.push(0);
    e
}

/// A 100 Hz file's header (data from block 4) and the start of its parameter section: the processor byte and
/// the POINT group's USED, SCALE (negative: float storage) and RATE. More than 65535 frames saturate the
/// header's 16-bit frame count at 65535, as writers do.
fn header_and_point_group(
    p: Proc,
    n_points: usize,
    analog_per_frame: usize,
    n_frames: usize,
    scale: f32,
) -> (Vec<u8>, Vec<u8>) {
    let mut h = vec![0u8; 512];
    h[0] = 2;
    h[1] = 0x50;
    h[2..4].copy_from_slice(&i16b(p, n_points as i16));
    h[4..6].copy_from_slice(&i16b(p, analog_per_frame as i16));
    h[6..8].copy_from_slice(&i16b(p, 1));
    h[8..10].copy_from_slice(&i16b(p, n_frames.min(65535) as u16 as i16));
    h[12..16].copy_from_slice(&f32b(p, scale));
    h[16..18].copy_from_slice(&i16b(p, 4));
    h[20..24].copy_from_slice(&f32b(p, 100.0));
    let mut ps =
        vec![0u8, 0x50, 2, 83 + [Proc::Intel, Proc::Dec, Proc::Mips].iter().position(|&q| q == p).unwrap() as u8 + 1];
    ps.extend(group(p, 1, "POINT"));
    ps.extend(param(p, 1, "USED", 2, &[], &i16b(p, n_points as i16)));
    ps.extend(param(p, 1, "SCALE", 4, &[], &f32b(p, scale)));
    ps.extend(param(p, 1, "RATE", 4, &[], &f32b(p, 100.0)));
    (h, ps)
}

fn build(p: Proc, float: bool, units: &str, pts: &[[f32; 4]], n_frames: usize, events: &[(f32, &str)]) -> Vec<u8> {
    build_with(p, float, units, pts, n_frames, events, &[])
}

/// As [`build`], with more parameters (`extra`: group and parameter entries written after the others).
fn build_with(
    p: Proc,
    float: bool,
    units: &str,
    pts: &[[f32; 4]],
    n_frames: usize,
    events: &[(f32, &str)],
    extra: &[Vec<u8>],
) -> Vec<u8> {
    let n_points = pts.len() / n_frames;
    let scale: f32 = if float { -0.1 } else { 0.1 };
    let (mut h, mut ps) = header_and_point_group(p, n_points, 0, n_frames, scale);
    let labels: String = (0..n_points).map(|k| format!("M{k:<3}")).collect();
    ps.extend(param(p, 1, "LABELS", -1, &[4, n_points as u8], labels.as_bytes()));
    ps.extend(param(p, 1, "UNITS", -1, &[units.len() as u8], units.as_bytes()));
    if !events.is_empty() {
        ps.extend(group(p, 2, "EVENT"));
        ps.extend(param(p, 2, "USED", 2, &[], &i16b(p, events.len() as i16)));
        let times: Vec<u8> = events.iter().flat_map(|e| [f32b(p, 0.0), f32b(p, e.0)]).flatten().collect();
        ps.extend(param(p, 2, "TIMES", 4, &[2, events.len() as u8], &times));
        let l: String = events.iter().map(|e| format!("{:<4}", e.1)).collect();
        ps.extend(param(p, 2, "LABELS", -1, &[4, events.len() as u8], l.as_bytes()));
    }
    for e in extra {
        ps.extend_from_slice(e);
    }
    ps.extend([0u8, 0]);
    let blocks = ps.len().div_ceil(512).max(2);
    ps[2] = blocks as u8;
    ps.resize(blocks * 512, 0);
    h[16..18].copy_from_slice(&i16b(p, (2 + blocks) as i16));
    let mut d = Vec::new();
    for q in pts {
        if float {
            for v in q {
                d.extend(f32b(p, *v));
            }
        } else {
            for v in &q[..3] {
                d.extend(i16b(p, (*v / 0.1).round() as i16));
            }
            d.extend(i16b(p, q[3] as i16));
        }
    }
    d.resize(d.len().div_ceil(512) * 512, 0);
    [h, ps, d].concat()
}

#[test]
fn processor_formats_and_storage() {
    // 3 frames × 2 points: [x, y, z, residual]; the second point is invalid in frame 1.
    let pts = [
        [10.0, 20.0, 30.0, 1.0],
        [1.5, -2.5, 3.0, 1.0],
        [11.0, 21.0, 31.0, 1.0],
        [0.0, 0.0, 0.0, -1.0],
        [12.0, 22.0, 32.0, 0.0],
        [1.7, -2.7, 3.2, 2.0],
    ];
    for p in [Proc::Intel, Proc::Dec, Proc::Mips] {
        for float in [false, true] {
            for (units, to_m) in [("mm", 1e-3), ("m", 1.0)] {
                let bytes = build(p, float, units, &pts, 3, &[(0.015, "LHS")]);
                let r = io::parse_mocap(Path::new("t.c3d"), &bytes).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(r.len(), 3);
                assert_eq!(r.rate_hz, 100.0);
                assert_eq!(r.markers[1].name, "M1");
                let a = r.markers[0].positions_m[2].unwrap();
                assert!((a.x - 12.0 * to_m).abs() < 1e-5 * to_m.max(1e-3), "{a:?}");
                assert!((a.z - 32.0 * to_m).abs() < 1e-5 * to_m.max(1e-3));
                let b = r.markers[1].positions_m[0].unwrap();
                assert!((b.y + 2.5 * to_m).abs() < 1e-5 * to_m.max(1e-3));
                assert_eq!(r.markers[1].positions_m[1], None, "residual < 0 is missing");
                assert_eq!(r.events.len(), 1);
                assert!((r.events[0].time_s - 0.015).abs() < 1e-6);
                assert_eq!(r.events[0].label, "LHS");
            }
        }
    }
}

#[test]
fn a_trial_that_starts_later_counts_time_and_events_from_its_first_frame() {
    // Header frames 11..=13 at 100 Hz: the file's clock is 0.10 s at the first frame; an event at 0.12 s on
    // that clock (frame 13) is 0.02 s into the recording.
    let pts = [[1.0, 2.0, 3.0, 1.0], [1.1, 2.0, 3.0, 1.0], [1.2, 2.0, 3.0, 1.0]];
    for p in [Proc::Intel, Proc::Dec, Proc::Mips] {
        let mut bytes = build(p, true, "mm", &pts, 3, &[(0.12, "RHS")]);
        bytes[6..8].copy_from_slice(&i16b(p, 11));
        bytes[8..10].copy_from_slice(&i16b(p, 13));
        let r = io::parse_mocap(Path::new("late.c3d"), &bytes).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.time_s, vec![0.0, 0.01, 0.02]);
        assert_eq!(r.metadata["first_frame"], "11");
        assert!((r.metadata["start_time_s"].parse::<f64>().unwrap() - 0.10).abs() < 1e-12);
        assert_eq!(r.events.len(), 1);
        assert!((r.events[0].time_s - 0.02).abs() < 1e-6, "{:?}", r.events[0]);
        assert_eq!(r.events[0].frame, Some(13));
        // The event lands on the frame whose time it gives.
        assert!((r.time_s[2] - r.events[0].time_s).abs() < 1e-6);
    }
}

#[test]
fn truncated_and_foreign_bytes_are_errors() {
    let pts = [[1.0, 2.0, 3.0, 1.0]; 4];
    let full = build(Proc::Intel, true, "mm", &pts, 4, &[]);
    // Data cut off: 4 frames of 16 bytes from byte 1536, keep 40 bytes.
    let cut = &full[..1536 + 40];
    let e = io::parse_mocap_with(Path::new("cut.c3d"), cut, true).unwrap_err().to_string();
    assert!(e.starts_with("cut.c3d: byte 1576: the file is truncated"), "{e}");
    assert!(e.contains("2 complete frame"), "{e}");
    // Without strict: the two complete frames, and a warning saying what is missing (2 frames at 100 Hz).
    let r = io::parse_mocap(Path::new("cut.c3d"), cut).unwrap();
    assert_eq!(r.len(), 2);
    assert_eq!(r.markers[0].positions_m.len(), 2);
    let w = &r.metadata["warning.truncated"];
    assert!(
        w.contains("declares 4 frames") && w.contains("read 2 frame(s), 2 missing") && w.contains("0.020 s"),
        "{w}"
    );
    // Nothing complete: an error either way.
    let e = io::parse_mocap(Path::new("cut.c3d"), &full[..1536 + 10]).unwrap_err().to_string();
    assert!(e.contains("0 complete frame"), "{e}");
    let e = io::c3d::parse(Path::new("x.c3d"), &[0u8; 100]).unwrap_err().to_string();
    assert!(e.contains("x.c3d") && e.contains("not a C3D file"), "{e}");
    let e = io::c3d::parse(Path::new("x.c3d"), &[]).unwrap_err().to_string();
    assert!(e.contains("empty"), "{e}");
    // A parameter section cut in the middle.
    let e = io::c3d::parse(Path::new("p.c3d"), &full[..600]).unwrap_err().to_string();
    assert!(e.starts_with("p.c3d: byte "), "{e}");
}

#[test]
fn dance_cut_short_reads_499_of_500_frames_with_a_warning() {
    // c3d.org sample 13: 500 frames declared, the data ends inside the last one (other readers read 499 and warn).
    let p = data("c3dorg_sample13_Dance.c3d");
    let r = io::read_mocap(&p).unwrap();
    assert_eq!(r.len(), 499);
    assert!(r.markers.iter().all(|m| m.positions_m.len() == 499));
    let w = &r.metadata["warning.truncated"];
    assert!(w.contains("declares 500 frames") && w.contains("read 499 frame(s), 1 missing"), "{w}");
    // The last frame read is a complete one: every marker seen there is a finite position (the frame cut
    // short would hold zeros or garbage after the end of the data).
    let last: Vec<_> = r.markers.iter().filter_map(|m| m.positions_m[498]).collect();
    assert!(!last.is_empty() && last.iter().all(|p| p.iter().all(|c| c.is_finite()) && p.norm() > 0.0));
    let e = io::read_mocap_with(&p, true).unwrap_err().to_string();
    assert!(e.contains("truncated") && e.contains("499 complete frame") && e.contains("strict"), "{e}");
}

#[test]
fn units_spelled_mete_are_metres() {
    // c3d.org sample 15 writes POINT:UNITS as `mete` (a 4-character "meters").
    let p = data("c3dorg_sample15_FP1.C3D");
    let r = io::read_mocap(&p).unwrap();
    assert_eq!((r.len(), r.markers.len()), (480, 8));
    assert!(r.source.dialect.iter().any(|d| d.contains("`mete` (m)")), "{:?}", r.source.dialect);
    assert!(!r.metadata.keys().any(|k| k.starts_with("warning.")), "{:?}", r.metadata);
    // Read as metres the markers lie within a lab a few metres wide (as millimetres they would be 1000× smaller).
    let max = r.markers.iter().flat_map(|m| m.positions_m.iter().flatten()).map(|p| p.norm()).fold(0.0, f64::max);
    assert!(max > 0.2 && max < 20.0, "largest marker distance from the origin {max} m");
    for (u, f) in
        [("mm", 1e-3), ("MM", 1e-3), ("cm", 1e-2), ("m", 1.0), ("mete", 1.0), ("meters", 1.0), ("Metres", 1.0)]
    {
        assert_eq!(io::c3d::units_to_m(u), Some(f), "{u}");
    }
    for (u, f) in [("millimeters", 1e-3), ("milli", 1e-3), ("centimetres", 1e-2), (" m ", 1.0), ("mm.", 1e-3)] {
        assert_eq!(io::c3d::units_to_m(u), Some(f), "{u}");
    }
    for u in ["", "me", "deg", "inch", "mmm"] {
        assert_eq!(io::c3d::units_to_m(u), None, "{u}");
    }
}

#[test]
fn unknown_units_warn_and_strict_refuses() {
    let pts = [[1000.0, 2000.0, 3000.0, 1.0]; 2];
    let bytes = build(Proc::Intel, true, "furl", &pts, 2, &[]);
    let r = io::parse_mocap(Path::new("u.c3d"), &bytes).unwrap();
    assert!(r.metadata["warning.units"].contains("`furl`"), "{:?}", r.metadata);
    assert!((r.markers[0].positions_m[0].unwrap().x - 1.0).abs() < 1e-9, "assumed mm");
    let e = io::parse_mocap_with(Path::new("u.c3d"), &bytes, true).unwrap_err().to_string();
    assert!(e.contains("POINT:UNITS") && e.contains("`furl`"), "{e}");
}

#[test]
fn every_real_c3d_with_markers_reads() {
    // Every C3D in tests/data/c3d holds marker trajectories: each must read, with frames and named markers.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/c3d");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if !p.extension().is_some_and(|x| x.eq_ignore_ascii_case("c3d")) {
            continue;
        }
        let r = io::read_mocap(&p).unwrap_or_else(|e| panic!("{e}"));
        assert!(r.len() > 100 && !r.markers.is_empty(), "{}", p.display());
        n += 1;
    }
    assert!(n >= 5, "{n} files");
}

#[test]
fn more_than_65535_frames_from_long_frames_or_the_trial_fields() {
    // 70 000 frames of one point; the header's count saturates at 65535.
    let n = 70_000;
    let pts: Vec<[f32; 4]> = (0..n).map(|k| [k as f32 / 100.0, 1.0, 2.0, 1.0]).collect();
    let p = Proc::Intel;
    let long = [group(p, 3, "POINT2"), param(p, 1, "LONG_FRAMES", 4, &[], &f32b(p, n as f32))];
    let lo = |v: usize| [i16b(p, (v % 65536) as u16 as i16), i16b(p, (v / 65536) as i16)].concat();
    let trial = [
        group(p, 4, "TRIAL"),
        param(p, 4, "ACTUAL_START_FIELD", 2, &[2], &lo(1)),
        param(p, 4, "ACTUAL_END_FIELD", 2, &[2], &lo(n)),
    ];
    for extra in [&long[1..], &trial[..]] {
        let bytes = build_with(p, true, "mm", &pts, n, &[], extra);
        let r = io::parse_mocap(Path::new("long.c3d"), &bytes).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.len(), n);
        let last = r.markers[0].positions_m[n - 1].unwrap();
        assert!((last.x - (n - 1) as f64 / 100.0 * 1e-3).abs() < 1e-6, "{last:?}");
    }
    // Without either, the 16-bit count is all the file says: 65535 frames.
    let bytes = build_with(p, true, "mm", &pts, n, &[], &[]);
    assert_eq!(io::parse_mocap(Path::new("long.c3d"), &bytes).unwrap().len(), 65535);
}

/// A C3D with no points and an IMU in its analog channels: `labels` and `units` per channel, `per_frame`
/// analog samples per 100 Hz frame, `values[sample][channel]` as stored (integer storage: rounded to i16, read
/// back as (raw − offset) × scale, `(scale, offset)`).
fn build_analog(
    p: Proc,
    float: bool,
    labels: &[&str],
    units: &[&str],
    per_frame: usize,
    (scale, offset): (f32, i16),
    values: &[Vec<f32>],
) -> Vec<u8> {
    let n_ch = labels.len();
    let n_frames = values.len() / per_frame;
    let (h, mut ps) = header_and_point_group(p, 0, n_ch * per_frame, n_frames, if float { -1.0 } else { 1.0 });
    ps.extend(group(p, 2, "ANALOG"));
    ps.extend(param(p, 2, "USED", 2, &[], &i16b(p, n_ch as i16)));
    ps.extend(param(p, 2, "RATE", 4, &[], &f32b(p, 100.0 * per_frame as f32)));
    let w = labels.iter().map(|l| l.len()).max().unwrap();
    let l: String = labels.iter().map(|s| format!("{s:<w$}")).collect();
    ps.extend(param(p, 2, "LABELS", -1, &[w as u8, n_ch as u8], l.as_bytes()));
    // Units in Latin-1, as Nexus writes them (`mm/s²` with ² = 0xB2).
    let uw = units.iter().map(|u| u.chars().count()).max().unwrap();
    let u: Vec<u8> =
        units.iter().flat_map(|s| format!("{s:<uw$}").chars().map(|c| c as u8).collect::<Vec<u8>>()).collect();
    ps.extend(param(p, 2, "UNITS", -1, &[uw as u8, n_ch as u8], &u));
    let sc: Vec<u8> = (0..n_ch).flat_map(|_| f32b(p, scale)).collect();
    ps.extend(param(p, 2, "SCALE", 4, &[n_ch as u8], &sc));
    let off: Vec<u8> = (0..n_ch).flat_map(|_| i16b(p, offset)).collect();
    ps.extend(param(p, 2, "OFFSET", 2, &[n_ch as u8], &off));
    ps.extend(param(p, 2, "GEN_SCALE", 4, &[], &f32b(p, 1.0)));
    ps.extend([0u8, 0]);
    ps.resize(1024, 0);
    let mut d = Vec::new();
    for v in values.iter().flatten() {
        if float {
            d.extend(f32b(p, *v));
        } else {
            d.extend(i16b(p, v.round() as i16));
        }
    }
    d.resize(d.len().div_ceil(512) * 512, 0);
    [h, ps, d].concat()
}

#[test]
fn an_imu_in_analog_channels_reads_as_an_imu() {
    let labels = ["Global Angle.x", "accel.x", "accel.y", "accel.z", "gyro.x", "gyro.y", "gyro.z"];
    // 3 frames × 4 samples: standing, z up, turning about z at a rate k.
    let sample =
        |k: usize, acc: [f32; 3], gyr: f32| -> Vec<f32> { vec![0.0, acc[0], acc[1], acc[2], 0.0, 0.0, gyr * k as f32] };
    for p in [Proc::Intel, Proc::Dec, Proc::Mips] {
        // Float storage, units as stated (g, deg/s): read in m/s² and rad/s, no warning.
        let values: Vec<Vec<f32>> = (0..12).map(|k| sample(k, [0.0, 0.0, 1.0], 10.0)).collect();
        let units = ["rad", "g", "g", "g", "deg/s", "deg/s", "deg/s"];
        let bytes = build_analog(p, true, &labels, &units, 4, (1.0, 0), &values);
        let r = io::parse_imu(Path::new("imu.c3d"), &bytes).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.len(), 12);
        assert_eq!(r.sample_rate_hz, 400.0);
        assert!((r.time_s[5] - 5.0 / 400.0).abs() < 1e-12);
        let a = r.acc_s_mps2.as_ref().unwrap()[7];
        assert!((a.z - 9.80665).abs() < 1e-5 && a.x.abs() < 1e-9, "{a:?}");
        let g = r.gyr_s_radps.as_ref().unwrap()[3];
        assert!((g.z - 30f64.to_radians()).abs() < 1e-6, "{g:?}");
        assert!(r.metadata.keys().all(|k| !k.starts_with("warning.")), "{:?}", r.metadata);
        // Integer storage with scale and offset; the accelerometer labelled mm/s² but holding m/s²
        // (as Nexus writes a Blue Trident): read as m/s², with a warning.
        let values: Vec<Vec<f32>> =
            (0..12).map(|k| sample(k, [0.0, 0.0, 9.81 / 0.01], 1.0).iter().map(|v| v + 100.0).collect()).collect();
        let units = ["rad", "mm/s²", "mm/s²", "mm/s²", "rad/s", "rad/s", "rad/s"];
        let bytes = build_analog(p, false, &labels, &units, 4, (0.01, 100), &values);
        let r = io::parse_imu(Path::new("imu.c3d"), &bytes).unwrap_or_else(|e| panic!("{e}"));
        let a = r.acc_s_mps2.as_ref().unwrap()[0];
        assert!((a.z - 9.81).abs() < 0.006 && a.x.abs() < 1e-9, "{a:?}");
        let g = r.gyr_s_radps.as_ref().unwrap()[5];
        assert!((g.z - 0.05).abs() < 1e-7, "{g:?}");
        let w = &r.metadata["warning.units"];
        assert!(w.contains("mm/s²") && w.contains("read as m/s²"), "{w}");
        // Read as a mocap file, it says why there are no markers and where the IMU is.
        let e = io::parse_mocap(Path::new("imu.c3d"), &bytes).unwrap_err().to_string();
        assert!(e.contains("POINT:USED is 0") && e.contains("read as an IMU"), "{e}");
    }
    // No gyroscope: an error naming the channels it has.
    let values: Vec<Vec<f32>> = (0..4).map(|_| vec![0.0, 0.0, 1.0]).collect();
    let bytes =
        build_analog(Proc::Intel, true, &["accel.x", "accel.y", "accel.z"], &["g", "g", "g"], 4, (1.0, 0), &values);
    let e = io::parse_imu(Path::new("acc.c3d"), &bytes).unwrap_err().to_string();
    assert!(e.contains("acc.c3d") && e.contains("gyroscope") && e.contains("`accel.z`"), "{e}");
    // Two devices: named.
    let labels2 = ["A:accel.x", "A:accel.y", "A:accel.z", "B:accel.x"];
    let values: Vec<Vec<f32>> = (0..4).map(|_| vec![0.0, 0.0, 1.0, 0.0]).collect();
    let bytes = build_analog(Proc::Intel, true, &labels2, &["g"; 4], 4, (1.0, 0), &values);
    let e = io::parse_imu(Path::new("two.c3d"), &bytes).unwrap_err().to_string();
    assert!(e.contains("several IMUs") && e.contains("`A`") && e.contains("`B`"), "{e}");
}

/// The real Blue Trident file (tests/data/c3d_imu/README.md): read as an IMU, its mislabelled accelerometer
/// unit corrected, and walked through the estimator.
#[test]
fn a_real_blue_trident_c3d_reads_and_gives_strides() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/c3d_imu/bluetrident_leftfoot_walk.c3d");
    let r = io::read_imu(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.source.format, "C3D");
    assert_eq!((r.len(), r.sample_rate_hz), (16248, 1200.0));
    assert!(r.metadata["warning.units"].contains("`mm/s²`"), "{:?}", r.metadata);
    let (acc, gyr) = (r.acc_s_mps2.as_ref().unwrap(), r.gyr_s_radps.as_ref().unwrap());
    // Standing for the first 0.4 s: |a| = 10.04 m/s² (the sensor reads 2 % high), |ω| < 0.2 rad/s.
    let mean = acc[..480].iter().map(|a| a.norm()).sum::<f64>() / 480.0;
    assert!((mean - 10.04).abs() < 0.1, "{mean}");
    for k in 0..480 {
        assert!((acc[k].norm() - 10.04).abs() < 1.5 && gyr[k].norm() < 0.2, "sample {k}: {:?} {:?}", acc[k], gyr[k]);
    }
    // Walking: a foot swings at up to ≈ 10 rad/s (deg/s read as rad/s would be 57× that).
    let max_w = gyr.iter().map(|w| w.norm()).fold(0.0, f64::max);
    assert!((5.0..15.0).contains(&max_w), "{max_w}");
    let text = fpalab::cli::inspect::report(&fpalab::cli::inspect::Args::new(&path)).unwrap();
    assert!(text.contains("IMU in analog channels") && text.contains("orientation estimated by fpalab"), "{text}");
    // The estimator finds the walk's strides (sensor frame taken as the foot frame: this file has no
    // calibration trial and its still periods last 0.5 s, shorter than the walking calibration asks for).
    let mut params = fpalab::params::Params::default();
    params.calibration = fpalab::params::CalibrationMode::None;
    let t = fpalab::analysis::analyze_recording(&path, r, fpalab::model::Side::Left, &params).unwrap();
    let strides = &t.estimate.strides;
    // Seen: 11 strides, every mid-stance found by the four conditions (before `stance.signal_mean_s`, at
    // 1200 Hz the single samples' noise hid 7 of them: 9 strides were recovered and two merged ones of 2.1 and
    // 3.1 m were left). Lengths 0.2–1.6 m (a turn and gait initiation make the short ones).
    assert!(strides.len() >= 10, "{} strides", strides.len());
    use fpalab::estimate::StrideFlag;
    let recovered = strides.iter().filter(|s| s.flags.contains(&StrideFlag::Recovered)).count();
    assert_eq!(recovered, 0, "every stance found without the recovery");
    let walked: Vec<f64> = strides.iter().map(|s| s.stride_length_m).filter(|l| *l > 1.2).collect();
    assert!(walked.len() >= 5 && walked.iter().all(|l| *l < 1.8), "no merged strides: {walked:?}");
    assert!(t.warnings.iter().all(|w| !w.starts_with("plausibility:")), "{:?}", t.warnings);
    // Without the trailing mean (single samples, as before) the same file loses most of its stances.
    let mut single = params.clone();
    single.stance.signal_mean_s = 0.0;
    let r = io::read_imu(&path).unwrap();
    let t = fpalab::analysis::analyze_recording(&path, r, fpalab::model::Side::Left, &single).unwrap();
    let recovered = t.estimate.strides.iter().filter(|s| s.flags.contains(&StrideFlag::Recovered)).count();
    assert!(recovered >= 5, "{recovered} recovered with single samples");
    // … and says that the stance thresholds do not fit, where the user looks (every output's warnings).
    let w = t.warnings.iter().find(|w| w.starts_with("plausibility:") && w.contains("recovered"));
    assert!(w.is_some_and(|w| w.contains("stance thresholds do not fit")), "{:?}", t.warnings);
}

#[test]
fn a_parameter_longer_than_its_offset_and_a_malformed_one_do_not_lose_the_file() {
    let p = Proc::Intel;
    let pts = [[10.0, 20.0, 30.0, 1.0], [11.0, 21.0, 31.0, 1.0]];
    // ANALYSIS:VALUES of 255 × 70 floats (71 400 bytes): its 16-bit offset wraps. A parameter after it must still
    // be found: the trial fields saying the file has 2 frames starting at frame 5.
    let big: Vec<u8> = (0..255 * 70).flat_map(|k| f32b(p, k as f32)).collect();
    let lo = |v: usize| [i16b(p, v as i16), i16b(p, 0)].concat();
    let extra = [
        group(p, 5, "ANALYSIS"),
        param(p, 5, "VALUES", 4, &[255, 70], &big),
        group(p, 4, "TRIAL"),
        param(p, 4, "ACTUAL_START_FIELD", 2, &[2], &lo(5)),
        param(p, 4, "ACTUAL_END_FIELD", 2, &[2], &lo(6)),
    ];
    let bytes = build_with(p, true, "mm", &pts, 2, &[], &extra);
    let r = io::parse_mocap(Path::new("big.c3d"), &bytes).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.metadata["first_frame"], "5", "the TRIAL group after the long parameter was read");
    assert!(r.metadata.keys().all(|k| !k.starts_with("warning.")), "{:?}", r.metadata);
    // A malformed entry (data type 7) after the POINT group: the markers still read, with a warning.
    let bad = {
        let mut e = param(p, 1, "ODD", 2, &[], &i16b(p, 1));
        e[2 + 3 + 2] = 7;
        e
    };
    let bytes = build_with(p, true, "mm", &pts, 2, &[], &[bad]);
    let r = io::parse_mocap(Path::new("odd.c3d"), &bytes).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((r.len(), r.markers.len()), (2, 1));
    assert!((r.markers[0].positions_m[1].unwrap().x - 0.011).abs() < 1e-9);
    let w = &r.metadata["warning.parameters"];
    assert!(w.contains("unknown data type 7") && w.contains("stops early"), "{w}");
}

/// The simulator's C3D writer (`export::vendor::c3d`, `fpalab simulate --mocap-format c3d-int|c3d-float`):
/// fpalab's reader and c3dio read back every marker of every frame, gaps as gaps, within the storage's
/// resolution (half the integer scale; f32 for floats), and a file of more than 65 535 frames whole.
#[test]
fn the_simulators_c3d_files_read_back_in_fpalab_and_c3dio() {
    use fpalab::export::vendor::{self, C3dStorage};
    use fpalab::simulate::sensor::MocapSim;
    let tmp = tempfile::tempdir().unwrap();
    for (storage, n) in [(C3dStorage::Integer, 1_000usize), (C3dStorage::Float, 70_000)] {
        let names: Vec<String> = ["HEE", "FM1", "CL1"].iter().map(|s| s.to_string()).collect();
        let frames: Vec<Vec<Option<[f64; 3]>>> = (0..n)
            .map(|f| {
                (0..3)
                    .map(|k| {
                        // A gap in marker 1 every 97 frames; positions up to ±4.5 m.
                        (!(k == 1 && f % 97 == 5)).then(|| {
                            let t = f as f64 / 100.0;
                            [900.0 + 3.1 * k as f64 - 0.4 * t, 4500.0 * (t * 0.37).sin(), 35.0 + (t * 7.0).cos()]
                        })
                    })
                    .collect()
            })
            .collect();
        let m = MocapSim { names: names.clone(), frames };
        let bytes = vendor::c3d(100.0, &m, storage);
        assert_eq!(bytes.len() % 512, 0);
        let path = tmp.path().join(format!("sim_{n}.c3d"));
        std::fs::write(&path, &bytes).unwrap();
        let r = io::read_mocap(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.rate_hz, 100.0);
        assert_eq!(r.len(), n);
        let names_read: Vec<&str> = r.markers.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names_read, ["HEE", "FM1", "CL1"]);
        let scale_mm = match storage {
            // max |coordinate| 4500 mm: 4500 / 32000 = 0.1406… → 0.15 mm.
            C3dStorage::Integer => 0.15,
            C3dStorage::Float => 0.0,
        };
        let tol_mm = scale_mm / 2.0 + 1e-3;
        let mut gaps = 0;
        for (k, t) in r.markers.iter().enumerate() {
            for (f, p) in t.positions_m.iter().enumerate() {
                match (&m.frames[f][k], p) {
                    (None, None) => gaps += 1,
                    (Some(w), Some(p)) => {
                        for i in 0..3 {
                            assert!(
                                (p[i] * 1000.0 - w[i]).abs() <= tol_mm,
                                "{} frame {f}: {} vs {}",
                                t.name,
                                p[i],
                                w[i]
                            );
                        }
                    }
                    (w, p) => panic!("{} frame {f}: written {w:?}, read {p:?}", t.name),
                }
            }
        }
        assert_eq!(gaps, (0..n).filter(|f| f % 97 == 5).count());
        // c3dio 0.8 gives fewer frames than the 70 000 file holds (`get` is None past them): compared on the shorter.
        if n <= 65_535 {
            same_as_c3dio(&path, &r);
        }
    }
}
