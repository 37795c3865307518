//! The best of several candidates ([`BestOf`]): each solution is that of a solve of its own, the
//! ranking follows the score, travel is the drive and not the straight line, early exit chooses
//! what a full solve chooses.

mod common;

use basepose::{
    AxesFrame, Base, BaseRegion, BestOf, Candidate, Costmap, Error, Frame, Outcome, Rank, ReachableSpace,
    Robot, Solver, SolverOptions, Task, TaskAxis, TravelField,
};
use common::shipped;

fn can(x: f64, y: f64, z: f64, yaw: f64) -> Task {
    let (s, c) = (0.5 * yaw).sin_cos();
    let target = Frame::from_position_quaternion([x, y, z], [0.0, 0.0, s, c]).unwrap();
    Task::new(target).unwrap()
}

fn arms() -> (Robot, Robot) {
    (
        shipped("amigo.urdf", "amigo/grippoint_left", Base::Planar),
        shipped("amigo.urdf", "amigo/grippoint_right", Base::Planar),
    )
}

#[test]
fn each_candidate_is_solved_as_alone_and_the_ranking_follows_h() {
    let (left, right) = arms();
    let mut candidates = Vec::new();
    for robot in [&left, &right] {
        for yaw in [0.0, 0.6, -0.6] {
            candidates.push(Candidate {
                robot,
                task: can(1.5, 0.2, 0.8, yaw),
            });
        }
    }
    let choice = BestOf::new(&candidates, SolverOptions::default())
        .solve(Some(2), None)
        .unwrap();
    for (candidate, outcome) in candidates.iter().zip(&choice.outcomes) {
        let solver = Solver::new(candidate.robot, SolverOptions::default()).unwrap();
        let alone = solver
            .solve(&candidate.task, candidate.robot.mid_configuration().as_slice())
            .unwrap();
        assert_eq!(outcome.solution(), Some(&alone));
    }
    let best = choice.best.unwrap();
    assert_eq!(choice.ranking[0], best);
    let cost = |i: usize| choice.outcomes[i].solution().unwrap().joint_limit_cost;
    assert!(choice.ranking.windows(2).all(|w| cost(w[0]) <= cost(w[1])));
    for (i, outcome) in choice.outcomes.iter().enumerate() {
        let converged = outcome.solution().unwrap().converged;
        assert_eq!(choice.ranking.contains(&i), converged);
        assert_eq!(choice.scores[i].is_finite(), converged);
        if converged {
            assert_eq!(choice.scores[i], cost(i));
        }
    }
    assert_eq!(choice.best_solution().unwrap().joint_limit_cost, cost(best));
}

/// The room of `reachable.rs` without its counter: a wall at x = 3.0-3.1 m with a door at its top.
fn room_with_door() -> Costmap {
    let (width, height) = (96, 80);
    let blocked: Vec<bool> = (0..width * height)
        .map(|i| {
            let (r, c) = (i / width, i % width);
            let border = !(2..78).contains(&r) || !(2..94).contains(&c);
            border || ((60..62).contains(&c) && r < 50)
        })
        .collect();
    Costmap::from_bools(width, height, 0.05, [0.0, 0.0], &blocked).unwrap()
}

