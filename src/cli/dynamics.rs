//! `vdc dynamics ROBOT.urdf [--input FILE|-] [--gravity X,Y,Z] [--armature VALUE]`: inverse or forward
//! dynamics for states read as JSON Lines.
//!
//! Each input line is one state, `{"q": {JOINT: value}, "qd": {...}, "qdd": {...}}` for inverse dynamics
//! or `{"q": ..., "qd": ..., "tau": {...}}` for forward dynamics; every movable joint must be present in
//! each map. Each output line holds the result keyed by joint (`"tau"` or `"qdd"`) and the world pose of
//! every link, `"links": {LINK: {"R": [[..], [..], [..]], "p": [x, y, z]}}`, in the model's order.
//! Blank lines are skipped; the first bad line stops the run with an error naming the line.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};
use serde_json::{Map, Value};
use vdc_dynamics::{Actuator, DynamicsWorkspace, Robot, forward_dynamics, inverse_dynamics};
use vdc_graph::kinematics::{link_world_poses, update_placements, update_world_poses};
use vdc_graph::{Model, Transform};

use crate::cli::{find_joint, load_model};
use crate::error::{CliError, LineError, json_kind};

/// Arguments of `vdc dynamics`.
#[derive(Debug, Args)]
pub struct DynamicsArgs {
    /// The robot's URDF file; its root link is welded to the world.
    pub robot: PathBuf,
    /// JSON Lines input, one state per line; `-` reads standard input.
    #[arg(long, value_name = "FILE|-", default_value = "-")]
    pub input: String,
    /// Gravity in world coordinates, m/s².
    #[arg(
        long,
        value_name = "X,Y,Z",
        default_value = "0,0,-9.81",
        allow_hyphen_values = true
    )]
    pub gravity: String,
    /// Rotor inertia reflected to every joint (kg·m², or kg for a prismatic joint).
    #[arg(
        long,
        value_name = "VALUE",
        default_value = "0",
        allow_hyphen_values = true
    )]
    pub armature: String,
}

/// Runs `vdc dynamics`.
pub fn run(args: &DynamicsArgs) -> Result<(), CliError> {
    let model = load_model(&args.robot)?;
    let gravity = parse_gravity(&args.gravity)?;
    let armature = parse_armature(&args.armature)?;
    let robot = Robot::new(model)
        .with_gravity(gravity)?
        .with_actuators(Actuator::with_armature(armature))?;
    let stdin = std::io::stdin();
    let (input, reader): (String, Box<dyn BufRead>) = if args.input == "-" {
        ("<stdin>".to_string(), Box::new(stdin.lock()))
    } else {
        let file = File::open(&args.input).map_err(|source| CliError::Read {
            path: args.input.clone(),
            source,
        })?;
        (
            args.input.clone(),
            Box::new(BufReader::with_capacity(1 << 16, file)),
        )
    };
    let stdout = std::io::stdout();
    let mut out = BufWriter::with_capacity(1 << 16, stdout.lock());
    let result = Evaluator::new(&robot).run(reader, &input, &mut out);
    let flushed = out.flush().map_err(CliError::Write);
    result.and(flushed)
}

/// `X,Y,Z`: three finite numbers.
pub fn parse_gravity(text: &str) -> Result<[f64; 3], CliError> {
    let bad = |message: String| CliError::BadOption {
        option: "--gravity",
        value: text.to_string(),
        message,
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(bad(format!(
            "expected X,Y,Z (three numbers in m/s²), found {} value(s)",
            parts.len()
        )));
    }
    let mut g = [0.0; 3];
    for (out, part) in g.iter_mut().zip(&parts) {
        let x: f64 = part
            .parse()
            .map_err(|_| bad(format!("'{part}' is not a number")))?;
        if !x.is_finite() {
            return Err(bad(format!("'{part}' is not a finite number")));
        }
        *out = x;
    }
    Ok(g)
}

/// A finite, non-negative number.
pub fn parse_armature(text: &str) -> Result<f64, CliError> {
    let bad = |message: &str| CliError::BadOption {
        option: "--armature",
        value: text.to_string(),
        message: message.to_string(),
    };
    let x: f64 = text.trim().parse().map_err(|_| bad("not a number"))?;
    if !x.is_finite() || x < 0.0 {
        return Err(bad("the rotor inertia must be a finite number ≥ 0"));
    }
    Ok(x)
}

