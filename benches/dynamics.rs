//! Criterion benchmarks of the real-time operations (`vdc bench`'s six) on the paper's robot, a 7-joint
//! arm, a humanoid, and synthetic chains of 3…240 joints and trees of 2×3…16×15.
//!
//! `cargo bench --bench dynamics` runs them all; `cargo bench --bench dynamics -- chain` only the chains.

// The group functions `criterion_group!` generates carry no documentation.
#![allow(missing_docs)]

mod common;

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use vdc::bench::{Operation, Workload};
use vdc::graph::Model;

fn bench_models(c: &mut Criterion, group_name: &str, models: Vec<(String, Model)>) {
    let mut group = c.benchmark_group(group_name);
    group.sample_size(30);
    group.warm_up_time(std::time::Duration::from_millis(300));
    group.measurement_time(std::time::Duration::from_millis(800));
    for (label, model) in models {
        let dof = model.dof();
        let mut workload = Workload::new(model, 1).expect("workload");
        group.throughput(Throughput::Elements(dof as u64));
        for op in Operation::ALL {
            let mut k = 0usize;
            group.bench_function(BenchmarkId::new(op.key(), &label), |b| {
                b.iter(|| {
                    k = k.wrapping_add(1);
                    black_box(workload.run(op, k).expect("operation"))
                })
            });
        }
    }
    group.finish();
}

fn robots(c: &mut Criterion) {
    bench_models(
        c,
        "robots",
        vec![
            ("dual_arm_3link".to_string(), common::paper_robot()),
            ("arm7".to_string(), common::arm7()),
            ("humanoid".to_string(), common::humanoid()),
        ],
    );
}

fn chains(c: &mut Criterion) {
    let models = common::CHAINS
        .iter()
        .map(|&n| (format!("{n}"), common::chain(n)))
        .collect();
    bench_models(c, "chain", models);
}

fn trees(c: &mut Criterion) {
    let models = common::TREES
        .iter()
        .map(|&(a, j)| (format!("{a}x{j}"), common::tree(a, j)))
        .collect();
    bench_models(c, "tree", models);
}

criterion_group!(benches, robots, chains, trees);
criterion_main!(benches);
