//! Desired joint trajectories: where each joint should be at time `t`, and how fast
//! it should be moving and accelerating there.
//!
//! A VDC controller needs, for every actuated joint and at every control step, the
//! desired position `q_d(t)` together with its first and second time derivatives:
//! the required velocity `q̇_r = q̇_d + λ(q_d − q)` and its time derivative are built
//! from them. This module provides them behind one trait, [`JointTrajectory`], with
//! four sources:
//!
//! - [`ExpressionTrajectory`]: a formula in `t`, written the way papers print their
//!   test trajectories, e.g. `3*pi/8 - pi/8*sin(pi*t/5 - pi/2)`. The formula is
//!   compiled once to a flat program; each evaluation runs it on second-order jets
//!   (forward-mode differentiation), giving position, velocity and acceleration in
//!   one pass whose cost is linear in the formula's length.
//! - [`ConstantTrajectory`]: hold one position.
//! - [`SampledTrajectory`]: a natural cubic spline through `(time, position)`
//!   samples, e.g. a recorded or planned path.
//! - [`ClosureTrajectory`]: any Rust function of `t`.
//!
//! [`JointTrajectory::evaluate`] never allocates, so trajectories can be evaluated
//! inside an allocation-free control loop.
//!
//! A frame in space (an end effector) follows a [`TaskTrajectory`]: its desired pose, twist and
//! acceleration in world coordinates, from a Rust function ([`ClosureTask`]), coordinate by coordinate
//! from joint-like trajectories of its position and roll, pitch, yaw ([`PoseTrajectory`]), or through
//! waypoints with times ([`PoseTrajectory::from_waypoints`], the orientation by a [`RotationSpline`]).
//!
//! ```
//! use vdc_dynamics::trajectory::{ExpressionTrajectory, JointTrajectory};
//!
//! let shoulder = ExpressionTrajectory::parse("pi/4 - pi/4*sin(pi*t/5 - pi/2)")?;
//! let desired = shoulder.evaluate(0.0);
//! assert!((desired.position - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
//! assert!(desired.velocity.abs() < 1e-12);
//! # Ok::<(), vdc_dynamics::trajectory::TrajectoryError>(())
//! ```

use std::fmt;

mod base_pose;
mod closure;
mod expression;
mod formula;
mod spline;
mod task;

pub use base_pose::{BasePoseTarget, BaseTrajectory, RpyPoseTrajectory};
pub use closure::ClosureTrajectory;
pub use expression::ExpressionTrajectory;
pub use formula::NESTING_LIMIT;
pub use spline::SampledTrajectory;
pub use task::{ClosureTask, PoseTrajectory, RotationSpline, TaskState, TaskTrajectory};

/// Desired position of one joint at one instant, with its first two time derivatives.
///
/// Units follow the joint: radians for revolute joints, metres for prismatic ones,
/// per second and per second squared for the derivatives.
///
/// Default: position, velocity and acceleration 0.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DesiredState {
    /// Desired joint position `q_d(t)`.
    pub position: f64,
    /// Desired joint velocity `dq_d/dt`.
    pub velocity: f64,
    /// Desired joint acceleration `d²q_d/dt²`.
    pub acceleration: f64,
}

/// A desired trajectory for one joint.
///
/// Implementations must not allocate in [`evaluate`](JointTrajectory::evaluate):
/// it is called from the control loop at every step.
pub trait JointTrajectory: Send + Sync + fmt::Debug {
    /// Desired position, velocity and acceleration at time `t` (seconds).
    ///
    /// Non-finite results (e.g. a formula dividing by zero at this `t`) are returned
    /// as they are; checking them is up to the caller.
    fn evaluate(&self, t: f64) -> DesiredState;
}

