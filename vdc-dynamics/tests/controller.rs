//! The VDC controller step by step against truths computed another way (theory note §2.3, §3–§6).
//!
//! The robot is a tree that exercises every path of the controller: a moving torso on a general-axis
//! waist that branches into two arms (so the required forces of two children are summed at a moving
//! body), a prismatic joint on a general axis, aligned and general revolute axes, full inertia tensors
//! with products and off-axis mass centres, and actuators with rotor inertia, Coulomb and viscous
//! friction. The oracles:
//! - with exact estimates and on the trajectory, the torque is the inverse dynamics (Newton–Euler in
//!   momentum form, itself checked against Pinocchio) plus the actuator law written out here;
//! - `V` and `V_r` are finite differences of the world poses, composed here from each joint's own
//!   placement; `d/dt V_r` is a finite difference in time of `V_r` along the measured motion;
//! - the virtual power identity `Σ_j e_qj τ_j = sᵀθ̂ + Σ_b e_bᵀ K_b e_b + Σ_j k_j e_qj²` (a sum over the
//!   cuts of the tree) ties the adaptation signal to the torques, and the certificate's parameter term
//!   `Σ (θ - θ̂)² / (2ρ)` must fall at the rate `(θ - θ̂)ᵀ s` that the torques of an exact and an estimated
//!   controller imply.

use nalgebra::{Matrix3, Vector3};
use vdc_dynamics::trajectory::ConstantTrajectory;
use vdc_dynamics::{
    Actuator, BoundRule, ControllerSettings, DesiredState, DynamicsWorkspace, ExternalLoad,
    ExternalWrenches, JointGains, JointTrajectory, Parameterization, PlantTruth, Robot,
    StabilityMonitor, VdcController, inverse_dynamics,
};
use vdc_graph::spatial::{SpatialVector, Transform, angular, linear};
use vdc_graph::{Inertial, JointSpec, Model, RobotBuilder};

/// `a + b sin(w t + phase)` with its exact derivatives.
#[derive(Debug, Clone, Copy)]
struct Sinusoid {
    a: f64,
    b: f64,
    w: f64,
    phase: f64,
}

impl JointTrajectory for Sinusoid {
    fn evaluate(&self, t: f64) -> DesiredState {
        let (s, c) = (self.w * t + self.phase).sin_cos();
        DesiredState {
            position: self.a + self.b * s,
            velocity: self.b * self.w * c,
            acceleration: -self.b * self.w * self.w * s,
        }
    }
}

/// A general inertia tensor about the mass centre (products of inertia everywhere), scaled.
fn tensor(scale: f64) -> Matrix3<f64> {
    scale
        * Matrix3::new(
            0.050, 0.004, -0.003, 0.004, 0.060, 0.002, -0.003, 0.002, 0.040,
        )
}

/// base → waist (general axis) → torso, which branches into
/// a left arm: left_slide (prismatic, general axis) → left_elbow (revolute about x), and
/// a right arm: right_shoulder (revolute about y) → right_wrist (continuous, general axis).
fn tree_model() -> Model {
    RobotBuilder::new("branching_tree")
        .link("base")
        .body("torso", Inertial::new(4.0, [0.02, -0.03, 0.2], tensor(3.0)))
        .body(
            "left_carriage",
            Inertial::new(1.5, [0.05, 0.01, -0.02], tensor(1.0)),
        )
        .body(
            "left_forearm",
            Inertial::new(0.8, [0.15, 0.02, 0.01], tensor(0.5)),
        )
        .body(
            "right_upper",
            Inertial::new(1.2, [0.0, 0.12, 0.03], tensor(0.8)),
        )
        .body(
            "right_hand",
            Inertial::new(0.5, [0.03, 0.04, 0.06], tensor(0.3)),
        )
        .revolute(
            "waist",
            "base",
            "torso",
            JointSpec::new()
                .xyz([0.05, 0.02, 0.3])
                .rpy([0.1, -0.2, 0.3])
                .axis([0.36, 0.48, 0.8])
                .limits(-3.0, 3.0),
        )
        .prismatic(
            "left_slide",
            "torso",
            "left_carriage",
            JointSpec::new()
                .xyz([0.0, 0.25, 0.4])
                .rpy([0.3, 0.0, -0.4])
                .axis([0.48, 0.6, 0.64])
                .limits(-1.0, 1.0),
        )
        .revolute(
            "left_elbow",
            "left_carriage",
            "left_forearm",
            JointSpec::new()
                .xyz([0.1, 0.0, -0.05])
                .axis([1.0, 0.0, 0.0])
                .limits(-3.0, 3.0),
        )
        .revolute(
            "right_shoulder",
            "torso",
            "right_upper",
            JointSpec::new()
                .xyz([0.0, -0.25, 0.4])
                .rpy([-0.2, 0.5, 0.1])
                .axis([0.0, 1.0, 0.0])
                .limits(-3.0, 3.0),
        )
        .continuous(
            "right_wrist",
            "right_upper",
            "right_hand",
            JointSpec::new()
                .xyz([0.02, 0.3, 0.0])
                .rpy([0.0, 0.2, 0.0])
                .axis([0.0, 0.6, 0.8]),
        )
        .build()
        .unwrap()
}

const SMOOTHING: f64 = 0.01;

/// The tree with a tilted gravity and a different actuator on every joint.
fn tree_robot() -> Robot {
    let mut robot = Robot::new(tree_model())
        .with_gravity([0.4, -0.7, -9.81])
        .unwrap();
    let names: Vec<String> = robot.model().joint_names().map(str::to_string).collect();
    for (j, name) in names.iter().enumerate() {
        let k = j as f64;
        robot = robot
            .with_actuator(
                name,
                Actuator {
                    rotor_inertia: 0.2 + 0.1 * k,
                    coulomb: 0.3 + 0.05 * k,
                    viscous: 0.07 + 0.02 * k,
                    coulomb_smoothing: SMOOTHING,
                },
            )
            .unwrap();
    }
    robot
}

fn trajectories(n: usize) -> Vec<Box<dyn JointTrajectory>> {
    (0..n)
        .map(|j| -> Box<dyn JointTrajectory> {
            let k = j as f64;
            Box::new(Sinusoid {
                a: 0.1 * k - 0.2,
                b: 0.3 + 0.05 * k,
                w: 1.3 + 0.4 * k,
                phase: 0.7 * k,
            })
        })
        .collect()
}

/// Gains that differ on every joint and in every component of K, so that a swapped index shows.
fn distinct_gains(n: usize) -> Vec<JointGains> {
    (0..n)
        .map(|j| {
            let k = j as f64;
            JointGains {
                lambda: 3.0 + k,
                k_joint: 5.0 + 2.0 * k,
                k_body: [
                    11.0 + k,
                    13.0 + k,
                    17.0 + k,
                    2.0 + 0.5 * k,
                    3.0 + 0.5 * k,
                    5.0 + 0.5 * k,
                ],
                rho_body: 0.7 + 0.1 * k,
                rho_joint: 0.3 + 0.1 * k,
            }
        })
        .collect()
}

fn zero_gains(n: usize) -> Vec<JointGains> {
    (0..n)
        .map(|j| JointGains {
            lambda: 3.0 + j as f64,
            k_joint: 0.0,
            k_body: [0.0; 6],
            rho_body: 1.0,
            rho_joint: 1.0,
        })
        .collect()
}

