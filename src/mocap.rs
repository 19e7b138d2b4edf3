//! FPA from optical markers (thesis §8.1, §8.3.1): filtered trajectories, the virtual FMV marker,
//! mocap mid-stance, reference FPA per stride, turn detection.

use crate::model::{MarkerTrajectory, MocapRecording};
use nalgebra::Vector3;

/// FMV weights `(a, b)` of eq. 8.1 from a marker placed between the metatarsal heads (static trial):
/// the FMM marker projected on the FM1→FM5 line at fraction `t` gives `a = t`, `b = 1 − t`, so that
/// `FMV = (a·FM5 + b·FM1)/(a + b)` lies where FMM does along the line. Inputs in any common unit.
pub fn fmv_weights(fm1: &Vector3<f64>, fm5: &Vector3<f64>, fmm: &Vector3<f64>) -> (f64, f64) {
    let d = fm5 - fm1;
    let t = if d.norm_squared() > 0.0 { ((fmm - fm1).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.5 };
    (t, 1.0 - t)
}

/// The virtual FMV marker, eq. 8.1.
pub fn fmv(fm1: &Vector3<f64>, fm5: &Vector3<f64>, a: f64, b: f64) -> Vector3<f64> {
    (fm5 * a + fm1 * b) / (a + b)
}

/// Mean position of a marker over the frames where it is seen, m (static trials).
pub fn mean_position(m: &MarkerTrajectory) -> Option<Vector3<f64>> {
    let mut s = Vector3::zeros();
    let mut c = 0usize;
    for p in m.positions_m.iter().flatten() {
        s += p;
        c += 1;
    }
    (c > 0).then(|| s / c as f64)
}

/// Mean position of the named marker in a recording, or a message naming what is missing.
pub fn mean_marker(rec: &MocapRecording, name: &str) -> Result<Vector3<f64>, String> {
    let m = rec.marker(name).ok_or_else(|| {
        format!(
            "{}: no marker `{name}` (markers: {})",
            rec.source.path.display(),
            rec.markers.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ")
        )
    })?;
    mean_position(m).ok_or_else(|| format!("{}: marker `{name}` is never seen", rec.source.path.display()))
}
