//! One base pose for several targets ([`SharedBase`]): every target verified by FK, the shared
//! DoFs equal across targets, an infeasible set reported target by target.

mod common;

use basepose::{
    Base, BaseRegion, Costmap, Error, Frame, Robot, SharedBase, SharedBaseSolution, Sharing, SolverOptions,
    Task,
};
use common::{amigo, shipped};
use nalgebra::{DVector, Vector3};
use rand::SeedableRng;

/// The FK error of every target, computed from the robots independently of the solver.
fn fk_errors(robots: &[&Robot], tasks: &[Task], solution: &SharedBaseSolution) -> Vec<f64> {
    robots
        .iter()
        .zip(tasks)
        .zip(&solution.configurations)
        .map(|((robot, task), q)| {
            let tip = robot.fk(q.as_slice()).unwrap();
            let target = task.target();
            let rotation = target.rotation * tip.rotation.transpose();
            let angle = common::rotation_vector(&rotation).norm();
            (target.translation - tip.translation).norm().hypot(angle)
        })
        .collect()
}

/// Random targets that one base pose reaches: FK of random arm configurations at one base pose.
fn targets_from_one_base(robot: &Robot, count: usize, seed: u64) -> Vec<Task> {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    let base = [0.4, -0.3, 0.7];
    (0..count)
        .map(|_| {
            let mut q = robot
                .random_configuration(&mut rng, &basepose::BaseBox::default())
                .unwrap();
            q[0] = base[0];
            q[1] = base[1];
            q[2] = base[2];
            Task::new(robot.fk(q.as_slice()).unwrap()).unwrap()
        })
        .collect()
}

#[test]
fn targets_reached_one_after_another_share_the_base_and_nothing_else() {
    let robot = amigo();
    for (count, seed) in [(2, 1), (3, 2), (4, 3)] {
        let tasks = targets_from_one_base(&robot, count, seed);
        let robots = vec![&robot; count];
        let shared = SharedBase::new(&robots, &tasks, Sharing::Sequential, SolverOptions::default()).unwrap();
        assert_eq!(shared.dof(), 3 + count * (robot.dof() - 3));
        let solution = shared.solve(&shared.default_start().unwrap()).unwrap();
        assert!(solution.converged, "{count} targets: {}", solution.description());
        for error in fk_errors(&robots, &tasks, &solution) {
            assert!(error < 1e-5, "{count} targets: FK error {error}");
        }
        for q in &solution.configurations {
            assert_eq!(q.rows(0, 3), solution.q.rows(0, 3));
            assert!(robot.within_limits(q.as_slice()));
        }
        assert!(solution.reached.iter().all(|&r| r) && solution.reachable_alone.is_empty());
        // The torso is the target's own: the configurations differ beyond the base.
        assert!(solution.configurations[0].rows(3, 8) != solution.configurations[1].rows(3, 8));
    }
}

#[test]
fn targets_held_at_once_share_every_common_joint() {
    for (file, left, right) in [
        ("amigo.urdf", "amigo/grippoint_left", "amigo/grippoint_right"),
        ("pr2.urdf", "l_gripper_tool_frame", "r_gripper_tool_frame"),
    ] {
        let (l, r) = (
            shipped(file, left, Base::Planar),
            shipped(file, right, Base::Planar),
        );
        let mut rng = rand::rngs::SmallRng::seed_from_u64(7);
        for trial in 0..3 {
            // One whole-robot configuration: both grippers' poses from it.
            let ql = l
                .random_configuration(&mut rng, &basepose::BaseBox::default())
                .unwrap();
            let mut qr = r
                .random_configuration(&mut rng, &basepose::BaseBox::default())
                .unwrap();
            for (j, name) in r.joint_names().iter().enumerate() {
                if let Some(i) = l.joint_names().iter().position(|n| n == name) {
                    qr[j] = ql[i];
                }
            }
            let tasks = [
                Task::new(l.fk(ql.as_slice()).unwrap()).unwrap(),
                Task::new(r.fk(qr.as_slice()).unwrap()).unwrap(),
            ];
            let robots = [&l, &r];
            let shared =
                SharedBase::new(&robots, &tasks, Sharing::Simultaneous, SolverOptions::default()).unwrap();
            let common = l
                .joint_names()
                .iter()
                .filter(|n| r.joint_names().contains(n))
                .count();
            assert_eq!(shared.dof(), l.dof() + r.dof() - common, "{file}");
            let solution = shared.solve(&shared.default_start().unwrap()).unwrap();
            assert!(
                solution.converged,
                "{file} trial {trial}: {}",
                solution.description()
            );
            for error in fk_errors(&robots, &tasks, &solution) {
                assert!(error < 1e-5, "{file} trial {trial}: FK error {error}");
            }
            let (a, b) = (&solution.configurations[0], &solution.configurations[1]);
            for (j, name) in r.joint_names().iter().enumerate() {
                if let Some(i) = l.joint_names().iter().position(|n| n == name) {
                    assert_eq!(a[i], b[j], "{file}: shared joint {name}");
                }
            }
        }
    }
}

