//! The compiled, immutable model: flat arrays in depth-first order, built once from a description.
//!
//! Bodies are the rigid bodies left after merging every fixed joint into its parent; body 0 is the root,
//! fixed to the world. Each other body `b` is driven by exactly one movable joint, `b - 1`, so joint
//! coordinates, joints and non-root bodies share one order: depth-first from the root, children in the
//! order of the description. Every numeric pass is a forward loop over this order or a backward loop over
//! its reverse, never a recursion, so deep trees cannot overflow the stack.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::Vector3;

use crate::description::{
    Inertial, JointDescription, JointDynamics, JointKind, JointLimits, LinkDescription,
    RobotDescription,
};
use crate::error::{GraphError, Warning};
use crate::joint::CompiledJoint;
use crate::spatial::Transform;
use crate::urdf;

/// One rigid body of the model (one VDC object subsystem).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The link whose frame is the body frame {B}.
    pub name: String,
    /// Parent body (`None` for the root).
    pub parent: Option<usize>,
    /// Child bodies, in description order.
    pub children: Vec<usize>,
    /// Inertial data of every link merged into this body, in the body frame.
    pub inertial: Inertial,
    /// Indices into [`Model::frames`] of the links merged into this body (the body's own link first).
    pub links: Vec<usize>,
}

/// One movable joint (one VDC joint subsystem).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name in the description.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// The body carrying the joint's driven cut {T}.
    pub parent_body: usize,
    /// The body it drives (its frame is the joint's driving cut {B}).
    pub child_body: usize,
    /// Placement of {T} in the parent body frame, `^{B_p}T_{T}` (constant).
    pub placement: Transform,
    /// Limits, if given.
    pub limits: Option<JointLimits>,
    /// The joint this one mimics in the description (it stays an independent coordinate).
    pub mimic: Option<String>,
    /// Damping and friction from the description (URDF `<dynamics>`), if given.
    pub dynamics: Option<JointDynamics>,
}

/// Where a link's frame sits: on which body, and where on it.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFrame {
    /// The link's name.
    pub name: String,
    /// The body the link belongs to.
    pub body: usize,
    /// `^{B}T_{link}`: placement of the link frame in the body frame (identity for a body's own link).
    pub placement: Transform,
    /// The fixed joint that merged this link into its body (`None` for a body's own link).
    pub fixed_joint: Option<String>,
}

/// The compiled robot: topology, geometry and inertia in flat arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    name: String,
    source: String,
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    frames: Vec<LinkFrame>,
    joint_lookup: HashMap<String, usize>,
    link_lookup: HashMap<String, usize>,
    warnings: Vec<Warning>,
    compiled: Vec<CompiledJoint>,
}

