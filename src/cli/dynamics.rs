//! `vdc dynamics ROBOT.urdf [--input FILE|-] [--gravity X,Y,Z] [--armature VALUE]`: inverse or forward
//! dynamics for states read as JSON Lines.
//!
//! Each input line is one state, `{"q": {JOINT: value}, "qd": {...}, "qdd": {...}}` for inverse dynamics
//! or `{"q": ..., "qd": ..., "tau": {...}}` for forward dynamics; every movable joint must be present in
//! each map. Any of the four may instead be an array of one value per joint in model order
//! (`"q": [0.1, 0.2, ...]`, the order `vdc inspect` lists). Each output line holds the result keyed by joint (`"tau"` or `"qdd"`) and the world pose of
//! every link, `"links": {LINK: {"R": [[..], [..], [..]], "p": [x, y, z]}}`, in the model's order.
//! Blank lines are skipped; the first bad line stops the run with an error naming the line.
//!
//! With `--base floating` the root link floats: each line also carries `"base": {"pose": [x, y, z, qx,
//! qy, qz, qw], "velocity": [6], "acceleration": [6]}` (with `qdd`) or `"base": {"pose", "velocity",
//! "wrench": [6] (optional, zero)}` (with `tau`), and the output adds `"base": {"wrench": [6]}` or
//! `"base": {"acceleration": [6]}` (conventions in [`crate::cli::floating_base`]); link poses are then
//! those of the floating robot.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};
use vdc_dynamics::floating::{
    FloatingWorkspace, floating_forward_dynamics, floating_inverse_dynamics,
};
use vdc_dynamics::{Actuator, DynamicsWorkspace, Robot, forward_dynamics, inverse_dynamics};
use vdc_graph::kinematics::{link_world_poses, update_placements, update_world_poses};
use vdc_graph::{Model, SpatialVector, Transform};

use crate::cli::floating_base::{BaseInput, BaseOutput, read_base};
pub use crate::cli::json_lines::{Json, LineReader, MAX_LINE_BYTES, parse_line, repeated_key};
use crate::cli::{find_joint, load_model};
use crate::error::{CliError, LineError};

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
    /// Joint friction: `none` (rigid-body dynamics only, as Pinocchio's) or `urdf` (each joint's
    /// `<dynamics damping friction>`: viscous `b q̇` plus Coulomb `k_c tanh(q̇/0.01)` added to τ, taken
    /// off in forward dynamics).
    #[arg(long, value_enum, default_value = "none")]
    pub friction: FrictionChoice,
    /// The root link: `fixed` (welded to the world) or `floating` (free in space; each line carries a
    /// `"base"` object).
    #[arg(long, value_enum, default_value = "fixed")]
    pub base: BaseChoice,
}

/// How `vdc dynamics` treats the root link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BaseChoice {
    /// Welded to the world.
    Fixed,
    /// Free in space: the six base coordinates are part of the state.
    Floating,
}

/// Which joint friction `vdc dynamics` includes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FrictionChoice {
    /// None: rigid-body dynamics (plus `--armature`).
    None,
    /// The URDF's `<dynamics damping friction>` of each joint.
    Urdf,
}

/// Velocity scale ε (rad/s or m/s) of the Coulomb law `k_c tanh(q̇/ε)` under `--friction urdf`, the
/// simulations' default.
pub const URDF_COULOMB_SMOOTHING: f64 = 0.01;

/// Runs `vdc dynamics`.
pub fn run(args: &DynamicsArgs) -> Result<(), CliError> {
    let model = load_model(&args.robot)?;
    let gravity = parse_gravity(&args.gravity)?;
    let armature = parse_armature(&args.armature)?;
    let mut robot = Robot::new(model)
        .with_gravity(gravity)?
        .with_actuators(Actuator::with_armature(armature))?;
    if args.friction == FrictionChoice::Urdf {
        robot = robot.with_description_friction(URDF_COULOMB_SMOOTHING)?;
    }
    let mut lines = open_lines(&args.input)?;
    let stdout = std::io::stdout();
    let mut out = BufWriter::with_capacity(1 << 16, stdout.lock());
    let result =
        Evaluator::new(&robot, args.base == BaseChoice::Floating).run(&mut lines, &mut out);
    let flushed = out.flush().map_err(CliError::Write);
    result.and(flushed)
}

/// Evaluates every state of `lines` on `robot`, writing one result line each to `out`, as `vdc dynamics`
/// does; the first bad line stops it with an error naming the line.
pub fn run_lines<R: BufRead>(
    robot: &Robot,
    lines: &mut LineReader<R>,
    out: &mut impl Write,
) -> Result<(), CliError> {
    Evaluator::new(robot, false).run(lines, out)
}

