//! The paper's two baselines on AMIGO, side by side with the whole-body solver: same robot, same
//! free space, same targets. The paper's claim (section III-A, V): the total number of iterations
//! of grid search and of population search are at least 10x the whole-body solver's.

mod common;

use std::sync::atomic::{AtomicUsize, Ordering};

use basepose::{
    baseline_ik_options, Base, BaseBox, BaselineResult, Error, Frame, FreeSpace, GridSearch,
    GridSearchOptions, PopulationSearch, PopulationSearchOptions, Robot, Score, Solver, SolverOptions, Task,
};
use nalgebra::{Matrix3, Vector3};
use rand::rngs::SmallRng;
use rand::SeedableRng;

/// AMIGO's base footprint is about 0.7 m across: obstacles are inflated by its circumscribed
/// radius plus a small safety margin, as in the paper's Fig. 1.
const INFLATION: f64 = 0.35;

/// A costmap of discs (inflated table legs) and half-planes (inflated walls), counting its own
/// queries so that the baselines' counts can be checked from outside.
struct Room {
    discs: Vec<([f64; 2], f64)>,
    /// `(n, c)`: blocked where `n . p > c`.
    walls: Vec<([f64; 2], f64)>,
    queries: AtomicUsize,
}

impl Room {
    fn new(discs: Vec<([f64; 2], f64)>, walls: Vec<([f64; 2], f64)>) -> Self {
        Room {
            discs,
            walls,
            queries: AtomicUsize::new(0),
        }
    }

    fn queries(&self) -> usize {
        self.queries.load(Ordering::Relaxed)
    }

    fn reset(&self) {
        self.queries.store(0, Ordering::Relaxed);
    }
}

impl FreeSpace for Room {
    fn is_free(&self, x: f64, y: f64) -> bool {
        self.queries.fetch_add(1, Ordering::Relaxed);
        self.discs.iter().all(|(c, r)| (x - c[0]).hypot(y - c[1]) > *r)
            && self.walls.iter().all(|(n, c)| n[0] * x + n[1] * y <= *c)
    }
}

/// A can at table height, 1.5 m ahead and 0.2 m left of the start, the gripper level and
/// pointing forward: out of reach from the start (base at the origin, arm at mid-range).
fn can_task() -> Task {
    Task::new(Frame {
        rotation: Matrix3::identity(),
        translation: Vector3::new(1.5, 0.2, 0.8),
    })
    .unwrap()
}

/// A desk 0.8 x 1.4 m whose near edge is at x = 1.45 (the can is 5 cm from it); only its four
/// legs (2.5 cm radius) are in the costmap, as in the paper's section III-A.
fn table_legs() -> Room {
    let legs = [[1.5, -0.45], [1.5, 0.85], [2.2, -0.45], [2.2, 0.85]];
    Room::new(legs.iter().map(|c| (*c, 0.025 + INFLATION)).collect(), Vec::new())
}

/// The table's legs, a wall behind the desk (x = 2.5) and a wall to the robot's right along
/// y = -0.45: the base can stand at most 0.3 m right of the can, where a left arm reaches it
/// most easily.
fn wall_and_legs() -> Room {
    let mut room = table_legs();
    room.walls.push(([1.0, 0.0], 2.5 - INFLATION));
    room.walls.push(([0.0, -1.0], 0.45 - INFLATION));
    room
}

/// Targets from FK of seeded random configurations within limits, the base 1 to 1.5 m from the
/// origin: reachable by construction, out of reach from the start.
fn random_targets(robot: &Robot, count: usize) -> Vec<Task> {
    let mut rng = SmallRng::seed_from_u64(7);
    let mut tasks = Vec::new();
    while tasks.len() < count {
        let q = robot
            .random_configuration(
                &mut rng,
                &BaseBox {
                    x: [-1.5, 1.5],
                    y: [-1.5, 1.5],
                },
            )
            .unwrap();
        let distance = q[0].hypot(q[1]);
        if (1.0..=1.5).contains(&distance) {
            tasks.push(Task::new(robot.fk(q.as_slice()).unwrap()).unwrap());
        }
    }
    tasks
}

