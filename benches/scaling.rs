//! How the cost of each real-time operation grows with the number of joints: chains of 3…240 joints and
//! trees of 2×3…16×15, timed like `vdc bench` (medians over seeded random states).
//!
//! `cargo bench --bench scaling` prints the table, the per-joint cost of the 240-joint chain relative to
//! the 30-joint chain, writes the plot `docs/perf/scaling.png`, and leaves the generated URDFs (with a
//! 7-joint arm) in `target/bench-robots/` so that other tools can time the very same robots.
//! `VDC_SCALING_SECONDS` sets the measuring time per operation (default 0.3 s). Run by `cargo test`
//! (without `--bench`), it only checks that every operation runs.

mod common;

use std::path::PathBuf;

use vdc::bench::{Operation, Workload, measure};
use vdc::report::plot::{Chart, FigureOptions, Series, write_figure_with};

fn main() {
    let benchmarking = std::env::args().any(|a| a == "--bench");
    if !benchmarking {
        for model in [common::chain(30), common::tree(2, 3), common::arm7()] {
            let mut workload = Workload::new(model, 1).expect("workload");
            for op in Operation::ALL {
                workload.run(op, 0).expect("operation");
            }
        }
        return;
    }
    let seconds: f64 = std::env::var("VDC_SCALING_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.3);

    let robots_dir = common::root().join("target/bench-robots");
    std::fs::create_dir_all(&robots_dir).expect("target/bench-robots");
    let mut files = vec![("panda_arm7".to_string(), common::arm7_urdf())];
    for n in common::CHAINS {
        files.push((format!("chain_{n}"), common::chain_urdf(n)));
    }
    for (a, j) in common::TREES {
        files.push((format!("tree_{a}x{j}"), common::tree_urdf(a, j)));
    }
    for (name, text) in &files {
        std::fs::write(robots_dir.join(format!("{name}.urdf")), text).expect("URDF");
    }

    // medians[kind][op] = (joints, ns) per robot.
    let mut medians: Vec<Vec<Vec<(f64, f64)>>> = vec![vec![Vec::new(); Operation::ALL.len()]; 2];
    println!(
        "{:<14}{:>7}  {:<24}{:>12}{:>14}",
        "robot", "joints", "operation", "median ns", "ns per joint"
    );
    let chains = common::CHAINS.iter().map(|&n| (0, common::chain(n)));
    let trees = common::TREES.iter().map(|&(a, j)| (1, common::tree(a, j)));
    for (kind, model) in chains.chain(trees) {
        let name = model.name().to_string();
        let mut workload = Workload::new(model, 1).expect("workload");
        let n = workload.dof() as f64;
        for (o, op) in Operation::ALL.into_iter().enumerate() {
            let t = measure(&mut workload, op, seconds).expect("measurement");
            println!(
                "{name:<14}{:>7}  {:<24}{:>12.0}{:>14.1}",
                n,
                op.key(),
                t.median_ns,
                t.median_ns / n
            );
            medians[kind][o].push((n, t.median_ns));
        }
    }
    println!("\nper-joint cost, 240-joint chain / 30-joint chain:");
    for (o, op) in Operation::ALL.into_iter().enumerate() {
        let per_joint = |joints: f64| {
            medians[0][o]
                .iter()
                .find(|(n, _)| *n == joints)
                .map(|(n, t)| t / n)
                .expect("chain measured")
        };
        println!(
            "  {:<24}{:.3}",
            op.key(),
            per_joint(240.0) / per_joint(30.0)
        );
    }

    // The plot: microseconds per call against joints, one panel per group of operations.
    let out: PathBuf = std::env::var_os("VDC_SCALING_OUT")
        .map(PathBuf::from)
        .unwrap_or_else(|| common::root().join("docs/perf"));
    let split = |points: &[(f64, f64)]| -> (Vec<f64>, Vec<f64>) {
        points.iter().map(|&(n, t)| (n, t * 1e-3)).unzip()
    };
    let series: Vec<Vec<(Vec<f64>, Vec<f64>)>> = (0..2)
        .map(|kind| (0..5).map(|o| split(&medians[kind][o])).collect())
        .collect();
    let labels: Vec<[String; 2]> = Operation::ALL
        .iter()
        .map(|op| {
            [
                format!("{} (chain)", op.key()),
                format!("{} (tree)", op.key()),
            ]
        })
        .collect();
    let panels = [
        ("inverse and forward dynamics", vec![0, 1]),
        ("one control step", vec![2, 3]),
        (
            "one simulator control period (control + 2 RK4 steps)",
            vec![4],
        ),
    ];
    let charts: Vec<Chart<'_>> = panels
        .iter()
        .map(|(title, ops)| {
            let mut s = Vec::new();
            for &o in ops {
                s.push(Series::solid(
                    &labels[o][0],
                    &series[0][o].0,
                    &series[0][o].1,
                ));
                s.push(Series::dashed(
                    &labels[o][1],
                    &series[1][o].0,
                    &series[1][o].1,
                ));
            }
            Chart::new(title, "joints", "µs per call (median)", s)
        })
        .collect();
    let options = FigureOptions {
        width: 1000,
        panel_height: 360,
    };
    write_figure_with(&out, "scaling", &charts, &options).expect("scaling figure");
    // The README shows the PNG; the vector copy is not kept.
    let _ = std::fs::remove_file(out.join("scaling.svg"));
    println!("\nplot: {}", out.join("scaling.png").display());
}
