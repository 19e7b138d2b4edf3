//! FPA from optical markers (thesis §8.1, §8.3.1): filtered trajectories, the virtual FMV marker,
//! mocap mid-stance, reference FPA per stride, turn detection.

use crate::io::text::median_in_place;
use crate::model::{MarkerTrajectory, MocapRecording};
use nalgebra::Vector3;

/// FMV weights `(a, b)` of eq. 8.1 from a marker placed between the metatarsal heads (static trial):
/// the FMM marker projected on the FM1→FM5 line at fraction `t` gives `a = t`, `b = 1 − t`, so that
/// `FMV = (a·FM5 + b·FM1)/(a + b)` lies where FMM does along the line. Inputs in any common unit.
pub fn fmv_weights(fm1: &Vector3<f64>, fm5: &Vector3<f64>, fmm: &Vector3<f64>) -> (f64, f64) {
    let d = fm5 - fm1;
    let t = if d.norm_squared() > 0.0 { ((fmm - fm1).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.5 };
    (t, 1.0 - t)
}

/// The virtual FMV marker, eq. 8.1.
pub fn fmv(fm1: &Vector3<f64>, fm5: &Vector3<f64>, a: f64, b: f64) -> Vector3<f64> {
    (fm5 * a + fm1 * b) / (a + b)
}

/// Mean position of a marker over the frames where it is seen, m (static trials).
pub fn mean_position(m: &MarkerTrajectory) -> Option<Vector3<f64>> {
    let mut s = Vector3::zeros();
    let mut c = 0usize;
    for p in m.positions_m.iter().flatten() {
        s += p;
        c += 1;
    }
    (c > 0).then(|| s / c as f64)
}

/// Mean position of the named marker in a recording, or a message naming what is missing.
pub fn mean_marker(rec: &MocapRecording, name: &str) -> Result<Vector3<f64>, String> {
    let m = rec.marker(name).ok_or_else(|| {
        format!(
            "{}: no marker `{name}` (markers: {})",
            rec.source.path.display(),
            rec.markers.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ")
        )
    })?;
    mean_position(m).ok_or_else(|| format!("{}: marker `{name}` is never seen", rec.source.path.display()))
}

use crate::model::{LabSettings, MarkerNames, Side};
use crate::params::Params;
use crate::signal::filter;

/// A marker recording low-pass filtered marker by marker (thesis §8.1): zero-phase Butterworth of
/// `validation.butterworth_order` at `validation.lowpass_cutoff_hz`, each run between gaps separately;
/// gaps up to `validation.max_gap_fill_s` are filled linearly first, longer gaps stay gaps.
///
/// With an invalid cut-off (≥ half the frame rate) the markers are returned unfiltered.
pub fn filter_recording(rec: &MocapRecording, params: &Params) -> MocapRecording {
    filter_markers(rec, params, |_| true)
}

/// As [`filter_recording`], keeping only the markers for which `keep(name)` is true.
pub fn filter_markers(rec: &MocapRecording, params: &Params, keep: impl Fn(&str) -> bool) -> MocapRecording {
    let v = &params.validation;
    let tf = filter::butter_lowpass(v.butterworth_order, v.lowpass_cutoff_hz, rec.rate_hz);
    let max_fill = (v.max_gap_fill_s * rec.rate_hz).round().max(0.0) as usize;
    let kept = rec.markers.iter().filter(|m| keep(&m.name));
    let markers = match &tf {
        // No valid filter at this rate (cut-off at or above Nyquist): the markers unfiltered.
        None => kept.cloned().collect(),
        Some(tf) => kept
            .map(|m| {
                let axis = |k: usize| -> Vec<Option<f64>> {
                    let x: Vec<Option<f64>> = m.positions_m.iter().map(|p| p.map(|p| p[k])).collect();
                    filter::filtfilt_gappy(tf, &x, max_fill)
                };
                let (x, y, z) = (axis(0), axis(1), axis(2));
                let positions_m = x
                    .into_iter()
                    .zip(y)
                    .zip(z)
                    .map(|((x, y), z)| match (x, y, z) {
                        (Some(x), Some(y), Some(z)) => Some(Vector3::new(x, y, z)),
                        _ => None,
                    })
                    .collect();
                MarkerTrajectory { name: m.name.clone(), positions_m }
            })
            .collect(),
    };
    MocapRecording {
        source: rec.source.clone(),
        rate_hz: rec.rate_hz,
        time_s: rec.time_s.clone(),
        markers,
        events: rec.events.clone(),
        metadata: rec.metadata.clone(),
    }
}

/// FMV weights `(a, b)` from a static mocap trial: from the `between_metatarsals` marker when the
/// manifest names one and it is seen, else `(0.5, 0.5)` (the midpoint of FM1 and FM5).
pub fn fmv_weights_from_static(rec: &MocapRecording, names: &MarkerNames) -> Result<(f64, f64), String> {
    let fm1 = names.first_metatarsal.as_deref().ok_or("manifest has no markers.first_metatarsal")?;
    let fm5 = names.fifth_metatarsal.as_deref().ok_or("manifest has no markers.fifth_metatarsal")?;
    let (p1, p5) = (mean_marker(rec, fm1)?, mean_marker(rec, fm5)?);
    match names.between_metatarsals.as_deref() {
        Some(n) => Ok(fmv_weights(&p1, &p5, &mean_marker(rec, n)?)),
        None => Ok((0.5, 0.5)),
    }
}

/// The foot markers of one (filtered) walking trial, per frame, lab frame, m; `None` where not seen.
#[derive(Debug, Clone, Default)]
pub struct FootTrack {
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// s since the first frame.
    pub time_s: Vec<f64>,
    pub heel_m: Vec<Option<Vector3<f64>>>,
    /// Virtual FMV marker (eq. 8.1).
    pub fmv_m: Vec<Option<Vector3<f64>>>,
    /// Centroid of the sensor-cluster markers when all are seen (`None` if the trial has none).
    pub cluster_m: Vec<Option<Vector3<f64>>>,
}

impl FootTrack {
    pub fn len(&self) -> usize {
        self.time_s.len()
    }
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
    /// Frame nearest to time `t_s` (s since the first frame), `None` outside the recording.
    pub fn frame_at(&self, t_s: f64) -> Option<usize> {
        if self.is_empty() || !t_s.is_finite() {
            return None;
        }
        let f = (t_s * self.rate_hz).round();
        (f >= 0.0 && (f as usize) < self.len()).then_some(f as usize)
    }
    /// Foot centre per frame: the sensor-cluster centroid where seen (closest to the IMU), else the
    /// midpoint of HEE and FMV.
    pub fn centre_m(&self) -> Vec<Option<Vector3<f64>>> {
        (0..self.len())
            .map(|i| {
                self.cluster_m.get(i).copied().flatten().or_else(|| match (self.heel_m[i], self.fmv_m[i]) {
                    (Some(h), Some(f)) => Some((h + f) / 2.0),
                    _ => None,
                })
            })
            .collect()
    }
    /// Horizontal foot yaw (HEE → FMV) per frame, radians from the lab x axis, unwrapped over the
    /// frames where it is defined.
    pub fn yaw_rad(&self) -> Vec<Option<f64>> {
        let mut out = Vec::with_capacity(self.len());
        let mut prev: Option<f64> = None;
        for i in 0..self.len() {
            let y = match (self.heel_m[i], self.fmv_m[i]) {
                (Some(h), Some(f)) => {
                    let d = f - h;
                    if d.x.hypot(d.y) > 1e-3 {
                        Some(d.y.atan2(d.x))
                    } else {
                        None
                    }
                }
                _ => None,
            };
            let y = y.map(|mut y| {
                if let Some(p) = prev {
                    while y - p > std::f64::consts::PI {
                        y -= 2.0 * std::f64::consts::PI;
                    }
                    while y - p < -std::f64::consts::PI {
                        y += 2.0 * std::f64::consts::PI;
                    }
                }
                prev = Some(y);
                y
            });
            out.push(y);
        }
        out
    }
}

/// Build the foot track of a trial from its (already filtered) recording.
///
/// The foot's front point is the virtual FMV marker (eq. 8.1) from `first_metatarsal` and
/// `fifth_metatarsal`. A lab without both metatarsal markers but with a `toe` marker (gaitmap: heel =
/// `FCC`, toe = `TOE`, only FM5) uses the toe marker instead: the foot vector is then heel → toe, the
/// foot's long axis as the heel–toe line, and `fmv_m` holds the toe positions.
pub fn foot_track(rec: &MocapRecording, names: &MarkerNames, fmv_ab: (f64, f64)) -> Result<FootTrack, String> {
    let need = |name: &str| -> Result<&MarkerTrajectory, String> {
        rec.marker(name).ok_or_else(|| {
            format!(
                "{}: no marker `{name}` (markers: {})",
                rec.source.path.display(),
                rec.markers.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ")
            )
        })
    };
    let heel = need(&names.heel)?;
    let n = rec.len();
    let at = |m: &MarkerTrajectory, i: usize| m.positions_m.get(i).copied().flatten();
    let fmv_m = match (&names.first_metatarsal, &names.fifth_metatarsal, &names.toe) {
        (Some(_), Some(_), _) | (_, _, None) => {
            let fm1 = need(names.first_metatarsal.as_deref().ok_or("manifest has no markers.first_metatarsal")?)?;
            let fm5 = need(names.fifth_metatarsal.as_deref().ok_or("manifest has no markers.fifth_metatarsal")?)?;
            (0..n)
                .map(|i| match (at(fm1, i), at(fm5, i)) {
                    (Some(a), Some(b)) => Some(fmv(&a, &b, fmv_ab.0, fmv_ab.1)),
                    _ => None,
                })
                .collect()
        }
        (_, _, Some(toe)) => {
            let toe = need(toe)?;
            (0..n).map(|i| at(toe, i)).collect()
        }
    };
    let cluster: Vec<&MarkerTrajectory> = names.sensor_cluster.keys().filter_map(|k| rec.marker(k)).collect();
    let cluster_m = if cluster.len() >= 3 && cluster.len() == names.sensor_cluster.len() {
        (0..n)
            .map(|i| {
                let pts: Option<Vec<Vector3<f64>>> = cluster.iter().map(|m| at(m, i)).collect();
                pts.map(|p| p.iter().sum::<Vector3<f64>>() / p.len() as f64)
            })
            .collect()
    } else {
        vec![None; n]
    };
    Ok(FootTrack {
        rate_hz: rec.rate_hz,
        time_s: rec.time_s.clone(),
        heel_m: (0..n).map(|i| at(heel, i)).collect(),
        fmv_m,
        cluster_m,
    })
}

/// Speed per frame by central differences, m/s (`None` where a neighbour is missing).
pub fn speed_mps(p: &[Option<Vector3<f64>>], rate_hz: f64) -> Vec<Option<f64>> {
    let n = p.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.checked_sub(1).and_then(|k| p[k]), p.get(i + 1).copied().flatten());
            match (a, b, p[i]) {
                (Some(a), Some(b), _) => Some((b - a).norm() * rate_hz / 2.0),
                (None, Some(b), Some(c)) => Some((b - c).norm() * rate_hz),
                (Some(a), None, Some(c)) => Some((c - a).norm() * rate_hz),
                _ => None,
            }
        })
        .collect()
}

