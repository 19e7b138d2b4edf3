//! `fpalab inspect`: print what was read from a file, a session or a cohort.

use crate::io::{self, generic, qtm, Loaded};
use crate::model::{Cohort, ImuRecording, MocapRecording, Session};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Print what fpalab reads from a file: the format and dialect detected, the columns, the sample rate
/// (from the timestamps, and as the header states it), duration, lost-packet gaps, invalid samples, the
/// markers and events of a mocap file, and which analyses the data supports.
///
/// PATH is an IMU file (Movella DOT CSV, Xsens MT Manager .txt, or a raw acc/gyr CSV in a preset layout:
/// gaitmap, x-io — detected from the header as `fpalab analyze` does, or named with --preset), a mocap
/// file (Qualisys TSV, C3D, gaitmap marker CSV), a `session.toml`, a session folder or a cohort folder
/// (lists sessions and trials and checks that every named file exists). Nothing is written.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:\n  fpalab inspect recording.csv\n  fpalab inspect walk.tsv\n  \
fpalab inspect sample_sessions/P01\n  fpalab inspect export_without_header.tsv --marker-names HEE,FM1,FM5 --rate-hz 100\n  \
fpalab inspect tests/data/gaitmap/imu_sample.csv --side right\n  fpalab inspect tests/data/xio/short_walk.csv --preset xio")]
pub struct Args {
    /// IMU file, mocap file, session.toml, session folder or cohort folder.
    pub path: PathBuf,
    /// Marker names for a Qualisys TSV exported without its header, comma-separated in column order.
    #[arg(long, value_delimiter = ',')]
    pub marker_names: Option<Vec<String>>,
    /// Frame rate (Hz) for a Qualisys TSV that does not state it.
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// How many gaps / events to list (the rest are counted).
    #[arg(long, default_value_t = 10)]
    pub max_list: usize,
    /// Refuse a mocap file cut short (fewer Qualisys rows than NO_OF_FRAMES, a C3D whose data ends before its
    /// last frame) or with unknown C3D units, instead of reading what is there with a warning.
    #[arg(long)]
    pub strict: bool,
    /// For a file holding several sensors (Movella DOT Server CSV): describe this one (its Bluetooth
    /// address, as listed). Without it such a file lists its sensors and describes the first.
    #[arg(long, value_name = "ADDRESS")]
    pub sensor: Option<String>,
    /// Column layout of a raw IMU CSV, as `fpalab analyze --preset`: gaitmap-left, gaitmap-right, xio
    /// (detected from the header when not given). With a gaitmap marker CSV, picks that foot's markers.
    #[arg(long)]
    pub preset: Option<String>,
    /// Which sensor of a file holding both feet (gaitmap) to describe when no --preset is given.
    #[arg(long, value_parser = |s: &str| s.parse::<crate::model::Side>())]
    pub side: Option<crate::model::Side>,
}

impl Args {
    /// Arguments for `path` with every option at its default.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Args {
            path: path.into(),
            marker_names: None,
            rate_hz: None,
            max_list: 10,
            strict: false,
            sensor: None,
            preset: None,
            side: None,
        }
    }
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    print!("{}", report(args)?);
    Ok(())
}