#[test]
fn two_targets_four_metres_apart_are_reported_unreached_and_each_reachable_alone() {
    let robot = amigo();
    let mut q = robot.mid_configuration();
    let first = robot.fk(q.as_slice()).unwrap();
    q[0] = 4.0;
    let second = robot.fk(q.as_slice()).unwrap();
    let tasks = [Task::new(first).unwrap(), Task::new(second).unwrap()];
    for sharing in [Sharing::Sequential, Sharing::Simultaneous] {
        let options = SolverOptions {
            max_iterations: 300,
            ..SolverOptions::default()
        };
        let shared = SharedBase::new(&[&robot, &robot], &tasks, sharing, options).unwrap();
        let solution = shared.solve(&shared.default_start().unwrap()).unwrap();
        assert!(!solution.converged, "{sharing:?}");
        assert!(!solution.unreached().is_empty());
        assert_eq!(solution.reachable_alone, vec![true, true], "{sharing:?}");
        let description = solution.description();
        assert!(
            description.contains("no one base pose reaches all the targets"),
            "{description}"
        );
        // The errors reported are those of FK at the returned configurations.
        let errors = fk_errors(&[&robot, &robot], &tasks, &solution);
        for (t, error) in errors.iter().enumerate() {
            let reported = solution.position_errors[t].hypot(solution.rotation_errors[t]);
            assert!((error - reported).abs() < 1e-9, "{error} vs {reported}");
            assert_eq!(solution.reached[t], *error < 1e-5);
        }
    }
}

#[test]
fn an_unreachable_target_is_named_as_unreachable_even_alone() {
    let robot = amigo();
    let reachable = robot.fk(robot.mid_configuration().as_slice()).unwrap();
    let too_high = Frame {
        translation: Vector3::new(0.5, 0.0, 4.0),
        ..reachable
    };
    let tasks = [Task::new(reachable).unwrap(), Task::new(too_high).unwrap()];
    let options = SolverOptions {
        max_iterations: 200,
        ..SolverOptions::default()
    };
    let shared = SharedBase::new(&[&robot, &robot], &tasks, Sharing::Sequential, options).unwrap();
    let solution = shared.solve(&shared.default_start().unwrap()).unwrap();
    assert!(!solution.converged);
    assert_eq!(solution.status, basepose::Status::OutOfReach);
    // The reachable target may be missed too (the other pulls the base away), but only the
    // unreachable one is out of reach alone.
    assert!(solution.unreached().contains(&1));
    assert_eq!(solution.reachable_alone, vec![true, false]);
    assert!(solution.description().contains("not even alone: target(s) 1"));
}

