//! `vdc.Model` (a validated, compiled robot) and `vdc.Decomposition` (its subsystems, cuts, arms and
//! U-matrices).

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use vdc::prelude::{Arm, CutSide, Decomposition as LibDecomposition, Model as LibModel, Subsystem};

use crate::convert::{self, joint_values};
use crate::errors::graph_error;

/// A robot model: bodies (links merged across fixed joints), movable joints and link frames, in one
/// depth-first order that every array of this package follows.
///
/// Build one with :meth:`Model.from_urdf` or :meth:`Model.from_urdf_string`; it never changes afterwards.
#[pyclass(module = "vdc", frozen)]
pub struct Model {
    pub inner: Arc<LibModel>,
}

#[pymethods]
impl Model {
    /// Reads and validates a URDF file. Raises :class:`UrdfError` naming the file and the element at fault.
    #[staticmethod]
    fn from_urdf(path: PathBuf) -> PyResult<Model> {
        let model = LibModel::from_urdf_file(&path).map_err(|e| graph_error(&e))?;
        Ok(Model {
            inner: Arc::new(model),
        })
    }

    /// Reads and validates URDF text; ``source`` names it in messages (default ``"<string>"``).
    #[staticmethod]
    #[pyo3(signature = (text, source = "<string>"))]
    fn from_urdf_string(text: &str, source: &str) -> PyResult<Model> {
        let model = LibModel::from_urdf_str(text, source).map_err(|e| graph_error(&e))?;
        Ok(Model {
            inner: Arc::new(model),
        })
    }

    /// The robot's name (the URDF ``<robot name>``).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Where the description came from: the file path or the ``source`` label.
    #[getter]
    fn source(&self) -> &str {
        self.inner.source()
    }

    /// Number of movable joints (the length of every joint array).
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Names of the movable joints, in model order: the order of every joint array in and out.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names().map(str::to_string).collect()
    }

    /// The movable joints, in model order, each as a dict: ``name``, ``type`` (``"revolute"``,
    /// ``"continuous"`` or ``"prismatic"``), ``parent`` and ``child`` (body names: the links carrying their frames), ``axis`` (in the
    /// joint frame) and ``limits`` (``lower``, ``upper``, ``effort``, ``velocity``, or ``None``).
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for joint in self.inner.joints() {
            let d = PyDict::new(py);
            d.set_item("name", &joint.name)?;
            d.set_item("type", joint.kind.as_str())?;
            d.set_item("parent", body_name(&self.inner, joint.parent_body))?;
            d.set_item("child", body_name(&self.inner, joint.child_body))?;
            d.set_item("axis", convert::array(py, joint.axis.as_slice()))?;
            match &joint.limits {
                Some(l) => {
                    let limits = PyDict::new(py);
                    limits.set_item("lower", l.lower)?;
                    limits.set_item("upper", l.upper)?;
                    limits.set_item("effort", l.effort)?;
                    limits.set_item("velocity", l.velocity)?;
                    d.set_item("limits", limits)?;
                }
                None => d.set_item("limits", py.None())?,
            }
            list.append(d)?;
        }
        Ok(list)
    }

    /// Names of every link frame (every URDF link, fixed-joint children included), in model order.
    #[getter]
    fn frames(&self) -> Vec<String> {
        self.inner.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// Names of the bodies (the link carrying each rigid body's frame after merging fixed joints), root first.
    #[getter]
    fn bodies(&self) -> Vec<String> {
        (0..self.inner.bodies().len())
            .map(|b| body_name(&self.inner, b))
            .collect()
    }

    /// The arms: serial chains of movable joints from the base or a branching body to a tip, each as a
    /// dict (see :attr:`Decomposition.arms`).
    #[getter]
    fn arms<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        arms_list(py, &self.inner, LibDecomposition::new(&self.inner).arms())
    }

    /// Findings that did not stop loading (e.g. a link without inertia), one line each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner
            .warnings()
            .iter()
            .map(|w| crate::errors::one_line(&w.to_string()))
            .collect()
    }

    /// The mass of the whole robot, every body (the root included), kg.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }

    /// A configuration drawn uniformly within the joint limits (continuous joints and joints without
    /// limits in [-π, π), prismatic joints without limits in [-1, 1) m), the same for the same ``seed``
    /// on every platform.
    fn random_configuration<'py>(
        &self,
        py: Python<'py>,
        seed: u64,
    ) -> Bound<'py, numpy::PyArray1<f64>> {
        convert::array(py, &vdc::prelude::random_configuration(&self.inner, seed))
    }

    /// Index of a movable joint in model order. Raises :class:`UnknownNameError`.
    fn joint_index(&self, name: &str) -> PyResult<usize> {
        self.inner.joint_index(name).map_err(|e| graph_error(&e))
    }

    /// A joint array in model order from a mapping joint name → value (joints left out are 0).
    fn joint_vector<'py>(
        &self,
        py: Python<'py>,
        values: &Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let mut named = Vec::with_capacity(values.len());
        for (k, v) in values.iter() {
            named.push((k.extract::<String>()?, v.extract::<f64>()?));
        }
        let vector = self
            .inner
            .joint_vector(named)
            .map_err(|e| graph_error(&e))?;
        Ok(convert::array(py, &vector))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(name={:?}, dof={}, bodies={}, frames={})",
            self.inner.name(),
            self.inner.dof(),
            self.inner.bodies().len(),
            self.inner.frames().len()
        )
    }
}