/// Acceleration norm per frame by central second differences, m/s² (`None` where a neighbour is missing).
pub fn acceleration_norm_mps2(p: &[Option<Vector3<f64>>], rate_hz: f64) -> Vec<Option<f64>> {
    let n = p.len();
    (0..n)
        .map(|i| {
            if i == 0 || i + 1 >= n {
                return None;
            }
            match (p[i - 1], p[i], p[i + 1]) {
                (Some(a), Some(b), Some(c)) => Some((a - 2.0 * b + c).norm() * rate_hz * rate_hz),
                _ => None,
            }
        })
        .collect()
}

/// A foot-flat phase seen by mocap, frames inclusive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MocapStance {
    pub start: usize,
    pub end: usize,
    /// Midpoint frame: where the reference FPA is measured.
    pub mid: usize,
}

impl MocapStance {
    pub fn contains(&self, frame: usize) -> bool {
        frame >= self.start && frame <= self.end
    }
}

/// Mocap mid-stance (the choice documented in `docs/validation.md`): frames where both the heel and the
/// FMV marker move slower than `validation.mocap_stance_speed_mps`, in runs of at least
/// `validation.mocap_stance_min_s`. That is the foot-flat phase, which contains the IMU's zero-velocity
/// mid-stance; its midpoint is the reference mid-stance.
pub fn mocap_stances(track: &FootTrack, params: &Params) -> Vec<MocapStance> {
    let v = &params.validation;
    let hs = speed_mps(&track.heel_m, track.rate_hz);
    let fs = speed_mps(&track.fmv_m, track.rate_hz);
    let thr = v.mocap_stance_speed_mps;
    let still: Vec<bool> =
        hs.iter().zip(&fs).map(|(a, b)| matches!((a, b), (Some(a), Some(b)) if *a < thr && *b < thr)).collect();
    let min_len = ((v.mocap_stance_min_s * track.rate_hz).round() as usize).max(1);
    let mut out = Vec::new();
    let mut i = 0;
    while i < still.len() {
        if !still[i] {
            i += 1;
            continue;
        }
        let s = i;
        while i < still.len() && still[i] {
            i += 1;
        }
        if i - s >= min_len {
            out.push(MocapStance { start: s, end: i - 1, mid: (s + i - 1) / 2 });
        }
    }
    out
}

