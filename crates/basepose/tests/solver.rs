//! The solver on its own: options, the base region, moving out of obstacles, bisection.

mod common;

use basepose::{bisect_free_fraction, Base, BaseBox, Error, FreeSpace, Solver, SolverOptions, Status, Task};
use rand::rngs::SmallRng;
use rand::SeedableRng;

/// Free everywhere but inside a few discs.
struct Discs(Vec<([f64; 2], f64)>);

impl FreeSpace for Discs {
    fn is_free(&self, x: f64, y: f64) -> bool {
        self.0.iter().all(|(c, r)| (x - c[0]).hypot(y - c[1]) > *r)
    }
}

#[test]
fn bisection_stops_within_the_tolerance_just_outside_the_obstacle() {
    let wall = Discs(vec![([1.0, 0.0], 0.5)]);
    let s = bisect_free_fraction(&wall, [0.0, 0.0], [1.0, 0.0], 1e-3);
    let x = s * 1.0;
    assert!(wall.is_free(x, 0.0));
    assert!((0.5 - x) <= 1e-3 && x < 0.5, "stopped at {x}");
    assert_eq!(bisect_free_fraction(&wall, [0.0, 0.0], [0.2, 0.3], 1e-3), 1.0);
}

#[test]
fn no_iterate_ever_puts_the_base_in_an_obstacle() {
    let robot = common::amigo();
    let mut rng = SmallRng::seed_from_u64(99);
    let options = SolverOptions {
        record: true,
        ..SolverOptions::default()
    };
    let mut converged = 0;
    let total = 60;
    for seed in 0..total {
        // Obstacles between the start (the origin) and the goal's base.
        let goal = robot
            .random_configuration(
                &mut rng,
                &BaseBox {
                    x: [1.0, 2.0],
                    y: [-1.0, 1.0],
                },
            )
            .unwrap();
        let discs = Discs(vec![
            ([0.5 * goal[0], 0.5 * goal[1]], 0.3),
            ([goal[0] + 0.6, goal[1]], 0.2 + 0.01 * (seed % 5) as f64),
        ]);
        if !discs.is_free(goal[0], goal[1]) {
            continue;
        }
        let solver = Solver::new(&robot, options.clone())
            .unwrap()
            .with_free_space(&discs);
        let task = Task::new(robot.fk(goal.as_slice()).unwrap()).unwrap();
        let solution = solver.solve(&task, robot.mid_configuration().as_slice()).unwrap();
        for row in &solution.trace {
            assert!(
                discs.is_free(row.q[0], row.q[1]),
                "seed {seed}: base at ({}, {})",
                row.q[0],
                row.q[1]
            );
        }
        assert!(discs.is_free(solution.q[0], solution.q[1]));
        converged += usize::from(solution.converged);
    }
    assert!(converged as f64 >= 0.9 * total as f64, "{converged} of {total}");
}

#[test]
fn a_start_in_an_obstacle_is_refused_or_moved_out() {
    let robot = common::amigo();
    let disc = Discs(vec![([0.0, 0.0], 0.4)]);
    let goal = robot
        .fk(&[1.5, 0.3, 0.2, 0.25, -0.8, 0.1, 0.2, 1.2, 0.1, 0.0, 0.0])
        .unwrap();
    let task = Task::new(goal).unwrap();
    let q0 = robot.mid_configuration();
    let strict = Solver::new(&robot, SolverOptions::default())
        .unwrap()
        .with_free_space(&disc);
    assert!(matches!(
        strict.solve(&task, q0.as_slice()),
        Err(Error::StartInObstacle { .. })
    ));
    let options = SolverOptions {
        move_out_of_obstacle: true,
        ..SolverOptions::default()
    };
    let lenient = Solver::new(&robot, options).unwrap().with_free_space(&disc);
    let solution = lenient.solve(&task, q0.as_slice()).unwrap();
    assert!(solution.converged);
    let nowhere = Discs(vec![([0.0, 0.0], 100.0)]);
    let options = SolverOptions {
        move_out_of_obstacle: true,
        ..SolverOptions::default()
    };
    let trapped = Solver::new(&robot, options).unwrap().with_free_space(&nowhere);
    assert!(matches!(
        trapped.solve(&task, q0.as_slice()),
        Err(Error::NoFreeSpace { .. })
    ));
}

