//! Collision-aware base poses on random tables and shelves, against the usual way: the
//! collision-unaware solve from random starts until a collision check passes.
//!
//! Tasks: per scene kind, a random table (a box from the floor) or bookcase (side panels, a back,
//! boards), and a target that is the tip pose of a random whole-body configuration free of
//! collision (margin + 5 mm) with the tip over the table or inside a shelf cell and the base free
//! on the scene's floor costmap, so that a collision-free answer exists. Every solver starts from
//! the circle-sampled initial pose (`BaseRegion::default_start`). Verified here with basepose's own query
//! (robot against scene at the margin, the robot's own pairs at 0); `benches/collision.py` checks
//! the same answers with coal on the exact meshes.
//!
//! `cargo run --release -p basepose --example collision_bench -- [tasks] [seed] [robot...]`
//! (robots: pr2, amigo, tiago; the published models in `$BASEPOSE_SHARED` or `../shared`).

use std::path::PathBuf;
use std::time::Instant;

use basepose::{
    BaseBox, BaseRegion, CollisionQuery, Costmap, Margins, Partner, Robot, RobotBuilder, Scene, Solver,
    SolverOptions, Task,
};
use nalgebra::{DVector, Isometry3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// The most attempts of the rejection loop.
const MAX_ATTEMPTS: usize = 50;

fn shared() -> PathBuf {
    std::env::var_os("BASEPOSE_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"))
}

