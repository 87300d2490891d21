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
        "the simulation diverged at t = {} s: {what} of joint '{joint}' is no longer finite or bounded{}", short_time(*.time), cause_suffix(.cause)
    )]
    Diverged {
        /// Simulation time.
        time: f64,
        /// Which quantity.
        what: &'static str,
        /// The joint's name.
        joint: String,
        /// What the simulator found to be the cause (the gains against the control rate, or the plant's
        /// integration step); empty when the plant ran alone.
        cause: String,
    },
}

/// `; cause: …` for a non-empty cause.
fn cause_suffix(cause: &str) -> String {
    if cause.is_empty() {
        String::new()
    } else {
        format!("; cause: {cause}")
    }
}

/// A time for messages: at most nine decimals, trailing zeros dropped, so that the sum of many control
/// periods reads `0.028`, not `0.028000000000000018` (nanosecond resolution is finer than any period).
pub fn short_time(t: f64) -> String {
    if !t.is_finite() || t.abs() >= 1e12 {
        return format!("{t}");
    }
    let text = format!("{t:.9}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    match text {
        "-0" => "0".to_string(),
        _ => text.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_print_short() {
        assert_eq!(short_time(0.028000000000000018), "0.028");
        assert_eq!(short_time(1.0), "1");
        assert_eq!(short_time(0.0), "0");
        assert_eq!(short_time(-1e-12), "0");
        assert_eq!(short_time(12.5), "12.5");
        assert_eq!(short_time(1e-6), "0.000001");
        let diverged = DynamicsError::Diverged {
            time: 0.1 + 0.2,
            what: "q",
            joint: "j".to_string(),
            cause: String::new(),
        };
        assert!(diverged.to_string().contains("at t = 0.3 s:"), "{diverged}");
    }
}
