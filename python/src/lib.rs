//! The `vdc._vdc` extension module: Python bindings of the `vdc` library (models, decomposition,
//! dynamics, the VDC controller, the plant and scenario runs). No logic of its own: every call goes to
//! the library's public API; this crate converts arguments and results, and turns library errors into
//! Python exceptions carrying the same one-line messages. Nothing here panics on bad input: every
//! argument is checked, and every library error is returned, never unwrapped.

mod controller;
mod convert;
mod errors;
mod model;
mod robot;
mod simulate;

use pyo3::prelude::*;

/// Virtual Decomposition Control for multi-arm, multi-joint robots described by URDF.
#[pymodule]
fn _vdc(module: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(module)?;
    module.add_class::<model::Model>()?;
    module.add_class::<model::Decomposition>()?;
    module.add_class::<robot::Actuator>()?;
    module.add_class::<robot::Robot>()?;
    module.add_class::<robot::Plant>()?;
    module.add_class::<controller::Controller>()?;
    module.add_function(wrap_pyfunction!(simulate::simulate, module)?)?;
    module.add("EARTH_GRAVITY", vdc::prelude::EARTH_GRAVITY.to_vec())?;
    Ok(())
}
