//! The collision queries on PR2 (its published URDF, meshes and SRDF; the left arm solved, the
//! right arm tucked as the SRDF's `tuck_right_arm` state has it) in a scene of a table and 10
//! boxes: `in_collision`, `collisions` within 0.1 m, `min_distance` and one distance gradient,
//! each per call, averaged over 64 configurations (collision-free ones, where every pair must be
//! looked at; random ones; and a path of small steps between two collision-free ones, as a
//! solver's iterations are, where GJK's warm start pays); and loading the whole robot, hulls from
//! files and from the cache.
//!
//! Run with `cargo bench -p basepose --bench collision` (needs the shared data folder, see
//! `crates/basepose/tests/common/mod.rs`); BENCHMARKS.md records the figures.
#![allow(missing_docs)] // criterion_group! defines an undocumented function

use std::hint::black_box;

use basepose::{clear_hull_cache, CollisionQuery, RobotBuilder};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};

#[path = "../crates/basepose/tests/common/mod.rs"]
mod common;
mod pr2_scene;

fn collision(c: &mut Criterion) {
    let Some(root) = common::shared_file("robots") else {
        return;
    };
    let builder = pr2_scene::pr2_builder(&root);
    let robot = builder.build().unwrap();
    let scene = pr2_scene::table_and_boxes();
    let mut query = CollisionQuery::new(&robot).unwrap();
    let [free, random, path] = pr2_scene::configurations(&robot, &mut query, &scene);
    let mut gradient = vec![0.0; robot.dof()];

    let mut group = c.benchmark_group("pr2_table_10_boxes");
    for (label, set) in [("free", &free), ("random", &random), ("path", &path)] {
        let mut k = 0;
        group.bench_function(format!("in_collision_{label}"), |b| {
            b.iter(|| {
                k = (k + 1) % set.len();
                query
                    .in_collision(black_box(set[k].as_slice()), scene.obstacles(), 0.0)
                    .unwrap()
            })
        });
        group.bench_function(format!("collisions_0.1_{label}"), |b| {
            b.iter(|| {
                k = (k + 1) % set.len();
                query
                    .collisions(black_box(set[k].as_slice()), scene.obstacles(), 0.1)
                    .unwrap()
                    .len()
            })
        });
        group.bench_function(format!("min_distance_{label}"), |b| {
            b.iter(|| {
                k = (k + 1) % set.len();
                query
                    .min_distance(black_box(set[k].as_slice()), scene.obstacles())
                    .unwrap()
            })
        });
    }
    group.bench_function("min_distance_and_gradient_free", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % free.len();
            let nearest = query
                .min_distance(free[k].as_slice(), scene.obstacles())
                .unwrap()
                .unwrap();
            query
                .distance_gradient(&nearest, black_box(&mut gradient))
                .unwrap();
        })
    });
    group.finish();

    let mut group = c.benchmark_group("load");
    group.sample_size(20);
    for (file, tip, srdf) in [
        ("pr2.urdf", "l_gripper_tool_frame", Some("srdf/pr2.srdf")),
        ("amigo.urdf", "amigo/grippoint_left", None),
        ("tiago.urdf", "hand_grasping_frame", Some("srdf/tiago.srdf")),
    ] {
        let mut builder = RobotBuilder::from_file(root.join(file), tip).package_dirs([root.join("packages")]);
        if let Some(srdf) = srdf {
            builder = builder.srdf_file(root.join(srdf));
        }
        let name = file.trim_end_matches(".urdf");
        group.bench_function(format!("{name}_meshes_from_files"), |b| {
            b.iter_batched(
                clear_hull_cache,
                |_| builder.build().unwrap(),
                BatchSize::PerIteration,
            )
        });
        group.bench_function(format!("{name}_hulls_cached"), |b| {
            b.iter(|| builder.build().unwrap())
        });
        group.bench_function(format!("{name}_chain_only"), |b| {
            b.iter(|| builder.clone().collision(false).build().unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, collision);
criterion_main!(benches);
