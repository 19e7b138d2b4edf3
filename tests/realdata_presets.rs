//! The named parameter sets on real walking: the gaitmap example (NilsPod on the lateral side of each
//! shoe, 204.8 Hz raw acc + gyro, strapdown orientation, fixture calibration), FPA per straight stride
//! against the foot markers after one constant offset per foot (docs/realdata.md). The target
//! for the corrected PDP: MAE ≤ the trajectory MAE + 0.3°. Bounds: first measured value + 0.1°.

mod realdata_common;
use fpalab::analysis;
use fpalab::io::generic::{self, Preset};
use fpalab::model::{ImuRecording, MarkerNames, MocapRecording};
use fpalab::params::{self, CalibrationMode};
use realdata_common::*;
use std::path::PathBuf;

/// The gaitmap walk of one foot: the IMU file and its recording, the markers and their names, and the
/// marker strides.
struct Walk {
    path: PathBuf,
    rec: ImuRecording,
    mocap: MocapRecording,
    names: MarkerNames,
    ms: Vec<MarkerStride>,
}

fn walk(foot: Preset) -> Walk {
    let path = data("gaitmap/imu_sample.csv");
    let rec = generic::read_with_preset(&path, foot).unwrap();
    let (layout, names) = foot.markers().unwrap();
    let mocap = generic::read_marker_csv(&data("gaitmap/mocap_sample.csv"), &layout).unwrap();
    let ms = marker_strides(&mocap, &names.heel, names.toe.as_deref().unwrap(), foot.side().unwrap());
    Walk { path, rec, mocap, names, ms }
}

/// (trajectory MAE, PDP MAE, straight strides) of `preset` on one foot at `hz` (0 = the native 204.8 Hz,
/// else resampled), sensor position `pos` (None = the default), one PDP correction switched off: `off` =
/// `"heading-change"` or `"drift"` (`""` = none).
fn run(foot: Preset, preset: &str, hz: f64, pos: Option<[f64; 3]>, off: &str) -> (f64, f64, usize) {
    let side = foot.side().unwrap();
    let Walk { path, rec, ms, .. } = walk(foot);
    let mut p = params::preset(preset).unwrap();
    p.calibration = CalibrationMode::Fixture;
    p.orientation.resample_hz = hz;
    p.trajectory.sensor_position_in_foot_m = pos;
    match off {
        "heading-change" => p.pdp.heading_change_correction = false,
        "drift" => p.pdp.drift_correction = false,
        _ => {}
    }
    let a = analysis::analyze_raw(&path, rec, side, &p).unwrap();
    let has_warning = a.warnings.iter().any(|w| w.contains("default"));
    let lever = p.pdp.lever_arm_correction || p.trajectory.lever_arm_correction;
    assert_eq!(has_warning, lever && pos.is_none(), "{:?}", a.warnings);
    let traj = figures(&pair(&a.estimate, &ms, false));
    let pdp = figures(&pair(&a.estimate, &ms, true));
    eprintln!(
        "{foot:?} {hz} Hz {preset}{} position {pos:?}: trajectory SD {:.2} MAE {:.2} | PDP SD {:.2} MAE {:.2} (n {})",
        if off.is_empty() { String::new() } else { format!(" without {off}") },
        traj.sd_deg,
        traj.mae_deg,
        pdp.sd_deg,
        pdp.mae_deg,
        traj.n
    );
    (traj.mae_deg, pdp.mae_deg, traj.n)
}

