//! The collision-aware solve: answers free of collision where the collision-unaware solve's
//! collide, a verdict that never calls a colliding pose converged, the same answer as without a
//! scene when that answer is free, and bad options refused.

mod common;

use basepose::{
    Base, BaseRegion, CollisionQuery, Costmap, Error, Frame, Margins, Partner, Robot, Scene, SharedBase,
    Sharing, Solver, SolverOptions, Status, Task,
};
use nalgebra::{Isometry3, Matrix3, Vector3};
use rand::{Rng, SeedableRng};

/// The checks of the final verdict, done independently of the solver: robot against scene at the
/// margin, the robot's own pairs at 0, pairs on one body left out.
fn collides(query: &mut CollisionQuery<'_>, q: &[f64], scene: &Scene, margin: f64, self_pairs: bool) -> bool {
    let margins = Margins {
        self_pairs: self_pairs.then_some(0.0),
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

/// A table: a box from the floor to its top, `depth` along x, `width` along y.
fn table(center: [f64; 2], depth: f64, width: f64, top: f64) -> Scene {
    let mut scene = Scene::new();
    scene
        .add_box(
            "table",
            [depth, width, top],
            Isometry3::translation(center[0], center[1], top / 2.0),
        )
        .unwrap();
    scene
}

/// The shipped AMIGO (collision primitives), checked against the scene only.
fn amigo_scene_only() -> (Robot, SolverOptions) {
    let robot = common::amigo();
    let options = SolverOptions {
        self_collision: false,
        ..SolverOptions::default()
    };
    (robot, options)
}

/// A grasp over a desk whose front edge is at x = 1.1 m: the collision-unaware answer puts the
/// arm (and the base) into the desk; the scene solve's answer is free and reaches the same pose.
#[test]
fn a_grasp_over_a_desk_is_reached_free_of_collision() {
    let (robot, options) = amigo_scene_only();
    let scene = table([1.5, 0.0], 0.8, 1.2, 0.75);
    let mut query = CollisionQuery::new(&robot).unwrap();
    let unaware = Solver::new(&robot, options.clone()).unwrap();
    let aware = Solver::new(&robot, options.clone())
        .unwrap()
        .with_scene(&scene)
        .unwrap();
    let mut repaired = 0;
    for y in [-0.3, -0.15, 0.0, 0.15, 0.3] {
        let target = Frame {
            rotation: Matrix3::identity(),
            translation: Vector3::new(1.4, y, 0.85),
        };
        let task = Task::new(target).unwrap();
        let q0 = robot.mid_configuration();
        let before = unaware.solve(&task, q0.as_slice()).unwrap();
        let after = aware.solve(&task, q0.as_slice()).unwrap();
        assert!(
            before.converged && after.converged,
            "y {y}: {} / {}",
            before.status,
            after.status
        );
        repaired += usize::from(collides(&mut query, before.q.as_slice(), &scene, 0.01, false));
        assert!(
            !collides(&mut query, after.q.as_slice(), &scene, 0.01, false),
            "y {y}"
        );
        let tip = robot.fk(after.q.as_slice()).unwrap();
        assert!((tip.translation - target.translation).norm() < 1e-5);
        let distance = after
            .min_distance
            .expect("a scene solve reports its closest pair");
        assert!(distance >= 0.01, "y {y}: {distance}");
        assert!(after.collision_queries > 0);
        assert_eq!(after.closest_pair.as_ref().map(|p| p.1.as_str()), Some("table"));
    }
    assert!(
        repaired >= 3,
        "the unaware answers should mostly collide: {repaired} of 5"
    );
}

/// A target inside the desk cannot be reached without a collision: never `converged`, and the
/// status and closest pair say why.
#[test]
fn a_target_inside_an_obstacle_is_never_converged() {
    let (robot, options) = amigo_scene_only();
    let scene = table([1.5, 0.0], 0.8, 1.2, 0.75);
    let options = SolverOptions {
        max_iterations: 300,
        ..options
    };
    let solver = Solver::new(&robot, options).unwrap().with_scene(&scene).unwrap();
    let target = Frame {
        rotation: Matrix3::identity(),
        translation: Vector3::new(1.5, 0.0, 0.6),
    };
    let solution = solver
        .solve(&Task::new(target).unwrap(), robot.mid_configuration().as_slice())
        .unwrap();
    assert!(!solution.converged);
    assert!(
        matches!(
            solution.status,
            Status::InCollision | Status::CollisionBlocked | Status::Stalled
        ),
        "{}",
        solution.status
    );
    let (link, obstacle) = solution.closest_pair.clone().unwrap();
    assert_eq!(obstacle, "table", "{link}");
    assert!(solution.iterations <= 300);
}

/// Where the collision-unaware answer is already free, the scene solve returns it unchanged:
/// the same configuration after the same iterations (collisions are checked only once the pose
/// is reached). Solves that restart differ: a scene solve's restarts start the arm elsewhere.
#[test]
fn a_free_answer_is_the_answer_without_a_scene() {
    let (robot, options) = amigo_scene_only();
    // A low box far behind the robot: nothing the answers come near.
    let mut scene = Scene::new();
    scene
        .add_box("crate", [0.4, 0.4, 0.4], Isometry3::translation(-3.0, 0.0, 0.2))
        .unwrap();
    let unaware = Solver::new(&robot, options.clone()).unwrap();
    let aware = Solver::new(&robot, options).unwrap().with_scene(&scene).unwrap();
    let mut compared = 0;
    for task in common::reachable_tasks(&robot, 40, 11) {
        let q0 = robot.mid_configuration();
        let a = unaware.solve(&task, q0.as_slice()).unwrap();
        let b = aware.solve(&task, q0.as_slice()).unwrap();
        assert!(b.converged);
        assert!(a.min_distance.is_none() && b.min_distance.is_some());
        if a.restarts > 0 {
            continue;
        }
        compared += 1;
        assert_eq!(a.q, b.q);
        assert_eq!((a.iterations, a.status, b.restarts), (b.iterations, b.status, 0));
        assert_eq!(
            b.collision_queries, 3,
            "one check at the pose, then the verdict's two"
        );
    }
    assert!(compared >= 30, "only {compared} of 40 solved without a restart");
}

/// Over random table scenes with targets from random collision-free configurations (so that a
/// free answer exists), started from the circle-sampled initial pose: no converged answer
/// collides, and nearly all converge. PR2 with its published meshes and SRDF, self-collision on.
#[test]
fn no_converged_answer_collides_on_random_tables() {
    let Some(urdf) = common::reference_file("pr2.urdf") else {
        return;
    };
    let srdf = common::shared_file("robots/srdf/pr2.srdf").unwrap();
    let robot = common::published_builder(&urdf, "l_gripper_tool_frame")
        .srdf_file(&srdf)
        .build()
        .unwrap();
    let options = SolverOptions::default();
    let margin = options.collision_margin;
    let footprint = robot.base_footprint().unwrap();
    let mut query = CollisionQuery::new(&robot).unwrap();
    let mut rng = rand::rngs::SmallRng::seed_from_u64(2);
    let tasks = 200;
    let mut converged = 0;
    for _ in 0..tasks {
        let (depth, width, top) = (
            rng.random_range(0.5..1.0),
            rng.random_range(0.8..1.6),
            rng.random_range(0.6..0.9),
        );
        let center = [rng.random_range(1.0..1.6), rng.random_range(-0.3..0.3)];
        let scene = table(center, depth, width, top);
        let costmap: Costmap = scene
            .to_costmap(0.05, (0.0, 2.0))
            .unwrap()
            .inflate_footprint(&footprint, 0.05)
            .unwrap();
        let q = loop {
            let front = center[0] - depth / 2.0;
            let region = basepose::BaseBox {
                x: [front - 1.0, front],
                y: [center[1] - width / 2.0, center[1] + width / 2.0],
            };
            let mut q = robot.random_configuration(&mut rng, &region).unwrap();
            q[2] = rng.random_range(-0.8..0.8);
            let tip = robot.fk(q.as_slice()).unwrap().translation;
            let over = (tip.x - center[0]).abs() < depth / 2.0 - 0.05
                && (tip.y - center[1]).abs() < width / 2.0 - 0.05;
            if over
                && (top + 0.03..top + 0.35).contains(&tip.z)
                && costmap.is_free(q[0], q[1])
                && !collides(&mut query, q.as_slice(), &scene, margin + 0.005, true)
            {
                break q;
            }
        };
        let task = Task::new(robot.fk(q.as_slice()).unwrap()).unwrap();
        let start = BaseRegion::Free(&costmap).default_start(&robot, &task).unwrap();
        let solver = Solver::new(&robot, options.clone())
            .unwrap()
            .with_free_space(&costmap)
            .with_scene(&scene)
            .unwrap();
        let solution = solver.solve(&task, start.as_slice()).unwrap();
        if solution.converged {
            converged += 1;
            assert!(!collides(&mut query, solution.q.as_slice(), &scene, margin, true));
            assert!(costmap.is_free(solution.q[0], solution.q[1]));
            assert!(robot.within_limits(solution.q.as_slice()));
        }
    }
    assert!(converged * 100 >= tasks * 95, "{converged} of {tasks} converged");
}

#[test]
fn a_scene_needs_a_collision_model_and_sane_options() {
    let urdf = r#"<robot name="bare"><link name="a"/><link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0.5"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let bare = Robot::from_urdf_str(urdf, "b", Base::Planar).unwrap();
    let scene = Scene::new();
    let err = Solver::new(&bare, SolverOptions::default())
        .unwrap()
        .with_scene(&scene)
        .unwrap_err();
    assert!(matches!(err, Error::NoCollisionModel { .. }), "{err}");
    let robot = common::amigo();
    for (options, says) in [
        (
            SolverOptions {
                activation_distance: 0.01,
                ..SolverOptions::default()
            },
            "activation_distance",
        ),
        (
            SolverOptions {
                collision_damper: 1.5,
                ..SolverOptions::default()
            },
            "collision_damper",
        ),
        (
            SolverOptions {
                collision_gain: -1.0,
                ..SolverOptions::default()
            },
            "collision_gain",
        ),
        (
            SolverOptions {
                collision_margin: f64::NAN,
                ..SolverOptions::default()
            },
            "collision_margin",
        ),
    ] {
        let err = Solver::new(&robot, options).unwrap_err();
        assert!(err.to_string().contains(says), "{err}");
    }
}

/// One base pose for two grasps over a desk: with the scene every target's configuration is free
/// (checked here independently), without it the stacked answer collides; a target inside the desk
/// is never converged; a robot without a collision model is refused.
#[test]
fn a_shared_base_with_a_scene_converges_only_collision_free() {
    let (robot, options) = amigo_scene_only();
    let scene = table([1.5, 0.0], 0.8, 1.2, 0.75);
    let mut query = CollisionQuery::new(&robot).unwrap();
    let grasp = |y: f64, z: f64| {
        Task::new(Frame {
            rotation: Matrix3::identity(),
            translation: Vector3::new(1.4, y, z),
        })
        .unwrap()
    };
    let tasks = [grasp(-0.1, 0.85), grasp(0.1, 0.85)];
    let robots = [&robot, &robot];
    let unaware = SharedBase::new(&robots, &tasks, Sharing::Sequential, options.clone()).unwrap();
    let start = unaware.default_start().unwrap();
    let before = unaware.solve(&start).unwrap();
    assert!(before.converged && before.min_distance.is_none() && before.collision_queries == 0);
    assert!(before
        .configurations
        .iter()
        .any(|q| collides(&mut query, q.as_slice(), &scene, 0.01, false)));
    let aware = unaware.clone().with_scene(&scene).unwrap();
    let after = aware.solve(&start).unwrap();
    assert!(after.converged, "{}", after.description());
    for q in &after.configurations {
        assert!(!collides(&mut query, q.as_slice(), &scene, 0.01, false));
    }
    assert!(after.min_distance.is_some_and(|d| d >= 0.01));
    assert!(after.collision_queries > 0);

    let inside = [grasp(-0.1, 0.85), grasp(0.0, 0.5)];
    let blocked = SharedBase::new(&robots, &inside, Sharing::Sequential, options.clone())
        .unwrap()
        .with_scene(&scene)
        .unwrap();
    let result = blocked.solve(&start).unwrap();
    assert!(!result.converged);
    if result.reached.iter().all(|&r| r) {
        assert_eq!(result.status, Status::InCollision);
        assert!(result.min_distance.is_some_and(|d| d < 0.01));
        assert!(result.description().contains("table"), "{}", result.description());
    }

    let bare = Robot::from_urdf_str(
        r#"<robot name="bare"><link name="a"/><link name="b"/>
          <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#,
        "b",
        Base::Planar,
    )
    .unwrap();
    let err = SharedBase::new(&[&bare], &[grasp(0.0, 0.0)], Sharing::Sequential, options)
        .unwrap()
        .with_scene(&scene)
        .unwrap_err();
    assert!(matches!(err, Error::NoCollisionModel { .. }), "{err}");
}
