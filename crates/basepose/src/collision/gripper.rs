//! Finding a gripper at the tip left closed: finger joints off the chain that no joint position
//! gave, at 0 where 0 is an end of their range (a gripper's closed position, as URDFs usually
//! have it), so that the model holds the fingers shut where the robot will grasp with them open.

use std::collections::HashMap;

use crate::robot::Robot;
use crate::urdf::{JointKind, TreeJointKind, UrdfLinks};

/// The joints of a gripper at the tip that stay closed: joints off the chain hanging from the
/// tip's parent link or a link below it at most [`NEAR_JOINTS`] moving joint away (the hand),
/// named like a gripper's (`finger`, `gripper`), revolute or prismatic and not mimics, not
/// among `given`, at 0 where 0 is their lower or upper limit, and moving links with collision
/// geometry. In URDF order.
/// How many moving joints may lie between the tip's parent link and a finger joint's parent
/// for the finger to be the tip's: a wrist's last joint (a tip at the wrist, the gripper beyond
/// its roll), not an elbow's.
const NEAR_JOINTS: usize = 1;

pub(crate) fn closed_gripper_joints(
    robot: &Robot,
    urdf: &UrdfLinks,
    values: &[f64],
    given: &[&str],
) -> Vec<String> {
    let Some(tip) = urdf.link_index(robot.tip_link()) else {
        return Vec::new();
    };
    let Some(hand) = urdf.links[tip].parent_joint.map(|j| urdf.joints[j].parent) else {
        return Vec::new();
    };
    let chain: HashMap<&str, ()> = robot
        .chain_joints()
        .iter()
        .map(|j| (j.name.as_str(), ()))
        .collect();
    // Whether each link, or one below it, has collision geometry.
    let mut shaped = vec![false; urdf.links.len()];
    for (index, link) in urdf.links.iter().enumerate() {
        if link.collisions.is_empty() {
            continue;
        }
        let mut at = Some(index);
        while let Some(link) = at.filter(|&l| !shaped[l]) {
            shaped[link] = true;
            at = urdf.links[link].parent_joint.map(|j| urdf.joints[j].parent);
        }
    }
    // Whether a link is `hand` or below it, at most NEAR_JOINTS moving joints away (a tree has
    // at most as many levels as links).
    let near_hand = |mut link: usize| {
        let mut moving = 0;
        for _ in 0..=urdf.links.len() {
            if link == hand {
                return moving <= NEAR_JOINTS;
            }
            let Some(j) = urdf.links[link].parent_joint else {
                return false;
            };
            moving += usize::from(urdf.joints[j].is_movable());
            link = urdf.joints[j].parent;
        }
        false
    };
    urdf.joints
        .iter()
        .zip(values)
        .filter(|(joint, &value)| {
            let name = joint.name.to_ascii_lowercase();
            matches!(
                joint.kind,
                TreeJointKind::Chainable(JointKind::Revolute | JointKind::Prismatic)
            ) && joint.mimic.is_none()
                && (name.contains("finger") || name.contains("gripper"))
                && !chain.contains_key(joint.name.as_str())
                && !given.contains(&joint.name.as_str())
                && value == 0.0
                && joint.lower < joint.upper
                && (joint.lower == 0.0 || joint.upper == 0.0)
                && shaped[joint.child]
                && near_hand(joint.parent)
        })
        .map(|(joint, _)| joint.name.clone())
        .collect()
}

/// The warning for `joints` of a gripper left closed.
pub(crate) fn closed_gripper_warning(joints: &[String]) -> String {
    format!(
        "the gripper at the tip is closed: finger joint(s) {} stay at 0, the end of their range, as no joint_positions gave them; pass joint_positions (the SRDF's \"open\" group_state, or their positions) to check the robot with the gripper as it grasps",
        joints.join(", ")
    )
}
