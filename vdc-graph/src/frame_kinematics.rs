//! Kinematics a program asks for by name: the world placement of any link frame, frame Jacobians, the
//! centre of mass and its Jacobian, and random configurations within the limits.
//!
//! A [`KinematicsWorkspace`] holds the world pose of every body at the configuration last given to
//! [`KinematicsWorkspace::update`] (the forward kernel of [`crate::kinematics`]), and every query reads
//! from it. Nothing allocates after [`KinematicsWorkspace::new`]: Jacobians are written into matrices the
//! caller owns (6 × n or 3 × n, `n = model.dof()`), so one workspace serves a control loop.
//!
//! ```
//! use vdc_graph::{JacobianFrame, KinematicsWorkspace, Model};
//! use vdc_graph::nalgebra::Matrix6xX;
//!
//! let urdf = r#"<robot name="pendulum">
//!   <link name="base"/>
//!   <link name="rod"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
//!     <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial></link>
//!   <link name="tip"/>
//!   <joint name="hinge" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 0 1"/></joint>
//!   <joint name="tip_fix" type="fixed"><parent link="rod"/><child link="tip"/><origin xyz="1 0 0"/></joint>
//! </robot>"#;
//! let model = Model::from_urdf_str(urdf, "<string>")?;
//! let mut ws = KinematicsWorkspace::new(&model);
//! // One call: the tip's world placement at q = [π/2].
//! let tip = ws.frame_placement(&model, &[std::f64::consts::FRAC_PI_2], "tip")?;
//! assert!((tip.translation.y - 1.0).abs() < 1e-15);
//! // Its Jacobian: turning the hinge moves the tip along -x at 1 m/s per rad/s, and turns it about z.
//! let mut j = Matrix6xX::zeros(model.dof());
//! ws.frame_jacobian(&model, model.frame_index("tip")?, JacobianFrame::WorldAligned, &mut j)?;
//! assert!((j[(0, 0)] + 1.0).abs() < 1e-15 && (j[(5, 0)] - 1.0).abs() < 1e-15);
//! // The rod's mass centre, half-way out.
//! assert!((ws.center_of_mass(&model)?.y - 0.5).abs() < 1e-15);
//! # Ok::<(), vdc_graph::GraphError>(())
//! ```

use nalgebra::{Matrix3xX, Matrix6xX, Vector3};

use crate::description::JointKind;
use crate::error::GraphError;
use crate::kinematics::{update_placements, update_world_poses};
use crate::model::Model;
use crate::spatial::Transform;

/// The coordinates a frame Jacobian is expressed in. Both map joint rates `q̇` to `[v; ω]`, linear first,
/// with `v` the velocity of the frame's origin and `ω` the frame's angular velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JacobianFrame {
    /// `v` and `ω` in world coordinates (Pinocchio's `LOCAL_WORLD_ALIGNED`).
    WorldAligned,
    /// `v` and `ω` in the frame's own coordinates (Pinocchio's `LOCAL`): `[Rᵀ v; Rᵀ ω]`.
    Local,
}

/// World poses of every body at one configuration, and the buffers of the mass-centre pass.
#[derive(Debug, Clone)]
pub struct KinematicsWorkspace {
    placements: Vec<Transform>,
    world: Vec<Transform>,
    /// Per body: the mass of its subtree.
    subtree_mass: Vec<f64>,
    /// Per body: `Σ m_b c_b` over its subtree, mass centres `c_b` in world coordinates.
    subtree_moment: Vec<Vector3<f64>>,
}

impl KinematicsWorkspace {
    /// A workspace for `model`, at the configuration `q = 0`.
    pub fn new(model: &Model) -> KinematicsWorkspace {
        let n = model.bodies().len();
        let mut ws = KinematicsWorkspace {
            placements: vec![Transform::identity(); n],
            world: vec![Transform::identity(); n],
            subtree_mass: vec![0.0; n],
            subtree_moment: vec![Vector3::zeros(); n],
        };
        update_world_poses(model, &ws.placements, &Transform::identity(), &mut ws.world);
        ws
    }

