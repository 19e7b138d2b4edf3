//! The sensors: a Movella DOT on the dorsum (custom mode 4 at 60 Hz: `q_LS`, strapdown `dq`/`dv`,
//! magnetometer) and a Qualisys system at 100 Hz, sampled from the pose timeline with the error sources.
//!
//! Increments (exact, from the pose; the device computes them from 800 Hz samples with coning and
//! sculling compensation, which this reproduces to rounding):
//! - `dq_k = q_LS(t_{k−1})⁻¹ · q_LS(t_k)`, the rotation over the interval in the sensor frame at its start;
//! - `dv_k = R_LS(t_{k−1})ᵀ · (v_L(t_k) − v_L(t_{k−1}) + g·ẑ·Δt)`, the integral of the specific force over
//!   the interval, expressed in the sensor frame at the start of the interval. The velocity of the sensor
//!   point comes from the pose by central differences at the internal step `h = 1/1200 s`.

use super::errors::SimErrors;
use super::gait::{Pose, Timeline};
use super::protocol::{Participant, TrialKind, TrialPlan, LAB_YAW_IN_L_DEG, PASS_Y_MAX_M, PASS_Y_MIN_M};
use super::rng::Rng;
use nalgebra::{UnitQuaternion, Vector3};

/// Gravity used by the simulator, m/s² (the estimator's default `trajectory.gravity_mps2`).
pub const GRAVITY_MPS2: f64 = 9.81;
/// DOT sample interval: SampleTimeFine advances 16 667 µs per sample at "60 Hz".
pub const DOT_DT_US: u64 = 16_667;
/// Mocap frame rate, Hz.
pub const MOCAP_RATE_HZ: f64 = 100.0;
/// Internal differentiation step, s.
pub const INTERNAL_STEP_S: f64 = 1.0 / 1200.0;
/// The sensor cluster (markers on the DOT case), sensor frame, mm — written to `[markers.sensor_cluster]`.
pub const CLUSTER_S_MM: [(&str, [f64; 3]); 3] =
    [("CL1", [25.0, 18.0, 20.0]), ("CL3", [-22.0, 20.0, 26.0]), ("CL4", [0.0, -26.0, 32.0])];
/// Earth field in L (ENU, magnetic north), a.u.: 1 a.u., inclination 67° (the Netherlands).
pub fn earth_field_l() -> Vector3<f64> {
    let inc = 67f64.to_radians();
    Vector3::new(0.0, inc.cos(), -inc.sin())
}

/// One row of a DOT custom-mode-4 export.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DotRow {
    pub packet_counter: u64,
    pub sample_time_fine_us: u32,
    /// `q_LS` (w, x, y, z) as the filter outputs it, with its errors.
    pub quat: [f64; 4],
    pub dq: [f64; 4],
    /// m/s over the interval, S.
    pub dv: [f64; 3],
    /// a.u., S.
    pub mag: [f64; 3],
}

/// A simulated IMU file's content.
#[derive(Debug, Clone, Default)]
pub struct ImuSim {
    pub rows: Vec<DotRow>,
    /// Samples generated (including the lost ones).
    pub n_generated: usize,
    pub packets_lost: usize,
    pub start_us: u32,
    /// True (error-free) `q_LS` per generated sample, for tests.
    pub true_quat: Vec<UnitQuaternion<f64>>,
    /// Heading error of the output at each generated sample, deg.
    pub heading_error_deg: Vec<f64>,
    /// Sample interval, µs ([`ImuSetup::dt_us`]).
    pub dt_us: u64,
}

/// A simulated mocap file: frame `j` at `j / 100` s after its first frame; positions lab, mm.
#[derive(Debug, Clone, Default)]
pub struct MocapSim {
    pub names: Vec<String>,
    pub frames: Vec<Vec<Option<[f64; 3]>>>,
}

/// The magnetic disturbance in the lab (a.u., lab frame) at `p` (m): two iron objects under the floor
/// beyond the walkway ends and rebar in the floor, decaying with height.
pub fn disturbance_lab(p: &Vector3<f64>, strength: f64) -> Vector3<f64> {
    if strength == 0.0 {
        return Vector3::zeros();
    }
    let sources = [
        (Vector3::new(1.6, PASS_Y_MAX_M + 1.1, -0.15), Vector3::new(0.3, 0.0, -1.0) * 0.035),
        (Vector3::new(-0.2, PASS_Y_MIN_M - 1.0, -0.15), Vector3::new(-0.5, 0.4, -0.8) * 0.035),
    ];
    let mut b = Vector3::zeros();
    for (pos, m) in sources {
        let r = p - pos;
        let d = r.norm().max(0.15);
        let u = r / d;
        b += (u * (3.0 * m.dot(&u)) - m) / (d * d * d);
    }
    let z = p.z.max(0.0);
    let tau = std::f64::consts::TAU;
    b += Vector3::new((tau * p.x / 1.1).cos(), (tau * p.y / 1.4).sin(), 0.5 * (tau * (p.x + p.y) / 1.7).sin())
        * (0.03 * (-z / 0.12).exp());
    b * strength
}

