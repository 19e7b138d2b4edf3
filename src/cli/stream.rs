//! `fpalab stream`: replay a recording through the streaming estimator ([`crate::stream`]) and print each
//! stride's FPA as soon as it is known; or read DOT CSV lines, or raw IMU lines of a preset (oriented
//! causally), from standard input (`-`).

use crate::analysis::{self, TrialInputs};
use crate::calibration::SensorToFoot;
use crate::export::stride_table::StrideRow;
use crate::model::{Condition, Side};
use crate::params::{CalibrationMode, Params};
use crate::stream::feedback::{self, Feedback, FeedbackConfig, FeedbackDecision, FeedbackRule};
use crate::stream::lines::LineReader;
use crate::stream::replay;
use crate::stream::{
    LatencySummary, SettledCalibration, StreamConfig, StreamEstimator, StreamEvent, StreamSample, WalkingSettle,
};
use anyhow::{bail, Context};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Replay a recording through the streaming estimator, printing each stride's FPA as it becomes known.
///
/// PATH as for `analyze` (session folder, session.toml, cohort folder, single IMU file; the calibration
/// from the session's trials, computed as `analyze` computes it), or `-`: Movella DOT CSV lines on
/// standard input (a device bridge piping into it; preamble, header row, data rows). The strides and FPAs
/// are those of `analyze` (docs/streaming.md); each line says how long after the stride's end it was
/// known. A stride's final flags (`short`, `long`, `turning`) follow 3 strides later. With
/// `--calibration walking` the stream estimates the walking calibration from its first strides and says
/// when it settled; the strides until then get their FPAs at that moment.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Examples:\n  fpalab stream sample_sessions/P01 --trial NW\n  fpalab stream sample_sessions/P01 --trial NW --jsonl\n  fpalab stream sample_sessions/P01 --trial NW --report\n  fpalab stream sample_sessions/P01/nw.csv --side right --calibration none --realtime\n  cat sample_sessions/P01/nw.csv | fpalab stream - --side right --calibration none"
)]
pub struct Args {
    /// Session folder, session.toml, cohort folder, IMU file, or `-` (DOT CSV lines on standard input).
    pub path: PathBuf,
    /// Only this trial (by its manifest name).
    #[arg(long)]
    pub trial: Option<String>,
    /// Sensor-to-foot calibration (overrides the parameter file): fixture, dynamic, optical, walking, none.
    /// `walking` settles during the stream (tilt from the session's static trial, else from the first
    /// still second). Standard input: none, walking, or fixture / optical from the calibration trials of
    /// --session.
    #[arg(long, value_parser = |s: &str| s.parse::<CalibrationMode>())]
    pub calibration: Option<CalibrationMode>,
    /// Instrumented foot; required for a single IMU file and standard input.
    #[arg(long, value_parser = |s: &str| s.parse::<Side>())]
    pub side: Option<Side>,
    /// Parameter file (TOML, see `fpalab params`), or a named set: heijs2023 (default), tan2021, fpalab.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Column layout of a raw IMU CSV: gaitmap-left, gaitmap-right, xio. A single file, or standard input
    /// (`-`): raw lines oriented here, causally, as they come (needs orientation.gyro_bias = "causal"; lines
    /// with a time column also orientation.resample_hz or --rate).
    #[arg(long)]
    pub preset: Option<String>,
    /// Replay at the recording's own pace (sleep until each packet's time).
    #[arg(long)]
    pub realtime: bool,
    /// One JSON object per line: `{"event": "fpa" | "stride" | "lost", …}` with the `analyze` CSV column
    /// names (`t_start_s`, `fpa_pdp_deg`, `fpa_traj_deg`, …) and the latency.
    #[arg(long)]
    pub jsonl: bool,
    /// At the end, the latency of each method (median, 90th percentile, maximum, ms), the variance delay
    /// and the processing time per sample.
    #[arg(long)]
    pub report: bool,
    /// Samples per packet handed to the estimator (Bluetooth delivers several at a time).
    #[arg(long, default_value_t = 1)]
    pub packet: usize,
    /// Standard input: the sample rate, Hz (else the `OutputRate:` line of the stream); raw lines with a
    /// time column (`--preset xio`): the rate they are resampled onto as they come.
    #[arg(long)]
    pub rate: Option<f64>,
    /// Standard input: the session whose calibration trials give the calibration (fixture or optical).
    #[arg(long)]
    pub session: Option<PathBuf>,
    /// Feedback simulation: the target FPA band `LOW:HIGH`, degrees toe-out positive (e.g. `10:20`). Each
    /// stride's cue is printed when its FPA is known; with a session's motion capture, how often it would
    /// have been wrong against the optical FPA.
    #[arg(long, value_name = "LOW:HIGH", value_parser = parse_band)]
    pub feedback: Option<[f64; 2]>,
    /// Feedback rule: `last` (the last stride's FPA) or `mean:N` (the mean of the last N strides).
    #[arg(long, default_value = "mean:3", value_parser = |s: &str| s.parse::<FeedbackRule>())]
    pub feedback_rule: FeedbackRule,
    /// Feedback FPA method: traj or pdp.
    #[arg(long, default_value = "traj", value_parser = parse_fb_method, action = clap::ArgAction::Set)]
    pub feedback_method: bool,
}

fn parse_band(s: &str) -> Result<[f64; 2], String> {
    let (a, b) = s.split_once(':').ok_or_else(|| format!("band must be LOW:HIGH in degrees, got `{s}`"))?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| format!("`{a}` is not a number"))?,
        b.trim().parse().map_err(|_| format!("`{b}` is not a number"))?,
    );
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(format!("band {a}:{b}: LOW must be below HIGH"));
    }
    Ok([a, b])
}

fn parse_fb_method(s: &str) -> Result<bool, String> {
    match s.to_ascii_lowercase().as_str() {
        "traj" | "trajectory" => Ok(true),
        "pdp" => Ok(false),
        o => Err(format!("feedback method must be traj or pdp, got `{o}`")),
    }
}

/// One stream to run: who it is and what the estimator gets.
struct Job {
    /// A raw IMU oriented by the 6D VQF: its raw samples, oriented one at a time ([`RawSamples`]).
    raw: Option<RawSamples>,
    /// `--calibration walking`: the stream estimates it ([`WalkingSettle`], the tilt from the session's
    /// static trial when it has one).
    walking: Option<WalkingSettle>,
    /// Optical FPA of the validated straight strides, by stride start time (s): the feedback's reference.
    optical: Option<Vec<(f64, f64)>>,
    participant: String,
    trial: String,
    condition: Condition,
    source: String,
    inputs: TrialInputs,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    if args.packet == 0 {
        bail!("--packet must be at least 1");
    }
    let mut params = super::analyze::load_params(args.params.as_deref(), args.calibration, None)?;
    if args.path.as_os_str() == "-" {
        return run_stdin(args, &mut params);
    }
    let mut jobs = jobs(args, &params)?;
    if args.feedback.is_some() {
        optical_references(args, &params, &mut jobs)?;
    }
    let mut stdout = std::io::stdout().lock();
    let mut all = Totals::default();
    for job in &jobs {
        stream_job(args, job, &mut stdout, &mut all)?;
    }
    if args.report {
        report(&mut stdout, &all, args.jsonl)?;
    }
    Ok(())
}

