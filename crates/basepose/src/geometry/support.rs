//! The support function of a convex hull by hill climbing on its vertex graph: from the support
//! point of the previous call (GJK's directions change little from one iteration to the next),
//! to a neighbour further along the direction while there is one. On a convex polytope a vertex
//! no neighbour improves on is the support point, so the answer is exact whatever the start; it
//! visits a few vertices where a scan visits them all (GJK asks for two support points per
//! iteration).

use std::sync::atomic::{AtomicU32, Ordering};

use parry3d_f64::math::Vector;
use parry3d_f64::shape::SupportMap;

/// A hull's vertices and their neighbours (compressed rows), for [`SupportMap`].
#[derive(Debug)]
pub(crate) struct HullSupport {
    points: Vec<Vector>,
    /// `neighbors[offsets[i]..offsets[i + 1]]` are the vertices sharing an edge with vertex `i`.
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
    /// Where the next climb starts: the last support point found. Threads sharing the hull may
    /// overwrite each other's, which costs steps, never exactness.
    hint: AtomicU32,
}

impl Clone for HullSupport {
    fn clone(&self) -> Self {
        HullSupport {
            points: self.points.clone(),
            offsets: self.offsets.clone(),
            neighbors: self.neighbors.clone(),
            hint: AtomicU32::new(self.hint.load(Ordering::Relaxed)),
        }
    }
}

impl HullSupport {
    /// The support of the hull of `points` whose surface is `triangles`.
    pub(crate) fn new(points: &[Vector], triangles: &[[u32; 3]]) -> Self {
        let n = points.len();
        let mut edges: Vec<(u32, u32)> = triangles
            .iter()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .flat_map(|(a, b)| [(a, b), (b, a)])
            .collect();
        edges.sort_unstable();
        edges.dedup();
        let mut offsets = vec![0u32; n + 1];
        for &(a, _) in &edges {
            offsets[a as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let neighbors = edges.iter().map(|&(_, b)| b).collect();
        HullSupport {
            points: points.to_vec(),
            offsets,
            neighbors,
            hint: AtomicU32::new(0),
        }
    }
}

impl SupportMap for HullSupport {
    #[inline]
    fn local_support_point(&self, dir: Vector) -> Vector {
        let mut best = (self.hint.load(Ordering::Relaxed) as usize).min(self.points.len() - 1);
        let mut best_dot = self.points[best].dot(dir);
        loop {
            let mut improved = false;
            let (start, end) = (self.offsets[best] as usize, self.offsets[best + 1] as usize);
            for &k in &self.neighbors[start..end] {
                let dot = self.points[k as usize].dot(dir);
                if dot > best_dot {
                    best_dot = dot;
                    best = k as usize;
                    improved = true;
                }
            }
            if !improved {
                self.hint.store(best as u32, Ordering::Relaxed);
                return self.points[best];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn hill_climbing_finds_the_same_support_as_a_scan() {
        let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
        for _ in 0..20 {
            let cloud: Vec<Vector> = (0..200)
                .map(|_| {
                    Vector::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-0.3..0.3),
                        rng.random_range(-2.0..2.0),
                    )
                })
                .collect();
            let (points, triangles) = parry3d_f64::transformation::try_convex_hull(&cloud).unwrap();
            let support = HullSupport::new(&points, &triangles);
            for _ in 0..500 {
                let dir = Vector::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                let scan = points
                    .iter()
                    .map(|p| p.dot(dir))
                    .fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(support.local_support_point(dir).dot(dir), scan);
            }
        }
    }
}
