//! Lower bounds on the distance of the pairs of shapes that one joint moves apart: a moving pair
//! of links on two consecutive bodies of the chain (PR2's base and everything on its torso, with
//! the torso lift between them; its left shoulder and the tucked right arm) has a relative pose
//! set by that joint's value alone. The joint's range is cut into cells; at the centre of each,
//! the distance of each pair of their shapes is computed once, when the model is built, and
//! lowered by the most any point of the shape on the far body can move within the cell (the
//! half width for a prismatic joint, times the point's distance from the axis for a revolute
//! one). A query whose joint value lies in a cell whose bound is above its margin skips the
//! pair of shapes: their distance is above the bound, so no GJK is needed to say so. A pair
//! within the margin starts GJK from the simplex it ended with at the cell's centre: the closest
//! features there, which a small motion within the cell rarely changes.

use parry3d_f64::math::{Pose, Rot3, Vector};

use super::bounds::pose_of_frame;
use super::model::CollisionModel;
use crate::geometry::narrow::{Narrow, Simplex, Start};
use crate::robot::Robot;

/// The most a shape may move within one cell, as the cells are cut (less when the joint's range
/// would need more than [`MAX_CELLS`]).
const CELL_MOTION: f64 = 0.02;

/// The most cells per joint.
const MAX_CELLS: usize = 32;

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
    /// The direction GJK ended with at the cell's centre, in the frame of the first link's
    /// body, from the first link's shape towards the second's: a start near the answer.
    directions: Vec<Vector>,
    /// The simplex GJK ended with at the cell's centre, the first link's shape first (empty
    /// where the shapes overlap there): a start next to the answer for the pairs that need an
    /// exact distance in every configuration.
    simplices: Vec<Simplex>,
    /// The body of the pair's first link.
    body: usize,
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

    /// The direction GJK ended with at the centre of cell `cell` for pair of shapes `pair`, in
    /// the frame of [`OneJoint::body`].
    #[inline]
    pub(crate) fn direction(&self, pair: usize, cell: usize) -> Vector {
        self.directions[pair * self.cells + cell]
    }

    /// The simplex GJK ended with at the centre of cell `cell` for pair of shapes `pair`.
    #[inline]
    pub(crate) fn simplex(&self, pair: usize, cell: usize) -> &Simplex {
        &self.simplices[pair * self.cells + cell]
    }

    /// The body of the first link of the pair, the frame of [`OneJoint::direction`].
    #[inline]
    pub(crate) fn body(&self) -> usize {
        self.body
    }
}

