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

use basepose::{CollisionQuery, Scene};
use nalgebra::DVector;

#[path = "../../../benches/pr2_scene.rs"]
mod pr2_scene;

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
    let robot = pr2_scene::pr2_builder(&root)
        .build()
        .expect("PR2 loads (is the shared data folder there?)");
    let scene = pr2_scene::table_and_boxes();
    let mut query = CollisionQuery::new(&robot).expect("a collision model");
    let [free, random, path] = pr2_scene::configurations(&robot, &mut query, &scene);
    let set = match set.as_str() {
        "free" => &free,
        "random" => &random,
        "path" => &path,
        _ => panic!("{usage}"),
    };
    for q in set.iter() {
        let q = q.as_slice();
        query.in_collision(q, scene.obstacles(), 0.0).expect("a query");
        query.collisions(q, scene.obstacles(), 0.1).expect("a query");
        query.min_distance(q, scene.obstacles()).expect("a query");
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
                query.in_collision(q, scene.obstacles(), 0.0).expect("a query"),
            )),
            Which::Collisions => query
                .collisions(q, scene.obstacles(), 0.1)
                .expect("a query")
                .iter()
                .map(|c| c.contact.distance)
                .sum(),
            Which::MinDistance => query
                .min_distance(q, scene.obstacles())
                .expect("a query")
                .map_or(0.0, |c| c.contact.distance),
        };
    }
    sum
}
