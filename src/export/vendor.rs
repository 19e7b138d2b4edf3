//! Writers for the vendors' own formats, byte-compatible with what their software writes:
//! Movella DOT CSV (custom mode 4, as the DOT app exports it), Qualisys TSV (as QTM exports it), and the
//! fpalab `session.toml` manifest. Used by the simulator; numbers are formatted with a fixed number of
//! decimals by integer arithmetic, so the bytes never depend on a float-formatting library.

use crate::simulate::sensor::{DotRow, MocapSim};
use std::fmt::Write as _;

/// Append `x` with exactly `dec` decimals (round half away from zero), like Java's `%.6f`.
/// Non-finite values are written as `NaN`.
pub fn push_fixed(buf: &mut String, x: f64, dec: u32) {
    if !x.is_finite() {
        buf.push_str("NaN");
        return;
    }
    let scale = 10u64.pow(dec) as f64;
    let r = (x.abs() * scale).round();
    if r >= 9.0e18 {
        let _ = write!(buf, "{:.*}", dec as usize, x);
        return;
    }
    let v = r as u64;
    let p = 10u64.pow(dec);
    if x < 0.0 && v != 0 {
        buf.push('-');
    }
    let _ = write!(buf, "{}", v / p);
    if dec > 0 {
        let frac = v % p;
        let _ = write!(buf, ".{:0width$}", frac, width = dec as usize);
    }
}

/// Header facts of a DOT export.
#[derive(Debug, Clone, PartialEq)]
pub struct DotHeader {
    pub device_tag: String,
    /// As the app prints it, e.g. `2023-03-14_10:21:13_804 GMT+1`.
    pub start_time: String,
    /// The output rate the preamble states (`OutputRate:,60Hz`), Hz.
    pub output_rate_hz: u32,
}

/// The DOT custom-mode-4 column header.
pub const DOT_MODE4_COLUMNS: &str =
    "PacketCounter,SampleTimeFine,Quat_W,Quat_X,Quat_Y,Quat_Z,dq_W,dq_X,dq_Y,dq_Z,dv[1],dv[2],dv[3],Mag_X,Mag_Y,Mag_Z,Status";

/// A DOT real-time export in custom mode 4 as the Movella DOT app (2021.0, firmware 2.0.0) writes it:
/// the 11-line preamble (`sep=,` … `©` line, blank line), the column header, one row per received
/// packet with 6 decimals, LF line ends, no newline after the last row.
pub fn dot_csv(header: &DotHeader, rows: &[DotRow]) -> String {
    let mut s = String::with_capacity(200 + rows.len() * 150);
    s.push_str("sep=,\n");
    let _ = writeln!(s, "DeviceTag:,{}", header.device_tag);
    s.push_str("FirmwareVersion:,2.0.0\n");
    s.push_str("AppVersion:,2021.0\n");
    s.push_str("SyncStatus:,Synced\n");
    let _ = writeln!(s, "OutputRate:,{}Hz", header.output_rate_hz);
    s.push_str("FilterProfile:,General\n");
    s.push_str("Measurement Mode:,Custom Mode 4\n");
    let _ = writeln!(s, "StartTime: ,{}", header.start_time);
    s.push_str("\u{a9} Xsens Technologies B. V. 2005-2021\n");
    s.push('\n');
    s.push_str(DOT_MODE4_COLUMNS);
    for r in rows {
        s.push('\n');
        let _ = write!(s, "{},{}", r.packet_counter, r.sample_time_fine_us);
        for v in r.quat.iter().chain(r.dq.iter()).chain(r.dv.iter()).chain(r.mag.iter()) {
            s.push(',');
            push_fixed(&mut s, *v, 6);
        }
        s.push_str(",0");
    }
    s
}

/// Which program wrote a DOT CSV: the layouts labs bring (`fpalab simulate --dialect`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DotDialect {
    /// Movella DOT app 2021.0 (firmware 2.0.0): 11-line preamble, `,` separators, 6 fixed decimals, no final
    /// newline — the layout of the real 2021 export in `tests/data/dot`.
    #[default]
    App2021,
    /// Movella DOT app 2023 (firmware 2.6): the preamble of the DOT SDK's CSV logger (each line padded with
    /// commas, `StartTime:,` with a numeric time zone, `Movella Technologies` line), `, ` separators in the
    /// rows, every value the device's 32-bit float widened to f64 and printed in full (Java
    /// `Double.toString`: `0.42926186323165894`, `1.0`, `-2.0000000949949026E-4`), a final newline.
    /// ≈ 14 MB for 10 minutes of custom mode 4.
    App2023,
    /// A program of the lab's own on the Movella DOT SDK's CSV logger: the same preamble and `, ` rows as
    /// the 2023 app, but the quaternion is written as a 32-bit float (Java `Float.toString`:
    /// `0.42926186`) and `dq`, `dv`, `Mag` as the widened f64 (`Double.toString`), as the logger does.
    Sdk,
}

