//! `vdc kinematics ROBOT.urdf [--frames A,B,...] [--input FILE|-]`: link placements, frame Jacobians and
//! the mass centre for configurations read as JSON Lines.
//!
//! Each input line is one configuration, `{"q": {JOINT: value}}` with every movable joint present, or
//! `{"q": [...]}` with one value per joint in model order. Each output line is
//!
//! ```text
//! {"frames": {LINK: {"R": [[3] x 3], "p": [3], "J": {JOINT: [vx, vy, vz, wx, wy, wz]}}},
//!  "com": [3], "com_jacobian": {JOINT: [3]}}
//! ```
//!
//! for the links `--frames` names (every link, in the model's order, when it is absent): `R` and `p` the
//! world placement, `J` the Jacobian mapping joint rates to the velocity of the link's origin and the
//! link's angular velocity, both in world coordinates (Pinocchio's `LOCAL_WORLD_ALIGNED`), every joint
//! listed; `com` the mass centre of the bodies that move (every body but the root, welded to the world)
//! and `com_jacobian` its Jacobian; both `null` when those bodies have no mass. Input errors follow
//! `vdc dynamics`: blank lines are skipped, and the first bad line stops the run with an error naming the
//! input, the line and the key or joint.

use std::io::{BufRead, BufWriter, Write};
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};
use vdc_graph::nalgebra::{Const, Dyn, Matrix3xX, Matrix6xX, OMatrix, Vector3};
use vdc_graph::{GraphError, JacobianFrame, KinematicsWorkspace, Model, Transform};

use crate::cli::dynamics::{open_lines, read_joint_values};
use crate::cli::json_lines::{Json, LineReader, parse_line, repeated_key};
use crate::cli::load_model;
use crate::error::{CliError, LineError};

/// Arguments of `vdc kinematics`.
#[derive(Debug, Args)]
pub struct KinematicsArgs {
    /// The robot's URDF file; its root link is welded to the world at the identity.
    pub robot: PathBuf,
    /// The links to report, by name, separated by commas (every link when absent).
    #[arg(long, value_name = "A,B,...")]
    pub frames: Option<String>,
    /// JSON Lines input, one configuration per line; `-` reads standard input.
    #[arg(long, value_name = "FILE|-", default_value = "-")]
    pub input: String,
}

/// Runs `vdc kinematics`.
pub fn run(args: &KinematicsArgs) -> Result<(), CliError> {
    let model = load_model(&args.robot)?;
    let frames = match &args.frames {
        Some(list) => parse_frames(&model, list)?,
        None => (0..model.frames().len()).collect(),
    };
    let mut lines = open_lines(&args.input)?;
    let stdout = std::io::stdout();
    let mut out = BufWriter::with_capacity(1 << 16, stdout.lock());
    let result = Evaluator::new(&model, frames).run(&mut lines, &mut out);
    let flushed = out.flush().map_err(CliError::Write);
    result.and(flushed)
}

/// Link indices from `A,B,...`: each a link of the robot, once.
pub fn parse_frames(model: &Model, list: &str) -> Result<Vec<usize>, CliError> {
    let bad = |message: String| CliError::BadOption {
        option: "--frames",
        value: list.to_string(),
        message,
    };
    let mut frames = Vec::new();
    for name in list.split(',').map(str::trim) {
        if name.is_empty() {
            return Err(bad(
                "an empty link name (two commas, or a comma at an end)".into()
            ));
        }
        let frame = model.frame_index(name).map_err(|_| {
            let hint = if model.joint_index(name).is_ok() {
                format!(" ('{name}' is a joint; give the link it drives)")
            } else {
                String::new()
            };
            bad(format!(
                "robot '{}' has no link named '{name}'{hint}",
                model.name()
            ))
        })?;
        if frames.contains(&frame) {
            return Err(bad(format!("link '{name}' is given more than once")));
        }
        frames.push(frame);
    }
    Ok(frames)
}

/// Buffers for one robot, reused from line to line.
struct Evaluator<'a> {
    model: &'a Model,
    frames: Vec<usize>,
    ws: KinematicsWorkspace,
    q: Vec<f64>,
    seen: Vec<bool>,
    poses: Vec<Transform>,
    jacobians: Vec<Matrix6xX<f64>>,
    com: Option<Vector3<f64>>,
    com_jacobian: Matrix3xX<f64>,
}

impl<'a> Evaluator<'a> {
    fn new(model: &'a Model, frames: Vec<usize>) -> Self {
        let n = model.dof();
        Evaluator {
            model,
            ws: KinematicsWorkspace::new(model),
            q: vec![0.0; n],
            seen: vec![false; n],
            poses: vec![Transform::identity(); frames.len()],
            jacobians: vec![Matrix6xX::zeros(n); frames.len()],
            com: None,
            com_jacobian: Matrix3xX::zeros(n),
            frames,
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
            outcome.map_err(|error| lines.line_error(error))?;
            self.write(out).map_err(CliError::Write)?;
        }
        Ok(())
    }