fn settings(
    gains: Vec<JointGains>,
    parameterization: Parameterization,
    initial_fraction: f64,
) -> ControllerSettings {
    ControllerSettings {
        gains,
        parameterization,
        adaptive: true,
        bounds: BoundRule {
            initial_fraction,
            lower_fraction: 0.1,
            upper_fraction: 10.0,
        },
        coulomb_smoothing: SMOOTHING,
        viscous: true,
        adaptation_gains: None,
    }
}

fn controller(robot: &Robot, settings: ControllerSettings) -> VdcController {
    VdcController::new(robot.clone(), settings, trajectories(robot.dof())).unwrap()
}

/// A measured state off the trajectory, so that `q̇_r ≠ q̇` and `q̈_r ≠ q̈_d`.
fn off_trajectory_state() -> (f64, Vec<f64>, Vec<f64>) {
    (
        0.37,
        vec![0.4, -0.15, 0.9, -0.6, 1.2],
        vec![0.8, -0.5, 1.3, 0.6, -1.1],
    )
}

/// `I_m q̈ + k_c tanh(q̇/ε) + b q̇`, the actuator law of paper eq. 10 written out.
fn actuator_effort(actuator: &Actuator, qd: f64, qdd: f64) -> f64 {
    actuator.rotor_inertia * qdd
        + actuator.coulomb * (qd / actuator.coulomb_smoothing).tanh()
        + actuator.viscous * qd
}

/// The inverse dynamics of the rigid bodies alone (ideal actuators) plus the actuator law.
fn inverse_dynamics_with_actuators(robot: &Robot, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let rigid = Robot::new(robot.model().clone())
        .with_gravity(robot.gravity().into())
        .unwrap();
    let mut ws = DynamicsWorkspace::new(&rigid);
    let mut tau = vec![0.0; robot.dof()];
    inverse_dynamics(&rigid, &mut ws, q, qd, qdd, &mut tau).unwrap();
    for (j, t) in tau.iter_mut().enumerate() {
        *t += actuator_effort(&robot.actuators()[j], qd[j], qdd[j]);
    }
    tau
}

fn desired(n: usize, t: f64) -> Vec<DesiredState> {
    trajectories(n).iter().map(|tr| tr.evaluate(t)).collect()
}

/// The floating-base inverse dynamics of the rigid bodies (base wrench, joint torques) plus the actuator
/// law.
fn floating_inverse_dynamics_with_actuators(
    robot: &Robot,
    base: &vdc_dynamics::floating::BaseState,
    acceleration: &SpatialVector,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> (SpatialVector, Vec<f64>) {
    use vdc_dynamics::floating::{FloatingWorkspace, floating_inverse_dynamics};
    let rigid = Robot::new(robot.model().clone())
        .with_gravity(robot.gravity().into())
        .unwrap();
    let mut ws = FloatingWorkspace::new(&rigid);
    let (mut wrench, mut tau) = (SpatialVector::zeros(), vec![0.0; robot.dof()]);
    floating_inverse_dynamics(
        &rigid,
        &mut ws,
        base,
        acceleration,
        q,
        qd,
        qdd,
        &mut wrench,
        &mut tau,
    )
    .unwrap();
    for (j, t) in tau.iter_mut().enumerate() {
        *t += actuator_effort(&robot.actuators()[j], qd[j], qdd[j]);
    }
    (wrench, tau)
}

/// Every joint's torque within `tolerance` of the expected one, the joint named when not.
fn assert_torques(robot: &Robot, tau: &[f64], expected: &[f64], tolerance: f64) {
    for (j, (ours, theirs)) in tau.iter().zip(expected).enumerate() {
        assert!(
            (ours - theirs).abs() <= tolerance,
            "joint {}: {ours} vs {theirs}",
            robot.model().joints()[j].name
        );
    }
}

/// Positions, velocities and accelerations on the trajectory at `t`.
fn on_trajectory(n: usize, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let d = desired(n, t);
    (
        d.iter().map(|d| d.position).collect(),
        d.iter().map(|d| d.velocity).collect(),
        d.iter().map(|d| d.acceleration).collect(),
    )
}

/// On the trajectory with exact estimates, VDC is computed-torque control: `τ = ID(q, q̇, q̈_d) + I_m q̈_d
/// + f(q̇)`, whatever the gains, since every velocity error vanishes.
#[test]
fn on_the_trajectory_with_exact_estimates_the_torque_is_the_inverse_dynamics() {
    let robot = tree_robot();
    let n = robot.dof();
    let t = 0.37;
    let (q, qd, qdd) = on_trajectory(n, t);
    let expected = inverse_dynamics_with_actuators(&robot, &q, &qd, &qdd);
    let scale = 1.0 + expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for parameterization in [Parameterization::Zhu13, Parameterization::Physical10] {
        for gains in [zero_gains(n), distinct_gains(n)] {
            let mut c = controller(&robot, settings(gains, parameterization, 1.0));
            let mut tau = vec![0.0; n];
            c.step(t, &q, &qd, &mut tau).unwrap();
            // Rounding only: measured 3e-17 relative to the largest effort, so 1e-14 (well inside the
            // 1e-10 asked of it) still leaves room for a different order of the same sums.
            assert_torques(&robot, &tau, &expected, 1e-14 * scale);
        }
    }
    // Every joint carries weight and inertia here: a test of sums that are zero proves nothing.
    assert!(expected.iter().all(|x| x.abs() > 0.1), "{expected:?}");
}

/// World poses of every body, composed from each joint's own placement (not the compiled joints).
fn world_poses(model: &Model, q: &[f64]) -> Vec<Transform> {
    let mut world = vec![Transform::identity(); model.bodies().len()];
    for (j, joint) in model.joints().iter().enumerate() {
        // ^{B_p}T_B(q) = ^{B_p}T_T ^{T}T_B(q): the constant placement, then the rotation about the axis
        // or the translation along it.
        let motion = if joint.kind == vdc_graph::JointKind::Prismatic {
            Transform::translation(joint.axis * q[j])
        } else {
            Transform::rotation_about(&joint.axis, q[j])
        };
        world[joint.child_body] =
            world[joint.parent_body].compose(&joint.placement.compose(&motion));
    }
    world
}

/// `[v; ω]` of every body in its own frame when the joints move at `rate` from `q`: a central difference
/// of the world poses.
fn body_velocities_by_differences(model: &Model, q: &[f64], rate: &[f64]) -> Vec<SpatialVector> {
    let h = 1e-6;
    let shifted =
        |sign: f64| -> Vec<f64> { q.iter().zip(rate).map(|(q, r)| q + sign * h * r).collect() };
    let (w0, wp, wm) = (
        world_poses(model, q),
        world_poses(model, &shifted(1.0)),
        world_poses(model, &shifted(-1.0)),
    );
    (0..w0.len())
        .map(|b| {
            let r = w0[b].rotation;
            let lin = r.transpose() * (wp[b].translation - wm[b].translation) / (2.0 * h);
            let skew = r.transpose() * (wp[b].rotation - wm[b].rotation) / (2.0 * h);
            let ang = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]);
            SpatialVector::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
        })
        .collect()
}

fn assert_close(what: &str, ours: &SpatialVector, theirs: &SpatialVector, tolerance: f64) {
    let gap = (ours - theirs).amax();
    assert!(
        gap <= tolerance * (1.0 + theirs.amax()),
        "{what}: {ours:?} vs {theirs:?} (gap {gap:e})"
    );
}