impl DotDialect {
    /// The name on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            DotDialect::App2021 => "app2021",
            DotDialect::App2023 => "app2023",
            DotDialect::Sdk => "sdk",
        }
    }
}

impl std::str::FromStr for DotDialect {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s.trim() {
            "app2021" => Ok(DotDialect::App2021),
            "app2023" => Ok(DotDialect::App2023),
            "sdk" => Ok(DotDialect::Sdk),
            o => Err(format!("DOT dialect must be app2021 | app2023 | sdk, got `{o}`")),
        }
    }
}

/// Append `x` as Java's `Double.toString` (JDK 19+, shortest round-trip digits) writes it: plain decimal
/// with at least one fractional digit for 10⁻³ ≤ |x| < 10⁷ (`1.0`, `0.42926186323165894`), otherwise
/// `d.dddE±n` (`-2.0000000949949026E-4`, `1.0E7`); `0.0`, `-0.0`, `NaN`, `Infinity`. The digits are the
/// shortest that read back to `x` (unique, so the bytes do not depend on the formatting library).
pub fn push_java_double(buf: &mut String, x: f64) {
    push_java(buf, x.is_finite().then(|| format!("{x:e}")), x);
}

/// Append the 32-bit float `x` as Java's `Float.toString` writes it (shortest digits that read back to the
/// same f32: `0.42926186`, `1.0`, `1.2E-4`).
pub fn push_java_float(buf: &mut String, x: f32) {
    push_java(buf, x.is_finite().then(|| format!("{x:e}")), x as f64);
}

fn push_java(buf: &mut String, sci: Option<String>, x: f64) {
    let Some(sci) = sci else {
        buf.push_str(if x.is_nan() {
            "NaN"
        } else if x > 0.0 {
            "Infinity"
        } else {
            "-Infinity"
        });
        return;
    };
    // `{:e}` gives `-d.ddde-n` / `de3` with the shortest digits.
    let (mant, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let (neg, mant) = match mant.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mant),
    };
    let digits: String = mant.chars().filter(|c| c.is_ascii_digit()).collect();
    if neg {
        buf.push('-');
    }
    if digits.bytes().all(|d| d == b'0') {
        buf.push_str("0.0");
        return;
    }
    if (-3..7).contains(&exp) {
        if exp < 0 {
            buf.push_str("0.");
            for _ in 0..(-exp - 1) {
                buf.push('0');
            }
            buf.push_str(&digits);
        } else {
            let int_len = exp as usize + 1;
            if digits.len() <= int_len {
                buf.push_str(&digits);
                for _ in digits.len()..int_len {
                    buf.push('0');
                }
                buf.push_str(".0");
            } else {
                buf.push_str(&digits[..int_len]);
                buf.push('.');
                buf.push_str(&digits[int_len..]);
            }
        }
    } else {
        buf.push_str(&digits[..1]);
        buf.push('.');
        buf.push_str(if digits.len() > 1 { &digits[1..] } else { "0" });
        let _ = write!(buf, "E{exp}");
    }
}

/// The DOT CSV of `rows` in `dialect`.
pub fn dot_csv_dialect(dialect: DotDialect, header: &DotHeader, rows: &[DotRow]) -> String {
    match dialect {
        DotDialect::App2021 => dot_csv(header, rows),
        DotDialect::App2023 | DotDialect::Sdk => dot_csv_logger(dialect, header, rows),
    }
}

