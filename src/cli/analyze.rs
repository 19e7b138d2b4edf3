//! `fpalab analyze`: the FPA of every stride of a session, a trial or a single IMU file.

use crate::analysis::{self, TrialAnalysis};
use crate::export;
use crate::model::{Session, Side};
use crate::params::{CalibrationMode, Method, Params};
use anyhow::{bail, Context};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Estimate the FPA of every stride.
///
/// PATH is a session folder (holding `session.toml`), a `session.toml`, a cohort folder (sub-folders with
/// one `session.toml` each) or a single IMU file (then give --side). Writes one row per stride to --out as
/// tidy CSV (parameters in `#` comment lines), or prints a table and a summary.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Examples:\n  fpalab analyze sample_sessions/P01 --trial NW\n  fpalab analyze sample_sessions --out strides.csv\n  fpalab analyze recording.csv --side left --calibration none\n  fpalab analyze tests/data/gaitmap/imu_sample.csv --preset gaitmap-left\n  fpalab analyze tests/data/xio/short_walk.csv --preset xio --side right\n  fpalab analyze dot_server.csv --sensor D4:22:CD:00:05:E2 --side left --calibration fixture"
)]
pub struct Args {
    /// Session folder, session.toml, cohort folder or IMU file.
    pub path: PathBuf,
    /// Only this trial (by its manifest name).
    #[arg(long)]
    pub trial: Option<String>,
    /// Sensor-to-foot calibration (overrides the parameter file): fixture, dynamic, optical, walking (from
    /// the walk itself, for recordings without calibration trials; the fallback when the chosen one's
    /// trials are missing), none.
    #[arg(long, value_parser = parse_cal)]
    pub calibration: Option<CalibrationMode>,
    /// FPA method (overrides the parameter file).
    #[arg(long, value_parser = parse_method)]
    pub method: Option<Method>,
    /// Instrumented foot; required for a single IMU file, overrides the manifest otherwise.
    #[arg(long, value_parser = parse_side)]
    pub side: Option<Side>,
    #[command(flatten)]
    pub files: FileArgs,
    /// Column layout of a raw IMU CSV (single file only): gaitmap-left, gaitmap-right, xio.
    #[arg(long)]
    pub preset: Option<String>,
    /// Orientation source: auto (the file's, else strapdown), vendor, strapdown, vqf.
    #[arg(long, value_parser = parse_orientation)]
    pub orientation: Option<crate::params::OrientationSource>,
    /// Keep the strides a reviewer excluded (`review.toml`, see `fpalab review`) in the summary.
    #[arg(long)]
    pub ignore_review: bool,
    /// The sensor to analyse in a file holding several (Movella DOT Server CSV): its Bluetooth address as
    /// `fpalab inspect FILE` lists them (case and `:` do not matter). Overrides `[imu] sensor` of a manifest.
    #[arg(long, value_name = "ADDRESS")]
    pub sensor: Option<String>,
}

/// The parameter-file, output and strictness options of the commands that write one stride table
/// (`analyze`, `mocap`).
#[derive(Debug, clap::Args)]
pub struct FileArgs {
    /// Parameter file (TOML, see `fpalab params`), or a named set: heijs2023 (the thesis, default),
    /// tan2021, fpalab (docs/accuracy.md).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Write the stride table to this CSV file (tidy; parameters and warnings in `#` comment lines).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite --out if it exists.
    #[arg(long)]
    pub force: bool,
    /// Refuse a mocap file cut short (a Qualisys TSV with fewer rows than NO_OF_FRAMES, a C3D whose data
    /// ends before its last frame or whose POINT:UNITS is unknown) instead of reading what is there with a
    /// warning. For `analyze`: the sessions' static mocap trials.
    #[arg(long)]
    pub strict: bool,
}

fn parse_orientation(s: &str) -> Result<crate::params::OrientationSource, String> {
    use crate::params::OrientationSource as O;
    match s.to_ascii_lowercase().as_str() {
        "auto" => Ok(O::Auto),
        "vendor" => Ok(O::Vendor),
        "strapdown" => Ok(O::Strapdown),
        "vqf" => Ok(O::Vqf),
        o => Err(format!("orientation must be auto | vendor | strapdown | vqf, got `{o}`")),
    }
}

