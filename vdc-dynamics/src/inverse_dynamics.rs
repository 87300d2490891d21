//! Inverse dynamics through VDC: the forward pass gives every body's `V` and `d/dt V`, each body's
//! dynamics in VDC form gives its net force `F* = M d/dt V + C(ω) V + G`, the backward pass gives the cut
//! forces, and `τ = Sᵀ F` plus the actuator's rotor inertia and friction gives the joint efforts. With the
//! required quantities equal to the actual ones this is the recursive Newton–Euler algorithm, which is how
//! it is checked against an independent implementation.

use nalgebra::DMatrix;
use vdc_graph::kinematics::{BodyMotion, BodyVisitor, JointRates, Root, forward_pass};
use vdc_graph::propagation::backward_pass;
use vdc_graph::spatial::{SpatialVector, Transform, spatial};

use crate::actuator::Actuator;
use crate::articulated_inertia::ArticulatedInertia;
use crate::error::DynamicsError;
use crate::rigid_body::RigidBodyInertia;
use crate::robot::Robot;

/// Preallocated buffers for inverse and forward dynamics (Pinocchio's `Data`): per body placements,
/// velocities, accelerations and cut forces, the articulated-body quantities of forward dynamics, and the
/// wrenches the environment applies to the bodies, which both take into account
/// ([`DynamicsWorkspace::set_external_wrenches`]; none unless set).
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
    pub(crate) articulated: Vec<ArticulatedInertia>,
    pub(crate) bias: Vec<SpatialVector>,
    pub(crate) coriolis: Vec<SpatialVector>,
    pub(crate) inertia_axis: Vec<SpatialVector>,
    pub(crate) joint_inertia: Vec<f64>,
    pub(crate) joint_residual: Vec<f64>,
    /// `F_e` per body, in its frame: taken off the net forces between the two passes.
    pub(crate) external: Vec<SpatialVector>,
    /// False while every entry of `external` is zero, so that the passes skip it.
    pub(crate) loaded: bool,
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
            articulated: vec![ArticulatedInertia::default(); nb],
            bias: vec![SpatialVector::zeros(); nb],
            coriolis: vec![SpatialVector::zeros(); nb],
            inertia_axis: vec![SpatialVector::zeros(); nb],
            joint_inertia: vec![0.0; n],
            joint_residual: vec![0.0; n],
            external: vec![SpatialVector::zeros(); nb],
            loaded: false,
        }
    }

    /// Sets the wrench `[f; m]` the environment applies to every body, in the body's frame, by body index
    /// (e.g. [`crate::ExternalWrenches::wrenches`]): from now on inverse dynamics gives the efforts that
    /// produce the motion with them acting, and forward dynamics the motion they and the efforts
    /// produce, `M(q) q̈ + h(q, q̇) = τ - f(q̇) + Jᵀ F_e`. They enter between the two passes, as the
    /// net force `F* - F_e` of each body. One wrench per body; the call allocates nothing.
    pub fn set_external_wrenches(
        &mut self,
        wrenches: &[SpatialVector],
    ) -> Result<(), DynamicsError> {
        if wrenches.len() != self.external.len() {
            return Err(DynamicsError::WrongLength {
                what: "external wrenches",
                expected: self.external.len(),
                found: wrenches.len(),
            });
        }
        if let Some(bad) = wrenches.iter().find(|w| !w.iter().all(|x| x.is_finite())) {
            return Err(DynamicsError::InvalidParameter {
                what: "external wrench".to_string(),
                message: format!("{:?} is not finite", bad.as_slice()),
            });
        }
        self.external.copy_from_slice(wrenches);
        self.loaded = wrenches.iter().any(|w| w.iter().any(|x| *x != 0.0));
        Ok(())
    }

    /// Removes every external wrench.
    pub fn clear_external_wrenches(&mut self) {
        self.external.fill(SpatialVector::zeros());
        self.loaded = false;
    }

    /// The external wrench on each body, in its frame, by body index.
    pub fn external_wrenches(&self) -> &[SpatialVector] {
        &self.external
    }

    /// Checks that the buffers fit `robot` (a workspace built for another robot would not).
    pub(crate) fn check_fits(&self, robot: &Robot) -> Result<(), DynamicsError> {
        let nb = robot.model().bodies().len();
        let sizes = [
            self.placements.len(),
            self.velocities.len(),
            self.accelerations.len(),
            self.forces.len(),
            self.articulated.len(),
            self.bias.len(),
            self.coriolis.len(),
            self.inertia_axis.len(),
            self.joint_inertia.len() + 1,
            self.joint_residual.len() + 1,
            self.external.len(),
        ];
        if sizes.iter().all(|&len| len == nb) {
            Ok(())
        } else {
            Err(DynamicsError::InvalidParameter {
                what: "dynamics workspace".to_string(),
                message: format!(
                    "built for another robot: robot '{}' has {nb} bodies",
                    robot.model().name()
                ),
            })
        }
    }
}

