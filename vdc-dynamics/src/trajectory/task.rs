//! Desired poses of a frame in space: where an end effector should be at time `t`, with its twist and its
//! acceleration, in world coordinates.

use std::fmt;

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use vdc_graph::spatial::Transform;

use super::{ExpressionTrajectory, JointTrajectory, SampledTrajectory, TrajectoryError};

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
    orientation: Option<Orientation>,
    relative: bool,
    start: Transform,
}

/// Where a [`PoseTrajectory`]'s orientation comes from.
#[derive(Debug)]
enum Orientation {
    /// Roll, pitch and yaw, each a trajectory in `t`.
    Angles([Box<dyn JointTrajectory>; 3]),
    /// Rotations at waypoint times, interpolated on SO(3).
    Waypoints(Box<RotationSpline>),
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
            orientation: rpy.map(Orientation::Angles),
            relative: false,
            start: Transform::identity(),
        }
    }

    /// A task through waypoints: at `times[i]` (s, strictly increasing, at least two) the frame's origin
    /// is at `positions[i]` (m) and its orientation is `Rz(yaw) Ry(pitch) Rx(roll)` of `rpy[i]`
    /// (`[roll, pitch, yaw]`, rad); either list may be omitted (that part of the start pose is held).
    /// Between waypoints each coordinate of the position follows a cubic spline that starts and ends at
    /// rest ([`SampledTrajectory::clamped`] with zero end velocities) and the orientation a
    /// [`RotationSpline`]; before the first and after the last waypoint the pose is held there, at rest,
    /// so that the velocity never jumps (the required velocity of VDC must be continuous).
    /// Absolute unless [`PoseTrajectory::relative`].
    ///
    /// # Errors
    ///
    /// Fewer than two times, a list whose length is not that of `times`, a non-finite number, or times
    /// that do not strictly increase.
    pub fn from_waypoints(
        times: &[f64],
        positions: Option<&[[f64; 3]]>,
        rpy: Option<&[[f64; 3]]>,
    ) -> Result<PoseTrajectory, TrajectoryError> {
        let position = match positions {
            Some(points) => {
                let axis = |k: usize| -> Result<Box<dyn JointTrajectory>, TrajectoryError> {
                    let values: Vec<f64> = points.iter().map(|p| p[k]).collect();
                    Ok(Box::new(SampledTrajectory::clamped(
                        times, &values, 0.0, 0.0,
                    )?))
                };
                Some([axis(0)?, axis(1)?, axis(2)?])
            }
            None => None,
        };
        let orientation = match rpy {
            Some(angles) => {
                let rotations: Vec<Matrix3<f64>> = angles
                    .iter()
                    .map(|[r, p, y]| Rotation3::from_euler_angles(*r, *p, *y).into_inner())
                    .collect();
                Some(Orientation::Waypoints(Box::new(RotationSpline::new(
                    times, &rotations,
                )?)))
            }
            None => None,
        };
        // Times are checked by the splines; with neither list they still must be valid.
        if position.is_none() && orientation.is_none() {
            SampledTrajectory::new(times, &vec![0.0; times.len()])?;
        }
        Ok(PoseTrajectory {
            position,
            orientation,
            relative: false,
            start: Transform::identity(),
        })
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
        if let Some(orientation) = &self.orientation {
            let (rotation, omega, alpha) = match orientation {
                Orientation::Angles([roll, pitch, yaw]) => {
                    rpy_motion(&[roll.evaluate(t), pitch.evaluate(t), yaw.evaluate(t)])
                }
                Orientation::Waypoints(spline) => spline.evaluate(t),
            };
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

/// A smooth interpolation of rotations `R_i` at times `t_i` on SO(3), with its exact world angular
/// velocity and acceleration.
///
/// The rotation is written relative to the first one, `R(t) = R_0 exp([φ(t)]×)`, and each component of
/// the rotation vector `φ` follows a cubic spline through `φ_i = log(R_0ᵀ R_i)` that starts and ends at
/// rest ([`SampledTrajectory::clamped`]); so `R(t_i) = R_i`, `R` and `ω` are continuous (zero at the
/// ends) and `ω̇` is continuous between the first and the last time. Of the rotation vectors
/// of `R_0ᵀ R_i` (the one of angle at most π, and those a whole turn longer or shorter along its axis) the
/// one nearest `φ_(i−1)` is taken, so that consecutive waypoints turn the short way and a sequence may
/// turn by more than half a turn in all. With `J_l` the left Jacobian of SO(3)
/// (`d/dt exp([φ]×) = [J_l(φ) φ̇]× exp([φ]×)`):
///
/// ```text
/// J_l(φ) ψ = ψ + a φ × ψ + b φ × (φ × ψ),   a = (1 − cos θ)/θ²,  b = (θ − sin θ)/θ³,  θ = |φ|
/// ω  = R_0 J_l(φ) φ̇
/// ω̇  = R_0 (φ̈ + ȧ c + a ċ + ḃ φ × c + b (φ̇ × c + φ × ċ)),   c = φ × φ̇,  ċ = φ × φ̈
/// ȧ = a′(θ)/θ (φ·φ̇),  ḃ = b′(θ)/θ (φ·φ̇)
/// ```
///
/// (`θ̇ = φ·φ̇/θ`); below θ = 0.1 `a`, `b`, `a′/θ`, `b′/θ` are taken from their series, where the closed
/// forms lose digits. Before the first and after the last time the rotation is held, at rest.
#[derive(Debug, Clone)]
pub struct RotationSpline {
    first: Matrix3<f64>,
    phi: [SampledTrajectory; 3],
}

impl RotationSpline {
    /// The interpolation through `rotations[i]` (`^I R`, orthonormal) at `times[i]`.
    ///
    /// # Errors
    ///
    /// Fewer than two samples, lengths that differ, a non-finite number, or times that do not strictly
    /// increase.
    pub fn new(
        times: &[f64],
        rotations: &[Matrix3<f64>],
    ) -> Result<RotationSpline, TrajectoryError> {
        if times.len() != rotations.len() {
            return Err(TrajectoryError::SampleCountMismatch {
                times: times.len(),
                positions: rotations.len(),
            });
        }
        let Some(first) = rotations.first().copied() else {
            return Err(TrajectoryError::TooFewSamples { count: 0 });
        };
        let mut phi: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(times.len()));
        let mut previous = Vector3::zeros();
        for (index, rotation) in rotations.iter().enumerate() {
            if let Some(&bad) = rotation.iter().find(|x| !x.is_finite()) {
                return Err(TrajectoryError::NonFiniteSample {
                    index,
                    time: times[index],
                    position: bad,
                });
            }
            let relative = first.transpose() * rotation;
            let short =
                UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(relative))
                    .scaled_axis();
            let angle = short.norm();
            let nearest = if angle > 0.0 {
                let turn = short * (std::f64::consts::TAU / angle);
                [short - turn, short, short + turn]
                    .into_iter()
                    .min_by(|a, b| (a - previous).norm().total_cmp(&(b - previous).norm()))
                    .unwrap_or(short)
            } else {
                short
            };
            for k in 0..3 {
                phi[k].push(nearest[k]);
            }
            previous = nearest;
        }
        let [x, y, z] = phi;
        Ok(RotationSpline {
            first,
            phi: [
                SampledTrajectory::clamped(times, &x, 0.0, 0.0)?,
                SampledTrajectory::clamped(times, &y, 0.0, 0.0)?,
                SampledTrajectory::clamped(times, &z, 0.0, 0.0)?,
            ],
        })
    }

    /// `R(t)`, its world angular velocity `ω` and angular acceleration `ω̇` (type documentation).
    pub fn evaluate(&self, t: f64) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        let [x, y, z] = &self.phi;
        let (x, y, z) = (x.evaluate(t), y.evaluate(t), z.evaluate(t));
        let phi = Vector3::new(x.position, y.position, z.position);
        let phi_dot = Vector3::new(x.velocity, y.velocity, z.velocity);
        let phi_ddot = Vector3::new(x.acceleration, y.acceleration, z.acceleration);
        let theta = phi.norm();
        let (a, b, a_rate, b_rate) = left_jacobian_coefficients(theta);
        let c = phi.cross(&phi_dot);
        let c_dot = phi.cross(&phi_ddot);
        let along = phi.dot(&phi_dot);
        let omega = phi_dot + c * a + phi.cross(&c) * b;
        let alpha = phi_ddot
            + c * (a_rate * along)
            + c_dot * a
            + phi.cross(&c) * (b_rate * along)
            + (phi_dot.cross(&c) + phi.cross(&c_dot)) * b;
        let rotation = self.first * Rotation3::new(phi).into_inner();
        (rotation, self.first * omega, self.first * alpha)
    }
}