/// The text `fpalab inspect` prints.
pub fn report(args: &Args) -> crate::Result<String> {
    let path = &args.path;
    if path.is_dir() || path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        return Ok(match io::load_path(path)? {
            Loaded::Session(s) => describe_session(&s),
            Loaded::Cohort(c) => describe_cohort(&c),
            Loaded::ImuFile(r) => describe_imu(&r, args.max_list),
        });
    }
    if !path.exists() {
        return Err(crate::Error::file(path, "does not exist"));
    }
    let bytes = std::fs::read(path).map_err(|e| crate::Error::file(path, format!("cannot read the file: {e}")))?;
    if io::c3d::looks_like_c3d(&bytes) {
        let opts = io::c3d::C3dOptions { strict: args.strict };
        return match io::c3d::parse_with(path, &bytes, &opts) {
            Ok(rec) => Ok(describe_mocap(&rec, args.max_list)),
            // No markers, an IMU in the analog channels (Vicon Blue Trident through Nexus): describe the IMU.
            Err(_) if io::c3d::has_imu_channels(path, &bytes) => {
                Ok(describe_imu(&io::c3d::parse_imu(path, &bytes)?, args.max_list))
            }
            Err(e) => Err(e),
        };
    }
    if args.marker_names.is_some() || args.rate_hz.is_some() {
        let opts =
            qtm::QtmOptions { marker_names: args.marker_names.clone(), rate_hz: args.rate_hz, strict: args.strict };
        return Ok(describe_mocap(&qtm::parse(path, &bytes, &opts)?, args.max_list));
    }
    if io::detect_imu_format(&bytes) == Some(io::ImuFormat::DotServer) {
        return describe_dot_server(path, &bytes, args.sensor.as_deref(), args.max_list);
    }
    if let Some(a) = &args.sensor {
        return Err(crate::Error::file(
            path,
            format!("--sensor {a}: this is not a Movella DOT Server CSV (the one format holding several sensors)"),
        ));
    }
    let preset = args.preset.as_deref().map(generic::Preset::from_name).transpose()?;
    if let Some(p) = preset {
        if looks_like_marker_csv(&bytes) {
            return describe_marker_csv(path, Some(p), args.max_list);
        }
        let mut s = describe_imu(&generic::read_with_preset(path, p)?, args.max_list);
        let _ = writeln!(s, "preset:     {} (given with --preset)", p.name());
        return Ok(s);
    }
    if io::detect_imu_format(&bytes).is_some() {
        return Ok(describe_imu(&io::parse_imu(path, &bytes)?, args.max_list));
    }
    // The raw layouts `fpalab analyze` recognises from the header (gaitmap, x-io).
    if let Some(s) = describe_detected_preset(path, args)? {
        return Ok(s);
    }
    if looks_like_marker_csv(&bytes) {
        return describe_marker_csv(path, None, args.max_list);
    }
    if io::detect_mocap_format(&bytes).is_some() {
        return Ok(describe_mocap(&io::parse_mocap_with(path, &bytes, args.strict)?, args.max_list));
    }
    // Let the IMU reader explain (empty file, no header row, …).
    io::parse_imu(path, &bytes).map(|r| describe_imu(&r, args.max_list))
}

/// A Movella DOT Server CSV: its sensors (address, rows, rate, duration, lost packets), then the chosen one
/// (`--sensor`, else the first) described like any IMU file.
pub fn describe_dot_server(path: &Path, bytes: &[u8], sensor: Option<&str>, max_list: usize) -> crate::Result<String> {
    let sensors = io::dot_server::sensors(path, bytes)?;
    let chosen = match sensor {
        Some(a) => a.to_string(),
        None => sensors.first().map(|s| s.address.clone()).unwrap_or_default(),
    };
    let rec = io::dot_server::parse(path, bytes, Some(&chosen))?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "sensors:    {} in this file (pick one with --sensor ADDRESS, or `[imu] sensor` in session.toml)",
        sensors.len()
    );
    for x in &sensors {
        let mark = if io::dot_server::same_address(&x.address, &chosen) { "*" } else { " " };
        let _ = writeln!(
            s,
            "          {mark} {}  {} rows from line {}, {:.3} Hz, {:.3} s, {} gap(s) ({} lost sample(s))",
            x.address, x.rows, x.first_line, x.rate_hz, x.duration_s, x.gaps, x.lost_samples
        );
    }
    let _ = writeln!(s, "described:  {} (*)", rec.metadata.get("sensor").map(String::as_str).unwrap_or("?"));
    s.push_str(&describe_imu(&rec, max_list));
    Ok(s)
}

/// A raw IMU CSV whose layout [`generic::detect_preset`] recognises, described with the preset named; for
/// a file holding both feet (gaitmap) `--side` picks the sensor (the left one by default, and the text
/// says how to see the other). `None` when no preset matches.
fn describe_detected_preset(path: &Path, args: &Args) -> crate::Result<Option<String>> {
    use crate::model::Side;
    let one = generic::detect_preset(path, args.side).or_else(|| generic::detect_preset(path, None));
    let (preset, both) = match one {
        Some(p) => (p, false),
        None => match generic::detect_preset(path, Some(Side::Left)) {
            Some(p) => (p, generic::detect_preset(path, Some(Side::Right)).is_some()),
            None => match generic::detect_preset(path, Some(Side::Right)) {
                Some(p) => (p, false),
                None => return Ok(None),
            },
        },
    };
    let mut s = describe_imu(&generic::read_with_preset(path, preset)?, args.max_list);
    let _ = writeln!(s, "preset:     {} (detected from the header)", preset.name());
    if both {
        let _ = writeln!(
            s,
            "            the file holds both feet's sensors; this is the left one (--side right or --preset \
             gaitmap-right for the other)"
        );
    }
    Ok(Some(s))
}

