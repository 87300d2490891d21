//! Dynamics with a floating base: the root body is free in space (a space robot's platform, a humanoid's
//! pelvis) instead of welded to the world.
//!
//! The base is the root body {B_0}, whose joint to the world is one more joint class: free, with
//! `S = I_6` (theory note §7.1). It shares every pass with a fixed base — the forward pass starts from the
//! base's velocity and acceleration instead of rest, the backward pass ends with the base's six efforts
//! in `^{B_0}F`, and the articulated-body algorithm lets the base collect its subtree. Its state is
//! its world pose and its generalized velocity `^{B_0}V = [v; ω]` in its own frame; its acceleration is
//! `d/dt ^{B_0}V` (the same convention as every other body). The six base "efforts" are the wrench
//! `^{B_0}F` that the world (thrusters, reaction wheels, contacts) exerts on the base, in the base frame:
//! zero for a free-floating robot. Joint coordinates and everything else are as for a fixed base; the
//! floating base is chosen here, through the API, never by a URDF `floating` joint.

use nalgebra::Vector3;
use vdc_graph::kinematics::Root;
use vdc_graph::spatial::{SpatialVector, Transform, spatial};

use crate::error::DynamicsError;
use crate::forward_dynamics::{accelerate_all, articulate};
use crate::inverse_dynamics::{DynamicsWorkspace, check_joint_values, check_output, newton_euler};
use crate::robot::Robot;

/// Pose and velocity of a floating base.
///
/// Default: the base at the world's origin, at rest.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseState {
    /// `^{I}T_{B_0}`: the base frame in the world.
    pub pose: Transform,
    /// `^{B_0}V = [v; ω]`: velocity of the base origin and angular velocity, in the base frame.
    pub velocity: SpatialVector,
}

/// Preallocated buffers of the floating-base algorithms: those of a fixed base.
#[derive(Debug, Clone)]
pub struct FloatingWorkspace {
    ws: DynamicsWorkspace,
}

impl FloatingWorkspace {
    /// Buffers sized for `robot`.
    pub fn new(robot: &Robot) -> FloatingWorkspace {
        FloatingWorkspace {
            ws: DynamicsWorkspace::new(robot),
        }
    }

    /// Body velocities of the last call, per body in its frame.
    pub fn velocities(&self) -> &[SpatialVector] {
        &self.ws.velocities
    }

    /// Body accelerations of the last call, per body in its frame, gravity folded in (`[R_bᵀ(-g); 0]`
    /// added).
    pub fn accelerations(&self) -> &[SpatialVector] {
        &self.ws.accelerations
    }

    /// Cut forces of the last inverse-dynamics call (`^{B}F` per body; the root's is the base wrench).
    pub fn forces(&self) -> &[SpatialVector] {
        &self.ws.forces
    }
}

/// `[g; 0]` in the base frame, with `g` the gravity vector flipped ("up").
fn gravity_in_base(robot: &Robot, base: &BaseState) -> SpatialVector {
    let up = -(base.pose.rotation.transpose() * robot.gravity());
    spatial(&up, &Vector3::zeros())
}

fn check_base(base: &BaseState) -> Result<(), DynamicsError> {
    let finite = base.pose.is_finite() && base.velocity.iter().all(|x| x.is_finite());
    let r = &base.pose.rotation;
    let orthonormal = (r.transpose() * r - nalgebra::Matrix3::identity())
        .abs()
        .max()
        < 1e-6
        && r.determinant() > 0.0;
    if finite && orthonormal {
        Ok(())
    } else {
        Err(DynamicsError::InvalidParameter {
            what: "base state".to_string(),
            message: "the pose must be finite with a proper rotation, the velocity finite"
                .to_string(),
        })
    }
}

fn check_vector(what: &str, v: &SpatialVector) -> Result<(), DynamicsError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(DynamicsError::InvalidParameter {
            what: what.to_string(),
            message: format!("{:?} is not finite", v.as_slice()),
        })
    }
}

