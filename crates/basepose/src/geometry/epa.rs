//! The Expanding Polytope Algorithm for the penetration depth of two overlapping convex shapes,
//! adapted from parry3d 0.31's `query::epa::epa3` (Apache-2.0, Copyright 2020 Sébastien
//! Crozet), with working memory kept between calls.
//!
//! parry's EPA returns as soon as two faces in a row have the same distance from the origin, which
//! happens whenever the shapes have parallel faces (two boxes, a box and a mesh): its depth can
//! then fall short of the true one by millimetres. Here the expansion runs until the depth's
//! lower bound (the nearest face of the polytope, inside the Minkowski difference) and its upper
//! bound (the support of the difference along the best normal seen) meet within a relative 1e-10,
//! and the depth reported is always the upper bound: when the expansion stops early on a
//! numerical corner case, the depth is too large, never too small.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::gjk::{self, CsoPoint, VoronoiSimplex};
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::{SupportMap, Triangle, TrianglePointLocation};

/// The most faces expanded before the expansion stops with the bounds it has.
const MAX_ITERATIONS: usize = 256;

/// The gap between the bounds at which the depth is taken as converged, relative to it.
const RELATIVE_TOLERANCE: f64 = 1e-10;

#[derive(Copy, Clone, PartialEq)]
struct FaceId {
    id: usize,
    neg_dist: f64,
}

impl Eq for FaceId {}

impl PartialOrd for FaceId {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for FaceId {
    fn cmp(&self, other: &Self) -> Ordering {
        self.neg_dist.total_cmp(&other.neg_dist)
    }
}

#[derive(Clone, Debug)]
struct Face {
    pts: [usize; 3],
    adj: [usize; 3],
    normal: Vector,
    bcoords: [f64; 3],
    deleted: bool,
}

impl Face {
    /// A face and whether the origin projects inside it.
    fn new(vertices: &[CsoPoint], pts: [usize; 3], adj: [usize; 3]) -> (Self, bool) {
        let [a, b, c] = pts.map(|i| vertices[i].point);
        let (proj, location) =
            Triangle::new(a, b, c).project_local_point_and_get_location(Vector::ZERO, true);
        let normal = parry3d_f64::utils::ccw_face_normal([a, b, c]).unwrap_or(Vector::ZERO);
        let (bcoords, inside) = match location {
            TrianglePointLocation::OnVertex(_) | TrianglePointLocation::OnEdge(_, _) => (
                location.barycentric_coordinates().unwrap_or([0.0; 3]),
                proj.is_inside_eps(Vector::ZERO, f64::EPSILON * 100.0),
            ),
            TrianglePointLocation::OnFace(_, bcoords) => (bcoords, true),
            _ => ([0.0; 3], false),
        };
        let face = Face {
            pts,
            adj,
            normal,
            bcoords,
            deleted: false,
        };
        (face, inside)
    }

    fn closest_points(&self, vertices: &[CsoPoint]) -> (Vector, Vector) {
        let [a, b, c] = self.pts.map(|i| &vertices[i]);
        let [u, v, w] = self.bcoords;
        (
            a.orig1 * u + b.orig1 * v + c.orig1 * w,
            a.orig2 * u + b.orig2 * v + c.orig2 * w,
        )
    }

    fn next_ccw_pt_id(&self, id: usize) -> usize {
        if self.pts[0] == id {
            1
        } else if self.pts[1] == id {
            2
        } else {
            0
        }
    }

    fn can_be_seen_by(&self, vertices: &[CsoPoint], point: usize, opp_pt_id: usize) -> bool {
        let p0 = vertices[self.pts[opp_pt_id]].point;
        let p1 = vertices[self.pts[(opp_pt_id + 1) % 3]].point;
        let p2 = vertices[self.pts[(opp_pt_id + 2) % 3]].point;
        let pt = vertices[point].point;
        // A degenerate face has a zero normal: seeing it lets the silhouette skip it.
        (pt - p0).dot(self.normal) >= -gjk::eps_tol() || Triangle::new(p1, p2, pt).is_affinely_dependent()
    }
}

struct SilhouetteEdge {
    face_id: usize,
    opp_pt_id: usize,
}

/// The penetration of two overlapping shapes, in the first shape's frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Penetration {
    /// The deepest point of shape 1 inside shape 2, and of shape 2 inside shape 1 (shape 1's
    /// frame): `point2 = point1 - depth * normal` up to the expansion's tolerance.
    pub(crate) point1: Vector,
    pub(crate) point2: Vector,
    /// The unit direction in which moving shape 2 by `depth` separates the shapes.
    pub(crate) normal: Vector,
    /// An upper bound on the penetration depth, equal to it within a relative 1e-10 when the
    /// expansion converged.
    pub(crate) depth: f64,
}

