//! External wrenches in the dynamics: a payload at the end effector, a contact force, a push — anything
//! the environment applies to the robot's bodies.
//!
//! A wrench `F_e` applied to a body enters the joint-space dynamics as the generalized force `Jᵀ F_e`
//! ([`ExternalWrenches::joint_efforts`]):
//!
//! ```text
//! M(q) q̈ + h(q, q̇) = τ - f(q̇) + Jᵀ F_e
//! ```
//!
//! The dynamics take it where Featherstone's algorithms do, between their passes: the body's net force
//! becomes `F* - F_e` before the backward pass of inverse dynamics, and its bias force `p - F_e` before the
//! articulated-body pass of forward dynamics. [`DynamicsWorkspace::set_external_wrenches`] hands the
//! wrenches to both; inverse dynamics then also leaves the true cut forces (which carry the wrenches) in
//! the workspace. The simulated [`crate::Plant`] holds a list of [`ExternalLoad`]s and applies them in
//! every integration stage, and its [`crate::Plant::cut_forces`] include them. The controller knows
//! nothing of them unless it is told ([`crate::VdcController::add_known_load`]), which is how an unknown
//! payload is simulated.
//!
//! Convention: a wrench is `[f; m]` (force, then moment about the frame's origin, or about the load's
//! point of application), applied *by the environment to the robot*, as in [`vdc_graph::external`].
//!
//! ```
//! use vdc_dynamics::external::ExternalWrenches;
//! use vdc_dynamics::{DynamicsWorkspace, Robot, forward_dynamics, inverse_dynamics};
//! use vdc_graph::{Inertial, JointSpec, RobotBuilder, SpatialVector};
//!
//! let model = RobotBuilder::new("arm")
//!     .link("base")
//!     .body("link", Inertial::solid_box(1.0, [0.25, 0.0, 0.0], [0.5, 0.05, 0.05]))
//!     .revolute("shoulder", "base", "link", JointSpec::new().axis([0.0, 1.0, 0.0]))
//!     .frame("tool", "link", JointSpec::new().xyz([0.5, 0.0, 0.0]))
//!     .build()?;
//! let robot = Robot::new(model);
//! let mut ws = DynamicsWorkspace::new(&robot);
//! let mut external = ExternalWrenches::new(robot.model());
//! // A 2 kg payload's weight at the tool, given in world axes.
//! external.add_world_wrench(robot.model(), "tool", &[0.3], SpatialVector::new(0.0, 0.0, -2.0 * 9.81, 0.0, 0.0, 0.0))?;
//! ws.set_external_wrenches(external.wrenches())?;
//! let (q, qd, tau) = ([0.3], [0.5], [1.0]);
//! let mut qdd = [0.0];
//! forward_dynamics(&robot, &mut ws, &q, &qd, &tau, &mut qdd)?;
//! let mut back = [0.0];
//! inverse_dynamics(&robot, &mut ws, &q, &qd, &qdd, &mut back)?;
//! assert!((back[0] - tau[0]).abs() < 1e-12);
//! # Ok::<(), vdc_dynamics::DynamicsError>(())
//! ```

use nalgebra::Vector3;
use vdc_graph::Model;
use vdc_graph::external::{link_wrench_to_body, subtract_external_wrenches, world_wrench_to_body};
use vdc_graph::kinematics::{update_placements, update_world_poses};
use vdc_graph::propagation::back_propagate_forces;
use vdc_graph::spatial::{SpatialVector, Transform, angular, linear, spatial};

use crate::error::DynamicsError;
#[cfg(doc)]
use crate::inverse_dynamics::DynamicsWorkspace;

/// The axes in which an [`ExternalLoad`]'s components are given. Default: [`WrenchFrame::Link`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WrenchFrame {
    /// The link frame's own axes: the wrench turns with the link (a thruster, a tool reaction).
    #[default]
    Link,
    /// World axes: the wrench keeps its direction whatever the robot's pose (a payload's weight, a
    /// contact with a fixed surface).
    World,
}