/// The DOT SDK CSV logger's layout (app 2023 and SDK programs); see [`DotDialect`].
fn dot_csv_logger(dialect: DotDialect, header: &DotHeader, rows: &[DotRow]) -> String {
    const PAD: &str = ",,,,,,,,,,,,,,,,,";
    let mut s = String::with_capacity(600 + rows.len() * 400);
    let app = if dialect == DotDialect::App2023 { "2023.6.0" } else { "1.0.0" };
    s.push_str("sep=,\n");
    let _ = writeln!(s, "DeviceTag:,{}{PAD}", header.device_tag);
    let _ = writeln!(s, "FirmwareVersion:,2.6.0{PAD}");
    let _ = writeln!(s, "AppVersion:,{app}{PAD}");
    let _ = writeln!(s, "SyncStatus:,Synced{PAD}");
    let _ = writeln!(s, "OutputRate:,{}Hz{PAD}", header.output_rate_hz);
    let _ = writeln!(s, "FilterProfile:,General{PAD}");
    let _ = writeln!(s, "Measurement Mode:,Custom Mode 4{PAD}");
    let _ = writeln!(s, "StartTime:,{}{PAD}", logger_start_time(&header.start_time));
    let year = header.start_time.get(..4).unwrap_or("2023");
    let _ = writeln!(s, "Movella Technologies B. V. 2005-{year},,{PAD}");
    s.push('\n');
    s.push_str(DOT_MODE4_COLUMNS);
    s.push('\n');
    for r in rows {
        let _ = write!(s, "{}, {}", r.packet_counter, r.sample_time_fine_us);
        for (k, v) in r.quat.iter().chain(r.dq.iter()).chain(r.dv.iter()).chain(r.mag.iter()).enumerate() {
            s.push_str(", ");
            // The device sends 32-bit floats.
            let f = *v as f32;
            if dialect == DotDialect::Sdk && k < 4 {
                push_java_float(&mut s, f);
            } else {
                push_java_double(&mut s, f as f64);
            }
        }
        s.push_str(", 0\n");
    }
    s
}

/// `2023-03-14_10:21:13_804 GMT+1` (the app's start time) as the logger's `yyyy-MM-dd HH:mm:ss.SSS Z`
/// (`2023-03-14 10:21:13.804 +0100`); other text is kept as it is.
fn logger_start_time(t: &str) -> String {
    let b = t.as_bytes();
    if b.len() >= 23 && b[10] == b'_' && b[19] == b'_' {
        let zone = t[23..].trim().strip_prefix("GMT").unwrap_or("+0");
        let (sign, h) = zone.split_at(zone.len().min(1));
        let h: u32 = h.parse().unwrap_or(0);
        let sign = if sign == "-" { '-' } else { '+' };
        format!("{} {}.{} {sign}{h:02}00", &t[..10], &t[11..19], &t[20..23])
    } else {
        t.to_string()
    }
}

/// Header facts of a QTM export.
#[derive(Debug, Clone, PartialEq)]
pub struct QtmHeader {
    /// `2023-03-14, 10:21:12.500`
    pub time_stamp: String,
    /// Seconds since the QTM computer's start, as QTM prints it after the time stamp.
    pub time_stamp_s: f64,
    pub cameras: u32,
}

/// A Qualisys TSV 3D export as QTM 2022 writes it: `KEY<TAB>value` header lines, `MARKER_NAMES`,
/// `TRAJECTORY_TYPES`, the `Frame Time M X M Y M Z …` line with a trailing TAB, then one line per frame
/// (`Frame` from 1, `Time` with 5 decimals, positions in mm with 3 decimals, a missing marker written
/// `0.000 0.000 0.000`), LF line ends.
pub fn qtm_tsv(header: &QtmHeader, rate_hz: f64, m: &MocapSim) -> String {
    let nm = m.names.len();
    let mut s = String::with_capacity(400 + m.frames.len() * (12 + nm * 27));
    let _ = writeln!(s, "NO_OF_FRAMES\t{}", m.frames.len());
    let _ = writeln!(s, "NO_OF_CAMERAS\t{}", header.cameras);
    let _ = writeln!(s, "NO_OF_MARKERS\t{nm}");
    let _ = writeln!(s, "FREQUENCY\t{}", rate_hz.round() as i64);
    s.push_str("NO_OF_ANALOG\t0\nANALOG_FREQUENCY\t0\nDESCRIPTION\t--\n");
    let _ = write!(s, "TIME_STAMP\t{}\t", header.time_stamp);
    push_fixed(&mut s, header.time_stamp_s, 8);
    s.push('\n');
    s.push_str("DATA_INCLUDED\t3D\n");
    s.push_str("MARKER_NAMES");
    for n in &m.names {
        s.push('\t');
        s.push_str(n);
    }
    s.push_str("\nTRAJECTORY_TYPES");
    for j in 0..nm {
        let gap = m.frames.iter().any(|f| f[j].is_none());
        s.push_str(if gap { "\tMixed" } else { "\tMeasured" });
    }
    s.push_str("\nFrame\tTime");
    for n in &m.names {
        let _ = write!(s, "\t{n} X\t{n} Y\t{n} Z");
    }
    s.push_str("\t\n");
    for (j, f) in m.frames.iter().enumerate() {
        let _ = write!(s, "{}\t", j + 1);
        push_fixed(&mut s, j as f64 / rate_hz, 5);
        for p in f {
            match p {
                Some(v) => {
                    for c in v {
                        s.push('\t');
                        push_fixed(&mut s, *c, 3);
                    }
                }
                None => s.push_str("\t0.000\t0.000\t0.000"),
            }
        }
        s.push('\n');
    }
    s
}

