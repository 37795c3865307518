//! The solver on AMIGO's 11-DoF whole-body chain: a typical grasp (6 rows and yaw free), the time
//! of one iteration, 100 iterations on an unreachable target, `solve_many` over 1 and 2 threads,
//! and the reproduction's table scene. Baselines in the same run: the grid and population
//! searches on the same grasp and scene (the methods the paper compares against), and a textbook
//! iteration (the same FK and Jacobian, nalgebra's SVD pseudo-inverse) beside one of ours.
//!
//! Run with `cargo bench -p basepose --bench solver`; BENCHMARKS.md records the figures.
#![allow(missing_docs)] // criterion_group! defines an undocumented function

use std::hint::black_box;
use std::path::PathBuf;

use basepose::{
    Frame, GridSearch, GridSearchOptions, PopulationSearch, PopulationSearchOptions, Solver, SolverOptions,
    Task, TaskAxis,
};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Matrix3, Matrix6xX, Vector3, Vector6};

/// The integration tests' helpers (the shipped models, the seeded reachable tasks).
#[path = "../crates/basepose/tests/common/mod.rs"]
mod common;

/// A can 1.5 m in front of the robot at table height, gripper level and pointing forward: out of
/// reach from the start (base at the origin, arm at mid-range).
fn typical_grasp() -> Task {
    Task::new(Frame {
        rotation: Matrix3::identity(),
        translation: Vector3::new(1.5, 0.0, 0.8),
    })
    .expect("a valid target")
}

/// A target 1.9 m up: above the arm's reach, though within the tip's height bounds (1.93 m, so
/// not refused before the first iteration), so a solve runs exactly `max_iterations` iterations.
fn unreachable() -> Task {
    Task::new(Frame {
        rotation: Matrix3::identity(),
        translation: Vector3::new(2.0, 0.0, 1.9),
    })
    .expect("a valid target")
}

fn solver(c: &mut Criterion) {
    let robot = common::amigo();
    let q0 = robot.mid_configuration();
    let q0 = q0.as_slice();
    let default = Solver::new(&robot, SolverOptions::default()).unwrap();
    let grasp = typical_grasp();
    let grasp_free_yaw = typical_grasp()
        .with_free(&[TaskAxis::Yaw], basepose::AxesFrame::World)
        .unwrap();
    assert!(default.solve(&grasp, q0).unwrap().converged);

    let mut group = c.benchmark_group("amigo_11dof");
    group.bench_function("solve_typical_grasp", |b| {
        b.iter(|| default.solve(black_box(&grasp), black_box(q0)))
    });
    group.bench_function("solve_typical_grasp_free_yaw", |b| {
        b.iter(|| default.solve(black_box(&grasp_free_yaw), black_box(q0)))
    });
    let fixed_budget = Solver::new(
        &robot,
        SolverOptions {
            max_iterations: 100,
            max_restarts: 0,
            ..SolverOptions::default()
        },
    )
    .unwrap();
    let far = unreachable();
    group.bench_function("100_iterations", |b| {
        b.iter(|| fixed_budget.solve(black_box(&far), black_box(q0)))
    });
    let grid = GridSearch::new(&robot, GridSearchOptions::default()).unwrap();
    assert!(grid.search(&grasp).unwrap().valid);
    group.bench_function("grid_search_typical_grasp", |b| {
        b.iter(|| grid.search(black_box(&grasp)))
    });
    let population = PopulationSearch::new(&robot, PopulationSearchOptions::default()).unwrap();
    group.bench_function("population_search_typical_grasp", |b| {
        b.iter(|| population.search(black_box(&grasp)))
    });
    group.finish();
}

/// `solve_many` over 1 and 2 threads: 1000 seeded random reachable targets (FK of random
/// configurations, base within the 1 m box), each from the base at the origin.
fn solve_many_scaling(c: &mut Criterion) {
    let robot = common::amigo();
    let tasks = common::reachable_tasks(&robot, 1000, 5);
    let starts = vec![robot.mid_configuration()];
    let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
    // The batch's iteration count (every restart's iterations included), to divide the batch
    // time by: the mean cost of an iteration over a realistic workload, per-solve set-up included.
    let solutions = solver.solve_many(&tasks, &starts, Some(1), None).unwrap();
    let iterations: usize = solutions.iter().map(|s| s.as_ref().unwrap().iterations).sum();
    let converged = solutions.iter().filter(|s| s.as_ref().unwrap().converged).count();
    eprintln!(
        "solve_many_1000_random_targets: {converged} of 1000 converged in {iterations} iterations in all"
    );
    let mut group = c.benchmark_group("solve_many_1000_random_targets");
    for threads in [1, 2] {
        group.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| {
                solver
                    .solve_many(black_box(&tasks), &starts, Some(threads), None)
                    .unwrap()
            })
        });
    }
    group.finish();
}