/// EPA's working memory.
#[derive(Default)]
pub(crate) struct Epa {
    vertices: Vec<CsoPoint>,
    faces: Vec<Face>,
    silhouette: Vec<SilhouetteEdge>,
    heap: BinaryHeap<FaceId>,
}

impl Epa {
    fn reset(&mut self) {
        self.vertices.clear();
        self.faces.clear();
        self.heap.clear();
        self.silhouette.clear();
    }

    /// The penetration of `g1` and `g2` (`g2` at `pos12` in `g1`'s frame) from a GJK simplex
    /// that encloses the origin. When the simplex is degenerate beyond repair (shapes that
    /// touch along a face, rounding), the depth is [`support_bound`]'s: never smaller than the
    /// true depth, so that an overlap is never reported shallower than it is.
    pub(crate) fn penetration<G1, G2>(
        &mut self,
        pos12: &Pose,
        g1: &G1,
        g2: &G2,
        simplex: &VoronoiSimplex,
    ) -> Penetration
    where
        G1: ?Sized + SupportMap,
        G2: ?Sized + SupportMap,
    {
        self.expand(pos12, g1, g2, simplex)
            .filter(|p| p.depth.is_finite() && p.depth < f64::MAX)
            .unwrap_or_else(|| support_bound(pos12, g1, g2))
    }

