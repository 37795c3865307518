//! The collision model: which pairs are checked, where links off the chain hang, bad input, and
//! the queries checked against a brute-force evaluation (every checked pair of shapes through
//! `signed_distance`), the gradient against finite differences, and the hot path's allocations.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use basepose::{
    signed_distance, Base, CollisionQuery, DisabledReason, Error, Partner, Robot, RobotBuilder, Scene,
};
use nalgebra::{Isometry3, Matrix3xX, Point3, Vector3};
use rand::{Rng, SeedableRng};

struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations_of<T>(f: impl FnOnce() -> T) -> (usize, T) {
    let before = ALLOCATIONS.with(Cell::get);
    let value = f();
    (ALLOCATIONS.with(Cell::get) - before, value)
}

/// A tree with every case of the pair rules: `root` -fixed- `plate` -revolute `j1`- `upper`
/// -fixed- `upper_cover` -revolute `j2`- `fore` -prismatic `j3`- `tip`; off the chain `root`
/// -revolute `pan`- `head` (limits [0.2, 1]) and `fore` -revolute `finger_joint`- `finger` with
/// `finger2` mimicking it.
const TREE: &str = r#"<robot name="tree">
  <link name="root"><collision><origin xyz="0 0 0.1"/><geometry><box size="0.6 0.4 0.2"/></geometry></collision></link>
  <link name="plate"><collision><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.1" length="0.1"/></geometry></collision></link>
  <link name="upper"><collision><origin xyz="0 0 0.2"/><geometry><capsule radius="0.04" length="0.3"/></geometry></collision></link>
  <link name="upper_cover"><collision><origin xyz="0.05 0 0.2"/><geometry><box size="0.02 0.1 0.3"/></geometry></collision></link>
  <link name="fore">
    <collision><origin xyz="0.15 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <link name="tip"><collision><geometry><sphere radius="0.03"/></geometry></collision></link>
  <link name="head"><collision><origin xyz="0.2 0 0"/><geometry><sphere radius="0.08"/></geometry></collision></link>
  <link name="finger"><collision><origin xyz="0.05 0 0"/><geometry><box size="0.1 0.02 0.02"/></geometry></collision></link>
  <link name="finger2"><collision><origin xyz="0.05 0 0"/><geometry><box size="0.1 0.02 0.02"/></geometry></collision></link>
  <link name="bare"/>
  <joint name="plate_joint" type="fixed"><parent link="root"/><child link="plate"/><origin xyz="0 0 0.1"/></joint>
  <joint name="j1" type="revolute"><parent link="plate"/><child link="upper"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="cover_joint" type="fixed"><parent link="upper"/><child link="upper_cover"/></joint>
  <joint name="j2" type="revolute"><parent link="upper_cover"/><child link="fore"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="fore"/><child link="tip"/><origin xyz="0.35 0 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="pan" type="revolute"><parent link="root"/><child link="head"/><origin xyz="0 0 1.5"/>
    <axis xyz="0 0 1"/><limit lower="0.2" upper="1" effort="1" velocity="1"/></joint>
  <joint name="finger_joint" type="revolute"><parent link="fore"/><child link="finger"/><origin xyz="0.3 0.05 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="finger2_joint" type="revolute"><parent link="fore"/><child link="finger2"/><origin xyz="0.3 -0.05 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="finger_joint" multiplier="-1"/></joint>
  <joint name="bare_joint" type="fixed"><parent link="tip"/><child link="bare"/></joint>
</robot>"#;

fn tree() -> Robot {
    RobotBuilder::from_str(TREE, "tip").build().unwrap()
}

fn reason(robot: &Robot, a: &str, b: &str) -> Option<DisabledReason> {
    let model = robot.collision_model().unwrap();
    model
        .disabled_pairs()
        .into_iter()
        .find(|p| (p.a == a && p.b == b) || (p.a == b && p.b == a))
        .map(|p| p.reason)
}

