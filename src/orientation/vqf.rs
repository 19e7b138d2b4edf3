//! VQF (Laidig & Seel 2023, "VQF: Highly accurate IMU orientation estimation with bias estimation and
//! magnetic disturbance rejection", Information Fusion 91), 6D (no magnetometer), in two forms:
//!
//! - [`run_basic`]: the *basic* filter, no gyroscope bias estimation, no rest detection —
//!   the reference `BasicVQF` (dlaidig/vqf, `vqf/cpp/basicvqf.cpp`).
//! - [`Vqf`] / [`run_full`]: the full 6D filter with **rest detection and gyroscope bias estimation** during
//!   rest and during motion, written from the reference `VQF` / `PyVQF` (`vqf/cpp/vqf.cpp`,
//!   `vqf/pyvqf.py`) with the reference defaults ([`VqfParams`]). This is what `orientation.source = "vqf"`
//!   uses.
//!
//! Both share the core:
//! - Strapdown integration of the gyroscope in a quasi-inertial frame I: `q_gyr ← q_gyr ⊗ exp((ω − b)·T)`.
//! - The specific force is rotated into I and low-pass filtered there with a second-order Butterworth
//!   filter of cut-off `f_c = √2 / (2π τ_acc)` (τ_acc = `params.orientation.vqf_tau_acc_s`); during the
//!   first τ_acc seconds the filter outputs the running mean and is then started in steady state.
//! - The filtered vector is rotated into the 6D earth frame by `q_acc` and normalised; the inclination
//!   correction is the shortest rotation that turns it onto +z, applied to `q_acc` at every sample.
//! - The output is `q_LS = q_acc ⊗ q_gyr`; heading is arbitrary (no magnetometer).
//!
//! Rest detection (full filter): the gyroscope and the specific force are low-pass filtered
//! (`restFilterTau` 0.5 s); rest is detected once, for `restMinT` = 1.5 s, every sample deviates from its
//! low-passed value by less than 2 °/s and 0.5 m/s² and the low-passed rate stays within the bias clip
//! (2 °/s). During rest the bias is updated by a Kalman step towards the low-passed rate (σ_rest =
//! 0.03 °/s); during motion from the inclination-correction disagreement (σ_motion = 0.1 °/s, vertical
//! component forgotten slowly). The estimate is clipped to ±2 °/s.
//!
//! Checks: `tests/realdata_vqf.rs` compares both forms with the crate `vqf-rs` 0.3.0 (a port of the
//! reference C++) on the real gaitmap recording — the basic filter to < 1e-6°, the full one in
//! quaternion, bias and rest flag. See `docs/realdata.md`.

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
pub fn run_basic(acc: &[Vector3<f64>], gyr: &[Vector3<f64>], rate_hz: f64, tau_acc_s: f64) -> Vec<UnitQuaternion<f64>> {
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

/// Parameters of the full 6D VQF (the reference `VQFParams`, magnetometer ones left out). Defaults are
/// the reference defaults.
///
/// Only τ_acc is a user parameter (`orientation.vqf_tau_acc_s`), and fpalab chooses `motion_bias_est`
/// itself (see `orientation::signals_from_raw`). The others stay fixed at the reference values on
/// purpose: the authors tuned them together on their benchmark recordings (rest thresholds, bias
/// uncertainties), they are not independent knobs, and `tests/realdata_vqf.rs` checks this filter
/// against the reference port with exactly these values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VqfParams {
    /// Accelerometer low-pass time constant τ_acc, s (3).
    pub tau_acc_s: f64,
    /// Bias estimation during motion (true).
    pub motion_bias_est: bool,
    /// Rest detection and bias estimation during rest (true).
    pub rest_bias_est: bool,
    /// Initial bias uncertainty, °/s (0.5).
    pub bias_sigma_init_dps: f64,
    /// Time in which the bias uncertainty grows from 0 to 0.1 °/s without updates, s (100).
    pub bias_forgetting_time_s: f64,
    /// Largest bias (and rest low-passed rate), °/s (2).
    pub bias_clip_dps: f64,
    /// Bias measurement uncertainty during motion, °/s (0.1).
    pub bias_sigma_motion_dps: f64,
    /// Forgetting factor of the unobservable vertical bias component during motion (0.0001).
    pub bias_vertical_forgetting_factor: f64,
    /// Bias measurement uncertainty during rest, °/s (0.03).
    pub bias_sigma_rest_dps: f64,
    /// Time the rest thresholds must hold before rest is detected, s (1.5).
    pub rest_min_t_s: f64,
    /// Low-pass time constant of the rest detection, s (0.5).
    pub rest_filter_tau_s: f64,
    /// Rest threshold of the gyroscope deviation, °/s (2).
    pub rest_th_gyr_dps: f64,
    /// Rest threshold of the accelerometer deviation, m/s² (0.5).
    pub rest_th_acc_mps2: f64,
}