/// Velocity per frame by central differences, lab frame, m/s (`None` where a neighbour is missing).
pub fn velocity_mps(p: &[Option<Vector3<f64>>], rate_hz: f64) -> Vec<Option<Vector3<f64>>> {
    let n = p.len();
    (0..n)
        .map(|i| match (i.checked_sub(1).and_then(|k| p[k]), p[i], p.get(i + 1).copied().flatten()) {
            (Some(a), _, Some(b)) => Some((b - a) * rate_hz / 2.0),
            (None, Some(c), Some(b)) => Some((b - c) * rate_hz),
            (Some(a), Some(c), None) => Some((c - a) * rate_hz),
            _ => None,
        })
        .collect()
}

/// Share of a heel's frames, lowest first, taken as "on the ground" for the first belt estimate.
const GROUND_SHARE: f64 = 0.3;

/// The belt velocity of a treadmill recording, lab frame, horizontal (z = 0), m/s: how a foot standing on the
/// belt moves. Over ground a standing foot does not move; on a treadmill it moves with the belt, so the
/// stances of [`mocap_stances`] (a still heel) are never found and the heel-to-heel stride vector is about
/// zero.
///
/// The estimate: the median horizontal heel velocity over the frames where the heel is in the lowest 30 % of
/// its heights (the foot on the ground), then twice the mean horizontal velocity of heel and FMV over the
/// foot-flat phases [`mocap_stances`] finds in the belt frame ([`in_belt_frame`]) with the estimate so far.
/// `None` (overground) when the first estimate is slower than `validation.treadmill_min_belt_speed_mps`, or
/// when `validation.treadmill_detection` is off.
pub fn treadmill_belt_velocity_mps(track: &FootTrack, params: &Params) -> Option<Vector3<f64>> {
    let v = &params.validation;
    if !v.treadmill_detection {
        return None;
    }
    let vel = velocity_mps(&track.heel_m, track.rate_hz);
    let mut heights: Vec<(f64, Vector3<f64>)> =
        track.heel_m.iter().zip(&vel).filter_map(|(p, v)| Some((p.as_ref()?.z, (*v)?))).collect();
    if heights.len() < 10 {
        return None;
    }
    heights.sort_by(|a, b| a.0.total_cmp(&b.0));
    let low = &heights[..((heights.len() as f64 * GROUND_SHARE).ceil() as usize).max(1)];
    let mut belt = Vector3::new(
        median_in_place(&mut low.iter().map(|x| x.1.x).collect::<Vec<_>>())?,
        median_in_place(&mut low.iter().map(|x| x.1.y).collect::<Vec<_>>())?,
        0.0,
    );
    if belt.norm() < v.treadmill_min_belt_speed_mps {
        return None;
    }
    let fvel = velocity_mps(&track.fmv_m, track.rate_hz);
    for _ in 0..2 {
        let stances = mocap_stances(&in_belt_frame(track, &belt), params);
        let (mut sum, mut n) = (Vector3::zeros(), 0usize);
        for st in &stances {
            for k in st.start..=st.end {
                if let (Some(a), Some(b)) = (vel[k], fvel[k]) {
                    sum += a + b;
                    n += 2;
                }
            }
        }
        if n == 0 {
            break;
        }
        belt = Vector3::new(sum.x / n as f64, sum.y / n as f64, 0.0);
    }
    Some(belt)
}