/// Measured (2026-12-20, with `stance.signal_mean_s`; fixture calibration, strapdown, default sensor position),
/// MAE in °:
///
/// | foot | rate | heijs2023 traj / PDP | tan2021 traj / PDP | fpalab traj / PDP | fpalab PDP without heading-change | without drift |
/// |---|---|---|---|---|---|---|
/// | left | 204.8 Hz | 1.01 / 1.28 | 0.94 / 1.05 | 0.99 / 0.86 | 0.88 | 1.10 |
/// | left | 60 Hz | 1.07 / 1.36 | 1.03 / 1.11 | 1.07 / 0.91 | 0.93 | 1.16 |
/// | right | 204.8 Hz | 0.91 / 1.67 | 0.90 / 1.56 | 0.85 / 1.04 | 1.11 | 1.41 |
/// | right | 60 Hz | 0.84 / 1.60 | 0.89 / 1.48 | 0.82 / 1.11 | 1.19 | 1.51 |
///
/// The target (corrected PDP ≤ trajectory + 0.3°) holds on both feet since the drift correction
/// (`pdp.drift_correction`, docs/accuracy.md §7): right 1.045° vs 1.147°, 60 Hz 1.115° vs 1.124°. Bounds:
/// the fpalab values + 0.1°; the target itself at 204.8 Hz (at 60 Hz + 0.1°); the corrected PDP no worse
/// than the thesis PDP; each PDP correction no worse than without it by more than 0.1° (the rule it was
/// adopted by).
#[test]
fn presets_on_gaitmap() {
    // The sensor on the lateral side of the shoe (foot frame: y left, so +y on the left foot), at a
    // guessed position; the default is an instep DOT.
    let bounds = [
        (Preset::GaitmapLeft, 0.0, [0.10, 0.045, 0.04], 1.09, 0.96),
        (Preset::GaitmapLeft, 60.0, [0.10, 0.045, 0.04], 1.17, 1.01),
        (Preset::GaitmapRight, 0.0, [0.10, -0.045, 0.04], 0.95, 1.14),
        (Preset::GaitmapRight, 60.0, [0.10, -0.045, 0.04], 0.92, 1.22),
    ];
    let readme = std::fs::read_to_string(data("../../README.md")).unwrap();
    for (foot, hz, lateral, traj_bound, pdp_bound) in bounds {
        let mut measured = Vec::new();
        for set in ["heijs2023", "tan2021", "fpalab"] {
            let (t, p, n) = run(foot, set, hz, None, "");
            measured.push((set, t, p, n));
        }
        let (_, _, thesis_pdp, _) = measured[0];
        let (_, t, p, n) = measured[2];
        if hz == 0.0 {
            // The README accuracy table's gaitmap columns (rounded to 0.01°) are what is measured here.
            let col = if foot == Preset::GaitmapLeft { 6 } else { 7 };
            for (set, t, p, _) in &measured {
                for (method, got) in [("PDP", p), ("trajectory", t)] {
                    let line = readme.lines().find(|l| l.starts_with(&format!("| {set} | {method}"))).unwrap();
                    let cell: f64 = line.split('|').nth(col + 3).unwrap().trim().parse().unwrap();
                    assert!(
                        (cell - got).abs() <= 0.005 + 1e-9,
                        "README {set} {method} {foot:?}: {cell} but measured {got:.3}"
                    );
                }
            }
        }
        let (_, p_no_hc, _) = run(foot, "fpalab", hz, None, "heading-change");
        let (_, p_no_drift, _) = run(foot, "fpalab", hz, None, "drift");
        assert!(n >= 20);
        assert!(t <= traj_bound && p <= pdp_bound, "{foot:?} {hz} Hz: fpalab trajectory {t:.2}°, PDP {p:.2}°");
        assert!(p <= thesis_pdp, "{foot:?} {hz} Hz: corrected PDP {p:.2}° vs thesis {thesis_pdp:.2}°");
        assert!(p <= p_no_hc + 0.1, "{foot:?} {hz} Hz: heading-change correction {p:.2}° vs without {p_no_hc:.2}°");
        assert!(p <= p_no_drift + 0.1, "{foot:?} {hz} Hz: drift correction {p:.2}° vs without {p_no_drift:.2}°");
        // The target, on the recording as it is (204.8 Hz); at 60 Hz within the +0.1° tolerance.
        let slack = if hz == 0.0 { 0.0 } else { 0.1 };
        eprintln!("{foot:?} {hz} Hz target: fpalab PDP {p:.3}° vs trajectory + 0.3° = {:.3}°", t + 0.3);
        assert!(p <= t + 0.3 + slack, "{foot:?} {hz} Hz: corrected PDP MAE {p:.3}° vs trajectory {t:.3}°");
        if hz == 0.0 {
            let (t2, p2, _) = run(foot, "fpalab", hz, Some(lateral), "");
            eprintln!("{foot:?} fpalab, lateral position guess: trajectory {t2:.2}°, PDP {p2:.2}°");
        }
    }
}

