//! fpalab's basic 6D VQF against an independent implementation: `vqf-rs` 0.3.0 (bias estimation, rest
//! detection and magnetic rejection off, τ_acc = 3 s) on the real gaitmap left-foot recording. The
//! fixture `tests/data/vqf/gaitmap_left_basic_vqf_rs.csv` was written by a probe crate linking vqf-rs
//! (see docs/realdata.md); fpalab itself does not depend on vqf-rs.

mod realdata_common;
use fpalab::io::generic::{self, Preset};
use nalgebra::{Quaternion, UnitQuaternion};
use realdata_common::data;

#[test]
fn basic_vqf_matches_vqf_rs_on_real_walking() {
    let rec = generic::read_with_preset(&data("gaitmap/imu_sample.csv"), Preset::GaitmapLeft).unwrap();
    let q = fpalab::orientation::vqf::run(
        rec.acc_s_mps2.as_ref().unwrap(),
        rec.gyr_s_radps.as_ref().unwrap(),
        rec.sample_rate_hz,
        3.0,
    );
    let text = std::fs::read_to_string(data("vqf/gaitmap_left_basic_vqf_rs.csv")).unwrap();
    let mut worst: f64 = 0.0;
    let mut rows = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let r = UnitQuaternion::from_quaternion(Quaternion::new(f[1], f[2], f[3], f[4]));
        let d = r.angle_to(&q[f[0] as usize]).to_degrees();
        if d > worst && std::env::var("VQF_DEBUG").is_ok() {
            eprintln!("sample {} diff {d:e}", f[0]);
        }
        worst = worst.max(d);
        rows += 1;
    }
    assert!(rows > 900, "{rows} fixture rows");
    assert!(worst < 1e-6, "largest angle between fpalab and vqf-rs: {worst:e}°");
    // and the filter is not trivially the identity: the foot moves through large angles
    let spread = q.iter().map(|x| x.angle_to(&q[0]).to_degrees()).fold(0.0, f64::max);
    assert!(spread > 40.0, "{spread}");
}
