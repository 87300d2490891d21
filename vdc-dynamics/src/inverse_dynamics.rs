//! Inverse dynamics through VDC: the forward pass gives every body's `V` and `d/dt V`, each body's
//! dynamics in VDC form gives its net force `F* = M d/dt V + C(ω) V + G`, the backward pass gives the cut
//! forces, and `τ = Sᵀ F` plus the actuator's rotor inertia and friction gives the joint efforts. With the
//! required quantities equal to the actual ones this is the recursive Newton–Euler algorithm, which is how
//! it is checked against an independent implementation.

use nalgebra::DMatrix;
use vdc_graph::kinematics::{propagate_required_motion, update_placements};
use vdc_graph::propagation::{back_propagate_forces, joint_efforts};
use vdc_graph::spatial::{SpatialVector, Transform, angular, spatial};

use crate::error::DynamicsError;
use crate::robot::Robot;

/// Preallocated buffers for inverse and forward dynamics (Pinocchio's `Data`): per body placements,
/// velocities, accelerations and cut forces, and the articulated-body quantities of forward dynamics.
#[derive(Debug, Clone)]
pub struct DynamicsWorkspace {
    /// `^{B_p}T_{B}(q)` per body.
    pub placements: Vec<Transform>,
    /// `^{B}V` per body.
    pub velocities: Vec<SpatialVector>,
    /// `d/dt ^{B}V` per body, gravity folded in (`[^B R_I g; 0]` added).
    pub accelerations: Vec<SpatialVector>,
    /// Net force on entry to the backward pass, cut force `^{B}F` after it.
    pub forces: Vec<SpatialVector>,
    pub(crate) articulated: Vec<nalgebra::Matrix6<f64>>,
    pub(crate) bias: Vec<SpatialVector>,
    pub(crate) coriolis: Vec<SpatialVector>,
    pub(crate) inertia_axis: Vec<SpatialVector>,
    pub(crate) joint_inertia: Vec<f64>,
    pub(crate) joint_residual: Vec<f64>,
}

impl DynamicsWorkspace {
    /// Buffers sized for `robot`.
    pub fn new(robot: &Robot) -> DynamicsWorkspace {
        let nb = robot.model().bodies().len();
        let n = robot.dof();
        DynamicsWorkspace {
            placements: vec![Transform::identity(); nb],
            velocities: vec![SpatialVector::zeros(); nb],
            accelerations: vec![SpatialVector::zeros(); nb],
            forces: vec![SpatialVector::zeros(); nb],
            articulated: vec![nalgebra::Matrix6::zeros(); nb],
            bias: vec![SpatialVector::zeros(); nb],
            coriolis: vec![SpatialVector::zeros(); nb],
            inertia_axis: vec![SpatialVector::zeros(); nb],
            joint_inertia: vec![0.0; n],
            joint_residual: vec![0.0; n],
        }
    }
}

/// `[g; 0]` with `g` the gravity vector flipped: the root acceleration that folds gravity into every body.
pub(crate) fn root_acceleration(robot: &Robot) -> SpatialVector {
    spatial(&(-robot.gravity()), &nalgebra::Vector3::zeros())
}

/// Joint efforts `τ` (N·m or N) for positions `q`, velocities `qd` and accelerations `qdd`, including
/// gravity and each joint's rotor inertia and friction. Allocates nothing.
pub fn inverse_dynamics(
    robot: &Robot,
    ws: &mut DynamicsWorkspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &mut [f64],
) -> Result<(), DynamicsError> {
    robot.check_joint_values("q", q)?;
    robot.check_joint_values("qd", qd)?;
    robot.check_joint_values("qdd", qdd)?;
    check_output(robot, "tau", tau)?;
    let model = robot.model();
    update_placements(model, q, &mut ws.placements);
    propagate_required_motion(
        model,
        &ws.placements,
        qd,
        qd,
        qdd,
        &root_acceleration(robot),
        &mut ws.velocities,
        &mut ws.accelerations,
    );
    for (b, inertia) in robot.inertias().iter().enumerate() {
        let v = &ws.velocities[b];
        ws.forces[b] = inertia.net_force(&angular(v), v, &ws.accelerations[b]);
    }
    back_propagate_forces(model, &ws.placements, &mut ws.forces);
    joint_efforts(model, &ws.forces, tau);
    for (j, actuator) in robot.actuators().iter().enumerate() {
        tau[j] += actuator.rotor_inertia * qdd[j] + actuator.friction(qd[j]);
    }
    Ok(())
}

pub(crate) fn check_output(
    robot: &Robot,
    what: &'static str,
    out: &[f64],
) -> Result<(), DynamicsError> {
    if out.len() == robot.dof() {
        Ok(())
    } else {
        Err(DynamicsError::WrongLength {
            what,
            expected: robot.dof(),
            found: out.len(),
        })
    }
}

/// The joint-space mass matrix `M(q)` (rotor inertias on the diagonal), one inverse-dynamics column at a
/// time: `M e_k = ID(q, 0, e_k)` without gravity or friction. O(n²); meant for analysis and tests.
pub fn mass_matrix(robot: &Robot, q: &[f64]) -> Result<DMatrix<f64>, DynamicsError> {
    let n = robot.dof();
    let frictionless = Robot::new(robot.model().clone()).with_gravity([0.0; 3])?;
    let mut ws = DynamicsWorkspace::new(&frictionless);
    let zeros = vec![0.0; n];
    let mut unit = vec![0.0; n];
    let mut column = vec![0.0; n];
    let mut m = DMatrix::zeros(n, n);
    for k in 0..n {
        unit[k] = 1.0;
        inverse_dynamics(&frictionless, &mut ws, q, &zeros, &unit, &mut column)?;
        unit[k] = 0.0;
        for (r, value) in column.iter().enumerate() {
            m[(r, k)] = *value
                + if r == k {
                    robot.actuators()[k].rotor_inertia
                } else {
                    0.0
                };
        }
    }
    Ok(m)
}
