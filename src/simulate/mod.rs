//! A physical gait and sensor simulator with ground truth, writing vendor-format files.
//!
//! - [`gait`]: the rigid-foot pose model (C² piecewise quintics: heel rocker, foot-flat, push-off about
//!   the metatarsal heads, swing; lifts and flexions).
//! - [`protocol`]: participants and the thesis protocol (§7) as pose timelines with per-stride truth.
//! - [`sensor`]: the DOT (strapdown increments, filter orientation with its errors, magnetometer,
//!   packet loss, clock) and the Qualisys markers.
//! - [`errors`]: the switchable, scalable error sources ([`SimErrors`]).
//! - [`rng`]: the self-contained PRNG (output never changes with a dependency version).
//!
//! [`write_cohort`] writes a cohort folder (`P01/session.toml`, DOT CSV, QTM TSV, `truth/`); see
//! `docs/simulator.md`.

pub mod errors;
pub mod gait;
pub mod protocol;
pub mod rng;
pub mod sensor;

pub use errors::SimErrors;
pub use protocol::Protocol;

use crate::error::{Error, Result};
use crate::export::vendor::{self, DotHeader, Manifest, ManifestTrial, QtmHeader};
pub use crate::export::vendor::{DotDialect, MocapFileFormat};
use crate::model::Condition;
use protocol::{Participant, TrialKind, TrialPlan};
use rayon::prelude::*;
use rng::Rng;
use sensor::{ImuSetup, ImuSim, MocapSim};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Which participants get the 10-minute trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TenMinute {
    #[default]
    All,
    /// Only the first participant (keeps a bundled cohort small).
    First,
    None,
}

impl std::str::FromStr for TenMinute {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "all" => Ok(TenMinute::All),
            "first" => Ok(TenMinute::First),
            "none" => Ok(TenMinute::None),
            o => Err(format!("--ten-minute must be all | first | none, got `{o}`")),
        }
    }
}

/// In which sensor frame the DOT's `dv` over an interval is expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DvFrame {
    /// The sensor frame at the start of the interval (standard strapdown: `v_k = v_{k−1} + R_LS(t_{k−1})·dv_k − g·Δt`).
    #[default]
    Start,
    /// The sensor frame at the end of the interval (`R_LS(t_k)·dv_k`), for comparison.
    End,
}

impl std::str::FromStr for DvFrame {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "start" => Ok(DvFrame::Start),
            "end" => Ok(DvFrame::End),
            o => Err(format!("--dv-frame must be start | end, got `{o}`")),
        }
    }
}

/// What to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    pub participants: usize,
    pub seed: u64,
    pub protocol: Protocol,
    pub errors: SimErrors,
    pub ten_minute: TenMinute,
    pub dv_frame: DvFrame,
    /// Which program "wrote" the DOT CSVs: participant `i` gets `dot_dialects[i % len]` (empty = app 2021).
    pub dot_dialects: Vec<DotDialect>,
    /// Which file the mocap trials are written as: participant `i` gets `mocap_formats[i % len]` (empty =
    /// Qualisys TSV).
    pub mocap_formats: Vec<MocapFileFormat>,
    /// The sync lift and where the walkway lies ([`protocol::LabVariant`]; default: the thesis-like lab).
    pub variant: protocol::LabVariant,
    /// Write the walkway limits as `[lab]` into every manifest (default). Without them, `validate`
    /// uses `walkway = "auto"` (another lab's user who has not measured the walkway).
    pub lab_in_manifest: bool,
    /// The DOT output rate, Hz (60, or 120 as the DOT also records); `SampleTimeFine` steps by
    /// [`sensor::dot_dt_us`] and the preamble states it (`OutputRate:`).
    pub imu_rate_hz: u32,
    /// Length of the long mixed trial (`10MIN`), s: 600 in the thesis protocol; longer for day-long or
    /// hour-long recordings (the memory benchmark of docs/benchmarks.md uses 3600). The short protocol
    /// keeps its 75 s.
    pub long_trial_s: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            participants: 3,
            seed: 1,
            protocol: Protocol::Thesis,
            errors: SimErrors::realistic(),
            ten_minute: TenMinute::All,
            dv_frame: DvFrame::Start,
            dot_dialects: vec![DotDialect::App2021],
            mocap_formats: vec![MocapFileFormat::QtmTsv],
            variant: protocol::LabVariant::default(),
            lab_in_manifest: true,
            imu_rate_hz: 60,
            long_trial_s: 600.0,
        }
    }
}

