//! With the error sources off, the estimator recovers the simulator's true FPA: the trajectory method
//! with the lever-arm correction (`trajectory.lever_arm_correction`, sensor position from the manifest
//! value the simulator writes) within 0.2° on every straight stride, optical and dynamic calibration,
//! both feet; without it (the thesis) it follows the sensor's path exactly; the peak-deceleration
//! method's model error is measured and bounded (it is an approximation, thesis §6.3.2).
//!
//! The recordings go through the same in-memory form the readers produce (`simulate::to_recording`);
//! `simulate_files.rs` repeats this through the written files.

use fpalab::calibration::{self, SensorToFoot};
use fpalab::estimate;
use fpalab::model::Side;
use fpalab::params::{Method, Params};
use fpalab::simulate::{self, Protocol, SessionSim, SimConfig, SimErrors, TenMinute};

mod simcommon;
use simcommon::{dynamic, optical, optical_position, signals};

#[derive(Default, Debug)]
struct Errs {
    traj: Vec<f64>,
    /// Straight strides with both heels inside the walkway limits.
    traj_walkway: Vec<f64>,
    pdp: Vec<f64>,
    missed: usize,
}

/// Per straight truth stride: estimate − truth for both methods.
fn compare(s: &SessionSim, trial: &str, cal: &SensorToFoot, params: &Params, out: &mut Errs) {
    let sig = signals(s, trial);
    let t = s.trials.iter().find(|t| t.plan.name == trial).unwrap();
    let e = estimate::run(&sig, cal, s.participant.side, params).unwrap();
    let lab = simulate::protocol::lab_settings();
    let inside = |y: f64| y >= lab.walkway_min_m && y <= lab.walkway_max_m;
    for st in t.plan.strides.iter().filter(|st| !st.turning) {
        let y_end = st.heel_end_m.y;
        let in_walkway = inside(st.heel_start_m.y) && inside(y_end);
        let m =
            e.strides.iter().find(|x| (x.t_start_s - st.t_start_s).abs() < 0.3 && (x.t_end_s - st.t_end_s).abs() < 0.3);
        match m {
            Some(x) => {
                if let Some(f) = x.fpa_traj_deg {
                    out.traj.push(f - st.fpa_deg);
                    if in_walkway {
                        out.traj_walkway.push(f - st.fpa_deg);
                    }
                }
                if let Some(f) = x.fpa_pdp_deg {
                    out.pdp.push(f - st.fpa_deg);
                }
            }
            None => out.missed += 1,
        }
    }
}

fn stats(v: &[f64]) -> (f64, f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let mae = v.iter().map(|x| x.abs()).sum::<f64>() / n;
    let max = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    (mean, mae, max)
}

struct Summary {
    opt: Errs,
    dyn_: Errs,
    opt_sensor: Vec<f64>,
    /// With the lever-arm correction.
    opt_lever: Errs,
    dyn_lever: Errs,
}

fn run_cohort(dv_frame: simulate::DvFrame) -> Summary {
    let cfg = SimConfig {
        participants: 3,
        seed: 5,
        protocol: Protocol::Short,
        errors: SimErrors::none(),
        ten_minute: TenMinute::None,
        dv_frame,
        dot_dialects: Default::default(),
        ..Default::default()
    };
    let params = Params { method: Method::Both, ..Default::default() };
    let mut opt = Errs::default();
    let mut dyn_ = Errs::default();
    let mut opt_sensor = Vec::new();
    let mut opt_lever = Errs::default();
    let mut dyn_lever = Errs::default();
    let mut sides = Vec::new();
    for i in 0..cfg.participants {
        let s = simulate::simulate_participant(&cfg, i);
        sides.push(s.participant.side);
        let mut lever = params.clone();
        lever.trajectory.lever_arm_correction = true;
        lever.trajectory.sensor_position_in_foot_m = Some(simulate::measured_sensor_position(&cfg, &s.participant));
        let oc = optical(&s);
        // The sensor position in the foot measured from the static markers is the true lever arm.
        let pos = optical_position(&s);
        assert!((pos - s.participant.lever_f_m).norm() < 1e-4, "{pos} vs {}", s.participant.lever_f_m);
        let truth = nalgebra::Rotation3::from(s.participant.r_fs);
        assert!(calibration::angle_between(&oc.r_fs, &truth).to_degrees() < 0.05, "optical calibration off");
        for trial in ["NW", "TI", "TO"] {
            let before = opt.traj.len();
            compare(&s, trial, &oc, &params, &mut opt);
            compare(&s, trial, &oc, &lever, &mut opt_lever);
            // The same strides against the sensor-path truth.
            let t = s.trials.iter().find(|t| t.plan.name == trial).unwrap();
            let sig = signals(&s, trial);
            let e = estimate::run(&sig, &oc, s.participant.side, &params).unwrap();
            for st in t.plan.strides.iter().filter(|st| !st.turning) {
                if let Some(x) = e
                    .strides
                    .iter()
                    .find(|x| (x.t_start_s - st.t_start_s).abs() < 0.3 && (x.t_end_s - st.t_end_s).abs() < 0.3)
                {
                    if let Some(f) = x.fpa_traj_deg {
                        opt_sensor.push(f - st.fpa_sensor_deg);
                    }
                }
            }
            assert_eq!(opt.traj.len() - before, opt_sensor.len() - before);
            let dc = dynamic(&s, &signals(&s, trial), &params);
            assert!(calibration::angle_between(&dc.r_fs, &truth).to_degrees() < 0.1, "dynamic calibration off");
            compare(&s, trial, &dc, &params, &mut dyn_);
            let dcl = dynamic(&s, &signals(&s, trial), &lever);
            compare(&s, trial, &dcl, &lever, &mut dyn_lever);
        }
    }
    assert!(sides.contains(&Side::Left) && sides.contains(&Side::Right));
    for (name, e) in [
        ("optical", &opt),
        ("dynamic", &dyn_),
        ("optical + lever arm", &opt_lever),
        ("dynamic + lever arm", &dyn_lever),
    ] {
        let (tm, tmae, tmax) = stats(&e.traj);
        let (pm, pmae, pmax) = stats(&e.pdp);
        eprintln!(
            "dv frame {dv_frame:?}, {name}: {} straight strides ({} unmatched); trajectory − truth mean {tm:+.3}° MAE {tmae:.3}° max {tmax:.3}°; PDP − truth mean {pm:+.3}° MAE {pmae:.3}° max {pmax:.3}°",
            e.traj.len(),
            e.missed
        );
    }
    let (sm, smae, smax) = stats(&opt_sensor);
    eprintln!(
        "dv frame {dv_frame:?}, optical: trajectory − sensor-path truth mean {sm:+.4}° MAE {smae:.4}° max {smax:.4}°"
    );
    Summary { opt, dyn_, opt_sensor, opt_lever, dyn_lever }
}

