//! Virtual Decomposition Control (VDC) for multi-arm, multi-joint robots described by URDF or built in code.
//!
//! The library takes a robot — a URDF file or string, or a [`RobotBuilder`](prelude::RobotBuilder) in code
//! — validates and compiles it, decomposes it the way VDC does, and gives its inverse and forward
//! dynamics, an adaptive VDC controller, a simulated plant and the closed loop between them with a
//! numerical stability certificate. [`prelude`] re-exports everything a program needs; the two crates
//! behind it are [`graph`] (robot description, spatial algebra, decomposition, kinematic and force passes)
//! and [`dynamics`] (rigid-body dynamics, controller, plant, simulation). The `vdc` command line runs the
//! same code from a TOML [`scenario`] file.
//!
//! # VDC's concepts and the types that hold them
//!
//! | VDC | here |
//! |---|---|
//! | the robot, cut into **subsystems**: one *object* per rigid body, one *joint* per actuated joint | [`Model`](prelude::Model) (bodies after merging fixed joints, movable joints, link frames, all in one depth-first order); [`Decomposition`](prelude::Decomposition) and its [`Subsystem`](prelude::Subsystem)s |
//! | **cutting points** between subsystems, each with a frame; **driving** and **driven** sides | [`Cut`](prelude::Cut): joint `j` has `T_j` on its parent body (driving cut of that body, driven cut of the joint) and `B_j` on its child body (driving cut of the joint, driven cut of the body); [`Decomposition::cuts`](prelude::Decomposition::cuts) lists them as (driving, cut, driven) |
//! | **arms**: serial chains from the base or a branching body to a tip (a leaf, or a wrist carrying a hand) | [`Arm`](prelude::Arm), [`Decomposition::arms`](prelude::Decomposition::arms) |
//! | generalized velocity `V = [v; ω]` and force `F = [f; m]`, linear first, in the frame | [`SpatialVector`](prelude::SpatialVector) |
//! | the force/velocity transformation **`^A U_B`**: `^A F = ^A U_B ^B F`, `^B V = ^A U_Bᵀ ^A V` | [`Transform::u_matrix`](prelude::Transform::u_matrix), applied without the matrix by [`Transform::force_to_parent`](prelude::Transform::force_to_parent) and [`Transform::velocity_to_child`](prelude::Transform::velocity_to_child); every U-matrix of a robot at `q` from [`Decomposition::u_matrices`](prelude::Decomposition::u_matrices) |
//! | a joint subsystem's motion `S`, its placement `^{B_p}T_B(q)`; a fixed or floating root | [`graph::joint::CompiledJoint`], one loop body per [`graph::joint::JointClass`]; [`graph::kinematics::Root`] |
//! | velocities root → tips, required velocities `V_r` and `d/dt V_r` | [`graph::kinematics::forward_pass`] (inverse dynamics, the controller and the floating base run it) |
//! | a link's world placement, frame Jacobians `J` (6 × n, `[v; ω] = J q̇`), mass centre and its Jacobian | [`KinematicsWorkspace`](prelude::KinematicsWorkspace), [`JacobianFrame`](prelude::JacobianFrame), [`random_configuration`](prelude::random_configuration) |
//! | forces tips → root, joint torques `τ = Sᵀ F`; an environment wrench at a cut | [`graph::propagation::back_propagate_forces`] (the same callers), [`graph::external`]; in the dynamics, [`DynamicsWorkspace::set_external_wrenches`](prelude::DynamicsWorkspace::set_external_wrenches); on the plant and the controller, [`ExternalLoad`](prelude::ExternalLoad) ([`Plant::add_load`](prelude::Plant::add_load), [`VdcController::add_known_load`](prelude::VdcController::add_known_load)) |
//! | a body's dynamics `M d/dt V + C(ω) V + G = F*` and its linear parameterization `Y θ` (Zhu's 13 or the 10 physical parameters) | [`dynamics::rigid_body`], [`Parameterization`](prelude::Parameterization) |
//! | joint (actuator) dynamics `I_m q̈ + f(q̇) = τ - τ_a` | [`Actuator`](prelude::Actuator), [`FrictionModel`](prelude::FrictionModel) |
//! | the control law per subsystem: `q̇_r = q̇_d + λ(q_d - q)`, `F*_r = Y θ̂ + K(V_r - V)`, `τ = Y_a θ̂_a + k_a(q̇_r - q̇) + Sᵀ F_r` | [`VdcController`](prelude::VdcController), [`JointGains`](prelude::JointGains) (λ, k_a, K, ρ), [`ControllerSettings`](prelude::ControllerSettings) |
//! | the Cartesian required velocity: a frame's required twist `w = V_d + Λ e` (pose error on SO(3)) mapped to `q̇_r` by the chain's Jacobian, `q̈_r` its exact derivative | [`Task`](prelude::Task), [`TaskSettings`](prelude::TaskSettings), [`VdcController::add_task`](prelude::VdcController::add_task); trajectories [`TaskTrajectory`](prelude::TaskTrajectory), [`PoseTrajectory`](prelude::PoseTrajectory), [`ClosureTask`](prelude::ClosureTask) |
//! | adaptation by the P-function within bounds | [`BoundRule`](prelude::BoundRule), [`dynamics::adaptation::ProjectedEstimates`] |
//! | **virtual power flow** `p = (V_r - V)ᵀ(F_r - F)` at every cut, accompanying functions, their sum `ν_total` | [`dynamics::power::StabilityMonitor`], [`StabilityReport`](prelude::StabilityReport) |
//! | the real robot | [`Plant`](prelude::Plant) (true dynamics, RK4 under a zero-order hold), [`simulate`](prelude::simulate) |
//!
//! # Control your own robot
//!
//! A two-link arm built in code, tracking a sinusoid under gravity with adaptive VDC whose estimates start
//! at half the true parameters (the guide, `docs/guide.md`, explains every choice):
//!
//! ```
//! use vdc::prelude::*;
//!
//! let model = RobotBuilder::new("two_link")
//!     .link("base")
//!     .body("upper", Inertial::solid_box(2.0, [0.2, 0.0, 0.0], [0.4, 0.05, 0.05]))
//!     .body("fore", Inertial::solid_box(1.0, [0.15, 0.0, 0.0], [0.3, 0.04, 0.04]))
//!     .revolute("shoulder", "base", "upper", JointSpec::new().axis([0.0, 1.0, 0.0]))
//!     .revolute("elbow", "upper", "fore", JointSpec::new().xyz([0.4, 0.0, 0.0]).axis([0.0, 1.0, 0.0]))
//!     .build()?;
//! let robot = Robot::new(model).with_actuators(Actuator::with_armature(0.05))?;
//!
//! // Gains: λ = 10/s, k_a = 5, K = 20/s · diag(M) per body; estimates from half the truth.
//! let gains = JointGains { lambda: 10.0, k_joint: 5.0, rho_body: 5.0, rho_joint: 5.0, ..JointGains::default() };
//! let mut settings = ControllerSettings::with_body_bandwidth(&robot, gains, 20.0)?;
//! settings.bounds = BoundRule { initial_fraction: 0.5, lower_fraction: 0.1, upper_fraction: 10.0 };
//! let desired: Vec<(&str, Box<dyn JointTrajectory>)> = vec![
//!     ("shoulder", Box::new(ExpressionTrajectory::parse("0.5*sin(2*t)")?)),
//!     ("elbow", Box::new(ConstantTrajectory(0.3))),
//! ];
//! let mut controller = VdcController::with_named_trajectories(robot.clone(), settings, desired)?;
//!
//! // The plant starts where the trajectories start; the controller runs at 1 kHz for one second.
//! let q0 = robot.model().joint_vector([("elbow", 0.3)])?;
//! let mut plant = Plant::new(robot, &q0, &[1.0, 0.0])?;
//! let run = SimulationSettings { duration: 1.0, ..SimulationSettings::default() };
//! let summary = simulate(&mut plant, &mut controller, &run, &mut |_| {})?;
//! for (name, stats) in plant.robot().model().joint_names().zip(&summary.joints) {
//!     assert!(stats.max_abs_error_tail < 1e-2, "{name}: {stats:?}");
//! }
//! let stability = summary.stability.expect("certified by default");
//! assert!(stability.nu_final < stability.nu_initial);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The `examples/` folder of the repository holds complete programs: a URDF to joint torques, the VDC
//! paper's dual-arm experiment, a four-arm robot built in code, custom trajectories, and an unknown
//! end-effector payload absorbed by the adaptation.