/// A constant wrench the environment applies to the robot at a link frame.
///
/// ```
/// use vdc_dynamics::external::{ExternalLoad, WrenchFrame};
/// use vdc_graph::{Inertial, JointSpec, RobotBuilder};
///
/// let model = RobotBuilder::new("arm")
///     .link("base")
///     .body("link", Inertial::solid_box(1.0, [0.25, 0.0, 0.0], [0.5, 0.05, 0.05]))
///     .revolute("shoulder", "base", "link", JointSpec::new().axis([0.0, 1.0, 0.0]))
///     .frame("tool", "link", JointSpec::new().xyz([0.5, 0.0, 0.0]))
///     .build()?;
/// // The weight of a 1.5 kg payload whose mass centre is 5 cm beyond the tool frame.
/// let payload = ExternalLoad::weight(&model, "tool", 1.5, [0.05, 0.0, 0.0], [0.0, 0.0, -9.81])?;
/// assert_eq!(payload.expressed_in, WrenchFrame::World);
/// assert!((payload.wrench[2] + 1.5 * 9.81).abs() < 1e-12);
/// # Ok::<(), vdc_dynamics::DynamicsError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalLoad {
    /// The link frame it acts at: an index into [`Model::frames`].
    pub frame: usize,
    /// Point of application in the link frame (m); the wrench's moment is about this point.
    pub point: Vector3<f64>,
    /// `[f; m]`: force (N) and moment (N·m), applied by the environment to the robot.
    pub wrench: SpatialVector,
    /// The axes of `wrench`.
    pub expressed_in: WrenchFrame,
}

impl ExternalLoad {
    /// A wrench `[f; m]` at the origin of link `link`, in that link's axes: a [`SpatialVector`] or a plain
    /// array `[fx, fy, fz, mx, my, mz]` (N, N·m).
    pub fn in_link(
        model: &Model,
        link: &str,
        wrench: impl Into<SpatialVector>,
    ) -> Result<ExternalLoad, DynamicsError> {
        ExternalLoad::new(model, link, wrench.into(), WrenchFrame::Link)
    }

    /// A wrench `[f; m]` at the origin of link `link`, in world axes: a [`SpatialVector`] or a plain array
    /// `[fx, fy, fz, mx, my, mz]` (N, N·m).
    ///
    /// ```
    /// use vdc_dynamics::ExternalLoad;
    /// use vdc_graph::{Inertial, JointSpec, RobotBuilder};
    ///
    /// let model = RobotBuilder::new("arm")
    ///     .link("base")
    ///     .body("link", Inertial::solid_box(1.0, [0.25, 0.0, 0.0], [0.5, 0.05, 0.05]))
    ///     .revolute("shoulder", "base", "link", JointSpec::new().axis([0.0, 1.0, 0.0]))
    ///     .build()?;
    /// // 5 N pushing down on the link, whatever its pose.
    /// let push = ExternalLoad::in_world(&model, "link", [0.0, 0.0, -5.0, 0.0, 0.0, 0.0])?;
    /// assert_eq!(push.wrench[2], -5.0);
    /// # Ok::<(), vdc_dynamics::DynamicsError>(())
    /// ```
    pub fn in_world(
        model: &Model,
        link: &str,
        wrench: impl Into<SpatialVector>,
    ) -> Result<ExternalLoad, DynamicsError> {
        ExternalLoad::new(model, link, wrench.into(), WrenchFrame::World)
    }

    /// The weight `mass · gravity` (world axes, m/s², e.g. `[0, 0, -9.81]`) of a point mass held at `point`
    /// in link `link`'s frame: a payload whose own inertia is negligible (for one that is not, add it to
    /// the link's inertial data instead).
    pub fn weight(
        model: &Model,
        link: &str,
        mass: f64,
        point: [f64; 3],
        gravity: [f64; 3],
    ) -> Result<ExternalLoad, DynamicsError> {
        let f = Vector3::from(gravity) * mass;
        Ok(ExternalLoad::new(
            model,
            link,
            spatial(&f, &Vector3::zeros()),
            WrenchFrame::World,
        )?
        .at_point(point))
    }

