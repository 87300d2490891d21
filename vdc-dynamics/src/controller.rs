//! The VDC controller for any tree (theory note §2.3, §3, §6; paper eqs. 13–27).
//!
//! Per control step, from the measured `(t, q, q̇)` only:
//! 1. required joint rates `q̇_r = q̇_d + λ(q_d - q)`, `q̈_r = q̈_d + λ(q̇_d - q̇)`; the joints of a task in
//!    space get theirs from the frame's required twist instead ([`crate::task_space`]);
//! 2. forward pass: measured `V`, required `V_r` and `d/dt V_r` at every body frame (analytic recursion);
//! 3. each body: `F*_r = Y θ̂ + K(V_r - V)` and `s = Yᵀ(V_r - V)`;
//! 4. backward pass: required cut forces `F_r`, joint share `τ_ar = Sᵀ F_r`;
//! 5. each joint: `τ = Y_a θ̂_a + k_a(q̇_r - q̇) + τ_ar` with `Y_a = [q̈_r, σ(q̇_r) (, q̇_r)]`;
//! 6. P-function adaptation of every θ̂ (skipped in the non-adaptive mode).
//!
//! All buffers live in the controller; a step allocates nothing.
//!
//! A floating base is measured before each step ([`VdcController::set_base_motion`]); a free-flying one
//! is one more controlled body with its own desired pose and wrench command (`free_flying`,
//! [`VdcController::set_free_flying`]).

mod free_flying;

use free_flying::FreeFlyingBase;
pub use free_flying::{BaseControlSnapshot, BaseGains};

use nalgebra::Vector3;
use vdc_graph::kinematics::{BodyMotion, BodyVisitor, JointRates, Root, forward_pass};
use vdc_graph::propagation::back_propagate_forces;
use vdc_graph::spatial::{SpatialVector, Transform, angular, spatial};

use crate::actuator::coulomb_shape;
use crate::adaptation::{BoundRule, ProjectedEstimates};
use crate::error::DynamicsError;
use crate::external::{ExternalLoad, ExternalWrenches};
use crate::inverse_dynamics::{all_finite, check_joint_values};
use crate::parameters::ParameterLayout;
pub use crate::parameters::Parameterization;
use crate::rigid_body::{
    physical_force, physical_force_and_signal, zhu_force, zhu_force_and_signal,
};
use crate::robot::Robot;
use crate::task_space::{JointOutputs, Task, TaskSpace};
use crate::trajectory::{DesiredState, JointTrajectory};

/// Gains and options of one joint and of the body it drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointGains {
    /// λ (1/s): bandwidth of the required joint rate.
    pub lambda: f64,
    /// k_a (N·m·s/rad or N·s/m): joint velocity-error gain.
    pub k_joint: f64,
    /// Diagonal of K (6 entries: linear N·s/m, then angular N·m·s/rad) of the driven body.
    pub k_body: [f64; 6],
    /// Adaptation gain ρ for the body's parameters.
    pub rho_body: f64,
    /// Adaptation gain ρ for the joint's actuator parameters.
    pub rho_joint: f64,
}

/// Fixed numbers for one joint, blind to the robot's inertias: λ = 10/s, k_joint = 10 N·m·s/rad,
/// k_body = 100 on all six entries, ρ = 1 for the body and the actuator parameters. A starting point for
/// hand-tuning a known robot only: for any robot, [`ControllerSettings::from_model`] derives the gains
/// from its inertias and the control rate (the rule of [`crate::gains`], the scenario's defaults).
impl Default for JointGains {
    fn default() -> Self {
        Self {
            lambda: 10.0,
            k_joint: 10.0,
            k_body: [100.0; 6],
            rho_body: 1.0,
            rho_joint: 1.0,
        }
    }
}

/// Everything the controller needs besides the model and the trajectories.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSettings {
    /// Gains per joint, in model order.
    pub gains: Vec<JointGains>,
    /// Body parameterization.
    pub parameterization: Parameterization,
    /// Adapt the estimates (true) or keep them at their initial values (false: non-adaptive VDC).
    pub adaptive: bool,
    /// Initial estimates and bounds relative to the nominal parameters.
    pub bounds: BoundRule,
    /// Velocity scale ε of the Coulomb shape in the joint regressor (0 = exact sign).
    pub coulomb_smoothing: f64,
    /// Add a viscous-friction column to the joint regressor.
    pub viscous: bool,
    /// One adaptation gain ρ per parameter, in the order of [`VdcController::parameters`] (every body's
    /// parameters, then every joint's actuator parameters), in place of each joint's `rho_body` and
    /// `rho_joint`; `None` (the default of [`ControllerSettings::uniform`]) uses those two.
    /// [`ControllerSettings::from_model`] fills it with the scale-free rule of [`crate::gains`].
    pub adaptation_gains: Option<Vec<f64>>,
}

