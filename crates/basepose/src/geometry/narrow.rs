//! The narrow phase: the signed distance of two posed convex shapes, with working memory kept
//! between queries so that none of them allocates once it has been warmed up.
//!
//! It follows parry's own dispatch for convex shapes (`query::contact`): two balls analytically,
//! a ball and another shape by projecting the centre, and any other pair by GJK, falling back to
//! EPA when the shapes overlap. The EPA is basepose's own ([`super::epa`]): parry's stops early
//! on parallel faces, and makes new working lists for every overlapping pair.

use nalgebra::{Point3, Unit, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::query::{details, Contact as ParryContact};

use super::epa::Epa;
use crate::error::{Error, Result};
use crate::geometry::{Contact, Shape};

/// GJK's and EPA's working memory.
pub(crate) struct Narrow {
    simplex: VoronoiSimplex,
    epa: Epa,
    /// Whether the last [`Narrow::contact`] ended with GJK's closest points, so that its
    /// simplex holds the closest features ([`Narrow::last_simplex`]).
    separated: bool,
}

/// The simplex a GJK run on two separated shapes ended with, as pairs of points of the two
/// shapes, each in its own shape's frame: a start next to the answer for a relative pose near
/// the one it came from (GJK then needs about one support point to confirm it).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Simplex {
    pub(crate) len: u8,
    a: [Vector; 3],
    b: [Vector; 3],
}

/// Where GJK starts: along `toward` (world frame, from the first shape towards the second; zero
/// for the line between the shapes' origins), or from `simplex` when there is one. `toward` is
/// set to the direction GJK ends with: a warm start for the next query.
pub(crate) struct Start<'a> {
    pub(crate) toward: &'a mut Vector,
    pub(crate) simplex: Option<&'a Simplex>,
}

impl<'a> Start<'a> {
    /// A start along `toward`.
    pub(crate) fn along(toward: &'a mut Vector) -> Self {
        Start {
            toward,
            simplex: None,
        }
    }
}

impl Simplex {
    /// The same simplex with the shapes' roles exchanged.
    pub(crate) fn swapped(self) -> Simplex {
        Simplex {
            len: self.len,
            a: self.b,
            b: self.a,
        }
    }
}

impl std::fmt::Debug for Narrow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Narrow").finish_non_exhaustive()
    }
}

impl Default for Narrow {
    fn default() -> Self {
        Narrow {
            simplex: VoronoiSimplex::new(),
            epa: Epa::default(),
            separated: false,
        }
    }
}

impl Narrow {
    /// The contact of `a` at `pose1` and `b` at `pose2` (parry poses of their parry shapes,
    /// [`Shape::parry_pose`]) in the world frame if their signed distance is at most
    /// `prediction` (`f64::INFINITY` for any distance), else `None`. GJK starts as `start`
    /// says ([`Start`]): along the line between the shapes' boxes' centres, the direction this
    /// pair ended with last time, or from a simplex near the answer.
    ///
    /// # Errors
    /// [`Error::GeometryQuery`] when a shape is not convex.
    pub(crate) fn contact(
        &mut self,
        a: &Shape,
        pose1: &Pose,
        b: &Shape,
        pose2: &Pose,
        prediction: f64,
        start: Start<'_>,
    ) -> Result<Option<Contact>> {
        let Start { toward, simplex } = start;
        self.separated = false;
        let kinds = (a.type_name(), b.type_name());
        let (g1, g2) = (a.parry_shape().as_ref(), b.parry_shape().as_ref());
        let pos12 = pose1.inv_mul(pose2);
        let local = match (g1.as_ball(), g2.as_ball()) {
            (Some(b1), Some(b2)) => details::contact_ball_ball(&pos12, b1, b2, prediction),
            (Some(b1), None) => details::contact_ball_convex_polyhedron(&pos12, b1, g2, prediction),
            (None, Some(b2)) => details::contact_convex_polyhedron_ball(&pos12, g1, b2, prediction),
            (None, None) => {
                let (Some(s1), Some(s2)) = (a.support_map(), b.support_map()) else {
                    return Err(failed(kinds, "a shape is not convex"));
                };
                match simplex.filter(|w| w.len > 0) {
                    Some(w) => {
                        // GJK's first support point says whether they are apart by more than
                        // `prediction`, as the check below does.
                        let point = |k: usize| CsoPoint::new(w.a[k], pos12.transform_point(w.b[k]));
                        self.simplex.reset(point(0));
                        for k in 1..w.len as usize {
                            self.simplex.add_point(point(k));
                        }
                    }
                    None => {
                        let dir = start_direction(pose1, &pos12, *toward);
                        let first = CsoPoint::from_shapes(&pos12, s1, s2, dir);
                        if -first.point.dot(dir) > prediction {
                            // Apart by more than `prediction` along the start direction.
                            return Ok(None);
                        }
                        self.simplex.reset(first);
                    }
                }
                let max = if prediction.is_finite() {
                    prediction
                } else {
                    f64::MAX
                };
                match gjk::closest_points(&pos12, s1, s2, max, true, &mut self.simplex) {
                    GJKResult::ClosestPoints(p1, p2, n) => {
                        *toward = pose1.rotation * n;
                        self.separated = true;
                        Some(local_contact(&pos12, p1, p2, n))
                    }
                    GJKResult::Intersection => {
                        let p = self.epa.penetration(&pos12, s1, s2, &self.simplex);
                        let normal2 = pos12.rotation.inverse() * -p.normal;
                        let point2 = pos12.inverse_transform_point(p.point2);
                        Some(ParryContact::new(p.point1, point2, p.normal, normal2, -p.depth))
                    }
                    GJKResult::NoIntersection(n) | GJKResult::Proximity(n) => {
                        *toward = pose1.rotation * n;
                        None
                    }
                }
            }
        };
        let Some(c) = local.filter(|c| c.dist <= prediction) else {
            return Ok(None);
        };
        let normal = pose1.rotation * c.normal1;
        let normal = Unit::try_new(Vector3::new(normal.x, normal.y, normal.z), 0.0)
            .ok_or_else(|| failed(kinds, "parry returned a zero normal"))?;
        let (a, b) = (
            pose1.transform_point(c.point1),
            pose1.transform_point(pos12.transform_point(c.point2)),
        );
        Ok(Some(Contact {
            distance: c.dist,
            point_a: Point3::new(a.x, a.y, a.z),
            point_b: Point3::new(b.x, b.y, b.z),
            normal,
        }))
    }

