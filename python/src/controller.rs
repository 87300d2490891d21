//! `vdc.Controller`: the adaptive VDC controller stepped from a loop of one's own, with trajectories given
//! as expression strings, constants or Python callables, and gains by name.

use std::sync::{Arc, Mutex};

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyMapping, PyString};
use vdc::dynamics::gains::{adaptation_gains, derive_gains, free_flying_gains};
use vdc::dynamics::trajectory::RpyPoseTrajectory;
use vdc::dynamics::{BaseGains, floating::BaseState};
use vdc::graph::nalgebra::Rotation3;
use vdc::prelude::{
    BoundRule, ConstantTrajectory, ControllerSettings, DesiredState, ExpressionTrajectory,
    GainRule, JointTrajectory, ParameterLayout, Parameterization, Robot as LibRobot, VdcController,
    trajectories_by_name,
};

use crate::convert::{self, check, joint_values};
use crate::errors::{TrajectoryError, graph_error, invalid_argument, trajectory_error};
use crate::robot::Robot;

/// What a Python trajectory raised or returned that could not be used, kept until the step reports it.
type Failure = Arc<Mutex<Option<PyErr>>>;

/// A desired trajectory given by a Python callable ``f(t) -> (position, velocity, acceleration)``.
struct CallableTrajectory {
    function: Py<PyAny>,
    joint: String,
    failure: Failure,
}

impl std::fmt::Debug for CallableTrajectory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CallableTrajectory")
            .field("joint", &self.joint)
            .finish_non_exhaustive()
    }
}

impl CallableTrajectory {
    fn call(&self, py: Python<'_>, t: f64) -> PyResult<DesiredState> {
        let result = self.function.bind(py).call1((t,))?;
        let (position, velocity, acceleration): (f64, f64, f64) =
            result.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "must return (position, velocity, acceleration) as three numbers, got {}",
                    convert::type_name(&result)
                ))
            })?;
        Ok(DesiredState {
            position,
            velocity,
            acceleration,
        })
    }
}

impl JointTrajectory for CallableTrajectory {
    fn evaluate(&self, t: f64) -> DesiredState {
        Python::attach(|py| match self.call(py, t) {
            Ok(desired) => desired,
            Err(error) => {
                // The trait has no error channel: a non-finite desired state makes the controller's step
                // fail, and the step then raises this error instead of its own.
                let message = format!(
                    "trajectory of joint '{}' at t = {t}: {}",
                    self.joint,
                    crate::errors::one_line(&error.to_string())
                );
                let wrapped = TrajectoryError::new_err(message);
                wrapped.set_cause(py, Some(error));
                if let Ok(mut slot) = self.failure.lock()
                    && slot.is_none()
                {
                    *slot = Some(wrapped);
                }
                DesiredState {
                    position: f64::NAN,
                    velocity: f64::NAN,
                    acceleration: f64::NAN,
                }
            }
        })
    }
}

/// One joint's trajectory from a string (an expression in ``t``), a number (held constant) or a callable.
fn trajectory(
    joint: &str,
    value: &Bound<'_, PyAny>,
    failure: &Failure,
) -> PyResult<Box<dyn JointTrajectory>> {
    if let Ok(text) = value.cast::<PyString>() {
        let parsed = ExpressionTrajectory::parse(text.to_str()?).map_err(|e| {
            let e = trajectory_error(&e);
            TrajectoryError::new_err(format!(
                "trajectory of joint '{joint}': {}",
                e.value(value.py())
            ))
        })?;
        return Ok(Box::new(parsed));
    }
    if value.is_callable() {
        return Ok(Box::new(CallableTrajectory {
            function: value.clone().unbind(),
            joint: joint.to_string(),
            failure: failure.clone(),
        }));
    }
    if let Ok(constant) = value.extract::<f64>() {
        if !constant.is_finite() {
            return Err(TrajectoryError::new_err(format!(
                "trajectory of joint '{joint}': {constant} is not a finite number"
            )));
        }
        return Ok(Box::new(ConstantTrajectory(constant)));
    }
    Err(PyTypeError::new_err(format!(
        "trajectories['{joint}']: expected an expression in t (str), a number or a callable \
         f(t) -> (position, velocity, acceleration), got {}",
        convert::type_name(value)
    )))
}