impl ControllerSettings {
    /// The same gains on every joint.
    pub fn uniform(dof: usize, gains: JointGains) -> Self {
        Self {
            gains: vec![gains; dof],
            parameterization: Parameterization::Zhu13,
            adaptive: true,
            bounds: BoundRule::default(),
            coulomb_smoothing: 0.0,
            viscous: false,
            adaptation_gains: None,
        }
    }
}

/// Quantities of the last control step, kept for logging and for the stability certificate.
#[derive(Debug, Clone)]
pub struct ControlSnapshot {
    /// Time of the step, s.
    pub time: f64,
    /// Desired state per joint.
    pub desired: Vec<DesiredState>,
    /// Required joint rates `q̇_r`.
    pub qd_r: Vec<f64>,
    /// Required joint accelerations `q̈_r`.
    pub qdd_r: Vec<f64>,
    /// Measured body velocities `V` (per body, in its frame).
    pub velocities: Vec<SpatialVector>,
    /// Required body velocities `V_r`.
    pub velocities_r: Vec<SpatialVector>,
    /// `d/dt V_r` (gravity folded in).
    pub accelerations_r: Vec<SpatialVector>,
    /// Required cut forces `F_r` at each body's driven cut.
    pub forces_r: Vec<SpatialVector>,
    /// Joint share of the required force, `τ_ar = Sᵀ F_r`.
    pub tau_ar: Vec<f64>,
    /// The torque the step commanded, `τ = Y_a θ̂_a + k_a (q̇_r - q̇) + τ_ar`: the law's torque at this
    /// state, which the actuators then hold until the next step.
    pub tau: Vec<f64>,
    /// Placements `^{B_p}T_B(q)` per body.
    pub placements: Vec<Transform>,
}

/// A VDC controller bound to one robot model (its belief about the plant) and one set of trajectories.
#[derive(Debug)]
pub struct VdcController {
    robot: Robot,
    settings: ControllerSettings,
    trajectories: Vec<Box<dyn JointTrajectory>>,
    parameters: ProjectedEstimates,
    nominal: Vec<f64>,
    s: Vec<f64>,
    layout: ParameterLayout,
    snapshot: ControlSnapshot,
    last_time: Option<f64>,
    known_loads: Vec<ExternalLoad>,
    known_wrenches: ExternalWrenches,
    /// The measured motion of a floating base (`None`: welded to the world).
    base_motion: Option<BaseMotion>,
    /// A free-flying base's desired pose, gains, estimates and last command (`None`: not controlled).
    free_flying: Option<Box<FreeFlyingBase>>,
    /// Frames following poses in space, and the joints they drive.
    tasks: TaskSpace,
}

/// What the controller measures of a floating base before a step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BaseMotion {
    /// `^{I}T_{B_0}`: its rotation for gravity in the base frame, the whole pose for a free-flying base's
    /// pose error.
    pose: Transform,
    /// `^{B_0}V`.
    velocity: SpatialVector,
    /// `d/dt ^{B_0}V`.
    acceleration: SpatialVector,
}

impl VdcController {
    /// Builds a controller. `robot` is the controller's model of the plant: its inertias and actuators are
    /// the nominal parameters from which the initial estimates and the bounds follow; its gravity is the one
    /// the controller compensates. One trajectory per joint, in model order.
    pub fn new(
        robot: Robot,
        settings: ControllerSettings,
        trajectories: Vec<Box<dyn JointTrajectory>>,
    ) -> Result<VdcController, DynamicsError> {
        let n = robot.dof();
        let nb = robot.model().bodies().len();
        let layout = ParameterLayout::new(settings.parameterization, n, settings.viscous);
        check_settings(&robot, &settings, &layout, trajectories.len())?;
        let nominal = layout.values(&robot);
        let parameters = initial_estimates(&settings, &layout, &nominal);
        let total = layout.len();
        let snapshot = ControlSnapshot {
            time: 0.0,
            desired: vec![DesiredState::default(); n],
            qd_r: vec![0.0; n],
            qdd_r: vec![0.0; n],
            velocities: vec![SpatialVector::zeros(); nb],
            velocities_r: vec![SpatialVector::zeros(); nb],
            accelerations_r: vec![SpatialVector::zeros(); nb],
            forces_r: vec![SpatialVector::zeros(); nb],
            tau_ar: vec![0.0; n],
            tau: vec![0.0; n],
            placements: vec![Transform::identity(); nb],
        };
        let known_wrenches = ExternalWrenches::new(robot.model());
        let tasks = TaskSpace::new(robot.model());
        Ok(VdcController {
            tasks,
            robot,
            s: vec![0.0; total],
            parameters,
            nominal,
            settings,
            trajectories,
            layout,
            snapshot,
            last_time: None,
            known_loads: Vec::new(),
            known_wrenches,
            base_motion: None,
            free_flying: None,
        })
    }

