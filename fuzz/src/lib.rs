//! Structure-aware fuzzing of everything `vdc` reads — URDF text, scenario TOML and `vdc dynamics` JSON
//! Lines — on stable Rust, in process, with deterministic seeds.
//!
//! Each case is generated from the seed and its index alone ([`Rng::for_case`]), so a failure reported as
//! `case 123456 of seed 7` is reproduced by running that case again. A generator builds a well-formed
//! input with hostile numbers and wrong structure mixed in (absurd magnitudes, non-numbers, missing and
//! repeated elements and keys, cycles, unknown names), and half of the cases are then mutated at the byte
//! level (flips, truncation, deletion, duplication, splices of markup). The corpus of hand-made cases in
//! `tests/data/hostile/` is replayed first and also seeds the mutations.
//!
//! Every case must end in one of two ways (see [`Finding`]): an error whose message is one non-empty line,
//! or success with nothing non-finite in the result. A panic, a multi-line or empty error, a non-finite
//! number with success, a scenario value error without its line, or a case slower than
//! [`SLOW_CASE_SECONDS`] is a finding.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::Instant;

use vdc::cli::dynamics::{LineReader, run_lines};
use vdc::dynamics::Robot;
use vdc::graph::Model;
use vdc::scenario::{Scenario, ScenarioError};

/// A case taking longer than this (s) counts as a hang.
pub const SLOW_CASE_SECONDS: f64 = 5.0;

/// The kinds of input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// URDF text, loaded into a model; valid models then evaluate a state.
    Urdf,
    /// Scenario TOML for the dual-arm robot.
    Scenario,
    /// JSON Lines states for `vdc dynamics`.
    JsonLines,
}

impl Target {
    /// Every target, in the order cases cycle through them.
    pub const ALL: [Target; 3] = [Target::Urdf, Target::Scenario, Target::JsonLines];

    /// The target's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Target::Urdf => "urdf",
            Target::Scenario => "scenario",
            Target::JsonLines => "json-lines",
        }
    }
}