fn parse_cal(s: &str) -> Result<CalibrationMode, String> {
    s.parse()
}
fn parse_method(s: &str) -> Result<Method, String> {
    s.parse()
}
fn parse_side(s: &str) -> Result<Side, String> {
    s.parse()
}

/// What a PATH argument names.
#[derive(Debug, Clone)]
pub enum Target {
    Sessions(Vec<Session>),
    ImuFile(PathBuf),
}

/// Resolve a PATH argument: session folder or manifest, cohort folder, or single IMU file.
pub fn resolve(path: &Path) -> anyhow::Result<Target> {
    if !path.exists() {
        bail!("{}: no such file or folder", path.display());
    }
    if path.is_dir() {
        let manifest = path.join("session.toml");
        if manifest.is_file() {
            return Ok(Target::Sessions(vec![crate::io::manifest::load_session(&manifest)?]));
        }
        let cohort = crate::io::manifest::load_cohort(path)?;
        if cohort.sessions.is_empty() {
            bail!("{}: no session.toml here or in its sub-folders", path.display());
        }
        return Ok(Target::Sessions(cohort.sessions));
    }
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        return Ok(Target::Sessions(vec![crate::io::manifest::load_session(path)?]));
    }
    Ok(Target::ImuFile(path.to_path_buf()))
}

/// Load the parameter file (or defaults) and apply the command-line overrides.
pub fn load_params(
    file: Option<&Path>,
    calibration: Option<CalibrationMode>,
    method: Option<Method>,
) -> anyhow::Result<Params> {
    let mut p = match file {
        Some(f) => crate::params::load_file_or_preset(f).map_err(anyhow::Error::msg)?,
        None => Params::default(),
    };
    if let Some(c) = calibration {
        p.calibration = c;
    }
    if let Some(m) = method {
        p.method = m;
    }
    p.validate()?;
    Ok(p)
}

/// Every trial's warnings (calibration fallbacks, plausibility checks, orientation notes), prefixed with
/// its participant and trial: what the `#` header of `--out` holds and standard error shows.
pub fn trial_warnings(trials: &[TrialAnalysis]) -> Vec<String> {
    trials
        .iter()
        .flat_map(|t| {
            let who = if t.participant.is_empty() { t.trial.clone() } else { format!("{} {}", t.participant, t.trial) };
            t.warnings.iter().map(move |w| format!("{who}: {w}"))
        })
        .collect()
}