/// Gain keys accepted for every joint and per joint (`joints`), overriding the rule's values.
const JOINT_KEYS: [&str; 5] = ["lambda", "k_joint", "k_body", "rho_body", "rho_joint"];
/// Knobs of the library's gain rule (`GainRule`), top level only.
const RULE_KEYS: [&str; 5] = [
    "joint_bandwidth",
    "body_bandwidth",
    "k_body_bandwidth",
    "adaptation_bandwidth",
    "loop_fraction",
];

/// A number from a gains mapping; `at` names the key in messages.
fn number(value: &Bound<'_, PyAny>, at: &str) -> PyResult<f64> {
    value.extract::<f64>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{at}: expected a number, got {}",
            convert::type_name(value)
        ))
    })
}

/// Gain overrides of one joint or of every joint, as given.
#[derive(Default)]
struct Overrides {
    lambda: Option<f64>,
    k_joint: Option<f64>,
    k_body: Option<[f64; 6]>,
    rho_body: Option<f64>,
    rho_joint: Option<f64>,
}

impl Overrides {
    /// Takes one joint-level key; false when the key is not one.
    fn take(&mut self, key: &str, value: &Bound<'_, PyAny>, at: &str) -> PyResult<bool> {
        let at = format!("{at}{key}");
        match key {
            "lambda" => self.lambda = Some(number(value, &at)?),
            "k_joint" => self.k_joint = Some(number(value, &at)?),
            "rho_body" => self.rho_body = Some(number(value, &at)?),
            "rho_joint" => self.rho_joint = Some(number(value, &at)?),
            "k_body" => {
                self.k_body = Some(match value.extract::<f64>() {
                    Ok(k) => [k; 6],
                    Err(_) => convert::fixed::<6>(value, &at)?,
                })
            }
            _ => return Ok(false),
        }
        Ok(true)
    }
}

