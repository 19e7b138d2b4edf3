//! `fpalab validate PATH [--calibration …] [--method …] [--params FILE] [--out-dir DIR] [--force]`
//!
//! PATH is a session (`session.toml` or its folder) or a cohort folder. Writes `steps.csv`, `summary.csv`,
//! `drift.csv`, `sync.csv`, `mount_static.csv`, `mount_walking.csv`, `stats.txt` and `figures/` to DIR.

use crate::io::{self, Loaded};
use crate::model::Cohort;
use crate::params::{CalibrationMode, Method, Params};
use crate::validate;
use anyhow::Context;
use std::path::PathBuf;

/// Validate against optical motion capture.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A session folder, a `session.toml` or a cohort folder.
    pub path: PathBuf,
    /// Calibrations to validate (comma-separated: optical,dynamic,fixture,walking,none). Default:
    /// optical,dynamic,fixture. One whose trials a session lacks falls back to walking (from the walk
    /// itself), said in the summary, the `#` headers and stats.txt.
    #[arg(long, value_delimiter = ',')]
    pub calibration: Vec<CalibrationMode>,
    /// FPA method(s) to estimate: pdp | trajectory | both (default: the parameter file's, else both).
    #[arg(long)]
    pub method: Option<Method>,
    /// Parameter file (TOML, see `fpalab params`), or a named set: heijs2023 (the thesis, default),
    /// tan2021, fpalab (docs/accuracy.md).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Output folder. Default: `validation` next to PATH.
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
    /// Leave out the reviewer exclusions of each session's `review.toml` (see `fpalab review`).
    #[arg(long)]
    pub ignore_review: bool,
    /// Refuse a mocap file cut short (a Qualisys TSV with fewer rows than NO_OF_FRAMES, a C3D whose data
    /// ends before its last frame or whose POINT:UNITS is unknown) instead of reading what is there with a
    /// warning.
    #[arg(long)]
    pub strict: bool,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let mut params = match &args.params {
        Some(p) => crate::params::load_file_or_preset(p).map_err(anyhow::Error::msg)?,
        None => Params::default(),
    };
    if let Some(m) = args.method {
        params.method = m;
    }
    let cals: Vec<CalibrationMode> =
        if args.calibration.is_empty() { validate::DEFAULT_CALIBRATIONS.to_vec() } else { args.calibration.clone() };
    let mut cohort = match io::load_path(&args.path).with_context(|| format!("loading {}", args.path.display()))? {
        Loaded::Session(s) => Cohort { root: s.root(), sessions: vec![s] },
        Loaded::Cohort(c) => c,
        Loaded::ImuFile(_) => anyhow::bail!(
            "{}: validation needs a session manifest (session.toml) with mocap trials, not a single IMU file",
            args.path.display()
        ),
    };
    for s in &mut cohort.sessions {
        s.strict = args.strict;
    }
    let out_dir = args.out_dir.clone().unwrap_or_else(|| {
        let base = if args.path.is_dir() {
            args.path.clone()
        } else {
            args.path.parent().map(|p| p.to_path_buf()).unwrap_or_default()
        };
        base.join("validation")
    });
    let t0 = std::time::Instant::now();
    let bar = indicatif::ProgressBar::new(cohort.sessions.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} validating [{bar:30}] {pos}/{len} sessions {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    if cohort.sessions.len() < 2 {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let tick = || bar.inc(1);
    let options = validate::Options { ignore_review: args.ignore_review };
    let v = validate::validate_cohort_with(&cohort, &cals, &params, &tick, &options)?;
    bar.finish_and_clear();
    let t_val = t0.elapsed().as_secs_f64();
    let written = validate::report::write_all(&v, &out_dir, args.force)
        .with_context(|| format!("writing the results to {}", out_dir.display()))?;
    let straight = v.steps.iter().filter(|s| s.is_straight()).count();
    println!(
        "validated {} session(s), {} stride rows ({} straight) in {:.2} s; wrote {} files to {} in {:.2} s",
        v.sessions.len(),
        v.steps.len(),
        straight,
        t_val,
        written.len(),
        out_dir.display(),
        t0.elapsed().as_secs_f64() - t_val
    );
    let reviewed = v.steps.iter().filter(|s| s.excluded.contains(crate::review::REASON_PREFIX)).count();
    if reviewed > 0 {
        println!("  {reviewed} stride rows excluded by a reviewer (review.toml; --ignore-review to include them)");
    }
    for line in validate::report::stamp_lines(&v) {
        println!("  {line}");
    }
    // Every warning (stale reviewer exclusions, walkway limits that exclude most strides, offsets that
    // failed the stance check, calibrations that fell back): the first 20 here, all in stats.txt.
    let warnings = validate::report::all_warnings(&v);
    for w in warnings.iter().take(20) {
        eprintln!("warning: {w}");
    }
    if warnings.len() > 20 {
        eprintln!("warning: … and {} more (all in {})", warnings.len() - 20, out_dir.join("stats.txt").display());
    }
    for r in v.summary.iter().filter(|r| r.condition == "walking") {
        println!(
            "  {:8} {:10} MAE {:.2}° RMSE {:.2}° mean diff {:+.2}° ({} strides)",
            r.calibration, r.method, r.mae_deg, r.rmse_deg, r.mean_diff_deg, r.n_steps
        );
    }
    Ok(())
}
