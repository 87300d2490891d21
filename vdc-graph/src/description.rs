//! A robot description of our own — links, joints, inertial data — and its validation.
//!
//! The URDF reader ([`crate::urdf`]) and code that assembles a robot directly both produce a
//! [`RobotDescription`]; [`RobotDescription::validate`] then applies one set of rules to either, so a robot
//! built in code fails exactly as the same robot written as URDF would.

use std::collections::HashMap;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::error::{GraphError, Warning};
use crate::spatial::Transform;

/// How a joint moves its child link relative to its parent link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation about the axis, within limits.
    Revolute,
    /// Rotation about the axis, unlimited.
    Continuous,
    /// Translation along the axis.
    Prismatic,
    /// No motion: the child is welded to the parent.
    Fixed,
}

impl JointKind {
    /// True for joints with one coordinate.
    pub fn is_movable(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }

    /// The URDF spelling of the type.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }
}

/// Mass, mass centre and rotational inertia of a link, in the link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass in kg.
    pub mass: f64,
    /// Mass centre in the link frame, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the mass centre, axes of the link frame, kg·m² (entries carry their sign:
    /// `I_xy = -∫xy dm`).
    pub inertia: Matrix3<f64>,
}

impl Inertial {
    /// A massless link.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// Two bodies welded together, both given in the same frame.
    pub fn combined(&self, other: &Inertial) -> Inertial {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Inertial {
                mass: 0.0,
                com: Vector3::zeros(),
                inertia: self.inertia + other.inertia,
            };
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shifted = |part: &Inertial| {
            let d = part.com - com;
            part.inertia + part.mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        };
        Inertial {
            mass,
            com,
            inertia: shifted(self) + shifted(other),
        }
    }

    /// The same body seen from a frame {P} in which its own frame sits at `placement = ^P T_link`.
    pub fn expressed_in_parent(&self, placement: &Transform) -> Inertial {
        let r = placement.rotation;
        Inertial {
            mass: self.mass,
            com: placement.transform_point(&self.com),
            inertia: r * self.inertia * r.transpose(),
        }
    }
}

/// Joint limits as given in the description (informational: the dynamics does not enforce them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Effort limit (N·m or N).
    pub effort: f64,
    /// Velocity limit (rad/s or m/s).
    pub velocity: f64,
}

/// A joint's friction as a URDF `<dynamics damping="…" friction="…"/>` gives it. Read with the model and
/// kept on it; the dynamics use it only where asked (the simulations' default joint friction,
/// `vdc dynamics --friction urdf`), since Pinocchio-style rigid-body dynamics has none.
///
/// Default: no damping, no friction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointDynamics {
    /// Viscous damping `b` (N·m·s/rad, or N·s/m for a prismatic joint), non-negative.
    pub damping: f64,
    /// Coulomb friction level `k_c` (N·m, or N), non-negative.
    pub friction: f64,
}

/// One link.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkDescription {
    /// Unique name.
    pub name: String,
    /// Inertial data (zero for a massless link).
    pub inertial: Inertial,
}

/// One joint between two links.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDescription {
    /// Unique name.
    pub name: String,
    /// Type of motion.
    pub kind: JointKind,
    /// Name of the parent link.
    pub parent: String,
    /// Name of the child link.
    pub child: String,
    /// Placement of the joint frame (= child link frame at zero motion) in the parent link frame.
    pub origin: Transform,
    /// Axis of motion in the joint frame (normalised by validation).
    pub axis: Vector3<f64>,
    /// Limits, if the description gives them.
    pub limits: Option<JointLimits>,
    /// The joint this one mimics, if any (treated as an independent coordinate).
    pub mimic: Option<String>,
    /// Damping and friction (URDF `<dynamics>`), if given.
    pub dynamics: Option<JointDynamics>,
}

/// A robot as a set of links and joints, before it is compiled into a [`crate::Model`].
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDescription {
    /// The robot's name.
    pub name: String,
    /// Where the description came from (a file path, or a label for text given through the API); every
    /// error message starts with it.
    pub source: String,
    /// Links in the order of the description.
    pub links: Vec<LinkDescription>,
    /// Joints in the order of the description.
    pub joints: Vec<JointDescription>,
}