/// `V = J(q) q̇` and `V_r = J(q) q̇_r` at every body, from finite differences of the world poses, with
/// `q̇_r = q̇_d + λ (q_d - q)` computed here.
#[test]
fn measured_and_required_velocities_match_finite_differences_of_the_poses() {
    let robot = tree_robot();
    let model = robot.model();
    let n = robot.dof();
    let (t, q, qd) = off_trajectory_state();
    let gains = distinct_gains(n);
    let d = desired(n, t);
    let qd_r: Vec<f64> = (0..n)
        .map(|j| d[j].velocity + gains[j].lambda * (d[j].position - q[j]))
        .collect();
    let qdd_r: Vec<f64> = (0..n)
        .map(|j| d[j].acceleration + gains[j].lambda * (d[j].velocity - qd[j]))
        .collect();
    let mut c = controller(&robot, settings(gains, Parameterization::Zhu13, 0.5));
    let mut tau = vec![0.0; n];
    c.step(t, &q, &qd, &mut tau).unwrap();
    let snap = c.snapshot();
    for j in 0..n {
        assert!((snap.qd_r[j] - qd_r[j]).abs() < 1e-14, "q̇_r of joint {j}");
        assert!((snap.qdd_r[j] - qdd_r[j]).abs() < 1e-14, "q̈_r of joint {j}");
        assert!((snap.qd_r[j] - qd[j]).abs() > 0.1, "q̇_r must differ from q̇");
    }
    let v = body_velocities_by_differences(model, &q, &qd);
    let v_r = body_velocities_by_differences(model, &q, &qd_r);
    for joint in model.joints() {
        let b = joint.child_body;
        // Measured: 6.4e-11 at most (the central difference's rounding at h = 1e-6).
        assert_close(&joint.name, &snap.velocities[b], &v[b], 2e-10);
        assert_close(&joint.name, &snap.velocities_r[b], &v_r[b], 2e-10);
        assert!((snap.velocities_r[b] - snap.velocities[b]).amax() > 0.05);
    }
}

/// `d/dt V_r` (gravity off) against a central difference in time of `V_r` along the measured motion
/// `q(t) = q + (t - t₀) q̇`, where `q̇_r` changes through `q̇_d(t)` and `q(t)`. With gravity on, the
/// difference is the root's acceleration `-g` carried into each body frame.
#[test]
fn required_accelerations_match_a_finite_difference_in_time() {
    let with_gravity = tree_robot();
    let weightless = with_gravity.clone().with_gravity([0.0; 3]).unwrap();
    let model = weightless.model();
    let n = weightless.dof();
    let (t, q, qd) = off_trajectory_state();
    let h = 1e-5;
    let required_at = |robot: &Robot, dt: f64| {
        let mut s = settings(distinct_gains(n), Parameterization::Zhu13, 0.5);
        s.adaptive = false;
        let mut c = controller(robot, s);
        let qt: Vec<f64> = q.iter().zip(&qd).map(|(q, v)| q + dt * v).collect();
        let mut tau = vec![0.0; n];
        c.step(t + dt, &qt, &qd, &mut tau).unwrap();
        c.snapshot().clone()
    };
    let now = required_at(&weightless, 0.0);
    let after = required_at(&weightless, h);
    let before = required_at(&weightless, -h);
    let heavy = required_at(&with_gravity, 0.0);
    let world = world_poses(model, &q);
    let up = -with_gravity.gravity();
    for joint in model.joints() {
        let b = joint.child_body;
        let difference = (after.velocities_r[b] - before.velocities_r[b]) / (2.0 * h);
        // Measured: 1.2e-10 at most (the central difference at h = 1e-5).
        assert_close(&joint.name, &now.accelerations_r[b], &difference, 4e-10);
        let gravity_in_body = world[b].rotation.transpose() * up;
        let folded = heavy.accelerations_r[b] - now.accelerations_r[b];
        assert!(
            (linear(&folded) - gravity_in_body).amax() < 1e-12,
            "{}",
            joint.name
        );
        assert!(angular(&folded).amax() < 1e-12, "{}", joint.name);
    }
}

/// `e_b = V_r - V` per body and `e_qj = q̇_r - q̇` per joint, from the snapshot.
fn velocity_errors(c: &VdcController, robot: &Robot, qd: &[f64]) -> (Vec<SpatialVector>, Vec<f64>) {
    let snap = c.snapshot();
    let body: Vec<SpatialVector> = (0..robot.model().bodies().len())
        .map(|b| snap.velocities_r[b] - snap.velocities[b])
        .collect();
    let joint: Vec<f64> = (0..robot.dof()).map(|j| snap.qd_r[j] - qd[j]).collect();
    (body, joint)
}

/// The adaptation signal as the estimates move: `s = Δθ̂ / (ρ Δt)` over a step short enough that no
/// bound is reached.
fn signal_from_one_update(robot: &Robot, c: &mut VdcController, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let before = c.parameters().estimate.clone();
    let t = c.snapshot().time;
    let dt = 1e-7;
    let mut tau = vec![0.0; robot.dof()];
    c.step(t + dt, q, qd, &mut tau).unwrap();
    let p = c.parameters();
    (0..p.len())
        .map(|i| (p.estimate[i] - before[i]) / (p.rho[i] * dt))
        .collect()
}

/// Virtual power summed over the tree: `Σ_j e_qj τ_j = sᵀθ̂ + Σ_b e_bᵀ K_b e_b + Σ_j k_j e_qj²`. It ties
/// the adaptation signal `s = Yᵀ(V_r - V)` to the torques: a wrong signal, a force lost in the backward
/// pass or a wrong damping term breaks it.
#[test]
fn virtual_power_of_the_torques_equals_the_signal_times_the_estimates_plus_the_damping() {
    let robot = tree_robot();
    let n = robot.dof();
    let (t, q, qd) = off_trajectory_state();
    for parameterization in [Parameterization::Zhu13, Parameterization::Physical10] {
        for gains in [zero_gains(n), distinct_gains(n)] {
            let mut c = controller(&robot, settings(gains.clone(), parameterization, 0.6));
            let mut tau = vec![0.0; n];
            c.step(t, &q, &qd, &mut tau).unwrap();
            let (e_body, e_joint) = velocity_errors(&c, &robot, &qd);
            let estimates = c.parameters().estimate.clone();
            let s = signal_from_one_update(&robot, &mut c, &q, &qd);
            let joint_power: f64 = (0..n).map(|j| e_joint[j] * tau[j]).sum();
            let model_power: f64 = s.iter().zip(&estimates).map(|(s, th)| s * th).sum();
            let mut damping_power = 0.0;
            for (j, joint) in robot.model().joints().iter().enumerate() {
                let e = &e_body[joint.child_body];
                damping_power += (0..6)
                    .map(|i| gains[j].k_body[i] * e[i] * e[i])
                    .sum::<f64>();
                damping_power += gains[j].k_joint * e_joint[j] * e_joint[j];
            }
            let expected = model_power + damping_power;
            // Measured: 2.6e-11 relative at most (the signal is a difference quotient over Δt = 1e-7).
            assert!(
                (joint_power - expected).abs() <= 1e-10 * (1.0 + joint_power.abs()),
                "{parameterization:?}: {joint_power} vs {model_power} + {damping_power}"
            );
            assert!(model_power.abs() > 0.1, "{model_power}");
        }
    }
}