/// Which computation a line asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// `qdd` given: compute `tau`.
    Inverse,
    /// `tau` given: compute `qdd`.
    Forward,
}

/// Buffers for one robot, reused from line to line.
struct Evaluator<'a> {
    robot: &'a Robot,
    ws: DynamicsWorkspace,
    q: Vec<f64>,
    qd: Vec<f64>,
    input: Vec<f64>,
    result: Vec<f64>,
    seen: Vec<bool>,
    placements: Vec<Transform>,
    world: Vec<Transform>,
    links: Vec<Transform>,
}

impl<'a> Evaluator<'a> {
    fn new(robot: &'a Robot) -> Self {
        let model = robot.model();
        let n = model.dof();
        let nb = model.bodies().len();
        Evaluator {
            robot,
            ws: DynamicsWorkspace::new(robot),
            q: vec![0.0; n],
            qd: vec![0.0; n],
            input: vec![0.0; n],
            result: vec![0.0; n],
            seen: vec![false; n],
            placements: vec![Transform::identity(); nb],
            world: vec![Transform::identity(); nb],
            links: vec![Transform::identity(); model.frames().len()],
        }
    }

    fn run(
        &mut self,
        mut reader: Box<dyn BufRead + '_>,
        input: &str,
        out: &mut impl Write,
    ) -> Result<(), CliError> {
        let mut buf = Vec::new();
        let mut line_number = 0;
        loop {
            buf.clear();
            let read = reader
                .read_until(b'\n', &mut buf)
                .map_err(|source| CliError::Read {
                    path: input.to_string(),
                    source,
                })?;
            if read == 0 {
                return Ok(());
            }
            line_number += 1;
            let line_error = |error: LineError| CliError::InputLine {
                input: input.to_string(),
                line: line_number,
                error: Box::new(error),
            };
            let text = std::str::from_utf8(&buf).map_err(|_| line_error(LineError::NotText))?;
            if text.trim().is_empty() {
                continue;
            }
            let mode = self.evaluate(text).map_err(line_error)?;
            self.write(mode, out).map_err(CliError::Write)?;
        }
    }

    /// Parses one state and computes its result and link poses.
    fn evaluate(&mut self, text: &str) -> Result<Mode, LineError> {
        let value: Value = serde_json::from_str(text).map_err(|e| LineError::NotJson {
            where_: match e.column() {
                0 => "at the end of the line".to_string(),
                c => format!("column {c}"),
            },
            message: parser_message(&e),
        })?;
        let Value::Object(object) = value else {
            return Err(LineError::NotObject {
                found: json_kind(&value),
            });
        };
        if let Some(key) = object
            .keys()
            .find(|k| !matches!(k.as_str(), "q" | "qd" | "qdd" | "tau"))
        {
            return Err(LineError::UnknownKey { key: key.clone() });
        }
        let field = |key: &'static str| object.get(key).ok_or(LineError::MissingKey { key });
        let (q, qd) = (field("q")?, field("qd")?);
        let (mode, key) = match (object.get("qdd"), object.get("tau")) {
            (Some(_), Some(_)) => return Err(LineError::BothQddAndTau),
            (None, None) => return Err(LineError::NeitherQddNorTau),
            (Some(_), None) => (Mode::Inverse, "qdd"),
            (None, Some(_)) => (Mode::Forward, "tau"),
        };
        let model = self.robot.model();
        read_joint_values(model, "q", q, &mut self.q, &mut self.seen)?;
        read_joint_values(model, "qd", qd, &mut self.qd, &mut self.seen)?;
        read_joint_values(model, key, field(key)?, &mut self.input, &mut self.seen)?;
        match mode {
            Mode::Inverse => inverse_dynamics(
                self.robot,
                &mut self.ws,
                &self.q,
                &self.qd,
                &self.input,
                &mut self.result,
            )?,
            Mode::Forward => forward_dynamics(
                self.robot,
                &mut self.ws,
                &self.q,
                &self.qd,
                &self.input,
                &mut self.result,
            )?,
        }
        if let Some(j) = self.result.iter().position(|x| !x.is_finite()) {
            return Err(LineError::NonFiniteResult {
                what: if mode == Mode::Inverse { "tau" } else { "qdd" },
                joint: model.joints()[j].name.clone(),
            });
        }
        update_placements(model, &self.q, &mut self.placements);
        update_world_poses(
            model,
            &self.placements,
            &Transform::identity(),
            &mut self.world,
        );
        link_world_poses(model, &self.world, &mut self.links);
        Ok(mode)
    }

