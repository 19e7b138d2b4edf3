//! Magnetometer-free strapdown orientation with a tilt reset from gravity at every mid-stance
//! (the approach of Wouda et al. 2021 and Tan et al. 2021 for foot-worn IMUs).
//!
//! 1. Mid-stances are detected with the estimator's own detector ([`crate::stance::detect`]), so the
//!    orientation is reset exactly where the estimator's strides start and end.
//! 2. At the first mid-stance the orientation is the tilt that turns the stance's mean specific force
//!    onto +z (L: z up); the heading is 0 (arbitrary: there is no magnetometer).
//! 3. From each mid-stance midpoint to the next the gyroscope is integrated (body-frame rate,
//!    `q ← q ⊗ exp(ω̄·Δt/2)` with ω̄ the mean of the two samples' rates).
//! 4. At the next midpoint the predicted up direction `R(q)·u_S` (u_S = the new stance's mean specific
//!    force direction) is compared with +z; the smallest rotation `δ` that fixes it is about a horizontal
//!    axis, so it changes the tilt and not the heading. `δ` is spread linearly over the stride
//!    (`q_i ← slerp(1, δ, (i − a)/(b − a)) ⊗ q_i`), so the orientation is continuous and exact in tilt at
//!    every midpoint, and the heading is continuous across the whole walk (needed to chain strides).
//! 5. Samples before the first mid-stance are integrated backwards from it.
//!
//! Heading drift is not corrected (nothing observes it without a magnetometer): the estimator's heading
//! reset at every stride start removes it from the FPA; within one stride the heading is the integrated
//! gyroscope's, consistent from start to end.

use crate::stance::Stance;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// `exp` of a rotation vector as a unit quaternion (`θ = ‖v‖`, axis `v/θ`).
pub fn exp_rotvec(v: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(*v)
}

/// The smallest rotation (about a horizontal axis in L) that turns the unit vector `u_l` onto +z.
pub fn tilt_correction(u_l: &Vector3<f64>) -> UnitQuaternion<f64> {
    let u = u_l.normalize();
    UnitQuaternion::rotation_between(&u, &Vector3::z()).unwrap_or_else(|| {
        // u points straight down: any horizontal axis works.
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    })
}

/// Mean specific force direction over samples `lo..=hi` (S), unit vector; `None` if it is ~0.
fn mean_dir(acc: &[Vector3<f64>], lo: usize, hi: usize) -> Option<Vector3<f64>> {
    let hi = hi.min(acc.len().saturating_sub(1));
    if lo > hi {
        return None;
    }
    stance_up_s(&acc[lo..=hi])
}

/// Mean specific force direction of a stance's samples (m/s², S), unit vector (S); `None` if it is ~0:
/// the up direction the tilt reset turns onto +z.
pub fn stance_up_s(acc: &[Vector3<f64>]) -> Option<Vector3<f64>> {
    if acc.is_empty() {
        return None;
    }
    let m: Vector3<f64> = acc.iter().sum::<Vector3<f64>>() / acc.len() as f64;
    (m.norm() > 1e-6).then(|| m.normalize())
}

/// The orientation at the first mid-stance: the tilt that turns the stance's up direction `u_s` (S) onto
/// +z, heading 0 (identity when there is none).
pub fn level(u_s: Option<Vector3<f64>>) -> UnitQuaternion<f64> {
    u_s.map(|u| tilt_correction(&u)).unwrap_or_else(UnitQuaternion::identity)
}

/// The body-frame rotation from one sample to the next (`dt_s` > 0) or the previous (`dt_s` < 0), s:
/// `exp(ω̄·Δt)` with ω̄ the mean of the two samples' angular rates (rad/s, S).
pub fn step_rotation(gyr_from: &Vector3<f64>, gyr_to: &Vector3<f64>, dt_s: f64) -> UnitQuaternion<f64> {
    let w = (gyr_from + gyr_to) * 0.5;
    exp_rotvec(&(w * dt_s))
}

/// The tilt reset at a mid-stance midpoint `b` reached from the previous one `a` (`a < b`): `q[k]` for
/// `k = a..=b` integrated from the (corrected) `q[a]`, `u_s` the new stance's up direction (S). Turns
/// `q[a + 1..=b]` by the share `(k − a)/(b − a)` of the correction `δ` that makes the tilt exact at `b`,
/// and returns `δ`'s angle, degrees. `q` holds `q[a..=b]` (`q[0]` is sample `a`).
pub fn spread_tilt_reset(q: &mut [UnitQuaternion<f64>], u_s: &Vector3<f64>) -> f64 {
    let Some(&qb) = q.last() else { return 0.0 };
    let delta = tilt_correction(&(qb * u_s));
    let len = (q.len() - 1) as f64;
    for (k, qi) in q.iter_mut().enumerate().skip(1) {
        let f = k as f64 / len;
        let d = UnitQuaternion::identity().slerp(&delta, f);
        *qi = d * *qi;
    }
    delta.angle().to_degrees()
}

/// The unit quaternion of `q` renormalised (the last pass of [`integrate`]: the integration itself runs
/// on the values before it).
pub fn renormalised(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let c: Quaternion<f64> = *q.quaternion();
    UnitQuaternion::from_quaternion(c)
}