    /// The expansion itself; `None` when the simplex is degenerate beyond repair.
    fn expand<G1, G2>(
        &mut self,
        pos12: &Pose,
        g1: &G1,
        g2: &G2,
        simplex: &VoronoiSimplex,
    ) -> Option<Penetration>
    where
        G1: ?Sized + SupportMap,
        G2: ?Sized + SupportMap,
    {
        self.reset();
        for i in 0..simplex.dimension() + 1 {
            self.vertices.push(*simplex.point(i));
        }
        if simplex.dimension() == 0 {
            // A single point on the boundary (touching shapes): a second vertex from an axis.
            let tol = gjk::eps_tol();
            let second = [
                Vector::X,
                Vector::Y,
                Vector::Z,
                -Vector::X,
                -Vector::Y,
                -Vector::Z,
            ]
            .into_iter()
            .map(|dir| CsoPoint::from_shapes(pos12, g1, g2, dir))
            .find(|p| (p.point - self.vertices[0].point).length_squared() > tol * tol);
            match second {
                Some(p) => self.vertices.push(p),
                None => {
                    let v = self.vertices[0];
                    return Some(Penetration {
                        point1: v.orig1,
                        point2: v.orig2,
                        normal: Vector::Y,
                        depth: 0.0,
                    });
                }
            }
        }
        let scale = self
            .vertices
            .iter()
            .map(|v| v.point.length())
            .fold(1.0f64, f64::max);
        let dist_tol = gjk::eps_tol() * scale;
        let push = |heap: &mut BinaryHeap<FaceId>, id: usize, dist: f64| -> Option<()> {
            // A face on the far side of the origin means the polytope does not enclose it.
            if -dist > dist_tol {
                return None;
            }
            heap.push(FaceId { id, neg_dist: -dist });
            Some(())
        };
        if simplex.dimension() == 3 {
            let d1 = self.vertices[1].point - self.vertices[0].point;
            let d2 = self.vertices[2].point - self.vertices[0].point;
            let d3 = self.vertices[3].point - self.vertices[0].point;
            if d1.cross(d2).dot(d3) > 0.0 {
                self.vertices.swap(1, 2);
            }
            let faces = [
                ([0, 1, 2], [3, 1, 2]),
                ([1, 3, 2], [3, 2, 0]),
                ([0, 2, 3], [0, 1, 3]),
                ([0, 3, 1], [2, 1, 0]),
            ];
            let mut any = false;
            for (k, (pts, adj)) in faces.into_iter().enumerate() {
                let (face, inside) = Face::new(&self.vertices, pts, adj);
                let dist = face.normal.dot(self.vertices[pts[0]].point);
                self.faces.push(face);
                if inside {
                    push(&mut self.heap, k, dist)?;
                    any = true;
                }
            }
            if !any {
                return None;
            }
        } else {
            if self.vertices.len() == 2 {
                let dpt = self.vertices[1].point - self.vertices[0].point;
                parry3d_f64::math::orthonormal_subspace_basis(&[dpt], |dir| {
                    self.vertices.push(CsoPoint::from_shapes(pos12, g1, g2, dir));
                    false
                });
            }
            let (face1, _) = Face::new(&self.vertices, [0, 1, 2], [1, 1, 1]);
            let (face2, _) = Face::new(&self.vertices, [0, 2, 1], [0, 0, 0]);
            self.faces.push(face1);
            self.faces.push(face2);
            push(&mut self.heap, 0, 0.0)?;
            push(&mut self.heap, 1, 0.0)?;
        }

        let mut upper = f64::MAX;
        let mut best = *self.heap.peek()?;
        for _ in 0..MAX_ITERATIONS {
            let Some(face_id) = self.heap.pop() else { break };
            let face = self.faces[face_id.id].clone();
            if face.deleted {
                continue;
            }
            let lower = -face_id.neg_dist;
            let cso_point = CsoPoint::from_shapes(pos12, g1, g2, face.normal);
            let support_point_id = self.vertices.len();
            self.vertices.push(cso_point);
            let candidate = cso_point.point.dot(face.normal);
            if candidate < upper {
                best = face_id;
                upper = candidate;
            }
            if upper - lower <= RELATIVE_TOLERANCE * upper.abs().max(1e-3) {
                break;
            }
            self.faces[face_id.id].deleted = true;
            for k in 0..3 {
                let opp = self.faces[face.adj[k]].next_ccw_pt_id(face.pts[k]);
                self.compute_silhouette(support_point_id, face.adj[k], opp);
            }
            if self.silhouette.is_empty() {
                break;
            }
            let first_new_face_id = self.faces.len();
            let mut stuck = false;
            for e in 0..self.silhouette.len() {
                let edge = &self.silhouette[e];
                if self.faces[edge.face_id].deleted {
                    continue;
                }
                let new_face_id = self.faces.len();
                let (edge_face, opp) = (edge.face_id, edge.opp_pt_id);
                let face_adj = &mut self.faces[edge_face];
                let pts = [
                    face_adj.pts[(opp + 2) % 3],
                    face_adj.pts[(opp + 1) % 3],
                    support_point_id,
                ];
                face_adj.adj[(opp + 1) % 3] = new_face_id;
                let adj = [edge_face, new_face_id + 1, new_face_id - 1];
                let (new_face, inside) = Face::new(&self.vertices, pts, adj);
                self.faces.push(new_face);
                if inside {
                    let dist = self.faces[new_face_id].normal.dot(self.vertices[pts[0]].point);
                    if dist < lower {
                        // Rounding: the polytope stopped growing. The bounds found stand.
                        stuck = true;
                        break;
                    }
                    push(&mut self.heap, new_face_id, dist)?;
                }
            }
            self.silhouette.clear();
            if stuck || first_new_face_id == self.faces.len() {
                break;
            }
            self.faces[first_new_face_id].adj[2] = self.faces.len() - 1;
            if let Some(last) = self.faces.last_mut() {
                last.adj[1] = first_new_face_id;
            }
        }
        let face = &self.faces[best.id];
        let (point1, _) = face.closest_points(&self.vertices);
        Some(Penetration {
            point1,
            point2: point1 - face.normal * upper,
            normal: face.normal,
            depth: upper,
        })
    }

    fn compute_silhouette(&mut self, point: usize, id: usize, opp_pt_id: usize) {
        if self.faces[id].deleted {
            return;
        }
        if !self.faces[id].can_be_seen_by(&self.vertices, point, opp_pt_id) {
            self.silhouette.push(SilhouetteEdge {
                face_id: id,
                opp_pt_id,
            });
            return;
        }
        self.faces[id].deleted = true;
        let (adj_pt_id1, adj_pt_id2) = ((opp_pt_id + 2) % 3, opp_pt_id);
        let adj1 = self.faces[id].adj[adj_pt_id1];
        let adj2 = self.faces[id].adj[adj_pt_id2];
        let opp1 = self.faces[adj1].next_ccw_pt_id(self.faces[id].pts[adj_pt_id1]);
        let opp2 = self.faces[adj2].next_ccw_pt_id(self.faces[id].pts[adj_pt_id2]);
        self.compute_silhouette(point, adj1, opp1);
        self.compute_silhouette(point, adj2, opp2);
    }
}