/// `[g; 0]` with `g` the gravity vector flipped: the root acceleration that folds gravity into every body.
pub(crate) fn root_acceleration(robot: &Robot) -> SpatialVector {
    spatial(&(-robot.gravity()), &nalgebra::Vector3::zeros())
}

/// True when every value is finite: `x · 0` is zero for finite `x` and NaN otherwise, and four
/// independent sums let the loop run without waiting on one addition chain.
#[inline]
pub(crate) fn all_finite(values: &[f64]) -> bool {
    let mut lanes = [0.0f64; 4];
    let chunks = values.chunks_exact(4);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (lane, x) in lanes.iter_mut().zip(chunk) {
            *lane += x * 0.0;
        }
    }
    let mut total = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
    for x in rest {
        total += x * 0.0;
    }
    total == 0.0
}

/// [`Robot::check_joint_values`] with a fast path for the common case of good values.
#[inline]
pub(crate) fn check_joint_values(
    robot: &Robot,
    what: &'static str,
    values: &[f64],
) -> Result<(), DynamicsError> {
    if values.len() == robot.dof() && all_finite(values) {
        Ok(())
    } else {
        robot.check_joint_values(what, values)
    }
}

/// The secant slope `f(q̇)/q̇` of the actuator's friction law: `b + k_c tanh(q̇/ε)/q̇`, which is `k_c/ε`
/// at rest and falls as `k_c/|q̇|` once the Coulomb law saturates. Treated implicitly, a damper of this
/// coefficient takes one step to `q̇ I / (I + h f(q̇)/q̇)`: never past zero, however stiff the law.
/// The exact `sign` law contributes only `b` (its secant is unbounded at rest).
#[inline]
pub(crate) fn friction_slope(actuator: &Actuator, qd: f64) -> f64 {
    friction_and_slope(actuator, qd).1
}

/// Friction torque `k_c σ(q̇) + b q̇`, skipping the Coulomb shape when there is no Coulomb friction, and
/// its `tanh` where the smoothed shape is saturated: for `|q̇/ε| ≥ 20`, `1 - tanh < 10⁻¹⁷`, so `tanh` is
/// exactly ±1 in double precision.
#[inline]
pub(crate) fn friction(actuator: &Actuator, qd: f64) -> f64 {
    friction_and_slope(actuator, qd).0
}

/// [`friction`] and [`friction_slope`] together, from one `tanh`: the implicit friction step needs both
/// at every joint of every articulated-body pass, and `tanh` is most of their cost.
#[inline]
pub(crate) fn friction_and_slope(actuator: &Actuator, qd: f64) -> (f64, f64) {
    if actuator.coulomb == 0.0 {
        return (actuator.viscous * qd, actuator.viscous);
    }
    if actuator.coulomb_smoothing <= 0.0 {
        let shape = actuator.coulomb_shape(qd);
        return (
            actuator.coulomb * shape + actuator.viscous * qd,
            actuator.viscous,
        );
    }
    let x = qd / actuator.coulomb_smoothing;
    let (shape, shape_over_x) = if x.abs() >= 20.0 {
        (1.0f64.copysign(x), 1.0 / x.abs())
    } else {
        let shape = x.tanh();
        // tanh(x)/x, with its series 1 - x²/3 near 0.
        let over_x = if x.abs() < 1e-4 {
            1.0 - x * x / 3.0
        } else {
            shape / x
        };
        (shape, over_x)
    };
    (
        actuator.coulomb * shape + actuator.viscous * qd,
        actuator.viscous + actuator.coulomb / actuator.coulomb_smoothing * shape_over_x,
    )
}

/// Joint efforts `τ` (N·m or N) for positions `q`, velocities `qd` and accelerations `qdd`, including
/// gravity, each joint's rotor inertia and friction, and the workspace's external wrenches. Allocates
/// nothing.
///
/// The forward pass computes every body's placement, velocity, acceleration and net force
/// `M d/dt V + V ×* (M V) - F_e` (the Newton–Euler force, equal to VDC's `M d/dt V + C(ω) V` with
/// `V_r = V`); the backward pass turns them into cut forces and efforts `τ = Sᵀ F`.
pub fn inverse_dynamics(
    robot: &Robot,
    ws: &mut DynamicsWorkspace,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &mut [f64],
) -> Result<(), DynamicsError> {
    check_joint_values(robot, "q", q)?;
    check_joint_values(robot, "qd", qd)?;
    check_joint_values(robot, "qdd", qdd)?;
    check_output(robot, "tau", tau)?;
    ws.check_fits(robot)?;
    newton_euler(
        robot,
        ws,
        &Root::fixed(root_acceleration(robot)),
        q,
        qd,
        qdd,
        tau,
    );
    Ok(())
}

