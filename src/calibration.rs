//! Sensor-to-foot calibration: the rotation `R_FS` that takes sensor-frame vectors into the foot frame F
//! (x forward along the foot, y to the left, z up). Thesis §5.1.4 (fixture), §2.1.1 (dynamic, Favre /
//! Huang 2016), §8.3.2 (optical).

use crate::error::{Error, Result};
use crate::params::CalibrationMode;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// A sensor-to-foot rotation with where it came from and how good it looks.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorToFoot {
    /// `R_FS`: v_F = R_FS · v_S.
    pub r_fs: Rotation3<f64>,
    pub mode: CalibrationMode,
    /// Quality figure: static → SD of the gravity direction, degrees; dynamic → share of gyroscope
    /// variance on the first principal component (0–1); optical → RMS residual of the cluster fit, mm.
    pub quality: Option<f64>,
    /// What `quality` means, in words.
    pub quality_label: &'static str,
    /// The dynamic calibration's PCA axis was turned by 180° about z so that x points forward.
    pub forward_flipped: bool,
}

/// Sensor orientation in the foot as angles, degrees (ZYX: `R_FS = Rz(yaw)·Ry(pitch)·Rx(roll)`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MountAngles {
    pub roll_deg: f64,
    pub pitch_deg: f64,
    pub yaw_deg: f64,
}

impl SensorToFoot {
    /// The identity: the sensor frame is the foot frame (mode `none`).
    pub fn identity() -> Self {
        SensorToFoot {
            r_fs: Rotation3::identity(),
            mode: CalibrationMode::None,
            quality: None,
            quality_label: "",
            forward_flipped: false,
        }
    }
    /// Roll, pitch, yaw of the sensor in the foot, degrees.
    pub fn angles(&self) -> MountAngles {
        let (r, p, y) = self.r_fs.euler_angles();
        MountAngles { roll_deg: r.to_degrees(), pitch_deg: p.to_degrees(), yaw_deg: y.to_degrees() }
    }
    /// Turned by 180° about the foot's z axis (x and y reversed).
    pub fn turned_half(&self) -> Self {
        let mut s = self.clone();
        s.r_fs = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI) * self.r_fs;
        s.forward_flipped = !self.forward_flipped;
        s
    }
}

/// Angle of the rotation between `a` and `b`, radians (robust near zero, unlike `acos` of the trace).
pub fn angle_between(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    nalgebra::UnitQuaternion::from_rotation_matrix(&(a * b.inverse())).angle()
}

