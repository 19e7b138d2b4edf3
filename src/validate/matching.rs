//! Matching IMU strides to the optical reference, and the straight-line selection (thesis §8.1, §8.3.1).
//!
//! For IMU stride `k` (mid-stance to mid-stance, IMU clock) both ends are moved to the mocap clock with
//! the synchronisation offset. The stride start must fall inside a mocap foot-flat phase (this is the
//! check of §8.1 that the synchronisation and the 60 → 100 Hz conversion put the IMU index in a stance);
//! so must its end. The reference FPA is then measured at the **mocap** mid-stances of those two
//! phases: foot vector HEE → FMV at the first, walking vector HEE(first) → HEE(second), so the
//! reference does not depend on the IMU's timing.
//!
//! Every stride that is not used gets one or more reasons (see [`Exclusion`]); `excluded` in
//! `steps.csv` lists them joined by `;`.

use crate::estimate::{Stride, StrideFlag};
use crate::mocap::{self, FootTrack, MocapStance};
use crate::model::{LabSettings, Side};
use crate::params::Params;

/// Why a stride is not used in the statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Exclusion {
    /// The trial has no mocap file.
    NoMocap,
    /// The trial could not be synchronised.
    NoSync,
    /// The stride start (in mocap time) is not inside a mocap foot-flat phase.
    StartOutsideMocapStance,
    /// The stride end is not inside a mocap foot-flat phase.
    EndOutsideMocapStance,
    /// Start and end fall in the same mocap stance.
    SameMocapStance,
    /// A needed marker is missing (gap) at a mid-stance.
    MarkerGap,
    /// The heel moved less than 0.1 m (the sync lift, shuffling).
    NoDisplacement,
    /// A turning frame lies within the stride.
    Turning,
    /// The stride starts within `turn_pre_exclude_s` before a turning frame.
    BeforeTurn,
    /// The heel is outside the walkway limits at the start or end.
    OutsideWalkway,
    /// The optical FPA is outside `validation.fpa_range_deg`.
    OutOfRange,
    /// The estimator flagged the stride [`StrideFlag::AcrossGap`] by the one gap rule
    /// ([`crate::params::GapParams`]: more than `gaps.max_lost_s` lost within it, or a gap touching a
    /// sample its FPA is computed from): the strapdown bridged the gap with a guess. The thesis
    /// disregarded data points with gaps.
    ImuGap,
    /// The device marked samples within the stride invalid ([`StrideFlag::InvalidSamples`]).
    ImuInvalidSamples,
    /// The trial's synchronisation offset failed its check (`validation.sync_min_agreement`): the
    /// IMU mid-stances do not fall into the mocap stances (`sync::synchronise_checked`).
    SyncUnverified,
}

impl Exclusion {
    pub fn as_str(self) -> &'static str {
        match self {
            Exclusion::NoMocap => "no-mocap",
            Exclusion::NoSync => "no-sync",
            Exclusion::StartOutsideMocapStance => "start-outside-mocap-stance",
            Exclusion::EndOutsideMocapStance => "end-outside-mocap-stance",
            Exclusion::SameMocapStance => "same-mocap-stance",
            Exclusion::MarkerGap => "marker-gap",
            Exclusion::NoDisplacement => "no-displacement",
            Exclusion::Turning => "turning",
            Exclusion::BeforeTurn => "before-turn",
            Exclusion::OutsideWalkway => "outside-walkway",
            Exclusion::OutOfRange => "out-of-range",
            Exclusion::ImuGap => "imu-gap",
            Exclusion::ImuInvalidSamples => "imu-invalid-samples",
            Exclusion::SyncUnverified => "sync-unverified",
        }
    }
}

/// The exclusions the estimator's own stride flags give: [`Exclusion::ImuGap`] for
/// [`StrideFlag::AcrossGap`], [`Exclusion::ImuInvalidSamples`] for [`StrideFlag::InvalidSamples`]. Every
/// other flag (short, long, no-pdp, …) leaves the stride in the statistics, as the thesis kept them.
pub fn flag_exclusions(flags: &[StrideFlag]) -> Vec<Exclusion> {
    let mut ex = Vec::new();
    if flags.contains(&StrideFlag::AcrossGap) {
        ex.push(Exclusion::ImuGap);
    }
    if flags.contains(&StrideFlag::InvalidSamples) {
        ex.push(Exclusion::ImuInvalidSamples);
    }
    ex
}

/// Join reasons as `a;b` (empty = straight stride, used).
pub fn exclusions_to_string(e: &[Exclusion]) -> String {
    e.iter().map(|x| x.as_str()).collect::<Vec<_>>().join(";")
}