impl Model {
    /// Reads, validates and compiles a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, GraphError> {
        Model::from_description(urdf::read_urdf_file(path.as_ref())?)
    }

    /// Reads, validates and compiles URDF text; `source` labels it in error messages.
    pub fn from_urdf_str(text: &str, source: &str) -> Result<Model, GraphError> {
        Model::from_description(urdf::parse_urdf(text, source)?)
    }

    /// Validates and compiles a description.
    pub fn from_description(mut description: RobotDescription) -> Result<Model, GraphError> {
        let warnings = description.validate()?;
        compile(description, warnings)
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Where the description came from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Number of joint coordinates (= movable joints = non-root bodies).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Rigid bodies in depth-first order; body 0 is the root.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Movable joints; joint `j` drives body `j + 1`.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The movable joints compiled for the numeric passes, in joint order.
    pub fn compiled_joints(&self) -> &[CompiledJoint] {
        &self.compiled
    }

    /// Every link of the description, with its body and placement.
    pub fn frames(&self) -> &[LinkFrame] {
        &self.frames
    }

    /// Warnings found while validating.
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// Index of a movable joint by its name.
    pub fn joint_index(&self, name: &str) -> Result<usize, GraphError> {
        self.joint_lookup
            .get(name)
            .copied()
            .ok_or_else(|| GraphError::UnknownJoint {
                robot: self.name.clone(),
                joint: name.to_string(),
            })
    }

    /// Index into [`Model::frames`] of a link by its name.
    pub fn frame_index(&self, name: &str) -> Result<usize, GraphError> {
        self.link_lookup
            .get(name)
            .copied()
            .ok_or_else(|| GraphError::UnknownLink {
                robot: self.name.clone(),
                link: name.to_string(),
            })
    }

    /// Names of the movable joints in model order.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }

    /// The name → index map of the movable joints. The index is the joint's place in every per-joint
    /// slice (`q`, `q̇`, `τ`, gains, trajectories): model order, as [`Model::joint_names`] lists them.
    ///
    /// ```
    /// # let urdf = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    /// #   <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
    /// #   <joint name="j2" type="continuous"><parent link="b"/><child link="c"/></joint></robot>"#;
    /// let model = vdc_graph::Model::from_urdf_str(urdf, "<string>")?;
    /// let index = model.joint_indices();
    /// assert_eq!(index["j2"], 1);
    /// for (name, &j) in index {
    ///     assert_eq!(model.joints()[j].name, *name);
    /// }
    /// # Ok::<(), vdc_graph::GraphError>(())
    /// ```
    pub fn joint_indices(&self) -> &HashMap<String, usize> {
        &self.joint_lookup
    }

    /// One value per joint in model order, from values given by joint name; joints not named are 0. A
    /// name that is not a movable joint is an error naming it.
    ///
    /// ```
    /// # let urdf = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    /// #   <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
    /// #   <joint name="j2" type="continuous"><parent link="b"/><child link="c"/></joint></robot>"#;
    /// let model = vdc_graph::Model::from_urdf_str(urdf, "<string>")?;
    /// assert_eq!(model.joint_vector([("j2", 0.5)])?, vec![0.0, 0.5]);
    /// assert!(model.joint_vector([("j3", 0.5)]).is_err());
    /// # Ok::<(), vdc_graph::GraphError>(())
    /// ```
    pub fn joint_vector<I, S>(&self, named: I) -> Result<Vec<f64>, GraphError>
    where
        I: IntoIterator<Item = (S, f64)>,
        S: AsRef<str>,
    {
        let mut values = vec![0.0; self.dof()];
        for (name, value) in named {
            values[self.joint_index(name.as_ref())?] = value;
        }
        Ok(values)
    }

    /// The mass of the whole robot, every body (the root included), kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertial.mass).sum()
    }

    /// The joint driving body `body` (`None` for the root, or for an index beyond the bodies).
    pub fn joint_of_body(&self, body: usize) -> Option<&Joint> {
        body.checked_sub(1).and_then(|j| self.joints.get(j))
    }

    /// Checks that a slice has one value per joint coordinate.
    pub fn check_len(&self, what: &str, found: usize) -> Result<(), GraphError> {
        if found == self.dof() {
            Ok(())
        } else {
            Err(GraphError::WrongLength {
                what: what.to_string(),
                expected: self.dof(),
                found,
            })
        }
    }
}

/// Compiles a validated description. Every derived quantity — each composed placement, each merged mass,
/// mass centre and inertia, each body's inertia about its own frame and the robot's total mass — is checked
/// finite: finite inputs can still overflow when combined (two masses of 1e308 kg, a mass centre 1e308 m
/// away), and a non-finite model would give non-finite answers without an error.
fn compile(description: RobotDescription, warnings: Vec<Warning>) -> Result<Model, GraphError> {
    let RobotDescription {
        name,
        source,
        links,
        joints,
    } = description;
    let tree = LinkTree::new(&links, &joints);
    let mut assembly = Assembly::rooted_at(&links[tree.root]);
    assembly.fold(&source, &links, &joints, &tree)?;
    check_bodies(&source, &name, &assembly.bodies)?;
    Ok(assembly.into_model(name, source, warnings))
}

/// The description's links as a tree: each link's index by name, its child joints in description order
/// (validation guarantees one parent per link) and the root link.
struct LinkTree<'a> {
    index: HashMap<&'a str, usize>,
    child_joints: Vec<Vec<usize>>,
    root: usize,
}

impl<'a> LinkTree<'a> {
    fn new(links: &'a [LinkDescription], joints: &[JointDescription]) -> LinkTree<'a> {
        let index: HashMap<&str, usize> = links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
        let mut has_parent = vec![false; links.len()];
        for (j, joint) in joints.iter().enumerate() {
            child_joints[index[joint.parent.as_str()]].push(j);
            has_parent[index[joint.child.as_str()]] = true;
        }
        let root = has_parent.iter().position(|p| !p).unwrap_or(0);
        LinkTree {
            index,
            child_joints,
            root,
        }
    }
}

/// One pending joint of the depth-first fold: its index, the body of its parent link and the parent
/// link's placement in that body.
type Pending = (usize, usize, Transform);

/// The model's bodies, movable joints and link frames as the fold builds them.
struct Assembly {
    bodies: Vec<Body>,
    joints: Vec<Joint>,
    frames: Vec<LinkFrame>,
}

impl Assembly {
    /// The root link alone: body 0 and frame 0.
    fn rooted_at(root: &LinkDescription) -> Assembly {
        Assembly {
            bodies: vec![Body {
                name: root.name.clone(),
                parent: None,
                children: Vec::new(),
                inertial: root.inertial,
                links: vec![0],
            }],
            joints: Vec::new(),
            frames: vec![LinkFrame {
                name: root.name.clone(),
                body: 0,
                placement: Transform::identity(),
                fixed_joint: None,
            }],
        }
    }