#[test]
fn a_goal_whose_base_pose_is_blocked_is_not_claimed_converged() {
    let robot = common::amigo();
    // The goal needs the base at (1.5, 0.3); a large disc there makes every nearby base blocked.
    let goal = robot
        .fk(&[1.5, 0.3, 0.2, 0.25, -0.8, 0.1, 0.2, 1.2, 0.1, 0.0, 0.0])
        .unwrap();
    let blocked = Discs(vec![([1.7, 0.3], 1.3)]);
    let options = SolverOptions {
        max_iterations: 150,
        ..SolverOptions::default()
    };
    let solver = Solver::new(&robot, options).unwrap().with_free_space(&blocked);
    let q0 = [-0.2, 0.0, 0.0, 0.25, -0.8, 0.0, 0.0, 1.1, 0.0, 0.0, 0.0];
    let solution = solver.solve(&Task::new(goal).unwrap(), &q0).unwrap();
    assert!(!solution.converged);
    assert_eq!(solution.status, Status::BaseBlocked);
    assert!(blocked.is_free(solution.q[0], solution.q[1]));
}

/// A solve that does not converge says why: out of reach (too high for any base pose), out of
/// iterations while still improving, joints held at their limits (a fixed-base arm asked to go
/// beyond its joint range).
#[test]
fn a_failed_solve_is_diagnosed() {
    let robot = common::amigo();
    let [low, high] = robot.tip_height_bounds().unwrap();
    assert!(low < 0.5 && (1.5..3.0).contains(&high), "{low} {high}");
    let at = |x: f64, y: f64, z: f64| {
        Task::new(basepose::Frame {
            rotation: nalgebra::Matrix3::identity(),
            translation: nalgebra::Vector3::new(x, y, z),
        })
        .unwrap()
    };
    let q0 = robot.mid_configuration();
    let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
    let too_high = solver.solve(&at(0.5, 0.0, high + 0.1), q0.as_slice()).unwrap();
    assert_eq!(too_high.status, Status::OutOfReach);
    let few = SolverOptions {
        max_iterations: 3,
        ..SolverOptions::default()
    };
    let far = Solver::new(&robot, few)
        .unwrap()
        .solve(&at(20.0, 5.0, 0.8), q0.as_slice())
        .unwrap();
    assert_eq!(far.status, Status::MaxIterations);
    // The arm alone (fixed base), asked for a point beside its shoulder that needs the base.
    let arm = common::shipped("amigo.urdf", "amigo/grippoint_left", Base::Fixed);
    let arm_solver = Solver::new(&arm, SolverOptions::default()).unwrap();
    let beside = arm_solver
        .solve(&at(0.0, 0.9, 0.9), arm.mid_configuration().as_slice())
        .unwrap();
    assert!(!beside.converged);
    assert!(
        matches!(beside.status, Status::JointLimits | Status::Stalled),
        "{:?}",
        beside.status
    );
    for status in Status::ALL {
        assert!(!status.description().is_empty() && status.to_string() == status.name());
    }
}

/// The height bounds hold every height the tip takes over random configurations, for both arms
/// of both shipped robots.
#[test]
fn the_tip_height_bounds_contain_every_reached_height() {
    for (file, tips) in common::SHIPPED {
        for tip in *tips {
            let robot = common::shipped(file, tip, Base::Planar);
            let [low, high] = robot.tip_height_bounds().unwrap();
            let mut rng = SmallRng::seed_from_u64(11);
            let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
            for _ in 0..5000 {
                let q = robot.random_configuration(&mut rng, &BaseBox::default()).unwrap();
                let z = robot.fk(q.as_slice()).unwrap().translation.z;
                lowest = lowest.min(z);
                highest = highest.max(z);
            }
            assert!(
                low <= lowest && highest <= high,
                "{tip}: [{low}, {high}] vs [{lowest}, {highest}]"
            );
            // Not uselessly loose: within 0.6 m of what sampling reaches.
            assert!(high - highest < 0.6, "{tip}: {high} vs {highest}");
        }
    }
}

/// A solution's heading is wrapped into (-pi, pi], and its FK is the same as unwrapped.
#[test]
fn the_solved_heading_is_wrapped() {
    let robot = common::amigo();
    let mut q = robot.mid_configuration();
    q[2] = 3.0;
    let goal = robot.fk(q.as_slice()).unwrap();
    let mut q0 = robot.mid_configuration();
    q0[2] = 3.0 + 4.0 * std::f64::consts::PI; // two turns further
    let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
    let solution = solver.solve(&Task::new(goal).unwrap(), q0.as_slice()).unwrap();
    assert!(solution.converged);
    let theta = solution.base_pose().unwrap()[2];
    assert!(theta > -std::f64::consts::PI && theta <= std::f64::consts::PI);
    assert!((theta - 3.0).abs() < 1e-4, "{theta}");
    let tip = robot.fk(solution.q.as_slice()).unwrap();
    assert!((tip.translation - goal.translation).norm() < 1e-5);
}

