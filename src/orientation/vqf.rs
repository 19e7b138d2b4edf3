//! Basic 6D VQF (Laidig & Seel 2023, "VQF: Highly accurate IMU orientation estimation with bias
//! estimation and magnetic disturbance rejection", Information Fusion 91), written here from the paper's
//! description of the *basic* filter: no gyroscope bias estimation, no rest detection, no magnetometer.
//!
//! - Strapdown integration of the gyroscope in a quasi-inertial frame I: `q_gyr ← q_gyr ⊗ exp(ω·T)`.
//! - The specific force is rotated into I and low-pass filtered there with a second-order Butterworth
//!   filter of cut-off `f_c = √2 / (2π τ_acc)` (τ_acc = `params.orientation.vqf_tau_acc_s`); during the
//!   first τ_acc seconds the filter outputs the running mean and is then started in steady state.
//! - The filtered vector is rotated into the 6D earth frame by `q_acc` and normalised; the inclination
//!   correction is the shortest rotation that turns it onto +z, applied to `q_acc` at every sample.
//! - The output is `q_LS = q_acc ⊗ q_gyr`; heading is arbitrary (no magnetometer).
//!
//! The steps follow the reference `BasicVQF` (dlaidig/vqf, `vqf/cpp/basicvqf.cpp`: gyroscope step before
//! the accelerometer step for every sample, `[0 0 0]` accelerometer samples ignored, the mean-then-steady-
//! state filter start once `count·T ≥ τ_acc`). `tests/realdata_vqf.rs` checks the output against the
//! crate `vqf-rs` 0.3.0 run with its bias estimation and rest/magnetic logic off on the real gaitmap
//! recording (agreement < 1e-6°); `vqf-rs`'s own parity tests pass. See `docs/realdata.md`.

use super::strapdown::{exp_rotvec, tilt_correction};
use nalgebra::{UnitQuaternion, Vector3};

/// Second-order Butterworth low-pass coefficients `(b, a)` (a₀ = 1) for cut-off `fc_hz` at sample time
/// `ts_s` (bilinear transform with pre-warping, as in VQF's `filterCoeffs`).
pub fn butter2(fc_hz: f64, ts_s: f64) -> ([f64; 3], [f64; 2]) {
    let c = (std::f64::consts::PI * fc_hz * ts_s).tan();
    let d = c * c + std::f64::consts::SQRT_2 * c + 1.0;
    let b0 = c * c / d;
    ([b0, 2.0 * b0, b0], [2.0 * (c * c - 1.0) / d, (1.0 - std::f64::consts::SQRT_2 * c + c * c) / d])
}

/// Run basic 6D VQF over specific force (m/s², S) and angular rate (rad/s, S) at `rate_hz`, returning
/// `q_LS` per sample (L: z up, heading arbitrary).
pub fn run(acc: &[Vector3<f64>], gyr: &[Vector3<f64>], rate_hz: f64, tau_acc_s: f64) -> Vec<UnitQuaternion<f64>> {
    let n = acc.len().min(gyr.len());
    let ts = 1.0 / rate_hz;
    let fc = std::f64::consts::SQRT_2 / (2.0 * std::f64::consts::PI * tau_acc_s);
    let (b, a) = butter2(fc, ts);
    let mut q_gyr = UnitQuaternion::identity();
    let mut q_acc = UnitQuaternion::identity();
    let mut mean = Vector3::zeros();
    let mut count = 0usize;
    let mut initialising = true;
    let mut st = [Vector3::zeros(); 2];
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        // gyroscope step with this sample's rate (VQF's updateGyr precedes updateAcc for every sample)
        q_gyr *= exp_rotvec(&(gyr[i] * ts));
        // samples with acc = [0 0 0] carry no inclination information (VQF ignores them)
        if acc[i] != Vector3::zeros() {
            let a_i = q_gyr * acc[i];
            let lp = if initialising {
                // running mean until τ_acc has passed, then start the filter in steady state
                count += 1;
                mean += (a_i - mean) / count as f64;
                if count as f64 * ts >= tau_acc_s {
                    st = [mean * (1.0 - b[0]), mean * (b[2] - a[1])];
                    initialising = false;
                }
                mean
            } else {
                let y = a_i * b[0] + st[0];
                st[0] = a_i * b[1] - y * a[0] + st[1];
                st[1] = a_i * b[2] - y * a[1];
                y
            };
            let e = q_acc * lp;
            if e.norm() > 1e-9 {
                q_acc = tilt_correction(&e) * q_acc;
                q_acc.renormalize();
            }
        }
        out.push(q_acc * q_gyr);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn butterworth_has_unit_dc_gain_and_cutoff() {
        let (b, a) = butter2(1.0, 0.01);
        assert!(((b[0] + b[1] + b[2]) / (1.0 + a[0] + a[1]) - 1.0).abs() < 1e-12);
        // |H| at fc is 1/√2
        let w = 2.0 * std::f64::consts::PI * 1.0 * 0.01;
        let z = nalgebra::Complex::new(w.cos(), w.sin());
        let zi = 1.0 / z;
        let h = (b[0] + b[1] * zi + b[2] * zi * zi) / (1.0 + a[0] * zi + a[1] * zi * zi);
        assert!((h.norm() - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-3, "{}", h.norm());
    }

    #[test]
    fn converges_to_tilt_and_tracks_rotation() {
        let fs = 100.0;
        let n = 2000;
        let tilt = UnitQuaternion::from_euler_angles(0.4, -0.2, 0.0);
        // still 10 s, then a 0.5 Hz rocking about x of ±30°
        let mut truth = vec![tilt; n];
        let mut gyr = vec![Vector3::zeros(); n];
        for i in 1..n {
            let t = i as f64 / fs;
            if t > 10.0 {
                gyr[i] = Vector3::x()
                    * (30f64.to_radians() * std::f64::consts::PI * (std::f64::consts::PI * (t - 10.0)).cos());
            }
            truth[i] = truth[i - 1] * exp_rotvec(&(gyr[i] / fs));
        }
        let acc: Vec<_> = truth.iter().map(|q| q.inverse() * Vector3::new(0.0, 0.0, 9.81)).collect();
        let q = run(&acc, &gyr, fs, 3.0);
        let incl_err = |i: usize| {
            let up_est = q[i].inverse() * Vector3::z();
            let up_true = truth[i].inverse() * Vector3::z();
            up_est.angle(&up_true).to_degrees()
        };
        assert!(incl_err(999) < 0.1, "{}", incl_err(999));
        let worst = (1000..n).map(incl_err).fold(0.0, f64::max);
        assert!(worst < 1.0, "inclination error during rocking {worst}°");
    }
}
