//! What a simulation run leaves behind: `trajectory.csv` (streamed while the run goes), `summary.json`, and
//! the figures — per arm the joint tracking curves, the tracking errors and the parameter estimates, the
//! end-effector paths of all arms, per task in space its paths and pose errors, and a free-flying base's
//! parameter estimates.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde_json::{Map, Value, json};
use vdc_dynamics::{SimulationSettings, SimulationSummary, StepRecord, VdcController};
use vdc_graph::kinematics::{update_placements, update_world_poses};
use vdc_graph::{Decomposition, JointKind, Model, Transform};

use crate::report::ReportError;
use crate::report::base::{self, BaseTrace};
use crate::report::plot::{Chart, FigureOptions, Series, write_figure, write_figure_with};
use crate::report::tasks::{self, TaskTrace};

/// Most samples kept per series for the figures (the CSV keeps every control step).
const MAX_PLOT_SAMPLES: usize = 20_000;

/// Most numbers kept for the figures in all (2²⁴, 128 MiB of `f64`): with many joints each series keeps
/// fewer samples, so that the memory of a run does not grow as joints × steps (a 20 000-joint robot
/// keeps 167 samples per series instead of 20 000, which would be 16 GB).
const MAX_PLOT_NUMBERS: usize = 1 << 24;

/// Control steps between two plot samples of a run of `steps` steps: at most [`MAX_PLOT_SAMPLES`] per
/// series and at most [`MAX_PLOT_NUMBERS`] in all, a sample holding the time, 5 numbers per joint (`q`,
/// `q_d` and three estimates), 4 per arm (the tip's actual and desired x, y) and `extra` more (the tasks').
fn plot_stride(steps: usize, joints: usize, arms: usize, extra: usize) -> usize {
    let per_sample = 1 + 5 * joints + 4 * arms + extra;
    let samples = (MAX_PLOT_NUMBERS / per_sample).clamp(2, MAX_PLOT_SAMPLES);
    steps.div_ceil(samples).max(1)
}

/// A group of joints drawn together: an arm, or the joints outside every arm.
#[derive(Debug, Clone)]
struct JointGroup {
    label: String,
    joints: Vec<usize>,
    tip: Option<(usize, usize)>, // (body, frame) of the arm's end effector
}

/// Rows of numbers per CSV batch handed to the writer thread.
const CSV_BATCH_ROWS: usize = 512;

/// `trajectory.csv` written by a thread of its own: the simulation hands over batches of rows of numbers,
/// and the thread formats them (shortest round-trip) and writes them, so that the control loop never waits
/// on formatting or on the disk.
struct CsvWriter {
    width: usize,
    batch: Vec<f64>,
    sender: Option<std::sync::mpsc::SyncSender<Vec<f64>>>,
    thread: Option<std::thread::JoinHandle<std::io::Result<()>>>,
}

impl CsvWriter {
    /// Starts the writer thread on `out` (the header already written); rows have `width` numbers.
    fn start(mut out: BufWriter<File>, width: usize) -> CsvWriter {
        let (sender, receiver) = std::sync::mpsc::sync_channel::<Vec<f64>>(8);
        let thread = std::thread::spawn(move || -> std::io::Result<()> {
            let mut number = zmij::Buffer::new();
            let mut line = String::with_capacity(32 * width);
            for batch in receiver {
                for row in batch.chunks(width) {
                    line.clear();
                    for (k, value) in row.iter().enumerate() {
                        if k > 0 {
                            line.push(',');
                        }
                        line.push_str(number.format(*value));
                    }
                    line.push('\n');
                    out.write_all(line.as_bytes())?;
                }
            }
            out.flush()
        });
        CsvWriter {
            width,
            batch: Vec::with_capacity(CSV_BATCH_ROWS * width),
            sender: Some(sender),
            thread: Some(thread),
        }
    }

    /// The batch to push the next row's numbers onto.
    fn row(&mut self) -> &mut Vec<f64> {
        &mut self.batch
    }

    /// Ends the row just pushed; hands a full batch to the thread.
    fn end_row(&mut self) -> std::io::Result<()> {
        if self.batch.len() >= CSV_BATCH_ROWS * self.width {
            self.send()?;
        }
        Ok(())
    }