impl Default for VqfParams {
    fn default() -> Self {
        VqfParams {
            tau_acc_s: 3.0,
            motion_bias_est: true,
            rest_bias_est: true,
            bias_sigma_init_dps: 0.5,
            bias_forgetting_time_s: 100.0,
            bias_clip_dps: 2.0,
            bias_sigma_motion_dps: 0.1,
            bias_vertical_forgetting_factor: 0.0001,
            bias_sigma_rest_dps: 0.03,
            rest_min_t_s: 1.5,
            rest_filter_tau_s: 0.5,
            rest_th_gyr_dps: 2.0,
            rest_th_acc_mps2: 0.5,
        }
    }
}

/// A second-order Butterworth low-pass on an `N`-vector with VQF's start: the running mean for the first
/// τ seconds, then the filter started in steady state at that mean (`filterVec` of the reference).
#[derive(Debug, Clone)]
struct LowPass<const N: usize> {
    b: [f64; 3],
    a: [f64; 2],
    tau_s: f64,
    ts_s: f64,
    started: bool,
    count: usize,
    sum: [f64; N],
    st: [[f64; N]; 2],
}

impl<const N: usize> LowPass<N> {
    fn new(tau_s: f64, ts_s: f64) -> Self {
        let (b, a) = butter2(std::f64::consts::SQRT_2 / (2.0 * std::f64::consts::PI * tau_s), ts_s);
        LowPass { b, a, tau_s, ts_s, started: false, count: 0, sum: [0.0; N], st: [[0.0; N]; 2] }
    }

    fn step(&mut self, x: &[f64; N]) -> [f64; N] {
        let mut y = [0.0; N];
        if !self.started {
            self.count += 1;
            for i in 0..N {
                self.sum[i] += x[i];
                y[i] = self.sum[i] / self.count as f64;
            }
            if self.count as f64 * self.ts_s >= self.tau_s {
                for (i, &m) in y.iter().enumerate() {
                    self.st[0][i] = m * (1.0 - self.b[0]);
                    self.st[1][i] = m * (self.b[2] - self.a[1]);
                }
                self.started = true;
            }
            return y;
        }
        for i in 0..N {
            y[i] = self.b[0] * x[i] + self.st[0][i];
            self.st[0][i] = self.b[1] * x[i] - self.a[0] * y[i] + self.st[1][i];
            self.st[1][i] = self.b[2] * x[i] - self.a[1] * y[i];
        }
        y
    }
}

fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// VQF's rest detection on its own, one sample at a time, causal (it looks back only): the gyroscope and
/// the specific force low-pass filtered (`rest_filter_tau_s`), rest detected once, for `rest_min_t_s`,
/// every sample has stayed within `rest_th_gyr_dps` / `rest_th_acc_mps2` of its low-passed value and the
/// low-passed rate within `bias_clip_dps`. [`Vqf`] runs this one; [`crate::orientation::bias`] uses it
/// alone on the raw rate.
#[derive(Debug, Clone)]
pub struct RestDetector {
    th_gyr_radps: f64,
    th_acc_mps2: f64,
    clip_radps: f64,
    min_t_s: f64,
    ts_s: f64,
    gyr_lp: LowPass<3>,
    acc_lp: LowPass<3>,
    detected: bool,
    t_s: f64,
    last_gyr_lp: Vector3<f64>,
}

impl RestDetector {
    /// A detector for samples `ts_s` apart with `p`'s rest thresholds.
    pub fn new(ts_s: f64, p: &VqfParams) -> Self {
        RestDetector {
            th_gyr_radps: p.rest_th_gyr_dps.to_radians(),
            th_acc_mps2: p.rest_th_acc_mps2,
            clip_radps: p.bias_clip_dps.to_radians(),
            min_t_s: p.rest_min_t_s,
            ts_s,
            gyr_lp: LowPass::new(p.rest_filter_tau_s, ts_s),
            acc_lp: LowPass::new(p.rest_filter_tau_s, ts_s),
            detected: false,
            t_s: 0.0,
            last_gyr_lp: Vector3::zeros(),
        }
    }

    /// The gyroscope half of a sample (angular rate, rad/s, S): a deviation from its low-pass, or a
    /// low-passed rate beyond the clip, ends the rest.
    pub fn gyr(&mut self, gyr: &Vector3<f64>) {
        let lp = v3(&self.gyr_lp.step(&[gyr.x, gyr.y, gyr.z]));
        let dev = gyr - lp;
        if dev.norm_squared() >= self.th_gyr_radps.powi(2) || lp.amax() > self.clip_radps {
            self.t_s = 0.0;
            self.detected = false;
        }
        self.last_gyr_lp = lp;
    }

