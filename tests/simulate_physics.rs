//! The simulated motion and IMU signals are physically consistent and in the published ranges.

use fpalab::simulate::{self, protocol::TrialKind, sensor, Protocol, SimConfig, SimErrors, TenMinute};
use nalgebra::{UnitQuaternion, Vector3};

fn cfg(errors: SimErrors) -> SimConfig {
    SimConfig {
        participants: 2,
        seed: 11,
        protocol: Protocol::Short,
        errors,
        ten_minute: TenMinute::None,
        dv_frame: simulate::DvFrame::Start,
        dot_dialects: Default::default(),
        ..Default::default()
    }
}

#[test]
fn specific_force_at_rest_is_gravity_up_and_dq_is_identity() {
    let s = simulate::simulate_participant(&cfg(SimErrors::none()), 0);
    let st = &s.trials[0];
    assert_eq!(st.plan.kind, TrialKind::Static);
    let dt = sensor::DOT_DT_US as f64 * 1e-6;
    for (r, q) in st.imu.rows.iter().zip(&st.imu.true_quat) {
        let f_s = Vector3::new(r.dv[0], r.dv[1], r.dv[2]) / dt;
        let f_l = q * f_s;
        assert!((f_l - Vector3::new(0.0, 0.0, 9.81)).norm() < 2e-3, "{f_l}");
        assert!((r.dq[0] - 1.0).abs() < 1e-9);
    }
}

#[test]
fn increments_integrate_back_to_the_pose() {
    // Strapdown: q_k = q_{k-1}·dq_k reproduces the true orientation; v_k = v_{k-1} + R_{k-1}·dv_k − g·dt
    // returns to rest at every stance, and the integrated position follows the true sensor path.
    let c = cfg(SimErrors::none());
    let s = simulate::simulate_participant(&c, 1);
    let t = s.trials.iter().find(|t| t.plan.name == "NW").unwrap();
    let dt = sensor::DOT_DT_US as f64 * 1e-6;
    let q0 = t.imu.true_quat[0];
    let mut q = q0;
    let mut v = Vector3::zeros();
    let mut pos = Vector3::zeros();
    let lever = s.participant.lever_f_m;
    let r_l_lab =
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), fpalab::simulate::protocol::LAB_YAW_IN_L_DEG.to_radians());
    let p_true = |tt: f64| r_l_lab * t.plan.timeline.pose(tt).point(&lever);
    let p0 = p_true(0.0);
    let mut max_q_err: f64 = 0.0;
    let mut max_p_err: f64 = 0.0;
    for (k, r) in t.imu.rows.iter().enumerate().skip(1) {
        let dq = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.dq[0], r.dq[1], r.dq[2], r.dq[3]));
        let dv = Vector3::new(r.dv[0], r.dv[1], r.dv[2]);
        let v_new = v + q * dv - Vector3::new(0.0, 0.0, 9.81 * dt);
        pos += (v + v_new) * (0.5 * dt);
        v = v_new;
        q *= dq;
        max_q_err = max_q_err.max(q.angle_to(&t.imu.true_quat[k]));
        max_p_err = max_p_err.max((pos - (p_true(k as f64 * dt) - p0)).norm());
    }
    assert!(max_q_err < 1e-4, "orientation from dq drifts {max_q_err} rad");
    // 6-decimal dv over ~40 s and trapezoidal position: cm-level at most.
    assert!(max_p_err < 0.05, "strapdown position error {max_p_err} m");
    assert!(v.norm() < 0.01, "velocity at the final rest {v}");
}