/// The controller settings: the library's gain rule (`vdc::dynamics::gains`, the scenario's defaults too)
/// at `q0` and `control_rate`, with its knobs and the overrides of `gains`, merged as a scenario's
/// `[controller]`, `[adaptation]` and `[joints.NAME]` keys are.
#[allow(clippy::too_many_arguments)]
fn settings(
    robot: &LibRobot,
    q0: &[f64],
    control_rate: f64,
    gains: Option<&Bound<'_, PyMapping>>,
    adaptive: bool,
    parameterization: &str,
    bounds: Option<&Bound<'_, PyMapping>>,
    coulomb_smoothing: f64,
    viscous: bool,
) -> PyResult<ControllerSettings> {
    let model = robot.model();
    let mut rule = GainRule::default();
    let mut all = Overrides::default();
    let mut per_joint: Vec<Overrides> = (0..model.dof()).map(|_| Overrides::default()).collect();
    let given = |key: &str| gains.is_some_and(|g| g.contains(key).unwrap_or(false));
    if given("k_body") && (given("body_bandwidth") || given("k_body_bandwidth")) {
        return Err(invalid_argument(
            "gains: give either k_body or body_bandwidth, not both",
        ));
    }
    if given("k_joint") && given("joint_bandwidth") {
        return Err(invalid_argument(
            "gains: give either k_joint or joint_bandwidth, not both",
        ));
    }
    if let Some(gains) = gains {
        if let Ok(rho) = gains.get_item("rho") {
            // `rho` first, so that `rho_body` / `rho_joint` override it whatever the mapping's order.
            let rho = number(&rho, "gains: rho")?;
            all.rho_body = Some(rho);
            all.rho_joint = Some(rho);
        }
        for item in gains.items()?.iter() {
            let (key, value): (String, Bound<'_, PyAny>) = item.extract()?;
            let at = format!("gains: {key}");
            match key.as_str() {
                "rho" => {}
                "joint_bandwidth" => rule.joint_bandwidth = number(&value, &at)?,
                "body_bandwidth" | "k_body_bandwidth" => rule.body_bandwidth = number(&value, &at)?,
                "adaptation_bandwidth" => rule.adaptation_bandwidth = number(&value, &at)?,
                "loop_fraction" => rule.loop_fraction = number(&value, &at)?,
                "joints" => {
                    let mapping = value.cast::<PyMapping>().map_err(|_| {
                        PyTypeError::new_err("gains: joints: expected a mapping joint name → gains")
                    })?;
                    for item in mapping.items()?.iter() {
                        let (joint, values): (String, Bound<'_, PyAny>) = item.extract()?;
                        let j = model.joint_index(&joint).map_err(|e| graph_error(&e))?;
                        let values = values.cast::<PyMapping>().map_err(|_| {
                            PyTypeError::new_err(format!(
                                "gains: joints.{joint}: expected a mapping of gains"
                            ))
                        })?;
                        for item in values.items()?.iter() {
                            let (key, value): (String, Bound<'_, PyAny>) = item.extract()?;
                            let at = format!("gains: joints.{joint}.");
                            if !per_joint[j].take(&key, &value, &at)? {
                                return Err(invalid_argument(format!(
                                    "{at}{key}: unknown key (expected one of {})",
                                    JOINT_KEYS.join(", ")
                                )));
                            }
                        }
                    }
                }
                other => {
                    if !all.take(other, &value, "gains: ")? {
                        return Err(invalid_argument(format!(
                            "gains: unknown key '{other}' (expected one of {}, {}, rho, joints)",
                            JOINT_KEYS.join(", "),
                            RULE_KEYS.join(", ")
                        )));
                    }
                }
            }
        }
    }
    if let Some(lambda) = all.lambda {
        rule.lambda = lambda;
    }
    let parameterization = match parameterization {
        "zhu13" => Parameterization::Zhu13,
        "physical10" => Parameterization::Physical10,
        other => {
            return Err(invalid_argument(format!(
                "parameterization: '{other}' is not one of 'zhu13', 'physical10'"
            )));
        }
    };
    let mut bound_rule = BoundRule::default();
    if let Some(bounds) = bounds {
        for item in bounds.items()?.iter() {
            let (key, value): (String, f64) = item.extract().map_err(|_| {
                PyTypeError::new_err("bounds: expected a mapping of names to numbers")
            })?;
            match key.as_str() {
                "initial_fraction" => bound_rule.initial_fraction = value,
                "lower_fraction" => bound_rule.lower_fraction = value,
                "upper_fraction" => bound_rule.upper_fraction = value,
                other => {
                    return Err(invalid_argument(format!(
                        "bounds: unknown key '{other}' (expected initial_fraction, lower_fraction, upper_fraction)"
                    )));
                }
            }
        }
    }

    let derived = check(derive_gains(robot, q0, control_rate, &rule))?;
    let mut settings = ControllerSettings {
        parameterization,
        adaptive,
        bounds: bound_rule,
        coulomb_smoothing,
        viscous,
        ..derived.settings
    };
    // Uniform ρ given: every joint's own ρ; else the rule's per-parameter ρ (for this parameterization).
    settings.adaptation_gains = if all.rho_body.is_some() || all.rho_joint.is_some() {
        None
    } else {
        Some(adaptation_gains(
            robot,
            &derived.effective_inertias,
            rule.lambda.min(control_rate / 50.0),
            rule.adaptation_bandwidth,
            parameterization,
            viscous,
        ))
    };
    let layout = ParameterLayout::new(parameterization, model.dof(), viscous);
    for (j, own) in per_joint.iter().enumerate() {
        let g = &mut settings.gains[j];
        if let Some(v) = own.lambda.or(all.lambda) {
            g.lambda = v;
        }
        if let Some(v) = own.k_joint.or(all.k_joint) {
            g.k_joint = v;
        }
        if let Some(v) = own.k_body.or(all.k_body) {
            g.k_body = v;
        }
        g.rho_body = own.rho_body.or(all.rho_body).unwrap_or(0.0);
        g.rho_joint = own.rho_joint.or(all.rho_joint).unwrap_or(0.0);
        // A joint's own ρ replaces the rule's for its body's and its actuator's parameters.
        if let Some(rho) = settings.adaptation_gains.as_mut() {
            if let Some(v) = own.rho_body {
                rho[layout.body(j)].fill(v);
            }
            if let Some(v) = own.rho_joint {
                rho[layout.actuator(j)].fill(v);
            }
        }
    }
    Ok(settings)
}

/// The adaptive VDC controller of a robot, stepped by the caller: ``tau = controller.step(t, q, qd)`` in
/// a loop around a simulator of one's own or a real robot.
///
/// The controller's ``robot`` is its model of the plant: its inertias and actuators are the nominal
/// parameters the initial estimates and their bounds follow from, its gravity the one it compensates.
#[pyclass(module = "vdc")]
pub struct Controller {
    inner: VdcController,
    joint_names: Vec<String>,
    failure: Failure,
    tau: Vec<f64>,
    desired: Vec<DesiredState>,
}

#[pymethods]
impl Controller {
    /// A controller for ``robot`` tracking ``trajectories``: a mapping from every joint name to an
    /// expression in ``t`` (str, e.g. ``"0.5*sin(2*t)"``; velocity and acceleration by symbolic
    /// differentiation), a number (held) or a callable ``f(t) -> (position, velocity, acceleration)``.
    ///
    /// Unset gains follow the library's rule from the model (the scenario's defaults too): at the
    /// configuration ``q0`` (default: the trajectories' positions at ``t = 0``) and ``control_rate`` (Hz),
    /// ``k_a`` = joint_bandwidth · the joint's effective inertia, ``K`` = body_bandwidth · diag(M) per
    /// body, ``λ`` ≤ control_rate / 50, scale-free adaptation gains, all kept inside the sampled-loop
    /// limit. ``gains`` maps the rule's knobs ``joint_bandwidth``, ``body_bandwidth`` (or
    /// ``k_body_bandwidth``), ``adaptation_bandwidth``, ``loop_fraction``, and overrides for every joint
    /// ``lambda`` (1/s), ``k_joint``, ``k_body`` (one number or the 6 diagonal entries of K), ``rho``
    /// (both adaptation gains; replaces the per-parameter rule), ``rho_body``, ``rho_joint``, and
    /// ``joints`` to a mapping joint name → ``lambda``, ``k_joint``, ``k_body``, ``rho_body``,
    /// ``rho_joint`` for one joint. ``bounds`` maps ``initial_fraction``, ``lower_fraction``,
    /// ``upper_fraction`` (the initial estimates and the adaptation bounds as fractions of the nominal
    /// parameters).
    #[new]
    #[pyo3(signature = (robot, trajectories, gains = None, *, control_rate = 1000.0, q0 = None,
        adaptive = true, parameterization = "zhu13", bounds = None, coulomb_smoothing = 0.0,
        viscous = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: &Robot,
        trajectories: &Bound<'_, PyMapping>,
        gains: Option<&Bound<'_, PyMapping>>,
        control_rate: f64,
        q0: Option<&Bound<'_, PyAny>>,
        adaptive: bool,
        parameterization: &str,
        bounds: Option<&Bound<'_, PyMapping>>,
        coulomb_smoothing: f64,
        viscous: bool,
    ) -> PyResult<Controller> {
        let lib_robot = robot.inner.as_ref().clone();
        let model = lib_robot.model();
        let failure: Failure = Arc::new(Mutex::new(None));
        let mut named = Vec::new();
        for item in trajectories.items()?.iter() {
            let (joint, value): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            let joint: String = joint.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "trajectories: the keys must be joint names (str), got {}",
                    convert::type_name(&joint)
                ))
            })?;
            let parsed = trajectory(&joint, &value, &failure)?;
            named.push((joint, parsed));
        }
        let ordered = check(trajectories_by_name(model, named))?;
        let q0 = match q0 {
            Some(q0) => joint_values(model, q0, "q0")?,
            None => {
                let start: Vec<f64> = ordered.iter().map(|t| t.evaluate(0.0).position).collect();
                if let Some(failure) = failure.lock().ok().and_then(|mut slot| slot.take()) {
                    return Err(failure);
                }
                start
            }
        };
        check(lib_robot.check_joint_values("q0", &q0))?;
        let settings = settings(
            &lib_robot,
            &q0,
            control_rate,
            gains,
            adaptive,
            parameterization,
            bounds,
            coulomb_smoothing,
            viscous,
        )?;
        let n = lib_robot.dof();
        let joint_names = model.joint_names().map(str::to_string).collect();
        let inner = check(VdcController::new(lib_robot, settings, ordered))?;
        Ok(Controller {
            inner,
            joint_names,
            failure,
            tau: vec![0.0; n],
            desired: vec![DesiredState::default(); n],
        })
    }

    /// One control step from the measured time ``t`` (s, increasing from step to step) and joint state
    /// ``(q, qd)``: returns the joint efforts ``tau``. The adaptation integrates over the time since the
    /// previous step.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let model = self.inner.robot().model();
        let (q, qd) = (joint_values(model, q, "q")?, joint_values(model, qd, "qd")?);
        let result = self
            .inner
            .step(t, q.as_slice(), qd.as_slice(), &mut self.tau);
        if let Some(failure) = self.failure.lock().ok().and_then(|mut slot| slot.take()) {
            return Err(failure);
        }
        check(result)?;
        Ok(convert::array(py, &self.tau))
    }

    /// The desired ``(position, velocity, acceleration)`` arrays of every joint at time ``t``.
    #[allow(clippy::type_complexity)]
    fn desired<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        self.inner.desired_at(t, &mut self.desired);
        if let Some(failure) = self.failure.lock().ok().and_then(|mut slot| slot.take()) {
            return Err(failure);
        }
        let pick = |f: fn(&DesiredState) -> f64| self.desired.iter().map(f).collect::<Vec<_>>();
        Ok((
            convert::array(py, &pick(|d| d.position)),
            convert::array(py, &pick(|d| d.velocity)),
            convert::array(py, &pick(|d| d.acceleration)),
        ))
    }

    /// Names of the joints, in the order of every array.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }

    /// The current parameter estimates θ̂: per body its parameters, then per joint its actuator's.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array(py, &self.inner.parameters().estimate)
    }

    /// The nominal parameters θ (of the controller's robot), in the order of :attr:`parameters`.
    #[getter]
    fn nominal_parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array(py, self.inner.nominal_parameters())
    }

    /// The gains of every joint, as a dict joint name → dict of ``lambda``, ``k_joint``, ``k_body``
    /// (6 entries), ``rho_body``, ``rho_joint``.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let out = pyo3::types::PyDict::new(py);
        for (name, g) in self.joint_names.iter().zip(&self.inner.settings().gains) {
            let d = pyo3::types::PyDict::new(py);
            d.set_item("lambda", g.lambda)?;
            d.set_item("k_joint", g.k_joint)?;
            d.set_item("k_body", convert::array(py, &g.k_body))?;
            d.set_item("rho_body", g.rho_body)?;
            d.set_item("rho_joint", g.rho_joint)?;
            out.set_item(name, d)?;
        }
        Ok(out)
    }

    /// Tells the controller a floating base's measured motion before a :meth:`step`: its ``pose``
    /// (4×4, world), ``velocity`` ``[v; ω]`` and ``acceleration`` ``d/dt [v; ω]`` (base frame, linear
    /// first; zeros by default). A free-floating base's required velocity is its measured one and its
    /// acceleration enters the first bodies' ``d/dt V_r`` (a free-flying base does not use it).
    #[pyo3(signature = (pose, velocity, acceleration = None))]
    fn set_base_motion(
        &mut self,
        pose: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let state = BaseState {
            pose: convert::pose(pose, "pose")?,
            velocity: convert::spatial(velocity, "velocity")?,
        };
        let acceleration = match acceleration {
            Some(a) => convert::spatial(a, "acceleration")?,
            None => vdc::prelude::SpatialVector::zeros(),
        };
        check(self.inner.set_base_motion(&state, &acceleration))
    }

    /// Makes the floating base free-flying: thrusters or reaction wheels drive it along a desired pose,
    /// the base is one more controlled body with its parameters (the root link's) adapted like every
    /// body's, and every :meth:`step` then computes a wrench command, :attr:`base_wrench`. Each step needs
    /// the base's measured motion first (:meth:`set_base_motion`).
    ///
    /// ``desired_position`` (x, y, z, world, m) and ``desired_rpy`` (roll, pitch, yaw, rad:
    /// ``R = Rz(yaw) Ry(pitch) Rx(roll)``) are three trajectories each, like a joint's (expressions in
    /// ``t``, numbers or callables); omitted, they hold ``initial_pose`` (4×4, identity by default).
    /// ``gains`` maps ``lambda`` (1/s), ``k_body`` (one number or the 6 diagonal entries) and ``rho``
    /// (one number or one per base parameter); unset ones follow the library's rule for the root link at
    /// ``control_rate`` (Hz).
    #[pyo3(signature = (desired_position = None, desired_rpy = None, *, initial_pose = None,
        gains = None, control_rate = 1000.0))]
    fn set_free_flying(
        &mut self,
        desired_position: Option<&Bound<'_, PyAny>>,
        desired_rpy: Option<&Bound<'_, PyAny>>,
        initial_pose: Option<&Bound<'_, PyAny>>,
        gains: Option<&Bound<'_, PyMapping>>,
        control_rate: f64,
    ) -> PyResult<()> {
        let initial = match initial_pose {
            Some(p) => convert::pose(p, "initial_pose")?,
            None => vdc::prelude::Transform::identity(),
        };
        let p = initial.translation;
        let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(initial.rotation).euler_angles();
        let coordinates = |given: Option<&Bound<'_, PyAny>>,
                           names: [&str; 3],
                           hold: [f64; 3]|
         -> PyResult<[Box<dyn JointTrajectory>; 3]> {
            let mut out: Vec<Box<dyn JointTrajectory>> = Vec::with_capacity(3);
            match given {
                Some(list) => {
                    let items: Vec<Bound<'_, PyAny>> = list.extract().map_err(|_| {
                        PyTypeError::new_err(format!(
                            "{}: expected three trajectories, got {}",
                            names[0].split('.').next().unwrap_or("base"),
                            convert::type_name(list)
                        ))
                    })?;
                    if items.len() != 3 {
                        return Err(invalid_argument(format!(
                            "{}: expected three trajectories, got {}",
                            names[0].split('.').next().unwrap_or("base"),
                            items.len()
                        )));
                    }
                    for (name, item) in names.iter().zip(&items) {
                        out.push(trajectory(name, item, &self.failure)?);
                    }
                }
                None => {
                    for value in hold {
                        out.push(Box::new(ConstantTrajectory(value)));
                    }
                }
            }
            let [a, b, c]: [Box<dyn JointTrajectory>; 3] = out
                .try_into()
                .map_err(|_| invalid_argument("expected three trajectories"))?;
            Ok([a, b, c])
        };
        let position = coordinates(
            desired_position,
            [
                "desired_position.x",
                "desired_position.y",
                "desired_position.z",
            ],
            [p.x, p.y, p.z],
        )?;
        let rpy = coordinates(
            desired_rpy,
            ["desired_rpy.roll", "desired_rpy.pitch", "desired_rpy.yaw"],
            [roll, pitch, yaw],
        )?;
        let mut base_gains: BaseGains = check(free_flying_gains(
            self.inner.robot(),
            control_rate,
            &GainRule::default(),
            self.inner.layout().parameterization(),
            1.0,
        ))?;
        if let Some(gains) = gains {
            for item in gains.items()?.iter() {
                let (key, value): (String, Bound<'_, PyAny>) = item.extract()?;
                let at = format!("gains['{key}']");
                match key.as_str() {
                    "lambda" => base_gains.lambda = number(&value, &at)?,
                    "k_body" => {
                        base_gains.k_body = match value.extract::<f64>() {
                            Ok(k) => [k; 6],
                            Err(_) => convert::fixed::<6>(&value, &at)?,
                        }
                    }
                    "rho" => match value.extract::<f64>() {
                        Ok(rho) => base_gains.rho.fill(rho),
                        Err(_) => base_gains.rho = convert::vector(&value, &at)?,
                    },
                    _ => {
                        return Err(invalid_argument(format!(
                            "gains: unknown key '{key}' (expected lambda, k_body, rho)"
                        )));
                    }
                }
            }
        }
        let target = RpyPoseTrajectory::new(position, rpy);
        let result = self.inner.set_free_flying(Box::new(target), base_gains);
        if let Some(failure) = self.failure.lock().ok().and_then(|mut slot| slot.take()) {
            return Err(failure);
        }
        check(result)
    }

    /// A free-flying base's wrench command of the last :meth:`step` (``[f; n]``, base frame, moment about
    /// its origin), to be held on the base until the next step; ``None`` unless free-flying.
    #[getter]
    fn base_wrench<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner
            .base_wrench()
            .map(|w| convert::array(py, w.as_slice()))
    }

    /// A free-flying base's pose errors of the last :meth:`step`, as a dict: ``position_error``
    /// (``p_d - p``, world, m), ``orientation_error`` (twice the attitude error's quaternion vector part,
    /// base frame) and ``angle_error`` (rad); ``None`` unless free-flying.
    #[getter]
    fn base_control<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, pyo3::types::PyDict>>> {
        let Some(c) = self.inner.base_control() else {
            return Ok(None);
        };
        let out = pyo3::types::PyDict::new(py);
        out.set_item(
            "position_error",
            convert::array(py, c.position_error.as_slice()),
        )?;
        out.set_item(
            "orientation_error",
            convert::array(py, c.orientation_error.as_slice()),
        )?;
        out.set_item("angle_error", c.angle_error)?;
        Ok(Some(out))
    }

    /// A free-flying base's current estimates (the root link's parameters, in the parameterization's
    /// order); ``None`` unless free-flying.
    #[getter]
    fn base_parameters<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner
            .base_parameters()
            .map(|p| convert::array(py, &p.estimate))
    }

    /// A free-flying base's nominal parameters (the controller's robot's root link), in the order of
    /// :attr:`base_parameters`; ``None`` unless free-flying.
    #[getter]
    fn base_nominal_parameters<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner
            .base_nominal_parameters()
            .map(|p| convert::array(py, p))
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller(robot={:?}, dof={}, adaptive={})",
            self.inner.robot().model().name(),
            self.joint_names.len(),
            self.inner.settings().adaptive
        )
    }
}
