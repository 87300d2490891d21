//! What a run reports of its tasks in space: per task, the desired and actual position of the frame and
//! the orientation error in `trajectory.csv`, the `"tasks"` object of `summary.json` (position and
//! orientation errors, the smallest manipulability seen), and the figures `task_paths_<NAME>` (desired and
//! actual paths in the x–y, x–z and y–z planes) and `task_errors_<NAME>` (the pose errors over time).

use std::path::Path;

use serde_json::{Map, Value, json};
use vdc_dynamics::VdcController;

use crate::report::plot::{
    Chart, FigureOptions, PlotError, Series, write_figure, write_figure_with,
};

/// Numbers per task in a CSV row: the desired `x, y, z`, the actual ones, then the orientation error
/// `e_o = log(R_d Rᵀ)` (world axes).
pub const CSV_COLUMNS: usize = 9;

/// Numbers per task in a plot sample: the desired and the actual position, and the orientation error.
pub const PLOT_NUMBERS: usize = 9;

/// The CSV header's columns of the tasks `names`.
pub fn csv_header(names: &[String]) -> String {
    let mut header = String::new();
    for n in names {
        for suffix in ["_d", ""] {
            for axis in ["x", "y", "z"] {
                header.push_str(&format!(",{n}.{axis}{suffix} [m]"));
            }
        }
        for axis in ["x", "y", "z"] {
            header.push_str(&format!(",{n}.orientation_error_{axis} [rad]"));
        }
    }
    header
}

/// A task name made into a plain file-name part: characters other than ASCII letters, digits, `_`, `-`
/// and `.` become `_` (a TOML key may hold any character, a file stem may not hold `/`).
pub fn file_stem_part(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// One task's plot samples: desired and actual position, orientation error, each per world axis.
#[derive(Debug, Clone, Default)]
struct TaskSamples {
    desired: [Vec<f64>; 3],
    actual: [Vec<f64>; 3],
    orientation_error: [Vec<f64>; 3],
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
    samples: Vec<TaskSamples>,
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
            samples: vec![TaskSamples::default(); names.len()],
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
            row.extend(status.orientation_error.iter());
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

    /// Keeps one plot sample of every task (at the steps the figures' time axis holds).
    pub fn sample(&mut self, controller: &VdcController) {
        for (s, task) in self.samples.iter_mut().zip(controller.tasks()) {
            let status = task.status();
            for k in 0..3 {
                s.desired[k].push(status.desired.position[k]);
                s.actual[k].push(status.pose.translation[k]);
                s.orientation_error[k].push(status.orientation_error[k]);
            }
        }
    }

    /// Writes per task `task_paths_<NAME>` and `task_errors_<NAME>` into `dir` (`time`: the plot samples'
    /// times); returns the stems written. The orientation panel is left out for a task that follows no
    /// orientation (`controller`'s settings).
    pub fn write_figures(
        &self,
        dir: &Path,
        time: &[f64],
        controller: &VdcController,
    ) -> Result<Vec<String>, PlotError> {
        let mut stems = Vec::with_capacity(2 * self.names.len());
        for (k, (name, s)) in self.names.iter().zip(&self.samples).enumerate() {
            let stem = file_stem_part(name);
            let paths = format!("task_paths_{stem}");
            path_figure(dir, &paths, name, s)?;
            stems.push(paths);
            let orientation = controller
                .tasks()
                .get(k)
                .is_some_and(|t| t.settings().follows_orientation());
            let errors = format!("task_errors_{stem}");
            error_figure(dir, &errors, name, s, time, orientation)?;
            stems.push(errors);
        }
        Ok(stems)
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

/// `task_paths_<NAME>`: the desired (dashed) and actual paths of the frame's origin in the world x–y, x–z
/// and y–z planes, each to scale.
fn path_figure(dir: &Path, stem: &str, name: &str, s: &TaskSamples) -> Result<(), PlotError> {
    let labels = [format!("{name} desired"), format!("{name} actual")];
    let planes = [(0, 1, "x–y"), (0, 2, "x–z"), (1, 2, "y–z")];
    let axes = ["x [m]", "y [m]", "z [m]"];
    let titles: Vec<String> = planes
        .iter()
        .map(|(_, _, plane)| format!("task {name}: path in the world {plane} plane"))
        .collect();
    let charts: Vec<Chart<'_>> = planes
        .iter()
        .zip(&titles)
        .map(|(&(a, b, _), title)| {
            Chart::new(
                title,
                axes[a],
                axes[b],
                vec![
                    Series::dashed(&labels[0], &s.desired[a], &s.desired[b]),
                    Series::solid(&labels[1], &s.actual[a], &s.actual[b]),
                ],
            )
            .with_equal_aspect()
        })
        .collect();
    let options = FigureOptions {
        width: 900,
        panel_height: 640,
    };
    write_figure_with(dir, stem, &charts, &options)
}

/// `task_errors_<NAME>`: the position error `p_d − p` per world axis and its norm, and (for a task that
/// follows an orientation) the orientation error `log(R_d Rᵀ)` per world axis and its norm, over time.
fn error_figure(
    dir: &Path,
    stem: &str,
    name: &str,
    s: &TaskSamples,
    time: &[f64],
    orientation: bool,
) -> Result<(), PlotError> {
    let position: [Vec<f64>; 3] = std::array::from_fn(|k| {
        s.desired[k]
            .iter()
            .zip(&s.actual[k])
            .map(|(d, a)| d - a)
            .collect()
    });
    let norm = |v: &[Vec<f64>; 3]| -> Vec<f64> {
        (0..v[0].len())
            .map(|i| (v[0][i] * v[0][i] + v[1][i] * v[1][i] + v[2][i] * v[2][i]).sqrt())
            .collect()
    };
    let position_norm = norm(&position);
    let orientation_norm = norm(&s.orientation_error);
    let position_title = format!("task {name}: position error p_d − p (world axes)");
    let orientation_title = format!("task {name}: orientation error log(R_d Rᵀ) (world axes)");
    let mut charts = vec![Chart::new(
        &position_title,
        "t [s]",
        "[m]",
        axis_series(time, &position, &position_norm, "|e_p|"),
    )];
    if orientation {
        charts.push(Chart::new(
            &orientation_title,
            "t [s]",
            "[rad]",
            axis_series(time, &s.orientation_error, &orientation_norm, "|e_o|"),
        ));
    }
    write_figure(dir, stem, &charts)
}

/// One solid series per world axis, then the norm dashed.
fn axis_series<'a>(
    time: &'a [f64],
    values: &'a [Vec<f64>; 3],
    norm: &'a [f64],
    norm_label: &'static str,
) -> Vec<Series<'a>> {
    let mut list: Vec<Series<'a>> = ["x", "y", "z"]
        .iter()
        .zip(values)
        .map(|(&axis, v)| Series::solid(axis, time, v))
        .collect();
    list.push(Series::dashed(norm_label, time, norm));
    list
}