/// Per-stride diagnostics of the corrected PDP on gaitmap (docs/accuracy.md §6): what varies from stride
/// to stride. `cargo test --test realdata_presets -- --ignored --nocapture pdp_scatter`.
#[test]
#[ignore = "prints the per-stride PDP diagnostics of docs/accuracy.md"]
fn pdp_scatter_per_stride() {
    use fpalab::signal::inertial::SampleSource;
    use nalgebra::Vector3;
    for (foot, hz) in [(Preset::GaitmapLeft, 0.0), (Preset::GaitmapRight, 0.0), (Preset::GaitmapRight, 60.0)] {
        let side = foot.side().unwrap();
        let sgn = side.sign();
        let Walk { path, rec, mocap, names, ms } = walk(foot);
        let mut p = params::preset("fpalab").unwrap();
        p.calibration = CalibrationMode::Fixture;
        p.orientation.resample_hz = hz;
        // §6 was measured before the drift correction (§7): without it.
        p.pdp.drift_correction = false;
        // The scatter as it was before the heading-change correction; the `geometric` column is that
        // correction (`pdp.heading_change_correction`) applied by hand.
        p.pdp.heading_change_correction = false;
        let a = analysis::analyze_raw(&path, rec, side, &p).unwrap();
        let e = &a.estimate;
        let sig = &a.signals;
        let rate = sig.rate_hz;
        let foot_x_s = e.sensor_to_foot.r_fs.inverse() * Vector3::x();
        let heading = |i: usize| {
            let x = sig.quat_ls(i) * foot_x_s;
            x.y.atan2(x.x)
        };
        // Marker foot point (72 % of heel → toe) and its Hanning-smoothed acceleration (0.5 s), lab, m/s².
        let h = &mocap.marker(&names.heel).unwrap().positions_m;
        let t = &mocap.marker(names.toe.as_deref().unwrap()).unwrap().positions_m;
        let mr = mocap.rate_hz;
        let mp: Vec<Option<Vector3<f64>>> = (0..h.len()).map(|i| Some(h[i]? + (t[i]? - h[i]?) * 0.72)).collect();
        let macc = |i: usize, span: usize| -> Option<Vector3<f64>> {
            let mut s = Vector3::zeros();
            let mut w = 0.0;
            for j in i.checked_sub(span)?..=i + span {
                let (a0, a1, a2) =
                    (mp.get(j.checked_sub(1)?)?.as_ref()?, mp.get(j)?.as_ref()?, mp.get(j + 1)?.as_ref()?);
                let x = (j as f64 - i as f64) / (span as f64 + 1.0);
                let wt = 0.5 * (1.0 + (std::f64::consts::PI * x).cos());
                s += (a2 - 2.0 * a1 + a0) * mr * mr * wt;
                w += wt;
            }
            Some(s / w)
        };
        let ang =
            |a: &Vector3<f64>, b: &Vector3<f64>| (a.x * b.y - a.y * b.x).atan2(a.x * b.x + a.y * b.y).to_degrees();
        let pairs = pair(e, &ms, true);
        struct Row {
            t: f64,
            e_pdp: f64,
            e_traj: f64,
            pos: f64,
            peak: f64,
            width_ms: f64,
            spread: f64,
            dyaw: f64,
            mean_dir: [f64; 3],
            marker_pdp: Option<f64>,
            fpa_marker: f64,
            dpsi: f64,
            geo: f64,
        }
        let mut rows = Vec::new();
        for pr in pairs.iter().filter(|p| !p.turn) {
            let k = e.strides.iter().position(|s| s.t_start_s == pr.t_start_s).unwrap();
            let s = &e.strides[k];
            let m = ms.iter().find(|m| (m.t_start_s - s.t_start_s).abs() < 0.25).unwrap();
            let traj = s.fpa_traj_deg.unwrap();
            let i = s.pdp_sample.unwrap();
            let containing = |i: usize| e.stance.stances.iter().find(|st| st.contains(i)).copied();
            let lo = containing(s.start).map_or(s.start, |st| st.end) + 1;
            let hi = containing(s.end).map_or(s.end, |st| st.start);
            let sm = &e.traces.free_acc_smooth_f_mps2[e.traces.offsets[k]..e.traces.offsets[k + 1]];
            let ax = |j: usize| sm[j - s.start].x;
            let peak = -ax(i);
            let (mut l, mut r) = (i, i);
            while l > lo && -ax(l - 1) >= 0.5 * peak {
                l -= 1;
            }
            while r + 1 < hi && -ax(r + 1) >= 0.5 * peak {
                r += 1;
            }
            let dir = |j: usize| (sgn * sm[j - s.start].y / sm[j - s.start].x).atan().to_degrees();
            let wsum: f64 = (l..=r).map(|j| -ax(j)).sum();
            let wmean = (l..=r).map(|j| -ax(j) * dir(j)).sum::<f64>() / wsum;
            let spread = ((l..=r).map(|j| -ax(j) * (dir(j) - wmean).powi(2)).sum::<f64>() / wsum).sqrt();
            // Mean acceleration vector over the samples where the deceleration exceeds f × its peak.
            let mean_dir = [0.25, 0.5, 0.75].map(|f| {
                let (mut l, mut r) = (i, i);
                while l > lo && -ax(l - 1) >= f * peak {
                    l -= 1;
                }
                while r + 1 < hi && -ax(r + 1) >= f * peak {
                    r += 1;
                }
                let v: Vector3<f64> = (l..=r).map(|j| sm[j - s.start] * (-ax(j))).sum();
                (sgn * v.y / v.x).atan().to_degrees()
            });
            let wrap = |d: f64| (d + 540.0).rem_euclid(360.0) - 180.0;
            let dyaw = sgn * wrap((heading(s.end) - heading(i)).to_degrees());
            let dpsi = wrap((heading(s.end) - heading(s.start)).to_degrees());
            // P's own stance-to-stance displacement turns from the heel's by p_x·Δψ/L.
            let geo = pr.imu_deg - pr.marker_deg - sgn * 0.19 * dpsi / s.stride_length_m;
            // Marker PDP: the foot point's smoothed acceleration at the IMU's PDP time, in the foot-flat frame
            // of the marker stride start (foot vector heel → toe).
            let mi = (sig.time_s(i) * mr).round() as usize;
            let ms_i = (m.t_start_s * mr).round() as usize;
            let marker_pdp = (|| {
                let fa = h[ms_i]?;
                let fv = t[ms_i]? - fa;
                let fv = Vector3::new(fv.x, fv.y, 0.0);
                let acc = macc(mi, (0.25 * mr) as usize)?;
                let walk = -Vector3::new(acc.x, acc.y, 0.0);
                Some(sgn * ang(&fv, &walk))
            })();
            rows.push(Row {
                t: s.t_start_s,
                e_pdp: pr.imu_deg - pr.marker_deg,
                e_traj: traj - m.fpa_deg,
                pos: (i - lo) as f64 / (hi - lo) as f64,
                peak,
                width_ms: (r - l + 1) as f64 / rate * 1000.0,
                spread,
                dyaw,
                mean_dir: mean_dir.map(|d| d - m.fpa_deg),
                marker_pdp: marker_pdp.map(|x| x - m.fpa_deg),
                fpa_marker: m.fpa_deg,
                dpsi,
                geo,
            });
        }
        let n = rows.len() as f64;
        let demean = |v: Vec<f64>| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            v.into_iter().map(|x| x - m).collect::<Vec<_>>()
        };
        let ep = demean(rows.iter().map(|r| r.e_pdp).collect());
        let et = demean(rows.iter().map(|r| r.e_traj).collect());
        let em = demean(rows.iter().map(|r| r.marker_pdp.unwrap_or(f64::NAN)).collect());
        let eg = demean(rows.iter().map(|r| r.geo).collect());
        let md: Vec<Vec<f64>> = (0..3).map(|q| demean(rows.iter().map(|r| r.mean_dir[q]).collect())).collect();
        println!("{foot:?} {} Hz: {} straight strides", rate, rows.len());
        println!("| t s | PDP err | traj err | marker-PDP err | mean>25% | mean>50% | mean>75% | pos in swing | peak m/s² | >½peak ms | dir spread ° | Δyaw PDP→mid ° | marker FPA |");
        for (k, r) in rows.iter().enumerate() {
            println!(
                "| {:.2} | {:+.2} | {:+.2} | {:+.2} | {:+.2} | {:+.2} | {:+.2} | {:.2} | {:.1} | {:.0} | {:.2} | {:+.2} | {:.1} |",
                r.t, ep[k], et[k], em[k], md[0][k], md[1][k], md[2][k], r.pos, r.peak, r.width_ms, r.spread, r.dyaw, r.fpa_marker
            );
        }
        let mae = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64;
        let sd = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / (v.len() as f64 - 1.0)).sqrt();
        let corr = |x: &[f64], y: &[f64]| {
            let mx = x.iter().sum::<f64>() / n;
            let my = y.iter().sum::<f64>() / n;
            let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
            let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
            let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
            sxy / (sxx * syy).sqrt()
        };
        println!("MAE / SD: PDP {:.2}/{:.2}, traj {:.2}/{:.2}, marker-PDP {:.2}/{:.2}, mean>25% {:.2}/{:.2}, mean>50% {:.2}/{:.2}, mean>75% {:.2}/{:.2}",
            mae(&ep), sd(&ep), mae(&et), sd(&et), mae(&em), sd(&em), mae(&md[0]), sd(&md[0]), mae(&md[1]), sd(&md[1]), mae(&md[2]), sd(&md[2]));
        let col = |f: &dyn Fn(&Row) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
        println!(
            "stride Δψ SD {:.2}°, corr(PDP err, Δψ) {:+.2}, corr(traj err, Δψ) {:+.2}; geometric P→heel correction: MAE {:.2} SD {:.2}",
            sd(&demean(col(&|r| r.dpsi))), corr(&ep, &col(&|r| r.dpsi)), corr(&et, &col(&|r| r.dpsi)), mae(&eg), sd(&eg)
        );
        println!(
            "corr(PDP err, ·): traj err {:+.2}, marker-PDP err {:+.2}, pos {:+.2}, peak {:+.2}, width {:+.2}, spread {:+.2}, Δyaw {:+.2}, marker FPA {:+.2}; corr(|PDP err|, spread) {:+.2}, (|PDP err|, width) {:+.2}",
            corr(&ep, &et), corr(&ep, &em), corr(&ep, &col(&|r| r.pos)), corr(&ep, &col(&|r| r.peak)),
            corr(&ep, &col(&|r| r.width_ms)), corr(&ep, &col(&|r| r.spread)), corr(&ep, &col(&|r| r.dyaw)),
            corr(&ep, &col(&|r| r.fpa_marker)),
            corr(&ep.iter().map(|x| x.abs()).collect::<Vec<_>>(), &col(&|r| r.spread)),
            corr(&ep.iter().map(|x| x.abs()).collect::<Vec<_>>(), &col(&|r| r.width_ms)),
        );
    }
}

