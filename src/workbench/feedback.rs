//! The feedback lane (issue 17, the gait-retraining use case): what a device running the streaming
//! estimator would have told the walker after each stride of the open trial, by the rule of
//! [`crate::stream::feedback`] (the one implementation; `fpalab stream --feedback` runs the same), and,
//! when the trial has an optical reference, whether each cue was right against the optical FPA.
//!
//! - [`FeedbackSetting`] is the lane's setting in [`AppState::feedback`] (band, rule, method, gating),
//!   changed by [`Command::SetFeedback`](super::state::Command::SetFeedback); its defaults are those of
//!   `fpalab stream --feedback` (band 10–20° when none is given, `mean:3`, trajectory, gating on).
//! - [`stream_fpas`] replays the trial's signals through [`crate::stream::StreamEstimator`] with the
//!   calibration and parameters the batch estimate used. It is not on the parameter change's path:
//!   [`super::state::recompute`] stores only a [`LaneStream`] (the replay's inputs) in
//!   [`Results::stream`](super::state::Results::stream), the [`Core`](super::Core) runs the replay on a
//!   worker thread right after (one per estimator run; a replay whose results were replaced is abandoned),
//!   and whoever asks first for the events gets them from that run (or runs it, when no worker did), so
//!   the lane below costs only the rule once the replay is done.
//! - [`feedback_lane`] is pure: the setting and the stored FPA events → one [`LaneStride`] per streamed
//!   stride (time, cue, verdict, the batch stride it is) and the [`FeedbackSummary`].

use super::state::{AppState, Dataset};
use crate::calibration::SensorToFoot;
use crate::estimate::Estimate;
use crate::model::Side;
use crate::params::Params;
use crate::signal::InertialSignals;
use crate::stream::feedback::{
    self, Cue, Feedback, FeedbackConfig, FeedbackDecision, FeedbackRule, FeedbackSummary, Verdict,
};
use crate::stream::{replay, StreamConfig, StreamEstimator, StreamEvent, StrideFpa};
use std::sync::{Arc, OnceLock};

/// The feedback lane's setting (what `fpalab stream --feedback LOW:HIGH --feedback-rule … --feedback-method …`
/// takes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeedbackSetting {
    /// Target FPA band `[low, high]`, degrees, toe-out positive.
    pub band_deg: [f64; 2],
    /// The last stride's FPA, or the mean of the last N strides'.
    pub rule: FeedbackRule,
    /// The FPA method: `true` trajectory, `false` PDP.
    pub trajectory: bool,
    /// Straight-walking gating (no feedback while the walking direction changes, thesis §11.2.2) on.
    pub gating: bool,
}

impl Default for FeedbackSetting {
    /// `fpalab stream --feedback`'s defaults ([`FeedbackConfig::default`]): band 10–20°, the mean of the
    /// last 3 strides, trajectory, gating on.
    fn default() -> Self {
        let c = FeedbackConfig::default();
        FeedbackSetting { band_deg: c.band_deg, rule: c.rule, trajectory: c.trajectory, gating: true }
    }
}

impl FeedbackSetting {
    /// The rule's configuration (gating off: no heading change gates).
    pub fn config(&self) -> FeedbackConfig {
        let mut c = FeedbackConfig {
            band_deg: self.band_deg,
            rule: self.rule,
            trajectory: self.trajectory,
            ..FeedbackConfig::default()
        };
        if !self.gating {
            c.gate_yaw_deg = f64::INFINITY;
        }
        c
    }

    /// Why the setting cannot be used, if it cannot: the band's ends must be finite and low < high, N ≥ 1.
    pub fn validate(&self) -> Result<(), String> {
        let [lo, hi] = self.band_deg;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(format!("feedback band {lo}–{hi}°: the low end must be below the high end"));
        }
        if self.rule == FeedbackRule::MeanOfLast(0) {
            return Err("feedback rule: the mean of the last N strides needs N ≥ 1".into());
        }
        Ok(())
    }

    /// One line for the lane's title: `band 10–20°, mean of the last 3 strides, trajectory, gated`.
    pub fn describe(&self) -> String {
        format!(
            "band {}–{}°, {}, {}, {}",
            self.band_deg[0],
            self.band_deg[1],
            self.rule.describe(),
            if self.trajectory { "trajectory" } else { "PDP" },
            if self.gating { "gated on turns" } else { "no gating" }
        )
    }
}