fn jobs(args: &Args, params: &Params) -> anyhow::Result<Vec<Job>> {
    use super::analyze::{resolve, Target};
    let mut out = Vec::new();
    match resolve(&args.path)? {
        Target::Sessions(sessions) => {
            for s0 in &sessions {
                let mut s = s0.clone();
                if let Some(side) = args.side {
                    s.side = side;
                }
                let data = analysis::load_calibration_data(&s)
                    .with_context(|| format!("calibration trials of {}", s.manifest_path.display()))?;
                for t in &s.trials {
                    if args.trial.as_deref().is_some_and(|n| n != t.name) {
                        continue;
                    }
                    let mut inputs = analysis::trial_inputs(&s, t, &data, params)
                        .with_context(|| format!("{} trial {}", s.participant, t.name))?;
                    let raw = match inputs.recording.metadata.contains_key("orientation_source") {
                        true => {
                            let rec = analysis::read_session_imu(&s, &t.imu)?;
                            let p = inputs.params.clone();
                            raw_samples(&rec, &mut inputs, &p)?
                        }
                        false => None,
                    };
                    out.push(Job {
                        raw,
                        walking: walking_settle(params, data.static_acc_s_mps2.as_deref())?,
                        optical: None,
                        participant: s.participant.clone(),
                        trial: t.name.clone(),
                        condition: t.condition,
                        source: t.imu.display().to_string(),
                        inputs,
                    });
                }
            }
            if let Some(n) = &args.trial {
                if out.is_empty() {
                    bail!("no trial named `{n}`");
                }
            }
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
            let rec = match preset {
                Some(p) => crate::io::generic::read_with_preset(&f, p)?,
                None => crate::io::read_imu(&f)?,
            };
            let mut inputs = analysis::recording_inputs(&f, rec.clone(), side, params)?;
            inputs.warnings.extend(analysis::default_sensor_position_warning(params));
            let raw = raw_samples(&rec, &mut inputs, params)?;
            out.push(Job {
                raw,
                walking: walking_settle(params, None)?,
                optical: None,
                participant: String::new(),
                trial: f.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
                condition: Condition::Natural,
                source: f.display().to_string(),
                inputs,
            });
        }
    }
    Ok(out)
}

/// A raw recording's samples for [`crate::stream::raw::RawStream`]: specific force (m/s², S), angular rate
/// (rad/s, S, bias not removed), and the batch's gyroscope bias (rad/s, S), given up front; oriented by
/// the 6D VQF in `RawStream`, or by the estimator's causal strapdown (`strapdown`).
struct RawSamples {
    acc: Vec<nalgebra::Vector3<f64>>,
    gyr: Vec<nalgebra::Vector3<f64>>,
    bias: nalgebra::Vector3<f64>,
    /// `orientation.gyro_bias = "causal"`: the bias estimated in the stream as it comes (`bias` unused).
    causal_bias: bool,
    strapdown: bool,
    /// A recording the batch resampled, put on the batch's grid as it comes.
    resample: Option<Resampling>,
}

/// The input of [`crate::stream::raw::Resampler`]: times (s), validity, lost packets (`(sample after, t
/// before, t after)`, s), and the rate (Hz, given up front).
struct Resampling {
    time_s: Vec<f64>,
    valid: Vec<bool>,
    lost: Vec<(usize, f64, f64)>,
    rate_hz: f64,
}

/// How a recording that fpalab orients itself (`orientation.source` strapdown or vqf: a raw IMU file, or a
/// DOT's `dv`/`dq` when asked) is oriented in the stream: causally, sample by sample ([`RawSamples`]),
/// with the 6D VQF or the strapdown (what `auto` picks for a raw file), the gyroscope bias given up front
/// (the whole recording's, as the batch's). A recording the batch resampled (irregular timestamps: x-io,
/// DOT files with lost packets) is resampled as it comes ([`crate::stream::raw::Resampler`]) at the batch's
/// rate (the whole recording's mean rate, or `orientation.resample_hz`), given up front.
fn raw_samples(
    rec: &crate::model::ImuRecording,
    inputs: &mut TrialInputs,
    params: &Params,
) -> anyhow::Result<Option<RawSamples>> {
    let Some(src) = inputs.recording.metadata.get("orientation_source").cloned() else { return Ok(None) };
    let strapdown = match src.as_str() {
        "vqf" => false,
        "strapdown" => true,
        _ => return Ok(None),
    };
    let raw = crate::orientation::signals_from_raw(rec, params)?;
    let (acc, gyr) = crate::orientation::raw_acc_gyr(rec)?;
    let bias = raw.gyr_bias_radps.unwrap_or_default();
    let how = if strapdown {
        "the strapdown: gyroscope integration, each stance's tilt correction spread over the stride before it \
         when that stance ends (no added latency; no early PDP)"
    } else {
        "the 6D VQF"
    };
    let causal_bias = params.orientation.gyro_bias == crate::params::GyroBias::Causal;
    let bias_note = if causal_bias {
        "the gyroscope bias estimated as the samples come (orientation.gyro_bias = \"causal\", as the batch's: \
         none before the first rest; strides before it are marked)"
    } else {
        "the gyroscope bias is the whole recording's (given up front; orientation.gyro_bias = \"causal\" \
         estimates it as the samples come)"
    };
    let resample = match raw.resampled_from_hz {
        None => {
            inputs.warnings.push(format!("stream: oriented sample by sample, causally, by {how}; {bias_note}"));
            None
        }
        Some(_) => {
            let rate_hz = raw.signals.rate_hz;
            let given = if params.orientation.resample_hz > 0.0 {
                "orientation.resample_hz"
            } else {
                "the whole recording's mean rate, given up front"
            };
            inputs.warnings.push(format!(
                "stream: resampled as it comes at {rate_hz:.2} Hz ({given}; the batch's interval means), then \
                 oriented sample by sample, causally, by {how}; {bias_note}"
            ));
            let n = rec.len();
            Some(Resampling {
                time_s: rec.time_s.clone(),
                valid: if rec.valid.len() == n { rec.valid.clone() } else { vec![true; n] },
                lost: rec.gaps.iter().map(|g| (g.before_index + 1, g.t_before_s, g.t_after_s)).collect(),
                rate_hz,
            })
        }
    };
    Ok(Some(RawSamples { acc, gyr, bias, causal_bias, strapdown, resample }))
}

