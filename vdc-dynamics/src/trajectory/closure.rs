//! A trajectory given by a Rust function of time.

use std::fmt;

use super::{DesiredState, JointTrajectory};

/// A trajectory given by a Rust function of time.
///
/// The function supplies position, velocity and acceleration itself; it must not
/// allocate if the trajectory is used in an allocation-free control loop.
///
/// ```
/// use vdc_dynamics::trajectory::{ClosureTrajectory, DesiredState, JointTrajectory};
///
/// let ramp = ClosureTrajectory::new(|t: f64| DesiredState {
///     position: 0.1 * t,
///     velocity: 0.1,
///     acceleration: 0.0,
/// });
/// assert_eq!(ramp.evaluate(2.0).position, 0.2);
/// ```
#[derive(Clone, Copy)]
pub struct ClosureTrajectory<F> {
    function: F,
}

impl<F> ClosureTrajectory<F>
where
    F: Fn(f64) -> DesiredState + Send + Sync,
{
    /// Wraps `function`, which maps a time in seconds to the desired state.
    pub fn new(function: F) -> Self {
        Self { function }
    }
}

impl<F> fmt::Debug for ClosureTrajectory<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ClosureTrajectory").finish_non_exhaustive()
    }
}

impl<F> JointTrajectory for ClosureTrajectory<F>
where
    F: Fn(f64) -> DesiredState + Send + Sync,
{
    fn evaluate(&self, t: f64) -> DesiredState {
        (self.function)(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closure_is_called_and_debug_prints() {
        let offset = 0.5;
        let swing = ClosureTrajectory::new(move |t: f64| DesiredState {
            position: offset + t.sin(),
            velocity: t.cos(),
            acceleration: -t.sin(),
        });
        assert_eq!(swing.evaluate(0.0).position, 0.5);
        assert_eq!(swing.evaluate(0.0).velocity, 1.0);
        assert_eq!(format!("{swing:?}"), "ClosureTrajectory { .. }");
    }
}