    /// Depth-first over the links with an explicit stack (children pushed in reverse, so that they are
    /// visited in order): a movable joint starts a body, a fixed joint welds its child link to its
    /// parent's body.
    fn fold(
        &mut self,
        source: &str,
        links: &[LinkDescription],
        joints: &[JointDescription],
        tree: &LinkTree<'_>,
    ) -> Result<(), GraphError> {
        let mut stack: Vec<Pending> = Vec::new();
        let push_children = |stack: &mut Vec<Pending>, link: usize, body: usize, at: Transform| {
            stack.extend(tree.child_joints[link].iter().rev().map(|&j| (j, body, at)));
        };
        push_children(&mut stack, tree.root, 0, Transform::identity());
        while let Some((j, parent_body, parent_link_placement)) = stack.pop() {
            let joint = &joints[j];
            let child_link = tree.index[joint.child.as_str()];
            let joint_frame = parent_link_placement.compose(&joint.origin);
            if !joint_frame.is_finite() {
                return Err(overflow(
                    source,
                    format!("joint '{}' <origin>", joint.name),
                    format!(
                        "its frame's placement in body '{}'",
                        self.bodies[parent_body].name
                    ),
                    vector_text(&joint_frame.translation),
                ));
            }
            let link = &links[child_link];
            if joint.kind.is_movable() {
                let body = self.add_movable(joint, link, parent_body, joint_frame);
                push_children(&mut stack, child_link, body, Transform::identity());
            } else {
                self.weld(source, joint, link, parent_body, joint_frame)?;
                push_children(&mut stack, child_link, parent_body, joint_frame);
            }
        }
        Ok(())
    }

    /// A movable joint at `placement` in `parent_body`: a new body for `link`, its index returned.
    fn add_movable(
        &mut self,
        joint: &JointDescription,
        link: &LinkDescription,
        parent_body: usize,
        placement: Transform,
    ) -> usize {
        let body = self.bodies.len();
        self.joints.push(Joint {
            name: joint.name.clone(),
            kind: joint.kind,
            axis: joint.axis,
            parent_body,
            child_body: body,
            placement,
            limits: joint.limits,
            mimic: joint.mimic.clone(),
            dynamics: joint.dynamics,
        });
        self.bodies[parent_body].children.push(body);
        self.bodies.push(Body {
            name: link.name.clone(),
            parent: Some(parent_body),
            children: Vec::new(),
            inertial: link.inertial,
            links: vec![self.frames.len()],
        });
        self.frames.push(LinkFrame {
            name: link.name.clone(),
            body,
            placement: Transform::identity(),
            fixed_joint: None,
        });
        body
    }

    /// A fixed joint at `placement` in `body`: `link`'s inertia merged into the body (checked finite)
    /// and its frame placed there.
    fn weld(
        &mut self,
        source: &str,
        joint: &JointDescription,
        link: &LinkDescription,
        body: usize,
        placement: Transform,
    ) -> Result<(), GraphError> {
        let merged = link.inertial.expressed_in_parent(&placement);
        let target = &mut self.bodies[body];
        target.inertial = target.inertial.combined(&merged);
        check_inertial(
            source,
            &target.inertial,
            || {
                format!(
                    "link '{}' (welded to body '{}' by fixed joint '{}')",
                    link.name, target.name, joint.name
                )
            },
            "merged",
        )?;
        target.links.push(self.frames.len());
        self.frames.push(LinkFrame {
            name: link.name.clone(),
            body,
            placement,
            fixed_joint: Some(joint.name.clone()),
        });
        Ok(())
    }

    /// The finished model, with its name lookups and compiled joints.
    fn into_model(self, name: String, source: String, warnings: Vec<Warning>) -> Model {
        let joint_lookup = self
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.clone(), i))
            .collect();
        let link_lookup = self
            .frames
            .iter()
            .enumerate()
            .map(|(i, f)| (f.name.clone(), i))
            .collect();
        let compiled = self.joints.iter().map(CompiledJoint::new).collect();
        Model {
            name,
            source,
            bodies: self.bodies,
            joints: self.joints,
            compiled,
            frames: self.frames,
            joint_lookup,
            link_lookup,
            warnings,
        }
    }
}

