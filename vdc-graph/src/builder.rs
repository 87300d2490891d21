//! Building a robot in code, when there is no URDF yet.
//!
//! [`RobotBuilder`] collects links (with their inertial data) and joints (with origin, axis and limits) in
//! the order given, into the same [`RobotDescription`] the URDF reader produces. [`RobotBuilder::build`]
//! hands it to [`Model::from_description`], so a robot built in code is validated by exactly the rules a
//! URDF file is, and fails with the same errors; they name the source `<builder>` (or the label given to
//! [`RobotBuilder::with_source`]) where a file error names the file.
//!
//! Frames follow URDF: a joint's origin places the joint frame in the parent link's frame (translation
//! `xyz`, then rotation `rpy` as `Rz(yaw) Ry(pitch) Rx(roll)`); the joint frame is the child link's frame
//! at zero joint motion; the axis is given in the joint frame. Inertial data are given in the link frame:
//! mass, mass centre, and the inertia tensor about the mass centre along the link frame's axes.
//!
//! ```
//! use vdc_graph::{Inertial, JointSpec, RobotBuilder};
//!
//! // A planar two-link arm on a fixed base, with a tool frame at the tip.
//! let model = RobotBuilder::new("two_link")
//!     .link("base")
//!     .body("upper", Inertial::solid_box(2.0, [0.25, 0.0, 0.0], [0.5, 0.05, 0.05]))
//!     .body("fore", Inertial::solid_box(1.0, [0.2, 0.0, 0.0], [0.4, 0.04, 0.04]))
//!     .revolute("shoulder", "base", "upper", JointSpec::new().axis([0.0, 0.0, 1.0]))
//!     .revolute("elbow", "upper", "fore", JointSpec::new().xyz([0.5, 0.0, 0.0]).limits(-2.5, 2.5))
//!     .frame("tool", "fore", JointSpec::new().xyz([0.4, 0.0, 0.0]))
//!     .build()?;
//! assert_eq!(model.dof(), 2);
//! assert_eq!(model.joint_index("elbow")?, 1);
//! // The tool link is welded to the forearm: it is a frame of that body, not a body of its own.
//! assert_eq!(model.bodies().len(), 3);
//! assert_eq!(model.frames()[model.frame_index("tool")?].body, 2);
//!
//! // The same validation as for a URDF file, naming the builder as the source.
//! let error = RobotBuilder::new("broken")
//!     .link("base")
//!     .revolute("j", "base", "missing", JointSpec::new())
//!     .build()
//!     .unwrap_err();
//! assert_eq!(
//!     error.to_string(),
//!     "<builder>: joint 'j': its child link 'missing' does not exist"
//! );
//! # Ok::<(), vdc_graph::GraphError>(())
//! ```

use nalgebra::{Matrix3, Vector3};

use crate::description::{
    Inertial, JointDescription, JointDynamics, JointKind, JointLimits, LinkDescription,
    RobotDescription,
};
use crate::error::GraphError;
use crate::model::Model;
use crate::spatial::Transform;

/// The source label of a robot built in code, used in its error messages.
pub const BUILDER_SOURCE: &str = "<builder>";

/// Origin, axis and limits of one joint, as a URDF `<joint>` gives them.
///
/// The default is the identity origin, the z axis and no limits. Every setter returns the changed value,
/// so a joint reads as one expression:
///
/// ```
/// use vdc_graph::{JointSpec, Transform};
///
/// let wrist = JointSpec::new()
///     .xyz([0.0, 0.0, 0.09])
///     .rpy([0.0, 0.0, 0.25])
///     .axis([1.0, 0.0, 0.0])
///     .limits(-1.6, 2.0);
/// assert_eq!(wrist.origin, Transform::from_xyz_rpy([0.0, 0.0, 0.09], [0.0, 0.0, 0.25]));
/// // A fixed frame needs only a placement; a Transform converts into a JointSpec.
/// let mount: JointSpec = Transform::from_xyz_rpy([0.1, 0.0, 0.0], [0.0; 3]).into();
/// assert_eq!(mount.origin.translation.x, 0.1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSpec {
    /// Placement of the joint frame in the parent link's frame (URDF `<origin>`).
    pub origin: Transform,
    /// Axis of motion in the joint frame (URDF `<axis>`); any non-zero length, normalised when built.
    pub axis: Vector3<f64>,
    /// Limits (URDF `<limit>`), informational: the dynamics does not enforce them.
    pub limits: Option<JointLimits>,
    /// Damping and friction (URDF `<dynamics>`).
    pub dynamics: Option<JointDynamics>,
}

