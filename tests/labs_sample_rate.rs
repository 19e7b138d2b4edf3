//! The stance detector at a lab's own sample rate (issue 11, other labs): the thesis's thresholds were set
//! on 60 Hz Movella DOT samples, each the mean over its 1/60 s interval (`dv`, `dq`). A 1200 Hz IMU's
//! single samples carry √20 × that noise, and before `stance.signal_mean_s` the four conditions failed on
//! them (a real Vicon Blue Trident: 9 of 11 strides recovered, two merged; tests/io_c3d.rs). Here the same
//! simulated walk at 60 Hz and at 1200 Hz with white noise of the same density: the detector must find the
//! same mid-stances at both rates.

mod common;
use common::Walk;
use fpalab::params::Params;
use fpalab::stance;
use nalgebra::Vector3;

/// Deterministic N(0, 1) samples (xorshift64* + Box–Muller).
struct Gauss(u64);
impl Gauss {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
    fn vec3(&mut self, sd: f64) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next()) * sd
    }
}

/// Mid-stance midpoints, s, and how many stances were found only by the recovery.
fn stances(acc: &[Vector3<f64>], gyr: &[Vector3<f64>], time_s: &[f64], rate: f64, p: &Params) -> (Vec<f64>, usize) {
    let valid = vec![true; acc.len()];
    let d = stance::detect(acc, gyr, &valid, rate, p);
    (d.stances.iter().map(|s| time_s[s.mid]).collect(), d.stances.iter().filter(|s| s.recovered).count())
}

#[test]
fn the_same_stances_at_60_and_1200_hz() {
    let walk = |rate_hz| Walk { rate_hz, strides: 10, ..Walk::default() };
    let p = Params::default();
    let s60 = walk(60.0).signals();
    let (mid60, rec60) = stances(&s60.acc_s_mps2, &s60.gyr_s_radps, &s60.time_s, 60.0, &p);
    assert_eq!((mid60.len(), rec60), (11, 0), "the clean 60 Hz walk: {mid60:?}");

    // 1200 Hz with white noise: 1.0 m/s² and 0.3 rad/s (17 °/s) per sample, i.e. 0.22 m/s² and 3.8 °/s
    // over a 60 Hz interval (a DOT's own noise is below that).
    let mut s1200 = walk(1200.0).signals();
    let mut g = Gauss(0x9E37_79B9_7F4A_7C15);
    for (a, w) in s1200.acc_s_mps2.iter_mut().zip(s1200.gyr_s_radps.iter_mut()) {
        *a += g.vec3(1.0);
        *w += g.vec3(0.3);
    }
    let (mid, rec) = stances(&s1200.acc_s_mps2, &s1200.gyr_s_radps, &s1200.time_s, 1200.0, &p);
    assert_eq!((mid.len(), rec), (11, 0), "1200 Hz with the trailing mean: {mid:?}");
    for (a, b) in mid.iter().zip(&mid60) {
        assert!((a - b).abs() < 0.03, "midpoint {a:.3} s at 1200 Hz, {b:.3} s at 60 Hz");
    }

    // The single samples (signal_mean_s = 0): the noise breaks every still run, the recovery cannot mend it.
    let mut single = p.clone();
    single.stance.signal_mean_s = 0.0;
    let (mid, rec) = stances(&s1200.acc_s_mps2, &s1200.gyr_s_radps, &s1200.time_s, 1200.0, &single);
    assert!(mid.len() - rec < 6, "single samples still found {} of 11 stances: {mid:?}", mid.len() - rec);
}

/// At 60 Hz the trailing mean is one sample: the detector's inputs are the samples themselves, bit for bit.
#[test]
fn one_sample_at_60_hz_changes_nothing() {
    let s = Walk { strides: 4, ..Walk::default() }.signals();
    let p = Params::default();
    assert_eq!(p.samples(60.0).signal_mean, 1);
    let d = stance::detect(&s.acc_s_mps2, &s.gyr_s_radps, &s.valid, 60.0, &p);
    for (i, (a, w)) in s.acc_s_mps2.iter().zip(&s.gyr_s_radps).enumerate() {
        assert_eq!(d.acc_norm_mps2[i], a.norm());
        assert_eq!(d.gyr_norm_dps[i], w.norm().to_degrees());
    }
    // The mean over three samples, oldest first, at 180 Hz.
    assert_eq!(p.samples(180.0).signal_mean, 3);
    let v = [Vector3::new(1.0, 2.0, 3.0), Vector3::new(3.0, 2.0, 1.0), Vector3::new(2.0, 5.0, -1.0)];
    assert_eq!(stance::trailing_mean(&v), Vector3::new(2.0, 3.0, 1.0));
}

/// The causal gyroscope bias (`orientation.gyro_bias = "causal"`) finds its still periods as the stance
/// detector does, on the trailing mean: at 1200 Hz with per-sample noise the first 2.5 s of standing give the
/// bias; with single samples (`signal_mean_s = 0`) the noise breaks every still run and it is not known
/// before the walk starts.
#[test]
fn the_causal_bias_finds_the_standing_at_1200_hz() {
    use fpalab::orientation::bias::{BiasFrom, CausalGyroBias};
    let rate = 1200.0;
    let mut s = Walk { rate_hz: rate, strides: 3, first_stance_s: 2.5, ..Walk::default() }.signals();
    let bias = Vector3::new(0.5f64.to_radians(), -0.3f64.to_radians(), 0.2f64.to_radians());
    let mut g = Gauss(0x5851_F42D_4C95_7F2D);
    for (a, w) in s.acc_s_mps2.iter_mut().zip(s.gyr_s_radps.iter_mut()) {
        *a += g.vec3(1.0);
        *w += g.vec3(0.3) + bias;
    }
    let settle = |p: &Params| {
        let mut b = CausalGyroBias::new(rate, p);
        for i in 0..s.time_s.len() {
            b.update(s.time_s[i], &s.acc_s_mps2[i], &s.gyr_s_radps[i], true);
            if s.time_s[i] > 2.5 {
                break;
            }
        }
        b.settled().cloned()
    };
    let p = Params::default();
    let st = settle(&p).expect("the bias is known within the first 2.5 s of standing");
    assert_eq!(st.from, BiasFrom::StillPeriod);
    assert!(st.time_s < 2.0, "known at {} s", st.time_s);
    // Noise 0.3 rad/s per sample: its mean over ≥ 1200 samples has an SD of 0.5 °/s per axis.
    let err_dps = (st.bias_radps - bias).norm().to_degrees();
    assert!(err_dps < 2.0, "bias {:?} °/s, error {err_dps:.2} °/s", st.bias_radps.map(f64::to_degrees));
    let mut single = p.clone();
    single.stance.signal_mean_s = 0.0;
    assert!(settle(&single).is_none(), "single samples found a still second in the noise");
}