/// Relative tolerance below which an eigenvalue of an inertia tensor counts as zero.
const INERTIA_TOLERANCE: f64 = 1e-9;
/// Largest entry of `RᵀR - I` accepted for a joint origin's rotation.
const ROTATION_TOLERANCE: f64 = 1e-9;
/// Negative principal moments smaller than this (kg·m²) are CAD round-off on tiny parts, as real robot
/// files have them: a warning, not an error.
const NEGLIGIBLE_MOMENT: f64 = 1e-6;

impl RobotDescription {
    /// Checks every rule a tree robot must satisfy, normalises joint axes, and returns the warnings.
    ///
    /// Rules: unique link and joint names; parents and children exist; no self-loops; at most one parent per
    /// link; exactly one root; every link reachable from it (no cycles); finite numbers; non-zero axes for
    /// movable joints; mass ≥ 0; inertia symmetric positive semi-definite. A violated triangle inequality of
    /// the principal moments and a mimic tag are warnings.
    pub fn validate(&mut self) -> Result<Vec<Warning>, GraphError> {
        let file = self.source.clone();
        let mut warnings = Vec::new();
        if self.links.is_empty() {
            return Err(GraphError::NoLinks { file });
        }
        let mut link_index = HashMap::with_capacity(self.links.len());
        for (i, link) in self.links.iter().enumerate() {
            if link_index.insert(link.name.as_str(), i).is_some() {
                return Err(GraphError::DuplicateLink {
                    file,
                    link: link.name.clone(),
                });
            }
            validate_inertial(&file, link, &mut warnings)?;
        }
        let parent_joint = validate_joints(&file, &mut self.joints, &link_index, &mut warnings)?;
        let root = single_root(&file, &self.links, &parent_joint)?;
        check_reachable(&file, &self.links, &self.joints, &link_index, root)?;
        Ok(warnings)
    }
}

/// Every joint: a unique name, parent and child links that exist and differ, a child with no other
/// parent, valid numbers; a mimic tag is a warning. Returns the joint driving each link (`None` for roots).
fn validate_joints(
    file: &str,
    joints: &mut [JointDescription],
    link_index: &HashMap<&str, usize>,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<Option<usize>>, GraphError> {
    let file = file.to_string();
    let mut joint_names: HashMap<String, usize> = HashMap::with_capacity(joints.len());
    let mut names_in_order: Vec<String> = Vec::with_capacity(joints.len());
    let mut parent_joint: Vec<Option<usize>> = vec![None; link_index.len()];
    for (j, joint) in joints.iter_mut().enumerate() {
        if joint_names.insert(joint.name.clone(), j).is_some() {
            return Err(GraphError::DuplicateJoint {
                file,
                joint: joint.name.clone(),
            });
        }
        names_in_order.push(joint.name.clone());
        let find = |role: &'static str, link: &str| {
            link_index
                .get(link)
                .copied()
                .ok_or_else(|| GraphError::MissingLink {
                    file: file.clone(),
                    joint: joint.name.clone(),
                    role,
                    link: link.to_string(),
                })
        };
        find("parent", &joint.parent)?;
        let child = find("child", &joint.child)?;
        if joint.parent == joint.child {
            return Err(GraphError::SelfLoop {
                file,
                joint: joint.name.clone(),
                link: joint.child.clone(),
            });
        }
        if let Some(first) = parent_joint[child] {
            return Err(GraphError::MultipleParents {
                file,
                link: joint.child.clone(),
                first: names_in_order[first].clone(),
                second: joint.name.clone(),
            });
        }
        parent_joint[child] = Some(j);
        validate_joint(&file, joint)?;
        if let Some(leader) = &joint.mimic {
            warnings.push(Warning {
                file: file.clone(),
                element: format!("joint '{}'", joint.name),
                message: format!(
                    "mimics '{leader}'; it is treated as an independent joint coordinate"
                ),
            });
        }
    }
    Ok(parent_joint)
}