/// The optical side of one IMU stride.
#[derive(Debug, Clone, PartialEq)]
pub struct OpticalMatch {
    /// Stride start in the mocap clock, s.
    pub t_start_mocap_s: Option<f64>,
    /// Reference FPA, degrees, toe-out positive.
    pub fpa_optical_deg: Option<f64>,
    /// Mocap stance containing the stride start.
    pub start_stance: Option<MocapStance>,
    /// Mocap stance containing the stride end.
    pub end_stance: Option<MocapStance>,
    pub excluded: Vec<Exclusion>,
    /// With [`Exclusion::OutsideWalkway`]: the limit crossed, e.g. `y>1.50m` (lab axis, the session's
    /// `LabSettings` limit).
    pub walkway_limit: Option<String>,
}

impl OpticalMatch {
    /// No optical reference for this stride, for one reason.
    pub fn none(why: Exclusion) -> OpticalMatch {
        OpticalMatch {
            t_start_mocap_s: None,
            fpa_optical_deg: None,
            start_stance: None,
            end_stance: None,
            excluded: vec![why],
            walkway_limit: None,
        }
    }

    /// The reasons as written in `steps.csv` → `excluded`: `a;b`, the walkway exclusion naming the limit
    /// crossed (`outside-walkway(y>1.50m)`); empty for a straight stride.
    pub fn reasons(&self) -> String {
        self.excluded
            .iter()
            .map(|x| match (x, &self.walkway_limit) {
                (Exclusion::OutsideWalkway, Some(l)) => format!("{}({l})", x.as_str()),
                _ => x.as_str().to_string(),
            })
            .collect::<Vec<_>>()
            .join(";")
    }
}

/// Which walkway limit the heel position crosses (`None` inside): `y<-0.60m` or `y>1.50m`.
pub fn walkway_limit_crossed(heel_m: &nalgebra::Vector3<f64>, lab: &LabSettings) -> Option<String> {
    let axis = ["x", "y", "z"][lab.walkway_axis.min(2)];
    let c = heel_m[lab.walkway_axis.min(2)];
    if c < lab.walkway_min_m {
        Some(format!("{axis}<{:.2}m", lab.walkway_min_m))
    } else if c > lab.walkway_max_m {
        Some(format!("{axis}>{:.2}m", lab.walkway_max_m))
    } else {
        None
    }
}

/// Mocap-side context of one trial, computed once.
#[derive(Debug, Clone)]
pub struct MocapContext<'a> {
    pub track: &'a FootTrack,
    pub stances: &'a [MocapStance],
    pub turning: &'a [bool],
    pub lab: &'a LabSettings,
    pub side: Side,
    /// mocap time = IMU time + offset, s.
    pub offset_s: f64,
    /// The IMU's sample rate, Hz: a stride's lost packets are its duration × rate − its sample count.
    pub imu_rate_hz: f64,
}

/// Time lost to missing IMU packets within a stride, s: its duration minus its sample count over the rate
/// (samples keep their device timestamps, so a gap shows as time without samples).
pub fn lost_packets_s(s: &Stride, imu_rate_hz: f64) -> f64 {
    ((s.t_end_s - s.t_start_s) - (s.end - s.start) as f64 / imu_rate_hz).max(0.0)
}

fn stance_at(stances: &[MocapStance], frame: usize) -> Option<MocapStance> {
    let k = stances.partition_point(|s| s.start <= frame);
    (k > 0 && stances[k - 1].contains(frame)).then(|| stances[k - 1])
}

