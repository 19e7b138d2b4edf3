//! The streaming estimator (issue 17): the batch estimator of [`crate::estimate`], causal and
//! incremental. Samples are pushed one at a time (or a packet at a time, with the number of packets lost
//! before each); events come back as soon as they are known: a mid-stance, a stride's FPA by both methods,
//! and the stride with its final flags.
//!
//! **The same numbers as the batch.** The per-sample and per-stride code is the batch code
//! ([`crate::signal::window::MovingVariance`], [`crate::stance::is_still`], [`crate::stance::RunTracker`],
//! [`crate::estimate::compute_stride`], [`crate::estimate::pdp_corrected::apply_to_stride`],
//! [`crate::estimate::turns::is_turning`], [`crate::estimate::turns::StepSmoother`],
//! [`crate::estimate::duration_flag_at`]), run over a window of the most recent samples instead of the
//! whole recording ([`SampleSource`]). With the calibration given up front the strides and FPAs equal
//! `analyze`'s (tests/stream_equivalence.rs), with one exception, the stance recovery (below).
//!
//! **Where the batch looks ahead, and what it costs** (samples at the recording's rate; `docs/streaming.md`
//! has the figures in ms):
//! - the local variance of ‖a‖ is centred (±`stance.acc_var_half_window_s`): a sample's stillness is known
//!   `half` samples after it arrives;
//! - a stride runs from mid-stance midpoint to midpoint, and a midpoint is known when its stance ends
//!   (the first sample that is not still, plus the variance delay). The Hanning smoothing of the PDP is
//!   renormalised at the stride's end (the next midpoint), so the final PDP FPA is known at the same
//!   moment as the trajectory FPA: when the next mid-stance ends. The values its search reads depend on
//!   that end only when the next stance's first half is shorter than the Hanning half window, so the
//!   PDP is given early ([`StreamEvent::EarlyPdp`], provisional) once the next stance has started and the
//!   half window after the swing has arrived;
//! - the `short`/`long` flags compare a stride with up to 3 strides either side, the `turning` flag with
//!   the next stride, and the step smoothing needs the turning flag: the final stride
//!   ([`StreamEvent::Stride`]) comes 3 strides after its FPAs ([`StreamEvent::Fpa`]).
//! - **Stance recovery** (`stance.recover_missed`, on by default) splits strides longer than
//!   `stride_duration_ratio` × the median stride of the **whole trial**, which no causal estimator can know.
//!   The stream uses the median of the strides so far (exact, over a bounded histogram), so it splits a
//!   stride differently from the batch only when that stride's length lies between the two thresholds;
//!   [`StreamEstimator::recovery_medians`] exposes its medians so a test can tell such a stride apart.
//!
//! **Bounded memory, no allocation per sample.** The window holds at most `max_buffer_s` seconds
//! ([`StreamConfig::max_buffer_s`]); every buffer is allocated when the estimator is made. A stride (or a
//! standing period) longer than the window cannot be computed and is reported as [`StreamEvent::Lost`];
//! the batch would still give it (flagged `long`). Per stride the estimator allocates its flag list and the
//! events it returns.
//!
//! **The calibration** is given up front ([`StreamConfig::sensor_to_foot`]): from the session's calibration
//! trials, as `analyze` computes it. The dynamic calibration's forward sign and the walking calibration
//! come from the walk itself in the batch ([`crate::estimate::resolve_forward`]); `fpalab stream` computes
//! them from the replayed file (docs/streaming.md says what a live stream would do).

use crate::calibration::SensorToFoot;
use crate::error::{Error, Result};
use crate::estimate::pdp_corrected::{PdpOptions, PdpScratch};
use crate::estimate::{self, Stride, StrideFlag, StridePair, StrideSetup, Traces};
use crate::model::{Gap, Side};
use crate::params::Params;
use crate::signal::inertial::SampleSource;
use crate::signal::window::{HannScratch, MovingVariance};
use crate::stance::{self, Recovery, RunTracker, Stance};
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;
use std::collections::VecDeque;

pub mod feedback;
pub mod lines;
pub mod raw;
pub mod replay;

/// One sample as a device delivers it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamSample {
    /// s since the first sample of the recording.
    pub time_s: f64,
    /// Specific force, sensor frame S, m/s² (or `dv/Δt` with [`StreamConfig::acc_from_increments`]).
    pub acc_s_mps2: Vector3<f64>,
    /// Angular rate, sensor frame S, rad/s.
    pub gyr_s_radps: Vector3<f64>,
    /// Orientation of S in L (`q_LS`).
    pub quat_ls: UnitQuaternion<f64>,
    /// Device validity flag.
    pub valid: bool,
    /// Packets lost right before this sample (from the packet counter), 0 when none.
    pub missing_before: u64,
}

/// How a stream is estimated: what the batch gets from the whole file, given up front.
#[derive(Debug, Clone)]
pub struct StreamConfig {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    pub side: Side,
    /// Sensor-to-foot rotation `R_FS` (from the calibration trials).
    pub sensor_to_foot: SensorToFoot,
    pub params: Params,
    /// The acceleration is DOT `dv` increments over the sample interval ([`crate::signal::InertialSignals`]).
    pub acc_from_increments: bool,
    /// Longest span of samples kept, s: the memory bound (a stride or standing period longer than this is
    /// [`StreamEvent::Lost`]).
    pub max_buffer_s: f64,
    /// Estimate the walking calibration from the stream itself (`sensor_to_foot` is then ignored): see
    /// [`WalkingSettle`]. `None`: the calibration is `sensor_to_foot`, given up front.
    pub walking: Option<WalkingSettle>,
    /// Orient the samples here, causally, with the batch's strapdown (`orientation.source =
    /// "strapdown"`, [`crate::orientation::strapdown`]): the samples' `quat_ls` is ignored; the angular
    /// rate (gyroscope bias already removed, e.g. by [`raw::RawStream::strapdown`]) is integrated from
    /// the first mid-stance (levelled by its specific force), and the tilt correction of each later
    /// mid-stance is spread over the stride before it when that stance ends, the moment that stride is
    /// computed anyway: no added latency for the FPAs and the same `q_LS` as the batch on every stride.
    /// No early PDP (the orientation of the swing is final only when the next stance ends).
    pub strapdown: bool,
}

/// The walking calibration estimated while streaming ([`crate::calibration::walking`], as
/// `calibration = "walking"` computes it in the batch, from the strides so far), and when it counts as
/// settled.
///
/// The tilt is `up_s` (from a static calibration trial, given up front) or the specific force of the
/// first stance of at least [`crate::orientation::LEVEL_STILL_S`] (1 s), as the batch takes it. After every
/// stance the medio-lateral axis is the principal axis of the gyroscope over all swing samples so far
/// (samples outside every stance with ‖ω‖ above `stance.gyr_norm_max_dps`, the batch's selection), and
/// the candidate calibration's foot x axis is kept. **Settled**: at least `min_strides` strides closed and
/// the newest candidate's x axis within `max_change_deg` of each of the previous `window_strides`
/// candidates'. The forward sign is then fixed as [`crate::estimate::resolve_forward`] does (the median
/// stride end point ahead of the foot) on the strides so far, the calibration is frozen, the strides held
/// back until then get their FPAs ([`StreamEvent::CalibrationSettled`] first), and every later stride is
/// computed with it.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkingSettle {
    /// Unit up direction in the sensor frame S from a static calibration trial; `None`: from the first
    /// still period of ≥ 1 s in the stream.
    pub up_s: Option<Vector3<f64>>,
    /// Fewest strides before the calibration can settle.
    pub min_strides: usize,
    /// Strides over which the candidate must have stayed put.
    pub window_strides: usize,
    /// Largest angle between the newest candidate's foot x axis and each of the previous
    /// `window_strides` ones, degrees.
    pub max_change_deg: f64,
}

