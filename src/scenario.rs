//! Scenario files: a TOML description of one closed-loop experiment — robot, timing, gravity, controller
//! gains, adaptation, actuators, per joint the desired trajectory and overrides, and frames that follow
//! poses in space (`[tasks.NAME]`).
//!
//! Paths are resolved from the scenario file's folder. Unknown keys, unknown joint names, bad expressions
//! and impossible values are errors that name the file and the key.

mod base;
mod tasks;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use thiserror::Error;
use vdc_dynamics::trajectory::{ConstantTrajectory, ExpressionTrajectory, JointTrajectory};
use vdc_dynamics::{
    Actuator, BoundRule, ControllerSettings, GainRule, ParameterLayout, Parameterization, Robot,
    SimulationSettings,
};
use vdc_graph::Model;

pub use base::{BaseMode, BaseSettings, FreeFlyingTable};

/// A scenario that cannot be used.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Read {
        /// The scenario file.
        file: String,
        /// What the operating system said.
        message: String,
    },
    /// Not valid TOML, an unknown key, or a value of the wrong type.
    #[error("{file}: {message}")]
    Syntax {
        /// The scenario file.
        file: String,
        /// The parser's message (names the key and the line).
        message: String,
    },
    /// A value that has the right type but cannot be used.
    #[error("{file}: {key}: {message}")]
    Value {
        /// The scenario file.
        file: String,
        /// The key, e.g. `controller.lambda` or `joints.left_joint1.desired`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A value that has the right type but cannot be used, with the line where its key is written.
    #[error("{file}: line {line}: {key}: {message}")]
    ValueAt {
        /// The scenario file.
        file: String,
        /// The line of the key (from 1).
        line: usize,
        /// The key.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The robot named by the scenario is unusable.
    #[error("{file}: robot: {source}")]
    Robot {
        /// The scenario file.
        file: String,
        /// The robot's error.
        source: Box<vdc_graph::GraphError>,
    },
}

/// Largest scenario file read, in bytes (16 MiB; real scenarios are a few kilobytes).
pub const MAX_SCENARIO_BYTES: u64 = 16 << 20;

/// A diagonal gain given as one number or as its 6 entries.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum Gain6 {
    Scalar(f64),
    Diagonal(Vec<f64>),
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerSection {
    lambda: Option<f64>,
    joint_bandwidth: Option<f64>,
    body_bandwidth: Option<f64>,
    k_joint: Option<f64>,
    k_body: Option<Gain6>,
    /// The earlier name of `body_bandwidth`, still accepted.
    k_body_bandwidth: Option<f64>,
    parameterization: Option<String>,
    coulomb_smoothing: Option<f64>,
    viscous: Option<bool>,
    gravity: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct AdaptationSection {
    enabled: Option<bool>,
    bandwidth: Option<f64>,
    initial_fraction: Option<f64>,
    lower_fraction: Option<f64>,
    upper_fraction: Option<f64>,
    rho: Option<f64>,
    rho_body: Option<f64>,
    rho_joint: Option<f64>,
    rho_body_weights: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ActuatorSection {
    rotor_inertia: Option<f64>,
    coulomb: Option<f64>,
    viscous: Option<f64>,
    coulomb_smoothing: Option<f64>,
    urdf_friction: Option<bool>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointSection {
    desired: Option<String>,
    initial: Option<f64>,
    initial_velocity: Option<f64>,
    lambda: Option<f64>,
    k_joint: Option<f64>,
    k_body: Option<Gain6>,
    rho_body: Option<f64>,
    rho_joint: Option<f64>,
    rotor_inertia: Option<f64>,
    coulomb: Option<f64>,
    viscous: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    robot: String,
    name: Option<String>,
    duration: f64,
    control_rate: f64,
    plant_substeps: Option<i64>,
    gravity: Option<Vec<f64>>,
    #[serde(default)]
    controller: ControllerSection,
    #[serde(default)]
    adaptation: AdaptationSection,
    #[serde(default)]
    actuators: ActuatorSection,
    #[serde(default)]
    joints: BTreeMap<String, JointSection>,
    #[serde(default)]
    loads: Vec<LoadSection>,
    base: Option<base::BaseSection>,
    #[serde(default)]
    tasks: BTreeMap<String, tasks::TaskSection>,
}

/// A payload held between two times (`[[loads]]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct LoadSection {
    link: String,
    mass: f64,
    centre: Option<Vec<f64>>,
    from: Option<f64>,
    until: Option<f64>,
}

/// A loaded, checked scenario: everything needed to build the plant, the controller and the run.
#[derive(Debug)]
pub struct Scenario {
    /// The scenario file.
    pub file: PathBuf,
    /// A label for reports (the `name` key, or the file stem).
    pub name: String,
    /// The robot file, resolved.
    pub robot_file: PathBuf,
    /// The true robot (plant): URDF inertias, scenario actuators and gravity.
    pub plant: Robot,
    /// The gravity the controller compensates (`controller.gravity`, by default the scenario's
    /// `gravity`), m/s².
    pub controller_gravity: [f64; 3],
    /// Things the scenario allows but the user should know (one line each, naming the key).
    pub warnings: Vec<String>,
    /// Controller settings.
    pub controller: ControllerSettings,
    /// Desired trajectory of every joint, in model order.
    pub trajectories: Vec<Box<dyn JointTrajectory>>,
    /// Initial positions, model order.
    pub initial_q: Vec<f64>,
    /// Initial velocities, model order.
    pub initial_qd: Vec<f64>,
    /// Timing of the run.
    pub simulation: SimulationSettings,
    /// Per-parameter weights of every body's adaptation gain (`ρ_γ = weight_γ · rho_body`), one per body
    /// parameter, if the scenario gives them.
    pub rho_body_weights: Option<Vec<f64>>,
    /// Joints that move no inertia at the initial configuration and were given an armature (the plant
    /// and the controller's model alike; see [`vdc_dynamics::gains::armature_floors`]), with its value.
    pub armature_floors: Vec<(String, f64)>,
    /// The factor (≤ 1) by which the sampled-loop guard lowered the bandwidth gains.
    pub gain_scale: f64,
    /// Payloads the plant picks up and releases (`[[loads]]`); the controller is not told.
    pub payloads: Vec<vdc_dynamics::Payload>,
    /// The root link: welded to the world or floating (`[base]`).
    pub base: BaseSettings,
    /// A free-flying base's gains: the gain rule's for the root link, with `[base]`'s overrides.
    pub base_gains: Option<vdc_dynamics::controller::BaseGains>,
    /// Frames following poses in space (`[tasks.NAME]`), in name order; their joints' trajectories are
    /// not used. Added to the controller with [`vdc_dynamics::VdcController::add_task`] at `initial_q`.
    pub tasks: Vec<vdc_dynamics::Task>,
}

impl Scenario {
    /// The controller and the plant of this scenario's closed loop, as `vdc simulate` runs them — one
    /// construction for the command line and the Python package: the controller on
    /// [`Scenario::controller_robot`] with the ρ weights, a free-flying base ([`Scenario::fly_base`]) and
    /// the tasks in space; the plant at the initial state with the payloads, on a floating base when
    /// `[base]` asks. The trajectories and tasks move out of the scenario into the controller.
    pub fn closed_loop(
        &mut self,
    ) -> Result<(vdc_dynamics::VdcController, vdc_dynamics::Plant), vdc_dynamics::DynamicsError>
    {
        let mut controller = vdc_dynamics::VdcController::new(
            self.controller_robot(),
            self.controller.clone(),
            std::mem::take(&mut self.trajectories),
        )?;
        self.apply_rho_weights(&mut controller)?;
        self.fly_base(&mut controller)?;
        for task in std::mem::take(&mut self.tasks) {
            controller.add_task(task, &self.initial_q)?;
        }
        let mut plant =
            vdc_dynamics::Plant::new(self.plant.clone(), &self.initial_q, &self.initial_qd)?;
        for payload in &self.payloads {
            plant.add_payload(payload.clone())?;
        }
        if self.base.is_floating() {
            plant = plant.with_floating_base(&self.base.initial)?;
        }
        Ok((controller, plant))
    }

    /// The controller's model of the plant: the plant's inertias and actuators (the nominal values the
    /// estimates and bounds follow from) with the controller's gravity.
    pub fn controller_robot(&self) -> Robot {
        // The gravity was checked finite at load time, which is all `with_gravity` asks.
        self.plant
            .clone()
            .with_gravity(self.controller_gravity)
            .unwrap_or_else(|_| self.plant.clone())
    }

    /// Makes a controller built from this scenario fly its base, if the scenario's base is free-flying:
    /// the desired pose of `[base]` and [`Scenario::base_gains`].
    pub fn fly_base(
        &self,
        controller: &mut vdc_dynamics::VdcController,
    ) -> Result<(), vdc_dynamics::DynamicsError> {
        if let (Some(table), Some(gains)) = (&self.base.free_flying, &self.base_gains) {
            let trajectory = table.trajectory(&self.base.initial);
            controller.set_free_flying(Box::new(trajectory), gains.clone())?;
        }
        Ok(())
    }

    /// Applies [`Scenario::rho_body_weights`] to a controller built from this scenario.
    pub fn apply_rho_weights(
        &self,
        controller: &mut vdc_dynamics::VdcController,
    ) -> Result<(), vdc_dynamics::DynamicsError> {
        let Some(weights) = &self.rho_body_weights else {
            return Ok(());
        };
        let layout = *controller.layout();
        for (j, gains) in self.controller.gains.iter().enumerate() {
            for (i, w) in layout.body(j).zip(weights) {
                // With the scale-free rule the weight scales the rule's own ρ of that parameter.
                let base = match &self.controller.adaptation_gains {
                    Some(rho) => rho[i],
                    None => gains.rho_body,
                };
                controller.set_adaptation_gain(i, w * base)?;
            }
        }
        Ok(())
    }
}

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = vdc_graph::urdf::read_text_file(path, MAX_SCENARIO_BYTES, "a scenario file")
            .map_err(|e| ScenarioError::Read {
                file: file.clone(),
                message: e.to_string(),
            })?;
        Scenario::parse(&text, path)
    }

    /// Checks scenario text as if it were the file `path` (which names it in errors, and whose folder
    /// paths in it are resolved from).
    pub fn parse(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let raw: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Syntax {
            file: file.clone(),
            message: toml_message(&e, text),
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        build(raw, path, base).map_err(|e| with_line(e, text))
    }
}

/// Adds the line of the key at fault to a value error, as every scenario error names its line.
fn with_line(error: ScenarioError, text: &str) -> ScenarioError {
    let ScenarioError::Value { file, key, message } = error else {
        return error;
    };
    match key_line(text, &key) {
        Some(line) => ScenarioError::ValueAt {
            file,
            line,
            key,
            message,
        },
        None => ScenarioError::Value { file, key, message },
    }
}

/// The line (from 1) where the dotted `key` is written in the TOML `text`, or where its deepest written
/// ancestor is (`joints.j1.k_body` falls back to the `[joints.j1]` header). Joint names may contain dots:
/// at each level the longest written key that prefixes the rest is taken. `name[i]` is the entry `i` (from
/// 0) of the array `name` (`tasks.a.waypoints[2].t`).
fn key_line(text: &str, key: &str) -> Option<usize> {
    let document = toml::de::DeTable::parse(text).ok()?;
    let mut table = document.get_ref();
    let mut rest = key;
    let mut found = None;
    'levels: loop {
        let entry = table
            .iter()
            .filter(|(k, _)| {
                let name: &str = k.get_ref();
                rest == name
                    || (rest.starts_with(name)
                        && matches!(rest.as_bytes().get(name.len()), Some(b'.' | b'[')))
            })
            .max_by_key(|(k, _)| k.get_ref().len());
        let Some((name, mut value)) = entry else {
            break;
        };
        found = Some(name.span().start);
        rest = &rest[name.get_ref().len()..];
        while let Some(after) = rest.strip_prefix('[') {
            let Some((index, tail)) = after.split_once(']') else {
                break 'levels;
            };
            let (Ok(i), toml::de::DeValue::Array(items)) =
                (index.parse::<usize>(), value.get_ref())
            else {
                break 'levels;
            };
            let Some(item) = items.get(i) else {
                break 'levels;
            };
            found = Some(item.span().start);
            value = item;
            rest = tail;
        }
        let Some(tail) = rest.strip_prefix('.') else {
            break;
        };
        rest = tail;
        match value.get_ref() {
            toml::de::DeValue::Table(inner) => table = inner,
            _ => break,
        }
    }
    let start = found?.min(text.len());
    Some(text[..start].matches('\n').count() + 1)
}

/// The TOML error on one line: where (line and the text of that line, which names the key), then what.
fn toml_message(e: &toml::de::Error, text: &str) -> String {
    let message = vdc_graph::printable(&crate::error::one_line(e.message()), 200);
    match e.span() {
        Some(span) => {
            let start = span.start.min(text.len());
            let line_number = text[..start].matches('\n').count() + 1;
            let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
            let line = text[line_start..].lines().next().unwrap_or("");
            let line = quoted_line(line, text[line_start..start].chars().count());
            format!("line {line_number} `{line}`: {message}")
        }
        None => message,
    }
}

/// Longest excerpt of a line quoted in an error, in characters.
const QUOTED_LINE_CHARS: usize = 80;

/// A line as an error quotes it: trimmed, at most [`QUOTED_LINE_CHARS`] characters around the
/// character `at` (`…` marking a cut), control characters escaped so that none reaches the terminal.
fn quoted_line(line: &str, at: usize) -> String {
    let chars: Vec<char> = line.chars().collect();
    let (mut first, mut last) = (0, chars.len());
    while first < last && chars[first].is_whitespace() {
        first += 1;
    }
    while last > first && chars[last - 1].is_whitespace() {
        last -= 1;
    }
    if last - first > QUOTED_LINE_CHARS {
        let window = QUOTED_LINE_CHARS - 2;
        first = at.saturating_sub(window / 3).clamp(first, last - window);
        last = first + window;
    }
    let mut quoted = String::new();
    if first > 0 && chars[..first].iter().any(|c| !c.is_whitespace()) {
        quoted.push('…');
    }
    for &c in &chars[first..last] {
        if c.is_control() {
            quoted.extend(c.escape_debug());
        } else {
            quoted.push(c);
        }
    }
    if chars[last..].iter().any(|c| !c.is_whitespace()) {
        quoted.push('…');
    }
    quoted
}

struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn error(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Value {
            file: self.file.to_string(),
            key: key.to_string(),
            message: message.into(),
        }
    }

    fn finite(&self, key: &str, value: f64) -> Result<f64, ScenarioError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.error(key, format!("{value} is not a finite number")))
        }
    }

    fn vector3(&self, key: &str, values: &[f64]) -> Result<[f64; 3], ScenarioError> {
        let v = <[f64; 3]>::try_from(values)
            .map_err(|_| self.error(key, format!("needs 3 numbers, got {}", values.len())))?;
        for x in v {
            self.finite(key, x)?;
        }
        Ok(v)
    }

    fn positive(&self, key: &str, value: f64) -> Result<f64, ScenarioError> {
        let value = self.finite(key, value)?;
        if value > 0.0 {
            Ok(value)
        } else {
            Err(self.error(key, format!("{value} must be positive")))
        }
    }

    fn non_negative(&self, key: &str, value: f64) -> Result<f64, ScenarioError> {
        let value = self.finite(key, value)?;
        if value >= 0.0 {
            Ok(value)
        } else {
            Err(self.error(key, format!("{value} must not be negative")))
        }
    }

    fn gain6(&self, key: &str, gain: &Gain6) -> Result<[f64; 6], ScenarioError> {
        let values = match gain {
            Gain6::Scalar(k) => [*k; 6],
            Gain6::Diagonal(list) => <[f64; 6]>::try_from(list.as_slice()).map_err(|_| {
                self.error(
                    key,
                    format!(
                        "give one number or a list of 6 (got {} entries)",
                        list.len()
                    ),
                )
            })?,
        };
        for v in values {
            self.non_negative(key, v)?;
        }
        Ok(values)
    }
}