/// The checks every baseline result must pass, whatever the scene.
fn check_result(name: &str, robot: &Robot, task: &Task, room: Option<&Room>, result: &BaselineResult) {
    assert!(result.valid, "{name}: no valid base pose: {result:?}");
    // The whole-body configuration is the base pose then the arm's solution...
    assert_eq!(result.q.len(), robot.dof());
    assert_eq!(&result.q.as_slice()[..3], &result.base_pose);
    assert_eq!(&result.q.as_slice()[3..], result.arm_q.as_slice());
    // ...and FK of the planar robot there reaches the target within the IK tolerance.
    let tip = robot.fk(result.q.as_slice()).unwrap();
    let error = task.error(&tip).norm();
    assert!(error < baseline_ik_options().tolerance, "{name}: |e| = {error:e}");
    assert!(robot.within_limits(result.q.as_slice()), "{name}: {}", result.q);
    if let Some(room) = room {
        assert!(room
            .discs
            .iter()
            .all(|(c, r)| (result.base_pose[0] - c[0]).hypot(result.base_pose[1] - c[1]) > *r));
        assert!(room
            .walls
            .iter()
            .all(|(n, c)| n[0] * result.base_pose[0] + n[1] * result.base_pose[1] <= *c));
    }
    assert!(
        result.score.is_finite() && result.score > 0.0,
        "{name}: score {}",
        result.score
    );
    check_counts(name, room, result);
    check_arm_solution(name, robot, task, result);
}

/// The counters agree with each other and with the costmap's own count.
fn check_counts(name: &str, room: Option<&Room>, result: &BaselineResult) {
    assert!(result.ik_calls > 0, "{name}");
    // Every IK starts from the arm at mid-range, never at the target: at least one iteration each.
    assert!(result.ik_iterations >= result.ik_calls, "{name}: {result:?}");
    assert!(result.ik_iterations <= result.ik_calls * baseline_ik_options().max_iterations);
    assert!(result.converged_ik_calls >= 1 && result.converged_ik_calls <= result.ik_calls);
    assert!(result.converged_ik_iterations >= result.converged_ik_calls);
    assert!(result.converged_ik_iterations <= result.ik_iterations);
    // A failed call runs its whole budget (no restarts, no stall exit).
    let failed = result.ik_calls - result.converged_ik_calls;
    assert_eq!(
        result.ik_iterations - result.converged_ik_iterations,
        failed * baseline_ik_options().max_iterations,
        "{name}"
    );
    match room {
        // One costmap query per evaluated pose (and, for the grid search, per start cell looked
        // at), and an IK only where the base is free.
        Some(room) => {
            assert_eq!(result.costmap_queries, room.queries(), "{name}");
            assert!(result.costmap_queries >= result.evaluated_poses, "{name}");
            assert!(result.ik_calls <= result.evaluated_poses, "{name}");
        }
        None => {
            assert_eq!(result.costmap_queries, 0, "{name}");
            assert_eq!(result.ik_calls, result.evaluated_poses, "{name}");
        }
    }
}

/// The arm configuration is what an arm-only IK gives at the result's base pose: the base
/// fixed, the target in the base frame, the same options, from the arm at mid-range.
fn check_arm_solution(name: &str, robot: &Robot, task: &Task, result: &BaselineResult) {
    let arm = common::shipped("amigo.urdf", robot.tip_link(), Base::Fixed);
    let [x, y, theta] = result.base_pose;
    let (s, c) = theta.sin_cos();
    let base = Frame {
        rotation: Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        translation: Vector3::new(x, y, 0.0),
    };
    let inverse = Frame {
        rotation: base.rotation.transpose(),
        translation: -(base.rotation.transpose() * base.translation),
    };
    let local = Task::new(inverse.compose(task.target())).unwrap();
    let solver = Solver::new(&arm, baseline_ik_options()).unwrap();
    let solution = solver.solve(&local, arm.mid_configuration().as_slice()).unwrap();
    assert!(solution.converged, "{name}");
    assert!((solution.q - &result.arm_q).norm() < 1e-12, "{name}");
}

struct Totals {
    grid: usize,
    population: usize,
    whole_body: usize,
}

