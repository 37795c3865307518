//! The collision model's data: links and their shapes, where they sit on the chain, and which
//! pairs of links are checked.

use std::ops::Range;
use std::sync::Arc;

use nalgebra::Isometry3;
use parry3d_f64::math::{Pose, Vector};

use super::joint::OneJoint;
use super::pairs::{ConstantPair, PairStatus};
use crate::geometry::{Contact, ConvexHull, Shape, ShapeKind};
use crate::robot::Placement;
use crate::urdf::UrdfLinks;

/// A link with collision geometry.
#[derive(Clone, Debug)]
pub struct CollisionLink {
    pub(crate) name: String,
    pub(crate) placement: Placement,
    pub(crate) shapes: Range<usize>,
    pub(crate) on_chain: bool,
}

impl CollisionLink {
    /// The link's name in the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The body of the chain it moves with and its offset from that body. A link off the chain
    /// (the other arm, the head, a finger) sits on the body of the chain link it descends from,
    /// at the offset its own joints give at their fixed positions.
    pub fn placement(&self) -> &Placement {
        &self.placement
    }

    /// The indices of its shapes in [`CollisionModel::shapes`].
    pub fn shapes(&self) -> Range<usize> {
        self.shapes.clone()
    }

    /// Whether the link is on the chain from the root to the tip.
    pub fn on_chain(&self) -> bool {
        self.on_chain
    }
}

/// One `<collision>` element of a link: a shape at an origin in the link frame.
#[derive(Clone, Debug)]
pub struct LinkShape {
    pub(crate) link: usize,
    pub(crate) shape: Shape,
    pub(crate) origin: Isometry3<f64>,
    pub(crate) uri: Option<String>,
    /// The pose of the parry shape (not the URDF shape: a cylinder is turned) in the frame of
    /// the link's body.
    pub(crate) in_body: Pose,
    /// The centre and half extents of the parry shape's box in its own frame.
    pub(crate) local_center: Vector,
    pub(crate) local_half: Vector,
}

impl LinkShape {
    /// The index of the link in [`CollisionModel::links`].
    pub fn link(&self) -> usize {
        self.link
    }

    /// The shape (a mesh is its convex hull).
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The shape's frame in the link frame (the `<collision><origin>`).
    pub fn origin(&self) -> &Isometry3<f64> {
        &self.origin
    }

    /// The mesh URI as the URDF wrote it, for a mesh.
    pub fn uri(&self) -> Option<&str> {
        self.uri.as_deref()
    }
}

/// Why a pair of links is not checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DisabledReason {
    /// The links are connected only through fixed joints: they never move apart.
    Rigid,
    /// One joint apart, counting links connected through fixed joints as one (MoveIt's
    /// "adjacent"): their shapes meet at the joint by design.
    Adjacent,
    /// A `<disable_collisions>` element of the SRDF.
    Srdf,
    /// Disabled with [`crate::Robot::with_disabled_collisions`].
    User,
    /// Both links stay on one body during a solve (links off the chain at their joint
    /// positions) and overlap: in collision whatever the chain does.
    Overlapping,
}

impl DisabledReason {
    /// `rigid`, `adjacent`, `srdf`, `user` or `overlapping`.
    pub fn name(self) -> &'static str {
        match self {
            DisabledReason::Rigid => "rigid",
            DisabledReason::Adjacent => "adjacent",
            DisabledReason::Srdf => "srdf",
            DisabledReason::User => "user",
            DisabledReason::Overlapping => "overlapping",
        }
    }
}

/// A pair of links that is not checked, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DisabledPair {
    /// One link (the one earlier in the URDF).
    pub a: String,
    /// The other link.
    pub b: String,
    /// Why the pair is not checked (the first reason that applies, in the order of
    /// [`DisabledReason`]).
    pub reason: DisabledReason,
}

/// The URDF tree as the collision model keeps it, for the sampled collision matrix and for
/// disabling pairs by name.
#[derive(Clone, Debug)]
pub(crate) struct TreeData {
    pub(crate) urdf: UrdfLinks,
    /// Each URDF link's index in the model's links, for links with collision geometry.
    pub(crate) collision_link: Vec<Option<usize>>,
    /// Each URDF link's rigid group: links connected through fixed joints share one.
    pub(crate) group: Vec<usize>,
    /// The position of every URDF joint when the model was built (chain joints at 0 clamped
    /// into their limits, the others at theirs).
    pub(crate) values: Vec<f64>,
    /// The URDF links in an order in which every parent comes before its children.
    pub(crate) order: Vec<usize>,
}

