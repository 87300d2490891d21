//! The workload of `vdc bench` and of the benches: the timed real-time operations on seeded random
//! states, and their timing.
//!
//! Every operation runs over a fixed set of seeded random states (positions uniform within the joint
//! limits, or in `[-π, π]` without limits; velocities and accelerations uniform in `[-1, 1]`, efforts in
//! `[-5, 5]`). One sample is the time of one batch (every state once) divided by the number of states;
//! the report gives the median and the 10th and 90th percentiles of the samples, in ns per call:
//!
//! - `inverse_dynamics`: joint efforts from `(q, q̇, q̈)`, gravity on;
//! - `forward_dynamics`: joint accelerations from `(q, q̇, τ)`, gravity on, rotor inertia 0.5 on every joint;
//! - `forward_dynamics_floating`: the same on a free-floating base (a random base pose and twist per state,
//!   no base wrench, no rotor inertia on the base): joint and base accelerations;
//! - `control_step_adaptive`: one VDC control step with Zhu's 13 parameters per body and the P-function
//!   update, desired trajectories given as formulas;
//! - `control_step_fixed`: the same step with the estimates frozen (non-adaptive VDC);
//! - `sim_period`: one simulator control period — the control step and the plant's integration over the
//!   period in the default number of RK4 substeps.
//!
//! With `--stages`, three parts of the non-adaptive step are timed alone on the same states, so that the
//! step's cost splits into its stages ([`Stages`]): `stage_trajectories` (every joint's desired position,
//! velocity and acceleration from its formula), `stage_required_motion` (the forward pass: placements,
//! `V`, `V_r` and `d/dt V_r` of every body) and `stage_back_propagation` (the backward pass of the required
//! forces to the joints, with the copy that restores its input).
//!
//! The largest sustainable control rate leaves a 50 % margin: the adaptive step's 90th percentile takes at
//! most half of the control period.

use std::hint::black_box;
use std::time::{Duration, Instant};

use vdc_dynamics::floating::{BaseState, FloatingWorkspace, floating_forward_dynamics};
use vdc_dynamics::trajectory::{DesiredState, ExpressionTrajectory};
use vdc_dynamics::{
    Actuator, ControllerSettings, DynamicsError, DynamicsWorkspace, JointTrajectory, Plant, Robot,
    SimulationSettings, VdcController, forward_dynamics, inverse_dynamics,
};
use vdc_graph::kinematics::{BodyMotion, JointRates, Root, forward_pass};
use vdc_graph::nalgebra::Vector3;
use vdc_graph::propagation::back_propagate_forces;
use vdc_graph::spatial::{SpatialVector, Transform, spatial};
use vdc_graph::{JointKind, Model, SplitMix64};

/// The operations `vdc bench` times, in report order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Operation {
    /// Inverse dynamics with gravity.
    InverseDynamics,
    /// Forward dynamics with gravity and rotor inertia 0.5.
    ForwardDynamics,
    /// The same on a free-floating base.
    ForwardDynamicsFloating,
    /// Adaptive control step (Zhu's 13 parameters, P-function update).
    ControlStepAdaptive,
    /// Non-adaptive control step.
    ControlStepFixed,
    /// One simulator control period: control step plus plant integration.
    SimPeriod,
    /// The control step's desired trajectories alone (a stage of the step).
    StageTrajectories,
    /// The control step's forward pass alone: placements, `V`, `V_r`, `d/dt V_r` (a stage of the step).
    StageRequiredMotion,
    /// The control step's backward pass alone (a stage of the step).
    StageBackPropagation,
}

impl Operation {
    /// Every operation, in report order.
    pub const ALL: [Operation; 6] = [
        Operation::InverseDynamics,
        Operation::ForwardDynamics,
        Operation::ForwardDynamicsFloating,
        Operation::ControlStepAdaptive,
        Operation::ControlStepFixed,
        Operation::SimPeriod,
    ];

    /// The stages of the control step that `vdc bench --stages` times alone.
    pub const STAGES: [Operation; 3] = [
        Operation::StageTrajectories,
        Operation::StageRequiredMotion,
        Operation::StageBackPropagation,
    ];

