//! `vdc-fuzz [--cases N] [--seed S]`: runs the fuzz harness and prints its figures; exits 1 on a finding.
//!
//! The bounded run of the tests uses few cases; a release is checked with a long run, e.g.
//! `cargo run --release -p vdc-fuzz -- --cases 1000000 --seed 1`.

use std::process::ExitCode;

fn main() -> ExitCode {
    let mut cases = 100_000u64;
    let mut seed = 1u64;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let value = args.next().and_then(|v| v.parse::<u64>().ok());
        match (arg.as_str(), value) {
            ("--cases", Some(v)) => cases = v,
            ("--seed", Some(v)) => seed = v,
            _ => {
                eprintln!("error: usage: vdc-fuzz [--cases N] [--seed S]");
                return ExitCode::from(2);
            }
        }
    }
    let report = vdc_fuzz::run(seed, cases, |r| {
        eprintln!(
            "{} cases, {} findings, {:.0} s",
            r.total(),
            r.findings.len(),
            r.elapsed_s
        );
    });
    for (k, target) in vdc_fuzz::Target::ALL.iter().enumerate() {
        println!(
            "{:<10} {:>9} cases, {:>9} clean one-line errors",
            target.name(),
            report.cases[k],
            report.errors[k]
        );
    }
    println!(
        "corpus {} files; total {} inputs in {:.1} s; slowest case {:.3} s; findings {}",
        report.corpus,
        report.total(),
        report.elapsed_s,
        report.slowest_case_s,
        report.findings.len()
    );
    for f in report.findings.iter().take(50) {
        println!(
            "finding: {} case {} (seed {seed}): {}",
            f.target, f.case, f.problem
        );
    }
    if report.findings.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
