//! `vdc.Controller`: the adaptive VDC controller stepped from a loop of one's own, with trajectories given
//! as expression strings, constants or Python callables, and gains by name.

use std::sync::{Arc, Mutex};

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyMapping, PyString};
use vdc::prelude::{
    BoundRule, ConstantTrajectory, ControllerSettings, DesiredState, ExpressionTrajectory,
    JointGains, JointTrajectory, Parameterization, Robot as LibRobot, VdcController,
    body_gain_from_bandwidth,
};

use crate::convert::{self, check, joint_values};
use crate::errors::{TrajectoryError, invalid_argument, trajectory_error};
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

/// Gain keys accepted for every joint and per joint.
const JOINT_KEYS: [&str; 5] = ["lambda", "k_joint", "k_body", "rho_body", "rho_joint"];
/// Gain keys accepted at the top level only.
const TOP_KEYS: [&str; 3] = ["k_body_bandwidth", "rho", "joints"];

/// Applies one joint-level gain key.
fn set_gain(gains: &mut JointGains, key: &str, value: &Bound<'_, PyAny>, at: &str) -> PyResult<()> {
    let number = |value: &Bound<'_, PyAny>| -> PyResult<f64> {
        value.extract::<f64>().map_err(|_| {
            PyTypeError::new_err(format!(
                "{at}{key}: expected a number, got {}",
                convert::type_name(value)
            ))
        })
    };
    match key {
        "lambda" => gains.lambda = number(value)?,
        "k_joint" => gains.k_joint = number(value)?,
        "rho_body" => gains.rho_body = number(value)?,
        "rho_joint" => gains.rho_joint = number(value)?,
        "k_body" => {
            gains.k_body = match value.extract::<f64>() {
                Ok(k) => [k; 6],
                Err(_) => convert::fixed::<6>(value, &format!("{at}k_body"))?,
            }
        }
        other => {
            return Err(invalid_argument(format!("{at}{other}: unknown gain")));
        }
    }
    Ok(())
}