/// A checked scenario from its parsed file: run timing and gravities, the robot, the controller's gain
/// rule and adaptation, each joint's actuator, trajectory and start, the plant, the controller's
/// settings with every override, and the loads.
fn build(raw: ScenarioFile, path: &Path, base: &Path) -> Result<Scenario, ScenarioError> {
    let file = path.display().to_string();
    let check = Checker { file: &file };
    let simulation = check_timing(&check, &raw)?;
    let (gravity, controller_gravity) = check_gravities(&check, &raw)?;
    let mut warnings = Vec::new();
    let robot_file = base.join(&raw.robot);
    let model = load_robot(&check, &raw, &robot_file)?;
    let choices = check_gain_choices(&check, &raw.controller, &raw.adaptation)?;
    let adaptation = check_adaptation(&check, &raw.adaptation, choices.parameterization)?;
    if adaptation.bounds.excludes_nominal() {
        warnings.push(format!(
            "{file}: adaptation: the bounds [{}, {}] × nominal leave out the nominal parameters, which this scenario's plant has: the stability theorem's assumption is broken and the certificate will say so",
            adaptation.bounds.lower_fraction, adaptation.bounds.upper_fraction
        ));
    }
    let default_actuator = check_default_actuator(&check, &raw.actuators)?;
    let coulomb_smoothing = check.non_negative(
        "controller.coulomb_smoothing",
        raw.controller
            .coulomb_smoothing
            .unwrap_or(default_actuator.coulomb_smoothing),
    )?;
    let joints = check_joints(&check, &raw, &model, &default_actuator)?;
    let (plant, armature_floors) =
        build_plant(&check, model, gravity, joints.actuators, &joints.q0)?;

    let motion = DesiredMotion {
        trajectories: &joints.trajectories,
        duration: simulation.duration,
    };
    let (mut controller, gain_scale) = controller_settings(
        &check,
        &raw,
        &plant,
        simulation.control_rate,
        &joints.q0,
        &choices,
        &adaptation,
        &motion,
    )?;
    controller.coulomb_smoothing = coulomb_smoothing;
    apply_joint_gains(
        &check,
        &raw,
        plant.model(),
        &choices,
        &adaptation,
        &mut controller,
    )?;
    let payloads = check_loads(&check, &raw.loads, plant.model())?;
    let base = base::build_base(raw.base.as_ref(), &check)?;
    let base_gains = match &base.free_flying {
        Some(table) => Some(free_flying_gains(
            &check,
            table,
            &plant,
            simulation.control_rate,
            &choices,
            &adaptation,
            gain_scale,
        )?),
        None => None,
    };
    let tasks = tasks::build_tasks(
        &check,
        &raw.tasks,
        &raw.joints,
        plant.model(),
        choices.rule.lambda,
    )?;
    if base.is_floating() && !tasks.is_empty() {
        return Err(check.error(
            "tasks",
            "tasks in space need a base welded to the world (base.mode = \"fixed\")",
        ));
    }
    let name = raw.name.unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".to_string())
    });
    Ok(Scenario {
        file: path.to_path_buf(),
        name,
        robot_file,
        plant,
        controller_gravity,
        warnings,
        controller,
        trajectories: joints.trajectories,
        initial_q: joints.q0,
        initial_qd: joints.qd0,
        simulation,
        rho_body_weights: adaptation.rho_body_weights,
        armature_floors,
        gain_scale,
        payloads,
        base,
        base_gains,
        tasks,
    })
}