    fn send(&mut self) -> std::io::Result<()> {
        let batch = std::mem::replace(
            &mut self.batch,
            Vec::with_capacity(CSV_BATCH_ROWS * self.width),
        );
        match &self.sender {
            Some(sender) if sender.send(batch).is_ok() => Ok(()),
            // The thread stopped: its error comes out of `finish`.
            Some(_) => self.finish(),
            None => Err(std::io::Error::other("trajectory.csv is already closed")),
        }
    }

    /// Writes what is left, waits for the thread and reports its first error.
    fn finish(&mut self) -> std::io::Result<()> {
        if self.sender.is_some() && !self.batch.is_empty() {
            let batch = std::mem::take(&mut self.batch);
            if let Some(sender) = &self.sender {
                let _ = sender.send(batch);
            }
        }
        self.sender = None;
        match self.thread.take() {
            Some(thread) => thread
                .join()
                .unwrap_or_else(|_| Err(std::io::Error::other("the CSV writer stopped"))),
            None => Ok(()),
        }
    }
}

impl Drop for CsvWriter {
    /// A recorder dropped on an error path still leaves every row it was given on disk.
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

/// Records a run and writes its outputs.
pub struct RunRecorder {
    out_dir: PathBuf,
    model: Model,
    groups: Vec<JointGroup>,
    csv: CsvWriter,
    stride: usize,
    figures: bool,
    time: Vec<f64>,
    q: Vec<Vec<f64>>,
    q_desired: Vec<Vec<f64>>,
    mass_estimates: Vec<Vec<f64>>,
    rotor_estimates: Vec<Vec<f64>>,
    coulomb_estimates: Vec<Vec<f64>>,
    /// A free-flying base's estimates, one series per parameter (empty otherwise).
    base_estimates: Vec<Vec<f64>>,
    tip_actual: Vec<[Vec<f64>; 2]>,
    tip_desired: Vec<[Vec<f64>; 2]>,
    placements: Vec<Transform>,
    world: Vec<Transform>,
    desired_q: Vec<f64>,
    /// `Some` for a floating base: its plot samples (its CSV columns follow the joints').
    base: Option<BaseTrace>,
    /// The tasks in space (their CSV columns come last).
    tasks: TaskTrace,
}

fn units(kind: JointKind) -> (&'static str, &'static str, &'static str) {
    match kind {
        JointKind::Prismatic => ("m", "m/s", "N"),
        _ => ("rad", "rad/s", "N·m"),
    }
}

/// The joints drawn together, in the order of the figures: one group per arm (named after it, its tip
/// traced), then one per hand, then the joints in no arm.
fn joint_groups(model: &Model) -> Vec<JointGroup> {
    let decomposition = Decomposition::new(model);
    let mut groups = Vec::new();
    let mut in_arm = vec![false; model.dof()];
    // One group per arm (figures named after it, its tip traced), then one per hand.
    for arm in decomposition.arms() {
        for &j in arm.joints.iter().chain(&arm.hand) {
            in_arm[j] = true;
        }
        groups.push(JointGroup {
            label: arm.name.clone(),
            joints: arm.joints.clone(),
            tip: Some((arm.tip_body, arm.tip_frame)),
        });
    }
    for arm in decomposition.arms().iter().filter(|a| !a.hand.is_empty()) {
        groups.push(JointGroup {
            label: format!("{}_hand", arm.name),
            joints: arm.hand.clone(),
            tip: None,
        });
    }
    let others: Vec<usize> = (0..model.dof()).filter(|&j| !in_arm[j]).collect();
    if !others.is_empty() {
        groups.push(JointGroup {
            label: "other_joints".to_string(),
            joints: others,
            tip: None,
        });
    }
    groups
}

/// Checks, before a run, that every figure can be drawn: the tracking and error figures of a group have one
/// panel per joint. An error names the figure and says how to run without figures.
pub fn check_figures(model: &Model) -> Result<(), ReportError> {
    let most = crate::report::plot::most_panels(&FigureOptions::default());
    match joint_groups(model).iter().find(|g| g.joints.len() > most) {
        Some(g) => Err(ReportError::FigureTooTall {
            figure: format!("tracking_{}.png", g.label),
            group: g.label.clone(),
            joints: g.joints.len(),
            most,
        }),
        None => Ok(()),
    }
}

impl RunRecorder {
    /// Creates `out_dir` and `trajectory.csv` with its header.
    /// Errors name the folder or the file.
    pub fn new(out_dir: &Path, model: &Model, periods: usize) -> Result<RunRecorder, ReportError> {
        RunRecorder::with_base(out_dir, model, periods, false)
    }

