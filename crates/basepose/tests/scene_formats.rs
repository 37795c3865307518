//! Scene files in MoveIt's formats: the `.scene` text (both of its variants) and the
//! `moveit_msgs/PlanningScene` YAML, written and read back to the bit; malformed and crafted
//! `.scene` text refused by line; the robot state a PlanningScene carries.

use std::path::PathBuf;

use basepose::{Error, Scene, SceneFormat, ShapeKind, UriResolver};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("basepose-scene-formats-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every part's shape, vertices and pose, as bits.
fn bits(scene: &Scene) -> Vec<(String, String, Vec<u64>)> {
    scene
        .shapes()
        .map(|(name, shape, pose)| {
            let mut numbers: Vec<f64> = pose.to_homogeneous().iter().copied().collect();
            let kind = match shape.kind() {
                ShapeKind::ConvexMesh { hull } => {
                    numbers.extend(hull.vertices().iter().flat_map(|p| [p.x, p.y, p.z]));
                    "hull".to_string()
                }
                other => format!("{other:?}"),
            };
            (
                name.to_string(),
                kind,
                numbers.iter().map(|v| v.to_bits()).collect(),
            )
        })
        .collect()
}

/// Obstacles of every shape both MoveIt formats hold, at turned poses whose numbers have no
/// short decimal form.
fn mixed_scene(dir: &std::path::Path) -> Scene {
    let mut scene = Scene::new();
    scene.set_name("kitchen counter");
    let turned = |x: f64, angle: f64| {
        Isometry3::from_parts(
            Translation3::new(x, 0.1 * x + 1.0 / 3.0, 0.7 + x / 7.0),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angle)
                * UnitQuaternion::from_euler_angles(0.1, 0.0, angle),
        )
    };
    scene
        .add_box("table", [1.2, 0.8, 1e-5], turned(2.0, 0.3))
        .unwrap();
    scene.add_sphere("lamp", 0.15, turned(-1.0, 1.1)).unwrap();
    scene.add_cylinder("bin", 0.2, 0.5, turned(0.5, -2.0)).unwrap();
    let cube = dir.join("cube.obj");
    std::fs::write(
        &cube,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nv 0.5 0.5 0.5\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 1 2 9\n",
    )
    .unwrap();
    scene
        .add_mesh("crate", &cube, turned(1.0, 0.7), [0.4, 0.5, 0.6])
        .unwrap();
    // A cone and an inline mesh come from a file.
    let yaml = "objects:\n  - id: funnel\n    primitives: [{type: cone, dimensions: [0.3, 0.1]}]\n    primitive_poses: [{position: [0.5, 0.25, 0.5], orientation: [0.1, 0.2, 0.3, 0.9273618495495703]}]\n  - id: wedge\n    meshes: [{vertices: [[0, 0, 0], [0.2, 0, 0], [0, 0.2, 0], [0, 0, 0.2], [5, 5, 5]], triangles: [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]}]\n    mesh_poses: [{position: [0.1, 0.2, 0.3]}]\n";
    let more = Scene::from_yaml_str(yaml, &UriResolver::new()).unwrap();
    for obstacle in more.obstacles() {
        scene
            .add_obstacle(obstacle.name(), obstacle.parts().to_vec())
            .unwrap();
    }
    scene
}