#[test]
fn options_out_of_range_are_named() {
    let robot = common::amigo();
    let cases: Vec<(SolverOptions, &str)> = vec![
        (
            SolverOptions {
                weights: Some(vec![1.0; 3]),
                ..SolverOptions::default()
            },
            "weights",
        ),
        (
            SolverOptions {
                dt: f64::NAN,
                ..SolverOptions::default()
            },
            "dt",
        ),
        (
            SolverOptions {
                joint_limit_gain: basepose::JointLimitGain::Uniform(-1.0),
                ..SolverOptions::default()
            },
            "joint_limit_gain",
        ),
    ];
    for (options, name) in cases {
        match Solver::new(&robot, options) {
            Err(Error::InvalidValue { what, .. }) => assert_eq!(what, format!("solver option {name}")),
            Err(Error::Shape { what, .. }) => assert_eq!(what, name),
            other => panic!("{name}: {:?}", other.err()),
        }
    }
}

#[test]
fn a_fixed_base_robot_solves_with_the_arm_alone() {
    let robot = common::shipped("pr2.urdf", "r_gripper_tool_frame", Base::Fixed);
    let goal = robot.fk(&[0.2, -0.5, 0.3, -0.8, -1.0, 0.5, -0.6, 0.7]).unwrap();
    let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
    let solution = solver
        .solve(&Task::new(goal).unwrap(), robot.mid_configuration().as_slice())
        .unwrap();
    assert!(solution.converged, "{solution:?}");
}

/// `solve_many` gives exactly the solutions of one `solve` per task, whatever the thread count,
/// with one shared start or one start per task, and reports each task's error in its place.
#[test]
fn solve_many_equals_one_solve_per_task_for_any_thread_count() {
    let robot = common::amigo();
    let tasks = common::reachable_tasks(&robot, 40, 21);
    let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
    let shared = vec![robot.mid_configuration()];
    let serial: Vec<_> = tasks
        .iter()
        .map(|t| solver.solve(t, shared[0].as_slice()).unwrap())
        .collect();
    for threads in [None, Some(1), Some(2), Some(3)] {
        let batch = solver.solve_many(&tasks, &shared, threads, None).unwrap();
        assert_eq!(batch.len(), tasks.len());
        for (one, many) in serial.iter().zip(&batch) {
            let many = many.as_ref().unwrap();
            assert_eq!(one.q, many.q, "threads {threads:?}");
            assert_eq!(one.iterations, many.iterations);
            assert_eq!(one.converged, many.converged);
        }
    }
    let mut starts = vec![robot.mid_configuration(); tasks.len()];
    starts[7] = nalgebra::DVector::from_element(robot.dof(), f64::NAN);
    let progress = std::sync::atomic::AtomicUsize::new(0);
    let batch = solver
        .solve_many(&tasks, &starts, Some(2), Some(&progress))
        .unwrap();
    assert_eq!(progress.into_inner(), tasks.len());
    assert!(batch[7].is_err(), "a NaN start is refused in its own slot");
    assert!(batch.iter().enumerate().all(|(i, r)| i == 7 || r.is_ok()));
    assert!(matches!(
        solver.solve_many(&tasks, &starts[..2], None, None),
        Err(Error::Shape { .. })
    ));
    assert!(matches!(
        solver.solve_many(&tasks, &shared, Some(0), None),
        Err(Error::InvalidValue { .. })
    ));
}

/// `solve_many` called from inside a rayon job (a caller scoring several objects in parallel, each
/// with a batch of grasps) finishes with the same results, on the global pool and on its own.
#[test]
fn solve_many_nested_in_rayon_jobs_finishes_with_the_same_results() {
    use rayon::prelude::*;
    let robot = common::amigo();
    let tasks = common::reachable_tasks(&robot, 12, 22);
    let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
    let starts = vec![robot.mid_configuration()];
    let serial: Vec<_> = tasks
        .iter()
        .map(|t| solver.solve(t, starts[0].as_slice()).unwrap().q)
        .collect();
    for threads in [None, Some(2)] {
        let batches: Vec<Vec<_>> = (0..4)
            .into_par_iter()
            .map(|_| {
                solver
                    .solve_many(&tasks, &starts, threads, None)
                    .unwrap()
                    .into_iter()
                    .map(|s| s.unwrap().q)
                    .collect()
            })
            .collect();
        assert!(
            batches.iter().all(|batch| *batch == serial),
            "threads {threads:?}"
        );
    }
}

/// A stalled attempt gives way only to a start that exists: a fixed base has no restarts, so a
/// solve towards an unreachable target uses its whole budget instead of stopping at the first
/// stall with `MaxIterations`.
#[test]
fn a_stall_without_another_start_keeps_iterating() {
    let arm = common::shipped("amigo.urdf", "amigo/grippoint_left", Base::Fixed);
    let far = Task::new(basepose::Frame {
        rotation: nalgebra::Matrix3::identity(),
        translation: nalgebra::Vector3::new(3.0, 0.0, 0.8),
    })
    .unwrap();
    let options = SolverOptions {
        max_iterations: 300,
        ..SolverOptions::default()
    };
    let solution = Solver::new(&arm, options)
        .unwrap()
        .solve(&far, arm.mid_configuration().as_slice())
        .unwrap();
    assert!(!solution.converged);
    assert_eq!((solution.iterations, solution.restarts), (300, 0));
    assert_eq!(solution.base_pose(), None, "a fixed base has no base pose");
}

