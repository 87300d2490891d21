//! Errors raised while reading, validating and addressing a robot description.
//!
//! Every variant names the source (`file`: a path, or a label such as `<string>` for text given through the
//! API) and the element at fault, and its message fits on one line, so that a command-line tool can print it
//! as it is.

use thiserror::Error;

/// Everything that can be wrong with a robot description or with a name used to address it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GraphError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {message}")]
    Io {
        /// Path of the file.
        file: String,
        /// What the operating system said.
        message: String,
    },
    /// The text is not well-formed XML, or not a URDF document.
    #[error("{file}: {message}")]
    Xml {
        /// Source of the text.
        file: String,
        /// What is wrong, with the line and column where known.
        message: String,
    },
    /// An attribute is not a number, or not a finite one.
    #[error("{file}: {element}: attribute '{attribute}' = \"{value}\" is not a finite number")]
    BadNumber {
        /// Source of the text.
        file: String,
        /// The element holding the attribute, e.g. `link 'arm' <inertial><mass>`.
        element: String,
        /// The attribute name.
        attribute: String,
        /// The text found.
        value: String,
    },
    /// An attribute holds the wrong number of numbers (e.g. an `xyz` with two).
    #[error(
        "{file}: {element}: attribute '{attribute}' = \"{value}\" must hold {expected} number(s), found {found}"
    )]
    WrongCount {
        /// Source of the text.
        file: String,
        /// The element holding the attribute.
        element: String,
        /// The attribute name.
        attribute: String,
        /// The text found.
        value: String,
        /// How many numbers the attribute takes.
        expected: usize,
        /// How many it holds.
        found: usize,
    },
    /// A required attribute is absent (a link without a name, a joint's `<parent>` without a link).
    #[error("{file}: {element}: the required attribute '{attribute}' is missing")]
    MissingAttribute {
        /// Source of the text.
        file: String,
        /// The element, e.g. `joint 'j1' <parent>` or `<link> at line 3`.
        element: String,
        /// The attribute name.
        attribute: String,
    },
    /// The robot has no `<link>` at all.
    #[error("{file}: the robot has no <link> element")]
    NoLinks {
        /// Source of the text.
        file: String,
    },
    /// Two links share a name.
    #[error("{file}: link '{link}' is defined more than once")]
    DuplicateLink {
        /// Source of the text.
        file: String,
        /// The repeated name.
        link: String,
    },
    /// Two joints share a name.
    #[error("{file}: joint '{joint}' is defined more than once")]
    DuplicateJoint {
        /// Source of the text.
        file: String,
        /// The repeated name.
        joint: String,
    },
    /// A joint refers to a link that does not exist.
    #[error("{file}: joint '{joint}': its {role} link '{link}' does not exist")]
    MissingLink {
        /// Source of the text.
        file: String,
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link's name.
        link: String,
    },
    /// A joint connects a link to itself.
    #[error("{file}: joint '{joint}' has link '{link}' as both parent and child")]
    SelfLoop {
        /// Source of the text.
        file: String,
        /// The joint.
        joint: String,
        /// The link.
        link: String,
    },
    /// A link is the child of two joints (a closed chain, which a tree cannot hold).
    #[error("{file}: link '{link}' is the child of two joints, '{first}' and '{second}'")]
    MultipleParents {
        /// Source of the text.
        file: String,
        /// The link.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second joint naming it as child.
        second: String,
    },
    /// Several links have no parent joint.
    #[error(
        "{file}: the robot has {count} root links ({roots}); exactly one link may have no parent joint"
    )]
    MultipleRoots {
        /// Source of the text.
        file: String,
        /// How many roots.
        count: usize,
        /// Their names, comma separated (at most a few).
        roots: String,
    },
    /// Every link is some joint's child: the joints form a cycle.
    #[error(
        "{file}: the joints form a cycle through link '{link}' (no link is free of a parent joint)"
    )]
    NoRoot {
        /// Source of the text.
        file: String,
        /// A link on the cycle.
        link: String,
    },
    /// Links that cannot be reached from the root: they sit on a cycle.
    #[error(
        "{file}: link '{link}' is not reachable from the root link '{root}': the joints form a cycle"
    )]
    Cycle {
        /// Source of the text.
        file: String,
        /// A link on the cycle.
        link: String,
        /// The root link.
        root: String,
    },
    /// A joint type the tree model does not take from a file.
    #[error(
        "{file}: joint '{joint}' has type '{kind}', which is not supported (use revolute, continuous, prismatic or fixed; a floating base is chosen through the API)"
    )]
    UnsupportedJoint {
        /// Source of the text.
        file: String,
        /// The joint.
        joint: String,
        /// The type found.
        kind: String,
    },
    /// A movable joint with a zero axis.
    #[error("{file}: joint '{joint}' has a zero <axis> vector; a movable joint needs a direction")]
    ZeroAxis {
        /// Source of the text.
        file: String,
        /// The joint.
        joint: String,
    },
    /// A negative mass.
    #[error("{file}: link '{link}' <inertial><mass>: mass {mass} kg is negative")]
    NegativeMass {
        /// Source of the text.
        file: String,
        /// The link.
        link: String,
        /// The mass found.
        mass: f64,
    },
    /// An inertia tensor that is not positive semi-definite.
    #[error("{file}: link '{link}' <inertial><inertia>: {reason}")]
    InvalidInertia {
        /// Source of the text.
        file: String,
        /// The link.
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// A joint origin whose rotation is not a proper rotation matrix (possible only for a robot built in
    /// code: a URDF `rpy` always gives one).
    #[error("{file}: joint '{joint}' <origin>: {reason}")]
    InvalidOrigin {
        /// Source of the description.
        file: String,
        /// The joint.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// A quantity derived from the description (a merged mass, mass centre or inertia, a composed
    /// placement, a body's inertia about its frame) is not finite: the description's numbers are too large
    /// to combine in double precision, though each is finite on its own.
    #[error(
        "{file}: {element}: {quantity} is not finite ({detail}); the numbers given are too large"
    )]
    Overflow {
        /// Source of the description.
        file: String,
        /// The element at fault, e.g. `link 'tool' (merged through fixed joint 'tool_fix')`.
        element: String,
        /// The derived quantity, e.g. `the merged mass centre of body 'arm'`.
        quantity: String,
        /// Its value, as far as it can be printed.
        detail: String,
    },
    /// Negative damping or friction in a joint's `<dynamics>`.
    #[error(
        "{file}: joint '{joint}' <dynamics>: damping {damping} and friction {friction} must not be negative"
    )]
    BadDynamics {
        /// Source of the text.
        file: String,
        /// The joint.
        joint: String,
        /// Damping given.
        damping: f64,
        /// Friction given.
        friction: f64,
    },
    /// A joint limit with lower above upper.
    #[error("{file}: joint '{joint}' <limit>: lower {lower} is above upper {upper}")]
    BadLimits {
        /// Source of the text.
        file: String,
        /// The joint.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A name given through the API or a data file that is not a movable joint of the robot.
    #[error("robot '{robot}': no movable joint named '{joint}'")]
    UnknownJoint {
        /// The robot's name.
        robot: String,
        /// The name asked for.
        joint: String,
    },
    /// A name given through the API that is not a link of the robot.
    #[error("robot '{robot}': no link named '{link}'")]
    UnknownLink {
        /// The robot's name.
        robot: String,
        /// The name asked for.
        link: String,
    },
    /// A joint value handed to an algorithm is NaN or infinite.
    #[error("{what} of joint '{joint}' is {value}, not a finite number")]
    NotFinite {
        /// Which argument (`q`).
        what: String,
        /// The joint the value belongs to.
        joint: String,
        /// The value given.
        value: f64,
    },
    /// A mass centre asked of bodies that have no mass.
    #[error("robot '{robot}': the bodies that move have no mass, so they have no mass centre")]
    Massless {
        /// The robot's name.
        robot: String,
    },
    /// A value handed to an algorithm has the wrong length.
    #[error("{what}: expected {expected} values, got {found}")]
    WrongLength {
        /// Which argument.
        what: String,
        /// The robot's count.
        expected: usize,
        /// The count given.
        found: usize,
    },
}

/// Text from an input made fit for a one-line message: control characters (a raw ESC, a NUL, a line
/// break) are written as escapes such as `\u{1b}`, and at most `max` characters are kept (then `...`).
pub fn printable(text: &str, max: usize) -> String {
    let mut out = String::new();
    for (count, c) in text.chars().enumerate() {
        if count == max {
            out.push_str("...");
            break;
        }
        if c.is_control() {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    out
}

/// A finding that does not stop loading but that the user should know about.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// Source of the description.
    pub file: String,
    /// The element concerned (`link 'x'`, `joint 'y'`).
    pub element: String,
    /// What was found.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}: {}", self.file, self.element, self.message)
    }
}
