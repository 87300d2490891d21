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
    Inertial, JointDescription, JointDynamics, JointKind, JointLimits, LinkDescription,
    RobotDescription,
};
use crate::error::GraphError;
use crate::spatial::Transform;

/// Largest URDF file read, in bytes (64 MiB): a 20 000-link chain with full inertial data is about 12 MB.
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// Reads and parses a URDF file of at most [`MAX_URDF_BYTES`]. Errors name the file.
pub fn read_urdf_file(path: &Path) -> Result<RobotDescription, GraphError> {
    let file = path.display().to_string();
    let text = read_text_file(path, MAX_URDF_BYTES, "a URDF file").map_err(|e| GraphError::Io {
        file: file.clone(),
        message: e.to_string(),
    })?;
    parse_urdf(&text, &file)
}

/// Reads a UTF-8 text file of at most `limit` bytes with memory bounded by the limit, whatever the file
/// is: a regular file, a pipe, or an endless device such as `/dev/zero`. `what` names the kind of file in
/// the error, e.g. `the file is larger than 64 MiB (the limit of a URDF file)`.
pub fn read_text_file(path: &Path, limit: u64, what: &str) -> std::io::Result<String> {
    use std::io::Read;
    let too_large = || {
        std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!(
                "the file is larger than {} (the limit of {what})",
                size_text(limit)
            ),
        )
    };
    let file = std::fs::File::open(path)?;
    let declared = file.metadata().map(|m| m.len()).unwrap_or(0);
    if declared > limit {
        return Err(too_large());
    }
    let mut bytes = Vec::with_capacity(declared as usize);
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// A size for messages: `64 MiB` when a whole number of mebibytes, else in bytes.
fn size_text(bytes: u64) -> String {
    const MIB: u64 = 1 << 20;
    if bytes >= MIB && bytes.is_multiple_of(MIB) {
        format!("{} MiB", bytes / MIB)
    } else {
        format!("{bytes} bytes")
    }
}

/// Parses URDF text; `source` labels the text in error messages (a path, or e.g. `<string>`).
pub fn parse_urdf(text: &str, source: &str) -> Result<RobotDescription, GraphError> {
    let cleaned = precheck(text, source)?;
    let robot = urdf_rs::read_from_string(&cleaned).map_err(|e| GraphError::Xml {
        file: source.to_string(),
        message: format!(
            "not a valid URDF document: {}",
            crate::error::printable(&one_line(&e.to_string()), 200)
        ),
    })?;
    Ok(convert(robot, source))
}

fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Attributes that hold numbers, per element name, with how many numbers each holds.
fn numeric_attributes(element: &str) -> &'static [(&'static str, usize)] {
    match element {
        "origin" => &[("xyz", 3), ("rpy", 3)],
        "axis" => &[("xyz", 3)],
        "mass" => &[("value", 1)],
        "inertia" => &[
            ("ixx", 1),
            ("ixy", 1),
            ("ixz", 1),
            ("iyy", 1),
            ("iyz", 1),
            ("izz", 1),
        ],
        "limit" => &[
            ("lower", 1),
            ("upper", 1),
            ("effort", 1),
            ("velocity", 1),
            ("acceleration", 1),
            ("deceleration", 1),
            ("jerk", 1),
        ],
        "dynamics" => &[("damping", 1), ("friction", 1)],
        "mimic" => &[("multiplier", 1), ("offset", 1)],
        "safety_controller" => &[
            ("soft_lower_limit", 1),
            ("soft_upper_limit", 1),
            ("k_position", 1),
            ("k_velocity", 1),
        ],
        "calibration" => &[("rising", 1), ("falling", 1)],
        "box" => &[("size", 3)],
        "cylinder" | "capsule" => &[("radius", 1), ("length", 1)],
        "sphere" => &[("radius", 1)],
        "mesh" => &[("scale", 3)],
        "color" => &[("rgba", 4)],
        _ => &[],
    }
}

/// Deepest element nesting accepted. URDF needs about six levels; the XML layer behind urdf-rs recurses
/// once per level, so a hostile file nested thousands deep would overflow the stack.
pub const MAX_NESTING: usize = 64;

/// Elements of a joint that must name a link.
const JOINT_LINKS: [&str; 2] = ["parent", "child"];

/// Attributes an element must carry (the URDF specification's required ones, which the XML layer would
/// otherwise refuse without naming the element).
fn required_attributes(element: &str) -> &'static [&'static str] {
    match element {
        "mass" => &["value"],
        "inertia" => &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
        "limit" => &["effort", "velocity"],
        _ => &[],
    }
}