    fn write(&self, mode: Mode, out: &mut impl Write) -> std::io::Result<()> {
        let model = self.robot.model();
        let line = OutputLine {
            key: if mode == Mode::Inverse { "tau" } else { "qdd" },
            values: JointValues {
                model,
                values: &self.result,
            },
            links: LinkPoses {
                model,
                poses: &self.links,
            },
        };
        serde_json::to_writer(&mut *out, &line).map_err(std::io::Error::from)?;
        out.write_all(b"\n")
    }
}

/// The parser's message without its position (the line is ours; the column is reported apart).
fn parser_message(e: &serde_json::Error) -> String {
    let text = e.to_string();
    match text.rfind(" at line ") {
        Some(at) => text[..at].to_string(),
        None => text,
    }
}

/// Fills `out` (model order) from a JSON object of joint values; every movable joint must be present.
fn read_joint_values(
    model: &Model,
    key: &'static str,
    value: &Value,
    out: &mut [f64],
    seen: &mut [bool],
) -> Result<(), LineError> {
    let Value::Object(map) = value else {
        return Err(LineError::NotJointMap {
            key,
            found: json_kind(value),
        });
    };
    seen.fill(false);
    fill_from_map(model, key, map, out, seen)?;
    let missing = seen.iter().filter(|s| !**s).count();
    if let Some(j) = seen.iter().position(|s| !*s) {
        let more = if missing > 1 {
            format!(" (and {} more)", missing - 1)
        } else {
            String::new()
        };
        return Err(LineError::MissingJoint {
            key,
            joint: model.joints()[j].name.clone(),
            more,
        });
    }
    Ok(())
}

fn fill_from_map(
    model: &Model,
    key: &'static str,
    map: &Map<String, Value>,
    out: &mut [f64],
    seen: &mut [bool],
) -> Result<(), LineError> {
    for (name, v) in map {
        let j = find_joint(model, name, |hint| LineError::UnknownJoint {
            key,
            robot: model.name().to_string(),
            joint: name.clone(),
            hint,
        })?;
        let x = v
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| LineError::NotNumber {
                key,
                joint: name.clone(),
                found: abbreviate(&v.to_string()),
            })?;
        out[j] = x;
        seen[j] = true;
    }
    Ok(())
}

/// At most 40 characters of a JSON text, for messages.
fn abbreviate(text: &str) -> String {
    const MAX: usize = 40;
    match text.char_indices().nth(MAX) {
        Some((at, _)) => format!("{}...", &text[..at]),
        None => text.to_string(),
    }
}

/// One output line: `{"tau" | "qdd": {...}, "links": {...}}`.
struct OutputLine<'a> {
    key: &'static str,
    values: JointValues<'a>,
    links: LinkPoses<'a>,
}

impl Serialize for OutputLine<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(2))?;
        map.serialize_entry(self.key, &self.values)?;
        map.serialize_entry("links", &self.links)?;
        map.end()
    }
}

/// Values keyed by joint name, in model order.
struct JointValues<'a> {
    model: &'a Model,
    values: &'a [f64],
}

impl Serialize for JointValues<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.values.len()))?;
        for (name, value) in self.model.joint_names().zip(self.values) {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}

/// World poses keyed by link name, in model order.
struct LinkPoses<'a> {
    model: &'a Model,
    poses: &'a [Transform],
}

impl Serialize for LinkPoses<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.poses.len()))?;
        for (frame, pose) in self.model.frames().iter().zip(self.poses) {
            map.serialize_entry(&frame.name, &Pose(pose))?;
        }
        map.end()
    }
}

/// `{"R": rows of the rotation, "p": position}`.
struct Pose<'a>(&'a Transform);

impl Serialize for Pose<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let r = &self.0.rotation;
        let rows: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| r[(i, k)]));
        let p = &self.0.translation;
        let mut map = serializer.serialize_map(Some(2))?;
        map.serialize_entry("R", &rows)?;
        map.serialize_entry("p", &[p.x, p.y, p.z])?;
        map.end()
    }
}
