//! What a solve with a scene knows of collisions: the pairs within the activation distance at the
//! current configuration, their distance gradients, the cost of eqs. (9)-(10) and the velocity
//! dampers, and the final verdict.

use nalgebra::DVector;

use super::constrained::Constraints;
use super::SolverOptions;
use crate::collision::{deepest_collision, CollisionQuery, Margins, PairContact, Partner};
use crate::error::Result;
use crate::robot::Robot;
use crate::scene::Scene;

/// How far beyond its margin (m) the velocity damper holds a pair.
const DAMPER_CLEARANCE: f64 = 1e-3;

/// The collision state of one solve: a query with its working memory, and the pairs near the
/// configuration last observed. A pair of the robot's own links collides when it touches; a link
/// and an obstacle when they are closer than the collision margin. Pairs of links on one body,
/// whose distance no configuration changes, are left to the model (a closed gripper's touching
/// fingers would otherwise fail every solve).
#[derive(Debug)]
pub(super) struct Collisions<'a> {
    query: CollisionQuery<'a>,
    scene: &'a Scene,
    self_collision: bool,
    activation: f64,
    margin: f64,
    gain: f64,
    damper: f64,
    /// The pairs within the activation distance at the last observed configuration.
    near: Vec<PairContact>,
    /// Their distance gradients, one row of `dof` entries per pair.
    gradients: Vec<f64>,
    dof: usize,
    /// The whole-robot queries made.
    pub(super) queries: usize,
    /// The smallest gap beyond the margin between a link and an obstacle at the last observed
    /// configuration (negative: the deepest penetration; infinite when no obstacle is near).
    pub(super) deepest: f64,
}

/// The verdict on a configuration: the first pair closer than the margin, and the closest pair.
#[derive(Debug)]
pub(super) struct Verdict {
    /// A pair closer than the margin, with its names.
    pub(super) colliding: Option<(PairContact, (String, String))>,
    /// The closest checked pair and its names (`None` when nothing is checked).
    pub(super) closest: Option<(f64, (String, String))>,
    /// The closest pair of a link and an obstacle (`None` for an empty scene).
    pub(super) obstacle: Option<(f64, (String, String))>,
    /// The closest checked pair of two links (`None` without self-collision checks).
    pub(super) own: Option<(f64, (String, String))>,
}

impl<'a> Collisions<'a> {
    pub(super) fn new(robot: &'a Robot, scene: &'a Scene, options: &SolverOptions) -> Result<Self> {
        let query = CollisionQuery::new(robot)?;
        // Room for every pair at once, so that no iteration allocates.
        let model = query.model();
        let pairs =
            model.moving_pair_count() + model.constant_pairs().count() + model.links().len() * scene.len();
        Ok(Collisions {
            query,
            scene,
            self_collision: options.self_collision,
            activation: options.activation_distance,
            margin: options.collision_margin,
            gain: options.collision_gain,
            damper: options.collision_damper,
            near: Vec::with_capacity(pairs),
            gradients: Vec::with_capacity(pairs * robot.dof()),
            dof: robot.dof(),
            queries: 0,
            deepest: f64::INFINITY,
        })
    }

    /// Whether the velocity dampers are on.
    pub(super) fn damps(&self) -> bool {
        self.damper > 0.0
    }

    /// The margins of the pairs within `distance` (the robot's own only with self-collision on).
    fn within(&self, distance: f64) -> Margins {
        Margins {
            self_pairs: self.self_collision.then_some(distance),
            constant_pairs: false,
            obstacles: distance,
        }
    }

    /// The margin of pair `contact`: 0 for two links, the collision margin for a link and an
    /// obstacle.
    fn margin_of(&self, contact: &PairContact) -> f64 {
        match contact.b {
            Partner::Link(_) => 0.0,
            Partner::Obstacle(_) => self.margin,
        }
    }

    /// The collision margins: touching for the robot's own pairs, the margin for obstacles.
    fn margins(&self) -> Margins {
        Margins {
            self_pairs: self.self_collision.then_some(0.0),
            constant_pairs: false,
            obstacles: self.margin,
        }
    }

    /// Queries `q`: the pairs within the activation distance and their gradients (a cheap
    /// yes-or-no query first, so that a configuration far from everything costs little).
    /// Returns whether every pair keeps its margin.
    pub(super) fn observe(&mut self, q: &[f64]) -> Result<bool> {
        self.queries += 1;
        self.near.clear();
        self.deepest = f64::INFINITY;
        let within = self.within(self.activation);
        if !self
            .query
            .in_collision_within(q, self.scene.obstacles(), within)?
        {
            return Ok(true);
        }
        self.queries += 1;
        let found = self.query.collisions_within(q, self.scene.obstacles(), within)?;
        self.near.extend_from_slice(found);
        self.gradients.resize(self.near.len() * self.dof, 0.0);
        let mut free = true;
        for (k, contact) in self.near.iter().enumerate() {
            let gap = contact.contact.distance - self.margin_of(contact);
            free &= gap >= 0.0;
            if let Partner::Obstacle(_) = contact.b {
                self.deepest = self.deepest.min(gap);
            }
            let row = &mut self.gradients[k * self.dof..(k + 1) * self.dof];
            self.query.distance_gradient(contact, row)?;
        }
        Ok(free)
    }