/// Runs both baselines and the whole-body solver on one problem, checks them, and returns the
/// iteration totals.
fn compare(name: &str, robot: &Robot, task: &Task, room: Option<&Room>) -> Totals {
    let grid = GridSearch::new(robot, GridSearchOptions::default()).unwrap();
    let population = PopulationSearch::new(robot, PopulationSearchOptions::default()).unwrap();
    let (grid, population) = match room {
        Some(room) => (grid.with_free_space(room), population.with_free_space(room)),
        None => (grid, population),
    };
    // No base farther from the object than the arm reaches can be valid (the reach radius comes
    // from FK of random arm configurations, an estimate from below, so allow a few cm).
    let reach = grid.reach_radius();
    assert!((0.6..1.5).contains(&reach), "AMIGO's reach radius {reach}");
    let object = task.target().translation;
    let distance = |pose: &[f64; 3]| (pose[0] - object.x).hypot(pose[1] - object.y);
    room.inspect(|r| r.reset());
    let g = grid.search(task).unwrap();
    assert!(
        distance(&g.base_pose) <= reach + 0.05,
        "{name}: {:?}",
        g.base_pose
    );
    check_result(&format!("{name} grid"), robot, task, room, &g);
    room.inspect(|r| r.reset());
    let p = population.search(task).unwrap();
    assert!(
        distance(&p.base_pose) <= reach + 0.05,
        "{name}: {:?}",
        p.base_pose
    );
    check_result(&format!("{name} population"), robot, task, room, &p);

    room.inspect(|r| r.reset());
    let solver = Solver::new(robot, SolverOptions::default()).unwrap();
    let solver = match room {
        Some(room) => solver.with_free_space(room),
        None => solver,
    };
    let whole = solver.solve(task, robot.mid_configuration().as_slice()).unwrap();
    assert!(whole.converged, "{name}: whole-body solve failed: {whole:?}");
    let whole_queries = room.map_or(0, Room::queries);
    let whole_iterations = whole.iterations.max(1);
    println!(
        "{name:<22} whole-body {:>3} it ({whole_queries:>3} costmap) at {:?} | grid at {:?} | population at {:?}",
        whole.iterations,
        rounded(&whole.base_pose().unwrap()),
        rounded(&g.base_pose),
        rounded(&p.base_pose),
    );
    println!(
        "{name:<22} whole-body {:>3} it ({whole_queries:>3} costmap) | grid {:>5} it ({:>5} converged-only) {:>4} IK {:>4} costmap x{:>6.1} | population {:>5} it ({:>5} converged-only) {:>4} IK {:>4} costmap x{:>6.1}",
        whole.iterations,
        g.ik_iterations,
        g.converged_ik_iterations,
        g.ik_calls,
        g.costmap_queries,
        g.ik_iterations as f64 / whole_iterations as f64,
        p.ik_iterations,
        p.converged_ik_iterations,
        p.ik_calls,
        p.costmap_queries,
        p.ik_iterations as f64 / whole_iterations as f64,
    );
    // The paper's claim, on counted iterations, for each problem on its own.
    assert!(
        g.ik_iterations >= 10 * whole.iterations,
        "{name}: grid {} vs whole-body {}",
        g.ik_iterations,
        whole.iterations
    );
    assert!(
        p.ik_iterations >= 10 * whole.iterations,
        "{name}: population {} vs whole-body {}",
        p.ik_iterations,
        whole.iterations
    );
    Totals {
        grid: g.ik_iterations,
        population: p.ik_iterations,
        whole_body: whole.iterations,
    }
}

fn rounded(pose: &[f64; 3]) -> [f64; 3] {
    pose.map(|v| (v * 100.0).round() / 100.0)
}

fn report(scene: &str, totals: &[Totals]) {
    let sum = |f: fn(&Totals) -> usize| totals.iter().map(f).sum::<usize>();
    let (grid, population, whole) = (sum(|t| t.grid), sum(|t| t.population), sum(|t| t.whole_body));
    println!(
        "{scene}: totals over {} targets: whole-body {whole}, grid {grid} (x{:.1}), population {population} (x{:.1})",
        totals.len(),
        grid as f64 / whole as f64,
        population as f64 / whole as f64
    );
}

#[test]
fn the_can_on_an_open_floor() {
    let robot = common::amigo();
    let totals = [compare("can, open floor", &robot, &can_task(), None)];
    report("can, open floor", &totals);
}

