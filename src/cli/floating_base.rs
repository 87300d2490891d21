//! The `"base"` object of `vdc dynamics --base floating` lines, in the free-flyer conventions of the
//! reference data: `pose = [x, y, z, qx, qy, qz, qw]` (the base frame's origin in the world and its
//! orientation as a unit quaternion, scalar last), `velocity = [v; ω]` in the base frame, linear first,
//! `acceleration` the time derivative of that 6-vector, `wrench` in the base frame about its origin.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};
use vdc_dynamics::floating::BaseState;
use vdc_graph::{SpatialVector, Transform};

use crate::cli::json_lines::{Json, repeated_key};
use crate::error::LineError;

/// How far `|q|` may be from 1 before a quaternion is refused rather than normalised.
pub const UNIT_TOLERANCE: f64 = 1e-6;

/// The base's input of one line: its state and the six values that drive the computation (the
/// acceleration for inverse dynamics, the wrench for forward dynamics).
#[derive(Debug, Clone, Copy, Default)]
pub struct BaseInput {
    /// Pose and velocity.
    pub state: BaseState,
    /// `d/dt ^{B_0}V` (inverse) or `^{B_0}F` (forward).
    pub driving: SpatialVector,
}

/// Reads the `"base"` object; `inverse` selects `acceleration` (required) over `wrench` (optional, zero).
pub fn read_base(value: &Json, inverse: bool) -> Result<BaseInput, LineError> {
    let Json::Object(entries) = value else {
        return Err(LineError::NotBaseObject {
            found: value.kind(),
        });
    };
    let driving_key = if inverse { "acceleration" } else { "wrench" };
    if let Some((key, _)) = entries
        .iter()
        .find(|(k, _)| k != "pose" && k != "velocity" && k != driving_key)
    {
        return Err(LineError::UnknownBaseKey {
            key: vdc_graph::printable(key, 80),
            expected: if inverse {
                "\"pose\", \"velocity\" and \"acceleration\" (inverse dynamics: \"qdd\" given)"
            } else {
                "\"pose\", \"velocity\" and optionally \"wrench\" (forward dynamics: \"tau\" given)"
            },
        });
    }
    if let Some(key) = repeated_key(entries) {
        return Err(LineError::RepeatedKey {
            key: format!("base.{}", vdc_graph::printable(key, 80)),
        });
    }
    let get = |key: &str| entries.iter().find(|(k, _)| k == key).map(|(_, v)| v);
    let required =
        |key: &'static str, full: &'static str| get(key).ok_or(LineError::MissingKey { key: full });
    let pose = numbers::<7>("base.pose", required("pose", "base.pose")?)?;
    let velocity = numbers::<6>("base.velocity", required("velocity", "base.velocity")?)?;
    let driving = match (inverse, get(driving_key)) {
        (true, None) => {
            return Err(LineError::MissingKey {
                key: "base.acceleration",
            });
        }
        (true, Some(v)) => numbers::<6>("base.acceleration", v)?,
        (false, None) => [0.0; 6],
        (false, Some(v)) => numbers::<6>("base.wrench", v)?,
    };
    Ok(BaseInput {
        state: BaseState {
            pose: pose_from(&pose)?,
            velocity: SpatialVector::from_column_slice(&velocity),
        },
        driving: SpatialVector::from_column_slice(&driving),
    })
}

/// Exactly `N` finite numbers.
fn numbers<const N: usize>(key: &'static str, value: &Json) -> Result<[f64; N], LineError> {
    let bad = || LineError::BadBaseField {
        key,
        message: format!(
            "expected an array of {N} finite numbers, found {}",
            value.abbreviated()
        ),
    };
    let Json::Array(items) = value else {
        return Err(bad());
    };
    if items.len() != N {
        return Err(bad());
    }
    let mut out = [0.0; N];
    for (slot, item) in out.iter_mut().zip(items) {
        match item {
            Json::Number(x) if x.is_finite() => *slot = *x,
            _ => return Err(bad()),
        }
    }
    Ok(out)
}