/// `R_FS` from roll, pitch and yaw (radians), ZYX.
pub fn from_angles(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Rotation3<f64> {
    Rotation3::from_euler_angles(roll_rad, pitch_rad, yaw_rad)
}

/// Mean specific force direction of a static trial (m/s² in S) and its spread, degrees.
pub fn gravity_direction(acc_s_mps2: &[Vector3<f64>]) -> Result<(Vector3<f64>, f64)> {
    if acc_s_mps2.is_empty() {
        return Err(Error::Other("static calibration: the static trial has no samples".into()));
    }
    let mean: Vector3<f64> = acc_s_mps2.iter().sum::<Vector3<f64>>() / acc_s_mps2.len() as f64;
    let g = mean.norm();
    if !(5.0..15.0).contains(&g) {
        return Err(Error::Other(format!(
            "static calibration: mean specific force is {g:.2} m/s², expected ≈ 9.8 (was the foot still?)"
        )));
    }
    let u = mean / g;
    let spread = (acc_s_mps2
        .iter()
        .map(|a| {
            let c = (a.normalize().dot(&u)).clamp(-1.0, 1.0);
            c.acos().to_degrees().powi(2)
        })
        .sum::<f64>()
        / acc_s_mps2.len() as f64)
        .sqrt();
    Ok((u, spread))
}

/// Roll and pitch (radians) that level the sensor, from the up direction `u` seen in S (eq. 5.4–5.5 in
/// this crate's sign convention: specific force points up at rest).
pub fn tilt_from_up(u: &Vector3<f64>) -> (f64, f64) {
    let pitch = (-u.x).clamp(-1.0, 1.0).asin();
    let roll = u.y.atan2(u.z);
    (roll, pitch)
}

/// Fixture calibration: tilt from the static trial, yaw = the fixture offset α (degrees).
pub fn fixture(static_acc_s_mps2: &[Vector3<f64>], fixture_yaw_offset_deg: f64) -> Result<SensorToFoot> {
    let (u, spread) = gravity_direction(static_acc_s_mps2)?;
    let (roll, pitch) = tilt_from_up(&u);
    Ok(SensorToFoot {
        r_fs: from_angles(roll, pitch, fixture_yaw_offset_deg.to_radians()),
        mode: CalibrationMode::Fixture,
        quality: Some(spread),
        quality_label: "SD of the static gravity direction, deg",
        forward_flipped: false,
    })
}

/// Dynamic calibration: z from the static trial; the medio-lateral axis from the first principal
/// component of the gyroscope during the dorsi/plantar-flexion trial, made orthogonal to z; x = y × z.
///
/// The PCA axis has no sign. It is chosen here so that y points to the sensor's +y half-space as a
/// first guess; [`crate::estimate::resolve_forward`] then fixes it on walking data so that strides go
/// forward (+x), turning the result by 180° about z when they do not.
pub fn dynamic(static_acc_s_mps2: &[Vector3<f64>], flexion_gyr_s_radps: &[Vector3<f64>]) -> Result<SensorToFoot> {
    pca_mount(static_acc_s_mps2, flexion_gyr_s_radps, CalibrationMode::Dynamic, "the flexion trial")
}

/// Walking calibration (no calibration trials): z from a still period's specific force `still_acc_s_mps2`
/// (m/s², S), the medio-lateral axis from the first principal component of the gyroscope over the
/// walking strides' swing samples `walking_gyr_s_radps` (rad/s, S; the foot's flexion dominates its
/// rotation in walking, as gaitmap's PCA alignment assumes), made orthogonal to z; x = y × z. The sign is
/// chosen as in [`dynamic`]; [`crate::estimate::resolve_forward`] then makes the strides go forward.
///
/// Its yaw is the direction perpendicular to the walking rotation axis, and that axis is partly the
/// foot's own and partly the shank's (perpendicular to the walking direction), so the yaw is confounded
/// with the FPA: on real walking the absolute FPA is pulled towards 0 (docs/calibration.md).
pub fn walking(still_acc_s_mps2: &[Vector3<f64>], walking_gyr_s_radps: &[Vector3<f64>]) -> Result<SensorToFoot> {
    pca_mount(still_acc_s_mps2, walking_gyr_s_radps, CalibrationMode::Walking, "the walking strides")
}

fn pca_mount(
    static_acc_s_mps2: &[Vector3<f64>],
    flexion_gyr_s_radps: &[Vector3<f64>],
    mode: CalibrationMode,
    what: &str,
) -> Result<SensorToFoot> {
    let (z, _spread) = gravity_direction(static_acc_s_mps2)?;
    let mut m = Matrix3::zeros();
    for w in flexion_gyr_s_radps {
        m += w * w.transpose();
    }
    mount_from_rotation_sums(&z, &m, flexion_gyr_s_radps.len(), mode, what)
}

/// The walking calibration ([`walking`]) from running sums, as a stream builds it stride by stride
/// (`crate::stream`): `up_s` the unit up direction in S (from [`gravity_direction`] of a still period),
/// `sum_wwt` the sum of `ω·ωᵀ` over the `n` swing samples so far (ω rad/s, S). Summed in the same order as
/// [`walking`] sums them, the result is the same to the last bit.
pub fn walking_from_sums(up_s: &Vector3<f64>, sum_wwt: &Matrix3<f64>, n: usize) -> Result<SensorToFoot> {
    mount_from_rotation_sums(up_s, sum_wwt, n, CalibrationMode::Walking, "the walking strides")
}

fn mount_from_rotation_sums(
    up_s: &Vector3<f64>,
    sum_wwt: &Matrix3<f64>,
    n: usize,
    mode: CalibrationMode,
    what: &str,
) -> Result<SensorToFoot> {
    let name = mode.as_str();
    let z = *up_s;
    if n < 10 {
        return Err(Error::Other(format!("{name} calibration: {what} have fewer than 10 rotating samples")));
    }
    let mut m = *sum_wwt;
    m /= n as f64;
    let eig = m.symmetric_eigen();
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let total: f64 = eig.eigenvalues.iter().map(|v| v.max(0.0)).sum();
    if total <= 1e-12 {
        return Err(Error::Other(format!("{name} calibration: no rotation in {what}")));
    }
    let share = eig.eigenvalues[idx[0]].max(0.0) / total;
    let e: Vector3<f64> = eig.eigenvectors.column(idx[0]).into_owned();
    let mut y = e - z * e.dot(&z);
    if y.norm() < 0.3 {
        return Err(Error::Other(format!(
            "{name} calibration: the main rotation axis of {what} is nearly vertical (was the foot raised and flexed?)"
        )));
    }
    y = y.normalize();
    if y.y < 0.0 {
        y = -y;
    }
    let x = y.cross(&z).normalize();
    let y = z.cross(&x);
    // Rows of R_FS are the foot axes expressed in S.
    let m = Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]);
    Ok(SensorToFoot {
        r_fs: Rotation3::from_matrix_unchecked(m),
        mode,
        quality: Some(share),
        quality_label: "share of gyroscope variance on the first principal component",
        forward_flipped: false,
    })
}

