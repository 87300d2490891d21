//! External wrenches — an end-effector payload, a contact force, a push — in the force back-propagation.
//!
//! In VDC terms the environment is one more subsystem at a cutting point on a body: the body drives it.
//! A wrench `^E F_e` that the environment applies *to* the body at a frame {E} enters the backward pass
//! (theory note §3.3) as
//!
//! ```text
//! ^{B}F = ^{B}F* - ^{B}U_E ^E F_e + Σ_k ^{B}U_{B_k} ^{B_k}F
//! ```
//!
//! so the body's driven cut has to supply that much less. The functions here turn a wrench given at any
//! link frame — in the link's own axes, or in world axes — into the body frame {B} (`^{B}U_E ^E F_e`), and
//! account for such wrenches in the net forces before [`crate::propagation::back_propagate_forces`].
//!
//! Convention throughout: a wrench is `[f; m]` (force, then moment about the frame's origin), applied *by
//! the environment to the robot*. A payload hanging from a tool therefore pulls down on it.
//!
//! ```
//! use vdc_graph::external::{link_wrench_to_body, subtract_external_wrenches};
//! use vdc_graph::kinematics::update_placements;
//! use vdc_graph::propagation::back_propagate_forces;
//! use vdc_graph::{Inertial, JointSpec, RobotBuilder, SpatialVector, Transform};
//!
//! // A one-joint arm with a tool frame 0.5 m out along x.
//! let model = RobotBuilder::new("arm")
//!     .link("base")
//!     .body("link", Inertial::solid_box(1.0, [0.25, 0.0, 0.0], [0.5, 0.05, 0.05]))
//!     .revolute("shoulder", "base", "link", JointSpec::new().axis([0.0, 0.0, 1.0]))
//!     .frame("tool", "link", JointSpec::new().xyz([0.5, 0.0, 0.0]))
//!     .build()?;
//! // A 2 N push along the tool's y axis, mapped into the link's frame: the moment arm is 0.5 m.
//! let tool = &model.frames()[model.frame_index("tool")?];
//! let push = SpatialVector::new(0.0, 2.0, 0.0, 0.0, 0.0, 0.0);
//! let in_body = link_wrench_to_body(tool, &push);
//! assert!((in_body[5] - 1.0).abs() < 1e-15);
//!
//! // Static arm, no gravity: the joint must hold the push, τ = -1 N·m.
//! let mut external = vec![SpatialVector::zeros(); model.bodies().len()];
//! external[tool.body] += in_body;
//! let mut forces = vec![SpatialVector::zeros(); model.bodies().len()]; // net forces F* = 0 at rest
//! subtract_external_wrenches(&mut forces, &external);
//! let mut placements = vec![Transform::identity(); model.bodies().len()];
//! update_placements(&model, &[0.0], &mut placements);
//! let mut tau = [0.0];
//! back_propagate_forces(&model, &placements, &mut forces, &mut tau);
//! assert!((tau[0] + 1.0).abs() < 1e-15);
//! # Ok::<(), vdc_graph::GraphError>(())
//! ```

use crate::model::LinkFrame;
use crate::spatial::{SpatialVector, Transform, angular, linear, spatial};

/// `^{B}U_L ^L F`: a wrench given at link frame {L} in {L}'s axes (moment about {L}'s origin), as the
/// equivalent wrench at the frame of the body {B} the link belongs to (`frame.body`).
#[inline]
pub fn link_wrench_to_body(frame: &LinkFrame, wrench: &SpatialVector) -> SpatialVector {
    frame.placement.force_to_parent(wrench)
}

/// A wrench given at link frame {L} in world axes (force, and moment about {L}'s origin), as the
/// equivalent wrench at the frame of its body {B}, whose world pose is `body_world = ^{I}T_{B}`
/// (from [`crate::kinematics::update_world_poses`]).
#[inline]
pub fn world_wrench_to_body(
    frame: &LinkFrame,
    body_world: &Transform,
    wrench_world: &SpatialVector,
) -> SpatialVector {
    let r = &body_world.rotation;
    // World axes to body axes; the moment is still about {L}'s origin, which sits at `placement.translation`.
    let f = r.tr_mul(&linear(wrench_world));
    let m = r.tr_mul(&angular(wrench_world)) + frame.placement.translation.cross(&f);
    spatial(&f, &m)
}

/// Accounts for wrenches the environment applies to the bodies: `forces[b] -= external[b]`, both in body
/// frames.
///
/// Call it on the net forces `^{B}F*` (what each body's motion requires) just before
/// [`crate::propagation::back_propagate_forces`] (between the two passes); the cut forces and joint
/// efforts that come out are then
/// the ones that produce the motion with those wrenches acting. Extra entries of the longer slice are
/// ignored.
#[inline]
pub fn subtract_external_wrenches(forces: &mut [SpatialVector], external: &[SpatialVector]) {
    for (f, e) in forces.iter_mut().zip(external) {
        *f -= e;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{update_placements, update_world_poses};
    use crate::{Inertial, JointSpec, Model, RobotBuilder};
    use approx::assert_relative_eq;

    fn model() -> Model {
        RobotBuilder::new("r")
            .link("base")
            .body("a", Inertial::solid_sphere(1.0, [0.1, 0.0, 0.0], 0.05))
            .body("b", Inertial::solid_sphere(1.0, [0.0, 0.1, 0.0], 0.05))
            .revolute(
                "j1",
                "base",
                "a",
                JointSpec::new().rpy([0.3, 0.1, -0.2]).axis([0.0, 1.0, 0.0]),
            )
            .revolute(
                "j2",
                "a",
                "b",
                JointSpec::new().xyz([0.3, 0.0, 0.1]).axis([1.0, 0.0, 0.0]),
            )
            .frame(
                "tool",
                "b",
                JointSpec::new().xyz([0.1, 0.2, -0.1]).rpy([0.5, -0.4, 1.2]),
            )
            .build()
            .unwrap()
    }

    /// A wrench at a link frame equals the body-frame wrench mapped by the U-matrix, whichever axes it
    /// is given in.
    #[test]
    fn link_wrenches_map_by_the_u_matrix() {
        let m = model();
        let tool = &m.frames()[m.frame_index("tool").unwrap()];
        let w = SpatialVector::new(1.0, -2.0, 0.5, 0.3, 0.2, -0.7);
        assert_relative_eq!(
            link_wrench_to_body(tool, &w),
            tool.placement.u_matrix() * w,
            epsilon = 1e-14
        );
        let mut placements = vec![Transform::identity(); 3];
        let mut world = vec![Transform::identity(); 3];
        update_placements(&m, &[0.4, -0.9], &mut placements);
        update_world_poses(&m, &placements, &Transform::identity(), &mut world);
        // The same wrench in world axes: rotate it with the tool's world orientation.
        let tool_world = world[tool.body].compose(&tool.placement);
        let r = tool_world.rotation;
        let w_world = spatial(&(r * linear(&w)), &(r * angular(&w)));
        assert_relative_eq!(
            world_wrench_to_body(tool, &world[tool.body], &w_world),
            tool.placement.u_matrix() * w,
            epsilon = 1e-14
        );
    }
}