/// `a = (1 − cos θ)/θ²`, `b = (θ − sin θ)/θ³`, `a′(θ)/θ` and `b′(θ)/θ` ([`RotationSpline`]); below
/// θ = 0.1 from their Taylor series (`a = Σ (−θ²)^k/(2k+2)!`, `b = Σ (−θ²)^k/(2k+3)!`, truncated after
/// θ⁸, whose next terms are below 1e-18 there).
fn left_jacobian_coefficients(theta: f64) -> (f64, f64, f64, f64) {
    let t2 = theta * theta;
    if theta < 0.1 {
        let a = 0.5 - t2 / 24.0 + t2 * t2 / 720.0 - t2 * t2 * t2 / 40_320.0
            + t2 * t2 * t2 * t2 / 3_628_800.0;
        let b = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5_040.0 - t2 * t2 * t2 / 362_880.0
            + t2 * t2 * t2 * t2 / 39_916_800.0;
        let a_rate = -1.0 / 12.0 + t2 / 180.0 - t2 * t2 / 6_720.0 + t2 * t2 * t2 / 453_600.0;
        let b_rate = -1.0 / 60.0 + t2 / 1_260.0 - t2 * t2 / 60_480.0 + t2 * t2 * t2 / 4_989_600.0;
        return (a, b, a_rate, b_rate);
    }
    let (sin, cos) = theta.sin_cos();
    let t4 = t2 * t2;
    (
        (1.0 - cos) / t2,
        (theta - sin) / (t2 * theta),
        (theta * sin - 2.0 * (1.0 - cos)) / t4,
        (1.0 - cos) / t4 - 3.0 * (theta - sin) / (t4 * theta),
    )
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

    /// `vee(Ṙ Rᵀ)` by central differences of the rotation alone.
    fn omega_by_differences(task: &PoseTrajectory, t: f64, h: f64) -> Vector3<f64> {
        let (plus, minus) = (task.evaluate(t + h).rotation, task.evaluate(t - h).rotation);
        let w = (plus - minus) / (2.0 * h) * task.evaluate(t).rotation.transpose();
        Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)])
    }

    /// Waypoint times, positions and roll-pitch-yaw angles, and the task through them.
    type Waypoints = (Vec<f64>, Vec<[f64; 3]>, Vec<[f64; 3]>, PoseTrajectory);

    /// Five waypoints whose yaw turns by more than a whole turn in all, roll and pitch along.
    fn waypoint_task() -> Waypoints {
        let times = vec![0.0, 0.7, 1.5, 2.6, 3.0];
        let positions = vec![
            [0.5, 0.0, 0.3],
            [0.6, 0.1, 0.35],
            [0.55, 0.25, 0.2],
            [0.4, 0.1, 0.3],
            [0.45, 0.0, 0.3],
        ];
        let rpy = vec![
            [0.0, 0.0, 0.0],
            [0.3, -0.2, 2.0],
            [-0.2, 0.4, 4.0],
            [0.1, 0.1, 6.0],
            [0.0, 0.0, 7.0],
        ];
        let task = PoseTrajectory::from_waypoints(&times, Some(&positions), Some(&rpy)).unwrap();
        (times, positions, rpy, task)
    }

    #[test]
    fn waypoints_are_passed_through_with_rates_of_their_differences() {
        let (times, positions, rpy, task) = waypoint_task();
        for ((&t, p), [r, pitch, y]) in times.iter().zip(&positions).zip(&rpy) {
            let at = task.evaluate(t);
            let wanted = Rotation3::from_euler_angles(*r, *pitch, *y).into_inner();
            assert!((at.position - Vector3::from(*p)).amax() < 1e-14, "t = {t}");
            assert!((at.rotation - wanted).amax() < 1e-12, "t = {t}");
        }
        // Central differences of the positions and rotations alone, inside the segments (the third
        // derivative of a cubic spline jumps at its knots); 0.01 s and 0.05 s have |φ| below 0.1, where
        // the series are used.
        let (h, outer) = (1e-5, 1e-4);
        let (mut rate, mut acceleration, mut alpha) = (0.0_f64, 0.0_f64, 0.0_f64);
        for t in [0.01, 0.05, 0.3, 0.9, 1.2, 2.0, 2.4, 2.8] {
            let at = task.evaluate(t);
            let (plus, minus) = (task.evaluate(t + h), task.evaluate(t - h));
            let v_fd = (plus.position - minus.position) / (2.0 * h);
            rate = rate.max((at.velocity - v_fd).amax());
            rate = rate.max((at.angular_velocity - omega_by_differences(&task, t, h)).amax());
            // A cubic's second difference is exact but for round-off: a wide step.
            let wide = 1e-3;
            let (plus, minus) = (task.evaluate(t + wide), task.evaluate(t - wide));
            let a_fd = (plus.position - 2.0 * at.position + minus.position) / (wide * wide);
            acceleration = acceleration.max((at.acceleration - a_fd).amax());
            let alpha_fd = (omega_by_differences(&task, t + outer, h / 2.0)
                - omega_by_differences(&task, t - outer, h / 2.0))
                / (2.0 * outer);
            alpha = alpha.max((at.angular_acceleration - alpha_fd).amax());
        }
        eprintln!("rates {rate:e}, accelerations {acceleration:e}, angular {alpha:e}");
        // First derivatives: truncation ~h² |x⃛| (ω up to 4 rad/s here), round-off ~1e-16/h; measured
        // 4.4e-9, tolerance 1.3e-8.
        assert!(rate < 1.3e-8, "rates {rate:e}");
        // Second differences of the position spline: round-off ~1e-16/wide²; measured 1.6e-10, tolerance 5e-10.
        assert!(acceleration < 5e-10, "accelerations {acceleration:e}");
        // ω̇ by differences of differenced ω: truncation ~outer² |ω⃛|/6 and round-off ~1e-16/(h outer);
        // measured 2.4e-6,
        // tolerance 7e-6. A term of ω̇ left out gives O(1).
        assert!(alpha < 7e-6, "angular accelerations {alpha:e}");
    }

    #[test]
    fn the_rotation_turns_on_past_a_half_turn_and_stays_smooth_at_the_waypoints() {
        let (times, _, _, task) = waypoint_task();
        // The yaw goes 0 → 2 → 4 → 6 → 7 rad: the nearest rotation vectors keep turning the same way
        // (the other way round, it would turn back after 4 rad).
        for k in 1..300 {
            let t = 3.0 * f64::from(k) / 300.0;
            let omega = task.evaluate(t).angular_velocity;
            assert!(omega.z > 0.0, "t = {t}: ω = {omega:?}");
        }
        // ω and ω̇ are continuous across every interior waypoint (a natural spline is C²).
        let e = 1e-9;
        for &t in &times[1..times.len() - 1] {
            let (before, after) = (task.evaluate(t - e), task.evaluate(t + e));
            assert!(
                (before.angular_velocity - after.angular_velocity).amax() < 1e-6,
                "t = {t}"
            );
            assert!(
                (before.angular_acceleration - after.angular_acceleration).amax() < 1e-5,
                "t = {t}"
            );
            assert!((before.velocity - after.velocity).amax() < 1e-6, "t = {t}");
        }
        // It starts and ends at rest, and past the last waypoint it is held there.
        for t in [0.0, 3.0] {
            let at = task.evaluate(t);
            assert!(
                at.angular_velocity.amax() < 1e-12 && at.velocity.amax() < 1e-12,
                "t = {t}"
            );
        }
        let end = task.evaluate(5.0);
        assert_eq!(end.angular_velocity, Vector3::zeros());
        assert_eq!(end.velocity, Vector3::zeros());
        assert!((end.rotation - task.evaluate(3.0).rotation).amax() < 1e-12);
    }

    #[test]
    fn relative_waypoints_and_bad_waypoints() {
        let start = Transform::from_xyz_rpy([0.4, -0.1, 0.8], [0.3, -0.7, 1.9]);
        let mut task = PoseTrajectory::from_waypoints(
            &[0.0, 1.0],
            Some(&[[0.0; 3], [0.1, 0.0, 0.0]]),
            Some(&[[0.0; 3], [0.0, 0.0, 0.5]]),
        )
        .unwrap()
        .relative(true);
        task.start_at(&start);
        let at = task.evaluate(0.0);
        assert!((at.rotation - start.rotation).amax() < 1e-15);
        assert!((at.position - start.translation).amax() < 1e-15);
        let end = task.evaluate(1.0);
        let turned = Rotation3::from_euler_angles(0.0, 0.0, 0.5).into_inner() * start.rotation;
        assert!((end.rotation - turned).amax() < 1e-12);
        assert!((end.position - start.translation - Vector3::new(0.1, 0.0, 0.0)).amax() < 1e-15);

        let one = PoseTrajectory::from_waypoints(&[0.0], Some(&[[0.0; 3]]), None).unwrap_err();
        assert_eq!(one, TrajectoryError::TooFewSamples { count: 1 });
        let unsorted = PoseTrajectory::from_waypoints(&[0.0, 2.0, 1.0], None, Some(&[[0.0; 3]; 3]))
            .unwrap_err();
        assert!(
            matches!(
                unsorted,
                TrajectoryError::NonIncreasingTimes { index: 2, .. }
            ),
            "{unsorted}"
        );
        let neither = PoseTrajectory::from_waypoints(&[1.0, 1.0], None, None).unwrap_err();
        assert!(
            matches!(neither, TrajectoryError::NonIncreasingTimes { .. }),
            "{neither}"
        );
        let short =
            PoseTrajectory::from_waypoints(&[0.0, 1.0], None, Some(&[[0.0; 3]])).unwrap_err();
        assert!(
            matches!(short, TrajectoryError::SampleCountMismatch { .. }),
            "{short}"
        );
        let nan = PoseTrajectory::from_waypoints(
            &[0.0, 1.0],
            None,
            Some(&[[0.0; 3], [f64::NAN, 0.0, 0.0]]),
        )
        .unwrap_err();
        assert!(
            matches!(nan, TrajectoryError::NonFiniteSample { index: 1, .. }),
            "{nan}"
        );
    }

    #[test]
    fn the_series_of_the_left_jacobian_match_the_closed_forms() {
        // Where the closed forms still hold ~10 digits (their round-off grows as ε/θ⁴ for b′/θ), the
        // series must give the same numbers.
        let mut worst: f64 = 0.0;
        for theta in [0.07, 0.085, 0.0999] {
            let (sin, cos) = f64::sin_cos(theta);
            let t2 = theta * theta;
            let closed = [
                (1.0 - cos) / t2,
                (theta - sin) / (t2 * theta),
                (theta * sin - 2.0 * (1.0 - cos)) / (t2 * t2),
                (1.0 - cos) / (t2 * t2) - 3.0 * (theta - sin) / (t2 * t2 * theta),
            ];
            let (a, b, a_rate, b_rate) = left_jacobian_coefficients(theta);
            for (series, closed) in [a, b, a_rate, b_rate].iter().zip(closed) {
                worst = worst.max((series - closed).abs() / closed.abs());
            }
        }
        eprintln!("series against closed forms: {worst:e} relative");
        // Measured 3.0e-10 (the closed forms' round-off at θ = 0.07); tolerance 1e-9. A wrong first or
        // second coefficient of a series gives 1e-4 or more.
        assert!(worst < 1e-9, "{worst:e}");
    }
}
