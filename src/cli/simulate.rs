//! `vdc simulate SCENARIO.toml --out DIR`: runs the closed loop a scenario describes and writes
//! `trajectory.csv`, `summary.json` and the figures into DIR, through a temporary folder (see
//! [`crate::report::folder`]) so that a failed run never mixes its output with earlier results.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use vdc_dynamics::{Plant, SimulationSummary, VdcController, simulate};

use crate::error::CliError;
use crate::report::folder::ResultsFolder;
use crate::report::run::{RunRecorder, check_figures, joint_tasks, summary_json};
use crate::scenario::Scenario;

/// Arguments of `vdc simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Folder for the outputs: written into a temporary folder beside it and moved into place when the
    /// run ends; an existing folder is replaced only if an earlier run wrote it.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace `--out` even if it holds files this program did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
    /// Run with the estimates frozen at their initial values (non-adaptive VDC), whatever the scenario says.
    #[arg(long)]
    pub non_adaptive: bool,
    /// Skip the figures (CSV and summary only).
    #[arg(long)]
    pub no_plots: bool,
    /// Skip the stability certificate (saves one forward and one inverse dynamics per control step).
    #[arg(long)]
    pub no_certificate: bool,
}

/// Runs the scenario and writes the outputs; prints a short summary on stdout.
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let mut scenario = Scenario::load(&args.scenario)?;
    if args.non_adaptive {
        scenario.controller.adaptive = false;
    }
    scenario.simulation.certify = !args.no_certificate;
    let model = scenario.plant.model().clone();
    for w in model.warnings() {
        eprintln!("warning: {}", crate::error::one_line(&w.to_string()));
    }
    for w in &scenario.warnings {
        eprintln!("warning: {w}");
    }
    let adaptive = scenario.controller.adaptive;
    let (mut controller, mut plant) = scenario.closed_loop()?;
    for (joint, armature) in &scenario.armature_floors {
        eprintln!(
            "note: {}: joint '{joint}' moves no inertia at the initial configuration: given an armature of {armature:.3e} (plant and controller model)",
            scenario.file.display()
        );
    }
    warn_about_velocity_loop(&scenario)?;
    if !args.no_plots {
        check_figures(&model)?;
    }
    let folder = ResultsFolder::prepare(&args.out, args.force)?;
    let recorded = record_run(
        args,
        folder.staging(),
        &scenario,
        &model,
        adaptive,
        &mut plant,
        &mut controller,
    );
    let recorded = match recorded {
        Ok(outcome) => outcome,
        Err(e) => return Err(folder.fail(e)),
    };
    folder.commit()?;
    print_outcome(args, &scenario, &model, &recorded).map_err(CliError::Write)
}

/// What a recorded run hands back for the printed outcome.
struct Recorded {
    summary: SimulationSummary,
    /// The figure stems written.
    figures: Vec<String>,
    /// Wall time of the run, s.
    wall_time: f64,
    /// `summary.json`'s `"tasks"` object, for a run with tasks in space.
    tasks: Option<serde_json::Value>,
    /// The task driving each joint (model order; `None`: the joint's own trajectory).
    joint_tasks: Vec<Option<String>>,
}

/// Warns before a run that the sampled velocity loop cannot hold (see `vdc_dynamics::gains`).
fn warn_about_velocity_loop(scenario: &Scenario) -> Result<(), CliError> {
    let loop_check = vdc_dynamics::gains::check_velocity_loop(
        &scenario.plant,
        &scenario.controller,
        &scenario.initial_q,
    )?;
    let loop_margin = loop_check.rate / scenario.simulation.control_rate;
    if loop_margin > 1.0 {
        eprintln!(
            "warning: {}: the velocity feedback (k_body, k_joint) acts at {:.0} 1/s at the initial configuration, {loop_margin:.2} times the control rate (the sampled loop diverges above 2): {}",
            scenario.file.display(),
            loop_check.rate,
            loop_check.advice(
                &scenario.plant,
                &scenario.controller,
                scenario.simulation.control_rate
            )
        );
    }
    Ok(())
}

