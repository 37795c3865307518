//! Base poses the robot can drive to: the free space connected to its position
//! ([`ReachableSpace`]) and the drives over the costmap ([`TravelField`]).

mod common;

use basepose::{
    AxesFrame, BaseRegion, Costmap, Error, Frame, FreeSpace, ReachableSpace, Solver, SolverOptions, Task,
    TaskAxis, TravelField,
};
use common::amigo;
use rand::{Rng, SeedableRng};

/// A 4.8 m x 4 m room of 5 cm cells split by a wall at x = 3.0-3.1 m; a counter 0.3 m deep
/// (x 2.9-3.2 m, y 1.5-2.3 m) built into it, on which the can stands; a cupboard and a bin on
/// the robot's side (x < 3 m) leave less room there than in the pocket on the other side.
fn pocket_room() -> Costmap {
    let (width, height, resolution) = (96, 80, 0.05);
    let mut blocked = vec![false; width * height];
    let mut fill = |x0: f64, x1: f64, y0: f64, y1: f64| {
        for r in 0..height {
            for c in 0..width {
                let (x, y) = ((c as f64 + 0.5) * resolution, (r as f64 + 0.5) * resolution);
                if (x0..=x1).contains(&x) && (y0..=y1).contains(&y) {
                    blocked[r * width + c] = true;
                }
            }
        }
    };
    fill(0.0, 4.8, 0.0, 0.1); // outer walls
    fill(0.0, 4.8, 3.9, 4.0);
    fill(0.0, 0.1, 0.0, 4.0);
    fill(4.7, 4.8, 0.0, 4.0);
    fill(3.0, 3.1, 0.0, 4.0); // the dividing wall
    fill(2.9, 3.2, 1.5, 2.3); // the counter through it
    fill(1.9, 2.5, 2.45, 3.9); // a cupboard on the robot's side
    fill(2.2, 2.5, 0.1, 1.35); // a bin on the robot's side
    Costmap::from_bools(width, height, resolution, [0.0, 0.0], &blocked).unwrap()
}

const CAN: [f64; 3] = [3.05, 1.9, 0.95];
const ROBOT: [f64; 2] = [1.0, 1.8];

fn can_task() -> Task {
    let target = Frame::from_position_quaternion(CAN, [0.0, 0.0, 0.0, 1.0]).unwrap();
    Task::new(target)
        .unwrap()
        .with_free(&[TaskAxis::Yaw], AxesFrame::World)
        .unwrap()
}

/// Without `reachable_from` the base parks in the pocket beyond the wall, which looks free; with
/// it, on the robot's side, where it can drive.
#[test]
fn a_pocket_behind_a_wall_is_refused_and_the_base_parks_on_the_robots_side() {
    let robot = amigo();
    let map = pocket_room()
        .inflate_footprint(&robot.base_footprint().unwrap(), 0.05)
        .unwrap();
    let task = can_task();
    let anywhere = BaseRegion::Free(&map);
    let start = anywhere.default_start(&robot, &task).unwrap();
    let solver = Solver::new(&robot, SolverOptions::default())
        .unwrap()
        .with_free_space(&map);
    let free = solver.solve(&task, start.as_slice()).unwrap();
    assert!(free.converged, "{:?}", free.status);
    let [x, y, _] = free.base_pose().unwrap();
    assert!(
        x > 3.1,
        "the pocket is chosen without reachable_from: base at ({x}, {y})"
    );

    let region = ReachableSpace::new(&map, ROBOT).unwrap();
    assert!(!region.is_free(x, y), "the pocket is not reachable");
    let start = BaseRegion::Reachable(&region)
        .default_start(&robot, &task)
        .unwrap();
    let solver = Solver::new(&robot, SolverOptions::default())
        .unwrap()
        .with_free_space(&region);
    let reachable = solver.solve(&task, start.as_slice()).unwrap();
    assert!(reachable.converged, "{:?}", reachable.status);
    let [x, y, _] = reachable.base_pose().unwrap();
    assert!(x < 3.0 && region.is_free(x, y), "base at ({x}, {y})");
    let tip = robot.fk(reachable.q.as_slice()).unwrap();
    assert!((tip.translation - task.target().translation).norm() < 1e-5);
    // And the robot can drive there.
    let drive = TravelField::new(&map, ROBOT).unwrap();
    assert!(drive.distance_to(x, y).is_finite());
    assert!(drive
        .path_to(x, y)
        .unwrap()
        .iter()
        .all(|p| region.is_free(p[0], p[1])));
}

/// A start in the pocket is not in the region: refused, never silently moved across the wall.
#[test]
fn a_start_outside_the_region_is_refused_and_an_object_only_the_pocket_reaches_has_no_start() {
    let robot = amigo();
    let map = pocket_room()
        .inflate_footprint(&robot.base_footprint().unwrap(), 0.05)
        .unwrap();
    let region = ReachableSpace::new(&map, ROBOT).unwrap();
    let mut q = robot.mid_configuration();
    q[0] = 4.0;
    q[1] = 1.9;
    let solver = Solver::new(&robot, SolverOptions::default())
        .unwrap()
        .with_free_space(&region);
    let err = solver.solve(&can_task(), q.as_slice()).unwrap_err();
    assert!(matches!(err, Error::StartInObstacle { .. }), "{err:?}");
    let deep =
        Task::new(Frame::from_position_quaternion([4.2, 3.0, 0.8], [0.0, 0.0, 0.0, 1.0]).unwrap()).unwrap();
    let err = BaseRegion::Reachable(&region)
        .default_start(&robot, &deep)
        .unwrap_err();
    assert!(
        matches!(err, Error::NoReachableInitialPose { from, .. } if from == ROBOT),
        "{err:?}"
    );
    assert!(
        err.to_string().contains("reachable by driving from (1, 1.8)"),
        "{err}"
    );
}

