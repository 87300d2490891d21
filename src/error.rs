//! Errors of the command-line tool.
//!
//! Every message fits on one line and names what is at fault — the file, the input line, the option, the
//! joint — so that `vdc` can print it as `error: <message>` and exit with status 2.

use thiserror::Error;
use vdc_dynamics::DynamicsError;
use vdc_graph::GraphError;

/// Everything that can stop a `vdc` command.
#[derive(Debug, Error)]
pub enum CliError {
    /// The robot description is unreadable or invalid, or a name does not address it.
    #[error(transparent)]
    Graph(#[from] GraphError),
    /// The dynamics refused a parameter or a state.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// An input file could not be opened or read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// The file (or `<stdin>`).
        path: String,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The scenario file is unusable.
    #[error(transparent)]
    Scenario(Box<crate::scenario::ScenarioError>),
    /// A report (results folder, run files, figures) could not be written.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// An output file or folder could not be written.
    #[error("{path}: cannot write: {source}")]
    Output {
        /// The file or folder.
        path: String,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The output could not be written.
    #[error("cannot write the output: {0}")]
    Write(std::io::Error),
    /// A command-line option has a value that cannot be used.
    #[error("{option} '{value}': {message}")]
    BadOption {
        /// The option, e.g. `--gravity`.
        option: &'static str,
        /// The value given.
        value: String,
        /// What is wrong with it.
        message: String,
    },
    /// An option names a joint the robot does not have as a movable joint.
    #[error("{option} '{value}': robot '{robot}' has no movable joint named '{joint}'{hint}")]
    UnknownJointOption {
        /// The option, e.g. `--q`.
        option: &'static str,
        /// The value given.
        value: String,
        /// The robot's name.
        robot: String,
        /// The name asked for.
        joint: String,
        /// Extra help, e.g. that the name is a fixed joint (empty or starting with a separator).
        hint: String,
    },
    /// One line of a JSON Lines input is unusable.
    #[error("{input}: line {line}: {error}")]
    InputLine {
        /// The input (a path, or `<stdin>`).
        input: String,
        /// The line number, from 1.
        line: usize,
        /// What is wrong with the line.
        error: Box<LineError>,
    },
}

/// What can be wrong with one line of `vdc dynamics` or `vdc kinematics` input.
#[derive(Debug, Error)]
pub enum LineError {
    /// The line is not valid JSON.
    #[error("not valid JSON ({where_}): {message}")]
    NotJson {
        /// Where the parser stopped: `column N`, or `at the end of the line`.
        where_: String,
        /// The parser's message.
        message: String,
    },
    /// The line is longer than the reader accepts.
    #[error("longer than {} (the limit of one input line)", crate::cli::json_lines::size_text(*.limit))]
    TooLong {
        /// The longest line accepted, in bytes.
        limit: usize,
    },
    /// A top-level key given twice.
    #[error("the key \"{key}\" is given more than once")]
    RepeatedKey {
        /// The repeated key.
        key: String,
    },
    /// A joint given twice in one map.
    #[error("\"{key}\": joint '{joint}' is given more than once")]
    RepeatedJoint {
        /// The key (`q`, `qd`, ...).
        key: &'static str,
        /// The repeated joint.
        joint: String,
    },
    /// A link pose of the result overflowed.
    #[error("the world pose of link '{link}' is not finite (the state's values are too large)")]
    NonFinitePose {
        /// The first link with a non-finite pose.
        link: String,
    },
    /// The line is not valid UTF-8 text.
    #[error("not valid UTF-8 text")]
    NotText,
    /// The line is JSON but not an object.
    #[error("expected a JSON object with keys \"q\", \"qd\" and \"qdd\" or \"tau\", found {found}")]
    NotObject {
        /// The kind of JSON value found.
        found: &'static str,
    },
    /// A top-level key that is not `q`, `qd`, `qdd` or `tau`.
    #[error("unknown key \"{key}\" (expected \"q\", \"qd\" and \"qdd\" or \"tau\")")]
    UnknownKey {
        /// The key found.
        key: String,
    },
    /// A required top-level key is absent.
    #[error("missing key \"{key}\"")]
    MissingKey {
        /// The absent key.
        key: &'static str,
    },
    /// Both `qdd` and `tau` given.
    #[error(
        "both \"qdd\" and \"tau\" given: give \"qdd\" for inverse dynamics or \"tau\" for forward dynamics"
    )]
    BothQddAndTau,
    /// Neither `qdd` nor `tau` given.
    #[error(
        "neither \"qdd\" nor \"tau\" given: give \"qdd\" for inverse dynamics or \"tau\" for forward dynamics"
    )]
    NeitherQddNorTau,
    /// A top-level value that is not an object of joint values.
    #[error(
        "\"{key}\" must be an object mapping joint names to numbers, or an array of numbers in model order, found {found}"
    )]
    NotJointMap {
        /// The key (`q`, `qd`, ...).
        key: &'static str,
        /// The kind of JSON value found.
        found: &'static str,
    },
    /// A joint name that is not a movable joint of the robot.
    #[error("\"{key}\": robot '{robot}' has no movable joint named '{joint}'{hint}")]
    UnknownJoint {
        /// The key (`q`, `qd`, ...).
        key: &'static str,
        /// The robot's name.
        robot: String,
        /// The name found.
        joint: String,
        /// Extra help (empty or starting with a separator).
        hint: String,
    },
    /// An array of joint values whose length is not the number of movable joints.
    #[error(
        "\"{key}\": an array needs one value per movable joint in model order, {expected}, found {found}"
    )]
    WrongCount {
        /// The key (`q`, `qd`, ...).
        key: &'static str,
        /// The robot's number of movable joints.
        expected: usize,
        /// The array's length.
        found: usize,
    },
    /// A `vdc kinematics` line that is not an object.
    #[error("expected a JSON object with the key \"q\", found {found}")]
    NotConfiguration {
        /// The kind of JSON value found.
        found: &'static str,
    },
    /// A `vdc kinematics` key other than `q`.
    #[error("unknown key \"{key}\" (expected only \"q\")")]
    UnknownConfigurationKey {
        /// The key found.
        key: String,
    },
    /// A Jacobian of the result overflowed.
    #[error(
        "the Jacobian of link '{link}' is not finite (the configuration's values are too large)"
    )]
    NonFiniteJacobian {
        /// The first link with a non-finite Jacobian.
        link: String,
    },
    /// A movable joint without a value.
    #[error("\"{key}\": no value for joint '{joint}'{more}")]
    MissingJoint {
        /// The key (`q`, `qd`, ...).
        key: &'static str,
        /// The first joint without a value, in model order.
        joint: String,
        /// How many more are missing (empty or starting with a separator).
        more: String,
    },
    /// A joint value that is not a finite number.
    #[error("\"{key}\": the value of joint '{joint}' is not a finite number: {found}")]
    NotNumber {
        /// The key (`q`, `qd`, ...).
        key: &'static str,
        /// The joint.
        joint: String,
        /// The JSON text found.
        found: String,
    },
    /// A result overflowed (the state's numbers are too large).
    #[error(
        "the computed {what} of joint '{joint}' is not finite (the state's values are too large)"
    )]
    NonFiniteResult {
        /// `tau` or `qdd`.
        what: &'static str,
        /// The first joint with a non-finite result.
        joint: String,
    },
    /// `"base"` given without `--base floating`.
    #[error("the key \"base\" needs `--base floating` (the root link is welded to the world)")]
    BaseNotFloating,
    /// A top-level key other than `base`, `q`, `qd`, `qdd` or `tau` under `--base floating`.
    #[error("unknown key \"{key}\" (expected \"base\", \"q\", \"qd\" and \"qdd\" or \"tau\")")]
    UnknownFloatingKey {
        /// The key found.
        key: String,
    },
    /// The `"base"` value is not an object.
    #[error(
        "\"base\" must be an object with \"pose\", \"velocity\" and \"acceleration\" or \"wrench\", found {found}"
    )]
    NotBaseObject {
        /// The kind of JSON value found.
        found: &'static str,
    },
    /// A key of the `"base"` object that does not belong there.
    #[error("unknown key \"base.{key}\" (expected {expected})")]
    UnknownBaseKey {
        /// The key found.
        key: String,
        /// The keys this line's computation takes.
        expected: &'static str,
    },
    /// A field of the `"base"` object with an unusable value.
    #[error("\"{key}\": {message}")]
    BadBaseField {
        /// The field, e.g. `base.pose`.
        key: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The base's result overflowed.
    #[error("the computed base {what} is not finite (the state's values are too large)")]
    NonFiniteBase {
        /// `wrench` or `acceleration`.
        what: &'static str,
    },
    /// The kinematics refused the configuration.
    #[error(transparent)]
    Kinematics(GraphError),
    /// The dynamics refused the state.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}

/// Squeezes a message onto one line (newlines and runs of blanks become one space) and escapes any
/// other control character (`\u{1b}`), so that no message can drive the terminal.
pub fn one_line(message: &str) -> String {
    let mut line = String::with_capacity(message.len());
    for word in message.split_whitespace() {
        if !line.is_empty() {
            line.push(' ');
        }
        for c in word.chars() {
            if c.is_control() {
                line.extend(c.escape_debug());
            } else {
                line.push(c);
            }
        }
    }
    line
}

impl From<crate::scenario::ScenarioError> for CliError {
    fn from(e: crate::scenario::ScenarioError) -> Self {
        CliError::Scenario(Box::new(e))
    }
}