/// Two objects: one just beyond the wall (near in a straight line, a long drive through the
/// door), one farther on the robot's side. The straight line prefers the first; the drive, the
/// second.
#[test]
fn travel_is_the_drive_around_the_wall_not_the_straight_line() {
    let (left, _) = arms();
    let map = room_with_door()
        .inflate_footprint(&left.base_footprint().unwrap(), 0.05)
        .unwrap();
    let yaw_free = |task: Task| task.with_free(&[TaskAxis::Yaw], AxesFrame::World).unwrap();
    let candidates = [
        Candidate {
            robot: &left,
            task: yaw_free(can(3.9, 1.0, 0.8, 0.0)),
        },
        Candidate {
            robot: &left,
            task: yaw_free(can(0.6, 3.3, 0.8, 0.0)),
        },
    ];
    let here = [2.4, 1.0];
    let choose = |region| {
        BestOf::new(&candidates, SolverOptions::default())
            .within(region)
            .rank(Rank::TRAVEL)
            .current_base(here)
            .solve(Some(1), None)
            .unwrap()
    };
    let choice = choose(BaseRegion::Free(&map));
    assert_eq!(choice.ranking.len(), 2, "{:?}", choice.scores);
    assert_eq!(choice.best, Some(1));
    let field = TravelField::new(&map, here).unwrap();
    for (i, outcome) in choice.outcomes.iter().enumerate() {
        let [x, y, _] = outcome.solution().unwrap().base_pose().unwrap();
        assert_eq!(choice.scores[i], field.distance_to(x, y));
        assert!(choice.scores[i] >= (x - here[0]).hypot(y - here[1]));
    }
    let [x0, y0, _] = choice.outcomes[0].solution().unwrap().base_pose().unwrap();
    let [x1, y1, _] = choice.outcomes[1].solution().unwrap().base_pose().unwrap();
    assert!((x0 - here[0]).hypot(y0 - here[1]) < (x1 - here[0]).hypot(y1 - here[1]));
    // The same with the base kept in the region reachable from here: the same drives.
    let region = ReachableSpace::new(&map, here).unwrap();
    let within = choose(BaseRegion::Reachable(&region));
    assert_eq!(within.best, Some(1));
}

#[test]
fn clearance_ranks_by_the_costmaps_clearance_at_the_base() {
    let (left, right) = arms();
    let map = room_with_door()
        .inflate_footprint(&left.base_footprint().unwrap(), 0.05)
        .unwrap();
    let candidates: Vec<Candidate> = [(&left, 2.2), (&right, 2.2), (&left, 0.9), (&right, 3.4)]
        .into_iter()
        .map(|(robot, y)| Candidate {
            robot,
            task: can(1.6, y, 0.8, 0.0)
                .with_free(&[TaskAxis::Yaw], AxesFrame::World)
                .unwrap(),
        })
        .collect();
    let choice = BestOf::new(&candidates, SolverOptions::default())
        .within(BaseRegion::Free(&map))
        .rank(Rank::CLEARANCE)
        .solve(None, None)
        .unwrap();
    let clearance = |i: usize| {
        let [x, y, _] = choice.outcomes[i].solution().unwrap().base_pose().unwrap();
        map.clearance(x, y)
    };
    let best = choice.best.unwrap();
    for &i in &choice.ranking {
        assert!(clearance(best) >= clearance(i));
        assert_eq!(choice.scores[i], -clearance(i));
    }
}

/// Eight objects spread over a room, ranked by travel: early exit skips those whose bound is
/// beyond the best drive, and chooses what the full solve chooses, on any number of threads.
#[test]
fn early_exit_chooses_what_the_full_solve_chooses() {
    let (left, _) = arms();
    let map = room_with_door()
        .inflate_footprint(&left.base_footprint().unwrap(), 0.05)
        .unwrap();
    let spots = [
        (0.6, 0.6),
        (2.4, 3.3),
        (4.2, 0.6),
        (4.2, 3.3),
        (1.5, 3.3),
        (0.6, 2.0),
        (2.4, 0.6),
        (3.9, 2.0),
    ];
    let candidates: Vec<Candidate> = spots
        .iter()
        .map(|&(x, y)| Candidate {
            robot: &left,
            task: can(x, y, 0.8, 0.0)
                .with_free(&[TaskAxis::Yaw], AxesFrame::World)
                .unwrap(),
        })
        .collect();
    let here = [1.0, 1.2];
    let solve = |early_exit: bool, threads: usize| {
        BestOf::new(&candidates, SolverOptions::default())
            .within(BaseRegion::Free(&map))
            .rank(Rank::TRAVEL)
            .current_base(here)
            .early_exit(early_exit)
            .solve(Some(threads), None)
            .unwrap()
    };
    let full = solve(false, 2);
    assert!(full.outcomes.iter().all(|o| matches!(o, Outcome::Solved(_))));
    for threads in [1, 2, 3] {
        let quick = solve(true, threads);
        assert_eq!(quick.best, full.best, "{threads} threads");
        let skipped = quick
            .outcomes
            .iter()
            .filter(|o| matches!(o, Outcome::Skipped))
            .count();
        assert!(skipped > 0, "{threads} threads: nothing skipped");
        for (i, outcome) in quick.outcomes.iter().enumerate() {
            match outcome {
                Outcome::Solved(solution) => assert_eq!(Some(solution), full.outcomes[i].solution()),
                Outcome::Skipped => assert!(full.scores[i] > full.scores[full.best.unwrap()]),
                other => panic!("every spot has a free start: {other:?}"),
            }
        }
        // Which candidates are skipped depends on the thread count, not on timing.
        let skipped_set = |c: &basepose::Choice| -> Vec<bool> {
            c.outcomes.iter().map(|o| matches!(o, Outcome::Skipped)).collect()
        };
        assert_eq!(skipped_set(&quick), skipped_set(&solve(true, threads)));
    }
}

