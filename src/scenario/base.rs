//! The scenario's `[base]` table: whether the root link is welded to the world (`mode = "fixed"`, the
//! default), floats (`"free-floating"`: no actuator on the base) or flies (`"free-flying"`: a 6-D base
//! wrench from thrusters or reaction wheels follows a desired pose), and the floating base's initial pose
//! and velocity.
//!
//! `position = [x, y, z]` (m, world), `rpy = [r, p, y]` (rad, the URDF's fixed-axis roll-pitch-yaw) or
//! `quaternion = [x, y, z, w]` (unit within 1e-6, normalised), `velocity = [vx, vy, vz, wx, wy, wz]` (m/s
//! and rad/s in the base frame, linear first). The base's mass properties are the URDF root link's.
//!
//! Free-flying only: `desired_position = ["x(t)", "y(t)", "z(t)"]` (m, world) and `desired_rpy =
//! ["r(t)", "p(t)", "y(t)"]` (rad), expressions in `t` like a joint's `desired` (each omitted table holds
//! the initial pose), `lambda` (1/s) and `k_body` (one number or 6) for the base's gains, by default the
//! gain rule's for the root link as one more body.

use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use vdc_dynamics::floating::BaseState;
use vdc_dynamics::trajectory::{
    ConstantTrajectory, ExpressionTrajectory, JointTrajectory, RpyPoseTrajectory,
};
use vdc_graph::{SpatialVector, Transform};

use super::{Checker, Gain6, ScenarioError};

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
    desired_position: Option<Vec<String>>,
    desired_rpy: Option<Vec<String>>,
    lambda: Option<f64>,
    k_body: Option<Gain6>,
}

/// What the root link does in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BaseMode {
    /// Welded to the world (the paper's setting).
    #[default]
    Fixed,
    /// Free in space with no actuator on it: arms and base exchange momentum.
    FreeFloating,
    /// Free in space with a commanded 6-D wrench on it, following a desired pose.
    FreeFlying,
}

impl BaseMode {
    /// The name the scenario and the reports use.
    pub fn name(self) -> &'static str {
        match self {
            BaseMode::Fixed => "fixed",
            BaseMode::FreeFloating => "free-floating",
            BaseMode::FreeFlying => "free-flying",
        }
    }
}

/// The checked `[base]` table.
#[derive(Debug, Clone, Default)]
pub struct BaseSettings {
    /// Fixed or floating.
    pub mode: BaseMode,
    /// The initial pose and velocity of a floating base (identity and rest for a fixed one).
    pub initial: BaseState,
    /// A free-flying base's desired pose and gain overrides (`None` otherwise).
    pub free_flying: Option<FreeFlyingTable>,
}

/// The free-flying keys of `[base]`, checked.
#[derive(Debug, Clone)]
pub struct FreeFlyingTable {
    /// `desired_position`: x, y, z in `t` (`None`: hold the initial position).
    pub desired_position: Option<[ExpressionTrajectory; 3]>,
    /// `desired_rpy`: roll, pitch, yaw in `t` (`None`: hold the initial attitude).
    pub desired_rpy: Option<[ExpressionTrajectory; 3]>,
    /// `lambda` (1/s), if given.
    pub lambda: Option<f64>,
    /// `k_body`, if given.
    pub k_body: Option<[f64; 6]>,
}

impl FreeFlyingTable {
    /// The desired pose over time; an omitted table holds the `initial` pose (its attitude as the
    /// roll-pitch-yaw angles that rebuild it).
    pub fn trajectory(&self, initial: &BaseState) -> RpyPoseTrajectory {
        let boxed = |given: &Option<[ExpressionTrajectory; 3]>, hold: [f64; 3]| {
            std::array::from_fn(|k| -> Box<dyn JointTrajectory> {
                match given {
                    Some(list) => Box::new(list[k].clone()),
                    None => Box::new(ConstantTrajectory(hold[k])),
                }
            })
        };
        let p = initial.pose.translation;
        let (r, pitch, y) = Rotation3::from_matrix_unchecked(initial.pose.rotation).euler_angles();
        RpyPoseTrajectory::new(
            boxed(&self.desired_position, [p.x, p.y, p.z]),
            boxed(&self.desired_rpy, [r, pitch, y]),
        )
    }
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
        Some("free-flying") => BaseMode::FreeFlying,
        Some(other) => {
            return Err(check.error(
                "base.mode",
                format!(
                    "'{}' is not a base mode (expected \"fixed\", \"free-floating\" or \"free-flying\")",
                    vdc_graph::printable(other, 40)
                ),
            ));
        }
    };
    if mode != BaseMode::FreeFlying {
        let flying = [
            ("desired_position", section.desired_position.is_some()),
            ("desired_rpy", section.desired_rpy.is_some()),
            ("lambda", section.lambda.is_some()),
            ("k_body", section.k_body.is_some()),
        ];
        if let Some((key, _)) = flying.iter().find(|(_, g)| *g) {
            return Err(check.error(
                &format!("base.{key}"),
                format!(
                    "only a free-flying base has a desired pose and gains (this base is {}; set mode = \"free-flying\")",
                    mode.name()
                ),
            ));
        }
    }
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
                "a fixed base has no pose or velocity of its own (set mode = \"free-floating\" or \"free-flying\")",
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
    let free_flying = match mode {
        BaseMode::FreeFlying => Some(free_flying_table(section, check)?),
        _ => None,
    };
    Ok(BaseSettings {
        mode,
        initial: BaseState {
            pose: Transform::new(rotation, Vector3::from(position)),
            velocity,
        },
        free_flying,
    })
}

/// The free-flying keys: three expressions per desired table (each finite at t = 0, where the
/// controller needs its rates too), a positive `lambda`, a non-negative `k_body`.
fn free_flying_table(
    section: &BaseSection,
    check: &Checker<'_>,
) -> Result<FreeFlyingTable, ScenarioError> {
    type Three = Option<[ExpressionTrajectory; 3]>;
    let expressions = |key: &str, list: &Option<Vec<String>>| -> Result<Three, ScenarioError> {
        let Some(list) = list else {
            return Ok(None);
        };
        let key = format!("base.{key}");
        let texts = <&[String; 3]>::try_from(list.as_slice()).map_err(|_| {
            check.error(
                &key,
                format!("needs 3 expressions in t, got {}", list.len()),
            )
        })?;
        let mut parsed = Vec::with_capacity(3);
        for (k, text) in texts.iter().enumerate() {
            let trajectory = ExpressionTrajectory::parse(text)
                .and_then(|d| d.check_finite_at(0.0).map(|()| d))
                .map_err(|e| check.error(&key, format!("entry {}: {e}", k + 1)))?;
            parsed.push(trajectory);
        }
        let [a, b, c]: [ExpressionTrajectory; 3] = parsed
            .try_into()
            .map_err(|_| check.error(&key, "needs 3 expressions in t"))?;
        Ok(Some([a, b, c]))
    };
    let lambda = match section.lambda {
        Some(l) => Some(check.positive("base.lambda", l)?),
        None => None,
    };
    let k_body = match &section.k_body {
        Some(k) => Some(check.gain6("base.k_body", k)?),
        None => None,
    };
    Ok(FreeFlyingTable {
        desired_position: expressions("desired_position", &section.desired_position)?,
        desired_rpy: expressions("desired_rpy", &section.desired_rpy)?,
        lambda,
        k_body,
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
