//! Python values in and out: joint vectors (a NumPy array of any dtype and layout, any sequence of numbers,
//! or a mapping joint name → value), spatial vectors, poses, and NumPy arrays back.

use nalgebra::{Matrix3, Matrix6, Vector3};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping};
use vdc::prelude::{Model, SpatialVector, Transform};

use crate::errors::{dynamics_error, invalid_argument};

/// Numbers from a sequence or an array of any dtype and layout, as a flat list; `what` names the argument.
fn sequence(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(array) = obj.cast::<numpy::PyUntypedArray>() {
        use numpy::PyUntypedArrayMethods;
        if array.ndim() != 1 {
            return Err(invalid_argument(format!(
                "{what}: expected a 1-D array, got shape ({})",
                array
                    .shape()
                    .iter()
                    .map(|d| d.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    obj.extract::<Vec<f64>>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what}: expected a sequence of numbers (or a mapping joint name → number), got {}",
            type_name(obj)
        ))
    })
}

/// A vector of numbers of any length: a float64 array read in place, or a sequence copied.
pub fn vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    match contiguous(obj) {
        Some(values) => Ok(values),
        None => sequence(obj, what),
    }
}

/// One value per movable joint of `model`, in model order: an array or sequence (its length is checked by
/// the library, which names the argument), or a mapping from every joint name to its value.
pub fn joint_values(model: &Model, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    // The array first: the mapping test is an `isinstance` against an abstract base class, which would
    // cost more than the dynamics of a small robot.
    if let Some(values) = contiguous(obj) {
        return Ok(values);
    }
    if let Ok(dict) = obj.cast::<PyDict>() {
        return by_name(model, dict.as_mapping(), what);
    }
    if let Ok(mapping) = obj.cast::<PyMapping>() {
        return by_name(model, mapping, what);
    }
    sequence(obj, what)
}

/// A copy of a contiguous float64 array (copying a few numbers costs less than registering a borrow).
fn contiguous(obj: &Bound<'_, PyAny>) -> Option<Vec<f64>> {
    obj.cast::<PyArray1<f64>>().ok()?.to_vec().ok()
}

/// A mapping joint name → value that names every movable joint exactly once.
fn by_name(model: &Model, mapping: &Bound<'_, PyMapping>, what: &str) -> PyResult<Vec<f64>> {
    let mut values = vec![f64::NAN; model.dof()];
    let mut given = vec![false; model.dof()];
    for item in mapping.items()?.iter() {
        let (key, value): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
        let name: String = key.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "{what}: the keys must be joint names (str), got {}",
                type_name(&key)
            ))
        })?;
        let j = model
            .joint_index(&name)
            .map_err(|e| crate::errors::graph_error(&e))
            .map_err(|e| prefix(e, what, mapping.py()))?;
        values[j] = value.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "{what}: the value of joint '{name}' must be a number, got {}",
                type_name(&value)
            ))
        })?;
        given[j] = true;
    }
    if let Some(j) = given.iter().position(|g| !g) {
        let missing = given.iter().filter(|g| !**g).count();
        let more = if missing > 1 {
            format!(" (and {} more)", missing - 1)
        } else {
            String::new()
        };
        return Err(invalid_argument(format!(
            "{what}: no value for joint '{}'{more}",
            model.joints()[j].name
        )));
    }
    Ok(values)
}

/// The same exception with `what: ` in front of its message.
fn prefix(error: PyErr, what: &str, py: Python<'_>) -> PyErr {
    let message = format!("{what}: {}", error.value(py));
    let kind = error.get_type(py);
    PyErr::from_type(kind, message)
}

/// The Python type name of a value, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an unknown type".to_string())
}

