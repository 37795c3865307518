//! Real published URDFs load with the chains their README lists, and bad URDFs are refused with
//! errors that name the culprit.

mod common;

use basepose::{Base, Error, LimitSource, Robot, UrdfChain};
use common::reference_file;

fn arm(prefix: &str, names: &[&str], suffix: &str) -> Vec<String> {
    names.iter().map(|n| format!("{prefix}{n}{suffix}")).collect()
}

fn with_base(joints: Vec<String>) -> Vec<String> {
    let mut names: Vec<String> = basepose::BASE_JOINT_NAMES.iter().map(|s| s.to_string()).collect();
    names.extend(joints);
    names
}

fn amigo_arm(side: &str) -> Vec<String> {
    let mut joints = vec!["torso_joint".to_string()];
    let names = [
        "shoulder_yaw_joint",
        "shoulder_pitch_joint",
        "shoulder_roll_joint",
        "elbow_pitch_joint",
        "elbow_roll_joint",
        "wrist_pitch_joint",
        "wrist_yaw_joint",
    ];
    joints.extend(arm("", &names, &format!("_{side}")));
    joints
}

fn pr2_arm(side: &str) -> Vec<String> {
    let mut joints = vec!["torso_lift_joint".to_string()];
    let names = [
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "upper_arm_roll_joint",
        "elbow_flex_joint",
        "forearm_roll_joint",
        "wrist_flex_joint",
        "wrist_roll_joint",
    ];
    joints.extend(arm(&format!("{side}_"), &names, ""));
    joints
}