    /// Like [`RunRecorder::new`]; with `floating_base` the CSV gains the base's position, quaternion and
    /// twist ([`base::CSV_HEADER`]) and the figures its motion.
    pub fn with_base(
        out_dir: &Path,
        model: &Model,
        periods: usize,
        floating_base: bool,
    ) -> Result<RunRecorder, ReportError> {
        RunRecorder::for_run(out_dir, model, periods, floating_base, Vec::new())
    }

    /// Like [`RunRecorder::with_base`]; the CSV also gains, per task in `task_names` (the controller's, in its
    /// order), the desired and actual position of the task's frame ([`tasks::csv_header`]), and
    /// [`RunRecorder::tasks_json`] their statistics.
    pub fn for_run(
        out_dir: &Path,
        model: &Model,
        periods: usize,
        floating_base: bool,
        task_names: Vec<String>,
    ) -> Result<RunRecorder, ReportError> {
        let failed = |path: &Path| {
            let path = path.display().to_string();
            move |source| ReportError::Output { path, source }
        };
        std::fs::create_dir_all(out_dir).map_err(failed(out_dir))?;
        let groups = joint_groups(model);
        let csv_path = out_dir.join("trajectory.csv");
        let mut csv = BufWriter::new(File::create(&csv_path).map_err(failed(&csv_path))?);
        let mut header = String::from("t [s]");
        for joint in model.joints() {
            let (pos, vel, eff) = units(joint.kind);
            let n = &joint.name;
            header.push_str(&format!(
                ",{n}.q [{pos}],{n}.q_d [{pos}],{n}.error [{pos}],{n}.qd [{vel}],{n}.tau [{eff}]"
            ));
        }
        if floating_base {
            header.push_str(base::CSV_HEADER);
        }
        header.push_str(&tasks::csv_header(&task_names));
        let task_columns = tasks::CSV_COLUMNS * task_names.len();
        writeln!(csv, "{header}").map_err(failed(&csv_path))?;
        let n = model.dof();
        let base_columns = if floating_base { base::CSV_COLUMNS } else { 0 };
        let arms = groups.iter().filter(|g| g.tip.is_some()).count();
        let nb = model.bodies().len();
        Ok(RunRecorder {
            out_dir: out_dir.to_path_buf(),
            model: model.clone(),
            groups,
            csv: CsvWriter::start(csv, 1 + 5 * n + base_columns + task_columns),
            stride: plot_stride(periods + 1, n, arms, tasks::PLOT_NUMBERS * task_names.len()),
            figures: true,
            time: Vec::new(),
            q: vec![Vec::new(); n],
            q_desired: vec![Vec::new(); n],
            mass_estimates: vec![Vec::new(); n],
            rotor_estimates: vec![Vec::new(); n],
            coulomb_estimates: vec![Vec::new(); n],
            base_estimates: Vec::new(),
            tip_actual: (0..arms).map(|_| [Vec::new(), Vec::new()]).collect(),
            tip_desired: (0..arms).map(|_| [Vec::new(), Vec::new()]).collect(),
            placements: vec![Transform::identity(); nb],
            world: vec![Transform::identity(); nb],
            desired_q: vec![0.0; n],
            base: floating_base.then(BaseTrace::default),
            tasks: TaskTrace::new(task_names, periods),
        })
    }

    /// The `"tasks"` object of `summary.json` (`None` for a run without tasks).
    pub fn tasks_json(&self) -> Option<serde_json::Value> {
        (!self.tasks.names().is_empty()).then(|| self.tasks.json())
    }

    /// Keeps only the CSV: no plot samples are collected (for a run without figures).
    pub fn without_figures(mut self) -> RunRecorder {
        self.figures = false;
        self
    }

