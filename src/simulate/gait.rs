//! The rigid-foot kinematic model: a foot pose (orientation and heel position in the lab frame) as a
//! piecewise function of time, twice continuously differentiable everywhere.
//!
//! Foot frame F (docs/frames.md): origin at the heel's ground contact point, x forward along the foot
//! (through the point between the metatarsal heads), y to the left, z up. Pose: `R_lab_F`,
//! `p_lab_m` (the F origin). Foot pitch is a rotation about the foot's y axis, positive = toes down.
//!
//! Segments:
//! - **Still**: the foot at rest.
//! - **Pivot**: rotation about a point fixed on the foot *and* in the lab (heel rocker about the heel,
//!   push-off about the metatarsal heads, dorsi/plantar flexion about the ankle), angle a quintic.
//! - **Free**: swing / lift; heel position and yaw, pitch, roll as quintic Hermite splines that match
//!   position, velocity and acceleration of the neighbouring segments, plus C²-smooth bumps
//!   (`64 u³(1−u)³`) for clearance, lateral and yaw wander and roll.
//!
//! Because every join matches value, first and second derivative, the acceleration has no steps.

use nalgebra::{Unit, UnitQuaternion, Vector2, Vector3};

/// A quintic polynomial on `[t0, t0 + dur]`, evaluated in absolute time (extrapolates outside).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quintic {
    pub t0: f64,
    pub dur: f64,
    c: [f64; 6],
}

impl Quintic {
    /// The quintic Hermite spline with value/velocity/acceleration `a = (x, v, acc)` at `t0` and
    /// `b` at `t0 + dur`.
    pub fn hermite(t0: f64, dur: f64, a: (f64, f64, f64), b: (f64, f64, f64)) -> Self {
        let (x0, v0, a0) = a;
        let (x1, v1, a1) = b;
        let t = dur.max(1e-9);
        let (t2, t3) = (t * t, t * t * t);
        let c3 = (20.0 * (x1 - x0) - (8.0 * v1 + 12.0 * v0) * t - (3.0 * a0 - a1) * t2) / (2.0 * t3);
        let c4 = (30.0 * (x0 - x1) + (14.0 * v1 + 16.0 * v0) * t + (3.0 * a0 - 2.0 * a1) * t2) / (2.0 * t3 * t);
        let c5 = (12.0 * (x1 - x0) - 6.0 * (v1 + v0) * t - (a0 - a1) * t2) / (2.0 * t3 * t2);
        Quintic { t0, dur: t, c: [x0, v0, 0.5 * a0, c3, c4, c5] }
    }
    /// Rest-to-rest (minimum-jerk) motion from `x0` to `x1`.
    pub fn min_jerk(t0: f64, dur: f64, x0: f64, x1: f64) -> Self {
        Quintic::hermite(t0, dur, (x0, 0.0, 0.0), (x1, 0.0, 0.0))
    }
    /// A constant.
    pub fn constant(x: f64) -> Self {
        Quintic { t0: 0.0, dur: 1.0, c: [x, 0.0, 0.0, 0.0, 0.0, 0.0] }
    }
    pub fn value(&self, t: f64) -> f64 {
        let s = t - self.t0;
        let c = &self.c;
        c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))))
    }
    pub fn deriv(&self, t: f64) -> f64 {
        let s = t - self.t0;
        let c = &self.c;
        c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])))
    }
    pub fn deriv2(&self, t: f64) -> f64 {
        let s = t - self.t0;
        let c = &self.c;
        2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]))
    }
}

/// The C²-smooth bump `64 u³(1−u)³` on `[0, 1]` (peak 1 at u = ½; value, slope and curvature vanish at
/// both ends), zero outside.
pub fn bump(u: f64) -> f64 {
    if u <= 0.0 || u >= 1.0 {
        0.0
    } else {
        let w = u * (1.0 - u);
        64.0 * w * w * w
    }
}

/// A foot pose: `R_lab_F` and the F origin (heel contact point) in the lab frame, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub r_lab_f: UnitQuaternion<f64>,
    pub p_lab_m: Vector3<f64>,
}

impl Pose {
    /// Lab-frame position of a point given in F, m.
    pub fn point(&self, p_f: &Vector3<f64>) -> Vector3<f64> {
        self.p_lab_m + self.r_lab_f * p_f
    }
}

/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub fn ypr(yaw: f64, pitch: f64, roll: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(roll, pitch, yaw)
}

/// Extra smooth wander added to a Free segment over its whole duration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Bumps {
    /// Horizontal unit direction of the lateral wander (lab), and its peak, m.
    pub lateral_dir: Vector2<f64>,
    pub lateral_m: f64,
    /// Extra heel clearance at mid-swing, m.
    pub clearance_m: f64,
    /// Yaw wander peak, rad.
    pub yaw_rad: f64,
    /// Roll (inversion) peak, rad.
    pub roll_rad: f64,
}

