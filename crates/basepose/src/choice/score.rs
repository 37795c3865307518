//! The score of a candidate's solution under a [`Rank`], and the lower bound on it that
//! [`BestOf::early_exit`] solves in order of.

use super::{BestOf, Candidate, Rank};
use crate::error::{Error, Result};
use crate::map::costmap::Costmap;
use crate::map::travel::TravelField;
use crate::robot::Robot;
use crate::solver::Solution;

/// The score of a solution under a [`Rank`], and a lower bound on it before solving.
pub(super) struct Scorer<'a> {
    rank: Rank,
    costmap: Option<&'a Costmap>,
    current_base: Option<[f64; 2]>,
    travel: Option<TravelField>,
}

impl<'a> Scorer<'a> {
    pub(super) fn new(best_of: &BestOf<'a>) -> Result<Self> {
        let rank = best_of.rank;
        let costmap = best_of.region.costmap();
        if rank.clearance > 0.0 && costmap.is_none() {
            return Err(Error::MissingInput {
                what: "a ranking by clearance",
                needs: "a costmap",
            });
        }
        let current_base = best_of.current_base;
        if let Some(position) = current_base {
            crate::check::finite("current_base", &position)?;
        }
        let travel = match (rank.travel > 0.0, current_base, costmap) {
            (false, _, _) => None,
            (true, None, _) => {
                return Err(Error::MissingInput {
                    what: "a ranking by travel",
                    needs: "current_base",
                })
            }
            (true, Some(from), Some(map)) => Some(TravelField::new(map, from)?),
            (true, Some(_), None) => None,
        };
        Ok(Scorer {
            rank,
            costmap,
            current_base,
            travel,
        })
    }

    /// The drive from the current base to (x, y).
    fn drive(&self, x: f64, y: f64) -> f64 {
        match (&self.travel, self.current_base) {
            (Some(field), _) => field.distance_to(x, y),
            (None, Some([cx, cy])) => (x - cx).hypot(y - cy),
            (None, None) => 0.0,
        }
    }

    /// The score of a solution; infinite when it did not converge, has no base pose, or
    /// cannot be driven to.
    pub(super) fn score(&self, solution: &Solution) -> f64 {
        let Some([x, y, _]) = solution.base_pose().filter(|_| solution.converged) else {
            return f64::INFINITY;
        };
        let mut score = self.rank.joint_limit_cost * solution.joint_limit_cost;
        if self.rank.travel > 0.0 {
            score += self.rank.travel * self.drive(x, y);
        }
        if let (true, Some(map)) = (self.rank.clearance > 0.0, self.costmap) {
            score -= self.rank.clearance * map.clearance(x, y);
        }
        if score.is_nan() {
            f64::INFINITY
        } else {
            score
        }
    }

    /// A lower bound on the score of any converged solution of `candidate` (see
    /// [`BestOf::early_exit`]).
    pub(super) fn lower_bound(&self, candidate: &Candidate<'_>) -> f64 {
        let target = candidate.task.target().translation;
        let reach = reach_bound(candidate.robot);
        let mut bound = 0.0;
        if let (true, Some([cx, cy])) = (self.rank.travel > 0.0, self.current_base) {
            bound += self.rank.travel * ((target.x - cx).hypot(target.y - cy) - reach).max(0.0);
        }
        if let (true, Some(map)) = (self.rank.clearance > 0.0, self.costmap) {
            bound -= self.rank.clearance * clearance_bound(map, [target.x, target.y], reach);
        }
        bound
    }
}

/// An upper bound on the distance from the base centre to the tip over every configuration:
/// the lengths of every fixed offset of the chain and the travel of every prismatic joint.
fn reach_bound(robot: &Robot) -> f64 {
    let dofs = robot.dofs();
    let mut reach = robot.tip.translation.norm();
    for segment in &robot.segments {
        reach += segment.before.translation.norm();
        if !segment.rotational {
            let d = &dofs[segment.dof];
            let ends = [d.lower, d.upper].map(|q| (segment.scale * q + segment.offset).abs());
            reach += ends[0].max(ends[1]);
        }
    }
    if reach.is_nan() {
        f64::INFINITY
    } else {
        reach
    }
}

/// An upper bound on [`Costmap::clearance`] at every point within `reach` of `centre`: the
/// largest distance-field value of the cells there, less half a cell diagonal.
fn clearance_bound(map: &Costmap, centre: [f64; 2], reach: f64) -> f64 {
    let [x0, x1, y0, y1] = map.extent();
    let field = map.distance_field();
    let resolution = map.resolution();
    let half_diagonal = resolution * std::f64::consts::FRAC_1_SQRT_2;
    if !reach.is_finite() {
        return field.iter().fold(0.0, |a: f64, &b| a.max(b)) - half_diagonal;
    }
    let span = reach + resolution;
    let clamp = |v: f64, lo: f64, hi: f64| v.max(lo).min(hi - 1e-9 * resolution);
    let (Some((r0, c0)), Some((r1, c1))) = (
        map.cell_at(clamp(centre[0] - span, x0, x1), clamp(centre[1] - span, y0, y1)),
        map.cell_at(clamp(centre[0] + span, x0, x1), clamp(centre[1] + span, y0, y1)),
    ) else {
        return 0.0;
    };
    let mut most = 0.0_f64;
    for r in r0..=r1 {
        for c in c0..=c1 {
            let [cx, cy] = map.cell_center(r, c);
            if (cx - centre[0]).hypot(cy - centre[1]) <= span {
                most = most.max(field[r * map.width() + c]);
            }
        }
    }
    (most - half_diagonal).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The clearance bound is at least the clearance of every point within reach.
    #[test]
    fn the_clearance_bound_bounds_every_point_within_reach() {
        let (w, h) = (40, 30);
        let obstacles: Vec<bool> = (0..w * h).map(|i| i % w == 10 || i / w == 25).collect();
        let map = Costmap::from_bools(w, h, 0.1, [0.0, 0.0], &obstacles).unwrap();
        let centre = [2.5, 1.5];
        let bound = clearance_bound(&map, centre, 0.8);
        let mut most = 0.0_f64;
        for i in 0..=160 {
            for j in 0..=160 {
                let (x, y) = (
                    centre[0] - 0.8 + 0.01 * i as f64,
                    centre[1] - 0.8 + 0.01 * j as f64,
                );
                if (x - centre[0]).hypot(y - centre[1]) <= 0.8 {
                    most = most.max(map.clearance(x, y));
                }
            }
        }
        assert!(most <= bound + 1e-12 && bound <= most + 0.2, "{most} {bound}");
        assert_eq!(clearance_bound(&map, [-50.0, -50.0], 0.5), 0.0);
    }
}