/// An upper bound on the penetration depth of `g1` and `g2` without EPA: for any unit direction
/// `d`, moving `g2` by the support of their Minkowski difference along `d` separates them, so
/// the smallest such support over the 26 directions of a cube's faces, edges and corners bounds
/// the depth from above (0 when one of them already separates: touching shapes).
pub(crate) fn support_bound<G1, G2>(pos12: &Pose, g1: &G1, g2: &G2) -> Penetration
where
    G1: ?Sized + SupportMap,
    G2: ?Sized + SupportMap,
{
    let directions = (0..27)
        .map(|k| {
            Vector::new(
                (k % 3) as f64 - 1.0,
                ((k / 3) % 3) as f64 - 1.0,
                (k / 9) as f64 - 1.0,
            )
        })
        .filter(|d| *d != Vector::ZERO)
        .map(Vector::normalize);
    let (mut support, mut normal) = (f64::INFINITY, Vector::Z);
    let mut point = CsoPoint::from_shapes(pos12, g1, g2, normal);
    for dir in directions {
        let candidate = CsoPoint::from_shapes(pos12, g1, g2, dir);
        if candidate.point.dot(dir) < support {
            (support, normal, point) = (candidate.point.dot(dir), dir, candidate);
        }
    }
    let depth = support.max(0.0);
    Penetration {
        point1: point.orig1,
        point2: point.orig1 - normal * depth,
        normal,
        depth,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{ConvexHull, Shape};
    use nalgebra::{Isometry3, Point3};
    use rand::{Rng, SeedableRng};

    /// The exact penetration depth of two convex polytopes (vertices and edge directions in one
    /// frame) by separating axes: every face normal and every cross product of edges.
    fn separating_axis_depth(
        a: &[Vector],
        a_faces: &[Vector],
        a_edges: &[Vector],
        b: &[Vector],
        b_faces: &[Vector],
        b_edges: &[Vector],
    ) -> f64 {
        let mut axes: Vec<Vector> = a_faces.iter().chain(b_faces).copied().collect();
        for ea in a_edges {
            for eb in b_edges {
                axes.push(ea.cross(*eb));
            }
        }
        let mut best = f64::INFINITY;
        for axis in axes {
            let Some(n) = axis.try_normalize() else { continue };
            for n in [n, -n] {
                let reach_a = a.iter().map(|p| p.dot(n)).fold(f64::NEG_INFINITY, f64::max);
                let reach_b = b.iter().map(|p| p.dot(n)).fold(f64::INFINITY, f64::min);
                best = best.min(reach_a - reach_b);
            }
        }
        best
    }

    fn polytope(shape: &Shape, pose: &Isometry3<f64>) -> (Vec<Vector>, Vec<Vector>, Vec<Vector>) {
        let v = |p: Point3<f64>| {
            let p = pose * p;
            Vector::new(p.x, p.y, p.z)
        };
        let d = |x: nalgebra::Vector3<f64>| {
            let x = pose.rotation * x;
            Vector::new(x.x, x.y, x.z)
        };
        match shape.kind() {
            crate::geometry::ShapeKind::Box { size } => {
                let corners = (0..8)
                    .map(|k| {
                        v(Point3::new(
                            if k & 1 == 0 { -size[0] } else { size[0] } / 2.0,
                            if k & 2 == 0 { -size[1] } else { size[1] } / 2.0,
                            if k & 4 == 0 { -size[2] } else { size[2] } / 2.0,
                        ))
                    })
                    .collect();
                let axes: Vec<Vector> = (0..3).map(|i| d(nalgebra::Vector3::ith(i, 1.0))).collect();
                (corners, axes.clone(), axes)
            }
            crate::geometry::ShapeKind::ConvexMesh { hull } => {
                let points: Vec<Vector> = hull.vertices().iter().map(|p| v(*p)).collect();
                let mut faces = Vec::new();
                let mut edges = Vec::new();
                for t in hull.triangles() {
                    let [a, b, c] = t.map(|i| points[i as usize]);
                    faces.push((b - a).cross(c - a));
                    edges.extend([b - a, c - b, a - c]);
                }
                (points, faces, edges)
            }
            _ => unreachable!("polytopes only"),
        }
    }

    #[test]
    fn depths_of_polytopes_match_separating_axes() {
        let mut rng = rand::rngs::SmallRng::seed_from_u64(9);
        let hull_points = |rng: &mut rand::rngs::SmallRng| -> Shape {
            let points: Vec<Point3<f64>> = (0..20)
                .map(|_| {
                    Point3::new(
                        rng.random_range(-0.2..0.2),
                        rng.random_range(-0.1..0.1),
                        rng.random_range(-0.3..0.3),
                    )
                })
                .collect();
            Shape::convex_mesh(std::sync::Arc::new(
                ConvexHull::from_points(&points, std::path::Path::new("random"), [1.0; 3]).unwrap(),
            ))
        };
        let mut epa = Epa::default();
        let mut simplex = VoronoiSimplex::new();
        let (mut checked, mut worst) = (0, 0.0f64);
        for k in 0..3000 {
            let a = Shape::cuboid([
                rng.random_range(0.05..0.5),
                rng.random_range(0.05..0.5),
                rng.random_range(0.05..0.5),
            ])
            .unwrap();
            let b = if k % 2 == 0 {
                Shape::cuboid([
                    rng.random_range(0.05..0.5),
                    rng.random_range(0.05..0.5),
                    rng.random_range(0.05..0.5),
                ])
                .unwrap()
            } else {
                hull_points(&mut rng)
            };
            let random_pose = |rng: &mut rand::rngs::SmallRng, aligned: bool| {
                let rotation = if aligned {
                    nalgebra::Vector3::zeros()
                } else {
                    nalgebra::Vector3::new(
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-3.0..3.0),
                    )
                };
                Isometry3::new(
                    nalgebra::Vector3::new(
                        rng.random_range(-0.2..0.2),
                        rng.random_range(-0.2..0.2),
                        rng.random_range(-0.2..0.2),
                    ),
                    rotation,
                )
            };
            // A third of the pairs axis-aligned: parallel faces, where parry's EPA stops early.
            let aligned = k % 3 == 0;
            let (pa, pb) = (random_pose(&mut rng, aligned), random_pose(&mut rng, aligned));
            let (ga, gb) = (
                a.parry_shape().as_support_map().unwrap(),
                b.parry_shape().as_support_map().unwrap(),
            );
            let pos12 = a.parry_pose(&pa).inv_mul(&b.parry_pose(&pb));
            let dir = pos12.translation.try_normalize().unwrap_or(Vector::X);
            simplex.reset(CsoPoint::from_shapes(&pos12, ga, gb, dir));
            if gjk::closest_points(&pos12, ga, gb, 0.0, true, &mut simplex) != gjk::GJKResult::Intersection {
                continue;
            }
            let p = epa.penetration(&pos12, ga, gb, &simplex);
            let (va, fa, ea) = polytope(&a, &pa);
            let (vb, fb, eb) = polytope(&b, &pb);
            let exact = separating_axis_depth(&va, &fa, &ea, &vb, &fb, &eb);
            assert!(
                p.depth >= exact - 1e-12,
                "case {k}: EPA's depth {} is below the exact {exact}",
                p.depth
            );
            worst = worst.max(p.depth - exact);
            // The bound a degenerate expansion falls back to is never below the depth either.
            let bound = support_bound(&pos12, ga, gb);
            assert!(
                bound.depth >= exact - 1e-12 && bound.depth >= p.depth - 1e-9,
                "case {k}: the support bound {} is below the exact {exact}",
                bound.depth
            );
            assert!((bound.point1 - bound.point2 - bound.normal * bound.depth).length() < 1e-12);
            assert!(
                p.depth <= exact + 1e-8,
                "case {k}: EPA's depth {} vs the exact {exact}",
                p.depth
            );
            checked += 1;
        }
        assert!(checked > 1000, "{checked} overlapping pairs");
        eprintln!(
            "{checked} overlapping polytope pairs, EPA at most {worst:e} m deeper than the exact depth"
        );
    }
}