/// The track seen from a treadmill belt moving at `belt_velocity_mps` (lab frame, m/s): every position minus
/// belt velocity × time. In it a foot standing on the belt is still and a stride's heel-to-heel vector is the
/// step over the belt, so the overground definitions ([`mocap_stances`], [`reference_fpa_deg`], the turns)
/// apply unchanged, and the positions are what an IMU on the foot integrates (it cannot tell a uniformly
/// moving belt from still ground).
pub fn in_belt_frame(track: &FootTrack, belt_velocity_mps: &Vector3<f64>) -> FootTrack {
    let shift = |p: &[Option<Vector3<f64>>]| -> Vec<Option<Vector3<f64>>> {
        p.iter().zip(&track.time_s).map(|(p, t)| p.map(|p| p - belt_velocity_mps * *t)).collect()
    };
    FootTrack {
        rate_hz: track.rate_hz,
        time_s: track.time_s.clone(),
        heel_m: shift(&track.heel_m),
        fmv_m: shift(&track.fmv_m),
        cluster_m: shift(&track.cluster_m),
    }
}

/// A belt velocity in words: `1.09 m/s along −y`, or `1.05 m/s at 12° from +x` off the lab axes.
pub fn describe_belt(belt_velocity_mps: &Vector3<f64>) -> String {
    let (x, y) = (belt_velocity_mps.x, belt_velocity_mps.y);
    let speed = x.hypot(y);
    let ang = y.atan2(x).to_degrees();
    let axis = [(0.0, "+x"), (90.0, "+y"), (180.0, "−x"), (-180.0, "−x"), (-90.0, "−y")]
        .iter()
        .find(|(a, _)| (ang - a).abs() <= 5.0)
        .map(|(_, n)| format!("along {n}"));
    format!("{speed:.2} m/s {}", axis.unwrap_or_else(|| format!("at {ang:.0}° from +x")))
}

