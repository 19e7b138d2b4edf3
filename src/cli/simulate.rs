//! `fpalab simulate OUT_DIR [--participants N] [--seed S] [--protocol thesis|short]
//! [--errors realistic|none|FILE.toml] [--ten-minute all|first|none] [--dialect app2021|app2023|sdk[,…]]
//! [--mocap-format qtm|c3d-int|c3d-float[,…]] [--imu-rate-hz 60|120] [--long-trial-s S] [--force]`

use crate::simulate::{self, DotDialect, DvFrame, MocapFileFormat, Protocol, SimConfig, SimErrors, TenMinute};
use anyhow::Context;
use std::path::PathBuf;

/// Write a simulated cohort with ground truth in the vendors' formats.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder (the cohort root: one sub-folder per participant).
    pub out_dir: PathBuf,
    /// Number of participants.
    #[arg(long, default_value_t = 3)]
    pub participants: usize,
    /// Random seed (the output is byte-identical for the same seed and options).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Trial durations: `thesis` (§7) or `short` (for tests).
    #[arg(long, default_value = "thesis")]
    pub protocol: Protocol,
    /// Error sources: `realistic`, `none`, or a TOML file (keys left out are off; see docs/simulator.md).
    #[arg(long, default_value = "realistic")]
    pub errors: String,
    /// Which participants get the 10-minute trial.
    #[arg(long, default_value = "all")]
    pub ten_minute: TenMinute,
    /// Sensor frame of `dv`: `start` of each interval (standard strapdown, default) or `end`.
    #[arg(long, default_value = "start")]
    pub dv_frame: DvFrame,
    /// DOT CSV layout: `app2021` (6 decimals, `,`), `app2023` (full float precision, `, ` separators, the
    /// SDK logger's preamble; ≈ 14 MB per 10 minutes) or `sdk` (the DOT SDK's CSV logger: f32 quaternions);
    /// a comma-separated list is cycled over the participants (`app2021,app2023,sdk`).
    #[arg(long, default_value = "app2021", value_delimiter = ',')]
    pub dialect: Vec<DotDialect>,
    /// Mocap file of every trial with markers: `qtm` (Qualisys TSV, mm with 3 decimals), `c3d-int` (C3D,
    /// 16-bit integers times POINT:SCALE, about a third of the TSV's size) or `c3d-float` (C3D, 32-bit
    /// floats); a comma-separated list is cycled over the participants (`qtm,c3d-int`).
    #[arg(long, default_value = "qtm", value_delimiter = ',')]
    pub mocap_format: Vec<MocapFileFormat>,
    /// The sync lift of every walking trial: clean (one 6 cm lift) | weak | shifts (weight shifts
    /// before it) | steps (small steps before it) | double (a weak and a second lift) | disturbed (a mix).
    #[arg(long, default_value = "clean")]
    pub lift: simulate::protocol::LiftKind,
    /// Move the walking passes by X,Y metres in the lab (another lab's walkway), e.g. `--walkway-shift 3,5`.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub walkway_shift: Vec<f64>,
    /// Leave `[lab]` out of the manifests (validate then finds the walkway from the heel path).
    #[arg(long)]
    pub no_lab: bool,
    /// DOT output rate, Hz: 60 (the thesis) or any rate the DOT records (1, 4, 10, 12, 15, 20, 30, 120).
    #[arg(long, default_value_t = 60, value_parser = parse_dot_rate)]
    pub imu_rate_hz: u32,
    /// Length of the long mixed trial `10MIN` of the thesis protocol, s (an hour: 3600; the memory
    /// benchmark in docs/benchmarks.md). The walking conditions switch twice as in the thesis; the last
    /// one goes on to the end.
    #[arg(long, default_value_t = 600.0, value_parser = parse_long_trial)]
    pub long_trial_s: f64,
    /// Overwrite existing files.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let errors = SimErrors::from_arg(&args.errors).map_err(anyhow::Error::msg)?;
    let cfg = SimConfig {
        participants: args.participants,
        seed: args.seed,
        protocol: args.protocol,
        errors,
        ten_minute: args.ten_minute,
        dv_frame: args.dv_frame,
        dot_dialects: args.dialect.clone(),
        mocap_formats: args.mocap_format.clone(),
        variant: simulate::protocol::LabVariant {
            lift: args.lift,
            walkway_shift_m: match args.walkway_shift[..] {
                [] => [0.0, 0.0],
                [x, y] if x.is_finite() && y.is_finite() => [x, y],
                _ => anyhow::bail!("--walkway-shift expects two numbers X,Y in metres, e.g. 3,5"),
            },
        },
        lab_in_manifest: !args.no_lab,
        imu_rate_hz: args.imu_rate_hz,
        long_trial_s: args.long_trial_s,
    };
    let bar = indicatif::ProgressBar::new(cfg.participants as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} simulating [{bar:30}] {pos}/{len} participants {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let t0 = std::time::Instant::now();
    let tick = || bar.inc(1);
    let sum = simulate::write_cohort(&args.out_dir, &cfg, args.force, &tick)
        .with_context(|| format!("simulating into {}", args.out_dir.display()))?;
    bar.finish_and_clear();
    println!(
        "wrote {} files ({:.1} MB) for {} participants in {:.2} s: {} strides ({} straight) — ground truth in */truth/",
        sum.files,
        sum.bytes as f64 / 1e6,
        cfg.participants,
        t0.elapsed().as_secs_f64(),
        sum.strides,
        sum.straight_strides
    );
    Ok(())
}

fn parse_dot_rate(s: &str) -> Result<u32, String> {
    match s.parse::<u32>() {
        Ok(r @ (1 | 4 | 10 | 12 | 15 | 20 | 30 | 60 | 120)) => Ok(r),
        _ => Err(format!("a Movella DOT output rate in Hz: 1, 4, 10, 12, 15, 20, 30, 60 or 120, got `{s}`")),
    }
}

fn parse_long_trial(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && (60.0..=86_400.0).contains(&v) => Ok(v),
        _ => Err(format!("seconds between 60 and 86400, got `{s}`")),
    }
}