    /// Records one control step: a CSV row always, plot samples every few steps.
    pub fn record(&mut self, r: &StepRecord<'_>) -> std::io::Result<()> {
        let row = self.csv.row();
        row.push(r.time);
        for j in 0..r.q.len() {
            let qd_des = r.desired[j].position;
            row.extend_from_slice(&[r.q[j], qd_des, qd_des - r.q[j], r.qd[j], r.tau[j]]);
        }
        if let (Some(state), true) = (&r.base, self.base.is_some()) {
            base::push_row(row, state);
        }
        self.tasks.record(r.step, r.controller, row);
        self.csv.end_row()?;
        if !self.figures || !r.step.is_multiple_of(self.stride) {
            return Ok(());
        }
        self.time.push(r.time);
        self.tasks.sample(r.controller);
        if let (Some(trace), Some(state)) = (self.base.as_mut(), &r.base) {
            trace.push(state, r.controller.base_control().map(|c| &c.target));
        }
        let controller: &VdcController = r.controller;
        let layout = controller.layout();
        let estimates = &controller.parameters().estimate;
        for j in 0..r.q.len() {
            self.q[j].push(r.q[j]);
            self.q_desired[j].push(r.desired[j].position);
            self.desired_q[j] = r.desired[j].position;
            self.mass_estimates[j].push(estimates[layout.mass(j)]);
            self.rotor_estimates[j].push(estimates[layout.rotor_inertia(j)]);
            self.coulomb_estimates[j].push(estimates[layout.coulomb(j)]);
        }
        if let Some(base) = controller.base_parameters() {
            self.base_estimates.resize(base.len(), Vec::new());
            for (series, value) in self.base_estimates.iter_mut().zip(&base.estimate) {
                series.push(*value);
            }
        }
        let desired = std::mem::take(&mut self.desired_q);
        for (pass, joints) in [(0, r.q), (1, desired.as_slice())] {
            update_placements(&self.model, joints, &mut self.placements);
            update_world_poses(
                &self.model,
                &self.placements,
                &Transform::identity(),
                &mut self.world,
            );
            let mut arm = 0;
            for g in &self.groups {
                let Some((body, frame)) = g.tip else { continue };
                let pose = self.world[body].compose(&self.model.frames()[frame].placement);
                let target = if pass == 0 {
                    &mut self.tip_actual[arm]
                } else {
                    &mut self.tip_desired[arm]
                };
                target[0].push(pose.translation.x);
                target[1].push(pose.translation.y);
                arm += 1;
            }
        }
        self.desired_q = desired;
        Ok(())
    }

    /// Flushes the CSV to disk.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.csv.finish()
    }

    /// Flushes the CSV and draws every figure; returns the figure stems written.
    pub fn finish(&mut self, controller: &VdcController) -> Result<Vec<String>, ReportError> {
        self.csv.finish().map_err(|source| ReportError::Output {
            path: self.out_dir.join("trajectory.csv").display().to_string(),
            source,
        })?;
        let mut stems = Vec::new();
        for g in &self.groups {
            stems.push(self.tracking_figure(g)?);
            stems.push(self.error_figure(g)?);
            stems.push(self.parameter_figure(g, controller)?);
        }
        if self.groups.iter().any(|g| g.tip.is_some()) {
            stems.push(self.path_figure()?);
        }
        if let Some(stem) = self.base_parameter_figure(controller)? {
            stems.push(stem);
        }
        if let Some(trace) = &self.base {
            trace.write(&self.out_dir, &self.time)?;
            stems.push("base_motion".to_string());
        }
        stems.extend(
            self.tasks
                .write_figures(&self.out_dir, &self.time, controller)?,
        );
        Ok(stems)
    }

    /// The names of a group's joints and the unit of their positions.
    fn names_and_unit(&self, g: &JointGroup) -> (Vec<&str>, &'static str) {
        let (pos, _, _) = units(self.model.joints()[g.joints[0]].kind);
        let names = g
            .joints
            .iter()
            .map(|&j| self.model.joints()[j].name.as_str())
            .collect();
        (names, pos)
    }

    /// `tracking_<group>`: per joint, desired `q_d` dashed and actual `q`.
    fn tracking_figure(&self, g: &JointGroup) -> Result<String, ReportError> {
        let (names, pos) = self.names_and_unit(g);
        let titles: Vec<String> = names
            .iter()
            .map(|n| format!("{n}: desired and actual"))
            .collect();
        let y_label = format!("q [{pos}]");
        let charts: Vec<Chart> = g
            .joints
            .iter()
            .zip(&titles)
            .map(|(&j, title)| {
                Chart::new(
                    title,
                    "t [s]",
                    &y_label,
                    vec![
                        Series::dashed("desired q_d", &self.time, &self.q_desired[j]),
                        Series::solid("actual q", &self.time, &self.q[j]),
                    ],
                )
            })
            .collect();
        let stem = format!("tracking_{}", g.label);
        write_figure(&self.out_dir, &stem, &charts)?;
        Ok(stem)
    }

