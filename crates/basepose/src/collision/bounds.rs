//! Bounding volumes of the broad phase: axis-aligned boxes (merged per link and for the whole
//! robot) and oriented boxes (each shape's own box, turned with it), both never smaller than the
//! shapes they bound, so that a pair they put apart is apart.

use parry3d_f64::math::{Mat3, Pose, Rot3, Vector};

use crate::frame::Frame;

/// An axis-aligned box in parry's vector type.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bounds {
    pub(crate) min: Vector,
    pub(crate) max: Vector,
}

impl Bounds {
    pub(crate) const EMPTY: Bounds = Bounds {
        min: Vector::splat(f64::INFINITY),
        max: Vector::splat(f64::NEG_INFINITY),
    };

    /// The gap between the boxes (0 when they overlap); infinite when either is empty.
    #[inline]
    pub(crate) fn distance(&self, other: &Bounds) -> f64 {
        let gap = (other.min - self.max).max(self.min - other.max).max(Vector::ZERO);
        gap.length()
    }

    /// Whether the gap between the boxes is above `margin`: `self.distance(other) > margin`,
    /// deciding on one axis alone when its gap already is.
    #[inline]
    pub(crate) fn farther(&self, other: &Bounds, margin: f64) -> bool {
        let gap = (other.min - self.max).max(self.min - other.max);
        gap.max_element() > margin || gap.max(Vector::ZERO).length() > margin
    }

    #[inline]
    pub(crate) fn merge(&mut self, other: &Bounds) {
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
    }

    pub(crate) fn from_aabb(aabb: &crate::geometry::Aabb) -> Bounds {
        Bounds {
            min: Vector::new(aabb.min.x, aabb.min.y, aabb.min.z),
            max: Vector::new(aabb.max.x, aabb.max.y, aabb.max.z),
        }
    }
}

/// A frame as parry's pose.
#[inline]
pub(crate) fn pose_of_frame(frame: &Frame) -> Pose {
    let r = &frame.rotation;
    let m = Mat3::from_cols(
        Vector::new(r[(0, 0)], r[(1, 0)], r[(2, 0)]),
        Vector::new(r[(0, 1)], r[(1, 1)], r[(2, 1)]),
        Vector::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]),
    );
    let t = &frame.translation;
    Pose::from_parts(Vector::new(t.x, t.y, t.z), Rot3::from_mat3(&m).normalize())
}

/// An oriented box: the box of a shape in its own frame, posed with it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Obb {
    pub(crate) center: Vector,
    pub(crate) axes: Mat3,
    pub(crate) half: Vector,
}

impl Obb {
    pub(crate) const EMPTY: Obb = Obb {
        center: Vector::ZERO,
        axes: Mat3::IDENTITY,
        half: Vector::ZERO,
    };

    /// The box of centre `center` and half extents `half` in a frame at `pose`, and its
    /// axis-aligned box.
    #[inline]
    pub(crate) fn posed(pose: &Pose, center: Vector, half: Vector) -> (Obb, Bounds) {
        let axes = Mat3::from_quat(pose.rotation);
        let c = pose.transform_point(center);
        let h = axes.x_axis.abs() * half.x + axes.y_axis.abs() * half.y + axes.z_axis.abs() * half.z;
        (
            Obb {
                center: c,
                axes,
                half,
            },
            Bounds {
                min: c - h,
                max: c + h,
            },
        )
    }

    /// Whether the boxes are farther apart than `margin` along one of the 15 separating axes of
    /// two boxes (their 6 face normals and 9 edge cross products). An edge axis is not unit, and
    /// its gap is compared with `margin` as it is: that can only keep a pair that is apart, never
    /// put apart a pair that is not.
    #[inline]
    pub(crate) fn apart(&self, other: &Obb, margin: f64) -> bool {
        let a = [self.axes.x_axis, self.axes.y_axis, self.axes.z_axis];
        let b = [other.axes.x_axis, other.axes.y_axis, other.axes.z_axis];
        let (ha, hb) = (self.half.to_array(), other.half.to_array());
        let d = other.center - self.center;
        let mut r = [[0.0; 3]; 3];
        let mut abs = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = a[i].dot(b[j]);
                // Rounding room for nearly parallel edges, whose cross product is near zero.
                abs[i][j] = r[i][j].abs() + 1e-12;
            }
        }
        let t = [d.dot(a[0]), d.dot(a[1]), d.dot(a[2])];
        for i in 0..3 {
            let reach = ha[i] + hb[0] * abs[i][0] + hb[1] * abs[i][1] + hb[2] * abs[i][2];
            if t[i].abs() > reach + margin {
                return true;
            }
        }
        for j in 0..3 {
            let reach = ha[0] * abs[0][j] + ha[1] * abs[1][j] + ha[2] * abs[2][j] + hb[j];
            if (t[0] * r[0][j] + t[1] * r[1][j] + t[2] * r[2][j]).abs() > reach + margin {
                return true;
            }
        }
        for i in 0..3 {
            let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
            for j in 0..3 {
                let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
                let gap = (t[i2] * r[i1][j] - t[i1] * r[i2][j]).abs();
                let reach =
                    ha[i1] * abs[i2][j] + ha[i2] * abs[i1][j] + hb[j1] * abs[i][j2] + hb[j2] * abs[i][j1];
                if gap > reach + margin {
                    return true;
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{signed_distance, Shape};
    use nalgebra::{Isometry3, Vector3};
    use rand::{Rng, SeedableRng};

    #[test]
    fn boxes_put_apart_only_pairs_that_are_apart() {
        let mut rng = rand::rngs::SmallRng::seed_from_u64(12);
        let (mut apart, mut kept) = (0, 0);
        for _ in 0..20_000 {
            let size = |rng: &mut rand::rngs::SmallRng| {
                [
                    rng.random_range(0.01..0.5),
                    rng.random_range(0.01..0.5),
                    rng.random_range(0.01..0.5),
                ]
            };
            let (a, b) = (
                Shape::cuboid(size(&mut rng)).unwrap(),
                Shape::cuboid(size(&mut rng)).unwrap(),
            );
            let pose = |rng: &mut rand::rngs::SmallRng| {
                Isometry3::new(
                    Vector3::new(
                        rng.random_range(-0.6..0.6),
                        rng.random_range(-0.6..0.6),
                        rng.random_range(-0.6..0.6),
                    ),
                    Vector3::new(
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-3.0..3.0),
                    ),
                )
            };
            let (pa, pb) = (pose(&mut rng), pose(&mut rng));
            let margin = rng.random_range(0.0..0.1);
            let obb = |shape: &Shape, p: &Isometry3<f64>| {
                let local = shape.parry_shape().compute_local_aabb();
                Obb::posed(&shape.parry_pose(p), local.center(), local.half_extents())
            };
            let ((oa, ba), (ob, bb)) = (obb(&a, &pa), obb(&b, &pb));
            let distance = signed_distance(&a, &pa, &b, &pb).unwrap().distance;
            if oa.apart(&ob, margin) {
                assert!(distance > margin, "put apart at {distance} with margin {margin}");
                apart += 1;
            } else {
                kept += 1;
            }
            assert_eq!(ba.farther(&bb, margin), ba.distance(&bb) > margin);
            assert!(
                ba.distance(&bb) <= distance.max(0.0) + 1e-12,
                "the axis-aligned boxes undercut the distance"
            );
        }
        assert!(apart > 1000 && kept > 1000, "{apart} apart, {kept} kept");
    }
}