    /// Tells the controller, before [`VdcController::step`], the measured state of a free-floating base
    /// (pose and `^{B_0}V`) and its acceleration `d/dt ^{B_0}V`. The base's required velocity is then its
    /// measured velocity and the first bodies' `d/dt V_r` carries the measured acceleration (theory note
    /// §7.1). The simulator passes the acceleration of the sampling instant under the torque still held
    /// (an inertial measurement unit's reading before the new torque acts): the new torque's own effect on
    /// the base arrives one period later, a disturbance of order `dt` in the first bodies' residuals.
    pub fn set_base_motion(
        &mut self,
        base: &crate::floating::BaseState,
        acceleration: &SpatialVector,
    ) -> Result<(), DynamicsError> {
        let finite = base.pose.is_finite()
            && base
                .velocity
                .iter()
                .chain(acceleration.iter())
                .all(|x| x.is_finite());
        if !finite {
            return Err(DynamicsError::InvalidParameter {
                what: "base motion".to_string(),
                message: "the base pose, velocity and acceleration must be finite".to_string(),
            });
        }
        self.base_motion = Some(BaseMotion {
            pose: base.pose,
            velocity: base.velocity,
            acceleration: *acceleration,
        });
        Ok(())
    }

    /// Back to a base welded to the world.
    pub fn clear_base_motion(&mut self) {
        self.base_motion = None;
    }

    /// Makes the floating base free-flying (theory note §7.1): from the next step on, its required
    /// velocity follows `trajectory` (`^{B_0}V_r = V_d + λ e` with the pose error on SE(3), see
    /// `controller::free_flying`), its parameters (the root link's, from the controller's model, with
    /// the settings' bound rule) are adapted like any body's, and the step computes a base wrench
    /// command, [`VdcController::base_wrench`]. Each step then needs the base's measured motion
    /// ([`VdcController::set_base_motion`]; its acceleration is not used: `d/dt V_r` is analytic).
    pub fn set_free_flying(
        &mut self,
        trajectory: Box<dyn crate::trajectory::BaseTrajectory>,
        gains: BaseGains,
    ) -> Result<(), DynamicsError> {
        let base = FreeFlyingBase::new(
            &self.robot,
            &self.layout,
            &self.settings.bounds,
            trajectory,
            gains,
        )?;
        self.free_flying = Some(Box::new(base));
        Ok(())
    }

    /// The wrench command of a free-flying base from the last step (base frame, about its origin):
    /// `^{B_0}F_r`, to be held on the base until the next step. `None` unless free-flying.
    pub fn base_wrench(&self) -> Option<SpatialVector> {
        self.free_flying.as_ref().map(|f| f.snapshot.wrench)
    }

    /// A free-flying base's desired pose, pose errors, required motion and wrench of the last step.
    pub fn base_control(&self) -> Option<&BaseControlSnapshot> {
        self.free_flying.as_ref().map(|f| &f.snapshot)
    }

    /// A free-flying base's estimates (with bounds and gains), in the parameterization's order.
    pub fn base_parameters(&self) -> Option<&ProjectedEstimates> {
        self.free_flying.as_ref().map(|f| &f.estimates)
    }

    /// A free-flying base's estimates when [`VdcController::set_free_flying`] made it free-flying: where
    /// its adaptation started, in the parameterization's order.
    pub fn base_initial_parameters(&self) -> Option<&[f64]> {
        self.free_flying.as_ref().map(|f| f.initial.as_slice())
    }

    /// A free-flying base's nominal parameters (the controller model's root link).
    pub fn base_nominal_parameters(&self) -> Option<&[f64]> {
        self.free_flying.as_ref().map(|f| f.nominal.as_slice())
    }

    /// The base acceleration a free-floating base's children's `d/dt V_r` carry (the estimate given to
    /// [`VdcController::set_base_motion`]); `None` for a fixed or a free-flying base, whose `d/dt V_r` is
    /// exact.
    pub fn base_acceleration_estimate(&self) -> Option<SpatialVector> {
        match (&self.base_motion, &self.free_flying) {
            (Some(m), None) => Some(m.acceleration),
            _ => None,
        }
    }

    /// A free-flying base's gains.
    pub fn base_gains(&self) -> Option<&BaseGains> {
        self.free_flying.as_ref().map(|f| &f.gains)
    }