/// A marker CSV with two header rows (marker names, then `x,y,z` axes), as gaitmap's `mocap_sample.csv`.
fn looks_like_marker_csv(bytes: &[u8]) -> bool {
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(1 << 14)]);
    let mut lines = head.lines();
    let (Some(_), Some(l2)) = (lines.next(), lines.next()) else { return false };
    let axes: Vec<&str> = l2.split(',').map(str::trim).filter(|a| !a.is_empty()).collect();
    axes.len() >= 3 && axes.iter().all(|a| matches!(*a, "x" | "y" | "z"))
}

/// A two-header-row marker CSV in gaitmap's layout (mm, 100 Hz: the layout the gaitmap presets and the
/// manifest's `[mocap]` table use); with a preset, the markers that preset names are checked.
fn describe_marker_csv(path: &Path, preset: Option<generic::Preset>, max_list: usize) -> crate::Result<String> {
    let layout = match preset.and_then(|p| p.markers()) {
        Some((l, _)) => l,
        None => generic::MarkerLayout::gaitmap(),
    };
    let rec = generic::read_marker_csv(path, &layout)?;
    let mut s = describe_mocap(&rec, max_list);
    let _ = writeln!(
        s,
        "layout:     marker CSV, 2 header rows, {} Hz and 1 unit = {} m as the gaitmap layout assumes (the file \
         states neither; a session's [mocap] table can set them)",
        layout.rate_hz, layout.unit_m
    );
    if let Some((p, (_, names))) = preset.and_then(|p| p.markers().map(|m| (p, m))) {
        let want: Vec<&str> = [Some(names.heel.as_str()), names.toe.as_deref(), names.fifth_metatarsal.as_deref()]
            .into_iter()
            .flatten()
            .collect();
        let missing: Vec<&str> = want.iter().copied().filter(|n| !rec.markers.iter().any(|m| m.name == *n)).collect();
        let _ = writeln!(
            s,
            "preset:     {} (given with --preset): markers {}{}",
            p.name(),
            want.join(", "),
            if missing.is_empty() { " present".to_string() } else { format!("; missing {}", missing.join(", ")) }
        );
    }
    Ok(s)
}

fn present<T>(v: &Option<Vec<T>>) -> bool {
    v.as_ref().is_some_and(|x| !x.is_empty())
}

