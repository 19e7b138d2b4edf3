//! Every number the estimator gives on the sample cohort's P01, to the last bit: a speed change must not
//! move any FPA (issue 16). For each trial of `sample_sessions/P01` (TO, TI, NW and the 10-minute trial,
//! which `estimate_into` splits over two threads) with the optical calibration, under the thesis
//! parameters (`heijs2023`) and under `fpalab` (corrected PDP, turn flags), a 64-bit FNV-1a digest of the
//! bits of every stride field (FPAs, PDP sample and acceleration, end point, length, heading, times,
//! flags), the mid-stances, every per-sample trace with its offsets and the trial's warnings, computed
//! on a rayon pool (two threads); and the same strides without the traces, on one thread (`fpalab
//! analyze` drops the traces the same way, `analysis::analyze_trial_read`).
//!
//! The digests were computed on main 33e23aa, before the two-thread estimator. A change that is meant to
//! move the figures (an accuracy change, a new sample cohort) updates them: the failure message prints
//! the new ones; say in the commit why they moved.

use fpalab::analysis;
use fpalab::estimate::Estimate;
use fpalab::params::{CalibrationMode, Params};
use nalgebra::Vector3;

/// FNV-1a, 64 bit.
struct Digest(u64);

impl Digest {
    fn new() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= x as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn u(&mut self, x: usize) {
        self.bytes(&(x as u64).to_le_bytes());
    }
    fn f(&mut self, x: f64) {
        self.bytes(&x.to_bits().to_le_bytes());
    }
    fn of(&mut self, x: Option<f64>) {
        match x {
            Some(x) => {
                self.u(1);
                self.f(x);
            }
            None => self.u(0),
        }
    }
    fn v(&mut self, v: &Vector3<f64>) {
        self.f(v.x);
        self.f(v.y);
        self.f(v.z);
    }
    fn vs(&mut self, vs: &[Vector3<f64>]) {
        self.u(vs.len());
        for v in vs {
            self.v(v);
        }
    }
}

/// The digests of the strides alone (what `analyze` prints and writes) and of everything else the
/// estimate holds (mid-stances, traces, warnings).
fn digests(e: &Estimate, warnings: &[String]) -> (u64, u64) {
    let mut d = Digest::new();
    d.u(e.strides.len());
    for s in &e.strides {
        d.u(s.index);
        d.u(s.start);
        d.u(s.end);
        d.f(s.t_start_s);
        d.f(s.t_end_s);
        d.of(s.fpa_pdp_deg);
        d.of(s.fpa_traj_deg);
        d.u(s.pdp_sample.map_or(usize::MAX, |i| i));
        match &s.pdp_acc_f_mps2 {
            Some(a) => d.v(a),
            None => d.u(0),
        }
        d.v(&s.end_pos_f_m);
        d.f(s.stride_length_m);
        d.f(s.heading_l_deg);
        d.bytes(fpalab::estimate::flags_to_string(&s.flags).as_bytes());
        d.u(0);
    }
    let strides = d.0;
    let mut d = Digest::new();
    for st in &e.stance.stances {
        d.u(st.start);
        d.u(st.end);
        d.u(st.mid);
        d.u(st.split_from_previous as usize + 2 * st.recovered as usize);
    }
    let t = &e.traces;
    d.u(t.offsets.len());
    for &o in &t.offsets {
        d.u(o);
    }
    d.vs(&t.free_acc_f_mps2);
    d.vs(&t.free_acc_smooth_f_mps2);
    d.vs(&t.vel_raw_f_mps);
    d.vs(&t.vel_f_mps);
    d.vs(&t.pos_f_m);
    for w in warnings {
        d.bytes(w.as_bytes());
        d.u(0);
    }
    (strides, d.0)
}

/// (parameter set, trial, strides, strides digest, rest digest), on main 33e23aa.
const GOLDEN: &[(&str, &str, usize, u64, u64)] = &[
    ("heijs2023", "TO", 47, 0x92253693519084a8, 0xf9a7b28962b0e090),
    ("heijs2023", "TI", 45, 0x3cbb09f633e03fbb, 0x1bd515f074c7b14e),
    ("heijs2023", "NW", 45, 0x47020e27336d8377, 0xa6f86213d11b405e),
    ("heijs2023", "10MIN", 491, 0x62ed6914c03d2fa7, 0x968e5c6dfc5948c8),
    ("fpalab", "TO", 47, 0x026dd5cf24350ac1, 0x1949bde5ed9361f4),
    ("fpalab", "TI", 45, 0x1d5eecfd9a5d4ef0, 0x08f9a30b16079e95),
    ("fpalab", "NW", 45, 0x630a7cde80891829, 0xbad891de0147fa80),
    ("fpalab", "10MIN", 491, 0xee31222a57ce223d, 0x18dcad61d450316d),
];

#[test]
fn p01_estimates_are_unchanged_to_the_bit() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let s = fpalab::io::manifest::load_session(&root.join("sample_sessions/P01/session.toml")).unwrap();
    let data = analysis::load_calibration_data(&s).unwrap();
    // On a rayon pool's thread, as `fpalab analyze` and `validate` run it: the 10-minute trial's strides
    // are computed in two halves on two threads. Then, outside any pool (one thread, as the workbench's
    // UI runs it), what `fpalab analyze` runs: the strides without the traces.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let mut got = Vec::new();
    for name in ["heijs2023", "fpalab"] {
        let mut p: Params = fpalab::params::preset(name).unwrap();
        p.calibration = CalibrationMode::Optical;
        for t in &s.trials {
            let a = pool.install(|| analysis::analyze_trial(&s, t, &data, &p)).unwrap();
            let (ds, dr) = digests(&a.estimate, &a.warnings);
            assert!(rayon::current_thread_index().is_none());
            let rec = analysis::read_session_imu(&s, &t.imu);
            let b = analysis::analyze_trial_read(&s, t, &data, &p, rec, false).unwrap();
            assert_eq!(digests(&b.estimate, &b.warnings).0, ds, "{name} {}: strides without traces", t.name);
            assert_eq!((b.warnings, b.estimate.stance), (a.warnings, a.estimate.stance), "{name} {}", t.name);
            assert!(b.estimate.traces.offsets.is_empty() && b.estimate.traces.pos_f_m.is_empty());
            got.push((name, t.name.clone(), a.estimate.strides.len(), ds, dr));
        }
    }
    let listing: String = got
        .iter()
        .map(|(p, t, n, ds, dr)| format!("    (\"{p}\", \"{t}\", {n}, 0x{ds:016x}, 0x{dr:016x}),\n"))
        .collect();
    // The two-thread path must be taken by at least one trial, or this test does not guard it.
    assert!(got.iter().any(|g| g.2 >= 64), "no trial with ≥ 64 strides:\n{listing}");
    let want: Vec<(String, String, usize, u64, u64)> =
        GOLDEN.iter().map(|&(p, t, n, ds, dr)| (p.to_string(), t.to_string(), n, ds, dr)).collect();
    let got: Vec<(String, String, usize, u64, u64)> =
        got.into_iter().map(|(p, t, n, ds, dr)| (p.to_string(), t, n, ds, dr)).collect();
    assert_eq!(got, want, "the estimates of P01 changed; the new digests:\n{listing}");
}