/// The stream's FPA events of the open trial (what the feedback acts on).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StreamedFpas {
    /// One per streamed stride, in order.
    pub fpas: Vec<StrideFpa>,
    /// Strides the stream's window could not hold.
    pub lost: usize,
}

/// Replay `d`'s signals through the streaming estimator with the calibration of the batch estimate `e`
/// and the parameters it ran with (`params`, the session's sensor position applied), sample by sample,
/// keeping the FPA events. Errors as [`StreamEstimator::new`] does (invalid parameters or rate).
pub fn stream_fpas(d: &Dataset, e: &Estimate, params: &Params) -> Result<StreamedFpas, String> {
    replay_fpas(&d.signals, e.side, &e.sensor_to_foot, params, &|| true).map(|r| r.expect("never abandoned"))
}

/// [`stream_fpas`] on the signals; `Ok(None)` when `keep_going` said no (checked every 4096 samples).
fn replay_fpas(
    sig: &InertialSignals,
    side: Side,
    cal: &SensorToFoot,
    params: &Params,
    keep_going: &dyn Fn() -> bool,
) -> Result<Option<StreamedFpas>, String> {
    let cfg = StreamConfig::new(sig.rate_hz, side, cal.clone(), params.clone(), sig.acc_from_increments);
    let mut est = StreamEstimator::new(replay::config_for(sig, cfg)).map_err(|x| x.to_string())?;
    let missing = replay::missing_before(sig);
    let mut ev = Vec::with_capacity(16);
    let mut out = StreamedFpas::default();
    let keep = |ev: &mut Vec<StreamEvent>, out: &mut StreamedFpas| {
        for x in ev.drain(..) {
            if let StreamEvent::Fpa(f) = x {
                out.fpas.push(f);
            }
        }
    };
    for (i, &m) in missing.iter().enumerate() {
        if i % 4096 == 0 && !keep_going() {
            return Ok(None);
        }
        est.push(&replay::sample_of(sig, i, m), &mut ev);
        keep(&mut ev, &mut out);
    }
    est.finish(&mut ev);
    keep(&mut ev, &mut out);
    out.lost = est.lost_strides();
    Ok(Some(out))
}

/// The stream replay of one estimate ([`Results::stream`](super::state::Results::stream)): its inputs,
/// and its FPA events once replayed. The replay runs once, wherever it is first asked for: on the
/// [`Core`](super::Core)'s worker thread started after each estimator run ([`LaneStream::run_worker`]),
/// or in [`LaneStream::fpas`] (which waits for a running worker instead of replaying twice).
pub struct LaneStream {
    signals: Arc<InertialSignals>,
    side: Side,
    sensor_to_foot: SensorToFoot,
    /// The estimate's parameters (the session's sensor position applied).
    params: Params,
    /// The replay's outcome; `Err(None)`: abandoned by a worker because nobody holds the stream any more.
    done: OnceLock<Result<Arc<StreamedFpas>, Option<String>>>,
}

impl std::fmt::Debug for LaneStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LaneStream").field("side", &self.side).field("done", &self.done.get()).finish_non_exhaustive()
    }
}

impl LaneStream {
    /// The replay of `d`'s signals with the calibration and side of `e` and `params` (cheap: nothing runs).
    pub fn new(d: &Dataset, e: &Estimate, params: &Params) -> LaneStream {
        LaneStream {
            signals: d.signals.clone(),
            side: e.side,
            sensor_to_foot: e.sensor_to_foot.clone(),
            params: params.clone(),
            done: OnceLock::new(),
        }
    }

    /// A stream whose FPA events are already known (the replay of `d` with `e` is not run; tests feed the
    /// lane events of their own with it).
    pub fn ready(d: &Dataset, e: &Estimate, params: &Params, fpas: StreamedFpas) -> LaneStream {
        let s = LaneStream::new(d, e, params);
        let _ = s.done.set(Ok(Arc::new(fpas)));
        s
    }

    fn replay(&self, keep_going: &dyn Fn() -> bool) -> Result<Arc<StreamedFpas>, Option<String>> {
        match replay_fpas(&self.signals, self.side, &self.sensor_to_foot, &self.params, keep_going) {
            Ok(Some(f)) => Ok(Arc::new(f)),
            Ok(None) => Err(None),
            Err(e) => Err(Some(e)),
        }
    }

    /// The FPA events: replayed now if no worker did, or waited for if one is replaying. Err: why the
    /// stream could not run.
    pub fn fpas(&self) -> Result<&Arc<StreamedFpas>, &str> {
        match self.done.get_or_init(|| self.replay(&|| true)) {
            Ok(f) => Ok(f),
            Err(Some(e)) => Err(e),
            // Only a worker abandons, and only when it held the last reference: never seen here.
            Err(None) => Err("the stream replay was abandoned"),
        }
    }