/// Sensitivity of the corrected PDP on gaitmap to its settings (docs/accuracy.md §6).
#[test]
#[ignore = "prints the gaitmap PDP sensitivity table of docs/accuracy.md"]
fn pdp_sensitivity_on_gaitmap() {
    use fpalab::params::{OrientationSource, Params};
    type Tweak = Box<dyn Fn(&mut Params, f64)>;
    let tweaks: Vec<(&str, Tweak)> = vec![
        ("fpalab without drift", Box::new(|_, _| {})),
        ("fpalab without heading-change", Box::new(|p, _| p.pdp.heading_change_correction = false)),
        (
            "thesis PDP (no transport, no heading-change)",
            Box::new(|p, _| {
                p.pdp.lever_arm_correction = false;
                p.pdp.heading_change_correction = false;
            }),
        ),
        ("thesis PDP + heading-change", Box::new(|p, _| p.pdp.lever_arm_correction = false)),
        ("foot point heel", Box::new(|p, _| p.pdp.foot_point_m = Some([0.0, 0.0, 0.0]))),
        ("foot point 0.15 m", Box::new(|p, _| p.pdp.foot_point_m = Some([0.15, 0.0, 0.0]))),
        ("foot point 0.23 m", Box::new(|p, _| p.pdp.foot_point_m = Some([0.23, 0.0, 0.0]))),
        ("Hanning 0.29 s", Box::new(|p, _| p.pdp.hanning_span_s = 0.29)),
        ("Hanning 0.7 s", Box::new(|p, _| p.pdp.hanning_span_s = 0.7)),
        ("search from 56 %", Box::new(|p, _| p.pdp.search_start_fraction = 0.56)),
        ("VQF orientation", Box::new(|p, _| p.orientation.source = OrientationSource::Vqf)),
        (
            "VQF orientation + drift correction",
            Box::new(|p, _| {
                p.orientation.source = OrientationSource::Vqf;
                p.pdp.drift_correction = true;
            }),
        ),
        ("sensor lateral", Box::new(|p, y| p.trajectory.sensor_position_in_foot_m = Some([0.10, y * 0.045, 0.04]))),
        ("heading stance-mean", Box::new(|p, _| p.heading_reference = fpalab::params::HeadingReference::StanceMean)),
        ("drift correction (= fpalab)", Box::new(|p, _| p.pdp.drift_correction = true)),
        (
            "thesis PDP + drift correction",
            Box::new(|p, _| {
                p.pdp.lever_arm_correction = false;
                p.pdp.heading_change_correction = false;
                p.pdp.drift_correction = true;
            }),
        ),
        (
            "drift correction without heading-change",
            Box::new(|p, _| {
                p.pdp.heading_change_correction = false;
                p.pdp.drift_correction = true;
            }),
        ),
    ];
    for (name, t) in &tweaks {
        for hz in [0.0, 60.0] {
            let mut line = format!("| {name} | {} |", if hz > 0.0 { "60 Hz" } else { "204.8 Hz" });
            for foot in [Preset::GaitmapLeft, Preset::GaitmapRight] {
                let side = foot.side().unwrap();
                let Walk { path, rec, ms, .. } = walk(foot);
                let mut p = params::preset("fpalab").unwrap();
                p.calibration = CalibrationMode::Fixture;
                p.orientation.resample_hz = hz;
                // The base of the table is `fpalab` as §6 measured it, before the drift correction (§7).
                p.pdp.drift_correction = false;
                t(&mut p, if foot == Preset::GaitmapLeft { 1.0 } else { -1.0 });
                let a = analysis::analyze_raw(&path, rec, side, &p).unwrap();
                let tr = figures(&pair(&a.estimate, &ms, false));
                let pd = figures(&pair(&a.estimate, &ms, true));
                line += &format!(" {:.2} / {:.2} / {:.2} ({}) |", tr.mae_deg, pd.mae_deg, pd.sd_deg, pd.n);
            }
            println!("{line}");
        }
    }
}