#[test]
fn rigid_and_adjacent_pairs_follow_the_urdf_tree() {
    let robot = tree();
    let model = robot.collision_model().unwrap();
    assert_eq!(
        model.links().len(),
        9,
        "every link with a <collision>; `bare` has none"
    );
    assert_eq!(reason(&robot, "root", "plate"), Some(DisabledReason::Rigid));
    assert_eq!(
        reason(&robot, "upper", "upper_cover"),
        Some(DisabledReason::Rigid)
    );
    // One joint apart, counting fixed-connected links as one: {root, plate} - j1 - {upper, cover}.
    assert_eq!(reason(&robot, "plate", "upper"), Some(DisabledReason::Adjacent));
    assert_eq!(
        reason(&robot, "root", "upper_cover"),
        Some(DisabledReason::Adjacent)
    );
    assert_eq!(reason(&robot, "upper", "fore"), Some(DisabledReason::Adjacent));
    assert_eq!(reason(&robot, "root", "head"), Some(DisabledReason::Adjacent));
    assert_eq!(reason(&robot, "fore", "finger"), Some(DisabledReason::Adjacent));
    // Two joints apart, and branches: checked, whichever joints the chain uses.
    for (a, b) in [
        ("root", "fore"),
        ("plate", "tip"),
        ("head", "upper"),
        ("finger", "finger2"),
        ("upper", "tip"),
    ] {
        assert_eq!(reason(&robot, a, b), None, "{a}/{b}");
        let (i, j) = (model.link_index(a).unwrap(), model.link_index(b).unwrap());
        assert!(model.is_checked(i, j), "{a}/{b}");
    }
    let checked = model.checked_pairs().len();
    assert_eq!(checked + model.disabled_pairs().len(), 9 * 8 / 2);
    // Links on the same body keep their distance: the fingers, both carried by j2.
    let constant: Vec<(String, String)> = model
        .constant_pairs()
        .map(|(a, b, _)| {
            (
                model.links()[a].name().to_string(),
                model.links()[b].name().to_string(),
            )
        })
        .collect();
    assert_eq!(constant, [("finger".to_string(), "finger2".to_string())]);
    assert_eq!(model.moving_pair_count() + constant.len(), checked);
}

#[test]
fn srdf_pairs_are_disabled_and_pairs_naming_missing_links_are_listed() {
    let srdf = r#"<robot name="tree">
      <disable_collisions link1="root" link2="fore" reason="Never"/>
      <disable_collisions link1="head" link2="camera" reason="Never"/>
    </robot>"#;
    let robot = RobotBuilder::from_str(TREE, "tip")
        .srdf_str(srdf)
        .build()
        .unwrap();
    assert_eq!(reason(&robot, "root", "fore"), Some(DisabledReason::Srdf));
    let model = robot.collision_model().unwrap();
    assert_eq!(
        model.ignored_srdf_pairs(),
        [["head".to_string(), "camera".to_string()]]
    );
    assert!(
        robot.warnings().iter().any(|w| w.contains("camera")),
        "{:?}",
        robot.warnings()
    );
    let more = robot
        .with_disabled_collisions(&[("plate", "tip"), ("bare", "root")])
        .unwrap();
    assert_eq!(reason(&more, "plate", "tip"), Some(DisabledReason::User));
    assert_eq!(reason(&more, "root", "fore"), Some(DisabledReason::Srdf));
    let err = robot.with_disabled_collisions(&[("plate", "tpi")]).unwrap_err();
    assert!(
        matches!(&err, Error::LinkNotFound { nearest, .. } if nearest[0] == "tip"),
        "{err}"
    );
    let err = RobotBuilder::from_str(TREE, "tip")
        .srdf_str("<robot><disable_collisions link1=\"a\"/></robot>")
        .build();
    assert!(matches!(err, Err(Error::SrdfParse { .. })));
}

/// The world position of the first shape of `link` at `q`.
fn shape_position(robot: &Robot, q: &[f64], link: &str) -> Vector3<f64> {
    let model = robot.collision_model().unwrap();
    let l = model.link_index(link).unwrap();
    let poses = robot.collision_shape_poses(q).unwrap();
    poses[model.links()[l].shapes().start].translation.vector
}