/// Least-squares rigid rotation (Kabsch / Horn) that best maps `from[i]` onto `to[i]` after removing
/// centroids: returns `(R, t, rms)` with `to ≈ R·from + t` and the RMS residual in the inputs' unit.
pub fn kabsch(from: &[Vector3<f64>], to: &[Vector3<f64>]) -> Result<(Rotation3<f64>, Vector3<f64>, f64)> {
    if from.len() != to.len() || from.len() < 3 {
        return Err(Error::Other(format!("rigid fit needs ≥ 3 matched points, got {} and {}", from.len(), to.len())));
    }
    let n = from.len() as f64;
    let cf: Vector3<f64> = from.iter().sum::<Vector3<f64>>() / n;
    let ct: Vector3<f64> = to.iter().sum::<Vector3<f64>>() / n;
    let mut h = Matrix3::zeros();
    for (a, b) in from.iter().zip(to) {
        h += (a - cf) * (b - ct).transpose();
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let mut d = Matrix3::identity();
    if (vt.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let r = vt.transpose() * d * u.transpose();
    if svd.singular_values[1] < 1e-9 * svd.singular_values[0].max(1e-300) {
        return Err(Error::Other("rigid fit: the points are collinear".into()));
    }
    let rot = Rotation3::from_matrix_unchecked(r);
    let t = ct - rot * cf;
    let rms = (from.iter().zip(to).map(|(a, b)| (rot * a + t - b).norm_squared()).sum::<f64>() / n).sqrt();
    Ok((rot, t, rms))
}

/// Foot frame in the lab from the heel and the virtual FMV marker (eq. 8.1) with the lab's up axis:
/// x = horizontal HEE→FMV, z = up, y = z × x. Returns `R_lab,F` (columns are the foot axes in the lab).
pub fn foot_frame_in_lab(heel_m: &Vector3<f64>, fmv_m: &Vector3<f64>) -> Result<Rotation3<f64>> {
    let mut x = fmv_m - heel_m;
    x.z = 0.0;
    if x.norm() < 1e-3 {
        return Err(Error::Other("optical calibration: heel and FMV markers coincide".into()));
    }
    let x = x.normalize();
    let z = Vector3::z();
    let y = z.cross(&x);
    Ok(Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z])))
}

/// Optical calibration: `R_FS = R_lab,F^T · R_lab,S`, the sensor orientation from a rigid fit of the
/// cluster coordinates (sensor frame, mm) to their static-trial lab positions (m), the foot from
/// HEE and FMV.
pub fn optical(
    cluster_in_sensor_mm: &[Vector3<f64>],
    cluster_in_lab_m: &[Vector3<f64>],
    heel_m: &Vector3<f64>,
    fmv_m: &Vector3<f64>,
) -> Result<SensorToFoot> {
    let from: Vec<Vector3<f64>> = cluster_in_sensor_mm.iter().map(|p| p / 1000.0).collect();
    let (r_lab_s, _t, rms_m) = kabsch(&from, cluster_in_lab_m)?;
    let r_lab_f = foot_frame_in_lab(heel_m, fmv_m)?;
    Ok(SensorToFoot {
        r_fs: r_lab_f.inverse() * r_lab_s,
        mode: CalibrationMode::Optical,
        quality: Some(rms_m * 1000.0),
        quality_label: "RMS residual of the sensor-cluster fit, mm",
        forward_flipped: false,
    })
}