    /// The key of the operation in the JSON report.
    pub fn key(self) -> &'static str {
        match self {
            Operation::InverseDynamics => "inverse_dynamics",
            Operation::ForwardDynamics => "forward_dynamics",
            Operation::ForwardDynamicsFloating => "forward_dynamics_floating",
            Operation::ControlStepAdaptive => "control_step_adaptive",
            Operation::ControlStepFixed => "control_step_fixed",
            Operation::SimPeriod => "sim_period",
            Operation::StageTrajectories => "stage_trajectories",
            Operation::StageRequiredMotion => "stage_required_motion",
            Operation::StageBackPropagation => "stage_back_propagation",
        }
    }
}

/// Number of random states a batch cycles through.
pub const STATES: usize = 64;
/// Rotor inertia of every joint in the forward-dynamics and plant measurements.
pub const ARMATURE: f64 = 0.5;
/// Control period of the control-step and simulator measurements, s.
pub const CONTROL_PERIOD: f64 = 1e-3;

/// One random joint state.
#[derive(Debug, Clone)]
pub struct State {
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Accelerations.
    pub qdd: Vec<f64>,
    /// Efforts.
    pub tau: Vec<f64>,
}

/// Random states within the joint limits.
pub fn random_states(model: &Model, count: usize, seed: u64) -> Vec<State> {
    let mut rng = SplitMix64::new(seed);
    let n = model.dof();
    (0..count)
        .map(|_| {
            let q = model
                .joints()
                .iter()
                .map(|joint| {
                    let (lo, hi) = match joint.limits {
                        Some(l)
                            if joint.kind != JointKind::Continuous
                                && l.lower.is_finite()
                                && l.upper.is_finite()
                                && l.upper > l.lower =>
                        {
                            (l.lower, l.upper)
                        }
                        _ => (-std::f64::consts::PI, std::f64::consts::PI),
                    };
                    rng.uniform(lo, hi)
                })
                .collect();
            let mut draw = |scale: f64| -> Vec<f64> {
                (0..n).map(|_| scale * rng.uniform(-1.0, 1.0)).collect()
            };
            let qd = draw(1.0);
            let qdd = draw(1.0);
            let tau = draw(5.0);
            State { q, qd, qdd, tau }
        })
        .collect()
}

/// Random floating-base states: the base anywhere within 1 m of the origin, turned by a random rotation
/// vector of up to π, with a twist of linear and angular entries in `[-1, 1]`. Drawn from their own
/// generator (`seed` mixed), so that the joint states stay those of [`random_states`].
pub fn random_bases(count: usize, seed: u64) -> Vec<BaseState> {
    let mut rng = SplitMix64::new(seed ^ 0x9E37_79B9_7F4A_7C15);
    (0..count)
        .map(|_| {
            let mut draw = |scale: f64| scale * rng.uniform(-1.0, 1.0);
            let position = nalgebra::Vector3::new(draw(1.0), draw(1.0), draw(1.0));
            let axis_angle = nalgebra::Vector3::new(draw(1.0), draw(1.0), draw(1.0));
            let angle = std::f64::consts::PI * draw(1.0).abs();
            let rotation = nalgebra::Rotation3::new(axis_angle.normalize() * angle);
            let velocity = SpatialVector::from_fn(|_, _| draw(1.0));
            BaseState {
                pose: Transform::new(rotation.into_inner(), position),
                velocity,
            }
        })
        .collect()
}

/// Desired trajectories for the control measurements: a slow sinusoid about each random state's mean.
fn trajectories(states: &[State], n: usize) -> Vec<Box<dyn JointTrajectory>> {
    (0..n)
        .map(|j| {
            let mean = states.iter().map(|s| s.q[j]).sum::<f64>() / states.len() as f64;
            let text = format!(
                "{mean:.6} + 0.2 * sin({:.3} * t + {:.3})",
                0.5 + 0.1 * (j % 7) as f64,
                0.3 * j as f64
            );
            let trajectory = ExpressionTrajectory::parse(&text)
                .expect("generated trajectory formulas are well formed");
            Box::new(trajectory) as Box<dyn JointTrajectory>
        })
        .collect()
}