#[test]
fn the_can_on_a_table_with_only_its_legs_in_the_costmap() {
    let robot = common::amigo();
    let room = table_legs();
    let totals = [compare("can, table legs", &robot, &can_task(), Some(&room))];
    report("can, table legs", &totals);
}

#[test]
fn the_can_on_a_table_next_to_a_wall() {
    let robot = common::amigo();
    let room = wall_and_legs();
    let totals = [compare("can, wall and legs", &robot, &can_task(), Some(&room))];
    report("can, wall and legs", &totals);
}

#[test]
fn random_reachable_targets_on_an_open_floor() {
    let robot = common::amigo();
    let totals: Vec<Totals> = random_targets(&robot, 4)
        .iter()
        .enumerate()
        .map(|(i, task)| compare(&format!("random target {i}"), &robot, task, None))
        .collect();
    report("random targets", &totals);
}

#[test]
fn an_unreachable_target_gives_no_base_pose_and_every_call_ends_at_once() {
    let robot = common::amigo();
    let task = Task::new(Frame {
        rotation: Matrix3::identity(),
        translation: Vector3::new(1.5, 0.0, 4.0),
    })
    .unwrap();
    let grid = GridSearch::new(
        &robot,
        GridSearchOptions {
            restarts: 2,
            ..GridSearchOptions::default()
        },
    )
    .unwrap();
    let population = PopulationSearch::new(
        &robot,
        PopulationSearchOptions {
            population: 10,
            max_generations: 2,
            ..PopulationSearchOptions::default()
        },
    )
    .unwrap();
    let g = grid.search(&task).unwrap();
    let p = population.search(&task).unwrap();
    for result in [&g, &p] {
        assert!(!result.valid);
        assert!(result.base_pose.iter().all(|v| v.is_nan()));
        assert!(result.q.is_empty() && result.arm_q.is_empty());
        assert_eq!(result.score, f64::NEG_INFINITY);
        assert_eq!(result.converged_ik_calls, 0);
        // Above every height the tip reaches: each arm solve ends before its first iteration.
        assert_eq!(result.ik_iterations, 0);
        assert!(result.ik_calls > 0);
    }
    // A start cell and its 8 neighbours, all invalid: each climb stops at once. The two random
    // start cells may share neighbours (counted once, thanks to the cache).
    assert!((9..=18).contains(&g.ik_calls), "{}", g.ik_calls);
    // The initial 10, then 5 new individuals in each of 2 generations.
    assert_eq!(p.ik_calls, 20);
}

#[test]
fn a_base_pose_blocked_everywhere_costs_costmap_queries_but_no_ik() {
    let robot = common::amigo();
    let nowhere = Room::new(vec![([1.5, 0.2], 100.0)], Vec::new());
    let grid = GridSearch::new(&robot, GridSearchOptions::default())
        .unwrap()
        .with_free_space(&nowhere);
    let result = grid.search(&can_task()).unwrap();
    assert!(!result.valid);
    assert_eq!(result.ik_calls, 0);
    assert_eq!(result.costmap_queries, nowhere.queries());
    // No cell within reach is free, so no climb starts: every query looked for a start cell.
    assert_eq!(result.evaluated_poses, 0);
    assert!(result.costmap_queries >= 100, "{}", result.costmap_queries);
}

#[test]
fn a_search_is_deterministic_for_its_seed() {
    let robot = common::amigo();
    let task = can_task();
    let options = PopulationSearchOptions {
        max_generations: 3,
        ..PopulationSearchOptions::default()
    };
    let a = PopulationSearch::new(&robot, options.clone())
        .unwrap()
        .search(&task)
        .unwrap();
    let b = PopulationSearch::new(&robot, options.clone())
        .unwrap()
        .search(&task)
        .unwrap();
    assert_eq!(a, b);
    let other = PopulationSearch::new(&robot, PopulationSearchOptions { seed: 1, ..options })
        .unwrap()
        .search(&task)
        .unwrap();
    assert!(other.valid);
    assert_ne!(a.base_pose, other.base_pose);
}