/// The samples of a job as a device would deliver them: the trial's signals replayed, or a raw file's
/// samples resampled ([`crate::stream::raw::Resampler`], x-io) and oriented ([`crate::stream::raw::RawStream`])
/// one at a time.
struct Feed<'a> {
    sig: &'a crate::signal::InertialSignals,
    raw: Option<&'a RawSamples>,
    orient: Option<crate::stream::raw::RawStream>,
    resampler: Option<crate::stream::raw::Resampler>,
    missing: Vec<u64>,
    /// The next input sample.
    i: usize,
    grid: Vec<crate::stream::raw::GridSample>,
    grid_next: usize,
    finished: bool,
    /// The next of the input's lost packets.
    lost_next: usize,
}

impl<'a> Feed<'a> {
    fn new(job: &'a Job, params: &Params) -> Self {
        let sig = &job.inputs.signals;
        let raw = job.raw.as_ref();
        let orient = raw.map(|r| {
            let o = match r.strapdown {
                true => crate::stream::raw::RawStream::strapdown(r.bias),
                false => crate::stream::raw::RawStream::new(sig.rate_hz, params, r.bias),
            };
            if r.causal_bias {
                o.with_causal_bias(sig.rate_hz, params)
            } else {
                o
            }
        });
        let resampler = raw.and_then(|r| r.resample.as_ref()).map(|r| crate::stream::raw::Resampler::new(r.rate_hz));
        let missing = if raw.is_some_and(|r| r.resample.is_some()) { Vec::new() } else { replay::missing_before(sig) };
        Feed {
            sig,
            raw,
            orient,
            resampler,
            missing,
            i: 0,
            grid: Vec::with_capacity(8),
            grid_next: 0,
            finished: false,
            lost_next: 0,
        }
    }

    fn next(&mut self) -> Option<StreamSample> {
        let sig = self.sig;
        let i = self.i;
        let (Some(r), Some(o)) = (self.raw, self.orient.as_mut()) else {
            self.i += 1;
            return (i < sig.len()).then(|| replay::sample_of(sig, i, self.missing[i]));
        };
        let Some(res) = self.resampler.as_mut() else {
            self.i += 1;
            let valid = sig.valid.get(i).copied().unwrap_or(true);
            return (i < sig.len()).then(|| o.sample(sig.time_s[i], r.acc[i], r.gyr[i], valid, self.missing[i]));
        };
        let input = r.resample.as_ref().expect("a resampler has its input");
        while self.grid_next >= self.grid.len() {
            self.grid.clear();
            self.grid_next = 0;
            let j = self.i;
            if j < input.time_s.len() {
                // Packets lost before this sample (the device's counter): the batch marks them too.
                while let Some(&(_, t0, t1)) = input.lost.get(self.lost_next).filter(|g| g.0 <= j) {
                    res.lost_before(t0, t1);
                    self.lost_next += 1;
                }
                res.push(input.time_s[j], r.acc[j], r.gyr[j], input.valid[j], &mut self.grid);
                self.i += 1;
            } else if !self.finished {
                res.finish(&mut self.grid);
                self.finished = true;
            } else {
                return None;
            }
        }
        let g = self.grid[self.grid_next];
        self.grid_next += 1;
        Some(o.sample(g.time_s, g.acc_s_mps2, g.gyr_s_radps, g.valid, g.missing_before))
    }
}

/// With `calibration = walking`, how the stream estimates it: the tilt from the static trial's specific
/// force when there is one (as the batch takes it), else from the stream.
fn walking_settle(
    params: &Params,
    static_acc: Option<&[nalgebra::Vector3<f64>]>,
) -> anyhow::Result<Option<WalkingSettle>> {
    if params.calibration != CalibrationMode::Walking {
        return Ok(None);
    }
    let up_s = match static_acc {
        Some(a) => Some(crate::calibration::gravity_direction(a).context("walking calibration: the static trial")?.0),
        None => None,
    };
    Ok(Some(WalkingSettle { up_s, ..WalkingSettle::default() }))
}

/// The optical FPA of every straight stride of each job's trial, from `fpalab validate`'s matching (the
/// batch strides, which the stream's equal), for the feedback's reference.
fn optical_references(args: &Args, params: &Params, jobs: &mut [Job]) -> anyhow::Result<()> {
    use super::analyze::{resolve, Target};
    let Target::Sessions(sessions) = resolve(&args.path)? else {
        return Ok(());
    };
    for s0 in &sessions {
        let mut s = s0.clone();
        if let Some(side) = args.side {
            s.side = side;
        }
        if !s.trials.iter().any(|t| t.mocap.is_some()) {
            continue;
        }
        let mine: Vec<usize> = (0..jobs.len()).filter(|&k| jobs[k].participant == s.participant).collect();
        let Some(&first) = mine.first() else { continue };
        let mode = jobs[first].inputs.sensor_to_foot.mode;
        let v = crate::validate::validate_session(&s, &[mode], params)?;
        for &k in &mine {
            let rows: Vec<(f64, f64)> = v
                .steps
                .iter()
                .filter(|r| r.trial == jobs[k].trial && r.calibration == mode.as_str() && r.is_straight())
                .filter_map(|r| r.fpa_optical_deg.map(|o| (r.t_start_s, o)))
                .collect();
            jobs[k].optical = Some(rows);
        }
    }
    Ok(())
}

/// What every stream reported, for `--report`.
#[derive(Default)]
struct Totals {
    samples: usize,
    strides: usize,
    lost: usize,
    rate_hz: f64,
    variance_delay: usize,
    pdp_s: Vec<f64>,
    /// From the PDP sample to the early PDP event, s.
    early_s: Vec<f64>,
    /// Early PDPs that equal their stride's final PDP, and all early PDPs compared with one.
    early_same: usize,
    early_compared: usize,
    traj_s: Vec<f64>,
    final_s: Vec<f64>,
    /// Strides held back for the walking calibration (their FPAs came when it settled): from the stride's
    /// end to its FPAs, s. Not in the latencies above (the wait, not the estimator's).
    held_s: Vec<f64>,
    /// Strides that started before a causal gyroscope bias was known.
    before_bias: usize,
    /// Per stream, the gyroscope bias it used, in words.
    bias: Vec<(String, String)>,
    busy: Duration,
    /// Each walking calibration that settled: the stream's name, when, and its angle to the whole-trial
    /// (batch) walking calibration, degrees (`None` on standard input).
    settled: Vec<(String, SettledCalibration, Option<f64>)>,
}

/// Prints events and keeps what `--report` needs.
struct Printer<'a> {
    args: &'a Args,
    meta: crate::export::stride_table::TrialMeta,
    side: Side,
    calibration: &'static str,
    /// PDP time per stride (from the FPA event), for the final row, and whether it was held back.
    pdp_t: std::collections::HashMap<usize, (Option<f64>, bool)>,
    feedback: Option<Feedback>,
    decisions: Vec<(FeedbackDecision, f64)>,
    /// The walking calibration, once it settled.
    settled: Option<SettledCalibration>,
    /// The early PDP waiting for its stride's FPA event.
    early: Option<crate::stream::EarlyPdp>,
    /// A causal gyroscope bias (`orientation.gyro_bias = "causal"`): `Some(None)` while it is not known,
    /// `Some(Some(t))` once known from `t` s on; `None` when the bias is given (or no bias is removed).
    bias_known_s: Option<Option<f64>>,
}

