//! Movella DOT Server CSV: several sensors interleaved in one file, Extended (Quaternion) mode (orientation +
//! free acceleration, no dq/dv). The committed file `tests/data/dot_server/two_sensors_extended_quaternion.csv`
//! is synthetic with a known motion (`make_synthetic.py` beside it says which); the estimation test writes a
//! simulated walk in the same layout.

use fpalab::error::Error;
use fpalab::io;
use fpalab::model::Side;
use fpalab::params::{Method, Params};
use fpalab::signal::inertial;
use fpalab::simulate::{self, Protocol, SimConfig, SimErrors, TenMinute};
use nalgebra::{UnitQuaternion, Vector3};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dot_server/two_sensors_extended_quaternion.csv")
}

const A: &str = "D4:22:CD:00:05:E2";
const B: &str = "D4:22:CD:00:06:1A";

#[test]
fn lists_the_sensors_and_needs_one_chosen() {
    let p = data();
    let bytes = std::fs::read(&p).unwrap();
    assert_eq!(io::detect_imu_format(&bytes), Some(io::ImuFormat::DotServer));
    let s = io::dot_server::sensors(&p, &bytes).unwrap();
    assert_eq!(s.len(), 2);
    assert_eq!((s[0].address.as_str(), s[0].rows, s[0].first_line), (A, 120, 7));
    assert_eq!((s[1].address.as_str(), s[1].rows), (B, 110));
    // 60 Hz from µs timestamps written to 1e-3 µs: the rate is exact to 1e-6 relative.
    assert!((s[0].rate_hz - 60.0).abs() < 1e-4 && (s[1].rate_hz - 60.0).abs() < 1e-4);
    assert_eq!((s[0].gaps, s[0].lost_samples), (1, 1), "the packet after row 49 of sensor A is lost");
    assert_eq!(s[1].gaps, 0);
    // Without a sensor: an error at the header's Address column that lists both and says how to choose.
    match io::read_imu(&p).unwrap_err() {
        Error::Parse { line, column, message, .. } => {
            assert_eq!((line, column), (6, "Timestamp,".len() + 1));
            for w in [A, B, "120 rows", "--sensor ADDRESS", "[imu] sensor"] {
                assert!(message.contains(w), "`{w}` not in {message}");
            }
        }
        e => panic!("{e}"),
    }
    let e = io::read_imu_sensor(&p, Some("D4:22:CD:00:00:00")).unwrap_err().to_string();
    assert!(e.contains("no sensor with address `D4:22:CD:00:00:00`") && e.contains(A), "{e}");
    // --sensor on a file that is no DOT Server CSV.
    let other = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/dot/allwillcome_LTibia_20210820_202113_811_realtime_extquat.csv");
    let e = io::read_imu_sensor(&other, Some(A)).unwrap_err().to_string();
    assert!(e.contains("not a Movella DOT Server CSV"), "{e}");
}

#[test]
fn one_sensor_read_with_derived_rate_and_specific_force() {
    let p = data();
    // Case and separators of the address do not matter.
    let r = io::read_imu_sensor(&p, Some("d422cd0005e2")).unwrap();
    assert_eq!(r.source.format, "Movella DOT Server CSV");
    assert_eq!(r.metadata["sensor"], A);
    assert_eq!(r.metadata["Measurement Mode"], "Extended (Quaternion)");
    assert_eq!(r.metadata["StartTime"], "Fri, 18 Dec 2026 03:16:42 GMT");
    assert_eq!(r.len(), 120);
    assert_eq!(r.time_s[0], 0.0);
    // Row 50 follows the lost packet: 51 intervals after the first row.
    assert!((r.time_s[50] - 51.0 / 60.0).abs() < 1e-8, "{}", r.time_s[50]);
    assert_eq!(r.gaps.len(), 1);
    assert_eq!((r.gaps[0].before_index, r.gaps[0].missing_samples), (49, 1));
    assert!(r.dq.is_none() && r.dv_mps.is_none() && r.acc_s_mps2.is_none() && r.gyr_s_radps.is_none());
    assert!(r.metadata["warning.clipping"].contains("ClipCountAcc > 0 in 1 sample"), "{:?}", r.metadata);
    assert!(r.capabilities().iter().any(|c| c.contains("derived from the orientation")), "{:?}", r.capabilities());
    assert!(inertial::derived_inputs(&r).is_some());
    let sig = inertial::from_recording(&r).unwrap();
    // Turning about its z axis at 30 deg/s: the rate from consecutive quaternions (written to 7 decimals,
    // ≈ 1e-7 rad per sample ⇒ ≈ 1e-5 rad/s at 60 Hz) is 30 deg/s about S z, also across the lost packet.
    for (k, w) in sig.gyr_s_radps.iter().enumerate() {
        assert!((w - Vector3::new(0.0, 0.0, 30f64.to_radians())).norm() < 1e-4, "sample {k}: {w}");
    }
    // Specific force = q_LS⁻¹ (FreeAcc + 9.81 ẑ); at k = 0 the yaw is 10°.
    let q0 = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 10f64.to_radians());
    let want = q0.inverse_transform_vector(&Vector3::new(0.1, -0.2, 0.3 + inertial::FREE_ACC_GRAVITY_MPS2));
    assert!((sig.acc_s_mps2[0] - want).norm() < 1e-5, "{} vs {want}", sig.acc_s_mps2[0]);
    // Sensor B: still, rolled 90° about x: gravity along +y in S, no rotation.
    let b = inertial::from_recording(&io::read_imu_sensor(&p, Some(B)).unwrap()).unwrap();
    assert!(b.gyr_s_radps.iter().all(|w| w.norm() < 1e-4));
    assert!((b.acc_s_mps2[5] - Vector3::new(0.0, 9.81, 0.0)).norm() < 1e-5, "{}", b.acc_s_mps2[5]);
    // fpalab's own orientation needs raw accelerometer and gyroscope samples: a clear refusal.
    let mut params = Params::default();
    params.orientation.source = fpalab::params::OrientationSource::Strapdown;
    let e = fpalab::orientation::signals_from_raw(&r, &params).unwrap_err().to_string();
    assert!(e.contains("sensor-fusion output only") && e.contains("--orientation vendor"), "{e}");
}