    /// Parses one configuration and computes every output of its line.
    fn evaluate(&mut self, text: &str) -> Result<(), LineError> {
        let value = parse_line(text)?;
        let Json::Object(object) = value else {
            return Err(LineError::NotConfiguration {
                found: value.kind(),
            });
        };
        if let Some((key, _)) = object.iter().find(|(k, _)| k != "q") {
            return Err(LineError::UnknownConfigurationKey { key: key.clone() });
        }
        if let Some(key) = repeated_key(&object) {
            return Err(LineError::RepeatedKey {
                key: key.to_string(),
            });
        }
        let (_, q) = object.first().ok_or(LineError::MissingKey { key: "q" })?;
        read_joint_values(self.model, "q", q, &mut self.q, &mut self.seen)?;
        self.compute()
    }

    fn compute(&mut self) -> Result<(), LineError> {
        let model = self.model;
        self.ws.update(model, &self.q).map_err(internal)?;
        for (k, &frame) in self.frames.iter().enumerate() {
            let link = || model.frames()[frame].name.clone();
            let pose = self.ws.frame_pose(model, frame).map_err(internal)?;
            if !pose.is_finite() {
                return Err(LineError::NonFinitePose { link: link() });
            }
            self.poses[k] = pose;
            let jacobian = &mut self.jacobians[k];
            self.ws
                .frame_jacobian(model, frame, JacobianFrame::WorldAligned, jacobian)
                .map_err(internal)?;
            if !jacobian.iter().all(|x| x.is_finite()) {
                return Err(LineError::NonFiniteJacobian { link: link() });
            }
        }
        self.com = match self
            .ws
            .center_of_mass_jacobian(model, &mut self.com_jacobian)
        {
            Ok(com) => Some(com),
            Err(GraphError::Massless { .. }) => None,
            Err(e) => return Err(internal(e)),
        };
        let finite = |x: &f64| x.is_finite();
        if self.com.is_some_and(|c| !c.iter().all(finite)) {
            return Err(LineError::NonFiniteResult {
                what: "com",
                joint: model.joints()[0].name.clone(),
            });
        }
        if let Some(j) = (0..model.dof()).find(|&j| !self.com_jacobian.column(j).iter().all(finite))
        {
            return Err(LineError::NonFiniteResult {
                what: "com_jacobian",
                joint: model.joints()[j].name.clone(),
            });
        }
        Ok(())
    }

    fn write(&self, out: &mut impl Write) -> std::io::Result<()> {
        serde_json::to_writer(&mut *out, &OutputLine(self)).map_err(std::io::Error::from)?;
        out.write_all(b"\n")
    }
}

/// The workspace refuses only what the line reader already excludes (lengths, non-finite values).
fn internal(error: GraphError) -> LineError {
    LineError::Kinematics(error)
}

/// One output line.
struct OutputLine<'e, 'a>(&'e Evaluator<'a>);

impl Serialize for OutputLine<'_, '_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let e = self.0;
        let mut map = serializer.serialize_map(Some(3))?;
        map.serialize_entry("frames", &Frames(e))?;
        match &e.com {
            Some(c) => {
                map.serialize_entry("com", &[c.x, c.y, c.z])?;
                map.serialize_entry("com_jacobian", &Columns::<3>(e.model, &e.com_jacobian))?;
            }
            None => {
                map.serialize_entry("com", &())?;
                map.serialize_entry("com_jacobian", &())?;
            }
        }
        map.end()
    }
}

/// The selected links, each with its placement and Jacobian.
struct Frames<'e, 'a>(&'e Evaluator<'a>);

impl Serialize for Frames<'_, '_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let e = self.0;
        let mut map = serializer.serialize_map(Some(e.frames.len()))?;
        for (k, &frame) in e.frames.iter().enumerate() {
            let entry = FrameEntry {
                pose: &e.poses[k],
                jacobian: Columns::<6>(e.model, &e.jacobians[k]),
            };
            map.serialize_entry(&e.model.frames()[frame].name, &entry)?;
        }
        map.end()
    }
}

/// `{"R": rows, "p": [3], "J": {JOINT: [6]}}`.
struct FrameEntry<'a> {
    pose: &'a Transform,
    jacobian: Columns<'a, 6>,
}

impl Serialize for FrameEntry<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let r = &self.pose.rotation;
        let rows: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| r[(i, k)]));
        let p = &self.pose.translation;
        let mut map = serializer.serialize_map(Some(3))?;
        map.serialize_entry("R", &rows)?;
        map.serialize_entry("p", &[p.x, p.y, p.z])?;
        map.serialize_entry("J", &self.jacobian)?;
        map.end()
    }
}

/// The columns of an `R × n` matrix keyed by joint name, in model order.
struct Columns<'a, const R: usize>(&'a Model, &'a OMatrix<f64, Const<R>, Dyn>);

impl<const R: usize> Serialize for Columns<'_, R> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.dof()))?;
        for (j, name) in self.0.joint_names().enumerate() {
            let column: [f64; R] = std::array::from_fn(|k| self.1[(k, j)]);
            map.serialize_entry(name, &column[..])?;
        }
        map.end()
    }
}
