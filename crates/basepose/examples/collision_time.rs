//! The fastest round of the collision queries on PR2 (the scene and configurations of
//! `benches/collision.rs`: its published URDF, meshes and SRDF, the right arm tucked, a table and
//! 10 boxes; collision-free, random and path configurations, 64 of each): the time per call of the
//! best of `rounds` rounds. On a machine shared with other work the best round is the one least
//! disturbed, so it says what one free core does; criterion's medians say what a busy one did.
//!
//! `cargo run --release -p basepose --example collision_time -- [rounds]` (needs the shared data
//! folder: `$BASEPOSE_SHARED`, or `../shared` beside the repository).

use std::time::Instant;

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
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(300);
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
    for (label, set) in [("collision-free", &free), ("random", &random), ("path", &path)] {
        let mut best = [f64::INFINITY; 3];
        for _ in 0..rounds.max(1) {
            let mut time = |k: usize, f: &mut dyn FnMut(&[f64])| {
                let start = Instant::now();
                for q in set.iter() {
                    f(q.as_slice());
                }
                best[k] = best[k].min(start.elapsed().as_secs_f64() / set.len() as f64);
            };
            time(0, &mut |q| {
                std::hint::black_box(query.in_collision(q, Some(&scene), 0.0).expect("a query"));
            });
            time(1, &mut |q| {
                std::hint::black_box(query.collisions(q, Some(&scene), 0.1).expect("a query").len());
            });
            time(2, &mut |q| {
                std::hint::black_box(query.min_distance(q, Some(&scene)).expect("a query"));
            });
        }
        println!(
            "{label}: in_collision {:.1} us, collisions(margin=0.1) {:.1} us, min_distance {:.1} us (best of {rounds} rounds of 64)",
            best[0] * 1e6,
            best[1] * 1e6,
            best[2] * 1e6
        );
    }
}
