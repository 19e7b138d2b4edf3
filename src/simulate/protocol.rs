//! Participants and the thesis protocol (§7): static, dynamic calibration, natural / toe-in / toe-out
//! walking trials back and forth on the walkway with turns, and the 10-minute trial.
//!
//! Lab layout (top view, lab frame, m): passes run along the lab y axis between about `y = −1.0` and
//! `y = 4.3` (3 strides = 6 steps per pass after the first); 180° left turns over 2–3 strides of the
//! instrumented foot take place beyond the ends. As in the thesis lab (Fig. 8.1), the walkway limits mark
//! where the turns begin: [`lab_settings`] (`−0.6 … 4.0` m on y, written to every manifest's `[lab]`), so
//! the straight strides of a pass lie inside them.

use super::errors::SimErrors;
use super::gait::{state3, ypr, Bumps, Motion, Pose, Quintic, Timeline};
use super::rng::Rng;
use crate::model::{Condition, Side};
use nalgebra::{Unit, UnitQuaternion, Vector2, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};

/// Which trial durations to simulate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    /// Thesis §7: 8 s static, 7 flexions, 4× back and forth per walking trial, 10-minute trial.
    #[default]
    Thesis,
    /// For tests: 5 s static, 3 flexions, 1× back and forth, a 70 s mixed trial.
    Short,
}

impl std::str::FromStr for Protocol {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "thesis" => Ok(Protocol::Thesis),
            "short" => Ok(Protocol::Short),
            o => Err(format!("protocol must be `thesis` or `short`, got `{o}`")),
        }
    }
}

impl Protocol {
    pub fn as_str(self) -> &'static str {
        match self {
            Protocol::Thesis => "thesis",
            Protocol::Short => "short",
        }
    }
}

/// How the participant lifts the foot for the synchronisation (thesis §8.1: once, gently), per walking
/// trial. Everything but `Clean` draws from its own random stream (the other trials' draws and the
/// `Clean` cohort are unchanged).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LiftKind {
    /// One lift of 6 cm in 0.5 s (the bundled cohort).
    #[default]
    Clean,
    /// One weak lift: peak foot acceleration 1.6–2.6 m/s², around `validation.sync_threshold_mps2`.
    Weak,
    /// Two weight shifts before the lift (heel raises about the metatarsal heads, heel acceleration
    /// 1.0–2.5 m/s²), then a lift of 2.5–4 m/s².
    Shifts,
    /// One or two small steps before the lift (4–10 cm, 1–2 cm clearance), then a lift of 2.5–4 m/s².
    Steps,
    /// A weak lift (1.6–2.6 m/s²) and a second, stronger one (2.5–4 m/s²) 0.8–1.5 s later.
    Double,
    /// Each of the above disturbances with probability ½, lift 1.6–3.5 m/s².
    Disturbed,
}

impl std::str::FromStr for LiftKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "clean" => Ok(LiftKind::Clean),
            "weak" => Ok(LiftKind::Weak),
            "shifts" => Ok(LiftKind::Shifts),
            "steps" => Ok(LiftKind::Steps),
            "double" => Ok(LiftKind::Double),
            "disturbed" => Ok(LiftKind::Disturbed),
            o => Err(format!("--lift must be clean | weak | shifts | steps | double | disturbed, got `{o}`")),
        }
    }
}

/// Where the walkway lies and how the participants lift the foot: the parts of a simulated lab that
/// differ from the thesis lab. The default is the bundled cohort's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LabVariant {
    pub lift: LiftKind,
    /// The walking passes are moved by this in the lab's horizontal plane `[x, y]`, m (another lab's
    /// walkway; the static and dynamic trials stay where they are).
    pub walkway_shift_m: [f64; 2],
}

/// Start and end of the straight part of the passes on the lab y axis, m.
pub const PASS_Y_MIN_M: f64 = -1.0;
pub const PASS_Y_MAX_M: f64 = 4.3;
/// The simulated lab's walkway limits on its y axis, m: the straight part of the passes, turns outside.
pub const WALKWAY_Y_M: (f64, f64) = (-0.6, 4.0);

/// The simulated lab's settings (walkway limits [`WALKWAY_Y_M`] on the y axis), as written to the manifests.
pub fn lab_settings() -> crate::model::LabSettings {
    crate::model::LabSettings::fixed(WALKWAY_Y_M.0, WALKWAY_Y_M.1, 1)
}
/// Radius of the 180° turns, m.
pub const TURN_RADIUS_M: f64 = 0.45;
/// Heading of the lab's y axis... the lab frame is turned about z relative to the local ENU frame L by
/// this angle: `R_L_lab = Rz(LAB_YAW_IN_L_DEG)`.
pub const LAB_YAW_IN_L_DEG: f64 = 23.0;