/// A controller that does not adapt skips the adaptation signal (its product is 40 % of the regressor
/// work): its torques are those of an adaptive controller with the same estimates, to the last bit, and
/// its signal stays zero while the adaptive one's does not.
#[test]
fn a_controller_that_does_not_adapt_commands_the_same_torque_without_a_signal() {
    let robot = tree_robot();
    let n = robot.dof();
    let (t, q, qd) = off_trajectory_state();
    for parameterization in [Parameterization::Zhu13, Parameterization::Physical10] {
        let adaptive_settings = settings(distinct_gains(n), parameterization, 0.6);
        let mut fixed_settings = adaptive_settings.clone();
        fixed_settings.adaptive = false;
        let mut adaptive = controller(&robot, adaptive_settings);
        let mut fixed = controller(&robot, fixed_settings);
        let (mut tau_adaptive, mut tau_fixed) = (vec![0.0; n], vec![0.0; n]);
        adaptive.step(t, &q, &qd, &mut tau_adaptive).unwrap();
        fixed.step(t, &q, &qd, &mut tau_fixed).unwrap();
        assert_eq!(tau_fixed, tau_adaptive, "{parameterization:?}");
        assert!(fixed.adaptation_signal().iter().all(|s| *s == 0.0));
        let moving = adaptive
            .adaptation_signal()
            .iter()
            .filter(|s| s.abs() > 1e-6);
        assert!(moving.count() > n, "{parameterization:?}");
    }
}

/// The certificate's parameter term `Σ (θ - θ̂)²/(2ρ)` falls at the rate `(θ - θ̂)ᵀ s`, and by the power
/// identity `(θ - θ̂)ᵀ s = Σ_j e_qj (τ_j(θ) - τ_j(θ̂))` with zero gains: the torques of a controller that
/// knows the true parameters against one that estimates them.
#[test]
fn the_certificate_parameter_term_falls_as_the_torques_of_exact_and_estimated_models_say() {
    let truth = tree_robot();
    let n = truth.dof();
    let (_, q, qd) = off_trajectory_state();
    // Constant desired positions keep V_r fixed between the two steps: only the estimates change ν.
    let holding = || -> Vec<Box<dyn JointTrajectory>> {
        (0..n)
            .map(|j| -> Box<dyn JointTrajectory> { Box::new(ConstantTrajectory(0.1 * j as f64)) })
            .collect()
    };
    for parameterization in [Parameterization::Zhu13, Parameterization::Physical10] {
        let build = |fraction: f64| {
            VdcController::new(
                truth.clone(),
                settings(zero_gains(n), parameterization, fraction),
                holding(),
            )
            .unwrap()
        };
        let mut exact = build(1.0);
        let mut estimated = build(0.5);
        // Different gains per parameter show a signal scaled by the wrong ρ.
        for i in 0..estimated.parameters().len() {
            estimated
                .set_adaptation_gain(i, 0.5 + 0.01 * i as f64)
                .unwrap();
        }
        let mut tau_exact = vec![0.0; n];
        let mut tau_estimated = vec![0.0; n];
        exact.step(0.0, &q, &qd, &mut tau_exact).unwrap();
        estimated.step(0.0, &q, &qd, &mut tau_estimated).unwrap();
        let (_, e_joint) = velocity_errors(&estimated, &truth, &qd);
        let rate: f64 = (0..n)
            .map(|j| e_joint[j] * (tau_exact[j] - tau_estimated[j]))
            .sum();

        // ν is quadratic in the estimates: the rate from steps of Δt and 2Δt, extrapolated to Δt → 0
        // (Richardson), leaves only rounding.
        let zero_forces = vec![SpatialVector::zeros(); truth.model().bodies().len()];
        let zero_qdd = vec![0.0; n];
        let velocities = estimated.snapshot().velocities.clone();
        let quotient = |dt: f64| {
            let mut c = build(0.5);
            for i in 0..c.parameters().len() {
                c.set_adaptation_gain(i, 0.5 + 0.01 * i as f64).unwrap();
            }
            let mut tau = vec![0.0; n];
            c.step(0.0, &q, &qd, &mut tau).unwrap();
            let mut monitor = StabilityMonitor::new(&c, &truth);
            let state = PlantTruth {
                robot: &truth,
                q: &q,
                qd: &qd,
                qdd: &zero_qdd,
                forces: &zero_forces,
                velocities: &velocities,
                accelerations: &zero_forces,
                root_rotation: nalgebra::Matrix3::identity(),
                external: &[],
                implicit_friction: &[],
                base_acceleration: None,
            };
            let before = monitor.observe(&c, &state);
            c.step(dt, &q, &qd, &mut tau).unwrap();
            let after = monitor.observe(&c, &state);
            (after - before) / dt
        };
        let dt = 1e-6;
        let difference = 2.0 * quotient(dt) - quotient(2.0 * dt);
        let gap = (difference + rate).abs() / (1.0 + rate.abs());
        // Measured: 4.4e-10 relative at most (rounding of ν, summed subsystem by subsystem, over
        // Δt = 1e-6).
        assert!(
            gap <= 1.3e-9,
            "{parameterization:?}: dν/dt {difference} vs -(θ - θ̂)ᵀ s {}",
            -rate
        );
        assert!(rate.abs() > 0.1, "{rate}");
    }
}

/// With ideal viscous-free actuators and the two-column joint regressor, the torque on the trajectory is
/// again the inverse dynamics, now with the exact Coulomb sign law.
#[test]
fn without_the_viscous_column_and_with_exact_signs_the_torque_is_still_the_inverse_dynamics() {
    let mut robot = Robot::new(tree_model())
        .with_gravity([0.0, 0.3, -9.81])
        .unwrap();
    let names: Vec<String> = robot.model().joint_names().map(str::to_string).collect();
    for (j, name) in names.iter().enumerate() {
        let actuator = Actuator {
            rotor_inertia: 0.1 + 0.05 * j as f64,
            coulomb: 0.2 + 0.1 * j as f64,
            viscous: 0.0,
            coulomb_smoothing: 0.0,
        };
        robot = robot.with_actuator(name, actuator).unwrap();
    }
    let n = robot.dof();
    let t = 1.1;
    let (q, qd, qdd) = on_trajectory(n, t);
    let rigid = Robot::new(robot.model().clone())
        .with_gravity(robot.gravity().into())
        .unwrap();
    let mut ws = DynamicsWorkspace::new(&rigid);
    let mut expected = vec![0.0; n];
    inverse_dynamics(&rigid, &mut ws, &q, &qd, &qdd, &mut expected).unwrap();
    for (j, e) in expected.iter_mut().enumerate() {
        let a = robot.actuators()[j];
        *e += a.rotor_inertia * qdd[j] + a.coulomb * qd[j].signum();
    }
    let mut s = settings(distinct_gains(n), Parameterization::Zhu13, 1.0);
    s.viscous = false;
    s.coulomb_smoothing = 0.0;
    let mut c = controller(&robot, s);
    assert_eq!(c.layout().per_joint(), 2);
    let mut tau = vec![0.0; n];
    c.step(t, &q, &qd, &mut tau).unwrap();
    let scale = 1.0 + expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for j in 0..n {
        // Rounding only (measured 9e-18 relative).
        assert!((tau[j] - expected[j]).abs() <= 1e-14 * scale, "joint {j}");
    }
}