/// A free-flying base's gains: the rule's for the root link as one more body (scaled like the joints'
/// by the sampled-loop guard), `[base]`'s `lambda` and `k_body` in their place when given, and the
/// `[adaptation]` section's uniform `rho_body` and weights applied as to every body.
fn free_flying_gains(
    check: &Checker<'_>,
    table: &FreeFlyingTable,
    plant: &Robot,
    control_rate: f64,
    choices: &GainChoices,
    adaptation: &AdaptationChoices,
    scale: f64,
) -> Result<vdc_dynamics::controller::BaseGains, ScenarioError> {
    let mut gains = vdc_dynamics::gains::free_flying_gains(
        plant,
        control_rate,
        &choices.rule,
        choices.parameterization,
        scale,
    )
    .map_err(|e| check.error("base", e.to_string()))?;
    if let Some(lambda) = table.lambda {
        gains.lambda = lambda;
    }
    if let Some(k) = table.k_body {
        gains.k_body = k;
    }
    if let Some(rho) = adaptation.rho_body {
        gains.rho.fill(rho);
    }
    if let Some(weights) = &adaptation.rho_body_weights {
        for (rho, w) in gains.rho.iter_mut().zip(weights) {
            *rho *= w;
        }
    }
    Ok(gains)
}

/// The plant's gravity (Earth's by default) and the controller's (the plant's by default).
fn check_gravities(
    check: &Checker<'_>,
    raw: &ScenarioFile,
) -> Result<([f64; 3], [f64; 3]), ScenarioError> {
    let gravity = match &raw.gravity {
        None => vdc_dynamics::robot::EARTH_GRAVITY,
        Some(g) => check.vector3("gravity", g)?,
    };
    let controller_gravity = match &raw.controller.gravity {
        None => gravity,
        Some(g) => check.vector3("controller.gravity", g)?,
    };
    Ok((gravity, controller_gravity))
}