/// Foot-frame marker positions (nominal, m): heel, metatarsal heads, and the static-only FMM.
#[derive(Debug, Clone, PartialEq)]
pub struct FootMarkers {
    /// `(name, position in F, m)`: HEE, FM1, FM5 (walking and static), FM2 (static only, like FMM:
    /// keeps the bundled sessions small; the FPA needs HEE, FM1 and FM5).
    pub walking: Vec<(String, Vector3<f64>)>,
    pub fmm: Vector3<f64>,
}

/// One simulated participant: anthropometry, gait, FPA, sensor mount.
#[derive(Debug, Clone)]
pub struct Participant {
    pub id: String,
    pub index: usize,
    pub side: Side,
    /// Heel to toe, m.
    pub foot_length_m: f64,
    /// Heel contact to the metatarsal heads along x, m.
    pub mtp_m: f64,
    /// Natural stride length (one foot, heel to heel), m.
    pub stride_length_m: f64,
    /// Natural stride duration, s.
    pub stride_time_s: f64,
    /// Foot pitch at heel strike (toes up), rad (positive number).
    pub heel_strike_pitch_rad: f64,
    /// Foot pitch at toe-off (toes down), rad.
    pub toe_off_pitch_rad: f64,
    /// Pitch rate at toe-off, rad/s.
    pub toe_off_rate_radps: f64,
    /// Mean FPA per condition (natural, toe-in, toe-out), degrees, toe-out positive.
    pub fpa_mean_deg: [f64; 3],
    /// Stride-to-stride FPA SD, degrees (AR(1) with ρ = 0.9).
    pub fpa_sd_deg: f64,
    /// True sensor-in-foot rotation `R_FS` at the static calibration.
    pub r_fs: UnitQuaternion<f64>,
    /// Sensor origin in F, m (on the dorsum).
    pub lever_f_m: Vector3<f64>,
    /// Anatomical marker positions in F (with the session's placement error applied).
    pub markers: FootMarkers,
    /// Placement error applied to each marker, F, m.
    pub placement_error_m: Vec<(String, Vector3<f64>)>,
    /// Flexion axis of the dynamic trial in F (unit), and the order of the walking trials.
    pub flexion_axis_f: Unit<Vector3<f64>>,
    pub walking_order: [Condition; 3],
    /// Order of the conditions in the 10-minute trial.
    pub mixed_order: [Condition; 3],
}

