//! The `fpalab` command line (clap). One file per subcommand; each has `Args` and `run`.
//!
//! Exit codes: 0 success, 1 the data or files could not be processed (the message says which file,
//! line and column), 2 bad command-line usage.

use clap::{Parser, Subcommand};

pub mod analyze;
pub mod figure;
pub mod inspect;
pub mod mocap;
pub mod params_cmd;
pub mod review;
pub mod simulate;
pub mod stream;
pub mod validate;

/// Foot Progression Angle from a single foot-worn IMU, validated against optical motion capture.
///
/// Without a subcommand, opens the workbench on the bundled sample session (needs the `gui` feature).
#[derive(Debug, Parser)]
#[command(name = "fpalab", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print what was read from a file: format, dialect, columns, rate, duration, gaps, markers.
    Inspect(inspect::Args),
    /// Print the default parameter set as commented TOML (for --params FILE).
    Params(params_cmd::Args),
    /// Estimate the FPA of every stride of a session, a trial or a single IMU file.
    Analyze(analyze::Args),
    /// Write a simulated cohort with ground truth in the vendors' formats.
    Simulate(simulate::Args),
    /// Validate against optical motion capture: steps, Table 10.1 summary, drift curve, statistics, figures.
    Validate(validate::Args),
    /// The optical FPA of every stride of a mocap file (C3D, Qualisys TSV, marker CSV), no IMU; beside
    /// Vicon Plug-in Gait's foot progression angles when the C3D holds them.
    Mocap(mocap::Args),
    /// Replay a recording through the streaming (real-time) estimator, each stride's FPA as soon as it is
    /// known; or read DOT CSV lines from standard input (`-`).
    Stream(stream::Args),
    /// Make one figure (SVG and PNG).
    Figure(figure::Args),
    /// List, add or remove reviewer exclusions (`review.toml`: strides left out of the statistics).
    Review(review::Args),
    /// Open the workbench on a session, a cohort or a single IMU file.
    Gui(GuiArgs),
    /// Open the workbench in the terminal (over SSH, no window needed); `?` lists every key.
    Tui(GuiArgs),
}

/// Arguments of `fpalab gui`.
#[derive(Debug, clap::Args)]
pub struct GuiArgs {
    /// A session folder, a `session.toml`, a cohort folder or a single IMU file.
    pub path: Option<std::path::PathBuf>,
}

/// The bundled sample session the app and the README open by default.
pub fn default_sample_path() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample_sessions")
}

/// Parse the command line and run; returns the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    if cli.command.as_ref().is_some_and(|c| !matches!(c, Command::Gui(_) | Command::Tui(_))) {
        reset_sigpipe();
    }
    if matches!(cli.command, Some(Command::Analyze(_))) {
        keep_freed_memory();
    }
    let result = match cli.command {
        Some(Command::Inspect(a)) => inspect::run(&a),
        Some(Command::Params(a)) => params_cmd::run(&a),
        Some(Command::Analyze(a)) => analyze::run(&a),
        Some(Command::Simulate(a)) => simulate::run(&a),
        Some(Command::Validate(a)) => validate::run(&a),
        Some(Command::Mocap(a)) => mocap::run(&a),
        Some(Command::Stream(a)) => stream::run(&a),
        Some(Command::Figure(a)) => figure::run(&a),
        Some(Command::Review(a)) => review::run(&a),
        Some(Command::Gui(a)) => run_gui(a.path),
        Some(Command::Tui(a)) => run_tui(a.path),
        None => run_gui(None),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e:#}");
            1
        }
    }
}

/// A progress bar on standard error for batch work (hidden when stderr is not a terminal).
pub fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new(len);
    b.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b.set_message(what.to_string());
    b
}

/// `fpalab analyze`'s allocator settings (glibc): one arena for every thread and freed memory kept
/// (no trimming; blocks up to 32 MiB from the heap, not from their own mappings), so the estimator's
/// vectors reuse the pages the readers' pieces freed instead of fresh ones (page faults, zeroing).
/// Measured in docs/benchmarks.md (2026-12-20, second half): 2–4 ms off medians of 35–38 ms on the
/// full-precision 10-minute trial, the one-hour trial's peak memory unchanged. Called before any thread
/// is spawned; other commands (`validate`, the workbench) keep glibc's defaults.
fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes glibc's allocator parameters; called once at start-up, before any
    // other thread exists.
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, 1);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 256 << 20);
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
    }
}

/// Let a closed stdout end a command the way Unix tools end (`fpalab validate … | head`): Rust ignores
/// SIGPIPE, so the next `println!` would panic with "Broken pipe". The workbench keeps Rust's default.
fn reset_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called once at start-up before any thread is spawned; SIG_DFL is a valid disposition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

#[cfg(feature = "gui")]
fn run_gui(path: Option<std::path::PathBuf>) -> anyhow::Result<()> {
    crate::gui::run(path.unwrap_or_else(default_sample_path))
}

#[cfg(feature = "tui")]
fn run_tui(path: Option<std::path::PathBuf>) -> anyhow::Result<()> {
    crate::tui::run(path.unwrap_or_else(default_sample_path))
}

#[cfg(not(feature = "tui"))]
fn run_tui(_path: Option<std::path::PathBuf>) -> anyhow::Result<()> {
    anyhow::bail!("this fpalab was built without the `tui` feature; run a subcommand (see `fpalab --help`)")
}

#[cfg(not(feature = "gui"))]
fn run_gui(_path: Option<std::path::PathBuf>) -> anyhow::Result<()> {
    anyhow::bail!("this fpalab was built without the `gui` feature; run a subcommand (see `fpalab --help`)")
}