/// The run's desired joint trajectories and its length: what sizes the adaptation's regressors.
struct DesiredMotion<'a> {
    trajectories: &'a [Box<dyn JointTrajectory>],
    duration: f64,
}

/// Desired states sampled to size the regressors ([`vdc_dynamics::gains::motion_accelerations`]): 257
/// instants over the run resolve a sine of period `duration / 32` to within 2 % of its peak.
const MOTION_SAMPLES: usize = 257;

impl DesiredMotion<'_> {
    /// Every body's largest regressor acceleration along the desired motion (m/s²).
    fn accelerations(&self, plant: &Robot) -> Vec<f64> {
        let step = self.duration / (MOTION_SAMPLES - 1) as f64;
        vdc_dynamics::gains::motion_accelerations(plant, MOTION_SAMPLES, |k, q, qd, qdd| {
            let t = k as f64 * step;
            for (j, trajectory) in self.trajectories.iter().enumerate() {
                let state = trajectory.evaluate(t);
                (q[j], qd[j], qdd[j]) = (state.position, state.velocity, state.acceleration);
            }
        })
    }
}

/// The controller's settings from the gain rule on `plant` at `q0`, with the rule's scale: its
/// parameterization, adaptation and bounds, and the scale-free adaptation gains unless the scenario
/// gives uniform ones, each body's regressor sized by gravity and by the desired `motion`.
#[allow(clippy::too_many_arguments)]
fn controller_settings(
    check: &Checker<'_>,
    raw: &ScenarioFile,
    plant: &Robot,
    control_rate: f64,
    q0: &[f64],
    choices: &GainChoices,
    adaptation: &AdaptationChoices,
    motion: &DesiredMotion<'_>,
) -> Result<(ControllerSettings, f64), ScenarioError> {
    let derived = vdc_dynamics::gains::derive_gains(plant, q0, control_rate, &choices.rule)
        .map_err(|e| check.error("controller", e.to_string()))?;
    let mut controller = ControllerSettings {
        parameterization: choices.parameterization,
        adaptive: raw.adaptation.enabled.unwrap_or(true),
        bounds: adaptation.bounds,
        // The controller models viscous friction whenever its nominal model has some.
        viscous: raw
            .controller
            .viscous
            .unwrap_or(plant.actuators().iter().any(|a| a.viscous > 0.0)),
        ..derived.settings
    };
    let uniform = adaptation.rho_body.is_some() || adaptation.rho_joint.is_some();
    controller.adaptation_gains = (!uniform).then(|| {
        let rule = vdc_dynamics::gains::AdaptationRule {
            lambda: choices.rule.lambda.min(control_rate / 50.0),
            bandwidth: choices.rule.adaptation_bandwidth,
            parameterization: choices.parameterization,
            viscous: controller.viscous,
        };
        let accelerations = motion.accelerations(plant);
        vdc_dynamics::gains::adaptation_gains_for_motion(
            plant,
            &derived.effective_inertias,
            &rule,
            Some(&accelerations),
        )
    });
    Ok((controller, derived.scale))
}