impl Participant {
    /// Draw participant `index` (0-based) of a cohort. Every 4th participant starting with the
    /// second (P02, P06, P10, …) wears the sensor on the left foot.
    pub fn draw(seed: u64, index: usize, errors: &SimErrors) -> Participant {
        let mut r = Rng::fork(seed, &[1, index as u64]);
        let side = if index % 4 == 1 { Side::Left } else { Side::Right };
        let s = side.sign();
        let foot_length_m = r.range(0.24, 0.29);
        let mtp_m = 0.72 * foot_length_m;
        let stride_length_m = r.gauss(1.38, 0.07).clamp(1.2, 1.56);
        let cadence = r.gauss(112.0, 5.0).clamp(100.0, 124.0); // steps/min
        let stride_time_s = 120.0 / cadence;
        let heel_strike_pitch_rad = r.gauss(17.0, 1.5).to_radians();
        let toe_off_pitch_rad = r.gauss(46.0, 3.0).to_radians();
        let toe_off_rate_radps = r.gauss(260.0, 25.0).to_radians();
        let nat = r.gauss(6.0, 3.0);
        let fpa_mean_deg = [nat, r.gauss(-18.0, 4.0), r.gauss(32.0, 4.0)];
        let fpa_sd_deg = r.range(1.2, 1.8);
        // Mount: the DOT lies on the dorsum (sloping up towards the ankle: pitched toes-down ≈ 20°),
        // the fixture aligns its x axis with the foot within a few degrees.
        let r_fs = ypr(r.gauss(0.0, 4.0).to_radians(), r.gauss(20.0, 4.0).to_radians(), r.gauss(0.0, 4.0).to_radians());
        let lever_f_m = Vector3::new(0.42 * foot_length_m, 0.004 * r.normal(), r.range(0.06, 0.075));
        // Markers (right foot; mirrored for a left foot): heel at the back, FM1 medial (+y on a right
        // foot), FM5 lateral, FM2 near the foot axis; FMM on the FM1–FM5 line where it crosses the axis.
        let (w1, w5) = (0.035, 0.04);
        let mut named = vec![
            ("HEE".to_string(), Vector3::new(0.0, 0.0, 0.035)),
            ("FM1".to_string(), Vector3::new(mtp_m + 0.01, s * w1, 0.035)),
            ("FM5".to_string(), Vector3::new(mtp_m - 0.02, -s * w5, 0.035)),
            ("FM2".to_string(), Vector3::new(mtp_m + 0.015, s * 0.01, 0.04)),
        ];
        let t = w1 / (w1 + w5);
        let mut fmm = named[1].1 + (named[2].1 - named[1].1) * t;
        let mut placement = Vec::new();
        let sd = errors.marker_placement_mm * 1e-3;
        for (name, p) in named.iter_mut() {
            let e = Vector3::new(r.gauss(0.0, sd), r.gauss(0.0, sd), r.gauss(0.0, 0.5 * sd));
            *p += e;
            placement.push((name.clone(), e));
        }
        let e = Vector3::new(r.gauss(0.0, sd), r.gauss(0.0, sd), r.gauss(0.0, 0.5 * sd));
        fmm += e;
        placement.push(("FMM".to_string(), e));
        let axis_yaw = r.gauss(0.0, errors.dynamic_axis_deg).to_radians();
        let axis = Vector3::new(-axis_yaw.sin(), axis_yaw.cos(), s * errors.dynamic_endo_ratio);
        let order = |r: &mut Rng| {
            let p = r.permutation(3);
            [Condition::WALKING[p[0]], Condition::WALKING[p[1]], Condition::WALKING[p[2]]]
        };
        let walking_order = order(&mut r);
        let mixed_order = order(&mut r);
        Participant {
            id: format!("P{:02}", index + 1),
            index,
            side,
            foot_length_m,
            mtp_m,
            stride_length_m,
            stride_time_s,
            heel_strike_pitch_rad,
            toe_off_pitch_rad,
            toe_off_rate_radps,
            fpa_mean_deg,
            fpa_sd_deg,
            r_fs,
            lever_f_m,
            markers: FootMarkers { walking: named, fmm },
            placement_error_m: placement,
            flexion_axis_f: Unit::new_normalize(axis),
            walking_order,
            mixed_order,
        }
    }
    fn fpa_mean(&self, c: Condition) -> f64 {
        match c {
            Condition::Natural | Condition::Mixed => self.fpa_mean_deg[0],
            Condition::ToeIn => self.fpa_mean_deg[1],
            Condition::ToeOut => self.fpa_mean_deg[2],
        }
    }
}

/// What kind of trial a plan is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrialKind {
    Static,
    Dynamic,
    Walking,
}

/// The ground truth of one stride (mid-stance to mid-stance), world time of the trial (s, IMU start = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct StrideTruth {
    pub t_start_s: f64,
    pub t_end_s: f64,
    /// Angle from the heel-to-heel stride vector to the foot's x axis at the first mid-stance, deg,
    /// toe-out positive.
    pub fpa_deg: f64,
    /// The same angle measured to the *sensor's* displacement between the mid-stances (what a perfect
    /// trajectory method sees; differs from `fpa_deg` by the lever arm times the yaw change), deg.
    pub fpa_sensor_deg: f64,
    pub turning: bool,
    pub condition: Condition,
    /// Heel contact point at the stride start, lab, m.
    pub heel_start_m: Vector3<f64>,
    /// Heel contact point at the stride end (the next mid-stance), lab, m.
    pub heel_end_m: Vector3<f64>,
    /// Heel-to-heel distance, m.
    pub length_m: f64,
}

/// One trial's motion and truth.
#[derive(Debug, Clone)]
pub struct TrialPlan {
    pub name: String,
    pub condition: Condition,
    pub kind: TrialKind,
    pub timeline: Timeline,
    /// End of the IMU recording, s (world time; the IMU starts at 0).
    pub t_end_s: f64,
    /// Heel strikes, s (for the impact ringing).
    pub heel_strikes_s: Vec<f64>,
    pub strides: Vec<StrideTruth>,
    /// Time at which the sync lift starts, s (walking and dynamic trials).
    pub sync_lift_s: Option<f64>,
}

fn wrap_pi(a: f64) -> f64 {
    let mut x = (a + PI).rem_euclid(2.0 * PI) - PI;
    if x < -PI {
        x += 2.0 * PI;
    }
    x
}

fn flat(h: Vector3<f64>, yaw: f64) -> Pose {
    Pose { r_lab_f: ypr(yaw, 0.0, 0.0), p_lab_m: h }
}