#[test]
fn the_gravity_added_back_is_the_trajectory_default() {
    // The trajectory method removes `trajectory.gravity_mps2`; the reconstruction adds the same value so the
    // device's free acceleration is integrated as it is.
    assert_eq!(inertial::FREE_ACC_GRAVITY_MPS2, Params::default().trajectory.gravity_mps2);
}

fn parse(s: &str) -> Result<fpalab::model::ImuRecording, Error> {
    io::dot_server::parse(Path::new("s.csv"), s.as_bytes(), None)
}

const HDR: &str = "sep=,\nMeasurement Mode:,Extended (Quaternion)\n\nTimestamp,Address,Quaternion_w,Quaternion_x,Quaternion_y,Quaternion_z,FreeAcc_x,FreeAcc_y,FreeAcc_z,Status,ClipCountAcc,ClipCountGyr\n";

#[test]
fn bad_rows_name_line_and_column() {
    let row = |t: f64, a: &str| format!("{t},{a},1,0,0,0,0,0,0,0,0,0\n");
    let cases: Vec<(String, usize, usize, &[&str])> = vec![
        (HDR.to_string(), 4, 1, &["no data rows"]),
        (format!("{HDR}{}{}{}", row(100.5, A), row(50.0, B), row(90.0, A)), 7, 1, &["go backwards", A, "line 5"]),
        (format!("{HDR}{}", row(1.0, "")), 5, 3, &["sensor address"]),
        (format!("{HDR}x,{A},1,0,0,0,0,0,0,0,0,0\n"), 5, 1, &["`Timestamp`", "timestamp in µs", "`x`"]),
        (format!("{HDR}1,{A},1.5,0,0,0,0,0,0,0,0,0\n"), 5, 21, &["unit quaternion", "1.5"]),
        (format!("{HDR}1,{A},1,0,0,0,0,oops,0,0,0,0\n"), 5, 31, &["`FreeAcc_y`", "`oops`"]),
        (format!("{HDR}1,{A},1,0,0\n"), 5, 26, &["truncated row", "`Quaternion_z`"]),
        ("sep=,\nnothing here\n".into(), 1, 1, &["no header row", "Timestamp,Address"]),
        ("Timestamp,Address,Quaternion_w,Quaternion_x\n1,A,1,0\n".into(), 1, 1, &["Quaternion_w..z", "2 of its 4"]),
    ];
    for (text, line, column, words) in &cases {
        match parse(text) {
            Err(Error::Parse { line: l, column: c, message, .. }) => {
                assert_eq!((l, c), (*line, *column), "{text:?}: {message}");
                for w in *words {
                    assert!(message.contains(w), "{text:?}: `{w}` not in {message}");
                }
            }
            other => panic!("{text:?}: expected a parse error, got {other:?}"),
        }
    }
    // Extra unnamed fields (a trigger column some set-ups append) are ignored and counted.
    let r = parse(&format!("{HDR}1,{A},1,0,0,0,0,0,0,0,0,0,1\n17667,{A},1,0,0,0,0,0,0,0,0,0,0\n")).unwrap();
    assert_eq!(r.len(), 2);
    assert!(r.source.dialect.iter().any(|d| d.contains("extra fields")), "{:?}", r.source.dialect);
}