/// Everything the measured operations need, built once: robots, workspaces, controllers, the plant and
/// the random states. [`Workload::run`] performs one call of one operation.
#[derive(Debug)]
pub struct Workload {
    name: String,
    robot: Robot,
    fd_robot: Robot,
    ws: DynamicsWorkspace,
    fd_ws: DynamicsWorkspace,
    floating_ws: FloatingWorkspace,
    bases: Vec<BaseState>,
    base_acceleration: SpatialVector,
    adaptive: VdcController,
    fixed: VdcController,
    plant: Plant,
    simulated: VdcController,
    substeps: usize,
    times: [f64; 3],
    states: Vec<State>,
    desired: Vec<DesiredState>,
    start_q: Vec<f64>,
    start_qd: Vec<f64>,
    out: Vec<f64>,
    stage: StageBuffers,
}

/// What the stage measurements read and write: the body motion of the forward pass, and the required
/// forces of one step with the copy the backward pass consumes.
#[derive(Debug)]
struct StageBuffers {
    placements: Vec<Transform>,
    velocities_r: Vec<SpatialVector>,
    accelerations_r: Vec<SpatialVector>,
    velocities: Vec<SpatialVector>,
    forces_r: Vec<SpatialVector>,
    propagated: Vec<SpatialVector>,
}