/// The controller settings from the keyword arguments.
fn settings(
    robot: &LibRobot,
    gains: Option<&Bound<'_, PyMapping>>,
    adaptive: bool,
    parameterization: &str,
    bounds: Option<&Bound<'_, PyMapping>>,
    coulomb_smoothing: f64,
    viscous: bool,
) -> PyResult<ControllerSettings> {
    let mut uniform = JointGains::default();
    let mut bandwidth = None;
    let mut per_joint = None;
    if let Some(gains) = gains {
        // `rho` first, so that `rho_body` / `rho_joint` override it whatever the mapping's order.
        if let Ok(rho) = gains.get_item("rho") {
            let rho: f64 = rho
                .extract()
                .map_err(|_| PyTypeError::new_err("gains['rho']: expected a number".to_string()))?;
            uniform.rho_body = rho;
            uniform.rho_joint = rho;
        }
        for item in gains.items()?.iter() {
            let (key, value): (String, Bound<'_, PyAny>) = item.extract()?;
            match key.as_str() {
                "rho" => {}
                "k_body_bandwidth" => {
                    bandwidth = Some(value.extract::<f64>().map_err(|_| {
                        PyTypeError::new_err("gains['k_body_bandwidth']: expected a number")
                    })?)
                }
                "joints" => per_joint = Some(value),
                k if JOINT_KEYS.contains(&k) => set_gain(&mut uniform, k, &value, "gains: ")?,
                other => {
                    return Err(invalid_argument(format!(
                        "gains: unknown key '{other}' (expected one of {}, {})",
                        JOINT_KEYS.join(", "),
                        TOP_KEYS.join(", ")
                    )));
                }
            }
        }
        if bandwidth.is_some() && gains.contains("k_body")? {
            return Err(invalid_argument(
                "gains: give either k_body or k_body_bandwidth, not both",
            ));
        }
    }
    let mut settings = ControllerSettings::uniform(robot.dof(), uniform);
    if let Some(b) = bandwidth {
        check(settings.set_body_bandwidth(robot, b))?;
    }
    if let Some(per_joint) = per_joint {
        let mapping = per_joint.cast::<PyMapping>().map_err(|_| {
            PyTypeError::new_err("gains['joints']: expected a mapping joint name → gains")
        })?;
        for item in mapping.items()?.iter() {
            let (joint, values): (String, Bound<'_, PyAny>) = item.extract()?;
            let values = values.cast::<PyMapping>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "gains['joints']['{joint}']: expected a mapping of gains"
                ))
            })?;
            let at = format!("gains: joints.{joint}.");
            let j = robot
                .model()
                .joint_index(&joint)
                .map_err(|e| crate::errors::graph_error(&e))?;
            for item in values.items()?.iter() {
                let (key, value): (String, Bound<'_, PyAny>) = item.extract()?;
                if key == "k_body_bandwidth" {
                    let b: f64 = value.extract().map_err(|_| {
                        PyTypeError::new_err(format!("{at}k_body_bandwidth: expected a number"))
                    })?;
                    if !(b.is_finite() && b > 0.0) {
                        return Err(invalid_argument(format!(
                            "{at}k_body_bandwidth: {b} 1/s must be positive and finite"
                        )));
                    }
                    settings.gains[j].k_body =
                        body_gain_from_bandwidth(&robot.inertias()[j + 1], b);
                    continue;
                }
                if !JOINT_KEYS.contains(&key.as_str()) {
                    return Err(invalid_argument(format!(
                        "{at}{key}: unknown key (expected one of {}, k_body_bandwidth)",
                        JOINT_KEYS.join(", ")
                    )));
                }
                set_gain(&mut settings.gains[j], &key, &value, &at)?;
            }
        }
    }
    settings.adaptive = adaptive;
    settings.parameterization = match parameterization {
        "zhu13" => Parameterization::Zhu13,
        "physical10" => Parameterization::Physical10,
        other => {
            return Err(invalid_argument(format!(
                "parameterization: '{other}' is not one of 'zhu13', 'physical10'"
            )));
        }
    };
    if let Some(bounds) = bounds {
        let mut rule = BoundRule::default();
        for item in bounds.items()?.iter() {
            let (key, value): (String, f64) = item.extract().map_err(|_| {
                PyTypeError::new_err("bounds: expected a mapping of names to numbers")
            })?;
            match key.as_str() {
                "initial_fraction" => rule.initial_fraction = value,
                "lower_fraction" => rule.lower_fraction = value,
                "upper_fraction" => rule.upper_fraction = value,
                other => {
                    return Err(invalid_argument(format!(
                        "bounds: unknown key '{other}' (expected initial_fraction, lower_fraction, upper_fraction)"
                    )));
                }
            }
        }
        settings.bounds = rule;
    }
    settings.coulomb_smoothing = coulomb_smoothing;
    settings.viscous = viscous;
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
    /// ``gains`` maps ``lambda`` (1/s), ``k_joint``, ``k_body`` (one number or the 6 diagonal entries of K)
    /// or ``k_body_bandwidth`` (K = bandwidth · diag(M) per body), ``rho`` (both adaptation gains),
    /// ``rho_body``, ``rho_joint`` to values for every joint, and ``joints`` to a mapping joint name → the
    /// same keys for one joint; unset gains keep the library's defaults (``JointGains::default``).
    /// ``bounds`` maps ``initial_fraction``, ``lower_fraction``, ``upper_fraction`` (the initial
    /// estimates and the adaptation bounds as fractions of the nominal parameters).
    #[new]
    #[pyo3(signature = (robot, trajectories, gains = None, *, adaptive = true,
        parameterization = "zhu13", bounds = None, coulomb_smoothing = 0.0, viscous = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: &Robot,
        trajectories: &Bound<'_, PyMapping>,
        gains: Option<&Bound<'_, PyMapping>>,
        adaptive: bool,
        parameterization: &str,
        bounds: Option<&Bound<'_, PyMapping>>,
        coulomb_smoothing: f64,
        viscous: bool,
    ) -> PyResult<Controller> {
        let lib_robot = robot.inner.as_ref().clone();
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
        let settings = settings(
            &lib_robot,
            gains,
            adaptive,
            parameterization,
            bounds,
            coulomb_smoothing,
            viscous,
        )?;
        let n = lib_robot.dof();
        let joint_names = lib_robot
            .model()
            .joint_names()
            .map(str::to_string)
            .collect();
        let inner = check(VdcController::with_named_trajectories(
            lib_robot, settings, named,
        ))?;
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

    fn __repr__(&self) -> String {
        format!(
            "Controller(robot={:?}, dof={}, adaptive={})",
            self.inner.robot().model().name(),
            self.joint_names.len(),
            self.inner.settings().adaptive
        )
    }
}
