//! A hand-checkable synthetic walker built from a known pose trajectory (not from the estimator's code).
//!
//! The foot walks in a straight line along the heading `walk_heading_rad` (in L, from east) with a fixed
//! FPA. During each swing the foot translates by `stride_m` along the walking direction with a minimum-jerk
//! profile, lifts by a smooth bump and pitches; it never moves sideways. The sensor sits at the foot's
//! rotation centre (no lever arm), so its horizontal acceleration is always along the walking direction:
//! both FPA methods then have an exact answer.
#![allow(dead_code)]

use fpalab::model::Side;
use fpalab::signal::InertialSignals;
use nalgebra::{Rotation3, UnitQuaternion, Vector3};

pub const G: f64 = 9.81;

#[derive(Debug, Clone)]
pub struct Walk {
    pub rate_hz: f64,
    pub fpa_deg: f64,
    pub side: Side,
    pub walk_heading_rad: f64,
    /// Sensor-to-foot rotation R_FS (v_F = R_FS v_S).
    pub r_fs: Rotation3<f64>,
    pub strides: usize,
    pub stride_m: f64,
    pub swing_s: f64,
    pub stance_s: f64,
    pub first_stance_s: f64,
    pub lift_m: f64,
    pub pitch_amp_rad: f64,
}

impl Default for Walk {
    fn default() -> Self {
        Walk {
            rate_hz: 60.0,
            fpa_deg: 10.0,
            side: Side::Right,
            walk_heading_rad: 0.3,
            r_fs: Rotation3::identity(),
            strides: 8,
            stride_m: 1.3,
            swing_s: 0.5,
            stance_s: 0.6,
            first_stance_s: 1.0,
            lift_m: 0.12,
            pitch_amp_rad: 0.6,
        }
    }
}

/// Minimum-jerk position profile and its second derivative (in τ).
fn min_jerk(t: f64) -> (f64, f64) {
    let s = 10.0 * t.powi(3) - 15.0 * t.powi(4) + 6.0 * t.powi(5);
    let dd = 60.0 * t - 180.0 * t * t + 120.0 * t.powi(3);
    (s, dd)
}

/// Bump b(τ) = 64 τ³(1−τ)³ with b(0)=b(1)=0 and zero first and second derivatives at the ends.
fn bump(t: f64) -> (f64, f64, f64) {
    let u = t * (1.0 - t);
    let du = 1.0 - 2.0 * t;
    let b = 64.0 * u.powi(3);
    let db = 64.0 * 3.0 * u * u * du;
    let ddb = 64.0 * (6.0 * u * du * du - 6.0 * u * u);
    (b, db, ddb)
}

impl Walk {
    /// Yaw of the foot's x axis in L.
    pub fn foot_yaw_rad(&self) -> f64 {
        self.walk_heading_rad - self.side.sign() * self.fpa_deg.to_radians()
    }

    /// Signals as a DOT would give them (specific force, angular rate, q_LS), exact.
    pub fn signals(&self) -> InertialSignals {
        let dt = 1.0 / self.rate_hz;
        let period = self.swing_s + self.stance_s;
        let total = self.first_stance_s + self.strides as f64 * period + 0.2;
        let n = (total * self.rate_hz).round() as usize;
        let w = Vector3::new(self.walk_heading_rad.cos(), self.walk_heading_rad.sin(), 0.0);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), self.foot_yaw_rad());
        let mut out = InertialSignals { rate_hz: self.rate_hz, ..Default::default() };
        for i in 0..n {
            let t = i as f64 * dt;
            let (mut acc_l, mut pitch, mut pitch_rate) = (Vector3::zeros(), 0.0, 0.0);
            let tt = t - self.first_stance_s;
            if tt >= 0.0 {
                let k = (tt / period).floor();
                let local = tt - k * period;
                if (k as usize) < self.strides && local < self.swing_s {
                    let tau = local / self.swing_s;
                    let tsq = self.swing_s * self.swing_s;
                    let (_s, sdd) = min_jerk(tau);
                    let (_b, _db, bdd) = bump(tau);
                    acc_l = w * (self.stride_m * sdd / tsq) + Vector3::z() * (self.lift_m * bdd / tsq);
                    // pitch θ(τ) = A·sin(2πτ)·b(τ)
                    let (b, db, _) = bump(tau);
                    let s2 = (2.0 * std::f64::consts::PI * tau).sin();
                    let c2 = (2.0 * std::f64::consts::PI * tau).cos();
                    pitch = self.pitch_amp_rad * s2 * b;
                    pitch_rate = self.pitch_amp_rad * (2.0 * std::f64::consts::PI * c2 * b + s2 * db) / self.swing_s;
                }
            }
            let r_lf = rz * Rotation3::from_axis_angle(&Vector3::y_axis(), pitch);
            let r_ls = r_lf * self.r_fs;
            let f_l = acc_l + Vector3::new(0.0, 0.0, G);
            out.time_s.push(t);
            out.acc_s_mps2.push(r_ls.inverse() * f_l);
            out.gyr_s_radps.push(self.r_fs.inverse() * Vector3::new(0.0, pitch_rate, 0.0));
            out.quat_ls.push(UnitQuaternion::from_rotation_matrix(&r_ls));
            out.valid.push(true);
        }
        out
    }
}

/// Mirror a recording across the sagittal plane (y → −y in both S and L): a right foot becomes a left one.
pub fn mirror(sig: &InertialSignals, r_fs: &Rotation3<f64>) -> (InertialSignals, Rotation3<f64>) {
    let m = nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    let mut out = sig.clone();
    for a in &mut out.acc_s_mps2 {
        *a = m * *a;
    }
    for g in &mut out.gyr_s_radps {
        *g = -(m * *g);
    }
    for q in &mut out.quat_ls {
        let r = m * q.to_rotation_matrix().matrix() * m;
        *q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    }
    let r = Rotation3::from_matrix_unchecked(m * r_fs.matrix() * m);
    (out, r)
}