    /// Moves the workspace to configuration `q` (model order; the root welded to the world at the
    /// identity). A `q` of the wrong length, or with a value that is not finite, is an error naming it.
    pub fn update(&mut self, model: &Model, q: &[f64]) -> Result<(), GraphError> {
        self.check_model(model)?;
        model.check_len("q", q.len())?;
        if let Some(j) = q.iter().position(|x| !x.is_finite()) {
            return Err(GraphError::NotFinite {
                what: "q".to_string(),
                joint: model.joints()[j].name.clone(),
                value: q[j],
            });
        }
        update_placements(model, q, &mut self.placements);
        update_world_poses(
            model,
            &self.placements,
            &Transform::identity(),
            &mut self.world,
        );
        Ok(())
    }

    /// `^I T_B` of every body, in body order, at the configuration of the last update.
    pub fn body_poses(&self) -> &[Transform] {
        &self.world
    }

    /// `^I T_f` of the link frame with index `frame` (into [`Model::frames`]).
    pub fn frame_pose(&self, model: &Model, frame: usize) -> Result<Transform, GraphError> {
        let f = self.frame(model, frame)?;
        Ok(self.world[f.body].compose(&f.placement))
    }

    /// One call: moves to `q` and gives the world placement of the link named `name`.
    pub fn frame_placement(
        &mut self,
        model: &Model,
        q: &[f64],
        name: &str,
    ) -> Result<Transform, GraphError> {
        let frame = model.frame_index(name)?;
        self.update(model, q)?;
        self.frame_pose(model, frame)
    }

    /// The Jacobian of link frame `frame` at the configuration of the last update, into `out` (6 × n,
    /// rows `[v; ω]`): column `j` is the frame's motion per unit rate of joint `j`,
    ///
    /// ```text
    /// revolute j:  [ω_j × (p_f − p_j); ω_j]      prismatic j:  [a_j; 0]
    /// ```
    ///
    /// with `ω_j` (`a_j`) the joint axis in world coordinates, `p_j` the joint's origin and `p_f` the
    /// frame's; zero for joints not between the root and the frame. [`JacobianFrame::Local`] turns both
    /// halves into the frame's coordinates.
    pub fn frame_jacobian(
        &self,
        model: &Model,
        frame: usize,
        expressed: JacobianFrame,
        out: &mut Matrix6xX<f64>,
    ) -> Result<(), GraphError> {
        model.check_len("Jacobian columns", out.ncols())?;
        let pose = self.frame_pose(model, frame)?;
        out.fill(0.0);
        let mut body = self.frame(model, frame)?.body;
        // Up the tree from the frame's body to the root: the joints that move the frame.
        while body != 0 {
            let j = body - 1;
            let joint = &model.joints()[j];
            let at = &self.world[body];
            let axis = at.rotation * joint.axis;
            let (linear, angular) = if joint.kind == JointKind::Prismatic {
                (axis, Vector3::zeros())
            } else {
                (axis.cross(&(pose.translation - at.translation)), axis)
            };
            let (linear, angular) = match expressed {
                JacobianFrame::WorldAligned => (linear, angular),
                JacobianFrame::Local => (
                    pose.rotation.tr_mul(&linear),
                    pose.rotation.tr_mul(&angular),
                ),
            };
            let mut column = out.column_mut(j);
            column.fixed_rows_mut::<3>(0).copy_from(&linear);
            column.fixed_rows_mut::<3>(3).copy_from(&angular);
            body = joint.parent_body;
        }
        Ok(())
    }

    /// The mass centre of the bodies that move, in world coordinates, at the configuration of the last
    /// update: `c = Σ m_b c_b / Σ m_b` over every body but the root, which is welded to the world (as
    /// Pinocchio's `centerOfMass` of a fixed-base model). An error when those bodies have no mass.
    pub fn center_of_mass(&mut self, model: &Model) -> Result<Vector3<f64>, GraphError> {
        self.accumulate_subtrees(model)?;
        let (mass, moment) = self.moving_totals(model);
        if mass <= 0.0 {
            return Err(GraphError::Massless {
                robot: model.name().to_string(),
            });
        }
        Ok(moment / mass)
    }

