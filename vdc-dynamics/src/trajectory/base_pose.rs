//! Desired poses of a free-flying base: where the base should be and how it should be turned at time
//! `t` (world frame), with the first two time derivatives of both.
//!
//! [`RpyPoseTrajectory`] builds one from six scalar trajectories: the position `[x, y, z]` and the
//! fixed-axis roll-pitch-yaw angles of the URDF (`R = R_z(y) R_y(p) R_x(r)`). The angles only describe
//! the desired attitude; the controller compares attitudes on SO(3), so the description's own gimbal
//! lock (pitch ±π/2) is the only place where it cannot be used.

use nalgebra::{Matrix3, Vector3};
use std::fmt;

use super::{DesiredState, JointTrajectory};

/// The desired pose of the base at one instant, with its velocity and acceleration, all in the world
/// frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasePoseTarget {
    /// Desired position `p_d` of the base origin, m.
    pub position: Vector3<f64>,
    /// `ṗ_d`, m/s.
    pub velocity: Vector3<f64>,
    /// `p̈_d`, m/s².
    pub acceleration: Vector3<f64>,
    /// Desired attitude `^I R_d`.
    pub rotation: Matrix3<f64>,
    /// Desired angular velocity `ω_d` (world frame), `Ṙ_d = [ω_d]× R_d`, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// `ω̇_d` (world frame), rad/s².
    pub angular_acceleration: Vector3<f64>,
}

impl BasePoseTarget {
    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        let vectors = [
            &self.position,
            &self.velocity,
            &self.acceleration,
            &self.angular_velocity,
            &self.angular_acceleration,
        ];
        vectors.iter().all(|v| v.iter().all(|x| x.is_finite()))
            && self.rotation.iter().all(|x| x.is_finite())
    }
}

/// A desired base pose over time. Implementations must not allocate in
/// [`evaluate`](BaseTrajectory::evaluate): it runs in the control loop.
pub trait BaseTrajectory: Send + Sync + fmt::Debug {
    /// The desired pose, velocity and acceleration at time `t` (s).
    fn evaluate(&self, t: f64) -> BasePoseTarget;
}

/// A base pose from six scalar trajectories: `x, y, z` (m, world) and roll, pitch, yaw (rad, the URDF's
/// fixed axes).
///
/// ```
/// use vdc_dynamics::trajectory::{
///     BaseTrajectory, ConstantTrajectory, ExpressionTrajectory, JointTrajectory, RpyPoseTrajectory,
/// };
///
/// let c = |x: f64| -> Box<dyn JointTrajectory> { Box::new(ConstantTrajectory(x)) };
/// let yaw: Box<dyn JointTrajectory> = Box::new(ExpressionTrajectory::parse("0.1 * t")?);
/// let target = RpyPoseTrajectory::new([c(1.0), c(0.0), c(0.0)], [c(0.0), c(0.0), yaw]);
/// let at = target.evaluate(2.0);
/// assert!((at.rotation[(1, 0)] - 0.2f64.sin()).abs() < 1e-15);
/// assert!((at.angular_velocity.z - 0.1).abs() < 1e-15);
/// # Ok::<(), vdc_dynamics::trajectory::TrajectoryError>(())
/// ```
#[derive(Debug)]
pub struct RpyPoseTrajectory {
    position: [Box<dyn JointTrajectory>; 3],
    rpy: [Box<dyn JointTrajectory>; 3],
}

impl RpyPoseTrajectory {
    /// The pose whose position is `position = [x, y, z]` and whose attitude is `rpy = [roll, pitch, yaw]`.
    pub fn new(
        position: [Box<dyn JointTrajectory>; 3],
        rpy: [Box<dyn JointTrajectory>; 3],
    ) -> RpyPoseTrajectory {
        RpyPoseTrajectory { position, rpy }
    }
}

fn elementary(axis: usize, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    match axis {
        0 => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        1 => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        _ => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

impl BaseTrajectory for RpyPoseTrajectory {
    /// With `R = R_z(y) R_y(p) R_x(r)`, the world angular velocity is `ω = ẏ e_z + ṗ a_y + ṙ a_x`, the
    /// axes `a_y = R_z e_y` and `a_x = R_z R_y e_x` turning with `ȧ_y = (ẏ e_z) × a_y` and
    /// `ȧ_x = (ẏ e_z + ṗ a_y) × a_x`, so that
    /// `ω̇ = ÿ e_z + p̈ a_y + r̈ a_x + ṗ (ẏ e_z × a_y) + ṙ ((ẏ e_z + ṗ a_y) × a_x)`.
    fn evaluate(&self, t: f64) -> BasePoseTarget {
        let p: [DesiredState; 3] = std::array::from_fn(|k| self.position[k].evaluate(t));
        let [r, pitch, y]: [DesiredState; 3] = std::array::from_fn(|k| self.rpy[k].evaluate(t));
        let rz = elementary(2, y.position);
        let rzy = rz * elementary(1, pitch.position);
        let rotation = rzy * elementary(0, r.position);
        let e_z = Vector3::z();
        let a_y = rz * Vector3::y();
        let a_x = rzy * Vector3::x();
        let yaw_rate = y.velocity * e_z;
        let omega = yaw_rate + pitch.velocity * a_y + r.velocity * a_x;
        let alpha = y.acceleration * e_z
            + pitch.acceleration * a_y
            + r.acceleration * a_x
            + pitch.velocity * yaw_rate.cross(&a_y)
            + r.velocity * (yaw_rate + pitch.velocity * a_y).cross(&a_x);
        BasePoseTarget {
            position: Vector3::new(p[0].position, p[1].position, p[2].position),
            velocity: Vector3::new(p[0].velocity, p[1].velocity, p[2].velocity),
            acceleration: Vector3::new(p[0].acceleration, p[1].acceleration, p[2].acceleration),
            rotation,
            angular_velocity: omega,
            angular_acceleration: alpha,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::ExpressionTrajectory;

    fn expr(text: &str) -> Box<dyn JointTrajectory> {
        Box::new(ExpressionTrajectory::parse(text).unwrap())
    }

    fn skew_vee(m: &Matrix3<f64>) -> Vector3<f64> {
        0.5 * Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        )
    }

    /// The oracle: `[ω]× = Ṙ Rᵀ` with `Ṙ` by central differences of the rotation, and `ω̇` by central
    /// differences of `ω`, on all three angles moving at once.
    #[test]
    fn angular_velocity_and_acceleration_match_differences_of_the_rotation() {
        let target = RpyPoseTrajectory::new(
            [expr("0.1 * t"), expr("0"), expr("sin(t)")],
            [
                expr("0.3 * sin(1.3 * t)"),
                expr("0.5 * cos(0.7 * t)"),
                expr("0.2 + 0.8 * t * t"),
            ],
        );
        let h = 1e-5;
        for t in [0.0, 0.4, 1.7] {
            let (before, now, after) = (
                target.evaluate(t - h),
                target.evaluate(t),
                target.evaluate(t + h),
            );
            let r_dot = (after.rotation - before.rotation) / (2.0 * h);
            let omega = skew_vee(&(r_dot * now.rotation.transpose()));
            // Measured: at most 3.7e-10 rad/s and 2.5e-10 rad/s² over the three times (the differences'
            // truncation and round-off at h = 1e-5).
            assert!((omega - now.angular_velocity).norm() < 1e-9, "{t}");
            let alpha = (after.angular_velocity - before.angular_velocity) / (2.0 * h);
            assert!((alpha - now.angular_acceleration).norm() < 7.5e-10, "{t}");
            assert!((now.velocity.z - t.cos()).abs() < 1e-12);
        }
    }
}