#[test]
fn links_off_the_chain_hang_at_their_joint_positions() {
    let q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    // The head's pan defaults to 0 clamped into [0.2, 1]; its sphere is 0.2 m out.
    let robot = tree();
    let head = shape_position(&robot, &q, "head");
    assert!((head - Vector3::new(0.2 * 0.2f64.cos(), 0.2 * 0.2f64.sin(), 1.5)).norm() < 1e-12);
    let set = RobotBuilder::from_str(TREE, "tip")
        .joint_position("pan", 1.0)
        .joint_position("finger_joint", 0.5)
        .build()
        .unwrap();
    let head = shape_position(&set, &q, "head");
    assert!((head - Vector3::new(0.2 * 1f64.cos(), 0.2 * 1f64.sin(), 1.5)).norm() < 1e-12);
    // The finger turns by 0.5 about z, its mimic by -0.5; both ride on `fore`.
    let base = [1.0, 0.0, 0.0];
    let q = [base[0], base[1], base[2], 0.0, 0.0, 0.0];
    let fore = shape_position(&set, &q, "fore") - Vector3::new(0.15, 0.0, 0.0);
    let finger = shape_position(&set, &q, "finger") - fore;
    let finger2 = shape_position(&set, &q, "finger2") - fore;
    assert!(
        (finger - Vector3::new(0.3 + 0.05 * 0.5f64.cos(), 0.05 + 0.05 * 0.5f64.sin(), 0.0)).norm() < 1e-12
    );
    assert!(
        (finger2 - Vector3::new(0.3 + 0.05 * 0.5f64.cos(), -0.05 - 0.05 * 0.5f64.sin(), 0.0)).norm() < 1e-12
    );
    // The fingers move with j2, which carries `fore`.
    let bent = [base[0], base[1], base[2], 0.0, 1.0, 0.0];
    let moved = shape_position(&set, &bent, "finger");
    assert!((moved - shape_position(&set, &q, "finger")).norm() > 0.1);
}

#[test]
fn another_robots_srdf_is_refused_and_its_origin_named() {
    let srdf = r#"<robot name="other"><disable_collisions link1="x" link2="y"/><disable_collisions link1="y" link2="z"/></robot>"#;
    let err = RobotBuilder::from_str(TREE, "tip")
        .srdf_text(srdf, "other.srdf")
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::SrdfMismatch { origin, robot, pairs: 2, .. } if origin == "other.srdf" && robot == "tree"),
        "{err}"
    );
    let err = RobotBuilder::from_str(TREE, "tip")
        .srdf_text("<robot><disable_collisions link1='root'/></robot>", "broken.srdf")
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::SrdfParse { origin, .. } if origin == "broken.srdf"),
        "{err}"
    );
}