/// A published robot with its meshes and collision matrix: the SRDF's, or (AMIGO's SRDF disables
/// every pair) one sampled as MoveIt's setup assistant samples it.
fn robot(name: &str) -> Robot {
    let robots = shared().join("robots");
    let tip = match name {
        "pr2" => "l_gripper_tool_frame",
        "amigo" => "amigo/grippoint_left",
        "tiago" => "hand_grasping_frame",
        other => panic!("unknown robot {other:?}: pr2, amigo or tiago"),
    };
    let builder = RobotBuilder::from_file(robots.join(format!("{name}.urdf")), tip)
        .package_dirs([robots.join("packages")]);
    if name == "amigo" {
        let robot = builder.build().unwrap_or_else(|e| panic!("{name}: {e}"));
        let sampled = robot.sample_collision_pairs(2000, 1).unwrap();
        let pairs: Vec<(String, String)> = sampled
            .disabled()
            .into_iter()
            .chain(sampled.default.iter().cloned())
            .map(|[a, b]| (a, b))
            .collect();
        return robot.with_disabled_collisions(&pairs).unwrap();
    }
    builder
        .srdf_file(robots.join(format!("srdf/{name}.srdf")))
        .build()
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Where a target may lie: over a table top, or inside a shelf cell.
struct Region {
    x: [f64; 2],
    y: [f64; 2],
    z: [f64; 2],
}

impl Region {
    fn contains(&self, p: &nalgebra::Vector3<f64>) -> bool {
        (self.x[0]..self.x[1]).contains(&p.x)
            && (self.y[0]..self.y[1]).contains(&p.y)
            && (self.z[0]..self.z[1]).contains(&p.z)
    }
}

/// A random table in front of the origin, and the region above its top.
fn table(rng: &mut SmallRng) -> (Scene, Region) {
    let (depth, width, top) = (
        rng.random_range(0.5..1.0),
        rng.random_range(0.8..1.6),
        rng.random_range(0.6..0.9),
    );
    let (x, y) = (rng.random_range(1.0..1.6), rng.random_range(-0.3..0.3));
    let mut scene = Scene::new();
    scene
        .add_box(
            "table",
            [depth, width, top],
            Isometry3::translation(x, y, top / 2.0),
        )
        .unwrap();
    let region = Region {
        x: [x - depth / 2.0 + 0.05, x + depth / 2.0 - 0.05],
        y: [y - width / 2.0 + 0.05, y + width / 2.0 - 0.05],
        z: [top + 0.03, top + 0.35],
    };
    (scene, region)
}

/// A random bookcase facing the origin (open towards -x), and its middle cell.
fn shelf(rng: &mut SmallRng) -> (Scene, Region) {
    let (depth, width) = (rng.random_range(0.3..0.45), rng.random_range(0.8..1.2));
    let (x, y) = (rng.random_range(1.1..1.6), rng.random_range(-0.3..0.3));
    let spacing = rng.random_range(0.32..0.45);
    let middle = rng.random_range(0.7..1.0);
    let boards = [middle - spacing, middle, middle + spacing, middle + 2.0 * spacing];
    let height = boards[3] + 0.02;
    let mut scene = Scene::new();
    let back = x + depth / 2.0;
    scene
        .add_box(
            "back",
            [0.02, width, height],
            Isometry3::translation(back, y, height / 2.0),
        )
        .unwrap();
    for (side, sign) in [("left side", 1.0), ("right side", -1.0)] {
        scene
            .add_box(
                side,
                [depth, 0.02, height],
                Isometry3::translation(x, y + sign * width / 2.0, height / 2.0),
            )
            .unwrap();
    }
    for (k, z) in boards.iter().enumerate() {
        scene
            .add_box(
                &format!("board {k}"),
                [depth, width, 0.02],
                Isometry3::translation(x, y, *z),
            )
            .unwrap();
    }
    // The base stays out of the bookcase's footprint (its floor part).
    scene
        .add_box("plinth", [depth, width, 0.1], Isometry3::translation(x, y, 0.05))
        .unwrap();
    let region = Region {
        x: [x - depth / 2.0 + 0.02, back - 0.08],
        y: [y - width / 2.0 + 0.1, y + width / 2.0 - 0.1],
        z: [middle + 0.06, middle + spacing - 0.12],
    };
    (scene, region)
}

/// Whether `q` collides: robot against scene closer than `margin`, the robot's own pairs
/// touching (pairs on one body left out, as the solver does).
fn collides(query: &mut CollisionQuery<'_>, q: &[f64], scene: &Scene, margin: f64) -> bool {
    let margins = Margins {
        self_pairs: Some(0.0),
        constant_pairs: false,
        obstacles: margin,
    };
    query
        .collisions_within(q, scene.obstacles(), margins)
        .unwrap()
        .iter()
        .any(|c| match c.b {
            Partner::Link(_) => c.contact.distance < 0.0,
            Partner::Obstacle(_) => c.contact.distance < margin,
        })
}

struct Task3 {
    scene: Scene,
    costmap: Costmap,
    task: Task,
    start: DVector<f64>,
}

fn tasks(robot: &Robot, kind: &str, count: usize, seed: u64, margin: f64) -> Vec<Task3> {
    let mut rng = SmallRng::seed_from_u64(seed);
    let mut query = CollisionQuery::new(robot).unwrap();
    let footprint = robot.base_footprint().unwrap();
    (0..count)
        .map(|_| {
            let (scene, region) = if kind == "table" {
                table(&mut rng)
            } else {
                shelf(&mut rng)
            };
            let costmap = scene
                .to_costmap(0.05, (0.0, 2.0))
                .unwrap()
                .inflate_footprint(&footprint, 0.05)
                .unwrap();
            let reach = BaseBox {
                x: [region.x[0] - 1.4, region.x[0] - 0.1],
                y: [region.y[0] - 0.5, region.y[1] + 0.5],
            };
            let q = (0..2_000_000)
                .find_map(|_| {
                    let mut q = robot.random_configuration(&mut rng, &reach).unwrap();
                    q[2] = rng.random_range(-1.0..1.0);
                    let tip = robot.fk(q.as_slice()).unwrap().translation;
                    let ok = region.contains(&tip)
                        && costmap.is_free(q[0], q[1])
                        && !collides(&mut query, q.as_slice(), &scene, margin + 0.005);
                    ok.then_some(q)
                })
                .expect("a collision-free configuration reaching the region");
            let task = Task::new(robot.fk(q.as_slice()).unwrap()).unwrap();
            let start = BaseRegion::Free(&costmap).default_start(robot, &task).unwrap();
            Task3 {
                scene,
                costmap,
                task,
                start,
            }
        })
        .collect()
}

/// Medians and 90th percentiles.
fn median(values: &mut [f64]) -> (f64, f64) {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    (values[n / 2], values[(n * 9 / 10).min(n - 1)])
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let count: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(200);
    let seed: u64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1);
    let robots: Vec<&str> = if args.len() > 2 {
        args[2..].iter().map(String::as_str).collect()
    } else {
        vec!["pr2", "amigo"]
    };
    let options = SolverOptions::default();
    let margin = options.collision_margin;
    println!("| robot | scene | solver | verified success | false converged | median time (µs) | p90 time (µs) | median iterations | collision checks per task (median) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for name in robots {
        let robot = robot(name);
        let mut query = CollisionQuery::new(&robot).unwrap();
        for kind in ["table", "shelf"] {
            let tasks = tasks(&robot, kind, count, seed, margin);
            // The collision-aware solve.
            let (mut ok, mut false_converged) = (0, 0);
            let (mut times, mut iterations, mut checks) = (vec![], vec![], vec![]);
            for t in &tasks {
                let solver = Solver::new(&robot, options.clone())
                    .unwrap()
                    .with_free_space(&t.costmap)
                    .with_scene(&t.scene)
                    .unwrap();
                let clock = Instant::now();
                let s = solver.solve(&t.task, t.start.as_slice()).unwrap();
                times.push(clock.elapsed().as_secs_f64() * 1e6);
                iterations.push(s.iterations as f64);
                checks.push(s.collision_queries as f64);
                if s.converged {
                    if collides(&mut query, s.q.as_slice(), &t.scene, margin) {
                        false_converged += 1;
                    } else {
                        ok += 1;
                    }
                }
            }
            row(
                name,
                kind,
                "basepose, scene",
                ok,
                false_converged,
                count,
                &mut times,
                &mut iterations,
                &mut checks,
            );
            // The collision-unaware solve, once, checked afterwards.
            let (mut ok, mut colliding) = (0, 0);
            let (mut times, mut iterations, mut checks) = (vec![], vec![], vec![]);
            for t in &tasks {
                let solver = Solver::new(&robot, options.clone())
                    .unwrap()
                    .with_free_space(&t.costmap);
                let clock = Instant::now();
                let s = solver.solve(&t.task, t.start.as_slice()).unwrap();
                let free = s.converged && !collides(&mut query, s.q.as_slice(), &t.scene, margin);
                times.push(clock.elapsed().as_secs_f64() * 1e6);
                iterations.push(s.iterations as f64);
                checks.push(1.0);
                ok += usize::from(free);
                colliding += usize::from(s.converged && !free);
            }
            row(
                name,
                kind,
                "basepose without the scene (converged answers that collide: false converged)",
                ok,
                colliding,
                count,
                &mut times,
                &mut iterations,
                &mut checks,
            );
            // The rejection loop: the unaware solve from random starts until a check passes.
            let mut rng = SmallRng::seed_from_u64(seed + 1000);
            let mut ok = 0;
            let (mut times, mut iterations, mut checks) = (vec![], vec![], vec![]);
            for t in &tasks {
                let solver = Solver::new(&robot, options.clone())
                    .unwrap()
                    .with_free_space(&t.costmap);
                let clock = Instant::now();
                let (mut found, mut its, mut n_checks) = (false, 0, 0);
                let target = t.task.target().translation;
                for attempt in 0..MAX_ATTEMPTS {
                    let start = if attempt == 0 {
                        t.start.clone()
                    } else {
                        // A random free base pose within 1.2 m of the target, facing it.
                        let mut q = robot.mid_configuration();
                        loop {
                            let (r, a) = (
                                rng.random_range(0.3..1.2),
                                rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
                            );
                            let (x, y) = (target.x + r * a.cos(), target.y + r * a.sin());
                            if t.costmap.is_free(x, y) {
                                q[0] = x;
                                q[1] = y;
                                q[2] = (target.y - y).atan2(target.x - x);
                                break;
                            }
                        }
                        q
                    };
                    let s = solver.solve(&t.task, start.as_slice()).unwrap();
                    its += s.iterations;
                    if s.converged {
                        n_checks += 1;
                        if !collides(&mut query, s.q.as_slice(), &t.scene, margin) {
                            found = true;
                            break;
                        }
                    }
                }
                times.push(clock.elapsed().as_secs_f64() * 1e6);
                iterations.push(its as f64);
                checks.push(n_checks as f64);
                ok += usize::from(found);
            }
            row(name, kind, &format!("rejection loop: unaware solve from random starts until a check passes (at most {MAX_ATTEMPTS})"), ok, 0, count, &mut times, &mut iterations, &mut checks);
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn row(
    robot: &str,
    kind: &str,
    solver: &str,
    ok: usize,
    false_converged: usize,
    count: usize,
    times: &mut [f64],
    iterations: &mut [f64],
    checks: &mut [f64],
) {
    let (t50, t90) = median(times);
    let (i50, _) = median(iterations);
    let (c50, _) = median(checks);
    println!(
        "| {robot} | {kind} | {solver} | {:.1}% | {false_converged} | {t50:.0} | {t90:.0} | {i50:.0} | {c50:.0} |",
        100.0 * ok as f64 / count as f64
    );
}