    /// The controller's robot model.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &ControllerSettings {
        &self.settings
    }

    /// Current estimates with bounds and gains, laid out as [`VdcController::layout`] says: every driven
    /// body's parameters, then every joint's actuator parameters (`I_m`, `k_c` (, `b`)).
    pub fn parameters(&self) -> &ProjectedEstimates {
        &self.parameters
    }

    /// Sets the adaptation gain ρ of one parameter (index as in [`VdcController::parameters`]), e.g. to adapt
    /// a body's mass faster than its products of inertia. ρ must be finite and non-negative (0 freezes it).
    pub fn set_adaptation_gain(&mut self, index: usize, rho: f64) -> Result<(), DynamicsError> {
        if !(rho.is_finite() && rho >= 0.0) {
            return Err(DynamicsError::InvalidParameter {
                what: format!("adaptation gain of parameter {index}"),
                message: format!("{rho} must be finite and non-negative"),
            });
        }
        let len = self.parameters.len();
        let slot =
            self.parameters
                .rho
                .get_mut(index)
                .ok_or_else(|| DynamicsError::InvalidParameter {
                    what: format!("adaptation gain of parameter {index}"),
                    message: format!("the controller has {len} parameters"),
                })?;
        *slot = rho;
        Ok(())
    }

    /// The nominal value of every parameter (the controller model's own), in the order of
    /// [`VdcController::parameters`].
    pub fn nominal_parameters(&self) -> &[f64] {
        &self.nominal
    }

    /// Where each parameter sits in [`VdcController::parameters`] and [`VdcController::nominal_parameters`].
    pub fn layout(&self) -> &ParameterLayout {
        &self.layout
    }

    /// The adaptation signal of the last step, in [`VdcController::layout`]'s order: `s = Yᵀ (V_r - V)` of
    /// every body and `Y_aᵀ e_q` of every actuator, at the measured state of that step. The next step's
    /// P-function update holds it over the period between them, `θ̂ ← P(θ̂ + ρ s Δt)`. A controller that
    /// does not adapt computes no signal: it stays zero.
    pub fn adaptation_signal(&self) -> &[f64] {
        &self.s
    }

    /// A free-flying base's adaptation signal of the last step, in its parameterization's order (`None`
    /// unless [`VdcController::set_free_flying`] made it free-flying).
    pub fn base_adaptation_signal(&self) -> Option<&[f64]> {
        self.free_flying.as_deref().map(|f| f.signals.as_slice())
    }

    /// What the last step computed.
    pub fn snapshot(&self) -> &ControlSnapshot {
        &self.snapshot
    }

    /// The desired state of every joint at time `t`, written into `out`.
    pub fn desired_at(&self, t: f64, out: &mut [DesiredState]) {
        for (o, trajectory) in out.iter_mut().zip(&self.trajectories) {
            *o = trajectory.evaluate(t);
        }
    }

    /// One control step from the measured `(t, q, q̇)`: writes the joint efforts into `tau`.
    ///
    /// The adaptation integrates over the time since the previous step, so steps must come in increasing
    /// time. A non-finite measurement or desired value is an error, never a non-finite torque.
    ///
    /// The stages, in order: the P-function update over the period since the last step, the required
    /// joint rates `q̇_r`, `q̈_r` (trajectories, then tasks), the forward pass with every body's required
    /// net force and the backward pass to the joints, then the joint law.
    pub fn step(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.check_measurement(t, q, qd, tau)?;
        self.adapt(t);
        self.required_rates(t, q, qd)?;
        self.required_forces(t, q, qd)?;
        self.joint_law(qd, tau)
    }

    /// Refuses a non-finite time or measurement and an output of the wrong length.
    fn check_measurement(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Result<(), DynamicsError> {
        if !t.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                what: "time".to_string(),
                message: format!("{t} is not finite"),
            });
        }
        check_joint_values(&self.robot, "q", q)?;
        check_joint_values(&self.robot, "qd", qd)?;
        let n = self.robot.dof();
        if tau.len() != n {
            return Err(DynamicsError::WrongLength {
                what: "tau",
                expected: n,
                found: tau.len(),
            });
        }
        Ok(())
    }

    /// The P-function update for the interval since the last step, driven by that step's `s`:
    /// `θ̂ ← P(θ̂ + ρ s Δt)`.
    fn adapt(&mut self, t: f64) {
        if let Some(last) = self.last_time
            && self.settings.adaptive
        {
            let dt = t - last;
            if dt > 0.0 {
                self.parameters.update(&self.s, dt);
                if let Some(base) = self.free_flying.as_deref_mut() {
                    base.estimates.update(&base.signals, dt);
                }
            }
        }
        self.last_time = Some(t);
    }

    /// `q̇_r = q̇_d + λ (q_d − q)` and `q̈_r = q̈_d + λ (q̇_d − q̇)` of every joint from its trajectory, then
    /// those of the task-driven joints from each frame's required twist.
    fn required_rates(&mut self, t: f64, q: &[f64], qd: &[f64]) -> Result<(), DynamicsError> {
        let model = self.robot.model();
        let snap = &mut self.snapshot;
        snap.time = t;
        for (j, trajectory) in self.trajectories.iter().enumerate() {
            let d = trajectory.evaluate(t);
            // The first non-finite one of the three, by name, so that the message says which it is.
            let values = [
                ("desired position", d.position),
                ("desired velocity", d.velocity),
                ("desired acceleration", d.acceleration),
            ];
            if let Some(&(what, value)) = values.iter().find(|(_, x)| !x.is_finite()) {
                return Err(DynamicsError::NonFinite {
                    what,
                    joint: model.joints()[j].name.clone(),
                    value,
                });
            }
            let lambda = self.settings.gains[j].lambda;
            snap.desired[j] = d;
            snap.qd_r[j] = d.velocity + lambda * (d.position - q[j]);
            snap.qdd_r[j] = d.acceleration + lambda * (d.velocity - qd[j]);
        }
        // Task-driven joints: q̇_r and its exact derivative from each frame's required twist.
        if !self.tasks.tasks.is_empty() && self.base_motion.is_some() {
            return Err(DynamicsError::InvalidParameter {
                what: "tasks".to_string(),
                message: "tasks in space need a base welded to the world".to_string(),
            });
        }
        let outputs = JointOutputs {
            q,
            qd_r: &mut snap.qd_r,
            qdd_r: &mut snap.qdd_r,
            desired: &mut snap.desired,
        };
        self.tasks.step(model, t, qd, outputs)
    }

    /// The forward pass — placements, measured `V`, required `V_r` and `d/dt V_r`, each body's required net
    /// force and its adaptation signal — and the backward pass of the required forces to the joints; a
    /// free-flying base's wrench command.
    fn required_forces(&mut self, t: f64, q: &[f64], qd: &[f64]) -> Result<(), DynamicsError> {
        let root = self.required_root(t)?;
        let model = self.robot.model();
        let snap = &mut self.snapshot;
        // Known external wrenches (a measured contact force, a payload the controller is told about): the
        // environment is a driven subsystem at a cut of the body, and the driven cut of the body has to
        // supply that much less — they enter between the two passes.
        let known = if self.known_loads.is_empty() {
            None
        } else {
            self.known_wrenches.set_loads(model, q, &self.known_loads)?;
            Some(self.known_wrenches.wrenches())
        };
        // The forward pass: placements, measured V, required V_r and d/dt V_r, and each body's required
        // net force F*_r = Y θ̂ + K (V_r - V) - F_known with its adaptation signal s = Yᵀ (V_r - V).
        let layout = self.layout;
        let theta = &self.parameters.estimate;
        let base = self.free_flying.as_deref_mut().map(|b| BaseBlock {
            k: &b.gains.k_body,
            estimate: &b.estimates.estimate,
            signals: &mut b.signals,
        });
        let rates = JointRates {
            q,
            qd,
            qd_r: &snap.qd_r,
            qdd_r: &snap.qdd_r,
        };
        let mut motion = BodyMotion {
            placements: &mut snap.placements,
            velocities_r: &mut snap.velocities_r,
            accelerations_r: &mut snap.accelerations_r,
            velocities: Some(&mut snap.velocities),
        };
        let mut required = RequiredForces {
            gains: &self.settings.gains,
            layout,
            estimates: theta,
            signals: &mut self.s,
            adaptive: self.settings.adaptive,
            known,
            forces_r: &mut snap.forces_r,
            base,
        };
        forward_pass(model, &root, rates, &mut motion, &mut required);
        // The backward pass: required cut forces F_r and the joints' share τ_ar = Sᵀ F_r.
        back_propagate_forces(
            model,
            &snap.placements,
            &mut snap.forces_r,
            &mut snap.tau_ar,
        );
        // A free-flying base's wrench command: its own F*_r with every child's required force carried
        // to it, ^{B_0}F_r = F*_r0 + Σ ^{B_0}U_c F_rc.
        if let Some(base) = self.free_flying.as_deref_mut() {
            base.snapshot.wrench = snap.forces_r[0];
            if let Some(bad) = snap.forces_r[0].iter().find(|x| !x.is_finite()) {
                return Err(DynamicsError::NonFinite {
                    what: "computed base wrench",
                    joint: "(free-flying base)".to_string(),
                    value: *bad,
                });
            }
        }

        Ok(())
    }

    /// The root's required motion, gravity folded in: at rest for a fixed base, the measured motion for a
    /// free-floating one, from the pose error for a free-flying one (whose measurement must be set).
    fn required_root(&mut self, t: f64) -> Result<Root, DynamicsError> {
        match (&self.base_motion, self.free_flying.as_deref_mut()) {
            (Some(m), Some(base)) => {
                let up = -(m.pose.rotation.transpose() * self.robot.gravity());
                base.required_root(t, &m.pose, &m.velocity, &up)
            }
            (None, Some(_)) => Err(DynamicsError::InvalidParameter {
                what: "free-flying base".to_string(),
                message: "its measured pose and velocity must be set before every step".to_string(),
            }),
            (motion, None) => Ok(root_motion(&self.robot, motion)),
        }
    }

    /// The joint (actuator) law `τ = Y_a θ̂_a + k_a (q̇_r − q̇) + Sᵀ F_r` and its adaptation signal
    /// `Y_aᵀ (q̇_r − q̇)`; a non-finite torque is an error naming its joint.
    fn joint_law(&mut self, qd: &[f64], tau: &mut [f64]) -> Result<(), DynamicsError> {
        let model = self.robot.model();
        let n = self.robot.dof();
        let layout = self.layout;
        let theta = &self.parameters.estimate;
        let snap = &mut self.snapshot;
        // Joint (actuator) control and its adaptation signal.
        let adaptive = self.settings.adaptive;
        for j in 0..n {
            let error = snap.qd_r[j] - qd[j];
            let mut regressor = [0.0; 3];
            regressor[0] = snap.qdd_r[j];
            regressor[1] = coulomb_shape(snap.qd_r[j], self.settings.coulomb_smoothing);
            regressor[2] = snap.qd_r[j];
            let mut feedforward = 0.0;
            for (c, i) in layout.actuator(j).enumerate() {
                feedforward += regressor[c] * theta[i];
                if adaptive {
                    self.s[i] = regressor[c] * error;
                }
            }
            tau[j] = feedforward + self.settings.gains[j].k_joint * error + snap.tau_ar[j];
        }
        snap.tau.copy_from_slice(tau);
        if !all_finite(tau)
            && let Some(j) = tau.iter().position(|x| !x.is_finite())
        {
            return Err(DynamicsError::NonFinite {
                what: "computed torque",
                joint: model.joints()[j].name.clone(),
                value: tau[j],
            });
        }
        Ok(())
    }
}

