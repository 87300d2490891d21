//! Forward dynamics by the articulated-body algorithm, in VDC's linear-first convention, with rotor
//! inertia (armature) and joint friction. This is the plant's own code path: it shares the kinematic
//! helpers with inverse dynamics but none of the controller, and is checked against an independent
//! implementation and against `τ = ID(q, q̇, FD(q, q̇, τ))`.
//!
//! The articulated inertias are symmetric 6×6 matrices kept as three 3×3 blocks, and carrying one to the
//! parent body (`U I Uᵀ`) is done as a rotation of each block followed by the translation's cross
//! products, never as 6×6 products.

use vdc_graph::joint::{CompiledJoint, JointClass};
use vdc_graph::spatial::{SpatialVector, Transform};
use vdc_graph::specialized;

use crate::actuator::Actuator;
use crate::error::DynamicsError;
use crate::inverse_dynamics::{
    DynamicsWorkspace, check_joint_values, check_output, friction_and_slope, root_acceleration,
};
use crate::rigid_body::RigidBodyInertia;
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
    forward_dynamics_implicit(robot, ws, q, qd, tau, 0.0, qdd)
}

/// [`forward_dynamics`] with the joint friction treated linearly implicitly over a step of length `h`
/// (s): the accelerations solve `(M + h B) q̈ = τ - f(q̇) - c(q, q̇)`, where `B = diag(f(q̇)/q̇)` is the
/// secant slope of each joint's friction law at `q̇` (viscous `b` plus `k_c tanh(q̇/ε)/q̇`, which is
/// `k_c/ε` at rest). This is one implicit-Euler step of the friction folded into the acceleration,
/// so a friction slope far above what an explicit step resolves (`h B / D ≫ 1` on a light link) damps
/// instead of diverging; the cost is an armature of `h B` added for the step, which vanishes as `h → 0`.
/// `B` is diagonal, so it enters the articulated-body algorithm exactly as an armature does. `h = 0` is
/// the plain forward dynamics.
pub fn forward_dynamics_implicit(
    robot: &Robot,
    ws: &mut DynamicsWorkspace,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    h: f64,
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    check_joint_values(robot, "q", q)?;
    check_joint_values(robot, "qd", qd)?;
    check_joint_values(robot, "tau", tau)?;
    check_output(robot, "qdd", qdd)?;
    ws.check_fits(robot)?;
    articulate(robot, ws, None, q, qd, tau, h)?;
    ws.accelerations[0] = root_acceleration(robot);
    accelerate_all(robot, ws, qdd);
    Ok(())
}

/// Passes 1 and 2 of the articulated-body algorithm on checked input: root to tips, placements,
/// velocities, velocity-product accelerations and bias forces `p = V ×* (M V) - F_e`; tips to root,
/// articulated inertias and bias forces. The root is welded to the world (`floating: None`) or free
/// (6 DoF, `S = I₆`) and moving with `^{B_0}V = floating`; a floating root collects its whole subtree's.
pub(crate) fn articulate(
    robot: &Robot,
    ws: &mut DynamicsWorkspace,
    floating: Option<&SpatialVector>,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    h: f64,
) -> Result<(), DynamicsError> {
    let joints = robot.model().compiled_joints();
    let inertias = robot.inertias();
    let actuators = robot.actuators();
    ws.placements[0] = Transform::identity();
    ws.velocities[0] = floating.copied().unwrap_or_else(SpatialVector::zeros);
    if let Some(velocity) = floating {
        ws.bias[0] = inertias[0].bias_force(velocity);
        ws.articulated[0].set_rigid(&inertias[0]);
    }
    for (j, joint) in joints.iter().enumerate() {
        specialized!(
            joint.class,
            outward(joint, j, &inertias[j + 1], q[j], qd[j], ws)
        );
    }
    if ws.loaded {
        for (bias, external) in ws.bias.iter_mut().zip(&ws.external) {
            *bias -= external;
        }
    }
    for (j, joint) in joints.iter().enumerate().rev() {
        let step = JointStep {
            actuator: &actuators[j],
            tau: tau[j],
            qd: qd[j],
            h,
            floating: floating.is_some(),
        };
        let d = specialized!(joint.class, inward(joint, j, step, ws));
        if d <= 0.0 || !d.is_finite() {
            return Err(DynamicsError::SingularInertia {
                joint: robot.model().joints()[j].name.clone(),
            });
        }
    }
    Ok(())
}

/// Pass 3 of the articulated-body algorithm, root to tips, from the root's acceleration in
/// `ws.accelerations[0]`: every joint's acceleration.
pub(crate) fn accelerate_all(robot: &Robot, ws: &mut DynamicsWorkspace, qdd: &mut [f64]) {
    for (j, joint) in robot.model().compiled_joints().iter().enumerate() {
        qdd[j] = specialized!(joint.class, accelerate(joint, j, ws));
    }
}

/// The effective inertia `D_j = S_jᵀ I^A_j S_j + I_m,j` of every joint at configuration `q`: what the joint's
/// own effort accelerates when every joint outboard of it is free and every joint inboard is held (the
/// articulated-body inertia about its axis, kg·m² or kg), written into `out` in model order. O(n), from the
/// tip-to-root pass of the articulated-body algorithm. A joint that moves no inertia gets 0 and passes
/// nothing to its parent (its subtree then counts as rigidly attached), so this never fails on a massless
/// link.
pub fn effective_joint_inertias(
    robot: &Robot,
    ws: &mut DynamicsWorkspace,
    q: &[f64],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    check_joint_values(robot, "q", q)?;
    check_output(robot, "effective inertias", out)?;
    ws.check_fits(robot)?;
    let joints = robot.model().compiled_joints();
    let inertias = robot.inertias();
    for (j, joint) in joints.iter().enumerate() {
        let b = j + 1;
        ws.placements[b] = specialized!(joint.class, placement_of(joint, q[j]));
        ws.articulated[b].set_rigid(&inertias[b]);
    }
    for (j, joint) in joints.iter().enumerate().rev() {
        out[j] = specialized!(
            joint.class,
            articulated_about_axis(joint, j, &robot.actuators()[j], ws)
        );
    }
    Ok(())
}