#[test]
fn every_reference_robot_loads_with_the_joints_its_readme_lists() {
    let tiago: Vec<String> = std::iter::once("torso_lift_joint".to_string())
        .chain((1..=7).map(|i| format!("arm_{i}_joint")))
        .collect();
    let stretch: Vec<String> = [
        "joint_lift",
        "joint_arm_l3",
        "joint_arm_l2",
        "joint_arm_l1",
        "joint_arm_l0",
        "joint_wrist_yaw",
        "joint_wrist_pitch",
        "joint_wrist_roll",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let cases = [
        ("amigo.urdf", "amigo/grippoint_left", amigo_arm("left")),
        ("amigo.urdf", "amigo/grippoint_right", amigo_arm("right")),
        ("pr2.urdf", "l_gripper_tool_frame", pr2_arm("l")),
        ("pr2.urdf", "r_gripper_tool_frame", pr2_arm("r")),
        ("tiago.urdf", "hand_grasping_frame", tiago.clone()),
        ("tiago.urdf", "arm_tool_link", tiago),
        ("stretch.urdf", "link_grasp_center", stretch),
    ];
    for (file, tip, joints) in cases {
        let Some(path) = reference_file(file) else {
            return;
        };
        let robot = common::published_builder(&path, tip)
            .build()
            .unwrap_or_else(|e| panic!("{file} {tip}: {e}"));
        assert_eq!(robot.joint_names(), with_base(joints), "{file} {tip}");
        let q = robot.mid_configuration();
        assert!(robot.fk(q.as_slice()).is_ok());
    }
}

#[test]
fn continuous_joints_and_the_base_are_unbounded() {
    let Some(path) = reference_file("pr2.urdf") else {
        return;
    };
    let robot = common::published_builder(&path, "l_gripper_tool_frame")
        .build()
        .unwrap();
    for dof in robot.dofs() {
        let unbounded = dof.kind.is_base()
            || dof.name.ends_with("forearm_roll_joint")
            || dof.name.ends_with("wrist_roll_joint");
        assert_eq!(!dof.is_bounded(), unbounded, "{}", dof.name);
    }
}

#[test]
fn soft_limits_are_within_the_hard_ones_and_tighter_on_pr2() {
    let Some(file) = reference_file("pr2.urdf") else {
        return;
    };
    let hard = Robot::from_chain(
        UrdfChain::from_file(&file, "l_gripper_tool_frame", LimitSource::Hard).unwrap(),
        Base::Planar,
    )
    .unwrap();
    let soft = Robot::from_chain(
        UrdfChain::from_file(&file, "l_gripper_tool_frame", LimitSource::Soft).unwrap(),
        Base::Planar,
    )
    .unwrap();
    let mut tighter = 0;
    for (h, s) in hard.dofs().iter().zip(soft.dofs()) {
        assert!(s.lower >= h.lower && s.upper <= h.upper, "{}", h.name);
        if s.lower > h.lower || s.upper < h.upper {
            tighter += 1;
        }
    }
    assert!(tighter >= 4, "only {tighter} joints have tighter soft limits");
}

const TWO_LINKS: &str = r#"<robot name="t">
  <link name="root"/><link name="tip"/>
  <joint name="j" type="revolute">
    <parent link="root"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"#;

fn load(xml: &str, tip: &str) -> Error {
    Robot::from_urdf_str(xml, tip, Base::Fixed).expect_err("the URDF must be refused")
}

#[test]
fn malformed_xml_is_a_parse_error() {
    assert!(matches!(
        load("<robot name='x'><link name=", "tip"),
        Error::UrdfParse { .. }
    ));
}

#[test]
fn a_missing_file_names_the_path() {
    let err = Robot::from_urdf_file("/no/such/robot.urdf", "tip", Base::Planar).unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
    assert!(err.to_string().contains("/no/such/robot.urdf"));
}

#[test]
fn an_unknown_tip_lists_the_nearest_link_names() {
    match load(TWO_LINKS, "tpi") {
        Error::LinkNotFound { link, nearest } => {
            assert_eq!(link, "tpi");
            assert_eq!(nearest[0], "tip");
        }
        other => panic!("{other}"),
    }
}

#[test]
fn several_roots_are_refused_naming_them() {
    let xml = TWO_LINKS.replace(
        "<link name=\"tip\"/>",
        "<link name=\"tip\"/><link name=\"stray\"/>",
    );
    let err = load(&xml, "tip");
    assert!(matches!(err, Error::UrdfTree { .. }));
    assert!(err.to_string().contains("stray"), "{err}");
}

/// A cycle apart from the root (each link still has one parent, the root none) is refused naming
/// a link of it, for any tip: walking up from a link of the cycle would never end.
#[test]
fn a_cycle_apart_from_the_root_is_refused_naming_a_link_of_it() {
    let cycle = r#"
  <link name="a"/><link name="b"/>
  <joint name="a_to_b" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="b_to_a" type="revolute"><parent link="b"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    let xml = TWO_LINKS.replace("</robot>", cycle);
    for tip in ["a", "tip"] {
        let err = load(&xml, tip);
        assert!(matches!(err, Error::UrdfTree { .. }), "{err}");
        let message = err.to_string();
        assert!(
            message.contains("\"a\"") || message.contains("\"b\""),
            "{message}"
        );
        assert!(message.contains("cycle"), "{message}");
    }
}

#[test]
fn floating_and_planar_joints_on_the_chain_are_refused() {
    for kind in ["floating", "planar"] {
        let xml = TWO_LINKS.replace("type=\"revolute\"", &format!("type=\"{kind}\""));
        match load(&xml, "tip") {
            Error::UnsupportedJoint { joint, kind: found } => {
                assert_eq!(joint, "j");
                assert_eq!(found, kind);
            }
            other => panic!("{other}"),
        }
    }
}

#[test]
fn lower_above_upper_is_refused() {
    let xml = TWO_LINKS.replace("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\"");
    assert!(
        matches!(load(&xml, "tip"), Error::InvalidLimits { lower, upper, .. } if lower == 1.0 && upper == -1.0)
    );
}

#[test]
fn a_zero_axis_on_a_movable_joint_is_refused() {
    let xml = TWO_LINKS.replace("xyz=\"0 0 1\"", "xyz=\"0 0 0\"");
    assert!(matches!(load(&xml, "tip"), Error::InvalidAxis { joint, .. } if joint == "j"));
}

#[test]
fn a_zero_axis_on_a_fixed_joint_is_fine() {
    let xml = TWO_LINKS
        .replace("xyz=\"0 0 1\"", "xyz=\"0 0 0\"")
        .replace("revolute", "fixed");
    assert!(Robot::from_urdf_str(&xml, "tip", Base::Planar).is_ok());
}

#[test]
fn a_fixed_chain_without_a_base_has_no_dof() {
    let xml = TWO_LINKS.replace("revolute", "fixed");
    assert!(matches!(load(&xml, "tip"), Error::EmptyChain { .. }));
}

#[test]
fn a_mimic_joint_whose_master_is_off_the_chain_is_refused() {
    let xml = TWO_LINKS.replace("</joint>", "<mimic joint=\"elsewhere\"/></joint>");
    assert!(matches!(load(&xml, "tip"), Error::UnsupportedMimic { master, .. } if master == "elsewhere"));
}

#[test]
fn configurations_of_the_wrong_length_or_with_nan_are_refused() {
    let robot = Robot::from_urdf_str(TWO_LINKS, "tip", Base::Planar).unwrap();
    assert!(matches!(robot.fk(&[0.0; 3]), Err(Error::Shape { .. })));
    assert!(matches!(
        robot.jacobian(&[0.0, f64::NAN, 0.0, 0.0]),
        Err(Error::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        robot.fk(&[0.0, 0.0, f64::INFINITY, 0.0]),
        Err(Error::NonFinite { index: 2, .. })
    ));
}

/// A base collision shape with a negative or non-finite size, or a non-finite origin, is refused
/// naming the link and the number (it would otherwise surface as a nameless footprint point).
#[test]
fn a_bad_base_collision_shape_names_the_link_and_the_field() {
    let cases = [
        (r#"<box size="0.5 nan 0.3"/>"#, "", "box size"),
        (r#"<cylinder radius="-0.2" length="0.5"/>"#, "", "cylinder radius"),
        (r#"<sphere radius="inf"/>"#, "", "sphere radius"),
        (
            r#"<box size="0.5 0.5 0.3"/>"#,
            r#"<origin xyz="0 nan 0"/>"#,
            "origin",
        ),
    ];
    for (geometry, origin, field) in cases {
        let collision = format!(
            "<link name=\"root\"><collision>{origin}<geometry>{geometry}</geometry></collision></link>"
        );
        let xml = TWO_LINKS.replace("<link name=\"root\"/>", &collision);
        let err = load(&xml, "tip");
        assert!(
            matches!(err, Error::InvalidCollisionShape { .. }),
            "{geometry}: {err}"
        );
        let message = err.to_string();
        assert!(
            message.contains("\"root\"") && message.contains(field),
            "{message}"
        );
    }
}

/// A document nested far deeper than any URDF is refused before a parser recurses into it (the
/// parser underneath would overflow the stack at about 15,000 levels).
#[test]
fn excessive_nesting_is_refused_before_parsing() {
    let deep = format!(
        "<robot name=\"t\">{}{}</robot>",
        "<a>".repeat(15_000),
        "</a>".repeat(15_000)
    );
    let err = load(&deep, "tip");
    assert!(matches!(err, Error::UrdfParse { .. }), "{err}");
    assert!(err.to_string().contains("nest more than 256 levels"), "{err}");
}

#[test]
fn a_revolute_or_prismatic_joint_without_limit_is_refused_naming_it() {
    for kind in ["revolute", "prismatic"] {
        let xml = TWO_LINKS
            .replace("type=\"revolute\"", &format!("type=\"{kind}\""))
            .replace(
                "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>",
                "",
            );
        match load(&xml, "tip") {
            Error::MissingJointLimit { joint, kind: found } => {
                assert_eq!(joint, "j");
                assert_eq!(found, kind);
            }
            other => panic!("{other}"),
        }
    }
    // A continuous joint needs none.
    let xml = TWO_LINKS
        .replace("type=\"revolute\"", "type=\"continuous\"")
        .replace(
            "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>",
            "",
        );
    assert!(Robot::from_urdf_str(&xml, "tip", Base::Fixed).is_ok());
}

#[test]
fn duplicate_link_or_joint_names_are_refused_naming_them() {
    let xml = TWO_LINKS.replace(
        "<link name=\"tip\"/>",
        "<link name=\"tip\"/><link name=\"root\"/>",
    );
    assert!(matches!(load(&xml, "tip"), Error::DuplicateName { kind: "link", name } if name == "root"));
    let second = r#"<link name="other"/><joint name="j" type="fixed"><parent link="root"/><child link="other"/></joint></robot>"#;
    let xml = TWO_LINKS.replace("</robot>", second);
    assert!(matches!(load(&xml, "tip"), Error::DuplicateName { kind: "joint", name } if name == "j"));
}

#[test]
fn a_xacro_file_is_refused_with_the_command_that_expands_it() {
    let xacro = r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="l" value="0.5"/><link name="root"/></robot>"#;
    let err = load(xacro, "root");
    assert!(matches!(err, Error::UrdfParse { .. }), "{err}");
    assert!(
        err.to_string().contains("xacro robot.urdf.xacro > robot.urdf"),
        "{err}"
    );
}