/// Frames that follow poses in space.
impl VdcController {
    /// Adds a task: from now on the joints of the chain from the root to the task's frame take their
    /// required motion from the frame's required twist ([`crate::task_space`]), and their joint
    /// trajectories are not used. `q0` (model order) is the configuration the run starts from, where a
    /// relative trajectory is anchored and which the posture term rests at. A joint may belong to one
    /// task only; a floating base is refused at the first step.
    ///
    /// ```
    /// use vdc_dynamics::task_space::{Task, TaskSettings};
    /// use vdc_dynamics::trajectory::{ConstantTrajectory, JointTrajectory, PoseTrajectory};
    /// use vdc_dynamics::{ControllerSettings, JointGains, Robot, VdcController};
    /// use vdc_graph::{Inertial, JointSpec, RobotBuilder};
    ///
    /// let rod = Inertial::solid_box(1.0, [0.25, 0.0, 0.0], [0.5, 0.05, 0.05]);
    /// let model = RobotBuilder::new("planar")
    ///     .link("base")
    ///     .body("upper", rod)
    ///     .body("fore", rod)
    ///     .revolute("shoulder", "base", "upper", JointSpec::new())
    ///     .revolute("elbow", "upper", "fore", JointSpec::new().xyz([0.5, 0.0, 0.0]))
    ///     .frame("tool", "fore", JointSpec::new().xyz([0.5, 0.0, 0.0]))
    ///     .build()?;
    /// let robot = Robot::new(model);
    /// let hold: Vec<Box<dyn JointTrajectory>> =
    ///     vec![Box::new(ConstantTrajectory(0.0)), Box::new(ConstantTrajectory(0.0))];
    /// let settings = ControllerSettings::uniform(2, JointGains::default());
    /// let mut controller = VdcController::new(robot.clone(), settings, hold)?;
    /// // The tool's position only (two joints, two useful rows), 0.1 m along y from where it starts.
    /// let up = PoseTrajectory::from_formulas(["0", "0.1", "0"], None)?.relative(true);
    /// let task_settings = TaskSettings { orientation: false, ..TaskSettings::default() };
    /// let q0 = [0.3, 0.6];
    /// let task = Task::new(robot.model(), "tool", "tool", Box::new(up), task_settings)?;
    /// controller.add_task(task, &q0)?;
    /// let mut tau = [0.0; 2];
    /// controller.step(0.0, &q0, &[0.0; 2], &mut tau)?;
    /// let status = controller.tasks()[0].status();
    /// assert!((status.position_error.y - 0.1).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn add_task(&mut self, task: Task, q0: &[f64]) -> Result<(), DynamicsError> {
        check_joint_values(&self.robot, "q0", q0)?;
        self.tasks.add(self.robot.model(), task, q0)
    }

    /// The tasks, in the order they were added.
    pub fn tasks(&self) -> &[Task] {
        &self.tasks.tasks
    }
}

