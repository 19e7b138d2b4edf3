//! Feedback simulation (issue 17, the gait-retraining use case, thesis §11.2.3, §12): what a device would
//! tell the walker after each stride, from the streamed FPAs alone, and how often that would have been
//! wrong against the optical FPA.
//!
//! After each stride's FPA is known ([`super::StrideFpa`]) the rule value is the stride's FPA
//! ([`FeedbackRule::LastStride`]) or the mean of the last `N` strides' ([`FeedbackRule::MeanOfLast`]), by one
//! method; it is compared with the target band (toe-out positive, degrees): below → "toe out more",
//! above → "toe in more", inside → no cue. **Gating** (thesis §11.2.2: no feedback while the walking
//! direction changes): a stride whose own heading change, or the sum of the last `gate_strides` strides'
//! heading changes, exceeds `gate_yaw_deg` gets no feedback and restarts the rule's window. Everything is
//! causal: it uses the FPA event of this stride and those before it.
//!
//! Against the optical FPA ([`evaluate`]) the same rule is applied to the optical FPAs of the same strides;
//! feedback that fired (a cue) is **wrong** when the optical value says otherwise (in the band, or the other
//! side of it), and a stride without a cue is **missed** when the optical value is outside the band.

use super::StrideFpa;
use serde::Serialize;
use std::collections::VecDeque;

/// Which value the feedback is given on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeedbackRule {
    /// The last stride's FPA.
    LastStride,
    /// The mean FPA of the last N strides (restarted by a gated stride).
    MeanOfLast(usize),
}

impl std::str::FromStr for FeedbackRule {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let s = s.to_ascii_lowercase();
        if s == "last" {
            return Ok(FeedbackRule::LastStride);
        }
        match s.strip_prefix("mean:").map(str::parse::<usize>) {
            Some(Ok(n)) if n >= 1 => Ok(FeedbackRule::MeanOfLast(n)),
            _ => Err(format!("feedback rule must be `last` or `mean:N` (N ≥ 1), got `{s}`")),
        }
    }
}

impl FeedbackRule {
    fn window(self) -> usize {
        match self {
            FeedbackRule::LastStride => 1,
            FeedbackRule::MeanOfLast(n) => n.max(1),
        }
    }
    pub fn describe(self) -> String {
        match self {
            FeedbackRule::LastStride => "last stride".into(),
            FeedbackRule::MeanOfLast(n) => format!("mean of the last {n} strides"),
        }
    }
}

/// How feedback is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeedbackConfig {
    /// Target band, degrees, toe-out positive: `[low, high]`.
    pub band_deg: [f64; 2],
    pub rule: FeedbackRule,
    /// The FPA method the feedback uses: `true` trajectory, `false` PDP.
    pub trajectory: bool,
    /// Strides (this one and those before it) whose heading changes the gating looks at.
    pub gate_strides: usize,
    /// Heading change (any of those strides', or their sum) above which no feedback is given, degrees.
    pub gate_yaw_deg: f64,
}

impl Default for FeedbackConfig {
    /// Toe-out 10–20°, the mean of the last 3 strides by the trajectory method, gated over this stride and
    /// the one before at 20° (the IMU turn flag's per-stride limit, `turns.stride_yaw_deg`).
    fn default() -> Self {
        FeedbackConfig {
            band_deg: [10.0, 20.0],
            rule: FeedbackRule::MeanOfLast(3),
            trajectory: true,
            gate_strides: 2,
            gate_yaw_deg: 20.0,
        }
    }
}

/// Where a value lies against the band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cue {
    /// Below the band: "toe out more".
    ToeOutMore,
    /// Inside: no cue.
    InBand,
    /// Above the band: "toe in more".
    ToeInMore,
}

impl Cue {
    pub fn of(value_deg: f64, band_deg: [f64; 2]) -> Cue {
        if value_deg < band_deg[0] {
            Cue::ToeOutMore
        } else if value_deg > band_deg[1] {
            Cue::ToeInMore
        } else {
            Cue::InBand
        }
    }
    /// Whether this cue asks the walker to change.
    pub fn fires(self) -> bool {
        self != Cue::InBand
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Cue::ToeOutMore => "toe-out-more",
            Cue::InBand => "in-band",
            Cue::ToeInMore => "toe-in-more",
        }
    }
}

/// The feedback after one stride.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeedbackDecision {
    pub stride: usize,
    /// When it was given: the moment the stride's FPA was known, s since the first sample.
    pub t_s: f64,
    /// The stride's end, s.
    pub t_end_s: f64,
    /// The rule's value, degrees (`None`: no FPA, or gated).
    pub value_deg: Option<f64>,
    /// `None` when no feedback was given (gated, or no FPA).
    pub cue: Option<Cue>,
    /// The walking direction changed: no feedback.
    pub gated: bool,
    /// The strides the rule's value is the mean of (the last is `stride`).
    pub first_stride: usize,
}