    /// The accelerometer half (specific force, m/s², S; VQF skips samples of `[0 0 0]`): a deviation
    /// ends the rest, else the rest time grows and rest is detected after `rest_min_t_s`.
    pub fn acc(&mut self, acc: &Vector3<f64>) {
        let lp = v3(&self.acc_lp.step(&[acc.x, acc.y, acc.z]));
        if (acc - lp).norm_squared() >= self.th_acc_mps2.powi(2) {
            self.t_s = 0.0;
            self.detected = false;
        } else {
            self.t_s += self.ts_s;
            if self.t_s >= self.min_t_s {
                self.detected = true;
            }
        }
    }

    /// One whole sample, as [`Vqf::update`] feeds it (the accelerometer half skipped for `[0 0 0]`).
    pub fn update(&mut self, gyr: &Vector3<f64>, acc: &Vector3<f64>) {
        self.gyr(gyr);
        if *acc != Vector3::zeros() {
            self.acc(acc);
        }
    }

    /// Whether rest is detected at the last sample.
    pub fn detected(&self) -> bool {
        self.detected
    }

    /// The low-passed angular rate of the last sample, rad/s, S.
    pub fn gyr_lp_radps(&self) -> Vector3<f64> {
        self.last_gyr_lp
    }
}

/// The full 6D VQF (rest detection, gyroscope bias estimation at rest and in motion), one sample at a
/// time. Quaternions rotate sensor-frame vectors into the 6D earth frame (`q_LS`, z up).
#[derive(Debug, Clone)]
pub struct Vqf {
    p: VqfParams,
    ts_s: f64,
    q_gyr: UnitQuaternion<f64>,
    q_acc: UnitQuaternion<f64>,
    acc_lp: LowPass<3>,
    rest: RestDetector,
    motion_r_lp: LowPass<9>,
    motion_bias_lp: LowPass<2>,
    /// Bias estimate, rad/s, S.
    bias: Vector3<f64>,
    /// Bias covariance, in (0.01 °/s)² as the reference keeps it.
    bias_p: nalgebra::Matrix3<f64>,
    bias_p0: f64,
    bias_v: f64,
    bias_motion_w: f64,
    bias_vertical_w: f64,
    bias_rest_w: f64,
}

impl Vqf {
    /// A filter for samples `ts_s` apart (gyroscope and accelerometer at the same rate).
    pub fn new(ts_s: f64, p: VqfParams) -> Self {
        let bias_p0 = (p.bias_sigma_init_dps * 100.0).powi(2);
        let bias_v = (0.1f64 * 100.0).powi(2) * ts_s / p.bias_forgetting_time_s;
        let p_motion = (p.bias_sigma_motion_dps * 100.0).powi(2);
        let bias_motion_w = p_motion * p_motion / bias_v + p_motion;
        let p_rest = (p.bias_sigma_rest_dps * 100.0).powi(2);
        Vqf {
            p,
            ts_s,
            q_gyr: UnitQuaternion::identity(),
            q_acc: UnitQuaternion::identity(),
            acc_lp: LowPass::new(p.tau_acc_s, ts_s),
            rest: RestDetector::new(ts_s, &p),
            motion_r_lp: LowPass::new(p.tau_acc_s, ts_s),
            motion_bias_lp: LowPass::new(p.tau_acc_s, ts_s),
            bias: Vector3::zeros(),
            bias_p: nalgebra::Matrix3::identity() * bias_p0,
            bias_p0,
            bias_v,
            bias_motion_w,
            bias_vertical_w: bias_motion_w / p.bias_vertical_forgetting_factor.max(1e-10),
            bias_rest_w: p_rest * p_rest / bias_v + p_rest,
        }
    }

    /// The 6D orientation `q_LS` (z up, heading arbitrary).
    pub fn quat_6d(&self) -> UnitQuaternion<f64> {
        self.q_acc * self.q_gyr
    }
    /// The gyroscope bias estimate, rad/s, sensor frame.
    pub fn bias_radps(&self) -> Vector3<f64> {
        self.bias
    }
    /// Whether rest is detected at the last sample.
    pub fn rest_detected(&self) -> bool {
        self.rest.detected()
    }

    /// Feed one sample: specific force (m/s², S) and angular rate (rad/s, S).
    pub fn update(&mut self, gyr: &Vector3<f64>, acc: &Vector3<f64>) {
        self.update_gyr(gyr);
        self.update_acc(acc);
    }