    /// `d(H_collision)/dq` of eq. (10) at the last observed configuration into `out`:
    /// `sum 2 s (d - d_B) grad d` over the pairs within d_B.
    pub(super) fn cost_gradient(&self, out: &mut DVector<f64>) {
        out.fill(0.0);
        for (k, contact) in self.near.iter().enumerate() {
            let factor = 2.0 * self.gain * (contact.contact.distance - self.activation);
            let row = &self.gradients[k * self.dof..(k + 1) * self.dof];
            for (o, g) in out.iter_mut().zip(row) {
                *o += factor * g;
            }
        }
    }

    /// Whether the cost of eq. (10) pulls at all.
    pub(super) fn pulls(&self) -> bool {
        self.gain > 0.0 && !self.near.is_empty()
    }

    /// The slowest rate (per unit `dt`) at which pair `k`'s distance may fall: the damper lets
    /// one step of `dt` close `damper` of its gap to the margin plus [`DAMPER_CLEARANCE`] (and
    /// pushes a pair inside that out by the same fraction of its depth). Aimed at the margin
    /// itself, a pair pushed out from inside would approach it geometrically from below and
    /// never pass the final check; aimed a little beyond, it crosses the margin in a few steps.
    fn allowed_rate(&self, k: usize, dt: f64) -> f64 {
        let contact = &self.near[k];
        -self.damper * (contact.contact.distance - self.margin_of(contact) - DAMPER_CLEARANCE) / dt
    }

    /// The near pair whose damper `qdot` breaks the most, not yet among `active`, with the rate
    /// its row must have.
    pub(super) fn most_violated(
        &self,
        qdot: &DVector<f64>,
        dt: f64,
        active: &Constraints,
    ) -> Option<(usize, f64)> {
        let mut worst: Option<(usize, f64, f64)> = None;
        for k in 0..self.near.len() {
            if active.contains(k) {
                continue;
            }
            let row = &self.gradients[k * self.dof..(k + 1) * self.dof];
            let rate: f64 = row.iter().zip(qdot.iter()).map(|(g, v)| g * v).sum();
            let allowed = self.allowed_rate(k, dt);
            let shortfall = allowed - rate;
            // A relative slack keeps rows that are met up to rounding out of the active set.
            if shortfall > 1e-9 * (1.0 + allowed.abs()) && worst.map_or(true, |(_, s, _)| shortfall > s) {
                worst = Some((k, shortfall, allowed));
            }
        }
        worst.map(|(k, _, allowed)| (k, allowed))
    }

    /// The gradient row of near pair `k`.
    pub(super) fn gradient(&self, k: usize) -> &[f64] {
        &self.gradients[k * self.dof..(k + 1) * self.dof]
    }

    /// Whether some checked pair is closer than its margin at `q`.
    pub(super) fn collides(&mut self, q: &[f64]) -> Result<bool> {
        self.queries += 1;
        let margins = self.margins();
        // `in_collision` counts touching at the margin; a pair exactly at it is not a collision,
        // which the difference of one ulp in a margin cannot matter for.
        self.query.in_collision_within(q, self.scene.obstacles(), margins)
    }

    /// The final check at `q`: a pair closer than its margin (if any), and the closest pair.
    pub(super) fn verdict(&mut self, q: &[f64]) -> Result<Verdict> {
        let scene = self.scene;
        self.queries += 1;
        let margins = self.margins();
        let margin = self.margin;
        let colliding = deepest_collision(
            self.query.collisions_within(q, scene.obstacles(), margins)?,
            margin,
        );
        // The nearest obstacle and the nearest pair of the robot's own links, apart (the two
        // halves of one whole-robot query): the closest of both is the closest pair.
        self.queries += 1;
        let obstacle = self
            .query
            .min_distance_among(q, scene.obstacles(), false, false)?;
        let own = match self.self_collision {
            true => self.query.min_distance_among(q, &[], true, false)?,
            false => None,
        };
        let closest = match (obstacle, own) {
            (Some(o), Some(s)) => Some(if s.contact.distance < o.contact.distance {
                s
            } else {
                o
            }),
            (o, s) => o.or(s),
        };
        let model = self.query.model();
        let names = |c: &PairContact| {
            let (a, b) = c.names(model, scene.obstacles());
            (a.to_string(), b.to_string())
        };
        let named = |c: Option<PairContact>| c.map(|c| (c.contact.distance, names(&c)));
        Ok(Verdict {
            colliding: colliding.map(|c| (c, names(&c))),
            closest: named(closest),
            obstacle: named(obstacle),
            own: named(own),
        })
    }
}