/// Which file a simulated mocap trial is written as (`fpalab simulate --mocap-format`): the exports labs
/// bring. Positions are the same; only the file layout and its number format differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MocapFileFormat {
    /// Qualisys TSV (QTM 2022's 3D export, [`qtm_tsv`]): positions in mm with 3 decimals.
    #[default]
    QtmTsv,
    /// C3D with integer storage ([`c3d`], [`C3dStorage::Integer`]), as Vicon Nexus writes it when asked for
    /// integer files: 16-bit coordinates times `POINT:SCALE` (≈ 0.1–0.2 mm; about a third of the TSV's size).
    C3dInteger,
    /// C3D with float storage ([`C3dStorage::Float`]): 32-bit float coordinates in mm.
    C3dFloat,
}

impl MocapFileFormat {
    /// The name on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            MocapFileFormat::QtmTsv => "qtm",
            MocapFileFormat::C3dInteger => "c3d-int",
            MocapFileFormat::C3dFloat => "c3d-float",
        }
    }
    /// The file name extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            MocapFileFormat::QtmTsv => "tsv",
            MocapFileFormat::C3dInteger | MocapFileFormat::C3dFloat => "c3d",
        }
    }
}

impl std::str::FromStr for MocapFileFormat {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s.trim() {
            "qtm" | "tsv" => Ok(MocapFileFormat::QtmTsv),
            "c3d-int" | "c3d" => Ok(MocapFileFormat::C3dInteger),
            "c3d-float" => Ok(MocapFileFormat::C3dFloat),
            o => Err(format!("mocap format must be qtm | c3d-int | c3d-float, got `{o}`")),
        }
    }
}

/// How a C3D file stores its point coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum C3dStorage {
    /// Signed 16-bit integers times `POINT:SCALE` (> 0). The scale is chosen from the data: the largest
    /// |coordinate| in mm over 32 000, rounded up to 0.01 mm (at least 0.01 mm), so every coordinate fits.
    Integer,
    /// 32-bit floats in mm (`POINT:SCALE` < 0, its magnitude the scale the residuals are given in).
    Float,
}