#[test]
fn both_moveit_formats_and_basepose_own_round_trip_to_the_bit() {
    let dir = scratch("round-trip");
    let mut scene = mixed_scene(&dir);
    scene
        .set_robot_state([("torso_lift_joint", 0.1 + 0.2), ("r_gripper_joint", 1.0 / 3.0)])
        .unwrap();
    let given = bits(&scene);
    assert_eq!(given.len(), 6);
    for (file, format) in [
        ("scene.yaml", SceneFormat::PlanningScene),
        ("scene.scene", SceneFormat::SceneText),
        ("own.yaml", SceneFormat::Basepose),
    ] {
        let path = dir.join(file);
        if format == SceneFormat::Basepose {
            scene.to_file_as(&path, format).unwrap();
        } else {
            scene.to_file(&path).unwrap();
        }
        let back = Scene::from_file(&path).unwrap();
        assert_eq!(bits(&back), given, "{file}");
        let names: Vec<&str> = back.obstacles().iter().map(|o| o.name()).collect();
        assert_eq!(
            names,
            ["table", "lamp", "bin", "crate", "funnel", "wedge"],
            "{file}"
        );
        if format != SceneFormat::Basepose {
            assert_eq!(back.name(), "kitchen counter", "{file}");
        }
        if format == SceneFormat::PlanningScene {
            assert_eq!(back.robot_state(), scene.robot_state());
            // Written again, the same text: nothing was lost or moved.
            assert_eq!(
                back.to_planning_scene_string().unwrap(),
                scene.to_planning_scene_string().unwrap()
            );
        }
        if format == SceneFormat::SceneText {
            assert_eq!(back.to_scene_string().unwrap(), scene.to_scene_string().unwrap());
        }
    }
    let text = scene.to_planning_scene_string().unwrap();
    assert!(text.contains("dimensions: [1.2, 0.8, 1.0e-5]"), "{text}");
    assert!(text.contains("operation: 0") && text.contains("is_diff: true"));
    assert!(
        !text.contains("resource"),
        "MoveIt's CollisionObject has no mesh file: {text}"
    );
}

#[test]
fn a_scene_in_another_frame_keeps_it_through_a_planning_scene() {
    let mut scene = Scene::new();
    scene.set_frame_id("odom_combined");
    scene
        .add_box("box", [0.2, 0.2, 0.2], Isometry3::translation(2.0, 0.0, 0.1))
        .unwrap();
    let text = scene.to_planning_scene_string().unwrap();
    let back = Scene::from_yaml_str(&text, &UriResolver::new()).unwrap();
    assert_eq!(back.frame_id(), "odom_combined");
    assert_eq!(bits(&back), bits(&scene));
    // Placed in the map frame by the pose of its frame.
    let placed = Scene::from_yaml_str_in_frames(
        &text,
        &UriResolver::new(),
        &[("odom_combined".to_string(), Isometry3::translation(1.0, 0.0, 0.0))],
    )
    .unwrap();
    assert_eq!(placed.frame_id(), "map");
    assert_eq!(placed.obstacles()[0].parts()[0].pose().translation.x, 3.0);
}

#[test]
fn a_capsule_is_refused_by_moveit_formats_naming_it() {
    let mut scene = Scene::new();
    scene
        .add_capsule("post", 0.05, 1.0, Isometry3::identity())
        .unwrap();
    for result in [scene.to_planning_scene_string(), scene.to_scene_string()] {
        let err = result.unwrap_err();
        assert!(
            matches!(&err, Error::SceneFormatShape { obstacle, shape: "capsule", .. } if obstacle == "post")
        );
        assert!(err.to_string().contains("own format"), "{err}");
    }
    assert!(scene.to_yaml_string().contains("capsule"));
}

/// A file as MoveIt 2's `saveGeometryToStream` writes one (six significant digits, the object
/// pose, colours, subframes).
const NEWER: &str = "kitchen
* table
1 0.5 0
0 0 0.707107 0.707107
2
box
1.2 0.8 0.05
0 0 0.725
0 0 0 1
0.8 0.5 0.2 1
cylinder
0.03 0.7
0.55 0.35 0.35
0 0 0 1
0 0 0 0
1
corner
0.6 0.4 0.75
0 0 0 1
* crate
0 0 0
0 0 0 1
1
mesh
4 4
0 0 0
0.2 0 0
0 0.2 0
0 0 0.2
0 1 2
0 1 3
0 2 3
1 2 3
2 0 0
0 0 0 1
0 0 0 0
0
.
";

/// The same table as MoveIt before 1.1 wrote it: no object pose, no subframes, the shapes'
/// poses in the planning frame.
const OLDER: &str = "kitchen
* table
2
box
1.2 0.8 0.05
1 0.5 0.725
0 0 0.707107 0.707107
0 0 0 0
cone
0.1 0.3
0 0 0.15
0 0 0 1
0 0 0 0
.
";

