//! Setting a controller up by joint name: trajectories keyed by name, gains of one joint by name, and body
//! gains scaled to each body's inertia.
//!
//! Joint indices follow the model's depth-first order ([`vdc_graph::Model::joint_names`],
//! [`vdc_graph::Model::joint_index`]); every function here takes names at the boundary and checks them, so
//! an unknown or forgotten joint is an error that names it rather than a silent mismatch.

use vdc_graph::Model;

use crate::controller::{ControllerSettings, JointGains, VdcController};
use crate::error::DynamicsError;
use crate::rigid_body::RigidBodyInertia;
use crate::robot::Robot;
use crate::trajectory::JointTrajectory;

/// Orders trajectories given by joint name into model order.
///
/// Every movable joint must have exactly one; an unknown name, a repeated one or a joint left out is an
/// error naming the joint.
pub fn trajectories_by_name<I, S>(
    model: &Model,
    trajectories: I,
) -> Result<Vec<Box<dyn JointTrajectory>>, DynamicsError>
where
    I: IntoIterator<Item = (S, Box<dyn JointTrajectory>)>,
    S: AsRef<str>,
{
    let mut slots: Vec<Option<Box<dyn JointTrajectory>>> = (0..model.dof()).map(|_| None).collect();
    for (name, trajectory) in trajectories {
        let name = name.as_ref();
        let j = model.joint_index(name)?;
        if slots[j].replace(trajectory).is_some() {
            return Err(DynamicsError::InvalidParameter {
                what: format!("trajectory of joint '{name}'"),
                message: "given more than once".to_string(),
            });
        }
    }
    let mut ordered = Vec::with_capacity(slots.len());
    for (slot, joint) in slots.into_iter().zip(model.joints()) {
        match slot {
            Some(trajectory) => ordered.push(trajectory),
            None => {
                return Err(DynamicsError::InvalidParameter {
                    what: format!("trajectory of joint '{}'", joint.name),
                    message: format!(
                        "missing: robot '{}' needs one trajectory per movable joint (hold a joint still with ConstantTrajectory)",
                        model.name()
                    ),
                });
            }
        }
    }
    Ok(ordered)
}

impl VdcController {
    /// [`VdcController::new`] with the trajectories keyed by joint name (a `HashMap<String, Box<dyn
    /// JointTrajectory>>`, a `Vec` or an array of pairs).
    ///
    /// ```
    /// use std::collections::HashMap;
    /// use vdc_dynamics::trajectory::{ConstantTrajectory, ExpressionTrajectory, JointTrajectory};
    /// use vdc_dynamics::{ControllerSettings, JointGains, Robot, VdcController};
    /// use vdc_graph::{Inertial, JointSpec, RobotBuilder};
    ///
    /// let model = RobotBuilder::new("two_link")
    ///     .link("base")
    ///     .body("upper", Inertial::solid_box(2.0, [0.25, 0.0, 0.0], [0.5, 0.05, 0.05]))
    ///     .body("fore", Inertial::solid_box(1.0, [0.2, 0.0, 0.0], [0.4, 0.04, 0.04]))
    ///     .revolute("shoulder", "base", "upper", JointSpec::new())
    ///     .revolute("elbow", "upper", "fore", JointSpec::new().xyz([0.5, 0.0, 0.0]))
    ///     .build()?;
    /// let robot = Robot::new(model);
    /// let settings = ControllerSettings::uniform(robot.dof(), JointGains::default());
    /// let mut desired: HashMap<String, Box<dyn JointTrajectory>> = HashMap::new();
    /// desired.insert("elbow".into(), Box::new(ConstantTrajectory(0.5)));
    /// desired.insert("shoulder".into(), Box::new(ExpressionTrajectory::parse("0.3*sin(t)")?));
    /// let controller = VdcController::with_named_trajectories(robot.clone(), settings.clone(), desired)?;
    /// let mut states = [Default::default(); 2];
    /// controller.desired_at(0.0, &mut states);
    /// assert_eq!(states[1].position, 0.5); // model order: shoulder, elbow
    ///
    /// // A name the robot does not have is an error that names it.
    /// let wrong: Vec<(&str, Box<dyn JointTrajectory>)> = vec![
    ///     ("shoulder", Box::new(ConstantTrajectory(0.0))),
    ///     ("wrist", Box::new(ConstantTrajectory(0.0))),
    /// ];
    /// let error = VdcController::with_named_trajectories(robot, settings, wrong).unwrap_err();
    /// assert_eq!(error.to_string(), "robot 'two_link': no movable joint named 'wrist'");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_named_trajectories<I, S>(
        robot: Robot,
        settings: ControllerSettings,
        trajectories: I,
    ) -> Result<VdcController, DynamicsError>
    where
        I: IntoIterator<Item = (S, Box<dyn JointTrajectory>)>,
        S: AsRef<str>,
    {
        let ordered = trajectories_by_name(robot.model(), trajectories)?;
        VdcController::new(robot, settings, ordered)
    }
}