/// One piece of the pose timeline.
#[allow(clippy::large_enum_variant)] // a few hundred segments per trial; boxing buys nothing
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    Still(Pose),
    /// `R = Rz(yaw)·Rot(axis_f, θ(t))`, `p = pivot_lab − R·pivot_f`.
    Pivot {
        yaw: f64,
        axis_f: Unit<Vector3<f64>>,
        theta: Quintic,
        pivot_f: Vector3<f64>,
        pivot_lab: Vector3<f64>,
    },
    /// Heel position, yaw, pitch, roll as quintics, plus bumps over `[t0, t1]`.
    Free {
        p: [Quintic; 3],
        yaw: Quintic,
        pitch: Quintic,
        roll: Quintic,
        bumps: Bumps,
    },
}

/// A segment `[t0, t1)` of the timeline, s in the trial's world time.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub t0: f64,
    pub t1: f64,
    pub motion: Motion,
}

impl Segment {
    /// The pose at `t` (formulas extrapolate outside `[t0, t1]`).
    pub fn pose(&self, t: f64) -> Pose {
        match &self.motion {
            Motion::Still(p) => *p,
            Motion::Pivot { yaw, axis_f, theta, pivot_f, pivot_lab } => {
                let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), *yaw)
                    * UnitQuaternion::from_axis_angle(axis_f, theta.value(t));
                Pose { r_lab_f: r, p_lab_m: pivot_lab - r * pivot_f }
            }
            Motion::Free { p, yaw, pitch, roll, bumps } => {
                let u = (t - self.t0) / (self.t1 - self.t0).max(1e-9);
                let b = bump(u);
                let mut pos = Vector3::new(p[0].value(t), p[1].value(t), p[2].value(t));
                pos.x += b * bumps.lateral_m * bumps.lateral_dir.x;
                pos.y += b * bumps.lateral_m * bumps.lateral_dir.y;
                pos.z += b * bumps.clearance_m;
                let r = ypr(yaw.value(t) + b * bumps.yaw_rad, pitch.value(t), roll.value(t) + b * bumps.roll_rad);
                Pose { r_lab_f: r, p_lab_m: pos }
            }
        }
    }
}

/// Position, velocity and acceleration of a lab point given by `f(t)`, by central differences with
/// step `h` (used only at segment joins to set the next spline's boundary conditions).
pub fn state3(f: &dyn Fn(f64) -> Vector3<f64>, t: f64, h: f64) -> [Vector3<f64>; 3] {
    let (a, b, c) = (f(t - h), f(t), f(t + h));
    [b, (c - a) / (2.0 * h), (c - 2.0 * b + a) / (h * h)]
}

/// The pose timeline of one trial: segments in time order, covering all time (the first and last
/// segments extend to ±∞).
#[derive(Debug, Clone, Default)]
pub struct Timeline {
    pub segments: Vec<Segment>,
}

impl Timeline {
    /// Append a segment starting where the last one ends.
    pub fn push(&mut self, t1: f64, motion: Motion) {
        let t0 = self.segments.last().map(|s| s.t1).unwrap_or(f64::NEG_INFINITY);
        self.segments.push(Segment { t0, t1, motion });
    }
    /// End time of the last segment.
    pub fn end(&self) -> f64 {
        self.segments.last().map(|s| s.t1).unwrap_or(0.0)
    }
    /// The segment index covering `t`.
    pub fn index(&self, t: f64) -> usize {
        let i = self.segments.partition_point(|s| s.t1 <= t);
        i.min(self.segments.len().saturating_sub(1))
    }
    /// The pose at `t`, s.
    pub fn pose(&self, t: f64) -> Pose {
        self.segments[self.index(t)].pose(t)
    }
    /// The pose of the last segment at its end.
    pub fn last_pose(&self) -> Pose {
        let s = self.segments.last().expect("timeline has segments");
        s.pose(s.t1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_meets_its_boundary_conditions() {
        let q = Quintic::hermite(1.0, 0.4, (0.3, -2.0, 5.0), (1.1, 0.7, -3.0));
        let (t0, t1) = (1.0, 1.4);
        assert!((q.value(t0) - 0.3).abs() < 1e-12 && (q.deriv(t0) + 2.0).abs() < 1e-10);
        assert!((q.deriv2(t0) - 5.0).abs() < 1e-9);
        assert!((q.value(t1) - 1.1).abs() < 1e-10 && (q.deriv(t1) - 0.7).abs() < 1e-9);
        assert!((q.deriv2(t1) + 3.0).abs() < 1e-7);
    }

    #[test]
    fn bump_is_c2_at_its_ends() {
        let h = 1e-4;
        for u in [0.0, 1.0] {
            let d1 = (bump(u + h) - bump(u - h)) / (2.0 * h);
            let d2 = (bump(u + h) - 2.0 * bump(u) + bump(u - h)) / (h * h);
            assert!(d1.abs() < 1e-6 && d2.abs() < 1e-2, "{u}: {d1} {d2}");
        }
        assert!((bump(0.5) - 1.0).abs() < 1e-12);
    }
}
