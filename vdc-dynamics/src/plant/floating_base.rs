//! The plant with a floating base: the base pose lives on SE(3) as a world position and a unit
//! quaternion, integrated with the joints by the same RK4 under the same zero-order hold.
//!
//! The state is `(p, q_B, ^{B_0}V, q, q̇)` with `ṗ = R v`, `q̇_B = ½ q_B ⊗ (0, ω)` (the base's angular
//! velocity `ω` in its own frame), `d/dt ^{B_0}V` and `q̈` from the floating-base articulated-body
//! algorithm ([`crate::floating::floating_forward_dynamics`]). The quaternion is renormalised at every
//! stage and after every step, so the rotation stays proper; no Euler angles, so no singularity.
//!
//! Joint friction is linearly implicit over the RK4 step as with a fixed base, by the same
//! articulated-body passes ([`crate::floating::floating_forward_dynamics_implicit`]): the secant slope
//! `h B` of each joint's law enters that joint's row as an armature for the step, and nothing enters the
//! base's six rows, so the momentum balance is the plain dynamics' (an armature is an effort between a
//! joint's parent and child, internal to the robot). The true cut forces carry the same `h B q̈`.
//!
//! The impulse of the external wrenches rides in the same RK4 as six more states, so that the momentum
//! balance `P(t) - P(0) = J_P(t)`, `L(t) - L(0) = J_L(t)` holds to the integrator's order (a quadrature
//! of its own would add its own error): in the world frame, with the base wrench `[f; n]` (base frame,
//! about its origin), the base rotation `R`, the total mass `M`, gravity `g` and the mass centre at
//! `c = p + R c_B`,
//!
//! ```text
//!   d/dt J_P = R f + M g
//!   d/dt J_L = R n + (p - c) × R f = R (n - c_B × f)
//! ```
//!
//! the moment about the mass centre (`d/dt L_c = Σ (r_i - c) × F_i` holds about the mass centre even as
//! it moves), to which gravity, acting at the mass centre, adds nothing.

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
    /// `[J_P, J_L]`: the impulse of the external wrenches since the base was freed (world frame; the
    /// angular one about the moving mass centre), and its rate at the four RK4 stages.
    impulse: [Vector3<f64>; 2],
    d_impulse: [[Vector3<f64>; 2]; 4],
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
    /// `J_P = ∫ (R f + M g) dt`: the impulse of the base wrench and of gravity since the base was freed
    /// (world frame), N·s; `P - J_P` is conserved.
    pub linear_impulse: Vector3<f64>,
    /// `J_L = ∫ R (n - c_B × f) dt`: the angular impulse of the base wrench about the moving mass centre
    /// since the base was freed (world frame; gravity has no moment about it), N·m·s; `L - J_L` is
    /// conserved.
    pub angular_impulse: Vector3<f64>,
}

fn quaternion_of(v: &Vector4<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(v[3], v[0], v[1], v[2]))
}

fn pose_of(position: &Vector3<f64>, orientation: &Vector4<f64>) -> Transform {
    let rotation = quaternion_of(orientation).to_rotation_matrix().into_inner();
    Transform::new(rotation, *position)
}

/// The total mass `M` and the first moment `Σ_b (m_b t_b + R_b h_b)` of the robot in the base frame at
/// joint positions `q` (`c_B` is their ratio), with `poses` (one per body) for the bodies' poses in the
/// base frame.
fn mass_and_first_moment(robot: &Robot, q: &[f64], poses: &mut [Transform]) -> (f64, Vector3<f64>) {
    poses[0] = Transform::identity();
    for (j, joint) in robot.model().compiled_joints().iter().enumerate() {
        poses[j + 1] = poses[joint.parent].compose(&joint.placement_at(q[j]));
    }
    let (mut mass, mut first) = (0.0, Vector3::zeros());
    for (pose, inertia) in poses.iter().zip(robot.inertias()) {
        mass += inertia.mass;
        first += pose.rotation * inertia.first_moment + pose.translation * inertia.mass;
    }
    (mass, first)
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
            impulse: [Vector3::zeros(); 2],
            d_impulse: [[Vector3::zeros(); 2]; 4],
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
            // The external impulse's rate (module documentation); the mass centre only when a force acts.
            let (force, moment) = (linear(&base.wrench), angular(&base.wrench));
            let gravity = self.robot.gravity();
            let (mass, first) = if force != Vector3::zeros() || gravity != Vector3::zeros() {
                mass_and_first_moment(&self.robot, &self.stage_q, &mut base.world)
            } else {
                (0.0, Vector3::zeros())
            };
            let arm = if mass > 0.0 {
                first / mass
            } else {
                Vector3::zeros()
            };
            base.d_impulse[k] = [
                stage.pose.rotation * force + mass * gravity,
                stage.pose.rotation * (moment - arm.cross(&force)),
            ];
            self.dq[k].copy_from_slice(&self.stage_qd);
            floating_forward_dynamics_implicit(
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
        for (i, impulse) in base.impulse.iter_mut().enumerate() {
            let d = |k: usize| base.d_impulse[k][i];
            *impulse += sixth * (d(0) + 2.0 * d(1) + 2.0 * d(2) + d(3));
        }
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
            linear_impulse: base.impulse[0],
            angular_impulse: base.impulse[1],
        })
    }
}

