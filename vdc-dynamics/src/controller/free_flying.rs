//! The free-flying base as one more controlled subsystem (theory note §7.1): thrusters or reaction
//! wheels apply a 6-D wrench to the base, which follows a desired pose.
//!
//! # Required velocity
//!
//! With the measured pose `(p, R)` of the base, its velocity `^{B_0}V = [v; ω]` (base frame) and the
//! desired `(p_d, R_d)` with their rates (world frame), the base's required velocity is
//!
//! ```text
//!   v_r = Rᵀ (ṗ_d + λ e_p),                e_p = p_d - p            (world)
//!   ω_r = Rᵀ ω_d + λ e_o,                  e_o = 2 sgn(w) u         (base frame)
//! ```
//!
//! where `(w, u)` is the unit quaternion of the attitude error `R_e = Rᵀ R_d`. `e_o` is the quaternion's
//! vector part: `2 sin(θ/2)` times the error's axis, the rotation vector to first order, smooth in the
//! attitude (no Euler angles, no singularity), the sign choosing the shorter way round. With `V = V_r`
//! the errors decay as `ė_p = -λ e_p` and `u̇ = -λ w u`: the error's axis stays put and its angle
//! shrinks, for any error below π.
//!
//! # Its time derivative, exactly
//!
//! `d/dt Rᵀ = -[ω]× Rᵀ` and `Ṙ_e = [η]× R_e` with `η = Rᵀ ω_d - ω`, so `q̇_e = ½ (0, η) ⊗ q_e` gives
//! `ė_o = 2 u̇ = w η + η × u` (sign included), and
//!
//! ```text
//!   d/dt v_r = -ω × v_r + Rᵀ (p̈_d + λ (ṗ_d - R v))
//!   d/dt ω_r = -ω × (Rᵀ ω_d) + Rᵀ ω̇_d + λ (w η + η × u)
//! ```
//!
//! from the measured state and the desired one only: no base acceleration is needed (unlike the
//! free-floating base, whose `V_r = V` does), and no differences are taken.
//!
//! # Wrench
//!
//! The base's required net force is `F*_r = Y θ̂ + K (V_r - V)` like any body's, with its own estimates
//! adapted by the same P-function; the back-propagation adds every child's required force, and the
//! total `^{B_0}F_r` is the wrench command (base frame, about its origin).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use vdc_graph::kinematics::Root;
use vdc_graph::spatial::{SpatialVector, Transform, angular, linear, spatial};

use crate::adaptation::{BoundRule, ProjectedEstimates};
use crate::error::DynamicsError;
use crate::parameters::ParameterLayout;
use crate::robot::Robot;
use crate::trajectory::{BasePoseTarget, BaseTrajectory};

/// Gains of a free-flying base.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseGains {
    /// λ (1/s): bandwidth of the pose error in the required velocity (position and attitude).
    pub lambda: f64,
    /// Diagonal of the base's `K` (linear N·s/m, then angular N·m·s/rad).
    pub k_body: [f64; 6],
    /// One adaptation gain ρ per base parameter (13 or 10, the controller's parameterization).
    pub rho: Vec<f64>,
}

/// What the last control step computed for a free-flying base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseControlSnapshot {
    /// The desired pose at the step's time.
    pub target: BasePoseTarget,
    /// `e_p = p_d - p` (world), m.
    pub position_error: Vector3<f64>,
    /// `e_o = 2 sgn(w) u` (base frame): the attitude error's quaternion vector part, doubled.
    pub orientation_error: Vector3<f64>,
    /// The attitude error's angle `θ = 2 atan2(|u|, |w|)`, rad.
    pub angle_error: f64,
    /// `^{B_0}V_r`.
    pub velocity_r: SpatialVector,
    /// `d/dt ^{B_0}V_r` (without gravity).
    pub acceleration_r: SpatialVector,
    /// The wrench command `^{B_0}F_r` (base frame, about its origin).
    pub wrench: SpatialVector,
}

/// The controller's state for a free-flying base.
#[derive(Debug)]
pub(super) struct FreeFlyingBase {
    trajectory: Box<dyn BaseTrajectory>,
    pub(super) gains: BaseGains,
    pub(super) estimates: ProjectedEstimates,
    /// The estimates the adaptation started from (the bound rule's initial values, clamped).
    pub(super) initial: Vec<f64>,
    pub(super) nominal: Vec<f64>,
    pub(super) signals: Vec<f64>,
    pub(super) snapshot: BaseControlSnapshot,
}