/// A robot's collision geometry: every link's collision shapes, where they sit on the chain,
/// and which pairs of links are checked for self-collision.
///
/// Built by [`RobotBuilder`](crate::RobotBuilder) and reached through
/// [`Robot::collision_model`](crate::Robot::collision_model); queried with
/// [`CollisionQuery`](crate::CollisionQuery).
#[derive(Clone, Debug)]
pub struct CollisionModel {
    pub(crate) links: Vec<CollisionLink>,
    pub(crate) shapes: Vec<LinkShape>,
    /// `status[a * n + b]` for links `a`, `b` (symmetric).
    pub(crate) status: Vec<PairStatus>,
    /// The checked pairs of links on different bodies, `a < b`.
    pub(crate) moving: Vec<[u32; 2]>,
    /// The checked pairs of links on the same body, with their distance, nearest first.
    pub(crate) constant: Vec<ConstantPair>,
    /// The moving pairs of links on consecutive bodies, with bounds on their shapes' distance
    /// over the joint's range.
    pub(crate) one_joint: Vec<OneJoint>,
    /// For each moving pair, its index in `one_joint` (`u32::MAX` for none).
    pub(crate) one_joint_of: Vec<u32>,
    pub(crate) ignored_srdf: Vec<[String; 2]>,
    /// The pairs disabled as [`DisabledReason::Overlapping`], `(a, b, depth)`: how deep (m, > 0)
    /// their shapes overlap on their common body.
    pub(crate) overlapping: Vec<(u32, u32, f64)>,
    /// The finger joints of a gripper at the tip left closed (see `gripper.rs`).
    pub(crate) closed_gripper: Vec<String>,
    pub(crate) tree: Arc<TreeData>,
    pub(crate) bodies: usize,
}

impl CollisionModel {
    /// The links with collision geometry, in URDF order.
    pub fn links(&self) -> &[CollisionLink] {
        &self.links
    }

    /// Every collision shape, grouped by link ([`CollisionLink::shapes`]).
    pub fn shapes(&self) -> &[LinkShape] {
        &self.shapes
    }

    /// The index of the link named `name` in [`CollisionModel::links`] (`None` for a link
    /// without collision geometry or not in the URDF).
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Whether the pair of links `a`, `b` (indices in [`CollisionModel::links`]) is checked.
    pub fn is_checked(&self, a: usize, b: usize) -> bool {
        let n = self.links.len();
        a != b && a < n && b < n && self.status[a * n + b] == PairStatus::Checked
    }

    /// The pairs of links checked for self-collision, `(a, b)` with `a < b` in URDF order.
    pub fn checked_pairs(&self) -> Vec<(usize, usize)> {
        let n = self.links.len();
        (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .filter(|&(a, b)| self.status[a * n + b] == PairStatus::Checked)
            .collect()
    }

    /// The pairs of links that are not checked, with the reason.
    pub fn disabled_pairs(&self) -> Vec<DisabledPair> {
        let n = self.links.len();
        let mut pairs = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                if let PairStatus::Disabled(reason) = self.status[a * n + b] {
                    pairs.push(DisabledPair {
                        a: self.links[a].name.clone(),
                        b: self.links[b].name.clone(),
                        reason,
                    });
                }
            }
        }
        pairs
    }

    /// The SRDF's `<disable_collisions>` pairs that name a link the URDF does not have: ignored,
    /// as MoveIt ignores them (with a warning).
    pub fn ignored_srdf_pairs(&self) -> &[[String; 2]] {
        &self.ignored_srdf
    }

    /// The hull of every mesh the model holds, by the URI the URDF names it with (once per URI
    /// and scale), so that [`RobotBuilder::mesh_hulls`](crate::RobotBuilder::mesh_hulls) can
    /// build the same robot without reading the files again.
    pub fn mesh_hulls(&self) -> Vec<(String, Arc<ConvexHull>)> {
        let mut hulls: Vec<(String, Arc<ConvexHull>)> = Vec::new();
        for shape in &self.shapes {
            let (Some(uri), ShapeKind::ConvexMesh { hull }) = (&shape.uri, shape.shape.kind()) else {
                continue;
            };
            if !hulls.iter().any(|(u, h)| u == uri && h.scale() == hull.scale()) {
                hulls.push((uri.clone(), Arc::clone(hull)));
            }
        }
        hulls
    }

    /// The pairs disabled because they overlap on one body whatever the chain does
    /// ([`DisabledReason::Overlapping`]): `(a, b, depth)`, link indices and how deep (m) their
    /// shapes overlap.
    pub fn overlapping_pairs(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.overlapping
            .iter()
            .map(|&(a, b, depth)| (a as usize, b as usize, depth))
    }

    /// The checked pairs whose distance cannot change during a solve (both links on the same
    /// body), computed once when the model was built: `(a, b, contact)`, the contact in the
    /// body's frame, nearest first.
    pub fn constant_pairs(&self) -> impl Iterator<Item = (usize, usize, &Contact)> + '_ {
        self.constant
            .iter()
            .map(|c| (c.a as usize, c.b as usize, &c.contact))
    }

    /// The number of pairs of links whose distance changes with the chain's joints.
    pub fn moving_pair_count(&self) -> usize {
        self.moving.len()
    }

    /// The number of bodies of the chain the model was built for.
    pub fn body_count(&self) -> usize {
        self.bodies
    }

    /// The links that do not move relative to the base during a solve: those on body 0 (the
    /// root link, the links fixed to it, and the links off the chain that hang from them, such
    /// as casters and wheels at their fixed positions), whose floor projection is the footprint.
    pub fn base_links(&self) -> Vec<usize> {
        (0..self.links.len())
            .filter(|&l| self.links[l].placement.body == 0)
            .collect()
    }
}