/// The run's few lines on stdout: steps and wall time, the largest tracking error, each task's tail
/// errors, the figures, and the stability verdict last (the one line a reader looks for). Written, not
/// printed, so that a reader that stops early (`| head`) ends the output quietly.
fn print_outcome(
    args: &SimulateArgs,
    scenario: &Scenario,
    model: &vdc_graph::Model,
    recorded: &Recorded,
) -> std::io::Result<()> {
    let (summary, figures, wall_time) = (&recorded.summary, &recorded.figures, recorded.wall_time);
    let adaptive = scenario.controller.adaptive;
    // Joints a task drives have no joint target: their tracking is the task's line below.
    let worst = summary
        .joints
        .iter()
        .zip(model.joints())
        .zip(&recorded.joint_tasks)
        .filter(|(_, task)| task.is_none())
        .map(|(pair, _)| pair)
        .max_by(|a, b| a.0.max_abs_error_tail.total_cmp(&b.0.max_abs_error_tail));
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    writeln!(
        out,
        "{}: {} steps in {:.3} s wall ({}), outputs in {}",
        scenario.name,
        summary.steps,
        wall_time,
        if adaptive { "adaptive" } else { "non-adaptive" },
        args.out.display()
    )?;
    if let Some((stats, joint)) = worst {
        writeln!(
            out,
            "largest tracking error over the second half: {:.3e} ({})",
            stats.max_abs_error_tail, joint.name
        )?;
    }
    let tasks = recorded.tasks.as_ref().and_then(|t| t.as_object());
    for (name, t) in tasks.into_iter().flatten() {
        let number = |key: &str| t[key].as_f64().unwrap_or(f64::NAN);
        writeln!(
            out,
            "task {name}: over the second half within {:.3e} m and {:.3e} rad; smallest manipulability {:.3e}",
            number("max_position_error_tail_m"),
            number("max_orientation_error_tail_rad"),
            number("min_manipulability")
        )?;
    }
    if !figures.is_empty() {
        writeln!(out, "figures: {}", figures.join(", "))?;
    }
    if let Some(base) = &summary.base {
        writeln!(
            out,
            "base ({}): drifted up to {:.3e} m, turned up to {:.3e} rad; momentum ({}) relative drift {:.3e}",
            scenario.base.mode.name(),
            base.max_position_drift,
            base.max_attitude_change,
            base.balance(),
            base.relative_drift()
        )?;
        if let Some(t) = &base.tracking {
            writeln!(
                out,
                "base pose error over the second half: {:.3e} m, {:.3e} rad",
                t.max_position_error_tail, t.max_orientation_error_tail
            )?;
        }
    }
    // The verdict last: the one line a reader looks for.
    if let Some(s) = &summary.stability {
        writeln!(
            out,
            "stability: nu {:.6} -> {:.6} J; {}",
            s.nu_initial,
            s.nu_final,
            s.verdict()
        )?;
    }
    out.flush()
}

/// Runs the closed loop, writing `trajectory.csv`, the figures and `summary.json` into `dir`; returns the
/// summary, the figure stems, the wall time and the tasks' statistics. Every write error names its file.
fn record_run(
    args: &SimulateArgs,
    dir: &Path,
    scenario: &Scenario,
    model: &vdc_graph::Model,
    adaptive: bool,
    plant: &mut Plant,
    controller: &mut VdcController,
) -> Result<Recorded, CliError> {
    let periods = scenario.simulation.periods();
    let tasks = controller
        .tasks()
        .iter()
        .map(|t| t.name().to_string())
        .collect();
    let mut recorder =
        RunRecorder::for_run(dir, model, periods, scenario.base.is_floating(), tasks)?;
    if args.no_plots {
        recorder = recorder.without_figures();
    }
    let progress = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(periods as u64 + 1);
        bar.set_style(
            ProgressStyle::with_template("{spinner} simulating [{bar:40}] {pos}/{len} steps {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar
    } else {
        ProgressBar::hidden()
    };
    let mut record_error = None;
    let started = Instant::now();
    let summary = simulate(plant, controller, &scenario.simulation, &mut |record| {
        if record_error.is_none()
            && let Err(e) = recorder.record(record)
        {
            record_error = Some(e);
        }
        if record.step % 256 == 0 {
            progress.set_position(record.step as u64);
        }
    })?;
    let wall_time = started.elapsed().as_secs_f64();
    progress.finish_and_clear();
    if let Some(source) = record_error {
        return Err(CliError::Output {
            path: dir.join("trajectory.csv").display().to_string(),
            source,
        });
    }
    let figures = if args.no_plots {
        Vec::new()
    } else {
        recorder.finish(controller)?
    };
    if args.no_plots {
        recorder.flush().map_err(|source| CliError::Output {
            path: dir.join("trajectory.csv").display().to_string(),
            source,
        })?;
    }
    let joint_tasks = joint_tasks(model, controller);
    let mut doc = summary_json(
        model,
        &scenario.name,
        &scenario.simulation,
        adaptive,
        &summary,
        &joint_tasks,
        wall_time,
    );
    if let Some(base) = &summary.base {
        doc["base"] = crate::report::base::base_json(scenario.base.mode.name(), base, controller);
    }
    let tasks = recorder.tasks_json();
    if let Some(tasks) = &tasks {
        doc["tasks"] = tasks.clone();
    }
    let summary_path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&doc).map_err(|e| CliError::Output {
        path: summary_path.display().to_string(),
        source: std::io::Error::other(e),
    })?;
    std::fs::write(&summary_path, text + "\n").map_err(|source| CliError::Output {
        path: summary_path.display().to_string(),
        source,
    })?;
    Ok(Recorded {
        summary,
        figures,
        wall_time,
        tasks,
        joint_tasks,
    })
}