/// Wrenches the controller is told about.
impl VdcController {
    /// Tells the controller about a wrench the environment applies to the robot — a measured contact
    /// force, a payload it should carry — from now on. Its back-propagation then takes the wrench off the
    /// required cut forces (the environment becomes a driven subsystem at a cut of the body, theory note
    /// §3.3), so the joints no longer fight it through feedback alone. A load in world axes is mapped with
    /// the measured configuration at every step.
    ///
    /// ```
    /// use vdc_dynamics::trajectory::{ConstantTrajectory, JointTrajectory};
    /// use vdc_dynamics::{ControllerSettings, ExternalLoad, JointGains, Robot, VdcController};
    /// use vdc_graph::{Inertial, JointSpec, RobotBuilder};
    ///
    /// let model = RobotBuilder::new("arm")
    ///     .link("base")
    ///     .body("link", Inertial::solid_box(1.0, [0.25, 0.0, 0.0], [0.5, 0.05, 0.05]))
    ///     .revolute("shoulder", "base", "link", JointSpec::new().axis([0.0, 1.0, 0.0]))
    ///     .frame("tool", "link", JointSpec::new().xyz([0.5, 0.0, 0.0]))
    ///     .build()?;
    /// let robot = Robot::new(model);
    /// let hold: Vec<(&str, Box<dyn JointTrajectory>)> = vec![("shoulder", Box::new(ConstantTrajectory(0.0)))];
    /// let settings = ControllerSettings::uniform(1, JointGains::default());
    /// let mut controller = VdcController::with_named_trajectories(robot.clone(), settings, hold)?;
    /// let mut tau = [0.0];
    /// controller.step(0.0, &[0.0], &[0.0], &mut tau)?;
    /// let bare = tau[0];
    /// // A 2 kg payload's weight at the tool, 0.5 m out: 2·9.81·0.5 N·m more to hold.
    /// let payload = ExternalLoad::weight(robot.model(), "tool", 2.0, [0.0; 3], [0.0, 0.0, -9.81])?;
    /// controller.add_known_load(payload)?;
    /// controller.step(0.001, &[0.0], &[0.0], &mut tau)?;
    /// assert!((tau[0] - bare + 2.0 * 9.81 * 0.5).abs() < 1e-9);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn add_known_load(&mut self, load: ExternalLoad) -> Result<(), DynamicsError> {
        load.check(self.robot.model())?;
        self.known_loads.push(load);
        Ok(())
    }

    /// Forgets every known load.
    pub fn clear_known_loads(&mut self) {
        self.known_loads.clear();
    }

    /// The loads the controller is told about.
    pub fn known_loads(&self) -> &[ExternalLoad] {
        &self.known_loads
    }
}