#[test]
fn gait_kinematics_in_published_ranges_and_smooth() {
    let c = cfg(SimErrors::none());
    let s = simulate::simulate_participant(&c, 0);
    let p = &s.participant;
    let t = s.trials.iter().find(|t| t.plan.name == "NW").unwrap();
    let tl = &t.plan.timeline;
    let h = 1.0 / 1200.0;
    let (mut vmax, mut pitch_min, mut pitch_max, mut jump_max, mut heel_min, mut toe_min): (
        f64,
        f64,
        f64,
        f64,
        f64,
        f64,
    ) = (0.0, 0.0, 0.0, 0.0, 1.0, 1.0);
    let pos = |tt: f64| tl.pose(tt).point(&p.lever_f_m);
    let acc = |tt: f64| (pos(tt + h) - pos(tt) * 2.0 + pos(tt - h)) / (h * h);
    let mut tt = 5.0;
    let mut prev_acc = acc(tt);
    while tt < t.plan.t_end_s {
        let pose = tl.pose(tt);
        let v = (pos(tt + h) - pos(tt - h)) / (2.0 * h);
        vmax = vmax.max(v.norm());
        let x = pose.r_lab_f * Vector3::x();
        let pitch = (-x.z).asin().to_degrees();
        pitch_min = pitch_min.min(pitch);
        pitch_max = pitch_max.max(pitch);
        heel_min = heel_min.min(pose.p_lab_m.z);
        toe_min = toe_min.min(pose.point(&Vector3::new(p.mtp_m, 0.0, 0.0)).z);
        let a = acc(tt);
        jump_max = jump_max.max((a - prev_acc).norm());
        prev_acc = a;
        tt += h;
    }
    eprintln!("peak sensor speed {vmax:.2} m/s, pitch {pitch_min:.1}..{pitch_max:.1} deg, max |Δa| per 1/1200 s {jump_max:.2} m/s², heel min z {heel_min:.4}, MTP min z {toe_min:.4}");
    assert!((3.0..6.0).contains(&vmax), "peak swing speed {vmax}");
    assert!((-30.0..-15.0).contains(&pitch_min), "{pitch_min}");
    assert!((45.0..70.0).contains(&pitch_max), "{pitch_max}");
    // C²: no steps in the acceleration (a step would show as a jump of many m/s² between samples).
    assert!(jump_max < 3.0, "acceleration jumps by {jump_max} m/s² within 1/1200 s");
    assert!(heel_min > -1e-6 && toe_min > -0.005, "foot below the floor: heel {heel_min}, MTP {toe_min}");
}

#[test]
fn deterministic_for_a_seed_and_seed_matters() {
    let c = cfg(SimErrors::realistic());
    let a = simulate::session_files(&c, &simulate::simulate_participant(&c, 0));
    let b = simulate::session_files(&c, &simulate::simulate_participant(&c, 0));
    assert_eq!(a, b);
    let mut c2 = c.clone();
    c2.seed = 12;
    let d = simulate::session_files(&c2, &simulate::simulate_participant(&c2, 0));
    assert_ne!(a[0].1, d[0].1);
}

#[test]
fn error_sources_do_what_they_say() {
    let base = cfg(SimErrors::none());
    // Packet loss: rows missing, counter jumps.
    let mut c = base.clone();
    c.errors = SimErrors::only("packet_loss").unwrap();
    let s = simulate::simulate_participant(&c, 0);
    let t = &s.trials[2];
    assert!(t.imu.packets_lost > 0);
    assert_eq!(t.imu.rows.len() + t.imu.packets_lost, t.imu.n_generated);
    assert!(t.imu.rows.windows(2).any(|w| w[1].packet_counter > w[0].packet_counter + 1));
    // SampleTimeFine wrap inside every trial.
    c.errors = SimErrors::only("sample_time_wrap").unwrap();
    let s = simulate::simulate_participant(&c, 0);
    for t in &s.trials {
        assert!(t.imu.rows.windows(2).any(|w| w[1].sample_time_fine_us < w[0].sample_time_fine_us), "{}", t.plan.name);
    }
    // Magnetic disturbance: heading error larger near the walkway ends than in the middle.
    c.errors = SimErrors::only("magnetic_heading").unwrap();
    let s = simulate::simulate_participant(&c, 0);
    let t = s.trials.iter().find(|t| t.plan.name == "NW").unwrap();
    let max_err = t.imu.heading_error_deg.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(max_err > 1.0, "heading error {max_err}");
    // Sync offset non-zero and within its bound.
    c.errors = SimErrors::only("sync_offset").unwrap();
    let s = simulate::simulate_participant(&c, 0);
    assert!(s.trials.iter().filter(|t| t.mocap.is_some()).all(|t| t.sync_offset_s.abs() <= 1.0));
    assert!(s.trials.iter().any(|t| t.sync_offset_s.abs() > 1e-3));
    // Marker gaps.
    c.errors = SimErrors::only("marker_noise_and_gaps").unwrap().scaled(10.0);
    let s = simulate::simulate_participant(&c, 0);
    let m = s.trials[2].mocap.as_ref().unwrap();
    assert!(m.frames.iter().any(|f| f.iter().any(|x| x.is_none())));
}

