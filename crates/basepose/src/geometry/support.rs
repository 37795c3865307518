//! The support function of a convex hull by hill climbing on its vertex graph: from the support
//! point of the direction's cell on a cube map (computed once per hull) to a neighbour further
//! along the direction while there is one. On a convex polytope a vertex no neighbour improves
//! on is the support point, so the answer is exact whatever the start; it visits a few vertices
//! where a scan visits them all (GJK asks for two support points per iteration).
//!
//! The start depends on the direction alone, never on earlier calls: where several vertices are
//! equally far along a direction (a face or an edge facing it), which one is returned, and so
//! the bits of every GJK answer, must not depend on what the hull was asked before, nor on which
//! thread asked it.

use parry3d_f64::math::Vector;
use parry3d_f64::shape::SupportMap;

/// A hull's vertices and their neighbours (compressed rows), for [`SupportMap`].
#[derive(Clone, Debug)]
pub(crate) struct HullSupport {
    points: Vec<Vector>,
    /// `neighbors[offsets[i]..offsets[i + 1]]` are the vertices sharing an edge with vertex `i`.
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
    /// The support point of the centre direction of each of the cube map's cells
    /// ([`cell`]).
    cells: Vec<u32>,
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
        let mut support = HullSupport {
            points: points.to_vec(),
            offsets,
            neighbors,
            cells: Vec::new(),
        };
        let mut start = 0;
        support.cells = (0..CELLS as u32 * CELLS as u32 * 6)
            .map(|c| {
                start = support.climb(start, cell_centre(c));
                start as u32
            })
            .collect();
        support
    }

    /// The support point along `dir` by hill climbing from vertex `start`.
    #[inline]
    fn climb(&self, start: usize, dir: Vector) -> usize {
        let mut best = start;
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
                return best;
            }
        }
    }
}

/// Cells per edge of each of the cube map's 6 faces.
const CELLS: usize = 8;

/// The cube map's cell of a direction: the face of its largest component (by axis and sign),
/// then the other two components over it, each cut into [`CELLS`] intervals.
#[inline]
fn cell(dir: Vector) -> usize {
    let a = dir.abs();
    let (axis, major, u, v) = if a.x >= a.y && a.x >= a.z {
        (0, dir.x, dir.y, dir.z)
    } else if a.y >= a.z {
        (1, dir.y, dir.z, dir.x)
    } else {
        (2, dir.z, dir.x, dir.y)
    };
    let face = 2 * axis + usize::from(major < 0.0);
    let scale = 0.5 * CELLS as f64 / major.abs();
    // `as` saturates (NaN to 0), and the clamp keeps the boundary of the face in its last cell.
    let index = |w: f64| ((w * scale + 0.5 * CELLS as f64) as usize).min(CELLS - 1);
    (face * CELLS + index(u)) * CELLS + index(v)
}

/// The centre direction of cell `c` (the inverse of [`cell`] at the cell's middle).
fn cell_centre(c: u32) -> Vector {
    let c = c as usize;
    let (face, u, v) = (c / (CELLS * CELLS), (c / CELLS) % CELLS, c % CELLS);
    let at = |i: usize| (i as f64 + 0.5) * 2.0 / CELLS as f64 - 1.0;
    let major = if face % 2 == 0 { 1.0 } else { -1.0 };
    let (u, v) = (at(u), at(v));
    match face / 2 {
        0 => Vector::new(major, u, v),
        1 => Vector::new(v, major, u),
        _ => Vector::new(u, v, major),
    }
}

impl SupportMap for HullSupport {
    #[inline]
    fn local_support_point(&self, dir: Vector) -> Vector {
        self.points[self.climb(self.cells[cell(dir)] as usize, dir)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn every_direction_falls_in_the_cell_whose_centre_maps_back_to_it() {
        for c in 0..(6 * CELLS * CELLS) as u32 {
            let centre = cell_centre(c);
            assert_eq!(cell(centre), c as usize);
            assert_eq!(cell(centre * 7.5), c as usize);
        }
        let mut rng = rand::rngs::SmallRng::seed_from_u64(4);
        for _ in 0..10_000 {
            let dir = Vector::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let c = cell(dir);
            assert!(c < 6 * CELLS * CELLS);
            // The direction and its cell's centre lie on the same face, within half a cell.
            let (d, centre) = (dir / dir.abs().max_element(), cell_centre(c as u32));
            assert!(
                (d - centre).abs().max_element() <= 1.0 / CELLS as f64 + 1e-12,
                "{dir:?} in cell {c}"
            );
        }
        assert!(cell(Vector::ZERO) < 6 * CELLS * CELLS);
        assert!(cell(Vector::splat(f64::NAN)) < 6 * CELLS * CELLS);
    }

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
