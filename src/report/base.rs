//! The floating base in a run's outputs: its columns of `trajectory.csv`, the `base_motion` figure and
//! the `"base"` object of `summary.json`.

use std::path::Path;

use nalgebra::{Rotation3, UnitQuaternion};
use serde_json::{Value, json};
use vdc_dynamics::VdcController;
use vdc_dynamics::floating::BaseState;
use vdc_dynamics::simulation::BaseStatistics;
use vdc_dynamics::trajectory::BasePoseTarget;

use crate::report::plot::{Chart, PlotError, Series, write_figure};

/// The base's columns of `trajectory.csv`, after the joints'.
pub const CSV_HEADER: &str = ",base.x [m],base.y [m],base.z [m],base.qx,base.qy,base.qz,base.qw,base.vx [m/s],base.vy [m/s],base.vz [m/s],base.wx [rad/s],base.wy [rad/s],base.wz [rad/s]";

/// Number of base columns.
pub const CSV_COLUMNS: usize = 13;

/// `[x, y, z, qx, qy, qz, qw]` of a pose.
pub fn pose_vector(base: &BaseState) -> [f64; 7] {
    let q =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(base.pose.rotation));
    let p = &base.pose.translation;
    [p.x, p.y, p.z, q.i, q.j, q.k, q.w]
}

/// Appends the base's 13 numbers to a CSV row: position, quaternion, twist (base frame).
pub fn push_row(row: &mut Vec<f64>, base: &BaseState) {
    row.extend_from_slice(&pose_vector(base));
    row.extend(base.velocity.iter().copied());
}

/// Plot samples of the base: position and roll-pitch-yaw over time, and a free-flying base's desired
/// ones.
#[derive(Debug, Default)]
pub struct BaseTrace {
    position: [Vec<f64>; 3],
    rpy: [Vec<f64>; 3],
    desired_position: [Vec<f64>; 3],
    desired_rpy: [Vec<f64>; 3],
}

/// Three solid series, each followed by its desired one dashed when given.
fn series<'a>(
    labels: [[&'a str; 3]; 2],
    time: &'a [f64],
    actual: &'a [Vec<f64>; 3],
    desired: Option<&'a [Vec<f64>; 3]>,
) -> Vec<Series<'a>> {
    let mut list = Vec::with_capacity(6);
    for k in 0..3 {
        list.push(Series::solid(labels[0][k], time, &actual[k]));
        if let Some(desired) = desired {
            list.push(Series::dashed(labels[1][k], time, &desired[k]));
        }
    }
    list
}

/// Position and fixed-axis roll-pitch-yaw of a pose.
fn position_and_rpy(
    translation: &nalgebra::Vector3<f64>,
    rotation: &nalgebra::Matrix3<f64>,
) -> [[f64; 3]; 2] {
    let (r, pitch, y) = Rotation3::from_matrix_unchecked(*rotation).euler_angles();
    [[translation.x, translation.y, translation.z], [r, pitch, y]]
}

impl BaseTrace {
    /// Keeps one sample, with the desired pose of a free-flying base.
    pub fn push(&mut self, base: &BaseState, desired: Option<&BasePoseTarget>) {
        let [p, rpy] = position_and_rpy(&base.pose.translation, &base.pose.rotation);
        for k in 0..3 {
            self.position[k].push(p[k]);
            self.rpy[k].push(rpy[k]);
        }
        if let Some(target) = desired {
            let [p, rpy] = position_and_rpy(&target.position, &target.rotation);
            for k in 0..3 {
                self.desired_position[k].push(p[k]);
                self.desired_rpy[k].push(rpy[k]);
            }
        }
    }