/// The parameter vector's layout, its nominal values, its initial estimates and its bounds.
#[test]
fn parameters_are_laid_out_body_by_body_then_joint_by_joint_within_their_bounds() {
    let robot = tree_robot();
    let n = robot.dof();
    for (parameterization, p) in [
        (Parameterization::Zhu13, 13),
        (Parameterization::Physical10, 10),
    ] {
        for viscous in [true, false] {
            let mut s = settings(distinct_gains(n), parameterization, 0.5);
            s.viscous = viscous;
            let c = controller(&robot, s.clone());
            let columns = if viscous { 3 } else { 2 };
            assert_eq!(c.layout().per_body(), p);
            assert_eq!(c.layout().per_joint(), columns);
            assert_eq!(c.parameters().len(), n * (p + columns));
            assert!(!c.parameters().is_empty());
            assert_eq!(c.settings(), &s);
            assert_eq!(c.robot().model().name(), "branching_tree");
            let nominal = c.nominal_parameters();
            let estimates = c.parameters();
            for j in 0..n {
                let inertia = &robot.inertias()[j + 1];
                let body: Vec<f64> = match parameterization {
                    Parameterization::Zhu13 => inertia.zhu_parameters().as_slice().to_vec(),
                    Parameterization::Physical10 => {
                        inertia.physical_parameters().as_slice().to_vec()
                    }
                };
                assert_eq!(&nominal[j * p..(j + 1) * p], body.as_slice(), "body {j}");
                let a = c.layout().rotor_inertia(j);
                assert_eq!(a, n * p + j * columns);
                let actuator = robot.actuators()[j];
                assert_eq!(nominal[a], actuator.rotor_inertia);
                assert_eq!(nominal[a + 1], actuator.coulomb);
                if viscous {
                    assert_eq!(nominal[a + 2], actuator.viscous);
                }
                for i in (j * p..(j + 1) * p).chain(a..a + columns) {
                    let rho = if i < n * p {
                        s.gains[j].rho_body
                    } else {
                        s.gains[j].rho_joint
                    };
                    assert_eq!(estimates.rho[i], rho, "ρ of parameter {i}");
                }
            }
            // The documented rule: θ̂(0) = θ/2 and bounds [0.1 θ, 10 θ] (ends swapped for a negative θ),
            // or ±margin when |θ| is within the margin (a tenth of the largest magnitude of the
            // parameter's group: mass, first moments, second moments; 1e-3 of |θ| for an actuator).
            let groups: &[std::ops::Range<usize>] = if p == 13 {
                &[0..1, 1..4, 4..13]
            } else {
                &[0..1, 1..4, 4..10]
            };
            let mut margins = vec![0.0; estimates.len()];
            for j in 0..n {
                for g in groups {
                    let range = j * p + g.start..j * p + g.end;
                    let largest = nominal[range.clone()]
                        .iter()
                        .fold(0.0f64, |m, x| m.max(x.abs()));
                    margins[range].fill(0.1 * largest);
                }
            }
            for i in n * p..estimates.len() {
                margins[i] = 1e-3 * nominal[i].abs();
            }
            let mut by_margin = 0;
            for i in 0..estimates.len() {
                let (lo, hi, x) = (estimates.lower[i], estimates.upper[i], nominal[i]);
                assert_eq!(estimates.estimate[i], 0.5 * x, "estimate {i}");
                let expected = if x.abs() <= margins[i] {
                    by_margin += 1;
                    (-margins[i], margins[i])
                } else {
                    let (a, b) = (0.1 * x, 10.0 * x);
                    (a.min(b), a.max(b))
                };
                assert_eq!((lo, hi), expected, "bounds of parameter {i}");
            }
            assert!(
                by_margin > 0 && by_margin < estimates.len() / 2,
                "{by_margin}"
            );
        }
    }
}

/// Parameters whose nominal value is zero get an absolute margin: a tenth of the largest magnitude in
/// their group, 1e-3 when the whole group is zero; actuator parameters never go below zero.
#[test]
fn zero_parameters_get_group_margins_and_actuators_a_floor_at_zero() {
    // A box whose mass centre lies on x: m r_y = m r_z = 0 and no products of inertia.
    let model = RobotBuilder::new("one")
        .link("base")
        .body(
            "link",
            Inertial::solid_box(2.0, [0.25, 0.0, 0.0], [0.5, 0.1, 0.1]),
        )
        .revolute("j", "base", "link", JointSpec::new().axis([0.0, 1.0, 0.0]))
        .build()
        .unwrap();
    let point = RobotBuilder::new("point")
        .link("base")
        .body("link", Inertial::point_mass(2.0, [0.0; 3]))
        .revolute("j", "base", "link", JointSpec::new())
        .build()
        .unwrap();
    let hold = || -> Vec<Box<dyn JointTrajectory>> { vec![Box::new(ConstantTrajectory(0.0))] };
    let gains = vec![JointGains::default()];
    let robot = Robot::new(model)
        .with_actuators(Actuator {
            rotor_inertia: 0.5,
            coulomb: 0.0,
            viscous: 0.0,
            coulomb_smoothing: 0.0,
        })
        .unwrap();
    let c = VdcController::new(
        robot,
        settings(gains.clone(), Parameterization::Zhu13, 1.0),
        hold(),
    )
    .unwrap();
    let e = c.parameters();
    let first_moment = 2.0 * 0.25;
    for i in [2, 3] {
        assert_eq!(
            (e.lower[i], e.upper[i]),
            (-0.1 * first_moment, 0.1 * first_moment)
        );
    }
    // Zhu's second-moment group: m r_x² is its largest entry here.
    let second = 2.0 * 0.25 * 0.25;
    let largest = (4..13)
        .map(|i| c.nominal_parameters()[i].abs())
        .fold(0.0, f64::max);
    assert_eq!(largest, second);
    for i in [5, 6, 7, 8, 9] {
        assert_eq!(
            (e.lower[i], e.upper[i]),
            (-0.1 * second, 0.1 * second),
            "{i}"
        );
    }
    // Coulomb and viscous are 0: the margin would allow -1e-6, the floor keeps them at 0 and above.
    let a = c.layout().rotor_inertia(0);
    assert_eq!((e.lower[a], e.upper[a]), (0.05, 5.0));
    for i in [a + 1, a + 2] {
        assert_eq!(
            (e.lower[i], e.upper[i], e.estimate[i]),
            (0.0, 1e-6, 0.0),
            "{i}"
        );
    }
    // A point mass at the origin: every first and second moment is zero, margin 1e-3.
    let c = VdcController::new(
        Robot::new(point),
        settings(gains, Parameterization::Physical10, 1.0),
        hold(),
    )
    .unwrap();
    let e = c.parameters();
    for i in 1..10 {
        assert_eq!((e.lower[i], e.upper[i]), (-1e-3, 1e-3), "{i}");
    }
    assert_eq!((e.lower[0], e.upper[0]), (0.2, 20.0));
    // A massless link on a joint with a rotor: its mass too gets the margin of 1e-3 kg.
    let massless = RobotBuilder::new("massless")
        .link("base")
        .body("link", Inertial::point_mass(0.0, [0.0; 3]))
        .revolute("j", "base", "link", JointSpec::new())
        .build()
        .unwrap();
    let rotor = Actuator {
        rotor_inertia: 0.5,
        coulomb: 0.0,
        viscous: 0.0,
        coulomb_smoothing: 0.0,
    };
    let c = VdcController::new(
        Robot::new(massless).with_actuators(rotor).unwrap(),
        settings(
            vec![JointGains::default()],
            Parameterization::Physical10,
            1.0,
        ),
        hold(),
    )
    .unwrap();
    let e = c.parameters();
    for i in 0..10 {
        assert_eq!((e.lower[i], e.upper[i]), (-1e-3, 1e-3), "{i}");
    }
}