/// Reference FPA (thesis §8.3.1), degrees, toe-out positive for both feet: the angle between the foot
/// vector HEE → FMV at frame `i` and the walking vector HEE(i) → HEE(j), both projected on the horizontal
/// plane. `None` when a marker is missing or the heel moved less than `min_step_m`.
pub fn reference_fpa_deg(track: &FootTrack, i: usize, j: usize, side: Side, min_step_m: f64) -> Option<f64> {
    let h0 = track.heel_m.get(i).copied().flatten()?;
    let f0 = track.fmv_m.get(i).copied().flatten()?;
    let h1 = track.heel_m.get(j).copied().flatten()?;
    Some(fpa_from_vectors_deg(&(f0 - h0), &(h1 - h0), side)).filter(|_| (h1 - h0).xy().norm() >= min_step_m)
}

/// FPA from a foot vector and a walking vector (lab frame, z up), degrees, toe-out positive:
/// `side.sign() · atan2((f × w)_z, f · w)` with both vectors horizontal.
pub fn fpa_from_vectors_deg(foot: &Vector3<f64>, walk: &Vector3<f64>, side: Side) -> f64 {
    let (f, w) = (foot.xy(), walk.xy());
    let cross = f.x * w.y - f.y * w.x;
    side.sign() * cross.atan2(f.dot(&w)).to_degrees()
}