/// The recursive Newton–Euler algorithm from the root's motion (a fixed or a floating base), on checked
/// input: the two passes, then each joint's rotor inertia and friction, `τ_j = S_jᵀ F_j + I_m q̈_j + f(q̇_j)`.
/// `ws.forces[0]` ends as the wrench the root receives from its joint to the world.
pub(crate) fn newton_euler(
    robot: &Robot,
    ws: &mut DynamicsWorkspace,
    root: &Root,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &mut [f64],
) {
    let model = robot.model();
    let rates = JointRates {
        q,
        qd,
        qd_r: qd,
        qdd_r: qdd,
    };
    let mut motion = BodyMotion {
        placements: &mut ws.placements,
        velocities_r: &mut ws.velocities,
        accelerations_r: &mut ws.accelerations,
        velocities: None,
    };
    let mut net = NetForces {
        inertias: robot.inertias(),
        external: ws.loaded.then_some(ws.external.as_slice()),
        forces: &mut ws.forces,
    };
    forward_pass(model, root, rates, &mut motion, &mut net);
    let actuators = robot.actuators();
    backward_pass(model, &ws.placements, &mut ws.forces, |j, share| {
        let actuator = &actuators[j];
        tau[j] = share + actuator.rotor_inertia * qdd[j] + friction(actuator, qd[j]);
    });
}

/// Every body's net force in the actual motion, `F* = M d/dt V + V ×* (M V) - F_e`, formed as soon as the
/// forward pass knows the body's motion.
struct NetForces<'a> {
    inertias: &'a [RigidBodyInertia],
    external: Option<&'a [SpatialVector]>,
    forces: &'a mut [SpatialVector],
}

impl BodyVisitor for NetForces<'_> {
    #[inline(always)]
    fn visit(&mut self, b: usize, v: &SpatialVector, _: &SpatialVector, a: &SpatialVector) {
        let mut f = self.inertias[b].newton_euler(v, a);
        if let Some(external) = self.external {
            f -= external[b];
        }
        self.forces[b] = f;
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn friction_matches_the_actuator_law() {
        let actuator = Actuator {
            rotor_inertia: 0.0,
            coulomb: 0.4,
            viscous: 0.1,
            coulomb_smoothing: 0.01,
        };
        let exact = Actuator {
            coulomb_smoothing: 0.0,
            ..actuator
        };
        for i in -400..=400 {
            let qd = i as f64 * 0.0013;
            assert_eq!(friction(&actuator, qd), actuator.friction(qd), "{qd}");
            assert_eq!(friction(&exact, qd), exact.friction(qd), "{qd}");
        }
        // The secant slope f(q̇)/q̇, written out: b + k_c tanh(q̇/ε)/q̇, k_c/ε + b at rest, and b alone for
        // the exact sign law; over the same speeds, from rest through the saturated range.
        let mut worst: f64 = 0.0;
        for i in -400..=400 {
            let qd = i as f64 * 0.0013;
            let expected = if qd == 0.0 {
                actuator.viscous + actuator.coulomb / actuator.coulomb_smoothing
            } else {
                actuator.viscous + actuator.coulomb * (qd / actuator.coulomb_smoothing).tanh() / qd
            };
            let slope = friction_slope(&actuator, qd);
            worst = worst.max((slope - expected).abs() / expected);
            // Measured: 3.8e-16 relative at most (the same law, associated differently, and the
            // saturated branch's 1/|x| for tanh(x)/x); tolerance 1e-15.
            assert!(
                (slope - expected).abs() <= 1e-15 * expected,
                "{qd}: {slope} vs {expected}"
            );
            assert_eq!(friction_slope(&exact, qd), exact.viscous, "{qd}");
            assert_eq!(
                friction_and_slope(&actuator, qd),
                (friction(&actuator, qd), slope)
            );
        }
        eprintln!("secant slope against the law written out: {worst:e}");
        assert!(all_finite(&[1.0, -2.0, 0.0, 3.0, 4.0]));
        assert!(!all_finite(&[1.0, -2.0, 0.0, 3.0, f64::NAN]));
        assert!(!all_finite(&[f64::INFINITY]));
        assert!(all_finite(&[]));
    }
}
