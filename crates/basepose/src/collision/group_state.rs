//! Reading the `<group_state>` elements of a MoveIt SRDF: named joint positions of a group
//! (a gripper's `open` and `close`, an arm's `tuck`), which a robot loader takes as the
//! positions of joints off the chain.

use crate::error::{Error, Result};

/// One `<group_state name=".." group="..">` and its `<joint name=".." value=".."/>` children.
#[derive(Clone, Debug, PartialEq)]
pub struct SrdfGroupState {
    /// `name`.
    pub name: String,
    /// `group`.
    pub group: String,
    /// The joints' names and positions (rad or m), in the file's order.
    pub joints: Vec<(String, f64)>,
}

/// The `<group_state>` elements of an SRDF document; `origin` names where it came from in
/// errors.
///
/// ```
/// let srdf = r#"<robot name="r">
///   <group_state name="open" group="gripper"><joint name="finger" value="0.04"/></group_state>
/// </robot>"#;
/// let states = basepose::read_srdf_group_states(srdf, "<string>")?;
/// assert_eq!((states[0].name.as_str(), states[0].group.as_str()), ("open", "gripper"));
/// assert_eq!(states[0].joints, [("finger".to_string(), 0.04)]);
/// # Ok::<(), basepose::Error>(())
/// ```
///
/// # Errors
/// [`Error::SrdfParse`] for text that is not XML, a root element other than `<robot>`, a
/// `<group_state>` without `name` or `group`, or a `<joint>` in one without `name` or without
/// a `value` that is one finite number (the line is named).
pub fn read_srdf_group_states(text: &str, origin: &str) -> Result<Vec<SrdfGroupState>> {
    let malformed = |message: String| Error::SrdfParse {
        origin: origin.to_string(),
        message,
    };
    crate::xml::check_depth(text, crate::xml::MAX_XML_DEPTH).map_err(|line| {
        malformed(format!(
            "elements nest more than {} levels deep (line {line})",
            crate::xml::MAX_XML_DEPTH
        ))
    })?;
    let document = roxmltree::Document::parse(text).map_err(|e| malformed(e.to_string()))?;
    let robot = document.root_element();
    if !robot.has_tag_name("robot") {
        return Err(malformed(format!(
            "the root element is <{}>, not <robot>",
            robot.tag_name().name()
        )));
    }
    // Finding the line scans the text: only for an error.
    let line = |node: roxmltree::Node| document.text_pos_at(node.range().start).row;
    robot
        .children()
        .filter(|n| n.has_tag_name("group_state"))
        .map(|element| {
            let attribute = |node: roxmltree::Node, name: &str| {
                node.attribute(name).map(str::to_string).ok_or_else(|| {
                    malformed(format!(
                        "line {}: <{}> has no {name}",
                        line(node),
                        node.tag_name().name()
                    ))
                })
            };
            let joints = element
                .children()
                .filter(|n| n.has_tag_name("joint"))
                .map(|joint| {
                    let name = attribute(joint, "name")?;
                    let value = attribute(joint, "value")?;
                    let mut numbers = value.split_whitespace().map(str::parse::<f64>);
                    match (numbers.next(), numbers.next()) {
                        (Some(Ok(v)), None) if v.is_finite() => Ok((name, v)),
                        _ => Err(malformed(format!(
                            "line {}: joint {name:?} of a <group_state> has value {value:?}, not one finite number (basepose places joints of one degree of freedom)",
                            line(joint)
                        ))),
                    }
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(SrdfGroupState {
                name: attribute(element, "name")?,
                group: attribute(element, "group")?,
                joints,
            })
        })
        .collect()
}

/// The joint positions of the group states `wanted` names: `name` (every group state of that
/// name, in the file's order: a `close` of each gripper) or `group/name`.
///
/// # Errors
/// [`Error::GroupStateNotFound`] listing the SRDF's group states when none has that name.
pub(crate) fn group_state_positions(
    states: &[SrdfGroupState],
    wanted: &str,
    origin: &str,
) -> Result<Vec<(String, f64)>> {
    let matching: Vec<&SrdfGroupState> = states
        .iter()
        .filter(|s| s.name == wanted || format!("{}/{}", s.group, s.name) == wanted)
        .collect();
    if matching.is_empty() {
        return Err(Error::GroupStateNotFound {
            name: wanted.to_string(),
            origin: origin.to_string(),
            known: states.iter().map(|s| format!("{}/{}", s.group, s.name)).collect(),
        });
    }
    Ok(matching.iter().flat_map(|s| s.joints.iter().cloned()).collect())
}