    /// The FPA events if the replay is done (never waits); `None` while it runs or before it started.
    pub fn get(&self) -> Option<Result<&Arc<StreamedFpas>, &str>> {
        Some(match self.done.get()? {
            Ok(f) => Ok(f),
            Err(Some(e)) => Err(e),
            Err(None) => Err("the stream replay was abandoned"),
        })
    }

    /// Is the replay done (or failed)?
    pub fn is_ready(&self) -> bool {
        self.done.get().is_some()
    }

    /// Replay on this (worker) thread; abandoned when this is the last reference to the stream (the
    /// results it was for were replaced, e.g. by the next parameter change while dragging a slider).
    pub fn run_worker(this: Arc<LaneStream>) {
        let _ = this.done.get_or_init(|| this.replay(&|| Arc::strong_count(&this) > 1));
    }
}

/// What the walker is told after a stride.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LaneCue {
    /// The rule's value is below the band.
    ToeOutMore,
    /// Above the band.
    ToeInMore,
    /// Inside the band: no cue.
    None,
    /// The walking direction changes (gating): no feedback.
    Gated,
    /// The stride has no FPA by the chosen method: no feedback.
    NoFpa,
}

impl LaneCue {
    /// `toe-out-more`, `toe-in-more`, `in-band`, `gated`, `no-fpa` (the first three as `fpalab stream`'s `cue`).
    pub fn as_str(self) -> &'static str {
        match self {
            LaneCue::ToeOutMore => "toe-out-more",
            LaneCue::ToeInMore => "toe-in-more",
            LaneCue::None => "in-band",
            LaneCue::Gated => "gated",
            LaneCue::NoFpa => "no-fpa",
        }
    }
    /// A cue to change.
    pub fn fires(self) -> bool {
        matches!(self, LaneCue::ToeOutMore | LaneCue::ToeInMore)
    }
}

/// One stride of the lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneStride {
    /// The batch stride it is (index into `results.estimate.strides`, matched by first and last sample);
    /// `None` when the stream split it otherwise (the stance recovery with lost packets, docs/streaming.md).
    pub stride: Option<usize>,
    /// When the feedback is given: the moment the stream knows the stride's FPA, s since the first sample.
    pub t_s: f64,
    /// The stride's span, s.
    pub t_start_s: f64,
    pub t_end_s: f64,
    pub cue: LaneCue,
    /// The rule's value, degrees, toe-out positive (`None`: gated or no FPA).
    pub value_deg: Option<f64>,
    /// Against the optical FPA (the same rule on the optical values of the same strides): `None` without a
    /// reference for every stride of the rule's window, or without a cue to judge.
    pub verdict: Option<Verdict>,
    /// The stream's decision, as `fpalab stream --feedback --jsonl` prints it.
    pub decision: FeedbackDecision,
}

/// The lane of the open trial: one [`LaneStride`] per streamed stride and the counts.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackLane {
    pub setting: FeedbackSetting,
    pub strides: Vec<LaneStride>,
    /// Gated, given, fired, judged, wrong, missed ([`FeedbackSummary::fired_pct`], [`FeedbackSummary::wrong_pct`]).
    pub summary: FeedbackSummary,
    /// The trial has an optical reference (the verdicts and `wrong` mean something).
    pub judged: bool,
    /// Strides the stream lost (longer than its window).
    pub lost: usize,
}

