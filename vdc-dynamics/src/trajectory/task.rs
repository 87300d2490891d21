//! Desired poses of a frame in space: where an end effector should be at time `t`, with its twist and its
//! acceleration, in world coordinates.

use std::fmt;

use nalgebra::{Matrix3, Rotation3, Vector3};
use vdc_graph::spatial::Transform;

use super::{ExpressionTrajectory, JointTrajectory, TrajectoryError};

/// The desired pose of a frame at one instant, with its first two time derivatives, all in world
/// coordinates: the origin's position, velocity and acceleration (m, m/s, m/s²) and the frame's rotation
/// `^I R_E`, angular velocity `ω` (`Ṙ = [ω]× R`, rad/s) and angular acceleration `ω̇` (rad/s²).
///
/// Default: at the world origin, aligned with the world, at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskState {
    /// Desired position of the frame's origin.
    pub position: Vector3<f64>,
    /// Desired orientation `^I R_E`.
    pub rotation: Matrix3<f64>,
    /// Desired velocity of the origin.
    pub velocity: Vector3<f64>,
    /// Desired angular velocity.
    pub angular_velocity: Vector3<f64>,
    /// Desired acceleration of the origin.
    pub acceleration: Vector3<f64>,
    /// Desired angular acceleration.
    pub angular_acceleration: Vector3<f64>,
}

impl Default for TaskState {
    fn default() -> Self {
        TaskState::at_rest(&Transform::identity())
    }
}

impl TaskState {
    /// Holding the pose `pose` (`^I T_E`): no velocity, no acceleration.
    pub fn at_rest(pose: &Transform) -> TaskState {
        TaskState {
            position: pose.translation,
            rotation: pose.rotation,
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        self.rotation.iter().all(|x| x.is_finite())
            && [
                self.position,
                self.velocity,
                self.angular_velocity,
                self.acceleration,
                self.angular_acceleration,
            ]
            .iter()
            .all(|v| v.iter().all(|x| x.is_finite()))
    }
}

/// A desired trajectory of one frame in space (a task), as [`JointTrajectory`] is of one joint.
///
/// Implementations must not allocate in [`evaluate`](TaskTrajectory::evaluate): it is called from the
/// control loop at every step.
pub trait TaskTrajectory: Send + Sync + fmt::Debug {
    /// Desired pose, twist and acceleration at time `t` (seconds), world coordinates.
    fn evaluate(&self, t: f64) -> TaskState;

    /// Told once, before the run, the pose `^I T_E` the frame has at `t = 0`: a trajectory relative to
    /// the start, or one that holds the start's orientation, anchors itself there. The default ignores it.
    fn start_at(&mut self, _start: &Transform) {}
}

/// A task given by a Rust function of time, which supplies the pose and its derivatives itself; it must
/// not allocate if the controller is used in an allocation-free loop.
///
/// ```
/// use vdc_dynamics::trajectory::{ClosureTask, TaskState, TaskTrajectory};
/// use vdc_graph::nalgebra::Vector3;
///
/// // The origin along x at 0.1 m/s, orientation aligned with the world.
/// let line = ClosureTask::new(|t: f64| TaskState {
///     position: Vector3::new(0.1 * t, 0.0, 0.5),
///     velocity: Vector3::new(0.1, 0.0, 0.0),
///     ..TaskState::default()
/// });
/// assert_eq!(line.evaluate(2.0).position.x, 0.2);
/// ```
#[derive(Clone, Copy)]
pub struct ClosureTask<F> {
    function: F,
}

impl<F> ClosureTask<F>
where
    F: Fn(f64) -> TaskState + Send + Sync,
{
    /// Wraps `function`, which maps a time in seconds to the desired pose and its derivatives.
    pub fn new(function: F) -> Self {
        Self { function }
    }
}

impl<F> fmt::Debug for ClosureTask<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ClosureTask").finish_non_exhaustive()
    }
}

impl<F> TaskTrajectory for ClosureTask<F>
where
    F: Fn(f64) -> TaskState + Send + Sync,
{
    fn evaluate(&self, t: f64) -> TaskState {
        (self.function)(t)
    }
}

