//! The PR2 scene of the collision-query benchmarks (`benches/collision.rs` and the examples
//! `collision_time` and `collision_instructions`): PR2 from its published URDF, meshes and SRDF,
//! the right arm tucked as the SRDF's `tuck_right_arm` state has it, a table 1 m ahead and 10
//! seeded boxes within 2 m of the base, and three sets of 64 configurations.

use std::path::Path;

use basepose::{BaseBox, CollisionQuery, Robot, RobotBuilder, Scene};
use nalgebra::{DVector, Isometry3, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// The SRDF's `tuck_right_arm` group state.
pub const TUCK_RIGHT_ARM: [(&str, f64); 7] = [
    ("r_elbow_flex_joint", -2.12441),
    ("r_forearm_roll_joint", -1.4175),
    ("r_shoulder_lift_joint", 1.10728),
    ("r_shoulder_pan_joint", -0.023593),
    ("r_upper_arm_roll_joint", -1.55669),
    ("r_wrist_flex_joint", -1.8417),
    ("r_wrist_roll_joint", 0.21436),
];

/// The builder of PR2 (left tip, meshes, SRDF, right arm tucked) from the folder `robots` of the
/// shared data.
pub fn pr2_builder(robots: &Path) -> RobotBuilder {
    RobotBuilder::from_file(robots.join("pr2.urdf"), "l_gripper_tool_frame")
        .package_dirs([robots.join("packages")])
        .srdf_file(robots.join("srdf/pr2.srdf"))
        .joint_positions(TUCK_RIGHT_ARM)
}

/// A table 1 m ahead and 10 boxes within 2 m of the base, seeded.
pub fn table_and_boxes() -> Scene {
    let mut rng = SmallRng::seed_from_u64(7);
    let mut scene = Scene::new();
    scene
        .add_box("table", [0.8, 1.2, 0.04], Isometry3::translation(1.0, 0.0, 0.72))
        .expect("a box");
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
        scene.add_box(&format!("box{k}"), size, pose).expect("a box");
    }
    scene
}

/// 64 configurations each, seeded, with the base within 0.3 m of the origin:
/// `[collision-free, random, path]`, the path 64 steps of 1/640 of the way from one collision-free
/// configuration to another (as a solver's iterations are).
pub fn configurations(
    robot: &Robot,
    query: &mut CollisionQuery<'_>,
    scene: &Scene,
) -> [Vec<DVector<f64>>; 3] {
    let mut rng = SmallRng::seed_from_u64(1);
    let near = BaseBox {
        x: [-0.3, 0.3],
        y: [-0.3, 0.3],
    };
    let random: Vec<DVector<f64>> = (0..64)
        .map(|_| robot.random_configuration(&mut rng, &near).expect("a box"))
        .collect();
    let mut free = Vec::new();
    while free.len() < 64 {
        let q = robot.random_configuration(&mut rng, &near).expect("a box");
        if !query
            .in_collision(q.as_slice(), scene.obstacles(), 0.0)
            .expect("a query")
        {
            free.push(q);
        }
    }
    let path = (0..64)
        .map(|k| &free[0] + (&free[1] - &free[0]) * (k as f64 / 640.0))
        .collect();
    [free, random, path]
}