/// Peak angular rate per stride (the swing's sagittal peak dominates |ω|), from the DOT `dq` as a reader
/// sees it: median over straight strides within the published 400–650 °/s for comfortable walking
/// (docs/simulator.md gives the sources), and every stride below 900 °/s.
#[test]
fn peak_swing_angular_rate_in_published_range() {
    let c = cfg(SimErrors::none());
    let dt = sensor::DOT_DT_US as f64 * 1e-6;
    let mut peaks = Vec::new();
    for i in 0..c.participants {
        let s = simulate::simulate_participant(&c, i);
        for t in s.trials.iter().filter(|t| t.plan.kind == TrialKind::Walking) {
            let rate: Vec<f64> =
                t.imu.rows.iter().map(|r| 2.0 * r.dq[0].clamp(-1.0, 1.0).acos() / dt).map(f64::to_degrees).collect();
            for st in t.plan.strides.iter().filter(|st| !st.turning) {
                let (a, b) = ((st.t_start_s / dt) as usize, ((st.t_end_s / dt) as usize).min(rate.len()));
                peaks.push(rate[a..b].iter().fold(0.0f64, |m, x| m.max(*x)));
            }
        }
    }
    peaks.sort_by(f64::total_cmp);
    let q = |f: f64| peaks[((peaks.len() - 1) as f64 * f).round() as usize];
    eprintln!(
        "peak |ω| per straight stride: p10 {:.0}, median {:.0}, p90 {:.0}, max {:.0} °/s ({} strides)",
        q(0.1),
        q(0.5),
        q(0.9),
        q(1.0),
        peaks.len()
    );
    assert!((400.0..650.0).contains(&q(0.5)), "median peak angular rate {} °/s", q(0.5));
    assert!(q(1.0) < 900.0, "largest peak angular rate {} °/s", q(1.0));
}

/// Truth bookkeeping: every stride ends where the next one starts, and the last stride ends on the
/// footfall where the foot stands at the end of the trial (walking back along −y too).
#[test]
fn truth_strides_chain_and_the_last_ends_on_the_final_footfall() {
    let c = cfg(SimErrors::none());
    for i in 0..c.participants {
        let s = simulate::simulate_participant(&c, i);
        for t in s.trials.iter().filter(|t| t.plan.kind == TrialKind::Walking) {
            let st = &t.plan.strides;
            for w in st.windows(2) {
                assert!((w[0].heel_end_m - w[1].heel_start_m).norm() < 1e-12, "{}", t.plan.name);
            }
            let last = st.last().unwrap();
            let final_heel = t.plan.timeline.pose(t.plan.t_end_s).p_lab_m;
            assert!(
                (last.heel_end_m - final_heel).norm() < 1e-9,
                "{}: {} vs {final_heel}",
                t.plan.name,
                last.heel_end_m
            );
            let d = last.heel_end_m - last.heel_start_m;
            assert!((d.xy().norm() - last.length_m).abs() < 1e-9);
        }
    }
}
