//! The `vdc` command line: one subcommand per module, each with its clap arguments and a `run` function.
//!
//! [`Command`] lists the subcommands; a new one adds a variant, an arm in [`Command::run`] and a module.
//! Every failure is a [`CliError`] whose message fits on one line; [`main`] prints it as
//! `error: <message>` on stderr and exits with status 2, as it does for a usage error.

pub mod bench;
pub mod dynamics;
pub mod floating_base;
pub mod inspect;
pub mod json_lines;
pub mod kinematics;
pub mod simulate;

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use vdc_graph::Model;

use crate::error::{CliError, one_line};

/// Exit status of every failure: bad input, bad usage, unreadable files.
pub const FAILURE_STATUS: u8 = 2;

/// Virtual Decomposition Control for multi-arm robots described by URDF.
#[derive(Debug, Parser)]
#[command(name = "vdc", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Show the virtual decomposition of a robot: objects, joints, cuts, arms and every U-matrix.
    Inspect(inspect::InspectArgs),
    /// Inverse or forward dynamics of a robot for states read as JSON Lines.
    Dynamics(dynamics::DynamicsArgs),
    /// Link placements, frame Jacobians and the mass centre for configurations read as JSON Lines.
    Kinematics(kinematics::KinematicsArgs),
    /// Run a closed-loop VDC simulation described by a scenario file and write its results.
    Simulate(simulate::SimulateArgs),
    /// Time inverse and forward dynamics, the control step and the simulator period on random states.
    Bench(bench::BenchArgs),
}

impl Command {
    /// Runs the subcommand, writing its results to stdout and warnings to stderr.
    pub fn run(self) -> Result<(), CliError> {
        match self {
            Command::Inspect(args) => inspect::run(&args),
            Command::Dynamics(args) => dynamics::run(&args),
            Command::Kinematics(args) => kinematics::run(&args),
            Command::Simulate(args) => simulate::run(&args),
            Command::Bench(args) => bench::run(&args),
        }
    }
}

/// Parses the command line, runs the command and turns the outcome into an exit status.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(&e),
    };
    match cli.command.run() {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stops early (`vdc ... | head`) is not a failure.
        Err(CliError::Write(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e.to_string()));
            ExitCode::from(FAILURE_STATUS)
        }
    }
}

/// Help and version go to stdout with status 0 (2 if they cannot be written); a usage error becomes one line on stderr, status 2.
fn usage_error(e: &clap::Error) -> ExitCode {
    if !e.use_stderr() {
        // `vdc --help > /dev/full` must not report success for text that was never written.
        let printed = e.print().and_then(|()| std::io::stdout().lock().flush());
        return match printed {
            Ok(()) => ExitCode::SUCCESS,
            Err(io) if io.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
            Err(io) => {
                eprintln!("error: cannot write the help text to the standard output: {io}");
                ExitCode::from(FAILURE_STATUS)
            }
        };
    }
    let text = e.to_string();
    let mut parts: Vec<&str> = text
        .lines()
        .take_while(|l| !l.starts_with("Usage:"))
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    if let Some(first) = parts.first_mut() {
        *first = first.strip_prefix("error:").unwrap_or(first).trim_start();
    }
    let mut message = String::new();
    for part in parts {
        if !message.is_empty() {
            message.push_str(if part.starts_with("tip:") { "; " } else { " " });
        }
        message.push_str(part);
    }
    eprintln!("error: {} (see 'vdc --help')", one_line(&message));
    ExitCode::from(FAILURE_STATUS)
}

/// Loads a URDF and reports its warnings on stderr, one `warning: ...` line each.
pub fn load_model(path: &Path) -> Result<Model, CliError> {
    let model = Model::from_urdf_file(path)?;
    let stderr = std::io::stderr();
    let mut err = stderr.lock();
    for w in model.warnings() {
        let _ = writeln!(err, "warning: {}", one_line(&w.to_string()));
    }
    Ok(model)
}

/// Extra help when a name is not a movable joint: it may be a fixed joint or a link.
pub(crate) fn joint_hint(model: &Model, name: &str) -> String {
    if model
        .frames()
        .iter()
        .any(|f| f.fixed_joint.as_deref() == Some(name))
    {
        format!(" ('{name}' is a fixed joint, which has no coordinate)")
    } else if model.frame_index(name).is_ok() {
        format!(" ('{name}' is a link)")
    } else {
        String::new()
    }
}

/// The position of a name in the model's joint order, or the error `make` builds from a hint.
pub(crate) fn find_joint<E>(
    model: &Model,
    name: &str,
    make: impl FnOnce(String) -> E,
) -> Result<usize, E> {
    model
        .joint_index(name)
        .map_err(|_| make(joint_hint(model, name)))
}