/// The estimates move only between steps that advance in time, only in the adaptive mode, never past
/// their bounds, and not at all where ρ = 0.
#[test]
fn the_estimates_move_forward_in_time_only_when_adaptive_and_never_where_rho_is_zero() {
    let robot = tree_robot();
    let n = robot.dof();
    let (t, q, qd) = off_trajectory_state();
    let mut frozen_settings = settings(distinct_gains(n), Parameterization::Zhu13, 0.5);
    frozen_settings.adaptive = false;
    let mut frozen = controller(&robot, frozen_settings);
    let mut c = controller(
        &robot,
        settings(distinct_gains(n), Parameterization::Zhu13, 0.5),
    );
    c.set_adaptation_gain(0, 0.0).unwrap();
    let initial = c.parameters().estimate.clone();
    let mut tau = vec![0.0; n];
    c.step(t, &q, &qd, &mut tau).unwrap();
    frozen.step(t, &q, &qd, &mut tau).unwrap();
    assert_eq!(
        c.parameters().estimate,
        initial,
        "the first step has no interval to integrate"
    );
    c.step(t - 0.01, &q, &qd, &mut tau).unwrap();
    assert_eq!(
        c.parameters().estimate,
        initial,
        "a step back in time integrates nothing"
    );
    c.step(t + 1.0, &q, &qd, &mut tau).unwrap();
    frozen.step(t + 1.0, &q, &qd, &mut tau).unwrap();
    let moved = &c.parameters().estimate;
    assert_eq!(moved[0], initial[0], "ρ = 0 freezes the parameter");
    assert!((1..moved.len()).filter(|&i| moved[i] != initial[i]).count() > moved.len() / 2);
    let p = c.parameters();
    assert!((0..p.len()).all(|i| p.lower[i] <= p.estimate[i] && p.estimate[i] <= p.upper[i]));
    // One second at these gains drives some estimates onto their bounds.
    assert!((0..p.len()).any(|i| p.estimate[i] == p.lower[i] || p.estimate[i] == p.upper[i]));
    assert_eq!(frozen.parameters().estimate, initial);
}

/// The desired state the controller reports is its trajectories'; known loads are kept and forgotten.
#[test]
fn desired_states_and_known_loads_are_reported() {
    let robot = tree_robot();
    let n = robot.dof();
    let mut c = controller(
        &robot,
        settings(distinct_gains(n), Parameterization::Zhu13, 1.0),
    );
    let mut out = vec![DesiredState::default(); n];
    c.desired_at(0.9, &mut out);
    assert_eq!(out, desired(n, 0.9));
    let load = ExternalLoad::weight(
        robot.model(),
        "right_hand",
        1.0,
        [0.0; 3],
        [0.0, 0.0, -9.81],
    )
    .unwrap();
    c.add_known_load(load).unwrap();
    assert_eq!(c.known_loads().len(), 1);
    c.clear_known_loads();
    assert!(c.known_loads().is_empty());
}

/// Bad settings and bad trajectories are errors that name the joint or the setting at fault.
#[test]
fn bad_settings_and_trajectories_name_the_culprit() {
    let robot = tree_robot();
    let n = robot.dof();
    let error = |s: ControllerSettings, trajectories: Vec<Box<dyn JointTrajectory>>| {
        VdcController::new(robot.clone(), s, trajectories)
            .unwrap_err()
            .to_string()
    };
    let good = || settings(distinct_gains(n), Parameterization::Zhu13, 1.0);
    let mut short = good();
    short.gains.pop();
    let e = error(short, trajectories(n));
    assert!(
        e.contains("controller gains") && e.contains("expected 5") && e.contains("got 4"),
        "{e}"
    );
    let e = error(good(), trajectories(n - 1));
    assert!(e.contains("trajectories") && e.contains("got 4"), "{e}");
    let with = |change: &dyn Fn(&mut JointGains)| {
        let mut s = good();
        change(&mut s.gains[2]);
        s
    };
    for (what, s) in [
        ("lambda = 0", with(&|g| g.lambda = 0.0)),
        ("negative k_joint", with(&|g| g.k_joint = -1.0)),
        ("NaN rho_body", with(&|g| g.rho_body = f64::NAN)),
        ("negative rho_joint", with(&|g| g.rho_joint = -0.5)),
        ("infinite K", with(&|g| g.k_body[4] = f64::INFINITY)),
        ("negative K", with(&|g| g.k_body[0] = -2.0)),
    ] {
        let e = error(s, trajectories(n));
        assert!(e.contains("gains of joint 'left_elbow'"), "{what}: {e}");
    }
    // Zero gains other than λ are admissible (the tests above run with them).
    assert!(VdcController::new(robot.clone(), with(&|g| g.k_joint = 0.0), trajectories(n)).is_ok());
    for smoothing in [-0.1, f64::NAN] {
        let mut s = good();
        s.coulomb_smoothing = smoothing;
        let e = error(s, trajectories(n));
        assert!(e.contains("coulomb_smoothing"), "{e}");
    }
    let mut bad_bounds = good();
    bad_bounds.bounds.lower_fraction = 1.5;
    let e = error(bad_bounds, trajectories(n));
    assert!(e.contains("lower_fraction") && e.contains("1.5"), "{e}");

    let mut broken = trajectories(n);
    broken[3] = Box::new(vdc_dynamics::trajectory::ClosureTrajectory::new(
        |t: f64| DesiredState {
            position: 1.0 / (t - 0.5),
            velocity: 0.0,
            acceleration: 0.0,
        },
    ));
    let mut c = VdcController::new(robot.clone(), good(), broken).unwrap();
    let mut tau = vec![0.0; n];
    let e = c
        .step(0.5, &[0.0; 5], &[0.0; 5], &mut tau)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("desired position of joint 'right_shoulder'") && e.contains("inf"),
        "{e}"
    );
    let e = c
        .step(0.6, &[0.0; 5], &[0.0; 5], &mut tau[..4])
        .unwrap_err()
        .to_string();
    assert!(e.contains("tau") && e.contains("got 4"), "{e}");
    let e = c
        .step(0.6, &[0.0; 5], &[0.0, 0.0, f64::NAN, 0.0, 0.0], &mut tau)
        .unwrap_err()
        .to_string();
    assert!(e.contains("left_elbow"), "{e}");
}

