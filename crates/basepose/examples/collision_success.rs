//! Collision-aware solves on random table scenes: targets from random collision-free whole-body
//! configurations (so that a collision-free answer exists), started from the circle-sampled
//! initial pose on the scene's floor costmap; the collision-unaware solve on the same tasks.
//!
//! `cargo run --release -p basepose --example collision_success -- [count] [seed]`
use basepose::{BaseRegion, CollisionQuery, Margins, Robot, Scene, Solver, SolverOptions, Task};
use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};

fn robot() -> Robot {
    let shared = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/robots/");
    let which = std::env::var("ROBOT").unwrap_or("pr2".into());
    let tip = if which == "pr2" {
        "l_gripper_tool_frame"
    } else {
        "amigo/grippoint_left"
    };
    basepose::RobotBuilder::from_file(format!("{shared}{which}.urdf"), tip)
        .package_dirs([format!("{shared}packages")])
        .srdf_file(format!("{shared}srdf/{which}.srdf"))
        .build()
        .unwrap()
}

fn main() {
    let count: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(50);
    let seed: u64 = std::env::args().nth(2).and_then(|a| a.parse().ok()).unwrap_or(1);
    let robot = robot();
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    let mut query = CollisionQuery::new(&robot).unwrap();
    let options = SolverOptions::default();
    let margin = options.collision_margin;
    let check = Margins {
        self_pairs: Some(0.0),
        constant_pairs: false,
        obstacles: margin,
    };
    let footprint = robot.base_footprint().unwrap();
    let (mut ok, mut unaware_ok, mut unaware_colliding, mut false_conv) = (0, 0, 0, 0);
    let mut times = vec![];
    let mut iterations = vec![];
    let mut queries = vec![];
    let mut statuses = std::collections::BTreeMap::new();
    for task_index in 0..count {
        // A table: a box from the floor to its top.
        let (depth, width, top) = (
            rng.random_range(0.5..1.0),
            rng.random_range(0.8..1.6),
            rng.random_range(0.6..0.9),
        );
        let (tx, ty) = (rng.random_range(1.0..1.6), rng.random_range(-0.3..0.3));
        let mut scene = Scene::new();
        scene
            .add_box(
                "table",
                [depth, width, top],
                Isometry3::translation(tx, ty, top / 2.0),
            )
            .unwrap();
        let costmap = scene
            .to_costmap(0.05, (0.0, 2.0))
            .unwrap()
            .inflate_footprint(&footprint, 0.05)
            .unwrap();
        // A collision-free configuration with the tip above the table.
        let q = loop {
            let b = basepose::BaseBox {
                x: [tx - depth / 2.0 - 1.0, tx - depth / 2.0],
                y: [ty - width / 2.0, ty + width / 2.0],
            };
            let mut q = robot.random_configuration(&mut rng, &b).unwrap();
            q[2] = rng.random_range(-0.8..0.8);
            let tip = robot.fk(q.as_slice()).unwrap().translation;
            let over = (tip.x - tx).abs() < depth / 2.0 - 0.05 && (tip.y - ty).abs() < width / 2.0 - 0.05;
            if !over || tip.z < top + 0.03 || tip.z > top + 0.35 || !costmap.is_free(q[0], q[1]) {
                continue;
            }
            if !query
                .in_collision_within(
                    q.as_slice(),
                    scene.obstacles(),
                    Margins {
                        obstacles: margin + 0.005,
                        ..check
                    },
                )
                .unwrap()
            {
                break q;
            }
        };
        let task = Task::new(robot.fk(q.as_slice()).unwrap()).unwrap();
        let start = BaseRegion::Free(&costmap).default_start(&robot, &task).unwrap();
        let unaware = Solver::new(&robot, options.clone())
            .unwrap()
            .with_free_space(&costmap);
        let aware = Solver::new(&robot, options.clone())
            .unwrap()
            .with_free_space(&costmap)
            .with_scene(&scene)
            .unwrap();
        let a = unaware.solve(&task, start.as_slice()).unwrap();
        if a.converged {
            unaware_ok += 1;
            if query
                .in_collision_within(a.q.as_slice(), scene.obstacles(), check)
                .unwrap()
            {
                unaware_colliding += 1;
            }
        }
        let only: Option<usize> = std::env::var("ONLY").ok().and_then(|v| v.parse().ok());
        if only.is_some_and(|o| o != task_index) {
            continue;
        }
        if only.is_some() {
            let mut o = options.clone();
            o.record = true;
            let s = Solver::new(&robot, o)
                .unwrap()
                .with_free_space(&costmap)
                .with_scene(&scene)
                .unwrap()
                .solve(&task, start.as_slice())
                .unwrap();
            for (i, row) in s.trace.iter().enumerate().take(80) {
                println!(
                    "{i:3} |e| {:.2e} base [{:.3} {:.3} {:.3}] free {}",
                    row.error,
                    row.q[0],
                    row.q[1],
                    row.q[2],
                    costmap.is_free(row.q[0], row.q[1])
                );
            }
            println!("unaware: {} it {}", a.status, a.iterations);
        }
        let t = std::time::Instant::now();
        let b = aware.solve(&task, start.as_slice()).unwrap();
        times.push(t.elapsed().as_secs_f64() * 1e6);
        iterations.push(b.iterations);
        queries.push(b.collision_queries);
        *statuses.entry(b.status.name()).or_insert(0) += 1;
        if b.converged {
            let colliding = query
                .in_collision_within(b.q.as_slice(), scene.obstacles(), check)
                .unwrap();
            if colliding {
                false_conv += 1;
            } else {
                ok += 1;
            }
        } else if std::env::var("VERBOSE").is_ok() {
            println!(
                "task {task_index}: {} after {} iterations, {} restarts, closest {:?} {:?}",
                b.status, b.iterations, b.restarts, b.min_distance, b.closest_pair
            );
        }
    }
    times.sort_by(f64::total_cmp);
    iterations.sort();
    queries.sort();
    println!("{count} tasks: aware converged collision-free {ok} ({:.1}%), false converged {false_conv}; statuses {statuses:?}", 100.0 * ok as f64 / count as f64);
    println!("unaware converged {unaware_ok}, of which colliding {unaware_colliding}");
    println!(
        "aware median time {:.0} us, p90 {:.0} us; median iterations {}, median collision queries {}",
        times[count / 2],
        times[count * 9 / 10],
        iterations[count / 2],
        queries[count / 2]
    );
}