/// The feedback rule, one stride at a time.
#[derive(Debug, Clone)]
pub struct Feedback {
    cfg: FeedbackConfig,
    /// The last strides' (index, FPA) in the rule's window.
    window: VecDeque<(usize, f64)>,
    /// The last strides' heading changes, degrees.
    yaws: VecDeque<f64>,
}

impl Feedback {
    pub fn new(cfg: FeedbackConfig) -> Self {
        Feedback {
            window: VecDeque::with_capacity(cfg.rule.window() + 1),
            yaws: VecDeque::with_capacity(cfg.gate_strides + 1),
            cfg,
        }
    }

    pub fn config(&self) -> &FeedbackConfig {
        &self.cfg
    }

    /// The feedback once stride `f`'s FPA is known.
    pub fn on_fpa(&mut self, f: &StrideFpa) -> FeedbackDecision {
        let c = &self.cfg;
        self.yaws.push_back(f.yaw_change_deg);
        while self.yaws.len() > c.gate_strides.max(1) {
            self.yaws.pop_front();
        }
        let sum: f64 = self.yaws.iter().sum();
        let gated = self.yaws.iter().any(|y| y.abs() > c.gate_yaw_deg) || sum.abs() > c.gate_yaw_deg;
        let fpa = if c.trajectory { f.fpa_traj_deg } else { f.fpa_pdp_deg };
        let mut d = FeedbackDecision {
            stride: f.stride,
            t_s: f.known_at_s,
            t_end_s: f.t_end_s,
            value_deg: None,
            cue: None,
            gated,
            first_stride: f.stride,
        };
        if gated {
            self.window.clear();
            return d;
        }
        let Some(v) = fpa.filter(|v| v.is_finite()) else {
            return d;
        };
        self.window.push_back((f.stride, v));
        while self.window.len() > c.rule.window() {
            self.window.pop_front();
        }
        let mean = self.window.iter().map(|(_, v)| v).sum::<f64>() / self.window.len() as f64;
        d.value_deg = Some(mean);
        d.cue = Some(Cue::of(mean, c.band_deg));
        d.first_stride = self.window.front().map_or(f.stride, |w| w.0);
        d
    }
}

/// How the feedback did against the optical FPA.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FeedbackSummary {
    /// Strides with an FPA event.
    pub strides: usize,
    /// No feedback: the walking direction changed.
    pub gated: usize,
    /// Feedback given (a value, not gated).
    pub given: usize,
    /// Of those, a cue to change (outside the band).
    pub fired: usize,
    /// Given and with an optical value for every stride of its window.
    pub compared: usize,
    /// Of the compared, those that fired (the denominator of the wrong share).
    pub fired_compared: usize,
    /// Compared, fired, and the optical value says otherwise (in the band, or the other side).
    pub wrong: usize,
    /// Compared, no cue, and the optical value is outside the band.
    pub missed: usize,
    /// Median delay from the stride's end to the feedback, s.
    pub median_delay_s: f64,
}

impl FeedbackSummary {
    /// Share of the given feedback that was a cue to change, % (`None` when none was given).
    pub fn fired_pct(&self) -> Option<f64> {
        (self.given > 0).then(|| 100.0 * self.fired as f64 / self.given as f64)
    }
    /// Share of the fired cues with an optical reference that the optical FPA contradicts, % (`None`
    /// when no fired cue could be judged).
    pub fn wrong_pct(&self) -> Option<f64> {
        (self.fired_compared > 0).then(|| 100.0 * self.wrong as f64 / self.fired_compared as f64)
    }
}

/// One decision judged against the optical FPA.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The optical value gives the same cue (or, with no cue, is in the band too).
    Right,
    /// A cue fired and the optical value says otherwise (in the band, or the other side of it).
    Wrong,
    /// No cue, and the optical value is outside the band.
    Missed,
}

/// Judge one decision against the optical FPA of each stride (`optical(stride)`, degrees, `None` when the
/// stride has no optical reference or is excluded from the validation): the same rule (the mean over the
/// decision's window of strides) on the optical values. `None` when the decision gave no cue (gated, no
/// FPA) or a stride of its window has no optical value. [`evaluate`] counts these.
pub fn judge(d: &FeedbackDecision, band_deg: [f64; 2], optical: impl Fn(usize) -> Option<f64>) -> Option<Verdict> {
    if d.gated {
        return None;
    }
    let cue = d.cue?;
    let opt: Vec<f64> = (d.first_stride..=d.stride).map(optical).collect::<Option<Vec<f64>>>()?;
    if opt.is_empty() {
        return None;
    }
    let reference = Cue::of(opt.iter().sum::<f64>() / opt.len() as f64, band_deg);
    Some(if cue.fires() && reference != cue {
        Verdict::Wrong
    } else if !cue.fires() && reference.fires() {
        Verdict::Missed
    } else {
        Verdict::Right
    })
}