/// A small, fast, seedable generator (SplitMix64): deterministic on every platform.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// The generator of one case: a function of the seed and the case index only.
    pub fn for_case(seed: u64, case: u64) -> Rng {
        let mut rng = Rng(seed ^ 0x9E37_79B9_7F4A_7C15u64.wrapping_mul(case.wrapping_add(1)));
        rng.bits();
        rng
    }

    /// The next 64 random bits.
    pub fn bits(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform integer in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.bits() % n as u64) as usize
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        (self.bits() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }

    /// One element of a non-empty slice.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }

    /// A uniform number in [-1, 1).
    pub fn unit(&mut self) -> f64 {
        (self.bits() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Numbers as a hostile user writes them: ordinary values most of the time, then extremes, specials and
/// things that are not numbers.
pub fn hostile_number(rng: &mut Rng) -> String {
    const SPECIAL: [&str; 24] = [
        "0",
        "-0",
        "1",
        "-1",
        "1e308",
        "-1e308",
        "1.7976931348623157e308",
        "1e309",
        "-1e309",
        "1e-308",
        "5e-324",
        "1e155",
        "1e-155",
        "1e200",
        "nan",
        "NaN",
        "inf",
        "-inf",
        "abc",
        "",
        "1e",
        "0x10",
        "1,5",
        "99999999999999999999999",
    ];
    match rng.below(10) {
        0..=5 => format!("{}", rng.unit() * 2.0),
        6 => format!("{:e}", rng.unit() * 10f64.powi(rng.below(600) as i32 - 300)),
        _ => rng.pick(&SPECIAL).to_string(),
    }
}

/// A number that is usually sensible and sometimes hostile.
fn number(rng: &mut Rng, sensible: f64, hostile: f64) -> String {
    if rng.chance(hostile) {
        hostile_number(rng)
    } else {
        format!("{}", sensible * (1.0 + 0.5 * rng.unit()))
    }
}

fn triple(rng: &mut Rng, sensible: f64, hostile: f64) -> String {
    if rng.chance(hostile / 4.0) {
        // A wrong count of numbers.
        return (0..rng.below(5))
            .map(|_| number(rng, sensible, hostile))
            .collect::<Vec<_>>()
            .join(" ");
    }
    (0..3)
        .map(|_| number(rng, sensible, hostile))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A URDF robot: a random tree (sometimes with a cycle, a second root, a repeated or missing name), random
/// joint types, inertial data and origins with hostile numbers mixed in.
pub fn generate_urdf(rng: &mut Rng) -> String {
    let hostile = *rng.pick(&[0.0, 0.01, 0.05, 0.2]);
    let largest = if rng.chance(0.05) { 200 } else { 10 };
    let links = 1 + rng.below(largest);
    let mut text = String::from("<?xml version=\"1.0\"?>\n<robot name=\"fuzz\">\n");
    let link_name = |rng: &mut Rng, i: usize| {
        if rng.chance(hostile / 5.0) {
            format!("l{}", rng.below(links + 1))
        } else {
            format!("l{i}")
        }
    };
    for i in 0..links {
        let name = link_name(rng, i);
        if rng.chance(0.2) {
            text.push_str(&format!("  <link name=\"{name}\"/>\n"));
            continue;
        }
        let mass = number(rng, 1.0, hostile);
        let moment = |rng: &mut Rng| number(rng, 0.01, hostile);
        let product = |rng: &mut Rng| {
            if rng.chance(0.7) {
                "0".to_string()
            } else {
                number(rng, 0.001, hostile)
            }
        };
        let inertia = format!(
            "<inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
            moment(rng),
            product(rng),
            product(rng),
            moment(rng),
            product(rng),
            moment(rng)
        );
        let origin = if rng.chance(0.7) {
            format!(
                "<origin xyz=\"{}\" rpy=\"{}\"/>",
                triple(rng, 0.1, hostile),
                triple(rng, 1.0, hostile)
            )
        } else {
            String::new()
        };
        let mass = if rng.chance(hostile / 5.0) {
            String::new()
        } else {
            format!("<mass value=\"{mass}\"/>")
        };
        text.push_str(&format!(
            "  <link name=\"{name}\"><inertial>{origin}{mass}{inertia}</inertial></link>\n"
        ));
    }
    const KINDS: [&str; 8] = [
        "revolute",
        "continuous",
        "prismatic",
        "fixed",
        "revolute",
        "continuous",
        "floating",
        "hinge",
    ];
    for child in 1..links {
        let parent = if rng.chance(hostile / 5.0) {
            rng.below(links)
        } else {
            rng.below(child)
        };
        let kind = if rng.chance(hostile) {
            *rng.pick(&KINDS)
        } else {
            *rng.pick(&KINDS[..4])
        };
        let name = if rng.chance(hostile / 5.0) {
            format!("j{}", rng.below(links))
        } else {
            format!("j{child}")
        };
        let axis = match rng.below(8) {
            0 => "0 0 0".to_string(),
            1 => triple(rng, 1.0, 1.0),
            _ => format!("{} {} {}", rng.below(2), rng.below(2), 1),
        };
        let limit = if kind == "revolute" || kind == "prismatic" || rng.chance(0.1) {
            format!(
                "<limit lower=\"{}\" upper=\"{}\" effort=\"{}\" velocity=\"{}\"/>",
                number(rng, -2.0, hostile),
                number(rng, 2.0, hostile),
                number(rng, 10.0, hostile),
                number(rng, 1.0, hostile)
            )
        } else {
            String::new()
        };
        let parent_tag = if rng.chance(hostile / 10.0) {
            String::new()
        } else {
            format!("<parent link=\"l{parent}\"/>")
        };
        text.push_str(&format!(
            "  <joint name=\"{name}\" type=\"{kind}\">{parent_tag}<child link=\"l{child}\"/><origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{axis}\"/>{limit}</joint>\n",
            triple(rng, 0.2, hostile),
            triple(rng, 1.0, hostile)
        ));
    }
    text.push_str("</robot>\n");
    text
}

/// The movable joints of the dual-arm robot the scenario and JSON Lines cases address.
pub const DUAL_ARM_JOINTS: [&str; 6] = [
    "left_joint1",
    "left_joint2",
    "left_joint3",
    "right_joint1",
    "right_joint2",
    "right_joint3",
];

fn toml_value(rng: &mut Rng, sensible: f64) -> String {
    match rng.below(40) {
        0 => format!("\"{}\"", hostile_number(rng)),
        1 => "true".to_string(),
        2 => format!(
            "[{}]",
            (0..rng.below(8))
                .map(|_| number(rng, sensible, 0.3))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        3 => {
            let n = hostile_number(rng);
            if n.parse::<f64>().is_ok() && !n.is_empty() && !n.contains(['x', ',']) && n != "1e" {
                n
            } else {
                "1e400".to_string()
            }
        }
        4 => format!("{}", rng.bits() as i64),
        _ => format!("{}", sensible * (1.0 + 0.5 * rng.unit())),
    }
}

fn expression(rng: &mut Rng) -> String {
    const PIECES: [&str; 16] = [
        "t",
        "sin(t)",
        "cos(pi * t)",
        "0.5",
        "pi / 4",
        "sqrt(t)",
        "exp(t)",
        "1 / t",
        "ln(t)",
        "t ^ 2",
        "(",
        ")",
        "sin(",
        "2 * ",
        "abs(t - 1)",
        "tanh(3 * t)",
    ];
    let mut text = String::new();
    for k in 0..1 + rng.below(6) {
        if k > 0 {
            let operator = *rng.pick(&[" + ", " - ", " * ", " / "]);
            text.push_str(operator);
        }
        let piece = *rng.pick(&PIECES);
        text.push_str(piece);
    }
    text
}

/// A scenario for the dual-arm robot: the documented keys with values sometimes out of range or of the
/// wrong type, sometimes unknown keys, joints and sections, quoted and dotted joint names.
pub fn generate_scenario(rng: &mut Rng) -> String {
    let mut text = String::new();
    if !rng.chance(0.03) {
        text.push_str(&format!(
            "robot = \"{}\"\n",
            rng.pick(&[
                "robot.urdf",
                "robot.urdf",
                "robot.urdf",
                "missing.urdf",
                "scenario.toml"
            ])
        ));
    }
    if !rng.chance(0.03) {
        text.push_str(&format!("duration = {}\n", toml_value(rng, 0.01)));
        if rng.chance(0.3) {
            text.push_str("gravity = [0.0, 0.0, -9.81]\n");
        }
    }
    if !rng.chance(0.03) {
        text.push_str(&format!("control_rate = {}\n", toml_value(rng, 1000.0)));
    }
    let top = [
        ("plant_substeps", 2.0),
        ("gravity", 9.81),
        ("name", 1.0),
        ("unknown_key", 1.0),
    ];
    for (key, sensible) in top {
        if rng.chance(0.3) {
            text.push_str(&format!("{key} = {}\n", toml_value(rng, sensible)));
        }
    }
    let sections: [(&str, &[(&str, f64)]); 3] = [
        (
            "controller",
            &[
                ("lambda", 10.0),
                ("k_joint", 20.0),
                ("k_body", 50.0),
                ("k_body_bandwidth", 20.0),
                ("parameterization", 1.0),
                ("coulomb_smoothing", 0.01),
                ("viscous", 1.0),
                ("gain", 1.0),
            ],
        ),
        (
            "adaptation",
            &[
                ("enabled", 1.0),
                ("initial_fraction", 0.5),
                ("lower_fraction", 0.1),
                ("upper_fraction", 10.0),
                ("rho", 1.0),
                ("rho_body", 500.0),
                ("rho_joint", 500.0),
                ("rho_body_weights", 1.0),
            ],
        ),
        (
            "actuators",
            &[
                ("rotor_inertia", 2.0),
                ("coulomb", 0.4),
                ("viscous", 0.1),
                ("coulomb_smoothing", 0.01),
            ],
        ),
    ];
    for (section, keys) in sections {
        if !rng.chance(0.6) {
            continue;
        }
        text.push_str(&format!("\n[{section}]\n"));
        for (key, sensible) in keys {
            if rng.chance(0.4) {
                text.push_str(&format!("{key} = {}\n", toml_value(rng, *sensible)));
            }
        }
    }
    for _ in 0..rng.below(4) {
        let joint = if rng.chance(0.1) {
            "\"left.joint1\"".to_string()
        } else if rng.chance(0.05) {
            "nope".to_string()
        } else {
            rng.pick(&DUAL_ARM_JOINTS).to_string()
        };
        text.push_str(&format!("\n[joints.{joint}]\n"));
        if rng.chance(0.8) {
            text.push_str(&format!("desired = \"{}\"\n", expression(rng)));
        }
        for (key, sensible) in [
            ("initial", 0.1),
            ("initial_velocity", 0.1),
            ("lambda", 10.0),
            ("k_joint", 20.0),
            ("k_body", 50.0),
            ("rho_body", 10.0),
            ("rotor_inertia", 1.0),
            ("coulomb", 0.1),
            ("viscous", 0.1),
        ] {
            if rng.chance(0.15) {
                text.push_str(&format!("{key} = {}\n", toml_value(rng, sensible)));
            }
        }
    }
    text
}

/// One state line for a robot with the given joints: usually complete, sometimes with missing, repeated
/// or unknown joints and keys, values of the wrong type, hostile numbers or deep nesting.
pub fn generate_state_line(rng: &mut Rng, joints: &[String]) -> String {
    let hostile = *rng.pick(&[0.0, 0.02, 0.2]);
    let map = |rng: &mut Rng| {
        let mut entries = Vec::new();
        for joint in joints {
            if rng.chance(hostile / 4.0) {
                continue;
            }
            let value = if rng.chance(hostile) {
                match rng.below(6) {
                    0 => "null".to_string(),
                    1 => "\"1\"".to_string(),
                    2 => "[1]".to_string(),
                    3 => "1e999".to_string(),
                    _ => {
                        let n = hostile_number(rng);
                        if serde_json::from_str::<f64>(&n).is_ok() {
                            n
                        } else {
                            format!("{:e}", rng.unit() * 1e300)
                        }
                    }
                }
            } else {
                format!("{}", rng.unit() * 3.0)
            };
            entries.push(format!("\"{joint}\":{value}"));
            if rng.chance(hostile / 8.0) {
                entries.push(format!("\"{joint}\":0"));
            }
        }
        if rng.chance(hostile / 4.0) {
            entries.push("\"not_a_joint\":0".to_string());
        }
        format!("{{{}}}", entries.join(","))
    };
    let mut keys = vec!["q", "qd", if rng.chance(0.5) { "qdd" } else { "tau" }];
    if rng.chance(hostile / 4.0) {
        keys.push(*rng.pick(&["q", "qdd", "tau", "extra"]));
    }
    if rng.chance(hostile / 4.0) {
        keys.remove(rng.below(keys.len()));
    }
    let parts: Vec<String> = keys
        .iter()
        .map(|k| format!("\"{k}\":{}", map(rng)))
        .collect();
    let mut line = format!("{{{}}}", parts.join(","));
    if rng.chance(hostile / 10.0) {
        let depth = 1 + rng.below(2000);
        line = format!("{}{line}{}", "[".repeat(depth), "]".repeat(depth));
    }
    line
}

/// A byte-level mutation of `text`: flips, truncation, deletion, duplication and splices of markup.
pub fn mutate(rng: &mut Rng, text: &str) -> Vec<u8> {
    const SPLICES: [&[u8]; 12] = [
        b"<",
        b">",
        b"\"",
        b"/>",
        b"</link>",
        b"<joint",
        b"{",
        b"}",
        b"[",
        b"=",
        b"\n",
        b"\xff\xfe",
    ];
    let mut bytes = text.as_bytes().to_vec();
    for _ in 0..1 + rng.below(4) {
        if bytes.is_empty() {
            let splice = *rng.pick(&SPLICES);
            bytes.extend_from_slice(splice);
            continue;
        }
        let at = rng.below(bytes.len());
        match rng.below(6) {
            0 => bytes[at] ^= 1 << rng.below(8),
            1 => bytes.truncate(at),
            2 => {
                let end = (at + 1 + rng.below(32)).min(bytes.len());
                bytes.drain(at..end);
            }
            3 => {
                let end = (at + 1 + rng.below(64)).min(bytes.len());
                let piece = bytes[at..end].to_vec();
                bytes.splice(at..at, piece);
            }
            4 => {
                let splice = *rng.pick(&SPLICES);
                bytes.splice(at..at, splice.iter().copied());
            }
            _ => bytes[at] = rng.below(256) as u8,
        }
    }
    bytes
}

/// Something a case did that it must not.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// The target.
    pub target: &'static str,
    /// The case index (with the seed, enough to reproduce it).
    pub case: u64,
    /// What went wrong.
    pub problem: String,
}

/// Figures of a fuzz run.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Cases run per target, in [`Target::ALL`] order.
    pub cases: [u64; 3],
    /// Cases that ended in an error (a clean, one-line one), per target.
    pub errors: [u64; 3],
    /// Corpus files replayed.
    pub corpus: u64,
    /// The slowest case, in seconds.
    pub slowest_case_s: f64,
    /// Total time, in seconds.
    pub elapsed_s: f64,
    /// Everything that went wrong (empty for a clean run).
    pub findings: Vec<Finding>,
}

impl Report {
    /// Total cases run.
    pub fn total(&self) -> u64 {
        self.cases.iter().sum::<u64>() + self.corpus
    }
}

/// What one case produced.
enum Outcome {
    /// Success; the result was checked.
    Passed,
    /// A clean error.
    Refused,
    /// Something that must not happen.
    Problem(String),
}

/// Checks an error message: one non-empty line, and no control characters once blanks are squeezed as
/// the command line prints it (a tab inside a name the user wrote becomes a space).
fn check_error(message: &str) -> Outcome {
    if message.trim().is_empty() {
        Outcome::Problem("an empty error message".to_string())
    } else if message.contains(['\n', '\r']) {
        Outcome::Problem(format!("a multi-line error: {message:?}"))
    } else if vdc::error::one_line(message)
        .chars()
        .any(|c| c.is_control())
    {
        Outcome::Problem(format!("an error with a control character: {message:?}"))
    } else {
        Outcome::Refused
    }
}

/// Evaluates JSON Lines `input` on `robot` as `vdc dynamics` does; the output must hold no non-finite
/// number (JSON writes one as `null`).
fn check_lines(robot: &Robot, input: &[u8]) -> Outcome {
    let mut lines = LineReader::with_limit(input, "<fuzz>", 1 << 20);
    let mut out = Vec::new();
    let result = run_lines(robot, &mut lines, &mut out);
    let text = String::from_utf8_lossy(&out);
    if text.contains("null") || text.contains("NaN") || text.contains("inf") {
        return Outcome::Problem(format!(
            "a non-finite number in the output: {}",
            text.chars().take(200).collect::<String>()
        ));
    }
    for line in text.lines() {
        if serde_json::from_str::<serde_json::Value>(line).is_err() {
            return Outcome::Problem(format!("an output line that is not JSON: {line:.200}"));
        }
    }
    match result {
        Ok(()) => Outcome::Passed,
        Err(e) => check_error(&e.to_string()),
    }
}

/// A URDF case: load, then for a valid model evaluate one state.
fn check_urdf(rng: &mut Rng, bytes: &[u8]) -> Outcome {
    let text = String::from_utf8_lossy(bytes);
    match Model::from_urdf_str(&text, "fuzz.urdf") {
        Err(e) => {
            let message = e.to_string();
            if !message.starts_with("fuzz.urdf") {
                return Outcome::Problem(format!(
                    "an error that does not name the file: {message}"
                ));
            }
            check_error(&message)
        }
        Ok(model) => {
            let joints: Vec<String> = model.joint_names().map(str::to_string).collect();
            let robot = Robot::new(model);
            let line = generate_state_line(rng, &joints);
            match check_lines(&robot, line.as_bytes()) {
                Outcome::Refused => Outcome::Passed,
                other => other,
            }
        }
    }
}

/// A scenario case, read as if it were `robots/dual_arm_3link/<case>.toml`.
fn check_scenario(bytes: &[u8], folder: &Path) -> Outcome {
    let path = folder.join("fuzz.toml");
    let Ok(text) = std::str::from_utf8(bytes) else {
        // The file reader refuses text that is not UTF-8 before the scenario parser sees it.
        return Outcome::Refused;
    };
    match Scenario::parse(text, &path) {
        Ok(s) => {
            let finite = s
                .initial_q
                .iter()
                .chain(&s.initial_qd)
                .all(|x| x.is_finite())
                && s.controller.gains.iter().all(|g| {
                    g.lambda.is_finite()
                        && g.k_joint.is_finite()
                        && g.k_body.iter().all(|k| k.is_finite())
                        && g.rho_body.is_finite()
                        && g.rho_joint.is_finite()
                });
            if finite {
                Outcome::Passed
            } else {
                Outcome::Problem(format!(
                    "a scenario accepted with non-finite values: q0 {:?}, qd0 {:?}, gains {:?}: {text:?}",
                    s.initial_q, s.initial_qd, s.controller.gains
                ))
            }
        }
        Err(e) => {
            let message = e.to_string();
            if matches!(e, ScenarioError::Value { .. }) {
                return Outcome::Problem(format!("a value error without its line: {message}"));
            }
            if !message.starts_with(&path.display().to_string()) {
                return Outcome::Problem(format!(
                    "an error that does not name the file: {message}"
                ));
            }
            check_error(&message)
        }
    }
}

/// The repository root (the fuzz crate sits in `fuzz/`).
pub fn repository() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

/// Everything a run needs that is read once.
struct Fixtures {
    dual_arm: Robot,
    joints: Vec<String>,
    scenario_folder: PathBuf,
    seeds: [Vec<String>; 3],
}

impl Fixtures {
    fn load() -> Fixtures {
        let root = repository();
        let folder = root.join("robots/dual_arm_3link");
        let model =
            Model::from_urdf_file(folder.join("robot.urdf")).expect("the dual-arm robot loads");
        let joints = model.joint_names().map(str::to_string).collect();
        let corpus = |sub: &str| -> Vec<String> {
            let mut files: Vec<PathBuf> =
                std::fs::read_dir(root.join("tests/data/hostile").join(sub))
                    .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
                    .unwrap_or_default();
            files.sort();
            files
                .iter()
                .filter_map(|f| std::fs::read_to_string(f).ok())
                .collect()
        };
        Fixtures {
            dual_arm: Robot::new(model),
            joints,
            scenario_folder: folder,
            seeds: [corpus("urdf"), corpus("scenario"), corpus("jsonl")],
        }
    }
}

/// Runs one case of `target`.
fn run_case(fixtures: &Fixtures, target: Target, rng: &mut Rng) -> Outcome {
    let which = Target::ALL.iter().position(|t| *t == target).unwrap_or(0);
    let seeds = &fixtures.seeds[which];
    let base = if !seeds.is_empty() && rng.chance(0.1) {
        rng.pick(seeds).clone()
    } else {
        match target {
            Target::Urdf => generate_urdf(rng),
            Target::Scenario => generate_scenario(rng),
            Target::JsonLines => (0..1 + rng.below(4))
                .map(|_| generate_state_line(rng, &fixtures.joints))
                .collect::<Vec<_>>()
                .join("\n"),
        }
    };
    let bytes = if rng.chance(0.5) {
        mutate(rng, &base)
    } else {
        base.into_bytes()
    };
    match target {
        Target::Urdf => check_urdf(rng, &bytes),
        Target::Scenario => check_scenario(&bytes, &fixtures.scenario_folder),
        Target::JsonLines => check_lines(&fixtures.dual_arm, &bytes),
    }
}

/// Runs `cases` generated cases from `seed` (cycling through the targets) after replaying the corpus.
pub fn run(seed: u64, cases: u64, mut progress: impl FnMut(&Report)) -> Report {
    let started = Instant::now();
    let fixtures = Fixtures::load();
    let mut report = Report::default();
    // The corpus, replayed as it is.
    for (which, target) in Target::ALL.iter().enumerate() {
        for (k, text) in fixtures.seeds[which].iter().enumerate() {
            let mut rng = Rng::for_case(seed, u64::MAX - k as u64);
            let outcome = catch_unwind(AssertUnwindSafe(|| match target {
                Target::Urdf => check_urdf(&mut rng, text.as_bytes()),
                Target::Scenario => check_scenario(text.as_bytes(), &fixtures.scenario_folder),
                Target::JsonLines => check_lines(&fixtures.dual_arm, text.as_bytes()),
            }));
            report.corpus += 1;
            record(&mut report, target.name(), k as u64, outcome, None);
        }
    }
    for case in 0..cases {
        let which = (case % 3) as usize;
        let target = Target::ALL[which];
        let mut rng = Rng::for_case(seed, case);
        let start = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| run_case(&fixtures, target, &mut rng)));
        let seconds = start.elapsed().as_secs_f64();
        report.slowest_case_s = report.slowest_case_s.max(seconds);
        report.cases[which] += 1;
        if seconds > SLOW_CASE_SECONDS {
            report.findings.push(Finding {
                target: target.name(),
                case,
                problem: format!("took {seconds:.1} s"),
            });
        }
        record(&mut report, target.name(), case, outcome, Some(which));
        if (case + 1) % 100_000 == 0 {
            report.elapsed_s = started.elapsed().as_secs_f64();
            progress(&report);
        }
    }
    report.elapsed_s = started.elapsed().as_secs_f64();
    report
}

fn record(
    report: &mut Report,
    target: &'static str,
    case: u64,
    outcome: std::thread::Result<Outcome>,
    which: Option<usize>,
) {
    let problem = match outcome {
        Ok(Outcome::Passed) => None,
        Ok(Outcome::Refused) => {
            if let Some(w) = which {
                report.errors[w] += 1;
            }
            None
        }
        Ok(Outcome::Problem(p)) => Some(p),
        Err(panic) => Some(format!(
            "a panic: {}",
            panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        )),
    };
    if let Some(problem) = problem {
        report.findings.push(Finding {
            target,
            case,
            problem,
        });
    }
}
