//! The exceptions of the Python package and the translation of every library error into one of them.
//!
//! Each exception carries the library's own one-line message (the same text the command line prints after
//! `error:`), so a message seen in Python can be looked up in the guide as it is.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use vdc::prelude::{
    DynamicsError as LibDynamicsError, GraphError, ScenarioError as LibScenarioError,
    TrajectoryError as LibTrajectoryError,
};

create_exception!(
    vdc,
    VdcError,
    PyException,
    "Base class of every error raised by vdc."
);
create_exception!(
    vdc,
    UrdfError,
    VdcError,
    "The robot description (URDF file or string) cannot be read or is invalid."
);
create_exception!(
    vdc,
    UnknownNameError,
    VdcError,
    "A joint, link or frame name does not address the robot."
);
create_exception!(
    vdc,
    DynamicsError,
    VdcError,
    "The dynamics, the controller or the simulation refused a parameter, a state or an input array."
);
create_exception!(
    vdc,
    TrajectoryError,
    VdcError,
    "A desired trajectory (an expression or a callable) is unusable."
);
create_exception!(
    vdc,
    ScenarioError,
    VdcError,
    "A scenario file is unreadable or holds an unusable value."
);
create_exception!(
    vdc,
    OutputError,
    VdcError,
    "An output file or folder of a simulation could not be written."
);

/// The library's message squeezed onto one line.
pub fn one_line(message: &str) -> String {
    vdc::error::one_line(message)
}

/// A robot-description or name error as the exception that fits it.
pub fn graph_error(e: &GraphError) -> PyErr {
    let message = one_line(&e.to_string());
    match e {
        GraphError::UnknownJoint { .. } | GraphError::UnknownLink { .. } => {
            UnknownNameError::new_err(message)
        }
        // Errors of an input (a joint array) rather than of the description.
        GraphError::WrongLength { .. }
        | GraphError::NotFinite { .. }
        | GraphError::Massless { .. } => DynamicsError::new_err(message),
        _ => UrdfError::new_err(message),
    }
}

/// A dynamics error as a Python exception; a name error inside it keeps its own class.
pub fn dynamics_error(e: &LibDynamicsError) -> PyErr {
    match e {
        LibDynamicsError::Graph(inner) => graph_error(inner),
        other => DynamicsError::new_err(one_line(&other.to_string())),
    }
}

/// A trajectory error as a Python exception.
pub fn trajectory_error(e: &LibTrajectoryError) -> PyErr {
    TrajectoryError::new_err(one_line(&e.to_string()))
}

/// A scenario error as a Python exception.
pub fn scenario_error(e: &LibScenarioError) -> PyErr {
    ScenarioError::new_err(one_line(&e.to_string()))
}

/// An argument the binding itself checks (shape, type of a mapping), raised as the dynamics error.
pub fn invalid_argument(message: impl Into<String>) -> PyErr {
    DynamicsError::new_err(message.into())
}

/// Registers the exception classes on the module, under their public names.
pub fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    module.add("VdcError", py.get_type::<VdcError>())?;
    module.add("UrdfError", py.get_type::<UrdfError>())?;
    module.add("UnknownNameError", py.get_type::<UnknownNameError>())?;
    module.add("DynamicsError", py.get_type::<DynamicsError>())?;
    module.add("TrajectoryError", py.get_type::<TrajectoryError>())?;
    module.add("ScenarioError", py.get_type::<ScenarioError>())?;
    module.add("OutputError", py.get_type::<OutputError>())?;
    Ok(())
}