/// A fixed-size vector (a 3-vector, a 6-vector).
pub fn fixed<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; N]> {
    let values = vector(obj, what)?;
    let slice = values.as_slice();
    let array: [f64; N] = slice.try_into().map_err(|_| {
        invalid_argument(format!("{what}: expected {N} numbers, got {}", slice.len()))
    })?;
    if let Some(bad) = array.iter().find(|x| !x.is_finite()) {
        return Err(invalid_argument(format!(
            "{what}: {bad} is not a finite number"
        )));
    }
    Ok(array)
}

/// A spatial vector `[linear; angular]`.
pub fn spatial(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<SpatialVector> {
    Ok(SpatialVector::from(fixed::<6>(obj, what)?))
}

/// A pose given as a (4, 4) homogeneous matrix `[[R, p], [0, 0, 0, 1]]`; `R` must be a rotation.
pub fn pose(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Transform> {
    let rows: Vec<Vec<f64>> = obj.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what}: expected a (4, 4) homogeneous matrix, got {}",
            type_name(obj)
        ))
    })?;
    if rows.len() != 4 || rows.iter().any(|r| r.len() != 4) {
        return Err(invalid_argument(format!(
            "{what}: expected a (4, 4) homogeneous matrix"
        )));
    }
    if rows.iter().flatten().any(|x| !x.is_finite()) {
        return Err(invalid_argument(format!(
            "{what}: holds a value that is not a finite number"
        )));
    }
    let rotation = Matrix3::from_fn(|r, c| rows[r][c]);
    let translation = Vector3::new(rows[0][3], rows[1][3], rows[2][3]);
    // A rotation up to rounding: RᵀR = I and det R = +1, to 1e-9.
    let orthogonality = (rotation.transpose() * rotation - Matrix3::identity()).amax();
    if orthogonality > 1e-9 || (rotation.determinant() - 1.0).abs() > 1e-9 {
        return Err(invalid_argument(format!(
            "{what}: the upper-left 3x3 block is not a rotation matrix (|RᵀR - I| = {orthogonality:.1e})"
        )));
    }
    if rows[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(invalid_argument(format!(
            "{what}: the last row must be [0, 0, 0, 1]"
        )));
    }
    Ok(Transform::new(rotation, translation))
}

/// A pose as a (4, 4) homogeneous matrix.
pub fn pose_array<'py>(py: Python<'py>, t: &Transform) -> Bound<'py, PyArray2<f64>> {
    matrix(py, 4, 4, |r, c| match (r, c) {
        (3, 3) => 1.0,
        (3, _) => 0.0,
        (_, 3) => t.translation[r],
        _ => t.rotation[(r, c)],
    })
}

/// A (6, 6) matrix as an array.
pub fn matrix6<'py>(py: Python<'py>, m: &Matrix6<f64>) -> Bound<'py, PyArray2<f64>> {
    matrix(py, 6, 6, |r, c| m[(r, c)])
}

/// A `rows × cols` array from a function of (row, column).
pub fn matrix<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    entry: impl Fn(usize, usize) -> f64,
) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = (0..rows * cols)
        .map(|k| entry(k / cols, k % cols))
        .collect();
    PyArray1::from_vec(py, flat)
        .reshape([rows, cols])
        .expect("the element count matches the shape")
}

/// A 1-D array of a slice.
pub fn array<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, values)
}

/// A dictionary from a JSON document of the library (summary, decomposition).
pub fn json_to_python<'py>(
    py: Python<'py>,
    value: &serde_json::Value,
) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt;
    use serde_json::Value;
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_bound_py_any(py)?,
        Value::Number(n) => match n.as_i64() {
            Some(i) => i.into_bound_py_any(py)?,
            None => n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)?,
        },
        Value::String(s) => s.into_bound_py_any(py)?,
        Value::Array(items) => {
            let list = pyo3::types::PyList::empty(py);
            for item in items {
                list.append(json_to_python(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, json_to_python(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// A library result of a dynamics call as a Python result.
pub fn check<T>(result: Result<T, vdc::prelude::DynamicsError>) -> PyResult<T> {
    result.map_err(|e| dynamics_error(&e))
}