impl Printer<'_> {
    /// A stride starting at `t_start_s` (s) had no gyroscope bias removed from its first samples (a
    /// causal bias not yet known then).
    fn before_bias(&self, t_start_s: f64) -> bool {
        matches!(self.bias_known_s, Some(k) if k.is_none_or(|t| t_start_s < t))
    }
}

impl Printer<'_> {
    fn event(&mut self, e: &StreamEvent, w: &mut impl Write, tot: &mut Totals) -> anyhow::Result<()> {
        match e {
            StreamEvent::MidStance { .. } => {}
            StreamEvent::EarlyPdp(p) => {
                tot.early_s.push(p.known_at_s - p.pdp_t_s);
                self.early = Some(*p);
                let latency_ms = 1000.0 * (p.known_at_s - p.pdp_t_s);
                if self.args.jsonl {
                    let v = serde_json::json!({
                        "event": "pdp-early",
                        "trial": self.meta.trial,
                        "stride": p.stride,
                        "t_start_s": p.t_start_s,
                        "fpa_pdp_deg": p.fpa_pdp_deg,
                        "pdp_t_s": p.pdp_t_s,
                        "pdp_sample": p.pdp_sample,
                        "known_at_s": p.known_at_s,
                        "latency_ms": latency_ms,
                    });
                    writeln!(w, "{v}")?;
                } else {
                    writeln!(
                        w,
                        "{:>6} {:>9.3} {:>9} {:>9.2} {:>9} {:>8}  PDP early: {latency_ms:.0} ms after the peak deceleration",
                        p.stride, p.t_start_s, "", p.fpa_pdp_deg, "", ""
                    )?;
                }
            }
            StreamEvent::Fpa(f) => {
                if let Some(p) = self.early.take() {
                    if p.start == f.start {
                        tot.early_compared += 1;
                        tot.early_same += usize::from(replay::early_equals_final(&p, f));
                    }
                }
                let latency_ms = 1000.0 * (f.known_at_s - f.t_end_s);
                let before_bias = self.before_bias(f.t_start_s);
                tot.before_bias += usize::from(before_bias);
                if f.held_back {
                    tot.held_s.push(f.known_at_s - f.t_end_s);
                } else {
                    if f.fpa_traj_deg.is_some() {
                        tot.traj_s.push(f.known_at_s - f.t_end_s);
                    }
                    if let (Some(t), Some(_)) = (f.pdp_t_s, f.fpa_pdp_deg) {
                        tot.pdp_s.push(f.known_at_s - t);
                    }
                }
                self.pdp_t.insert(f.stride, (f.pdp_t_s, f.held_back));
                let decision = self.feedback.as_mut().map(|fb| fb.on_fpa(f));
                if let Some(d) = decision {
                    self.decisions.push((d, f.t_start_s));
                }
                if self.args.jsonl {
                    let v = serde_json::json!({
                        "event": "fpa",
                        "participant": self.meta.participant,
                        "trial": self.meta.trial,
                        "stride": f.stride,
                        "t_start_s": f.t_start_s,
                        "t_end_s": f.t_end_s,
                        "fpa_pdp_deg": f.fpa_pdp_deg,
                        "fpa_traj_deg": f.fpa_traj_deg,
                        "stride_length_m": f.stride_length_m,
                        "pdp_t_s": f.pdp_t_s,
                        "pdp_sample": f.pdp_sample,
                        "yaw_change_deg": f.yaw_change_deg,
                        "known_at_s": f.known_at_s,
                        "latency_ms": latency_ms,
                        "held_back": f.held_back,
                    });
                    let mut v = v;
                    if self.bias_known_s.is_some() {
                        v["before_gyro_bias"] = before_bias.into();
                    }
                    writeln!(w, "{v}")?;
                    if let Some(d) = decision {
                        let v = serde_json::json!({
                            "event": "feedback",
                            "trial": self.meta.trial,
                            "stride": d.stride,
                            "t_s": d.t_s,
                            "value_deg": d.value_deg,
                            "cue": d.cue.map(|c| c.as_str()),
                            "gated": d.gated,
                        });
                        writeln!(w, "{v}")?;
                    }
                } else {
                    let opt = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |x| format!("{x:.2}"));
                    writeln!(
                        w,
                        "{:>6} {:>9.3} {:>9.3} {:>9} {:>9} {:>8.3}  known {:>5.0} ms after the stride's end{}{}",
                        f.stride,
                        f.t_start_s,
                        f.t_end_s,
                        opt(f.fpa_pdp_deg),
                        opt(f.fpa_traj_deg),
                        f.stride_length_m,
                        latency_ms,
                        if f.held_back { " (held back for the walking calibration)" } else { "" },
                        if before_bias { " (before the gyroscope bias was known: none removed)" } else { "" }
                    )?;
                    if let Some(d) = decision {
                        match (d.gated, d.cue, d.value_deg) {
                            (true, _, _) => {
                                writeln!(w, "{:>6} feedback: none (the walking direction changes)", d.stride)?
                            }
                            (false, Some(c), Some(v)) => {
                                writeln!(w, "{:>6} feedback: {} ({v:.1}°)", d.stride, c.as_str())?
                            }
                            _ => writeln!(w, "{:>6} feedback: none (no FPA)", d.stride)?,
                        }
                    }
                }
            }
            StreamEvent::Stride { stride, known_at_s, .. } => {
                tot.strides += 1;
                let (pdp_t, held) = self.pdp_t.remove(&stride.index).unwrap_or((None, false));
                if !held {
                    tot.final_s.push(known_at_s - stride.t_end_s);
                }
                let row = StrideRow::from_stride(&self.meta, self.side, self.calibration, stride, pdp_t);
                if self.args.jsonl {
                    let mut v = serde_json::to_value(&row)?;
                    if let Some(o) = v.as_object_mut() {
                        o.insert("event".into(), "stride".into());
                        o.insert("known_at_s".into(), (*known_at_s).into());
                    }
                    writeln!(w, "{v}")?;
                } else if !stride.flags.is_empty() {
                    writeln!(w, "{:>6} flags: {}", stride.index, row.flags)?;
                }
            }
            StreamEvent::CalibrationSettled(c) => {
                self.settled = Some((**c).clone());
                if self.args.jsonl {
                    let mut v = serde_json::to_value(&**c)?;
                    if let Some(o) = v.as_object_mut() {
                        o.insert("event".into(), "calibration-settled".into());
                        o.insert("trial".into(), self.meta.trial.clone().into());
                    }
                    writeln!(w, "{v}")?;
                } else {
                    writeln!(w, "{}", settled_text(c))?;
                }
            }
            StreamEvent::Lost { stride, reason } => {
                tot.lost += 1;
                if self.args.jsonl {
                    writeln!(w, "{}", serde_json::json!({"event": "lost", "stride": stride, "reason": reason}))?;
                } else {
                    writeln!(w, "{stride:>6} lost: {reason}")?;
                }
            }
        }
        Ok(())
    }
}