    /// `errors_<group>`: per joint, the tracking error `q_d - q`.
    fn error_figure(&self, g: &JointGroup) -> Result<String, ReportError> {
        let (names, pos) = self.names_and_unit(g);
        let errors: Vec<Vec<f64>> = g
            .joints
            .iter()
            .map(|&j| {
                self.q_desired[j]
                    .iter()
                    .zip(&self.q[j])
                    .map(|(d, a)| d - a)
                    .collect()
            })
            .collect();
        let titles: Vec<String> = names
            .iter()
            .map(|n| format!("{n}: tracking error q_d - q"))
            .collect();
        let y_label = format!("error [{pos}]");
        let charts: Vec<Chart> = (0..g.joints.len())
            .map(|k| {
                Chart::new(
                    &titles[k],
                    "t [s]",
                    &y_label,
                    vec![Series::solid(names[k], &self.time, &errors[k])],
                )
            })
            .collect();
        let stem = format!("errors_{}", g.label);
        write_figure(&self.out_dir, &stem, &charts)?;
        Ok(stem)
    }

    /// `parameters_<group>`: body masses, rotor inertias and Coulomb levels, estimate solid and the
    /// controller model's nominal value dashed.
    fn parameter_figure(
        &self,
        g: &JointGroup,
        controller: &VdcController,
    ) -> Result<String, ReportError> {
        let (names, _) = self.names_and_unit(g);
        let nominal = controller.nominal_parameters();
        let layout = controller.layout();
        let flat = |value: f64| vec![value; self.time.len()];
        let truths: Vec<[Vec<f64>; 3]> = g
            .joints
            .iter()
            .map(|&j| {
                [layout.mass(j), layout.rotor_inertia(j), layout.coulomb(j)]
                    .map(|i| flat(nominal[i]))
            })
            .collect();
        let labels: Vec<[String; 2]> = names
            .iter()
            .map(|n| [format!("{n} estimate"), format!("{n} true")])
            .collect();
        let mut panels = Vec::new();
        for (which, title, unit) in [
            (0, "mass of the body each joint drives", "m [kg]"),
            (1, "rotor inertia", "I_m [kg·m²]"),
            (2, "Coulomb friction", "k_c [N·m]"),
        ] {
            let mut series = Vec::new();
            for (k, &j) in g.joints.iter().enumerate() {
                let estimate = match which {
                    0 => &self.mass_estimates[j],
                    1 => &self.rotor_estimates[j],
                    _ => &self.coulomb_estimates[j],
                };
                series.push(Series::solid(&labels[k][0], &self.time, estimate));
                series.push(Series::dashed(&labels[k][1], &self.time, &truths[k][which]));
            }
            panels.push(Chart::new(title, "t [s]", unit, series));
        }
        let stem = format!("parameters_{}", g.label);
        write_figure(&self.out_dir, &stem, &panels)?;
        Ok(stem)
    }