#[test]
fn the_base_stays_free_on_a_costmap() {
    let robot = amigo();
    // A wall at x = 1.0-1.2 m; targets just beyond it, reachable over it from its near side only
    // if the base keeps out of the wall's inflation.
    let (w, h) = (80, 60);
    let blocked: Vec<bool> = (0..w * h).map(|i| (20..24).contains(&(i % w))).collect();
    let map = Costmap::from_bools(w, h, 0.05, [0.0, 0.0], &blocked)
        .unwrap()
        .inflate_footprint(&robot.base_footprint().unwrap(), 0.05)
        .unwrap();
    let tasks: Vec<Task> = [1.45, 1.75]
        .iter()
        .map(|&y| {
            Task::new(Frame::from_position_quaternion([1.1, y, 0.9], [0.0, 0.0, 0.0, 1.0]).unwrap()).unwrap()
        })
        .collect::<Vec<_>>()
        .into_iter()
        .map(|t| {
            t.with_free(&[basepose::TaskAxis::Yaw], basepose::AxesFrame::World)
                .unwrap()
        })
        .collect();
    let shared = SharedBase::new(
        &[&robot, &robot],
        &tasks,
        Sharing::Sequential,
        SolverOptions::default(),
    )
    .unwrap()
    .within(BaseRegion::Free(&map));
    let solution = shared.solve(&shared.default_start().unwrap()).unwrap();
    assert!(solution.converged, "{}", solution.description());
    let [x, y, _] = solution.base_pose();
    assert!(map.is_free(x, y));
    assert!(solution.costmap_queries > 0);
}

#[test]
fn merge_and_split_invert_each_other_and_conflicting_shared_values_are_refused() {
    let (l, r) = (
        shipped("amigo.urdf", "amigo/grippoint_left", Base::Planar),
        shipped("amigo.urdf", "amigo/grippoint_right", Base::Planar),
    );
    let tasks = targets_from_one_base(&l, 2, 4);
    let shared = SharedBase::new(&[&l, &r], &tasks, Sharing::Simultaneous, SolverOptions::default()).unwrap();
    let q = DVector::from_fn(shared.dof(), |i, _| 0.01 * i as f64);
    let parts = shared.split(&q);
    assert_eq!(shared.merge(&parts).unwrap(), q);
    let mut conflicting = parts.clone();
    conflicting[1][3] += 0.1; // the torso, shared
    let err = shared.merge(&conflicting).unwrap_err();
    assert!(err.to_string().contains("torso_joint"), "{err}");
    assert!(matches!(shared.merge(&parts[..1]), Err(Error::Shape { .. })));
}

#[test]
fn robots_that_cannot_share_a_base_are_refused_by_name() {
    let amigo = amigo();
    let pr2 = shipped("pr2.urdf", "l_gripper_tool_frame", Base::Planar);
    let tasks = targets_from_one_base(&amigo, 2, 5);
    let err = SharedBase::new(
        &[&amigo, &pr2],
        &tasks,
        Sharing::Sequential,
        SolverOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(err, Error::IncompatibleRobots { index: 1, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("root link"), "{err}");
    let fixed = shipped("amigo.urdf", "amigo/grippoint_left", Base::Fixed);
    let err = SharedBase::new(
        &[&amigo, &fixed],
        &tasks,
        Sharing::Sequential,
        SolverOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::FixedBaseRobot { .. }), "{err:?}");
    let err = SharedBase::new(&[&amigo], &tasks, Sharing::Sequential, SolverOptions::default()).unwrap_err();
    assert!(matches!(err, Error::Shape { what: "robots", .. }), "{err:?}");
    let err = SharedBase::new(&[], &[], Sharing::Sequential, SolverOptions::default()).unwrap_err();
    assert!(matches!(err, Error::Shape { what: "targets", .. }), "{err:?}");
}

#[test]
fn a_time_limit_stops_a_shared_base_solve_with_its_best_attempt() {
    let robot = amigo();
    let unreachable = |x: f64| Frame {
        translation: Vector3::new(x, 0.0, 1.9), // above the arm's reach, within its height bounds
        ..robot.fk(robot.mid_configuration().as_slice()).unwrap()
    };
    let tasks = [
        Task::new(unreachable(1.0)).unwrap(),
        Task::new(unreachable(-1.0)).unwrap(),
    ];
    let options = SolverOptions {
        time_limit: Some(1e-9),
        ..SolverOptions::default()
    };
    let shared = SharedBase::new(&[&robot, &robot], &tasks, Sharing::Sequential, options).unwrap();
    let solution = shared.solve(&shared.default_start().unwrap()).unwrap();
    assert_eq!(solution.status, basepose::Status::TimeLimit);
    assert!(
        solution.iterations <= 1 && solution.restarts == 0,
        "{}",
        solution.iterations
    );
}