#[test]
fn moveit_files_of_both_variants_are_read_to_their_obstacles() {
    let scene = Scene::from_scene_str(NEWER).unwrap();
    assert_eq!(scene.name(), "kitchen");
    let table = scene.get("table").unwrap();
    assert_eq!(table.parts().len(), 2);
    let top = &table.parts()[0];
    assert_eq!(
        top.shape().kind(),
        &ShapeKind::Box {
            size: [1.2, 0.8, 0.05]
        }
    );
    // The object is turned 90 degrees about z at (1, 0.5, 0): its box's offset is along z.
    let p = top.pose().translation.vector;
    assert!((p - Vector3::new(1.0, 0.5, 0.725)).norm() < 1e-12, "{p}");
    let leg = &table.parts()[1];
    assert_eq!(
        leg.shape().kind(),
        &ShapeKind::Cylinder {
            radius: 0.03,
            length: 0.7
        }
    );
    let p = leg.pose().translation.vector;
    // (0.55, 0.35) turned by 90 degrees is (-0.35, 0.55), to six digits of the quaternion.
    assert!(
        (p - Vector3::new(1.0 - 0.35, 0.5 + 0.55, 0.35)).norm() < 1e-5,
        "{p}"
    );
    let crate_ = scene.get("crate").unwrap();
    let ShapeKind::ConvexMesh { hull } = crate_.parts()[0].shape().kind() else {
        panic!("a mesh is held as its hull");
    };
    assert_eq!(hull.vertices().len(), 4);
    assert_eq!(crate_.parts()[0].pose().translation.x, 2.0);

    let older = Scene::from_scene_str(OLDER).unwrap();
    let table = older.get("table").unwrap();
    let p = table.parts()[0].pose().translation.vector;
    assert_eq!([p.x, p.y, p.z], [1.0, 0.5, 0.725]);
    let ShapeKind::ConvexMesh { hull } = table.parts()[1].shape().kind() else {
        panic!("a cone is held as a hull");
    };
    // radius 0.1, length 0.3: the tip 0.15 above its frame, 0.3 above the floor.
    let top = hull.vertices().iter().map(|v| v.z).fold(f64::MIN, f64::max);
    assert_eq!(top, 0.15);
    // Written in the newer variant, read back the same.
    let again = Scene::from_scene_str(&older.to_scene_string().unwrap()).unwrap();
    assert_eq!(bits(&again), bits(&older));
}

/// The error of reading `text`, which must name `line` and contain `words`.
fn refused(text: &str, line: usize, words: &str) {
    let err = Scene::from_scene_str(text).unwrap_err();
    let message = err.to_string();
    assert!(matches!(err, Error::SceneFile { .. }), "{message}");
    assert!(
        message.contains(&format!("line {line}: ")),
        "{message} (expected line {line})"
    );
    assert!(message.contains(words), "{message} (expected {words:?})");
}

#[test]
fn malformed_scene_text_is_refused_naming_the_line() {
    let newer_box =
        |dims: &str| format!("s\n* a\n0 0 0\n0 0 0 1\n1\nbox\n{dims}\n0 0 0\n0 0 0 1\n0 0 0 0\n0\n.\n");
    // Numbers are read across lines, as MoveIt reads them: the position's x is taken for z.
    refused(
        &newer_box("1 2"),
        7,
        "the size of shape 0 of object \"a\": box size z is 0",
    );
    refused(&newer_box("1 2 x"), 7, "got \"x\"");
    refused(&newer_box("1 -2 3"), 7, "the size of shape 0 of object \"a\"");
    refused(&newer_box("1 nan 3"), 7, "finite number");
    refused(
        "s\n* a\n1\nbox\n1 1 1\n0 0 0\n0 0 0 1\n0 0 0 0\n",
        9,
        "the file ends",
    );
    refused(
        "s\n* a\n1\nbox\n1 1 1\n0 0 0\n0 0 0 1\n0 0 0 0\nend\n",
        9,
        "got \"end\"",
    );
    refused(
        "s\n* a\n1\ntorus\n1 1\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n",
        4,
        "(box, sphere, cylinder, cone or mesh), got \"torus\"",
    );
    refused(
        "s\n* floor\n1\nplane\n0 0 1 0\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n",
        4,
        "object \"floor\" is a plane, which is unbounded",
    );
    refused(
        "s\n*\n1\nsphere 1 0 0 0 0 0 0 1 0 0 0 0\n.\n",
        2,
        "the object's id",
    );
    refused("s\n*a\n", 2, "got \"*a\"");
    refused("s\n* a\n1\nbox\n1 1 1\n0 0 0\n0 0 2 0\n0 0 0 0\n.\n", 7, "norm 2");
    refused("s\n* a\n-1\n", 3, "a whole number");
    refused("s\n* a\n0\n.\n", 3, "has no shapes");
    refused(
        "s\n* a\n1\nsphere\n1\n0 0 0\n0 0 0 1\n0 0 0 0\n* a\n1\nsphere\n1\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n",
        9,
        "already has an obstacle named \"a\"",
    );
    refused(
        "s\n* m\n1\nmesh\n3 1\n0 0 0\n1 0 0\n0 1 0\n0 1 3\n",
        9,
        "each one of the 3 vertices",
    );
    refused(
        "s\n* m\n1\nmesh\n3 1\n0 0 0\n1 0 0\n0 1 0\n0 1 2\n0 0 0\n0 0 0 1\n0 0 0 0\n.\n",
        4,
        "shape 0 of object \"m\": mesh <inline mesh of \"m\"> is degenerate",
    );
    refused(
        "s\n* a\n1\nsphere\n1\n2e6 0 0\n0 0 0 1\n0 0 0 0\n.\n",
        6,
        "the pose of shape 0",
    );
    refused("", 1, "the file ends");
    assert!(Scene::from_scene_str("empty\n.\n").unwrap().is_empty());
}

