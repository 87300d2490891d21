//! A cubic spline through `(time, position)` samples: natural, or with given end velocities.

use super::{DesiredState, JointTrajectory, TrajectoryError};

/// A natural cubic spline through `(time, position)` samples.
///
/// Position, velocity and acceleration are continuous; the acceleration is zero at
/// the first and last sample (the "natural" end condition). Before the first sample
/// the trajectory holds the first position, after the last it holds the last one,
/// with zero velocity and acceleration.
///
/// ```
/// use vdc_dynamics::trajectory::{JointTrajectory, SampledTrajectory};
///
/// let wrist = SampledTrajectory::new(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0])?;
/// assert!((wrist.evaluate(1.0).position - 1.0).abs() < 1e-12);
/// assert_eq!(wrist.evaluate(5.0).position, 0.0);
/// # Ok::<(), vdc_dynamics::trajectory::TrajectoryError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct SampledTrajectory {
    times: Vec<f64>,
    positions: Vec<f64>,
    /// Second derivative of the spline at each sample.
    curvatures: Vec<f64>,
}

impl SampledTrajectory {
    /// Builds the spline through the samples `(times[i], positions[i])`.
    ///
    /// # Errors
    ///
    /// A [`TrajectoryError`] when the slices differ in length, hold fewer than two
    /// samples, contain a non-finite value or times that do not strictly increase.
    pub fn new(times: &[f64], positions: &[f64]) -> Result<Self, TrajectoryError> {
        check_samples(times, positions)?;
        Self::with_curvatures(
            times,
            positions,
            natural_spline_curvatures(times, positions),
        )
    }

    /// Builds the cubic spline through the samples whose velocity is `start_velocity` at the first
    /// sample and `end_velocity` at the last (the "clamped" end condition) instead of a zero
    /// acceleration there. With both 0 the trajectory starts and ends at rest, so that holding the
    /// last position afterwards keeps the velocity continuous.
    ///
    /// ```
    /// use vdc_dynamics::trajectory::{JointTrajectory, SampledTrajectory};
    ///
    /// let reach = SampledTrajectory::clamped(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.5], 0.0, 0.0)?;
    /// assert_eq!(reach.evaluate(0.0).velocity, 0.0);
    /// assert!(reach.evaluate(2.0).velocity.abs() < 1e-12);
    /// # Ok::<(), vdc_dynamics::trajectory::TrajectoryError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// As [`SampledTrajectory::new`], and [`TrajectoryError::NonFiniteSpline`] for a non-finite end
    /// velocity.
    pub fn clamped(
        times: &[f64],
        positions: &[f64],
        start_velocity: f64,
        end_velocity: f64,
    ) -> Result<Self, TrajectoryError> {
        check_samples(times, positions)?;
        let curvatures = clamped_spline_curvatures(times, positions, start_velocity, end_velocity);
        Self::with_curvatures(times, positions, curvatures)
    }

    /// The spline of checked samples with the given second derivatives at them.
    fn with_curvatures(
        times: &[f64],
        positions: &[f64],
        curvatures: Vec<f64>,
    ) -> Result<Self, TrajectoryError> {
        if curvatures.iter().any(|c| !c.is_finite()) {
            return Err(TrajectoryError::NonFiniteSpline);
        }
        Ok(Self {
            times: times.to_vec(),
            positions: positions.to_vec(),
            curvatures,
        })
    }

    /// Time of the first sample.
    pub fn start_time(&self) -> f64 {
        self.times[0]
    }

    /// Time of the last sample.
    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }
}

impl JointTrajectory for SampledTrajectory {
    fn evaluate(&self, t: f64) -> DesiredState {
        let last = self.times.len() - 1;
        let hold = |position| DesiredState {
            position,
            velocity: 0.0,
            acceleration: 0.0,
        };
        if t < self.times[0] {
            return hold(self.positions[0]);
        }
        if t > self.times[last] {
            return hold(self.positions[last]);
        }
        // Index of the interval [times[i], times[i + 1]] holding t; the last sample
        // itself belongs to the last interval.
        let i = self
            .times
            .partition_point(|&time| time <= t)
            .saturating_sub(1)
            .min(last - 1);
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let (q0, q1) = (self.positions[i], self.positions[i + 1]);
        let (c0, c1) = (self.curvatures[i], self.curvatures[i + 1]);
        let h = t1 - t0;
        let a = (t1 - t) / h;
        let b = (t - t0) / h;
        DesiredState {
            position: a * q0 + b * q1 + ((a * a * a - a) * c0 + (b * b * b - b) * c1) * h * h / 6.0,
            velocity: (q1 - q0) / h
                + ((3.0 * b * b - 1.0) * c1 - (3.0 * a * a - 1.0) * c0) * h / 6.0,
            acceleration: a * c0 + b * c1,
        }
    }
}