/// Duration, control rate and plant substeps, with the run's length capped at 1e8 control steps.
fn check_timing(
    check: &Checker<'_>,
    raw: &ScenarioFile,
) -> Result<SimulationSettings, ScenarioError> {
    let duration = check.positive("duration", raw.duration)?;
    let control_rate = check.positive("control_rate", raw.control_rate)?;
    if duration * control_rate > 1e8 {
        return Err(check.error(
            "duration",
            format!("{duration} s at {control_rate} Hz is more than 1e8 control steps"),
        ));
    }
    let plant_substeps = match raw.plant_substeps {
        None => 2,
        Some(n) if (1..=1000).contains(&n) => n as usize,
        Some(n) => return Err(check.error("plant_substeps", format!("{n} must be in 1..=1000"))),
    };
    Ok(SimulationSettings {
        duration,
        control_rate,
        plant_substeps,
        certify: true,
    })
}

/// The robot's model, once every `[joints.<name>]` section names one of its movable joints.
fn load_robot(
    check: &Checker<'_>,
    raw: &ScenarioFile,
    robot_file: &Path,
) -> Result<Model, ScenarioError> {
    let model = Model::from_urdf_file(robot_file).map_err(|source| ScenarioError::Robot {
        file: check.file.to_string(),
        source: Box::new(source),
    })?;
    for name in raw.joints.keys() {
        if model.joint_index(name).is_err() {
            return Err(check.error(
                &format!("joints.{name}"),
                format!(
                    "robot '{}' has no movable joint named '{name}'",
                    model.name()
                ),
            ));
        }
    }
    Ok(model)
}

