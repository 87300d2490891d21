//! Reading URDF text into a [`RobotDescription`].
//!
//! urdf-rs is only the XML-to-struct layer here; none of its types leave this module and its ROS helpers
//! (package lookup, xacro) are never called. Before handing the text to it, a light pass over the XML tree
//! gives precise diagnostics that urdf-rs cannot: well-formedness with line and column, unsupported joint
//! types by joint name, and unparsable or non-finite numbers by element and attribute. The same pass drops
//! `<texture>` elements without a filename (real robots have them and urdf-rs refuses them; textures do not
//! matter for dynamics).

use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use crate::description::{
    Inertial, JointDescription, JointKind, JointLimits, LinkDescription, RobotDescription,
};
use crate::error::GraphError;
use crate::spatial::Transform;

/// Reads and parses a URDF file. Errors name the file.
pub fn read_urdf_file(path: &Path) -> Result<RobotDescription, GraphError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| GraphError::Io {
        file: file.clone(),
        message: e.to_string(),
    })?;
    parse_urdf(&text, &file)
}

/// Parses URDF text; `source` labels the text in error messages (a path, or e.g. `<string>`).
pub fn parse_urdf(text: &str, source: &str) -> Result<RobotDescription, GraphError> {
    let cleaned = precheck(text, source)?;
    let robot = urdf_rs::read_from_string(&cleaned).map_err(|e| GraphError::Xml {
        file: source.to_string(),
        message: format!("not a valid URDF document: {}", one_line(&e.to_string())),
    })?;
    Ok(convert(robot, source))
}

fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Attributes that hold numbers, per element name.
fn numeric_attributes(element: &str) -> &'static [&'static str] {
    match element {
        "origin" => &["xyz", "rpy"],
        "axis" => &["xyz"],
        "mass" => &["value"],
        "inertia" => &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
        "limit" => &["lower", "upper", "effort", "velocity"],
        "dynamics" => &["damping", "friction"],
        "mimic" => &["multiplier", "offset"],
        _ => &[],
    }
}

/// Checks the XML and returns the text urdf-rs should read.
fn precheck(text: &str, source: &str) -> Result<String, GraphError> {
    let xml_error = |message: String| GraphError::Xml {
        file: source.to_string(),
        message,
    };
    if text.trim().is_empty() {
        return Err(xml_error("the file is empty".to_string()));
    }
    let doc = roxmltree::Document::parse(text)
        .map_err(|e| xml_error(format!("not well-formed XML: {e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(xml_error(format!(
            "the top element is <{}>, a URDF starts with <robot>",
            root.tag_name().name()
        )));
    }
    let mut textures_to_drop = Vec::new();
    for top in root.children().filter(|n| n.is_element()) {
        let owner = match top.tag_name().name() {
            kind @ ("link" | "joint") => {
                format!("{kind} '{}'", top.attribute("name").unwrap_or("?"))
            }
            _ => continue,
        };
        if top.tag_name().name() == "joint" {
            let kind = top.attribute("type").unwrap_or("");
            if !matches!(kind, "revolute" | "continuous" | "prismatic" | "fixed") {
                return Err(GraphError::UnsupportedJoint {
                    file: source.to_string(),
                    joint: top.attribute("name").unwrap_or("?").to_string(),
                    kind: kind.to_string(),
                });
            }
        }
        for node in top.descendants().filter(|n| n.is_element()) {
            let name = node.tag_name().name();
            if name == "texture" && node.attribute("filename").is_none_or(str::is_empty) {
                textures_to_drop.push(node.range());
                continue;
            }
            for &attribute in numeric_attributes(name) {
                let Some(value) = node.attribute(attribute) else {
                    continue;
                };
                let ok = value
                    .split_whitespace()
                    .all(|tok| tok.parse::<f64>().is_ok_and(f64::is_finite));
                if !ok || value.trim().is_empty() {
                    let path = element_path(&node, &top);
                    return Err(GraphError::BadNumber {
                        file: source.to_string(),
                        element: format!("{owner} {path}"),
                        attribute: attribute.to_string(),
                        value: value.to_string(),
                    });
                }
            }
        }
    }
    // Materials may also sit at the top level.
    for node in root.descendants().filter(|n| n.has_tag_name("texture")) {
        let range = node.range();
        if node.attribute("filename").is_none_or(str::is_empty)
            && !textures_to_drop.contains(&range)
        {
            textures_to_drop.push(range);
        }
    }
    if textures_to_drop.is_empty() {
        return Ok(text.to_string());
    }
    textures_to_drop.sort_by_key(|r| r.start);
    let mut cleaned = String::with_capacity(text.len());
    let mut at = 0;
    for range in textures_to_drop {
        if range.start >= at {
            cleaned.push_str(&text[at..range.start]);
            at = range.end;
        }
    }
    cleaned.push_str(&text[at..]);
    Ok(cleaned)
}

