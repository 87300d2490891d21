//! `vdc.Actuator`, `vdc.Robot` (dynamics and kinematics of a fixed or floating base) and `vdc.Plant`
//! (the simulated robot a controller drives).

use std::sync::Arc;

use nalgebra::{Matrix3xX, Matrix6xX};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping};
use vdc::graph::kinematics::{link_world_poses, update_placements, update_world_poses};
use vdc::prelude::{
    Actuator as LibActuator, BaseState, DynamicsWorkspace, FloatingWorkspace, JacobianFrame,
    KinematicsWorkspace, Plant as LibPlant, Robot as LibRobot, SpatialVector, Transform,
    floating_forward_dynamics, floating_inverse_dynamics, forward_dynamics, inverse_dynamics,
    mass_matrix,
};

use crate::convert::{self, check, joint_values};
use crate::errors::{graph_error, invalid_argument};
use crate::model::Model;

/// A joint actuator: rotor inertia (armature) and friction ``coulomb·tanh(q̇/coulomb_smoothing) +
/// viscous·q̇`` (exact sign when ``coulomb_smoothing`` is 0). SI units: kg·m² (kg for a prismatic joint),
/// N·m (N), N·m·s/rad (N·s/m), rad/s (m/s).
#[pyclass(module = "vdc", frozen, from_py_object)]
#[derive(Clone)]
pub struct Actuator {
    pub inner: LibActuator,
}

#[pymethods]
impl Actuator {
    /// An actuator; every parameter defaults to 0 (an ideal actuator). The values are checked when a
    /// :class:`Robot` takes it.
    #[new]
    #[pyo3(signature = (rotor_inertia = 0.0, coulomb = 0.0, viscous = 0.0, coulomb_smoothing = 0.0))]
    fn new(rotor_inertia: f64, coulomb: f64, viscous: f64, coulomb_smoothing: f64) -> Actuator {
        Actuator {
            inner: LibActuator {
                rotor_inertia,
                coulomb,
                viscous,
                coulomb_smoothing,
            },
        }
    }

    /// Rotor inertia reflected to the joint.
    #[getter]
    fn rotor_inertia(&self) -> f64 {
        self.inner.rotor_inertia
    }

    /// Coulomb friction level.
    #[getter]
    fn coulomb(&self) -> f64 {
        self.inner.coulomb
    }

    /// Viscous friction coefficient.
    #[getter]
    fn viscous(&self) -> f64 {
        self.inner.viscous
    }

    /// Velocity scale of the smoothed Coulomb law (0: exact sign).
    #[getter]
    fn coulomb_smoothing(&self) -> f64 {
        self.inner.coulomb_smoothing
    }

    /// The friction effort at joint velocity ``qd``.
    fn friction(&self, qd: f64) -> f64 {
        self.inner.friction(qd)
    }

    fn __repr__(&self) -> String {
        let a = &self.inner;
        format!(
            "Actuator(rotor_inertia={}, coulomb={}, viscous={}, coulomb_smoothing={})",
            a.rotor_inertia, a.coulomb, a.viscous, a.coulomb_smoothing
        )
    }
}

/// A robot ready for dynamics: its model, gravity and joint actuators, with preallocated workspaces.
///
/// Every joint array in and out is in :attr:`Model.joint_names` order; inputs may also be mappings
/// from every joint name to its value.
#[pyclass(module = "vdc")]
pub struct Robot {
    pub model: Py<Model>,
    pub inner: Arc<LibRobot>,
    workspace: DynamicsWorkspace,
    floating: FloatingWorkspace,
    out: Vec<f64>,
    placements: Vec<Transform>,
    world: Vec<Transform>,
    frames: Vec<Transform>,
    kinematics: KinematicsWorkspace,
    jacobian: Matrix6xX<f64>,
    com_jacobian: Matrix3xX<f64>,
}

impl Robot {
    /// A robot object around a library robot.
    pub fn wrap(model: Py<Model>, robot: LibRobot) -> Robot {
        let nb = robot.model().bodies().len();
        let nf = robot.model().frames().len();
        Robot {
            model,
            workspace: DynamicsWorkspace::new(&robot),
            floating: FloatingWorkspace::new(&robot),
            out: vec![0.0; robot.dof()],
            placements: vec![Transform::identity(); nb],
            world: vec![Transform::identity(); nb],
            frames: vec![Transform::identity(); nf],
            kinematics: KinematicsWorkspace::new(robot.model()),
            jacobian: Matrix6xX::zeros(robot.dof()),
            com_jacobian: Matrix3xX::zeros(robot.dof()),
            inner: Arc::new(robot),
        }
    }

