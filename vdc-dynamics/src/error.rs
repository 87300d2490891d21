//! Errors of the dynamics, control and simulation layer.

use thiserror::Error;
use vdc_graph::GraphError;

/// Everything that can go wrong when evaluating dynamics or running a controller.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DynamicsError {
    /// An error of the robot description or a name lookup.
    #[error(transparent)]
    Graph(#[from] GraphError),
    /// A slice with one value per joint has the wrong length.
    #[error("{what}: expected {expected} values (one per movable joint), got {found}")]
    WrongLength {
        /// Which argument.
        what: &'static str,
        /// The robot's number of joints.
        expected: usize,
        /// The number given.
        found: usize,
    },
    /// A non-finite input value.
    #[error("{what} of joint '{joint}' is not finite ({value})")]
    NonFinite {
        /// Which quantity (`q`, `qd`, ...).
        what: &'static str,
        /// The joint's name.
        joint: String,
        /// The value found.
        value: f64,
    },
    /// A parameter outside its admissible range.
    #[error("{what}: {message}")]
    InvalidParameter {
        /// The parameter.
        what: String,
        /// What is wrong.
        message: String,
    },
    /// The forward dynamics met a joint with zero effective inertia.
    #[error(
        "joint '{joint}' has no inertia to accelerate (zero articulated inertia and rotor inertia): its acceleration is undefined"
    )]
    SingularInertia {
        /// The joint's name.
        joint: String,
    },
    /// The simulation diverged (a state became non-finite).
    #[error(
        "the simulation diverged at t = {time} s: {what} of joint '{joint}' is no longer finite or bounded (the gains are likely too high for the control rate: see the guide on choosing gains)"
    )]
    Diverged {
        /// Simulation time.
        time: f64,
        /// Which quantity.
        what: &'static str,
        /// The joint's name.
        joint: String,
    },
}