/// Origin at the parent link's frame (identity placement), axis `z`, no limits, no `<dynamics>`.
impl Default for JointSpec {
    fn default() -> Self {
        Self {
            origin: Transform::identity(),
            axis: Vector3::z(),
            limits: None,
            dynamics: None,
        }
    }
}

impl From<Transform> for JointSpec {
    fn from(origin: Transform) -> Self {
        Self {
            origin,
            ..Self::default()
        }
    }
}

impl JointSpec {
    /// Identity origin, z axis, no limits.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the origin's translation (m), keeping its rotation.
    pub fn xyz(mut self, xyz: [f64; 3]) -> Self {
        self.origin.translation = Vector3::from(xyz);
        self
    }

    /// Sets the origin's rotation from URDF roll, pitch, yaw (rad), keeping its translation.
    pub fn rpy(mut self, rpy: [f64; 3]) -> Self {
        self.origin.rotation = Transform::from_xyz_rpy([0.0; 3], rpy).rotation;
        self
    }

    /// Sets the whole origin. Its rotation must be a proper rotation matrix (checked when built).
    pub fn origin(mut self, origin: Transform) -> Self {
        self.origin = origin;
        self
    }

    /// Sets the axis of motion in the joint frame.
    pub fn axis(mut self, axis: [f64; 3]) -> Self {
        self.axis = Vector3::from(axis);
        self
    }

    /// Sets position limits (rad or m); effort and velocity limits are left unbounded.
    pub fn limits(self, lower: f64, upper: f64) -> Self {
        self.full_limits(JointLimits {
            lower,
            upper,
            effort: f64::INFINITY,
            velocity: f64::INFINITY,
        })
    }

    /// Sets the joint's viscous damping (N·m·s/rad or N·s/m) and Coulomb friction (N·m or N), as URDF
    /// `<dynamics damping friction>` does.
    pub fn dynamics(mut self, damping: f64, friction: f64) -> Self {
        self.dynamics = Some(JointDynamics { damping, friction });
        self
    }

    /// Sets position, effort and velocity limits.
    pub fn full_limits(mut self, limits: JointLimits) -> Self {
        self.limits = Some(limits);
        self
    }
}

/// Inertial data for common shapes, in the link frame with the mass centre at `com`.
impl Inertial {
    /// A general body: mass (kg), mass centre in the link frame (m) and the inertia tensor about the mass
    /// centre along the link frame's axes (kg·m²).
    pub fn new(mass: f64, com: [f64; 3], inertia: Matrix3<f64>) -> Inertial {
        Inertial {
            mass,
            com: Vector3::from(com),
            inertia,
        }
    }