/// The one link without a parent joint; none, or more than one (the first five listed), is an error.
fn single_root(
    file: &str,
    links: &[LinkDescription],
    parent_joint: &[Option<usize>],
) -> Result<usize, GraphError> {
    let roots: Vec<usize> = (0..links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    match roots.len() {
        0 => Err(GraphError::NoRoot {
            file: file.to_string(),
            link: links[0].name.clone(),
        }),
        1 => Ok(roots[0]),
        count => {
            let mut listed: Vec<&str> = roots
                .iter()
                .take(5)
                .map(|&l| links[l].name.as_str())
                .collect();
            if count > 5 {
                listed.push("...");
            }
            Err(GraphError::MultipleRoots {
                file: file.to_string(),
                count,
                roots: listed.join(", "),
            })
        }
    }
}

/// With one root and one parent per link, a link the root cannot reach lies on a cycle: a depth-first
/// walk from the root (iterative) names the first such link.
fn check_reachable(
    file: &str,
    links: &[LinkDescription],
    joints: &[JointDescription],
    link_index: &HashMap<&str, usize>,
    root: usize,
) -> Result<(), GraphError> {
    let mut reached = vec![false; links.len()];
    reached[root] = true;
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for joint in joints {
        children[link_index[joint.parent.as_str()]].push(link_index[joint.child.as_str()]);
    }
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        for &c in &children[l] {
            if !reached[c] {
                reached[c] = true;
                stack.push(c);
            }
        }
    }
    match reached.iter().position(|r| !r) {
        Some(lost) => Err(GraphError::Cycle {
            file: file.to_string(),
            link: links[lost].name.clone(),
            root: links[root].name.clone(),
        }),
        None => Ok(()),
    }
}

fn validate_inertial(
    file: &str,
    link: &LinkDescription,
    warnings: &mut Vec<Warning>,
) -> Result<(), GraphError> {
    let inertial = &link.inertial;
    let finite = inertial.mass.is_finite()
        && inertial.com.iter().all(|x| x.is_finite())
        && inertial.inertia.iter().all(|x| x.is_finite());
    if !finite {
        return Err(GraphError::InvalidInertia {
            file: file.to_string(),
            link: link.name.clone(),
            reason: "mass, mass centre or inertia is not finite".to_string(),
        });
    }
    if inertial.mass < 0.0 {
        return Err(GraphError::NegativeMass {
            file: file.to_string(),
            link: link.name.clone(),
            mass: inertial.mass,
        });
    }
    let i = &inertial.inertia;
    let scale = i.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if (i - i.transpose()).abs().max() > INERTIA_TOLERANCE * scale.max(1.0) {
        return Err(GraphError::InvalidInertia {
            file: file.to_string(),
            link: link.name.clone(),
            reason: "the inertia tensor is not symmetric".to_string(),
        });
    }
    let eigen = SymmetricEigen::new(*i);
    let min = eigen.eigenvalues.min();
    if min < -(NEGLIGIBLE_MOMENT + INERTIA_TOLERANCE * scale) {
        return Err(GraphError::InvalidInertia {
            file: file.to_string(),
            link: link.name.clone(),
            reason: format!(
                "the inertia tensor is not positive semi-definite (smallest principal moment {min:.6e} kg·m²)"
            ),
        });
    }
    if min < -INERTIA_TOLERANCE * scale {
        warnings.push(Warning {
            file: file.to_string(),
            element: format!("link '{}' <inertial><inertia>", link.name),
            message: format!(
                "smallest principal moment {min:.4e} kg·m² is slightly negative (below the {NEGLIGIBLE_MOMENT:e} kg·m² that counts as round-off; kept as given)"
            ),
        });
    }
    let mut p = [
        eigen.eigenvalues[0],
        eigen.eigenvalues[1],
        eigen.eigenvalues[2],
    ];
    p.sort_by(f64::total_cmp);
    if p[2] > (p[0] + p[1]) * (1.0 + 1e-6) + INERTIA_TOLERANCE * scale {
        warnings.push(Warning {
            file: file.to_string(),
            element: format!("link '{}' <inertial><inertia>", link.name),
            message: format!(
                "principal moments {:.4e}, {:.4e}, {:.4e} kg·m² violate the triangle inequality (not a physical body; kept as given)",
                p[0], p[1], p[2]
            ),
        });
    }
    Ok(())
}