#[test]
fn pairs_overlapping_on_one_body_are_dropped_loudly_or_refused() {
    // The fingers ride on `fore`, 0.1 m apart at their default 0; at finger_joint = -1 (its
    // mimic at +1) they cross each other.
    let crossed = RobotBuilder::from_str(TREE, "tip")
        .joint_position("finger_joint", -1.0)
        .build()
        .unwrap_err();
    assert!(
        matches!(&crossed, Error::OffChainOverlap { a, b, depth, joints }
            if a == "finger" && b == "finger2" && *depth > 0.0 && joints == "finger_joint"),
        "{crossed}"
    );
    assert!(crossed
        .to_string()
        .contains("do not overlap at the joints' default positions"));
    let apart = RobotBuilder::from_str(TREE, "tip")
        .joint_position("finger_joint", 0.5)
        .build()
        .unwrap();
    assert!(apart.warnings().is_empty(), "{:?}", apart.warnings());
    assert_eq!(reason(&apart, "finger", "finger2"), None);
    // Both fingers on one joint: they overlap at the default too, so the pair is dropped, with a
    // warning naming it and its depth, whatever joint_positions say.
    let stacked = TREE.replace(r#"<origin xyz="0.3 -0.05 0"/>"#, r#"<origin xyz="0.3 0.05 0"/>"#);
    for positions in [vec![], vec![("finger_joint", 0.5)]] {
        let robot = RobotBuilder::from_str(&stacked, "tip")
            .joint_positions(positions)
            .build()
            .unwrap();
        assert_eq!(
            reason(&robot, "finger", "finger2"),
            Some(DisabledReason::Overlapping)
        );
        let model = robot.collision_model().unwrap();
        let (a, b, depth) = model.overlapping_pairs().next().unwrap();
        assert_eq!(
            (model.links()[a].name(), model.links()[b].name()),
            ("finger", "finger2")
        );
        assert!(depth > 0.01, "{depth}");
        let warnings = robot.warnings();
        assert!(
            warnings.len() == 1 && warnings[0].contains("finger - finger2 by") && warnings[0].len() < 300,
            "{warnings:?}"
        );
    }
}

#[test]
fn bad_joint_positions_are_refused_by_name() {
    let build = |name: &str, value: f64| {
        RobotBuilder::from_str(TREE, "tip")
            .joint_position(name, value)
            .build()
    };
    let err = build("pna", 0.5).unwrap_err();
    assert!(
        matches!(&err, Error::JointNotFound { nearest, .. } if nearest[0] == "pan"),
        "{err}"
    );
    for (name, value, says) in [
        ("j1", 0.5, "on the chain"),
        ("pan", 1.5, "outside the joint's limits"),
        ("pan", f64::NAN, "finite"),
        ("finger2_joint", 0.1, "mimics \"finger_joint\""),
        ("bare_joint", 0.1, "fixed"),
    ] {
        let err = build(name, value).unwrap_err();
        assert!(
            matches!(&err, Error::InvalidJointPosition { joint, .. } if joint == name)
                && err.to_string().contains(says),
            "{name}: {err}"
        );
    }
    let err = RobotBuilder::from_str(TREE, "tip")
        .collision(false)
        .joint_position("pan", 0.5)
        .build()
        .unwrap_err();
    assert!(err.to_string().contains("without its collision model"), "{err}");
}

#[test]
fn a_missing_mesh_names_the_link_the_uri_and_every_place_tried() {
    let urdf = TREE.replace(
        r#"<sphere radius="0.08"/>"#,
        r#"<mesh filename="package://no_such_package/meshes/head.stl"/>"#,
    );
    let dir = std::env::temp_dir().join("basepose-collision-packages");
    let err = RobotBuilder::from_str(&urdf, "tip")
        .package_dirs([&dir])
        .ros_package_path(None)
        .build()
        .unwrap_err();
    let text = err.to_string();
    assert!(
        matches!(&err, Error::LinkMesh { link, .. } if link == "head"),
        "{text}"
    );
    assert!(
        text.contains("package://no_such_package/meshes/head.stl"),
        "{text}"
    );
    assert!(
        text.contains(&dir.join("no_such_package/meshes/head.stl").display().to_string()),
        "{text}"
    );
    let bad = TREE.replace(r#"<sphere radius="0.08"/>"#, r#"<sphere radius="-0.08"/>"#);
    let err = RobotBuilder::from_str(&bad, "tip").build().unwrap_err();
    assert!(
        matches!(&err, Error::InvalidCollisionShape { link, .. } if link == "head"),
        "{err}"
    );
}

#[test]
fn a_urdf_without_collision_elements_has_no_model_and_the_queries_say_so() {
    let urdf = r#"<robot name="bare"><link name="a"/><link name="b"/>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#;
    let robot = Robot::from_urdf_str(urdf, "b", Base::Planar).unwrap();
    assert!(robot.collision_model().is_none());
    // The missing footprint is reported when one is asked for, not at load.
    assert!(robot.warnings().is_empty(), "{:?}", robot.warnings());
    let err = robot.collisions(&[0.0; 4], &[], 0.0).unwrap_err();
    assert!(matches!(err, Error::NoCollisionModel { .. }), "{err}");
    assert!(err.to_string().contains("no collision model"));
    assert!(matches!(
        CollisionQuery::new(&robot),
        Err(Error::NoCollisionModel { .. })
    ));
}

#[test]
fn bad_query_arguments_are_refused() {
    let robot = tree();
    let mut query = CollisionQuery::new(&robot).unwrap();
    let q = [0.0; 6];
    for margin in [-0.1, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            query.collisions(&q, &[], margin),
            Err(Error::InvalidValue { .. })
        ));
        assert!(matches!(
            query.in_collision(&q, &[], margin),
            Err(Error::InvalidValue { .. })
        ));
    }
    assert!(matches!(
        query.collisions(&q[..5], &[], 0.0),
        Err(Error::Shape { .. })
    ));
    let mut nan = q;
    nan[4] = f64::NAN;
    assert!(matches!(
        query.min_distance(&nan, &[]),
        Err(Error::NonFinite { .. })
    ));
    let contact = query.min_distance(&q, &[]).unwrap().unwrap();
    assert!(matches!(
        query.distance_gradient(&contact, &mut [0.0; 5]),
        Err(Error::Shape { .. })
    ));
}