impl Workload {
    /// Builds the workload for `model` with [`STATES`] random states from `seed`.
    pub fn new(model: Model, seed: u64) -> Result<Workload, DynamicsError> {
        let n = model.dof();
        let states = random_states(&model, STATES, seed);
        let name = model.name().to_string();
        let robot = Robot::new(model);
        let fd_robot = robot
            .clone()
            .with_actuators(Actuator::with_armature(ARMATURE))?;
        // The gains of the library's rule for this robot at the control rate, so that the simulated period
        // stays stable on every robot (fixed gains tuned for one size diverge on long chains); the cost of a
        // step does not depend on the gains' values.
        let settings =
            ControllerSettings::from_model(&fd_robot, &states[0].q, 1.0 / CONTROL_PERIOD)?;
        let adaptive =
            VdcController::new(fd_robot.clone(), settings.clone(), trajectories(&states, n))?;
        let fixed = VdcController::new(
            fd_robot.clone(),
            ControllerSettings {
                adaptive: false,
                ..settings.clone()
            },
            trajectories(&states, n),
        )?;
        let simulated = VdcController::new(fd_robot.clone(), settings, trajectories(&states, n))?;
        let bodies = fd_robot.model().bodies().len();
        let plant = Plant::new(fd_robot.clone(), &states[0].q, &states[0].qd)?;
        Ok(Workload {
            name,
            ws: DynamicsWorkspace::new(&robot),
            fd_ws: DynamicsWorkspace::new(&fd_robot),
            floating_ws: FloatingWorkspace::new(&fd_robot),
            bases: random_bases(STATES, seed),
            base_acceleration: SpatialVector::zeros(),
            robot,
            fd_robot,
            adaptive,
            fixed,
            plant,
            simulated,
            substeps: SimulationSettings::default().plant_substeps,
            times: [0.0; 3],
            states,
            desired: vec![DesiredState::default(); n],
            start_q: vec![0.0; n],
            start_qd: vec![0.0; n],
            out: vec![0.0; n],
            stage: StageBuffers::new(bodies),
        })
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of joint coordinates.
    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// Number of random states.
    pub fn states(&self) -> usize {
        self.states.len()
    }

    /// One call of `operation` on state `k` (modulo the number of states); returns one output value so
    /// that the work cannot be optimized away.
    pub fn run(&mut self, operation: Operation, k: usize) -> Result<f64, DynamicsError> {
        let s = &self.states[k % self.states.len()];
        match operation {
            Operation::InverseDynamics => inverse_dynamics(
                &self.robot,
                &mut self.ws,
                &s.q,
                &s.qd,
                &s.qdd,
                &mut self.out,
            )?,
            Operation::ForwardDynamics => forward_dynamics(
                &self.fd_robot,
                &mut self.fd_ws,
                &s.q,
                &s.qd,
                &s.tau,
                &mut self.out,
            )?,
            Operation::ForwardDynamicsFloating => floating_forward_dynamics(
                &self.fd_robot,
                &mut self.floating_ws,
                &self.bases[k % self.bases.len()],
                &s.q,
                &s.qd,
                &SpatialVector::zeros(),
                &s.tau,
                &mut self.base_acceleration,
                &mut self.out,
            )?,
            Operation::ControlStepAdaptive => {
                self.times[0] += CONTROL_PERIOD;
                self.adaptive
                    .step(self.times[0], &s.q, &s.qd, &mut self.out)?
            }
            Operation::ControlStepFixed => {
                self.times[1] += CONTROL_PERIOD;
                self.fixed.step(self.times[1], &s.q, &s.qd, &mut self.out)?
            }
            Operation::SimPeriod => {
                // Restart on the desired trajectory each period, so that the measurement never depends on
                // where a long closed-loop run would drift. On it, not at a random state: a random state is
                // up to a joint range away from the reference on every joint, and on a long chain the
                // feedback that error commands whirls the light tip links past any physical speed, which
                // the plant rightly reports as diverging. The cost of a period does not depend on the state.
                self.times[2] += CONTROL_PERIOD;
                self.simulated.desired_at(self.times[2], &mut self.desired);
                for (j, d) in self.desired.iter().enumerate() {
                    self.start_q[j] = d.position;
                    self.start_qd[j] = d.velocity;
                }
                self.plant.set_state(&self.start_q, &self.start_qd)?;
                self.simulated.step(
                    self.times[2],
                    self.plant.q(),
                    self.plant.qd(),
                    &mut self.out,
                )?;
                self.plant
                    .advance(&self.out, CONTROL_PERIOD, self.substeps)?;
            }
            Operation::StageTrajectories => {
                self.times[1] += CONTROL_PERIOD;
                self.fixed.desired_at(self.times[1], &mut self.desired);
                return Ok(self.desired[0].acceleration);
            }
            Operation::StageRequiredMotion => {
                // The step's own root and rates: the state's velocities and accelerations stand for
                // q̇_r and q̈_r (the cost does not depend on their values).
                let root = Root::fixed(spatial(&(-self.fd_robot.gravity()), &Vector3::zeros()));
                let rates = JointRates {
                    q: &s.q,
                    qd: &s.qd,
                    qd_r: &s.tau,
                    qdd_r: &s.qdd,
                };
                let b = &mut self.stage;
                let mut motion = BodyMotion {
                    placements: &mut b.placements,
                    velocities_r: &mut b.velocities_r,
                    accelerations_r: &mut b.accelerations_r,
                    velocities: Some(&mut b.velocities),
                };
                forward_pass(self.fd_robot.model(), &root, rates, &mut motion, &mut ());
                return Ok(b.accelerations_r[b.accelerations_r.len() - 1][0]);
            }
            Operation::StageBackPropagation => {
                let snapshot = self.fixed.snapshot();
                let b = &mut self.stage;
                if b.forces_r.is_empty() {
                    b.forces_r.extend_from_slice(&snapshot.forces_r);
                    b.placements.copy_from_slice(&snapshot.placements);
                }
                b.propagated.copy_from_slice(&b.forces_r);
                back_propagate_forces(
                    self.fd_robot.model(),
                    &b.placements,
                    &mut b.propagated,
                    &mut self.out,
                );
            }
        }
        Ok(self.out[0])
    }
}

impl StageBuffers {
    fn new(bodies: usize) -> StageBuffers {
        StageBuffers {
            placements: vec![Transform::identity(); bodies],
            velocities_r: vec![SpatialVector::zeros(); bodies],
            accelerations_r: vec![SpatialVector::zeros(); bodies],
            velocities: vec![SpatialVector::zeros(); bodies],
            forces_r: Vec::with_capacity(bodies),
            propagated: vec![SpatialVector::zeros(); bodies],
        }
    }
}

/// The adaptive control step split into its stages, ns per call, from the medians of the step and of
/// the stages timed alone: the stages' own times, then the rest of the non-adaptive step (each body's
/// `Y θ̂ + K (V_r - V)`, the joint law and the checks) and what adapting adds to it (the signal `Yᵀ e`
/// of every body and joint and the P-function update).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stages {
    /// Desired positions, velocities and accelerations of every joint.
    pub trajectories: f64,
    /// The forward pass: placements, `V`, `V_r`, `d/dt V_r`.
    pub required_motion: f64,
    /// The backward pass to the joints.
    pub back_propagation: f64,
    /// The non-adaptive step less the three stages above: the regressor products `Y θ̂`, the damping
    /// `K (V_r - V)`, the joint law and the checks.
    pub regressor_and_joint_law: f64,
    /// The adaptive step less the non-adaptive one: the signals and the P-function update.
    pub adaptation: f64,
}

