//! Walkway limits from the mocap heel path (`[lab] walkway = "auto"`), and the check that a session's
//! limits fit its lab.
//!
//! The thesis lab's limits (−0.6…1.5 m on y, §8.1) mark where its walkway's turns begin. Another lab's
//! walkway lies elsewhere, so those numbers would drop its straight strides as `outside-walkway`. The
//! automatic limits put the ends where the heel path turns: the walking axis is the lab axis (x or y)
//! along which the heel moves furthest; every run of turning frames (`mocap::turning_frames`) is one
//! turn, at the low or the high end of the path (its median position against the middle of the heel
//! range); the limit at an end is the outermost over that end's turns of the innermost heel position at
//! a mocap mid-stance inside the turn (the stance where the turn begins; the turn window reaches into the
//! swing before it, so the innermost heel position of all turning frames would lie a stride inside). An
//! end without turns gets no limit (±∞): the turn criterion still applies.

use crate::mocap::{FootTrack, MocapStance};
use crate::model::LabSettings;

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

/// The walking axis (0 = x, 1 = y) of a heel path: the one with the larger 5–95 % range of the heel
/// positions seen. `None` without heel positions.
pub fn walking_axis(track: &FootTrack) -> Option<usize> {
    let range = |k: usize| {
        let mut c: Vec<f64> = track.heel_m.iter().flatten().map(|h| h[k]).collect();
        if c.len() < 2 {
            return None;
        }
        c.sort_by(|a, b| a.total_cmp(b));
        let q = |p: f64| c[((c.len() - 1) as f64 * p).round() as usize];
        Some(q(0.95) - q(0.05))
    };
    match (range(0)?, range(1)?) {
        (x, y) if x > y => Some(0),
        _ => Some(1),
    }
}

/// The automatic walkway limits of one trial (see the module doc): `walkway_auto = true`, the axis the
/// heel path runs along, ±∞ at an end without turns (and both when no heel is seen).
pub fn auto_limits(track: &FootTrack, turning: &[bool], stances: &[MocapStance]) -> LabSettings {
    let mut out = LabSettings::auto();
    let Some(axis) = walking_axis(track) else { return out };
    out.walkway_axis = axis;
    let c: Vec<Option<f64>> = track.heel_m.iter().map(|h| h.map(|h| h[axis])).collect();
    let (lo, hi) = c.iter().flatten().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    if lo >= hi {
        return out;
    }
    let middle = 0.5 * (lo + hi);
    let (mut low_ends, mut high_ends) = (Vec::new(), Vec::new());
    let mut f = 0;
    let n = turning.len().min(c.len());
    while f < n {
        if !turning[f] {
            f += 1;
            continue;
        }
        let start = f;
        while f < n && turning[f] {
            f += 1;
        }
        let mut run: Vec<f64> = c[start..f].iter().flatten().copied().collect();
        let at_stances: Vec<f64> =
            stances.iter().filter(|s| (start..f).contains(&s.mid)).filter_map(|s| c[s.mid]).collect();
        let inner = if at_stances.is_empty() { &run } else { &at_stances };
        let (Some(inner_lo), Some(inner_hi)) = (
            inner.iter().copied().fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x)))),
            inner.iter().copied().fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.min(x)))),
        ) else {
            continue;
        };
        let Some(centre) = median(&mut run) else { continue };
        if centre < middle {
            low_ends.push(inner_lo);
        } else {
            high_ends.push(inner_hi);
        }
    }
    // The turn that began furthest out sets the limit at each end: a stride inside it that the turn
    // criterion keeps is kept (the median turn start excluded 70–100 % of the straight strides of some
    // simulated thesis trials, whose passes hold two straight strides), and a spurious turning run
    // inside the walkway cannot narrow it.
    if let Some(m) = low_ends.iter().copied().reduce(f64::min) {
        out.walkway_min_m = m;
    }
    if let Some(m) = high_ends.iter().copied().reduce(f64::max) {
        out.walkway_max_m = m;
    }
    if out.walkway_min_m >= out.walkway_max_m {
        // turns everywhere (a track of turns only): no limits rather than an empty walkway
        out.walkway_min_m = f64::NEG_INFINITY;
        out.walkway_max_m = f64::INFINITY;
    }
    out
}

