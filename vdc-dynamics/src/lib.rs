//! Rigid-body and joint dynamics in Virtual Decomposition Control (VDC) form: inverse dynamics through the
//! VDC passes, forward dynamics for the plant, the VDC controller with P-function adaptation, the closed-loop
//! simulator, the virtual-power-flow stability certificate, and desired trajectories.
//!
//! Inverse dynamics ([`inverse_dynamics()`], [`floating::floating_inverse_dynamics`]) and the controller's
//! required motion and required force ([`VdcController::step`]) run the same two passes of `vdc_graph`,
//! [`vdc_graph::kinematics::forward_pass`] and [`vdc_graph::propagation::back_propagate_forces`], each
//! forming its own body forces between them; forward dynamics ([`forward_dynamics()`],
//! [`floating::floating_forward_dynamics`]) is the articulated-body algorithm, one code path for a fixed
//! and a floating root.

pub mod actuator;
pub mod adaptation;
mod articulated_inertia;
pub mod controller;
pub mod error;
pub mod external;
pub mod floating;
pub mod forward_dynamics;
pub mod gains;
pub mod inverse_dynamics;
pub mod named;
pub mod parameters;
pub mod plant;
pub mod power;
pub mod rigid_body;
pub mod robot;
pub mod simulation;
pub mod task_space;
pub mod trajectory;

pub use actuator::{Actuator, FrictionModel};
pub use adaptation::{BoundRule, ProjectedEstimates};
pub use controller::{
    BaseControlSnapshot, BaseGains, ControllerSettings, JointGains, Parameterization, VdcController,
};
pub use error::DynamicsError;
pub use external::{ExternalLoad, ExternalWrenches, WrenchFrame};
pub use forward_dynamics::forward_dynamics;
pub use gains::{GainRule, LoopCheck, ModelGains, check_velocity_loop, derive_gains};
pub use inverse_dynamics::{DynamicsWorkspace, inverse_dynamics, mass_matrix};
pub use named::{body_gain_from_bandwidth, trajectories_by_name};
pub use parameters::ParameterLayout;
pub use plant::{Payload, Plant};
pub use power::{ParameterOutside, PlantTruth, StabilityMonitor, StabilityReport};
pub use robot::Robot;
pub use simulation::{SimulationSettings, SimulationSummary, Simulator, StepRecord, simulate};
pub use task_space::{Task, TaskSettings, TaskStatus};
pub use trajectory::{DesiredState, JointTrajectory, TaskState, TaskTrajectory};