/// Turning frames (thesis §8.1): frame `t` turns when the foot yaw spans more than
/// `validation.turn_yaw_change_deg` within the window of `validation.turn_window_s` centred on `t`.
/// Frames without a yaw are not turning.
pub fn turning_frames(track: &FootTrack, params: &Params) -> Vec<bool> {
    let v = &params.validation;
    let yaw = track.yaw_rad();
    let n = yaw.len();
    let half = ((v.turn_window_s * track.rate_hz / 2.0).round() as usize).max(1);
    let thr = v.turn_yaw_change_deg.to_radians();
    // Sliding min/max with monotone deques over defined samples.
    use std::collections::VecDeque;
    let mut out = vec![false; n];
    let (mut qmin, mut qmax): (VecDeque<usize>, VecDeque<usize>) = (VecDeque::new(), VecDeque::new());
    let mut hi = 0usize; // next frame to add
    for (t, o) in out.iter_mut().enumerate() {
        let lo = t.saturating_sub(half);
        let top = (t + half).min(n - 1);
        while hi <= top {
            if let Some(y) = yaw[hi] {
                while qmin.back().is_some_and(|&k| yaw[k].unwrap_or(f64::INFINITY) >= y) {
                    qmin.pop_back();
                }
                qmin.push_back(hi);
                while qmax.back().is_some_and(|&k| yaw[k].unwrap_or(f64::NEG_INFINITY) <= y) {
                    qmax.pop_back();
                }
                qmax.push_back(hi);
            }
            hi += 1;
        }
        while qmin.front().is_some_and(|&k| k < lo) {
            qmin.pop_front();
        }
        while qmax.front().is_some_and(|&k| k < lo) {
            qmax.pop_front();
        }
        if yaw[t].is_some() {
            if let (Some(&a), Some(&b)) = (qmin.front(), qmax.front()) {
                if let (Some(mn), Some(mx)) = (yaw[a], yaw[b]) {
                    *o = mx - mn > thr;
                }
            }
        }
    }
    out
}

/// Is the heel inside the walkway limits (thesis: −0.6…1.5 m on the lab y axis)?
pub fn inside_walkway(heel_m: &Vector3<f64>, lab: &LabSettings) -> bool {
    let c = heel_m[lab.walkway_axis.min(2)];
    c >= lab.walkway_min_m && c <= lab.walkway_max_m
}

/// One stride of a mocap-only analysis (`fpalab mocap`): from the mid-stance of one foot-flat phase of a foot
/// to the next one of the same foot.
#[derive(Debug, Clone, PartialEq)]
pub struct OpticalStride {
    pub index: usize,
    /// Mid-stance frames (0-based, of the recording) where the stride starts and ends.
    pub start_frame: usize,
    pub end_frame: usize,
    /// Times of those frames, s since the first frame.
    pub t_start_s: f64,
    pub t_end_s: f64,
    /// Reference FPA (thesis §8.3.1, [`reference_fpa_deg`]): foot vector at the start mid-stance against the
    /// heel-to-heel stride vector, degrees, toe-out positive. `None`: a marker missing, or no displacement.
    pub fpa_deg: Option<f64>,
    /// The same foot vector against the lab progression axis (the lab axis, with its sign, closest to the
    /// recording's overall walking direction), degrees, toe-out positive: the definition Vicon's Plug-in Gait
    /// uses (with its own foot vector). `fpa_lab_axis_deg − fpa_deg` is how far the stride's direction deviates
    /// from that axis.
    pub fpa_lab_axis_deg: Option<f64>,
    /// Horizontal heel displacement over the stride, m.
    pub length_m: Option<f64>,
    /// Why the stride is left out of a straight-walking summary (`turning`, `before-turn`, `outside-walkway`,
    /// `marker-gap`, `no-displacement`); empty for a straight stride.
    pub excluded: Vec<&'static str>,
}

