//! FK and FK+Jacobian on AMIGO's whole-body chain (3 base + 1 torso + 7 arm = 11 DoF).
//!
//! Run with `cargo bench -p basepose --bench kinematics`; BENCHMARKS.md records the figures.
#![allow(missing_docs)] // criterion_group! defines an undocumented function

use std::hint::black_box;

use basepose::BaseBox;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Matrix6xX;
use rand::rngs::SmallRng;
use rand::SeedableRng;

/// The integration tests' helpers (the shipped models, the seeded reachable tasks).
#[path = "../crates/basepose/tests/common/mod.rs"]
mod common;

fn kinematics(c: &mut Criterion) {
    let robot = common::amigo();
    let q = robot
        .random_configuration(&mut SmallRng::seed_from_u64(1), &BaseBox::default())
        .unwrap();
    let q = q.as_slice();
    let mut jacobian = Matrix6xX::zeros(robot.dof());

    let mut group = c.benchmark_group("amigo_11dof");
    group.bench_function("fk", |b| b.iter(|| robot.fk_unchecked(black_box(q))));
    group.bench_function("fk_jacobian", |b| {
        b.iter(|| robot.fk_jacobian_into(black_box(q), black_box(&mut jacobian)))
    });
    group.bench_function("fk_checked_isometry", |b| {
        b.iter(|| robot.fk(black_box(q)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