/// The sensor origin in the foot frame F from the same static-trial markers as [`optical`]: the rigid fit
/// of the cluster gives the sensor origin in the lab (m), the foot frame is [`foot_frame_in_lab`] with its
/// origin at the heel marker's floor projection (lab z = 0 is the floor, as a Qualisys floor calibration
/// sets it). `r_F = R_lab,F^T · (p_sensor − heel_floor)`, m: what the trajectory method's lever-arm
/// correction needs (`trajectory.lever_arm_correction`).
pub fn optical_sensor_position_in_foot(
    cluster_in_sensor_mm: &[Vector3<f64>],
    cluster_in_lab_m: &[Vector3<f64>],
    heel_m: &Vector3<f64>,
    fmv_m: &Vector3<f64>,
) -> Result<Vector3<f64>> {
    let from: Vec<Vector3<f64>> = cluster_in_sensor_mm.iter().map(|p| p / 1000.0).collect();
    let (_, t_lab_m, _) = kabsch(&from, cluster_in_lab_m)?;
    let r_lab_f = foot_frame_in_lab(heel_m, fmv_m)?;
    let heel_floor = Vector3::new(heel_m.x, heel_m.y, 0.0);
    Ok(r_lab_f.inverse() * (t_lab_m - heel_floor))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixture_recovers_tilt() {
        let r_fs = from_angles(0.2, -0.3, 0.0);
        let f_s = r_fs.inverse() * Vector3::new(0.0, 0.0, 9.81);
        let c = fixture(&vec![f_s; 50], 0.0).unwrap();
        let a = c.angles();
        assert!((a.roll_deg - 0.2f64.to_degrees()).abs() < 1e-9);
        assert!((a.pitch_deg + 0.3f64.to_degrees()).abs() < 1e-9);
        assert!(a.yaw_deg.abs() < 1e-9);
        let c = fixture(&vec![f_s; 50], 7.0).unwrap();
        assert!((c.angles().yaw_deg - 7.0).abs() < 1e-9);
    }

    #[test]
    fn dynamic_recovers_mount_up_to_forward_sign() {
        for &(r, p, y) in &[(0.1, 0.2, 0.5), (3.0, -0.4, -2.0), (-1.2, 0.7, 2.8), (0.0, 0.0, 0.0)] {
            let truth = from_angles(r, p, y);
            let f_s = truth.inverse() * Vector3::new(0.0, 0.0, 9.81);
            // flexion about the foot's y axis, with a little noise about x
            let gyr: Vec<_> = (0..200)
                .map(|i| {
                    let t = i as f64 / 60.0;
                    truth.inverse() * Vector3::new(0.05 * (7.0 * t).sin(), 2.0 * (3.0 * t).sin(), 0.0)
                })
                .collect();
            let c = dynamic(&vec![f_s; 50], &gyr).unwrap();
            let err = angle_between(&c.r_fs, &truth);
            let err_flip = angle_between(&c.turned_half().r_fs, &truth);
            assert!(err.min(err_flip) < 2e-3, "mount {r} {p} {y}: {err} {err_flip}");
            assert!(c.quality.unwrap() > 0.99);
        }
    }

    #[test]
    fn kabsch_exact() {
        let r = from_angles(0.3, -0.2, 1.1);
        let t = Vector3::new(1.0, 2.0, 0.1);
        let pts =
            vec![Vector3::new(0.025, 0.018, 0.02), Vector3::new(-0.022, 0.02, 0.026), Vector3::new(0.0, -0.026, 0.032)];
        let to: Vec<_> = pts.iter().map(|p| r * p + t).collect();
        let (rr, tt, rms) = kabsch(&pts, &to).unwrap();
        assert!(angle_between(&rr, &r) < 1e-6 && (tt - t).norm() < 1e-9 && rms < 1e-9);
    }

    #[test]
    fn optical_recovers_mount() {
        let truth = from_angles(0.1, -0.25, 0.4); // R_FS
        let foot_yaw = 0.7; // foot heading in the lab
        let r_lab_f = Rotation3::from_axis_angle(&Vector3::z_axis(), foot_yaw);
        let r_lab_s = r_lab_f * truth;
        let sensor_pos = Vector3::new(1.0, 0.5, 0.08);
        let cl_mm =
            vec![Vector3::new(25.0, 18.0, 20.0), Vector3::new(-22.0, 20.0, 26.0), Vector3::new(0.0, -26.0, 32.0)];
        let cl_lab: Vec<_> = cl_mm.iter().map(|p| r_lab_s * (p / 1000.0) + sensor_pos).collect();
        let heel = Vector3::new(0.9, 0.4, 0.03);
        let fmv = heel + r_lab_f * Vector3::new(0.18, 0.0, 0.0) + Vector3::new(0.0, 0.0, -0.01);
        let c = optical(&cl_mm, &cl_lab, &heel, &fmv).unwrap();
        assert!(angle_between(&c.r_fs, &truth) < 1e-6);
    }
}