/// `<inertial><mass>`-style path from the link or joint element down to `node`.
fn element_path(node: &roxmltree::Node, top: &roxmltree::Node) -> String {
    let mut parts = Vec::new();
    let mut current = Some(*node);
    while let Some(n) = current {
        if n == *top {
            break;
        }
        parts.push(format!("<{}>", n.tag_name().name()));
        current = n.parent_element();
    }
    parts.reverse();
    parts.concat()
}

fn convert(robot: urdf_rs::Robot, source: &str) -> RobotDescription {
    let links = robot
        .links
        .into_iter()
        .map(|link| {
            let i = &link.inertial;
            let placement = Transform::from_xyz_rpy(i.origin.xyz.0, i.origin.rpy.0);
            let t = &i.inertia;
            let local = Inertial {
                mass: i.mass.value,
                com: Vector3::zeros(),
                inertia: Matrix3::new(
                    t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
                ),
            };
            LinkDescription {
                name: link.name,
                inertial: local.expressed_in_parent(&placement),
            }
        })
        .collect();
    let joints = robot
        .joints
        .into_iter()
        .map(|joint| {
            let kind = match joint.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                // The precheck refused every other type.
                _ => JointKind::Fixed,
            };
            let l = &joint.limit;
            let limits = (matches!(kind, JointKind::Revolute | JointKind::Prismatic)
                && l.lower.is_finite()
                && l.upper.is_finite()
                && l.lower < l.upper)
                .then_some(JointLimits {
                    lower: l.lower,
                    upper: l.upper,
                    effort: l.effort,
                    velocity: l.velocity,
                });
            JointDescription {
                name: joint.name,
                kind,
                parent: joint.parent.link,
                child: joint.child.link,
                origin: Transform::from_xyz_rpy(joint.origin.xyz.0, joint.origin.rpy.0),
                axis: Vector3::from(joint.axis.xyz.0),
                limits,
                mimic: joint.mimic.map(|m| m.joint),
            }
        })
        .collect();
    RobotDescription {
        name: robot.name,
        source: source.to_string(),
        links,
        joints,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_LINKS: &str = r#"<robot name="r">
      <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
        <visual><geometry><box size="1 1 1"/></geometry><material name="m"><texture/></material></visual></link>
      <link name="b"/>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 2"/></joint>
    </robot>"#;

    #[test]
    fn texture_without_filename_is_dropped() {
        let d = parse_urdf(TWO_LINKS, "<string>").expect("loads");
        assert_eq!(d.links.len(), 2);
        assert_eq!(d.joints[0].kind, JointKind::Continuous);
    }

    #[test]
    fn bad_number_names_element_and_attribute() {
        let text = TWO_LINKS.replace(r#"<mass value="1"/>"#, r#"<mass value="abc"/>"#);
        let e = parse_urdf(&text, "f.urdf").unwrap_err().to_string();
        assert!(
            e.contains("f.urdf") && e.contains("link 'a'") && e.contains("<mass>"),
            "{e}"
        );
    }

    #[test]
    fn floating_joint_is_named() {
        let text = TWO_LINKS.replace("continuous", "floating");
        let e = parse_urdf(&text, "f.urdf").unwrap_err();
        assert!(matches!(e, GraphError::UnsupportedJoint { ref joint, .. } if joint == "j"));
    }
}
