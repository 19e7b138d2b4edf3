//! Loading off the UI thread: a session, a cohort, a single IMU file or the demo, with progress.

use super::state::{Command, Dataset, RefStride, Source};
use crate::model::{Session, Side, TrialSpec};
use crate::signal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::{Arc, Mutex};

/// Shared progress of a running job: a fraction 0…1 and the current stage in words.
#[derive(Debug, Default)]
pub struct Progress {
    fraction_bits: AtomicU32,
    stage: Mutex<String>,
}

impl Progress {
    pub fn set(&self, fraction: f32, stage: impl Into<String>) {
        self.fraction_bits.store(fraction.clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
        if let Ok(mut s) = self.stage.lock() {
            *s = stage.into();
        }
    }
    pub fn fraction(&self) -> f32 {
        f32::from_bits(self.fraction_bits.load(Ordering::Relaxed))
    }
    pub fn stage(&self) -> String {
        self.stage.lock().map(|s| s.clone()).unwrap_or_default()
    }
}

/// What to load.
#[derive(Debug, Clone)]
pub enum Request {
    /// A session folder or `session.toml`, a cohort folder, or one IMU file.
    Path(PathBuf),
    /// One trial of a session already opened.
    Trial { session: Box<Session>, trial: String },
    /// The synthetic walking demo, `duration_s` long.
    Demo { duration_s: f64 },
    /// One sensor of an IMU file holding several (a Movella DOT Server CSV), by its address.
    ImuSensor { path: PathBuf, sensor: String },
}

/// A running load; poll it every frame.
pub struct Job {
    pub what: String,
    pub progress: Arc<Progress>,
    rx: Receiver<Result<Command, String>>,
}

impl Job {
    /// Start `req` on a worker thread; `wake` is called when it is done (the app repaints).
    pub fn spawn(req: Request, wake: impl Fn() + Send + 'static) -> Job {
        let (tx, rx) = mpsc::channel();
        let progress = Arc::new(Progress::default());
        let what = match &req {
            Request::Path(p) => p.display().to_string(),
            Request::Trial { trial, .. } => trial.clone(),
            Request::Demo { .. } => "demo".into(),
            Request::ImuSensor { path, sensor } => format!("{} (sensor {sensor})", path.display()),
        };
        let pr = progress.clone();
        std::thread::spawn(move || {
            let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(req, &pr)))
                .unwrap_or_else(|_| Err("the loader crashed (this is a bug in fpalab; please report it)".into()));
            let _ = tx.send(out);
            wake();
        });
        Job { what, progress, rx }
    }

    /// The result, once the worker has finished.
    pub fn poll(&self) -> Option<Result<Command, String>> {
        match self.rx.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(Err("the loader stopped without an answer".into())),
        }
    }
}

/// Run a request to completion on the current thread (the worker calls this; tests may too).
pub fn run(req: Request, progress: &Progress) -> Result<Command, String> {
    match req {
        Request::Demo { duration_s } => {
            progress.set(0.2, "synthesising");
            Ok(Command::Opened { path: None, source: Source::Demo, dataset: Some(Box::new(demo_dataset(duration_s))) })
        }
        Request::Trial { session, trial } => {
            let spec = session
                .trial(&trial)
                .cloned()
                .ok_or_else(|| format!("session {} has no trial `{trial}`", session.participant))?;
            let d = load_trial(&session, &spec, progress)?;
            Ok(Command::TrialLoaded(Box::new(d)))
        }
        Request::Path(path) => open_path(&path, None, progress),
        Request::ImuSensor { path, sensor } => open_path(&path, Some(&sensor), progress),
    }
}

/// The demo recording as a dataset, with its ground truth as the reference strides.
pub fn demo_dataset(duration_s: f64) -> Dataset {
    let side = Side::Right;
    let (rec, truth) = super::demo::walking(duration_s, 60.0, side);
    let signals = signal::inertial::from_recording(&rec).expect("the demo recording has every column");
    let stride_s = super::demo::STRIDE_S;
    let reference = truth
        .iter()
        .enumerate()
        .map(|(k, &fpa)| {
            // Demo strides run from mid-stance k to mid-stance k+1 (stance is the first 55 % of each 1.1 s).
            let t0 = super::demo::LEAD_IN_S + k as f64 * stride_s + 0.3;
            RefStride { t_start_s: t0, t_end_s: t0 + stride_s, fpa_deg: Some(fpa), excluded: None }
        })
        .collect();
    Dataset {
        label: format!("demo ({duration_s:.0} s synthetic walking)"),
        participant: "demo".into(),
        trial: "walking".into(),
        imu_path: PathBuf::from("demo.csv"),
        condition: crate::model::Condition::Natural,
        side,
        signals: Arc::new(signals),
        calibration: None,
        reference: Some(Arc::new(reference)),
        session: None,
        warnings: Vec::new(),
    }
}

/// The sensors of `path` when it is a Movella DOT Server CSV holding several (else `None`).
fn dot_server_sensors(path: &Path) -> Result<Option<Vec<crate::io::dot_server::SensorSummary>>, String> {
    if path.is_dir() || path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        return Ok(None);
    }
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if crate::io::detect_imu_format(&bytes) != Some(crate::io::ImuFormat::DotServer) {
        return Ok(None);
    }
    let sensors = crate::io::dot_server::sensors(path, &bytes).map_err(|e| e.to_string())?;
    Ok((sensors.len() > 1).then_some(sensors))
}