/// The PDP with the orientation of each stride's samples integrated backwards from the next mid-stance
/// (tilt from that stance's gravity, first half only with `causal`).
fn pdp_backward(a: &analysis::TrialAnalysis, p: &params::Params, causal: bool) -> fpalab::estimate::Estimate {
    use fpalab::estimate::pdp_corrected as pc;
    use fpalab::orientation::strapdown::{exp_rotvec, tilt_correction};
    use nalgebra::Vector3;
    let e = &a.estimate;
    let mut out = e.clone();
    let setup = fpalab::estimate::StrideSetup::new(a.signals.rate_hz, &e.sensor_to_foot, a.side, p);
    let opts = setup.pdp_options(p).unwrap();
    let dt = 1.0 / a.signals.rate_hz;
    let mut scratch = pc::PdpScratch::default();
    for s in out.strides.iter_mut() {
        let (a0, b) = (s.start, s.end);
        let st1 = e.stance.stances.iter().find(|st| st.contains(b)).copied();
        let st0 = e.stance.stances.iter().find(|st| st.contains(a0)).copied();
        let (Some(st1), Some(st0)) = (st1, st0) else { continue };
        let mut sig = a.signals.clone();
        let hi = if causal { st1.mid } else { st1.end };
        let m: Vector3<f64> = sig.acc_s_mps2[st1.start..=hi].iter().sum::<Vector3<f64>>();
        let qb = tilt_correction(&(sig.quat_ls[b] * m.normalize())) * sig.quat_ls[b];
        sig.quat_ls[b] = qb;
        for i in (a0..b).rev() {
            let w = (sig.gyr_s_radps[i] + sig.gyr_s_radps[i + 1]) * 0.5;
            sig.quat_ls[i] = sig.quat_ls[i + 1] * exp_rotvec(&(w * -dt));
        }
        let in_stance = |i: usize| e.stance.in_stance(i);
        pc::apply_to_stride(&sig, &in_stance, st0.end, st1.start, s, setup.sgn, &opts, &mut scratch);
    }
    out
}