/// The JSON Lines input `input` names: a file, or standard input for `-`, read one bounded line at a time
/// (see [`LineReader`]).
pub fn open_lines(input: &str) -> Result<LineReader<Box<dyn BufRead>>, CliError> {
    if input == "-" {
        let stdin: Box<dyn BufRead> = Box::new(std::io::stdin().lock());
        return Ok(LineReader::new(stdin, "<stdin>"));
    }
    let file = File::open(input).map_err(|source| CliError::Read {
        path: input.to_string(),
        source,
    })?;
    let reader: Box<dyn BufRead> = Box::new(BufReader::with_capacity(1 << 16, file));
    Ok(LineReader::new(reader, input))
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
    /// `Some` under `--base floating`: the floating-base buffers.
    floating: Option<FloatingWorkspace>,
    base: BaseInput,
    base_result: SpatialVector,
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
    fn new(robot: &'a Robot, floating: bool) -> Self {
        let model = robot.model();
        let n = model.dof();
        let nb = model.bodies().len();
        Evaluator {
            robot,
            ws: DynamicsWorkspace::new(robot),
            floating: floating.then(|| FloatingWorkspace::new(robot)),
            base: BaseInput::default(),
            base_result: SpatialVector::zeros(),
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

    fn run<R: BufRead>(
        &mut self,
        lines: &mut LineReader<R>,
        out: &mut impl Write,
    ) -> Result<(), CliError> {
        while let Some(text) = lines.next_line()? {
            if text.trim().is_empty() {
                continue;
            }
            let outcome = self.evaluate(text);
            let mode = outcome.map_err(|error| lines.line_error(error))?;
            self.write(mode, out).map_err(CliError::Write)?;
        }
        Ok(())
    }

    /// Parses one state and computes its result and link poses.
    fn evaluate(&mut self, text: &str) -> Result<Mode, LineError> {
        let value = parse_line(text)?;
        let Json::Object(object) = value else {
            return Err(LineError::NotObject {
                found: value.kind(),
            });
        };
        let floating = self.floating.is_some();
        if let Some((key, _)) = object
            .iter()
            .find(|(k, _)| !matches!(k.as_str(), "q" | "qd" | "qdd" | "tau" | "base"))
        {
            let key = vdc_graph::printable(key, 80);
            return Err(if floating {
                LineError::UnknownFloatingKey { key }
            } else {
                LineError::UnknownKey { key }
            });
        }
        if let Some(key) = repeated_key(&object) {
            return Err(LineError::RepeatedKey {
                key: vdc_graph::printable(key, 80),
            });
        }
        let get = |key: &str| object.iter().find(|(k, _)| k == key).map(|(_, v)| v);
        let field = |key: &'static str| get(key).ok_or(LineError::MissingKey { key });
        let (q, qd) = (field("q")?, field("qd")?);
        let (mode, key) = match (get("qdd"), get("tau")) {
            (Some(_), Some(_)) => return Err(LineError::BothQddAndTau),
            (None, None) => return Err(LineError::NeitherQddNorTau),
            (Some(_), None) => (Mode::Inverse, "qdd"),
            (None, Some(_)) => (Mode::Forward, "tau"),
        };
        let model = self.robot.model();
        read_joint_values(model, "q", q, &mut self.q, &mut self.seen)?;
        read_joint_values(model, "qd", qd, &mut self.qd, &mut self.seen)?;
        read_joint_values(model, key, field(key)?, &mut self.input, &mut self.seen)?;
        match (floating, get("base")) {
            (false, Some(_)) => return Err(LineError::BaseNotFloating),
            (false, None) => self.fixed_base(mode)?,
            (true, base) => {
                let base = base.ok_or(LineError::MissingKey { key: "base" })?;
                self.base = read_base(base, mode == Mode::Inverse)?;
                self.floating_base(mode)?;
            }
        }
        if let Some(j) = self.result.iter().position(|x| !x.is_finite()) {
            return Err(LineError::NonFiniteResult {
                what: if mode == Mode::Inverse { "tau" } else { "qdd" },
                joint: model.joints()[j].name.clone(),
            });
        }
        let base_pose = if floating {
            self.base.state.pose
        } else {
            Transform::identity()
        };
        update_placements(model, &self.q, &mut self.placements);
        update_world_poses(model, &self.placements, &base_pose, &mut self.world);
        link_world_poses(model, &self.world, &mut self.links);
        if let Some(k) = self.links.iter().position(|pose| !pose.is_finite()) {
            return Err(LineError::NonFinitePose {
                link: model.frames()[k].name.clone(),
            });
        }
        Ok(mode)
    }

    /// Fixed-base inverse or forward dynamics of the parsed state into `result`.
    fn fixed_base(&mut self, mode: Mode) -> Result<(), LineError> {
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
        Ok(())
    }

    /// Floating-base inverse or forward dynamics of the parsed state: joint results into `result`, the
    /// base wrench or acceleration into `base_result`.
    fn floating_base(&mut self, mode: Mode) -> Result<(), LineError> {
        let Some(ws) = self.floating.as_mut() else {
            return Ok(());
        };
        let base = &self.base;
        match mode {
            Mode::Inverse => floating_inverse_dynamics(
                self.robot,
                ws,
                &base.state,
                &base.driving,
                &self.q,
                &self.qd,
                &self.input,
                &mut self.base_result,
                &mut self.result,
            )?,
            Mode::Forward => floating_forward_dynamics(
                self.robot,
                ws,
                &base.state,
                &self.q,
                &self.qd,
                &base.driving,
                &self.input,
                &mut self.base_result,
                &mut self.result,
            )?,
        }
        if self.base_result.iter().any(|x| !x.is_finite()) {
            return Err(LineError::NonFiniteBase {
                what: if mode == Mode::Inverse {
                    "wrench"
                } else {
                    "acceleration"
                },
            });
        }
        Ok(())
    }

    fn write(&self, mode: Mode, out: &mut impl Write) -> std::io::Result<()> {
        let model = self.robot.model();
        let line = OutputLine {
            key: if mode == Mode::Inverse { "tau" } else { "qdd" },
            values: JointValues {
                model,
                values: &self.result,
            },
            base: self.floating.as_ref().map(|_| BaseOutput {
                key: if mode == Mode::Inverse {
                    "wrench"
                } else {
                    "acceleration"
                },
                values: &self.base_result,
            }),
            links: LinkPoses {
                model,
                poses: &self.links,
            },
        };
        serde_json::to_writer(&mut *out, &line).map_err(std::io::Error::from)?;
        out.write_all(b"\n")
    }
}

/// Fills `out` (model order) from the joint values under `key`: an object mapping every movable joint's
/// name to its value, once each, or an array of one value per joint in model order.
pub(crate) fn read_joint_values(
    model: &Model,
    key: &'static str,
    value: &Json,
    out: &mut [f64],
    seen: &mut [bool],
) -> Result<(), LineError> {
    let entries = match value {
        Json::Object(entries) => entries,
        Json::Array(items) => return fill_from_array(model, key, items, out),
        _ => {
            return Err(LineError::NotJointMap {
                key,
                found: value.kind(),
            });
        }
    };
    seen.fill(false);
    fill_from_entries(model, key, entries, out, seen)?;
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

/// An array in model order: exactly one finite number per movable joint.
fn fill_from_array(
    model: &Model,
    key: &'static str,
    items: &[Json],
    out: &mut [f64],
) -> Result<(), LineError> {
    if items.len() != model.dof() {
        return Err(LineError::WrongCount {
            key,
            expected: model.dof(),
            found: items.len(),
        });
    }
    for ((slot, item), joint) in out.iter_mut().zip(items).zip(model.joints()) {
        *slot = match item {
            Json::Number(x) if x.is_finite() => *x,
            _ => {
                return Err(LineError::NotNumber {
                    key,
                    joint: joint.name.clone(),
                    found: item.abbreviated(),
                });
            }
        };
    }
    Ok(())
}

fn fill_from_entries(
    model: &Model,
    key: &'static str,
    entries: &[(String, Json)],
    out: &mut [f64],
    seen: &mut [bool],
) -> Result<(), LineError> {
    for (name, v) in entries {
        let j = find_joint(model, name, |hint| LineError::UnknownJoint {
            key,
            robot: model.name().to_string(),
            joint: vdc_graph::printable(name, 80),
            hint,
        })?;
        if seen[j] {
            return Err(LineError::RepeatedJoint {
                key,
                joint: name.clone(),
            });
        }
        let x = match v {
            Json::Number(x) if x.is_finite() => *x,
            _ => {
                return Err(LineError::NotNumber {
                    key,
                    joint: name.clone(),
                    found: v.abbreviated(),
                });
            }
        };
        out[j] = x;
        seen[j] = true;
    }
    Ok(())
}

/// One output line: `{"tau" | "qdd": {...}, "base": {...} (floating only), "links": {...}}`.
struct OutputLine<'a> {
    key: &'static str,
    values: JointValues<'a>,
    base: Option<BaseOutput<'a>>,
    links: LinkPoses<'a>,
}

impl Serialize for OutputLine<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(2 + usize::from(self.base.is_some())))?;
        map.serialize_entry(self.key, &self.values)?;
        if let Some(base) = &self.base {
            map.serialize_entry("base", base)?;
        }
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
