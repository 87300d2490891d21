//! The closed loop: the controller runs at its own rate on the plant's measured `(q, q̇)`, its torque is held
//! over the control period (zero-order hold) while the plant integrates in RK4 substeps; tracking
//! statistics and, optionally, the stability certificate are accumulated along the way.

mod base;

pub use base::{BaseStatistics, PoseTracking};

use crate::controller::VdcController;
use crate::error::DynamicsError;
use crate::plant::Plant;
use crate::power::{StabilityMonitor, StabilityReport};
use crate::trajectory::DesiredState;
use vdc_graph::spatial::SpatialVector;

/// Timing of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationSettings {
    /// Simulated duration, s.
    pub duration: f64,
    /// Control rate, Hz.
    pub control_rate: f64,
    /// RK4 steps of the plant per control period.
    pub plant_substeps: usize,
    /// Compute the stability certificate (one extra forward and inverse dynamics per control step).
    pub certify: bool,
}

/// 10 s at a 1 kHz control rate, 2 RK4 steps of the plant per control period, certificate on.
impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            duration: 10.0,
            control_rate: 1000.0,
            plant_substeps: 2,
            certify: true,
        }
    }
}

impl SimulationSettings {
    /// Checks that the durations and rates make sense.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let bad = |what: &str, message: String| {
            Err(DynamicsError::InvalidParameter {
                what: what.to_string(),
                message,
            })
        };
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return bad(
                "duration",
                format!("{} s must be positive and finite", self.duration),
            );
        }
        if !(self.control_rate.is_finite() && self.control_rate > 0.0) {
            return bad(
                "control_rate",
                format!("{} Hz must be positive and finite", self.control_rate),
            );
        }
        if self.plant_substeps == 0 {
            return bad("plant_substeps", "must be at least 1".to_string());
        }
        if self.duration * self.control_rate > 1e9 {
            return bad(
                "duration",
                "duration × control_rate exceeds 1e9 control steps".to_string(),
            );
        }
        Ok(())
    }

    /// Number of control periods (the run has one more control step, at `t = duration`).
    pub fn periods(&self) -> usize {
        (self.duration * self.control_rate).round().max(1.0) as usize
    }
}

/// Tracking statistics of one joint.
///
/// Default: every statistic 0 (a joint not yet observed).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointStatistics {
    /// Root mean square of `q_d - q` over the run (rad or m).
    pub rms_error: f64,
    /// Largest `|q_d - q|`.
    pub max_abs_error: f64,
    /// Largest `|q_d - q|` over the second half of the run.
    pub max_abs_error_tail: f64,
    /// Largest `|τ|` (N·m or N).
    pub max_abs_torque: f64,
}

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationSummary {
    /// Control steps taken.
    pub steps: usize,
    /// Per joint, in model order.
    pub joints: Vec<JointStatistics>,
    /// The stability certificate, if requested.
    pub stability: Option<StabilityReport>,
    /// The base's drift, turn and momentum, for a floating base.
    pub base: Option<BaseStatistics>,
}

/// One control step as the observer sees it.
#[derive(Debug)]
pub struct StepRecord<'a> {
    /// Step index.
    pub step: usize,
    /// Time, s.
    pub time: f64,
    /// Measured positions.
    pub q: &'a [f64],
    /// Measured velocities.
    pub qd: &'a [f64],
    /// Desired states.
    pub desired: &'a [DesiredState],
    /// Applied efforts.
    pub tau: &'a [f64],
    /// The controller (estimates, snapshot).
    pub controller: &'a VdcController,
    /// `ν_total` at this step, when certifying.
    pub nu_total: Option<f64>,
    /// The floating base's measured pose and velocity (`None` for a fixed base).
    pub base: Option<crate::floating::BaseState>,
}

/// A closed-loop run advanced one control period at a time: the same loop as [`simulate`], for callers
/// that interleave the simulation with their own work (a real-time loop, a test, a benchmark).
///
/// Every buffer is allocated by [`Simulator::new`]; [`Simulator::step_period`] allocates nothing.
///
/// ```
/// use vdc_dynamics::trajectory::ConstantTrajectory;
/// use vdc_dynamics::{
///     ControllerSettings, JointGains, JointTrajectory, Plant, Robot, SimulationSettings, Simulator,
///     VdcController,
/// };
///
/// let urdf = r#"<robot name="pendulum">
///   <link name="base"/>
///   <link name="rod"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
///     <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial></link>
///   <joint name="hinge" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 1 0"/></joint>
/// </robot>"#;
/// let robot = Robot::new(vdc_graph::Model::from_urdf_str(urdf, "<string>")?);
/// let trajectories: Vec<Box<dyn JointTrajectory>> = vec![Box::new(ConstantTrajectory(0.3))];
/// let settings = ControllerSettings::uniform(1, JointGains::default());
/// let mut controller = VdcController::new(robot.clone(), settings, trajectories)?;
/// let mut plant = Plant::new(robot, &[0.0], &[0.0])?;
/// let timing = SimulationSettings { duration: 1.0, ..SimulationSettings::default() };
/// let mut simulator = Simulator::new(&mut plant, &mut controller, &timing)?;
/// while simulator.step_period(&mut |_| {})? {}
/// let summary = simulator.finish();
/// assert_eq!(summary.steps, 1001);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct Simulator<'a> {
    plant: &'a mut Plant,
    controller: &'a mut VdcController,
    settings: SimulationSettings,
    periods: usize,
    dt: f64,
    tail_start: f64,
    step: usize,
    tau: Vec<f64>,
    /// The torque held over the period that ends at the current step (the previous step's).
    held: Vec<f64>,
    qdd: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    stats: Vec<JointStatistics>,
    squared: Vec<f64>,
    monitor: Option<StabilityMonitor>,
    base: Option<BaseStatistics>,
    /// The filtered base acceleration the controller is given.
    base_acceleration: SpatialVector,
}

