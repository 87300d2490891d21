//! What a run reports of its tasks in space: per task, the desired and actual position of the frame in
//! `trajectory.csv`, and the `"tasks"` object of `summary.json` (position and orientation errors, the
//! smallest manipulability seen).

use serde_json::{Map, Value, json};
use vdc_dynamics::VdcController;

/// Numbers per task in a CSV row: the desired `x, y, z`, then the actual ones.
pub const CSV_COLUMNS: usize = 6;

/// The CSV header's columns of the tasks `names`.
pub fn csv_header(names: &[String]) -> String {
    let mut header = String::new();
    for n in names {
        for suffix in ["_d", ""] {
            for axis in ["x", "y", "z"] {
                header.push_str(&format!(",{n}.{axis}{suffix} [m]"));
            }
        }
    }
    header
}

/// One task's statistics over the run.
#[derive(Debug, Clone, Copy)]
struct TaskStatistics {
    squared_position: f64,
    samples: usize,
    max_position_tail: f64,
    max_orientation_tail: f64,
    min_manipulability: f64,
}

/// The tasks of a run, observed at every control step.
#[derive(Debug, Clone)]
pub struct TaskTrace {
    names: Vec<String>,
    stats: Vec<TaskStatistics>,
    /// First step of the tail (the run's second half, as the joints' `max_abs_error_tail`).
    tail_start: usize,
}

impl TaskTrace {
    /// A trace of the tasks `names` over a run of `periods` control periods.
    pub fn new(names: Vec<String>, periods: usize) -> TaskTrace {
        let empty = TaskStatistics {
            squared_position: 0.0,
            samples: 0,
            max_position_tail: 0.0,
            max_orientation_tail: 0.0,
            min_manipulability: f64::INFINITY,
        };
        TaskTrace {
            stats: vec![empty; names.len()],
            names,
            tail_start: periods.div_ceil(2),
        }
    }

    /// The task names, in CSV order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Pushes the row's task columns and takes the step into the statistics.
    pub fn record(&mut self, step: usize, controller: &VdcController, row: &mut Vec<f64>) {
        for (s, task) in self.stats.iter_mut().zip(controller.tasks()) {
            let status = task.status();
            row.extend(status.desired.position.iter());
            row.extend(status.pose.translation.iter());
            let position = status.position_error.norm();
            s.squared_position += position * position;
            s.samples += 1;
            if step >= self.tail_start {
                s.max_position_tail = s.max_position_tail.max(position);
                s.max_orientation_tail =
                    s.max_orientation_tail.max(status.orientation_error.norm());
            }
            s.min_manipulability = s.min_manipulability.min(status.manipulability);
        }
    }

    /// The `"tasks"` object of `summary.json`, one entry per task by name.
    pub fn json(&self) -> Value {
        let mut tasks = Map::new();
        for (name, s) in self.names.iter().zip(&self.stats) {
            let rms = (s.squared_position / s.samples.max(1) as f64).sqrt();
            let manipulability = if s.samples > 0 {
                json!(s.min_manipulability)
            } else {
                Value::Null
            };
            tasks.insert(
                name.clone(),
                json!({
                    "rms_position_error_m": rms,
                    "max_position_error_tail_m": s.max_position_tail,
                    "max_orientation_error_tail_rad": s.max_orientation_tail,
                    "min_manipulability": manipulability,
                }),
            );
        }
        Value::Object(tasks)
    }
}
