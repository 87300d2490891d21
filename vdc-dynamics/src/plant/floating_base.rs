//! The plant with a floating base: the base pose lives on SE(3) as a world position and a unit
//! quaternion, integrated with the joints by the same RK4 under the same zero-order hold.
//!
//! The state is `(p, q_B, ^{B_0}V, q, q̇)` with `ṗ = R v`, `q̇_B = ½ q_B ⊗ (0, ω)` (the base's angular
//! velocity `ω` in its own frame), `d/dt ^{B_0}V` and `q̈` from the floating-base articulated-body
//! algorithm ([`crate::floating::floating_forward_dynamics`]). The quaternion is renormalised at every
//! stage and after every step, so the rotation stays proper; no Euler angles, so no singularity. Joint
//! friction is explicit here (the implicit scheme of the fixed base has no floating counterpart yet).

use nalgebra::{Quaternion, UnitQuaternion, Vector3, Vector4};
use vdc_graph::spatial::{SpatialVector, Transform, angular, linear};

use super::Plant;
use crate::error::DynamicsError;
use crate::floating::{
    BaseState, FloatingWorkspace, floating_forward_dynamics_implicit, floating_inverse_dynamics,
};
use crate::power::PlantTruth;
use crate::robot::Robot;

/// The floating base's state, its held wrench and the buffers of its integration.
#[derive(Debug, Clone)]
pub(super) struct FloatingBase {
    position: Vector3<f64>,
    /// `[x, y, z, w]` (scalar last), unit.
    orientation: Vector4<f64>,
    velocity: SpatialVector,
    /// The base wrench held over the period (thrusters, reaction wheels), in the base frame.
    wrench: SpatialVector,
    /// `d/dt ^{B_0}V` at the current state under the torque and wrench last applied.
    acceleration: SpatialVector,
    ws: FloatingWorkspace,
    d_position: [Vector3<f64>; 4],
    d_orientation: [Vector4<f64>; 4],
    d_velocity: [SpatialVector; 4],
    /// World pose and velocity (own frame) of every body, for the momentum.
    world: Vec<Transform>,
    velocities: Vec<SpatialVector>,
    /// The base wrench the inverse dynamics of [`Plant::cut_forces`] gives back (equal to `wrench`).
    wrench_check: SpatialVector,
}

/// The system's momentum in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Momentum {
    /// Total linear momentum `P = Σ m_b ċ_b`, kg·m/s.
    pub linear: Vector3<f64>,
    /// Total angular momentum about the system's mass centre, kg·m²/s.
    pub angular: Vector3<f64>,
    /// `Σ_b |P_b|`: the sum of the bodies' own linear-momentum magnitudes, the scale of `linear`.
    pub linear_scale: f64,
    /// `Σ_b |L_b|` about the system's mass centre: the scale of `angular`.
    pub angular_scale: f64,
}

fn quaternion_of(v: &Vector4<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(v[3], v[0], v[1], v[2]))
}

fn pose_of(position: &Vector3<f64>, orientation: &Vector4<f64>) -> Transform {
    let rotation = quaternion_of(orientation).to_rotation_matrix().into_inner();
    Transform::new(rotation, *position)
}

/// `½ q ⊗ (0, ω)` in `[x, y, z, w]` order.
fn quaternion_rate(q: &Vector4<f64>, omega: &Vector3<f64>) -> Vector4<f64> {
    let (v, w) = (Vector3::new(q[0], q[1], q[2]), q[3]);
    let dv = 0.5 * (w * omega + v.cross(omega));
    Vector4::new(dv.x, dv.y, dv.z, -0.5 * v.dot(omega))
}

impl FloatingBase {
    pub(super) fn new(robot: &Robot, base: &BaseState) -> Result<FloatingBase, DynamicsError> {
        let rotation = nalgebra::Rotation3::from_matrix_unchecked(base.pose.rotation);
        let q = UnitQuaternion::from_rotation_matrix(&rotation);
        let good = base.pose.is_finite()
            && base.velocity.iter().all(|x| x.is_finite())
            && (base.pose.rotation.transpose() * base.pose.rotation
                - nalgebra::Matrix3::identity())
            .abs()
            .max()
                < 1e-6;
        if !good {
            return Err(DynamicsError::InvalidParameter {
                what: "initial base state".to_string(),
                message: "the pose must be finite with a proper rotation, the velocity finite"
                    .to_string(),
            });
        }
        let zero4 = [Vector4::zeros(); 4];
        Ok(FloatingBase {
            position: base.pose.translation,
            orientation: Vector4::new(q.i, q.j, q.k, q.w),
            velocity: base.velocity,
            wrench: SpatialVector::zeros(),
            acceleration: SpatialVector::zeros(),
            ws: FloatingWorkspace::new(robot),
            d_position: [Vector3::zeros(); 4],
            d_orientation: zero4,
            d_velocity: [SpatialVector::zeros(); 4],
            world: vec![Transform::identity(); robot.model().bodies().len()],
            velocities: vec![SpatialVector::zeros(); robot.model().bodies().len()],
            wrench_check: SpatialVector::zeros(),
        })
    }

