//! Where the PDP overshoot comes from (docs/accuracy.md): one error source at a time on the simulator
//! with every sensor error off, optical calibration, straight strides of NW / TI / TO.
//!
//! `cargo test --test pdp_error_sources -- --ignored --nocapture` prints the table of docs/accuracy.md.

use fpalab::estimate::{self, pdp_corrected as pc};
use fpalab::params::{Method, Params};
use fpalab::simulate::{self, DvFrame, Protocol, SimConfig, SimErrors, TenMinute};
use nalgebra::Vector3;

mod simcommon;
use simcommon::{optical, signals};

struct Variant {
    name: &'static str,
    hanning_s: f64,
    search: pc::PdpSearch,
    point: Point,
}

/// The foot point P the acceleration is carried to.
#[derive(Clone, Copy)]
enum Point {
    /// The sensor's own acceleration (the thesis).
    Sensor,
    /// The heel (foot-frame origin).
    Heel,
    /// The sole point below the sensor (only the sensor's height removed).
    BelowSensor,
    /// The metatarsal heads.
    Mtp,
    /// On the sole, this fraction of the foot length ahead of the heel.
    Sole(f64),
}

/// Per condition (natural, toe-in, toe-out): (error, true FPA, Δyaw PDP → next mid-stance) per stride.
type Rows = [Vec<(f64, f64, f64)>; 3];

fn measure(cfg: &SimConfig, variants: &[Variant]) -> Vec<Rows> {
    let params = Params { method: Method::Both, ..Default::default() };
    let mut out: Vec<Rows> = variants.iter().map(|_| Default::default()).collect();
    for i in 0..cfg.participants {
        let s = simulate::simulate_participant(cfg, i);
        let oc = optical(&s);
        let r_sf = oc.r_fs.inverse();
        let sgn = s.participant.side.sign();
        for (ci, trial) in ["NW", "TI", "TO"].into_iter().enumerate() {
            let sig = signals(&s, trial);
            let t = s.trials.iter().find(|t| t.plan.name == trial).unwrap();
            let base = estimate::run(&sig, &oc, s.participant.side, &params).unwrap();
            let yaw_at = |time: f64| {
                let x = t.plan.timeline.pose(time).r_lab_f * Vector3::x();
                x.y.atan2(x.x)
            };
            for (vi, v) in variants.iter().enumerate() {
                let mut e = base.clone();
                let opts = pc::PdpOptions {
                    hanning_len: Params {
                        pdp: fpalab::params::PdpParams { hanning_span_s: v.hanning_s, ..Default::default() },
                        ..params.clone()
                    }
                    .samples(sig.rate_hz)
                    .hanning_len,
                    search: v.search,
                    lever_s_m: {
                        let l = s.participant.lever_f_m;
                        let p = match v.point {
                            Point::Sensor => None,
                            Point::Heel => Some(Vector3::zeros()),
                            Point::BelowSensor => Some(Vector3::new(l.x, l.y, 0.0)),
                            Point::Mtp => Some(Vector3::new(s.participant.mtp_m, 0.0, 0.0)),
                            Point::Sole(f) => Some(Vector3::new(f * s.participant.mtp_m / 0.72, 0.0, 0.0)),
                        };
                        p.map(|p| r_sf * (l - p))
                    },
                    gravity_mps2: params.trajectory.gravity_mps2,
                    heading_change: None,
                    max_pdp_traj_diff_deg: params.plausibility.max_pdp_traj_diff_deg,
                    drift_correction: false,
                };
                pc::apply(&sig, &e.stance.clone(), &mut e.strides, &mut e.traces, sgn, &opts);
                for st in t.plan.strides.iter().filter(|st| !st.turning) {
                    let Some(x) = e
                        .strides
                        .iter()
                        .find(|x| (x.t_start_s - st.t_start_s).abs() < 0.3 && (x.t_end_s - st.t_end_s).abs() < 0.3)
                    else {
                        continue;
                    };
                    if let (Some(f), Some(k)) = (x.fpa_pdp_deg, x.pdp_sample) {
                        let dyaw = sgn * (yaw_at(st.t_end_s) - yaw_at(sig.time_s[k])).to_degrees();
                        out[vi][ci].push((f - st.fpa_deg, st.fpa_deg, dyaw));
                    }
                }
            }
        }
    }
    out
}