/// A load the controller is told about comes off the required cut forces: the torques change by what
/// the inverse dynamics with that external wrench says the environment supplies, `-Jᵀ F_e`.
#[test]
fn a_known_load_changes_the_torques_as_the_inverse_dynamics_with_that_load_does() {
    let robot = tree_robot();
    let n = robot.dof();
    let (t, q, qd) = off_trajectory_state();
    let load = ExternalLoad::weight(
        robot.model(),
        "left_forearm",
        1.5,
        [0.1, 0.0, 0.02],
        [0.0, 0.0, -9.81],
    )
    .unwrap();
    let mut bare = controller(
        &robot,
        settings(distinct_gains(n), Parameterization::Zhu13, 0.7),
    );
    let mut told = controller(
        &robot,
        settings(distinct_gains(n), Parameterization::Zhu13, 0.7),
    );
    told.add_known_load(load).unwrap();
    let (mut tau_bare, mut tau_told) = (vec![0.0; n], vec![0.0; n]);
    bare.step(t, &q, &qd, &mut tau_bare).unwrap();
    told.step(t, &q, &qd, &mut tau_told).unwrap();

    let mut ws = DynamicsWorkspace::new(&robot);
    let mut external = ExternalWrenches::new(robot.model());
    external.set_loads(robot.model(), &q, &[load]).unwrap();
    let qdd = vec![0.3; n];
    let (mut free, mut loaded) = (vec![0.0; n], vec![0.0; n]);
    inverse_dynamics(&robot, &mut ws, &q, &qd, &qdd, &mut free).unwrap();
    ws.set_external_wrenches(external.wrenches()).unwrap();
    inverse_dynamics(&robot, &mut ws, &q, &qd, &qdd, &mut loaded).unwrap();
    let jacobian_transpose = external.joint_efforts(robot.model(), &q).unwrap().to_vec();
    for j in 0..n {
        let expected = loaded[j] - free[j];
        // The load enters as -Jᵀ W, the backward pass of the wrench alone. Measured: 3.6e-15 N·m at
        // most.
        assert!(
            (expected + jacobian_transpose[j]).abs() < 1e-14,
            "joint {j}: {expected} vs {}",
            -jacobian_transpose[j]
        );
        // Measured: 2.2e-14 N·m at most (both sides are differences of two full inverse dynamics).
        assert!(
            (tau_told[j] - tau_bare[j] - expected).abs() < 6e-14,
            "joint {j}: {} vs {expected}",
            tau_told[j] - tau_bare[j]
        );
    }
    // The load hangs on the left arm: the right arm's joints do not feel it, the left ones and the waist do.
    let names: Vec<&str> = robot.model().joint_names().collect();
    for (j, name) in names.iter().enumerate() {
        let moved = (tau_told[j] - tau_bare[j]).abs() > 1e-3;
        assert_eq!(moved, !name.starts_with("right"), "{name}");
    }
}

/// Finite but absurd measurements that overflow the dynamics give an error naming the first joint
/// whose torque is not finite, never a non-finite torque passed on silently.
#[test]
fn an_overflowing_torque_is_an_error_naming_its_joint() {
    let robot = tree_robot();
    let n = robot.dof();
    let mut c = controller(
        &robot,
        settings(distinct_gains(n), Parameterization::Zhu13, 1.0),
    );
    let mut tau = vec![0.0; n];
    // q far off the trajectory makes q̇_r ≈ -λ q ≈ 1e200 as well: C(ω) V_r overflows.
    let q = vec![0.1, 0.1, 0.1, 1e200, 0.1];
    let qd = vec![0.0, 0.0, 0.0, 1e200, 0.0];
    let e = c.step(0.0, &q, &qd, &mut tau).unwrap_err().to_string();
    let first = tau
        .iter()
        .position(|x| !x.is_finite())
        .expect("an overflow");
    let name = &robot.model().joints()[first].name;
    assert!(
        e.contains("computed torque") && e.contains(&format!("'{name}'")),
        "{e} ({tau:?})"
    );
    assert!(tau.iter().any(|x| x.is_finite()), "{tau:?}");
    // Negative, non-finite and out-of-range adaptation gains are refused by index.
    let e = c.set_adaptation_gain(3, -1.0).unwrap_err().to_string();
    assert!(e.contains("parameter 3") && e.contains("-1"), "{e}");
    let e = c.set_adaptation_gain(3, f64::NAN).unwrap_err().to_string();
    assert!(e.contains("parameter 3") && e.contains("NaN"), "{e}");
    let len = c.parameters().len();
    let e = c.set_adaptation_gain(len, 1.0).unwrap_err().to_string();
    assert!(e.contains(&format!("has {len} parameters")), "{e}");
}

/// A floating base as the controller is told of it. Its measured motion must be finite in every part
/// (pose, velocity, acceleration); a free-floating base's acceleration estimate is the one it was given,
/// and clearing the motion welds the base again. A free-flying base reports the gains it was given, its
/// nominal parameters (the root link's: a 2.5 kg platform), the estimates its adaptation started from
/// (`initial_fraction` of those), its adaptation signal and its pose errors: 5 cm along x and 0.1 rad
/// about z from a target that holds still.
#[test]
fn the_base_is_what_the_controller_was_told() {
    use vdc_dynamics::BaseGains;
    use vdc_dynamics::floating::BaseState;
    use vdc_dynamics::trajectory::RpyPoseTrajectory;
    let model = RobotBuilder::new("floating")
        .body(
            "platform",
            Inertial::new(2.5, [0.1, 0.0, 0.05], tensor(2.0)),
        )
        .body("arm", Inertial::new(0.8, [0.15, 0.02, 0.01], tensor(0.5)))
        .revolute(
            "shoulder",
            "platform",
            "arm",
            JointSpec::new().xyz([0.1, 0.0, 0.2]).axis([0.0, 0.6, 0.8]),
        )
        .build()
        .unwrap();
    let robot = Robot::new(model).with_gravity([0.0; 3]).unwrap();
    let n = robot.dof();
    let mut c = controller(
        &robot,
        settings(distinct_gains(n), Parameterization::Zhu13, 0.5),
    );
    let base = BaseState {
        pose: Transform::identity(),
        velocity: SpatialVector::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.2),
    };
    let a = SpatialVector::new(0.01, -0.02, 0.03, 0.1, 0.0, -0.1);
    let mut bad_pose = base;
    bad_pose.pose.translation.x = f64::NAN;
    let mut bad_velocity = base;
    bad_velocity.velocity[2] = f64::NAN;
    let mut bad_acceleration = a;
    bad_acceleration[4] = f64::INFINITY;
    for (state, acceleration) in [(bad_pose, a), (bad_velocity, a), (base, bad_acceleration)] {
        let message = c
            .set_base_motion(&state, &acceleration)
            .unwrap_err()
            .to_string();
        assert!(message.contains("base motion"), "{message}");
    }
    assert_eq!(c.base_acceleration_estimate(), None);
    c.set_base_motion(&base, &a).unwrap();
    assert_eq!(c.base_acceleration_estimate(), Some(a));
    c.clear_base_motion();
    assert_eq!(c.base_acceleration_estimate(), None);
    assert!(c.base_control().is_none() && c.base_parameters().is_none());
    assert!(c.base_gains().is_none() && c.base_adaptation_signal().is_none());
    assert!(c.base_initial_parameters().is_none() && c.base_nominal_parameters().is_none());

    let per_body = c.layout().per_body();
    let gains = BaseGains {
        lambda: 4.0,
        k_body: [30.0, 31.0, 32.0, 3.0, 3.1, 3.2],
        rho: vec![1.5; per_body],
    };
    let hold = |x: f64| Box::new(ConstantTrajectory(x)) as Box<dyn JointTrajectory>;
    let target = RpyPoseTrajectory::new(
        [hold(0.05), hold(0.0), hold(0.0)],
        [hold(0.0), hold(0.0), hold(0.1)],
    );
    c.set_free_flying(Box::new(target), gains.clone()).unwrap();
    c.set_base_motion(&base, &a).unwrap();
    // A free-flying base's d/dt V_r is analytic: no estimate is used.
    assert_eq!(c.base_acceleration_estimate(), None);
    let mut tau = vec![0.0; n];
    c.step(0.0, &[0.3], &[-0.2], &mut tau).unwrap();
    assert_eq!(c.base_gains(), Some(&gains));
    let mass = c.layout().mass(0) - c.layout().body(0).start;
    let nominal = c.base_nominal_parameters().unwrap();
    let initial = c.base_initial_parameters().unwrap();
    assert_eq!((nominal.len(), initial.len()), (per_body, per_body));
    assert_eq!(nominal[mass], 2.5);
    for (start, nominal) in initial.iter().zip(nominal) {
        assert!((start - 0.5 * nominal).abs() <= 1e-15 * nominal.abs());
    }
    assert_eq!(c.base_parameters().unwrap().estimate.len(), per_body);
    let signal = c.base_adaptation_signal().unwrap();
    assert_eq!(signal.len(), per_body);
    assert!(signal.iter().any(|s| s.abs() > 1e-6), "{signal:?}");
    let control = c.base_control().unwrap();
    assert!((control.position_error - Vector3::new(0.05, 0.0, 0.0)).norm() < 1e-15);
    assert!((control.angle_error - 0.1).abs() < 1e-12);
}