/// A C3D file (Intel processor format, the layout most writers use) holding `m`'s markers at `rate_hz`:
/// the 512-byte header, a parameter section with the groups `POINT` (`USED`, `FRAMES`, `SCALE`, `RATE`,
/// `DATA_START`, `LABELS`, `DESCRIPTIONS`, `UNITS` = `mm`), `ANALOG` (`USED` = 0), `TRIAL`
/// (`ACTUAL_START_FIELD`, `ACTUAL_END_FIELD`, two 16-bit words each, for files of more than 65 535 frames,
/// whose 16-bit header count saturates) and `MANUFACTURER`, then the frames from block `DATA_START`.
/// Positions are `m`'s, in mm, lab frame; a missing marker is written with coordinates 0 and the residual
/// word −1 (C3D's "invalid" flag); a present one with 6 cameras and a 0.5 mm residual. Frame 1 is at 0 s.
pub fn c3d(rate_hz: f64, m: &MocapSim, storage: C3dStorage) -> Vec<u8> {
    const BLOCK: usize = 512;
    let n_points = m.names.len();
    let n_frames = m.frames.len();
    let max_abs = m.frames.iter().flatten().flatten().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    let scale: f32 = match storage {
        C3dStorage::Integer => ((max_abs / 32_000.0 * 100.0).ceil() / 100.0).max(0.01) as f32,
        C3dStorage::Float => -0.1,
    };
    let w16 = |v: u16| v.to_le_bytes();
    let f32b = |v: f32| v.to_le_bytes();
    // One parameter entry: name, group id, offset to the next entry, type, dimensions, data, description.
    fn param(gid: i8, name: &str, ty: i8, dims: &[usize], data: &[u8], desc: &str) -> Vec<u8> {
        let mut rest = vec![ty as u8, dims.len() as u8];
        rest.extend(dims.iter().map(|&d| d as u8));
        rest.extend_from_slice(data);
        rest.push(desc.len() as u8);
        rest.extend_from_slice(desc.as_bytes());
        let mut e = vec![name.len() as u8, gid as u8];
        e.extend_from_slice(name.as_bytes());
        e.extend_from_slice(&((rest.len() + 2) as u16).to_le_bytes());
        e.extend(rest);
        e
    }
    fn group(gid: i8, name: &str, desc: &str) -> Vec<u8> {
        let mut e = vec![name.len() as u8, (-gid) as u8];
        e.extend_from_slice(name.as_bytes());
        e.extend_from_slice(&((desc.len() + 3) as u16).to_le_bytes());
        e.push(desc.len() as u8);
        e.extend_from_slice(desc.as_bytes());
        e
    }
    fn strings(items: &[String]) -> (usize, Vec<u8>) {
        let len = items.iter().map(|s| s.len()).max().unwrap_or(0).clamp(4, 32);
        let mut b = Vec::with_capacity(len * items.len());
        for s in items {
            let mut t: Vec<u8> = s.bytes().take(len).collect();
            t.resize(len, b' ');
            b.extend(t);
        }
        (len, b)
    }
    let frames16 = n_frames.min(65_535) as u16;
    let i16w = |v: i16| v.to_le_bytes();
    let mut ps = vec![1u8, 0x50, 0, 84];
    ps.extend(group(1, "POINT", "3-D point parameters"));
    ps.extend(param(1, "USED", 2, &[], &w16(n_points as u16), "number of points stored"));
    ps.extend(param(1, "FRAMES", 2, &[], &w16(frames16), "number of frames"));
    ps.extend(param(1, "SCALE", 4, &[], &f32b(scale), "3-D scale factor"));
    ps.extend(param(1, "RATE", 4, &[], &f32b(rate_hz as f32), "frame rate, Hz"));
    let data_start_at = ps.len() + 2 + "DATA_START".len() + 2 + 2;
    ps.extend(param(1, "DATA_START", 2, &[], &w16(0), "first data block"));
    let (ll, lb) = strings(&m.names);
    ps.extend(param(1, "LABELS", -1, &[ll, n_points], &lb, "point labels"));
    let descs: Vec<String> = m.names.iter().map(|n| format!("{n} marker")).collect();
    let (dl, db) = strings(&descs);
    ps.extend(param(1, "DESCRIPTIONS", -1, &[dl, n_points], &db, "point descriptions"));
    ps.extend(param(1, "UNITS", -1, &[2], b"mm", "units of the coordinates"));
    ps.extend(group(2, "ANALOG", "analog parameters"));
    ps.extend(param(2, "USED", 2, &[], &w16(0), "number of analog channels"));
    ps.extend(param(2, "RATE", 4, &[], &f32b(rate_hz as f32), "analog rate, Hz"));
    ps.extend(group(3, "TRIAL", "trial parameters"));
    ps.extend(param(3, "ACTUAL_START_FIELD", 2, &[2], &[w16(1), w16(0)].concat(), "first frame (low, high word)"));
    let end = [w16((n_frames & 0xffff) as u16), w16((n_frames >> 16) as u16)].concat();
    ps.extend(param(3, "ACTUAL_END_FIELD", 2, &[2], &end, "last frame (low, high word)"));
    ps.extend(group(4, "MANUFACTURER", "the program that wrote the file"));
    ps.extend(param(4, "COMPANY", -1, &[6], b"fpalab", ""));
    let sw = format!("fpalab {} simulate", env!("CARGO_PKG_VERSION"));
    let last_offset_at = ps.len() + 2 + "SOFTWARE".len();
    ps.extend(param(4, "SOFTWARE", -1, &[sw.len()], sw.as_bytes(), ""));
    // The last entry's offset is 0: the end of the parameters.
    ps[last_offset_at..last_offset_at + 2].copy_from_slice(&[0, 0]);
    let blocks = ps.len().div_ceil(BLOCK);
    ps[2] = blocks as u8;
    ps.resize(blocks * BLOCK, 0);
    let data_start = 2 + blocks;
    ps[data_start_at..data_start_at + 2].copy_from_slice(&w16(data_start as u16));

    let mut h = vec![0u8; BLOCK];
    h[0] = 2;
    h[1] = 0x50;
    h[2..4].copy_from_slice(&w16(n_points as u16));
    h[6..8].copy_from_slice(&w16(1));
    h[8..10].copy_from_slice(&w16(frames16));
    h[10..12].copy_from_slice(&w16(10));
    h[12..16].copy_from_slice(&f32b(scale));
    h[16..18].copy_from_slice(&w16(data_start as u16));
    h[20..24].copy_from_slice(&f32b(rate_hz as f32));

    // Residual word: cameras in the high byte (6 of them, bits 0–5, so the word stays positive), the
    // residual over |scale| in the low byte.
    let s_abs = scale.abs() as f64;
    let valid_word = ((0x3f_u16) << 8) | ((0.5 / s_abs).round().clamp(1.0, 255.0) as u16);
    let word_bytes = match storage {
        C3dStorage::Integer => 8,
        C3dStorage::Float => 16,
    };
    let mut d = Vec::with_capacity((n_frames * n_points * word_bytes).div_ceil(BLOCK) * BLOCK);
    for f in &m.frames {
        for p in f {
            match (storage, p) {
                (C3dStorage::Integer, Some(v)) => {
                    for c in v {
                        d.extend(i16w((c / s_abs).round().clamp(-32_767.0, 32_767.0) as i16));
                    }
                    d.extend(w16(valid_word));
                }
                (C3dStorage::Integer, None) => {
                    d.extend([0u8; 6]);
                    d.extend(i16w(-1));
                }
                (C3dStorage::Float, Some(v)) => {
                    for c in v {
                        d.extend(f32b(*c as f32));
                    }
                    d.extend(f32b(valid_word as f32));
                }
                (C3dStorage::Float, None) => {
                    d.extend([0u8; 12]);
                    d.extend(f32b(-1.0));
                }
            }
        }
    }
    d.resize(d.len().div_ceil(BLOCK) * BLOCK, 0);
    [h, ps, d].concat()
}