    fn new(
        model: &Model,
        link: &str,
        wrench: SpatialVector,
        expressed_in: WrenchFrame,
    ) -> Result<ExternalLoad, DynamicsError> {
        Ok(ExternalLoad {
            frame: model.frame_index(link)?,
            point: Vector3::zeros(),
            wrench,
            expressed_in,
        })
    }

    /// The same load applied at `point` (m, in the link frame) instead of the link frame's origin.
    pub fn at_point(mut self, point: [f64; 3]) -> ExternalLoad {
        self.point = Vector3::from(point);
        self
    }

    /// Checks that the frame exists in `model` and every number is finite.
    pub fn check(&self, model: &Model) -> Result<(), DynamicsError> {
        if self.frame >= model.frames().len() {
            return Err(self.frame_error(model));
        }
        if !(self.wrench.iter().chain(self.point.iter())).all(|x| x.is_finite()) {
            return Err(DynamicsError::InvalidParameter {
                what: format!(
                    "external load at link '{}'",
                    model.frames()[self.frame].name
                ),
                message: "the wrench and its point of application must be finite".to_string(),
            });
        }
        Ok(())
    }

    fn frame_error(&self, model: &Model) -> DynamicsError {
        DynamicsError::InvalidParameter {
            what: "external load".to_string(),
            message: format!(
                "frame index {} is beyond the {} link frames of robot '{}'",
                self.frame,
                model.frames().len(),
                model.name()
            ),
        }
    }

    /// The body the load acts on and the load as a wrench at that body's frame, given the bodies' world
    /// poses by body index (read only for [`WrenchFrame::World`]).
    pub fn body_wrench(
        &self,
        model: &Model,
        body_world: &[Transform],
    ) -> Result<(usize, SpatialVector), DynamicsError> {
        let frame = model
            .frames()
            .get(self.frame)
            .ok_or_else(|| self.frame_error(model))?;
        let (f, m) = (linear(&self.wrench), angular(&self.wrench));
        // The wrench about the link origin in the link's axes: a shift from the point of application.
        let at_origin = |f: Vector3<f64>, m: Vector3<f64>| spatial(&f, &(m + self.point.cross(&f)));
        let wrench = match self.expressed_in {
            WrenchFrame::Link => link_wrench_to_body(frame, &at_origin(f, m)),
            WrenchFrame::World => {
                // Shift to the link origin in world axes, then into the body frame.
                let body = body_world
                    .get(frame.body)
                    .ok_or(DynamicsError::WrongLength {
                        what: "body world poses",
                        expected: model.bodies().len(),
                        found: body_world.len(),
                    })?;
                let lever = body.rotation * (frame.placement.rotation * self.point);
                world_wrench_to_body(frame, body, &spatial(&f, &(m + lever.cross(&f))))
            }
        };
        Ok((frame.body, wrench))
    }
}

/// The wrench the environment applies to every body, in body frames, with the buffers to account for it
/// in the dynamics without allocating.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalWrenches {
    wrenches: Vec<SpatialVector>,
    forces: Vec<SpatialVector>,
    placements: Vec<Transform>,
    world: Vec<Transform>,
    efforts: Vec<f64>,
}

impl ExternalWrenches {
    /// No wrench on any body of `model`.
    pub fn new(model: &Model) -> ExternalWrenches {
        let nb = model.bodies().len();
        ExternalWrenches {
            wrenches: vec![SpatialVector::zeros(); nb],
            forces: vec![SpatialVector::zeros(); nb],
            placements: vec![Transform::identity(); nb],
            world: vec![Transform::identity(); nb],
            efforts: vec![0.0; model.dof()],
        }
    }

    /// The wrench on each body, in its frame, by body index.
    pub fn wrenches(&self) -> &[SpatialVector] {
        &self.wrenches
    }

    /// True when no body receives a wrench.
    pub fn is_zero(&self) -> bool {
        self.wrenches.iter().all(|w| w.iter().all(|x| *x == 0.0))
    }

    /// Removes every wrench.
    pub fn clear(&mut self) {
        self.wrenches.fill(SpatialVector::zeros());
    }