/// A body's name: the URDF link that carries its frame.
fn body_name(model: &LibModel, body: usize) -> String {
    model.bodies()[body].name.clone()
}

/// The arms as a list of dicts with names.
fn arms_list<'py>(py: Python<'py>, model: &LibModel, arms: &[Arm]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for arm in arms {
        let d = PyDict::new(py);
        let names = |joints: &[usize]| -> Vec<String> {
            joints
                .iter()
                .map(|&j| model.joints()[j].name.clone())
                .collect()
        };
        d.set_item("name", &arm.name)?;
        d.set_item("joints", names(&arm.joints))?;
        d.set_item("hand", names(&arm.hand))?;
        d.set_item("root", body_name(model, arm.root_body))?;
        d.set_item("tip", body_name(model, arm.tip_body))?;
        d.set_item("tip_frame", &model.frames()[arm.tip_frame].name)?;
        list.append(d)?;
    }
    Ok(list)
}

/// The virtual decomposition of a model: one object subsystem per body, one joint subsystem per movable
/// joint, the cutting points between them, the arms, and the U-matrices ``^A U_B`` that carry forces
/// (``^A F = ^A U_B ^B F``) and velocities (``^B V = ^A U_Bᵀ ^A V``) between frames.
#[pyclass(module = "vdc", frozen)]
pub struct Decomposition {
    model: Arc<LibModel>,
    inner: LibDecomposition,
}

#[pymethods]
impl Decomposition {
    /// Decomposes ``model``.
    #[new]
    fn new(model: &Model) -> Decomposition {
        Decomposition {
            model: model.inner.clone(),
            inner: LibDecomposition::new(&model.inner),
        }
    }

    /// Every subsystem as a ``(kind, name)`` pair, ``kind`` being ``"object"`` or ``"joint"``.
    #[getter]
    fn subsystems(&self) -> Vec<(&'static str, String)> {
        self.inner.subsystems().map(subsystem).collect()
    }

    /// Every cutting point as a dict: ``name`` (``T_<joint>`` on the parent body, ``B_<joint>`` on the
    /// child body), ``joint``, ``side`` (``"T"`` or ``"B"``), ``body`` (the body frame it is fixed to),
    /// ``driving`` and ``driven`` (``(kind, name)`` subsystems) and ``placement`` (4×4, in the body frame).
    #[getter]
    fn cuts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for (driving, cut, driven) in self.inner.cuts() {
            let d = PyDict::new(py);
            d.set_item("name", &cut.name)?;
            d.set_item("joint", &self.model.joints()[cut.joint].name)?;
            d.set_item(
                "side",
                match cut.side {
                    CutSide::Top => "T",
                    CutSide::Bottom => "B",
                },
            )?;
            d.set_item("body", body_name(&self.model, cut.body))?;
            d.set_item("driving", subsystem(driving))?;
            d.set_item("driven", subsystem(driven))?;
            d.set_item("placement", convert::pose_array(py, &cut.placement))?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The arms, each as a dict: ``name`` (unique among the robot's arms), ``joints`` (names, root to
    /// tip), ``hand`` (the joints of the fingers or gripper below the tip, if any), ``root`` and ``tip``
    /// (body names) and ``tip_frame`` (the end-effector link frame).
    #[getter]
    fn arms<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        arms_list(py, &self.model, self.inner.arms())
    }

    /// Every U-matrix of the decomposition at configuration ``q`` (zeros when omitted), as a dict
    /// ``(from, to) → (6, 6) array`` of ``^from U_to``: within each body from its frame to its link
    /// frames and ``T`` cuts, and across each joint from ``T_j`` to ``B_j``.
    #[pyo3(signature = (q = None))]
    fn u_matrices<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let q = match q {
            Some(q) => {
                let values = joint_values(&self.model, q, "q")?;
                let q = values.as_slice().to_vec();
                self.model
                    .check_len("q", q.len())
                    .map_err(|e| graph_error(&e))?;
                if let Some(j) = q.iter().position(|x| !x.is_finite()) {
                    return Err(crate::errors::invalid_argument(format!(
                        "q of joint '{}' is not finite ({})",
                        self.model.joints()[j].name,
                        q[j]
                    )));
                }
                q
            }
            None => vec![0.0; self.model.dof()],
        };
        let out = PyDict::new(py);
        for named in self.inner.u_matrices(&self.model, &q) {
            let key = PyTuple::new(py, [named.from.as_str(), named.to.as_str()])?;
            out.set_item(key, convert::matrix6(py, &named.transform.u_matrix()))?;
        }
        Ok(out)
    }

    /// The decomposition as text: subsystems, cuts with their frames, arms (what ``vdc inspect`` prints).
    fn to_text(&self) -> String {
        self.inner.to_text(&self.model)
    }

    /// The decomposition graph in Graphviz DOT.
    fn to_dot(&self) -> String {
        self.inner.to_dot(&self.model)
    }

    fn __repr__(&self) -> String {
        format!(
            "Decomposition(robot={:?}, subsystems={}, arms={})",
            self.model.name(),
            self.inner.subsystems().count(),
            self.inner.arms().len()
        )
    }
}

fn subsystem(s: &Subsystem) -> (&'static str, String) {
    match s {
        Subsystem::Object { name, .. } => ("object", name.clone()),
        Subsystem::Joint { name, .. } => ("joint", name.clone()),
    }
}