    fn state(&self) -> BaseState {
        BaseState {
            pose: pose_of(&self.position, &self.orientation),
            velocity: self.velocity,
        }
    }
}

impl Plant {
    /// Frees the root link: from now on the base floats from `base` (pose in the world, velocity in its
    /// own frame), driven only by the base wrench of [`Plant::set_base_wrench`] (zero: free-floating).
    /// External loads and a friction law of one's own are not available with a floating base.
    pub fn with_floating_base(mut self, base: &BaseState) -> Result<Plant, DynamicsError> {
        if !self.environment.loads.is_empty() || self.environment.friction.is_some() {
            return Err(unsupported());
        }
        self.floating = Some(Box::new(FloatingBase::new(&self.robot, base)?));
        self.last.0 = false;
        self.update_base_acceleration(&vec![0.0; self.robot.dof()])?;
        Ok(self)
    }

    /// The floating base's pose and velocity; `None` for a fixed base.
    pub fn base(&self) -> Option<BaseState> {
        self.floating.as_ref().map(|f| f.state())
    }

    /// The base's acceleration `d/dt ^{B_0}V` at the current state under the torque and base wrench last
    /// applied: what an inertial measurement unit on the base reads at the sampling instant, before the
    /// next torque takes over (zero for a fixed base).
    pub fn base_acceleration(&self) -> SpatialVector {
        self.floating
            .as_ref()
            .map_or(SpatialVector::zeros(), |f| f.acceleration)
    }

    /// Holds the base wrench `wrench` (base frame, about its origin) from the next [`Plant::advance`] on;
    /// an error for a fixed base or a non-finite wrench.
    pub fn set_base_wrench(&mut self, wrench: &SpatialVector) -> Result<(), DynamicsError> {
        let Some(base) = self.floating.as_mut() else {
            return Err(DynamicsError::InvalidParameter {
                what: "base wrench".to_string(),
                message: "the base is fixed".to_string(),
            });
        };
        if !wrench.iter().all(|x| x.is_finite()) {
            return Err(DynamicsError::InvalidParameter {
                what: "base wrench".to_string(),
                message: format!("{:?} is not finite", wrench.as_slice()),
            });
        }
        base.wrench = *wrench;
        Ok(())
    }

    /// One RK4 step of the floating robot under `tau` and the held base wrench.
    pub(super) fn rk4_step_floating(&mut self, tau: &[f64], h: f64) -> Result<(), DynamicsError> {
        const STAGE: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
        let n = self.robot.dof();
        let Some(base) = self.floating.as_mut() else {
            return Ok(());
        };
        for k in 0..4 {
            let c = STAGE[k] * h;
            let (mut position, mut orientation, mut velocity) =
                (base.position, base.orientation, base.velocity);
            if k > 0 {
                position += c * base.d_position[k - 1];
                orientation += c * base.d_orientation[k - 1];
                velocity += c * base.d_velocity[k - 1];
                orientation.normalize_mut();
            }
            for i in 0..n {
                let (dq, dqd) = if k == 0 {
                    (0.0, 0.0)
                } else {
                    (self.dq[k - 1][i], self.dqd[k - 1][i])
                };
                self.stage_q[i] = self.q[i] + c * dq;
                self.stage_qd[i] = self.qd[i] + c * dqd;
            }
            let stage = BaseState {
                pose: pose_of(&position, &orientation),
                velocity,
            };
            base.d_position[k] = stage.pose.rotation * linear(&velocity);
            base.d_orientation[k] = quaternion_rate(&orientation, &angular(&velocity));
            self.dq[k].copy_from_slice(&self.stage_qd);
            floating_forward_dynamics(
                &self.robot,
                &mut base.ws,
                &stage,
                &self.stage_q,
                &self.stage_qd,
                &base.wrench,
                tau,
                h,
                &mut base.d_velocity[k],
                &mut self.dqd[k],
            )?;
        }
        let sixth = h / 6.0;
        let d = &base.d_position;
        base.position += sixth * (d[0] + 2.0 * d[1] + 2.0 * d[2] + d[3]);
        let d = &base.d_orientation;
        base.orientation += sixth * (d[0] + 2.0 * d[1] + 2.0 * d[2] + d[3]);
        base.orientation.normalize_mut();
        let d = &base.d_velocity;
        base.velocity += sixth * (d[0] + 2.0 * d[1] + 2.0 * d[2] + d[3]);
        for i in 0..n {
            self.q[i] +=
                sixth * (self.dq[0][i] + 2.0 * self.dq[1][i] + 2.0 * self.dq[2][i] + self.dq[3][i]);
            self.qd[i] += sixth
                * (self.dqd[0][i] + 2.0 * self.dqd[1][i] + 2.0 * self.dqd[2][i] + self.dqd[3][i]);
        }
        if !(base.position.iter().chain(base.velocity.iter()))
            .all(|x| x.is_finite() && x.abs() <= super::DIVERGENCE_LIMIT)
        {
            return Err(DynamicsError::Diverged {
                time: self.time,
                what: "base state",
                joint: "(floating base)".to_string(),
                cause: String::new(),
            });
        }
        Ok(())
    }

