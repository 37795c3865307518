//! Lower bounds on the distance of the pairs of shapes that one joint moves apart: a moving pair
//! of links on two consecutive bodies of the chain (PR2's base and everything on its torso, with
//! the torso lift between them; its left shoulder and the tucked right arm) has a relative pose
//! set by that joint's value alone. The joint's range is cut into cells; at the centre of each,
//! the distance of each pair of their shapes is computed once, when the model is built, and
//! lowered by the most any point of the shape on the far body can move within the cell (the
//! half width for a prismatic joint, times the point's distance from the axis for a revolute
//! one). A query whose joint value lies in a cell whose bound is above its margin skips the
//! pair of shapes: their distance is above the bound, so no GJK is needed to say so.

use parry3d_f64::math::{Pose, Rot3, Vector};

use super::bounds::pose_of_frame;
use super::model::CollisionModel;
use super::narrow::Narrow;
use crate::robot::Robot;

/// The most a shape may move within one cell, as the cells are cut (less when the joint's range
/// would need more than [`MAX_CELLS`]).
const CELL_MOTION: f64 = 0.01;

/// The most cells per joint.
const MAX_CELLS: usize = 64;

/// Room left below each computed distance for GJK's tolerance (relative, about 1.5e-8) and the
/// rounding of poses composed in another order at query time.
fn slack(distance: f64) -> f64 {
    1e-6 * distance.abs() + 1e-9
}

/// The bounds of one moving pair of links on consecutive bodies.
#[derive(Clone, Debug)]
pub(crate) struct OneJoint {
    /// The DoF, and the joint value `scale * q[dof] + offset`.
    dof: usize,
    scale: f64,
    offset: f64,
    /// The joint value where the first cell starts, and the cells' width.
    low: f64,
    width: f64,
    cells: usize,
    /// `lower[pair * cells + cell]`: a lower bound on the signed distance of the pair's shapes
    /// (in the order of the query's loops: the first link's shapes, then the second's) while the
    /// joint value is in the cell; `-inf` where the centre's distance could not be computed.
    lower: Vec<f64>,
}

impl OneJoint {
    /// The cell of the joint value at `q`, `None` outside the joint's range.
    #[inline]
    pub(crate) fn cell(&self, q: &[f64]) -> Option<usize> {
        let x = ((self.scale * q[self.dof] + self.offset) - self.low) / self.width;
        // `x` is at most `cells` inside the range (the last cell holds its upper end).
        (x >= 0.0 && x <= self.cells as f64).then(|| (x as usize).min(self.cells - 1))
    }

    /// The lower bound of pair of shapes `pair` (its index among the pair of links' pairs of
    /// shapes) in cell `cell`.
    #[inline]
    pub(crate) fn lower(&self, pair: usize, cell: usize) -> f64 {
        self.lower[pair * self.cells + cell]
    }
}

/// The bounds of the moving pair of links `pair` when they sit on consecutive bodies and the
/// joint between them has a finite range; `None` otherwise.
pub(crate) fn one_joint(
    model: &CollisionModel,
    robot: &Robot,
    narrow: &mut Narrow,
    pair: [u32; 2],
) -> Option<OneJoint> {
    let [a, b] = pair.map(|l| &model.links[l as usize]);
    let (near, far) = if a.placement.body < b.placement.body {
        (a, b)
    } else {
        (b, a)
    };
    if far.placement.body != near.placement.body + 1 {
        return None;
    }
    let segment = &robot.segments[far.placement.body - 1];
    let limit = |v: f64| segment.scale * v + segment.offset;
    let (l, u) = (
        limit(robot.lower()[segment.dof]),
        limit(robot.upper()[segment.dof]),
    );
    let (low, high) = (l.min(u), l.max(u));
    if !(low.is_finite() && high.is_finite()) || high <= low {
        return None;
    }
    // How far each shape of the far link moves per unit of joint value (a bound).
    let lever = |s: usize| -> f64 {
        if !segment.rotational {
            return 1.0;
        }
        let shape = &model.shapes[s];
        let (c, h) = (shape.local_center, shape.local_half);
        (0..8)
            .map(|k| {
                let corner = Vector::new(
                    if k & 1 == 0 { -h.x } else { h.x },
                    if k & 2 == 0 { -h.y } else { h.y },
                    if k & 4 == 0 { -h.z } else { h.z },
                );
                let p = shape.in_body.transform_point(c + corner);
                (p.x * p.x + p.y * p.y).sqrt()
            })
            .fold(0.0, f64::max)
    };
    let most = far.shapes.clone().map(lever).fold(0.0, f64::max);
    let cells = ((high - low) * most / CELL_MOTION)
        .ceil()
        .clamp(1.0, MAX_CELLS as f64) as usize;
    let width = (high - low) / cells as f64;
    let before = pose_of_frame(&segment.before);
    let mut lower = Vec::with_capacity(a.shapes.len() * b.shapes.len() * cells);
    for i in a.shapes.clone() {
        for j in b.shapes.clone() {
            let (n, f) = if near.placement.body == a.placement.body {
                (i, j)
            } else {
                (j, i)
            };
            let motion = lever(f) * width / 2.0;
            for cell in 0..cells {
                let v = low + (cell as f64 + 0.5) * width;
                let joint = if segment.rotational {
                    Pose::from_rotation(Rot3::from_rotation_z(v))
                } else {
                    Pose::from_translation(Vector::new(0.0, 0.0, v))
                };
                let far_pose = before * joint * model.shapes[f].in_body;
                let mut toward = Vector::ZERO;
                let contact = narrow.contact(
                    &model.shapes[n].shape,
                    &model.shapes[n].in_body,
                    &model.shapes[f].shape,
                    &far_pose,
                    f64::INFINITY,
                    &mut toward,
                );
                lower.push(match contact {
                    Ok(Some(c)) => c.distance - motion - slack(c.distance),
                    _ => f64::NEG_INFINITY,
                });
            }
        }
    }
    Some(OneJoint {
        dof: segment.dof,
        scale: segment.scale,
        offset: segment.offset,
        low,
        width,
        cells,
        lower,
    })
}