    /// The world pose of every link frame at `q`, with the root body at `root`.
    fn update_frames(&mut self, q: &[f64], root: &Transform) -> PyResult<()> {
        check(self.inner.check_joint_values("q", q))?;
        let model = self.inner.model();
        update_placements(model, q, &mut self.placements);
        update_world_poses(model, &self.placements, root, &mut self.world);
        link_world_poses(model, &self.world, &mut self.frames);
        Ok(())
    }
}

/// The actuators argument: one :class:`Actuator` for every joint, or a mapping joint name → actuator.
fn with_actuators(robot: LibRobot, actuators: &Bound<'_, PyAny>) -> PyResult<LibRobot> {
    if let Ok(a) = actuators.cast::<Actuator>() {
        return check(robot.with_actuators(a.get().inner));
    }
    let Ok(mapping) = actuators.cast::<PyMapping>() else {
        return Err(PyTypeError::new_err(format!(
            "actuators: expected an Actuator or a mapping joint name → Actuator, got {}",
            convert::type_name(actuators)
        )));
    };
    let mut robot = robot;
    for item in mapping.items()?.iter() {
        let (name, actuator): (String, Bound<'_, PyAny>) = item.extract()?;
        let actuator = actuator.cast::<Actuator>().map_err(|_| {
            PyTypeError::new_err(format!(
                "actuators['{name}']: expected an Actuator, got {}",
                convert::type_name(&actuator)
            ))
        })?;
        robot = check(robot.with_actuator(&name, actuator.get().inner))?;
    }
    Ok(robot)
}

/// Two arrays returned together (the base's six numbers and the joints').
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A vector and a matrix returned together (the mass centre and its Jacobian).
type ArrayPair2<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// The floating base's pose and velocity.
fn base_state(pose: &Bound<'_, PyAny>, velocity: &Bound<'_, PyAny>) -> PyResult<BaseState> {
    Ok(BaseState {
        pose: convert::pose(pose, "base_pose")?,
        velocity: convert::spatial(velocity, "base_velocity")?,
    })
}

#[pymethods]
impl Robot {
    /// A robot from ``model`` under ``gravity`` (m/s², world frame), with ``actuators``: one
    /// :class:`Actuator` for every joint or a mapping joint name → :class:`Actuator` (ideal by default).
    #[new]
    #[pyo3(signature = (model, gravity = None, actuators = None))]
    fn new(
        model: Bound<'_, Model>,
        gravity: Option<&Bound<'_, PyAny>>,
        actuators: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Robot> {
        let mut robot = LibRobot::new(model.get().inner.as_ref().clone());
        if let Some(g) = gravity {
            robot = check(robot.with_gravity(convert::fixed::<3>(g, "gravity")?))?;
        }
        if let Some(a) = actuators {
            robot = with_actuators(robot, a)?;
        }
        Ok(Robot::wrap(model.unbind(), robot))
    }

    /// The robot's model.
    #[getter]
    fn model(&self, py: Python<'_>) -> Py<Model> {
        self.model.clone_ref(py)
    }

    /// Number of movable joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Names of the movable joints, in the order of every joint array.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner
            .model()
            .joint_names()
            .map(str::to_string)
            .collect()
    }

    /// Gravity in the world frame, m/s².
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array(py, self.inner.gravity().as_slice())
    }

    /// The actuators, one per joint in model order.
    #[getter]
    fn actuators(&self) -> Vec<Actuator> {
        self.inner
            .actuators()
            .iter()
            .map(|a| Actuator { inner: *a })
            .collect()
    }

    /// Joint efforts ``τ`` (N·m or N) that produce accelerations ``qdd`` at state ``(q, qd)``: rigid-body
    /// dynamics under gravity plus the actuators' rotor inertia and friction.
    fn inverse_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let model = self.inner.model();
        let (q, qd, qdd) = (
            joint_values(model, q, "q")?,
            joint_values(model, qd, "qd")?,
            joint_values(model, qdd, "qdd")?,
        );
        check(inverse_dynamics(
            &self.inner,
            &mut self.workspace,
            q.as_slice(),
            qd.as_slice(),
            qdd.as_slice(),
            &mut self.out,
        ))?;
        Ok(convert::array(py, &self.out))
    }

    /// Joint accelerations ``q̈`` under efforts ``tau`` at state ``(q, qd)`` (articulated-body algorithm).
    /// Raises :class:`DynamicsError` for a joint that moves no inertia.
    fn forward_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let model = self.inner.model();
        let (q, qd, tau) = (
            joint_values(model, q, "q")?,
            joint_values(model, qd, "qd")?,
            joint_values(model, tau, "tau")?,
        );
        check(forward_dynamics(
            &self.inner,
            &mut self.workspace,
            q.as_slice(),
            qd.as_slice(),
            tau.as_slice(),
            &mut self.out,
        ))?;
        Ok(convert::array(py, &self.out))
    }

    /// The joint-space mass matrix ``M(q)`` (n × n, rigid bodies only: no rotor inertia).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joint_values(self.inner.model(), q, "q")?;
        let m = check(mass_matrix(&self.inner, q.as_slice()))?;
        Ok(convert::matrix(py, m.nrows(), m.ncols(), |r, c| m[(r, c)]))
    }

    /// Floating-base inverse dynamics: from the base pose (4×4, world), velocity and acceleration
    /// (``[v; ω]`` in the base frame, and its time derivative) and the joints' ``(q, qd, qdd)``, returns
    /// ``(base_wrench, tau)``: the wrench ``[f; m]`` the world must exert on the base (base frame, moment
    /// about its origin) and the joint efforts.
    #[allow(clippy::too_many_arguments)]
    fn floating_inverse_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        base_pose: &Bound<'py, PyAny>,
        base_velocity: &Bound<'py, PyAny>,
        base_acceleration: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<ArrayPair<'py>> {
        let base = base_state(base_pose, base_velocity)?;
        let acceleration = convert::spatial(base_acceleration, "base_acceleration")?;
        let model = self.inner.model();
        let (q, qd, qdd) = (
            joint_values(model, q, "q")?,
            joint_values(model, qd, "qd")?,
            joint_values(model, qdd, "qdd")?,
        );
        let mut wrench = SpatialVector::zeros();
        check(floating_inverse_dynamics(
            &self.inner,
            &mut self.floating,
            &base,
            &acceleration,
            q.as_slice(),
            qd.as_slice(),
            qdd.as_slice(),
            &mut wrench,
            &mut self.out,
        ))?;
        Ok((
            convert::array(py, wrench.as_slice()),
            convert::array(py, &self.out),
        ))
    }

    /// Floating-base forward dynamics: from the base pose (4×4, world) and velocity (``[v; ω]``, base
    /// frame), the joints' ``(q, qd)``, the wrench on the base (base frame; zeros for a free-floating
    /// robot) and the joint efforts, returns ``(base_acceleration, qdd)``.
    #[allow(clippy::too_many_arguments)]
    fn floating_forward_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        base_pose: &Bound<'py, PyAny>,
        base_velocity: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        base_wrench: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<ArrayPair<'py>> {
        let base = base_state(base_pose, base_velocity)?;
        let wrench = convert::spatial(base_wrench, "base_wrench")?;
        let model = self.inner.model();
        let (q, qd, tau) = (
            joint_values(model, q, "q")?,
            joint_values(model, qd, "qd")?,
            joint_values(model, tau, "tau")?,
        );
        let mut acceleration = SpatialVector::zeros();
        check(floating_forward_dynamics(
            &self.inner,
            &mut self.floating,
            &base,
            q.as_slice(),
            qd.as_slice(),
            &wrench,
            tau.as_slice(),
            &mut acceleration,
            &mut self.out,
        ))?;
        Ok((
            convert::array(py, acceleration.as_slice()),
            convert::array(py, &self.out),
        ))
    }

    /// The world placement (4×4 homogeneous matrix) of the link frame ``frame`` at ``q``; ``base_pose``
    /// (4×4) places the root body (identity by default). Raises :class:`UnknownNameError`.
    #[pyo3(signature = (frame, q, base_pose = None))]
    fn frame_placement<'py>(
        &mut self,
        py: Python<'py>,
        frame: &str,
        q: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = self
            .inner
            .model()
            .frame_index(frame)
            .map_err(|e| graph_error(&e))?;
        let root = match base_pose {
            Some(p) => convert::pose(p, "base_pose")?,
            None => Transform::identity(),
        };
        let q = joint_values(self.inner.model(), q, "q")?;
        self.update_frames(q.as_slice(), &root)?;
        Ok(convert::pose_array(py, &self.frames[f]))
    }

    /// The world placement (4×4) of every link frame at ``q``, as a dict frame name → matrix.
    #[pyo3(signature = (q, base_pose = None))]
    fn frame_placements<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        base_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let root = match base_pose {
            Some(p) => convert::pose(p, "base_pose")?,
            None => Transform::identity(),
        };
        let q = joint_values(self.inner.model(), q, "q")?;
        self.update_frames(q.as_slice(), &root)?;
        let out = PyDict::new(py);
        for (frame, pose) in self.inner.model().frames().iter().zip(&self.frames) {
            out.set_item(&frame.name, convert::pose_array(py, pose))?;
        }
        Ok(out)
    }

    /// The Jacobian (6 × n, rows ``[v; ω]``) of link frame ``frame`` at ``q``: column ``j`` is the
    /// frame's motion per unit rate of joint ``j`` (``v`` the velocity of the frame's origin). With
    /// ``expressed="world"`` both halves are in world coordinates (Pinocchio's ``LOCAL_WORLD_ALIGNED``),
    /// with ``"local"`` in the frame's own. The root is welded to the world at the identity.
    #[pyo3(signature = (frame, q, expressed = "world"))]
    fn frame_jacobian<'py>(
        &mut self,
        py: Python<'py>,
        frame: &str,
        q: &Bound<'py, PyAny>,
        expressed: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let expressed = match expressed {
            "world" => JacobianFrame::WorldAligned,
            "local" => JacobianFrame::Local,
            other => {
                return Err(invalid_argument(format!(
                    "expressed: '{other}' is not one of 'world', 'local'"
                )));
            }
        };
        let model = self.inner.model();
        let f = model.frame_index(frame).map_err(|e| graph_error(&e))?;
        let q = joint_values(model, q, "q")?;
        self.kinematics
            .update(model, &q)
            .map_err(|e| graph_error(&e))?;
        self.kinematics
            .frame_jacobian(model, f, expressed, &mut self.jacobian)
            .map_err(|e| graph_error(&e))?;
        let j = &self.jacobian;
        Ok(convert::matrix(py, 6, j.ncols(), |r, c| j[(r, c)]))
    }

    /// The mass centre (3,) of the bodies that move, in world coordinates, at ``q`` (the root is welded
    /// to the world, as for a fixed base). Raises :class:`DynamicsError` when they have no mass.
    fn center_of_mass<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let model = self.inner.model();
        let q = joint_values(model, q, "q")?;
        self.kinematics
            .update(model, &q)
            .map_err(|e| graph_error(&e))?;
        let com = self
            .kinematics
            .center_of_mass(model)
            .map_err(|e| graph_error(&e))?;
        Ok(convert::array(py, com.as_slice()))
    }

    /// The mass centre (3,) and its Jacobian ``∂c/∂q`` (3 × n) at ``q``.
    fn center_of_mass_jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<ArrayPair2<'py>> {
        let model = self.inner.model();
        let q = joint_values(model, q, "q")?;
        self.kinematics
            .update(model, &q)
            .map_err(|e| graph_error(&e))?;
        let com = self
            .kinematics
            .center_of_mass_jacobian(model, &mut self.com_jacobian)
            .map_err(|e| graph_error(&e))?;
        let j = &self.com_jacobian;
        Ok((
            convert::array(py, com.as_slice()),
            convert::matrix(py, 3, j.ncols(), |r, c| j[(r, c)]),
        ))
    }

    fn __repr__(&self) -> String {
        let g = self.inner.gravity();
        format!(
            "Robot(model={:?}, dof={}, gravity=[{}, {}, {}])",
            self.inner.model().name(),
            self.inner.dof(),
            g[0],
            g[1],
            g[2]
        )
    }
}

