//! What a collision query reports: a checked pair's signed distance ([`PairContact`]), its second
//! member ([`Partner`]), and the margins a query checks against ([`Margins`]).

use nalgebra::{Point3, Unit};

use super::model::CollisionModel;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::geometry::Contact;
use crate::geometry::Obstacle;

/// The second member of a pair: another link of the robot or an obstacle of the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Partner {
    /// A link: its index in [`CollisionModel::links`].
    Link(usize),
    /// An obstacle: its index in the obstacles queried (a [`Scene::obstacles`](crate::Scene::obstacles)).
    Obstacle(usize),
}

/// The signed distance of a checked pair at a configuration, in the world (map) frame: the
/// minimum over the shapes of both members.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairContact {
    /// The link (index in [`CollisionModel::links`]); for a pair of links, the one earlier in
    /// the URDF.
    pub a: usize,
    /// The other link, or the obstacle.
    pub b: Partner,
    /// The shape of `a` where the minimum is attained (index in [`CollisionModel::shapes`]).
    pub shape_a: usize,
    /// The shape of `b` where it is attained: an index in [`CollisionModel::shapes`] for a link,
    /// the part's index in [`crate::Obstacle::parts`] for an obstacle.
    pub shape_b: usize,
    /// The distance, the witness points and the normal from `a` to `b` (see [`Contact`]).
    pub contact: Contact,
}

impl PairContact {
    /// The names of both members: link names, or the obstacle's name from `obstacles` (a [`Scene::obstacles`](crate::Scene::obstacles)).
    pub fn names<'a>(&self, model: &'a CollisionModel, obstacles: &'a [Obstacle]) -> (&'a str, &'a str) {
        let b = match self.b {
            Partner::Link(link) => model.links[link].name.as_str(),
            Partner::Obstacle(o) => obstacles.get(o).map_or("<obstacle>", |o| o.name()),
        };
        (model.links[self.a].name.as_str(), b)
    }
}

/// A contact in a body's frame, moved into the world by the body's frame.
pub(super) fn moved(contact: &Contact, frame: &Frame) -> Contact {
    let point = |p: &Point3<f64>| Point3::from(frame.rotation * p.coords + frame.translation);
    Contact {
        distance: contact.distance,
        point_a: point(&contact.point_a),
        point_b: point(&contact.point_b),
        normal: Unit::new_unchecked(frame.rotation * contact.normal.into_inner()),
    }
}

/// The margins of [`CollisionQuery::collisions_within`](crate::CollisionQuery::collisions_within) and
/// [`CollisionQuery::in_collision_within`](crate::CollisionQuery::in_collision_within).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margins {
    /// The margin of the robot's own pairs; `None` skips them.
    pub self_pairs: Option<f64>,
    /// Whether the robot's own pairs include those whose distance cannot change (links on one
    /// body, see [`CollisionModel::constant_pairs`]).
    pub constant_pairs: bool,
    /// The margin of the pairs of a link and an obstacle.
    pub obstacles: f64,
}

impl Margins {
    /// The same margin for every pair.
    pub fn same(margin: f64) -> Self {
        Margins {
            self_pairs: Some(margin),
            constant_pairs: true,
            obstacles: margin,
        }
    }

    pub(super) fn check(&self) -> Result<()> {
        if let Some(margin) = self.self_pairs {
            check_margin(margin)?;
        }
        check_margin(self.obstacles)
    }
}

fn check_margin(margin: f64) -> Result<()> {
    if margin.is_finite() && margin >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            "margin",
            margin,
            "must be finite and >= 0 (metres)",
        ))
    }
}

/// The deepest of `contacts` that is a collision: links overlapping each other, or a link closer
/// than `margin` to an obstacle.
pub(crate) fn deepest_collision(contacts: &[PairContact], margin: f64) -> Option<PairContact> {
    contacts
        .iter()
        .filter(|c| match c.b {
            Partner::Link(_) => c.contact.distance < 0.0,
            Partner::Obstacle(_) => c.contact.distance < margin,
        })
        .min_by(|a, b| a.contact.distance.total_cmp(&b.contact.distance))
        .copied()
}