/// The scenario-wide controller choices: the gain rule with the scenario's knobs, and the overrides
/// that replace its results on every joint.
struct GainChoices {
    rule: GainRule,
    parameterization: Parameterization,
    lambda: Option<f64>,
    k_joint: Option<f64>,
    k_body: Option<[f64; 6]>,
}

/// The gain rule of `vdc_dynamics::gains` with the `[controller]` and `[adaptation]` knobs, refusing a
/// gain given both directly and through its bandwidth.
fn check_gain_choices(
    check: &Checker<'_>,
    c: &ControllerSection,
    a: &AdaptationSection,
) -> Result<GainChoices, ScenarioError> {
    let default_rule = GainRule::default();
    let body_bandwidth = match (c.body_bandwidth, c.k_body_bandwidth) {
        (Some(_), Some(_)) => {
            return Err(check.error(
                "controller.k_body_bandwidth",
                "is the earlier name of body_bandwidth: give only one",
            ));
        }
        (Some(b), None) => check.non_negative("controller.body_bandwidth", b)?,
        (None, Some(b)) => check.non_negative("controller.k_body_bandwidth", b)?,
        (None, None) => default_rule.body_bandwidth,
    };
    if c.k_body.is_some() && (c.body_bandwidth.is_some() || c.k_body_bandwidth.is_some()) {
        return Err(check.error(
            "controller.k_body",
            "give either k_body or body_bandwidth, not both",
        ));
    }
    if c.k_joint.is_some() && c.joint_bandwidth.is_some() {
        return Err(check.error(
            "controller.k_joint",
            "give either k_joint or joint_bandwidth, not both",
        ));
    }
    let lambda = c
        .lambda
        .map(|v| check.positive("controller.lambda", v))
        .transpose()?;
    let rule = GainRule {
        joint_bandwidth: match c.joint_bandwidth {
            Some(v) => check.non_negative("controller.joint_bandwidth", v)?,
            None => default_rule.joint_bandwidth,
        },
        body_bandwidth,
        lambda: lambda.unwrap_or(default_rule.lambda),
        adaptation_bandwidth: match a.bandwidth {
            Some(v) => check.non_negative("adaptation.bandwidth", v)?,
            None => default_rule.adaptation_bandwidth,
        },
        ..default_rule
    };
    let k_joint = c
        .k_joint
        .map(|v| check.non_negative("controller.k_joint", v))
        .transpose()?;
    let k_body = c
        .k_body
        .as_ref()
        .map(|g| check.gain6("controller.k_body", g))
        .transpose()?;
    let parameterization = match c.parameterization.as_deref() {
        None | Some("zhu13") => Parameterization::Zhu13,
        Some("physical10") => Parameterization::Physical10,
        Some(other) => {
            return Err(check.error(
                "controller.parameterization",
                format!("'{other}' is not one of 'zhu13', 'physical10'"),
            ));
        }
    };
    Ok(GainChoices {
        rule,
        parameterization,
        lambda,
        k_joint,
        k_body,
    })
}

/// The `[adaptation]` section checked: bounds, uniform gains (which replace the scale-free rule) and
/// per-parameter weights.
struct AdaptationChoices {
    bounds: BoundRule,
    rho_body: Option<f64>,
    rho_joint: Option<f64>,
    rho_body_weights: Option<Vec<f64>>,
}

/// Checks the `[adaptation]` keys: the bandwidth or uniform gains, not both; bounds that `BoundRule`
/// accepts; one weight per body parameter of `parameterization`.
fn check_adaptation(
    check: &Checker<'_>,
    a: &AdaptationSection,
    parameterization: Parameterization,
) -> Result<AdaptationChoices, ScenarioError> {
    if a.bandwidth.is_some() && (a.rho.is_some() || a.rho_body.is_some() || a.rho_joint.is_some()) {
        return Err(check.error(
            "adaptation.bandwidth",
            "give either the bandwidth (the scale-free rule) or rho / rho_body / rho_joint, not both",
        ));
    }
    let uniform_rho = a
        .rho
        .map(|v| check.non_negative("adaptation.rho", v))
        .transpose()?;
    let rho_body = a
        .rho_body
        .or(uniform_rho)
        .map(|v| check.non_negative("adaptation.rho_body", v))
        .transpose()?;
    let rho_joint = a
        .rho_joint
        .or(uniform_rho)
        .map(|v| check.non_negative("adaptation.rho_joint", v))
        .transpose()?;
    let bounds = BoundRule {
        initial_fraction: check.finite(
            "adaptation.initial_fraction",
            a.initial_fraction.unwrap_or(1.0),
        )?,
        lower_fraction: check
            .non_negative("adaptation.lower_fraction", a.lower_fraction.unwrap_or(0.1))?,
        upper_fraction: check.positive(
            "adaptation.upper_fraction",
            a.upper_fraction.unwrap_or(10.0),
        )?,
    };
    bounds
        .validate()
        .map_err(|e| check.error("adaptation", e.to_string()))?;
    let rho_body_weights = match &a.rho_body_weights {
        None => None,
        Some(w) => {
            let expected = parameterization.len();
            if w.len() != expected {
                return Err(check.error(
                    "adaptation.rho_body_weights",
                    format!(
                        "needs one weight per body parameter ({expected}), got {}",
                        w.len()
                    ),
                ));
            }
            for v in w {
                check.non_negative("adaptation.rho_body_weights", *v)?;
            }
            Some(w.clone())
        }
    };
    Ok(AdaptationChoices {
        bounds,
        rho_body,
        rho_joint,
        rho_body_weights,
    })
}

