//! The positions of joints off the chain from a MoveIt robot state and SRDF group states, and the
//! warning of a gripper at the tip left closed.

use basepose::{Error, RobotBuilder, Scene, UriResolver};

/// An arm whose hand carries two fingers (one a mimic) and a camera, beside a head.
const URDF: &str = r#"<robot name="r">
  <link name="base"/><link name="forearm"/><link name="hand"/><link name="tool"/>
  <link name="finger"><collision><origin xyz="0.05 0 0"/><geometry><box size="0.1 0.02 0.02"/></geometry></collision></link>
  <link name="finger2"><collision><origin xyz="-0.05 0 0"/><geometry><box size="0.1 0.02 0.02"/></geometry></collision></link>
  <link name="head"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
  <joint name="elbow" type="revolute"><parent link="base"/><child link="forearm"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="wrist" type="revolute"><parent link="forearm"/><child link="hand"/><origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="hand"/><child link="tool"/><origin xyz="0.1 0 0"/></joint>
  <joint name="finger_joint" type="revolute"><parent link="hand"/><child link="finger"/><origin xyz="0 0.03 0"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="0.6" effort="1" velocity="1"/></joint>
  <joint name="finger2_joint" type="revolute"><parent link="hand"/><child link="finger2"/><origin xyz="0 -0.03 0"/>
    <axis xyz="0 0 1"/><limit lower="-0.6" upper="0" effort="1" velocity="1"/><mimic joint="finger_joint" multiplier="-1"/></joint>
  <joint name="pan" type="revolute"><parent link="base"/><child link="head"/><origin xyz="0 0 1.2"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

const SRDF: &str = r#"<robot name="r">
  <group_state name="open" group="gripper"><joint name="finger_joint" value="0.5"/></group_state>
  <group_state name="home" group="arm"><joint name="elbow" value="0.1"/><joint name="wrist" value="0.2"/></group_state>
  <group_state name="home" group="head"><joint name="pan" value="0.3"/></group_state>
</robot>"#;

fn gripper_warnings(robot: &basepose::Robot) -> Vec<String> {
    robot
        .warnings()
        .into_iter()
        .filter(|w| w.contains("gripper at the tip is closed"))
        .collect()
}

/// The poses of every collision shape at the configuration 0, as bits.
fn placements(robot: &basepose::Robot) -> Vec<Vec<u64>> {
    let q = vec![0.0; robot.dof()];
    robot
        .collision_shape_poses(&q)
        .unwrap()
        .iter()
        .map(|pose| pose.to_homogeneous().iter().map(|v| v.to_bits()).collect())
        .collect()
}

#[test]
fn a_closed_gripper_at_the_tip_is_warned_of_until_its_fingers_are_given() {
    let closed = RobotBuilder::from_str(URDF, "tool").build().unwrap();
    let warnings = gripper_warnings(&closed);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("finger_joint stay at 0"), "{}", warnings[0]);
    assert!(
        !warnings[0].contains("finger2_joint"),
        "a mimic follows: {}",
        warnings[0]
    );
    for builder in [
        RobotBuilder::from_str(URDF, "tool").joint_position("finger_joint", 0.0),
        RobotBuilder::from_str(URDF, "tool")
            .srdf_text(SRDF, "r.srdf")
            .group_state("open"),
        RobotBuilder::from_str(URDF, "tool").robot_state([("finger_joint", 0.2)]),
        // A tip far from the hand: the fingers are not its.
        RobotBuilder::from_str(URDF, "forearm"),
    ] {
        assert!(gripper_warnings(&builder.build().unwrap()).is_empty());
    }
}

#[test]
fn group_states_and_robot_states_place_the_joints_off_the_chain() {
    let by_value = RobotBuilder::from_str(URDF, "tool")
        .joint_positions([("finger_joint", 0.5), ("pan", 0.3)])
        .build()
        .unwrap();
    let by_state = RobotBuilder::from_str(URDF, "tool")
        .srdf_text(SRDF, "r.srdf")
        .group_state("open")
        .group_state("head/home")
        .build()
        .unwrap();
    assert_eq!(placements(&by_state), placements(&by_value));
    let defaults = RobotBuilder::from_str(URDF, "tool").build().unwrap();
    assert_ne!(placements(&defaults), placements(&by_value));
    // "home" names the arm's too, whose joints are on the chain.
    let err = RobotBuilder::from_str(URDF, "tool")
        .srdf_text(SRDF, "r.srdf")
        .group_state("home")
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::InvalidJointPosition { joint, .. } if joint == "elbow"),
        "{err}"
    );
    let err = RobotBuilder::from_str(URDF, "tool")
        .srdf_text(SRDF, "r.srdf")
        .group_state("closed")
        .build()
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "no SRDF group_state named \"closed\" (the SRDF r.srdf has gripper/open, arm/home, head/home); give its name or group/name"
    );
    // A MoveIt robot state lists every joint: the chain's, the mimic and the fixed one are
    // passed over; given later, a position wins.
    let text = "robot_state:\n  joint_state:\n    name: [elbow, wrist, tool_joint, finger_joint, finger2_joint, pan]\n    position: [1.0, 1.0, 0.0, 0.1, -0.1, 0.3]\nis_diff: true\n";
    let scene = Scene::from_yaml_str(text, &UriResolver::new()).unwrap();
    let from_scene = RobotBuilder::from_str(URDF, "tool")
        .robot_state(scene.robot_state().iter().map(|(n, v)| (n.as_str(), *v)))
        .joint_position("finger_joint", 0.5)
        .build()
        .unwrap();
    assert_eq!(placements(&from_scene), placements(&by_value));
    let err = RobotBuilder::from_str(URDF, "tool")
        .robot_state([("knee", 0.0)])
        .build()
        .unwrap_err();
    assert!(matches!(err, Error::JointNotFound { .. }), "{err}");
    let err = RobotBuilder::from_str(URDF, "tool")
        .robot_state([("pan", 3.0)])
        .build()
        .unwrap_err();
    assert!(err.to_string().contains("outside the joint's limits"), "{err}");
}