/// Every body's required net force `F*_r = Y θ̂ + K (V_r - V) - F_known` and its adaptation signal
/// `s = Yᵀ (V_r - V)`, formed as soon as the forward pass knows the body's motion. The root is adapted
/// only when it is a free-flying base; otherwise its required net force is only the known wrench on it.
struct RequiredForces<'a> {
    gains: &'a [JointGains],
    layout: ParameterLayout,
    /// Every parameter's estimate.
    estimates: &'a [f64],
    /// Every parameter's signal, in the same order (written only when the controller adapts).
    signals: &'a mut [f64],
    adaptive: bool,
    known: Option<&'a [SpatialVector]>,
    forces_r: &'a mut [SpatialVector],
    /// A free-flying base's gains, estimates and signals.
    base: Option<BaseBlock<'a>>,
}

/// The root's block of [`RequiredForces`] when the base is free-flying.
struct BaseBlock<'a> {
    k: &'a [f64; 6],
    estimate: &'a [f64],
    signals: &'a mut [f64],
}

/// The root's motion with gravity folded in (`[R^T(-g); 0]` added). A fixed base: `V = V_r = 0`,
/// `d/dt V_r = [-g; 0]`. A free-floating base (theory note §7.1): its required velocity is its measured
/// one, `^{B_0}V_r = ^{B_0}V`, so the root cut carries no virtual power, and `d/dt ^{B_0}V_r` is the
/// measured acceleration.
fn root_motion(robot: &Robot, base: &Option<BaseMotion>) -> Root {
    match base {
        None => Root::fixed(spatial(&(-robot.gravity()), &Vector3::zeros())),
        Some(m) => {
            let up = -(m.pose.rotation.transpose() * robot.gravity());
            Root {
                velocity: m.velocity,
                velocity_r: m.velocity,
                acceleration: m.acceleration + spatial(&up, &Vector3::zeros()),
            }
        }
    }
}

/// `Y θ̂ + K (V_r - V)` of one body, writing its signal `s = Yᵀ (V_r - V)` when it is adapted (`s` is
/// `None` otherwise: a fixed estimate needs no signal, and leaving it out saves 40 % of the product).
#[inline(always)]
fn body_force(
    parameterization: Parameterization,
    k: &[f64; 6],
    estimate: &[f64],
    s: Option<&mut [f64]>,
    motion: [&SpatialVector; 3],
) -> SpatialVector {
    let [v, v_r, a_r] = motion;
    let error = v_r - v;
    let damping = SpatialVector::new(
        k[0] * error[0],
        k[1] * error[1],
        k[2] * error[2],
        k[3] * error[3],
        k[4] * error[4],
        k[5] * error[5],
    );
    let model_force = match (parameterization, s) {
        (Parameterization::Zhu13, Some(s)) => {
            zhu_force_and_signal(&angular(v), v_r, a_r, estimate, &error, s)
        }
        (Parameterization::Zhu13, None) => zhu_force(&angular(v), v_r, a_r, estimate),
        (Parameterization::Physical10, Some(s)) => {
            physical_force_and_signal(v, v_r, a_r, estimate, &error, s)
        }
        (Parameterization::Physical10, None) => physical_force(v, v_r, a_r, estimate),
    };
    model_force + damping
}

impl BodyVisitor for RequiredForces<'_> {
    #[inline(always)]
    fn visit(&mut self, b: usize, v: &SpatialVector, v_r: &SpatialVector, a_r: &SpatialVector) {
        let parameterization = self.layout.parameterization();
        let mut force = SpatialVector::zeros();
        if b > 0 {
            let range = self.layout.body(b - 1);
            let estimate = &self.estimates[range.clone()];
            let s = self.adaptive.then(|| &mut self.signals[range]);
            let k = &self.gains[b - 1].k_body;
            force = body_force(parameterization, k, estimate, s, [v, v_r, a_r]);
        } else if let Some(base) = self.base.as_mut() {
            let s = self.adaptive.then_some(&mut *base.signals);
            force = body_force(parameterization, base.k, base.estimate, s, [v, v_r, a_r]);
        }
        if let Some(known) = self.known {
            force -= known[b];
        }
        self.forces_r[b] = force;
    }
}

