//! The collision queries of `collision_time` (the same robot, scene and configurations) for an
//! instruction count: one pass over the set with every query (so that the warm starts and hints
//! are as they would be after the first round), then `passes` passes of one query in
//! [`measured`], the function to count, and a checksum of the answers (the sum of the reported
//! distances, or the count of configurations in collision) to compare two builds by.
//!
//! `valgrind --tool=callgrind --toggle-collect='collision_instructions::measured*'
//! target/release/examples/collision_instructions free|random|path
//! in_collision|collisions|min_distance [passes]` (3 passes of 64 configurations by default: the
//! count per call is callgrind's total over 64 times `passes`). Needs the shared data folder, as
//! `collision_time` does.

use basepose::{BaseBox, CollisionQuery, RobotBuilder, Scene};
use nalgebra::{DVector, Isometry3, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

const TUCK_RIGHT_ARM: [(&str, f64); 7] = [
    ("r_elbow_flex_joint", -2.12441),
    ("r_forearm_roll_joint", -1.4175),
    ("r_shoulder_lift_joint", 1.10728),
    ("r_shoulder_pan_joint", -0.023593),
    ("r_upper_arm_roll_joint", -1.55669),
    ("r_wrist_flex_joint", -1.8417),
    ("r_wrist_roll_joint", 0.21436),
];

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage =
        "usage: collision_instructions free|random|path in_collision|collisions|min_distance [passes]";
    let (Some(set), Some(which)) = (args.get(1), args.get(2)) else {
        panic!("{usage}");
    };
    let which = match which.as_str() {
        "in_collision" => Which::InCollision,
        "collisions" => Which::Collisions,
        "min_distance" => Which::MinDistance,
        _ => panic!("{usage}"),
    };
    let passes: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(3);
    let shared = std::env::var_os("BASEPOSE_SHARED")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared")));
    let root = shared.join("robots");
    let robot = RobotBuilder::from_file(root.join("pr2.urdf"), "l_gripper_tool_frame")
        .package_dirs([root.join("packages")])
        .srdf_file(root.join("srdf/pr2.srdf"))
        .joint_positions(TUCK_RIGHT_ARM)
        .build()
        .expect("PR2 loads (is the shared data folder there?)");
    // The scene of benches/collision.rs.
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
    let mut query = CollisionQuery::new(&robot).expect("a collision model");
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
            .in_collision(q.as_slice(), Some(&scene), 0.0)
            .expect("a query")
        {
            free.push(q);
        }
    }
    let path: Vec<DVector<f64>> = (0..64)
        .map(|k| &free[0] + (&free[1] - &free[0]) * (k as f64 / 640.0))
        .collect();
    let set = match set.as_str() {
        "free" => &free,
        "random" => &random,
        "path" => &path,
        _ => panic!("{usage}"),
    };
    for q in set.iter() {
        let q = q.as_slice();
        query.in_collision(q, Some(&scene), 0.0).expect("a query");
        query.collisions(q, Some(&scene), 0.1).expect("a query");
        query.min_distance(q, Some(&scene)).expect("a query");
    }
    let mut checksum = 0.0;
    for _ in 0..passes {
        checksum += measured(&mut query, set, &scene, which);
    }
    println!("{} calls, checksum {checksum:.12}", passes * set.len());
}

/// The query asked of a pass.
#[derive(Clone, Copy)]
enum Which {
    InCollision,
    Collisions,
    MinDistance,
}

/// One pass of `which` over `set` (at margin 0 for `in_collision`, 0.1 for `collisions`): the
/// count of configurations in collision, or the sum of the distances reported.
#[inline(never)]
fn measured(query: &mut CollisionQuery, set: &[DVector<f64>], scene: &Scene, which: Which) -> f64 {
    let mut sum = 0.0;
    for q in set {
        let q = q.as_slice();
        sum += match which {
            Which::InCollision => f64::from(u8::from(
                query.in_collision(q, Some(scene), 0.0).expect("a query"),
            )),
            Which::Collisions => query
                .collisions(q, Some(scene), 0.1)
                .expect("a query")
                .iter()
                .map(|c| c.contact.distance)
                .sum(),
            Which::MinDistance => query
                .min_distance(q, Some(scene))
                .expect("a query")
                .map_or(0.0, |c| c.contact.distance),
        };
    }
    sum
}