impl SimConfig {
    /// The DOT dialect of participant `index` (0-based).
    pub fn dot_dialect(&self, index: usize) -> DotDialect {
        if self.dot_dialects.is_empty() {
            DotDialect::App2021
        } else {
            self.dot_dialects[index % self.dot_dialects.len()]
        }
    }
    /// The mocap file format of participant `index` (0-based).
    pub fn mocap_format(&self, index: usize) -> MocapFileFormat {
        if self.mocap_formats.is_empty() {
            MocapFileFormat::QtmTsv
        } else {
            self.mocap_formats[index % self.mocap_formats.len()]
        }
    }
    fn has_ten_minute(&self, index: usize) -> bool {
        match self.ten_minute {
            TenMinute::All => true,
            TenMinute::First => index == 0,
            TenMinute::None => false,
        }
    }
    /// Time of the sync lift in every trial, s after the IMU's first sample (≥ 3 s standing in both
    /// the IMU and the mocap recording, whatever the clock offset).
    pub fn sync_lift_s(&self) -> f64 {
        3.2 + self.errors.sync_offset_max_s
    }
    /// The simulated lab's walkway limits ([`protocol::lab_settings`], moved with the walkway).
    pub fn lab_settings(&self) -> crate::model::LabSettings {
        let mut l = protocol::lab_settings();
        let d = self.variant.walkway_shift_m[l.walkway_axis.min(1)];
        l.walkway_min_m += d;
        l.walkway_max_m += d;
        l
    }
}

/// One simulated trial: its plan (pose timeline and truth), the DOT and Qualisys recordings.
#[derive(Debug, Clone)]
pub struct TrialSim {
    pub plan: TrialPlan,
    pub imu: ImuSim,
    pub mocap: Option<MocapSim>,
    /// Mocap time = IMU time + offset, s.
    pub sync_offset_s: f64,
    /// Fixture yaw on the shoe relative to the static calibration at the trial's start and end, deg.
    pub mount_yaw_start_deg: f64,
    pub mount_yaw_end_deg: f64,
    pub imu_file: String,
    pub mocap_file: Option<String>,
}

/// One participant's simulated session.
#[derive(Debug, Clone)]
pub struct SessionSim {
    pub participant: Participant,
    pub trials: Vec<TrialSim>,
}

fn file_stem(name: &str) -> String {
    name.to_ascii_lowercase()
}