#[test]
#[ignore = "prints the gaitmap backward-orientation PDP of docs/accuracy.md"]
fn pdp_backward_orientation_on_gaitmap() {
    for hz in [0.0, 60.0] {
        for foot in [Preset::GaitmapLeft, Preset::GaitmapRight] {
            let side = foot.side().unwrap();
            let Walk { path, rec, ms, .. } = walk(foot);
            for src in [fpalab::params::OrientationSource::Strapdown, fpalab::params::OrientationSource::Vqf] {
                let mut p = params::preset("fpalab").unwrap();
                p.calibration = CalibrationMode::Fixture;
                p.orientation.resample_hz = hz;
                p.orientation.source = src;
                p.pdp.drift_correction = false; // §6, before the drift correction
                let a = analysis::analyze_raw(&path, rec.clone(), side, &p).unwrap();
                let tr = figures(&pair(&a.estimate, &ms, false));
                let pd = figures(&pair(&a.estimate, &ms, true));
                let b = figures(&pair(&pdp_backward(&a, &p, false), &ms, true));
                let c = figures(&pair(&pdp_backward(&a, &p, true), &ms, true));
                println!(
                    "{foot:?} {hz} {src:?}: traj {:.2} | PDP {:.2}/{:.2} | backward {:.2}/{:.2} | backward causal {:.2}/{:.2}",
                    tr.mae_deg, pd.mae_deg, pd.sd_deg, b.mae_deg, b.sd_deg, c.mae_deg, c.sd_deg
                );
            }
        }
    }
}

