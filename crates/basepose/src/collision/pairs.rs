//! Which pairs of links are checked: the rules decided on the URDF tree (rigidly connected and
//! adjacent links never are), the SRDF's and the user's disabled pairs, and the split of the
//! checked pairs into those whose distance changes with the chain's joints and those whose
//! distance is computed once.

use std::collections::HashSet;

use super::joint::one_joint;
use super::model::{CollisionModel, DisabledReason, TreeData};
use crate::error::Result;
use crate::geometry::narrow::{Narrow, Start};
use crate::geometry::Contact;
use crate::robot::Robot;
use crate::urdf::UrdfLinks;
use parry3d_f64::math::Vector;

/// Whether a pair of links is checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PairStatus {
    Checked,
    Disabled(DisabledReason),
}

/// A checked pair of links on the same body: its distance, computed once, in the body's frame.
#[derive(Clone, Debug)]
pub(crate) struct ConstantPair {
    pub(crate) a: u32,
    pub(crate) b: u32,
    pub(crate) shape_a: u32,
    pub(crate) shape_b: u32,
    pub(crate) body: u32,
    pub(crate) contact: Contact,
}

/// Each URDF link's rigid group: the connected components of the tree's fixed joints, numbered
/// by the lowest link index in each.
pub(crate) fn rigid_groups(urdf: &UrdfLinks) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..urdf.links.len()).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for joint in urdf.joints.iter().filter(|j| !j.is_movable()) {
        let (a, b) = (find(&mut parent, joint.parent), find(&mut parent, joint.child));
        let (low, high) = (a.min(b), a.max(b));
        parent[high] = low;
    }
    (0..urdf.links.len()).map(|i| find(&mut parent, i)).collect()
}

/// The status of every pair of the model's links from the tree alone: rigid, adjacent or checked.
pub(crate) fn tree_status(tree: &TreeData, links: &[usize]) -> Vec<PairStatus> {
    let adjacent: HashSet<(usize, usize)> = tree
        .urdf
        .joints
        .iter()
        .filter(|j| j.is_movable())
        .map(|j| {
            let (a, b) = (tree.group[j.parent], tree.group[j.child]);
            (a.min(b), a.max(b))
        })
        .collect();
    let n = links.len();
    let mut status = vec![PairStatus::Checked; n * n];
    for a in 0..n {
        for b in 0..n {
            let (ga, gb) = (tree.group[links[a]], tree.group[links[b]]);
            status[a * n + b] = if a == b || ga == gb {
                PairStatus::Disabled(DisabledReason::Rigid)
            } else if adjacent.contains(&(ga.min(gb), ga.max(gb))) {
                PairStatus::Disabled(DisabledReason::Adjacent)
            } else {
                PairStatus::Checked
            };
        }
    }
    status
}

/// Disables the pair `a`, `b` for `reason` unless it is disabled already.
pub(crate) fn disable(status: &mut [PairStatus], n: usize, a: usize, b: usize, reason: DisabledReason) {
    for k in [a * n + b, b * n + a] {
        if status[k] == PairStatus::Checked {
            status[k] = PairStatus::Disabled(reason);
        }
    }
}

impl CollisionModel {
    /// Splits the checked pairs into moving pairs and constant ones, computing the distance of
    /// each constant pair (over all their shapes) in the frame of their common body, and the
    /// bounds of the moving pairs one joint of `robot` moves ([`super::joint`]). Constant
    /// pairs computed before for a pair still checked are kept rather than computed again.
    ///
    /// # Errors
    /// [`crate::Error::GeometryQuery`] when a query fails on a pair of shapes.
    pub(crate) fn split_pairs(&mut self, robot: &Robot, narrow: &mut Narrow) -> Result<()> {
        let n = self.links.len();
        let old = std::mem::take(&mut self.constant);
        let mut moving = Vec::new();
        let mut constant = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                if self.status[a * n + b] != PairStatus::Checked {
                    continue;
                }
                let body = self.links[a].placement.body;
                if self.links[b].placement.body != body {
                    moving.push([a as u32, b as u32]);
                    continue;
                }
                if let Some(known) = old.iter().find(|c| (c.a as usize, c.b as usize) == (a, b)) {
                    constant.push(known.clone());
                    continue;
                }
                let mut best: Option<ConstantPair> = None;
                for i in self.links[a].shapes.clone() {
                    for j in self.links[b].shapes.clone() {
                        let (s, t) = (&self.shapes[i], &self.shapes[j]);
                        let mut toward = Vector::ZERO;
                        let contact = narrow.contact(
                            &s.shape,
                            &s.in_body,
                            &t.shape,
                            &t.in_body,
                            f64::INFINITY,
                            Start::along(&mut toward),
                        )?;
                        let Some(contact) = contact else { continue };
                        if best
                            .as_ref()
                            .map_or(true, |c| contact.distance < c.contact.distance)
                        {
                            best = Some(ConstantPair {
                                a: a as u32,
                                b: b as u32,
                                shape_a: i as u32,
                                shape_b: j as u32,
                                body: body as u32,
                                contact,
                            });
                        }
                    }
                }
                constant.extend(best);
            }
        }
        constant.sort_by(|x, y| x.contact.distance.total_cmp(&y.contact.distance));
        // A pair on one body that overlaps is in collision whatever the chain does: no
        // configuration can tell it apart, so it is disabled, as MoveIt's setup assistant
        // disables the pairs it finds always in collision.
        for pair in constant.iter().filter(|c| c.contact.distance < 0.0) {
            self.overlapping.push((pair.a, pair.b, -pair.contact.distance));
            disable(
                &mut self.status,
                n,
                pair.a as usize,
                pair.b as usize,
                DisabledReason::Overlapping,
            );
        }
        constant.retain(|c| c.contact.distance >= 0.0);
        self.one_joint.clear();
        self.one_joint_of.clear();
        for &pair in &moving {
            match one_joint(self, robot, narrow, pair) {
                Some(bounds) => {
                    self.one_joint_of.push(self.one_joint.len() as u32);
                    self.one_joint.push(bounds);
                }
                None => self.one_joint_of.push(u32::MAX),
            }
        }
        self.moving = moving;
        self.constant = constant;
        Ok(())
    }
}
