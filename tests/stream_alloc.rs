//! The streaming estimator allocates nothing per sample in steady state (issue 17): a counting global
//! allocator around a replay of a sample trial. Allocations happen per stride (its flag list, the events
//! it returns), never per sample.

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

#[test]
fn no_allocation_per_sample() {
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