/// Rest-to-rest Free motion between two poses given by heel position and yaw/pitch.
fn free_rest(t0: f64, dur: f64, a: (Vector3<f64>, f64, f64), b: (Vector3<f64>, f64, f64)) -> Motion {
    Motion::Free {
        p: [
            Quintic::min_jerk(t0, dur, a.0.x, b.0.x),
            Quintic::min_jerk(t0, dur, a.0.y, b.0.y),
            Quintic::min_jerk(t0, dur, a.0.z, b.0.z),
        ],
        yaw: Quintic::min_jerk(t0, dur, a.1, b.1),
        pitch: Quintic::min_jerk(t0, dur, a.2, b.2),
        roll: Quintic::constant(0.0),
        bumps: Bumps::default(),
    }
}

/// The static trial: `stand_s` of quiet standing, foot flat, on a line parallel to the lab y axis.
pub fn static_trial(p: &Participant, rng: &mut Rng, stand_s: f64) -> TrialPlan {
    let yaw = FRAC_PI_2 + rng.gauss(0.0, 2.0).to_radians();
    let mut tl = Timeline::default();
    tl.push(f64::INFINITY, Motion::Still(flat(Vector3::new(0.0, 0.2, 0.0), yaw)));
    let _ = p;
    TrialPlan {
        name: "STATIC".into(),
        condition: Condition::Natural,
        kind: TrialKind::Static,
        timeline: tl,
        t_end_s: stand_s,
        heel_strikes_s: vec![],
        strides: vec![],
        sync_lift_s: None,
    }
}

/// The dynamic calibration trial: stand, raise the foot (the sync event), `cycles` dorsi/plantar
/// flexions about the participant's flexion axis, lower, stand.
pub fn dynamic_trial(p: &Participant, rng: &mut Rng, cycles: usize, t_lift: f64) -> TrialPlan {
    let yaw = FRAC_PI_2 + rng.gauss(0.0, 3.0).to_radians();
    let h0 = Vector3::new(0.0, 0.2, 0.0);
    let raised = h0 + Vector3::new(0.0, 0.0, 0.10);
    let mut tl = Timeline::default();
    tl.push(t_lift, Motion::Still(flat(h0, yaw)));
    let t = t_lift + 0.8;
    tl.push(t, free_rest(t_lift, 0.8, (h0, yaw, 0.0), (raised, yaw, 0.0)));
    let mut t = t + 0.4;
    tl.push(t, Motion::Still(flat(raised, yaw)));
    let ankle_f = Vector3::new(0.2 * p.foot_length_m, 0.0, 0.085);
    let pivot_lab = flat(raised, yaw).point(&ankle_f);
    let amp = rng.gauss(18.0, 2.0).to_radians();
    let half = rng.range(0.42, 0.5);
    let mut targets = Vec::new();
    for _ in 0..cycles {
        targets.push(-amp);
        targets.push(amp);
    }
    targets.push(0.0);
    let mut th = 0.0;
    for &tg in &targets {
        let q = Quintic::min_jerk(t, half, th, tg);
        tl.push(t + half, Motion::Pivot { yaw, axis_f: p.flexion_axis_f, theta: q, pivot_f: ankle_f, pivot_lab });
        t += half;
        th = tg;
    }
    tl.push(t + 0.4, Motion::Still(flat(raised, yaw)));
    let t = t + 0.4;
    tl.push(t + 0.8, free_rest(t, 0.8, (raised, yaw, 0.0), (h0, yaw, 0.0)));
    let t = t + 0.8;
    tl.push(f64::INFINITY, Motion::Still(flat(h0, yaw)));
    TrialPlan {
        name: "DYNAMIC".into(),
        condition: Condition::Natural,
        kind: TrialKind::Dynamic,
        timeline: tl,
        t_end_s: t + 2.5,
        heel_strikes_s: vec![],
        strides: vec![],
        sync_lift_s: Some(t_lift),
    }
}

/// How long a walking trial goes on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WalkLength {
    /// This many passes (thesis: 8 = four times back and forth).
    Passes(usize),
    /// Until this much walking time has passed (ending at a walkway end), s; the condition changes
    /// at the first turn after `switch_s` (uniform in the range) in the participant's mixed order.
    Mixed { duration_s: f64, switch_s: (f64, f64) },
}

struct Fall {
    h: Vector3<f64>,
    fpa_deg: f64,
    /// The stride ending at this footfall is part of a turn.
    turning_in: bool,
    cond: Condition,
    /// Duration of the stride starting here, s.
    stride_s: f64,
}

/// Peak acceleration of a rest-to-rest minimum-jerk move over distance `d` in `dur`: 5.7735·d/dur².
const MIN_JERK_PEAK: f64 = 5.773_502_691_896_258;