    /// `parameters_base`: a free-flying base's estimates, like a body's — estimate solid and the controller
    /// model's nominal value dashed — in panels of the mass, the first moment and the second moments three
    /// at a time (both parameterizations begin with `m` and the first moment). `None` unless free-flying.
    fn base_parameter_figure(
        &self,
        controller: &VdcController,
    ) -> Result<Option<String>, ReportError> {
        let Some(nominal) = controller.base_nominal_parameters() else {
            return Ok(None);
        };
        if self.base_estimates.len() != nominal.len() {
            return Ok(None);
        }
        let link = &self.model.bodies()[0].name;
        let names = controller.layout().parameterization().names();
        let flat: Vec<Vec<f64>> = nominal
            .iter()
            .map(|value| vec![*value; self.time.len()])
            .collect();
        let labels: Vec<[String; 2]> = names
            .iter()
            .map(|n| [format!("{n} estimate"), format!("{n} true")])
            .collect();
        let mut ranges = vec![(0..1, "m [kg]"), (1..4, "first moment [kg·m]")];
        ranges.extend(
            (4..names.len())
                .step_by(3)
                .map(|k| (k..(k + 3).min(names.len()), "second moment [kg·m²]")),
        );
        let titles: Vec<String> = ranges
            .iter()
            .map(|(range, _)| {
                format!(
                    "free-flying base {link}: {}",
                    names[range.clone()].join(", ")
                )
            })
            .collect();
        let panels: Vec<Chart> = ranges
            .iter()
            .zip(&titles)
            .map(|((range, unit), title)| {
                let mut series = Vec::new();
                for i in range.clone() {
                    series.push(Series::solid(
                        &labels[i][0],
                        &self.time,
                        &self.base_estimates[i],
                    ));
                    series.push(Series::dashed(&labels[i][1], &self.time, &flat[i]));
                }
                Chart::new(title, "t [s]", unit, series)
            })
            .collect();
        write_figure(&self.out_dir, "parameters_base", &panels)?;
        Ok(Some("parameters_base".to_string()))
    }

    /// `end_effector_paths`: every arm's tip in the base x-y plane, desired dashed and actual, to scale.
    fn path_figure(&self) -> Result<String, ReportError> {
        let labels: Vec<[String; 2]> = self
            .groups
            .iter()
            .filter(|g| g.tip.is_some())
            .map(|g| {
                [
                    format!("{} desired", g.label),
                    format!("{} actual", g.label),
                ]
            })
            .collect();
        let mut series = Vec::new();
        for (k, label) in labels.iter().enumerate() {
            series.push(Series::dashed(
                &label[0],
                &self.tip_desired[k][0],
                &self.tip_desired[k][1],
            ));
            series.push(Series::solid(
                &label[1],
                &self.tip_actual[k][0],
                &self.tip_actual[k][1],
            ));
        }
        let chart = Chart::new(
            "end-effector paths in the base x-y plane",
            "x [m]",
            "y [m]",
            series,
        )
        .with_equal_aspect();
        let square = FigureOptions {
            width: 900,
            panel_height: 760,
        };
        write_figure_with(&self.out_dir, "end_effector_paths", &[chart], &square)?;
        Ok("end_effector_paths".to_string())
    }
}

/// The task driving each joint (model order), `None` for a joint that follows its own trajectory.
pub fn joint_tasks(model: &Model, controller: &VdcController) -> Vec<Option<String>> {
    let mut driven = vec![None; model.joints().len()];
    for task in controller.tasks() {
        for &j in task.joints() {
            driven[j] = Some(task.name().to_string());
        }
    }
    driven
}

/// The `summary.json` document. A joint a task drives (`joint_tasks`) has no joint target of its own
/// (its tracking is the task's, under `"tasks"`): its entry names the task and keeps only the torque,
/// instead of errors against a desired position that is merely the measured one.
pub fn summary_json(
    model: &Model,
    scenario: &str,
    settings: &SimulationSettings,
    adaptive: bool,
    summary: &SimulationSummary,
    joint_tasks: &[Option<String>],
    wall_time_s: f64,
) -> Value {
    let (robot, duration, control_rate) = (model.name(), settings.duration, settings.control_rate);
    let mut joints = Map::new();
    for (j, (joint, s)) in model.joints().iter().zip(&summary.joints).enumerate() {
        let entry = match joint_tasks.get(j).and_then(Option::as_deref) {
            Some(task) => json!({
                "task": task,
                "max_abs_torque": s.max_abs_torque,
            }),
            None => json!({
                "rms_error": s.rms_error,
                "max_abs_error": s.max_abs_error,
                "max_abs_error_tail": s.max_abs_error_tail,
                "max_abs_torque": s.max_abs_torque,
            }),
        };
        joints.insert(joint.name.clone(), entry);
    }
    let stability = match &summary.stability {
        Some(s) => stability_json(s),
        None => Value::Null,
    };
    json!({
        "robot": robot,
        "scenario": scenario,
        "adaptive": adaptive,
        "duration": duration,
        "control_rate": control_rate,
        "steps": summary.steps,
        "wall_time_s": wall_time_s,
        "joints": joints,
        "stability": stability,
    })
}