/// Open a path; `sensor` picks one sensor of a file holding several. Such a file opened without one
/// gives [`Command::Sensors`] with nothing loaded, so the user chooses (the CLI asks for `--sensor`).
fn open_path(path: &Path, sensor: Option<&str>, progress: &Progress) -> Result<Command, String> {
    progress.set(0.05, "reading");
    if !path.exists() {
        return Err(format!("{}: no such file or folder", path.display()));
    }
    if let Some(sensors) = dot_server_sensors(path)? {
        let Some(want) = sensor else {
            return Ok(Command::Sensors { path: path.to_path_buf(), sensors, chosen: None, opened: None });
        };
        let rec = crate::io::read_imu_sensor(path, Some(want)).map_err(|e| e.to_string())?;
        let chosen = rec.metadata.get("sensor").cloned().unwrap_or_else(|| want.to_string());
        let opened = imu_file_opened(path, rec, progress)?;
        return Ok(Command::Sensors {
            path: path.to_path_buf(),
            sensors,
            chosen: Some(chosen),
            opened: Some(Box::new(opened)),
        });
    }
    if let Some(want) = sensor {
        return Err(format!(
            "{}: sensor `{want}` asked for, but the file holds one sensor or is no DOT Server CSV",
            path.display()
        ));
    }
    match crate::io::load_path(path).map_err(|e| e.to_string())? {
        crate::io::Loaded::ImuFile(rec) => imu_file_opened(path, rec, progress),
        crate::io::Loaded::Session(session) => {
            let d = match session.trials.first() {
                Some(t) => Some(Box::new(load_trial(&session, t, progress)?)),
                None => None,
            };
            Ok(Command::Opened {
                path: Some(path.to_path_buf()),
                source: Source::Session(Box::new(session)),
                dataset: d,
            })
        }
        crate::io::Loaded::Cohort(cohort) => {
            let d = match cohort.sessions.first().and_then(|s| s.trials.first().map(|t| (s, t))) {
                Some((s, t)) => Some(Box::new(load_trial(s, t, progress)?)),
                None => None,
            };
            Ok(Command::Opened { path: Some(path.to_path_buf()), source: Source::Cohort(Box::new(cohort)), dataset: d })
        }
    }
}

/// What opening one IMU recording gives: the dataset of the file, its side from its preset (else right).
fn imu_file_opened(path: &Path, rec: crate::model::ImuRecording, progress: &Progress) -> Result<Command, String> {
    progress.set(0.6, "deriving signals");
    // Raw acc + gyr without an orientation output: fpalab's own orientation (strapdown by default).
    let (signals, warnings) = if rec.quat_ls.is_none() {
        let raw =
            crate::orientation::signals_from_raw(&rec, &crate::params::Params::default()).map_err(|e| e.to_string())?;
        (raw.signals, raw.notes)
    } else {
        (signal::inertial::from_recording(&rec).map_err(|e| e.to_string())?, Vec::new())
    };
    let side = rec
        .metadata
        .get("preset")
        .and_then(|n| crate::io::generic::Preset::from_name(n).ok())
        .and_then(|p| p.side())
        .unwrap_or(Side::Right);
    let name = path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    // One sensor of several in the file: say which in the title.
    let several = rec.metadata.get("sensors_in_file").is_some_and(|l| l.contains(','));
    let label = match rec.metadata.get("sensor") {
        Some(addr) if several => format!("{name} · sensor {addr}"),
        _ => name.clone(),
    };
    let d = Dataset {
        label,
        participant: String::new(),
        trial: name,
        imu_path: path.to_path_buf(),
        condition: Default::default(),
        side,
        signals: Arc::new(signals),
        calibration: None,
        reference: None,
        session: None,
        warnings,
    };
    Ok(Command::Opened {
        path: Some(path.to_path_buf()),
        source: Source::Single(path.to_path_buf()),
        dataset: Some(Box::new(d)),
    })
}

fn load_trial(session: &Session, trial: &TrialSpec, progress: &Progress) -> Result<Dataset, String> {
    progress.set(0.1, format!("calibration trials of {}", session.participant));
    let mut warnings = Vec::new();
    let cal = match crate::analysis::load_calibration_data(session) {
        Ok(c) => {
            warnings.extend(c.warnings.iter().cloned()); // the calibration files' reader warnings
            Some(Arc::new(c))
        }
        Err(e) => {
            warnings.push(format!("calibration trials not loaded ({e}); using the single-file calibration"));
            None
        }
    };
    progress.set(0.5, format!("reading {}", trial.imu.display()));
    let rec = crate::analysis::read_session_imu(session, &trial.imu).map_err(|e| e.to_string())?;
    progress.set(0.8, "deriving signals");
    // Raw acc + gyr (manifest `[imu]`, presets) get fpalab's own orientation, as in `fpalab validate`.
    let (_, signals, notes) =
        crate::analysis::recording_signals(rec, &crate::params::Params::default()).map_err(|e| e.to_string())?;
    warnings.extend(notes);
    Ok(Dataset {
        label: format!("{} / {}", session.participant, trial.name),
        participant: session.participant.clone(),
        trial: trial.name.clone(),
        imu_path: trial.imu.clone(),
        condition: trial.condition,
        side: session.side,
        signals: Arc::new(signals),
        calibration: cal,
        reference: None,
        session: Some(Arc::new(session.clone())),
        warnings,
    })
}
