//! The scene check of a [`SharedBase`](super::SharedBase) solve: every target's configuration
//! against the scene and its robot's own links, with the margins of a single collision-aware
//! solve.
//!
//! A shared-base solve does not repair a pose reached in collision (the stacked loop has no
//! collision terms): an attempt that reaches every target in collision gives way to the next
//! start, and the final check refuses a configuration in collision.

use crate::collision::{deepest_collision, CollisionQuery, Margins, PairContact};
use crate::error::{Error, Result};
use crate::robot::Robot;
use crate::scene::Scene;
use crate::solver::SolverOptions;

/// What the final check found: the colliding pair nearest to (or deepest in) collision, and the
/// nearest checked pair over every target, each as (distance, link, link or obstacle).
#[derive(Clone, Debug, Default, PartialEq)]
pub(in crate::solver) struct SceneVerdict {
    pub(in crate::solver) colliding: Option<(f64, (String, String))>,
    pub(in crate::solver) closest: Option<(f64, (String, String))>,
}

/// The queries of every target's robot against one scene.
#[derive(Debug)]
pub(in crate::solver) struct SceneCheck<'a> {
    scene: &'a Scene,
    queries: Vec<CollisionQuery<'a>>,
    margins: Margins,
    self_collision: bool,
    /// The collision queries made.
    pub(in crate::solver) count: usize,
}

impl<'a> SceneCheck<'a> {
    /// A check of `robots` (one per target) against `scene` with the margins of `options`.
    ///
    /// # Errors
    /// [`Error::NoCollisionModel`] for a robot without one.
    pub(in crate::solver) fn new(
        robots: &[&'a Robot],
        scene: &'a Scene,
        options: &SolverOptions,
    ) -> Result<Self> {
        let queries = robots
            .iter()
            .map(|robot| CollisionQuery::new(robot))
            .collect::<Result<Vec<_>>>()?;
        Ok(SceneCheck {
            scene,
            queries,
            margins: Margins {
                self_pairs: options.self_collision.then_some(0.0),
                constant_pairs: false,
                obstacles: options.collision_margin,
            },
            self_collision: options.self_collision,
            count: 0,
        })
    }

    /// Whether every target's configuration is clear.
    ///
    /// # Errors
    /// [`Error::GeometryQuery`] when a query fails.
    pub(in crate::solver) fn free(&mut self, configurations: &[nalgebra::DVector<f64>]) -> Result<bool> {
        for (query, q) in self.queries.iter_mut().zip(configurations) {
            self.count += 1;
            if query.in_collision_within(q.as_slice(), self.scene.obstacles(), self.margins)? {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The final check's findings over every target's configuration.
    ///
    /// # Errors
    /// [`Error::GeometryQuery`] when a query fails.
    pub(in crate::solver) fn verdict(
        &mut self,
        configurations: &[nalgebra::DVector<f64>],
    ) -> Result<SceneVerdict> {
        let mut verdict = SceneVerdict::default();
        let margin = self.margins.obstacles;
        for (query, q) in self.queries.iter_mut().zip(configurations) {
            let names = |query: &CollisionQuery<'_>, c: &PairContact| {
                let (a, b) = c.names(query.model(), self.scene.obstacles());
                (a.to_string(), b.to_string())
            };
            self.count += 2;
            let found = query.collisions_within(q.as_slice(), self.scene.obstacles(), self.margins)?;
            let colliding = deepest_collision(found, margin);
            if let Some(c) = colliding {
                if verdict
                    .colliding
                    .as_ref()
                    .map_or(true, |(d, _)| c.contact.distance < *d)
                {
                    verdict.colliding = Some((c.contact.distance, names(query, &c)));
                }
            }
            let closest =
                query.min_distance_among(q.as_slice(), self.scene.obstacles(), self.self_collision, false)?;
            if let Some(c) = closest {
                if verdict
                    .closest
                    .as_ref()
                    .map_or(true, |(d, _)| c.contact.distance < *d)
                {
                    verdict.closest = Some((c.contact.distance, names(query, &c)));
                }
            }
        }
        Ok(verdict)
    }
}

/// Refuses a scene for robots without a collision model.
pub(super) fn check_models(robots: &[&Robot]) -> Result<()> {
    match robots.iter().find(|r| r.collision_model().is_none()) {
        Some(robot) => Err(Error::NoCollisionModel {
            robot: robot.name().to_string(),
        }),
        None => Ok(()),
    }
}
