//! Criterion benchmarks of desired-trajectory evaluation: position, velocity and acceleration of a
//! formula in one pass over its compiled program, for the paper's sinusoid, a 300-term Fourier series
//! and a product of 250 cosines (cost per term should stay flat as the formula grows).
//!
//! `cargo bench --bench trajectory`.

// The group functions `criterion_group!` generates carry no documentation.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use vdc::prelude::{ExpressionTrajectory, JointTrajectory};

fn formulas() -> Vec<(&'static str, usize, String)> {
    let fourier = (1..=300)
        .map(|k| format!("0.01/{k}*sin({k}*t)"))
        .collect::<Vec<_>>()
        .join(" + ");
    let product = (1..=250)
        .map(|k| format!("cos({}*t)", 0.001 * k as f64))
        .collect::<Vec<_>>()
        .join("*");
    vec![
        ("paper", 1, "3*pi/8 - pi/8*sin(pi*t/5 - pi/2)".to_owned()),
        ("fourier300", 300, fourier),
        ("cosines250", 250, format!("0.1*{product}")),
    ]
}

fn evaluation(c: &mut Criterion) {
    let mut group = c.benchmark_group("trajectory");
    group.sample_size(30);
    group.warm_up_time(std::time::Duration::from_millis(300));
    group.measurement_time(std::time::Duration::from_millis(800));
    for (label, terms, text) in formulas() {
        let trajectory = ExpressionTrajectory::parse(&text).expect("the formulas are well formed");
        group.throughput(Throughput::Elements(terms as u64));
        let mut t = 0.0;
        group.bench_function(BenchmarkId::new("evaluate", label), |b| {
            b.iter(|| {
                t += 1e-3;
                black_box(trajectory.evaluate(black_box(t)))
            })
        });
        group.bench_function(BenchmarkId::new("parse", label), |b| {
            b.iter(|| black_box(ExpressionTrajectory::parse(black_box(&text))))
        });
    }
    group.finish();
}

criterion_group!(benches, evaluation);
criterion_main!(benches);