/// Simulate participant `index` (0-based) of the cohort described by `cfg`.
pub fn simulate_participant(cfg: &SimConfig, index: usize) -> SessionSim {
    let p = Participant::draw(cfg.seed, index, &cfg.errors);
    let plans = protocol::session_plan(
        &p,
        cfg.seed,
        cfg.protocol,
        cfg.has_ten_minute(index),
        cfg.sync_lift_s(),
        &cfg.variant,
        cfg.long_trial_s,
    );
    let mut r = Rng::fork(cfg.seed, &[3, index as u64]);
    let drift_sign = if r.uniform() < 0.5 { -1.0 } else { 1.0 };
    let drift_rate = drift_sign * cfg.errors.fixture_drift_deg_per_10min.to_radians() / 600.0;
    let mut session_t = 0.0;
    let mut trials = Vec::new();
    for (k, plan) in plans.into_iter().enumerate() {
        let mut tr = Rng::fork(cfg.seed, &[4, index as u64, k as u64]);
        let setup = ImuSetup {
            participant: &p,
            errors: &cfg.errors,
            drift0_rad: drift_rate * session_t,
            drift_rate_radps: drift_rate,
            dv_end_frame: cfg.dv_frame == DvFrame::End,
            dt_us: sensor::dot_dt_us(cfg.imu_rate_hz),
        };
        let imu = sensor::simulate_imu(&plan, &setup, &mut tr);
        let has_mocap = plan.kind != TrialKind::Dynamic;
        let offset = if cfg.errors.sync_offset_max_s > 0.0 {
            tr.range(-cfg.errors.sync_offset_max_s, cfg.errors.sync_offset_max_s)
        } else {
            0.0
        };
        let mocap = has_mocap.then(|| sensor::simulate_mocap(&plan, &setup, offset, &mut tr));
        let stem = file_stem(&plan.name);
        let t_end = plan.t_end_s;
        trials.push(TrialSim {
            mount_yaw_start_deg: (drift_rate * session_t).to_degrees(),
            mount_yaw_end_deg: (drift_rate * (session_t + t_end)).to_degrees(),
            imu_file: format!("{stem}.csv"),
            mocap_file: has_mocap.then(|| format!("{stem}.{}", cfg.mocap_format(index).extension())),
            sync_offset_s: if has_mocap { offset } else { 0.0 },
            plan,
            imu,
            mocap,
        });
        session_t += t_end + 60.0;
    }
    SessionSim { participant: p, trials }
}

/// The files of one session, as (path relative to the cohort root, content).
pub fn session_files(cfg: &SimConfig, s: &SessionSim) -> Vec<(PathBuf, Vec<u8>)> {
    let p = &s.participant;
    let dir = PathBuf::from(&p.id);
    let mut out = Vec::new();
    let mut trials = Vec::new();
    let mut static_mocap = None;
    for (k, t) in s.trials.iter().enumerate() {
        let day = 10 + p.index % 18;
        let minute = (k * 4) % 60;
        let header = DotHeader {
            device_tag: format!("FPA-{}", p.id),
            start_time: format!("2023-03-{day:02}_10:{minute:02}:13_{:03} GMT+1", (p.index * 37 + k * 11) % 1000),
            output_rate_hz: cfg.imu_rate_hz,
        };
        out.push((
            dir.join(&t.imu_file),
            vendor::dot_csv_dialect(cfg.dot_dialect(p.index), &header, &t.imu.rows).into(),
        ));
        if let (Some(m), Some(f)) = (&t.mocap, &t.mocap_file) {
            // QTM's time stamp: the moment of its first frame (IMU start − offset).
            let secs = 36_000.0 + k as f64 * 240.0 + 13.0 - t.sync_offset_s;
            let qh = QtmHeader {
                time_stamp: format!("2023-03-{day:02}, 10:{minute:02}:{:06.3}", 13.0 - t.sync_offset_s),
                time_stamp_s: secs,
                cameras: 12,
            };
            let bytes = match cfg.mocap_format(p.index) {
                MocapFileFormat::QtmTsv => vendor::qtm_tsv(&qh, sensor::MOCAP_RATE_HZ, m).into(),
                MocapFileFormat::C3dInteger => vendor::c3d(sensor::MOCAP_RATE_HZ, m, vendor::C3dStorage::Integer),
                MocapFileFormat::C3dFloat => vendor::c3d(sensor::MOCAP_RATE_HZ, m, vendor::C3dStorage::Float),
            };
            out.push((dir.join(f), bytes));
        }
        match t.plan.kind {
            TrialKind::Static => static_mocap = t.mocap_file.clone(),
            TrialKind::Dynamic => {}
            TrialKind::Walking => {
                trials.push(ManifestTrial {
                    name: t.plan.name.clone(),
                    condition: t.plan.condition.as_str().to_string(),
                    imu: t.imu_file.clone(),
                    mocap: t.mocap_file.clone(),
                });
                out.push((dir.join("truth").join(format!("{}.csv", t.plan.name)), truth_csv(cfg, t).into()));
            }
        }
    }
    let manifest = Manifest {
        participant: p.id.clone(),
        side: p.side.as_str().to_string(),
        static_imu: "static.csv".into(),
        static_mocap,
        dynamic_imu: "dynamic.csv".into(),
        fixture_yaw_offset_deg: 0.0,
        sensor_position_in_foot_m: Some(measured_sensor_position(cfg, p)),
        lab: cfg.lab_in_manifest.then(|| {
            let l = cfg.lab_settings();
            (l.walkway_min_m, l.walkway_max_m)
        }),
        trials,
        comments: vec![format!(
            "Simulated by fpalab {} (seed {}, protocol {}); ground truth in truth/.",
            env!("CARGO_PKG_VERSION"),
            cfg.seed,
            cfg.protocol.as_str()
        )],
    };
    out.push((dir.join("session.toml"), vendor::session_toml(&manifest).into()));
    out.push((dir.join("truth").join("mount.toml"), mount_toml(cfg, s).into()));
    out
}