/// The IMU's foot tilt at the PDP sample against the markers' (heel, toe, FM5), per stride.
#[test]
#[ignore = "prints the gaitmap tilt-at-PDP diagnostics of docs/accuracy.md"]
fn pdp_tilt_against_markers() {
    use fpalab::params::OrientationSource;
    use fpalab::signal::inertial::SampleSource;
    use nalgebra::Vector3;
    for foot in [Preset::GaitmapLeft, Preset::GaitmapRight] {
        let side = foot.side().unwrap();
        let Walk { path, rec, mocap, names, ms } = walk(foot);
        let h = &mocap.marker(&names.heel).unwrap().positions_m;
        let t = &mocap.marker(names.toe.as_deref().unwrap()).unwrap().positions_m;
        let f5 = &mocap.marker(names.fifth_metatarsal.as_deref().unwrap()).unwrap().positions_m;
        let mr = mocap.rate_hz;
        // marker foot axes in the lab at frame j: x heel → toe, z up from x × (heel → FM5), y = z × x.
        let mframe = |j: usize| -> Option<(Vector3<f64>, Vector3<f64>)> {
            let x = (t[j]? - h[j]?).normalize();
            let mut z = x.cross(&(f5[j]? - h[j]?)).normalize();
            if z.z < 0.0 {
                z = -z;
            }
            Some((x, z.cross(&x)))
        };
        for src in [OrientationSource::Strapdown, OrientationSource::Vqf] {
            let mut p = params::preset("fpalab").unwrap();
            p.calibration = CalibrationMode::Fixture;
            p.orientation.source = src;
            p.pdp.drift_correction = false; // §6, before the drift correction
            let a = analysis::analyze_raw(&path, rec.clone(), side, &p).unwrap();
            let e = &a.estimate;
            let r_sf = e.sensor_to_foot.r_fs.inverse();
            let pairs = pair(e, &ms, true);
            let mut rows = Vec::new();
            for pr in pairs.iter().filter(|p| !p.turn) {
                let s = e.strides.iter().find(|s| s.t_start_s == pr.t_start_s).unwrap();
                let i = s.pdp_sample.unwrap();
                let q = a.signals.quat_ls(i);
                let (xi, yi) = (q * (r_sf * Vector3::x()), q * (r_sf * Vector3::y()));
                let j = (a.signals.time_s(i) * mr).round() as usize;
                let Some((xm, ym)) = mframe(j) else { continue };
                let roll = (yi.z.asin() - ym.z.asin()).to_degrees();
                let pitch = (xi.z.asin() - xm.z.asin()).to_degrees();
                let ax = s.pdp_acc_f_mps2.unwrap().x;
                rows.push((pr.imu_deg - pr.marker_deg, roll, pitch, ax));
            }
            let n = rows.len() as f64;
            let dm = |k: usize| {
                let v: Vec<f64> = rows.iter().map(|r| [r.0, r.1, r.2, r.3][k]).collect();
                let m = v.iter().sum::<f64>() / n;
                v.into_iter().map(|x| x - m).collect::<Vec<f64>>()
            };
            let (ep, roll, pitch) = (dm(0), dm(1), dm(2));
            let corr = |x: &[f64], y: &[f64]| {
                let sxy: f64 = x.iter().zip(y).map(|(a, b)| a * b).sum();
                sxy / (x.iter().map(|a| a * a).sum::<f64>() * y.iter().map(|b| b * b).sum::<f64>()).sqrt()
            };
            let sd = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / (n - 1.0)).sqrt();
            // predicted FPA error of a roll error ε: the gravity leak g·ε across the deceleration |a_x|.
            let pred: Vec<f64> =
                rows.iter().zip(&roll).map(|(r, e)| (9.81 * e.to_radians() / -r.3).to_degrees()).collect();
            let resid: Vec<f64> = ep.iter().zip(&pred).map(|(a, b)| a - side.sign() * b).collect();
            let resid2: Vec<f64> = ep.iter().zip(&pred).map(|(a, b)| a + side.sign() * b).collect();
            println!(
                "{foot:?} {src:?}: n {n}, PDP err SD {:.2}, roll err SD {:.2}°, pitch err SD {:.2}°, corr(err, roll) {:+.2}, corr(err, pitch) {:+.2}, SD of err − g·roll/|a| {:.2} / + {:.2}",
                sd(&ep), sd(&roll), sd(&pitch), corr(&ep, &roll), corr(&ep, &pitch), sd(&resid), sd(&resid2)
            );
        }
    }
}

