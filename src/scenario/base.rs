//! The scenario's `[base]` table: whether the root link is welded to the world (`mode = "fixed"`, the
//! default) or floats (`"free-floating"`: no actuator on the base), and the floating base's initial pose
//! and velocity.
//!
//! `position = [x, y, z]` (m, world), `rpy = [r, p, y]` (rad, the URDF's fixed-axis roll-pitch-yaw) or
//! `quaternion = [x, y, z, w]` (unit within 1e-6, normalised), `velocity = [vx, vy, vz, wx, wy, wz]` (m/s
//! and rad/s in the base frame, linear first). The base's mass properties are the URDF root link's.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::Deserialize;
use vdc_dynamics::floating::BaseState;
use vdc_graph::{SpatialVector, Transform};

use super::{Checker, ScenarioError};

/// How far `|q|` of `base.quaternion` may be from 1 before it is refused rather than normalised.
pub const UNIT_TOLERANCE: f64 = 1e-6;

/// The `[base]` table as written.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BaseSection {
    mode: Option<String>,
    position: Option<Vec<f64>>,
    rpy: Option<Vec<f64>>,
    quaternion: Option<Vec<f64>>,
    velocity: Option<Vec<f64>>,
}

/// What the root link does in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BaseMode {
    /// Welded to the world (the paper's setting).
    #[default]
    Fixed,
    /// Free in space with no actuator on it: arms and base exchange momentum.
    FreeFloating,
}

impl BaseMode {
    /// The name the scenario and the reports use.
    pub fn name(self) -> &'static str {
        match self {
            BaseMode::Fixed => "fixed",
            BaseMode::FreeFloating => "free-floating",
        }
    }
}

/// The checked `[base]` table.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseSettings {
    /// Fixed or floating.
    pub mode: BaseMode,
    /// The initial pose and velocity of a floating base (identity and rest for a fixed one).
    pub initial: BaseState,
}

impl BaseSettings {
    /// True unless the base is fixed.
    pub fn is_floating(&self) -> bool {
        self.mode != BaseMode::Fixed
    }
}

/// Checks the `[base]` table; every bad value names its key.
pub(super) fn build_base(
    section: Option<&BaseSection>,
    check: &Checker<'_>,
) -> Result<BaseSettings, ScenarioError> {
    let Some(section) = section else {
        return Ok(BaseSettings::default());
    };
    let mode = match section.mode.as_deref() {
        None | Some("fixed") => BaseMode::Fixed,
        Some("free-floating") => BaseMode::FreeFloating,
        Some("free-flying") => {
            return Err(check.error(
                "base.mode",
                "\"free-flying\" (a commanded base wrench) is not available yet; use \"fixed\" or \"free-floating\"",
            ));
        }
        Some(other) => {
            return Err(check.error(
                "base.mode",
                format!(
                    "'{}' is not a base mode (expected \"fixed\" or \"free-floating\")",
                    vdc_graph::printable(other, 40)
                ),
            ));
        }
    };
    if mode == BaseMode::Fixed {
        let given = [
            ("position", section.position.is_some()),
            ("rpy", section.rpy.is_some()),
            ("quaternion", section.quaternion.is_some()),
            ("velocity", section.velocity.is_some()),
        ];
        if let Some((key, _)) = given.iter().find(|(_, g)| *g) {
            return Err(check.error(
                &format!("base.{key}"),
                "a fixed base has no pose or velocity of its own (set mode = \"free-floating\")",
            ));
        }
        return Ok(BaseSettings::default());
    }
    let position = match &section.position {
        Some(p) => check.vector3("base.position", p)?,
        None => [0.0; 3],
    };
    let rotation = match (&section.rpy, &section.quaternion) {
        (Some(_), Some(_)) => {
            return Err(check.error(
                "base.quaternion",
                "give the orientation once: rpy or quaternion, not both",
            ));
        }
        (Some(rpy), None) => {
            Transform::from_xyz_rpy([0.0; 3], check.vector3("base.rpy", rpy)?).rotation
        }
        (None, Some(q)) => unit_quaternion(q, check)?,
        (None, None) => nalgebra::Matrix3::identity(),
    };
    let velocity = match &section.velocity {
        None => SpatialVector::zeros(),
        Some(v) => {
            let v = <[f64; 6]>::try_from(v.as_slice()).map_err(|_| {
                check.error("base.velocity", format!("needs 6 numbers, got {}", v.len()))
            })?;
            for x in v {
                check.finite("base.velocity", x)?;
            }
            SpatialVector::from_column_slice(&v)
        }
    };
    Ok(BaseSettings {
        mode,
        initial: BaseState {
            pose: Transform::new(rotation, Vector3::from(position)),
            velocity,
        },
    })
}

/// `[x, y, z, w]` of norm 1 within [`UNIT_TOLERANCE`], as a rotation matrix.
fn unit_quaternion(
    q: &[f64],
    check: &Checker<'_>,
) -> Result<nalgebra::Matrix3<f64>, ScenarioError> {
    let q = <[f64; 4]>::try_from(q).map_err(|_| {
        check.error(
            "base.quaternion",
            format!("needs 4 numbers [x, y, z, w], got {}", q.len()),
        )
    })?;
    for x in q {
        check.finite("base.quaternion", x)?;
    }
    let quaternion = Quaternion::new(q[3], q[0], q[1], q[2]);
    let norm = quaternion.norm();
    if (norm - 1.0).abs() > UNIT_TOLERANCE {
        return Err(check.error(
            "base.quaternion",
            format!("[x, y, z, w] = {q:?} has norm {norm}, not 1 (within {UNIT_TOLERANCE})"),
        ));
    }
    Ok(UnitQuaternion::from_quaternion(quaternion)
        .to_rotation_matrix()
        .into_inner())
}