/// Inverse dynamics with a floating base: from the base state and acceleration and the joint state and
/// accelerations, the base wrench (in the base frame, moment about its origin) and the joint efforts.
/// The recursive Newton–Euler algorithm of a fixed base, started from the base's motion.
#[allow(clippy::too_many_arguments)]
pub fn floating_inverse_dynamics(
    robot: &Robot,
    ws: &mut FloatingWorkspace,
    base: &BaseState,
    base_acceleration: &SpatialVector,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    base_wrench: &mut SpatialVector,
    tau: &mut [f64],
) -> Result<(), DynamicsError> {
    check_base(base)?;
    check_vector("base acceleration", base_acceleration)?;
    check_joint_values(robot, "q", q)?;
    check_joint_values(robot, "qd", qd)?;
    check_joint_values(robot, "qdd", qdd)?;
    check_output(robot, "tau", tau)?;
    ws.ws.check_fits(robot)?;
    let root = Root {
        velocity: base.velocity,
        velocity_r: base.velocity,
        acceleration: base_acceleration + gravity_in_base(robot, base),
    };
    newton_euler(robot, &mut ws.ws, &root, q, qd, qdd, tau);
    *base_wrench = ws.ws.forces[0];
    Ok(())
}

/// Forward dynamics with a floating base (articulated-body algorithm with a 6-DoF root): the base
/// acceleration `d/dt ^{B_0}V` and the joint accelerations produced by the base wrench and joint efforts.
#[allow(clippy::too_many_arguments)]
pub fn floating_forward_dynamics(
    robot: &Robot,
    ws: &mut FloatingWorkspace,
    base: &BaseState,
    q: &[f64],
    qd: &[f64],
    base_wrench: &SpatialVector,
    tau: &[f64],
    base_acceleration: &mut SpatialVector,
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    floating_forward_dynamics_implicit(
        robot,
        ws,
        base,
        q,
        qd,
        base_wrench,
        tau,
        0.0,
        base_acceleration,
        qdd,
    )
}