/// An unreachable target with a huge budget: the interrupt is asked every
/// `INTERRUPT_CHECK_INTERVAL` iterations and ends the solve with `Error::Interrupted`.
#[test]
fn an_interrupt_stops_a_long_solve_within_one_check_interval() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let robot = common::amigo();
    // 1.9 m up: above the arm's reach, though within its height bounds, so it iterates on.
    let task = Task::new(basepose::Frame {
        rotation: nalgebra::Matrix3::identity(),
        translation: nalgebra::Vector3::new(0.5, 0.0, 1.9),
    })
    .unwrap();
    let asked = AtomicUsize::new(0);
    let stop_on_third = || asked.fetch_add(1, Ordering::Relaxed) >= 2;
    let options = SolverOptions {
        max_iterations: basepose::MAX_ITERATIONS,
        ..SolverOptions::default()
    };
    let solver = Solver::new(&robot, options)
        .unwrap()
        .with_interrupt(&stop_on_third);
    let q0 = robot.mid_configuration();
    let err = solver.solve(&task, q0.as_slice()).unwrap_err();
    assert!(matches!(err, Error::Interrupted), "{err}");
    assert_eq!(asked.load(Ordering::Relaxed), 3);
    // Never asked, the same solve runs to its budget.
    let bounded = SolverOptions {
        max_iterations: 3 * basepose::INTERRUPT_CHECK_INTERVAL,
        ..SolverOptions::default()
    };
    let solution = Solver::new(&robot, bounded)
        .unwrap()
        .solve(&task, q0.as_slice())
        .unwrap();
    assert!(!solution.converged && solution.iterations == 3 * basepose::INTERRUPT_CHECK_INTERVAL);
}

/// A batch stops taking tasks once interrupted: the tasks not yet started report
/// `Error::Interrupted`, the finished ones keep their solutions.
#[test]
fn an_interrupted_batch_reports_the_tasks_it_did_not_start() {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let robot = common::amigo();
    // Enough tasks (about 0.1 s on two threads) that the batch is still running when this
    // thread, competing with both workers for the cores, gets to set the flag.
    let tasks = common::reachable_tasks(&robot, 20_000, 5);
    let stop = AtomicBool::new(false);
    let solver = Solver::new(&robot, SolverOptions::default())
        .unwrap()
        .with_interrupt(&stop);
    let done = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        let batch = scope.spawn(|| {
            solver
                .solve_many(&tasks, &[robot.mid_configuration()], Some(2), Some(&done))
                .unwrap()
        });
        while done.load(Ordering::Relaxed) < 20 {
            std::thread::yield_now();
        }
        stop.store(true, Ordering::Relaxed);
        let results = batch.join().unwrap();
        let solved = results.iter().filter(|r| r.is_ok()).count();
        assert!((20..tasks.len()).contains(&solved), "{solved} solved");
        assert!(results
            .iter()
            .all(|r| matches!(r, Ok(s) if s.converged) || matches!(r, Err(Error::Interrupted))));
    });
}

#[test]
fn a_time_limit_stops_a_solve_and_a_target_above_every_height_ends_at_once() {
    let robot = common::amigo();
    let at = |z: f64| {
        Task::new(basepose::Frame {
            rotation: nalgebra::Matrix3::identity(),
            translation: nalgebra::Vector3::new(2.0, 0.0, z),
        })
        .unwrap()
    };
    let q0 = robot.mid_configuration();
    let hurried = SolverOptions {
        time_limit: Some(1e-9),
        ..SolverOptions::default()
    };
    let stopped = Solver::new(&robot, hurried)
        .unwrap()
        .solve(&at(1.9), q0.as_slice())
        .unwrap();
    assert_eq!(stopped.status, Status::TimeLimit);
    assert!(stopped.iterations <= 1 && !stopped.converged);
    let plain = Solver::new(&robot, SolverOptions::default()).unwrap();
    assert!(plain.solve(&at(1.9), q0.as_slice()).unwrap().iterations > 100);
    let high = plain.solve(&at(4.0), q0.as_slice()).unwrap();
    assert_eq!(
        (high.status, high.iterations, high.restarts),
        (Status::OutOfReach, 0, 0)
    );
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let options = SolverOptions {
            time_limit: Some(bad),
            ..SolverOptions::default()
        };
        assert!(Solver::new(&robot, options).is_err(), "{bad}");
    }
}