impl FreeFlyingBase {
    /// The base's controller state: its nominal parameters (the root link's inertia in the controller's
    /// model) with the bound rule's initial estimates and bounds.
    pub(super) fn new(
        robot: &Robot,
        layout: &ParameterLayout,
        bounds: &BoundRule,
        trajectory: Box<dyn BaseTrajectory>,
        gains: BaseGains,
    ) -> Result<FreeFlyingBase, DynamicsError> {
        let per_body = layout.per_body();
        let fine = gains.lambda.is_finite()
            && gains.lambda > 0.0
            && gains
                .k_body
                .iter()
                .chain(&gains.rho)
                .all(|k| k.is_finite() && *k >= 0.0);
        if !fine || gains.rho.len() != per_body {
            return Err(DynamicsError::InvalidParameter {
                what: "base gains".to_string(),
                message: format!(
                    "{gains:?}: lambda must be positive, k_body and rho finite and non-negative, with one rho per base parameter ({per_body})"
                ),
            });
        }
        let target = trajectory.evaluate(0.0);
        if !target.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                what: "desired base pose".to_string(),
                message: "is not finite at t = 0".to_string(),
            });
        }
        let mut nominal = Vec::with_capacity(per_body);
        layout
            .parameterization()
            .extend_values(&robot.inertias()[0], &mut nominal);
        let margins = super::parameter_margins(&nominal, layout);
        let mut estimates = ProjectedEstimates::with_capacity(per_body);
        for ((value, margin), rho) in nominal.iter().zip(margins).zip(&gains.rho) {
            let (initial, lo, hi) = bounds.apply(*value, margin);
            estimates.push(initial, lo, hi, *rho);
        }
        Ok(FreeFlyingBase {
            trajectory,
            gains,
            initial: estimates.estimate.clone(),
            estimates,
            signals: vec![0.0; nominal.len()],
            nominal,
            snapshot: BaseControlSnapshot {
                target,
                position_error: Vector3::zeros(),
                orientation_error: Vector3::zeros(),
                angle_error: 0.0,
                velocity_r: SpatialVector::zeros(),
                acceleration_r: SpatialVector::zeros(),
                wrench: SpatialVector::zeros(),
            },
        })
    }

    /// The root's motion at time `t` from the measured pose and velocity: `V`, the required `V_r` and
    /// `d/dt V_r` (module documentation) with gravity `up` (base frame) folded into the acceleration.
    pub(super) fn required_root(
        &mut self,
        t: f64,
        pose: &Transform,
        velocity: &SpatialVector,
        up: &Vector3<f64>,
    ) -> Result<Root, DynamicsError> {
        let target = self.trajectory.evaluate(t);
        if !target.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                what: "desired base pose".to_string(),
                message: format!("is not finite at t = {t}"),
            });
        }
        let motion = required_motion(pose, velocity, &target, self.gains.lambda);
        let s = &mut self.snapshot;
        s.target = target;
        s.position_error = motion.position_error;
        s.orientation_error = motion.orientation_error;
        s.angle_error = motion.angle_error;
        s.velocity_r = motion.velocity_r;
        s.acceleration_r = motion.acceleration_r;
        Ok(Root {
            velocity: *velocity,
            velocity_r: motion.velocity_r,
            acceleration: motion.acceleration_r + spatial(up, &Vector3::zeros()),
        })
    }
}

/// The pose errors and the required motion of the base.
#[derive(Debug, Clone, Copy)]
pub(super) struct RequiredBaseMotion {
    pub(super) position_error: Vector3<f64>,
    pub(super) orientation_error: Vector3<f64>,
    pub(super) angle_error: f64,
    pub(super) velocity_r: SpatialVector,
    pub(super) acceleration_r: SpatialVector,
}