/// Refuses samples no spline goes through: lengths that differ, fewer than two, a non-finite number,
/// times that do not strictly increase.
fn check_samples(times: &[f64], positions: &[f64]) -> Result<(), TrajectoryError> {
    if times.len() != positions.len() {
        return Err(TrajectoryError::SampleCountMismatch {
            times: times.len(),
            positions: positions.len(),
        });
    }
    if times.len() < 2 {
        return Err(TrajectoryError::TooFewSamples { count: times.len() });
    }
    for (index, (&time, &position)) in times.iter().zip(positions).enumerate() {
        if !time.is_finite() || !position.is_finite() {
            return Err(TrajectoryError::NonFiniteSample {
                index,
                time,
                position,
            });
        }
    }
    for (index, pair) in times.windows(2).enumerate() {
        if pair[1] <= pair[0] {
            return Err(TrajectoryError::NonIncreasingTimes {
                index: index + 1,
                time: pair[1],
                previous: pair[0],
            });
        }
    }
    Ok(())
}

/// Second derivatives `M_i` at the samples of the cubic spline through them with velocities `v_0`, `v_1`
/// at the ends. With `h_i` the interval widths and `s_i` their slopes, continuity of the velocity at the
/// interior samples and the end velocities give the tridiagonal, diagonally dominant system
///
/// ```text
/// 2 h_0 M_0 + h_0 M_1                                = 6 (s_0 − v_0)
/// h_(i−1) M_(i−1) + 2 (h_(i−1) + h_i) M_i + h_i M_(i+1) = 6 (s_i − s_(i−1))
/// h_(n−2) M_(n−2) + 2 h_(n−2) M_(n−1)                = 6 (v_1 − s_(n−2))
/// ```
///
/// solved by forward elimination and back substitution.
fn clamped_spline_curvatures(times: &[f64], positions: &[f64], v0: f64, v1: f64) -> Vec<f64> {
    let n = times.len();
    let width = |i: usize| times[i + 1] - times[i];
    let slope = |i: usize| (positions[i + 1] - positions[i]) / width(i);
    // Row i: lower[i] M_(i−1) + diagonal[i] M_i + upper[i] M_(i+1) = rhs[i].
    let row = |i: usize| -> (f64, f64, f64, f64) {
        if i == 0 {
            (0.0, 2.0 * width(0), width(0), 6.0 * (slope(0) - v0))
        } else if i == n - 1 {
            let h = width(n - 2);
            (h, 2.0 * h, 0.0, 6.0 * (v1 - slope(n - 2)))
        } else {
            let (below, above) = (width(i - 1), width(i));
            (
                below,
                2.0 * (below + above),
                above,
                6.0 * (slope(i) - slope(i - 1)),
            )
        }
    };
    // After elimination, row i reads: M_i + upper[i] M_(i+1) = rhs[i].
    let mut upper = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    for i in 0..n {
        let (lower, diagonal, up, right) = row(i);
        let (previous_upper, previous_rhs) = if i == 0 {
            (0.0, 0.0)
        } else {
            (upper[i - 1], rhs[i - 1])
        };
        let pivot = diagonal - lower * previous_upper;
        upper[i] = up / pivot;
        rhs[i] = (right - lower * previous_rhs) / pivot;
    }
    let mut curvatures = vec![0.0; n];
    curvatures[n - 1] = rhs[n - 1];
    for i in (0..n - 1).rev() {
        curvatures[i] = rhs[i] - upper[i] * curvatures[i + 1];
    }
    curvatures
}