/// The lab's progression axis: the horizontal lab axis (±x or ±y) closest to the overall heel displacement
/// of the track (first to last seen heel position), as a unit vector; `None` without two heel positions
/// or when they coincide.
pub fn lab_progression_axis(track: &FootTrack) -> Option<Vector3<f64>> {
    let first = track.heel_m.iter().flatten().next()?;
    let last = track.heel_m.iter().rev().flatten().next()?;
    let d = last - first;
    if d.xy().norm() < 1e-3 {
        return None;
    }
    Some(if d.x.abs() >= d.y.abs() {
        Vector3::new(d.x.signum(), 0.0, 0.0)
    } else {
        Vector3::new(0.0, d.y.signum(), 0.0)
    })
}

/// Every stride of one foot from its markers alone: consecutive mocap stances ([`mocap_stances`]) of the
/// filtered `track`, the reference FPA ([`reference_fpa_deg`], strides shorter than 0.1 m have none), the
/// angle against the lab progression axis, and the exclusions `validate` applies (turning frames
/// ([`turning_frames`]) within the stride, a turn within `validation.turn_pre_exclude_s` after its start, a
/// heel outside `lab`'s walkway when `lab` is given).
pub fn optical_strides(
    track: &FootTrack,
    side: Side,
    lab: Option<&LabSettings>,
    params: &Params,
) -> Vec<OpticalStride> {
    let stances = mocap_stances(track, params);
    let turning = turning_frames(track, params);
    let axis = lab_progression_axis(track);
    let n = track.len();
    let pre = (params.validation.turn_pre_exclude_s * track.rate_hz).round() as usize;
    let mut out = Vec::new();
    for (k, w) in stances.windows(2).enumerate() {
        let (i, j) = (w[0].mid, w[1].mid);
        let mut excluded = Vec::new();
        let (h0, f0, h1) = (track.heel_m[i], track.fmv_m[i], track.heel_m[j]);
        let fpa = reference_fpa_deg(track, i, j, side, 0.1);
        let fpa_lab = match (h0, f0, axis) {
            (Some(h), Some(f), Some(a)) => Some(fpa_from_vectors_deg(&(f - h), &a, side)),
            _ => None,
        };
        match (h0, f0, h1) {
            (Some(a), Some(_), Some(b)) => {
                if fpa.is_none() {
                    excluded.push("no-displacement");
                }
                if let Some(l) = lab {
                    if !inside_walkway(&a, l) || !inside_walkway(&b, l) {
                        excluded.push("outside-walkway");
                    }
                }
            }
            _ => excluded.push("marker-gap"),
        }
        if turning[i..=j].iter().any(|&t| t) {
            excluded.push("turning");
        } else if turning[i..(i + pre + 1).min(n)].iter().any(|&t| t) {
            excluded.push("before-turn");
        }
        out.push(OpticalStride {
            index: k,
            start_frame: i,
            end_frame: j,
            t_start_s: track.time_s[i],
            t_end_s: track.time_s[j],
            fpa_deg: fpa,
            fpa_lab_axis_deg: fpa_lab,
            length_m: h0.zip(h1).map(|(a, b)| (b - a).xy().norm()),
            excluded,
        });
    }
    out
}

/// Vicon Plug-in Gait's foot progression angle of one foot, per frame, as the C3D stores it: the point
/// `LFootProgressAngles` / `RFootProgressAngles` (also with Nexus's `V` suffix), its Z component in degrees
/// (PiG: the foot's long axis against the lab's direction of progression, internal rotation positive, so
/// toe-out is negative). Returns the point's name and the values, in the file's angle unit (the reader's
/// length scaling undone with `metadata["point_unit_m"]`); `None` when the file has no such point.
pub fn pig_foot_progression_deg(rec: &MocapRecording, side: Side) -> Option<(String, Vec<Option<f64>>)> {
    let s = if side == Side::Left { "L" } else { "R" };
    let m = [format!("{s}FootProgressAngles"), format!("{s}FootProgressAnglesV")].iter().find_map(|n| rec.marker(n))?;
    let unit_m: f64 = rec.metadata.get("point_unit_m").and_then(|v| v.parse().ok()).unwrap_or(1e-3);
    Some((m.name.clone(), m.positions_m.iter().map(|p| p.map(|p| p.z / unit_m)).collect()))
}
