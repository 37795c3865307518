//! The whole-body chain written back as URDF, with the planar base as real joints, for tools that
//! take URDF (MoveIt, TRAC-IK, pinocchio).

use crate::robot::{Base, Robot};
use crate::urdf::{ChainJoint, JointKind};

/// The travel given to the virtual base joints in [`Robot::to_urdf`] (m): URDF needs finite
/// limits on a prismatic joint, and no room is this large.
pub const BASE_TRAVEL_LIMIT: f64 = 1000.0;

impl Robot {
    /// The chain as a URDF document: the links and joints from the URDF root to the tip, with
    /// the three virtual base joints in front for a planar base (`basepose_world` ->
    /// prismatic `base_x` -> prismatic `base_y` -> continuous `base_theta` -> the root link), so
    /// that other tools (MoveIt, TRAC-IK, pinocchio) solve the same whole-body chain. The base
    /// joints get +-[`BASE_TRAVEL_LIMIT`] as limits. Geometry is not carried over.
    ///
    /// # Example
    /// ```
    /// use basepose::{Base, Robot};
    ///
    /// let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
    ///   <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
    /// </robot>"#;
    /// let robot = Robot::from_urdf_str(urdf, "b", Base::Planar)?;
    /// let whole_body = Robot::from_urdf_str(&robot.to_urdf(), "b", Base::Fixed)?;
    /// assert_eq!(whole_body.joint_names(), ["base_x", "base_y", "base_theta", "j"]);
    /// # Ok::<(), basepose::Error>(())
    /// ```
    pub fn to_urdf(&self) -> String {
        let mut xml = String::new();
        xml.push_str(&format!(
            "<?xml version=\"1.0\"?>\n<robot name=\"{}\">\n",
            escape(self.name())
        ));
        xml.push_str("  <!-- written by basepose: the chain from the URDF root to the tip");
        xml.push_str(if self.base() == Base::Planar {
            ", with the planar base in front -->\n"
        } else {
            " -->\n"
        });
        let mut links = vec![self.root_link().to_string()];
        links.extend(self.chain_joints().iter().map(|j| j.child.clone()));
        if self.base() == Base::Planar {
            links.splice(
                0..0,
                ["basepose_world", "basepose_base_x", "basepose_base_y"].map(String::from),
            );
        }
        for link in &links {
            xml.push_str(&format!("  <link name=\"{}\"/>\n", escape(link)));
        }
        if self.base() == Base::Planar {
            let base = [
                (
                    "base_x",
                    "prismatic",
                    "basepose_world",
                    "basepose_base_x",
                    "1 0 0",
                ),
                (
                    "base_y",
                    "prismatic",
                    "basepose_base_x",
                    "basepose_base_y",
                    "0 1 0",
                ),
                (
                    "base_theta",
                    "continuous",
                    "basepose_base_y",
                    self.root_link(),
                    "0 0 1",
                ),
            ];
            for (name, kind, parent, child, axis) in base {
                let limit = if kind == "prismatic" {
                    format!(
                        "\n    <limit lower=\"{}\" upper=\"{}\" effort=\"0\" velocity=\"0\"/>",
                        -BASE_TRAVEL_LIMIT, BASE_TRAVEL_LIMIT
                    )
                } else {
                    String::new()
                };
                xml.push_str(&format!(
                    "  <joint name=\"{name}\" type=\"{kind}\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{}\"/>\n    <axis xyz=\"{axis}\"/>{limit}\n  </joint>\n",
                    escape(child)
                ));
            }
        }
        for joint in self.chain_joints() {
            xml.push_str(&joint_xml(joint));
        }
        xml.push_str("</robot>\n");
        xml
    }
}

fn joint_xml(joint: &ChainJoint) -> String {
    let kind = match joint.kind {
        JointKind::Revolute => "revolute",
        JointKind::Continuous => "continuous",
        JointKind::Prismatic => "prismatic",
        JointKind::Fixed => "fixed",
    };
    let [t, [roll, pitch, yaw]] = joint.origin_xyz_rpy;
    let a = joint.axis;
    let mut xml = format!(
        "  <joint name=\"{}\" type=\"{kind}\">\n    <parent link=\"{}\"/>\n    <child link=\"{}\"/>\n    <origin xyz=\"{} {} {}\" rpy=\"{roll} {pitch} {yaw}\"/>\n",
        escape(&joint.name),
        escape(&joint.parent),
        escape(&joint.child),
        t[0],
        t[1],
        t[2]
    );
    if joint.kind != JointKind::Fixed {
        xml.push_str(&format!("    <axis xyz=\"{} {} {}\"/>\n", a.x, a.y, a.z));
    }
    if matches!(joint.kind, JointKind::Revolute | JointKind::Prismatic) {
        xml.push_str(&format!(
            "    <limit lower=\"{}\" upper=\"{}\" effort=\"{}\" velocity=\"{}\"/>\n",
            joint.lower, joint.upper, joint.effort, joint.velocity
        ));
    }
    if let Some(mimic) = &joint.mimic {
        xml.push_str(&format!(
            "    <mimic joint=\"{}\" multiplier=\"{}\" offset=\"{}\"/>\n",
            escape(&mimic.master),
            mimic.multiplier,
            mimic.offset
        ));
    }
    xml.push_str("  </joint>\n");
    xml
}

/// Escapes the characters XML does not allow in an attribute value.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