/// The `[actuators]` section: every joint's actuator unless its own section says otherwise.
fn check_default_actuator(
    check: &Checker<'_>,
    act: &ActuatorSection,
) -> Result<Actuator, ScenarioError> {
    Ok(Actuator {
        rotor_inertia: check
            .non_negative("actuators.rotor_inertia", act.rotor_inertia.unwrap_or(0.0))?,
        coulomb: check.non_negative("actuators.coulomb", act.coulomb.unwrap_or(0.0))?,
        viscous: check.non_negative("actuators.viscous", act.viscous.unwrap_or(0.0))?,
        coulomb_smoothing: check.non_negative(
            "actuators.coulomb_smoothing",
            act.coulomb_smoothing.unwrap_or(0.01),
        )?,
    })
}

/// Per joint, in model order: its actuator, desired trajectory and initial state.
struct JointSetup {
    actuators: Vec<Actuator>,
    trajectories: Vec<Box<dyn JointTrajectory>>,
    q0: Vec<f64>,
    qd0: Vec<f64>,
}

/// Every joint's `[joints.<name>]` section (or none) checked into its actuator, trajectory and start.
fn check_joints(
    check: &Checker<'_>,
    raw: &ScenarioFile,
    model: &Model,
    default_actuator: &Actuator,
) -> Result<JointSetup, ScenarioError> {
    let n = model.dof();
    let mut setup = JointSetup {
        actuators: Vec::with_capacity(n),
        trajectories: Vec::with_capacity(n),
        q0: Vec::with_capacity(n),
        qd0: Vec::with_capacity(n),
    };
    let empty = JointSection::default();
    for joint in model.joints() {
        let section = raw.joints.get(&joint.name).unwrap_or(&empty);
        setup.actuators.push(joint_actuator(
            check,
            joint,
            section,
            &raw.actuators,
            default_actuator,
        )?);
        let (desired, q0, qd0) = joint_motion(check, &joint.name, section)?;
        setup.q0.push(q0);
        setup.qd0.push(qd0);
        setup.trajectories.push(match desired {
            Some(d) => Box::new(d),
            None => Box::new(ConstantTrajectory(q0)),
        });
    }
    Ok(setup)
}

/// One joint's actuator. Friction: the joint's key, else the `[actuators]` key, else the URDF's
/// `<dynamics>`, else none.
fn joint_actuator(
    check: &Checker<'_>,
    joint: &vdc_graph::model::Joint,
    section: &JointSection,
    act: &ActuatorSection,
    default_actuator: &Actuator,
) -> Result<Actuator, ScenarioError> {
    let key = |k: &str| format!("joints.{}.{k}", joint.name);
    let urdf = joint
        .dynamics
        .filter(|_| act.urdf_friction.unwrap_or(true))
        .unwrap_or_default();
    Ok(Actuator {
        rotor_inertia: match section.rotor_inertia {
            Some(v) => check.non_negative(&key("rotor_inertia"), v)?,
            None => default_actuator.rotor_inertia,
        },
        coulomb: match (section.coulomb, act.coulomb) {
            (Some(v), _) => check.non_negative(&key("coulomb"), v)?,
            (None, Some(_)) => default_actuator.coulomb,
            (None, None) => urdf.friction,
        },
        viscous: match (section.viscous, act.viscous) {
            (Some(v), _) => check.non_negative(&key("viscous"), v)?,
            (None, Some(_)) => default_actuator.viscous,
            (None, None) => urdf.damping,
        },
        coulomb_smoothing: default_actuator.coulomb_smoothing,
    })
}

/// One joint's desired trajectory (if given) and its initial position and velocity: the section's
/// values, else the trajectory's at t = 0, else rest at 0.
fn joint_motion(
    check: &Checker<'_>,
    name: &str,
    section: &JointSection,
) -> Result<(Option<ExpressionTrajectory>, f64, f64), ScenarioError> {
    let key = |k: &str| format!("joints.{name}.{k}");
    let desired: Option<ExpressionTrajectory> = match &section.desired {
        Some(text) => Some(
            // The run starts at t = 0, where the controller needs q̇_d and q̈_d too.
            ExpressionTrajectory::parse(text)
                .and_then(|desired| desired.check_finite_at(0.0).map(|()| desired))
                .map_err(|e| check.error(&key("desired"), e.to_string()))?,
        ),
        None => None,
    };
    let start = desired.as_ref().map(|d| d.evaluate(0.0));
    // A start taken from the trajectory must be finite: `sqrt(t)` has no velocity at t = 0.
    let from_start = |value: f64, what: &str, override_key: &str| {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(check.error(
                &key("desired"),
                format!(
                    "its {what} at t = 0 is {value}, not a finite number; give joints.{name}.{override_key} or a trajectory that is smooth at t = 0"
                ),
            ))
        }
    };
    let q0 = match (section.initial, start) {
        (Some(v), _) => check.finite(&key("initial"), v)?,
        (None, Some(s)) => from_start(s.position, "position", "initial")?,
        (None, None) => 0.0,
    };
    let qd0 = match (section.initial_velocity, start) {
        (Some(v), _) => check.finite(&key("initial_velocity"), v)?,
        (None, Some(s)) => from_start(s.velocity, "velocity", "initial_velocity")?,
        (None, None) => 0.0,
    };
    Ok((desired, q0, qd0))
}