/// Human-readable summary of an IMU recording.
pub fn describe_imu(r: &ImuRecording, max_list: usize) -> String {
    let mut s = warning_lines(&r.metadata);
    let _ = writeln!(s, "file:       {}", r.source.path.display());
    let _ = writeln!(s, "format:     {}", r.source.format);
    let _ = writeln!(s, "dialect:    {}", r.source.dialect.join("; "));
    if let Some(c) = r.metadata.get("columns") {
        let _ = writeln!(s, "columns:    {c}");
    }
    if let Some(c) = r.metadata.get("ignored_columns") {
        let _ = writeln!(s, "not used:   {c}");
    }
    if let Some(c) = r.metadata.get("empty_columns") {
        let _ = writeln!(s, "empty:      {c}");
    }
    let stated =
        r.stated_rate_hz.map(|v| format!(" (header states {v} Hz)")).unwrap_or_else(|| " (no stated rate)".into());
    let _ = writeln!(s, "rate:       {:.3} Hz from the timestamps{stated}", r.sample_rate_hz);
    if let Some(t) = r.metadata.get("time_source") {
        let _ = writeln!(s, "time from:  {t}");
    }
    let _ = writeln!(s, "samples:    {}", r.len());
    let _ = writeln!(s, "duration:   {:.3} s", r.duration_s());
    let lost: u64 = r.gaps.iter().map(|g| g.missing_samples).sum();
    let _ = writeln!(s, "gaps:       {} ({} lost sample(s))", r.gaps.len(), lost);
    for g in r.gaps.iter().take(max_list) {
        let _ = writeln!(
            s,
            "            after sample {} at {:.3} s: {} missing, resumes at {:.3} s",
            g.before_index, g.t_before_s, g.missing_samples, g.t_after_s
        );
    }
    if r.gaps.len() > max_list {
        let _ = writeln!(s, "            … and {} more", r.gaps.len() - max_list);
    }
    let invalid = r.valid.iter().filter(|v| !**v).count();
    let _ = writeln!(s, "invalid:    {invalid} sample(s)");
    let mut signals = Vec::new();
    for (ok, name) in [
        (present(&r.quat_ls), "orientation q_LS"),
        (present(&r.dq), "dq"),
        (present(&r.dv_mps), "dv (m/s)"),
        (present(&r.acc_s_mps2), "acc (m/s²)"),
        (present(&r.gyr_s_radps), "gyr (rad/s)"),
        (present(&r.mag_s), "mag (a.u.)"),
        (present(&r.euler_deg), "Euler (deg)"),
        (present(&r.free_acc_l_mps2), "free acc (m/s², L)"),
        (present(&r.packet_counter), "packet counter"),
    ] {
        if ok {
            signals.push(name);
        }
    }
    let _ = writeln!(s, "signals:    {}", signals.join(", "));
    let _ = writeln!(s, "supports:   {}", r.capabilities().join("; "));
    for (k, v) in &r.metadata {
        if matches!(k.as_str(), "columns" | "ignored_columns" | "empty_columns" | "time_source") {
            continue;
        }
        let _ = writeln!(s, "  {k}: {v}");
    }
    s
}

/// The `warning.*` metadata entries of a recording as `WARNING:` lines (the readers' loud warnings: a file
/// cut short, unknown units, a rate that disagrees with the header).
pub fn warning_lines(metadata: &std::collections::BTreeMap<String, String>) -> String {
    let mut s = String::new();
    for (k, v) in metadata {
        if let Some(what) = k.strip_prefix("warning.") {
            let _ = writeln!(s, "WARNING ({what}): {v}");
        }
    }
    s
}

/// Human-readable summary of a mocap recording.
pub fn describe_mocap(r: &MocapRecording, max_list: usize) -> String {
    let mut s = warning_lines(&r.metadata);
    let _ = writeln!(s, "file:       {}", r.source.path.display());
    let _ = writeln!(s, "format:     {}", r.source.format);
    let _ = writeln!(s, "dialect:    {}", r.source.dialect.join("; "));
    let _ = writeln!(s, "rate:       {} Hz", r.rate_hz);
    let _ = writeln!(s, "frames:     {}", r.len());
    let t0 = r.time_s.first().copied().unwrap_or(0.0);
    let _ = writeln!(s, "time:       {:.3} .. {:.3} s ({:.3} s)", t0, r.duration_s(), r.duration_s() - t0);
    let _ = writeln!(s, "markers:    {} (name: frames seen)", r.markers.len());
    for m in &r.markers {
        let seen = m.positions_m.iter().filter(|p| p.is_some()).count();
        let pct = if m.positions_m.is_empty() { 0.0 } else { 100.0 * seen as f64 / m.positions_m.len() as f64 };
        let _ = writeln!(s, "            {}: {seen}/{} ({pct:.1} %)", m.name, m.positions_m.len());
    }
    let _ = writeln!(s, "events:     {}", r.events.len());
    for e in r.events.iter().take(max_list) {
        let frame = e.frame.map(|f| format!(" (frame {f})")).unwrap_or_default();
        let _ = writeln!(s, "            {} at {:.4} s{frame}", e.label, e.time_s);
    }
    if r.events.len() > max_list {
        let _ = writeln!(s, "            … and {} more", r.events.len() - max_list);
    }
    let _ =
        writeln!(s, "supports:   marker FPA reference (heel and metatarsal/toe markers needed), optical calibration");
    for (k, v) in &r.metadata {
        let _ = writeln!(s, "  {k}: {v}");
    }
    s
}