    fn update_gyr(&mut self, gyr: &Vector3<f64>) {
        if self.p.rest_bias_est {
            self.rest.gyr(gyr);
        }
        let g = gyr - self.bias;
        let n = g.norm();
        if n > f64::EPSILON {
            let half = n * self.ts_s / 2.0;
            let s = half.sin() / n;
            let dq = nalgebra::Quaternion::new(half.cos(), s * g.x, s * g.y, s * g.z);
            self.q_gyr = UnitQuaternion::new_normalize(self.q_gyr.into_inner() * dq);
        }
    }

    fn update_acc(&mut self, acc: &Vector3<f64>) {
        if *acc == Vector3::zeros() {
            return;
        }
        let ts = self.ts_s;
        if self.p.rest_bias_est {
            self.rest.acc(acc);
        }
        let a_i = self.q_gyr * acc;
        let lp = v3(&self.acc_lp.step(&[a_i.x, a_i.y, a_i.z]));
        let mut e = self.q_acc * lp;
        let en = e.norm();
        if en != 0.0 {
            e /= en;
        }
        // inclination correction (as the reference: [0 1 0 0] when the vector points straight down)
        let qw = ((e.z + 1.0) / 2.0).max(0.0).sqrt();
        let corr = if qw > 1e-6 {
            nalgebra::Quaternion::new(qw, 0.5 * e.y / qw, -0.5 * e.x / qw, 0.0)
        } else {
            nalgebra::Quaternion::new(0.0, 1.0, 0.0, 0.0)
        };
        self.q_acc = UnitQuaternion::new_normalize(corr * self.q_acc.into_inner());

        if !(self.p.motion_bias_est || self.p.rest_bias_est) {
            return;
        }
        let clip = self.p.bias_clip_dps.to_radians();
        let b = self.bias;
        let r = self.quat_6d().to_rotation_matrix().into_inner();
        let rr = [r[(0, 0)], r[(0, 1)], r[(0, 2)], r[(1, 0)], r[(1, 1)], r[(1, 2)], r[(2, 0)], r[(2, 1)], r[(2, 2)]];
        let rb = [rr[0] * b.x + rr[1] * b.y + rr[2] * b.z, rr[3] * b.x + rr[4] * b.y + rr[5] * b.z];
        let rf = self.motion_r_lp.step(&rr);
        let bl = self.motion_bias_lp.step(&rb);
        let (h, err, w) = if self.rest.detected() && self.p.rest_bias_est {
            (nalgebra::Matrix3::identity(), self.rest.gyr_lp_radps() - b, Vector3::repeat(self.bias_rest_w))
        } else if self.p.motion_bias_est {
            let h = nalgebra::Matrix3::new(rf[0], rf[1], rf[2], rf[3], rf[4], rf[5], rf[6], rf[7], rf[8]);
            let hb = h * b;
            let err = Vector3::new(-e.y / ts + bl[0] - hb.x, e.x / ts + bl[1] - hb.y, -hb.z);
            (h, err, Vector3::new(self.bias_motion_w, self.bias_motion_w, self.bias_vertical_w))
        } else {
            // neither estimation active in this state: only the covariance grows
            for k in 0..3 {
                if self.bias_p[(k, k)] < self.bias_p0 {
                    self.bias_p[(k, k)] += self.bias_v;
                }
            }
            return;
        };
        for k in 0..3 {
            if self.bias_p[(k, k)] < self.bias_p0 {
                self.bias_p[(k, k)] += self.bias_v;
            }
        }
        let err = err.map(|x| x.clamp(-clip, clip));
        let s = nalgebra::Matrix3::from_diagonal(&w) + h * self.bias_p * h.transpose();
        let Some(s_inv) = s.try_inverse() else { return };
        let k = self.bias_p * h.transpose() * s_inv;
        self.bias += k * err;
        self.bias_p -= k * h * self.bias_p;
        self.bias = self.bias.map(|x| x.clamp(-clip, clip));
    }
}

/// One sample of the full filter's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VqfSample {
    /// `q_LS`, 6D.
    pub quat_ls: UnitQuaternion<f64>,
    /// Gyroscope bias estimate after this sample, rad/s, S.
    pub bias_radps: Vector3<f64>,
    pub rest: bool,
}

/// Run the full 6D VQF over specific force (m/s², S) and angular rate (rad/s, S) at `rate_hz`.
pub fn run_full(acc: &[Vector3<f64>], gyr: &[Vector3<f64>], rate_hz: f64, p: VqfParams) -> Vec<VqfSample> {
    let n = acc.len().min(gyr.len());
    let mut f = Vqf::new(1.0 / rate_hz, p);
    (0..n)
        .map(|i| {
            f.update(&gyr[i], &acc[i]);
            VqfSample { quat_ls: f.quat_6d(), bias_radps: f.bias_radps(), rest: f.rest_detected() }
        })
        .collect()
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
        let q = run_basic(&acc, &gyr, fs, 3.0);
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