/// A task given coordinate by coordinate: the origin's world `x, y, z` and the orientation's roll, pitch
/// and yaw (`R = Rz(yaw) Ry(pitch) Rx(roll)`, the URDF convention), each a [`JointTrajectory`] in `t` —
/// formulas ([`PoseTrajectory::from_formulas`]) or sampled waypoints — whose derivatives give the twist
/// and the acceleration exactly.
///
/// - Without a position the position the frame has at `t = 0` is held; without angles, its orientation.
/// - `relative`: the position is a displacement from the start, `p_d = p_0 + p(t)`, and the angles a
///   rotation in world axes applied to the start's orientation, `R_d = R(t) R_0`.
///
/// The angles only describe the desired orientation: the controller's orientation error is taken on
/// SO(3), so a pitch of ±π/2 is no singularity of the task.
///
/// ```
/// use vdc_dynamics::trajectory::{PoseTrajectory, TaskTrajectory};
/// use vdc_graph::Transform;
///
/// let mut circle = PoseTrajectory::from_formulas(["0.1*cos(t)", "0.1*sin(t)", "0"], None)?
///     .relative(true);
/// circle.start_at(&Transform::from_xyz_rpy([0.5, 0.0, 0.3], [0.0, 0.0, 0.0]));
/// let at = circle.evaluate(0.0);
/// assert!((at.position.x - 0.6).abs() < 1e-15 && (at.velocity.y - 0.1).abs() < 1e-15);
/// # Ok::<(), vdc_dynamics::trajectory::TrajectoryError>(())
/// ```
#[derive(Debug)]
pub struct PoseTrajectory {
    position: Option<[Box<dyn JointTrajectory>; 3]>,
    rpy: Option<[Box<dyn JointTrajectory>; 3]>,
    relative: bool,
    start: Transform,
}

impl PoseTrajectory {
    /// A task from its coordinate trajectories: if given, the origin's `x, y, z` (m) and roll, pitch
    /// and yaw (rad). Absolute (world coordinates) unless [`PoseTrajectory::relative`] says otherwise.
    pub fn new(
        position: Option<[Box<dyn JointTrajectory>; 3]>,
        rpy: Option<[Box<dyn JointTrajectory>; 3]>,
    ) -> PoseTrajectory {
        PoseTrajectory {
            position,
            rpy,
            relative: false,
            start: Transform::identity(),
        }
    }

    /// A task from formulas in `t` (the syntax of [`ExpressionTrajectory`]).
    ///
    /// # Errors
    ///
    /// The first formula that does not parse, or whose value or derivatives are not finite at `t = 0`.
    pub fn from_formulas(
        position: [&str; 3],
        rpy: Option<[&str; 3]>,
    ) -> Result<PoseTrajectory, TrajectoryError> {
        let rpy = rpy.map(parse_three).transpose()?;
        Ok(PoseTrajectory::new(Some(parse_three(position)?), rpy))
    }

    /// Makes the position a displacement from the start and the angles a rotation of the start's
    /// orientation (see the type's documentation).
    pub fn relative(mut self, relative: bool) -> PoseTrajectory {
        self.relative = relative;
        self
    }

    /// The pose the trajectory is anchored at (identity until [`TaskTrajectory::start_at`]).
    pub fn start(&self) -> &Transform {
        &self.start
    }
}

impl TaskTrajectory for PoseTrajectory {
    fn evaluate(&self, t: f64) -> TaskState {
        let mut state = TaskState::at_rest(&self.start);
        if let Some([x, y, z]) = &self.position {
            let (x, y, z) = (x.evaluate(t), y.evaluate(t), z.evaluate(t));
            state.position = Vector3::new(x.position, y.position, z.position);
            state.velocity = Vector3::new(x.velocity, y.velocity, z.velocity);
            state.acceleration = Vector3::new(x.acceleration, y.acceleration, z.acceleration);
            if self.relative {
                state.position += self.start.translation;
            }
        }
        if let Some([roll, pitch, yaw]) = &self.rpy {
            let angles = [roll.evaluate(t), pitch.evaluate(t), yaw.evaluate(t)];
            let (rotation, omega, alpha) = rpy_motion(&angles);
            state.rotation = if self.relative {
                rotation * self.start.rotation
            } else {
                rotation
            };
            // R_d = R(t) R_0 with R_0 constant turns at R(t)'s world angular velocity.
            state.angular_velocity = omega;
            state.angular_acceleration = alpha;
        }
        state
    }

    fn start_at(&mut self, start: &Transform) {
        self.start = *start;
    }
}

/// Three formulas in `t`, each finite with its derivatives at `t = 0`.
pub(crate) fn parse_three(
    texts: [&str; 3],
) -> Result<[Box<dyn JointTrajectory>; 3], TrajectoryError> {
    let parse = |text: &str| -> Result<Box<dyn JointTrajectory>, TrajectoryError> {
        let formula = ExpressionTrajectory::parse(text)?;
        formula.check_finite_at(0.0)?;
        Ok(Box::new(formula))
    };
    let [a, b, c] = texts;
    Ok([parse(a)?, parse(b)?, parse(c)?])
}