/// Every checked pair's distance by brute force: every pair of their shapes through
/// `signed_distance`, which shares no code with the query's broad phase or its working memory.
fn brute_force(robot: &Robot, q: &[f64], scene: &Scene) -> Vec<(usize, Partner, f64)> {
    let model = robot.collision_model().unwrap();
    let poses = robot.collision_shape_poses(q).unwrap();
    let shapes = model.shapes();
    let mut pairs = Vec::new();
    for (a, b) in model.checked_pairs() {
        let mut best = f64::INFINITY;
        for i in model.links()[a].shapes() {
            for j in model.links()[b].shapes() {
                let c = signed_distance(shapes[i].shape(), &poses[i], shapes[j].shape(), &poses[j]).unwrap();
                best = best.min(c.distance);
            }
        }
        pairs.push((a, Partner::Link(b), best));
    }
    for (o, obstacle) in scene.obstacles().iter().enumerate() {
        for (a, link) in model.links().iter().enumerate() {
            let mut best = f64::INFINITY;
            for i in link.shapes() {
                for part in obstacle.parts() {
                    let c = signed_distance(shapes[i].shape(), &poses[i], part.shape(), part.pose()).unwrap();
                    best = best.min(c.distance);
                }
            }
            pairs.push((a, Partner::Obstacle(o), best));
        }
    }
    pairs
}

fn random_scene(rng: &mut impl Rng, count: usize, around: [f64; 2]) -> Scene {
    let mut scene = Scene::new();
    scene
        .add_box(
            "table",
            [0.8, 1.2, 0.04],
            Isometry3::translation(around[0] + 0.7, around[1], 0.72),
        )
        .unwrap();
    for k in 0..count {
        let size = [
            rng.random_range(0.05..0.4),
            rng.random_range(0.05..0.4),
            rng.random_range(0.05..0.4),
        ];
        let pose = Isometry3::new(
            Vector3::new(
                around[0] + rng.random_range(-1.0..1.0),
                around[1] + rng.random_range(-1.0..1.0),
                rng.random_range(0.0..1.6),
            ),
            Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ),
        );
        scene.add_box(&format!("box{k}"), size, pose).unwrap();
    }
    scene
}

/// The queries agree with brute force: the same pairs within the margin (up to GJK's tolerance at
/// the margin itself), the same distances, the same nearest pair.
fn check_against_brute_force(robot: &Robot, configurations: usize, seed: u64) {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    let mut query = CollisionQuery::new(robot).unwrap();
    let (mut colliding, mut near) = (0, 0);
    for _ in 0..configurations {
        let q = robot
            .random_configuration(&mut rng, &basepose::BaseBox::default())
            .unwrap();
        let scene = random_scene(&mut rng, 10, [q[0], q[1]]);
        let margin = 0.1;
        let truth = brute_force(robot, q.as_slice(), &scene);
        let found = query
            .collisions(q.as_slice(), scene.obstacles(), margin)
            .unwrap()
            .to_vec();
        for &(a, b, d) in &truth {
            let hit = found.iter().find(|c| c.a == a && c.b == b);
            match hit {
                // GJK on a curved side (a cylinder, a capsule) stops within about 1e-6 m of the
                // distance, a little differently from different starts.
                Some(c) => {
                    assert!(
                        (c.contact.distance - d).abs() < 1e-5,
                        "{a} {b:?}: {} vs {d}",
                        c.contact.distance
                    );
                    near += 1;
                }
                None => assert!(d > margin - 1e-9, "{a} {b:?} at {d} is missing"),
            }
        }
        assert!(found.iter().all(|c| c.contact.distance <= margin));
        assert_eq!(
            found.len(),
            truth.iter().filter(|t| t.2 <= margin).count(),
            "one entry per pair within the margin"
        );
        let any = truth.iter().any(|t| t.2 <= 0.0);
        colliding += usize::from(any);
        let deepest = truth.iter().map(|t| t.2).fold(f64::INFINITY, f64::min);
        if deepest.abs() > 1e-9 {
            assert_eq!(
                query.in_collision(q.as_slice(), scene.obstacles(), 0.0).unwrap(),
                any
            );
        }
        let nearest = query
            .min_distance(q.as_slice(), scene.obstacles())
            .unwrap()
            .unwrap();
        assert!(
            (nearest.contact.distance - deepest).abs() < 1e-5,
            "{} vs {deepest}",
            nearest.contact.distance
        );
    }
    eprintln!(
        "{}: {configurations} configurations, {colliding} in collision, {near} pairs within 0.1 m",
        robot.name()
    );
    assert!(
        colliding > 0 && near > configurations,
        "the cases must include collisions"
    );
}

#[test]
fn queries_agree_with_brute_force_on_the_tree() {
    check_against_brute_force(&tree(), 300, 1);
}