    /// Adds a wrench given at body `body`'s frame, in its axes.
    pub fn add_body_wrench(
        &mut self,
        body: usize,
        wrench: SpatialVector,
    ) -> Result<(), DynamicsError> {
        let count = self.wrenches.len();
        let slot = self
            .wrenches
            .get_mut(body)
            .ok_or_else(|| DynamicsError::InvalidParameter {
                what: "external wrench".to_string(),
                message: format!("body index {body} is beyond the robot's {count} bodies"),
            })?;
        if !wrench.iter().all(|x| x.is_finite()) {
            return Err(DynamicsError::InvalidParameter {
                what: "external wrench".to_string(),
                message: format!("{:?} is not finite", wrench.as_slice()),
            });
        }
        *slot += wrench;
        Ok(())
    }

    /// Adds a wrench given at link `link`'s frame, in its axes (moment about its origin).
    pub fn add_link_wrench(
        &mut self,
        model: &Model,
        link: &str,
        wrench: impl Into<SpatialVector>,
    ) -> Result<(), DynamicsError> {
        self.add_load(model, &[], &ExternalLoad::in_link(model, link, wrench)?)
    }

    /// Adds a wrench given at link `link`'s frame in world axes (moment about the link frame's origin),
    /// with the robot at configuration `q`.
    pub fn add_world_wrench(
        &mut self,
        model: &Model,
        link: &str,
        q: &[f64],
        wrench: impl Into<SpatialVector>,
    ) -> Result<(), DynamicsError> {
        self.add_load(model, q, &ExternalLoad::in_world(model, link, wrench)?)
    }

    fn add_load(
        &mut self,
        model: &Model,
        q: &[f64],
        load: &ExternalLoad,
    ) -> Result<(), DynamicsError> {
        self.check_fits(model)?;
        load.check(model)?;
        if load.expressed_in == WrenchFrame::World {
            model.check_len("q", q.len())?;
            self.update_poses(model, q);
        }
        let (body, wrench) = load.body_wrench(model, &self.world)?;
        self.add_body_wrench(body, wrench)
    }

    /// Replaces the wrenches by those of `loads` with the robot at configuration `q` (which only loads in
    /// world axes depend on). Allocates nothing.
    pub fn set_loads(
        &mut self,
        model: &Model,
        q: &[f64],
        loads: &[ExternalLoad],
    ) -> Result<(), DynamicsError> {
        self.check_fits(model)?;
        self.clear();
        if loads.iter().any(|l| l.expressed_in == WrenchFrame::World) {
            model.check_len("q", q.len())?;
            self.update_poses(model, q);
        }
        for load in loads {
            let (body, wrench) = load.body_wrench(model, &self.world)?;
            self.wrenches[body] += wrench;
        }
        Ok(())
    }

    fn update_poses(&mut self, model: &Model, q: &[f64]) {
        update_placements(model, q, &mut self.placements);
        update_world_poses(
            model,
            &self.placements,
            &Transform::identity(),
            &mut self.world,
        );
    }

    fn check_fits(&self, model: &Model) -> Result<(), DynamicsError> {
        if self.wrenches.len() == model.bodies().len() && self.efforts.len() == model.dof() {
            Ok(())
        } else {
            Err(DynamicsError::InvalidParameter {
                what: "external wrenches".to_string(),
                message: format!(
                    "built for another robot: robot '{}' has {} bodies",
                    model.name(),
                    model.bodies().len()
                ),
            })
        }
    }