impl Stages {
    /// The breakdown from the medians of the adaptive and the non-adaptive step and of the three stages.
    pub fn from_medians(adaptive: f64, fixed: f64, stages: [f64; 3]) -> Stages {
        let [trajectories, required_motion, back_propagation] = stages;
        Stages {
            trajectories,
            required_motion,
            back_propagation,
            regressor_and_joint_law: fixed - trajectories - required_motion - back_propagation,
            adaptation: adaptive - fixed,
        }
    }

    /// `(key, ns)` in report order.
    pub fn entries(&self) -> [(&'static str, f64); 5] {
        [
            ("trajectories", self.trajectories),
            ("required_motion", self.required_motion),
            ("back_propagation", self.back_propagation),
            ("regressor_and_joint_law", self.regressor_and_joint_law),
            ("adaptation", self.adaptation),
        ]
    }
}

/// Median and spread of one operation, ns per call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Median.
    pub median_ns: f64,
    /// 10th percentile.
    pub p10_ns: f64,
    /// 90th percentile.
    pub p90_ns: f64,
    /// Number of samples (batches).
    pub batches: usize,
}

/// The `p`-quantile of sorted samples, interpolating linearly.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let pos = p * (sorted.len() - 1) as f64;
    let i = pos.floor() as usize;
    let f = pos - i as f64;
    if i + 1 < sorted.len() {
        sorted[i] * (1.0 - f) + sorted[i + 1] * f
    } else {
        sorted[i]
    }
}

/// Times `operation` for about `seconds`: warm-up, then batches over every state.
pub fn measure(
    workload: &mut Workload,
    operation: Operation,
    seconds: f64,
) -> Result<Timing, DynamicsError> {
    let states = workload.states();
    let mut sink = 0.0;
    let mut batch = |w: &mut Workload| -> Result<f64, DynamicsError> {
        let start = Instant::now();
        for k in 0..states {
            sink += w.run(operation, black_box(k))?;
        }
        Ok(start.elapsed().as_secs_f64() * 1e9 / states as f64)
    };
    for _ in 0..3 {
        batch(workload)?;
    }
    let mut fastest = f64::INFINITY;
    for _ in 0..5 {
        fastest = fastest.min(batch(workload)?);
    }
    let per_batch = (fastest * states as f64).max(1.0);
    let batches = ((seconds * 1e9 / per_batch) as usize).clamp(31, 200_000);
    let mut samples = Vec::with_capacity(batches);
    let deadline = Instant::now() + Duration::from_secs_f64(seconds * 4.0 + 1.0);
    for _ in 0..batches {
        samples.push(batch(workload)?);
        if samples.len() >= 31 && Instant::now() > deadline {
            break;
        }
    }
    black_box(sink);
    samples.sort_by(f64::total_cmp);
    Ok(Timing {
        median_ns: quantile(&samples, 0.5),
        p10_ns: quantile(&samples, 0.1),
        p90_ns: quantile(&samples, 0.9),
        batches: samples.len(),
    })
}