    /// The simplex of the last [`Narrow::contact`], called with these poses, when it found the
    /// shapes separated (see [`Simplex`]).
    pub(crate) fn last_simplex(&self, pose1: &Pose, pose2: &Pose) -> Option<Simplex> {
        if !self.separated {
            return None;
        }
        let pos12 = pose1.inv_mul(pose2);
        let mut simplex = Simplex::default();
        for k in 0..=self.simplex.dimension().min(2) {
            let p = self.simplex.point(k);
            simplex.a[k] = p.orig1;
            simplex.b[k] = pos12.inverse_transform_point(p.orig2);
            simplex.len += 1;
        }
        Some(simplex)
    }

    /// Whether the shapes are at most `margin` apart (`margin` >= 0; 0 asks whether they
    /// intersect or touch). Cheaper than [`Narrow::contact`]: GJK stops as soon as it knows.
    ///
    /// # Errors
    /// [`Error::GeometryQuery`] when a shape is not convex.
    pub(crate) fn within(
        &mut self,
        a: &Shape,
        pose1: &Pose,
        b: &Shape,
        pose2: &Pose,
        margin: f64,
        toward: &mut Vector,
    ) -> Result<bool> {
        let kinds = (a.type_name(), b.type_name());
        let pos12 = pose1.inv_mul(pose2);
        if let (Some(b1), Some(b2)) = (a.parry_shape().as_ball(), b.parry_shape().as_ball()) {
            return Ok(pos12.translation.length() <= b1.radius + b2.radius + margin);
        }
        let (Some(s1), Some(s2)) = (a.support_map(), b.support_map()) else {
            return Err(failed(kinds, "a shape is not convex"));
        };
        let dir = start_direction(pose1, &pos12, *toward);
        // The start direction separates the shapes by more than the margin (as the last one
        // found usually does while the configuration changes little): no GJK needed.
        let first = CsoPoint::from_shapes(&pos12, s1, s2, dir);
        if -first.point.dot(dir) > margin {
            return Ok(false);
        }
        self.simplex.reset(first);
        // Proximity means separated but within `margin` (to GJK's relative tolerance of about
        // 1e-7): within a positive margin, but not intersecting.
        Ok(
            match gjk::closest_points(&pos12, s1, s2, margin, false, &mut self.simplex) {
                GJKResult::Intersection => true,
                GJKResult::Proximity(n) | GJKResult::ClosestPoints(_, _, n) => {
                    *toward = pose1.rotation * n;
                    margin > 0.0
                }
                GJKResult::NoIntersection(n) => {
                    *toward = pose1.rotation * n;
                    false
                }
            },
        )
    }
}

/// GJK's first direction in shape 1's frame: `toward` turned into it, or the line between the
/// shapes' origins when `toward` is zero.
fn start_direction(pose1: &Pose, pos12: &Pose, toward: Vector) -> Vector {
    (pose1.rotation.inverse() * toward)
        .try_normalize()
        .or_else(|| pos12.translation.try_normalize())
        .unwrap_or(Vector::X)
}

/// A contact from GJK's or EPA's points (in shape 1's frame, point 2 included), with point 2
/// moved into shape 2's frame as parry's `Contact` holds it.
fn local_contact(pos12: &Pose, p1: Vector, p2_1: Vector, normal1: Vector) -> ParryContact {
    let dist = (p2_1 - p1).dot(normal1);
    let point2 = pos12.inverse_transform_point(p2_1);
    let normal2 = pos12.rotation.inverse() * -normal1;
    ParryContact::new(p1, point2, normal1, normal2, dist)
}

fn failed(kinds: (&'static str, &'static str), message: &'static str) -> Error {
    Error::GeometryQuery {
        query: "contact",
        a: kinds.0,
        b: kinds.1,
        message,
    }
}