/// Why a trajectory could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// The expression text is empty or only whitespace.
    #[error("empty expression {expression:?} (expected a formula in t)")]
    EmptyExpression {
        /// The expression as given (at most 80 characters of it).
        expression: String,
    },
    /// The expression is not well formed.
    #[error("syntax error in expression {expression:?}: {message}")]
    Syntax {
        /// The expression, or at most 80 characters of it around the fault (`…` marks a cut).
        expression: String,
        /// What is wrong and where (1-based character column).
        message: String,
    },
    /// The expression names a variable other than `t`.
    #[error(
        "unknown variable '{name}' at column {column} in expression {expression:?} (only t is allowed)"
    )]
    UnknownVariable {
        /// The expression, or at most 80 characters of it around the name (`…` marks a cut).
        expression: String,
        /// The offending name (its first 32 characters).
        name: String,
        /// 1-based character column where the name starts.
        column: usize,
    },
    /// The expression calls a function that is not supported.
    #[error(
        "unsupported function '{name}' at column {column} in expression {expression:?} (supported: {supported})",
        supported = SUPPORTED_FUNCTIONS
    )]
    UnsupportedFunction {
        /// The expression, or at most 80 characters of it around the name (`…` marks a cut).
        expression: String,
        /// The offending function name (its first 32 characters).
        name: String,
        /// 1-based character column where the name starts.
        column: usize,
    },
    /// The expression nests operations more deeply than [`NESTING_LIMIT`].
    #[error(
        "expression {expression:?} is nested too deeply at column {column} (more than {limit} \
         levels of parentheses, calls, signs and operators waiting for their right-hand side)"
    )]
    TooDeeplyNested {
        /// The expression, or at most 80 characters of it around the fault (`…` marks a cut).
        expression: String,
        /// The deepest nesting accepted.
        limit: usize,
        /// 1-based character column where the limit was passed.
        column: usize,
    },
    /// The position given by the expression at `t = 0` is infinite or NaN.
    #[error("expression {expression:?} is not finite at t = 0 (it gives {value})")]
    NonFiniteAtStart {
        /// The expression (at most 80 characters of it).
        expression: String,
        /// The value at `t = 0`.
        value: f64,
    },
    /// The velocity or acceleration given by the expression is infinite or NaN at a time where
    /// it was checked (see [`ExpressionTrajectory::check_finite_at`]).
    #[error(
        "the {quantity} of expression {expression:?} is not finite at t = {time} s (it gives {value})"
    )]
    NonFiniteDerivative {
        /// The expression (at most 80 characters of it).
        expression: String,
        /// `"position"`, `"velocity"` or `"acceleration"`.
        quantity: &'static str,
        /// The time checked, s.
        time: f64,
        /// The value there.
        value: f64,
    },
    /// The times and positions given for a sampled trajectory differ in number.
    #[error("sample count mismatch: {times} times but {positions} positions")]
    SampleCountMismatch {
        /// Number of times given.
        times: usize,
        /// Number of positions given.
        positions: usize,
    },
    /// A sampled trajectory needs at least two samples.
    #[error("too few samples: {count} given, at least 2 needed")]
    TooFewSamples {
        /// Number of samples given.
        count: usize,
    },
    /// A sample time or position is infinite or NaN.
    #[error("sample {index} is not finite (time {time}, position {position})")]
    NonFiniteSample {
        /// Index of the sample.
        index: usize,
        /// Its time.
        time: f64,
        /// Its position.
        position: f64,
    },
    /// Sample times do not strictly increase.
    #[error(
        "sample times must strictly increase, but sample {index} at time {time} follows time {previous}"
    )]
    NonIncreasingTimes {
        /// Index of the first sample whose time is not after its predecessor's.
        index: usize,
        /// Its time.
        time: f64,
        /// The predecessor's time.
        previous: f64,
    },
    /// The spline through the samples overflows (times extremely close together or
    /// positions extremely large).
    #[error(
        "the spline through the samples is not finite (samples too close together or too large)"
    )]
    NonFiniteSpline,
}

/// Holds one position: zero velocity and acceleration at all times.
///
/// ```
/// use vdc_dynamics::trajectory::{ConstantTrajectory, JointTrajectory};
///
/// let elbow = ConstantTrajectory(0.5);
/// assert_eq!(elbow.evaluate(3.0).position, 0.5);
/// assert_eq!(elbow.evaluate(3.0).velocity, 0.0);
/// ```
///
/// Default: held at 0.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ConstantTrajectory(pub f64);

impl JointTrajectory for ConstantTrajectory {
    fn evaluate(&self, _t: f64) -> DesiredState {
        DesiredState {
            position: self.0,
            velocity: 0.0,
            acceleration: 0.0,
        }
    }
}

/// Function names accepted in expressions, for error messages.
const SUPPORTED_FUNCTIONS: &str = "sin, cos, tan, asin, acos, atan, sinh, cosh, tanh, asinh, acosh, atanh, exp, ln, log, log2, log10, sqrt";

#[cfg(test)]
mod tests {
    use super::*;

    const TIMES: [f64; 7] = [0.0, 0.3, 0.7, 1.3, 2.5, 5.0, 9.9];

    #[test]
    fn constant_holds_position() {
        let hold = ConstantTrajectory(-0.25);
        for t in TIMES {
            assert_eq!(
                hold.evaluate(t),
                DesiredState {
                    position: -0.25,
                    velocity: 0.0,
                    acceleration: 0.0
                }
            );
        }
    }

    #[test]
    fn trajectories_work_as_trait_objects() {
        let joints: Vec<Box<dyn JointTrajectory>> = vec![
            Box::new(ConstantTrajectory(1.0)),
            Box::new(ExpressionTrajectory::parse("2*t").unwrap()),
            Box::new(SampledTrajectory::new(&[0.0, 1.0], &[0.0, 3.0]).unwrap()),
            Box::new(ClosureTrajectory::new(|t: f64| DesiredState {
                position: t,
                ..DesiredState::default()
            })),
        ];
        let positions: Vec<f64> = joints.iter().map(|j| j.evaluate(0.5).position).collect();
        assert_eq!(positions, [1.0, 1.0, 1.5, 0.5]);
    }
}