impl Default for WalkingSettle {
    /// Tilt from the stream; settled after ≥ 10 strides when the axis moved ≤ 1° over the last 5
    /// (docs/streaming.md gives what these cost against the whole-trial calibration).
    fn default() -> Self {
        WalkingSettle { up_s: None, min_strides: 10, window_strides: 5, max_change_deg: 1.0 }
    }
}

/// The walking calibration at the moment it settled ([`StreamEvent::CalibrationSettled`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SettledCalibration {
    /// The calibration every FPA of the stream uses.
    #[serde(skip)]
    pub sensor_to_foot: SensorToFoot,
    /// Strides closed when it settled.
    pub strides: usize,
    /// Swing samples of the principal axis.
    pub swing_samples: usize,
    /// The largest angle between the settled foot x axis and the previous `window_strides` candidates',
    /// degrees (≤ `max_change_deg` unless `criterion_met` is false).
    pub spread_deg: f64,
    /// The criterion held (false: the stream ended first and the last candidate was taken).
    pub criterion_met: bool,
    /// Where the tilt came from.
    pub tilt: String,
    /// The forward sign was turned (most strides ended behind the foot with the first guess).
    pub forward_flipped: bool,
    /// When it settled: the sample received last, and its time (s).
    pub known_at_sample: usize,
    pub known_at_s: f64,
}

/// Default [`StreamConfig::max_buffer_s`], s: ten times a slow stride, and a standing period of up to
/// about 15 s between strides.
pub const DEFAULT_MAX_BUFFER_S: f64 = 30.0;

impl StreamConfig {
    /// A configuration with the default buffer.
    pub fn new(
        rate_hz: f64,
        side: Side,
        sensor_to_foot: SensorToFoot,
        params: Params,
        acc_from_increments: bool,
    ) -> Self {
        StreamConfig {
            rate_hz,
            side,
            sensor_to_foot,
            params,
            acc_from_increments,
            max_buffer_s: DEFAULT_MAX_BUFFER_S,
            walking: None,
            strapdown: false,
        }
    }

    /// The same, orienting the samples with the causal strapdown ([`StreamConfig::strapdown`]).
    pub fn with_strapdown(mut self) -> Self {
        self.strapdown = true;
        self
    }

    /// The same, estimating the walking calibration from the stream ([`WalkingSettle`]).
    pub fn with_walking(mut self, settle: WalkingSettle) -> Self {
        self.walking = Some(settle);
        self
    }
}

/// A stride's FPAs as soon as both are known (before the flags that need the next strides).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrideFpa {
    /// 0-based stride number (the batch's `stride`).
    pub stride: usize,
    /// First and last sample.
    pub start: usize,
    pub end: usize,
    /// Stride start and end, s since the first sample.
    pub t_start_s: f64,
    pub t_end_s: f64,
    /// FPA by the peak-deceleration point, degrees, toe-out positive (before step smoothing).
    pub fpa_pdp_deg: Option<f64>,
    /// FPA by the trajectory, degrees, toe-out positive (before step smoothing).
    pub fpa_traj_deg: Option<f64>,
    /// Sample and time of the peak deceleration.
    pub pdp_sample: Option<usize>,
    pub pdp_t_s: Option<f64>,
    /// Horizontal stride length, m.
    pub stride_length_m: f64,
    /// Heading change over the stride (end − start mid-stance), degrees.
    pub yaw_change_deg: f64,
    /// The last sample received when this was known, and its time (s).
    pub known_at_sample: usize,
    pub known_at_s: f64,
    /// Held back for the walking calibration: the stride closed before it settled and was computed at
    /// that moment ([`StreamEvent::CalibrationSettled`]), so `known_at_s` counts the wait for the
    /// calibration, not the estimator's latency.
    pub held_back: bool,
}

/// A stride's PDP FPA as soon as the next stance has started ([`crate::estimate::early_pdp`]), before
/// that stance ends and so before the [`StrideFpa`] event (which repeats it with the trajectory FPA).
/// Provisional: equal to the final PDP unless the next stance's first half is shorter than the Hanning
/// half window, or the stance recovery later splits the stride (`tests/stream_equivalence.rs` counts
/// both); the final value is the [`StrideFpa`]'s. Only for the thesis PDP (not the corrected PDP of
/// `pdp.search_start_fraction` / `pdp.lever_arm_correction`, whose window needs the stride's end).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EarlyPdp {
    /// The stride number it will have (unless the recovery splits the stride).
    pub stride: usize,
    /// The stride's first sample (its [`StrideFpa::start`]) and the next stance's first sample.
    pub start: usize,
    pub next_stance_start: usize,
    /// The stride's start, s since the first sample.
    pub t_start_s: f64,
    /// FPA by the peak-deceleration point, degrees, toe-out positive.
    pub fpa_pdp_deg: f64,
    pub pdp_sample: usize,
    pub pdp_t_s: f64,
    /// The last sample received when this was known, and its time (s).
    pub known_at_sample: usize,
    pub known_at_s: f64,
}

/// What the streaming estimator reports.
#[derive(Debug, Clone, PartialEq)]
pub enum StreamEvent {
    /// A mid-stance ended (detected or recovered); known at `known_at_sample`.
    MidStance { stance: Stance, known_at_sample: usize, known_at_s: f64 },
    /// A stride's PDP FPA, early: once the next stance has started (provisional, [`EarlyPdp`]).
    EarlyPdp(EarlyPdp),
    /// A stride's FPAs.
    Fpa(StrideFpa),
    /// A stride with its final flags and (smoothed) FPAs: the batch's stride.
    Stride { stride: Stride, known_at_sample: usize, known_at_s: f64 },
    /// A stride the window could not hold (longer than `max_buffer_s`), or one left without FPAs because
    /// the walking calibration never settled.
    Lost { stride: usize, reason: String },
    /// The walking calibration settled ([`WalkingSettle`]): the strides held back until now follow.
    CalibrationSettled(Box<SettledCalibration>),
}

/// The walking calibration while it is being estimated ([`WalkingSettle`]).
#[derive(Debug, Clone)]
struct Walking {
    settle: WalkingSettle,
    up_s: Option<Vector3<f64>>,
    tilt: String,
    /// Σ ω·ωᵀ over the swing samples so far, and their number.
    sum_wwt: nalgebra::Matrix3<f64>,
    n_swing: usize,
    /// The next sample whose swing membership is not yet counted.
    swing_from: usize,
    /// Foot x axes (S) of the last candidates, newest last.
    candidates: VecDeque<Vector3<f64>>,
    /// Stride pairs closed before the calibration settled (computed when it does).
    deferred: VecDeque<(Stance, Stance)>,
    /// `q_LS` at the first stance's heading sample (the heading of the first stride).
    first_quat: Option<UnitQuaternion<f64>>,
    settled: Option<SettledCalibration>,
    /// Why no candidate could be made yet (the last error), for the end of a stream that never settled.
    why_not: String,
}