#[test]
fn the_joint_limit_score_also_finds_valid_base_poses() {
    let robot = common::amigo();
    let task = can_task();
    let room = table_legs();
    let grid = GridSearch::new(
        &robot,
        GridSearchOptions {
            score: Score::JointLimits,
            ..GridSearchOptions::default()
        },
    )
    .unwrap()
    .with_free_space(&room);
    let result = grid.search(&task).unwrap();
    assert!(result.valid);
    // The score is -H of the arm's solution.
    let arm = common::shipped("amigo.urdf", robot.tip_link(), Base::Fixed);
    let h = Solver::new(&arm, baseline_ik_options())
        .unwrap()
        .joint_limit_cost(result.arm_q.as_slice());
    assert!((result.score + h).abs() < 1e-12, "{} vs -{h}", result.score);
}

#[test]
fn options_out_of_range_are_named() {
    let robot = common::amigo();
    let grid_cases: Vec<(GridSearchOptions, &str)> = vec![
        (
            GridSearchOptions {
                cell_size: 0.0,
                ..Default::default()
            },
            "cell_size",
        ),
        (
            GridSearchOptions {
                cell_size: f64::INFINITY,
                ..Default::default()
            },
            "cell_size",
        ),
        (
            GridSearchOptions {
                half_width: f64::NAN,
                ..Default::default()
            },
            "half_width",
        ),
        (
            GridSearchOptions {
                half_width: -1.0,
                ..Default::default()
            },
            "half_width",
        ),
        (
            GridSearchOptions {
                half_width: 1e6,
                ..Default::default()
            },
            "half_width",
        ),
        (
            GridSearchOptions {
                heading_offsets: vec![],
                ..Default::default()
            },
            "heading_offsets",
        ),
        (
            GridSearchOptions {
                heading_offsets: vec![0.0, f64::INFINITY],
                ..Default::default()
            },
            "heading_offsets",
        ),
        (
            GridSearchOptions {
                restarts: 0,
                ..Default::default()
            },
            "restarts",
        ),
        (
            GridSearchOptions {
                ik: SolverOptions {
                    weights: Some(vec![1.0; 11]),
                    ..baseline_ik_options()
                },
                ..Default::default()
            },
            "weights",
        ),
    ];
    for (options, name) in grid_cases {
        match GridSearch::new(&robot, options) {
            Err(err @ (Error::InvalidValue { .. } | Error::Shape { .. } | Error::NonFinite { .. })) => {
                let what = match &err {
                    Error::InvalidValue { what, .. } => what.clone(),
                    Error::Shape { what, .. } | Error::NonFinite { what, .. } => what.to_string(),
                    _ => unreachable!(),
                };
                assert!(what.ends_with(name), "{name}: {err}");
            }
            Err(other) => panic!("{name}: {other}"),
            Ok(_) => panic!("{name}: accepted"),
        }
    }
    let population_cases: Vec<(PopulationSearchOptions, &str)> = vec![
        (
            PopulationSearchOptions {
                population: 1,
                ..Default::default()
            },
            "population",
        ),
        (
            PopulationSearchOptions {
                patience: 0,
                ..Default::default()
            },
            "patience",
        ),
        (
            PopulationSearchOptions {
                min_improvement: -0.1,
                ..Default::default()
            },
            "min_improvement",
        ),
        (
            PopulationSearchOptions {
                margin: f64::NAN,
                ..Default::default()
            },
            "margin",
        ),
        (
            PopulationSearchOptions {
                heading_spread: -1.0,
                ..Default::default()
            },
            "heading_spread",
        ),
        (
            PopulationSearchOptions {
                position_sigma: 0.0,
                ..Default::default()
            },
            "position_sigma",
        ),
        (
            PopulationSearchOptions {
                heading_sigma: f64::INFINITY,
                ..Default::default()
            },
            "heading_sigma",
        ),
        (
            PopulationSearchOptions {
                crossover: 1.5,
                ..Default::default()
            },
            "crossover",
        ),
        (
            PopulationSearchOptions {
                ik: SolverOptions {
                    dt: -1.0,
                    ..baseline_ik_options()
                },
                ..Default::default()
            },
            "dt",
        ),
    ];
    for (options, name) in population_cases {
        match PopulationSearch::new(&robot, options) {
            Err(err @ (Error::InvalidValue { .. } | Error::Shape { .. } | Error::NonFinite { .. })) => {
                let what = match &err {
                    Error::InvalidValue { what, .. } => what.clone(),
                    Error::Shape { what, .. } | Error::NonFinite { what, .. } => what.to_string(),
                    _ => unreachable!(),
                };
                assert!(what.ends_with(name), "{name}: {err}");
            }
            Err(other) => panic!("{name}: {other}"),
            Ok(_) => panic!("{name}: accepted"),
        }
    }
    // The value is named in the message.
    let err = GridSearch::new(
        &robot,
        GridSearchOptions {
            cell_size: -0.5,
            ..Default::default()
        },
    )
    .err()
    .map(|e| e.to_string())
    .unwrap_or_default();
    assert_eq!(
        err,
        "grid search option cell_size is -0.5, but must be positive and finite"
    );
    let err = PopulationSearch::new(
        &robot,
        PopulationSearchOptions {
            margin: -0.5,
            ..Default::default()
        },
    )
    .err()
    .map(|e| e.to_string())
    .unwrap_or_default();
    assert_eq!(
        err,
        "population search option margin is -0.5, but must be finite and >= 0"
    );
}