/// `[x, y, z, qx, qy, qz, qw]` as a transform; the quaternion must have unit norm within
/// [`UNIT_TOLERANCE`] and is normalised.
fn pose_from(pose: &[f64; 7]) -> Result<Transform, LineError> {
    let q = Quaternion::new(pose[6], pose[3], pose[4], pose[5]);
    let norm = q.norm();
    if (norm - 1.0).abs() > UNIT_TOLERANCE {
        return Err(LineError::BadBaseField {
            key: "base.pose",
            message: format!(
                "the quaternion [qx, qy, qz, qw] = [{}, {}, {}, {}] has norm {norm}, not 1 (within {UNIT_TOLERANCE})",
                pose[3], pose[4], pose[5], pose[6]
            ),
        });
    }
    let rotation = UnitQuaternion::from_quaternion(q).to_rotation_matrix();
    Ok(Transform::new(
        rotation.into_inner(),
        Vector3::new(pose[0], pose[1], pose[2]),
    ))
}

/// The `"base"` object of an output line: `{"wrench": [6]}` or `{"acceleration": [6]}`.
pub struct BaseOutput<'a> {
    /// `wrench` or `acceleration`.
    pub key: &'static str,
    /// The six values.
    pub values: &'a SpatialVector,
}

impl Serialize for BaseOutput<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(1))?;
        let values: [f64; 6] = std::array::from_fn(|i| self.values[i]);
        map.serialize_entry(self.key, &values)?;
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::json_lines::parse_line;

    fn read(text: &str, inverse: bool) -> Result<BaseInput, String> {
        read_base(&parse_line(text).unwrap(), inverse).map_err(|e| e.to_string())
    }

    #[test]
    fn a_base_reads_in_free_flyer_order() {
        let half = std::f64::consts::FRAC_1_SQRT_2;
        let text = format!(
            r#"{{"pose": [1, 2, 3, 0, 0, {half}, {half}], "velocity": [1, 2, 3, 4, 5, 6], "acceleration": [0, 0, 0, 0, 0, 7]}}"#
        );
        let base = read(&text, true).unwrap();
        let r = base.state.pose.rotation;
        // A quarter turn about z: the base's x axis is the world's y axis.
        assert!((r[(1, 0)] - 1.0).abs() < 1e-15 && r[(0, 0)].abs() < 1e-15);
        assert_eq!(base.state.pose.translation, Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(base.state.velocity[3], 4.0);
        assert_eq!(base.driving[5], 7.0);
        let forward = read(
            r#"{"pose": [0, 0, 0, 0, 0, 0, 1], "velocity": [0, 0, 0, 0, 0, 0]}"#,
            false,
        );
        assert_eq!(forward.unwrap().driving, SpatialVector::zeros());
    }

    #[test]
    fn bad_base_fields_are_named() {
        let cases = [
            (r#"[1]"#, true, "\"base\" must be an object"),
            (
                r#"{"pose": [0,0,0,0,0,0,1], "velocity": [0,0,0,0,0,0]}"#,
                true,
                "missing key \"base.acceleration\"",
            ),
            (
                r#"{"velocity": [0,0,0,0,0,0]}"#,
                false,
                "missing key \"base.pose\"",
            ),
            (
                r#"{"pose": [0,0,0,0,0,0,1], "velocity": [0,0,0,0,0], "wrench": [0,0,0,0,0,0]}"#,
                false,
                "\"base.velocity\": expected an array of 6 finite numbers, found [0,0,0,0,0]",
            ),
            (
                r#"{"pose": [0,0,0,0,0,0,2], "velocity": [0,0,0,0,0,0]}"#,
                false,
                "\"base.pose\": the quaternion [qx, qy, qz, qw] = [0, 0, 0, 2] has norm 2",
            ),
            (
                r#"{"pose": [0,0,0,0,0,0,1], "velocity": [0,0,0,0,0,0], "acceleration": [0,0,0,0,0,0]}"#,
                false,
                "unknown key \"base.acceleration\"",
            ),
            (
                r#"{"pose": [0,0,0,0,0,0,1], "pose": [0,0,0,0,0,0,1], "velocity": [0,0,0,0,0,0]}"#,
                false,
                "the key \"base.pose\" is given more than once",
            ),
        ];
        for (text, inverse, expected) in cases {
            let message = read(text, inverse).unwrap_err();
            assert!(message.starts_with(expected), "{text}: {message}");
        }
    }
}
