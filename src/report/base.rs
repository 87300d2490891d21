//! The floating base in a run's outputs: its columns of `trajectory.csv`, the `base_motion` figure and
//! the `"base"` object of `summary.json`.

use std::path::Path;

use nalgebra::{Rotation3, UnitQuaternion};
use serde_json::{Value, json};
use vdc_dynamics::floating::BaseState;
use vdc_dynamics::simulation::BaseStatistics;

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

/// Plot samples of the base: position and roll-pitch-yaw over time.
#[derive(Debug, Default)]
pub struct BaseTrace {
    position: [Vec<f64>; 3],
    rpy: [Vec<f64>; 3],
}

impl BaseTrace {
    /// Keeps one sample.
    pub fn push(&mut self, base: &BaseState) {
        let p = &base.pose.translation;
        let (r, pitch, y) = Rotation3::from_matrix_unchecked(base.pose.rotation).euler_angles();
        for (k, value) in [p.x, p.y, p.z].into_iter().enumerate() {
            self.position[k].push(value);
        }
        for (k, value) in [r, pitch, y].into_iter().enumerate() {
            self.rpy[k].push(value);
        }
    }

    /// `base_motion.svg`/`.png`: the base's position and attitude over time.
    pub fn write(&self, dir: &Path, time: &[f64]) -> Result<(), PlotError> {
        let names = ["x", "y", "z"];
        let angles = ["roll", "pitch", "yaw"];
        let position: Vec<Series<'_>> = (0..3)
            .map(|k| Series::solid(names[k], time, &self.position[k]))
            .collect();
        let attitude: Vec<Series<'_>> = (0..3)
            .map(|k| Series::solid(angles[k], time, &self.rpy[k]))
            .collect();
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

/// The `"base"` object of `summary.json`.
pub fn base_json(mode: &str, stats: &BaseStatistics) -> Value {
    json!({
        "mode": mode,
        "initial_pose": pose_vector(&stats.initial),
        "final_pose": pose_vector(&stats.last),
        "final_velocity": stats.last.velocity.as_slice(),
        "max_position_drift_m": stats.max_position_drift,
        "max_attitude_change_rad": stats.max_attitude_change,
        "momentum": {
            "linear_initial": stats.initial_momentum.linear.as_slice(),
            "angular_initial": stats.initial_momentum.angular.as_slice(),
            "linear_drift": stats.linear_drift,
            "angular_drift": stats.angular_drift,
            "scale": {"linear": stats.linear_scale, "angular": stats.angular_scale},
            "relative_drift": stats.relative_drift(),
        },
    })
}