/// Refuses settings the controller cannot run with: gains and a trajectory per joint, gains finite and
/// non-negative with λ positive, valid bounds, a finite non-negative Coulomb smoothing, one adaptation
/// gain per parameter.
fn check_settings(
    robot: &Robot,
    settings: &ControllerSettings,
    layout: &ParameterLayout,
    trajectories: usize,
) -> Result<(), DynamicsError> {
    let n = robot.dof();
    for (what, found) in [
        ("controller gains", settings.gains.len()),
        ("trajectories", trajectories),
    ] {
        if found != n {
            return Err(DynamicsError::WrongLength {
                what,
                expected: n,
                found,
            });
        }
    }
    settings.bounds.validate()?;
    for (gains, joint) in settings.gains.iter().zip(robot.model().joints()) {
        let scalars = [gains.lambda, gains.k_joint, gains.rho_body, gains.rho_joint];
        let ok = scalars
            .iter()
            .chain(&gains.k_body)
            .all(|x| x.is_finite() && *x >= 0.0);
        if !ok || gains.lambda <= 0.0 {
            return Err(DynamicsError::InvalidParameter {
                what: format!("gains of joint '{}'", joint.name),
                message: format!(
                    "{gains:?}: every gain must be finite and non-negative, and lambda positive"
                ),
            });
        }
    }
    if !(settings.coulomb_smoothing.is_finite() && settings.coulomb_smoothing >= 0.0) {
        return Err(DynamicsError::InvalidParameter {
            what: "coulomb_smoothing".to_string(),
            message: "must be finite and non-negative".to_string(),
        });
    }
    let Some(rho) = &settings.adaptation_gains else {
        return Ok(());
    };
    let total = layout.len();
    if rho.len() != total {
        let (p, a) = (layout.per_body(), layout.per_joint());
        return Err(DynamicsError::InvalidParameter {
            what: "adaptation_gains".to_string(),
            message: format!(
                "needs one gain per parameter ({total} for {n} joints with {p} body and {a} actuator parameters each), got {}",
                rho.len()
            ),
        });
    }
    if let Some(bad) = rho.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
        return Err(DynamicsError::InvalidParameter {
            what: "adaptation_gains".to_string(),
            message: format!("{bad} must be finite and non-negative"),
        });
    }
    Ok(())
}

/// The initial estimates, bounds and adaptation gains of every parameter from its `nominal` value:
/// the bound rule about each value, with absolute margins for values near zero, and actuator
/// parameters never below 0.
fn initial_estimates(
    settings: &ControllerSettings,
    layout: &ParameterLayout,
    nominal: &[f64],
) -> ProjectedEstimates {
    let mut parameters = ProjectedEstimates::with_capacity(layout.len());
    for (j, gains) in settings.gains.iter().enumerate() {
        let body = layout.body(j);
        let margins = parameter_margins(&nominal[body.clone()], layout);
        for (i, margin) in body.zip(margins) {
            let (initial, lo, hi) = settings.bounds.apply(nominal[i], margin);
            parameters.push(initial, lo, hi, rho_of(settings, i, gains.rho_body));
        }
    }
    for (j, gains) in settings.gains.iter().enumerate() {
        for i in layout.actuator(j) {
            let value = nominal[i];
            // Actuator parameters are physically non-negative: never let the estimate go below 0.
            let (initial, lo, hi) = settings.bounds.apply(value, 1e-3 * value.abs().max(1e-3));
            parameters.push(
                initial,
                lo.max(0.0),
                hi,
                rho_of(settings, i, gains.rho_joint),
            );
        }
    }
    parameters
}

/// The adaptation gain of parameter `index`: the per-parameter one when the settings have them, else the
/// joint's `uniform` ρ.
fn rho_of(settings: &ControllerSettings, index: usize, uniform: f64) -> f64 {
    settings
        .adaptation_gains
        .as_ref()
        .map_or(uniform, |rho| rho[index])
}

/// Absolute half-widths for the parameters of one body block `theta` whose nominal value is (nearly) zero,
/// per unit group: mass (kg), first moments (kg·m), second moments (kg·m²). A tenth of the largest
/// magnitude in the group, or 1e-3 of the unit when the whole group is zero (a massless body).
fn parameter_margins(theta: &[f64], layout: &ParameterLayout) -> Vec<f64> {
    let groups = [
        layout.mass(0)..layout.mass(0) + 1,
        layout.first_moment(0),
        layout.inertia(0),
    ];
    let mut margins = vec![0.0; theta.len()];
    for g in groups {
        let largest = theta[g.clone()].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let margin = if largest > 0.0 { 0.1 * largest } else { 1e-3 };
        margins[g].fill(margin);
    }
    margins
}