/// `walking calibration settled after 10 strides (412 swing samples), at 14.32 s: …`.
fn settled_text(c: &SettledCalibration) -> String {
    let how = if c.criterion_met {
        format!("its foot axis moved ≤ {:.2}° over the last strides", c.spread_deg)
    } else {
        "the stream ended before the criterion held; the last estimate is used".into()
    };
    format!(
        "       walking calibration settled after {} strides ({} swing samples, tilt from {}{}), at {:.2} s: {how}",
        c.strides,
        c.swing_samples,
        c.tilt,
        if c.forward_flipped { ", forward sign turned" } else { "" },
        c.known_at_s
    )
}

fn header(w: &mut impl Write, args: &Args, who: &str, cal: &SensorToFoot, warnings: &[String]) -> anyhow::Result<()> {
    if args.jsonl {
        for x in warnings {
            writeln!(w, "{}", serde_json::json!({"event": "warning", "trial": who, "warning": x}))?;
        }
        return Ok(());
    }
    writeln!(w, "{who} (calibration {}): streaming", cal.mode.as_str())?;
    for x in warnings {
        writeln!(w, "  warning: {x}")?;
    }
    writeln!(w, "{:>6} {:>9} {:>9} {:>9} {:>9} {:>8}", "stride", "start_s", "end_s", "pdp_deg", "traj_deg", "len_m")?;
    Ok(())
}