#[test]
fn queries_agree_with_brute_force_on_pr2_and_amigo() {
    let Some(root) = common::shared_file("robots") else {
        return;
    };
    let pr2 = RobotBuilder::from_file(root.join("pr2.urdf"), "l_gripper_tool_frame")
        .package_dirs([root.join("packages")])
        .srdf_file(root.join("srdf/pr2.srdf"))
        .build()
        .unwrap();
    check_against_brute_force(&pr2, 60, 2);
    let amigo = RobotBuilder::from_file(root.join("amigo.urdf"), "amigo/grippoint_left")
        .package_dirs([root.join("packages")])
        .build()
        .unwrap();
    check_against_brute_force(&amigo, 30, 3);
}

#[test]
fn constant_pairs_move_with_their_body() {
    let robot = tree();
    let model = robot.collision_model().unwrap();
    let (a, b) = (
        model.link_index("finger").unwrap(),
        model.link_index("finger2").unwrap(),
    );
    let at = |q: &[f64]| {
        robot
            .collisions(q, &[], 1.0)
            .unwrap()
            .into_iter()
            .find(|c| c.a == a && c.b == Partner::Link(b))
            .unwrap()
    };
    let (here, there) = (at(&[0.0; 6]), at(&[1.0, -2.0, 0.7, 0.4, -0.3, 0.1]));
    assert!((here.contact.distance - there.contact.distance).abs() < 1e-12);
    // The witness points and the normal move with the fingers' body (j2's).
    let body = model.links()[a].placement().body;
    let frame = |q: &[f64]| {
        let mut frames = vec![basepose::Frame::identity(); robot.body_count()];
        robot.body_frames_into(q, &mut frames);
        frames[body]
    };
    let moved = frame(&[1.0, -2.0, 0.7, 0.4, -0.3, 0.1]).compose(&frame(&[0.0; 6]).inverse());
    let point = |p: &Point3<f64>| moved.rotation * p.coords + moved.translation;
    assert!((point(&here.contact.point_a) - there.contact.point_a.coords).norm() < 1e-12);
    assert!((point(&here.contact.point_b) - there.contact.point_b.coords).norm() < 1e-12);
    assert!(
        (moved.rotation * here.contact.normal.into_inner() - there.contact.normal.into_inner()).norm()
            < 1e-12
    );
    let poses = robot
        .collision_shape_poses(&[1.0, -2.0, 0.7, 0.4, -0.3, 0.1])
        .unwrap();
    let shapes = model.shapes();
    let direct = signed_distance(
        shapes[here.shape_a].shape(),
        &poses[here.shape_a],
        shapes[here.shape_b].shape(),
        &poses[here.shape_b],
    )
    .unwrap();
    assert!((direct.distance - there.contact.distance).abs() < 1e-9);
}

#[test]
fn queries_allocate_nothing_once_warmed_up() {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(4);
    let scene = random_scene(&mut rng, 10, [0.0, 0.0]);
    let mut robots = vec![tree()];
    if let Some(root) = common::shared_file("robots") {
        // Meshes: hulls' support functions and EPA on polytopes.
        let pr2 = RobotBuilder::from_file(root.join("pr2.urdf"), "l_gripper_tool_frame")
            .package_dirs([root.join("packages")])
            .srdf_file(root.join("srdf/pr2.srdf"))
            .build()
            .unwrap();
        robots.push(pr2);
    }
    for robot in &robots {
        let mut query = CollisionQuery::new(robot).unwrap();
        let configurations: Vec<_> = (0..200)
            .map(|_| {
                robot
                    .random_configuration(
                        &mut rng,
                        &basepose::BaseBox {
                            x: [-0.5, 0.5],
                            y: [-0.5, 0.5],
                        },
                    )
                    .unwrap()
            })
            .collect();
        let mut gradient = vec![0.0; robot.dof()];
        let mut run = |query: &mut CollisionQuery| {
            let mut overlaps = 0;
            for q in &configurations {
                let found = query.collisions(q.as_slice(), scene.obstacles(), 0.1).unwrap();
                overlaps += found.iter().filter(|c| c.contact.distance < 0.0).count();
                query.in_collision(q.as_slice(), scene.obstacles(), 0.0).unwrap();
                query.in_collision(q.as_slice(), scene.obstacles(), 0.05).unwrap();
                let nearest = query
                    .min_distance(q.as_slice(), scene.obstacles())
                    .unwrap()
                    .unwrap();
                query.distance_gradient(&nearest, &mut gradient).unwrap();
            }
            overlaps
        };
        run(&mut query);
        let (count, overlaps) = allocations_of(|| run(&mut query));
        assert!(
            overlaps > 100,
            "{}: overlapping pairs (EPA) included: {overlaps}",
            robot.name()
        );
        assert_eq!(count, 0, "{}", robot.name());
    }
}

