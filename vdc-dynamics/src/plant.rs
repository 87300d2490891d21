//! The simulated plant: the robot's true dynamics (forward dynamics with rotor inertia and friction)
//! integrated by fixed-step fourth-order Runge–Kutta under a zero-order-hold torque. It shares no code
//! path with the controller beyond the kinematic helpers; it is the stand-in for the real robot.
//!
//! Joint friction is integrated linearly implicitly, with a fixed base and with a floating one alike
//! (the floating plant's [`crate::floating::floating_forward_dynamics_implicit`] is the same
//! articulated-body code with a free root): every stage's accelerations solve
//! `(M + h B) q̈ = τ - f(q̇) - c` with `B` the secant slope `f(q̇)/q̇` of each joint's friction law and
//! `h` the RK4 step
//! ([`crate::forward_dynamics::forward_dynamics_implicit`]). A stiff law — URDF damping of
//! 1 N·m·s/rad or a Coulomb level of 1 N·m smoothed over 0.01 rad/s on a link of 1e-4 kg·m², a slope
//! 10⁴–10⁶ times what an explicit step of 0.5 ms resolves — then damps the joint instead of blowing
//! up the integration, at the price of an armature `h B` for the step (5·10⁻⁴ kg·m² per N·m·s/rad at
//! the default step), negligible wherever the explicit scheme would have been accurate. A friction law
//! of one's own ([`Plant::set_friction_model`]) stays explicit.
//!
//! Two extension points change what the plant is without the controller knowing: external loads
//! ([`Plant::add_load`]: a payload, a contact force) that act in every integration stage and in the true
//! cut forces, and a friction law of one's own ([`Plant::set_friction_model`]) in place of each actuator's
//! Coulomb and viscous law. Without them the plant runs the plain forward dynamics.
//!
//! ```
//! use vdc_dynamics::{ExternalLoad, Plant, Robot};
//! use vdc_graph::{Inertial, JointSpec, RobotBuilder};
//!
//! let model = RobotBuilder::new("arm")
//!     .link("base")
//!     .body("link", Inertial::solid_box(1.0, [0.25, 0.0, 0.0], [0.5, 0.05, 0.05]))
//!     .revolute("shoulder", "base", "link", JointSpec::new().axis([0.0, 1.0, 0.0]))
//!     .frame("tool", "link", JointSpec::new().xyz([0.5, 0.0, 0.0]))
//!     .build()?;
//! let mut plant = Plant::new(Robot::new(model), &[0.0], &[0.0])?;
//! // A 1 kg payload at the tool, and a Stribeck-like friction law.
//! let payload = ExternalLoad::weight(plant.robot().model(), "tool", 1.0, [0.0; 3], [0.0, 0.0, -9.81])?;
//! plant.add_load(payload)?;
//! plant.set_friction_model(|_joint: usize, qd: f64| (0.3 + 0.2 * (-qd * qd / 0.01).exp()) * (qd / 0.01).tanh());
//! // Holding the arm level now takes the link's and the payload's weight: 0.25·1·9.81 + 0.5·1·9.81 N·m
//! // about the y axis (negative: x cross -z is +y, so the motor pushes back the other way).
//! let mut qdd = [0.0];
//! plant.accelerations(&[-0.75 * 9.81], &mut qdd)?;
//! assert!(qdd[0].abs() < 1e-9);
//! # Ok::<(), vdc_dynamics::DynamicsError>(())
//! ```

mod floating_base;

use std::sync::Arc;

use nalgebra::Matrix3;
use vdc_graph::spatial::SpatialVector;

use crate::actuator::{Actuator, FrictionModel};
use crate::error::DynamicsError;
use crate::external::{ExternalLoad, ExternalWrenches};
use crate::forward_dynamics::forward_dynamics_implicit;
use crate::inverse_dynamics::{DynamicsWorkspace, friction_slope, inverse_dynamics};
use crate::power::PlantTruth;
use crate::robot::Robot;