/// The standing start of a walking trial up to the end of the sync lift(s), pushed onto `tl`: the foot
/// flat at `h0` (yaw `yaw0`), the disturbances of `kind` before the lift at `t_lift`, the lift (and a
/// second one for [`LiftKind::Double`]). Returns the time from which the foot stands still at `h0`.
fn sync_lift_motions(
    tl: &mut Timeline,
    p: &Participant,
    h0: Vector3<f64>,
    yaw0: f64,
    t_lift: f64,
    kind: LiftKind,
    r: &mut Rng,
) -> f64 {
    let up = |tl: &mut Timeline, t: f64, height: f64| {
        let hi = h0 + Vector3::new(0.0, 0.0, height);
        tl.push(t, Motion::Still(flat(h0, yaw0)));
        tl.push(t + 0.5, free_rest(t, 0.5, (h0, yaw0, 0.0), (hi, yaw0, -0.05)));
        tl.push(t + 0.8, Motion::Still(Pose { r_lab_f: ypr(yaw0, -0.05, 0.0), p_lab_m: hi }));
        tl.push(t + 1.3, free_rest(t + 0.8, 0.5, (hi, yaw0, -0.05), (h0, yaw0, 0.0)));
        t + 1.3
    };
    // lift height for a peak vertical acceleration, m (0.5 s rest to rest)
    let height = |peak: f64| peak * 0.25 / MIN_JERK_PEAK;
    if kind == LiftKind::Clean {
        return up(tl, t_lift, 0.06);
    }
    let coin = |r: &mut Rng| kind == LiftKind::Disturbed && r.uniform() < 0.5;
    let (n_shifts, n_steps, double, lift_peak) = match kind {
        LiftKind::Weak => (0, 0, false, r.range(1.6, 2.6)),
        LiftKind::Shifts => (2, 0, false, r.range(2.5, 4.0)),
        LiftKind::Steps => (r.int(1, 2) as usize, 0, false, r.range(2.5, 4.0)),
        LiftKind::Double => (0, 0, true, r.range(1.6, 2.6)),
        _ => {
            let shifts = if coin(r) { r.int(1, 2) as usize } else { 0 };
            let steps = if coin(r) { r.int(1, 2) as usize } else { 0 };
            (shifts, steps, coin(r), r.range(1.6, 3.5))
        }
    };
    // `Steps` uses the shift count as its step count
    let (n_shifts, n_steps) = if kind == LiftKind::Steps { (0, n_shifts) } else { (n_shifts, n_steps) };
    let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw0);
    let fwd = rz * Vector3::x();
    let lat = rz * Vector3::y();
    // Small steps end at h0: start where they add up to it.
    let steps: Vec<Vector3<f64>> = (0..n_steps)
        .map(|_| {
            let d = r.range(0.04, 0.10);
            let a = r.range(0.0, std::f64::consts::TAU);
            fwd * (d * a.cos()) + lat * (d * a.sin())
        })
        .collect();
    let mut pos = h0 - steps.iter().sum::<Vector3<f64>>();
    let mut t = r.range(0.8, 1.2);
    // events end by then, leaving room for the step that brings the foot back to h0
    let t_last = t_lift - 0.3 - if n_steps > 0 { 0.7 } else { 0.0 };
    let mut t_free = 0.0; // end of the last motion pushed
    let mtp_f = Vector3::new(p.mtp_m, 0.0, 0.0);
    let mut events: Vec<Option<Vector3<f64>>> = vec![None; n_shifts];
    events.extend(steps.iter().map(|d| Some(*d)));
    for ev in events {
        match ev {
            None => {
                // weight shift: heel raise about the metatarsal heads, 0.35 s up, 0.35 s down
                let peak = r.range(1.0, 2.5);
                let amp = peak * 0.35 * 0.35 / (MIN_JERK_PEAK * p.mtp_m);
                if t + 0.7 > t_last {
                    continue;
                }
                tl.push(t, Motion::Still(flat(pos, yaw0)));
                let pivot_lab = pos + rz * mtp_f;
                for (a, b) in [(0.0, amp), (amp, 0.0)] {
                    let theta = Quintic::min_jerk(t, 0.35, a, b);
                    tl.push(
                        t + 0.35,
                        Motion::Pivot { yaw: yaw0, axis_f: Vector3::y_axis(), theta, pivot_f: mtp_f, pivot_lab },
                    );
                    t += 0.35;
                }
                t_free = t;
            }
            Some(d) => {
                // small step: up and half way (0.3 s), down the rest (0.3 s)
                if t + 0.6 > t_last {
                    continue;
                }
                tl.push(t, Motion::Still(flat(pos, yaw0)));
                let mid = pos + d * 0.5 + Vector3::new(0.0, 0.0, r.range(0.01, 0.02));
                tl.push(t + 0.3, free_rest(t, 0.3, (pos, yaw0, 0.0), (mid, yaw0, 0.0)));
                tl.push(t + 0.6, free_rest(t + 0.3, 0.3, (mid, yaw0, 0.0), (pos + d, yaw0, 0.0)));
                pos += d;
                t += 0.6;
                t_free = t;
            }
        }
        t += r.range(0.2, 0.5);
    }
    if pos != h0 {
        // steps that did not fit: one step brings the foot to h0 before the lift
        let t0 = if t + 0.6 <= t_lift - 0.1 { t } else { t_free };
        tl.push(t0, Motion::Still(flat(pos, yaw0)));
        tl.push(t0 + 0.6, free_rest(t0, 0.6, (pos, yaw0, 0.0), (h0, yaw0, 0.0)));
    }
    let end = up(tl, t_lift, height(lift_peak));
    if double {
        up(tl, end + r.range(0.8, 1.5), height(r.range(2.5, 4.0)))
    } else {
        end
    }
}