#[inline(always)]
fn placement_of<const C: u8>(joint: &CompiledJoint, q: f64) -> Transform {
    joint.placement_as(JointClass::from_code(C), q)
}

/// One tip-to-root step of [`effective_joint_inertias`]: `D_j`, and the reduced inertia carried to the
/// parent (`I^A - u uᵀ / D` with `u = I^A S`, skipped when `D` is not positive).
#[inline(always)]
fn articulated_about_axis<const C: u8>(
    joint: &CompiledJoint,
    j: usize,
    actuator: &Actuator,
    ws: &mut DynamicsWorkspace,
) -> f64 {
    let class = JointClass::from_code(C);
    let b = j + 1;
    let (before, from_b) = ws.articulated.split_at_mut(b);
    let ia = &mut from_b[0];
    let u = ia.mul_subspace(class, joint);
    let d = joint.project_as(class, &u) + actuator.rotor_inertia;
    let p = joint.parent;
    if p == 0 {
        return d.max(0.0);
    }
    // A relative threshold: round-off leaves a massless joint's D at ~1e-16 of its subtree's inertia.
    let scale = ia.a.xx + ia.a.yy + ia.a.zz + ia.c.xx + ia.c.yy + ia.c.zz;
    if d > 1e-12 * scale && d > 0.0 {
        let u_over_d = u * (1.0 / d);
        ia.reduce(&u, &u_over_d);
    }
    before[p].add_transformed(ia, &ws.placements[b], class);
    d.max(0.0)
}

/// Pass 1 for joint `j` of class `C`.
#[inline(always)]
fn outward<const C: u8>(
    joint: &CompiledJoint,
    j: usize,
    inertia: &RigidBodyInertia,
    q: f64,
    qd: f64,
    ws: &mut DynamicsWorkspace,
) {
    let class = JointClass::from_code(C);
    let b = j + 1;
    let x = joint.placement_as(class, q);
    let carried = joint.velocity_to_child_as(class, &x, &ws.velocities[joint.parent]);
    let mut coriolis = SpatialVector::zeros();
    joint.add_motion_cross_as(class, &mut coriolis, &carried, qd);
    let mut v = carried;
    joint.add_motion_as(class, &mut v, qd);
    ws.placements[b] = x;
    ws.velocities[b] = v;
    ws.coriolis[b] = coriolis;
    ws.bias[b] = inertia.bias_force(&v);
    ws.articulated[b].set_rigid(inertia);
}

/// What pass 2 reads of joint `j` besides the workspace: its actuator, effort and rate, the implicit
/// friction's step, and whether the root collects the articulated inertias (a floating base).
struct JointStep<'a> {
    actuator: &'a Actuator,
    tau: f64,
    qd: f64,
    h: f64,
    floating: bool,
}

/// Pass 2 for joint `j` of class `C`; returns the joint's articulated inertia about its axis, which the
/// caller checks (a singular one leaves the parent untouched).
#[inline(always)]
fn inward<const C: u8>(
    joint: &CompiledJoint,
    j: usize,
    step: JointStep<'_>,
    ws: &mut DynamicsWorkspace,
) -> f64 {
    let JointStep {
        actuator,
        tau,
        qd,
        h,
        floating,
    } = step;
    let class = JointClass::from_code(C);
    let b = j + 1;
    // The parent comes before its children in the depth-first order.
    let (before, from_b) = ws.articulated.split_at_mut(b);
    let ia = &mut from_b[0];
    let u = ia.mul_subspace(class, joint);
    let mut d = joint.project_as(class, &u) + actuator.rotor_inertia;
    let (friction, slope) = friction_and_slope(actuator, qd);
    if h > 0.0 {
        d += h * slope;
    }
    if d <= 0.0 || !d.is_finite() {
        return d;
    }
    let residual = tau - friction - joint.project_as(class, &ws.bias[b]);
    ws.inertia_axis[b] = u;
    ws.joint_inertia[j] = d;
    ws.joint_residual[j] = residual;
    let p = joint.parent;
    if p == 0 && !floating {
        return d; // the root is welded to the world: nothing accumulates on it.
    }
    let d_inv = 1.0 / d;
    let u_over_d = u * d_inv;
    ia.reduce(&u, &u_over_d);
    let reduced_bias = ws.bias[b] + ia.mul(&ws.coriolis[b]) + u_over_d * residual;
    let x = &ws.placements[b];
    ws.bias[p] += joint.force_to_parent_as(class, x, &reduced_bias);
    before[p].add_transformed(ia, x, class);
    d
}

/// Pass 3 for joint `j` of class `C`; returns its acceleration.
#[inline(always)]
fn accelerate<const C: u8>(joint: &CompiledJoint, j: usize, ws: &mut DynamicsWorkspace) -> f64 {
    let class = JointClass::from_code(C);
    let b = j + 1;
    let mut a =
        joint.velocity_to_child_as(class, &ws.placements[b], &ws.accelerations[joint.parent])
            + ws.coriolis[b];
    let acc = (ws.joint_residual[j] - ws.inertia_axis[b].dot(&a)) / ws.joint_inertia[j];
    joint.add_motion_as(class, &mut a, acc);
    ws.accelerations[b] = a;
    acc
}