    /// A body given as URDF gives it: the moments `[ixx, iyy, izz]` and products `[ixy, ixz, iyz]` of the
    /// tensor about the mass centre (entries of the tensor, so `ixy = -∫xy dm`).
    pub fn from_moments(
        mass: f64,
        com: [f64; 3],
        moments: [f64; 3],
        products: [f64; 3],
    ) -> Inertial {
        let [xx, yy, zz] = moments;
        let [xy, xz, yz] = products;
        Inertial::new(mass, com, Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz))
    }

    /// A point mass (no rotational inertia about its mass centre).
    pub fn point_mass(mass: f64, com: [f64; 3]) -> Inertial {
        Inertial::new(mass, com, Matrix3::zeros())
    }

    /// A solid box of the given edge lengths `[x, y, z]` (m), aligned with the link frame.
    pub fn solid_box(mass: f64, com: [f64; 3], size: [f64; 3]) -> Inertial {
        let [x, y, z] = size.map(|s| s * s);
        let k = mass / 12.0;
        Inertial::from_moments(mass, com, [k * (y + z), k * (x + z), k * (x + y)], [0.0; 3])
    }

    /// A solid cylinder of the given radius and length (m), its axis along the link frame's z axis.
    pub fn solid_cylinder(mass: f64, com: [f64; 3], radius: f64, length: f64) -> Inertial {
        let side = mass * (3.0 * radius * radius + length * length) / 12.0;
        Inertial::from_moments(
            mass,
            com,
            [side, side, 0.5 * mass * radius * radius],
            [0.0; 3],
        )
    }

    /// A solid sphere of the given radius (m).
    pub fn solid_sphere(mass: f64, com: [f64; 3], radius: f64) -> Inertial {
        let moment = 0.4 * mass * radius * radius;
        Inertial::from_moments(mass, com, [moment; 3], [0.0; 3])
    }
}

/// Assembles a robot description in code; see the [module documentation](self) for an example.
///
/// Links and joints keep the order of the calls, which fixes the model's depth-first order exactly as the
/// order of elements in a URDF file does. Nothing is checked until [`RobotBuilder::build`] (or
/// [`Model::from_description`] on [`RobotBuilder::into_description`]); then every rule of
/// [`RobotDescription::validate`] applies.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotBuilder {
    description: RobotDescription,
}

impl RobotBuilder {
    /// An empty robot called `name`, with the source label [`BUILDER_SOURCE`].
    pub fn new(name: impl Into<String>) -> RobotBuilder {
        RobotBuilder {
            description: RobotDescription {
                name: name.into(),
                source: BUILDER_SOURCE.to_string(),
                links: Vec::new(),
                joints: Vec::new(),
            },
        }
    }

    /// Replaces the source label that starts every error message (e.g. the name of the generating code).
    pub fn with_source(mut self, source: impl Into<String>) -> RobotBuilder {
        self.description.source = source.into();
        self
    }

    /// Adds a massless link (a base, a frame, a connector).
    pub fn link(self, name: impl Into<String>) -> RobotBuilder {
        self.body(name, Inertial::zero())
    }

    /// Adds a link with inertial data in its own frame.
    pub fn body(mut self, name: impl Into<String>, inertial: Inertial) -> RobotBuilder {
        self.description.links.push(LinkDescription {
            name: name.into(),
            inertial,
        });
        self
    }

    /// Adds a joint of any kind between two links (which may be added before or after it).
    pub fn joint(
        mut self,
        name: impl Into<String>,
        kind: JointKind,
        parent: impl Into<String>,
        child: impl Into<String>,
        spec: impl Into<JointSpec>,
    ) -> RobotBuilder {
        let spec = spec.into();
        self.description.joints.push(JointDescription {
            name: name.into(),
            kind,
            parent: parent.into(),
            child: child.into(),
            origin: spec.origin,
            axis: spec.axis,
            limits: spec.limits,
            mimic: None,
            dynamics: spec.dynamics,
        });
        self
    }

    /// Adds a revolute joint (rotation about the spec's axis).
    pub fn revolute(
        self,
        name: impl Into<String>,
        parent: impl Into<String>,
        child: impl Into<String>,
        spec: impl Into<JointSpec>,
    ) -> RobotBuilder {
        self.joint(name, JointKind::Revolute, parent, child, spec)
    }

    /// Adds a continuous joint (a revolute joint without limits).
    pub fn continuous(
        self,
        name: impl Into<String>,
        parent: impl Into<String>,
        child: impl Into<String>,
        spec: impl Into<JointSpec>,
    ) -> RobotBuilder {
        self.joint(name, JointKind::Continuous, parent, child, spec)
    }

