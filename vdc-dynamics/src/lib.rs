//! Rigid-body and joint dynamics in Virtual Decomposition Control (VDC) form: inverse dynamics through the
//! VDC passes, forward dynamics for the plant, and desired trajectories.

pub mod actuator;
pub mod error;
pub mod forward_dynamics;
pub mod inverse_dynamics;
pub mod rigid_body;
pub mod robot;

pub use actuator::Actuator;
pub use error::DynamicsError;
pub use forward_dynamics::forward_dynamics;
pub use inverse_dynamics::{DynamicsWorkspace, inverse_dynamics, mass_matrix};
pub use robot::Robot;