/// The sensor position in the foot frame as written to the manifest (as if measured with a tape): the
/// true lever arm plus `errors.sensor_position_mm` (SD per axis; its own random stream), m.
pub fn measured_sensor_position(cfg: &SimConfig, p: &Participant) -> [f64; 3] {
    let mut r = Rng::fork(cfg.seed, &[5, p.index as u64]);
    let sd = cfg.errors.sensor_position_mm * 1e-3;
    let l = p.lever_f_m;
    [l.x + sd * r.normal(), l.y + sd * r.normal(), l.z + sd * r.normal()]
}

fn cond_str(c: Condition) -> &'static str {
    c.as_str()
}

/// `truth/<TRIAL>.csv`: one row per stride (mid-stance to mid-stance) of the walking trial.
pub fn truth_csv(cfg: &SimConfig, t: &TrialSim) -> String {
    let lab = cfg.lab_settings();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# fpalab simulate ground truth, trial {}, seed {}, protocol {}",
        t.plan.name,
        cfg.seed,
        cfg.protocol.as_str()
    );
    s.push_str("# t_start_s/t_end_s: mid-stance midpoints, s since the first sample of the IMU file; *_mocap_s: the same in the mocap file's time\n");
    s.push_str("# fpa_deg: angle from the heel-to-heel stride vector to the foot's forward axis at the first mid-stance, toe-out positive\n");
    s.push_str("# fpa_sensor_deg: the same to the sensor's displacement (what an exact trajectory method measures)\n");
    let _ = writeln!(
        s,
        "# in_walkway: both heels within the lab walkway limits {} .. {} m on the lab y axis",
        lab.walkway_min_m, lab.walkway_max_m
    );
    s.push_str("stride,t_start_s,t_end_s,fpa_deg,fpa_sensor_deg,turning,condition,in_walkway,heel_x_start_m,heel_y_start_m,heel_y_end_m,stride_length_m,t_start_mocap_s,t_end_mocap_s\n");
    for (k, st) in t.plan.strides.iter().enumerate() {
        let y_end = st.heel_end_m.y;
        let inside = |y: f64| y >= lab.walkway_min_m && y <= lab.walkway_max_m;
        let _ = write!(s, "{k},");
        for (v, d) in [(st.t_start_s, 4), (st.t_end_s, 4), (st.fpa_deg, 4), (st.fpa_sensor_deg, 4)] {
            vendor::push_fixed(&mut s, v, d);
            s.push(',');
        }
        let _ = write!(s, "{},{},{},", st.turning, cond_str(st.condition), inside(st.heel_start_m.y) && inside(y_end));
        for (v, d) in [
            (st.heel_start_m.x, 4),
            (st.heel_start_m.y, 4),
            (y_end, 4),
            (st.length_m, 4),
            (st.t_start_s + t.sync_offset_s, 4),
        ] {
            vendor::push_fixed(&mut s, v, d);
            s.push(',');
        }
        vendor::push_fixed(&mut s, st.t_end_s + t.sync_offset_s, 4);
        s.push('\n');
    }
    s
}

