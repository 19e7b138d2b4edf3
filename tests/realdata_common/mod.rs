//! Shared helpers of the real-data tests (`tests/realdata_*.rs`): the marker FPA per stride of the
//! gaitmap example, matching fpalab's strides to marker strides, and the offset-removed error figures.
#![allow(dead_code)]

use fpalab::estimate::Estimate;
use fpalab::model::{MocapRecording, Side};
use nalgebra::Vector3;
use std::path::PathBuf;

pub fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(rel)
}

/// One stride from the markers: mid-stance `i` to mid-stance `i + 1` of one foot.
#[derive(Debug, Clone)]
pub struct MarkerStride {
    pub t_start_s: f64,
    pub t_end_s: f64,
    /// Angle from the walking vector HEE(i)→HEE(i+1) to the foot vector HEE(i)→TOE(i), horizontal,
    /// toe-out positive for both feet, degrees.
    pub fpa_deg: f64,
    /// Horizontal heel-to-heel length, m.
    pub length_m: f64,
    /// Part of (or next to) the turn: the walking direction changes by > 20° to a neighbour stride, or
    /// the foot heading changes by > 20° within the stride, or the stride is shorter than 0.3 m.
    pub turn: bool,
}

fn horiz(v: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, v.y, 0.0)
}

/// Signed angle from `a` to `b` about +z, degrees.
pub fn signed_angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a.x * b.y - a.y * b.x).atan2(a.x * b.x + a.y * b.y).to_degrees()
}

/// Marker strides of one foot: mocap mid-stances are runs of ≥ 0.1 s where the heel–toe midpoint moves
/// slower than 0.15 m/s (central differences over ±2 frames); the stance's midpoint frame is its middle.
pub fn marker_strides(m: &MocapRecording, heel: &str, toe: &str, side: Side) -> Vec<MarkerStride> {
    let h = &m.marker(heel).expect("heel marker").positions_m;
    let t = &m.marker(toe).expect("toe marker").positions_m;
    let n = h.len();
    let rate = m.rate_hz;
    let mid: Vec<Option<Vector3<f64>>> = (0..n).map(|i| Some((h[i]? + t[i]?) * 0.5)).collect();
    let mut still = vec![false; n];
    for i in 2..n.saturating_sub(2) {
        if let (Some(a), Some(b)) = (mid[i - 2], mid[i + 2]) {
            still[i] = (b - a).norm() * rate / 4.0 < 0.15;
        }
    }
    let min_len = (0.1 * rate) as usize;
    let mut mids = Vec::new();
    let mut i = 0;
    while i < n {
        if !still[i] {
            i += 1;
            continue;
        }
        let s = i;
        while i < n && still[i] {
            i += 1;
        }
        if i - s >= min_len {
            mids.push((s + i - 1) / 2);
        }
    }
    let mut out: Vec<MarkerStride> = Vec::new();
    let mut walk: Vec<Vector3<f64>> = Vec::new();
    for w in mids.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (Some(ha), Some(hb), Some(ta), Some(tb)) = (h[a], h[b], t[a], t[b]) else { continue };
        let wv = horiz(hb - ha);
        let fa = horiz(ta - ha);
        let fb = horiz(tb - hb);
        let fpa = side.sign() * signed_angle_deg(&fa, &wv);
        let foot_turn = signed_angle_deg(&fa, &fb).abs() > 20.0;
        out.push(MarkerStride {
            t_start_s: a as f64 / rate,
            t_end_s: b as f64 / rate,
            fpa_deg: fpa,
            length_m: wv.norm(),
            turn: foot_turn || wv.norm() < 0.3,
        });
        walk.push(wv);
    }
    for k in 0..out.len() {
        let near = |j: usize| signed_angle_deg(&walk[k], &walk[j]).abs() > 20.0;
        if (k > 0 && near(k - 1)) || (k + 1 < out.len() && near(k + 1)) {
            out[k].turn = true;
        }
    }
    out
}

/// A matched pair: fpalab's stride and the marker stride that starts and ends within 0.25 s of it.
#[derive(Debug, Clone, Copy)]
pub struct Pair {
    pub t_start_s: f64,
    pub imu_deg: f64,
    pub marker_deg: f64,
    pub turn: bool,
}

/// Pair fpalab's strides (trajectory FPA, or PDP with `pdp`) with marker strides by start/end time.
pub fn pair(est: &Estimate, ms: &[MarkerStride], pdp: bool) -> Vec<Pair> {
    let mut out = Vec::new();
    for s in &est.strides {
        let Some(f) = (if pdp { s.fpa_pdp_deg } else { s.fpa_traj_deg }) else { continue };
        if let Some(m) =
            ms.iter().find(|m| (m.t_start_s - s.t_start_s).abs() < 0.25 && (m.t_end_s - s.t_end_s).abs() < 0.25)
        {
            out.push(Pair { t_start_s: s.t_start_s, imu_deg: f, marker_deg: m.fpa_deg, turn: m.turn || !s.is_clean() });
        }
    }
    out
}

/// Error figures of the straight strides, degrees.
#[derive(Debug, Clone, Copy)]
pub struct Figures {
    pub n: usize,
    /// Mean of (fpalab − marker): the constant offset (sensor yaw in the foot).
    pub offset_deg: f64,
    /// SD of the error after removing the constant offset.
    pub sd_deg: f64,
    /// Mean absolute error after removing the constant offset.
    pub mae_deg: f64,
    /// Offset from the first three straight strides, applied to the rest: mean absolute error of the rest.
    pub mae_cal3_deg: f64,
    /// … and the mean error (bias) of the rest.
    pub bias_cal3_deg: f64,
    /// Mean marker FPA of the straight strides.
    pub marker_mean_deg: f64,
    /// Mean fpalab FPA of the straight strides as estimated (offset not removed).
    pub imu_mean_deg: f64,
}

pub fn figures(pairs: &[Pair]) -> Figures {
    let st: Vec<&Pair> = pairs.iter().filter(|p| !p.turn).collect();
    let e: Vec<f64> = st.iter().map(|p| p.imu_deg - p.marker_deg).collect();
    let n = e.len();
    assert!(n >= 6, "only {n} straight matched strides");
    let mean = e.iter().sum::<f64>() / n as f64;
    let sd = (e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    let mae = e.iter().map(|x| (x - mean).abs()).sum::<f64>() / n as f64;
    let o3 = e[..3].iter().sum::<f64>() / 3.0;
    let rest: Vec<f64> = e[3..].iter().map(|x| x - o3).collect();
    let mae3 = rest.iter().map(|x| x.abs()).sum::<f64>() / rest.len() as f64;
    let bias3 = rest.iter().sum::<f64>() / rest.len() as f64;
    let mm = st.iter().map(|p| p.marker_deg).sum::<f64>() / n as f64;
    let im = st.iter().map(|p| p.imu_deg).sum::<f64>() / n as f64;
    Figures {
        n,
        offset_deg: mean,
        sd_deg: sd,
        mae_deg: mae,
        mae_cal3_deg: mae3,
        bias_cal3_deg: bias3,
        marker_mean_deg: mm,
        imu_mean_deg: im,
    }
}