/// A free-floating base under gravity, turned and moving: on the joints' trajectory with exact
/// estimates the torque is the floating-base inverse dynamics at the measured base motion plus the
/// actuator law, whatever the gains (its required velocity is the measured one, so every velocity
/// error vanishes). Gravity enters the first bodies' `d/dt V_r` through the base's attitude.
#[test]
fn on_the_trajectory_a_free_floating_base_s_torque_is_the_floating_inverse_dynamics() {
    use vdc_dynamics::floating::BaseState;
    let robot = tree_robot();
    let n = robot.dof();
    let t = 0.37;
    let (q, qd, qdd) = on_trajectory(n, t);
    let turn = nalgebra::Rotation3::from_euler_angles(0.4, -0.3, 1.1).into_inner();
    let base = BaseState {
        pose: Transform::new(turn, Vector3::new(0.5, -0.2, 1.0)),
        velocity: SpatialVector::new(0.2, -0.1, 0.05, 0.3, -0.2, 0.4),
    };
    let acceleration = SpatialVector::new(-0.4, 0.3, 0.2, 0.5, 0.1, -0.6);
    let (_, expected) =
        floating_inverse_dynamics_with_actuators(&robot, &base, &acceleration, &q, &qd, &qdd);
    let scale = 1.0 + expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for gains in [zero_gains(n), distinct_gains(n)] {
        let mut c = controller(&robot, settings(gains, Parameterization::Zhu13, 1.0));
        c.set_base_motion(&base, &acceleration).unwrap();
        let mut tau = vec![0.0; n];
        c.step(t, &q, &qd, &mut tau).unwrap();
        // Rounding only, as for the fixed base.
        assert_torques(&robot, &tau, &expected, 1e-13 * scale);
    }
}

/// A free-flying base at rest on its desired pose, turned, under gravity: with exact estimates on the
/// joints' trajectory its wrench command and the joint torques are the floating-base inverse dynamics'
/// (base acceleration zero), gravity entering through the base's attitude. The acceleration reading is
/// not used by a free-flying base: a wrong one is given.
#[test]
fn on_its_desired_pose_a_free_flying_base_commands_the_floating_inverse_dynamics() {
    use vdc_dynamics::BaseGains;
    use vdc_dynamics::floating::BaseState;
    use vdc_dynamics::trajectory::RpyPoseTrajectory;
    let robot = tree_robot();
    let n = robot.dof();
    let t = 0.37;
    let (q, qd, qdd) = on_trajectory(n, t);
    let (roll, pitch, yaw) = (0.4, -0.3, 1.1);
    let position = Vector3::new(0.5, -0.2, 1.0);
    let turn = nalgebra::Rotation3::from_euler_angles(roll, pitch, yaw).into_inner();
    let base = BaseState {
        pose: Transform::new(turn, position),
        velocity: SpatialVector::zeros(),
    };
    let (wrench, expected) = floating_inverse_dynamics_with_actuators(
        &robot,
        &base,
        &SpatialVector::zeros(),
        &q,
        &qd,
        &qdd,
    );
    let hold = |x: f64| Box::new(ConstantTrajectory(x)) as Box<dyn JointTrajectory>;
    let mut c = controller(
        &robot,
        settings(distinct_gains(n), Parameterization::Zhu13, 1.0),
    );
    let per_body = c.layout().per_body();
    let target = RpyPoseTrajectory::new(
        [hold(position.x), hold(position.y), hold(position.z)],
        [hold(roll), hold(pitch), hold(yaw)],
    );
    let gains = BaseGains {
        lambda: 3.0,
        k_body: [10.0; 6],
        rho: vec![1.0; per_body],
    };
    c.set_free_flying(Box::new(target), gains).unwrap();
    c.set_base_motion(&base, &SpatialVector::from_element(7.0))
        .unwrap();
    let mut tau = vec![0.0; n];
    c.step(t, &q, &qd, &mut tau).unwrap();
    let command = c.base_wrench().unwrap();
    let scale = 1.0 + wrench.norm() + expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        (command - wrench).norm() <= 1e-13 * scale,
        "{command} vs {wrench}"
    );
    assert_torques(&robot, &tau, &expected, 1e-13 * scale);
    // The platform carries the arms' weight: a wrench of zero would prove nothing.
    assert!(wrench.norm() > 1.0, "{wrench}");
}

/// Per-parameter adaptation gains: one per parameter, each finite and non-negative, or an error naming
/// `adaptation_gains`; a valid set is taken as given.
#[test]
fn per_parameter_adaptation_gains_are_checked_and_taken() {
    let robot = tree_robot();
    let n = robot.dof();
    let base = settings(distinct_gains(n), Parameterization::Zhu13, 0.5);
    let total = controller(&robot, base.clone()).parameters().len();
    let with = |rho: Vec<f64>| {
        let mut s = base.clone();
        s.adaptation_gains = Some(rho);
        VdcController::new(robot.clone(), s, trajectories(n))
    };
    let short = with(vec![1.0; total - 1]).unwrap_err().to_string();
    assert!(
        short.contains("adaptation_gains") && short.contains(&format!("got {}", total - 1)),
        "{short}"
    );
    for bad in [f64::NAN, f64::INFINITY, -0.5] {
        let mut rho = vec![1.0; total];
        rho[total / 2] = bad;
        let message = with(rho).unwrap_err().to_string();
        assert!(
            message.contains("adaptation_gains") && message.contains("finite and non-negative"),
            "{bad}: {message}"
        );
    }
    let rho: Vec<f64> = (0..total).map(|i| 0.5 + 0.01 * i as f64).collect();
    let c = with(rho.clone()).unwrap();
    assert_eq!(c.parameters().rho, rho);
}
