//! Paths and helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use basepose::{Base, BaseBox, Robot, RobotBuilder, Task};
use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;

pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The project's shipped models and their arm tips.
pub const SHIPPED: &[(&str, &[&str])] = &[
    ("amigo.urdf", &["amigo/grippoint_left", "amigo/grippoint_right"]),
    ("pr2.urdf", &["l_gripper_tool_frame", "r_gripper_tool_frame"]),
];

pub fn shipped(file: &str, tip: &str, base: Base) -> Robot {
    Robot::from_urdf_file(repo_root().join("urdf").join(file), tip, base).expect("shipped model loads")
}

/// AMIGO's whole-body chain to the left gripper, planar base: 3 + 1 + 7 = 11 DoF.
pub fn amigo() -> Robot {
    shipped("amigo.urdf", "amigo/grippoint_left", Base::Planar)
}

/// The folder of third-party data (published robots, meshes, maps): `$BASEPOSE_SHARED`, or
/// `../shared` beside the repository.
pub fn shared_dir() -> PathBuf {
    match std::env::var_os("BASEPOSE_SHARED") {
        Some(dir) => PathBuf::from(dir),
        None => repo_root().join("../shared"),
    }
}

/// `relative` inside [`shared_dir`], or `None` (the caller skips) when the folder is absent.
/// With `BASEPOSE_REQUIRE_SHARED` set (as `.ci/run` sets it) an absent folder fails the test.
pub fn shared_file(relative: &str) -> Option<PathBuf> {
    let dir = shared_dir();
    if dir.is_dir() {
        return Some(dir.join(relative));
    }
    let message = format!(
        "needs the third-party data folder {} (set BASEPOSE_SHARED to another folder)",
        dir.display()
    );
    if std::env::var_os("BASEPOSE_REQUIRE_SHARED").is_some() {
        panic!("{message}, and BASEPOSE_REQUIRE_SHARED is set");
    }
    eprintln!("skipped: {message}");
    None
}

/// A published robot's URDF in `<shared>/robots`, `None` when the folder is absent.
pub fn reference_file(file: &str) -> Option<PathBuf> {
    shared_file(&format!("robots/{file}"))
}

/// The rotation vector (axis * angle) of a rotation matrix, precise for small angles too: the
/// angle comes from `atan2(sin, cos)`, not from `acos` of the trace.
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    let sin_axis = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let sin = sin_axis.norm();
    let cos = 0.5 * (r.trace() - 1.0);
    if sin < 1e-300 {
        return Vector3::zeros();
    }
    sin_axis * (sin.atan2(cos) / sin)
}

/// `count` seeded reachable tasks: the tip pose of random configurations within the limits, the
/// base within the default 1 m box.
pub fn reachable_tasks(robot: &Robot, count: usize, seed: u64) -> Vec<Task> {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let q = robot.random_configuration(&mut rng, &BaseBox::default()).unwrap();
            Task::new(robot.fk(q.as_slice()).unwrap()).unwrap()
        })
        .collect()
}

/// A builder for a published robot of `<shared>/robots` with its meshes' package folder (the
/// robot is built without a collision model where its meshes are not published: Stretch).
pub fn published_builder(path: &std::path::Path, tip: &str) -> RobotBuilder {
    let builder = RobotBuilder::from_file(path, tip);
    if path.file_name().is_some_and(|name| name == "stretch.urdf") {
        return builder.collision(false);
    }
    let packages = path.parent().expect("a file in robots/").join("packages");
    builder.package_dirs([packages])
}