/// The tilt corrections [`StreamEstimator::tilt_corrections`] keeps.
pub const RECENT_TILT_CORRECTIONS: usize = 16;

/// Most strides held back while the walking calibration settles (older ones are reported lost).
const MAX_DEFERRED: usize = 512;

/// The recent samples, by recording index, contiguous (`base` = the index of the first one kept).
#[derive(Debug, Clone)]
struct Window {
    base: usize,
    n: usize,
    rate_hz: f64,
    increments: bool,
    time: Vec<f64>,
    acc: Vec<Vector3<f64>>,
    gyr: Vec<Vector3<f64>>,
    quat: Vec<UnitQuaternion<f64>>,
    valid: Vec<bool>,
    acc_norm: Vec<f64>,
    gyr_dps: Vec<f64>,
    /// Local variance of ‖a‖, filled `half` samples behind.
    acc_var: Vec<f64>,
}

impl Window {
    fn with_capacity(cap: usize, rate_hz: f64, increments: bool) -> Self {
        Window {
            base: 0,
            n: 0,
            rate_hz,
            increments,
            time: Vec::with_capacity(cap),
            acc: Vec::with_capacity(cap),
            gyr: Vec::with_capacity(cap),
            quat: Vec::with_capacity(cap),
            valid: Vec::with_capacity(cap),
            acc_norm: Vec::with_capacity(cap),
            gyr_dps: Vec::with_capacity(cap),
            acc_var: Vec::with_capacity(cap),
        }
    }
    fn len(&self) -> usize {
        self.time.len()
    }
    /// Forget the samples before `from` (recording index).
    fn drop_before(&mut self, from: usize) {
        let k = from.saturating_sub(self.base).min(self.len());
        if k == 0 {
            return;
        }
        self.time.drain(..k);
        self.acc.drain(..k);
        self.gyr.drain(..k);
        self.quat.drain(..k);
        self.valid.drain(..k);
        self.acc_norm.drain(..k);
        self.gyr_dps.drain(..k);
        let kv = k.min(self.acc_var.len());
        self.acc_var.drain(..kv);
        self.base += k;
    }
}

impl SampleSource for Window {
    fn rate_hz(&self) -> f64 {
        self.rate_hz
    }
    fn acc_from_increments(&self) -> bool {
        self.increments
    }
    fn len_known(&self) -> usize {
        self.n
    }
    fn time_s(&self, i: usize) -> f64 {
        self.time[i - self.base]
    }
    fn acc_s(&self, i: usize) -> Vector3<f64> {
        self.acc[i - self.base]
    }
    fn gyr_s(&self, i: usize) -> Vector3<f64> {
        self.gyr[i - self.base]
    }
    fn quat_ls(&self, i: usize) -> UnitQuaternion<f64> {
        self.quat[i - self.base]
    }
    fn valid(&self, i: usize) -> bool {
        self.valid[i - self.base]
    }
}

/// Exact running median of non-negative integers below a bound (larger values count as the bound − 1).
#[derive(Debug, Clone)]
struct IntMedian {
    counts: Vec<u32>,
    total: u64,
}

impl IntMedian {
    fn new(bound: usize) -> Self {
        IntMedian { counts: vec![0; bound.max(1)], total: 0 }
    }
    fn add(&mut self, v: usize, sign: i64) {
        let i = v.min(self.counts.len() - 1);
        if sign > 0 {
            self.counts[i] += 1;
            self.total += 1;
        } else if self.counts[i] > 0 {
            self.counts[i] -= 1;
            self.total -= 1;
        }
    }
    /// The k-th smallest value (0-based).
    fn kth(&self, k: u64) -> usize {
        let mut acc = 0u64;
        for (v, &c) in self.counts.iter().enumerate() {
            acc += c as u64;
            if acc > k {
                return v;
            }
        }
        self.counts.len() - 1
    }
    /// The median as `stance::recover_missed` computes it (mean of the two middle values when even).
    fn median(&self) -> f64 {
        let n = self.total;
        if n == 0 {
            return 0.0;
        }
        if n % 2 == 1 {
            self.kth(n / 2) as f64
        } else {
            0.5 * (self.kth(n / 2 - 1) + self.kth(n / 2)) as f64
        }
    }
}

/// A stride waiting for its neighbours' durations and heading changes.
#[derive(Debug, Clone)]
struct Pending {
    stride: Stride,
    yaw_change_deg: f64,
    duration_s: f64,
    /// Already reported as final (kept for the neighbours of later strides).
    done: bool,
    lost: bool,
}

impl Pending {
    /// Stride `k` (samples `a..=b`) that cannot be computed: kept only so later strides have their neighbours.
    fn lost(k: usize, a: usize, b: usize) -> Self {
        Pending { stride: lost_stride(k, a, b), yaw_change_deg: 0.0, duration_s: f64::NAN, done: false, lost: true }
    }
}

/// The streaming estimator (module docs).
#[derive(Debug, Clone)]
pub struct StreamEstimator {
    cfg: StreamConfig,
    setup: StrideSetup,
    pdp_opts: Option<PdpOptions>,
    recovery: Recovery,
    half: usize,
    cap: usize,
    win: Window,
    mv: MovingVariance,
    runs: RunTracker,
    gaps: Vec<Gap>,
    /// The last stance (the start of the next stride).
    last_stance: Option<Stance>,
    /// Stances seen (detected and recovered).
    n_stances: usize,
    psi_first_rad: Option<f64>,
    d_hist: IntMedian,
    g_hist: IntMedian,
    /// Strides computed so far.
    n_strides: usize,
    recent: VecDeque<Pending>,
    tr: Traces,
    hann: HannScratch,
    pdp_scratch: PdpScratch,
    smooth_pdp: estimate::turns::StepSmoother,
    smooth_traj: estimate::turns::StepSmoother,
    pairs: Vec<Stance>,
    finished: bool,
    lost_strides: usize,
    walking: Option<Walking>,
    /// The stride (its first stance, and the start of the next) whose early PDP is still to be given (its
    /// samples not all in yet); dropped when that stance ends first (the [`StrideFpa`] then comes).
    early_pending: Option<(Stance, usize)>,
    early_acc: Vec<Vector3<f64>>,
    early_smooth: Vec<Vector3<f64>>,
    /// The causal strapdown ([`StreamConfig::strapdown`]): the last mid-stance the tilt was reset at and
    /// `q_LS` there before the renormalisation (the integration continues from it, as in the batch).
    sd_anchor: Option<(usize, UnitQuaternion<f64>)>,
    /// The first stance, whose heading sample's `q_LS` is final only after the next stance's reset.
    sd_first: Option<Stance>,
    /// The last [`RECENT_TILT_CORRECTIONS`] tilt corrections, degrees (newest last; the batch's
    /// `RawSignals::tilt_corrections_deg`), and how many there were.
    sd_recent_deg: VecDeque<f64>,
    sd_count: usize,
    /// The strides being computed now were held back for the walking calibration.
    holding_back: bool,
    /// The last `SampleCounts::signal_mean` specific forces and angular rates (oldest first): the stance
    /// detector's trailing mean ([`stance::trailing_mean`]), when that is longer than one sample.
    sig_acc: VecDeque<Vector3<f64>>,
    sig_gyr: VecDeque<Vector3<f64>>,
}