/// Weight `α` of each new reading in the base acceleration the controller is given,
/// `â_k = â_{k-1} + α (a_k - â_{k-1})`. The reading `a_k` (an IMU's, at the sampling instant under the
/// torque still held) depends on the torque computed from `â_{k-1}`: the controller's feedforward of the
/// base's acceleration reacts on the base with a gain `L` of the arms' inertia over the base's (about 10
/// about the paper's base z axis). Unfiltered (`α = 1`), the error grows by `-L` every period and the run
/// diverges within ten periods; filtered, it shrinks by `1 - α (1 + L)` every period, so any
/// `L < 2/α - 1 = 39` is stable and `â` settles on the self-consistent acceleration within a few periods.
pub const BASE_ACCELERATION_FILTER: f64 = 0.05;

impl<'a> Simulator<'a> {
    /// Prepares a run from the plant's current state; checks the settings and that the controller and
    /// the plant have the same joints.
    pub fn new(
        plant: &'a mut Plant,
        controller: &'a mut VdcController,
        settings: &SimulationSettings,
    ) -> Result<Simulator<'a>, DynamicsError> {
        settings.validate()?;
        let n = plant.robot().dof();
        if controller.robot().dof() != n {
            return Err(DynamicsError::WrongLength {
                what: "controller joints",
                expected: n,
                found: controller.robot().dof(),
            });
        }
        let monitor = settings
            .certify
            .then(|| StabilityMonitor::new(controller, plant.robot()));
        let base = match (plant.base(), plant.momentum()) {
            (Some(state), Some(momentum)) => Some(BaseStatistics {
                tracking: controller.base_control().map(|_| PoseTracking::default()),
                ..BaseStatistics::start(&state, &momentum)
            }),
            _ => None,
        };
        if controller.base_control().is_some() && plant.base().is_none() {
            return Err(DynamicsError::InvalidParameter {
                what: "free-flying base".to_string(),
                message: "the controller flies the base, but the plant's base is fixed".to_string(),
            });
        }
        Ok(Simulator {
            base,
            base_acceleration: SpatialVector::zeros(),
            plant,
            controller,
            settings: *settings,
            periods: settings.periods(),
            dt: 1.0 / settings.control_rate,
            tail_start: 0.5 * settings.duration,
            step: 0,
            tau: vec![0.0; n],
            held: vec![0.0; n],
            qdd: vec![0.0; n],
            q: vec![0.0; n],
            qd: vec![0.0; n],
            stats: vec![JointStatistics::default(); n],
            squared: vec![0.0; n],
            monitor,
        })
    }

    /// Control steps taken so far.
    pub fn steps_taken(&self) -> usize {
        self.step
    }

    /// True once the control step at `t = duration` has been taken.
    pub fn is_finished(&self) -> bool {
        self.step > self.periods
    }

    /// The plant being simulated.
    pub fn plant(&self) -> &Plant {
        self.plant
    }

    /// The controller being simulated.
    pub fn controller(&self) -> &VdcController {
        self.controller
    }

    /// One control period: the control step on the measured state, the certificate if requested, the
    /// statistics, the observer, and the plant's integration over the period (except after the last
    /// step). Returns `false`, doing nothing, once the run is finished.
    pub fn step_period(
        &mut self,
        observer: &mut dyn FnMut(&StepRecord<'_>),
    ) -> Result<bool, DynamicsError> {
        if self.is_finished() {
            return Ok(false);
        }
        let step = self.step;
        let n = self.q.len();
        let t = step as f64 * self.dt;
        self.q.copy_from_slice(self.plant.q());
        self.qd.copy_from_slice(self.plant.qd());
        self.held.copy_from_slice(&self.tau);
        // A floating base is measured like the joints: pose, velocity and acceleration (see
        // `BASE_ACCELERATION_FILTER` for how the acceleration reading is filtered, and why; a
        // free-flying base does not use it, its d/dt V_r being analytic).
        let base = self.plant.base();
        if let Some(state) = &base {
            let reading = self.plant.base_acceleration();
            self.base_acceleration += BASE_ACCELERATION_FILTER * (reading - self.base_acceleration);
            self.controller
                .set_base_motion(state, &self.base_acceleration)?;
            if let (Some(stats), Some(momentum)) = (self.base.as_mut(), self.plant.momentum()) {
                stats.observe(state, &momentum);
            }
        }
        self.controller.step(t, &self.q, &self.qd, &mut self.tau)?;
        let wrench = self.controller.base_wrench();
        if let (Some(tracking), Some(control)) = (
            self.base.as_mut().and_then(|b| b.tracking.as_mut()),
            self.controller.base_control(),
        ) {
            let position = control.position_error.norm();
            tracking.observe(position, control.angle_error, t >= self.tail_start);
        }
        let nu_total = match self.monitor.as_mut() {
            Some(monitor) => {
                // The period that ends now, under the torque (and base wrench) it was held at; then the
                // new period's start under the new ones (the plant keeps them for its next integration).
                if step > 0 {
                    self.plant.accelerations(&self.held, &mut self.qdd)?;
                    let truth = self.plant.cut_forces(&self.qdd)?;
                    monitor.observe_end_of_period(self.controller, &truth, &self.held);
                }
                if let Some(w) = &wrench {
                    self.plant.set_base_wrench(w)?;
                }
                self.plant.accelerations(&self.tau, &mut self.qdd)?;
                let truth = self.plant.cut_forces(&self.qdd)?;
                Some(monitor.observe(self.controller, &truth))
            }
            None => {
                // A free-flying base's thrusters hold the new wrench over the period, like the torques.
                if let Some(w) = &wrench {
                    self.plant.set_base_wrench(w)?;
                }
                None
            }
        };
        let desired = &self.controller.snapshot().desired;
        for j in 0..n {
            let error = (desired[j].position - self.q[j]).abs();
            let s = &mut self.stats[j];
            self.squared[j] += error * error;
            s.max_abs_error = s.max_abs_error.max(error);
            if t >= self.tail_start {
                s.max_abs_error_tail = s.max_abs_error_tail.max(error);
            }
            s.max_abs_torque = s.max_abs_torque.max(self.tau[j].abs());
        }
        observer(&StepRecord {
            step,
            time: t,
            q: &self.q,
            qd: &self.qd,
            desired,
            tau: &self.tau,
            controller: self.controller,
            nu_total,
            base,
        });
        if step < self.periods
            && let Err(e) = self
                .plant
                .advance(&self.tau, self.dt, self.settings.plant_substeps)
        {
            return Err(self.diagnose(e));
        }
        self.step += 1;
        Ok(true)
    }

    /// Names the cause of a divergence: the velocity gains when they act faster than the sampled loop
    /// holds at the last measured configuration, else the plant's integration step (friction is
    /// integrated implicitly, so it is not a cause of its own).
    fn diagnose(&self, error: DynamicsError) -> DynamicsError {
        let DynamicsError::Diverged {
            time, what, joint, ..
        } = error
        else {
            return error;
        };
        let robot = self.controller.robot();
        let settings = self.controller.settings();
        let cause = match crate::gains::check_velocity_loop(robot, settings, &self.q) {
            Ok(check) if check.rate * self.dt > 1.0 => format!(
                "the gains: the velocity feedback acts at {:.0} 1/s, {:.2} times the control rate (the sampled loop diverges above 2), {}",
                check.rate,
                check.rate * self.dt,
                check.advice(robot, settings, self.settings.control_rate)
            ),
            Ok(check) => format!(
                "the step: the gains are inside the sampled-loop limit ({:.0} 1/s, {:.2} times the control rate) and friction is integrated implicitly, so the plant's RK4 step of {:.3e} s is too long for its dynamics: raise plant_substeps or control_rate",
                check.rate,
                check.rate * self.dt,
                self.dt / self.settings.plant_substeps as f64
            ),
            Err(e) => format!("the robot model at the last configuration: {e}"),
        };
        DynamicsError::Diverged {
            time,
            what,
            joint,
            cause,
        }
    }

    /// The summary of the steps taken so far.
    pub fn finish(self) -> SimulationSummary {
        let samples = self.step.max(1) as f64;
        let mut joints = self.stats;
        for (s, sq) in joints.iter_mut().zip(&self.squared) {
            s.rms_error = (sq / samples).sqrt();
        }
        SimulationSummary {
            steps: self.step,
            joints,
            stability: self.monitor.map(|m| m.report()),
            base: self.base,
        }
    }
}

/// Runs the closed loop from the plant's current state. `observer` sees every control step (logging,
/// progress); it must not be slow if the run should be.
pub fn simulate(
    plant: &mut Plant,
    controller: &mut VdcController,
    settings: &SimulationSettings,
    observer: &mut dyn FnMut(&StepRecord<'_>),
) -> Result<SimulationSummary, DynamicsError> {
    let mut simulator = Simulator::new(plant, controller, settings)?;
    while simulator.step_period(observer)? {}
    Ok(simulator.finish())
}