pub mod bench;
pub mod cli;
pub mod error;
pub mod report;
pub mod scenario;

pub use vdc_dynamics as dynamics;
pub use vdc_graph as graph;
/// The linear-algebra crate of the API (vectors, matrices, Jacobians), re-exported: a program uses
/// `vdc::nalgebra` and needs no dependency of its own, nor can it pick a mismatched version.
pub use vdc_graph::nalgebra;

/// Everything a program that builds, inspects, controls and simulates a robot needs, in one `use`.
///
/// ```
/// use vdc::prelude::*;
///
/// let urdf = r#"<robot name="pendulum">
///   <link name="base"/>
///   <link name="rod"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
///     <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial></link>
///   <joint name="hinge" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 1 0"/></joint>
/// </robot>"#;
/// let robot = Robot::new(Model::from_urdf_str(urdf, "<string>")?);
/// let mut ws = DynamicsWorkspace::new(&robot);
/// let mut tau = [0.0];
/// inverse_dynamics(&robot, &mut ws, &[0.0], &[0.0], &[0.0], &mut tau)?;
/// assert!((tau[0] + 0.5 * 9.81).abs() < 1e-12); // holding the rod level against gravity
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub mod prelude {
    pub use crate::scenario::{Scenario, ScenarioError};
    pub use vdc_dynamics::adaptation::ProjectedEstimates;
    pub use vdc_dynamics::controller::ControlSnapshot;
    pub use vdc_dynamics::floating::{
        BaseState, FloatingWorkspace, floating_forward_dynamics, floating_inverse_dynamics,
    };
    pub use vdc_dynamics::gains::{GainRule, LoopCheck, check_velocity_loop, velocity_loop_rate};
    pub use vdc_dynamics::robot::EARTH_GRAVITY;
    pub use vdc_dynamics::simulation::JointStatistics;
    pub use vdc_dynamics::task_space::{Task, TaskSettings, TaskStatus};
    pub use vdc_dynamics::trajectory::{
        ClosureTask, ClosureTrajectory, ConstantTrajectory, DesiredState, ExpressionTrajectory,
        JointTrajectory, PoseTrajectory, SampledTrajectory, TaskState, TaskTrajectory,
        TrajectoryError,
    };
    pub use vdc_dynamics::{
        Actuator, BoundRule, ControllerSettings, DynamicsError, DynamicsWorkspace, ExternalLoad,
        ExternalWrenches, FrictionModel, JointGains, ParameterLayout, Parameterization, Plant,
        Robot, SimulationSettings, SimulationSummary, Simulator, StabilityMonitor, StabilityReport,
        StepRecord, VdcController, WrenchFrame, body_gain_from_bandwidth, forward_dynamics,
        inverse_dynamics, mass_matrix, simulate, trajectories_by_name,
    };
    pub use vdc_graph::{
        Arm, Body, Cut, CutSide, Decomposition, GraphError, Inertial, JacobianFrame, Joint,
        JointKind, JointLimits, JointSpec, KinematicsWorkspace, LinkFrame, Model, NamedTransform,
        RobotBuilder, RobotDescription, SpatialVector, SplitMix64, Subsystem, Transform, Warning,
        random_configuration, random_configuration_into,
    };
}