pub use floating_base::Momentum;

/// A payload held between two times: a point mass at a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Payload {
    /// The link holding it (any link, fixed-joint children included).
    pub link: String,
    /// Its mass, kg.
    pub mass: f64,
    /// Its mass centre in the link's frame, m.
    pub centre: [f64; 3],
    /// Picked up at this time, s.
    pub from: f64,
    /// Released at this time, s (`f64::INFINITY`: held to the end).
    pub until: f64,
}

/// Largest |q| (rad or m) or |q̇| (rad/s or m/s) a plant may reach before the run counts as diverged.
pub const DIVERGENCE_LIMIT: f64 = 1e6;

/// The plant's state and preallocated buffers.
#[derive(Debug, Clone)]
pub struct Plant {
    robot: Robot,
    ws: DynamicsWorkspace,
    q: Vec<f64>,
    qd: Vec<f64>,
    time: f64,
    stage_q: Vec<f64>,
    stage_qd: Vec<f64>,
    dq: [Vec<f64>; 4],
    dqd: [Vec<f64>; 4],
    scratch: Vec<f64>,
    environment: Environment,
    /// The RK4 step of the last [`Plant::advance`] (0 before the first): the `h` of the implicit friction.
    step: f64,
    /// Payloads picked up and released during the run: the robot of each phase, by start time, and the
    /// phase in force. The robot of the phase in force is `robot`; its slot holds a placeholder.
    phases: Vec<(f64, Robot)>,
    phase: usize,
    payloads: Vec<Payload>,
    /// The last [`Plant::accelerations`] at the current state: `(valid, tau, qdd)`. The first RK4 stage
    /// of the next [`Plant::advance`] under the same torque reuses it (the certificate asks for exactly
    /// that forward dynamics every control period).
    last: (bool, Vec<f64>, Vec<f64>),
    /// `h B q̈` per joint for the last [`Plant::cut_forces`]: what the implicit friction step adds to the
    /// friction law.
    implicit_friction: Vec<f64>,
    /// `Some` once [`Plant::with_floating_base`] has freed the root link.
    floating: Option<Box<floating_base::FloatingBase>>,
}

/// What acts on the plant besides the applied torque: external loads and a friction law of one's own.
#[derive(Debug, Clone)]
struct Environment {
    loads: Vec<ExternalLoad>,
    external: ExternalWrenches,
    friction: Option<FrictionOverride>,
    effective_tau: Vec<f64>,
}

/// A friction law replacing the actuators' own, with the robot whose actuators keep only their rotor
/// inertia (so the forward dynamics adds no friction of its own).
#[derive(Clone)]
struct FrictionOverride {
    law: Arc<dyn FrictionModel>,
    frictionless: Robot,
}

impl std::fmt::Debug for FrictionOverride {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrictionOverride").finish_non_exhaustive()
    }
}

impl Environment {
    fn new(robot: &Robot) -> Environment {
        Environment {
            loads: Vec::new(),
            external: ExternalWrenches::new(robot.model()),
            friction: None,
            effective_tau: vec![0.0; robot.dof()],
        }
    }

    /// Joint accelerations of the true plant at `(q, q̇)` under `tau`, friction implicit over `h`.
    #[allow(clippy::too_many_arguments)] // the state, the input, the step and the workspaces
    fn accelerations(
        &mut self,
        robot: &Robot,
        ws: &mut DynamicsWorkspace,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        h: f64,
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.apply_loads(robot, ws, q)?;
        if self.friction.is_none() {
            return forward_dynamics_implicit(robot, ws, q, qd, tau, h, qdd);
        }
        robot.check_joint_values("qd", qd)?;
        robot.check_joint_values("tau", tau)?;
        let model = robot.model();
        self.effective_tau.copy_from_slice(tau);
        let dynamics = match &self.friction {
            Some(custom) => {
                for (j, (t, v)) in self.effective_tau.iter_mut().zip(qd).enumerate() {
                    let friction = custom.law.friction(j, *v);
                    if !friction.is_finite() {
                        return Err(DynamicsError::NonFinite {
                            what: "friction",
                            joint: model.joints()[j].name.clone(),
                            value: friction,
                        });
                    }
                    *t -= friction;
                }
                &custom.frictionless
            }
            None => robot,
        };
        forward_dynamics_implicit(dynamics, ws, q, qd, &self.effective_tau, h, qdd)
    }