/// What the PDP drift correction (`pdp.drift_correction`, docs/accuracy.md §7) does on gaitmap, stride by
/// stride (straight strides, one offset per foot): the de-drift acceleration's size, how far it turns the
/// PDP, and how the turn relates to the PDP's error before it.
/// `cargo test --test realdata_presets -- --ignored --nocapture pdp_drift_correction_on_gaitmap`.
#[test]
#[ignore = "prints the gaitmap drift-correction diagnostics of docs/accuracy.md"]
fn pdp_drift_correction_on_gaitmap() {
    let corr = |a: &[f64], b: &[f64]| {
        let (ma, mb) = (a.iter().sum::<f64>() / a.len() as f64, b.iter().sum::<f64>() / b.len() as f64);
        let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
        let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
        let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
        cov / (va * vb).sqrt()
    };
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    for foot in [Preset::GaitmapLeft, Preset::GaitmapRight] {
        for hz in [0.0, 60.0] {
            let side = foot.side().unwrap();
            let mut errs = Vec::new();
            let mut est = Vec::new();
            for drift in [false, true] {
                let Walk { path, rec, ms, .. } = walk(foot);
                let mut p = params::preset("fpalab").unwrap();
                p.calibration = CalibrationMode::Fixture;
                p.orientation.resample_hz = hz;
                p.pdp.drift_correction = drift;
                let a = analysis::analyze_raw(&path, rec, side, &p).unwrap();
                let (pd, tr) = (pair(&a.estimate, &ms, true), pair(&a.estimate, &ms, false));
                let off = |v: &[Pair]| {
                    let e: Vec<(f64, f64)> =
                        v.iter().filter(|p| !p.turn).map(|p| (p.t_start_s, p.imu_deg - p.marker_deg)).collect();
                    let m = e.iter().map(|x| x.1).sum::<f64>() / e.len() as f64;
                    e.into_iter().map(|(t, x)| (t, x - m)).collect::<Vec<_>>()
                };
                errs.push((off(&pd), off(&tr)));
                est.push(a.estimate);
            }
            // The de-drift acceleration of every straight stride (sensor's, horizontal, m/s²) against its peak
            // deceleration, and the sideways part in degrees of the PDP direction.
            let e = &est[0];
            let (mut cmag, mut cdeg) = (Vec::new(), Vec::new());
            for (k, s) in e.strides.iter().enumerate() {
                let (Some(tr), Some(acc)) = (e.traces.stride(k), s.pdp_acc_f_mps2) else { continue };
                if !errs[0].0.iter().any(|(t, _)| (t - s.t_start_s).abs() < 1e-9) {
                    continue;
                }
                let v = *tr.vel_raw_f_mps.last().unwrap() - tr.vel_raw_f_mps[0];
                let c = v / s.duration_s();
                cmag.push((c.x * c.x + c.y * c.y).sqrt());
                cdeg.push((c.y / acc.x.abs()).atan().to_degrees());
            }
            let e0: Vec<f64> = errs[0].0.iter().map(|x| x.1).collect();
            let e1: Vec<f64> = errs[1].0.iter().map(|x| x.1).collect();
            let et: Vec<f64> = errs[0].1.iter().map(|x| x.1).collect();
            let d: Vec<f64> = e1.iter().zip(&e0).map(|(a, b)| a - b).collect();
            let mae = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64;
            println!(
                "| {foot:?} {} | {} | {:.3} / {:.3} | {:.3} / {:.3} | {:.3} | {:.3} (SD {:.3}) | {:.2} | {:.2} | {:.2} | {:.2} |",
                if hz > 0.0 { "60 Hz" } else { "204.8 Hz" },
                e0.len(),
                mae(&e0),
                sd(&e0),
                mae(&e1),
                sd(&e1),
                sd(&d),
                cmag.iter().sum::<f64>() / cmag.len() as f64,
                sd(&cmag),
                sd(&cdeg),
                corr(&d, &e0),
                if et.len() == e0.len() { corr(&e0, &et) } else { f64::NAN },
                if et.len() == e1.len() { corr(&e1, &et) } else { f64::NAN },
            );
        }
    }
}