/// How far any point of shape `s` (on the far body) moves per unit of joint value, at most: 1
/// for a prismatic joint, the greatest distance of its box's corners from the axis for a
/// revolute one.
fn lever(model: &CollisionModel, rotational: bool, s: usize) -> f64 {
    if !rotational {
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
    let lever = |s: usize| lever(model, segment.rotational, s);
    let most = far.shapes.clone().map(lever).fold(0.0, f64::max);
    let cells = ((high - low) * most / CELL_MOTION)
        .ceil()
        .clamp(1.0, MAX_CELLS as f64) as usize;
    let width = (high - low) / cells as f64;
    let before = pose_of_frame(&segment.before);
    let mut lower = Vec::with_capacity(a.shapes.len() * b.shapes.len() * cells);
    let mut directions = Vec::with_capacity(lower.capacity());
    let mut simplices = Vec::with_capacity(lower.capacity());
    for i in a.shapes.clone() {
        for j in b.shapes.clone() {
            let (n, f) = if near.placement.body == a.placement.body {
                (i, j)
            } else {
                (j, i)
            };
            let motion = lever(f) * width / 2.0;
            // GJK starts each cell where it ended in the one before.
            let mut toward = Vector::ZERO;
            for cell in 0..cells {
                let v = low + (cell as f64 + 0.5) * width;
                let joint = if segment.rotational {
                    Pose::from_rotation(Rot3::from_rotation_z(v))
                } else {
                    Pose::from_translation(Vector::new(0.0, 0.0, v))
                };
                let far_pose = before * joint * model.shapes[f].in_body;
                let contact = narrow.contact(
                    &model.shapes[n].shape,
                    &model.shapes[n].in_body,
                    &model.shapes[f].shape,
                    &far_pose,
                    f64::INFINITY,
                    Start::along(&mut toward),
                );
                let simplex = narrow
                    .last_simplex(&model.shapes[n].in_body, &far_pose)
                    .unwrap_or_default();
                simplices.push(if n == i { simplex } else { simplex.swapped() });
                lower.push(match contact {
                    Ok(Some(c)) => c.distance - motion - slack(c.distance),
                    _ => f64::NEG_INFINITY,
                });
                // `toward` runs from the near shape to the far one; the first link's frame is
                // the near body's or, one joint further, the far body's.
                directions.push(if n == i {
                    toward
                } else {
                    (before * joint).rotation.inverse() * -toward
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
        directions,
        simplices,
        body: a.placement.body,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builder::RobotBuilder;
    use rand::{Rng, SeedableRng};

    /// A base with a mast on a prismatic joint and an elbow on a revolute one (the chain), an
    /// arm off the chain on the base (so on the base's body) and a cap off the chain on the mast
    /// (on the mast's body). One joint apart: the arm and the mast, the cap and the base, the cap
    /// and the arm (the lift), the cap and the elbow (the bend); the arm and the elbow are two.
    const URDF: &str = r#"<robot name="r">
      <link name="base"><collision><geometry><box size="0.6 0.6 0.2"/></geometry></collision></link>
      <link name="mast"><collision><origin xyz="0 0 0.4"/><geometry><box size="0.1 0.1 0.6"/></geometry></collision>
        <collision><origin xyz="0.15 0 0.7"/><geometry><sphere radius="0.06"/></geometry></collision></link>
      <link name="arm"><collision><origin xyz="0.25 0 0.3"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision></link>
      <link name="elbow"><collision><origin xyz="0.3 0 0"/><geometry><box size="0.4 0.05 0.05"/></geometry></collision></link>
      <link name="cap"><collision><origin xyz="0 0.1 0"/><geometry><box size="0.08 0.08 0.08"/></geometry></collision></link>
      <link name="tip"/>
      <joint name="lift" type="prismatic"><parent link="base"/><child link="mast"/><origin xyz="0 0 0.1"/>
        <axis xyz="0 0 1"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>
      <joint name="side" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0.1 0.2 0.1"/>
        <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="bend" type="revolute"><parent link="mast"/><child link="elbow"/><origin xyz="0 0 0.8"/>
        <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
      <joint name="turn" type="revolute"><parent link="mast"/><child link="cap"/><origin xyz="0.05 0.05 0.75"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="end" type="fixed"><parent link="elbow"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
    </robot>"#;

    #[test]
    fn bounds_are_below_the_distance_at_every_joint_value_and_close_to_it() {
        let robot = RobotBuilder::from_str(URDF, "tip").build().unwrap();
        let model = robot.collision_model().unwrap();
        let mut narrow = Narrow::default();
        let mut rng = rand::rngs::SmallRng::seed_from_u64(5);
        let (mut checked, mut close, mut pairs, mut rotational, mut warmed) = (0, 0, 0, 0, 0);
        for (k, &pair) in model.moving.iter().enumerate() {
            let [a, b] = pair.map(|l| &model.links[l as usize]);
            let consecutive = a.placement.body.abs_diff(b.placement.body) == 1;
            let t = model.one_joint_of[k];
            assert_eq!(t != u32::MAX, consecutive, "{} {}", a.name, b.name);
            if !consecutive {
                continue;
            }
            pairs += 1;
            let bounds = &model.one_joint[t as usize];
            let (near, far) = if a.placement.body < b.placement.body {
                (a, b)
            } else {
                (b, a)
            };
            let segment = &robot.segments[far.placement.body - 1];
            for _ in 0..2000 {
                let mut q = vec![0.0; robot.dof()];
                let value = rng.random_range(robot.lower()[segment.dof]..=robot.upper()[segment.dof]);
                q[segment.dof] = value;
                let cell = bounds.cell(&q).unwrap();
                let mut index = 0;
                for i in a.shapes.clone() {
                    for j in b.shapes.clone() {
                        let (n, f) = if near.placement.body == a.placement.body {
                            (i, j)
                        } else {
                            (j, i)
                        };
                        let joint = if segment.rotational {
                            Pose::from_rotation(Rot3::from_rotation_z(value))
                        } else {
                            Pose::from_translation(Vector::new(0.0, 0.0, value))
                        };
                        let far_pose = pose_of_frame(&segment.before) * joint * model.shapes[f].in_body;
                        let toward = Vector::ZERO;
                        let contact = |narrow: &mut Narrow, warm: Option<&Simplex>| {
                            narrow
                                .contact(
                                    &model.shapes[n].shape,
                                    &model.shapes[n].in_body,
                                    &model.shapes[f].shape,
                                    &far_pose,
                                    f64::INFINITY,
                                    Start {
                                        toward: &mut toward.clone(),
                                        simplex: warm,
                                    },
                                )
                                .unwrap()
                                .unwrap()
                        };
                        let cold = contact(&mut narrow, None);
                        let distance = cold.distance;
                        // From the cell's simplex, GJK reaches the same answer (to its
                        // tolerance: a curved side may end a little nearer the true distance).
                        let simplex = bounds.simplex(index, cell);
                        let warm = contact(
                            &mut narrow,
                            Some(&if n == i { *simplex } else { simplex.swapped() }),
                        );
                        assert!(
                            (warm.distance - distance).abs() <= slack(distance),
                            "{} {}: {} from the cell's simplex, {distance} from cold",
                            a.name,
                            b.name,
                            warm.distance
                        );
                        warmed += usize::from(simplex.len > 0);
                        let lower = bounds.lower(index, cell);
                        assert!(
                            lower <= distance,
                            "{} {}: {lower} above {distance}",
                            a.name,
                            b.name
                        );
                        // Within the most the far shape moves across a cell.
                        let motion = lever(model, segment.rotational, f) * bounds.width;
                        if distance - lower <= motion + 1e-6 {
                            close += 1;
                        }
                        rotational += usize::from(segment.rotational);
                        checked += 1;
                        index += 1;
                    }
                }
            }
        }
        assert_eq!(pairs, 4);
        // The mast has two shapes: 5 pairs of shapes, one of them across the bend.
        assert_eq!(checked, 10_000);
        assert_eq!(rotational, 2000);
        assert!(
            warmed > checked / 2,
            "{warmed} of {checked} started from a cell's simplex"
        );
        assert_eq!(
            close, checked,
            "every bound within a cell's motion of the distance"
        );
        // Outside the joint's range there is no cell.
        let mut q = vec![0.0; robot.dof()];
        let bounds = &model.one_joint[0];
        q[bounds.dof] = 0.6;
        assert_eq!(bounds.cell(&q), None);
        q[bounds.dof] = 0.5;
        assert_eq!(bounds.cell(&q), Some(bounds.cells - 1));
    }
}