/// `truth/mount.toml`: the true sensor-in-foot rotation and per-trial facts.
pub fn mount_toml(cfg: &SimConfig, s: &SessionSim) -> String {
    let p = &s.participant;
    let r = p.r_fs.to_rotation_matrix();
    let (roll, pitch, yaw) = r.euler_angles();
    let mut o = String::new();
    o.push_str("# Ground truth of the simulated sensor mount (fpalab simulate).\n");
    o.push_str("# R_FS maps sensor-frame vectors into the foot frame F (x forward, y left, z up): v_F = R_FS v_S;\n");
    o.push_str("# angles ZYX as fpalab's SensorToFoot::angles(): R_FS = Rz(yaw) Ry(pitch) Rx(roll).\n");
    let _ = writeln!(
        o,
        "participant = \"{}\"\nside = \"{}\"\nseed = {}\nprotocol = \"{}\"",
        p.id,
        p.side.as_str(),
        cfg.seed,
        cfg.protocol.as_str()
    );
    let f = |x: f64, d: u32| {
        let mut t = String::new();
        vendor::push_fixed(&mut t, x, d);
        t
    };
    let _ = writeln!(
        o,
        "foot_length_m = {}\nstride_length_m = {}\nstride_time_s = {}",
        f(p.foot_length_m, 4),
        f(p.stride_length_m, 4),
        f(p.stride_time_s, 4)
    );
    let _ = writeln!(
        o,
        "fpa_mean_deg = {{ natural = {}, toe-in = {}, toe-out = {} }}",
        f(p.fpa_mean_deg[0], 3),
        f(p.fpa_mean_deg[1], 3),
        f(p.fpa_mean_deg[2], 3)
    );
    o.push_str("\n[r_fs]\n");
    let _ = writeln!(
        o,
        "roll_deg = {}\npitch_deg = {}\nyaw_deg = {}",
        f(roll.to_degrees(), 6),
        f(pitch.to_degrees(), 6),
        f(yaw.to_degrees(), 6)
    );
    o.push_str("matrix = [");
    for i in 0..3 {
        let _ = write!(
            o,
            "{}[{}, {}, {}]",
            if i > 0 { ", " } else { "" },
            f(r[(i, 0)], 9),
            f(r[(i, 1)], 9),
            f(r[(i, 2)], 9)
        );
    }
    o.push_str("]\n");
    let l = p.lever_f_m;
    let _ = writeln!(o, "lever_arm_f_m = [{}, {}, {}]", f(l.x, 4), f(l.y, 4), f(l.z, 4));
    let a = p.flexion_axis_f.into_inner();
    let _ = writeln!(
        o,
        "# axis of the dorsi/plantar flexions of the dynamic trial, F (unit)\nflexion_axis_f = [{}, {}, {}]",
        f(a.x, 6),
        f(a.y, 6),
        f(a.z, 6)
    );
    o.push_str("\n[markers_placement_error_f_mm]\n");
    for (n, e) in &p.placement_error_m {
        let _ = writeln!(o, "{n} = [{}, {}, {}]", f(e.x * 1e3, 3), f(e.y * 1e3, 3), f(e.z * 1e3, 3));
    }
    for t in &s.trials {
        o.push_str("\n[[trial]]\n");
        let _ = writeln!(o, "name = \"{}\"\nimu = \"{}\"", t.plan.name, t.imu_file);
        if let Some(m) = &t.mocap_file {
            let _ = writeln!(o, "mocap = \"{m}\"");
        }
        let _ = writeln!(o, "# mocap time = IMU time + sync_offset_s\nsync_offset_s = {}", f(t.sync_offset_s, 6));
        if let Some(l) = t.plan.sync_lift_s {
            let _ = writeln!(o, "sync_lift_start_imu_s = {}", f(l, 4));
        }
        let _ = writeln!(
            o,
            "mount_yaw_change_start_deg = {}\nmount_yaw_change_end_deg = {}",
            f(t.mount_yaw_start_deg, 4),
            f(t.mount_yaw_end_deg, 4)
        );
        let _ = writeln!(
            o,
            "samples_generated = {}\npackets_lost = {}\nsample_time_fine_start_us = {}",
            t.imu.n_generated, t.imu.packets_lost, t.imu.start_us
        );
    }
    o
}