    /// The mass centre (as [`KinematicsWorkspace::center_of_mass`]) and its Jacobian `∂c/∂q` into `out`
    /// (3 × n). With `M` the moving mass, `m_j` and `h_j = Σ m_b c_b` the mass and first moment of the
    /// subtree a joint drives:
    ///
    /// ```text
    /// revolute j:  ω_j × (h_j − m_j p_j) / M      prismatic j:  a_j m_j / M
    /// ```
    pub fn center_of_mass_jacobian(
        &mut self,
        model: &Model,
        out: &mut Matrix3xX<f64>,
    ) -> Result<Vector3<f64>, GraphError> {
        model.check_len("mass-centre Jacobian columns", out.ncols())?;
        let com = self.center_of_mass(model)?;
        let (mass, _) = self.moving_totals(model);
        for (j, joint) in model.joints().iter().enumerate() {
            let body = j + 1;
            let at = &self.world[body];
            let axis = at.rotation * joint.axis;
            let column = if joint.kind == JointKind::Prismatic {
                axis * (self.subtree_mass[body] / mass)
            } else {
                axis.cross(&(self.subtree_moment[body] - at.translation * self.subtree_mass[body]))
                    / mass
            };
            out.column_mut(j).copy_from(&column);
        }
        Ok(com)
    }

    /// Per body, the mass and first moment of its subtree: a backward loop, children after parents.
    fn accumulate_subtrees(&mut self, model: &Model) -> Result<(), GraphError> {
        self.check_model(model)?;
        for (b, body) in model.bodies().iter().enumerate() {
            let m = body.inertial.mass;
            self.subtree_mass[b] = m;
            self.subtree_moment[b] = self.world[b].transform_point(&body.inertial.com) * m;
        }
        for b in (1..model.bodies().len()).rev() {
            let p = model.joints()[b - 1].parent_body;
            self.subtree_mass[p] += self.subtree_mass[b];
            let moment = self.subtree_moment[b];
            self.subtree_moment[p] += moment;
        }
        Ok(())
    }

    /// Mass and first moment of every body but the root (after [`Self::accumulate_subtrees`]).
    fn moving_totals(&self, model: &Model) -> (f64, Vector3<f64>) {
        let root = &model.bodies()[0].inertial;
        let root_moment = self.world[0].transform_point(&root.com) * root.mass;
        (
            self.subtree_mass[0] - root.mass,
            self.subtree_moment[0] - root_moment,
        )
    }

    fn frame<'m>(
        &self,
        model: &'m Model,
        frame: usize,
    ) -> Result<&'m crate::model::LinkFrame, GraphError> {
        model
            .frames()
            .get(frame)
            .ok_or_else(|| GraphError::WrongLength {
                what: format!("frame index {frame}: robot '{}' frames", model.name()),
                expected: model.frames().len(),
                found: frame + 1,
            })
    }

    fn check_model(&self, model: &Model) -> Result<(), GraphError> {
        if self.world.len() == model.bodies().len() {
            Ok(())
        } else {
            Err(GraphError::WrongLength {
                what: format!("kinematics workspace for robot '{}' bodies", model.name()),
                expected: model.bodies().len(),
                found: self.world.len(),
            })
        }
    }
}

/// A small seeded generator (SplitMix64): the same seed gives the same numbers on every platform.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from its seed.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        lo + (hi - lo) * unit
    }
}

/// The range [`random_configuration`] draws a joint from: its limits when they are finite and
/// `lower < upper`, else `[-π, π]` for a rotation (continuous joints included) and `[-1, 1]` m for a
/// prismatic joint.
pub fn sampling_range(model: &Model, joint: usize) -> (f64, f64) {
    let joint = &model.joints()[joint];
    match joint.limits {
        Some(l)
            if joint.kind != JointKind::Continuous
                && l.lower.is_finite()
                && l.upper.is_finite()
                && l.upper > l.lower =>
        {
            (l.lower, l.upper)
        }
        _ if joint.kind == JointKind::Prismatic => (-1.0, 1.0),
        _ => (-std::f64::consts::PI, std::f64::consts::PI),
    }
}

/// Fills `q` (model order) with a configuration drawn uniformly within each joint's
/// [`sampling_range`]; allocation-free.
pub fn random_configuration_into(
    model: &Model,
    rng: &mut SplitMix64,
    q: &mut [f64],
) -> Result<(), GraphError> {
    model.check_len("q", q.len())?;
    for (j, q) in q.iter_mut().enumerate() {
        let (lo, hi) = sampling_range(model, j);
        *q = rng.uniform(lo, hi);
    }
    Ok(())
}