    /// `base_motion.svg`/`.png`: the base's position and attitude over time (a free-flying base's desired
    /// ones dashed).
    pub fn write(&self, dir: &Path, time: &[f64]) -> Result<(), PlotError> {
        let names = ["x", "y", "z"];
        let angles = ["roll", "pitch", "yaw"];
        let desired_names = ["x desired", "y desired", "z desired"];
        let desired_angles = ["roll desired", "pitch desired", "yaw desired"];
        let flying = self.desired_position[0].len() == time.len() && !time.is_empty();
        let position = series(
            [names, desired_names],
            time,
            &self.position,
            flying.then_some(&self.desired_position),
        );
        let attitude = series(
            [angles, desired_angles],
            time,
            &self.rpy,
            flying.then_some(&self.desired_rpy),
        );
        let charts = [
            Chart::new("base position in the world", "t [s]", "[m]", position),
            Chart::new(
                "base attitude (fixed-axis roll, pitch, yaw)",
                "t [s]",
                "[rad]",
                attitude,
            ),
        ];
        write_figure(dir, "base_motion", &charts)
    }
}

/// A free-flying base's adapted parameters, keyed by the base link's URDF name and then by parameter name
/// (the parameterization's, as in the certificate): each with the estimate it started from (`initial`),
/// the estimate at the end of the run (`final`), the controller model's value (`nominal`: the URDF root
/// link's mass properties, the truth the estimates aim at when the model is the plant's) and the adaptation
/// bounds (`lower`, `upper`). `None` unless the controller flies the base.
pub fn estimates_json(controller: &VdcController) -> Option<Value> {
    let estimates = controller.base_parameters()?;
    let initial = controller.base_initial_parameters()?;
    let nominal = controller.base_nominal_parameters()?;
    let names = controller.layout().parameterization().names();
    let mut parameters = serde_json::Map::new();
    for (i, name) in names.iter().enumerate().take(estimates.len()) {
        parameters.insert(
            (*name).to_string(),
            json!({
                "initial": initial[i],
                "final": estimates.estimate[i],
                "nominal": nominal[i],
                "lower": estimates.lower[i],
                "upper": estimates.upper[i],
            }),
        );
    }
    let link = controller.robot().model().bodies()[0].name.clone();
    let mut doc = serde_json::Map::new();
    doc.insert(link, Value::Object(parameters));
    Some(Value::Object(doc))
}

/// The external impulse over the run, `J(end) - J(start)` (world frame).
fn impulse(last: &nalgebra::Vector3<f64>, first: &nalgebra::Vector3<f64>) -> [f64; 3] {
    (last - first).into()
}

/// The `"base"` object of `summary.json`; with a free-flying base, `controller`'s estimates of it
/// ([`estimates_json`]) under `"estimates"`.
pub fn base_json(mode: &str, stats: &BaseStatistics, controller: &VdcController) -> Value {
    let mut doc = json!({
        "mode": mode,
        "initial_pose": pose_vector(&stats.initial),
        "final_pose": pose_vector(&stats.last),
        "final_velocity": stats.last.velocity.as_slice(),
        "max_position_drift_m": stats.max_position_drift,
        "max_attitude_change_rad": stats.max_attitude_change,
        "momentum": {
            "balance": stats.balance(),
            "linear_initial": stats.initial_momentum.linear.as_slice(),
            "angular_initial": stats.initial_momentum.angular.as_slice(),
            "linear_change": stats.linear_change,
            "angular_change": stats.angular_change,
            "linear_impulse": impulse(&stats.last_momentum.linear_impulse, &stats.initial_momentum.linear_impulse),
            "angular_impulse": impulse(&stats.last_momentum.angular_impulse, &stats.initial_momentum.angular_impulse),
            "linear_drift": stats.linear_drift,
            "angular_drift": stats.angular_drift,
            "scale": {"linear": stats.linear_scale, "angular": stats.angular_scale},
            "relative_drift": stats.relative_drift(),
        },
    });
    // A free-flying base: how well it held or followed its desired pose.
    if let Some(t) = &stats.tracking {
        let entries = [
            ("max_position_error_m", t.max_position_error),
            ("max_orientation_error_rad", t.max_orientation_error),
            ("max_position_error_tail_m", t.max_position_error_tail),
            (
                "max_orientation_error_tail_rad",
                t.max_orientation_error_tail,
            ),
            ("rms_position_error_m", t.rms_position_error()),
            ("rms_orientation_error_rad", t.rms_orientation_error()),
        ];
        for (key, value) in entries {
            doc[key] = json!(value);
        }
    }
    if let Some(estimates) = estimates_json(controller) {
        doc["estimates"] = estimates;
    }
    doc
}