impl StreamEstimator {
    /// A stream estimator; every buffer is allocated here. Errors on invalid parameters or rate.
    pub fn new(cfg: StreamConfig) -> Result<Self> {
        cfg.params.validate()?;
        if !(cfg.rate_hz.is_finite() && cfg.rate_hz > 0.0) {
            return Err(Error::CannotEstimate(format!("stream: sample rate {} Hz is not valid", cfg.rate_hz)));
        }
        if !(cfg.max_buffer_s.is_finite() && cfg.max_buffer_s > 0.0) {
            return Err(Error::CannotEstimate(format!("stream: max_buffer_s {} s is not valid", cfg.max_buffer_s)));
        }
        let setup = StrideSetup::new(cfg.rate_hz, &cfg.sensor_to_foot, cfg.side, &cfg.params);
        let counts = setup.counts;
        let cap = ((cfg.max_buffer_s * cfg.rate_hz).ceil() as usize).max(4 * counts.acc_var_half_window + 16);
        let tr_cap = cap + 1;
        let tr = Traces {
            offsets: Vec::with_capacity(2),
            free_acc_f_mps2: Vec::with_capacity(tr_cap),
            free_acc_smooth_f_mps2: Vec::with_capacity(tr_cap),
            vel_raw_f_mps: Vec::with_capacity(tr_cap),
            vel_f_mps: Vec::with_capacity(tr_cap),
            pos_f_m: Vec::with_capacity(tr_cap),
        };
        Ok(StreamEstimator {
            pdp_opts: setup.pdp_options(&cfg.params),
            recovery: Recovery::new(&cfg.params, cfg.rate_hz),
            half: counts.acc_var_half_window,
            cap,
            win: Window::with_capacity(cap, cfg.rate_hz, cfg.acc_from_increments),
            mv: MovingVariance::default(),
            runs: RunTracker::default(),
            gaps: Vec::with_capacity(256),
            last_stance: None,
            n_stances: 0,
            psi_first_rad: None,
            d_hist: IntMedian::new(cap + 1),
            g_hist: IntMedian::new(cap + 1),
            n_strides: 0,
            recent: VecDeque::with_capacity(16),
            tr,
            hann: HannScratch::default(),
            pdp_scratch: PdpScratch::default(),
            smooth_pdp: Default::default(),
            smooth_traj: Default::default(),
            pairs: Vec::with_capacity(8),
            finished: false,
            lost_strides: 0,
            early_pending: None,
            early_acc: Vec::with_capacity(tr_cap),
            early_smooth: Vec::with_capacity(tr_cap),
            sd_anchor: None,
            sd_first: None,
            sd_recent_deg: VecDeque::with_capacity(RECENT_TILT_CORRECTIONS),
            sd_count: 0,
            holding_back: false,
            sig_acc: VecDeque::with_capacity(counts.signal_mean),
            sig_gyr: VecDeque::with_capacity(counts.signal_mean),
            walking: cfg.walking.clone().map(|settle| Walking {
                tilt: if settle.up_s.is_some() { "the static trial".into() } else { String::new() },
                up_s: settle.up_s.map(|u| u.normalize()),
                sum_wwt: nalgebra::Matrix3::zeros(),
                n_swing: 0,
                swing_from: 0,
                candidates: VecDeque::with_capacity(settle.window_strides + 2),
                deferred: VecDeque::with_capacity(64),
                first_quat: None,
                settled: None,
                why_not: "no stance yet".into(),
                settle,
            }),
            setup,
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &StreamConfig {
        &self.cfg
    }

    /// Samples received.
    pub fn samples(&self) -> usize {
        self.win.n
    }

    /// Strides computed so far (FPAs reported).
    pub fn strides(&self) -> usize {
        self.n_strides
    }

    /// Strides the window could not hold.
    pub fn lost_strides(&self) -> usize {
        self.lost_strides
    }

    /// The window's capacity, samples (fixed: the memory bound).
    pub fn capacity_samples(&self) -> usize {
        self.cap
    }

    /// Bytes held by the sample window and the stride traces (their capacities): constant after
    /// [`Self::new`] unless a buffer had to grow.
    pub fn buffer_bytes(&self) -> usize {
        use std::mem::size_of;
        let v3 = size_of::<Vector3<f64>>();
        let w = &self.win;
        w.time.capacity() * 8
            + (w.acc.capacity() + w.gyr.capacity()) * v3
            + w.quat.capacity() * size_of::<UnitQuaternion<f64>>()
            + w.valid.capacity()
            + (w.acc_norm.capacity() + w.gyr_dps.capacity() + w.acc_var.capacity()) * 8
            + (self.tr.free_acc_f_mps2.capacity()
                + self.tr.free_acc_smooth_f_mps2.capacity()
                + self.tr.vel_raw_f_mps.capacity()
                + self.tr.vel_f_mps.capacity()
                + self.tr.pos_f_m.capacity())
                * v3
            + self.gaps.capacity() * size_of::<Gap>()
            + (self.d_hist.counts.capacity() + self.g_hist.counts.capacity()) * 4
    }

    /// The medians the stance recovery uses now: stride (midpoint to midpoint) and swing, samples; `None`
    /// before 4 stances.
    pub fn recovery_medians(&self) -> Option<(f64, f64)> {
        (self.n_stances >= 4).then(|| (self.d_hist.median(), self.g_hist.median()))
    }

    /// The walking calibration once it settled (`None` before, or when the calibration was given).
    pub fn settled_calibration(&self) -> Option<&SettledCalibration> {
        self.walking.as_ref()?.settled.as_ref()
    }

    /// The walking calibration from every swing sample so far (before its forward sign is fixed, which
    /// the settled one takes): at the end of a stream this is the batch's [`crate::calibration::walking`]
    /// on the same samples. `None` without a tilt or with fewer than 10 swing samples.
    pub fn walking_estimate(&self) -> Option<SensorToFoot> {
        let w = self.walking.as_ref()?;
        crate::calibration::walking_from_sums(w.up_s.as_ref()?, &w.sum_wwt, w.n_swing).ok()
    }

    /// The causal strapdown's tilt corrections: how many so far (one per mid-stance after the first; 0
    /// without [`StreamConfig::strapdown`]), and the last [`RECENT_TILT_CORRECTIONS`] of them, degrees,
    /// newest last (a fixed buffer: the memory stays bounded).
    pub fn tilt_corrections(&self) -> (usize, impl Iterator<Item = f64> + '_) {
        (self.sd_count, self.sd_recent_deg.iter().copied())
    }

    /// The latency of the stillness decision, samples: the local-variance half window.
    pub fn variance_delay_samples(&self) -> usize {
        self.half
    }

    /// Push one sample; events that became known are appended to `out`.
    pub fn push(&mut self, s: &StreamSample, out: &mut Vec<StreamEvent>) {
        if self.finished {
            return;
        }
        let i = self.win.n;
        if s.missing_before > 0 && i > 0 {
            let t_before = self.win.time_s(i - 1);
            self.gaps.push(Gap {
                before_index: i - 1,
                missing_samples: s.missing_before,
                t_before_s: t_before,
                t_after_s: s.time_s,
            });
        }
        if self.win.len() == self.cap {
            self.make_room(out);
        }
        let w = &mut self.win;
        w.time.push(s.time_s);
        w.acc.push(s.acc_s_mps2);
        w.gyr.push(s.gyr_s_radps);
        // With the strapdown the orientation is made here, when the stance after the sample ends.
        w.quat.push(if self.cfg.strapdown { UnitQuaternion::identity() } else { s.quat_ls });
        w.valid.push(s.valid);
        let m = self.setup.counts.signal_mean;
        if m <= 1 {
            w.acc_norm.push(s.acc_s_mps2.norm());
            w.gyr_dps.push(s.gyr_s_radps.norm().to_degrees());
        } else {
            if self.sig_acc.len() == m {
                self.sig_acc.pop_front();
                self.sig_gyr.pop_front();
            }
            self.sig_acc.push_back(s.acc_s_mps2);
            self.sig_gyr.push_back(s.gyr_s_radps);
            w.acc_norm.push(stance::trailing_mean(&self.sig_acc).norm());
            w.gyr_dps.push(stance::trailing_mean(&self.sig_gyr).norm().to_degrees());
        }
        w.n += 1;
        while self.mv.next_index() + self.half < self.win.n {
            self.detect_next(usize::MAX, out);
        }
        if self.early_pending.is_some_and(|(_, st)| estimate::early_pdp_needs(&self.setup, st) < self.win.n) {
            self.early(out);
        }
    }

    /// Early PDPs are given: the thesis PDP, and the calibration known.
    fn early_wanted(&self) -> bool {
        self.cfg.params.method.pdp()
            && !self.cfg.strapdown
            && self.pdp_opts.is_none()
            && self.walking.as_ref().is_none_or(|w| w.settled.is_some())
    }

    /// The early PDP of the stride ending in the stance that starts at `early_pending`.
    fn early(&mut self, out: &mut Vec<StreamEvent>) {
        let Some((s0, st)) = self.early_pending.take() else { return };
        let lead = self.setup.counts.max_stance_lead;
        let a = s0.mid.max(s0.end.saturating_sub(lead));
        if a.min(s0.start) < self.win.base {
            return;
        }
        let p = estimate::early_pdp(
            &self.win,
            &self.setup,
            &self.cfg.params,
            &s0,
            st,
            self.psi_first_rad.unwrap_or(0.0),
            &mut self.early_acc,
            &mut self.early_smooth,
            &mut self.hann,
        );
        if let Some(p) = p {
            let (ka, kt) = self.known();
            out.push(StreamEvent::EarlyPdp(EarlyPdp {
                stride: self.n_strides,
                start: a,
                next_stance_start: st,
                t_start_s: self.win.time_s(a),
                fpa_pdp_deg: p.fpa_deg,
                pdp_sample: p.sample,
                pdp_t_s: self.win.time_s(p.sample),
                known_at_sample: ka,
                known_at_s: kt,
            }));
        }
    }

    /// Push a packet of samples.
    pub fn push_all(&mut self, samples: &[StreamSample], out: &mut Vec<StreamEvent>) {
        for s in samples {
            self.push(s, out);
        }
    }

    /// The stream ended: the last samples' stillness, the last stance, and the final flags of the last
    /// strides (which had no later neighbours).
    pub fn finish(&mut self, out: &mut Vec<StreamEvent>) {
        if self.finished {
            return;
        }
        let n = self.win.n;
        while self.mv.next_index() < n {
            self.detect_next(n, out);
        }
        let c = self.setup.counts;
        if n > 0 {
            if let Some(st) = self.runs.finish(n, c.min_stance, c.merge_gap) {
                self.on_stance(st, out);
            }
        }
        if self.walking.as_ref().is_some_and(|w| w.settled.is_none()) {
            self.settle(false, out);
        }
        if let Some(w) = &mut self.walking {
            // The swing samples after the last stance (the batch counts them too).
            let (base, n) = (self.win.base, self.win.n);
            accumulate_swing(w, &self.win, base, n, self.cfg.params.stance.gyr_norm_max_dps);
        }
        self.finished = true;
        self.finalize(usize::MAX, out);
    }

    /// The stillness of the next sample whose variance window is complete (`n`: the stream's length when it
    /// has ended, else `usize::MAX`).
    fn detect_next(&mut self, n: usize, out: &mut Vec<StreamEvent>) {
        let i = self.mv.next_index();
        let base = self.win.base;
        let norms = &self.win.acc_norm;
        let var = self.mv.step(|j| norms[j - base], n, self.half);
        self.win.acc_var.push(var);
        let k = i - base;
        let still = stance::is_still(
            self.win.valid[k],
            self.win.acc_norm[k],
            var,
            self.win.gyr_dps[k],
            &self.cfg.params.stance,
        );
        let c = self.setup.counts;
        if let Some(st) = self.runs.push(i, still, c.min_stance, c.merge_gap) {
            self.on_stance(st, out);
        }
        // A still run just became long enough to be a stance: its stride's PDP can be found early.
        if let Some(st) = self.runs.current_start() {
            if i + 1 - st == c.min_stance.max(1) && self.early_wanted() {
                self.early_pending = self.last_stance.map(|s0| (s0, st));
            }
        }
    }

    fn known(&self) -> (usize, f64) {
        let i = self.win.n - 1;
        (i, self.win.time_s(i))
    }

    /// A stance ended: recovery inside the stride it closes, then that stride (or the strides it was
    /// split into).
    fn on_stance(&mut self, s1: Stance, out: &mut Vec<StreamEvent>) {
        let (ka, kt) = self.known();
        self.early_pending = None;
        if self.cfg.strapdown {
            // Its heading sample is oriented finally only when the next stance ends (below).
            if self.sd_first.is_none() && self.last_stance.is_none() {
                self.sd_first = Some(s1);
            }
        } else {
            self.first_heading(&s1);
        }
        let Some(s0) = self.last_stance else {
            if self.cfg.strapdown {
                self.strapdown_reset(&[s1]);
            }
            self.last_stance = Some(s1);
            self.n_stances = 1;
            out.push(StreamEvent::MidStance { stance: s1, known_at_sample: ka, known_at_s: kt });
            if self.walking.is_some() {
                self.walking_stances(&[s1]);
            }
            return;
        };
        // The stances from s0 to s1, with the recovered ones between.
        self.pairs.clear();
        self.pairs.push(s0);
        self.pairs.push(s1);
        self.add_pair(&s0, &s1, 1);
        self.n_stances += 1;
        if self.cfg.params.stance.recover_missed {
            self.recover();
        }
        for st in &self.pairs[1..] {
            out.push(StreamEvent::MidStance { stance: *st, known_at_sample: ka, known_at_s: kt });
        }
        if self.cfg.strapdown {
            let pairs = std::mem::take(&mut self.pairs);
            self.strapdown_reset(&pairs[1..]);
            self.pairs = pairs;
            if let Some(f) = self.sd_first.take() {
                self.first_heading(&f);
            }
        }
        if self.walking.as_ref().is_some_and(|w| w.settled.is_none()) {
            let pairs = std::mem::take(&mut self.pairs);
            self.walking_stances(&pairs[1..]);
            let w = self.walking.as_mut().expect("checked");
            for j in 1..pairs.len() {
                w.deferred.push_back((pairs[j - 1], pairs[j]));
            }
            self.pairs = pairs;
            while self.walking.as_ref().is_some_and(|w| w.deferred.len() > MAX_DEFERRED) {
                let k = self.n_strides;
                self.n_strides += 1;
                self.lost_strides += 1;
                let (a, b) = self.walking.as_mut().expect("checked").deferred.pop_front().expect("non-empty");
                let (x, y) = self.setup.span(&a, &b);
                out.push(StreamEvent::Lost {
                    stride: k,
                    reason: format!("more than {MAX_DEFERRED} strides before the walking calibration settled"),
                });
                self.recent.push_back(Pending::lost(k, x, y));
            }
            self.last_stance = Some(s1);
            if self.walking_candidate() {
                self.settle(true, out);
            }
            return;
        }
        if self.walking.is_some() {
            let pairs = std::mem::take(&mut self.pairs);
            self.walking_stances(&pairs[1..]);
            self.pairs = pairs;
        }
        for j in 1..self.pairs.len() {
            let (a, b) = (self.pairs[j - 1], self.pairs[j]);
            self.stride(a, b, out);
        }
        self.last_stance = Some(s1);
        self.finalize(self.n_strides, out);
    }

    /// The heading of the first stride (`heading_reset = false`), or the walking calibration's first
    /// `q_LS`, from the first stance `s` (at its midpoint, or `max_stance_lead` before its end).
    fn first_heading(&mut self, s: &Stance) {
        if self.psi_first_rad.is_none() && self.walking.as_ref().is_none_or(|w| w.first_quat.is_none()) {
            let lead = self.setup.counts.max_stance_lead;
            let i = s.mid.max(s.end.saturating_sub(lead));
            if i >= self.win.base {
                match &mut self.walking {
                    Some(w) => w.first_quat = Some(self.win.quat_ls(i)),
                    None => self.psi_first_rad = Some(self.setup.heading_rad(&self.win, i)),
                }
            }
        }
    }

    /// The causal strapdown at stances that just ended (in order; [`StreamConfig::strapdown`]), as
    /// [`crate::orientation::strapdown::integrate`] does it: the first one levels the sensor at its midpoint
    /// (the samples before it integrated backwards); at each later one the angular rate is integrated
    /// from the previous midpoint to this one and the tilt correction is spread over those samples. Every
    /// sample up to the newest midpoint then has the batch's `q_LS` (renormalised as the batch's last
    /// pass). When the previous midpoint left the window (a stride longer than it, reported lost) the
    /// stance levels the sensor afresh: the heading restarts at 0, which the heading reset of every
    /// stride removes from the FPAs (`heading_reset = false` and the turn flags then differ from the batch).
    fn strapdown_reset(&mut self, stances: &[Stance]) {
        use crate::orientation::strapdown as sd;
        let dt = 1.0 / self.cfg.rate_hz;
        for st in stances {
            let w = &mut self.win;
            let base = w.base;
            if st.start < base || st.end >= w.n {
                continue;
            }
            let m = st.mid;
            let up = sd::stance_up_s(&w.acc[st.start - base..=st.end - base]);
            match self.sd_anchor {
                Some((a, qa)) if a >= base && a < m => {
                    let (lo, hi) = (a - base, m - base);
                    w.quat[lo] = qa;
                    for k in lo..hi {
                        w.quat[k + 1] = w.quat[k] * sd::step_rotation(&w.gyr[k], &w.gyr[k + 1], dt);
                    }
                    if let Some(u) = up {
                        let d = sd::spread_tilt_reset(&mut w.quat[lo..=hi], &u);
                        if self.sd_recent_deg.len() == RECENT_TILT_CORRECTIONS {
                            self.sd_recent_deg.pop_front();
                        }
                        self.sd_recent_deg.push_back(d);
                        self.sd_count += 1;
                    }
                    self.sd_anchor = Some((m, w.quat[hi]));
                    for q in &mut w.quat[lo..=hi] {
                        *q = sd::renormalised(q);
                    }
                }
                _ => {
                    // The first stance (or the first after a lost stride): level, integrate backwards.
                    let hi = m - base;
                    w.quat[hi] = sd::level(up);
                    self.sd_anchor = Some((m, w.quat[hi]));
                    for k in (0..hi).rev() {
                        w.quat[k] = w.quat[k + 1] * sd::step_rotation(&w.gyr[k + 1], &w.gyr[k], -dt);
                    }
                    for q in &mut w.quat[..=hi] {
                        *q = sd::renormalised(q);
                    }
                }
            }
        }
    }

    /// The walking calibration's inputs from stances that just closed (in order): the tilt from the first
    /// one of ≥ 1 s (when not given), the swing samples before each.
    fn walking_stances(&mut self, stances: &[Stance]) {
        let Some(w) = &mut self.walking else { return };
        let need = (self.cfg.rate_hz * crate::orientation::LEVEL_STILL_S).round() as usize;
        let thr = self.cfg.params.stance.gyr_norm_max_dps;
        for st in stances {
            accumulate_swing(w, &self.win, self.win.base, st.start, thr);
            w.swing_from = w.swing_from.max(st.end + 1);
            if w.up_s.is_none() && st.len() >= need && st.start >= self.win.base {
                let acc = &self.win.acc[st.start - self.win.base..=st.end - self.win.base];
                match crate::calibration::gravity_direction(acc) {
                    Ok((u, _)) => {
                        w.up_s = Some(u);
                        w.tilt = format!(
                            "the still period {:.2}–{:.2} s",
                            self.win.time_s(st.start),
                            self.win.time_s(st.end)
                        );
                    }
                    Err(e) => w.why_not = e.to_string(),
                }
            }
        }
    }

    /// A new candidate walking calibration after a stance; whether the settling criterion now holds.
    fn walking_candidate(&mut self) -> bool {
        let Some(w) = &mut self.walking else { return false };
        let Some(up) = w.up_s else {
            w.why_not = "no still period of ≥ 1 s yet for the tilt (stand still for a second at the start)".into();
            return false;
        };
        let c = match crate::calibration::walking_from_sums(&up, &w.sum_wwt, w.n_swing) {
            Ok(c) => c,
            Err(e) => {
                w.why_not = e.to_string();
                return false;
            }
        };
        let x: Vector3<f64> = c.r_fs.matrix().row(0).transpose();
        w.candidates.push_back(x);
        while w.candidates.len() > w.settle.window_strides + 1 {
            w.candidates.pop_front();
        }
        let strides = self.n_strides + w.deferred.len();
        strides >= w.settle.min_strides
            && w.candidates.len() == w.settle.window_strides + 1
            && candidate_spread_deg(&w.candidates) <= w.settle.max_change_deg
    }

    /// Freeze the walking calibration (the criterion held, or the stream ended: `criterion_met` false),
    /// fix its forward sign on the strides so far, and compute the strides held back.
    fn settle(&mut self, criterion_met: bool, out: &mut Vec<StreamEvent>) {
        let Some(w) = &mut self.walking else { return };
        let cand = w.up_s.as_ref().and_then(|u| crate::calibration::walking_from_sums(u, &w.sum_wwt, w.n_swing).ok());
        let deferred: Vec<(Stance, Stance)> = w.deferred.drain(..).collect();
        let Some(cal0) = cand else {
            let why = format!("the walking calibration never settled: {}", w.why_not);
            for (s0, s1) in deferred {
                let k = self.n_strides;
                self.n_strides += 1;
                self.lost_strides += 1;
                out.push(StreamEvent::Lost { stride: k, reason: why.clone() });
                let (a, b) = self.setup.span(&s0, &s1);
                self.recent.push_back(Pending::lost(k, a, b));
            }
            return;
        };
        let spread_deg = if criterion_met { candidate_spread_deg(&w.candidates) } else { f64::NAN };
        let (tilt, n_swing, first_quat) = (w.tilt.clone(), w.n_swing, w.first_quat);
        // The forward sign as `estimate::resolve_forward` fixes it: median stride end x in F ≥ 0.
        let mut xs = Vec::with_capacity(deferred.len());
        {
            let mut p = self.cfg.params.clone();
            p.method = crate::params::Method::Trajectory;
            let setup = StrideSetup::new(self.cfg.rate_hz, &cal0, self.cfg.side, &p);
            let psi = first_quat.map_or(0.0, |q| {
                let x_l = q * setup.foot_x_in_s;
                x_l.y.atan2(x_l.x)
            });
            for (k, (s0, s1)) in deferred.iter().enumerate() {
                let (a, b) = setup.span(s0, s1);
                if a.min(s0.start) < self.win.base || b >= self.win.n {
                    continue;
                }
                let in_stance = |i: usize| s0.contains(i) || s1.contains(i);
                self.tr.clear();
                let st = estimate::compute_stride(
                    &self.win,
                    &self.gaps,
                    &setup,
                    &p,
                    StridePair { k, s0, s1, psi_first_rad: psi },
                    &in_stance,
                    &mut self.tr,
                    &mut self.hann,
                );
                xs.push(st.end_pos_f_m.x);
            }
        }
        xs.sort_by(f64::total_cmp);
        let flip = xs.get(xs.len() / 2).is_some_and(|&x| x < 0.0);
        let cal = if flip { cal0.turned_half() } else { cal0 };
        self.setup = StrideSetup::new(self.cfg.rate_hz, &cal, self.cfg.side, &self.cfg.params);
        self.pdp_opts = self.setup.pdp_options(&self.cfg.params);
        self.psi_first_rad = first_quat.map(|q| {
            let x_l = q * self.setup.foot_x_in_s;
            x_l.y.atan2(x_l.x)
        });
        self.cfg.sensor_to_foot = cal.clone();
        let (ka, kt) = if self.win.n > 0 { self.known() } else { (0, 0.0) };
        let settled = SettledCalibration {
            sensor_to_foot: cal,
            strides: self.n_strides + deferred.len(),
            swing_samples: n_swing,
            spread_deg,
            criterion_met,
            tilt,
            forward_flipped: flip,
            known_at_sample: ka,
            known_at_s: kt,
        };
        if let Some(w) = &mut self.walking {
            w.settled = Some(settled.clone());
        }
        out.push(StreamEvent::CalibrationSettled(Box::new(settled)));
        for (s0, s1) in deferred {
            // The strides that end in the stances that just closed are not late.
            self.holding_back = !self.pairs.get(1..).is_some_and(|p| p.contains(&s1));
            self.stride(s0, s1, out);
        }
        self.holding_back = false;
        self.finalize(if self.finished { usize::MAX } else { self.n_strides }, out);
    }

    fn add_pair(&mut self, s0: &Stance, s1: &Stance, sign: i64) {
        self.d_hist.add(s1.mid - s0.mid, sign);
        self.g_hist.add(s1.start - s0.end - 1, sign);
    }

    /// Up to 3 passes of the recovery in the stride just closed, with the medians of the strides so far.
    fn recover(&mut self) {
        for _pass in 0..3 {
            if self.n_stances < 4 {
                return;
            }
            let (d_med, g_med) = (self.d_hist.median(), self.g_hist.median());
            if d_med <= 0.0 || g_med <= 0.0 {
                return;
            }
            let mut found = false;
            let mut j = 1;
            while j < self.pairs.len() {
                let (s0, s1) = (self.pairs[j - 1], self.pairs[j]);
                if s0.start < self.win.base {
                    j += 1;
                    continue;
                }
                let w = &self.win;
                let base = w.base;
                let r = self.recovery.in_pair(
                    &s0,
                    &s1,
                    d_med,
                    g_med,
                    w.n,
                    |k| w.gyr_dps[k - base],
                    |k| w.acc_norm[k - base],
                    |k| w.acc_var[k - base],
                    |k| w.valid[k - base],
                );
                if let Some(r) = r {
                    self.add_pair(&s0, &s1, -1);
                    self.add_pair(&s0, &r, 1);
                    self.add_pair(&r, &s1, 1);
                    self.n_stances += 1;
                    self.pairs.insert(j, r);
                    found = true;
                    j += 2;
                } else {
                    j += 1;
                }
            }
            if !found {
                return;
            }
        }
    }

    /// Compute the stride between two consecutive stances and report its FPAs.
    fn stride(&mut self, s0: Stance, s1: Stance, out: &mut Vec<StreamEvent>) {
        let k = self.n_strides;
        self.n_strides += 1;
        let (a, b) = self.setup.span(&s0, &s1);
        let need_from = a.min(s0.start);
        if need_from < self.win.base || b >= self.win.n {
            self.lost_strides += 1;
            out.push(StreamEvent::Lost {
                stride: k,
                reason: format!(
                    "the stride from sample {a} to {b} is longer than the stream's window ({:.1} s)",
                    self.cfg.max_buffer_s
                ),
            });
            self.recent.push_back(Pending::lost(k, a, b));
            return;
        }
        let in_stance = |i: usize| s0.contains(i) || s1.contains(i);
        self.tr.clear();
        let params = &self.cfg.params;
        let mut stride = estimate::compute_stride(
            &self.win,
            &self.gaps,
            &self.setup,
            params,
            StridePair { k, s0: &s0, s1: &s1, psi_first_rad: self.psi_first_rad.unwrap_or(0.0) },
            &in_stance,
            &mut self.tr,
            &mut self.hann,
        );
        if let Some(opts) = &self.pdp_opts {
            estimate::pdp_corrected::apply_to_stride(
                &self.win,
                &in_stance,
                s0.end,
                s1.start,
                &mut stride,
                self.setup.sgn,
                opts,
                &mut self.pdp_scratch,
            );
        }
        let fx = self.setup.foot_x_in_s;
        let yaw = estimate::turns::wrap_deg(
            estimate::turns::foot_heading_deg(&self.win, &fx, b) - estimate::turns::foot_heading_deg(&self.win, &fx, a),
        );
        let (ka, kt) = self.known();
        out.push(StreamEvent::Fpa(StrideFpa {
            stride: k,
            start: a,
            end: b,
            t_start_s: stride.t_start_s,
            t_end_s: stride.t_end_s,
            fpa_pdp_deg: stride.fpa_pdp_deg,
            fpa_traj_deg: stride.fpa_traj_deg,
            pdp_sample: stride.pdp_sample,
            pdp_t_s: stride.pdp_sample.map(|i| self.win.time_s(i)),
            stride_length_m: stride.stride_length_m,
            yaw_change_deg: yaw,
            known_at_sample: ka,
            known_at_s: kt,
            held_back: self.holding_back,
        }));
        let duration_s = stride.duration_s();
        self.recent.push_back(Pending { stride, yaw_change_deg: yaw, duration_s, done: false, lost: false });
    }

    /// Report the strides whose neighbours are known (`n_known` strides computed; `usize::MAX` at the end).
    fn finalize(&mut self, n_known: usize, out: &mut Vec<StreamEvent>) {
        let ended = n_known == usize::MAX;
        let n_total = self.n_strides;
        let first = self.recent.front().map_or(0, |p| p.stride.index);
        let ratio = self.cfg.params.stance.stride_duration_ratio;
        let alpha = self.cfg.params.step_smoothing_alpha;
        for q in 0..self.recent.len() {
            let k = first + q;
            if self.recent[q].done {
                continue;
            }
            if !ended && k + 3 >= n_known {
                break;
            }
            self.recent[q].done = true;
            if self.recent[q].lost {
                continue;
            }
            let n_here = if ended { n_total } else { n_known };
            let dur = |j: usize| self.recent[j - first].duration_s;
            let lo = k.saturating_sub(3).max(first);
            // Neighbours that were lost have no duration: the batch had them; say so by skipping the flag.
            let neighbours_ok = (lo..(k + 4).min(n_here)).all(|j| !self.recent[j - first].lost);
            let flag = if neighbours_ok && lo == k.saturating_sub(3) {
                estimate::duration_flag_at(dur, n_here, k, ratio)
            } else {
                None
            };
            let prev =
                (q > 0 && !self.recent[q - 1].lost && self.recent[q - 1].stride.end == self.recent[q].stride.start)
                    .then(|| self.recent[q - 1].yaw_change_deg);
            let next = (q + 1 < self.recent.len()
                && !self.recent[q + 1].lost
                && self.recent[q].stride.end == self.recent[q + 1].stride.start)
                .then(|| self.recent[q + 1].yaw_change_deg);
            let turning = self.cfg.params.turns.detect
                && estimate::turns::is_turning(prev, self.recent[q].yaw_change_deg, next, &self.cfg.params);
            let (ka, kt) = if self.win.n > 0 { self.known() } else { (0, 0.0) };
            let s = &mut self.recent[q].stride;
            s.flags.extend(flag);
            s.flags.sort();
            s.flags.dedup();
            if turning && !s.flags.contains(&StrideFlag::Turning) {
                s.flags.push(StrideFlag::Turning);
                s.flags.sort();
            }
            let is_turning = s.flags.contains(&StrideFlag::Turning);
            self.smooth_pdp.step(s.start, s.end, is_turning, alpha, &mut s.fpa_pdp_deg);
            self.smooth_traj.step(s.start, s.end, is_turning, alpha, &mut s.fpa_traj_deg);
            out.push(StreamEvent::Stride { stride: s.clone(), known_at_sample: ka, known_at_s: kt });
        }
        // Keep the 3 strides before the first one still waiting (its neighbours).
        while self.recent.len() > 4 && self.recent[3].done && self.recent.get(4).is_some_and(|p| p.done) {
            self.recent.pop_front();
        }
    }

    /// The window is full: forget what the next strides cannot need, or, when a stride is longer than
    /// the window, its start.
    fn make_room(&mut self, out: &mut Vec<StreamEvent>) {
        let _ = out;
        let var_keep = self.mv.next_index().saturating_sub(self.half + 1);
        let mut keep = var_keep;
        if let Some(s) = self.last_stance {
            keep = keep.min(s.start);
        }
        if let Some(r) = self.runs.current_start() {
            keep = keep.min(r);
        }
        if keep <= self.win.base + self.cap / 8 {
            // A stride or stance longer than the window: drop its start (that stride is lost).
            keep = self.win.base + self.cap / 2;
        }
        self.forget_before(keep);
    }

    fn forget_before(&mut self, keep: usize) {
        self.win.drop_before(keep);
        let base = self.win.base;
        self.gaps.retain(|g| g.before_index + 1 >= base);
    }
}

/// Add the swing samples `w.swing_from..to` (outside every stance, ‖ω‖ above `thr_dps`) still in the
/// window to the walking calibration's sums, in sample order (the batch's order).
fn accumulate_swing(w: &mut Walking, win: &Window, base: usize, to: usize, thr_dps: f64) {
    let from = w.swing_from.max(base);
    for i in from..to.min(win.n) {
        if win.gyr_dps[i - base] > thr_dps {
            let g = win.gyr[i - base];
            w.sum_wwt += g * g.transpose();
            w.n_swing += 1;
        }
    }
    w.swing_from = w.swing_from.max(to);
}

/// The largest angle between the newest axis and each earlier one, degrees.
fn candidate_spread_deg(c: &VecDeque<Vector3<f64>>) -> f64 {
    let Some(last) = c.back() else { return f64::NAN };
    c.iter().take(c.len() - 1).map(|x| x.dot(last).clamp(-1.0, 1.0).acos().to_degrees()).fold(0.0, f64::max)
}

fn lost_stride(k: usize, a: usize, b: usize) -> Stride {
    Stride {
        index: k,
        start: a,
        end: b,
        t_start_s: f64::NAN,
        t_end_s: f64::NAN,
        fpa_pdp_deg: None,
        fpa_traj_deg: None,
        pdp_sample: None,
        pdp_acc_f_mps2: None,
        end_pos_f_m: Vector3::zeros(),
        stride_length_m: f64::NAN,
        heading_l_deg: f64::NAN,
        flags: Vec::new(),
    }
}

/// Latency of one stride's FPA, from the physical event to the moment it was known, s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrideLatency {
    pub stride: usize,
    /// From the peak-deceleration sample to the PDP FPA being known, s.
    pub pdp_s: Option<f64>,
    /// From the next mid-stance (the stride's last sample) to the trajectory FPA being known, s.
    pub traj_s: Option<f64>,
    /// From the stride's last sample to its final flags, s.
    pub final_s: Option<f64>,
    /// Held back for the walking calibration ([`StrideFpa::held_back`]): these latencies are the wait.
    pub held_back: bool,
}

/// Summary of latencies, s: median, 90th percentile and maximum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct LatencySummary {
    pub n: usize,
    pub median_s: f64,
    pub p90_s: f64,
    pub max_s: f64,
}

impl LatencySummary {
    /// From a list of latencies, s (NaN-free).
    pub fn of(v: &[f64]) -> LatencySummary {
        if v.is_empty() {
            return LatencySummary::default();
        }
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let q = |p: f64| s[((p * (s.len() - 1) as f64).round() as usize).min(s.len() - 1)];
        LatencySummary { n: s.len(), median_s: q(0.5), p90_s: q(0.9), max_s: s[s.len() - 1] }
    }
}