/// d(distance)/dq against central differences of the same pair of shapes, where the distance is
/// differentiable (the one-sided differences agree, so the witness points are unique).
fn check_gradient(robot: &Robot, scene: &Scene, configurations: usize, seed: u64) -> usize {
    let model = robot.collision_model().unwrap();
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    let mut query = CollisionQuery::new(robot).unwrap();
    let shape_distance = |q: &[f64], c: &basepose::PairContact| -> f64 {
        let poses = robot.collision_shape_poses(q).unwrap();
        let shapes = model.shapes();
        let (b, pose_b) = match c.b {
            Partner::Link(_) => (shapes[c.shape_b].shape(), poses[c.shape_b]),
            Partner::Obstacle(o) => {
                let part = &scene.obstacles()[o].parts()[c.shape_b];
                (part.shape(), *part.pose())
            }
        };
        signed_distance(shapes[c.shape_a].shape(), &poses[c.shape_a], b, &pose_b)
            .unwrap()
            .distance
    };
    // GJK stops within a relative tolerance of about 1e-7 of the distance, so the steps are large
    // enough for that to stay well below the tolerance. On a cylinder's or capsule's curved side
    // that tolerance leaves the normal (and so the gradient) about 1e-3 off; a ball against any
    // shape is exact (the centre is projected), and so are polytopes.
    let (h, mut checked) = (1e-4, 0);
    let mut worst = [0.0f64; 2];
    let curved = |c: &basepose::PairContact| {
        let shapes = model.shapes();
        let a = shapes[c.shape_a].shape().type_name();
        let b = match c.b {
            Partner::Link(_) => shapes[c.shape_b].shape().type_name(),
            Partner::Obstacle(o) => scene.obstacles()[o].parts()[c.shape_b].shape().type_name(),
        };
        let round = |k: &str| k == "cylinder" || k == "capsule";
        (round(a) || round(b)) && a != "sphere" && b != "sphere"
    };
    let mut gradient = vec![0.0; robot.dof()];
    for _ in 0..configurations {
        let q = robot
            .random_configuration(
                &mut rng,
                &basepose::BaseBox {
                    x: [-0.3, 0.3],
                    y: [-0.3, 0.3],
                },
            )
            .unwrap();
        let contacts = query
            .collisions(q.as_slice(), scene.obstacles(), 0.3)
            .unwrap()
            .to_vec();
        for contact in contacts.iter().filter(|c| c.contact.distance > 1e-3) {
            query.distance_gradient(contact, &mut gradient).unwrap();
            let d0 = shape_distance(q.as_slice(), contact);
            for k in 0..robot.dof() {
                let mut qp = q.clone();
                qp[k] += h;
                let mut qm = q.clone();
                qm[k] -= h;
                let (forward, backward) = (
                    (shape_distance(qp.as_slice(), contact) - d0) / h,
                    (d0 - shape_distance(qm.as_slice(), contact)) / h,
                );
                if (forward - backward).abs() > 1e-3 {
                    continue; // a kink: the witness points are not unique here
                }
                let central = 0.5 * (forward + backward);
                let round = usize::from(curved(contact));
                let relative = (gradient[k] - central).abs() / (1.0 + central.abs());
                worst[round] = worst[round].max(relative);
                assert!(
                    relative < [5e-4, 1e-2][round],
                    "{:?} dof {k}: {} vs {central}",
                    contact.names(model, scene.obstacles()),
                    gradient[k]
                );
                checked += 1;
            }
        }
    }
    eprintln!(
        "{}: {checked} derivatives checked, worst relative difference {:.1e} (a curved side of a cylinder or capsule: {:.1e})",
        robot.name(),
        worst[0],
        worst[1]
    );
    checked
}

