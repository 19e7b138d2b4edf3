//! Parsing speed: a 10-minute Movella DOT custom-mode-4 file (36 000 rows at 60 Hz) and a 10-minute
//! Qualisys TSV (60 000 frames at 100 Hz, 8 markers), generated into a temporary folder.
//! Target (issue 2): < 50 ms each in release. Run: `cargo bench --no-default-features --bench parse`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::Path;

fn write_dot(path: &Path, rows: usize) {
    let mut s = String::with_capacity(rows * 160);
    s.push_str(
        "sep=,\nDeviceTag:,bench\nFirmwareVersion:,2.0.0\nAppVersion:,2021.0\nSyncStatus:,Synced\nOutputRate:,60Hz\n",
    );
    s.push_str("FilterProfile:,General\nMeasurement Mode:,Custom Mode 4\nStartTime: ,2021-08-20_20:21:13_804\n\n\n");
    s.push_str("PacketCounter,SampleTimeFine,Quat_W,Quat_X,Quat_Y,Quat_Z,dq_W,dq_X,dq_Y,dq_Z,dv[1],dv[2],dv[3],Mag_X,Mag_Y,Mag_Z,Status\n");
    let mut t: u64 = 4_294_000_000; // wraps during the file
    for k in 0..rows {
        let a = k as f64 * 0.01;
        let (sn, cs) = (0.5 * a).sin_cos();
        let _ = writeln!(
            s,
            "{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},0",
            k + 1,
            t % (1u64 << 32),
            cs,
            0.0,
            0.0,
            sn,
            1.0,
            1e-4 * a.sin(),
            -2e-4,
            3e-5,
            0.001 * a.cos(),
            -0.0021,
            0.1634,
            0.51,
            -0.23,
            0.88
        );
        t += 16_667;
    }
    std::fs::write(path, s).unwrap();
}

fn write_qtm(path: &Path, frames: usize, markers: usize) {
    let mut s = String::with_capacity(frames * (20 + markers * 30));
    let names: Vec<String> = (0..markers).map(|m| format!("Marker {m}")).collect();
    let _ = write!(
        s,
        "NO_OF_FRAMES\t{frames}\nNO_OF_CAMERAS\t8\nNO_OF_MARKERS\t{markers}\nFREQUENCY\t100\nNO_OF_ANALOG\t0\n\
         ANALOG_FREQUENCY\t0\nDESCRIPTION\t--\nTIME_STAMP\t2024-01-01, 10:00:00\t0.0\nDATA_INCLUDED\t3D\nMARKER_NAMES\t{}\n",
        names.join("\t")
    );
    s.push_str("Frame\tTime");
    for n in &names {
        let _ = write!(s, "\t{n} X\t{n} Y\t{n} Z");
    }
    s.push_str("\t\n");
    for f in 0..frames {
        let _ = write!(s, "{}\t{:.5}", f + 1, f as f64 / 100.0);
        for m in 0..markers {
            if (f + m) % 997 == 0 {
                s.push_str("\t0.000\t0.000\t0.000");
            } else {
                let x = 1000.0 * ((f as f64) * 0.001 + m as f64).sin();
                let _ = write!(s, "\t{:.3}\t{:.3}\t{:.3}", x, 500.0 + m as f64, 80.0 + 0.5 * x.abs());
            }
        }
        s.push('\n');
    }
    std::fs::write(path, s).unwrap();
}

fn parse(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let dot = dir.path().join("dot_mode4_10min.csv");
    let tsv = dir.path().join("qtm_10min_8markers.tsv");
    write_dot(&dot, 36_000);
    write_qtm(&tsv, 60_000, 8);
    // Sanity: the generated files read completely.
    assert_eq!(fpalab::io::read_imu(&dot).unwrap().len(), 36_000);
    assert_eq!(fpalab::io::read_mocap(&tsv).unwrap().len(), 60_000);

    let mut g = c.benchmark_group("parse");
    g.sample_size(20);
    g.bench_function("dot_custom_mode4_36000_rows", |b| b.iter(|| fpalab::io::read_imu(black_box(&dot)).unwrap()));
    g.bench_function("qtm_60000_frames_8_markers", |b| b.iter(|| fpalab::io::read_mocap(black_box(&tsv)).unwrap()));
    g.finish();
}

criterion_group!(benches, parse);
criterion_main!(benches);