/// Sensor orientation `R_LS` and position (lab, m) at `t`.
struct SensorGeom<'a> {
    tl: &'a Timeline,
    r_l_lab: UnitQuaternion<f64>,
    r_fs0: UnitQuaternion<f64>,
    lever: Vector3<f64>,
    /// Fixture yaw on the shoe at world time 0 of the trial, rad, and its rate, rad/s.
    drift0_rad: f64,
    drift_rate_radps: f64,
}

impl SensorGeom<'_> {
    fn r_fs(&self, t: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.drift0_rad + self.drift_rate_radps * t) * self.r_fs0
    }
    fn at(&self, t: f64) -> (Pose, UnitQuaternion<f64>, Vector3<f64>) {
        let pose = self.tl.pose(t);
        let r_lab_s = pose.r_lab_f * self.r_fs(t);
        (pose, self.r_l_lab * r_lab_s, pose.point(&self.lever))
    }
    fn pos(&self, t: f64) -> Vector3<f64> {
        self.tl.pose(t).point(&self.lever)
    }
    fn vel_l(&self, t: f64) -> Vector3<f64> {
        let h = INTERNAL_STEP_S;
        self.r_l_lab * ((self.pos(t + h) - self.pos(t - h)) / (2.0 * h))
    }
}

/// Integral of `e^{−t/τ}·sin(ωt)` from `a` to `b` (t ≥ 0).
fn ring_integral(a: f64, b: f64, tau: f64, w: f64) -> f64 {
    let k = 1.0 / tau;
    let f = |t: f64| (-k * t).exp() * (-k * (w * t).sin() - w * (w * t).cos()) / (k * k + w * w);
    f(b) - f(a)
}

/// Everything the IMU model needs besides the plan.
pub struct ImuSetup<'a> {
    pub participant: &'a Participant,
    pub errors: &'a SimErrors,
    /// Fixture yaw change accumulated before this trial, rad; and the drift rate, rad/s.
    pub drift0_rad: f64,
    pub drift_rate_radps: f64,
    /// Express `dv` in the sensor frame at the end of each interval instead of its start.
    pub dv_end_frame: bool,
    /// Sample interval, µs (`SampleTimeFine` ticks a sample): [`DOT_DT_US`] at 60 Hz, [`dot_dt_us`].
    pub dt_us: u64,
}

/// The DOT sample interval at `rate_hz` (Hz), µs: `SampleTimeFine` advances by this per sample (16 667 at
/// 60 Hz, 8 333 at 120 Hz).
pub fn dot_dt_us(rate_hz: u32) -> u64 {
    (1e6 / rate_hz.max(1) as f64).round() as u64
}