    /// Hands the loads' wrenches at configuration `q` to the dynamics in `ws` (none when there are no
    /// loads), which take them between their passes.
    fn apply_loads(
        &mut self,
        robot: &Robot,
        ws: &mut DynamicsWorkspace,
        q: &[f64],
    ) -> Result<(), DynamicsError> {
        if self.loads.is_empty() {
            if ws.loaded {
                ws.clear_external_wrenches();
            }
            return Ok(());
        }
        robot.check_joint_values("q", q)?;
        self.external.set_loads(robot.model(), q, &self.loads)?;
        ws.set_external_wrenches(self.external.wrenches())
    }
}

impl Plant {
    /// A plant with the true robot, starting at rest or in motion at `(q0, qd0)`, time 0.
    pub fn new(robot: Robot, q0: &[f64], qd0: &[f64]) -> Result<Plant, DynamicsError> {
        robot.check_joint_values("initial q", q0)?;
        robot.check_joint_values("initial qd", qd0)?;
        let n = robot.dof();
        let ws = DynamicsWorkspace::new(&robot);
        let zeros = || vec![0.0; n];
        Ok(Plant {
            ws,
            q: q0.to_vec(),
            qd: qd0.to_vec(),
            time: 0.0,
            stage_q: zeros(),
            stage_qd: zeros(),
            dq: [zeros(), zeros(), zeros(), zeros()],
            dqd: [zeros(), zeros(), zeros(), zeros()],
            scratch: zeros(),
            last: (false, zeros(), zeros()),
            implicit_friction: zeros(),
            step: 0.0,
            phases: Vec::new(),
            phase: 0,
            payloads: Vec::new(),
            floating: None,
            environment: Environment::new(&robot),
            robot,
        })
    }

    /// Adds a constant external load (a payload's weight, a contact force), applied from now on in every
    /// integration stage and in [`Plant::cut_forces`]. The controller is not told about it.
    pub fn add_load(&mut self, load: ExternalLoad) -> Result<(), DynamicsError> {
        if self.floating.is_some() {
            return Err(floating_base::unsupported_with_floating());
        }
        load.check(self.robot.model())?;
        self.environment.loads.push(load);
        self.last.0 = false;
        Ok(())
    }

    /// Adds a payload the plant picks up at `payload.from` and releases at `payload.until`: while it is
    /// held, its mass is part of the inertia of the body its link belongs to (weight and inertial forces
    /// alike, and in [`Plant::cut_forces`]). It takes effect at the start of the first [`Plant::advance`]
    /// at or after `from` (within one control period). The controller is not told: its model stays the
    /// robot without the payload, and the feedback and adaptation absorb it.
    pub fn add_payload(&mut self, payload: Payload) -> Result<(), DynamicsError> {
        let base = if self.phases.is_empty() {
            self.robot.clone()
        } else {
            self.phases[0].1.clone()
        };
        if !(payload.from.is_finite() && payload.from >= 0.0 && payload.until > payload.from) {
            return Err(DynamicsError::InvalidParameter {
                what: format!("payload at link '{}'", payload.link),
                message: format!(
                    "from {} s must be finite and non-negative and until {} s after it",
                    payload.from, payload.until
                ),
            });
        }
        base.clone()
            .with_payload(&payload.link, payload.mass, payload.centre)?;
        self.payloads.push(payload);
        // Phase boundaries: every from and until; each phase's robot carries the payloads held then.
        let mut times: Vec<f64> = vec![0.0];
        for p in &self.payloads {
            times.extend(
                [p.from, p.until]
                    .into_iter()
                    .filter(|t| t.is_finite() && *t > 0.0),
            );
        }
        times.sort_by(f64::total_cmp);
        times.dedup();
        let mut phases = Vec::with_capacity(times.len());
        for start in times {
            let mut robot = base.clone();
            for p in self
                .payloads
                .iter()
                .filter(|p| p.from <= start && start < p.until)
            {
                robot = robot.with_payload(&p.link, p.mass, p.centre)?;
            }
            phases.push((start, robot));
        }
        // The phase in force now.
        let now = phases
            .iter()
            .rposition(|(start, _)| *start <= self.time)
            .unwrap_or(0);
        self.robot = phases[now].1.clone();
        self.phases = phases;
        self.phase = now;
        self.last.0 = false;
        Ok(())
    }

