//! FK and FK+Jacobian on AMIGO's whole-body chain (3 base + 1 torso + 7 arm = 11 DoF), and the
//! same two on the same chain with the `k` crate (openrr/k), in the same run, as the baseline.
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

/// `k`'s serial chain from the world to `tip` of `robot.to_urdf()` (the base as two prismatic
/// joints and a revolute one, then the arm), checked to agree with basepose's FK at `q`.
fn k_chain(robot: &basepose::Robot, tip: &str, q: &[f64]) -> k::SerialChain<f64> {
    let path = std::env::temp_dir().join(format!("basepose-bench-{}.urdf", std::process::id()));
    std::fs::write(&path, robot.to_urdf()).expect("the temporary URDF is written");
    let chain = k::Chain::<f64>::from_urdf_file(&path).expect("k reads basepose's URDF");
    let _ = std::fs::remove_file(&path);
    let end = chain.find_link(tip).expect("the tip is in the URDF");
    let arm = k::SerialChain::from_end(end);
    assert_eq!(arm.dof(), robot.dof(), "k's chain has basepose's joints");
    arm.set_joint_positions_unchecked(q);
    let theirs = arm.end_transform();
    let ours = robot.fk(q).expect("a valid q");
    // The two crates use different nalgebra versions: compare numbers, not types.
    let rotation = theirs.rotation.to_rotation_matrix();
    for i in 0..3 {
        assert!((theirs.translation.vector[i] - ours.translation[i]).abs() < 1e-12);
        for j in 0..3 {
            assert!((rotation[(i, j)] - ours.rotation[(i, j)]).abs() < 1e-12);
        }
    }
    arm
}

fn kinematics(c: &mut Criterion) {
    let robot = common::amigo();
    let q = robot
        .random_configuration(&mut SmallRng::seed_from_u64(1), &BaseBox::default())
        .unwrap();
    let q = q.as_slice();
    let mut jacobian = Matrix6xX::zeros(robot.dof());
    let arm = k_chain(&robot, "amigo/grippoint_left", q);

    let mut group = c.benchmark_group("amigo_11dof");
    group.bench_function("fk", |b| b.iter(|| robot.fk_unchecked(black_box(q))));
    group.bench_function("fk_jacobian", |b| {
        b.iter(|| robot.fk_jacobian_into(black_box(q), black_box(&mut jacobian)))
    });
    group.bench_function("fk_checked_isometry", |b| {
        b.iter(|| robot.fk(black_box(q)).unwrap())
    });
    group.bench_function("k_fk", |b| {
        b.iter(|| {
            arm.set_joint_positions_unchecked(black_box(q));
            arm.end_transform()
        })
    });
    group.bench_function("k_fk_jacobian", |b| {
        b.iter(|| {
            arm.set_joint_positions_unchecked(black_box(q));
            k::jacobian(&arm)
        })
    });
    group.finish();
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