/// The diagonal of a body gain `K = bandwidth · diag(M_A)`: the body's mass for the three linear entries,
/// its moments of inertia about its frame's origin for the three angular ones, each at least
/// [`crate::gains::BODY_GAIN_FLOOR_RATIO`] of the body's own largest entry of its kind (a point mass on an
/// axis has no moment about it). For a whole robot, [`ControllerSettings::set_body_bandwidth`] floors
/// relative to the robot's largest entries instead, so that a massless body gets a positive gain too.
pub fn body_gain_from_bandwidth(inertia: &RigidBodyInertia, bandwidth: f64) -> [f64; 6] {
    let floors = crate::gains::body_inertia_floors(std::iter::once(inertia), 0.0);
    crate::gains::body_gain(inertia, bandwidth, floors)
}

impl ControllerSettings {
    /// The same gains on every joint of `robot`, except the body gain: each body gets
    /// `K = bandwidth · diag(M_A)` (1/s times its mass and moments of inertia; see
    /// [`body_gain_from_bandwidth`]), so `K/M` — what decides whether the sampled loop is stable — is the
    /// same for a heavy torso and a light wrist. `gains.k_body` is ignored.
    ///
    /// ```
    /// use vdc_dynamics::{ControllerSettings, JointGains, Robot};
    /// use vdc_graph::{Inertial, JointSpec, RobotBuilder};
    ///
    /// let model = RobotBuilder::new("arm")
    ///     .link("base")
    ///     .body("link", Inertial::solid_box(2.0, [0.0; 3], [0.1, 0.1, 0.1]))
    ///     .revolute("j", "base", "link", JointSpec::new())
    ///     .build()?;
    /// let robot = Robot::new(model);
    /// let settings = ControllerSettings::with_body_bandwidth(&robot, JointGains::default(), 20.0)?;
    /// assert!((settings.gains[0].k_body[0] - 40.0).abs() < 1e-12); // 20/s · 2 kg
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_body_bandwidth(
        robot: &Robot,
        gains: JointGains,
        bandwidth: f64,
    ) -> Result<ControllerSettings, DynamicsError> {
        let mut settings = ControllerSettings::uniform(robot.dof(), gains);
        settings.set_body_bandwidth(robot, bandwidth)?;
        Ok(settings)
    }

    /// Sets every body gain to `K = bandwidth · diag(M_A)` from `robot`'s inertias, each entry floored at
    /// [`crate::gains::BODY_GAIN_FLOOR_RATIO`] of the robot's largest of its kind
    /// ([`crate::gains::body_gains`]).
    pub fn set_body_bandwidth(
        &mut self,
        robot: &Robot,
        bandwidth: f64,
    ) -> Result<(), DynamicsError> {
        if !(bandwidth.is_finite() && bandwidth > 0.0) {
            return Err(DynamicsError::InvalidParameter {
                what: "body gain bandwidth".to_string(),
                message: format!("{bandwidth} 1/s must be positive and finite"),
            });
        }
        if self.gains.len() != robot.dof() {
            return Err(DynamicsError::WrongLength {
                what: "controller gains",
                expected: robot.dof(),
                found: self.gains.len(),
            });
        }
        for (gains, k_body) in self
            .gains
            .iter_mut()
            .zip(crate::gains::body_gains(robot, bandwidth))
        {
            gains.k_body = k_body;
        }
        Ok(())
    }