/// A walking trial: stand, sync lift, stand, passes with turns, stand.
#[allow(clippy::too_many_arguments)]
pub fn walking_trial(
    p: &Participant,
    rng: &mut Rng,
    name: &str,
    condition: Condition,
    length: WalkLength,
    t_lift: f64,
    variant: &LabVariant,
    lift_rng: &mut Rng,
) -> TrialPlan {
    let s = p.side.sign();
    let shift = Vector3::new(variant.walkway_shift_m[0], variant.walkway_shift_m[1], 0.0);
    let (pass_y_min, pass_y_max) = (PASS_Y_MIN_M + shift.y, PASS_Y_MAX_M + shift.y);
    let rho: f64 = 0.9;
    let innov = p.fpa_sd_deg * (1.0 - rho * rho).sqrt();
    let mut e_fpa = rng.gauss(0.0, p.fpa_sd_deg);
    let (mut cond, mut next_switch, mut mixed_k) = match length {
        WalkLength::Passes(_) => (condition, f64::INFINITY, 0),
        WalkLength::Mixed { switch_s, .. } => (p.mixed_order[0], rng.range(switch_s.0, switch_s.1), 0),
    };
    let speed_factor = |c: Condition| match c {
        Condition::Natural | Condition::Mixed => 1.0,
        _ => 0.95,
    };
    let x_line0 = 1.0 + rng.gauss(0.0, 0.05) + shift.x;
    let mut falls: Vec<Fall> = Vec::new();
    let mut h = Vector3::new(x_line0, pass_y_min - 0.15, 0.0);
    let fpa_next = |c: Condition, r: &mut Rng, e: &mut f64| {
        *e = rho * *e + innov * r.normal();
        p.fpa_mean(c) + *e
    };
    let f0 = fpa_next(cond, rng, &mut e_fpa);
    falls.push(Fall { h, fpa_deg: f0, turning_in: false, cond, stride_s: 0.0 });
    let mut dir = 1.0f64;
    let mut elapsed = 0.0;
    let mut pass = 0usize;
    loop {
        // Straight strides of this pass.
        let mut n_in_pass = 0;
        loop {
            let first = falls.len() == 1;
            let sl = p.stride_length_m * speed_factor(cond) * if first { 0.55 } else { 1.0 + 0.03 * rng.normal() };
            let next_y = h.y + dir * sl;
            let beyond = if dir > 0.0 { next_y > pass_y_max } else { next_y < pass_y_min };
            if beyond && n_in_pass >= 2 {
                break;
            }
            let line_x = if dir > 0.0 { x_line0 } else { x_line0 - 2.0 * TURN_RADIUS_M };
            let nh = Vector3::new(line_x + 0.012 * rng.normal(), next_y, 0.0);
            let t_stride = p.stride_time_s / speed_factor(cond).sqrt()
                * (1.0 + 0.02 * rng.normal())
                * if first { 1.1 } else { 1.0 };
            if let Some(last) = falls.last_mut() {
                last.stride_s = t_stride;
            }
            elapsed += t_stride;
            let f = fpa_next(cond, rng, &mut e_fpa);
            falls.push(Fall { h: nh, fpa_deg: f, turning_in: false, cond, stride_s: 0.0 });
            h = nh;
            n_in_pass += 1;
        }
        pass += 1;
        let done = match length {
            WalkLength::Passes(n) => pass >= n,
            WalkLength::Mixed { duration_s, .. } => elapsed >= duration_s,
        };
        if done {
            break;
        }
        if let WalkLength::Mixed { switch_s, .. } = length {
            if elapsed >= next_switch && mixed_k < 2 {
                mixed_k += 1;
                cond = p.mixed_order[mixed_k];
                next_switch = elapsed + rng.range(switch_s.0, switch_s.1);
            }
        }
        // A 180° left turn over 2 or 3 strides on a circle beside the last footfall.
        let n_t = rng.int(2, 3) as usize;
        let heading = if dir > 0.0 { FRAC_PI_2 } else { -FRAC_PI_2 };
        let left = Vector3::new((heading + FRAC_PI_2).cos(), (heading + FRAC_PI_2).sin(), 0.0);
        let centre = h + left * TURN_RADIUS_M;
        let a0 = (h.y - centre.y).atan2(h.x - centre.x);
        for j in 1..=n_t {
            let a = a0 + PI * j as f64 / n_t as f64;
            let nh = Vector3::new(centre.x + TURN_RADIUS_M * a.cos(), centre.y + TURN_RADIUS_M * a.sin(), 0.0);
            let t_stride = p.stride_time_s * 1.15 * (1.0 + 0.03 * rng.normal());
            if let Some(last) = falls.last_mut() {
                last.stride_s = t_stride;
            }
            elapsed += t_stride;
            let f = fpa_next(cond, rng, &mut e_fpa);
            falls.push(Fall { h: nh, fpa_deg: f, turning_in: true, cond, stride_s: 0.0 });
            h = nh;
        }
        dir = -dir;
    }
    // Yaw of each stance from the direction of the stride that starts there.
    let n = falls.len();
    let mut yaw = vec![0.0; n];
    for k in 0..n {
        let d = if k + 1 < n { falls[k + 1].h - falls[k].h } else { falls[k].h - falls[k - 1].h };
        let dir_k = d.y.atan2(d.x);
        yaw[k] = dir_k - s * falls[k].fpa_deg.to_radians();
        if k > 0 {
            yaw[k] = yaw[k - 1] + wrap_pi(yaw[k] - yaw[k - 1]);
        }
    }
    // Timeline.
    let mut tl = Timeline::default();
    let h0 = falls[0].h;
    let still0_start = sync_lift_motions(&mut tl, p, h0, yaw[0], t_lift, variant.lift, lift_rng);
    let t_walk = still0_start + 1.6;
    let th_hs = p.heel_strike_pitch_rad;
    let th_to = p.toe_off_pitch_rad;
    let mut heel_strikes = Vec::new();
    let mut mid = vec![0.0; n];
    let mut t_ho = t_walk;
    let mut mid_start = still0_start;
    let mut t_end = 0.0;
    for k in 0..n {
        let t_stride = falls[k].stride_s;
        let pose_k = flat(falls[k].h, yaw[k]);
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw[k]);
        if k + 1 == n {
            // Final stance: stand until the end.
            t_end = mid_start + 2.6;
            mid[k] = 0.5 * (mid_start + t_end);
            tl.push(f64::INFINITY, Motion::Still(pose_k));
            break;
        }
        mid[k] = 0.5 * (mid_start + t_ho);
        tl.push(t_ho, Motion::Still(pose_k));
        // Push-off about the metatarsal heads.
        let push_s = 0.22 * t_stride;
        let t_to = t_ho + push_s;
        let mtp_f = Vector3::new(p.mtp_m, 0.0, 0.0);
        let theta = Quintic::hermite(t_ho, push_s, (0.0, 0.0, 0.0), (th_to, p.toe_off_rate_radps, 0.0));
        let push = Motion::Pivot {
            yaw: yaw[k],
            axis_f: Vector3::y_axis(),
            theta,
            pivot_f: mtp_f,
            pivot_lab: falls[k].h + rz * mtp_f,
        };
        let seg = super::gait::Segment { t0: t_ho, t1: t_to, motion: push.clone() };
        let st = state3(&|t| seg.pose(t).p_lab_m, t_to, 1e-4);
        tl.push(t_to, push);
        // Swing to the next heel strike.
        let t_hs = t_to + 0.40 * t_stride;
        let sw = t_hs - t_to;
        let hn = falls[k + 1].h;
        let d = hn - falls[k].h;
        let lat = Vector2::new(-d.y, d.x).normalize();
        let omega_hs = 0.6 * th_hs / (0.10 * falls[k + 1].stride_s.max(0.8 * t_stride));
        let bumps = Bumps {
            lateral_dir: lat,
            lateral_m: 0.008 * rng.normal(),
            clearance_m: 0.02 + 0.004 * rng.normal(),
            yaw_rad: (1.5 * rng.normal()).to_radians(),
            roll_rad: s * (4.0 + rng.normal()).to_radians(),
        };
        let free = Motion::Free {
            p: [
                Quintic::hermite(t_to, sw, (st[0].x, st[1].x, st[2].x), (hn.x, 0.0, 0.0)),
                Quintic::hermite(t_to, sw, (st[0].y, st[1].y, st[2].y), (hn.y, 0.0, 0.0)),
                Quintic::hermite(t_to, sw, (st[0].z, st[1].z, st[2].z), (0.0, 0.0, 0.0)),
            ],
            yaw: Quintic::min_jerk(t_to, sw, yaw[k], yaw[k + 1]),
            pitch: Quintic::hermite(t_to, sw, (th_to, p.toe_off_rate_radps, 0.0), (-th_hs, omega_hs, 0.0)),
            roll: Quintic::constant(0.0),
            bumps,
        };
        tl.push(t_hs, free);
        heel_strikes.push(t_hs);
        // Heel rocker to foot-flat.
        let next_stride = if k + 2 < n { falls[k + 1].stride_s } else { t_stride };
        let rock_s = 0.10 * next_stride.max(0.8 * t_stride);
        let theta = Quintic::hermite(t_hs, rock_s, (-th_hs, omega_hs, 0.0), (0.0, 0.0, 0.0));
        tl.push(
            t_hs + rock_s,
            Motion::Pivot {
                yaw: yaw[k + 1],
                axis_f: Vector3::y_axis(),
                theta,
                pivot_f: Vector3::zeros(),
                pivot_lab: hn,
            },
        );
        mid_start = t_hs + rock_s;
        t_ho = t_hs + if k + 2 < n { 0.38 * next_stride } else { 0.0 };
    }
    // Truth per stride.
    let mut strides = Vec::with_capacity(n.saturating_sub(1));
    for k in 0..n.saturating_sub(1) {
        let d = falls[k + 1].h - falls[k].h;
        let dir_k = d.y.atan2(d.x);
        let fpa = s * wrap_pi(dir_k - yaw[k]);
        let r0 = flat(falls[k].h, yaw[k]).point(&p.lever_f_m);
        let r1 = flat(falls[k + 1].h, yaw[k + 1]).point(&p.lever_f_m);
        let ds = r1 - r0;
        let fpa_s = s * wrap_pi(ds.y.atan2(ds.x) - yaw[k]);
        let turning = falls[k + 1].turning_in || wrap_pi(yaw[k + 1] - yaw[k]).abs() > 20f64.to_radians();
        strides.push(StrideTruth {
            t_start_s: mid[k],
            t_end_s: mid[k + 1],
            fpa_deg: fpa.to_degrees(),
            fpa_sensor_deg: fpa_s.to_degrees(),
            turning,
            condition: falls[k].cond,
            heel_start_m: falls[k].h,
            heel_end_m: falls[k + 1].h,
            length_m: (d.x * d.x + d.y * d.y).sqrt(),
        });
    }
    TrialPlan {
        name: name.to_string(),
        condition,
        kind: TrialKind::Walking,
        timeline: tl,
        t_end_s: t_end,
        heel_strikes_s: heel_strikes,
        strides,
        sync_lift_s: Some(t_lift),
    }
}