    /// The payloads added with [`Plant::add_payload`].
    pub fn payloads(&self) -> &[Payload] {
        &self.payloads
    }

    /// Switches to the payload phase in force at the plant's time (no allocation: the robots swap).
    fn update_phase(&mut self) {
        let mut next = self.phase;
        while next + 1 < self.phases.len() && self.phases[next + 1].0 <= self.time + 1e-12 {
            next += 1;
        }
        if next != self.phase {
            // The active robot goes back to its slot; the new one comes out of its.
            std::mem::swap(&mut self.robot, &mut self.phases[next].1);
            self.phases.swap(next, self.phase);
            let (old, new) = (self.phase, next);
            let start_old = self.phases[new].0;
            self.phases[new].0 = self.phases[old].0;
            self.phases[old].0 = start_old;
            self.phase = next;
            self.last.0 = false;
        }
    }

    /// Removes every external load.
    pub fn clear_loads(&mut self) {
        self.environment.loads.clear();
        self.last.0 = false;
    }

    /// The external loads acting on the plant.
    pub fn loads(&self) -> &[ExternalLoad] {
        &self.environment.loads
    }

    /// The external loads as wrenches at each body's frame, by body index, at the plant's current state.
    pub fn external_wrenches(&mut self) -> Result<&[SpatialVector], DynamicsError> {
        let env = &mut self.environment;
        env.external
            .set_loads(self.robot.model(), &self.q, &env.loads)?;
        Ok(env.external.wrenches())
    }

    /// Replaces the built-in Coulomb and viscous friction of every actuator by `law` (a [`FrictionModel`],
    /// e.g. a closure `|joint, qd| ...`); rotor inertias stay. The stability certificate still counts the
    /// actuators' own Coulomb levels as the true parameters, so with a law of one's own it is indicative
    /// only.
    pub fn set_friction_model(&mut self, law: impl FrictionModel + 'static) {
        if self.floating.is_some() {
            // Not available with a floating base (see `with_floating_base`): the built-in law stays.
            return;
        }
        let mut frictionless = self.robot.clone();
        let without: Vec<Actuator> = self
            .robot
            .actuators()
            .iter()
            .map(|a| Actuator {
                coulomb: 0.0,
                viscous: 0.0,
                ..*a
            })
            .collect();
        for (joint, actuator) in self.robot.model().joints().iter().zip(without) {
            // The actuator is valid (zeroed friction of a valid one) and the joint exists.
            if let Ok(robot) = frictionless.clone().with_actuator(&joint.name, actuator) {
                frictionless = robot;
            }
        }
        self.environment.friction = Some(FrictionOverride {
            law: Arc::new(law),
            frictionless,
        });
        self.last.0 = false;
    }

    /// Goes back to each actuator's built-in friction law.
    pub fn clear_friction_model(&mut self) {
        self.environment.friction = None;
        self.last.0 = false;
    }