/// One `[[trial]]` of a manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct ManifestTrial {
    pub name: String,
    pub condition: String,
    pub imu: String,
    pub mocap: Option<String>,
}

/// Everything a `session.toml` holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    pub participant: String,
    pub side: String,
    pub static_imu: String,
    pub static_mocap: Option<String>,
    pub dynamic_imu: String,
    pub fixture_yaw_offset_deg: f64,
    /// Sensor origin in the foot frame (heel origin), m; written as `sensor_position_in_foot_m` when `Some`.
    pub sensor_position_in_foot_m: Option<[f64; 3]>,
    /// Walkway limits `(min, max)` along the lab y axis, m; written as `[lab]` when `Some`.
    pub lab: Option<(f64, f64)>,
    pub trials: Vec<ManifestTrial>,
    /// Comment lines written at the top (without `#`).
    pub comments: Vec<String>,
}

/// The manifest in the form of issue 2 (`participant`, `side`, `[calibration]`, `[markers]`,
/// `[markers.sensor_cluster]`, `[[trial]]`), with the cluster geometry the simulator uses.
pub fn session_toml(m: &Manifest) -> String {
    let mut s = String::new();
    for c in &m.comments {
        let _ = writeln!(s, "# {c}");
    }
    let _ = writeln!(s, "participant = \"{}\"", m.participant);
    let _ = writeln!(s, "side = \"{}\"                 # instrumented foot: left | right", m.side);
    s.push_str("[calibration]\n");
    let _ = writeln!(s, "static_imu = \"{}\"       # 5 s standing still, foot flat", m.static_imu);
    if let Some(sm) = &m.static_mocap {
        let _ = writeln!(s, "static_mocap = \"{sm}\"     # the same standing, seen by the optical system");
    }
    let _ = writeln!(s, "dynamic_imu = \"{}\"     # foot raised, dorsi/plantar flexions", m.dynamic_imu);
    s.push_str("fixture_yaw_offset_deg = ");
    push_fixed(&mut s, m.fixture_yaw_offset_deg, 1);
    s.push('\n');
    if let Some(r) = m.sensor_position_in_foot_m {
        s.push_str("sensor_position_in_foot_m = [");
        for (i, v) in r.iter().enumerate() {
            if i > 0 {
                s.push_str(", ");
            }
            push_fixed(&mut s, *v, 4);
        }
        s.push_str("]   # sensor origin in the foot frame (heel origin, x forward, y left, z up), m\n");
    }
    s.push_str("[markers]                       # names in the mocap files\n");
    s.push_str("heel = \"HEE\"\nfirst_metatarsal = \"FM1\"\nfifth_metatarsal = \"FM5\"\nsecond_metatarsal = \"FM2\"\n");
    s.push_str("between_metatarsals = \"FMM\"     # static trial only: sets the FMV weights a, b\n");
    s.push_str("[markers.sensor_cluster]        # markers fixed on the sensor case, sensor frame, mm\n");
    for (n, c) in crate::simulate::sensor::CLUSTER_S_MM {
        let _ = write!(s, "{n} = [");
        for (i, v) in c.iter().enumerate() {
            if i > 0 {
                s.push_str(", ");
            }
            push_fixed(&mut s, *v, 1);
        }
        s.push_str("]\n");
    }
    if let Some((lo, hi)) = m.lab {
        s.push_str("[lab]\nwalkway_min_m = ");
        push_fixed(&mut s, lo, 2);
        s.push_str("\nwalkway_max_m = ");
        push_fixed(&mut s, hi, 2);
        s.push_str("\nwalkway_axis = 1\n");
    }
    for t in &m.trials {
        s.push_str("[[trial]]\n");
        let _ = writeln!(s, "name = \"{}\"", t.name);
        let _ = writeln!(s, "condition = \"{}\"", t.condition);
        let _ = writeln!(s, "imu = \"{}\"", t.imu);
        if let Some(mo) = &t.mocap {
            let _ = writeln!(s, "mocap = \"{mo}\"");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn java_number_text() {
        let d = |x: f64| {
            let mut s = String::new();
            push_java_double(&mut s, x);
            s
        };
        let f = |x: f32| {
            let mut s = String::new();
            push_java_float(&mut s, x);
            s
        };
        // What Java prints for these (Double.toString / Float.toString, JDK 19+).
        assert_eq!(d(0.1f32 as f64), "0.10000000149011612");
        assert_eq!(d(1.0), "1.0");
        assert_eq!(d(-0.0), "-0.0");
        assert_eq!(d(0.0), "0.0");
        assert_eq!(d(1e-4), "1.0E-4");
        assert_eq!(d(-2.5e-5), "-2.5E-5");
        assert_eq!(d(0.001), "0.001");
        assert_eq!(d(1e7), "1.0E7");
        assert_eq!(d(9999999.0), "9999999.0");
        assert_eq!(d(123456.789), "123456.789");
        assert_eq!(d(100.0), "100.0");
        assert_eq!(d(f64::NAN), "NaN");
        assert_eq!(f(0.1), "0.1");
        assert_eq!(f(1.0e-4), "1.0E-4");
        assert_eq!(f(0.42926186), "0.42926186");
        // The example row from a DOT app 2023 export: f32 values widened to f64.
        for t in ["0.42926186323165894", "0.20168331265449524", "-0.09453940391540527", "0.8752830624580383"] {
            let v: f64 = t.parse().unwrap();
            assert_eq!(v as f32 as f64, v, "{t} is an f32 value");
            assert_eq!(d(v), t);
        }
        // Every text reads back to the same value (the point of full precision).
        let mut seed = 7u64;
        for _ in 0..20000 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let x = f64::from_bits(seed);
            if !x.is_finite() {
                continue;
            }
            assert_eq!(d(x).parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x:e}");
            let y = x as f32;
            if y.is_finite() {
                assert_eq!(f(y).parse::<f32>().unwrap().to_bits(), y.to_bits(), "{y:e}");
            }
        }
    }

    #[test]
    fn logger_dialects_read_back() {
        let h = DotHeader {
            device_tag: "DOT".into(),
            start_time: "2023-03-14_10:21:13_804 GMT+1".into(),
            output_rate_hz: 60,
        };
        let row = DotRow {
            packet_counter: 1,
            sample_time_fine_us: 4_294_960_000,
            quat: [0.42926186323165894, 0.20168331265449524, -0.09453940391540527, 0.8752830624580383],
            dq: [1.0, 1e-4, -2e-4, 0.0],
            dv: [0.0, 0.0, 0.1635],
            mag: [0.0, 0.39, -0.92],
        };
        let row2 =
            DotRow { packet_counter: 2, sample_time_fine_us: row.sample_time_fine_us.wrapping_add(16_667), ..row };
        let s = dot_csv_dialect(DotDialect::App2023, &h, &[row, row2]);
        let lines: Vec<&str> = s.lines().collect();
        assert_eq!(lines[0], "sep=,");
        assert_eq!(lines[1], "DeviceTag:,DOT,,,,,,,,,,,,,,,,,");
        assert_eq!(lines[8], "StartTime:,2023-03-14 10:21:13.804 +0100,,,,,,,,,,,,,,,,,");
        assert_eq!(lines[11], DOT_MODE4_COLUMNS);
        let want =
            "1, 4294960000, 0.42926186323165894, 0.20168331265449524, -0.09453940391540527, 0.8752830624580383, 1.0, \
             9.999999747378752E-5, -1.9999999494757503E-4, 0.0, 0.0, 0.0, 0.16349999606609344,";
        assert_eq!(&lines[12][..want.len()], want);
        assert!(s.ends_with(", 0\n"));
        let sdk = dot_csv_dialect(DotDialect::Sdk, &h, &[row, row2]);
        // The SDK writes the quaternion as f32 text: the shortest digits that read back to the same f32.
        let sdk_row: Vec<&str> = sdk.lines().nth(12).unwrap().split(", ").collect();
        for k in 0..4 {
            let t = sdk_row[2 + k];
            assert_eq!(t.parse::<f32>().unwrap(), row.quat[k] as f32, "{t}");
            assert!(t.len() <= 12, "{t}");
        }
        assert_eq!(sdk_row[6], "1.0");
        for (dialect, text) in [(DotDialect::App2023, &s), (DotDialect::Sdk, &sdk)] {
            let rec = crate::io::dot::parse(std::path::Path::new("x.csv"), text.as_bytes()).unwrap();
            let q = rec.quat_ls.as_ref().unwrap()[0];
            // The reader normalises the quaternion: the f32 rounding of the written one is ≤ 6e-8 per component.
            assert!((q.w - row.quat[0]).abs() < 1e-7 && (q.k - row.quat[3]).abs() < 1e-7, "{dialect:?}");
            assert_eq!(rec.stated_rate_hz, Some(60.0), "{dialect:?}");
        }
    }

    #[test]
    fn fixed_formatting() {
        let f = |x: f64, d: u32| {
            let mut s = String::new();
            push_fixed(&mut s, x, d);
            s
        };
        assert_eq!(f(0.4827126, 6), "0.482713");
        assert_eq!(f(-0.706381, 6), "-0.706381");
        assert_eq!(f(-0.0000001, 6), "0.000000");
        assert_eq!(f(1234.5675, 3), "1234.568");
        assert_eq!(f(3.0, 0), "3");
        assert_eq!(f(-12.25, 1), "-12.3");
        assert_eq!(f(f64::NAN, 3), "NaN");
    }

    #[test]
    fn dot_layout_matches_the_real_app_export() {
        let h = DotHeader {
            device_tag: "DOT".into(),
            start_time: "2023-03-14_10:21:13_804 GMT+1".into(),
            output_rate_hz: 60,
        };
        let row = DotRow {
            packet_counter: 1,
            sample_time_fine_us: 4_294_960_000,
            quat: [1.0, 0.0, 0.0, 0.0],
            dq: [1.0, 0.0, 0.0, 0.0],
            dv: [0.0, 0.0, 0.1635],
            mag: [0.0, 0.39, -0.92],
        };
        let s = dot_csv(&h, &[row, DotRow { packet_counter: 3, ..row }]);
        let lines: Vec<&str> = s.split('\n').collect();
        // Same preamble shape as the real DOT app file in tests/data: 11 lines, then the header.
        let real = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/dot/allwillcome_LTibia_20210820_202113_811_realtime_extquat.csv"
        ))
        .expect("the real DOT file is in tests/data");
        let rl: Vec<&str> = real.split('\n').collect();
        for i in [0usize, 2, 3, 4, 5, 6, 10] {
            assert_eq!(lines[i].split(',').next(), rl[i].split(',').next(), "line {i}");
        }
        assert!(rl[11].starts_with("PacketCounter,SampleTimeFine,Quat_W"));
        assert!(!real.ends_with('\n'));
        assert_eq!(lines[11], DOT_MODE4_COLUMNS);
        assert_eq!(lines[12], "1,4294960000,1.000000,0.000000,0.000000,0.000000,1.000000,0.000000,0.000000,0.000000,0.000000,0.000000,0.163500,0.000000,0.390000,-0.920000,0");
        assert!(lines[13].starts_with("3,"));
        assert!(!s.ends_with('\n'));
    }

    #[test]
    fn qtm_layout() {
        let m =
            MocapSim { names: vec!["HEE".into(), "CL1".into()], frames: vec![vec![Some([1.0, 2.0, 3.0]), None]; 2] };
        let h = QtmHeader { time_stamp: "2023-03-14, 10:21:12.500".into(), time_stamp_s: 1234.5, cameras: 12 };
        let s = qtm_tsv(&h, 100.0, &m);
        let lines: Vec<&str> = s.lines().collect();
        assert_eq!(lines[0], "NO_OF_FRAMES\t2");
        assert_eq!(lines[9], "MARKER_NAMES\tHEE\tCL1");
        assert_eq!(lines[10], "TRAJECTORY_TYPES\tMeasured\tMixed");
        assert_eq!(lines[11], "Frame\tTime\tHEE X\tHEE Y\tHEE Z\tCL1 X\tCL1 Y\tCL1 Z\t");
        assert_eq!(lines[13], "2\t0.01000\t1.000\t2.000\t3.000\t0.000\t0.000\t0.000");
    }
}