/// [`floating_forward_dynamics`] with the joint friction treated linearly implicitly over a step of
/// length `h` (s), exactly as the fixed base's
/// [`forward_dynamics_implicit`](crate::forward_dynamics::forward_dynamics_implicit) and by the same
/// articulated-body passes: the accelerations solve `(M + h B) [a_0; q̈] = [F; τ - f(q̇)] - c`, where
/// `B = diag(0₆, f(q̇)/q̇)` has the secant slope of each joint's friction law on the joints' rows and
/// nothing on the base's six. The term acts as an armature (an effort between a joint's parent and
/// child), so the base rows — the momentum balance `Σ F_ext = d/dt P` — are those of the plain
/// dynamics and the momentum is conserved as before. `h = 0` is [`floating_forward_dynamics`].
#[allow(clippy::too_many_arguments)]
pub fn floating_forward_dynamics_implicit(
    robot: &Robot,
    ws: &mut FloatingWorkspace,
    base: &BaseState,
    q: &[f64],
    qd: &[f64],
    base_wrench: &SpatialVector,
    tau: &[f64],
    h: f64,
    base_acceleration: &mut SpatialVector,
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    check_base(base)?;
    check_vector("base wrench", base_wrench)?;
    check_joint_values(robot, "q", q)?;
    check_joint_values(robot, "qd", qd)?;
    check_joint_values(robot, "tau", tau)?;
    check_output(robot, "qdd", qdd)?;
    ws.ws.check_fits(robot)?;
    let ws = &mut ws.ws;
    articulate(robot, ws, Some(&base.velocity), q, qd, tau, h)?;
    // The root: I_A a' = F - p_A, with a' the acceleration offset by gravity ([g; 0] folded in).
    let Some(cholesky) = ws.articulated[0].to_matrix().cholesky() else {
        return Err(DynamicsError::InvalidParameter {
            what: "floating base".to_string(),
            message:
                "the whole robot's articulated inertia is singular (a massless robot cannot float)"
                    .to_string(),
        });
    };
    let root_acceleration = cholesky.solve(&(base_wrench - ws.bias[0]));
    *base_acceleration = root_acceleration - gravity_in_base(robot, base);
    ws.accelerations[0] = root_acceleration;
    accelerate_all(robot, ws, qdd);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Vector6;
    use vdc_graph::Model;

    const TREE: &str = r#"<robot name="t">
      <link name="base"><inertial><origin xyz="0.05 0 0.02"/><mass value="8"/><inertia ixx="0.3" ixy="0.01" ixz="0" iyy="0.4" iyz="0" izz="0.5"/></inertial></link>
      <link name="a"><inertial><origin xyz="0.2 0 0"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial></link>
      <link name="b"><inertial><origin xyz="0 0.1 0"/><mass value="1"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>
      <joint name="ja" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0.1 0.2 0" rpy="0.3 0 0"/><axis xyz="0 0.6 0.8"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="jb" type="prismatic"><parent link="base"/><child link="b"/><origin xyz="-0.1 0 0.1"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;

    #[test]
    fn forward_then_inverse_dynamics_round_trip() {
        let robot = Robot::new(Model::from_urdf_str(TREE, "<string>").unwrap())
            .with_actuators(crate::Actuator::with_armature(0.2))
            .unwrap();
        let mut ws = FloatingWorkspace::new(&robot);
        let base = BaseState {
            pose: Transform::from_xyz_rpy([0.3, -0.1, 0.5], [0.2, -0.4, 0.9]),
            velocity: Vector6::new(0.3, -0.2, 0.1, 0.5, -0.4, 0.7),
        };
        let q = [0.4, 0.1];
        let qd = [-0.6, 0.3];
        let wrench = Vector6::new(1.0, -2.0, 0.5, 0.2, 0.1, -0.3);
        let tau = [0.7, -1.2];
        let mut base_acc = SpatialVector::zeros();
        let mut qdd = [0.0; 2];
        floating_forward_dynamics(
            &robot,
            &mut ws,
            &base,
            &q,
            &qd,
            &wrench,
            &tau,
            &mut base_acc,
            &mut qdd,
        )
        .unwrap();
        let mut wrench_back = SpatialVector::zeros();
        let mut tau_back = [0.0; 2];
        floating_inverse_dynamics(
            &robot,
            &mut ws,
            &base,
            &base_acc,
            &q,
            &qd,
            &qdd,
            &mut wrench_back,
            &mut tau_back,
        )
        .unwrap();
        assert_relative_eq!(wrench_back, wrench, epsilon = 1e-10);
        assert_relative_eq!(tau_back[0], tau[0], epsilon = 1e-10);
        assert_relative_eq!(tau_back[1], tau[1], epsilon = 1e-10);
    }

    /// The implicit friction acts on the joints' rows only: the inverse dynamics of its accelerations
    /// gives back the base wrench unchanged and each joint's effort less `h B q̈`, the secant slope
    /// `B = b + k_c tanh(q̇/ε)/q̇` written out here.
    #[test]
    fn implicit_friction_adds_h_b_to_the_joints_rows_only() {
        let actuator = crate::Actuator {
            rotor_inertia: 0.2,
            coulomb: 0.4,
            viscous: 0.3,
            coulomb_smoothing: 0.01,
        };
        let robot = Robot::new(Model::from_urdf_str(TREE, "<string>").unwrap())
            .with_actuators(actuator)
            .unwrap();
        let mut ws = FloatingWorkspace::new(&robot);
        let base = BaseState {
            pose: Transform::from_xyz_rpy([0.3, -0.1, 0.5], [0.2, -0.4, 0.9]),
            velocity: Vector6::new(0.3, -0.2, 0.1, 0.5, -0.4, 0.7),
        };
        let (q, qd) = ([0.4, 0.1], [-0.006, 0.3]);
        let wrench = Vector6::new(1.0, -2.0, 0.5, 0.2, 0.1, -0.3);
        let (tau, h) = ([0.7, -1.2], 5e-4);
        let (mut base_acc, mut qdd) = (SpatialVector::zeros(), [0.0; 2]);
        floating_forward_dynamics_implicit(
            &robot,
            &mut ws,
            &base,
            &q,
            &qd,
            &wrench,
            &tau,
            h,
            &mut base_acc,
            &mut qdd,
        )
        .unwrap();
        let (mut wrench_back, mut tau_back) = (SpatialVector::zeros(), [0.0; 2]);
        floating_inverse_dynamics(
            &robot,
            &mut ws,
            &base,
            &base_acc,
            &q,
            &qd,
            &qdd,
            &mut wrench_back,
            &mut tau_back,
        )
        .unwrap();
        assert_relative_eq!(wrench_back, wrench, epsilon = 1e-10);
        for j in 0..2 {
            let x = qd[j] / actuator.coulomb_smoothing;
            let slope =
                actuator.viscous + actuator.coulomb / actuator.coulomb_smoothing * x.tanh() / x;
            // At q̇ = -0.006 rad/s the slope is 0.3 + 40 tanh(0.6)/0.6 = 36.1 N·m·s/rad.
            assert!(slope > 1.0, "{slope}");
            assert_relative_eq!(tau_back[j] + h * slope * qdd[j], tau[j], epsilon = 1e-10);
        }
        // And it changes the accelerations: the explicit ones differ.
        let mut explicit = [0.0; 2];
        floating_forward_dynamics(
            &robot,
            &mut ws,
            &base,
            &q,
            &qd,
            &wrench,
            &tau,
            &mut base_acc,
            &mut explicit,
        )
        .unwrap();
        assert!((explicit[0] - qdd[0]).abs() > 1e-6, "{explicit:?} {qdd:?}");
    }
}