/// The limits a trial is matched with: the session's fixed ones, or, with `walkway = "auto"`, the
/// trial's [`auto_limits`].
pub fn resolve(lab: &LabSettings, track: &FootTrack, turning: &[bool], stances: &[MocapStance]) -> LabSettings {
    if lab.walkway_auto {
        auto_limits(track, turning, stances)
    } else {
        *lab
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// A heel going back and forth along `axis` between `a` and `b` (m), turning at both ends for
    /// 1 s; 100 Hz.
    fn back_and_forth(axis: usize, a: f64, b: f64, passes: usize) -> (FootTrack, Vec<bool>) {
        let rate = 100.0;
        let pass_s = 4.0;
        let turn_s = 1.0;
        let mut heel = Vec::new();
        let mut turning = Vec::new();
        for p in 0..passes {
            let (from, to) = if p % 2 == 0 { (a, b) } else { (b, a) };
            for i in 0..(pass_s * rate) as usize {
                let c = from + (to - from) * i as f64 / (pass_s * rate);
                let mut v = Vector3::new(0.5, 0.5, 0.0);
                v[axis] = c;
                heel.push(Some(v));
                // the last 0.5 s before the end counts as turning (the window centred on it)
                turning.push(p > 0 && i < 50 || i as f64 >= (pass_s - 0.5) * rate);
            }
            if p + 1 < passes {
                for _ in 0..(turn_s * rate) as usize {
                    let mut v = Vector3::new(0.5, 0.5, 0.0);
                    v[axis] = to + if to > from { 0.3 } else { -0.3 };
                    heel.push(Some(v));
                    turning.push(true);
                }
            }
        }
        let n = heel.len();
        let track = FootTrack {
            rate_hz: rate,
            time_s: (0..n).map(|f| f as f64 / rate).collect(),
            fmv_m: heel.clone(),
            heel_m: heel,
            cluster_m: vec![None; n],
        };
        (track, turning)
    }

    /// The limits land where the turns begin, on the right axis, wherever the walkway lies.
    #[test]
    fn auto_limits_follow_the_turns() {
        for (axis, a, b) in [(1, 3.0, 9.0), (0, -12.0, -4.0), (1, -0.5, 4.0)] {
            let (track, turning) = back_and_forth(axis, a, b, 6);
            let lab = auto_limits(&track, &turning, &[]);
            assert!(lab.walkway_auto);
            assert_eq!(lab.walkway_axis, axis);
            // the heel at 0.5 s before the end of a 4 s pass: 1/8 of the pass length inside the end
            let inset = (b - a) / 8.0;
            // tolerance: one frame of heel motion (pass length / 400 frames)
            let tol = (b - a) / 400.0 + 1e-9;
            assert!(
                (lab.walkway_min_m - (a + inset)).abs() <= tol,
                "{axis}: min {} vs {}",
                lab.walkway_min_m,
                a + inset
            );
            assert!(
                (lab.walkway_max_m - (b - inset)).abs() <= tol,
                "{axis}: max {} vs {}",
                lab.walkway_max_m,
                b - inset
            );
        }
    }

    /// One pass without a turn: no limits (the turn criterion alone), never an empty walkway.
    #[test]
    fn no_turns_no_limits() {
        let (track, _) = back_and_forth(1, 0.0, 5.0, 1);
        let lab = auto_limits(&track, &vec![false; track.len()], &[]);
        assert_eq!((lab.walkway_min_m, lab.walkway_max_m), (f64::NEG_INFINITY, f64::INFINITY));
        let fixed = LabSettings::fixed(0.0, 1.0, 0);
        assert_eq!(resolve(&fixed, &track, &[], &[]), fixed, "fixed limits are kept");
    }
}