/// The certificate's part of `summary.json`: the verdict first, then what it rests on.
fn stability_json(s: &vdc_dynamics::StabilityReport) -> Value {
    let outside = s
        .first_parameter_outside
        .as_ref()
        .map(|p| json!({"name": p.name, "value": p.value, "lower": p.lower, "upper": p.upper}));
    json!({
        "holds": s.holds,
        "verdict": s.verdict(),
        "nu_initial": s.nu_initial,
        "nu_final": s.nu_final,
        "nu_max": s.nu_max,
        "worst_subsystem": s.worst_subsystem,
        "worst_residual": s.worst_residual,
        "worst_residual_time": s.worst_residual_time,
        "residual_tolerance": s.residual_tolerance,
        "residual_tolerance_rule": format!(
            "{} × max_bound_change (the largest change of a subsystem's bound across one control period of {} s, from just after an update to just before the next, relative to max_gross_power)",
            vdc_dynamics::power::RESIDUAL_TOLERANCE_FACTOR,
            s.control_period
        ),
        "max_bound_change": s.max_bound_change,
        "hold_energy": s.hold_energy,
        "adaptation_hold_energy": s.adaptation_hold_energy,
        "integrator_energy": s.integrator_energy,
        "base_estimate_energy": s.base_estimate_energy,
        "control_period": s.control_period,
        "max_gross_power": s.max_gross_power,
        "theta_in_bounds": s.theta_in_bounds,
        "first_parameter_outside": outside,
        "parameters_outside": s.parameters_outside,
        "gains_positive": s.gains_positive,
        "first_gain_not_positive": s.first_gain_not_positive,
        "boundary_closed": s.boundary_closed,
        "boundary_mismatch": s.boundary_mismatch,
        "max_kinetic_error_energy": s.max_kinetic_error_energy,
        "max_step_increase": s.max_step_increase,
        "max_step_increase_absolute": s.max_step_increase_absolute,
        "cumulative_increase": s.cumulative_increase,
        "cumulative_increase_absolute": s.cumulative_increase_absolute,
        "steps": s.steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples a series keeps when steps 0, stride, 2·stride, … of `steps` are recorded.
    fn kept(steps: usize, stride: usize) -> usize {
        (0..steps).step_by(stride).count()
    }

    #[test]
    fn plot_samples_are_bounded_per_series_and_in_all() {
        // Small robots keep every step up to 20 000, then every other one.
        assert_eq!(plot_stride(1_001, 6, 2, 0), 1);
        assert_eq!(plot_stride(20_001, 6, 2, 0), 2);
        for (joints, extra) in [(1, 0), (6, 18), (1_000, 0), (20_000, 9), (1_000_000, 0)] {
            for steps in [1, 1_001, 100_001, 10_000_001] {
                let stride = plot_stride(steps, joints, 1, extra);
                let samples = kept(steps, stride);
                let numbers = samples * (1 + 5 * joints + 4 + extra);
                assert!(
                    samples <= MAX_PLOT_SAMPLES,
                    "{joints} joints, {steps} steps"
                );
                assert!(
                    numbers <= MAX_PLOT_NUMBERS || samples <= 2,
                    "{joints} joints, {steps} steps: {numbers} numbers"
                );
                // Never coarser than needed: half the allowed samples at least (or every step).
                let allowed =
                    (MAX_PLOT_NUMBERS / (5 + 5 * joints + extra)).clamp(2, MAX_PLOT_SAMPLES);
                assert!(
                    samples >= steps.min(allowed / 2),
                    "{joints} joints, {steps} steps"
                );
            }
        }
        // The 20 000-joint chain of the documentation: 167 samples per series.
        assert_eq!(kept(100_001, plot_stride(100_001, 20_000, 1, 0)), 167);
    }

    #[test]
    fn a_full_disk_is_reported_by_the_csv_writer() {
        let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
            return;
        };
        let mut csv = CsvWriter::start(BufWriter::with_capacity(64, full), 2);
        let mut first_error = None;
        for k in 0..10 * CSV_BATCH_ROWS {
            csv.row().extend_from_slice(&[k as f64, 0.5]);
            if let Err(e) = csv.end_row() {
                first_error = Some(e);
                break;
            }
        }
        let error = match first_error {
            Some(e) => e,
            None => csv.finish().unwrap_err(),
        };
        assert_eq!(error.kind(), std::io::ErrorKind::StorageFull, "{error}");
    }
}