/// Match every stride of a trial to the optical reference and apply the straight-line selection.
pub fn match_strides(strides: &[Stride], ctx: &MocapContext<'_>, params: &Params) -> Vec<OpticalMatch> {
    let v = &params.validation;
    let n = ctx.track.len();
    let pre = (v.turn_pre_exclude_s * ctx.track.rate_hz).round() as usize;
    // next_turn[f] = first turning frame ≥ f
    let mut next_turn = vec![usize::MAX; n + 1];
    for f in (0..n).rev() {
        next_turn[f] = if ctx.turning.get(f).copied().unwrap_or(false) { f } else { next_turn[f + 1] };
    }
    strides
        .iter()
        .map(|s| {
            let mut ex = Vec::new();
            let t0 = s.t_start_s + ctx.offset_s;
            let t1 = s.t_end_s + ctx.offset_s;
            let f0 = ctx.track.frame_at(t0);
            let f1 = ctx.track.frame_at(t1);
            let st0 = f0.and_then(|f| stance_at(ctx.stances, f));
            let st1 = f1.and_then(|f| stance_at(ctx.stances, f));
            if st0.is_none() {
                ex.push(Exclusion::StartOutsideMocapStance);
            }
            if st1.is_none() {
                ex.push(Exclusion::EndOutsideMocapStance);
            }
            let mut fpa = None;
            let mut walkway = None;
            if let (Some(a), Some(b)) = (st0, st1) {
                if a == b {
                    ex.push(Exclusion::SameMocapStance);
                } else {
                    let (i, j) = (a.mid, b.mid);
                    let h0 = ctx.track.heel_m[i];
                    let h1 = ctx.track.heel_m[j];
                    match (h0, ctx.track.fmv_m[i], h1) {
                        (Some(h0), Some(_), Some(h1)) => {
                            fpa = mocap::reference_fpa_deg(ctx.track, i, j, ctx.side, 0.1);
                            if fpa.is_none() {
                                ex.push(Exclusion::NoDisplacement);
                            }
                            walkway =
                                walkway_limit_crossed(&h0, ctx.lab).or_else(|| walkway_limit_crossed(&h1, ctx.lab));
                            if walkway.is_some() {
                                ex.push(Exclusion::OutsideWalkway);
                            }
                        }
                        _ => ex.push(Exclusion::MarkerGap),
                    }
                    if ctx.turning[i.min(j)..=i.max(j)].iter().any(|&t| t) {
                        ex.push(Exclusion::Turning);
                    } else if next_turn[i] != usize::MAX && next_turn[i] <= i + pre {
                        ex.push(Exclusion::BeforeTurn);
                    }
                }
            }
            ex.extend(flag_exclusions(&s.flags));
            if let (Some(f), Some([lo, hi])) = (fpa, v.fpa_range_deg) {
                if f < lo || f > hi {
                    ex.push(Exclusion::OutOfRange);
                }
            }
            ex.sort();
            ex.dedup();
            OpticalMatch {
                t_start_mocap_s: Some(t0),
                fpa_optical_deg: fpa,
                start_stance: st0,
                end_stance: st1,
                excluded: ex,
                walkway_limit: walkway,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// A right foot standing at y = 0 m then at y = 1.2 m (100 Hz, 2 s), toes along +y: FPA 0°.
    fn two_stances() -> (FootTrack, Vec<MocapStance>) {
        let n = 200;
        let heel: Vec<Option<Vector3<f64>>> =
            (0..n).map(|f| Some(Vector3::new(0.1, if f < 100 { 0.0 } else { 1.2 }, 0.0))).collect();
        let fmv = heel.iter().map(|h| h.map(|h| h + Vector3::new(0.0, 0.2, 0.0))).collect();
        let track = FootTrack {
            rate_hz: 100.0,
            time_s: (0..n).map(|f| f as f64 / 100.0).collect(),
            heel_m: heel,
            fmv_m: fmv,
            cluster_m: vec![None; n],
        };
        let stances = vec![MocapStance { start: 20, end: 60, mid: 40 }, MocapStance { start: 140, end: 180, mid: 160 }];
        (track, stances)
    }

    fn stride(flags: Vec<StrideFlag>) -> Stride {
        Stride {
            index: 0,
            start: 24,
            end: 96,
            t_start_s: 0.4,
            t_end_s: 1.6,
            fpa_pdp_deg: Some(1.0),
            fpa_traj_deg: Some(1.0),
            pdp_sample: Some(80),
            pdp_acc_f_mps2: None,
            end_pos_f_m: Vector3::new(1.2, 0.0, 0.0),
            stride_length_m: 1.2,
            heading_l_deg: 90.0,
            flags,
        }
    }

    #[test]
    fn imu_gaps_and_invalid_samples_exclude_a_stride() {
        let (track, stances) = two_stances();
        let turning = vec![false; track.len()];
        let lab = LabSettings::fixed(-1.0, 2.0, 1);
        let ctx = MocapContext {
            track: &track,
            stances: &stances,
            turning: &turning,
            lab: &lab,
            side: Side::Right,
            offset_s: 0.0,
            imu_rate_hz: 60.0,
        };
        // 1.2 s at 60 Hz is 72 sample intervals; `lost` of them are missing. Whether a gap matters is the
        // estimator's rule (`estimate::gap_matters`, tested there): the flag decides here.
        let gap = |lost: usize, flags| Stride { end: 24 + 72 - lost, flags, ..stride(vec![]) };
        let strides = [
            stride(vec![]),
            gap(3, vec![StrideFlag::AcrossGap]),
            gap(2, vec![]),
            stride(vec![StrideFlag::InvalidSamples, StrideFlag::Short]),
        ];
        assert!((lost_packets_s(&strides[1], 60.0) - 0.05).abs() < 1e-9);
        let m = match_strides(&strides, &ctx, &Params::default());
        assert_eq!(m[0].reasons(), "", "the clean stride is straight and used");
        assert!(m[0].fpa_optical_deg.is_some_and(|f| f.abs() < 1e-9), "{:?}", m[0].fpa_optical_deg);
        assert_eq!(m[1].reasons(), "imu-gap", "flagged across-gap by the estimator");
        assert_eq!(m[2].reasons(), "", "a gap the estimator did not flag is tolerated");
        assert_eq!(m[3].reasons(), "imu-invalid-samples", "a short stride alone stays in");
        assert_eq!(m[1].fpa_optical_deg, m[0].fpa_optical_deg, "the optical side is still measured");
    }
}