    /// The true robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Joint positions (the measurement a real robot's encoders give).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Joint velocities.
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Puts the plant in the state `(q, q̇)`, keeping its time; allocates nothing.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64]) -> Result<(), DynamicsError> {
        self.robot.check_joint_values("q", q)?;
        self.robot.check_joint_values("qd", qd)?;
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
        self.last.0 = false;
        Ok(())
    }

    /// Advances by `dt` with the torque held constant, in `substeps` RK4 steps.
    ///
    /// A state that stops being finite, or grows beyond any physical meaning (|q| or |q̇| above
    /// [`DIVERGENCE_LIMIT`]), ends the run with [`DynamicsError::Diverged`] naming the joint.
    pub fn advance(&mut self, tau: &[f64], dt: f64, substeps: usize) -> Result<(), DynamicsError> {
        let substeps = substeps.max(1);
        let h = dt / substeps as f64;
        if !self.phases.is_empty() {
            self.update_phase();
        }
        if h != self.step {
            self.step = h;
            self.last.0 = false;
        }
        for _ in 0..substeps {
            let step = if self.floating.is_some() {
                self.rk4_step_floating(tau, h)
            } else {
                self.rk4_step(tau, h)
            };
            self.last.0 = false;
            if let Err(e) = step {
                return Err(match e {
                    DynamicsError::NonFinite { what, joint, .. } => DynamicsError::Diverged {
                        time: self.time,
                        what,
                        joint,
                        cause: String::new(),
                    },
                    other => other,
                });
            }
        }
        self.time += dt;
        let n = self.robot.dof();
        if let Some(j) = self
            .q
            .iter()
            .chain(&self.qd)
            .position(|x| x.is_nan() || x.abs() > DIVERGENCE_LIMIT)
        {
            return Err(DynamicsError::Diverged {
                time: self.time,
                what: if j < n { "q" } else { "qd" },
                joint: self.robot.model().joints()[j % n].name.clone(),
                cause: String::new(),
            });
        }
        self.update_base_acceleration(tau)
    }

    fn rk4_step(&mut self, tau: &[f64], h: f64) -> Result<(), DynamicsError> {
        const STAGE: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
        let n = self.robot.dof();
        for k in 0..4 {
            for i in 0..n {
                let (dq_prev, dqd_prev) = if k == 0 {
                    (0.0, 0.0)
                } else {
                    (self.dq[k - 1][i], self.dqd[k - 1][i])
                };
                self.stage_q[i] = self.q[i] + STAGE[k] * h * dq_prev;
                self.stage_qd[i] = self.qd[i] + STAGE[k] * h * dqd_prev;
            }
            self.dq[k].copy_from_slice(&self.stage_qd);
            if k == 0 && self.last.0 && self.last.1 == tau {
                self.dqd[0].copy_from_slice(&self.last.2);
                continue;
            }
            self.environment.accelerations(
                &self.robot,
                &mut self.ws,
                &self.stage_q,
                &self.stage_qd,
                tau,
                h,
                &mut self.dqd[k],
            )?;
        }
        for i in 0..n {
            self.q[i] += h / 6.0
                * (self.dq[0][i] + 2.0 * self.dq[1][i] + 2.0 * self.dq[2][i] + self.dq[3][i]);
            self.qd[i] += h / 6.0
                * (self.dqd[0][i] + 2.0 * self.dqd[1][i] + 2.0 * self.dqd[2][i] + self.dqd[3][i]);
        }
        Ok(())
    }

    /// Joint accelerations now, under `tau`: those the integration uses (friction implicit over the
    /// step of the last [`Plant::advance`]).
    pub fn accelerations(&mut self, tau: &[f64], qdd: &mut [f64]) -> Result<(), DynamicsError> {
        self.last.0 = false;
        if self.floating.is_some() {
            return self.floating_accelerations(tau, qdd);
        }
        self.environment.accelerations(
            &self.robot,
            &mut self.ws,
            &self.q,
            &self.qd,
            tau,
            self.step,
            qdd,
        )?;
        if tau.len() == self.last.1.len() && qdd.len() == self.last.2.len() {
            self.last.1.copy_from_slice(tau);
            self.last.2.copy_from_slice(qdd);
            self.last.0 = true;
        }
        Ok(())
    }

    /// The plant's truth now, for the accelerations `qdd` it has under the applied torque: the true cut
    /// forces `^{B}F` (what each joint exerts on its body, from the true robot's inverse dynamics, external
    /// loads included), the body velocities and accelerations of that pass, the external wrenches, and the
    /// true robot they belong to. Unmeasurable on hardware; the stability certificate uses them.
    pub fn cut_forces<'a>(&'a mut self, qdd: &'a [f64]) -> Result<PlantTruth<'a>, DynamicsError> {
        if self.floating.is_some() {
            return self.floating_cut_forces(qdd);
        }
        let env = &mut self.environment;
        env.apply_loads(&self.robot, &mut self.ws, &self.q)?;
        inverse_dynamics(
            &self.robot,
            &mut self.ws,
            &self.q,
            &self.qd,
            qdd,
            &mut self.scratch,
        )?;
        let external: &[SpatialVector] = if env.loads.is_empty() {
            &[]
        } else {
            env.external.wrenches()
        };
        implicit_friction_terms(
            &self.robot,
            &self.qd,
            qdd,
            self.step,
            env.friction.is_none(),
            &mut self.implicit_friction,
        );
        Ok(PlantTruth {
            robot: &self.robot,
            q: &self.q,
            qd: &self.qd,
            qdd,
            forces: &self.ws.forces,
            velocities: &self.ws.velocities,
            accelerations: &self.ws.accelerations,
            root_rotation: Matrix3::identity(),
            external,
            implicit_friction: &self.implicit_friction,
            base_acceleration: None,
        })
    }
}

