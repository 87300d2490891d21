//! Forward dynamics by the articulated-body algorithm, in VDC's linear-first convention, with rotor
//! inertia (armature) and joint friction. This is the plant's own code path: it shares the kinematic
//! helpers with inverse dynamics but none of the controller, and is checked against an independent
//! implementation and against `τ = ID(q, q̇, FD(q, q̇, τ))`.

use vdc_graph::kinematics::update_placements;
use vdc_graph::spatial::{force_cross, motion_cross};

use crate::error::DynamicsError;
use crate::inverse_dynamics::{DynamicsWorkspace, check_output, root_acceleration};
use crate::robot::Robot;

/// Joint accelerations `qdd` produced by efforts `tau` at state `(q, qd)`, with gravity, rotor inertia and
/// friction (`τ - f(q̇)` drives the joint). Allocates nothing.
pub fn forward_dynamics(
    robot: &Robot,
    ws: &mut DynamicsWorkspace,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    robot.check_joint_values("q", q)?;
    robot.check_joint_values("qd", qd)?;
    robot.check_joint_values("tau", tau)?;
    check_output(robot, "qdd", qdd)?;
    let model = robot.model();
    let joints = model.joints();
    update_placements(model, q, &mut ws.placements);

    // Pass 1, root to tips: velocities, velocity-product accelerations, bias forces.
    ws.velocities[0].fill(0.0);
    ws.articulated[0] = robot.inertia_matrices()[0];
    for (j, joint) in joints.iter().enumerate() {
        let b = joint.child_body;
        let x = &ws.placements[b];
        let carried = x.velocity_to_child(&ws.velocities[joint.parent_body]);
        let joint_velocity = joint.motion_subspace * qd[j];
        let v = carried + joint_velocity;
        ws.velocities[b] = v;
        ws.coriolis[b] = motion_cross(&carried, &joint_velocity);
        ws.articulated[b] = robot.inertia_matrices()[b];
        ws.bias[b] = force_cross(&v, &robot.inertias()[b].momentum(&v));
    }

    // Pass 2, tips to root: articulated inertias and bias forces.
    for (j, joint) in joints.iter().enumerate().rev() {
        let b = joint.child_body;
        let s = &joint.motion_subspace;
        let actuator = &robot.actuators()[j];
        let ia = ws.articulated[b];
        let u = ia * s;
        let d = s.dot(&u) + actuator.rotor_inertia;
        if d <= 0.0 || !d.is_finite() {
            return Err(DynamicsError::SingularInertia {
                joint: joint.name.clone(),
            });
        }
        let residual = tau[j] - actuator.friction(qd[j]) - s.dot(&ws.bias[b]);
        ws.inertia_axis[b] = u;
        ws.joint_inertia[j] = d;
        ws.joint_residual[j] = residual;
        let p = joint.parent_body;
        if p == 0 {
            continue; // the root is welded to the world: nothing accumulates on it.
        }
        let reduced = ia - u * u.transpose() / d;
        let reduced_bias = ws.bias[b] + reduced * ws.coriolis[b] + u * (residual / d);
        let carry = ws.placements[b].u_matrix();
        ws.articulated[p] += carry * reduced * carry.transpose();
        ws.bias[p] += ws.placements[b].force_to_parent(&reduced_bias);
    }

    // Pass 3, root to tips: accelerations.
    ws.accelerations[0] = root_acceleration(robot);
    for (j, joint) in joints.iter().enumerate() {
        let b = joint.child_body;
        let a = ws.placements[b].velocity_to_child(&ws.accelerations[joint.parent_body])
            + ws.coriolis[b];
        let acc = (ws.joint_residual[j] - ws.inertia_axis[b].dot(&a)) / ws.joint_inertia[j];
        qdd[j] = acc;
        ws.accelerations[b] = a + joint.motion_subspace * acc;
    }
    Ok(())
}
