//! The streaming estimator allocates nothing per sample in steady state (issue 17): a counting global
//! allocator around a replay of a sample trial (its own orientation), and around the raw chain (the causal
//! gyroscope bias, the causal strapdown). Allocations happen per stride (its flag list, the events it
//! returns), never per sample.

use fpalab::analysis;
use fpalab::params::Params;
use fpalab::stream::replay;
use fpalab::stream::{StreamConfig, StreamEstimator};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        System.realloc(p, l, n)
    }
}

#[global_allocator]
static A: Counting = Counting;

/// The counter is global: the tests of this binary run one at a time, or one test's set-up (a whole batch
/// analysis) is counted inside the other's window (seen: 86 704 "allocations" over a window that makes 636).
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn no_allocation_per_sample() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let s = fpalab::io::manifest::load_session(&root.join("sample_sessions/P01/session.toml")).unwrap();
    let data = analysis::load_calibration_data(&s).unwrap();
    let p = Params::default();
    let trial = s.trials.iter().find(|t| t.name == "10MIN").unwrap();
    let t = analysis::analyze_trial(&s, trial, &data, &p).unwrap();
    let sig = &t.signals;
    let cfg =
        StreamConfig::new(sig.rate_hz, t.side, t.estimate.sensor_to_foot.clone(), p.clone(), sig.acc_from_increments);
    let mut est = StreamEstimator::new(cfg).unwrap();
    let miss = replay::missing_before(sig);
    let samples: Vec<_> = (0..sig.len()).map(|i| replay::sample_of(sig, i, miss[i])).collect();
    let mut ev = Vec::with_capacity(64);
    // Warm up for a minute, then count over the rest.
    let warm = (60.0 * sig.rate_hz) as usize;
    for s in &samples[..warm] {
        est.push(s, &mut ev);
        ev.clear();
    }
    let strides0 = est.strides();
    let before = ALLOCS.load(Ordering::Relaxed);
    for s in &samples[warm..] {
        est.push(s, &mut ev);
        ev.clear();
    }
    let allocs = ALLOCS.load(Ordering::Relaxed) - before;
    let strides = est.strides() - strides0;
    let n = samples.len() - warm;
    eprintln!("{allocs} allocations over {n} samples and {strides} strides");
    assert!(strides > 300, "{strides}");
    assert!(allocs <= 8 * strides, "{allocs} allocations for {strides} strides");
    assert!(allocs * 20 < n, "{allocs} allocations for {n} samples");
}

/// The raw chain of a live device: `RawStream` with the causal gyroscope bias (`CausalGyroBias`) and the
/// estimator's causal strapdown, on P01 10MIN's increments as raw samples (acc + gyr, no orientation):
/// no allocation per sample either.
#[test]
fn no_allocation_per_sample_with_the_causal_bias_and_strapdown() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let s = fpalab::io::manifest::load_session(&root.join("sample_sessions/P01/session.toml")).unwrap();
    let trial = s.trials.iter().find(|t| t.name == "10MIN").unwrap();
    let rec = analysis::read_session_imu(&s, &trial.imu).unwrap();
    let (acc, gyr) = fpalab::orientation::raw_acc_gyr(&rec).unwrap();
    let mut p = Params::default();
    p.orientation.gyro_bias = fpalab::params::GyroBias::Causal;
    let rate = rec.sample_rate_hz;
    let cal = fpalab::calibration::SensorToFoot::identity();
    let cfg = StreamConfig::new(rate, s.side, cal, p.clone(), false).with_strapdown();
    let mut est = StreamEstimator::new(cfg).unwrap();
    let mut orient = fpalab::stream::raw::RawStream::strapdown(nalgebra::Vector3::zeros()).with_causal_bias(rate, &p);
    let mut missing = vec![0u64; rec.len()];
    for g in &rec.gaps {
        missing[g.before_index + 1] += g.missing_samples;
    }
    let mut ev = Vec::with_capacity(64);
    let mut push = |i: usize, est: &mut StreamEstimator, ev: &mut Vec<_>| {
        let valid = rec.valid.get(i).copied().unwrap_or(true);
        let x = orient.sample(rec.time_s[i], acc[i], gyr[i], valid, missing[i]);
        est.push(&x, ev);
        ev.clear();
    };
    let warm = (60.0 * rate) as usize;
    for i in 0..warm {
        push(i, &mut est, &mut ev);
    }
    let strides0 = est.strides();
    let before = ALLOCS.load(Ordering::Relaxed);
    for i in warm..rec.len() {
        push(i, &mut est, &mut ev);
    }
    let allocs = ALLOCS.load(Ordering::Relaxed) - before;
    let strides = est.strides() - strides0;
    let n = rec.len() - warm;
    eprintln!("raw chain: {allocs} allocations over {n} samples and {strides} strides");
    assert!(orient.bias_settled().is_some(), "P01 10MIN starts standing");
    assert!(strides > 300, "{strides}");
    assert!(allocs <= 8 * strides, "{allocs} allocations for {strides} strides");
    assert!(allocs * 20 < n, "{allocs} allocations for {n} samples");
}