    /// The base acceleration at the current state under `tau` and the held wrench (the IMU reading).
    pub(super) fn update_base_acceleration(&mut self, tau: &[f64]) -> Result<(), DynamicsError> {
        // The joint accelerations land in the scratch buffer, taken out for the call (no allocation: an
        // empty Vec stands in meanwhile).
        let mut scratch = std::mem::take(&mut self.scratch);
        let result = self.floating_accelerations(tau, &mut scratch);
        self.scratch = scratch;
        result
    }

    /// The system's momentum now, in the world frame (`None` for a fixed base): total linear momentum,
    /// angular momentum about the mass centre, and their scales. Allocates nothing.
    pub fn momentum(&mut self) -> Option<Momentum> {
        let base = self.floating.as_mut()?;
        let model = self.robot.model();
        base.world[0] = pose_of(&base.position, &base.orientation);
        // Body velocities in their own frames: V_b = ^bU_p V_p + S q̇ (the plant's forward pass).
        base.velocities[0] = base.velocity;
        for (j, joint) in model.compiled_joints().iter().enumerate() {
            let x = joint.placement_at(self.q[j]);
            let (b, p) = (j + 1, joint.parent);
            base.world[b] = base.world[p].compose(&x);
            base.velocities[b] =
                x.velocity_to_child(&base.velocities[p]) + joint.subspace() * self.qd[j];
        }
        // Per body, world frame: P_b = R p_b, L_b about the world origin = R l_b + r_b × P_b; the mass
        // centre c = Σ R h_b + m_b r_b over M.
        let (mut p_total, mut l_origin, mut first, mut mass) =
            (Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), 0.0);
        for (b, inertia) in self.robot.inertias().iter().enumerate() {
            let pose = &base.world[b];
            let h = inertia.momentum(&base.velocities[b]);
            let p = pose.rotation * linear(&h);
            p_total += p;
            l_origin += pose.rotation * angular(&h) + pose.translation.cross(&p);
            first += pose.rotation * inertia.first_moment + pose.translation * inertia.mass;
            mass += inertia.mass;
        }
        let centre = first / mass;
        let (mut linear_scale, mut angular_scale) = (0.0, 0.0);
        for (b, inertia) in self.robot.inertias().iter().enumerate() {
            let pose = &base.world[b];
            let h = inertia.momentum(&base.velocities[b]);
            let p = pose.rotation * linear(&h);
            let about_centre = pose.rotation * angular(&h) + (pose.translation - centre).cross(&p);
            linear_scale += p.norm();
            angular_scale += about_centre.norm();
        }
        Some(Momentum {
            linear: p_total,
            angular: l_origin - centre.cross(&p_total),
            linear_scale,
            angular_scale,
        })
    }
}

impl Plant {
    /// [`Plant::accelerations`] of the floating robot: the base acceleration of the same call is kept for
    /// [`Plant::cut_forces`].
    pub(super) fn floating_accelerations(
        &mut self,
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let Some(base) = self.floating.as_mut() else {
            return Ok(());
        };
        let state = base.state();
        floating_forward_dynamics_implicit(
            &self.robot,
            &mut base.ws,
            &state,
            &self.q,
            &self.qd,
            &base.wrench,
            tau,
            self.step,
            &mut base.acceleration,
            qdd,
        )
    }

    /// [`Plant::cut_forces`] of the floating robot: the true cut forces from the floating-base inverse
    /// dynamics with the base acceleration of the last [`Plant::accelerations`].
    pub(super) fn floating_cut_forces(
        &mut self,
        qdd: &[f64],
    ) -> Result<PlantTruth<'_>, DynamicsError> {
        super::implicit_friction_terms(
            &self.robot,
            &self.qd,
            qdd,
            self.step,
            self.environment.friction.is_none(),
            &mut self.implicit_friction,
        );
        let Some(base) = self.floating.as_mut() else {
            return Err(DynamicsError::InvalidParameter {
                what: "floating base".to_string(),
                message: "the base is fixed".to_string(),
            });
        };
        let state = base.state();
        floating_inverse_dynamics(
            &self.robot,
            &mut base.ws,
            &state,
            &base.acceleration,
            &self.q,
            &self.qd,
            qdd,
            &mut base.wrench_check,
            &mut self.scratch,
        )?;
        Ok(PlantTruth {
            robot: &self.robot,
            q: &self.q,
            qd: &self.qd,
            forces: base.ws.forces(),
            velocities: base.ws.velocities(),
            external: &[],
            implicit_friction: &self.implicit_friction,
            base_acceleration: Some(base.acceleration),
        })
    }
}

fn unsupported() -> DynamicsError {
    DynamicsError::InvalidParameter {
        what: "floating base".to_string(),
        message:
            "external loads and a friction law of one's own are not available with a floating base"
                .to_string(),
    }
}

/// The error of [`Plant::add_load`] and [`Plant::set_friction_model`] on a floating plant.
pub(super) fn unsupported_with_floating() -> DynamicsError {
    unsupported()
}