/// The plant: the model under `gravity` with each joint's actuator, and an armature on every joint
/// that moves no inertia at `q0` (plant and controller model alike).
fn build_plant(
    check: &Checker<'_>,
    model: Model,
    gravity: [f64; 3],
    actuators: Vec<Actuator>,
    q0: &[f64],
) -> Result<(Robot, Vec<(String, f64)>), ScenarioError> {
    let mut plant = Robot::new(model)
        .with_gravity(gravity)
        .map_err(|e| check.error("gravity", e.to_string()))?;
    for (j, actuator) in actuators.into_iter().enumerate() {
        let name = plant.model().joints()[j].name.clone();
        plant = plant
            .with_actuator(&name, actuator)
            .map_err(|e| check.error(&format!("joints.{name}"), e.to_string()))?;
    }
    vdc_dynamics::gains::with_armature_floors(plant, q0)
        .map_err(|e| check.error("robot", e.to_string()))
}

/// Each joint's gains: its own section's keys, else the scenario-wide overrides, else the rule's. A
/// joint's own ρ replaces the rule's for its body's and its actuator's parameters.
fn apply_joint_gains(
    check: &Checker<'_>,
    raw: &ScenarioFile,
    model: &Model,
    choices: &GainChoices,
    adaptation: &AdaptationChoices,
    controller: &mut ControllerSettings,
) -> Result<(), ScenarioError> {
    let layout = ParameterLayout::new(choices.parameterization, model.dof(), controller.viscous);
    let empty = JointSection::default();
    for (j, joint) in model.joints().iter().enumerate() {
        let name = &joint.name;
        let section = raw.joints.get(name).unwrap_or(&empty);
        let key = |k: &str| format!("joints.{name}.{k}");
        let gains = &mut controller.gains[j];
        if let Some(v) = section.lambda.or(choices.lambda) {
            gains.lambda = check.positive(&key("lambda"), v)?;
        }
        if let Some(v) = section.k_joint {
            gains.k_joint = check.non_negative(&key("k_joint"), v)?;
        } else if let Some(v) = choices.k_joint {
            gains.k_joint = v;
        }
        if let Some(g) = &section.k_body {
            gains.k_body = check.gain6(&key("k_body"), g)?;
        } else if let Some(k) = choices.k_body {
            gains.k_body = k;
        }
        gains.rho_body = match section.rho_body {
            Some(v) => check.non_negative(&key("rho_body"), v)?,
            None => adaptation.rho_body.unwrap_or(0.0),
        };
        gains.rho_joint = match section.rho_joint {
            Some(v) => check.non_negative(&key("rho_joint"), v)?,
            None => adaptation.rho_joint.unwrap_or(0.0),
        };
        if let Some(rho) = controller.adaptation_gains.as_mut() {
            if section.rho_body.is_some() {
                rho[layout.body(j)].fill(gains.rho_body);
            }
            if section.rho_joint.is_some() {
                rho[layout.actuator(j)].fill(gains.rho_joint);
            }
        }
    }
    Ok(())
}

/// The `[[loads]]`: each on a link of `model`, with a positive mass, a finite centre and a time window
/// that is not empty.
fn check_loads(
    check: &Checker<'_>,
    loads: &[LoadSection],
    model: &Model,
) -> Result<Vec<vdc_dynamics::Payload>, ScenarioError> {
    let mut payloads = Vec::with_capacity(loads.len());
    for (i, load) in loads.iter().enumerate() {
        let key = |k: &str| format!("loads[{i}].{k}");
        if model.frame_index(&load.link).is_err() {
            return Err(check.error(
                &key("link"),
                format!("robot '{}' has no link named '{}'", model.name(), load.link),
            ));
        }
        let mass = check.positive(&key("mass"), load.mass)?;
        let centre = match &load.centre {
            None => [0.0; 3],
            Some(c) => {
                let c = <[f64; 3]>::try_from(c.as_slice()).map_err(|_| {
                    check.error(&key("centre"), format!("needs 3 numbers, got {}", c.len()))
                })?;
                for v in c {
                    check.finite(&key("centre"), v)?;
                }
                c
            }
        };
        let from = check.non_negative(&key("from"), load.from.unwrap_or(0.0))?;
        let until = match load.until {
            Some(v) => check.finite(&key("until"), v)?,
            None => f64::INFINITY,
        };
        if until <= from {
            return Err(check.error(
                &key("until"),
                format!("{until} s must come after from = {from} s"),
            ));
        }
        payloads.push(vdc_dynamics::Payload {
            link: load.link.clone(),
            mass,
            centre,
            from,
            until,
        });
    }
    Ok(payloads)
}
