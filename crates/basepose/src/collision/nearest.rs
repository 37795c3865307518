//! The nearest checked pair at a configuration: [`CollisionQuery::min_distance`].

use super::contact::{moved, PairContact, Partner};
use super::query::CollisionQuery;
use crate::error::Result;
use crate::geometry::Obstacle;

impl CollisionQuery<'_> {
    /// The nearest checked pair at `q`, however far (`None` when nothing is checked: a single
    /// collision link and no obstacle). Pairs are visited nearest box first and the search stops
    /// at the first whose boxes are farther than the nearest distance found.
    ///
    /// # Errors
    /// As [`CollisionQuery::collisions`].
    pub fn min_distance(&mut self, q: &[f64], obstacles: &[Obstacle]) -> Result<Option<PairContact>> {
        self.min_distance_among(q, obstacles, true, true)
    }

    /// [`CollisionQuery::min_distance`] over the robot's own pairs only when `self_pairs`, and
    /// among them the pairs on one body only when `constant_pairs`.
    ///
    /// # Errors
    /// As [`CollisionQuery::collisions`].
    pub fn min_distance_among(
        &mut self,
        q: &[f64],
        obstacles: &[Obstacle],
        self_pairs: bool,
        constant_pairs: bool,
    ) -> Result<Option<PairContact>> {
        self.update(q)?;
        let model = self.model;
        let constant = if self_pairs && constant_pairs {
            model.constant.first()
        } else {
            None
        };
        let mut best: Option<PairContact> = constant.map(|pair| PairContact {
            a: pair.a as usize,
            b: Partner::Link(pair.b as usize),
            shape_a: pair.shape_a as usize,
            shape_b: pair.shape_b as usize,
            contact: moved(&pair.contact, &self.frames[pair.body as usize]),
        });
        // Candidates: (box distance, link, pair index) for moving pairs (link = u32::MAX), and
        // (box distance, link, part) for obstacle parts.
        self.candidates.clear();
        let moving = if self_pairs { model.moving.as_slice() } else { &[] };
        for (k, &[a, b]) in moving.iter().enumerate() {
            let d = self.link_bounds[a as usize].distance(&self.link_bounds[b as usize]);
            self.candidates.push((d, u32::MAX, k as u32));
        }
        if !obstacles.is_empty() {
            self.prepare_obstacles(obstacles, f64::INFINITY);
            for (p, part) in self.parts.iter().enumerate() {
                for l in 0..model.links.len() {
                    let d = self.link_bounds[l].distance(&part.bounds);
                    self.candidates.push((d, l as u32, p as u32));
                }
            }
        }
        self.candidates.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
        for k in 0..self.candidates.len() {
            let (bound, link, index) = self.candidates[k];
            let limit = best.map_or(f64::INFINITY, |b| b.contact.distance);
            // Boxes that touch may hide a deeper overlap than the deepest found so far.
            if bound > limit.max(0.0) {
                break;
            }
            let found = if link == u32::MAX {
                self.link_pair(index as usize, limit)?
            } else if !obstacles.is_empty() {
                let p = index as usize;
                self.obstacle_pair(obstacles, link as usize, p..p + 1, limit)?
            } else {
                None
            };
            if let Some(found) = found {
                if best.map_or(true, |b| found.contact.distance < b.contact.distance) {
                    best = Some(found);
                }
            }
        }
        Ok(best)
    }
}
