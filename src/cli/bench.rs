//! `vdc bench ROBOT.urdf [--json] [--seconds S] [--seed N] [--stages]`: how long the real-time operations
//! of [`crate::bench`] take on this machine, the largest control rate it sustains, and with `--stages` the
//! adaptive control step split into its stages.

use std::io::Write as _;
use std::path::PathBuf;

use clap::Args;
use serde_json::Value;

use crate::bench::{Operation, Stages, Timing, Workload, max_control_rate_hz, measure};
use crate::cli::load_model;
use crate::error::CliError;

/// Arguments of `vdc bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// The robot's URDF file.
    pub robot: PathBuf,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Measuring time per operation, in seconds.
    #[arg(long, default_value_t = 0.5, value_name = "S")]
    pub seconds: f64,
    /// Seed of the random states.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub seed: u64,
    /// Also time the control step's stages alone and split the adaptive step into them.
    #[arg(long)]
    pub stages: bool,
}

/// A JSON number with one decimal (ns resolution is plenty).
fn json_number(x: f64) -> String {
    let rounded = (x * 10.0).round() / 10.0;
    if rounded.is_finite() {
        format!("{rounded:.1}")
    } else {
        "null".to_string()
    }
}

/// Runs `vdc bench`.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 3600.0) {
        return Err(CliError::BadOption {
            option: "--seconds",
            value: args.seconds.to_string(),
            message: "must be a positive number of seconds, at most 3600".to_string(),
        });
    }
    let model = load_model(&args.robot)?;
    let mut workload = Workload::new(model, args.seed)?;
    let mut timings = Vec::new();
    let stage_operations: &[Operation] = if args.stages { &Operation::STAGES } else { &[] };
    for &op in Operation::ALL.iter().chain(stage_operations) {
        timings.push((op, measure(&mut workload, op, args.seconds)?));
    }
    let timing = |wanted: Operation| -> Timing {
        timings
            .iter()
            .find(|(op, _)| *op == wanted)
            .map(|(_, t)| *t)
            .expect("every operation asked for is measured")
    };
    let adaptive = timing(Operation::ControlStepAdaptive);
    let rate = max_control_rate_hz(adaptive.p90_ns).floor();
    let stages = args.stages.then(|| {
        Stages::from_medians(
            adaptive.median_ns,
            timing(Operation::ControlStepFixed).median_ns,
            Operation::STAGES.map(|op| timing(op).median_ns),
        )
    });
    let report = Report {
        workload: &workload,
        args,
        timings: &timings,
        adaptive,
        rate,
        stages,
    };
    let text = if args.json {
        report.json()
    } else {
        report.table()
    };
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .map_err(CliError::Write)
}

/// What one `vdc bench` measured, to print.
struct Report<'a> {
    workload: &'a Workload,
    args: &'a BenchArgs,
    timings: &'a [(Operation, Timing)],
    adaptive: Timing,
    rate: f64,
    stages: Option<Stages>,
}

impl Report<'_> {
    /// One JSON document, written by hand to keep the keys in the documented order.
    fn json(&self) -> String {
        let Report {
            workload,
            timings,
            rate,
            stages,
            ..
        } = self;
        let results: Vec<String> = timings
            .iter()
            .map(|(op, t)| {
                format!(
                    "\"{}\":{{\"median_ns\":{},\"p10_ns\":{},\"p90_ns\":{}}}",
                    op.key(),
                    json_number(t.median_ns),
                    json_number(t.p10_ns),
                    json_number(t.p90_ns)
                )
            })
            .collect();
        let stages = stages.map_or(String::new(), |stages| {
            let entries: Vec<String> = (stages.entries().iter())
                .map(|(key, ns)| format!("\"{key}\":{}", json_number(*ns)))
                .collect();
            format!(",\"adaptive_step_stages_ns\":{{{}}}", entries.join(","))
        });
        format!(
            "{{\"robot\":{},\"dof\":{},\"results\":{{{}}},\"max_control_rate_hz\":{}{}}}\n",
            Value::String(workload.name().to_string()),
            workload.dof(),
            results.join(","),
            json_number(*rate),
            stages
        )
    }

    /// The table for a terminal.
    fn table(&self) -> String {
        let Report {
            workload,
            args,
            timings,
            adaptive,
            rate,
            stages,
        } = self;
        let mut text = format!(
            "{}: {} joints, {} random states (seed {}), {} s per operation\n\n{:<24}{:>12}{:>12}{:>12}\n",
            workload.name(),
            workload.dof(),
            workload.states(),
            args.seed,
            args.seconds,
            "operation",
            "median ns",
            "p10 ns",
            "p90 ns"
        );
        for (op, t) in timings.iter() {
            text.push_str(&format!(
                "{:<24}{:>12.1}{:>12.1}{:>12.1}\n",
                op.key(),
                t.median_ns,
                t.p10_ns,
                t.p90_ns
            ));
        }
        text.push_str(&format!(
            "\nlargest control rate with a 50 % margin: {rate:.0} Hz (the adaptive step's p90 is half the period)\n"
        ));
        if let Some(stages) = stages {
            text.push_str(&format!(
                "\nthe adaptive step ({:.1} ns) by stage:\n",
                adaptive.median_ns
            ));
            for (key, ns) in stages.entries() {
                let share = 100.0 * ns / adaptive.median_ns;
                text.push_str(&format!("  {key:<26}{ns:>10.1} ns{share:>7.1} %\n"));
            }
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_one_decimal() {
        assert_eq!(json_number(12.345), "12.3");
        assert_eq!(json_number(f64::NAN), "null");
    }
}
