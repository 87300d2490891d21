//! URDF loading and validation, 6-D spatial algebra and U-matrices, the virtual decomposition graph, and
//! the kinematic passes of Virtual Decomposition Control (VDC).
//!
//! A URDF (or a robot built in code with [`RobotBuilder`]) is validated and compiled into an immutable [`Model`]:
//! rigid bodies after merging fixed joints, movable joints, and every link frame, in a deterministic
//! depth-first order. [`Decomposition`] views the model as VDC does — object and joint subsystems joined by
//! cutting points directed from driving to driven — and exports it as text, JSON or Graphviz DOT.
//! [`joint`] is the compiled joint and its per-class dispatch; [`kinematics::forward_pass`] propagates
//! velocities and accelerations from the base to the tips and [`propagation::back_propagate_forces`]
//! carries forces back — the two passes that inverse dynamics, the controller and the floating base all
//! run; [`external`] turns wrenches the environment applies (payloads, contacts) into body wrenches taken
//! off the net forces between the two passes.
//! [`frame_kinematics`] answers by name: the world placement of any link, frame Jacobians, the mass
//! centre and its Jacobian, random configurations within the limits.
//!
//! ```
//! let urdf = r#"<robot name="pendulum">
//!   <link name="base"/>
//!   <link name="rod"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
//!     <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial></link>
//!   <joint name="hinge" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 0 1"/></joint>
//! </robot>"#;
//! let model = vdc_graph::Model::from_urdf_str(urdf, "<string>").unwrap();
//! assert_eq!(model.dof(), 1);
//! let decomposition = vdc_graph::Decomposition::new(&model);
//! assert_eq!(decomposition.arms().len(), 1);
//! ```

/// The linear-algebra crate of every vector and matrix in the API, re-exported so that a program needs no
/// dependency of its own (and cannot pick a mismatched version).
pub use nalgebra;

pub mod builder;
pub mod decomposition;
pub mod description;
pub mod error;
pub mod external;
pub mod frame_kinematics;
pub mod joint;
pub mod kinematics;
pub mod model;
pub mod propagation;
pub mod spatial;
pub mod urdf;

pub use builder::{BUILDER_SOURCE, JointSpec, RobotBuilder};
pub use decomposition::{Arm, Cut, CutSide, Decomposition, NamedTransform, Subsystem};
pub use description::{
    Inertial, JointDescription, JointDynamics, JointKind, JointLimits, LinkDescription,
    RobotDescription,
};
pub use error::{GraphError, Warning, printable};
pub use frame_kinematics::{
    JacobianFrame, KinematicsWorkspace, SplitMix64, random_configuration, random_configuration_into,
};
pub use model::{Body, Joint, LinkFrame, Model};
pub use spatial::{SpatialVector, Transform};