#[test]
fn a_candidate_without_a_free_start_is_reported_and_the_others_still_chosen_from() {
    let (left, _) = arms();
    let map = room_with_door()
        .inflate_footprint(&left.base_footprint().unwrap(), 0.05)
        .unwrap();
    let candidates = [
        Candidate {
            robot: &left,
            task: can(-3.0, -3.0, 0.8, 0.0), // off the map: no circle sample is free
        },
        Candidate {
            robot: &left,
            task: can(1.5, 1.5, 0.8, 0.0)
                .with_free(&[TaskAxis::Yaw], AxesFrame::World)
                .unwrap(),
        },
    ];
    let region = ReachableSpace::new(&map, [1.0, 1.0]).unwrap();
    let choice = BestOf::new(&candidates, SolverOptions::default())
        .within(BaseRegion::Reachable(&region))
        .solve(None, None)
        .unwrap();
    assert!(matches!(
        choice.outcomes[0],
        Outcome::NoStart(Error::NoReachableInitialPose { .. })
    ));
    assert_eq!(choice.best, Some(1));
    assert_eq!(choice.ranking, vec![1]);
}

#[test]
fn bad_calls_are_refused_by_name() {
    let (left, _) = arms();
    let map = room_with_door().inflate(0.3, 0.0).unwrap();
    let candidates = [Candidate {
        robot: &left,
        task: can(1.5, 1.5, 0.8, 0.0),
    }];
    let none: [Candidate; 0] = [];
    let err = BestOf::new(&none, SolverOptions::default())
        .solve(None, None)
        .unwrap_err();
    assert!(matches!(
        err,
        Error::Shape {
            what: "candidates",
            ..
        }
    ));
    let err = BestOf::new(&candidates, SolverOptions::default())
        .rank(Rank::TRAVEL)
        .solve(None, None)
        .unwrap_err();
    assert_eq!(err.to_string(), "a ranking by travel needs current_base");
    let err = BestOf::new(&candidates, SolverOptions::default())
        .rank(Rank::CLEARANCE)
        .solve(None, None)
        .unwrap_err();
    assert_eq!(err.to_string(), "a ranking by clearance needs a costmap");
    let err = BestOf::new(&candidates, SolverOptions::default())
        .within(BaseRegion::Free(&map))
        .rank(Rank::TRAVEL)
        .current_base([3.05, 1.0])
        .solve(None, None)
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::NotFree {
                what: "current_base",
                ..
            }
        ),
        "{err:?}"
    );
    let err = BestOf::new(&candidates, SolverOptions::default())
        .solve(Some(0), None)
        .unwrap_err();
    assert!(matches!(err, Error::InvalidValue { .. }));
    let weights = SolverOptions {
        weights: Some(vec![1.0; 3]),
        ..SolverOptions::default()
    };
    assert!(matches!(
        BestOf::new(&candidates, weights).solve(None, None),
        Err(Error::Shape { what: "weights", .. })
    ));
}