/// The relative paths `write_cohort` will create, known before simulating (for the overwrite check).
pub fn planned_files(cfg: &SimConfig) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for i in 0..cfg.participants {
        let d = PathBuf::from(format!("P{:02}", i + 1));
        let mut trials = vec!["static", "dynamic", "nw", "ti", "to"];
        if cfg.has_ten_minute(i) {
            trials.push("10min");
        }
        for t in &trials {
            v.push(d.join(format!("{t}.csv")));
            if *t != "dynamic" {
                v.push(d.join(format!("{t}.{}", cfg.mocap_format(i).extension())));
            }
        }
        for t in ["NW", "TI", "TO"].iter().chain(cfg.has_ten_minute(i).then_some(&"10MIN")) {
            v.push(d.join("truth").join(format!("{t}.csv")));
        }
        v.push(d.join("session.toml"));
        v.push(d.join("truth").join("mount.toml"));
    }
    v
}

/// What `write_cohort` wrote.
#[derive(Debug, Clone, Default)]
pub struct CohortSummary {
    pub files: usize,
    pub bytes: u64,
    pub strides: usize,
    pub straight_strides: usize,
}

/// Simulate the cohort and write it under `out_dir`, one participant per rayon task. Refuses to
/// overwrite any existing file unless `force`; `progress` is called once per finished participant.
pub fn write_cohort(
    out_dir: &Path,
    cfg: &SimConfig,
    force: bool,
    progress: &(dyn Fn() + Sync),
) -> Result<CohortSummary> {
    if cfg.participants == 0 || cfg.participants > 99 {
        return Err(Error::Other(format!("--participants must be 1–99, got {}", cfg.participants)));
    }
    cfg.errors.validate().map_err(Error::Other)?;
    if !force {
        let existing: Vec<String> =
            planned_files(cfg).iter().filter(|p| out_dir.join(p).exists()).map(|p| p.display().to_string()).collect();
        if !existing.is_empty() {
            return Err(Error::file(
                out_dir,
                format!(
                    "{} file(s) exist already and would be overwritten (e.g. {}); use --force or another folder",
                    existing.len(),
                    existing[0]
                ),
            ));
        }
    }
    let results: Vec<Result<CohortSummary>> = (0..cfg.participants)
        .into_par_iter()
        .map(|i| {
            let s = simulate_participant(cfg, i);
            let mut sum = CohortSummary::default();
            for t in &s.trials {
                sum.strides += t.plan.strides.len();
                sum.straight_strides += t.plan.strides.iter().filter(|s| !s.turning).count();
            }
            for (rel, content) in session_files(cfg, &s) {
                let path = out_dir.join(&rel);
                if let Some(parent) = path.parent() {
                    std::fs::create_dir_all(parent)
                        .map_err(|e| Error::file(parent, format!("cannot create folder: {e}")))?;
                }
                crate::export::write_file(&path, &content, force)?;
                sum.files += 1;
                sum.bytes += content.len() as u64;
            }
            progress();
            Ok(sum)
        })
        .collect();
    let mut total = CohortSummary::default();
    for r in results {
        let s = r?;
        total.files += s.files;
        total.bytes += s.bytes;
        total.strides += s.strides;
        total.straight_strides += s.straight_strides;
    }
    Ok(total)
}