/// `R = Rz(y) Ry(p) Rx(r)` with its world angular velocity and acceleration from the angles' jets. With
/// `a = Rz(y) ŷ` and `b = Rz(y) Ry(p) x̂` (the pitch and roll axes in world coordinates):
///
/// ```text
/// ω = ẏ ẑ + ṗ a + ṙ b
/// ω̇ = ÿ ẑ + p̈ a + ṗ (ẏ ẑ × a) + r̈ b + ṙ ((ẏ ẑ + ṗ a) × b)
/// ```
///
/// since `a` turns with `ẏ ẑ` and `b` with `ẏ ẑ + ṗ a`.
fn rpy_motion(angles: &[super::DesiredState; 3]) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    let [r, p, y] = angles;
    let rotation = Rotation3::from_euler_angles(r.position, p.position, y.position).into_inner();
    let z = Vector3::z();
    let (sy, cy) = y.position.sin_cos();
    let (sp, cp) = p.position.sin_cos();
    let a = Vector3::new(-sy, cy, 0.0);
    let b = Vector3::new(cy * cp, sy * cp, -sp);
    let yaw_rate = z * y.velocity;
    let frame_rate = yaw_rate + a * p.velocity;
    let omega = frame_rate + b * r.velocity;
    let alpha = z * y.acceleration
        + a * p.acceleration
        + yaw_rate.cross(&a) * p.velocity
        + b * r.acceleration
        + frame_rate.cross(&b) * r.velocity;
    (rotation, omega, alpha)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `vee(Ṙ Rᵀ)` by central differences of the rotation, and the derivative of that by differences
    /// of it in turn: the oracle for the closed-form ω and ω̇.
    #[test]
    fn angular_velocity_and_acceleration_equal_finite_differences() {
        let task = PoseTrajectory::from_formulas(
            ["0.2*t", "sin(t)", "t^2"],
            Some(["0.3*sin(2*t)", "1.2*cos(t)", "0.5*t + 0.2*t^2"]),
        )
        .unwrap();
        let h = 1e-5;
        let omega_fd = |t: f64| {
            let (plus, minus) = (task.evaluate(t + h).rotation, task.evaluate(t - h).rotation);
            let w = (plus - minus) / (2.0 * h) * task.evaluate(t).rotation.transpose();
            Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)])
        };
        let mut worst: f64 = 0.0;
        for t in [0.0, 0.4, 1.1, 2.7] {
            let at = task.evaluate(t);
            worst = worst.max((at.angular_velocity - omega_fd(t)).amax());
            let alpha_fd = (task.evaluate(t + h).angular_velocity
                - task.evaluate(t - h).angular_velocity)
                / (2.0 * h);
            worst = worst.max((at.angular_acceleration - alpha_fd).amax());
            assert!((at.velocity.y - t.cos()).abs() < 1e-12);
            assert!((at.acceleration.z - 2.0).abs() < 1e-12);
        }
        // Central differences, h = 1e-5: truncation ~h² and round-off ~1e-16/h. Measured 1.9e-10;
        // tolerance 6e-10.
        assert!(worst < 6e-10, "worst {worst:e}");
    }

    #[test]
    fn relative_tasks_start_at_the_start_and_omitted_angles_hold_it() {
        let start = Transform::from_xyz_rpy([0.4, -0.1, 0.8], [0.3, -0.7, 1.9]);
        let mut turn = PoseTrajectory::from_formulas(["0", "0", "0"], Some(["0", "0", "t"]))
            .unwrap()
            .relative(true);
        turn.start_at(&start);
        let at = turn.evaluate(0.0);
        assert!((at.rotation - start.rotation).amax() < 1e-15);
        assert!((at.position - start.translation).amax() < 1e-15);
        assert!((at.angular_velocity - Vector3::z()).amax() < 1e-15);
        let mut hold = PoseTrajectory::from_formulas(["0.5", "0", "t"], None).unwrap();
        hold.start_at(&start);
        let at = hold.evaluate(2.0);
        assert_eq!(at.rotation, start.rotation);
        assert_eq!(at.position, Vector3::new(0.5, 0.0, 2.0));
        assert_eq!(at.angular_velocity, Vector3::zeros());
        let mut still = PoseTrajectory::new(None, None).relative(true);
        still.start_at(&start);
        assert_eq!(still.evaluate(3.0), TaskState::at_rest(&start));
    }

    #[test]
    fn bad_formulas_are_errors_and_closures_debug_print() {
        let err = PoseTrajectory::from_formulas(["0", "sqrt(t)", "0"], None).unwrap_err();
        assert!(err.to_string().contains("velocity"), "{err}");
        let still = ClosureTask::new(|_| TaskState::default());
        assert_eq!(format!("{still:?}"), "ClosureTask { .. }");
        assert!(still.evaluate(1.0).is_finite());
        let bad = TaskState {
            velocity: Vector3::new(f64::NAN, 0.0, 0.0),
            ..TaskState::default()
        };
        assert!(!bad.is_finite());
    }
}