/// The feedback lane of the current results with the current setting ([`AppState::feedback`]); `None`
/// when there are no results or no streamed FPAs, or the setting is invalid. The optical value of a
/// stride is the one the statistics use (`derived::stride_rows`'s optical FPA of a stride with no
/// exclusion, `StrideRow::is_straight`), as `fpalab stream --feedback` takes it from `fpalab validate`.
/// Waits for the stream replay when it is still running ([`LaneStream::fpas`]); a front end that must
/// not wait asks [`lane_pending`] first.
pub fn feedback_lane(s: &AppState) -> Option<FeedbackLane> {
    let e = s.results.estimate.as_ref()?;
    let streamed = &**s.results.stream.as_ref()?.fpas().ok()?;
    let setting = s.feedback;
    setting.validate().ok()?;
    let cfg = setting.config();
    let judged = s.dataset.as_ref().is_some_and(|d| d.reference.is_some());
    let optical_of_batch: Vec<Option<f64>> = if judged {
        super::derived::stride_rows(s, e).iter().map(|r| r.fpa_optical_deg.filter(|_| r.is_straight())).collect()
    } else {
        Vec::new()
    };
    // Streamed stride → batch stride, by first and last sample.
    let batch: Vec<Option<usize>> = streamed
        .fpas
        .iter()
        .map(|f| {
            let k = e.strides.partition_point(|st| st.start < f.start);
            e.strides.get(k).filter(|st| st.start == f.start && st.end == f.end).map(|_| k)
        })
        .collect();
    let optical = |stride: usize| -> Option<f64> {
        let k = (*batch.get(stride)?)?;
        optical_of_batch.get(k).copied().flatten()
    };
    let mut fb = Feedback::new(cfg);
    let mut decisions = Vec::with_capacity(streamed.fpas.len());
    let mut strides = Vec::with_capacity(streamed.fpas.len());
    for (q, f) in streamed.fpas.iter().enumerate() {
        let d = fb.on_fpa(f);
        let cue = match (d.gated, d.cue) {
            (true, _) => LaneCue::Gated,
            (false, None) => LaneCue::NoFpa,
            (false, Some(Cue::ToeOutMore)) => LaneCue::ToeOutMore,
            (false, Some(Cue::ToeInMore)) => LaneCue::ToeInMore,
            (false, Some(Cue::InBand)) => LaneCue::None,
        };
        strides.push(LaneStride {
            stride: batch[q],
            t_s: d.t_s,
            t_start_s: f.t_start_s,
            t_end_s: f.t_end_s,
            cue,
            value_deg: d.value_deg,
            verdict: feedback::judge(&d, cfg.band_deg, optical),
            decision: d,
        });
        decisions.push(d);
    }
    let summary = feedback::evaluate(&decisions, cfg.band_deg, optical);
    Some(FeedbackLane { setting, strides, summary, judged, lost: streamed.lost })
}

/// The current results' stream replay is still running (or not started): [`feedback_lane`] would wait.
pub fn lane_pending(s: &AppState) -> bool {
    s.results.stream.as_ref().is_some_and(|l| !l.is_ready())
}