#[test]
fn crafted_counts_are_refused_before_anything_is_allocated() {
    for text in [
        "s\n* a\n18446744073709551615\n",
        "s\n* a\n99999999999999999999999\n",
        "s\n* a\n1000000000\nbox\n",
        "s\n* a\n1\nmesh\n4000000000 4000000000\n",
        "s\n* a\n0 0 0\n0 0 0 1\n1\nsphere\n1\n0 0 0\n0 0 0 1\n0 0 0 0\n4294967295\n",
    ] {
        let err = Scene::from_scene_str(text).unwrap_err().to_string();
        assert!(
            err.contains("more than the") || err.contains("a whole number"),
            "{text:?}: {err}"
        );
    }
}

#[test]
fn a_planning_scene_robot_state_is_kept_and_checked() {
    let text =
        "robot_state:\n  joint_state: {name: [a, b], position: [0.5, -1]}\n  is_diff: true\nis_diff: true\n";
    let scene = Scene::from_yaml_str(text, &UriResolver::new()).unwrap();
    assert_eq!(
        scene.robot_state(),
        [("a".to_string(), 0.5), ("b".to_string(), -1.0)]
    );
    for (bad, words) in [
        (
            "robot_state: {joint_state: {name: [a, b], position: [0.5]}}",
            "2 names but 1 positions",
        ),
        (
            "robot_state: {joint_state: {name: [a, a], position: [0.5, 1]}}",
            "\"a\" twice",
        ),
        (
            "robot_state: {joint_state: {name: [a], position: [x]}}",
            "position[0]: must be a finite number",
        ),
    ] {
        let err = Scene::from_yaml_str(bad, &UriResolver::new())
            .unwrap_err()
            .to_string();
        assert!(err.contains(words), "{bad}: {err}");
    }
    let mut scene = Scene::new();
    assert!(scene.set_robot_state([("a", f64::NAN)]).is_err());
    assert!(scene.robot_state().is_empty());
}

#[test]
fn no_cut_or_changed_scene_text_panics() {
    let ok_or_refused = |text: &str| match Scene::from_scene_str(text) {
        Ok(_) | Err(Error::SceneFile { .. }) => {}
        Err(e) => panic!("{text:?}: {e:?}"),
    };
    for (end, _) in NEWER.char_indices() {
        ok_or_refused(&NEWER[..end]);
    }
    for (at, _) in NEWER.char_indices() {
        for replacement in ["x", "-", "9999999999", "\u{e9}", " ", "\n", "*", "."] {
            let mut text = NEWER.to_string();
            let width = NEWER[at..].chars().next().map_or(0, char::len_utf8);
            text.replace_range(at..at + width, replacement);
            ok_or_refused(&text);
        }
    }
}