/// Dijkstra's distances against an independent Bellman-Ford relaxation over the same moves, on
/// random grids.
#[test]
fn travel_distances_match_a_bellman_ford_relaxation() {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(11);
    for trial in 0..20 {
        let (w, h) = (rng.random_range(4..16), rng.random_range(4..16));
        let blocked: Vec<bool> = (0..w * h).map(|_| rng.random_bool(0.25)).collect();
        let map = Costmap::from_bools(w, h, 0.1, [0.0, 0.0], &blocked).unwrap();
        let free: Vec<bool> = (0..w * h)
            .map(|i| {
                let [x, y] = map.cell_center(i / w, i % w);
                map.is_free(x, y)
            })
            .collect();
        let Some(start) = free.iter().position(|&f| f) else {
            continue;
        };
        let [sx, sy] = map.cell_center(start / w, start % w);
        let field = TravelField::new(&map, [sx, sy]).unwrap();
        let mut expected = vec![f64::INFINITY; w * h];
        expected[start] = 0.0;
        let at = |r: isize, c: isize| {
            (r >= 0 && c >= 0 && (r as usize) < h && (c as usize) < w && free[r as usize * w + c as usize])
                .then(|| r as usize * w + c as usize)
        };
        for _ in 0..w * h {
            for i in 0..w * h {
                if !free[i] {
                    continue;
                }
                let (r, c) = ((i / w) as isize, (i % w) as isize);
                for (dr, dc) in [
                    (1, 0),
                    (-1, 0),
                    (0, 1),
                    (0, -1),
                    (1, 1),
                    (1, -1),
                    (-1, 1),
                    (-1, -1),
                ] {
                    let Some(j) = at(r + dr, c + dc) else { continue };
                    let diagonal = dr != 0 && dc != 0;
                    if diagonal && (at(r + dr, c).is_none() || at(r, c + dc).is_none()) {
                        continue;
                    }
                    let step = if diagonal {
                        0.1 * std::f64::consts::SQRT_2
                    } else {
                        0.1
                    };
                    expected[i] = expected[i].min(expected[j] + step);
                }
            }
        }
        let region = ReachableSpace::new(&map, [sx, sy]).unwrap();
        for (i, (&got, &want)) in field.cell_distances().iter().zip(&expected).enumerate() {
            let ok = (got.is_infinite() && want.is_infinite()) || (got - want).abs() < 1e-9;
            assert!(ok, "trial {trial}, cell {i}: {got} vs {want}");
            // Reachable by driving exactly where the region says so.
            let [x, y] = map.cell_center(i / w, i % w);
            assert_eq!(
                got.is_finite(),
                FreeSpace::is_free(&region, x, y),
                "trial {trial}, cell {i}"
            );
        }
    }
}

/// A drive never passes where the costmap is not free, and no shorter than the straight line.
#[test]
fn drives_stay_free_and_are_no_shorter_than_the_straight_line() {
    let robot = amigo();
    let map = pocket_room()
        .inflate_footprint(&robot.base_footprint().unwrap(), 0.05)
        .unwrap();
    let field = TravelField::new(&map, ROBOT).unwrap();
    let region = ReachableSpace::new(&map, ROBOT).unwrap();
    let mut rng = rand::rngs::SmallRng::seed_from_u64(2);
    let mut checked = 0;
    while checked < 50 {
        let (x, y) = (rng.random_range(0.0..3.0), rng.random_range(0.0..4.0));
        if !region.is_free(x, y) {
            continue;
        }
        checked += 1;
        let path = field.path_to(x, y).unwrap();
        assert!(path.iter().all(|p| map.is_free(p[0], p[1])));
        let length: f64 = path
            .windows(2)
            .map(|p| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]))
            .sum();
        assert!((length - field.distance_to(x, y)).abs() < 1e-9);
        assert!(length >= (x - ROBOT[0]).hypot(y - ROBOT[1]) - 1e-9);
    }
}

/// Ranked by travel, a candidate whose base parks where no drive leads (the pocket, without
/// `reachable_from`) is not ranked: its drive is infinite.
#[test]
fn a_base_no_drive_leads_to_is_not_ranked_by_travel() {
    use basepose::{BestOf, Candidate, Rank};
    let robot = amigo();
    let map = pocket_room()
        .inflate_footprint(&robot.base_footprint().unwrap(), 0.05)
        .unwrap();
    let near = Task::new(Frame::from_position_quaternion([1.0, 3.2, 0.8], [0.0, 0.0, 0.0, 1.0]).unwrap())
        .unwrap()
        .with_free(&[TaskAxis::Yaw], AxesFrame::World)
        .unwrap();
    let candidates = [
        Candidate {
            robot: &robot,
            task: can_task(),
        },
        Candidate {
            robot: &robot,
            task: near,
        },
    ];
    let choice = BestOf::new(&candidates, SolverOptions::default())
        .within(BaseRegion::Free(&map))
        .rank(Rank::TRAVEL)
        .current_base(ROBOT)
        .solve(Some(1), None)
        .unwrap();
    let pocket = choice.outcomes[0].solution().unwrap();
    assert!(pocket.converged && pocket.base_pose().unwrap()[0] > 3.1);
    assert_eq!(choice.scores[0], f64::INFINITY);
    assert_eq!(choice.ranking, vec![1]);
    assert_eq!(choice.best, Some(1));
}