    /// Adds a prismatic joint (translation along the spec's axis).
    pub fn prismatic(
        self,
        name: impl Into<String>,
        parent: impl Into<String>,
        child: impl Into<String>,
        spec: impl Into<JointSpec>,
    ) -> RobotBuilder {
        self.joint(name, JointKind::Prismatic, parent, child, spec)
    }

    /// Adds a fixed joint: the child is welded to the parent at the spec's origin (its axis is ignored).
    pub fn fixed(
        self,
        name: impl Into<String>,
        parent: impl Into<String>,
        child: impl Into<String>,
        spec: impl Into<JointSpec>,
    ) -> RobotBuilder {
        self.joint(name, JointKind::Fixed, parent, child, spec)
    }

    /// Adds a massless link `name` welded to `parent` at the spec's origin, through a fixed joint called
    /// `<name>_fixed`: a named frame such as a tool centre point or a sensor.
    pub fn frame(
        self,
        name: impl Into<String>,
        parent: impl Into<String>,
        spec: impl Into<JointSpec>,
    ) -> RobotBuilder {
        let name = name.into();
        let joint = format!("{name}_fixed");
        self.link(name.clone()).fixed(joint, parent, name, spec)
    }

    /// The description assembled so far.
    pub fn description(&self) -> &RobotDescription {
        &self.description
    }

    /// The description, to validate and compile with [`Model::from_description`].
    pub fn into_description(self) -> RobotDescription {
        self.description
    }