/// `h B q̈` per joint into `out`: what the implicit friction step of length `h` adds to each joint's
/// friction law (`B` the secant slope at `q̇`, as in the integration), or 0 where the friction is explicit
/// (`implicit` false: a law of one's own). The one place both the fixed and the floating plant's true
/// cut forces get it from.
fn implicit_friction_terms(
    robot: &Robot,
    qd: &[f64],
    qdd: &[f64],
    h: f64,
    implicit: bool,
    out: &mut [f64],
) {
    for (j, g) in out.iter_mut().enumerate() {
        *g = if implicit {
            h * friction_slope(&robot.actuators()[j], qd[j]) * qdd[j]
        } else {
            0.0
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use vdc_graph::{Inertial, JointSpec, RobotBuilder};

    fn plant() -> Plant {
        let model = RobotBuilder::new("arm")
            .link("base")
            .body(
                "a",
                Inertial::solid_box(2.0, [0.2, 0.0, 0.0], [0.4, 0.05, 0.05]),
            )
            .body(
                "b",
                Inertial::solid_box(1.0, [0.15, 0.0, 0.0], [0.3, 0.04, 0.04]),
            )
            .revolute("j1", "base", "a", JointSpec::new().axis([0.0, 1.0, 0.0]))
            .revolute(
                "j2",
                "a",
                "b",
                JointSpec::new().xyz([0.4, 0.0, 0.0]).axis([0.0, 0.6, 0.8]),
            )
            .frame("tool", "b", JointSpec::new().xyz([0.3, 0.0, 0.0]))
            .build()
            .unwrap();
        let robot = Robot::new(model)
            .with_actuators(Actuator {
                rotor_inertia: 0.2,
                coulomb: 0.3,
                viscous: 0.1,
                coulomb_smoothing: 0.01,
            })
            .unwrap();
        Plant::new(robot, &[0.3, -0.6], &[0.5, -0.8]).unwrap()
    }

    /// Asking for the accelerations first (as the certificate does) leaves the integration unchanged,
    /// to the bit, whether the next torque is the same or not.
    #[test]
    fn reused_accelerations_change_nothing() {
        let (mut a, mut b) = (plant(), plant());
        let mut qdd = [0.0; 2];
        for (k, tau) in [[1.0, -0.5], [1.0, -0.5], [0.2, 0.7]].iter().enumerate() {
            a.advance(tau, 1e-3, 2).unwrap();
            b.accelerations(if k == 2 { &[9.0, 9.0] } else { tau }, &mut qdd)
                .unwrap();
            b.advance(tau, 1e-3, 2).unwrap();
            assert_eq!(a.q(), b.q());
            assert_eq!(a.qd(), b.qd());
        }
    }

    /// A friction closure equal to the built-in law changes nothing.
    #[test]
    fn a_friction_model_replaces_the_built_in_law() {
        let mut p = plant();
        let tau = [1.0, -0.5];
        let (mut built_in, mut custom) = ([0.0; 2], [0.0; 2]);
        p.accelerations(&tau, &mut built_in).unwrap();
        let actuator = p.robot().actuators()[0];
        p.set_friction_model(move |_j: usize, qd: f64| actuator.friction(qd));
        p.accelerations(&tau, &mut custom).unwrap();
        assert_relative_eq!(built_in.as_slice(), custom.as_slice(), epsilon = 1e-12);
        p.set_friction_model(|_j: usize, _qd: f64| f64::NAN);
        assert!(matches!(
            p.accelerations(&tau, &mut custom),
            Err(DynamicsError::NonFinite {
                what: "friction",
                ..
            })
        ));
        p.clear_friction_model();
        p.accelerations(&tau, &mut custom).unwrap();
        assert_eq!(built_in, custom);
    }

    /// With a load and a friction law, the true cut forces balance the applied torque joint by joint:
    /// `τ = Sᵀ F + I_m q̈ + f(q̇)`.
    #[test]
    fn cut_forces_carry_the_load() {
        let mut p = plant();
        let model = p.robot().model().clone();
        p.add_load(
            ExternalLoad::weight(&model, "tool", 1.5, [0.05, 0.0, 0.0], [0.0, 0.0, -9.81]).unwrap(),
        )
        .unwrap();
        p.set_friction_model(|j: usize, qd: f64| (0.2 + 0.1 * j as f64) * (qd / 0.02).tanh());
        let tau = [3.0, -1.0];
        let mut qdd = [0.0; 2];
        p.accelerations(&tau, &mut qdd).unwrap();
        let qd = p.qd().to_vec();
        let truth = p.cut_forces(&qdd).unwrap();
        let (robot, forces) = (truth.robot, truth.forces);
        for j in 0..2 {
            let joint = &robot.model().joints()[j];
            let balance = robot.model().compiled_joints()[j].project(&forces[joint.child_body])
                + robot.actuators()[j].rotor_inertia * qdd[j]
                + (0.2 + 0.1 * j as f64) * (qd[j] / 0.02).tanh();
            assert_relative_eq!(balance, tau[j], epsilon = 1e-10);
        }
        assert_eq!(p.loads().len(), 1);
        assert!(p.external_wrenches().unwrap()[2].norm() > 14.0);
        p.clear_loads();
        assert!(
            p.external_wrenches()
                .unwrap()
                .iter()
                .all(|w| w.norm() == 0.0)
        );
    }

    /// Stiff friction on a light link (1 N·m·s/rad and 1 N·m smoothed over 0.01 rad/s on 1e-4 kg·m²,
    /// slopes 1e4 and 1e6 times the link's inertia) integrates stably at the default step: the joint
    /// spun up to 5 rad/s coasts down monotonically and settles, where an explicit RK4 step of 0.5 ms
    /// (stable only for slopes below 2.8/h = 5.6e3 1/s) would blow up. The implicit result is compared
    /// with the exact solution of `I q̈ = -b q̇` for damping alone.
    #[test]
    fn stiff_friction_on_a_light_link_is_stable() {
        let urdf = r#"<robot name="r"><link name="base"/>
          <link name="finger"><inertial><mass value="0.03"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
          <joint name="j" type="continuous"><parent link="base"/><child link="finger"/><axis xyz="0 0 1"/>
            <dynamics damping="1" friction="1"/></joint></robot>"#;
        let model = vdc_graph::Model::from_urdf_str(urdf, "<string>").unwrap();
        let robot = Robot::new(model)
            .with_gravity([0.0; 3])
            .unwrap()
            .with_description_friction(0.01)
            .unwrap();
        assert_eq!(robot.actuators()[0].viscous, 1.0);
        assert_eq!(robot.actuators()[0].coulomb, 1.0);
        let mut plant = Plant::new(robot.clone(), &[0.0], &[5.0]).unwrap();
        let mut last = 5.0f64;
        for _ in 0..200 {
            plant.advance(&[0.0], 1e-3, 2).unwrap();
            let v = plant.qd()[0];
            assert!(
                v.abs() <= last.abs() + 1e-12 && v.is_finite(),
                "{v} after {last}"
            );
            last = v;
        }
        assert!(last.abs() < 1e-6, "{last}");
        // Damping alone: q̇(t) = q̇0 exp(-b t / I') with I' = I + h b, the armature of the implicit step.
        let viscous_only = Robot::new(robot.model().clone())
            .with_gravity([0.0; 3])
            .unwrap()
            .with_actuators(Actuator {
                viscous: 1e-4 * 0.5,
                ..Actuator::ideal()
            })
            .unwrap();
        let mut plant = Plant::new(viscous_only, &[0.0], &[1.0]).unwrap();
        for _ in 0..1000 {
            plant.advance(&[0.0], 1e-3, 2).unwrap();
        }
        // b/I = 0.5 1/s, not stiff: the implicit term changes the decay by h b / I = 2.5e-4 relative.
        let exact = (-0.5f64).exp();
        assert!(
            (plant.qd()[0] - exact).abs() < 1e-3 * exact,
            "{} vs {exact}",
            plant.qd()[0]
        );
    }

    /// A payload held from 2 ms to 4 ms: the plant's accelerations are the bare robot's before and
    /// after, and those of the robot carrying it in between.
    #[test]
    fn a_payload_is_carried_between_its_times() {
        let mut p = plant();
        let bare = p.robot().clone();
        let carrying = bare
            .clone()
            .with_payload("tool", 1.5, [0.02, 0.0, 0.0])
            .unwrap();
        p.add_payload(Payload {
            link: "tool".to_string(),
            mass: 1.5,
            centre: [0.02, 0.0, 0.0],
            from: 0.002,
            until: 0.004,
        })
        .unwrap();
        let tau = [0.5, -0.2];
        let expected = |robot: &Robot, p: &Plant| {
            let mut ws = DynamicsWorkspace::new(robot);
            let mut qdd = [0.0; 2];
            let (q, qd) = (p.q(), p.qd());
            crate::forward_dynamics::forward_dynamics_implicit(
                robot, &mut ws, q, qd, &tau, 5e-4, &mut qdd,
            )
            .unwrap();
            qdd
        };
        let mut qdd = [0.0; 2];
        for step in 0..6 {
            // The phase in force switches at the start of each advance; after the advance from
            // t = step ms, the plant is at t = step + 1 ms in the phase of t = step ms.
            p.advance(&tau, 1e-3, 2).unwrap();
            let now = if (2..4).contains(&step) {
                &carrying
            } else {
                &bare
            };
            let truth = expected(now, &p);
            p.accelerations(&tau, &mut qdd).unwrap();
            assert_relative_eq!(qdd.as_slice(), truth.as_slice(), epsilon = 1e-9);
            assert!(
                (p.robot().inertias()[2].mass - now.inertias()[2].mass).abs() < 1e-15,
                "step {step}"
            );
        }
        let bad = Payload {
            link: "tool".to_string(),
            mass: 1.0,
            centre: [0.0; 3],
            from: 1.0,
            until: 0.5,
        };
        let e = p.add_payload(bad).unwrap_err().to_string();
        assert!(
            e.starts_with("payload at link 'tool': ") && e.contains("until 0.5 s after it"),
            "{e}"
        );
    }
}