fn show_path(root: &Path, p: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}

/// Human-readable summary of a session.
pub fn describe_session(se: &Session) -> String {
    let mut s = String::new();
    let root = se.root();
    let _ = writeln!(s, "session:    {}", se.manifest_path.display());
    let _ = writeln!(s, "participant {} , side {}", se.participant, se.side.as_str());
    let c = &se.calibration;
    let opt = |p: &Option<PathBuf>| p.as_ref().map(|p| show_path(&root, p)).unwrap_or_else(|| "—".into());
    let _ = writeln!(
        s,
        "calibration static_imu {}, static_mocap {}, dynamic_imu {}, fixture yaw offset {} deg",
        opt(&c.static_imu),
        opt(&c.static_mocap),
        opt(&c.dynamic_imu),
        c.fixture_yaw_offset_deg
    );
    let m = &se.markers;
    let o = |x: &Option<String>| x.clone().unwrap_or_else(|| "—".into());
    let _ = writeln!(
        s,
        "markers    heel {}, FM1 {}, FM5 {}, FM2 {}, between {}, toe {}, sensor cluster {}",
        if m.heel.is_empty() { "—" } else { &m.heel },
        o(&m.first_metatarsal),
        o(&m.fifth_metatarsal),
        o(&m.second_metatarsal),
        o(&m.between_metatarsals),
        o(&m.toe),
        m.sensor_cluster.len()
    );
    if let Some(f) = &se.imu_format {
        let how = match f.preset {
            Some(p) => {
                let name = crate::io::generic::Preset::ALL.iter().find(|(q, _)| *q == p).map_or("?", |(_, n)| *n);
                format!("preset {name}")
            }
            None => "the manifest's [imu] layout".to_string(),
        };
        let _ = writeln!(s, "imu files  generic acc/gyr CSV, {how}");
    }
    if let Some(a) = &se.imu_sensor {
        let _ = writeln!(s, "imu files  Movella DOT Server CSV, sensor {a}");
    }
    if let Some(f) = &se.mocap_format {
        let renames: Vec<String> = f.rename.iter().map(|(a, b)| format!("{a} -> {b}")).collect();
        let _ = writeln!(
            s,
            "mocap      marker CSV, {} header row(s), {} Hz, 1 unit = {} m{}",
            f.layout.header_rows,
            f.layout.rate_hz,
            f.layout.unit_m,
            if renames.is_empty() { String::new() } else { format!(", renamed {}", renames.join(", ")) }
        );
    }
    if let Some([t0, t1]) = c.static_imu_window_s {
        let _ = writeln!(s, "static     IMU window {t0} .. {t1} s of the static file");
    }
    if let Some([x, y, z]) = c.sensor_position_in_foot_m {
        let _ = writeln!(s, "sensor     position in the foot F (heel origin) [{x}, {y}, {z}] m");
    }
    let _ = writeln!(
        s,
        "lab        walkway {} .. {} m along {}",
        se.lab.walkway_min_m,
        se.lab.walkway_max_m,
        if se.lab.walkway_axis == 0 { "x" } else { "y" }
    );
    let _ = writeln!(s, "trials:     {}", se.trials.len());
    for t in &se.trials {
        let sync = t.sync_offset_s.map(|v| format!(", sync offset {v} s")).unwrap_or_default();
        let _ = writeln!(
            s,
            "  {:<12} {:<8} imu {}  mocap {}{sync}",
            t.name,
            t.condition.as_str(),
            show_path(&root, &t.imu),
            t.mocap.as_ref().map(|p| show_path(&root, p)).unwrap_or_else(|| "—".into())
        );
    }
    s
}

/// Human-readable summary of a cohort.
pub fn describe_cohort(c: &Cohort) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "cohort:     {} ({} session(s))", c.root.display(), c.sessions.len());
    for se in &c.sessions {
        let names: Vec<&str> = se.trials.iter().map(|t| t.name.as_str()).collect();
        let _ = writeln!(
            s,
            "  {:<8} side {:<5} {} trial(s): {}  ({})",
            se.participant,
            se.side.as_str(),
            se.trials.len(),
            names.join(", "),
            show_path(&c.root, &se.manifest_path)
        );
    }
    s
}