/// `V_r` and `d/dt V_r` of the base (module documentation).
pub(super) fn required_motion(
    pose: &Transform,
    velocity: &SpatialVector,
    target: &BasePoseTarget,
    lambda: f64,
) -> RequiredBaseMotion {
    let rt: Matrix3<f64> = pose.rotation.transpose();
    let (v, omega) = (linear(velocity), angular(velocity));
    let position_error = target.position - pose.translation;
    let v_r = rt * (target.velocity + lambda * position_error);
    let world_velocity = pose.rotation * v;
    let dv_r = -omega.cross(&v_r)
        + rt * (target.acceleration + lambda * (target.velocity - world_velocity));
    // The attitude error R_e = Rᵀ R_d as a unit quaternion (w, u), w ≥ 0: the shorter rotation.
    let error = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        rt * target.rotation,
    ));
    let sign = if error.w < 0.0 { -1.0 } else { 1.0 };
    let (w, u) = (sign * error.w, sign * error.imag());
    let orientation_error = 2.0 * u;
    let omega_d = rt * target.angular_velocity;
    let eta = omega_d - omega;
    let de_o = w * eta + eta.cross(&u);
    let omega_r = omega_d + lambda * orientation_error;
    let domega_r = -omega.cross(&omega_d) + rt * target.angular_acceleration + lambda * de_o;
    RequiredBaseMotion {
        position_error,
        orientation_error,
        angle_error: 2.0 * u.norm().atan2(w),
        velocity_r: spatial(&v_r, &omega_r),
        acceleration_r: spatial(&dv_r, &domega_r),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rotation by the rotation vector `r` (angle |r| about r / |r|).
    fn exp(r: Vector3<f64>) -> Matrix3<f64> {
        Rotation3::new(r).into_inner()
    }

    /// A base that moves and turns, `p(t) = p₀ + v t`, `R(t) = R₀ exp(ω_b t)` (ω_b in the base frame), and a
    /// target that does too, `p_d = a + b t + c t²/2`, `R_d = exp(n (w₀ t + w₁ t²/2)) R_d0` (ω_d = n (w₀ + w₁ t)
    /// in the world, ω̇_d = n w₁).
    fn at(t: f64) -> (Transform, SpatialVector, BasePoseTarget) {
        let v_world = Vector3::new(0.3, -0.2, 0.1);
        let omega_base = Vector3::new(0.2, -0.5, 0.4);
        let rotation = exp(Vector3::new(0.3, 0.1, -0.2)) * exp(omega_base * t);
        let pose = Transform {
            rotation,
            translation: Vector3::new(0.1, 0.2, -0.1) + v_world * t,
        };
        let velocity = spatial(&(rotation.transpose() * v_world), &omega_base);
        let (a, b, c) = (
            Vector3::new(0.5, -0.1, 0.2),
            Vector3::new(-0.2, 0.3, 0.1),
            Vector3::new(0.4, 0.2, -0.3),
        );
        let n = Vector3::new(1.0, 2.0, -2.0) / 3.0;
        let (w0, w1) = (0.6, -0.8);
        let target = BasePoseTarget {
            position: a + b * t + c * (0.5 * t * t),
            velocity: b + c * t,
            acceleration: c,
            rotation: exp(n * (w0 * t + 0.5 * w1 * t * t)) * exp(Vector3::new(-0.4, 0.7, 0.2)),
            angular_velocity: n * (w0 + w1 * t),
            angular_acceleration: n * w1,
        };
        (pose, velocity, target)
    }

    /// `V_r` against its definition, `Rᵀ (ṗ_d + λ (p_d - p))` and `Rᵀ ω_d + λ e_o` with `e_o = 2 sin(θ/2) a`
    /// for the attitude error `Rᵀ R_d` = rotation by θ ≤ π about `a` (its logarithm), and `d/dt V_r` against
    /// central differences of `V_r` along the motion.
    #[test]
    fn the_required_motion_is_its_definition_and_its_derivative() {
        let lambda = 3.0;
        let t = 0.4;
        let (pose, velocity, target) = at(t);
        let motion = required_motion(&pose, &velocity, &target, lambda);
        let rt = pose.rotation.transpose();
        let v_r = rt * (target.velocity + lambda * (target.position - pose.translation));
        let log = Rotation3::from_matrix(&(rt * target.rotation)).scaled_axis();
        let angle = log.norm();
        assert!(angle > 0.3 && angle < 3.0, "{angle}");
        let e_o = 2.0 * (0.5 * angle).sin() * log / angle;
        let omega_r = rt * target.angular_velocity + lambda * e_o;
        let defined = spatial(&v_r, &omega_r);
        assert!((motion.velocity_r - defined).norm() < 1e-12, "{motion:?}");
        assert!((motion.orientation_error - e_o).norm() < 1e-12);
        assert!((motion.angle_error - angle).abs() < 1e-12);
        assert!((motion.position_error - (target.position - pose.translation)).norm() < 1e-15);
        let h = 1e-5;
        let required = |t: f64| {
            let (pose, velocity, target) = at(t);
            required_motion(&pose, &velocity, &target, lambda).velocity_r
        };
        let difference = (required(t + h) - required(t - h)) / (2.0 * h);
        // Central differences: error h² |V_r'''| / 6, about 1e-10 here, and round-off 1e-16 / h.
        assert!(
            (motion.acceleration_r - difference).norm() < 1e-8,
            "{:?} {:?}",
            motion.acceleration_r,
            difference
        );
        assert!(motion.acceleration_r.norm() > 0.5);
    }

    /// Attitude errors near a half turn, where a rotation matrix's quaternion may come out with `w < 0`:
    /// the error is always the shorter rotation, `2 sin(θ/2) a` with θ ≤ π.
    #[test]
    fn the_attitude_error_is_the_shorter_rotation() {
        let (pose, velocity, mut target) = at(0.0);
        let mut negative = 0;
        for k in 0..24 {
            let axis = Vector3::new((k as f64).sin(), (1.7 * k as f64).cos(), 0.5).normalize();
            let angle = 2.6 + 0.02 * k as f64;
            let error = exp(axis * angle);
            target.rotation = pose.rotation * error;
            let motion = required_motion(&pose, &velocity, &target, 1.0);
            let e_o = 2.0 * (0.5 * angle).sin() * axis;
            assert!(
                (motion.orientation_error - e_o).norm() < 1e-9,
                "{k}: {motion:?}"
            );
            assert!((motion.angle_error - angle).abs() < 1e-9, "{k}");
            let raw =
                UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(error));
            negative += usize::from(raw.w < 0.0);
        }
        // The sign choice is exercised: some of these come out of the conversion with w < 0.
        assert!(negative > 0);
    }
}