/// The reproduction's table scene (REPRODUCTION.md, III-A), from `benches/data` (written by
/// `tools/export_table_scene.py`): one solve from each of its 12 initial base poses.
fn table_scene(c: &mut Criterion) {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../benches/data");
    let scene: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data.join("table_scene.json")).unwrap()).unwrap();
    let robot = common::amigo();
    let margin = scene["safety_margin"].as_f64().unwrap();
    let costmap = basepose::Costmap::from_ros_map(data.join("table_scene.yaml"))
        .unwrap()
        .inflate_footprint(&robot.base_footprint().unwrap(), margin)
        .unwrap();
    let rows: Vec<Vec<f64>> = serde_json::from_value(scene["target"].clone()).unwrap();
    let target = Frame {
        rotation: Matrix3::from_fn(|i, j| rows[i][j]),
        translation: Vector3::new(rows[0][3], rows[1][3], rows[2][3]),
    };
    let task = Task::new(target).unwrap();
    let poses: Vec<[f64; 3]> = serde_json::from_value(scene["initial_poses"].clone()).unwrap();
    let starts: Vec<_> = poses
        .iter()
        .map(|p| {
            let mut q = robot.mid_configuration();
            q.as_mut_slice()[..3].copy_from_slice(p);
            q
        })
        .collect();
    let solver = Solver::new(&robot, SolverOptions::default())
        .unwrap()
        .with_free_space(&costmap);
    for q0 in &starts {
        assert!(solver.solve(&task, q0.as_slice()).unwrap().converged);
    }
    let mut group = c.benchmark_group("amigo_table_scene");
    for (i, q0) in starts.iter().enumerate().step_by(4) {
        group.bench_function(format!("solve_from_start_{i}"), |b| {
            b.iter(|| solver.solve(black_box(&task), black_box(q0.as_slice())))
        });
    }
    group.bench_function("solve_all_12_starts", |b| {
        b.iter(|| {
            for q0 in &starts {
                black_box(solver.solve(&task, q0.as_slice()).unwrap());
            }
        })
    });
    let grid = GridSearch::new(&robot, GridSearchOptions::default())
        .unwrap()
        .with_free_space(&costmap);
    group.bench_function("grid_search", |b| b.iter(|| grid.search(black_box(&task))));
    group.finish();
}

/// One iteration of the typical grasp: the time of a solve cut to 7 iterations minus that of one
/// cut to 2, divided by 5 (iterations 3 to 7, the set-up cancelling out).
fn one_iteration(c: &mut Criterion) {
    let robot = common::amigo();
    let q0 = robot.mid_configuration();
    let task = typical_grasp();
    let mut group = c.benchmark_group("amigo_11dof_iteration");
    for budget in [2usize, 7] {
        let solver = Solver::new(
            &robot,
            SolverOptions {
                max_iterations: budget,
                max_restarts: 0,
                ..SolverOptions::default()
            },
        )
        .unwrap();
        group.bench_function(format!("typical_grasp_cut_to_{budget}_iterations"), |b| {
            b.iter(|| solver.solve(black_box(&task), black_box(q0.as_slice())))
        });
    }
    group.finish();
}

/// A textbook iteration on the same chain, the baseline of [`one_iteration`]: basepose's FK and
/// Jacobian, the task error, `dq = J+ e` with nalgebra's SVD pseudo-inverse, and the step (no
/// weighting, nullspace term, locking or clamping, so it does less than one of ours).
fn textbook_iteration(c: &mut Criterion) {
    let robot = common::amigo();
    let target = *typical_grasp().target();
    let q0 = robot.mid_configuration();
    let mut jacobian = Matrix6xX::zeros(robot.dof());
    let mut group = c.benchmark_group("amigo_11dof_iteration");
    group.bench_function("textbook_svd_pseudo_inverse", |b| {
        b.iter(|| {
            let mut q = q0.clone();
            let tip = robot.fk_jacobian_into(black_box(q.as_slice()), &mut jacobian);
            let position = target.translation - tip.translation;
            let rotation =
                nalgebra::Rotation3::from_matrix_unchecked(target.rotation * tip.rotation.transpose());
            let error = Vector6::from_iterator(position.iter().chain(rotation.scaled_axis().iter()).copied());
            let pseudo_inverse = jacobian.clone().pseudo_inverse(1e-12).unwrap();
            q += 0.1 * (pseudo_inverse * error);
            q
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    solver,
    solve_many_scaling,
    table_scene,
    one_iteration,
    textbook_iteration
);
criterion_main!(benches);
