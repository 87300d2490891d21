//! `vdc.simulate`: the closed-loop run of a scenario file, as `vdc simulate` does it, with the summary as a
//! dict and the trajectory as arrays (and, with `out`, the same files the command line writes).

use std::path::{Path, PathBuf};
use std::time::Instant;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vdc::prelude::{Scenario, StepRecord, simulate as run_closed_loop};
use vdc::report::base::base_json;
use vdc::report::run::{RunRecorder, joint_tasks, summary_json};

use crate::convert::{self, check};
use crate::errors::{OutputError, one_line, scenario_error};

/// The run's samples, one row per control step, preallocated for the whole run.
struct Samples {
    n: usize,
    time: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    q_desired: Vec<f64>,
    qd_desired: Vec<f64>,
    tau: Vec<f64>,
    nu_total: Vec<f64>,
}

impl Samples {
    fn with_capacity(n: usize, rows: usize) -> Samples {
        let matrix = || Vec::with_capacity(rows * n);
        Samples {
            n,
            time: Vec::with_capacity(rows),
            q: matrix(),
            qd: matrix(),
            q_desired: matrix(),
            qd_desired: matrix(),
            tau: matrix(),
            nu_total: Vec::with_capacity(rows),
        }
    }

    fn record(&mut self, r: &StepRecord<'_>) {
        self.time.push(r.time);
        self.q.extend_from_slice(r.q);
        self.qd.extend_from_slice(r.qd);
        self.q_desired.extend(r.desired.iter().map(|d| d.position));
        self.qd_desired.extend(r.desired.iter().map(|d| d.velocity));
        self.tau.extend_from_slice(r.tau);
        if let Some(nu) = r.nu_total {
            self.nu_total.push(nu);
        }
    }

    /// The (steps, n) array of one quantity.
    fn rows<'py>(&self, py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyAny>> {
        let rows = self.time.len();
        Ok(PyArray1::from_slice(py, values)
            .reshape([rows, self.n])?
            .into_any())
    }
}

fn output_error(path: &Path, e: impl std::fmt::Display) -> PyErr {
    OutputError::new_err(one_line(&format!("{}: cannot write: {e}", path.display())))
}

/// Runs the closed loop of a scenario file (TOML, as for ``vdc simulate``) and returns a dict:
///
/// - ``summary``: the ``summary.json`` document (tracking errors per joint, stability certificate, timing);
/// - ``joint_names``; ``time`` (steps,) and ``q``, ``qd``, ``q_desired``, ``qd_desired``, ``tau``
///   (steps, n) arrays, one row per control step; ``nu_total`` (steps,) when certified, else ``None``;
/// - ``warnings`` (the robot's, one line each), ``figures`` (the figure names written) and ``out``.
///
/// With ``out`` (a folder, created if missing) it also writes ``trajectory.csv``, ``summary.json`` and,
/// unless ``figures`` is false, the figures. ``adaptive`` overrides the scenario's adaptation switch;
/// ``certificate=False`` skips the stability certificate. The interpreter's lock is released during
/// the run, so other Python threads keep going.
#[pyfunction]
#[pyo3(signature = (scenario, out = None, *, adaptive = None, certificate = true, figures = true))]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: PathBuf,
    out: Option<PathBuf>,
    adaptive: Option<bool>,
    certificate: bool,
    figures: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let mut scenario = Scenario::load(&scenario).map_err(|e| scenario_error(&e))?;
    if let Some(adaptive) = adaptive {
        scenario.controller.adaptive = adaptive;
    }
    scenario.simulation.certify = certificate;
    let model = scenario.plant.model().clone();
    let periods = scenario.simulation.periods();
    // The same closed loop as `vdc simulate`: the controller's gravity, a free-flying or free-floating
    // base, the tasks in space and the payloads all come from the scenario.
    let (mut controller, mut plant) = check(scenario.closed_loop())?;
    let floating = scenario.base.is_floating();
    let tasks: Vec<String> = controller
        .tasks()
        .iter()
        .map(|t| t.name().to_string())
        .collect();
    let mut recorder = match &out {
        Some(dir) => {
            let recorder = RunRecorder::for_run(dir, &model, periods, floating, tasks)
                .map_err(|e| output_error(dir, e))?;
            Some(if figures {
                recorder
            } else {
                recorder.without_figures()
            })
        }
        None => None,
    };
    let mut samples = Samples::with_capacity(model.dof(), periods + 1);
    let mut record_error = None;
    let started = Instant::now();
    let settings = scenario.simulation;
    let summary = py.detach(|| {
        run_closed_loop(&mut plant, &mut controller, &settings, &mut |record| {
            samples.record(record);
            if let Some(recorder) = recorder.as_mut()
                && record_error.is_none()
                && let Err(e) = recorder.record(record)
            {
                record_error = Some(e);
            }
        })
    });
    let summary = check(summary)?;
    let wall_time = started.elapsed().as_secs_f64();
    let mut figure_names = Vec::new();
    if let (Some(dir), Some(recorder)) = (&out, recorder.as_mut()) {
        let csv = dir.join("trajectory.csv");
        if let Some(e) = record_error {
            return Err(output_error(&csv, e));
        }
        if figures {
            figure_names = recorder
                .finish(&controller)
                .map_err(|e| OutputError::new_err(one_line(&e.to_string())))?;
        } else {
            recorder.flush().map_err(|e| output_error(&csv, e))?;
        }
    }
    let mut document = summary_json(
        &model,
        &scenario.name,
        &scenario.simulation,
        scenario.controller.adaptive,
        &summary,
        &joint_tasks(&model, &controller),
        wall_time,
    );
    if let Some(base) = &summary.base {
        document["base"] = base_json(scenario.base.mode.name(), base, &controller);
    }
    if let Some(tasks) = recorder.as_ref().and_then(RunRecorder::tasks_json) {
        document["tasks"] = tasks;
    }
    if let Some(dir) = &out {
        let path = dir.join("summary.json");
        let text = serde_json::to_string_pretty(&document).map_err(|e| output_error(&path, e))?;
        std::fs::write(&path, text + "\n").map_err(|e| output_error(&path, e))?;
    }

    let result = PyDict::new(py);
    result.set_item("summary", convert::json_to_python(py, &document)?)?;
    let names: Vec<&str> = model.joint_names().collect();
    result.set_item("joint_names", names)?;
    result.set_item("time", convert::array(py, &samples.time))?;
    result.set_item("q", samples.rows(py, &samples.q)?)?;
    result.set_item("qd", samples.rows(py, &samples.qd)?)?;
    result.set_item("q_desired", samples.rows(py, &samples.q_desired)?)?;
    result.set_item("qd_desired", samples.rows(py, &samples.qd_desired)?)?;
    result.set_item("tau", samples.rows(py, &samples.tau)?)?;
    if samples.nu_total.len() == samples.time.len() && !samples.time.is_empty() {
        result.set_item("nu_total", convert::array(py, &samples.nu_total))?;
    } else {
        result.set_item("nu_total", py.None())?;
    }
    let warnings: Vec<String> = model
        .warnings()
        .iter()
        .map(|w| one_line(&w.to_string()))
        .collect();
    result.set_item("warnings", warnings)?;
    result.set_item("figures", figure_names)?;
    result.set_item("out", out.map(|p| p.display().to_string()))?;
    Ok(result)
}