/// Analyse every selected trial of the sessions (in parallel over sessions).
pub fn analyze_sessions(
    sessions: &[Session],
    trial: Option<&str>,
    side: Option<Side>,
    params: &Params,
) -> anyhow::Result<Vec<TrialAnalysis>> {
    let bar = (sessions.len() > 1).then(|| super::progress_bar(sessions.len() as u64, "analysing"));
    // Inside the thread pool (`rayon::scope` enters it; with one session `par_iter` would run it on this
    // thread): the reading and the estimator's two-thread steps (`from_recording`, the strides) take
    // the second core only from a pool thread.
    let results: Vec<anyhow::Result<Vec<TrialAnalysis>>> = rayon::scope(|_| {
        sessions
            .par_iter()
            .map(|s0| {
                let mut s = s0.clone();
                if let Some(side) = side {
                    s.side = side;
                }
                let selected: Vec<_> = s.trials.iter().filter(|t| trial.is_none_or(|n| n == t.name)).collect();
                // The first selected trial's IMU file is read while the calibration trials are: for one trial,
                // reading it is most of the command's time. Errors come in the same order as before.
                let (data, mut first) = rayon::join(
                    || analysis::load_calibration_data(&s),
                    || selected.first().map(|t| analysis::read_session_imu(&s, &t.imu)),
                );
                let data = data.with_context(|| format!("calibration trials of {}", s.manifest_path.display()))?;
                let mut out = Vec::new();
                for t in selected {
                    // `analyze` prints and writes the strides, not the per-sample traces.
                    let rec = first.take().unwrap_or_else(|| analysis::read_session_imu(&s, &t.imu));
                    let a = analysis::analyze_trial_read(&s, t, &data, params, rec, false);
                    out.push(a.with_context(|| format!("{} trial {}", s.participant, t.name))?);
                }
                if let Some(b) = &bar {
                    b.inc(1);
                }
                Ok(out)
            })
            .collect()
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mut all = Vec::new();
    for r in results {
        all.extend(r?);
    }
    if let Some(n) = trial {
        if all.is_empty() {
            bail!("no trial named `{n}`");
        }
    }
    Ok(all)
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let mut params = load_params(args.files.params.as_deref(), args.calibration, args.method)?;
    if let Some(o) = args.orientation {
        params.orientation.source = o;
    }
    let mut stale = Vec::new();
    let trials = match resolve(&args.path)? {
        Target::Sessions(mut sessions) => {
            for s in &mut sessions {
                if let Some(a) = &args.sensor {
                    s.imu_sensor = Some(a.clone());
                }
                s.strict = args.files.strict;
            }
            let mut all = analyze_sessions(&sessions, args.trial.as_deref(), args.side, &params)?;
            if !args.ignore_review {
                for s in &sessions {
                    let review = crate::review::load_for_session(s)?;
                    if review.exclusions.is_empty() {
                        continue;
                    }
                    let names: Vec<&str> = s.trials.iter().map(|t| t.name.as_str()).collect();
                    let mine = all
                        .iter_mut()
                        .filter(|a| a.participant == s.participant && s.trials.iter().any(|t| t.imu == a.imu_path));
                    let found = crate::review::apply_to_analyses(&review, mine, &names);
                    stale.extend(found.into_iter().map(|x| format!("{}: {x}", review.path.display())));
                }
            }
            all
        }
        Target::ImuFile(f) => {
            let preset = match args.preset.as_deref() {
                Some(name) => Some(crate::io::generic::Preset::from_name(name)?),
                None => crate::io::generic::detect_preset(&f, args.side),
            };
            let side = args
                .side
                .or(preset.and_then(|p| p.side()))
                .with_context(|| format!("{}: a single IMU file needs --side left|right", f.display()))?;
            // Without calibration trials, fixture/dynamic level the sensor from its first still second.
            let rec = match (preset, &args.sensor) {
                (Some(_), Some(a)) => bail!(
                    "{}: --sensor {a} picks a sensor of a Movella DOT Server CSV; a raw CSV read with a preset holds one",
                    f.display()
                ),
                (Some(p), None) => crate::io::generic::read_with_preset(&f, p)?,
                (None, a) => crate::io::read_imu_sensor(&f, a.as_deref())?,
            };
            let mut a = vec![analysis::analyze_recording(&f, rec, side, &params)?];
            if !args.ignore_review {
                let review = crate::review::load_file(&crate::review::path_for_imu_file(&f))?;
                let name = a[0].trial.clone();
                let found = crate::review::apply_to_analyses(&review, a.iter_mut(), &[name.as_str()]);
                stale.extend(found.into_iter().map(|x| format!("{}: {x}", review.path.display())));
            }
            a
        }
    };
    for w in &stale {
        eprintln!("warning: {w}");
    }
    let refs: Vec<&TrialAnalysis> = trials.iter().collect();
    match &args.files.out {
        Some(out) => {
            let rows: Vec<export::stride_table::StrideRow> =
                refs.iter().flat_map(|t| export::stride_table::StrideRow::of_analysis(t)).collect();
            let warnings = trial_warnings(&trials);
            export::write_file(
                out,
                &export::stride_table::csv_with_warnings(&rows, &params, &warnings)?,
                args.files.force,
            )?;
            let n: usize = trials.iter().map(|t| t.estimate.strides.len()).sum();
            for w in &warnings {
                eprintln!("warning: {w}");
            }
            eprintln!("wrote {n} strides of {} trial(s) to {}", trials.len(), out.display());
        }
        None => {
            for t in &trials {
                println!("{}", export::stride_table::text_table(t));
            }
        }
    }
    // The process exits next (`main`): the analyses' buffers (tens of MB on a long trial) are left to
    // the exit instead of being freed one by one.
    std::mem::forget(trials);
    Ok(())
}