/// Why the current results' stream could not run, once it has run (the workbench warnings list it).
pub fn stream_error(s: &AppState) -> Option<String> {
    match s.results.stream.as_ref()?.get()? {
        Ok(_) => None,
        Err(e) => Some(format!("feedback lane: the streaming estimator could not run: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::super::state::{apply, recompute, Command};
    use super::*;

    fn demo() -> AppState {
        let mut s = AppState::default();
        apply(&mut s, Command::TrialLoaded(Box::new(super::super::load::demo_dataset(90.0))));
        recompute(&mut s);
        assert!(s.results.error.is_none(), "{:?}", s.results.error);
        s
    }

    /// A parameter change does not replay the stream (recompute leaves it pending); the core replays it on
    /// a worker thread, and the lane's events are exactly those of a replay in the caller's thread. A
    /// replay told to stop gives nothing.
    #[test]
    fn the_stream_replay_is_off_the_recompute_and_equals_an_inline_one() {
        let mut s = demo();
        assert!(lane_pending(&s), "recompute stored the inputs only");
        let mut p = s.params.clone();
        p.stance.gyr_norm_max_dps = 50.0;
        let mut core = super::super::Core::new(s.clone());
        core.send(Command::SetParams(p.clone()));
        core.wait_for_background();
        assert!(!lane_pending(&core.state) && !core.busy());
        let (d, e) = (core.state.dataset.as_ref().unwrap(), core.state.results.estimate.as_ref().unwrap());
        let inline = stream_fpas(d, e, &p).unwrap();
        assert!(inline.fpas.len() > 60, "{}", inline.fpas.len());
        assert_eq!(**core.state.results.stream.as_ref().unwrap().get().unwrap().unwrap(), inline);
        assert_eq!(feedback_lane(&core.state).unwrap().strides.len(), inline.fpas.len());
        assert!(replay_fpas(&d.signals, e.side, &e.sensor_to_foot, &p, &|| false).unwrap().is_none());
        // Without a core nothing replays until the lane is asked for; then it is there.
        apply(&mut s, Command::SetParams(p));
        recompute(&mut s);
        assert!(lane_pending(&s));
        assert_eq!(feedback_lane(&s).unwrap().strides.len(), inline.fpas.len());
        assert!(!lane_pending(&s));
    }

    /// The demo walks straight with FPAs cycling 8°, 20°, −4° (20 strides each): the stream gives one FPA
    /// per batch stride, the same values, and every stride matched.
    #[test]
    fn the_lane_follows_the_batch_strides() {
        let s = demo();
        let lane = feedback_lane(&s).expect("a lane");
        let e = s.results.estimate.as_ref().unwrap();
        assert!(e.strides.len() > 60, "{}", e.strides.len());
        assert_eq!(lane.strides.len(), e.strides.len());
        for (k, l) in lane.strides.iter().enumerate() {
            assert_eq!(l.stride, Some(k));
            assert!(
                l.t_s > l.t_end_s && l.t_s - l.t_end_s < 1.0,
                "feedback {} s after the stride's end",
                l.t_s - l.t_end_s
            );
        }
        assert!(lane.judged, "the demo's truth is its reference");
        // The defaults: band 10–20°, mean of 3: the −4° and 8° strides ask for more toe-out, and some fire.
        let out = lane.strides.iter().filter(|l| l.cue == LaneCue::ToeOutMore).count();
        assert!(out > 20, "{out}");
        assert!(lane.summary.fired_pct().unwrap() > 50.0, "{:?}", lane.summary);
    }

    /// A band that holds every FPA never fires; a band above every FPA fires on every stride given, and
    /// always as "toe out more"; against the truth (in the band / below it) it is never wrong.
    #[test]
    fn a_band_that_holds_every_fpa_never_fires() {
        let mut s = demo();
        apply(&mut s, Command::SetFeedback(FeedbackSetting { band_deg: [-60.0, 60.0], ..Default::default() }));
        let lane = feedback_lane(&s).unwrap();
        assert!(lane.summary.given > 50, "{:?}", lane.summary);
        assert_eq!(lane.summary.fired, 0);
        assert!(lane.strides.iter().all(|l| !l.cue.fires()));
        assert!(lane.strides.iter().filter_map(|l| l.verdict).all(|v| v == Verdict::Right));
        apply(&mut s, Command::SetFeedback(FeedbackSetting { band_deg: [40.0, 60.0], ..Default::default() }));
        let lane = feedback_lane(&s).unwrap();
        assert_eq!(lane.summary.fired, lane.summary.given);
        assert!(lane.strides.iter().filter(|l| l.cue.fires()).all(|l| l.cue == LaneCue::ToeOutMore));
        assert!(lane.summary.fired_compared > 50 && lane.summary.wrong == 0, "{:?}", lane.summary);
    }

    /// Gating: with a limit no stride meets (0° of heading change) every stride is gated and none fires;
    /// with gating off none is gated. An invalid setting is refused with a message and changes nothing.
    #[test]
    fn gated_strides_never_fire_and_a_bad_setting_is_refused() {
        let mut s = demo();
        let lane = feedback_lane(&s).unwrap();
        assert_eq!(lane.summary.gated, 0, "the demo walks straight: {:?}", lane.summary);
        // Every stride is a "turn" when the lane is fed strides that turn by 25° each (the FPA events as
        // they came, with the heading change changed): all gated, none fires, nothing judged.
        let mut turned = (**s.results.stream.as_ref().unwrap().fpas().unwrap()).clone();
        for f in &mut turned.fpas {
            f.yaw_change_deg = 25.0;
        }
        let (d, e) = (s.dataset.as_ref().unwrap(), s.results.estimate.as_ref().unwrap());
        s.results.stream = Some(Arc::new(LaneStream::ready(d, e, &s.params, turned)));
        let lane = feedback_lane(&s).unwrap();
        assert!(lane.strides.iter().all(|l| l.cue == LaneCue::Gated && l.verdict.is_none()));
        assert_eq!((lane.summary.gated, lane.summary.fired, lane.summary.compared), (lane.strides.len(), 0, 0));
        apply(&mut s, Command::SetFeedback(FeedbackSetting { gating: false, ..Default::default() }));
        let lane = feedback_lane(&s).unwrap();
        assert_eq!(lane.summary.gated, 0);
        assert!(lane.summary.fired > 0);
        let before = s.feedback;
        let n_msg = s.messages.len();
        apply(&mut s, Command::SetFeedback(FeedbackSetting { band_deg: [20.0, 10.0], ..Default::default() }));
        assert_eq!(s.feedback, before, "an inverted band is not taken");
        assert!(s.messages.len() == n_msg + 1 && s.messages[n_msg].error);
    }
}