/// The largest control rate (Hz) at which a control step whose 90th percentile is `step_p90_ns` takes at
/// most half of the period.
pub fn max_control_rate_hz(step_p90_ns: f64) -> f64 {
    0.5e9 / step_p90_ns.max(1e-3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use vdc_dynamics::floating::floating_inverse_dynamics;

    const ARM: &str = r#"<robot name="arm">
      <link name="base"/>
      <link name="a"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
      <link name="b"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="0.25" effort="1" velocity="1"/></joint>
      <joint name="j2" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0.4 0 0" rpy="1.57 0 0"/><axis xyz="0 1 0"/></joint>
    </robot>"#;

    #[test]
    fn states_are_seeded_and_within_limits() {
        let model = Model::from_urdf_str(ARM, "<string>").unwrap();
        let a = random_states(&model, 100, 7);
        let b = random_states(&model, 100, 7);
        assert_eq!(a[13].q, b[13].q);
        assert_ne!(a[0].q, random_states(&model, 1, 8)[0].q);
        for s in &a {
            assert!((-0.5..=0.25).contains(&s.q[0]));
            assert!(s.q[1].abs() <= std::f64::consts::PI);
            assert!(s.qd.iter().chain(&s.qdd).all(|x| x.abs() <= 1.0));
            assert!(s.tau.iter().all(|x| x.abs() <= 5.0));
        }
    }

    /// Each timed operation computes what its name says: the inverse dynamics of the state, a forward
    /// dynamics that the inverse dynamics of the armature robot undoes, and control steps that give the
    /// torques of a controller of their own kind stepped at the same times. (Timing itself is only
    /// reported, never asserted.)
    #[test]
    fn every_operation_computes_what_it_names() {
        let model = Model::from_urdf_str(ARM, "<string>").unwrap();
        let mut workload = Workload::new(model, 1).unwrap();
        assert_eq!((workload.name(), workload.dof()), ("arm", 2));
        let n = workload.dof();
        let mut expected = vec![0.0; n];
        for k in 0..3 {
            let s = workload.states[k].clone();
            workload.run(Operation::InverseDynamics, k).unwrap();
            let mut ws = DynamicsWorkspace::new(&workload.robot);
            inverse_dynamics(&workload.robot, &mut ws, &s.q, &s.qd, &s.qdd, &mut expected).unwrap();
            assert_eq!(workload.out, expected, "state {k}");

            workload.run(Operation::ForwardDynamics, k).unwrap();
            let qdd = workload.out.clone();
            let robot = &workload.fd_robot;
            let mut ws = DynamicsWorkspace::new(robot);
            inverse_dynamics(robot, &mut ws, &s.q, &s.qd, &qdd, &mut expected).unwrap();
            for j in 0..n {
                // Measured: 1e-16 relative (a solve and its product).
                assert!((expected[j] - s.tau[j]).abs() <= 1e-12 * (1.0 + s.tau[j].abs()));
            }

            // The floating base's accelerations, fed to the floating inverse dynamics, need the state's
            // efforts and no base wrench.
            let robot = workload.fd_robot.clone();
            workload.run(Operation::ForwardDynamicsFloating, k).unwrap();
            let qdd = workload.out.clone();
            let base = workload.bases[k];
            let mut fws = FloatingWorkspace::new(&robot);
            let mut wrench = SpatialVector::zeros();
            floating_inverse_dynamics(
                &robot,
                &mut fws,
                &base,
                &workload.base_acceleration,
                &s.q,
                &s.qd,
                &qdd,
                &mut wrench,
                &mut expected,
            )
            .unwrap();
            for j in 0..n {
                assert!((expected[j] - s.tau[j]).abs() <= 1e-12 * (1.0 + s.tau[j].abs()));
            }
            assert!(wrench.norm() <= 1e-12 * (1.0 + s.tau.iter().map(|t| t.abs()).sum::<f64>()));
            assert!(workload.base_acceleration.norm() > 0.0, "the base moves");
        }
        let mut twin = VdcController::new(
            workload.fd_robot.clone(),
            ControllerSettings::from_model(
                &workload.fd_robot,
                &workload.states[0].q,
                1.0 / CONTROL_PERIOD,
            )
            .unwrap(),
            trajectories(&workload.states, n),
        )
        .unwrap();
        let mut time = 0.0;
        for k in 0..3 {
            let s = workload.states[k].clone();
            workload.run(Operation::ControlStepAdaptive, k).unwrap();
            time += CONTROL_PERIOD;
            twin.step(time, &s.q, &s.qd, &mut expected).unwrap();
            assert_eq!(workload.out, expected, "adaptive step {k}");
        }
        assert!(workload.adaptive.settings().adaptive && !workload.fixed.settings().adaptive);
        assert_ne!(
            workload.adaptive.parameters().estimate,
            workload.fixed.parameters().estimate,
            "the adaptive step adapts, the fixed one does not"
        );
        let before = workload.plant.time();
        workload.run(Operation::SimPeriod, 0).unwrap();
        assert!((workload.plant.time() - before - CONTROL_PERIOD).abs() < 1e-15);
    }

    /// A chain of 600 links, where fixed gains and random joint rates made the simulated period diverge:
    /// every operation runs on every state.
    #[test]
    fn long_chains_are_benchmarked() {
        let mut urdf = String::from(
            r#"<robot name="chain"><link name="l0"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#,
        );
        for i in 1..=600 {
            let axis = if i % 2 == 1 { "0 0 1" } else { "0 1 0" };
            urdf.push_str(&format!(
                r#"<link name="l{i}"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link><joint name="j{i}" type="revolute"><parent link="l{p}"/><child link="l{i}"/><origin xyz="0.1 0 0"/><axis xyz="{axis}"/><limit lower="-3" upper="3" effort="100" velocity="10"/></joint>"#,
                p = i - 1
            ));
        }
        urdf.push_str("</robot>");
        let model = Model::from_urdf_str(&urdf, "<chain>").unwrap();
        let mut workload = Workload::new(model, 1).unwrap();
        for k in 0..workload.states() {
            for operation in Operation::ALL {
                workload
                    .run(operation, k)
                    .unwrap_or_else(|e| panic!("{} on state {k}: {e}", operation.key()));
            }
        }
    }

    /// The stages run on their own buffers: the backward pass restores its input every call (its output
    /// does not grow from call to call), the desired states are those of the step's own trajectories, and
    /// the breakdown takes each stage's median and splits the rest of the two steps.
    #[test]
    fn stages_are_timed_on_their_own_inputs() {
        let model = Model::from_urdf_str(ARM, "<string>").unwrap();
        let mut workload = Workload::new(model, 1).unwrap();
        workload.run(Operation::ControlStepFixed, 0).unwrap();
        workload.run(Operation::StageBackPropagation, 0).unwrap();
        let first = workload.out.clone();
        for k in 0..5 {
            workload.run(Operation::StageBackPropagation, k).unwrap();
            assert_eq!(workload.out, first);
        }
        assert!(first.iter().any(|x| *x != 0.0), "{first:?}");
        let time = workload.times[1] + CONTROL_PERIOD;
        workload.run(Operation::StageTrajectories, 0).unwrap();
        let mut expected = vec![DesiredState::default(); 2];
        workload.fixed.desired_at(time, &mut expected);
        assert_eq!(workload.desired, expected);
        let accelerations = workload.run(Operation::StageRequiredMotion, 0).unwrap();
        assert!(accelerations.is_finite());
        assert!(
            workload
                .stage
                .velocities_r
                .iter()
                .skip(1)
                .all(|v| v.norm() > 0.0)
        );
        let stages = Stages::from_medians(1000.0, 800.0, [200.0, 300.0, 50.0]);
        assert_eq!(
            stages.entries(),
            [
                ("trajectories", 200.0),
                ("required_motion", 300.0),
                ("back_propagation", 50.0),
                ("regressor_and_joint_law", 250.0),
                ("adaptation", 200.0),
            ]
        );
    }

    #[test]
    fn quantiles_and_rates() {
        let sorted = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&sorted, 0.5), 3.0);
        assert!((quantile(&sorted, 0.1) - 1.4).abs() < 1e-12);
        assert_eq!(quantile(&[7.0], 0.9), 7.0);
        // A 1 µs step leaves half of a 500 kHz period.
        assert!((max_control_rate_hz(1000.0) - 500_000.0).abs() < 1e-6);
    }
}