/// With the error sources off (device convention: `dv` in the sensor frame at the start of each
/// interval), the trajectory method with the lever-arm correction recovers the heel-to-heel true FPA
/// within 0.2° on every straight stride (gait initiation and the strides into the turns included), with
/// the optical and the dynamic calibration, on left and right feet.
///
/// Without the correction (the thesis) it reproduces the sensor-path FPA within 0.02°; against the
/// heel-to-heel truth the lever arm shows: the sensor sits ≈ 0.11 m in front of the heel, and a yaw
/// change Δψ between the two mid-stances moves its path sideways by ≈ 0.11·Δψ.
#[test]
fn errors_off_estimator_recovers_true_fpa() {
    let s = run_cohort(simulate::DvFrame::Start);
    for (name, e) in [("optical + lever arm", &s.opt_lever), ("dynamic + lever arm", &s.dyn_lever)] {
        assert_eq!(e.missed, 0, "{name}: straight truth strides the estimator did not find");
        assert!(e.traj.len() >= 30, "{name}: too few strides ({})", e.traj.len());
        let worst = e.traj.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(worst < 0.2, "{name}: worst straight stride trajectory − heel truth {worst}°");
    }
    // The lever arm is what made the difference: without the correction the worst stride is further off.
    let (_, _, off_max) = stats(&s.opt.traj);
    let (_, _, on_max) = stats(&s.opt_lever.traj);
    assert!(off_max > on_max, "lever-arm correction did not improve the worst stride ({off_max}° → {on_max}°)");
    for (name, e) in [("optical", &s.opt), ("dynamic", &s.dyn_)] {
        assert_eq!(e.missed, 0, "{name}: straight truth strides the estimator did not find");
        assert!(e.traj.len() >= 30, "{name}: too few strides ({})", e.traj.len());
        let (_, wmae, wmax) = stats(&e.traj_walkway);
        eprintln!(
            "{name}: {} straight strides in the walkway: trajectory − truth MAE {wmae:.3}° max {wmax:.3}°",
            e.traj_walkway.len()
        );
        assert!(e.traj_walkway.len() >= 5, "{name}: too few walkway strides");
        // Lever arm (see above): ≈ 0.1° SD with realistic foot-placement variability.
        assert!(wmae < 0.2 && wmax < 0.5, "{name}: trajectory − heel truth in the walkway MAE {wmae}° max {wmax}°");
        let (_, tmae, tmax) = stats(&e.traj);
        assert!(tmae < 0.3 && tmax < 1.0, "{name}: trajectory − heel truth MAE {tmae} max {tmax}");
        let (_, pmae, pmax) = stats(&e.pdp);
        // PDP (thesis variant, no lever-arm correction): docs/accuracy.md §1 measures its model error on
        // this simulator with errors off as ≈ 15 % of the FPA (slope 0.150), MAE 2.49° over 222 strides
        // of NW/TI/TO. This cohort (54 strides, printed above) gave MAE 2.72°, max 6.30°. Bounds: MAE
        // ≤ 3.0° (the 222-stride figure plus the spread of a 54-stride sample), max ≤ 8° (15 % of a
        // 40° toe-out plus 2° of stride-to-stride scatter). A broken PDP (wrong sign, wrong frame,
        // wrong window) is off by tens of degrees.
        assert!(pmae < 3.0 && pmax < 8.0, "{name}: PDP error MAE {pmae} max {pmax}");
    }
    let (_, _, smax) = stats(&s.opt_sensor);
    assert!(smax < 0.02, "trajectory − sensor-path truth max {smax}°");
}
