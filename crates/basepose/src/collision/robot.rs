//! The collision queries as methods of [`Robot`]: convenient (each makes a [`CollisionQuery`]
//! and allocates its answer); a solver's loop keeps one query instead.

use std::sync::Arc;

use nalgebra::Isometry3;

use super::contact::PairContact;
use super::model::DisabledReason;
use super::pairs::disable;
use super::query::CollisionQuery;
use super::sampling::SampledPairs;
use crate::error::{Error, Result};
use crate::geometry::narrow::Narrow;
use crate::geometry::Obstacle;
use crate::robot::Robot;
use crate::urdf::nearest_names;

impl Robot {
    /// The same robot with the pairs of links `pairs` no longer checked (besides those disabled
    /// already). A pair naming a link without collision geometry changes nothing.
    ///
    /// ```
    /// use basepose::RobotBuilder;
    /// let urdf = r#"<robot name="r">
    ///   <link name="a"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
    ///   <link name="b"/><link name="c"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
    ///   <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
    ///   <joint name="k" type="continuous"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/></joint>
    /// </robot>"#;
    /// let robot = RobotBuilder::from_str(urdf, "c").build()?;
    /// assert_eq!(robot.collision_model().unwrap().checked_pairs(), [(0, 1)]); // two joints apart
    /// let fewer = robot.with_disabled_collisions(&[("a", "c")])?;
    /// assert!(fewer.collision_model().unwrap().checked_pairs().is_empty());
    /// # Ok::<(), basepose::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::NoCollisionModel`] for a robot without one; [`Error::LinkNotFound`] for a name
    /// that is not a link of the URDF.
    pub fn with_disabled_collisions<A: AsRef<str>, B: AsRef<str>>(&self, pairs: &[(A, B)]) -> Result<Robot> {
        let model = self.collision.as_deref().ok_or_else(|| self.no_model())?;
        let mut model = model.clone();
        let n = model.links.len();
        let urdf = &model.tree.urdf;
        let find = |name: &str| -> Result<Option<usize>> {
            let link = urdf.link_index(name).ok_or_else(|| Error::LinkNotFound {
                link: name.to_string(),
                nearest: nearest_names(name, urdf.links.iter().map(|l| l.name.as_str()), 5),
            })?;
            Ok(model.tree.collision_link[link])
        };
        let mut indices = Vec::with_capacity(pairs.len());
        for (a, b) in pairs {
            if let (Some(a), Some(b)) = (find(a.as_ref())?, find(b.as_ref())?) {
                indices.push((a, b));
            }
        }
        for (a, b) in indices {
            if a != b {
                disable(&mut model.status, n, a, b, DisabledReason::User);
            }
        }
        model.split_pairs(self, &mut Narrow::default())?;
        let mut robot = self.clone();
        robot.collision = Some(Arc::new(model));
        Ok(robot)
    }

    /// Every checked pair within `margin` at `q` (see [`CollisionQuery::collisions`]).
    ///
    /// # Errors
    /// [`Error::NoCollisionModel`], and the errors of [`CollisionQuery::collisions`].
    pub fn collisions(&self, q: &[f64], obstacles: &[Obstacle], margin: f64) -> Result<Vec<PairContact>> {
        Ok(CollisionQuery::new(self)?
            .collisions(q, obstacles, margin)?
            .to_vec())
    }

    /// Whether some checked pair is within `margin` at `q` (see [`CollisionQuery::in_collision`]).
    ///
    /// # Errors
    /// As [`Robot::collisions`].
    pub fn in_collision(&self, q: &[f64], obstacles: &[Obstacle], margin: f64) -> Result<bool> {
        CollisionQuery::new(self)?.in_collision(q, obstacles, margin)
    }

    /// The nearest checked pair at `q` (see [`CollisionQuery::min_distance`]).
    ///
    /// # Errors
    /// As [`Robot::collisions`].
    pub fn min_distance(&self, q: &[f64], obstacles: &[Obstacle]) -> Result<Option<PairContact>> {
        CollisionQuery::new(self)?.min_distance(q, obstacles)
    }

    /// The world pose at `q` of every collision shape ([`crate::CollisionModel::shapes`], in
    /// order), in the URDF's convention (a cylinder along its z).
    ///
    /// # Errors
    /// [`Error::NoCollisionModel`], and the errors of [`Robot::check_configuration`].
    pub fn collision_shape_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>> {
        let model = self.collision.as_deref().ok_or_else(|| self.no_model())?;
        self.check_configuration(q)?;
        let mut frames = vec![crate::Frame::identity(); self.body_count()];
        self.body_frames_into(q, &mut frames);
        Ok(model
            .shapes
            .iter()
            .map(|s| {
                let placement = &model.links[s.link].placement;
                frames[placement.body].compose(&placement.offset).to_isometry() * s.origin
            })
            .collect())
    }

    /// A collision matrix sampled over `samples` random configurations of the whole tree (see
    /// [`crate::CollisionModel::sample_pairs`]).
    ///
    /// # Errors
    /// [`Error::NoCollisionModel`], and the errors of [`crate::CollisionModel::sample_pairs`].
    pub fn sample_collision_pairs(&self, samples: usize, seed: u64) -> Result<SampledPairs> {
        self.sample_collision_pairs_until(samples, seed, None)
    }

    /// [`Robot::sample_collision_pairs`] that stops when `interrupt` asks it to (see
    /// [`crate::CollisionModel::sample_pairs_until`]).
    ///
    /// # Errors
    /// As [`Robot::sample_collision_pairs`]; [`Error::Interrupted`] when `interrupt` asked to stop.
    pub fn sample_collision_pairs_until(
        &self,
        samples: usize,
        seed: u64,
        interrupt: Option<&dyn crate::Interrupt>,
    ) -> Result<SampledPairs> {
        let model = self.collision.as_deref().ok_or_else(|| self.no_model())?;
        model.sample_pairs_until(samples, seed, interrupt)
    }

    fn no_model(&self) -> Error {
        Error::NoCollisionModel {
            robot: self.name().to_string(),
        }
    }
}
