//! The URDF as a document and as a tree: the checks the specification asks for that the parser
//! does not make, the one root and each link's parent joint, and the names nearest a typo.

use std::collections::{HashMap, HashSet};

use crate::error::{Error, Result};

/// What the URDF specification requires and urdf-rs does not check, checked on the XML before
/// urdf-rs reads it: nesting no deeper than [`crate::xml::MAX_XML_DEPTH`] (urdf-rs recurses),
/// unique link and joint names, and a `<limit>` on every revolute and prismatic joint (urdf-rs
/// reads a missing one as lower = upper = 0, a joint silently locked at 0).
pub(super) fn check_document(xml: &str, origin: &str) -> Result<()> {
    let malformed = |message: String| Error::UrdfParse {
        origin: origin.to_string(),
        message,
    };
    crate::xml::check_depth(xml, crate::xml::MAX_XML_DEPTH).map_err(|line| {
        malformed(format!(
            "elements nest more than {} levels deep (line {line})",
            crate::xml::MAX_XML_DEPTH
        ))
    })?;
    let xacro = || {
        malformed(
            "it is a xacro file (it uses <xacro:...> macros), not a URDF: expand it first, e.g. \
             `xacro robot.urdf.xacro > robot.urdf`"
                .to_string(),
        )
    };
    let document = roxmltree::Document::parse(xml).map_err(|e| {
        let message = e.to_string();
        if message.contains("xacro") {
            xacro()
        } else {
            malformed(message)
        }
    })?;
    let is_xacro =
        |node: &roxmltree::Node| node.tag_name().namespace().is_some_and(|ns| ns.contains("xacro"));
    if document
        .descendants()
        .any(|node| node.is_element() && is_xacro(&node))
    {
        return Err(xacro());
    }
    let robot = document.root_element();
    if !robot.has_tag_name("robot") {
        return Err(malformed(format!(
            "the root element is <{}>, not <robot>",
            robot.tag_name().name()
        )));
    }
    let mut links = HashSet::new();
    let mut joints = HashSet::new();
    for element in robot.children().filter(roxmltree::Node::is_element) {
        let name = element.attribute("name").unwrap_or_default();
        let (kind, seen) = match element.tag_name().name() {
            "link" => ("link", &mut links),
            "joint" => ("joint", &mut joints),
            _ => continue,
        };
        if !seen.insert(name) {
            return Err(Error::DuplicateName {
                kind,
                name: name.to_string(),
            });
        }
        let bounded = matches!(element.attribute("type"), Some("revolute" | "prismatic"));
        if kind == "joint" && bounded && !element.children().any(|c| c.has_tag_name("limit")) {
            return Err(Error::MissingJointLimit {
                joint: name.to_string(),
                kind: element.attribute("type").unwrap_or_default().to_string(),
            });
        }
    }
    Ok(())
}

/// The kinematic tree of a URDF: each link's parent joint, and the one root.
pub(super) struct Tree<'a> {
    pub(super) root: &'a str,
    parent_joint: HashMap<&'a str, &'a urdf_rs::Joint>,
}

impl<'a> Tree<'a> {
    pub(super) fn new(robot: &'a urdf_rs::Robot) -> Result<Self> {
        let links: HashMap<&str, ()> = robot.links.iter().map(|l| (l.name.as_str(), ())).collect();
        if links.is_empty() {
            return Err(Error::UrdfTree {
                message: "the URDF has no link".to_string(),
            });
        }
        let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        for joint in &robot.joints {
            for link in [&joint.parent.link, &joint.child.link] {
                if !links.contains_key(link.as_str()) {
                    return Err(Error::UrdfTree {
                        message: format!(
                            "joint {:?} names link {:?}, which is not defined",
                            joint.name, link
                        ),
                    });
                }
            }
            if let Some(other) = parent_joint.insert(joint.child.link.as_str(), joint) {
                return Err(Error::UrdfTree {
                    message: format!(
                        "link {:?} is the child of two joints, {:?} and {:?}",
                        joint.child.link, other.name, joint.name
                    ),
                });
            }
        }
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|name| !parent_joint.contains_key(name))
            .collect();
        match roots.as_slice() {
            [root] => {
                let tree = Tree { root, parent_joint };
                tree.ensure_every_link_hangs_from_the_root(robot)?;
                Ok(tree)
            }
            [] => Err(Error::UrdfTree {
                message: "every link has a parent, so the joints form a cycle".to_string(),
            }),
            several => Err(Error::UrdfTree {
                message: format!("it has {} root links: {}", several.len(), several.join(", ")),
            }),
        }
    }

    /// One root and one parent per link still allows a cycle apart from the root (`a -> b`,
    /// `b -> a`), from which walking up never ends: every link must be reached from the root.
    fn ensure_every_link_hangs_from_the_root(&self, robot: &urdf_rs::Robot) -> Result<()> {
        let mut children: HashMap<&str, Vec<&str>> = HashMap::new();
        for (child, joint) in &self.parent_joint {
            children
                .entry(joint.parent.link.as_str())
                .or_default()
                .push(child);
        }
        let mut reached: HashSet<&str> = HashSet::from([self.root]);
        let mut frontier = vec![self.root];
        while let Some(link) = frontier.pop() {
            for child in children.get(link).into_iter().flatten() {
                if reached.insert(child) {
                    frontier.push(child);
                }
            }
        }
        match robot.links.iter().find(|l| !reached.contains(l.name.as_str())) {
            None => Ok(()),
            Some(link) => Err(Error::UrdfTree {
                message: format!(
                    "link {:?} is not below the root link {:?}: its joints form a cycle",
                    link.name, self.root
                ),
            }),
        }
    }

    pub(super) fn has_link(&self, link: &str) -> bool {
        link == self.root || self.parent_joint.contains_key(link)
    }

    /// The joints from the root to `tip`, root first. Every link but the root has exactly one
    /// parent and there is one root, so walking up from the tip ends at the root.
    pub(super) fn path_to(&self, tip: &str) -> Vec<&'a urdf_rs::Joint> {
        let mut path = Vec::new();
        let mut link = tip;
        while let Some(joint) = self.parent_joint.get(link) {
            path.push(*joint);
            link = joint.parent.link.as_str();
        }
        path.reverse();
        path
    }
}

/// The `count` names closest to `wanted` by edit distance (ties keep URDF order), so that a typo
/// in a tip name comes back with the name that was meant.
pub(crate) fn nearest_names<'a>(
    wanted: &str,
    names: impl Iterator<Item = &'a str>,
    count: usize,
) -> Vec<String> {
    let mut scored: Vec<(usize, &str)> = names.map(|n| (edit_distance(wanted, n), n)).collect();
    scored.sort_by_key(|(d, _)| *d);
    scored
        .into_iter()
        .take(count)
        .map(|(_, n)| n.to_string())
        .collect()
}

/// Levenshtein distance over chars.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != *cb);
            diagonal = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_insertions_deletions_and_substitutions() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("abc", "abc"), 0);
    }

    #[test]
    fn nearest_names_puts_the_closest_first() {
        let names = ["amigo/grippoint_left", "amigo/base_link", "amigo/grippoint_right"];
        let nearest = nearest_names("amigo/gripoint_left", names.into_iter(), 2);
        assert_eq!(nearest, vec!["amigo/grippoint_left", "amigo/grippoint_right"]);
    }
}