impl Plant {
    /// [`Plant::accelerations`] of the floating robot (friction implicit over the step of the last
    /// [`Plant::advance`], as with a fixed base): the base acceleration of the same call is kept for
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
    pub(super) fn floating_cut_forces<'a>(
        &'a mut self,
        qdd: &'a [f64],
    ) -> Result<PlantTruth<'a>, DynamicsError> {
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
            qdd,
            forces: base.ws.forces(),
            velocities: base.ws.velocities(),
            accelerations: base.ws.accelerations(),
            root_rotation: state.pose.rotation,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::Actuator;
    use vdc_graph::Model;

    /// A base with its mass centre off its origin and an arm on a hinge, under gravity off every axis.
    const PAIR: &str = r#"<robot name="pair">
      <link name="base"><inertial><origin xyz="0.1 -0.05 0.2"/><mass value="5"/><inertia ixx="0.2" ixy="0.01" ixz="0" iyy="0.3" iyz="0" izz="0.4"/></inertial></link>
      <link name="arm"><inertial><origin xyz="0.3 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
      <joint name="hinge" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0.2 0 0.1"/><axis xyz="0 0.6 0.8"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;

    fn plant(gravity: [f64; 3]) -> Plant {
        let robot = Robot::new(Model::from_urdf_str(PAIR, "<string>").unwrap())
            .with_gravity(gravity)
            .unwrap()
            .with_actuators(Actuator {
                rotor_inertia: 0.05,
                coulomb: 0.2,
                viscous: 0.1,
                coulomb_smoothing: 0.01,
            })
            .unwrap();
        let start = BaseState {
            pose: Transform::from_xyz_rpy([0.5, -1.0, 2.0], [0.3, -0.2, 0.7]),
            velocity: SpatialVector::new(0.2, -0.1, 0.3, 0.4, -0.6, 0.9),
        };
        Plant::new(robot, &[0.3], &[0.5])
            .unwrap()
            .with_floating_base(&start)
            .unwrap()
    }

    /// Newton's and Euler's laws for the whole robot, checked through two separate paths: the momentum
    /// summed from the bodies' velocities ([`Plant::momentum`]) changes by the impulse integrated from the
    /// applied wrenches — a thrust with force and moment in the spinning base's frame, its moment about
    /// the mass centre included, and gravity.
    #[test]
    fn the_momentum_changes_by_the_external_impulse() {
        let mut p = plant([0.5, -0.3, -9.81]);
        p.set_base_wrench(&SpatialVector::new(3.0, -2.0, 1.0, 0.4, -0.3, 0.6))
            .unwrap();
        let start = p.momentum().unwrap();
        let (mut largest, mut change) = (0.0f64, 0.0f64);
        for k in 0..1000 {
            p.advance(&[0.8 * (k as f64 * 0.01).sin()], 1e-3, 2)
                .unwrap();
            let m = p.momentum().unwrap();
            let linear = m.linear - start.linear - (m.linear_impulse - start.linear_impulse);
            let angular = m.angular - start.angular - (m.angular_impulse - start.angular_impulse);
            largest =
                largest.max((linear.norm() / m.linear_scale).max(angular.norm() / m.angular_scale));
            change = change.max((m.angular - start.angular).norm() / m.angular_scale);
        }
        // The thrust and gravity change the momentum by more than its own scale: a balance that left
        // out a term (the thrust's moment arm about the mass centre, gravity) would be off by order 1.
        // Measured: 0.19 of the angular scale; leaving out the thrust's moment arm makes the balance
        // error 8.9e-2.
        assert!(change > 0.05, "angular momentum changed by {change:.3e}");
        // Measured: 8.8e-14 relative over 1 s (RK4 at h = 0.5 ms, the impulse in the same stages).
        assert!(largest < 3e-13, "relative balance error {largest:.3e}");
    }

    /// Gravity alone: its impulse is `M g t` in closed form and it has no moment about the mass centre.
    #[test]
    fn gravity_s_impulse_is_m_g_t() {
        let g = [0.5, -0.3, -9.81];
        let mut p = plant(g);
        for _ in 0..500 {
            p.advance(&[0.2], 1e-3, 2).unwrap();
        }
        let m = p.momentum().unwrap();
        let expected = Vector3::from(g) * (6.0 * 0.5);
        let error = (m.linear_impulse - expected).norm() / expected.norm();
        eprintln!("gravity's impulse: {error:.3e} relative");
        // Measured: 1.7e-14 relative after 1000 RK4 steps (rounding only: the rate is constant).
        assert!(error < 5e-14, "{error:.3e}");
        assert_eq!(m.angular_impulse, Vector3::zeros());
    }
}