/// Second derivatives at the samples of the natural cubic spline through them.
///
/// Continuity of the first derivative at each interior sample gives a tridiagonal,
/// diagonally dominant system, solved by forward elimination and back substitution.
fn natural_spline_curvatures(times: &[f64], positions: &[f64]) -> Vec<f64> {
    let n = times.len();
    let mut curvatures = vec![0.0; n];
    if n < 3 {
        return curvatures;
    }
    let width = |i: usize| times[i + 1] - times[i];
    let slope = |i: usize| (positions[i + 1] - positions[i]) / width(i);
    // After elimination, row i reads: curvature[i] + upper[i] * curvature[i + 1] = rhs[i].
    let mut upper = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    for i in 1..n - 1 {
        let below = width(i - 1);
        let above = width(i);
        let diagonal = 2.0 * (below + above) - below * upper[i - 1];
        upper[i] = above / diagonal;
        rhs[i] = (6.0 * (slope(i) - slope(i - 1)) - below * rhs[i - 1]) / diagonal;
    }
    for i in (1..n - 1).rev() {
        curvatures[i] = rhs[i] - upper[i] * curvatures[i + 1];
    }
    curvatures
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_close(actual: f64, expected: f64, tolerance: f64, what: &str) {
        assert!(
            (actual - expected).abs() <= tolerance,
            "{what}: got {actual}, expected {expected} (difference {})",
            (actual - expected).abs()
        );
    }

    fn cubic(t: f64) -> f64 {
        t * t * t - 2.0 * t * t + 0.5 * t + 1.0
    }

    fn cubic_spline(samples: usize) -> SampledTrajectory {
        let times: Vec<f64> = (0..samples)
            .map(|i| 2.0 * i as f64 / (samples - 1) as f64)
            .collect();
        let positions: Vec<f64> = times.iter().map(|&t| cubic(t)).collect();
        SampledTrajectory::new(&times, &positions).unwrap()
    }

    #[test]
    fn spline_passes_through_samples() {
        let times = [0.0, 0.4, 1.0, 1.7, 3.0];
        let positions = [0.2, -0.1, 0.5, 0.45, 1.0];
        let spline = SampledTrajectory::new(&times, &positions).unwrap();
        for (&t, &q) in times.iter().zip(&positions) {
            assert_close(
                spline.evaluate(t).position,
                q,
                1e-12,
                &format!("sample at {t}"),
            );
        }
        assert_eq!(spline.start_time(), 0.0);
        assert_eq!(spline.end_time(), 3.0);
    }

    #[test]
    fn spline_reproduces_a_cubic_in_the_interior() {
        let spline = cubic_spline(41);
        // The natural end condition (zero acceleration) differs from the cubic's, an
        // error that decays quickly away from the ends.
        for i in 0..=20 {
            let t = 0.5 + i as f64 * 0.05;
            let got = spline.evaluate(t);
            assert_close(got.position, cubic(t), 1e-6, &format!("position at {t}"));
            assert_close(
                got.velocity,
                3.0 * t * t - 4.0 * t + 0.5,
                1e-4,
                &format!("velocity at {t}"),
            );
            assert_close(
                got.acceleration,
                6.0 * t - 4.0,
                1e-2,
                &format!("acceleration at {t}"),
            );
        }
    }

    #[test]
    fn spline_reproduces_a_line_exactly() {
        let times = [0.0, 0.5, 2.0, 2.2];
        let positions: Vec<f64> = times.iter().map(|t| 1.0 - 0.5 * t).collect();
        let spline = SampledTrajectory::new(&times, &positions).unwrap();
        for t in [0.1, 0.9, 2.1] {
            let got = spline.evaluate(t);
            assert_close(got.position, 1.0 - 0.5 * t, 1e-12, "position");
            assert_close(got.velocity, -0.5, 1e-12, "velocity");
            assert_close(got.acceleration, 0.0, 1e-12, "acceleration");
        }
    }

    #[test]
    fn spline_derivatives_are_continuous_at_samples() {
        let times = [0.0, 0.4, 1.0, 1.7, 3.0];
        let positions = [0.2, -0.1, 0.5, 0.45, 1.0];
        let spline = SampledTrajectory::new(&times, &positions).unwrap();
        let epsilon = 1e-9;
        for &t in &times[1..times.len() - 1] {
            let before = spline.evaluate(t - epsilon);
            let after = spline.evaluate(t + epsilon);
            assert_close(before.position, after.position, 1e-8, "position");
            assert_close(before.velocity, after.velocity, 1e-7, "velocity");
            assert_close(
                before.acceleration,
                after.acceleration,
                1e-6,
                "acceleration",
            );
        }
        // Natural end condition.
        assert_close(spline.evaluate(0.0).acceleration, 0.0, 1e-12, "start");
        assert_close(spline.evaluate(3.0).acceleration, 0.0, 1e-12, "end");
    }

    #[test]
    fn spline_derivatives_match_differences() {
        let spline = cubic_spline(9);
        let h = 1e-6;
        for t in [0.1, 0.77, 1.5, 1.93] {
            let at = |t| spline.evaluate(t);
            let velocity = (at(t + h).position - at(t - h).position) / (2.0 * h);
            let acceleration = (at(t + h).velocity - at(t - h).velocity) / (2.0 * h);
            assert_close(at(t).velocity, velocity, 1e-6, "velocity");
            assert_close(at(t).acceleration, acceleration, 1e-5, "acceleration");
        }
    }

    #[test]
    fn spline_holds_outside_its_range() {
        let spline = SampledTrajectory::new(&[1.0, 2.0, 4.0], &[3.0, 5.0, 4.0]).unwrap();
        let rest = |position| DesiredState {
            position,
            velocity: 0.0,
            acceleration: 0.0,
        };
        assert_eq!(spline.evaluate(0.0), rest(3.0));
        assert_eq!(spline.evaluate(-1e9), rest(3.0));
        assert_eq!(spline.evaluate(4.5), rest(4.0));
        assert_eq!(spline.evaluate(f64::INFINITY), rest(4.0));
        assert!(spline.evaluate(f64::NAN).position.is_nan());
    }

    #[test]
    fn two_samples_interpolate_linearly() {
        let spline = SampledTrajectory::new(&[0.0, 2.0], &[1.0, 2.0]).unwrap();
        let middle = spline.evaluate(1.0);
        assert_close(middle.position, 1.5, 1e-15, "position");
        assert_close(middle.velocity, 0.5, 1e-15, "velocity");
        assert_eq!(middle.acceleration, 0.0);
    }

    #[test]
    fn bad_samples_are_rejected() {
        assert_eq!(
            SampledTrajectory::new(&[0.0, 1.0], &[0.0]).unwrap_err(),
            TrajectoryError::SampleCountMismatch {
                times: 2,
                positions: 1
            }
        );
        assert_eq!(
            SampledTrajectory::new(&[0.0], &[0.0]).unwrap_err(),
            TrajectoryError::TooFewSamples { count: 1 }
        );
        assert_eq!(
            SampledTrajectory::new(&[], &[]).unwrap_err(),
            TrajectoryError::TooFewSamples { count: 0 }
        );
        assert!(matches!(
            SampledTrajectory::new(&[0.0, f64::NAN], &[0.0, 1.0]).unwrap_err(),
            TrajectoryError::NonFiniteSample { index: 1, .. }
        ));
        assert!(matches!(
            SampledTrajectory::new(&[0.0, 1.0], &[f64::INFINITY, 1.0]).unwrap_err(),
            TrajectoryError::NonFiniteSample { index: 0, .. }
        ));
        assert_eq!(
            SampledTrajectory::new(&[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0]).unwrap_err(),
            TrajectoryError::NonIncreasingTimes {
                index: 2,
                time: 1.0,
                previous: 1.0
            }
        );
        assert!(matches!(
            SampledTrajectory::new(&[0.0, 2.0, 1.0], &[0.0, 1.0, 2.0]).unwrap_err(),
            TrajectoryError::NonIncreasingTimes { index: 2, .. }
        ));
    }

    #[test]
    fn a_clamped_spline_is_the_cubic_with_its_end_velocities() {
        // A cubic is the clamped spline through its own samples with its own end velocities: the
        // interpolation is exact everywhere, ends included.
        let times = [0.0, 0.3, 0.8, 1.1, 2.0];
        let positions: Vec<f64> = times.iter().map(|&t| cubic(t)).collect();
        let velocity = |t: f64| 3.0 * t * t - 4.0 * t + 0.5;
        let spline =
            SampledTrajectory::clamped(&times, &positions, velocity(0.0), velocity(2.0)).unwrap();
        for i in 0..=40 {
            let t = 2.0 * f64::from(i) / 40.0;
            let got = spline.evaluate(t);
            assert_close(got.position, cubic(t), 1e-13, &format!("position at {t}"));
            assert_close(
                got.velocity,
                velocity(t),
                1e-12,
                &format!("velocity at {t}"),
            );
            assert_close(
                got.acceleration,
                6.0 * t - 4.0,
                1e-11,
                &format!("acceleration at {t}"),
            );
        }
        // At rest at both ends, through two samples too; then held without a velocity jump.
        for times in [&[0.0, 1.5][..], &[0.0, 0.5, 1.5, 2.0][..]] {
            let positions: Vec<f64> = times.iter().map(|t| t * t).collect();
            let spline = SampledTrajectory::clamped(times, &positions, 0.0, 0.0).unwrap();
            let end = *times.last().unwrap();
            assert_close(spline.evaluate(0.0).velocity, 0.0, 1e-12, "start");
            assert_close(spline.evaluate(end).velocity, 0.0, 1e-12, "end");
            assert_close(
                spline.evaluate(end).position,
                end * end,
                1e-12,
                "last sample",
            );
        }
        assert!(matches!(
            SampledTrajectory::clamped(&[0.0, 1.0], &[0.0, 1.0], f64::NAN, 0.0).unwrap_err(),
            TrajectoryError::NonFiniteSpline
        ));
        assert!(matches!(
            SampledTrajectory::clamped(&[0.0, 0.0], &[0.0, 1.0], 0.0, 0.0).unwrap_err(),
            TrajectoryError::NonIncreasingTimes { .. }
        ));
    }
}