#[test]
fn the_distance_gradient_matches_finite_differences() {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(5);
    let scene = random_scene(&mut rng, 10, [0.0, 0.0]);
    let checked = check_gradient(&tree(), &scene, 60, 6);
    assert!(checked > 500, "{checked} derivatives checked");
    let Some(root) = common::shared_file("robots") else {
        return;
    };
    let pr2 = RobotBuilder::from_file(root.join("pr2.urdf"), "l_gripper_tool_frame")
        .package_dirs([root.join("packages")])
        .srdf_file(root.join("srdf/pr2.srdf"))
        .build()
        .unwrap();
    let checked = check_gradient(&pr2, &scene, 8, 7);
    assert!(checked > 200, "{checked} derivatives checked on PR2");
}

#[test]
fn point_jacobians_match_the_tip_jacobian() {
    let robot = tree();
    let q = [0.3, -0.2, 0.8, 0.5, -0.7, 0.1];
    let mut frames = vec![basepose::Frame::identity(); robot.body_count()];
    robot.body_frames_into(&q, &mut frames);
    let (tip, jacobian) = robot.fk_jacobian(&q).unwrap();
    let mut linear = Matrix3xX::zeros(robot.dof());
    let point = Point3::from(tip.translation);
    robot
        .point_jacobian_into(&frames, robot.body_count() - 1, &point, &mut linear)
        .unwrap();
    assert!((&linear - jacobian.fixed_rows::<3>(0)).abs().max() < 1e-12);
    assert!(robot
        .point_jacobian_into(&frames, robot.body_count(), &point, &mut linear)
        .is_err());
}

#[test]
fn sampling_finds_the_pairs_always_and_never_in_collision() {
    let robot = tree();
    let sampled = robot.sample_collision_pairs(2000, 8).unwrap();
    assert_eq!(sampled.samples, 2000);
    let has = |list: &[[String; 2]], a: &str, b: &str| {
        list.iter().any(|[x, y]| (x == a && y == b) || (x == b && y == a))
    };
    // The head is 1.5 m up, out of the arm's reach (1.18 m at most): never.
    assert!(
        has(&sampled.never, "head", "fore") && has(&sampled.never, "head", "tip"),
        "{sampled:?}"
    );
    // The tip reaches down into the base box when j2 bends it down: sometimes.
    assert!(
        !has(&sampled.always, "root", "tip") && !has(&sampled.never, "root", "tip"),
        "{sampled:?}"
    );
    assert!(
        !has(&sampled.never, "root", "head") && !has(&sampled.always, "root", "head"),
        "adjacent: not tested"
    );
    assert_eq!(
        sampled.tested,
        robot.collision_model().unwrap().checked_pairs().len()
    );
    assert_eq!(
        sampled,
        robot.sample_collision_pairs(2000, 8).unwrap(),
        "the seed decides"
    );
    let disabled = robot
        .with_disabled_collisions(
            &sampled
                .disabled()
                .iter()
                .map(|[a, b]| (a.as_str(), b.as_str()))
                .collect::<Vec<_>>(),
        )
        .unwrap();
    assert!(
        disabled.collision_model().unwrap().checked_pairs().len()
            < robot.collision_model().unwrap().checked_pairs().len()
    );
    assert!(robot.sample_collision_pairs(0, 1).is_err());
}

#[test]
fn the_footprint_comes_from_the_real_base_meshes() {
    let Some(root) = common::shared_file("robots") else {
        return;
    };
    let pr2 = RobotBuilder::from_file(root.join("pr2.urdf"), "l_gripper_tool_frame")
        .package_dirs([root.join("packages")])
        .build()
        .unwrap();
    let radius = pr2.base_footprint().unwrap().circumscribed_radius();
    // base_L.stl's hull reaches (0.334, 0.269); the 1 mm box and the bellow alone gave 0.365.
    assert!((radius - 0.4299).abs() < 1e-3, "{radius}");
    let low = pr2
        .base_footprint_below(Some(0.3))
        .unwrap()
        .circumscribed_radius();
    assert!(low <= radius + 1e-12);
    let chain_only = RobotBuilder::from_file(root.join("pr2.urdf"), "l_gripper_tool_frame")
        .collision(false)
        .build()
        .unwrap();
    assert!(matches!(
        chain_only.base_footprint(),
        Err(Error::BaseMeshesNotRead { .. })
    ));
    assert!(
        !chain_only.warnings().iter().any(|w| w.contains("footprint")),
        "{:?}",
        chain_only.warnings()
    );
    assert!(matches!(
        pr2.base_footprint_below(Some(-1.0)),
        Err(Error::NoBaseGeometry { .. })
    ));
}