fn stream_job(args: &Args, job: &Job, w: &mut impl Write, tot: &mut Totals) -> anyhow::Result<()> {
    let t = &job.inputs;
    let sig = &t.signals;
    let who = if job.participant.is_empty() { job.trial.clone() } else { format!("{} {}", job.participant, job.trial) };
    header(w, args, &who, &t.sensor_to_foot, &t.warnings)?;
    let mut cfg =
        StreamConfig::new(sig.rate_hz, t.side, t.sensor_to_foot.clone(), t.params.clone(), sig.acc_from_increments);
    cfg.walking = job.walking.clone();
    cfg.strapdown = job.raw.as_ref().is_some_and(|r| r.strapdown);
    let mut est = StreamEstimator::new(cfg)?;
    let mut printer = Printer {
        args,
        meta: crate::export::stride_table::TrialMeta {
            participant: job.participant.clone(),
            trial: job.trial.clone(),
            condition: job.condition,
            source: job.source.clone(),
        },
        side: t.side,
        calibration: t.sensor_to_foot.mode.as_str(),
        pdp_t: Default::default(),
        feedback: feedback_of(args),
        decisions: Vec::new(),
        settled: None,
        early: None,
        bias_known_s: None,
    };
    let mut feed = Feed::new(job, &t.params);
    let causal_bias = feed.orient.as_ref().is_some_and(|o| o.causal_bias().is_some());
    if causal_bias {
        printer.bias_known_s = Some(None);
    }
    let mut ev = Vec::with_capacity(16);
    let mut buf: Vec<StreamSample> = Vec::with_capacity(args.packet);
    let start = Instant::now();
    let mut strides = Vec::new();
    let mut n = 0;
    loop {
        buf.clear();
        let t0 = Instant::now();
        while buf.len() < args.packet {
            match feed.next() {
                Some(s) => buf.push(s),
                None => break,
            }
        }
        tot.busy += t0.elapsed();
        if buf.is_empty() {
            break;
        }
        n += buf.len();
        if args.realtime {
            let due = Duration::from_secs_f64(buf[buf.len() - 1].time_s.max(0.0));
            if let Some(wait) = due.checked_sub(start.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        let t0 = Instant::now();
        est.push_all(&buf, &mut ev);
        tot.busy += t0.elapsed();
        if causal_bias && printer.bias_known_s == Some(None) {
            if let Some(b) = feed.orient.as_ref().and_then(|o| o.bias_settled()) {
                printer.bias_known_s = Some(Some(b.time_s));
            }
        }
        for e in ev.drain(..) {
            if let StreamEvent::Stride { stride, .. } = &e {
                strides.push(stride.clone());
            }
            printer.event(&e, w, tot)?;
        }
        w.flush()?;
    }
    let t0 = Instant::now();
    est.finish(&mut ev);
    tot.busy += t0.elapsed();
    for e in ev.drain(..) {
        if let StreamEvent::Stride { stride, .. } = &e {
            strides.push(stride.clone());
        }
        printer.event(&e, w, tot)?;
    }
    // The trial's plausibility checks, on the streamed strides (the batch's checks).
    let mut e = crate::estimate::Estimate::empty();
    e.side = t.side;
    e.sensor_to_foot = est.config().sensor_to_foot.clone();
    e.strides = strides;
    if let Some(c) = printer.settled.take() {
        let angle = crate::calibration::angle_between(&c.sensor_to_foot.r_fs, &t.sensor_to_foot.r_fs).to_degrees();
        if !args.jsonl {
            writeln!(w, "{who}: the settled walking calibration is {angle:.2}° from the whole trial's (the batch's)")?;
        }
        tot.settled.push((who.clone(), c, Some(angle)));
    }
    for x in crate::estimate::plausibility::check(&e, &t.params) {
        if args.jsonl {
            writeln!(w, "{}", serde_json::json!({"event": "warning", "trial": who, "warning": x}))?;
        } else {
            writeln!(w, "  warning: {x}")?;
        }
    }
    if !args.jsonl {
        writeln!(w, "{who}: {} strides streamed, {} lost", e.strides.len(), est.lost_strides())?;
    }
    if let Some(fb) = &printer.feedback {
        feedback_summary(w, args, &who, fb.config(), &printer.decisions, job.optical.as_deref())?;
    }
    let bias = match (&job.raw, feed.orient.as_ref().and_then(|o| o.causal_bias())) {
        (_, Some(c)) => crate::orientation::causal_bias_note(c),
        (Some(r), None) => {
            let b = r.bias.map(f64::to_degrees);
            format!("whole recording's, given up front ({:.3}, {:.3}, {:.3}) °/s", b.x, b.y, b.z)
        }
        (None, None) => "none removed here (the device's orientation)".into(),
    };
    if !args.jsonl && causal_bias {
        writeln!(w, "{who}: {bias}")?;
    }
    tot.bias.push((who.clone(), bias));
    tot.samples += n;
    tot.rate_hz = sig.rate_hz;
    tot.variance_delay = est.variance_delay_samples();
    Ok(())
}

fn feedback_of(args: &Args) -> Option<Feedback> {
    args.feedback.map(|band_deg| {
        Feedback::new(FeedbackConfig {
            band_deg,
            rule: args.feedback_rule,
            trajectory: args.feedback_method,
            ..FeedbackConfig::default()
        })
    })
}

/// How often the feedback fired, and against the optical FPA (when the trial has one) how often it was
/// wrong or missed.
fn feedback_summary(
    w: &mut impl Write,
    args: &Args,
    who: &str,
    cfg: &FeedbackConfig,
    decisions: &[(FeedbackDecision, f64)],
    optical: Option<&[(f64, f64)]>,
) -> anyhow::Result<()> {
    let starts: std::collections::HashMap<usize, f64> = decisions.iter().map(|(d, t)| (d.stride, *t)).collect();
    let only: Vec<FeedbackDecision> = decisions.iter().map(|(d, _)| *d).collect();
    let opt = |k: usize| -> Option<f64> {
        let t = *starts.get(&k)?;
        optical?.iter().find(|(ts, _)| (*ts - t).abs() < 1e-9).map(|(_, o)| *o)
    };
    let s = feedback::evaluate(&only, cfg.band_deg, opt);
    if args.jsonl {
        let mut v = serde_json::to_value(s)?;
        if let Some(o) = v.as_object_mut() {
            o.insert("event".into(), "feedback-summary".into());
            o.insert("trial".into(), who.into());
            o.insert("optical".into(), optical.is_some().into());
        }
        writeln!(w, "{v}")?;
        return Ok(());
    }
    writeln!(
        w,
        "{who}: feedback (band {}–{}°, {}, {}): given after {} of {} strides ({} gated: the walking direction \
         changed), fired {} times, median {:.0} ms after the stride's end",
        cfg.band_deg[0],
        cfg.band_deg[1],
        cfg.rule.describe(),
        if cfg.trajectory { "trajectory" } else { "PDP" },
        s.given,
        s.strides,
        s.gated,
        s.fired,
        1000.0 * s.median_delay_s
    )?;
    match optical {
        Some(_) => writeln!(
            w,
            "{who}: against the optical FPA ({} of the given with a reference): {} wrong ({:.0} % of the {} fired \
             with a reference), {} missed",
            s.compared,
            s.wrong,
            s.wrong_pct().unwrap_or(0.0),
            s.fired_compared,
            s.missed
        )?,
        None => {
            writeln!(w, "{who}: no optical FPA to judge the feedback against (a session with motion capture has one)")?
        }
    }
    Ok(())
}

fn report(w: &mut impl Write, tot: &Totals, jsonl: bool) -> anyhow::Result<()> {
    let (pdp, traj, fin) =
        (LatencySummary::of(&tot.pdp_s), LatencySummary::of(&tot.traj_s), LatencySummary::of(&tot.final_s));
    let early = LatencySummary::of(&tot.early_s);
    let held = LatencySummary::of(&tot.held_s);
    let us_per_sample = if tot.samples > 0 { tot.busy.as_secs_f64() * 1e6 / tot.samples as f64 } else { 0.0 };
    let delay_ms = if tot.rate_hz > 0.0 { 1000.0 * tot.variance_delay as f64 / tot.rate_hz } else { 0.0 };
    if jsonl {
        let l = |s: &LatencySummary| serde_json::json!({"n": s.n, "median_ms": 1000.0 * s.median_s, "p90_ms": 1000.0 * s.p90_s, "max_ms": 1000.0 * s.max_s});
        writeln!(
            w,
            "{}",
            serde_json::json!({
                "event": "report",
                "samples": tot.samples,
                "strides": tot.strides,
                "lost": tot.lost,
                "variance_delay_samples": tot.variance_delay,
                "variance_delay_ms": delay_ms,
                "latency_pdp": l(&pdp),
                "latency_pdp_early": l(&early),
                "pdp_early_equal_final": tot.early_same,
                "pdp_early_compared": tot.early_compared,
                "latency_traj": l(&traj),
                "latency_final": l(&fin),
                "latency_held_back": l(&held),
                "us_per_sample": us_per_sample,
                "before_gyro_bias": tot.before_bias,
                "gyro_bias": tot.bias.iter().map(|(who, b)| serde_json::json!({"trial": who, "bias": b})).collect::<Vec<_>>(),
                "walking_settled": tot.settled.iter().map(|(who, c, angle)| serde_json::json!({
                    "trial": who,
                    "strides": c.strides,
                    "known_at_s": c.known_at_s,
                    "swing_samples": c.swing_samples,
                    "spread_deg": c.spread_deg,
                    "criterion_met": c.criterion_met,
                    "deg_from_whole_trial": angle,
                })).collect::<Vec<_>>(),
            })
        )?;
        return Ok(());
    }
    writeln!(w, "report: {} samples, {} strides, {} lost", tot.samples, tot.strides, tot.lost)?;
    writeln!(
        w,
        "  stillness known {} samples ({delay_ms:.0} ms) after a sample (centred local variance)",
        tot.variance_delay
    )?;
    let line = |name: &str, from: &str, s: &LatencySummary| {
        format!(
            "  {name:<11} from {from:<28} median {:>5.0} ms, p90 {:>5.0} ms, max {:>5.0} ms ({} strides)",
            1000.0 * s.median_s,
            1000.0 * s.p90_s,
            1000.0 * s.max_s,
            s.n
        )
    };
    if early.n > 0 {
        writeln!(w, "{}", line("PDP early", "the peak-deceleration sample", &early))?;
    }
    if tot.early_compared > 0 {
        writeln!(
            w,
            "              (the early PDP equals the final one in {} of {} strides: docs/streaming.md)",
            tot.early_same, tot.early_compared
        )?;
    }
    writeln!(w, "{}", line("PDP FPA", "the peak-deceleration sample", &pdp))?;
    writeln!(w, "{}", line("trajectory", "the next mid-stance midpoint", &traj))?;
    writeln!(w, "{}", line("final flags", "the next mid-stance midpoint", &fin))?;
    if held.n > 0 {
        writeln!(w, "{}", line("held back", "the stride's end", &held))?;
        writeln!(
            w,
            "              (strides that closed before the walking calibration settled get their FPAs when it \
             does: the wait, not in the latencies above)"
        )?;
    }
    writeln!(w, "  processing {us_per_sample:.2} µs per sample (this run, wall clock; see benches/stream.rs)")?;
    for (who, b) in &tot.bias {
        writeln!(w, "  {who}: {b}")?;
    }
    if tot.before_bias > 0 {
        writeln!(
            w,
            "  {} strides started before the causal gyroscope bias was known (no bias removed from their first \
             samples)",
            tot.before_bias
        )?;
    }
    for (who, c, angle) in &tot.settled {
        let from = angle.map_or(String::new(), |a| format!(", {a:.2}° from the whole trial's"));
        writeln!(
            w,
            "  walking calibration, {who}: settled after {} strides at {:.2} s ({} swing samples{from}){}",
            c.strides,
            c.known_at_s,
            c.swing_samples,
            if c.criterion_met { "" } else { "; the stream ended before the criterion held" }
        )?;
    }
    Ok(())
}

/// `fpalab stream -`: DOT CSV lines from standard input.
/// The calibration trials of the session at `path` (a folder or its `session.toml`), with the session's
/// parameters (e.g. its sensor position) applied to `params`.
fn session_calibration_data(path: &Path, params: &mut Params) -> anyhow::Result<analysis::CalibrationData> {
    let manifest = if path.is_dir() { path.join("session.toml") } else { path.to_path_buf() };
    let s = crate::io::manifest::load_session(&manifest)?;
    let data = analysis::load_calibration_data(&s)?;
    *params = analysis::session_params(&data, params).into_owned();
    Ok(data)
}

/// Raw IMU lines on standard input (`--preset NAME`), oriented here as they come: the line reader, the
/// resampler (at `orientation.resample_hz`, or `--rate` for timestamps from a column), and the orientation
/// with the causal gyroscope bias (the strapdown in the estimator, or the 6D VQF).
struct StdinRaw {
    reader: crate::stream::lines::RawLineReader,
    resampler: Option<crate::stream::raw::Resampler>,
    orient: crate::stream::raw::RawStream,
    grid: Vec<crate::stream::raw::GridSample>,
    rate_hz: f64,
    strapdown: bool,
    note: String,
}

impl StdinRaw {
    /// One line: the samples it completes (none for a header, comment or duplicate line).
    fn line(&mut self, text: &str, out: &mut Vec<StreamSample>) -> anyhow::Result<()> {
        let Some(l) = self.reader.line(text).map_err(|e| anyhow::anyhow!("standard input: {e}"))? else {
            return Ok(());
        };
        match &mut self.resampler {
            None => out.push(self.orient.sample(l.time_s, l.acc_s_mps2, l.gyr_s_radps, true, 0)),
            Some(r) => {
                self.grid.clear();
                r.push(l.time_s, l.acc_s_mps2, l.gyr_s_radps, true, &mut self.grid);
                for g in &self.grid {
                    out.push(self.orient.sample(g.time_s, g.acc_s_mps2, g.gyr_s_radps, g.valid, g.missing_before));
                }
            }
        }
        Ok(())
    }

    /// The input ended: the resampler's last grid samples.
    fn finish(&mut self, out: &mut Vec<StreamSample>) {
        if let Some(r) = &mut self.resampler {
            self.grid.clear();
            r.finish(&mut self.grid);
            for g in &self.grid {
                out.push(self.orient.sample(g.time_s, g.acc_s_mps2, g.gyr_s_radps, g.valid, g.missing_before));
            }
        }
    }
}

/// How standard input is oriented: `None` for DOT lines (their `Quat_*`), else raw lines of `--preset`
/// oriented causally, with what `analyze` does with the same parameters where a stream can; refused,
/// with what to do, where it cannot (docs/streaming.md, "Standard input").
fn stdin_raw(args: &Args, params: &Params) -> anyhow::Result<Option<StdinRaw>> {
    use crate::params::{GyroBias, OrientationSource as O};
    let own = matches!(params.orientation.source, O::Strapdown | O::Vqf);
    let Some(name) = args.preset.as_deref() else {
        if own {
            bail!(
                "standard input: orientation.source = \"{}\" is not computed from DOT lines (their dv/dq would be \
                 turned into rates at the stream's stated rate, analyze uses the whole file's median interval, so \
                 the numbers would differ from analyze's); pipe a raw IMU CSV with --preset (gaitmap-left, \
                 gaitmap-right, xio), set orientation.source to auto or vendor (the lines' Quat_*), or stream the \
                 file itself (`fpalab stream FILE` orients it causally)",
                params.orientation.source.as_str()
            );
        }
        return Ok(None);
    };
    let preset = crate::io::generic::Preset::from_name(name)?;
    if params.orientation.source == O::Vendor {
        bail!(
            "standard input: --preset {name} lines have no orientation, so orientation.source = \"vendor\" cannot \
             be used; use auto, strapdown or vqf"
        );
    }
    if params.orientation.gyro_bias != GyroBias::Causal {
        bail!(
            "standard input: raw lines are oriented as they come, and orientation.gyro_bias = \"whole-file\" needs \
             the whole recording's rests; set orientation.gyro_bias = \"causal\" (analyze with the same parameters \
             then gives the same strides)"
        );
    }
    let reader = crate::stream::lines::RawLineReader::new(preset.layout());
    let strapdown = params.orientation.source != O::Vqf;
    let r_param = params.orientation.resample_hz;
    let (rate_hz, resample, how) = if r_param > 0.0 {
        (r_param, true, format!("resampled as they come at {r_param} Hz (orientation.resample_hz, as analyze)"))
    } else if let Some(r) = reader.fixed_rate_hz() {
        (r, false, format!("at the layout's {r} Hz"))
    } else if let Some(r) = args.rate {
        let r = if r.is_finite() && r > 0.0 { r } else { bail!("--rate must be > 0 Hz, got {r}") };
        (
            r,
            true,
            format!(
                "resampled as they come at {r} Hz (--rate; analyze resamples irregular timestamps at the whole file's \
                 mean rate instead: set orientation.resample_hz = {r} for the same numbers)"
            ),
        )
    } else {
        bail!(
            "standard input: the lines' timestamps (column `{}`) may be irregular, and analyze resamples such a file \
             at the whole file's mean rate, which a stream does not know; set orientation.resample_hz (analyze then \
             uses it too) or give --rate HZ",
            reader.time_column().unwrap_or("time")
        );
    };
    let orient = match strapdown {
        true => crate::stream::raw::RawStream::strapdown(nalgebra::Vector3::zeros()),
        false => crate::stream::raw::RawStream::new(rate_hz, params, nalgebra::Vector3::zeros()),
    }
    .with_causal_bias(rate_hz, params);
    let by = if strapdown { "the strapdown (in the estimator)" } else { "the 6D VQF" };
    Ok(Some(StdinRaw {
        note: format!(
            "stream: raw lines ({}) {how}, oriented sample by sample, causally, by {by}; the gyroscope bias \
             estimated as the samples come (orientation.gyro_bias = \"causal\")",
            preset.name()
        ),
        reader,
        resampler: resample.then(|| crate::stream::raw::Resampler::new(rate_hz)),
        orient,
        grid: Vec::with_capacity(8),
        rate_hz,
        strapdown,
    }))
}

fn run_stdin(args: &Args, params: &mut Params) -> anyhow::Result<()> {
    let side = args.side.context("standard input needs --side left|right")?;
    // DOT lines carry the device's orientation (`Quat_*`), which the stream uses; raw IMU lines (`--preset`)
    // are oriented here, causally, as `analyze` orients the file with the same parameters.
    let mut raw_in = stdin_raw(args, params)?;
    let mut walking = None;
    let cal = match (params.calibration, &args.session) {
        (CalibrationMode::None, _) => SensorToFoot::identity(),
        (mode @ (CalibrationMode::Fixture | CalibrationMode::Optical), Some(path)) => {
            let data = session_calibration_data(path, params)?;
            match mode {
                CalibrationMode::Fixture => crate::calibration::fixture(
                    data.static_acc_s_mps2.as_deref().context("fixture calibration needs calibration.static_imu")?,
                    data.fixture_yaw_offset_deg,
                )?,
                _ => match &data.optical {
                    Some(Ok(c)) => c.clone(),
                    Some(Err(e)) => bail!("optical calibration: {e}"),
                    None => bail!("optical calibration needs calibration.static_mocap"),
                },
            }
        }
        (CalibrationMode::Walking, _) => {
            let static_acc = match &args.session {
                Some(path) => {
                    let data = session_calibration_data(path, params)?;
                    data.static_acc_s_mps2
                }
                None => None,
            };
            walking = walking_settle(params, static_acc.as_deref())?;
            // Until it settles; the header and the rows name the mode.
            SensorToFoot { mode: CalibrationMode::Walking, ..SensorToFoot::identity() }
        }
        (mode, _) => bail!(
            "standard input: --calibration {} cannot be given up front (dynamic takes its forward sign from the \
             whole walk); use none, walking, or fixture / optical with --session",
            mode.as_str()
        ),
    };
    let mut reader = LineReader::new(args.rate);
    let stdin = std::io::stdin().lock();
    let mut stdout = std::io::stdout().lock();
    let mut est: Option<StreamEstimator> = None;
    let mut tot = Totals::default();
    let mut printer = Printer {
        args,
        meta: crate::export::stride_table::TrialMeta {
            participant: String::new(),
            trial: "stdin".into(),
            condition: Condition::Natural,
            source: "-".into(),
        },
        side,
        calibration: cal.mode.as_str(),
        pdp_t: Default::default(),
        feedback: feedback_of(args),
        decisions: Vec::new(),
        settled: None,
        early: None,
        bias_known_s: None,
    };
    let notes: Vec<String> = raw_in.iter().map(|r| r.note.clone()).collect();
    header(&mut stdout, args, "stdin", &cal, &notes)?;
    if raw_in.is_some() {
        printer.bias_known_s = Some(None);
    }
    let mut ev = Vec::with_capacity(16);
    let mut buf = Vec::with_capacity(args.packet);
    let mut strides = Vec::new();
    let mut flush = |est: &mut StreamEstimator,
                     buf: &mut Vec<StreamSample>,
                     ev: &mut Vec<StreamEvent>,
                     tot: &mut Totals,
                     out: &mut std::io::StdoutLock<'_>,
                     strides: &mut Vec<crate::estimate::Stride>,
                     bias_known: Option<f64>|
     -> anyhow::Result<()> {
        let t0 = Instant::now();
        est.push_all(buf, ev);
        tot.busy += t0.elapsed();
        if let (Some(None), Some(t)) = (printer.bias_known_s, bias_known) {
            printer.bias_known_s = Some(Some(t));
        }
        tot.samples += buf.len();
        buf.clear();
        for e in ev.drain(..) {
            if let StreamEvent::Stride { stride, .. } = &e {
                strides.push(stride.clone());
            }
            printer.event(&e, out, tot)?;
        }
        out.flush()?;
        Ok(())
    };
    let mut lines = stdin.lines();
    let mut raw_out = Vec::with_capacity(8);
    loop {
        raw_out.clear();
        let line = match lines.next() {
            Some(l) => Some(l.context("standard input")?),
            None => None,
        };
        match (&mut raw_in, &line) {
            (None, None) => break,
            (None, Some(line)) => {
                if let Some(s) = reader.line(line).map_err(|e| anyhow::anyhow!("standard input: {e}"))? {
                    raw_out.push(s);
                }
            }
            (Some(r), Some(line)) => r.line(line, &mut raw_out)?,
            (Some(r), None) => r.finish(&mut raw_out),
        }
        for sample in raw_out.drain(..) {
            if est.is_none() {
                let (rate, increments) = match &raw_in {
                    Some(r) => (r.rate_hz, false),
                    None => (reader.rate_hz().context("standard input: no sample rate")?, reader.increments()),
                };
                let mut cfg = StreamConfig::new(rate, side, cal.clone(), params.clone(), increments);
                cfg.walking = walking.clone();
                cfg.strapdown = raw_in.as_ref().is_some_and(|r| r.strapdown);
                tot.rate_hz = rate;
                est = Some(StreamEstimator::new(cfg)?);
            }
            let e = est.as_mut().expect("made above");
            buf.push(sample);
            if buf.len() >= args.packet {
                let known = raw_in.as_ref().and_then(|r| r.orient.bias_settled()).map(|b| b.time_s);
                flush(e, &mut buf, &mut ev, &mut tot, &mut stdout, &mut strides, known)?;
            }
        }
        if line.is_none() {
            break;
        }
    }
    let Some(mut e) = est else {
        bail!(
            "standard input: no data rows ({} header row and samples were expected)",
            if raw_in.is_some() { "the preset's" } else { "a DOT CSV" }
        );
    };
    let known = raw_in.as_ref().and_then(|r| r.orient.bias_settled()).map(|b| b.time_s);
    flush(&mut e, &mut buf, &mut ev, &mut tot, &mut stdout, &mut strides, known)?;
    e.finish(&mut ev);
    for x in ev.drain(..) {
        if let StreamEvent::Stride { stride, .. } = &x {
            strides.push(stride.clone());
        }
        printer.event(&x, &mut stdout, &mut tot)?;
    }
    tot.variance_delay = e.variance_delay_samples();
    if let Some(c) = printer.settled.take() {
        tot.settled.push(("stdin".into(), c, None));
    }
    if let Some(c) = raw_in.as_ref().and_then(|r| r.orient.causal_bias()) {
        let note = crate::orientation::causal_bias_note(c);
        if !args.jsonl {
            writeln!(stdout, "stdin: {note}")?;
        }
        tot.bias.push(("stdin".into(), note));
    }
    let mut est_all = crate::estimate::Estimate::empty();
    est_all.side = side;
    est_all.sensor_to_foot = e.config().sensor_to_foot.clone();
    est_all.strides = strides;
    for x in crate::estimate::plausibility::check(&est_all, params) {
        if args.jsonl {
            writeln!(stdout, "{}", serde_json::json!({"event": "warning", "trial": "stdin", "warning": x}))?;
        } else {
            writeln!(stdout, "  warning: {x}")?;
        }
    }
    if !args.jsonl {
        writeln!(stdout, "stdin: {} strides streamed, {} lost", est_all.strides.len(), e.lost_strides())?;
    }
    if let Some(fb) = &printer.feedback {
        feedback_summary(&mut stdout, args, "stdin", fb.config(), &printer.decisions, None)?;
    }
    if args.report {
        report(&mut stdout, &tot, args.jsonl)?;
    }
    Ok(())
}