/// Every body's inertial data, its inertia about its own frame and the total mass checked finite.
fn check_bodies(source: &str, robot: &str, bodies: &[Body]) -> Result<(), GraphError> {
    let mut total_mass = 0.0;
    for body in bodies {
        let element = || format!("link '{}'", body.name);
        check_inertial(source, &body.inertial, element, "body")?;
        let about_frame = inertia_about_frame(&body.inertial);
        if !about_frame.iter().all(|x| x.is_finite()) {
            return Err(overflow(
                source,
                element(),
                "its inertia about the link frame, I_c + m (|c|² 1 - c cᵀ),".to_string(),
                format!(
                    "mass {} kg, mass centre {}",
                    number_text(body.inertial.mass),
                    vector_text(&body.inertial.com)
                ),
            ));
        }
        total_mass += body.inertial.mass;
    }
    if !total_mass.is_finite() {
        return Err(overflow(
            source,
            format!("robot '{robot}'"),
            "the total mass".to_string(),
            format!("{} kg", number_text(total_mass)),
        ));
    }
    Ok(())
}

fn overflow(source: &str, element: String, quantity: String, detail: String) -> GraphError {
    GraphError::Overflow {
        file: source.to_string(),
        element,
        quantity,
        detail,
    }
}

/// `[x, y, z]` for messages, each entry as [`number_text`] writes it.
fn vector_text(v: &Vector3<f64>) -> String {
    format!(
        "[{}, {}, {}]",
        number_text(v.x),
        number_text(v.y),
        number_text(v.z)
    )
}

/// A number for messages: plain when moderate, in exponent form when huge or tiny (`1e200`, not 201
/// digits).
fn number_text(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Checks the mass, mass centre and inertia of a body (`adjective`: `merged` or `body`) finite.
fn check_inertial(
    source: &str,
    inertial: &Inertial,
    element: impl Fn() -> String,
    adjective: &str,
) -> Result<(), GraphError> {
    let quantity = |what: &str| format!("the {adjective} {what}");
    if !inertial.mass.is_finite() {
        return Err(overflow(
            source,
            element(),
            quantity("mass"),
            format!("{} kg", number_text(inertial.mass)),
        ));
    }
    if !inertial.com.iter().all(|x| x.is_finite()) {
        return Err(overflow(
            source,
            element(),
            quantity("mass centre"),
            vector_text(&inertial.com),
        ));
    }
    if !inertial.inertia.iter().all(|x| x.is_finite()) {
        let diagonal = inertial.inertia.diagonal();
        return Err(overflow(
            source,
            element(),
            quantity("inertia"),
            format!("diagonal {}", vector_text(&diagonal)),
        ));
    }
    Ok(())
}

/// The rotational inertia about the body frame's origin, `I_o = I_c + m (|c|² 1 - c cᵀ)` (parallel axis
/// theorem): the largest number the rigid-body algorithms form from a body's inertial data.
fn inertia_about_frame(inertial: &Inertial) -> nalgebra::Matrix3<f64> {
    let c = inertial.com;
    inertial.inertia
        + inertial.mass * (nalgebra::Matrix3::identity() * c.dot(&c) - c * c.transpose())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const BRANCHED: &str = r#"<robot name="t">
      <link name="base"/>
      <link name="torso"><inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <link name="r1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <link name="tool"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <joint name="waist" type="revolute"><parent link="base"/><child link="torso"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="left" type="revolute"><parent link="torso"/><child link="l1"/><origin xyz="0 0.2 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="right" type="prismatic"><parent link="torso"/><child link="r1"/><origin xyz="0 -0.2 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="tool_fix" type="fixed"><parent link="l1"/><child link="tool"/><origin xyz="0.3 0 0"/></joint>
    </robot>"#;

    #[test]
    fn bodies_follow_depth_first_file_order() {
        let m = Model::from_urdf_str(BRANCHED, "<string>").unwrap();
        let names: Vec<_> = m.bodies().iter().map(|b| b.name.as_str()).collect();
        assert_eq!(names, ["base", "torso", "l1", "r1"]);
        assert_eq!(
            m.joint_names().collect::<Vec<_>>(),
            ["waist", "left", "right"]
        );
        assert_eq!(m.bodies()[1].children, vec![2, 3]);
        // The tool is merged into l1: mass and mass centre combine.
        let l1 = &m.bodies()[2].inertial;
        assert_relative_eq!(l1.mass, 1.5);
        assert_relative_eq!(l1.com.x, 0.1, epsilon = 1e-15);
        assert_eq!(m.frames()[m.frame_index("tool").unwrap()].body, 2);
    }

    #[test]
    fn unknown_names_are_errors() {
        let m = Model::from_urdf_str(BRANCHED, "<string>").unwrap();
        assert!(matches!(
            m.joint_index("nope"),
            Err(GraphError::UnknownJoint { .. })
        ));
        assert!(matches!(
            m.joint_index("tool_fix"),
            Err(GraphError::UnknownJoint { .. })
        ));
    }
}