/// Count the decisions against the optical FPA of each stride (`optical(stride)`, degrees, `None` when the
/// stride has no optical reference or is excluded from the validation), each by [`judge`].
pub fn evaluate(
    decisions: &[FeedbackDecision],
    band_deg: [f64; 2],
    optical: impl Fn(usize) -> Option<f64>,
) -> FeedbackSummary {
    let mut s = FeedbackSummary { strides: decisions.len(), ..Default::default() };
    let mut delays = Vec::new();
    for d in decisions {
        if d.gated {
            s.gated += 1;
            continue;
        }
        let Some(cue) = d.cue else { continue };
        s.given += 1;
        delays.push(d.t_s - d.t_end_s);
        if cue.fires() {
            s.fired += 1;
        }
        let Some(v) = judge(d, band_deg, &optical) else { continue };
        s.compared += 1;
        if cue.fires() {
            s.fired_compared += 1;
        }
        match v {
            Verdict::Wrong => s.wrong += 1,
            Verdict::Missed => s.missed += 1,
            Verdict::Right => {}
        }
    }
    if !delays.is_empty() {
        delays.sort_by(f64::total_cmp);
        s.median_delay_s = delays[delays.len() / 2];
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fpa(k: usize, traj: f64, yaw: f64) -> StrideFpa {
        StrideFpa {
            stride: k,
            start: 10 * k,
            end: 10 * k + 10,
            t_start_s: k as f64,
            t_end_s: k as f64 + 1.0,
            fpa_pdp_deg: None,
            fpa_traj_deg: Some(traj),
            pdp_sample: None,
            pdp_t_s: None,
            stride_length_m: 1.3,
            yaw_change_deg: yaw,
            known_at_sample: 10 * k + 14,
            known_at_s: k as f64 + 1.2,
            held_back: false,
        }
    }

    /// By hand: band 10–20°, mean of 2. FPAs 5, 9, 15, 25, 30 (straight): means 5, 7, 12, 20, 27.5 →
    /// out, out, in, in (20 is in), above. A 30° turn at stride 5 gates it and restarts the mean.
    #[test]
    fn rule_and_gating_by_hand() {
        let cfg = FeedbackConfig { rule: FeedbackRule::MeanOfLast(2), ..Default::default() };
        let mut fb = Feedback::new(cfg);
        let v: Vec<FeedbackDecision> =
            [5.0, 9.0, 15.0, 25.0, 30.0].iter().enumerate().map(|(k, &x)| fb.on_fpa(&fpa(k, x, 1.0))).collect();
        let cues: Vec<_> = v.iter().map(|d| d.cue.unwrap()).collect();
        assert_eq!(cues, [Cue::ToeOutMore, Cue::ToeOutMore, Cue::InBand, Cue::InBand, Cue::ToeInMore]);
        assert!((v[4].value_deg.unwrap() - 27.5).abs() < 1e-12 && v[4].first_stride == 3);
        let g = fb.on_fpa(&fpa(5, 12.0, 30.0));
        assert!(g.gated && g.cue.is_none());
        // the turn is still among the last 2 strides: the next straight stride is gated too
        assert!(fb.on_fpa(&fpa(6, 12.0, 1.0)).gated);
        let d = fb.on_fpa(&fpa(7, 12.0, 1.0));
        assert_eq!((d.cue, d.first_stride), (Some(Cue::InBand), 7), "the window restarted");
        // a slow curve: 12° + 12° over two strides exceeds 20° in sum
        assert!(!fb.on_fpa(&fpa(8, 12.0, 12.0)).gated);
        assert!(fb.on_fpa(&fpa(9, 12.0, 12.0)).gated);
        // against optical values: stride k has optical FPA 14 (in band) except stride 0 (5)
        let s = evaluate(&v, cfg.band_deg, |k| Some(if k == 0 { 5.0 } else { 14.0 }));
        // fired: 0 (right: optical 5 → out), 1 (optical mean 9.5 → out: right), 4 (optical 14 → wrong)
        assert_eq!((s.given, s.fired, s.compared, s.fired_compared, s.wrong, s.missed), (5, 3, 5, 3, 1, 0));
        assert!((s.wrong_pct().unwrap() - 100.0 / 3.0).abs() < 1e-12 && s.fired_pct() == Some(60.0));
        assert_eq!(judge(&v[4], cfg.band_deg, |_| Some(14.0)), Some(Verdict::Wrong));
        assert_eq!(judge(&v[2], cfg.band_deg, |_| Some(25.0)), Some(Verdict::Missed));
        assert_eq!(judge(&v[2], cfg.band_deg, |k| (k != 1).then_some(14.0)), None, "stride 1 of the window has none");
        assert_eq!(judge(&g, cfg.band_deg, |_| Some(14.0)), None, "gated");
        assert!("mean:0".parse::<FeedbackRule>().is_err() && "last".parse::<FeedbackRule>().is_ok());
    }
}