/// A configuration drawn uniformly within the limits (see [`sampling_range`]); the same `seed` gives the
/// same configuration.
///
/// ```
/// # let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
/// #   <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
/// #   <limit lower="-0.5" upper="0.25" effort="1" velocity="1"/></joint></robot>"#;
/// let model = vdc_graph::Model::from_urdf_str(urdf, "<string>")?;
/// let q = vdc_graph::random_configuration(&model, 7);
/// assert!(q[0] >= -0.5 && q[0] < 0.25);
/// assert_eq!(q, vdc_graph::random_configuration(&model, 7));
/// # Ok::<(), vdc_graph::GraphError>(())
/// ```
pub fn random_configuration(model: &Model, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    (0..model.dof())
        .map(|j| {
            let (lo, hi) = sampling_range(model, j);
            rng.uniform(lo, hi)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Inertial, JointSpec, RobotBuilder};

    /// A branched robot with every joint form: a prismatic lift, revolute joints about coordinate and
    /// general axes, a fixed tool frame.
    fn robot() -> Model {
        let rod = |m: f64| Inertial::solid_cylinder(m, [0.05, 0.0, 0.15], 0.03, 0.3);
        RobotBuilder::new("mixed")
            .body(
                "base",
                Inertial::solid_box(4.0, [0.0, 0.0, 0.1], [0.3, 0.3, 0.2]),
            )
            .body("lift", rod(3.0))
            .body("upper", rod(2.0))
            .body("fore", rod(1.5))
            .body("side", rod(0.7))
            .link("tool")
            .prismatic(
                "lift_joint",
                "base",
                "lift",
                JointSpec::new().axis([0.0, 0.0, 1.0]).limits(0.0, 0.4),
            )
            .revolute(
                "shoulder",
                "lift",
                "upper",
                JointSpec::new()
                    .xyz([0.1, 0.2, 0.3])
                    .rpy([0.3, -0.2, 0.5])
                    .axis([0.0, 1.0, 0.0])
                    .limits(-2.0, 2.0),
            )
            .revolute(
                "elbow",
                "upper",
                "fore",
                JointSpec::new()
                    .xyz([0.0, 0.0, 0.3])
                    .axis([1.0, 2.0, -0.5])
                    .limits(-2.0, 2.0),
            )
            .continuous(
                "side_joint",
                "lift",
                "side",
                JointSpec::new()
                    .xyz([0.0, -0.2, 0.1])
                    .rpy([0.0, 0.7, 0.0])
                    .axis([0.0, 0.0, -1.0]),
            )
            .fixed(
                "tool_fix",
                "fore",
                "tool",
                JointSpec::new().xyz([0.05, 0.1, 0.3]).rpy([0.2, 0.1, -0.4]),
            )
            .build()
            .unwrap()
    }

    /// Column j of the finite-difference Jacobian of the frame, world-aligned: linear from the origin's
    /// central difference, angular from `vee(dR Rᵀ)`.
    fn finite_difference(model: &Model, q: &[f64], frame: usize, j: usize) -> [f64; 6] {
        let h = 1e-6;
        let mut ws = KinematicsWorkspace::new(model);
        let mut at = |dq: f64| {
            let mut q = q.to_vec();
            q[j] += dq;
            ws.update(model, &q).unwrap();
            ws.frame_pose(model, frame).unwrap()
        };
        let (plus, minus) = (at(h), at(-h));
        let v = (plus.translation - minus.translation) / (2.0 * h);
        let d = (plus.rotation - minus.rotation) / (2.0 * h);
        let w = d * ((plus.rotation + minus.rotation) / 2.0).transpose();
        [v.x, v.y, v.z, w[(2, 1)], w[(0, 2)], w[(1, 0)]]
    }

    #[test]
    fn frame_jacobians_equal_finite_differences() {
        let model = robot();
        let mut ws = KinematicsWorkspace::new(&model);
        let mut world = Matrix6xX::zeros(model.dof());
        let mut local = Matrix6xX::zeros(model.dof());
        let mut worst: f64 = 0.0;
        for seed in 0..5 {
            let q = random_configuration(&model, seed);
            ws.update(&model, &q).unwrap();
            for frame in 0..model.frames().len() {
                ws.frame_jacobian(&model, frame, JacobianFrame::WorldAligned, &mut world)
                    .unwrap();
                ws.frame_jacobian(&model, frame, JacobianFrame::Local, &mut local)
                    .unwrap();
                let r = ws.frame_pose(&model, frame).unwrap().rotation;
                for j in 0..model.dof() {
                    let fd = finite_difference(&model, &q, frame, j);
                    for k in 0..6 {
                        worst = worst.max((world[(k, j)] - fd[k]).abs());
                    }
                    // Local = Rᵀ world, per half.
                    let lin = r.tr_mul(&world.column(j).fixed_rows::<3>(0).into_owned());
                    let ang = r.tr_mul(&world.column(j).fixed_rows::<3>(3).into_owned());
                    for k in 0..3 {
                        assert!((local[(k, j)] - lin[k]).abs() < 1e-15);
                        assert!((local[(k + 3, j)] - ang[k]).abs() < 1e-15);
                    }
                }
            }
        }
        // Central differences with h = 1e-6 on O(1) functions: error ~h² plus round-off ~1e-16/h.
        // Measured 1.1e-10; tolerance 3e-10.
        assert!(worst < 3e-10, "worst {worst:e}");
    }

    #[test]
    fn mass_centre_jacobian_equals_finite_differences() {
        let model = robot();
        let mut ws = KinematicsWorkspace::new(&model);
        let mut jac = Matrix3xX::zeros(model.dof());
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for seed in 10..15 {
            let q = random_configuration(&model, seed);
            ws.update(&model, &q).unwrap();
            let com = ws.center_of_mass_jacobian(&model, &mut jac).unwrap();
            // The moving bodies' mass centre from its definition.
            let (mut m, mut moment) = (0.0, Vector3::zeros());
            for (b, body) in model.bodies().iter().enumerate().skip(1) {
                m += body.inertial.mass;
                moment +=
                    ws.body_poses()[b].transform_point(&body.inertial.com) * body.inertial.mass;
            }
            assert!((com - moment / m).norm() < 1e-15);
            for j in 0..model.dof() {
                let mut shifted = q.clone();
                shifted[j] += h;
                ws.update(&model, &shifted).unwrap();
                let plus = ws.center_of_mass(&model).unwrap();
                shifted[j] -= 2.0 * h;
                ws.update(&model, &shifted).unwrap();
                let minus = ws.center_of_mass(&model).unwrap();
                let fd = (plus - minus) / (2.0 * h);
                worst = worst.max((jac.column(j) - fd).abs().max());
            }
        }
        // Measured 6.0e-11; tolerance 2e-10.
        assert!(worst < 2e-10, "worst {worst:e}");
    }

    #[test]
    fn random_configurations_stay_within_the_limits() {
        let model = robot();
        let mut rng = SplitMix64::new(3);
        let mut q = vec![0.0; model.dof()];
        for _ in 0..1000 {
            random_configuration_into(&model, &mut rng, &mut q).unwrap();
            assert!((0.0..0.4).contains(&q[0]));
            assert!((-2.0..2.0).contains(&q[1]) && (-2.0..2.0).contains(&q[2]));
            assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&q[3]));
        }
        assert_ne!(
            random_configuration(&model, 1),
            random_configuration(&model, 2)
        );
    }

    #[test]
    fn bad_inputs_are_errors_naming_them() {
        let model = robot();
        let mut ws = KinematicsWorkspace::new(&model);
        let err = ws.update(&model, &[0.0; 3]).unwrap_err().to_string();
        assert_eq!(err, "q: expected 4 values, got 3");
        let err = ws
            .update(&model, &[0.0, f64::NAN, 0.0, 0.0])
            .unwrap_err()
            .to_string();
        assert_eq!(err, "q of joint 'shoulder' is NaN, not a finite number");
        let err = ws.frame_placement(&model, &[0.0; 4], "nope").unwrap_err();
        assert_eq!(err.to_string(), "robot 'mixed': no link named 'nope'");
        let mut narrow = Matrix6xX::zeros(2);
        let err = ws
            .frame_jacobian(&model, 0, JacobianFrame::Local, &mut narrow)
            .unwrap_err();
        assert_eq!(
            err.to_string(),
            "Jacobian columns: expected 4 values, got 2"
        );
        let massless = RobotBuilder::new("ghost")
            .link("a")
            .link("b")
            .revolute("j", "a", "b", JointSpec::new())
            .build()
            .unwrap();
        let mut ws = KinematicsWorkspace::new(&massless);
        assert_eq!(
            ws.center_of_mass(&massless).unwrap_err().to_string(),
            "robot 'ghost': the bodies that move have no mass, so they have no mass centre"
        );
    }
}