/// Least-squares slope of y on x.
fn slope(xy: &[(f64, f64)]) -> f64 {
    let n = xy.len() as f64;
    let (mx, my) = (xy.iter().map(|p| p.0).sum::<f64>() / n, xy.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

#[test]
#[ignore = "prints the docs/accuracy.md table of PDP error sources (a few minutes in debug)"]
fn pdp_error_source_table() {
    let cfg = SimConfig {
        participants: 4,
        seed: 21,
        protocol: Protocol::Thesis,
        errors: SimErrors::none(),
        ten_minute: TenMinute::None,
        dv_frame: DvFrame::Start,
        ..Default::default()
    };
    let (heel, sensor) = (Point::Heel, Point::Sensor);
    let half = pc::PdpSearch::SecondHalfOfSwing;
    let v = |name, hanning_s, search, point| Variant { name, hanning_s, search, point };
    let variants = [
        v("thesis (sensor, Hanning 0.5 s, 2nd half of swing)", 0.5, half, sensor),
        v("Hanning 0.29 s", 0.29, half, sensor),
        v("Hanning 0.1 s", 0.1, half, sensor),
        v("no smoothing", 0.0001, half, sensor),
        v("search from 56 % of the stride", 0.5, pc::PdpSearch::FromStrideFraction(0.56), sensor),
        v("heel point (α×r + ω×(ω×r) removed)", 0.5, half, heel),
        v("heel point, Hanning 0.29 s", 0.29, half, heel),
        v("heel point, Hanning 0.1 s", 0.1, half, heel),
        v("heel point, from 56 %", 0.5, pc::PdpSearch::FromStrideFraction(0.56), heel),
        v("sole point below the sensor", 0.5, half, Point::BelowSensor),
        v("metatarsal heads", 0.5, half, Point::Mtp),
        v("metatarsal heads, Hanning 0.29 s", 0.29, half, Point::Mtp),
        v("metatarsal heads, Hanning 0.1 s", 0.1, half, Point::Mtp),
        v("metatarsal heads, from 56 %", 0.5, pc::PdpSearch::FromStrideFraction(0.56), Point::Mtp),
        v("sole at 60 % of the foot length", 0.5, half, Point::Sole(0.6)),
        v("sole at 84 % of the foot length", 0.5, half, Point::Sole(0.84)),
    ];
    let rows = measure(&cfg, &variants);
    println!("| PDP variant | natural mean / MAE | toe-in mean / MAE | toe-out mean / MAE | all MAE | slope on FPA | slope on Δyaw |");
    println!("|---|---|---|---|---|---|---|");
    for (v, r) in variants.iter().zip(&rows) {
        let cell = |c: &Vec<(f64, f64, f64)>| {
            let n = c.len() as f64;
            (c.iter().map(|x| x.0).sum::<f64>() / n, c.iter().map(|x| x.0.abs()).sum::<f64>() / n)
        };
        let all: Vec<(f64, f64, f64)> = r.iter().flatten().copied().collect();
        let (_, mae_all) = cell(&all);
        let s_fpa = slope(&all.iter().map(|x| (x.1, x.0)).collect::<Vec<_>>());
        let s_yaw = slope(&all.iter().map(|x| (x.2, x.0)).collect::<Vec<_>>());
        let c: Vec<String> = r
            .iter()
            .map(|c| {
                let (m, a) = cell(c);
                format!("{m:+.2}° / {a:.2}°")
            })
            .collect();
        println!(
            "| {} | {} | {} | {} | {mae_all:.2}° (n {}) | {s_fpa:+.3} | {s_yaw:+.3} |",
            v.name,
            c[0],
            c[1],
            c[2],
            all.len()
        );
    }
}
