//! A straight approach ([`Task::with_approach`]): every property of a converged path checked by
//! FK here, a path from a configuration away from the target refused, bad offsets refused, and a
//! task without an approach solved as before.

mod common;

use basepose::{
    Base, DofKind, Error, Frame, Robot, Solver, SolverOptions, Status, Task, APPROACH_POSITION_TOLERANCE,
    APPROACH_PRISMATIC_STEP, APPROACH_REVOLUTE_STEP, APPROACH_ROTATION_TOLERANCE, APPROACH_STEP,
};
use common::{reachable_tasks, rotation_vector, shipped};
use nalgebra::{DVector, Vector3};

fn pr2() -> Robot {
    shipped("pr2.urdf", "l_gripper_tool_frame", Base::Planar)
}

/// Asserts every property of `path` for `task`'s approach, from FK of each row.
fn assert_path(robot: &Robot, task: &Task, q: &DVector<f64>, path: &[DVector<f64>]) {
    let target = task.target();
    let pre = task.pre_grasp();
    let offset = pre.translation - target.translation;
    assert_eq!(path.last(), Some(q), "the last row is q");
    let mut previous: Option<(&DVector<f64>, Vector3<f64>)> = None;
    for (k, row) in path.iter().enumerate() {
        assert_eq!(row.rows(0, 3), q.rows(0, 3), "row {k}: one base pose");
        assert!(robot.within_limits(row.as_slice()), "row {k}");
        let tip: Frame = robot.fk(row.as_slice()).unwrap();
        let s = ((tip.translation - target.translation).dot(&offset) / offset.norm_squared()).clamp(0.0, 1.0);
        let off = (tip.translation - (target.translation + s * offset)).norm();
        assert!(
            off <= APPROACH_POSITION_TOLERANCE,
            "row {k}: {off:e} m off the segment"
        );
        let angle = rotation_vector(&(target.rotation * tip.rotation.transpose())).norm();
        assert!(angle <= APPROACH_ROTATION_TOLERANCE, "row {k}: {angle:e} rad");
        if let Some((before, at)) = previous {
            assert!((tip.translation - at).norm() <= APPROACH_STEP + 2.0 * APPROACH_POSITION_TOLERANCE);
            for (i, dof) in robot.dofs().iter().enumerate().skip(3) {
                let bound = match dof.kind {
                    DofKind::Prismatic => APPROACH_PRISMATIC_STEP,
                    _ => APPROACH_REVOLUTE_STEP,
                };
                assert!((row[i] - before[i]).abs() <= bound, "row {k}, {}", dof.name);
            }
        }
        previous = Some((row, tip.translation));
    }
    let first = robot.fk(path[0].as_slice()).unwrap().translation;
    assert!(
        (first - pre.translation).norm() <= APPROACH_POSITION_TOLERANCE,
        "starts at the pre-grasp pose"
    );
}

#[test]
fn converged_paths_keep_the_tip_on_the_segment_and_the_base_still() {
    let robot = pr2();
    let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
    let mut converged = 0;
    for task in reachable_tasks(&robot, 8, 4) {
        let task = task.with_approach([-0.1, 0.0, 0.0]).unwrap();
        let solution = solver.solve(&task, robot.mid_configuration().as_slice()).unwrap();
        match &solution.approach_path {
            Some(path) => {
                assert!(solution.converged && path.len() == 11, "{} rows", path.len());
                assert_path(&robot, &task, &solution.q, path);
                converged += 1;
                // The same path from q, by the public continuation.
                let again = solver
                    .approach_path(&task, solution.q.as_slice())
                    .unwrap()
                    .unwrap();
                assert_path(&robot, &task, &solution.q, &again);
            }
            None => assert!(!solution.converged),
        }
    }
    assert!(converged >= 6, "{converged}/8");
}

#[test]
fn a_configuration_away_from_the_target_has_no_path() {
    let robot = pr2();
    let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
    let task = reachable_tasks(&robot, 1, 9)
        .remove(0)
        .with_approach([0.0, 0.0, -0.05])
        .unwrap();
    let plain = Task::new(*task.target()).unwrap();
    let solution = solver
        .solve(&plain, robot.mid_configuration().as_slice())
        .unwrap();
    assert!(solution.converged && solution.approach_path.is_none());
    assert!(solver
        .approach_path(&task, solution.q.as_slice())
        .unwrap()
        .is_some());
    let mut away = solution.q.clone();
    away[4] += 0.2;
    assert_eq!(solver.approach_path(&task, away.as_slice()).unwrap(), None);
}

#[test]
fn a_zero_approach_is_one_row_and_the_plain_answer() {
    let robot = pr2();
    let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
    let plain = reachable_tasks(&robot, 1, 2).remove(0);
    let start = robot.mid_configuration();
    let a = solver.solve(&plain, start.as_slice()).unwrap();
    let zero = plain.clone().with_approach([0.0; 3]).unwrap();
    let b = solver.solve(&zero, start.as_slice()).unwrap();
    assert_eq!((a.q.clone(), a.status), (b.q.clone(), b.status));
    assert_eq!(b.approach_path, Some(vec![a.q]));
    assert_eq!(Status::ApproachBlocked.name(), "approach_blocked");
}

#[test]
fn bad_offsets_are_refused_by_name() {
    let task = Task::new(Frame::identity()).unwrap();
    assert!(matches!(
        task.clone().with_approach([f64::NAN, 0.0, 0.0]),
        Err(Error::NonFinite { .. })
    ));
    match task.clone().with_approach([0.0, -1.5, 0.0]) {
        Err(err @ Error::InvalidValue { .. }) => assert!(err.to_string().contains("at most 1 m"), "{err}"),
        other => panic!("{other:?}"),
    }
    assert!(task.with_approach([0.0, 0.0, 1.0]).is_ok());
}

#[test]
fn a_fixed_base_arm_is_approached_from_its_plain_answer() {
    let robot = shipped("pr2.urdf", "l_gripper_tool_frame", Base::Fixed);
    let solver = Solver::new(&robot, SolverOptions::default()).unwrap();
    let mut q = robot.mid_configuration();
    q[1] += 0.3;
    let task = Task::new(robot.fk(q.as_slice()).unwrap())
        .unwrap()
        .with_approach([-0.05, 0.0, 0.0])
        .unwrap();
    let solution = solver.solve(&task, robot.mid_configuration().as_slice()).unwrap();
    assert!(solution.converged, "{:?}", solution.status);
    let path = solution.approach_path.as_ref().unwrap();
    assert_eq!(path.len(), 6);
    assert_eq!(path.last(), Some(&solution.q));
    let first = robot.fk(path[0].as_slice()).unwrap().translation;
    assert!((first - task.pre_grasp().translation).norm() <= APPROACH_POSITION_TOLERANCE);
}