/// Simulate the DOT file of one trial.
pub fn simulate_imu(plan: &TrialPlan, setup: &ImuSetup<'_>, rng: &mut Rng) -> ImuSim {
    let p = setup.participant;
    let e = setup.errors;
    let geom = SensorGeom {
        tl: &plan.timeline,
        r_l_lab: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), LAB_YAW_IN_L_DEG.to_radians()),
        r_fs0: p.r_fs,
        lever: p.lever_f_m,
        drift0_rad: setup.drift0_rad,
        drift_rate_radps: setup.drift_rate_radps,
    };
    let dt_us = setup.dt_us;
    let dt = dt_us as f64 * 1e-6;
    let n = (plan.t_end_s / dt).floor() as usize + 1;
    let duration_us = n as u64 * dt_us;
    let start_us: u32 = if e.sample_time_wrap {
        let before = (rng.range(0.2, 0.8) * duration_us as f64) as u64;
        ((1u64 << 32) - before) as u32
    } else {
        rng.range(1.0e8, (u32::MAX as u64 - duration_us) as f64 - 1.0e8) as u32
    };
    let acc_bias = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * e.acc_bias_mps2;
    let gyro_bias = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * e.gyro_bias_dps.to_radians();
    let gyro_noise = e.gyro_noise_dps.to_radians();
    let m_e = earth_field_l();
    let north_h = m_e.y.atan2(m_e.x);
    let ring_dir_f = Vector3::new(0.3, 0.0, 1.0).normalize();
    let (ring_tau, ring_w) = (0.015, std::f64::consts::TAU * 35.0);
    let tilt_tau = 5.0;
    let tilt_a = (-dt / tilt_tau).exp();
    let tilt_sd = e.tilt_error_deg.to_radians();
    let mut tilt = Vector3::new(rng.normal(), rng.normal(), 0.0) * tilt_sd;
    let lag_a = if e.heading_filter_lag_s > 0.0 { 1.0 - (-dt / e.heading_filter_lag_s).exp() } else { 1.0 };
    let mut heading = 0.0;
    let mut rows = Vec::with_capacity(n);
    let mut true_quat = Vec::with_capacity(n);
    let mut heading_error_deg = Vec::with_capacity(n);
    let (_, mut q_prev, _) = geom.at(-dt);
    let mut v_prev = geom.vel_l(-dt);
    let mut q_out_prev: Option<UnitQuaternion<f64>> = None;
    let mut hs_idx = 0usize;
    let mut lost_left = 0usize;
    let mut lost = 0usize;
    let loss_start_p = if e.packet_loss_fraction > 0.0 { e.packet_loss_fraction / 4.0 } else { 0.0 };
    for i in 0..n {
        let t = i as f64 * dt;
        let (_pose, q, p_s) = geom.at(t);
        let v = geom.vel_l(t);
        let mut dq = q_prev.inverse() * q;
        let dv_l = v - v_prev + Vector3::z() * (GRAVITY_MPS2 * dt);
        let mut dv = if setup.dv_end_frame { q.inverse() * dv_l } else { q_prev.inverse() * dv_l };
        // Heel-strike ringing (integrated exactly over the interval).
        if e.heel_strike_ringing_mps2 > 0.0 {
            while hs_idx < plan.heel_strikes_s.len() && plan.heel_strikes_s[hs_idx] + 0.2 < t - dt {
                hs_idx += 1;
            }
            let (mut ring_v, mut ring_th) = (0.0, 0.0);
            for &ths in plan.heel_strikes_s[hs_idx..].iter().take_while(|&&h| h < t) {
                let a = (t - dt - ths).max(0.0);
                let b = t - ths;
                let integ = ring_integral(a, b, ring_tau, ring_w);
                ring_v += e.heel_strike_ringing_mps2 * integ;
                ring_th += 0.05 * e.heel_strike_ringing_mps2 * integ;
            }
            if ring_v != 0.0 {
                let r_sf = geom.r_fs(t).inverse();
                dv += r_sf * ring_dir_f * ring_v;
                dq *= UnitQuaternion::from_scaled_axis(r_sf * Vector3::y() * ring_th);
            }
        }
        if e.acc_noise_mps2 > 0.0 || e.acc_bias_mps2 > 0.0 {
            let nz = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * e.acc_noise_mps2;
            dv += (acc_bias + nz) * dt;
        }
        if gyro_noise > 0.0 || e.gyro_bias_dps > 0.0 {
            let nz = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * gyro_noise;
            dq *= UnitQuaternion::from_scaled_axis((gyro_bias + nz) * dt);
        }
        // Orientation output: heading error from the disturbed field (lagged), tilt error.
        let b_l = geom.r_l_lab * disturbance_lab(&p_s, e.mag_disturbance);
        let field = m_e + b_l;
        if e.mag_disturbance > 0.0 {
            let target = -wrap(field.y.atan2(field.x) - north_h);
            heading = if i == 0 { target } else { heading + lag_a * (wrap(target - heading)) };
        }
        if tilt_sd > 0.0 {
            let k = tilt_sd * (1.0 - tilt_a * tilt_a).sqrt();
            tilt = tilt * tilt_a + Vector3::new(rng.normal(), rng.normal(), 0.0) * k;
        }
        let q_err = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), heading)
            * UnitQuaternion::from_scaled_axis(Vector3::new(tilt.x, tilt.y, 0.0));
        let mut q_out = q_err * q;
        if let Some(qp) = q_out_prev {
            if qp.coords.dot(&q_out.coords) < 0.0 {
                q_out = UnitQuaternion::new_unchecked(-q_out.into_inner());
            }
        }
        q_out_prev = Some(q_out);
        if dq.w < 0.0 {
            dq = UnitQuaternion::new_unchecked(-dq.into_inner());
        }
        let mag = q.inverse() * field;
        true_quat.push(q);
        heading_error_deg.push(heading.to_degrees());
        q_prev = q;
        v_prev = v;
        // Bluetooth loss: bursts of mean 4 packets, never the first second or the last row.
        if lost_left > 0 {
            lost_left -= 1;
            lost += 1;
            continue;
        }
        if loss_start_p > 0.0 && i > 60 && i + 1 < n && rng.uniform() < loss_start_p {
            let len = 1 + (-(1.0 - rng.uniform()).ln() * 3.0) as usize;
            lost_left = len.min(n - i - 2).saturating_sub(1);
            lost += 1;
            continue;
        }
        let qo = q_out.into_inner();
        let dqi = dq.into_inner();
        rows.push(DotRow {
            packet_counter: i as u64 + 1,
            sample_time_fine_us: start_us.wrapping_add((i as u64 * dt_us) as u32),
            quat: [qo.w, qo.i, qo.j, qo.k],
            dq: [dqi.w, dqi.i, dqi.j, dqi.k],
            dv: [dv.x, dv.y, dv.z],
            mag: [mag.x, mag.y, mag.z],
        });
    }
    ImuSim { rows, n_generated: n, packets_lost: lost, start_us, true_quat, heading_error_deg, dt_us }
}