#[test]
fn a_fixed_base_robot_is_refused() {
    let arm = common::shipped("amigo.urdf", "amigo/grippoint_left", Base::Fixed);
    for result in [
        GridSearch::new(&arm, GridSearchOptions::default()).err(),
        PopulationSearch::new(&arm, PopulationSearchOptions::default()).err(),
    ] {
        assert!(matches!(result, Some(Error::FixedBaseRobot { .. })), "{result:?}");
    }
}

#[test]
fn the_result_does_not_depend_on_how_far_the_target_is_from_the_origin() {
    // Shifting the target and the costmap by the same offset shifts the base pose with them:
    // the grid is centred on the object, so nothing but the object's position matters.
    let robot = common::amigo();
    let shift = [3.0, -2.0];
    let task = can_task();
    let mut moved = *task.target();
    moved.translation += Vector3::new(shift[0], shift[1], 0.0);
    let moved = Task::new(moved).unwrap();
    let grid = GridSearch::new(&robot, GridSearchOptions::default()).unwrap();
    let a = grid.search(&task).unwrap();
    let b = grid.search(&moved).unwrap();
    assert!(a.valid && b.valid);
    assert!((b.base_pose[0] - a.base_pose[0] - shift[0]).abs() < 1e-9);
    assert!((b.base_pose[1] - a.base_pose[1] - shift[1]).abs() < 1e-9);
    assert_eq!(a.ik_calls, b.ik_calls);
    assert!((&a.arm_q - &b.arm_q).norm() < 1e-6);
}

#[test]
fn several_headings_per_cell_each_cost_an_ik_and_the_cell_keeps_the_best() {
    let robot = common::amigo();
    let task = can_task();
    let offsets = vec![-0.4, 0.0, 0.4];
    let options = GridSearchOptions {
        heading_offsets: offsets.clone(),
        restarts: 5,
        ..GridSearchOptions::default()
    };
    let grid = GridSearch::new(&robot, options).unwrap();
    let result = grid.search(&task).unwrap();
    check_result("three headings", &robot, &task, None, &result);
    assert_eq!(result.evaluated_poses % offsets.len(), 0);
    // The best pose's heading is one of the three around the one facing the object.
    let object = task.target().translation;
    let single = GridSearch::new(
        &robot,
        GridSearchOptions {
            restarts: 5,
            ..GridSearchOptions::default()
        },
    )
    .unwrap()
    .search(&task)
    .unwrap();
    // The same cell faces the object with the same heading in both searches: find it from
    // the single-heading search's offset between bearing and heading.
    let bearing = |pose: &[f64; 3]| (object.y - pose[1]).atan2(object.x - pose[0]);
    let facing_offset = bearing(&single.base_pose) - single.base_pose[2];
    let offset = bearing(&result.base_pose) - facing_offset - result.base_pose[2];
    let offset = (offset + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    assert!(
        offsets.iter().any(|o| (o + offset).abs() < 1e-9),
        "offset {offset}"
    );
}
