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

use basepose::{clear_hull_cache, BaseBox, CollisionQuery, RobotBuilder, Scene};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use nalgebra::{DVector, Isometry3, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

#[path = "../crates/basepose/tests/common/mod.rs"]
mod common;

/// The SRDF's `tuck_right_arm` group state.
const TUCK_RIGHT_ARM: [(&str, f64); 7] = [
    ("r_elbow_flex_joint", -2.12441),
    ("r_forearm_roll_joint", -1.4175),
    ("r_shoulder_lift_joint", 1.10728),
    ("r_shoulder_pan_joint", -0.023593),
    ("r_upper_arm_roll_joint", -1.55669),
    ("r_wrist_flex_joint", -1.8417),
    ("r_wrist_roll_joint", 0.21436),
];

/// A table 1 m ahead and 10 boxes within 2 m of the base, seeded.
fn table_and_boxes() -> Scene {
    let mut rng = SmallRng::seed_from_u64(7);
    let mut scene = Scene::new();
    scene
        .add_box("table", [0.8, 1.2, 0.04], Isometry3::translation(1.0, 0.0, 0.72))
        .unwrap();
    for k in 0..10 {
        let size = [
            rng.random_range(0.1..0.4),
            rng.random_range(0.1..0.4),
            rng.random_range(0.1..0.4),
        ];
        let (r, a) = (rng.random_range(0.8..2.0), rng.random_range(-3.1..3.1));
        let pose = Isometry3::new(
            Vector3::new(r * f64::cos(a), r * f64::sin(a), rng.random_range(0.0..1.5)),
            Vector3::new(0.0, 0.0, rng.random_range(-3.1..3.1)),
        );
        scene.add_box(&format!("box{k}"), size, pose).unwrap();
    }
    scene
}

fn collision(c: &mut Criterion) {
    let Some(root) = common::shared_file("robots") else {
        return;
    };
    let builder = RobotBuilder::from_file(root.join("pr2.urdf"), "l_gripper_tool_frame")
        .package_dirs([root.join("packages")])
        .srdf_file(root.join("srdf/pr2.srdf"))
        .joint_positions(TUCK_RIGHT_ARM);
    let robot = builder.build().unwrap();
    let scene = table_and_boxes();
    let mut query = CollisionQuery::new(&robot).unwrap();
    let mut rng = SmallRng::seed_from_u64(1);
    let near = BaseBox {
        x: [-0.3, 0.3],
        y: [-0.3, 0.3],
    };
    let random: Vec<DVector<f64>> = (0..64)
        .map(|_| robot.random_configuration(&mut rng, &near).unwrap())
        .collect();
    let mut free = Vec::new();
    while free.len() < 64 {
        let q = robot.random_configuration(&mut rng, &near).unwrap();
        if !query.in_collision(q.as_slice(), Some(&scene), 0.0).unwrap() {
            free.push(q);
        }
    }
    let mut gradient = vec![0.0; robot.dof()];
    // 64 steps of 1/640 of the way from one collision-free configuration to another.
    let path: Vec<DVector<f64>> = (0..64)
        .map(|k| &free[0] + (&free[1] - &free[0]) * (k as f64 / 640.0))
        .collect();

    let mut group = c.benchmark_group("pr2_table_10_boxes");
    for (label, set) in [("free", &free), ("random", &random), ("path", &path)] {
        let mut k = 0;
        group.bench_function(format!("in_collision_{label}"), |b| {
            b.iter(|| {
                k = (k + 1) % set.len();
                query
                    .in_collision(black_box(set[k].as_slice()), Some(&scene), 0.0)
                    .unwrap()
            })
        });
        group.bench_function(format!("collisions_0.1_{label}"), |b| {
            b.iter(|| {
                k = (k + 1) % set.len();
                query
                    .collisions(black_box(set[k].as_slice()), Some(&scene), 0.1)
                    .unwrap()
                    .len()
            })
        });
        group.bench_function(format!("min_distance_{label}"), |b| {
            b.iter(|| {
                k = (k + 1) % set.len();
                query
                    .min_distance(black_box(set[k].as_slice()), Some(&scene))
                    .unwrap()
            })
        });
    }
    group.bench_function("min_distance_and_gradient_free", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % free.len();
            let nearest = query
                .min_distance(free[k].as_slice(), Some(&scene))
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