fn wrap(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    (a + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI
}

/// Simulate the Qualisys file of one trial. `offset_s`: mocap time = IMU time + offset, so the first
/// frame is at world time `−offset_s`.
pub fn simulate_mocap(plan: &TrialPlan, setup: &ImuSetup<'_>, offset_s: f64, rng: &mut Rng) -> MocapSim {
    let p = setup.participant;
    let e = setup.errors;
    let geom = SensorGeom {
        tl: &plan.timeline,
        r_l_lab: UnitQuaternion::identity(),
        r_fs0: p.r_fs,
        lever: p.lever_f_m,
        drift0_rad: setup.drift0_rad,
        drift_rate_radps: setup.drift_rate_radps,
    };
    let mut foot: Vec<(String, Vector3<f64>)> =
        p.markers.walking.iter().filter(|(n, _)| n != "FM2" || plan.kind == TrialKind::Static).cloned().collect();
    if plan.kind == TrialKind::Static {
        foot.push(("FMM".to_string(), p.markers.fmm));
    }
    let cluster: Vec<(String, Vector3<f64>)> =
        CLUSTER_S_MM.iter().map(|(n, c)| (n.to_string(), Vector3::new(c[0], c[1], c[2]) * 1e-3)).collect();
    let mut names: Vec<String> = foot.iter().map(|(n, _)| n.clone()).collect();
    names.extend(cluster.iter().map(|(n, _)| n.clone()));
    let t0 = -offset_s;
    let t_last = plan.t_end_s + if e.sync_offset_max_s > 0.0 { rng.range(-0.3, 0.3) } else { 0.0 };
    let n = ((t_last - t0) * MOCAP_RATE_HZ).floor().max(0.0) as usize + 1;
    let mut frames = Vec::with_capacity(n);
    for j in 0..n {
        let t = t0 + j as f64 / MOCAP_RATE_HZ;
        let (pose, q_ls, p_s) = geom.at(t);
        let mut row = Vec::with_capacity(names.len());
        for (_, m) in &foot {
            let x = pose.point(m) * 1e3;
            row.push(Some([x.x, x.y, x.z]));
        }
        for (_, c) in &cluster {
            let x = (p_s + q_ls * c) * 1e3;
            row.push(Some([x.x, x.y, x.z]));
        }
        if e.marker_noise_mm > 0.0 {
            for v in row.iter_mut().flatten() {
                for c in v.iter_mut() {
                    *c += e.marker_noise_mm * rng.normal();
                }
            }
        }
        frames.push(row);
    }
    // Occlusions: per marker, gaps at a rate of `marker_gaps_per_min`, mean 0.25 s, not before the end
    // of the sync lift (the standing and the lift the synchronisation needs; at least the first 3 s).
    if e.marker_gaps_per_min > 0.0 && plan.kind != TrialKind::Static {
        let rate_per_frame = e.marker_gaps_per_min / 60.0 / MOCAP_RATE_HZ;
        let sync_end_s = plan.sync_lift_s.map_or(0.0, |l| l + 1.6) + offset_s;
        let first = ((sync_end_s * MOCAP_RATE_HZ).ceil().max(0.0) as usize).max(300);
        for m in 0..names.len() {
            let mut j = first;
            while j < n {
                if rng.uniform() < rate_per_frame {
                    let len = 1 + (-(1.0 - rng.uniform()).ln() * 0.25 * MOCAP_RATE_HZ) as usize;
                    for f in frames.iter_mut().skip(j).take(len) {
                        f[m] = None;
                    }
                    j += len;
                }
                j += 1;
            }
        }
    }
    MocapSim { names, frames }
}