/// The trials of one participant's session, in the order they were recorded. `long_trial_s`: the length
/// of the thesis protocol's long mixed trial (`10MIN`), s (600 in the thesis; the last condition goes on
/// after the second switch).
pub fn session_plan(
    p: &Participant,
    seed: u64,
    protocol: Protocol,
    ten_minute: bool,
    t_lift: f64,
    variant: &LabVariant,
    long_trial_s: f64,
) -> Vec<TrialPlan> {
    let mut r = Rng::fork(seed, &[2, p.index as u64]);
    let mut out = Vec::new();
    let walk_s = long_trial_s - 10.0 - t_lift;
    let (static_s, cycles, passes, mixed) = match protocol {
        // The 10-minute trial: the whole file lasts about 600 s (walking ≈ 590 s after the sync).
        Protocol::Thesis => (8.0, 7, 8, WalkLength::Mixed { duration_s: walk_s, switch_s: (180.0, 210.0) }),
        Protocol::Short => (5.0, 3, 2, WalkLength::Mixed { duration_s: 70.0, switch_s: (20.0, 25.0) }),
    };
    out.push(static_trial(p, &mut r, static_s));
    out.push(dynamic_trial(p, &mut r, cycles, t_lift));
    for c in p.walking_order {
        let name = match c {
            Condition::Natural => "NW",
            Condition::ToeIn => "TI",
            _ => "TO",
        };
        let mut lr = Rng::fork(seed, &[6, p.index as u64, out.len() as u64]);
        out.push(walking_trial(p, &mut r, name, c, WalkLength::Passes(passes), t_lift, variant, &mut lr));
    }
    if ten_minute {
        let mut lr = Rng::fork(seed, &[6, p.index as u64, out.len() as u64]);
        out.push(walking_trial(p, &mut r, "10MIN", Condition::Mixed, mixed, t_lift, variant, &mut lr));
    }
    out
}