    /// The gains of one joint (and of the body it drives), by name, to change them.
    ///
    /// ```
    /// # use vdc_dynamics::{ControllerSettings, JointGains, Robot};
    /// # use vdc_graph::{Inertial, JointSpec, RobotBuilder};
    /// # let model = RobotBuilder::new("arm").link("base")
    /// #     .body("link", Inertial::solid_box(2.0, [0.0; 3], [0.1, 0.1, 0.1]))
    /// #     .revolute("j", "base", "link", JointSpec::new()).build()?;
    /// let mut settings = ControllerSettings::uniform(model.dof(), JointGains::default());
    /// settings.joint_gains_mut(&model, "j")?.lambda = 5.0;
    /// assert!(settings.joint_gains_mut(&model, "k").is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn joint_gains_mut(
        &mut self,
        model: &Model,
        joint: &str,
    ) -> Result<&mut JointGains, DynamicsError> {
        let j = model.joint_index(joint)?;
        let found = self.gains.len();
        self.gains.get_mut(j).ok_or(DynamicsError::WrongLength {
            what: "controller gains",
            expected: model.dof(),
            found,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::ConstantTrajectory;
    use vdc_graph::{Inertial, JointSpec, RobotBuilder};

    fn model() -> Model {
        RobotBuilder::new("r")
            .link("base")
            .body("a", Inertial::solid_sphere(1.0, [0.1, 0.0, 0.0], 0.05))
            .body("b", Inertial::solid_sphere(2.0, [0.1, 0.0, 0.0], 0.05))
            .revolute("j1", "base", "a", JointSpec::new())
            .revolute("j2", "a", "b", JointSpec::new().xyz([0.2, 0.0, 0.0]))
            .build()
            .unwrap()
    }

    fn hold(q: f64) -> Box<dyn JointTrajectory> {
        Box::new(ConstantTrajectory(q))
    }

    #[test]
    fn names_are_checked_and_ordered() {
        let m = model();
        let ordered = trajectories_by_name(&m, [("j2", hold(2.0)), ("j1", hold(1.0))]).unwrap();
        assert_eq!(ordered[0].evaluate(0.0).position, 1.0);
        assert_eq!(ordered[1].evaluate(0.0).position, 2.0);
        let missing = trajectories_by_name(&m, [("j2", hold(2.0))]).unwrap_err();
        assert!(missing.to_string().contains("'j1'"), "{missing}");
        let twice = trajectories_by_name(
            &m,
            [("j1", hold(0.0)), ("j2", hold(0.0)), ("j1", hold(1.0))],
        )
        .unwrap_err();
        assert!(twice.to_string().contains("more than once"), "{twice}");
    }

    #[test]
    fn bandwidth_scales_with_each_body() {
        let robot = Robot::new(model());
        let s =
            ControllerSettings::with_body_bandwidth(&robot, JointGains::default(), 10.0).unwrap();
        assert!((s.gains[0].k_body[0] - 10.0).abs() < 1e-12);
        assert!((s.gains[1].k_body[0] - 20.0).abs() < 1e-12);
        // Angular entries use the moment about the frame origin: 2/5 m r² + m d² about z.
        let expected = 10.0 * (0.4 * 2.0 * 0.05 * 0.05 + 2.0 * 0.01);
        assert!((s.gains[1].k_body[5] - expected).abs() < 1e-12);
        let zero = ControllerSettings::with_body_bandwidth(&robot, JointGains::default(), 0.0)
            .unwrap_err()
            .to_string();
        assert_eq!(
            zero,
            "body gain bandwidth: 0 1/s must be positive and finite"
        );
    }
}