/// A pose (4×4) and a velocity (6).
type ArrayPose<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// The simulated robot: its true dynamics integrated by RK4 with the efforts held over each step
/// (zero-order hold), as a controller's plant in a loop of one's own.
#[pyclass(module = "vdc")]
pub struct Plant {
    inner: LibPlant,
}

#[pymethods]
impl Plant {
    /// The plant of ``robot`` (its inertias, actuators and gravity are the truth), at ``(q0, qd0)``
    /// (``qd0`` zeros by default), time 0. With ``base_pose`` (4×4, world; identity by default) or
    /// ``base_velocity`` (``[v; ω]`` in the base frame, linear first; zeros by default) the root link
    /// floats free from that state, driven only by the wrench of :meth:`set_base_wrench` (zero: a
    /// free-floating space robot).
    #[new]
    #[pyo3(signature = (robot, q0, qd0 = None, *, base_pose = None, base_velocity = None))]
    fn new(
        robot: &Robot,
        q0: &Bound<'_, PyAny>,
        qd0: Option<&Bound<'_, PyAny>>,
        base_pose: Option<&Bound<'_, PyAny>>,
        base_velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Plant> {
        let model = robot.inner.model();
        let q0 = joint_values(model, q0, "q0")?;
        let qd0 = match qd0 {
            Some(v) => joint_values(model, v, "qd0")?.as_slice().to_vec(),
            None => vec![0.0; model.dof()],
        };
        let mut plant = check(LibPlant::new(
            robot.inner.as_ref().clone(),
            q0.as_slice(),
            &qd0,
        ))?;
        if base_pose.is_some() || base_velocity.is_some() {
            let base = BaseState {
                pose: match base_pose {
                    Some(p) => convert::pose(p, "base_pose")?,
                    None => Transform::identity(),
                },
                velocity: match base_velocity {
                    Some(v) => convert::spatial(v, "base_velocity")?,
                    None => SpatialVector::zeros(),
                },
            };
            plant = check(plant.with_floating_base(&base))?;
        }
        Ok(Plant { inner: plant })
    }

    /// A floating base's ``(pose, velocity)`` now: the 4×4 pose in the world and ``[v; ω]`` in the base
    /// frame; ``None`` for a base welded to the world.
    #[getter]
    fn base<'py>(&self, py: Python<'py>) -> Option<ArrayPose<'py>> {
        self.inner.base().map(|b| {
            (
                convert::pose_array(py, &b.pose),
                convert::array(py, b.velocity.as_slice()),
            )
        })
    }

    /// A floating base's acceleration ``d/dt [v; ω]`` (base frame) at the current state under the efforts
    /// and base wrench last applied, as an inertial measurement unit on the base reads it; ``None`` for a
    /// fixed base.
    #[getter]
    fn base_acceleration<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner
            .base()
            .map(|_| convert::array(py, self.inner.base_acceleration().as_slice()))
    }

    /// Holds the wrench ``[f; n]`` on a floating base (base frame, moment about its origin: thrusters,
    /// reaction wheels) from the next :meth:`advance` on. Raises :class:`DynamicsError` for a fixed base.
    fn set_base_wrench(&mut self, wrench: &Bound<'_, PyAny>) -> PyResult<()> {
        let wrench = convert::spatial(wrench, "wrench")?;
        check(self.inner.set_base_wrench(&wrench))
    }

    /// A floating robot's momentum now, in the world frame, as a dict: ``linear`` (total linear
    /// momentum, kg·m/s), ``angular`` (about the system's mass centre, kg·m²/s), their scales
    /// ``linear_scale``, ``angular_scale`` (the sums of the bodies' own momentum magnitudes), and the
    /// impulse of the external wrenches since the base was freed, ``linear_impulse`` (base wrench and
    /// gravity) and ``angular_impulse`` (the base wrench's moment about the mass centre): ``linear -
    /// linear_impulse`` and ``angular - angular_impulse`` are conserved. ``None`` for a fixed base.
    fn momentum<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(m) = self.inner.momentum() else {
            return Ok(None);
        };
        let out = PyDict::new(py);
        out.set_item("linear", convert::array(py, m.linear.as_slice()))?;
        out.set_item("angular", convert::array(py, m.angular.as_slice()))?;
        out.set_item("linear_scale", m.linear_scale)?;
        out.set_item("angular_scale", m.angular_scale)?;
        out.set_item(
            "linear_impulse",
            convert::array(py, m.linear_impulse.as_slice()),
        )?;
        out.set_item(
            "angular_impulse",
            convert::array(py, m.angular_impulse.as_slice()),
        )?;
        Ok(Some(out))
    }

    /// Joint positions now.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array(py, self.inner.q())
    }

    /// Joint velocities now.
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array(py, self.inner.qd())
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Advances by ``dt`` seconds with the efforts ``tau`` held constant, in ``substeps`` RK4 steps.
    /// Raises :class:`DynamicsError` when the state diverges, naming the joint.
    #[pyo3(signature = (tau, dt, substeps = 1))]
    fn advance(&mut self, tau: &Bound<'_, PyAny>, dt: f64, substeps: usize) -> PyResult<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid_argument(format!(
                "dt: {dt} s must be positive and finite"
            )));
        }
        if substeps == 0 {
            return Err(invalid_argument("substeps: must be at least 1"));
        }
        let tau = joint_values(self.inner.robot().model(), tau, "tau")?;
        check(self.inner.advance(tau.as_slice(), dt, substeps))
    }

    /// Puts the plant in the state ``(q, qd)``, keeping its time.
    fn set_state(&mut self, q: &Bound<'_, PyAny>, qd: &Bound<'_, PyAny>) -> PyResult<()> {
        let model = self.inner.robot().model();
        let (q, qd) = (joint_values(model, q, "q")?, joint_values(model, qd, "qd")?);
        check(self.inner.set_state(q.as_slice(), qd.as_slice()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Plant(robot={:?}, time={})",
            self.inner.robot().model().name(),
            self.inner.time()
        )
    }
}