    /// Validates and compiles the robot, exactly as a URDF file is.
    pub fn build(self) -> Result<Model, GraphError> {
        Model::from_description(self.description)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = r#"<robot name="tree">
      <link name="base"/>
      <link name="torso"><inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.2" iyz="0" izz="0.15"/></inertial></link>
      <link name="left"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
      <link name="right"><inertial><origin xyz="0 0 0.1"/><mass value="0.5"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.002"/></inertial></link>
      <link name="tool"/>
      <joint name="waist" type="continuous"><parent link="base"/><child link="torso"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/></joint>
      <joint name="shoulder" type="revolute"><parent link="torso"/><child link="left"/><origin xyz="0 0.2 0.1" rpy="0.3 -0.2 0.1"/><axis xyz="0 0.6 0.8"/><limit lower="-1" upper="1.5" effort="10" velocity="2"/></joint>
      <joint name="slide" type="prismatic"><parent link="torso"/><child link="right"/><origin xyz="0 -0.2 0.1"/><axis xyz="1 0 0"/></joint>
      <joint name="tool_fixed" type="fixed"><parent link="left"/><child link="tool"/><origin xyz="0.4 0 0" rpy="0 0 0.5"/></joint>
    </robot>"#;

    fn built() -> RobotBuilder {
        RobotBuilder::new("tree")
            .link("base")
            .body(
                "torso",
                Inertial::from_moments(2.0, [0.0, 0.0, 0.1], [0.1, 0.2, 0.15], [0.01, 0.0, 0.0]),
            )
            .body(
                "left",
                Inertial::from_moments(1.0, [0.2, 0.0, 0.0], [0.01, 0.02, 0.02], [0.0; 3]),
            )
            .body(
                "right",
                Inertial::from_moments(0.5, [0.0, 0.0, 0.1], [0.004, 0.004, 0.002], [0.0; 3]),
            )
            .continuous(
                "waist",
                "base",
                "torso",
                JointSpec::new().xyz([0.0, 0.0, 0.3]),
            )
            .revolute(
                "shoulder",
                "torso",
                "left",
                JointSpec::new()
                    .xyz([0.0, 0.2, 0.1])
                    .rpy([0.3, -0.2, 0.1])
                    .axis([0.0, 0.6, 0.8])
                    .full_limits(JointLimits {
                        lower: -1.0,
                        upper: 1.5,
                        effort: 10.0,
                        velocity: 2.0,
                    }),
            )
            .prismatic(
                "slide",
                "torso",
                "right",
                JointSpec::new().xyz([0.0, -0.2, 0.1]).axis([1.0, 0.0, 0.0]),
            )
            .frame(
                "tool",
                "left",
                Transform::from_xyz_rpy([0.4, 0.0, 0.0], [0.0, 0.0, 0.5]),
            )
    }

    #[test]
    fn builder_and_urdf_give_the_same_model() {
        let from_urdf = Model::from_urdf_str(URDF, "<string>").unwrap();
        let from_code = built().build().unwrap();
        assert_eq!(from_code.source(), BUILDER_SOURCE);
        assert_eq!(from_code.name(), from_urdf.name());
        assert_eq!(from_code.bodies(), from_urdf.bodies());
        assert_eq!(from_code.joints(), from_urdf.joints());
        assert_eq!(from_code.frames(), from_urdf.frames());
    }

    #[test]
    fn builder_errors_are_the_validation_errors() {
        let duplicate = built().link("torso").build().unwrap_err();
        assert_eq!(
            duplicate,
            GraphError::DuplicateLink {
                file: BUILDER_SOURCE.to_string(),
                link: "torso".to_string()
            }
        );
        let zero_axis = RobotBuilder::new("r")
            .link("a")
            .link("b")
            .revolute("j", "a", "b", JointSpec::new().axis([0.0; 3]))
            .with_source("my_robot.rs")
            .build()
            .unwrap_err();
        assert_eq!(
            zero_axis.to_string(),
            "my_robot.rs: joint 'j' has a zero <axis> vector; a movable joint needs a direction"
        );
        let negative = RobotBuilder::new("r")
            .body("a", Inertial::point_mass(-1.0, [0.0; 3]))
            .build()
            .unwrap_err();
        assert!(matches!(negative, GraphError::NegativeMass { .. }));
        let not_finite = RobotBuilder::new("r")
            .body("a", Inertial::solid_sphere(f64::NAN, [0.0; 3], 0.1))
            .build()
            .unwrap_err();
        assert!(matches!(not_finite, GraphError::InvalidInertia { .. }));
        let bad_limits = RobotBuilder::new("r")
            .link("a")
            .link("b")
            .revolute("j", "a", "b", JointSpec::new().limits(1.0, -1.0))
            .build()
            .unwrap_err();
        assert!(matches!(bad_limits, GraphError::BadLimits { .. }));
        let two_roots = RobotBuilder::new("r")
            .link("a")
            .link("b")
            .build()
            .unwrap_err();
        assert!(matches!(
            two_roots,
            GraphError::MultipleRoots { count: 2, .. }
        ));
        assert!(matches!(
            RobotBuilder::new("r").build().unwrap_err(),
            GraphError::NoLinks { .. }
        ));
    }

    #[test]
    fn an_origin_must_be_a_rotation() {
        let skewed = Transform::new(
            Matrix3::new(1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
            Vector3::zeros(),
        );
        let e = RobotBuilder::new("r")
            .link("a")
            .link("b")
            .revolute("j", "a", "b", JointSpec::new().origin(skewed))
            .build()
            .unwrap_err();
        assert!(
            matches!(e, GraphError::InvalidOrigin { ref joint, .. } if joint == "j"),
            "{e}"
        );
        assert!(
            e.to_string().starts_with("<builder>: joint 'j' <origin>"),
            "{e}"
        );
    }

    #[test]
    fn shapes_have_their_textbook_inertia() {
        let b = Inertial::solid_box(12.0, [0.0; 3], [1.0, 2.0, 3.0]);
        assert_eq!(
            [b.inertia[(0, 0)], b.inertia[(1, 1)], b.inertia[(2, 2)]],
            [13.0, 10.0, 5.0]
        );
        let c = Inertial::solid_cylinder(12.0, [0.0; 3], 1.0, 2.0);
        assert_eq!([c.inertia[(0, 0)], c.inertia[(2, 2)]], [7.0, 6.0]);
        let s = Inertial::solid_sphere(10.0, [0.0; 3], 1.0);
        assert_eq!(s.inertia[(1, 1)], 4.0);
    }
}
