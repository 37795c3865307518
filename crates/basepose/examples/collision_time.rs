//! The fastest round of the collision queries on PR2 (the scene and configurations of
//! `benches/collision.rs`: its published URDF, meshes and SRDF, the right arm tucked, a table and
//! 10 boxes; collision-free, random and path configurations, 64 of each): the time per call of the
//! best of `rounds` rounds. On a machine shared with other work the best round is the one least
//! disturbed, so it says what one free core does; criterion's medians say what a busy one did.
//!
//! `cargo run --release -p basepose --example collision_time -- [rounds]` (needs the shared data
//! folder: `$BASEPOSE_SHARED`, or `../shared` beside the repository).

use std::time::Instant;

use basepose::CollisionQuery;

#[path = "../../../benches/pr2_scene.rs"]
mod pr2_scene;

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(300);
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
                std::hint::black_box(query.in_collision(q, scene.obstacles(), 0.0).expect("a query"));
            });
            time(1, &mut |q| {
                std::hint::black_box(
                    query
                        .collisions(q, scene.obstacles(), 0.1)
                        .expect("a query")
                        .len(),
                );
            });
            time(2, &mut |q| {
                std::hint::black_box(query.min_distance(q, scene.obstacles()).expect("a query"));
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