/// The simulated DOT file as an in-memory [`crate::model::ImuRecording`] — what `io::read_imu` returns
/// for the written CSV, up to its 6 decimals (times from `SampleTimeFine` unwrapped, gaps from the
/// packet counter).
pub fn to_recording(imu: &ImuSim) -> crate::model::ImuRecording {
    use nalgebra::{Quaternion, UnitQuaternion, Vector3};
    let rows = &imu.rows;
    let mut rec = crate::model::ImuRecording {
        sample_rate_hz: 1e6 / imu.dt_us as f64,
        stated_rate_hz: Some((1e6 / imu.dt_us as f64).round()),
        ..Default::default()
    };
    rec.source.format = "Movella DOT CSV (simulated, in memory)".into();
    let first = rows.first().map(|r| r.sample_time_fine_us as u64).unwrap_or(0);
    let mut last = first;
    let mut wraps = 0u64;
    let mut time = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let t = r.sample_time_fine_us as u64;
        if i > 0 && t < last {
            wraps += 1;
        }
        last = t;
        time.push(((t + (wraps << 32)) - first) as f64 * 1e-6);
    }
    let q = |a: &[f64; 4]| UnitQuaternion::from_quaternion(Quaternion::new(a[0], a[1], a[2], a[3]));
    rec.quat_ls = Some(rows.iter().map(|r| q(&r.quat)).collect());
    rec.dq = Some(rows.iter().map(|r| q(&r.dq)).collect());
    rec.dv_mps = Some(rows.iter().map(|r| Vector3::new(r.dv[0], r.dv[1], r.dv[2])).collect());
    rec.mag_s = Some(rows.iter().map(|r| Vector3::new(r.mag[0], r.mag[1], r.mag[2])).collect());
    rec.packet_counter = Some(rows.iter().map(|r| r.packet_counter).collect());
    for i in 1..rows.len() {
        let miss = rows[i].packet_counter - rows[i - 1].packet_counter - 1;
        if miss > 0 {
            rec.gaps.push(crate::model::Gap {
                before_index: i - 1,
                missing_samples: miss,
                t_before_s: time[i - 1],
                t_after_s: time[i],
            });
        }
    }
    rec.valid = vec![true; rows.len()];
    rec.time_s = time;
    rec
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_and_long_trial_options() {
        // The long trial lasts what was asked (the 600 s default gives the thesis' 10-minute file).
        let cfg = SimConfig { participants: 1, long_trial_s: 1800.0, ..Default::default() };
        let p = Participant::draw(cfg.seed, 0, &cfg.errors);
        for (asked, want) in [(600.0, 600.0), (1800.0, 1800.0)] {
            let plans = protocol::session_plan(&p, 1, Protocol::Thesis, true, cfg.sync_lift_s(), &cfg.variant, asked);
            let long = plans.last().unwrap();
            assert_eq!(long.name, "10MIN");
            assert!((long.t_end_s - want).abs() < 15.0, "asked {asked} s, got {} s", long.t_end_s);
        }
        // At 120 Hz `SampleTimeFine` steps by 8 333 µs, the preamble says 120Hz and the reader agrees.
        let cfg = SimConfig { participants: 1, protocol: Protocol::Short, imu_rate_hz: 120, ..Default::default() };
        let s = simulate_participant(&cfg, 0);
        let t = &s.trials[0];
        assert_eq!(t.imu.dt_us, 8_333);
        let dt = t.imu.rows[1].sample_time_fine_us.wrapping_sub(t.imu.rows[0].sample_time_fine_us);
        assert!(dt.is_multiple_of(8_333) && dt > 0, "{dt}");
        let n_60 = {
            let c60 = SimConfig { imu_rate_hz: 60, ..cfg.clone() };
            simulate_participant(&c60, 0).trials[0].imu.n_generated
        };
        assert!((t.imu.n_generated as f64 / n_60 as f64 - 2.0).abs() < 0.01, "{} vs {n_60}", t.imu.n_generated);
        let files = session_files(&cfg, &s);
        let (path, bytes) = files.iter().find(|(p, _)| p.extension().is_some_and(|e| e == "csv")).unwrap();
        assert!(String::from_utf8_lossy(bytes).contains("OutputRate:,120Hz"), "{}", path.display());
        let rec = crate::io::dot::parse(path, bytes).unwrap();
        assert_eq!(rec.stated_rate_hz, Some(120.0));
        assert!((rec.sample_rate_hz - 120.0).abs() < 0.01, "{}", rec.sample_rate_hz);
        let mem = to_recording(&t.imu);
        assert_eq!(mem.stated_rate_hz, Some(120.0));
        assert_eq!(mem.sample_rate_hz.to_bits(), rec.sample_rate_hz.to_bits());
    }
}