    /// `Jᵀ F_e` at configuration `q`: the joint efforts the wrenches produce, i.e. the efforts of the
    /// backward pass of the wrenches alone (for analysis: the dynamics take the wrenches between their
    /// passes instead). Allocates nothing.
    pub fn joint_efforts(&mut self, model: &Model, q: &[f64]) -> Result<&[f64], DynamicsError> {
        self.check_fits(model)?;
        model.check_len("q", q.len())?;
        update_placements(model, q, &mut self.placements);
        self.forces.fill(SpatialVector::zeros());
        subtract_external_wrenches(&mut self.forces, &self.wrenches);
        back_propagate_forces(model, &self.placements, &mut self.forces, &mut self.efforts);
        // The backward pass of -F_e gives -Jᵀ F_e: flip the efforts.
        for e in &mut self.efforts {
            *e = -*e;
        }
        Ok(&self.efforts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forward_dynamics::forward_dynamics;
    use crate::inverse_dynamics::{DynamicsWorkspace, inverse_dynamics};
    use crate::{Actuator, Robot};
    use approx::assert_relative_eq;
    use vdc_graph::{Inertial, JointSpec, RobotBuilder};

    fn robot() -> Robot {
        let model = RobotBuilder::new("tree")
            .link("base")
            .body(
                "torso",
                Inertial::solid_box(3.0, [0.0, 0.0, 0.1], [0.2, 0.3, 0.4]),
            )
            .body(
                "left",
                Inertial::solid_cylinder(1.0, [0.0, 0.0, 0.15], 0.03, 0.3),
            )
            .body(
                "right",
                Inertial::solid_cylinder(0.8, [0.0, 0.0, 0.1], 0.03, 0.2),
            )
            .body("hand", Inertial::solid_sphere(0.3, [0.02, 0.0, 0.0], 0.04))
            .revolute(
                "waist",
                "base",
                "torso",
                JointSpec::new().xyz([0.0, 0.0, 0.5]),
            )
            .revolute(
                "left_shoulder",
                "torso",
                "left",
                JointSpec::new()
                    .xyz([0.0, 0.15, 0.3])
                    .rpy([-0.5, 0.0, 0.2])
                    .axis([0.0, 1.0, 0.0]),
            )
            .prismatic(
                "right_slide",
                "torso",
                "right",
                JointSpec::new()
                    .xyz([0.0, -0.15, 0.3])
                    .axis([0.0, 0.6, 0.8]),
            )
            .revolute(
                "left_wrist",
                "left",
                "hand",
                JointSpec::new().xyz([0.0, 0.0, 0.3]).axis([1.0, 0.0, 0.0]),
            )
            .frame(
                "tool",
                "hand",
                JointSpec::new().xyz([0.1, 0.0, 0.02]).rpy([0.3, 0.2, 0.1]),
            )
            .build()
            .unwrap();
        Robot::new(model)
            .with_actuators(Actuator {
                rotor_inertia: 0.1,
                coulomb: 0.2,
                viscous: 0.05,
                coulomb_smoothing: 0.01,
            })
            .unwrap()
    }

    const Q: [f64; 4] = [0.3, -0.7, 0.05, 1.1];
    const QD: [f64; 4] = [0.4, -0.2, 0.3, 0.9];

    /// Forward dynamics with an external wrench, then inverse dynamics with the same wrench, gives back τ.
    #[test]
    fn forward_then_inverse_with_a_wrench_gives_back_tau() {
        let robot = robot();
        let mut ws = DynamicsWorkspace::new(&robot);
        let mut external = ExternalWrenches::new(robot.model());
        external
            .add_world_wrench(
                robot.model(),
                "tool",
                &Q,
                SpatialVector::new(3.0, -1.0, -20.0, 0.5, 0.2, -0.4),
            )
            .unwrap();
        external
            .add_link_wrench(
                robot.model(),
                "right",
                SpatialVector::new(0.0, 1.5, 0.0, 0.1, 0.0, 0.0),
            )
            .unwrap();
        let tau = [1.0, -2.0, 5.0, 0.3];
        let mut plain = [0.0; 4];
        forward_dynamics(&robot, &mut ws, &Q, &QD, &tau, &mut plain).unwrap();
        let mut qdd = [0.0; 4];
        ws.set_external_wrenches(external.wrenches()).unwrap();
        forward_dynamics(&robot, &mut ws, &Q, &QD, &tau, &mut qdd).unwrap();
        assert!(
            (0..4).any(|j| (qdd[j] - plain[j]).abs() > 1e-3),
            "the wrench changes the motion"
        );
        let mut back = [0.0; 4];
        inverse_dynamics(&robot, &mut ws, &Q, &QD, &qdd, &mut back).unwrap();
        assert_relative_eq!(back.as_slice(), tau.as_slice(), epsilon = 1e-10);
        // The wrenches enter as Jᵀ F_e: the plain inverse dynamics of the same motion differs by it.
        let efforts = external.joint_efforts(robot.model(), &Q).unwrap().to_vec();
        ws.clear_external_wrenches();
        let mut unloaded = [0.0; 4];
        inverse_dynamics(&robot, &mut ws, &Q, &QD, &qdd, &mut unloaded).unwrap();
        for j in 0..4 {
            // Measured: 8.9e-16 at most.
            assert_relative_eq!(unloaded[j] - efforts[j], tau[j], epsilon = 3e-15);
        }
    }

    /// The external efforts are Jᵀ F: their power equals the wrench's power on the body velocity.
    #[test]
    fn external_efforts_are_the_jacobian_transpose() {
        let robot = robot();
        let model = robot.model();
        let mut ws = DynamicsWorkspace::new(&robot);
        let mut external = ExternalWrenches::new(model);
        let w = SpatialVector::new(0.3, -1.2, 2.0, 0.1, -0.3, 0.2);
        external.add_body_wrench(4, w).unwrap();
        let efforts = external.joint_efforts(model, &Q).unwrap().to_vec();
        // Body velocities at (q, q̇) from an inverse dynamics: V_hand · w = q̇ · τ_ext.
        let mut tau = [0.0; 4];
        inverse_dynamics(&robot, &mut ws, &Q, &QD, &[0.0; 4], &mut tau).unwrap();
        let power: f64 = QD.iter().zip(&efforts).map(|(a, b)| a * b).sum();
        assert_relative_eq!(ws.velocities[4].dot(&w), power, epsilon = 1e-12);
        // Body 4 is the right arm: a wrench there moves only the waist and the slide.
        assert_eq!([efforts[1], efforts[2]], [0.0, 0.0]);
        assert!(efforts[0] != 0.0 && efforts[3] != 0.0);
        assert_eq!(model.bodies()[4].name, "right");
    }

    /// Loads by name: unknown links and non-finite values are errors, a weight is a world-axes force.
    #[test]
    fn loads_are_checked() {
        let robot = robot();
        let model = robot.model();
        assert!(matches!(
            ExternalLoad::in_link(model, "nope", SpatialVector::zeros()),
            Err(DynamicsError::Graph(
                vdc_graph::GraphError::UnknownLink { .. }
            ))
        ));
        let bad = ExternalLoad::in_link(model, "tool", SpatialVector::repeat(f64::NAN)).unwrap();
        let e = bad.check(model).unwrap_err().to_string();
        assert_eq!(
            e,
            "external load at link 'tool': the wrench and its point of application must be finite"
        );
        let mut external = ExternalWrenches::new(model);
        let count = model.bodies().len();
        let e = external
            .add_body_wrench(9, SpatialVector::zeros())
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            format!("external wrench: body index 9 is beyond the robot's {count} bodies")
        );
        let e = external
            .add_body_wrench(1, SpatialVector::repeat(f64::INFINITY))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("external wrench: ") && e.contains("is not finite"),
            "{e}"
        );
        // A weight at a point equals the same force at the link origin plus its moment.
        let weight =
            ExternalLoad::weight(model, "tool", 2.0, [0.1, 0.0, 0.0], [0.0, 0.0, -9.81]).unwrap();
        let mut world = vec![Transform::identity(); model.bodies().len()];
        let mut placements = world.clone();
        update_placements(model, &Q, &mut placements);
        update_world_poses(model, &placements, &Transform::identity(), &mut world);
        let (body, at_point) = weight.body_wrench(model, &world).unwrap();
        let frame = &model.frames()[weight.frame];
        let tool_world = world[frame.body].compose(&frame.placement);
        let lever = tool_world.rotation * weight.point;
        let f = Vector3::new(0.0, 0.0, -2.0 * 9.81);
        let same = ExternalLoad::in_world(model, "tool", spatial(&f, &lever.cross(&f))).unwrap();
        let (body2, at_origin) = same.body_wrench(model, &world).unwrap();
        assert_eq!(body, body2);
        assert_relative_eq!(at_point, at_origin, epsilon = 1e-12);
    }
}