fn validate_joint(file: &str, joint: &mut JointDescription) -> Result<(), GraphError> {
    let bad_number = |what: &str, value: String| GraphError::BadNumber {
        file: file.to_string(),
        element: format!("joint '{}' <{what}>", joint.name),
        attribute: "xyz".to_string(),
        value,
    };
    if !joint.origin.is_finite() {
        return Err(bad_number(
            "origin",
            format!("{:?}", joint.origin.translation.as_slice()),
        ));
    }
    let r = &joint.origin.rotation;
    let orthogonality = (r.transpose() * r - Matrix3::identity()).abs().max();
    if orthogonality > ROTATION_TOLERANCE || r.determinant() < 0.0 {
        return Err(GraphError::InvalidOrigin {
            file: file.to_string(),
            joint: joint.name.clone(),
            reason: format!(
                "the rotation is not a proper rotation matrix (|RᵀR - I| = {orthogonality:.3e}, det R = {:.6})",
                r.determinant()
            ),
        });
    }
    if !joint.axis.iter().all(|x| x.is_finite()) {
        return Err(bad_number("axis", format!("{:?}", joint.axis.as_slice())));
    }
    if joint.kind.is_movable() {
        joint.axis = unit_axis(&joint.axis).ok_or_else(|| GraphError::ZeroAxis {
            file: file.to_string(),
            joint: joint.name.clone(),
        })?;
    }
    if let Some(d) = &joint.dynamics
        && !(d.damping >= 0.0 && d.friction >= 0.0)
    {
        return Err(GraphError::BadDynamics {
            file: file.to_string(),
            joint: joint.name.clone(),
            damping: d.damping,
            friction: d.friction,
        });
    }
    if let Some(limits) = &joint.limits
        && limits.lower > limits.upper
    {
        return Err(GraphError::BadLimits {
            file: file.to_string(),
            joint: joint.name.clone(),
            lower: limits.lower,
            upper: limits.upper,
        });
    }
    Ok(())
}

/// The unit vector along a finite `axis`, or `None` for the zero vector.
///
/// Scale-safe: the axis is first divided by its largest entry, `a / max|aᵢ|`, whose norm lies in [1, √3],
/// so neither `‖a‖²` of a huge axis (`0 0 1e155` → `[0, 0, 1]`) overflows nor that of a tiny one
/// (`0 0 1e-200`) underflows to zero.
pub fn unit_axis(axis: &Vector3<f64>) -> Option<Vector3<f64>> {
    let largest = axis.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if largest == 0.0 || !largest.is_finite() {
        return None;
    }
    let scaled = axis / largest;
    Some(scaled / scaled.norm())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn axes_normalise_at_every_scale() {
        for scale in [1e155, 1e300, f64::MAX, 1.0, 1e-200, 5e-324] {
            let axis = unit_axis(&Vector3::new(0.0, 0.0, scale)).unwrap();
            assert_eq!(axis, Vector3::z(), "scale {scale:e}");
        }
        let oblique = unit_axis(&Vector3::new(1e200, 1e200, 0.0)).unwrap();
        assert_relative_eq!(
            oblique,
            Vector3::new(1.0, 1.0, 0.0) / 2f64.sqrt(),
            epsilon = 1e-15
        );
        assert_eq!(unit_axis(&Vector3::zeros()), None);
        assert_eq!(unit_axis(&Vector3::new(-0.0, 0.0, -0.0)), None);
    }

    #[test]
    fn combining_inertials_follows_the_parallel_axis_theorem() {
        let a = Inertial {
            mass: 2.0,
            com: Vector3::new(1.0, 0.0, 0.0),
            inertia: Matrix3::zeros(),
        };
        let b = Inertial {
            mass: 2.0,
            com: Vector3::new(-1.0, 0.0, 0.0),
            inertia: Matrix3::zeros(),
        };
        let c = a.combined(&b);
        assert_relative_eq!(c.mass, 4.0);
        assert_relative_eq!(c.com, Vector3::zeros());
        assert_relative_eq!(
            c.inertia,
            Matrix3::from_diagonal(&Vector3::new(0.0, 4.0, 4.0))
        );
    }
}