/// A simulated walk (errors off) written as a DOT Server CSV in Extended (Quaternion) mode — the orientation
/// and the free acceleration, as the device computes them, two sensors interleaved — gives the same FPA as
/// the same walk read from its custom-mode-4 columns (dq/dv).
#[test]
fn extended_quaternion_walk_gives_the_fpa_of_the_dq_dv_recording() {
    let cfg = SimConfig {
        participants: 1,
        seed: 11,
        protocol: Protocol::Short,
        errors: SimErrors::none(),
        ten_minute: TenMinute::None,
        dv_frame: simulate::DvFrame::Start,
        dot_dialects: Default::default(),
        ..Default::default()
    };
    let s = simulate::simulate_participant(&cfg, 0);
    let t = s.trials.iter().find(|t| t.plan.name == "NW").unwrap();
    let rec = simulate::to_recording(&t.imu);
    let (q, dv) = (rec.quat_ls.as_ref().unwrap(), rec.dv_mps.as_ref().unwrap());
    let dt = 1.0 / rec.sample_rate_hz;
    // FreeAcc_k = q_LS(t_{k−1}) dv_k/Δt − g ẑ: the velocity change over the interval in L (dv is expressed in the
    // sensor frame at the interval's start, DvFrame::Start), the device's own gravity removed.
    let g = inertial::FREE_ACC_GRAVITY_MPS2;
    let mut text = String::from(
        "sep=,\nMeasurement Mode:,Extended (Quaternion)\nStartTime:,Fri, 18 Dec 2026 03:16:42 GMT\n\n\
         Timestamp,Address,Quaternion_w,Quaternion_x,Quaternion_y,Quaternion_z,FreeAcc_x,FreeAcc_y,FreeAcc_z,Status,\
         ClipCountAcc,ClipCountGyr\n",
    );
    for k in 0..rec.len() {
        let f = q[k.saturating_sub(1)] * (dv[k] / dt) - Vector3::z() * g;
        let w = q[k].quaternion();
        let ts = 5.0e8 + rec.time_s[k] * 1e6;
        for (addr, off_us) in [(B, 1234.5), (A, 0.0)] {
            let _ = writeln!(
                text,
                "{:.3},{addr},{:.9},{:.9},{:.9},{:.9},{:.7},{:.7},{:.7},0,0,0",
                ts + off_us,
                w.w,
                w.i,
                w.j,
                w.k,
                f.x,
                f.y,
                f.z
            );
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("walk.csv");
    std::fs::write(&p, &text).unwrap();
    let ext = io::read_imu_sensor(&p, Some(A)).unwrap();
    assert_eq!(ext.len(), rec.len());
    let params = Params { method: Method::Both, ..Default::default() };
    let side: Side = s.participant.side;
    let mut cal = fpalab::calibration::SensorToFoot::identity();
    cal.r_fs = nalgebra::Rotation3::from(s.participant.r_fs);
    let a = fpalab::estimate::run(&inertial::from_recording(&rec).unwrap(), &cal, side, &params).unwrap();
    let b = fpalab::estimate::run(&inertial::from_recording(&ext).unwrap(), &cal, side, &params).unwrap();
    assert_eq!(a.strides.len(), b.strides.len(), "the same strides are found");
    assert!(a.strides.len() >= 10, "{} strides", a.strides.len());
    let mut worst = 0.0f64;
    for (x, y) in a.strides.iter().zip(&b.strides) {
        assert!((x.t_start_s - y.t_start_s).abs() < 1e-6, "stride starts {} vs {}", x.t_start_s, y.t_start_s);
        for (u, v) in [(x.fpa_traj_deg, y.fpa_traj_deg), (x.fpa_pdp_deg, y.fpa_pdp_deg)] {
            match (u, v) {
                (Some(u), Some(v)) => worst = worst.max((u - v).abs()),
                (None, None) => {}
                other => panic!("stride {}: {other:?}", x.index),
            }
        }
    }
    // The same motion through the derived inputs: the velocity change in L is the same by construction, the
    // rate from consecutive orientations equals dq without errors; what differs is the text rounding
    // (9-decimal quaternions, 1e-7 m/s² free acceleration), far below 0.01°.
    println!("largest FPA difference, Extended (Quaternion) vs dq/dv: {worst:.2e} deg");
    assert!(worst < 0.01, "{worst} deg");
}

#[test]
fn mutated_files_never_panic() {
    // Single-byte and truncation mutations of the committed file: every outcome is Ok or an Err, never a panic.
    let base = std::fs::read(data()).unwrap();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let alphabet = b",\n\r-.e0123456789:ABCDEF \xff";
    for _ in 0..500 {
        let mut b = base.clone();
        for _ in 0..(1 + next() % 4) {
            let i = (next() as usize) % b.len();
            b[i] = alphabet[(next() as usize) % alphabet.len()];
        }
        if next() % 5 == 0 {
            b.truncate((next() as usize) % b.len());
        }
        for sensor in [None, Some(A)] {
            let _ = io::dot_server::parse(Path::new("m.csv"), &b, sensor);
        }
        let _ = io::dot_server::sensors(Path::new("m.csv"), &b);
        if let Ok(r) = io::dot_server::parse(Path::new("m.csv"), &b, Some(B)) {
            let _ = inertial::from_recording(&r);
        }
    }
}