/// Checks the XML and returns the text urdf-rs should read: well-formed, under `<robot>`, names without
/// control characters, every link, joint and material complete, and without the empty `<texture>`
/// elements urdf-rs cannot read.
fn precheck(text: &str, source: &str) -> Result<String, GraphError> {
    let xml_error = |message: String| GraphError::Xml {
        file: source.to_string(),
        message,
    };
    if text.trim().is_empty() {
        return Err(xml_error("the file is empty".to_string()));
    }
    check_nesting(text, source)?;
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        xml_error(match e {
            roxmltree::Error::DtdDetected => "a <!DOCTYPE> (DTD) is not accepted in a URDF: its entities could expand without bound or read other files".to_string(),
            e => format!("not well-formed XML: {}", crate::error::printable(&e.to_string(), 200)),
        })
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(xml_error(format!(
            "the top element is <{}>, a URDF starts with <robot>",
            root.tag_name().name()
        )));
    }
    check_names(&doc, text, source)?;
    let mut textures_to_drop = Vec::new();
    for top in root.children().filter(|n| n.is_element()) {
        let kind = top.tag_name().name();
        if matches!(kind, "link" | "joint" | "material") {
            check_top_element(&doc, &top, source, &mut textures_to_drop)?;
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
    Ok(without_ranges(text, textures_to_drop))
}

/// Names reach every message: one with a line break or another control character is refused here,
/// so that no later error spans two lines.
fn check_names(doc: &roxmltree::Document<'_>, text: &str, source: &str) -> Result<(), GraphError> {
    for node in doc.root_element().descendants().filter(|n| n.is_element()) {
        for attribute in node.attributes() {
            // As written in the file: the XML parser turns a line break in a value into a space, the
            // URDF reader does not.
            let value = text
                .get(attribute.range_value())
                .unwrap_or(attribute.value());
            let attribute = attribute.name();
            if matches!(attribute, "name" | "link")
                && value.chars().any(|c| c.is_control() || c == '&')
            {
                return Err(GraphError::Xml {
                    file: source.to_string(),
                    message: format!(
                        "<{}> at line {}: attribute '{attribute}' = \"{}\" holds a control character (a line break, tab or other) or an entity, which a name may not",
                        node.tag_name().name(),
                        doc.text_pos_at(node.range().start).row,
                        crate::error::printable(value, 80)
                    ),
                });
            }
        }
    }
    Ok(())
}

/// One `<link>`, `<joint>` or `<material>`: named (a material may not be), a joint with both links and a
/// supported type, and every element inside complete; its empty textures are added to `textures_to_drop`.
fn check_top_element(
    doc: &roxmltree::Document<'_>,
    top: &roxmltree::Node<'_, '_>,
    source: &str,
    textures_to_drop: &mut Vec<std::ops::Range<usize>>,
) -> Result<(), GraphError> {
    let kind = top.tag_name().name();
    let owner = match top.attribute("name") {
        Some(name) => format!("{kind} '{name}'"),
        None if kind == "material" => "material".to_string(),
        None => {
            return Err(GraphError::MissingAttribute {
                file: source.to_string(),
                element: format!(
                    "<{kind}> at line {}",
                    doc.text_pos_at(top.range().start).row
                ),
                attribute: "name".to_string(),
            });
        }
    };
    if kind == "joint" {
        check_joint_element(top, &owner, source)?;
    }
    for node in top.descendants().filter(|n| n.is_element()) {
        if node.has_tag_name("texture") && node.attribute("filename").is_none_or(str::is_empty) {
            textures_to_drop.push(node.range());
            continue;
        }
        check_element(&node, top, &owner, source)?;
    }
    Ok(())
}

/// A `<joint>` names its parent and child links and has a type this crate models.
fn check_joint_element(
    top: &roxmltree::Node<'_, '_>,
    owner: &str,
    source: &str,
) -> Result<(), GraphError> {
    for role in JOINT_LINKS {
        let link = top
            .children()
            .find(|n| n.has_tag_name(role))
            .and_then(|n| n.attribute("link"));
        if link.is_none() {
            return Err(GraphError::MissingAttribute {
                file: source.to_string(),
                element: format!("{owner} <{role}>"),
                attribute: "link".to_string(),
            });
        }
    }
    let kind = top.attribute("type").unwrap_or("");
    if !matches!(kind, "revolute" | "continuous" | "prismatic" | "fixed") {
        return Err(GraphError::UnsupportedJoint {
            file: source.to_string(),
            joint: top.attribute("name").unwrap_or("?").to_string(),
            kind: kind.to_string(),
        });
    }
    Ok(())
}

/// One element inside `top`: its required attributes present, an `<inertial>` with `<mass>` and
/// `<inertia>`, and every numeric attribute the right count of finite numbers.
fn check_element(
    node: &roxmltree::Node<'_, '_>,
    top: &roxmltree::Node<'_, '_>,
    owner: &str,
    source: &str,
) -> Result<(), GraphError> {
    let name = node.tag_name().name();
    let element = || format!("{owner} {}", element_path(node, top));
    if let Some(attribute) = required_attributes(name)
        .iter()
        .find(|a| node.attribute(**a).is_none())
    {
        return Err(GraphError::MissingAttribute {
            file: source.to_string(),
            element: element(),
            attribute: attribute.to_string(),
        });
    }
    if name == "inertial" {
        for child in ["mass", "inertia"] {
            if !node.children().any(|n| n.has_tag_name(child)) {
                return Err(GraphError::Xml {
                    file: source.to_string(),
                    message: format!("{}: the required <{child}> element is missing", element()),
                });
            }
        }
    }
    for &(attribute, count) in numeric_attributes(name) {
        let Some(value) = node.attribute(attribute) else {
            continue;
        };
        let ok = value
            .split_whitespace()
            .all(|tok| tok.parse::<f64>().is_ok_and(f64::is_finite));
        if !ok || value.trim().is_empty() {
            return Err(GraphError::BadNumber {
                file: source.to_string(),
                element: element(),
                attribute: attribute.to_string(),
                value: crate::error::printable(value, 80),
            });
        }
        let found = value.split_whitespace().count();
        if found != count {
            return Err(GraphError::WrongCount {
                file: source.to_string(),
                element: element(),
                attribute: attribute.to_string(),
                value: crate::error::printable(value, 80),
                expected: count,
                found,
            });
        }
    }
    Ok(())
}

/// `text` with the byte `ranges` (element spans, possibly nested) cut out.
fn without_ranges(text: &str, mut ranges: Vec<std::ops::Range<usize>>) -> String {
    if ranges.is_empty() {
        return text.to_string();
    }
    ranges.sort_by_key(|r| r.start);
    let mut cleaned = String::with_capacity(text.len());
    let mut at = 0;
    for range in ranges {
        if range.start >= at {
            cleaned.push_str(&text[at..range.start]);
            at = range.end;
        }
    }
    cleaned.push_str(&text[at..]);
    cleaned
}

/// Refuses text whose elements nest deeper than [`MAX_NESTING`], before any XML parser (each of which
/// recurses once per level) sees it. A scan of the tags alone, exact for well-formed XML; what it
/// misreads in malformed text the XML parser rejects afterwards.
fn check_nesting(text: &str, source: &str) -> Result<(), GraphError> {
    let bytes = text.as_bytes();
    let skip_past = |from: usize, end: &[u8]| -> usize {
        bytes[from..]
            .windows(end.len())
            .position(|w| w == end)
            .map_or(bytes.len(), |p| from + p + end.len())
    };
    let mut depth = 0usize;
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &bytes[i + 1..];
        if rest.starts_with(b"!--") {
            i = skip_past(i + 4, b"-->");
        } else if rest.starts_with(b"![CDATA[") {
            i = skip_past(i + 9, b"]]>");
        } else if rest.starts_with(b"?") {
            i = skip_past(i + 2, b"?>");
        } else if rest.starts_with(b"!") {
            i = skip_past(i + 2, b">");
        } else if rest.starts_with(b"/") {
            depth = depth.saturating_sub(1);
            i = skip_past(i + 2, b">");
        } else {
            // An opening tag: find its end outside quoted attribute values.
            let start = i;
            let mut quote = None;
            i += 1;
            while i < bytes.len() {
                match (quote, bytes[i]) {
                    (None, b'"' | b'\'') => quote = Some(bytes[i]),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                i += 1;
            }
            let self_closing = i > start + 1 && bytes[i - 1] == b'/';
            if !self_closing {
                depth += 1;
                if depth > MAX_NESTING {
                    let line = 1 + bytes[..start].iter().filter(|&&b| b == b'\n').count();
                    return Err(GraphError::Xml {
                        file: source.to_string(),
                        message: format!(
                            "elements are nested more than {MAX_NESTING} levels deep (line {line})"
                        ),
                    });
                }
            }
            i += 1;
        }
    }
    Ok(())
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
            // urdf-rs gives an absent <limit> as lower = upper (0, or ±inf from URDF 1.2 on): no limits.
            // lower > upper is kept so that validation rejects it.
            let l = &joint.limit;
            let limits = (matches!(kind, JointKind::Revolute | JointKind::Prismatic)
                && l.lower.is_finite()
                && l.upper.is_finite()
                && l.lower != l.upper)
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
                dynamics: joint.dynamics.map(|d| JointDynamics {
                    damping: d.damping,
                    friction: d.friction,
                }),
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
    fn reading_is_bounded() {
        let e = read_text_file(Path::new("/dev/zero"), 1 << 20, "a test file").unwrap_err();
        assert_eq!(
            e.to_string(),
            "the file is larger than 1 MiB (the limit of a test file)"
        );
        let e = read_urdf_file(Path::new("/dev/zero"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "/dev/zero: cannot read the file: the file is larger than 64 MiB (the limit of a URDF file)"
        );
    }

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
    fn nesting_is_limited_before_parsing() {
        let deep = format!(
            "<robot name=\"r\"><link name=\"a\">{}{}</link></robot>",
            "<x>".repeat(100_000),
            "</x>".repeat(100_000)
        );
        let e = parse_urdf(&deep, "f.urdf").unwrap_err().to_string();
        assert!(e.contains("nested more than"), "{e}");
        // Comments, processing instructions, self-closing tags and '>' inside attribute values do not count.
        let shallow = format!(
            "<?xml version=\"1.0\"?><robot name=\"r\"><!-- {} --><link name=\"a>\">{}</link></robot>",
            "<x>".repeat(200),
            "<y/>".repeat(200)
        );
        check_nesting(&shallow, "f.urdf").unwrap();
    }

    #[test]
    fn missing_names_and_wrong_counts_are_named() {
        let no_parent = TWO_LINKS.replace(r#"<parent link="a"/>"#, "");
        let e = parse_urdf(&no_parent, "f.urdf").unwrap_err();
        assert!(
            matches!(e, GraphError::MissingAttribute { ref element, .. } if element == "joint 'j' <parent>"),
            "{e}"
        );
        let short = TWO_LINKS.replace(r#"xyz="0 0 2""#, r#"xyz="0 2""#);
        let e = parse_urdf(&short, "f.urdf").unwrap_err();
        assert!(
            matches!(
                e,
                GraphError::WrongCount {
                    expected: 3,
                    found: 2,
                    ..
                }
            ),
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

#[cfg(test)]
mod required_parts {
    use super::*;

    fn joint_with(limit: &str) -> String {
        format!(
            r#"<robot name="v"><link name="a"/><link name="b"/>
            <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>{limit}</joint></robot>"#
        )
    }

    #[test]
    fn missing_required_parts_are_named() {
        let e = parse_urdf(&joint_with(r#"<limit lower="-1" upper="1"/>"#), "f.urdf")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("joint 'j' <limit>") && e.contains("effort"),
            "{e}"
        );
        let link = r#"<robot name="v"><link name="a"><inertial><mass value="1"/></inertial></link></robot>"#;
        let e = parse_urdf(link, "f.urdf").unwrap_err().to_string();
        assert!(
            e.contains("link 'a' <inertial>") && e.contains("<inertia>"),
            "{e}"
        );
        let partial = r#"<robot name="v"><link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link></robot>"#;
        let e = parse_urdf(partial, "f.urdf").unwrap_err().to_string();
        assert!(e.contains("<inertia>") && e.contains("ixy"), "{e}");
    }

    #[test]
    fn dynamics_are_kept_and_checked() {
        let text = |damping: &str| {
            format!(
                r#"<robot name="r"><link name="a"/><link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
                <joint name="j" type="continuous"><parent link="a"/><child link="b"/><dynamics damping="{damping}" friction="0.3"/></joint></robot>"#
            )
        };
        let model = crate::Model::from_urdf_str(&text("0.7"), "<string>").unwrap();
        let d = model.joints()[0].dynamics.unwrap();
        assert_eq!((d.damping, d.friction), (0.7, 0.3));
        let e = crate::Model::from_urdf_str(&text("-1"), "r.urdf").unwrap_err();
        assert_eq!(
            e.to_string(),
            "r.urdf: joint 'j' <dynamics>: damping -1 and friction 0.3 must not be negative"
        );
    }
}