/// Result of the strapdown integration.
#[derive(Debug, Clone)]
pub struct Strapdown {
    /// `q_LS` per sample (L: z up, heading arbitrary but continuous).
    pub quat_ls: Vec<UnitQuaternion<f64>>,
    /// Tilt correction applied at each stance after the first, degrees (the accumulated tilt drift of the
    /// gyroscope integration over the preceding stride).
    pub tilt_corrections_deg: Vec<f64>,
}

/// Strapdown orientation from specific force (m/s², S) and angular rate (rad/s, S) on a uniform grid at
/// `rate_hz`, with tilt resets at the given mid-stances (time order). With no stance the first
/// `min(n, 0.5 s)` samples level the sensor and the rest is pure integration.
pub fn integrate(acc: &[Vector3<f64>], gyr: &[Vector3<f64>], rate_hz: f64, stances: &[Stance]) -> Strapdown {
    let n = acc.len().min(gyr.len());
    let dt = 1.0 / rate_hz;
    let mut q = vec![UnitQuaternion::identity(); n];
    let mut corr = Vec::new();
    if n == 0 {
        return Strapdown { quat_ls: q, tilt_corrections_deg: corr };
    }
    let step = |i: usize, j: usize| -> UnitQuaternion<f64> {
        // rotation from sample i to sample j = i ± 1, body frame
        step_rotation(&gyr[i], &gyr[j], if j > i { dt } else { -dt })
    };
    let first = stances.iter().find(|s| s.mid < n);
    let (m0, q0) = match first {
        Some(s) => (s.mid, level(mean_dir(acc, s.start, s.end))),
        None => (0, level(mean_dir(acc, 0, ((0.5 * rate_hz) as usize).min(n - 1)))),
    };
    q[m0] = q0;
    for i in (0..m0).rev() {
        q[i] = q[i + 1] * step(i + 1, i);
    }
    let mut a = m0;
    let mids: Vec<&Stance> = stances.iter().filter(|s| s.mid > m0 && s.mid < n).collect();
    for s in mids {
        let b = s.mid;
        for i in a..b {
            q[i + 1] = q[i] * step(i, i + 1);
        }
        if let Some(u_s) = mean_dir(acc, s.start, s.end) {
            corr.push(spread_tilt_reset(&mut q[a..=b], &u_s));
        }
        a = b;
    }
    for i in a..n - 1 {
        q[i + 1] = q[i] * step(i, i + 1);
    }
    for qi in &mut q {
        *qi = renormalised(qi);
    }
    Strapdown { quat_ls: q, tilt_corrections_deg: corr }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_tilt_and_rotation_with_bias_reset() {
        // Sensor tilted 20° about x, still, then rotating about its own z at 90°/s for 1 s, then still.
        let fs = 100.0;
        let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 20f64.to_radians());
        let n = 300;
        let mut truth = vec![tilt; n];
        let mut gyr = vec![Vector3::zeros(); n];
        for g in gyr.iter_mut().take(200).skip(100) {
            *g = Vector3::z() * 90f64.to_radians();
        }
        for i in 1..n {
            let w = (gyr[i - 1] + gyr[i]) * 0.5;
            truth[i] = truth[i - 1] * exp_rotvec(&(w / fs));
        }
        let acc: Vec<_> = truth.iter().map(|q| q.inverse() * Vector3::new(0.0, 0.0, 9.81)).collect();
        // a small x-gyro bias makes the tilt drift; the reset at the second stance removes it
        let gyr_b: Vec<_> = gyr.iter().map(|g| g + Vector3::new(0.02, 0.0, 0.0)).collect();
        let st = vec![
            Stance { start: 10, end: 90, mid: 50, split_from_previous: false, recovered: false },
            Stance { start: 210, end: 290, mid: 250, split_from_previous: false, recovered: false },
        ];
        let sd = integrate(&acc, &gyr_b, fs, &st);
        // tilt exact at both midpoints
        for &m in &[50usize, 250] {
            let up = sd.quat_ls[m] * acc[m].normalize();
            assert!((up - Vector3::z()).norm() < 1e-6, "{m}: {up}");
        }
        assert_eq!(sd.tilt_corrections_deg.len(), 1);
        let c = sd.tilt_corrections_deg[0];
        assert!(c > 0.3 && c < 3.0, "correction {c}° (bias 0.02 rad/s over 2 s is at most 2.3°)");
        // heading turned by ~90° between the stances (within the drift of the bias)
        let h = |q: &UnitQuaternion<f64>| {
            let x = q * (tilt.inverse() * Vector3::x());
            x.y.atan2(x.x).to_degrees()
        };
        let dh = h(&sd.quat_ls[250]) - h(&sd.quat_ls[50]);
        // The only error is the bias: a rotation of 0.02 rad/s × 2 s = 2.29° about x_S between the two
        // mid-stances. No rotation error of that size can turn the heading by more than 2.29°.
        let bias_deg = (0.02f64 * 2.0).to_degrees();
        assert!((dh - 90.0).abs() < bias_deg, "heading change {dh}° (90° ± {bias_deg:.2}°)");
    }
}
