//! Concave meshes as unions of convex pieces that cover them (never smaller than the mesh).
//!
//! A mesh obstacle is its convex hull unless asked otherwise ([`Concave`]); a cupboard or a shelf
//! unit as one mesh then becomes a block that swallows its compartments. [`decompose`] splits a
//! mesh into convex pieces instead, each of which becomes one [`Part`](crate::Part) of the
//! obstacle:
//!
//! 1. parry's V-HACD voxelises the mesh (`resolution` voxels along its longest side, the inside
//!    of a closed mesh filled) and cuts the voxels into nearly convex parts;
//! 2. each piece is the convex hull of the mesh's triangles clipped to its part's surface voxels
//!    (parry's "exact" hulls: points of the mesh itself, not of voxels) and of the corners of its
//!    part's inside voxels (whole voxels inside a closed mesh), so that the solid between two
//!    walls of a part is filled;
//! 3. coverage is checked, not assumed: a triangle whose three corners lie in one piece is
//!    covered (the piece is convex); any other is sampled on a grid finer than half a voxel, and
//!    a triangle with a sample outside every piece gets a piece of its own, the triangle thickened
//!    by [`PATCH_HALF_THICKNESS`] of the mesh's diagonal to either side.
//!
//! So every triangle of the mesh lies in the union of the pieces (to the sampling), and a point of
//! a closed mesh's solid farther than a voxel's diagonal from its surface lies in an inside voxel,
//! hence in a piece: the distance of a shape to the pieces is never larger than its distance to
//! the mesh, and a shape deep in a wall penetrates. The pieces may reach beyond the mesh where a
//! V-HACD part is not quite convex (the test suite measures by how much against coal's exact
//! mesh distance).
//!
//! Why V-HACD with exact hulls rather than a triangle BVH: every query of the solver is a
//! GJK/EPA between convex parts with analytic gradients, and a piece is one more such part; a
//! BVH over triangles gives exact distances but no inside (a robot link wholly inside a wall
//! would be 'free') and a different query path.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use nalgebra::{Point3, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::transformation::vhacd::{VHACDParameters, VHACD};

use super::hull::ConvexHull;
use super::mesh::TriangleMesh;
use crate::error::{Error, Result};

/// Whether a mesh obstacle keeps its concavity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Concave {
    /// Decomposed when the mesh is closed and its hull's volume exceeds its own by more than
    /// [`CONCAVE_AUTO_RATIO`]; its hull otherwise.
    #[default]
    Auto,
    /// Always decomposed ([`decompose`]).
    Always,
    /// Always its convex hull.
    Never,
}

impl Concave {
    /// `auto`, `true` or `false`, as scene files and Python write it.
    pub fn as_str(self) -> &'static str {
        match self {
            Concave::Auto => "auto",
            Concave::Always => "true",
            Concave::Never => "false",
        }
    }
}

/// [`Concave::Auto`] decomposes a closed mesh whose hull encloses more than this many times its
/// volume (the tests' cabinet of 4 cm walls: 3.5; the closed meshes of the PR2's links: 1.0 to 7.4).
pub const CONCAVE_AUTO_RATIO: f64 = 2.0;

/// The voxels along the longest side of a mesh's bounding box that V-HACD uses.
pub const DECOMPOSITION_RESOLUTION: u32 = 64;

/// The most pieces a decomposition may have (the V-HACD parts and the triangles' own pieces):
/// a mesh that needs more is refused by name ([`Error::DegenerateMesh`]), so that a crafted mesh
/// cannot make every collision query of a solve slow.
pub const MAX_PIECES: usize = 256;

/// The most triangles a mesh to decompose may have (V-HACD's time and the coverage check grow
/// with them); a larger mesh is refused by name.
pub const MAX_DECOMPOSED_TRIANGLES: usize = 200_000;

/// The half thickness, as a fraction of the mesh's bounding-box diagonal, of the piece a triangle
/// that no V-HACD piece covers gets.
pub const PATCH_HALF_THICKNESS: f64 = 1e-4;

/// The least half thickness of a triangle's own piece, as a fraction of its longest edge.
pub const PATCH_EDGE_FRACTION: f64 = 1e-3;

/// The most sample points the coverage check may take over all triangles (each triangle's grid at
/// half a voxel's spacing, 1 to 64 steps along its edges, counted whether or not one piece holds
/// its corners): a mesh that needs more is refused by name before V-HACD runs, so that the check
/// and V-HACD's map of triangles to voxels stay within seconds.
pub const MAX_COVERAGE_SAMPLES: u64 = 4_000_000;

/// How far outside a piece (m) a point may be and still count as in it.
const INSIDE_TOLERANCE: f64 = 1e-9;

/// A mesh as convex pieces that cover it.
#[derive(Debug)]
pub struct Decomposition {
    /// The pieces, in the mesh's frame (each a hull whose source and scale are the mesh's).
    pub pieces: Vec<Arc<ConvexHull>>,
    /// How many of them are single triangles the V-HACD pieces left uncovered.
    pub patches: usize,
    /// The mesh's enclosed volume (m³; of its triangles' signed volumes, 0 unless closed).
    pub mesh_volume: f64,
    /// Its convex hull's volume.
    pub hull_volume: f64,
    /// Whether the mesh is closed (every edge shared by two triangles).
    pub closed: bool,
}

/// Whether every edge of the mesh (its vertices welded by position) is shared by exactly two
/// triangles, and the volume it encloses (the absolute sum of its triangles' signed volumes).
pub fn closed_volume(mesh: &TriangleMesh) -> (bool, f64) {
    let v = mesh.vertices();
    let mut ids: HashMap<[u64; 3], u32> = HashMap::new();
    let welded: Vec<u32> = v
        .iter()
        .map(|p| {
            let key = p.coords.map(|c| (c + 0.0).to_bits()).into();
            let next = ids.len() as u32;
            *ids.entry(key).or_insert(next)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    let mut volume = 0.0;
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|i| v[i as usize].coords);
        volume += a.dot(&b.cross(&c)) / 6.0;
        let w = t.map(|i| welded[i as usize]);
        for k in 0..3 {
            let (i, j) = (w[k], w[(k + 1) % 3]);
            *edges.entry((i.min(j), i.max(j))).or_insert(0) += 1;
        }
    }
    let closed = !edges.is_empty() && edges.values().all(|&n| n == 2);
    (closed, volume.abs())
}

/// Decomposes a mesh into convex pieces that cover it (see the module docs).
///
/// # Errors
/// [`Error::DegenerateMesh`] naming the mesh when it has more than [`MAX_DECOMPOSED_TRIANGLES`]
/// triangles, needs more than [`MAX_PIECES`] pieces or [`MAX_COVERAGE_SAMPLES`] to check, or no
/// piece can be built.
pub fn decompose(mesh: &TriangleMesh, resolution: u32) -> Result<Decomposition> {
    let source = mesh.source();
    let refuse = |message: String| Error::DegenerateMesh {
        path: source.to_path_buf(),
        message,
    };
    let triangles = mesh.triangles();
    if triangles.len() > MAX_DECOMPOSED_TRIANGLES {
        return Err(refuse(format!(
            "{} triangles are more than the {MAX_DECOMPOSED_TRIANGLES} a concave mesh may have",
            triangles.len()
        )));
    }
    let hull = ConvexHull::from_mesh(mesh)?;
    let (closed, mesh_volume) = closed_volume(mesh);
    let points: Vec<Vector> = mesh
        .vertices()
        .iter()
        .map(|p| Vector::new(p.x, p.y, p.z))
        .collect();
    let params = VHACDParameters {
        resolution,
        max_convex_hulls: MAX_PIECES as u32,
        ..VHACDParameters::default()
    };
    // The voxels' side, as V-HACD takes it (the longest side of the box over the resolution):
    // the coverage check samples at half of it. Its samples bound the voxels the triangles cross
    // too, so the budget is checked before V-HACD maps triangles to voxels.
    let diagonal = mesh.bounds().extents().norm();
    let spacing = mesh.bounds().extents().max() / resolution.max(1) as f64 / 2.0;
    let grids: u64 = (0..triangles.len())
        .map(|t| {
            let n = grid_size(&corners(mesh, t), spacing) as u64;
            (n + 1) * (n + 2) / 2
        })
        .sum();
    if grids > MAX_COVERAGE_SAMPLES {
        return Err(refuse(format!(
            "checking that its pieces cover it takes {grids} sample points, more than {MAX_COVERAGE_SAMPLES}"
        )));
    }
    let vhacd = VHACD::decompose(&params, &points, triangles, true);
    let exact = vhacd.compute_exact_convex_hulls(&points, triangles);
    let mut pieces: Vec<ConvexHull> = Vec::new();
    for (part, (surface, _)) in vhacd.voxel_parts().iter().zip(&exact) {
        let mut cloud: Vec<Point3<f64>> = surface.iter().map(|p| Point3::new(p.x, p.y, p.z)).collect();
        cloud.extend(inside_corners(part));
        if let Ok(piece) = ConvexHull::from_points(&cloud, source, mesh.scale()) {
            pieces.push(piece);
        }
    }
    let covered = Coverage::new(&pieces);
    let uncovered: Vec<usize> = (0..triangles.len())
        .filter(|&t| !covered.covers(&corners(mesh, t), spacing))
        .collect();
    if pieces.len() + uncovered.len() > MAX_PIECES {
        return Err(refuse(format!(
            "its decomposition needs {} convex pieces ({} for triangles V-HACD left uncovered), more than {MAX_PIECES}",
            pieces.len() + uncovered.len(),
            uncovered.len()
        )));
    }
    let patches = uncovered.len();
    for t in uncovered {
        pieces.push(patch(mesh, t, PATCH_HALF_THICKNESS * diagonal)?);
    }
    if pieces.is_empty() {
        return Err(refuse("V-HACD made no convex piece of it".to_string()));
    }
    Ok(Decomposition {
        pieces: pieces.into_iter().map(Arc::new).collect(),
        patches,
        mesh_volume,
        hull_volume: hull.volume(),
        closed,
    })
}

/// The corners of a V-HACD part's inside voxels, only those at the ends of each row along x (the
/// others cannot be vertices of their hull).
fn inside_corners(part: &parry3d_f64::transformation::voxelization::VoxelSet) -> Vec<Point3<f64>> {
    let mut rows: BTreeMap<(i64, i64), (i64, i64)> = BTreeMap::new();
    for v in part.voxels().iter().filter(|v| !v.is_on_surface) {
        let c = v.coords;
        let row = rows.entry((c.y, c.z)).or_insert((c.x, c.x));
        row.0 = row.0.min(c.x);
        row.1 = row.1.max(c.x);
    }
    let h = part.scale / 2.0;
    let centre = |x: i64, y: i64, z: i64| {
        let p = part.origin + Vector::new(x as f64, y as f64, z as f64) * part.scale;
        Point3::new(p.x, p.y, p.z)
    };
    let mut out = Vec::with_capacity(rows.len() * 16);
    for (&(y, z), &(x0, x1)) in &rows {
        for (x, sx) in [(x0, -h), (x1, h)] {
            let c = centre(x, y, z);
            for sy in [-h, h] {
                for sz in [-h, h] {
                    out.push(c + Vector3::new(sx, sy, sz));
                }
            }
        }
    }
    out
}

fn corners(mesh: &TriangleMesh, t: usize) -> [Point3<f64>; 3] {
    mesh.triangles()[t].map(|i| mesh.vertices()[i as usize])
}

/// Triangle `t` thickened to either side of its plane by `half`, or by [`PATCH_EDGE_FRACTION`]
/// of its longest edge where that is more (parry's hull takes a slab thinner than about 3e-4 of its
/// width for flat); a triangle too small to have a normal becomes boxes around its corners.
fn patch(mesh: &TriangleMesh, t: usize, half: f64) -> Result<ConvexHull> {
    let [a, b, c] = corners(mesh, t);
    let longest = [(b - a).norm(), (c - b).norm(), (a - c).norm()]
        .into_iter()
        .fold(0.0, f64::max);
    let half = half.max(PATCH_EDGE_FRACTION * longest);
    let offsets: Vec<Vector3<f64>> = match (b - a).cross(&(c - a)).try_normalize(0.0) {
        Some(n) => vec![n * half, -n * half],
        None => (0..8)
            .map(|i| {
                Vector3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64) * 2.0 * half
                    - Vector3::repeat(half)
            })
            .collect(),
    };
    let points: Vec<Point3<f64>> = [a, b, c]
        .iter()
        .flat_map(|p| offsets.iter().map(move |o| p + o))
        .collect();
    let hull = ConvexHull::from_points(&points, mesh.source(), mesh.scale())?;
    if hull.vertices().len() < 4 || hull.volume() <= 0.0 {
        return Err(Error::DegenerateMesh {
            path: mesh.source().to_path_buf(),
            message: format!("the piece made of its triangle {t} is flat"),
        });
    }
    Ok(hull)
}

/// The pieces with their boxes, to ask which contain a point.
struct Coverage<'a> {
    pieces: Vec<(&'a ConvexHull, Point3<f64>, Point3<f64>)>,
}

impl<'a> Coverage<'a> {
    fn new(pieces: &'a [ConvexHull]) -> Self {
        let boxed = pieces
            .iter()
            .map(|p| {
                let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
                let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
                for v in p.vertices() {
                    lo = lo.inf(v);
                    hi = hi.sup(v);
                }
                let t = Vector3::repeat(INSIDE_TOLERANCE);
                (p, lo - t, hi + t)
            })
            .collect();
        Coverage { pieces: boxed }
    }

    fn holding<'b>(&'b self, p: &'b Point3<f64>) -> impl Iterator<Item = &'a ConvexHull> + 'b {
        self.pieces
            .iter()
            .filter(move |(_, lo, hi)| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]))
            .filter(move |(hull, _, _)| hull.plane_distance(p) <= INSIDE_TOLERANCE)
            .map(|(hull, _, _)| *hull)
    }

    /// Whether one piece holds all three corners (then all the triangle), or else every point of
    /// a grid over the triangle of at most `spacing` between neighbours lies in some piece.
    fn covers(&self, t: &[Point3<f64>; 3], spacing: f64) -> bool {
        if self.holding(&t[0]).any(|h| {
            h.plane_distance(&t[1]) <= INSIDE_TOLERANCE && h.plane_distance(&t[2]) <= INSIDE_TOLERANCE
        }) {
            return true;
        }
        let n = grid_size(t, spacing);
        for i in 0..=n {
            for j in 0..=n - i {
                let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                let p = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
                if self.holding(&p).next().is_none() {
                    return false;
                }
            }
        }
        true
    }
}

/// The grid [`Coverage::covers`] samples a triangle on: `n` steps along two of its edges, at most
/// `spacing` apart along the longest (1 to 64).
fn grid_size(t: &[Point3<f64>; 3], spacing: f64) -> usize {
    let longest = [(0, 1), (1, 2), (2, 0)]
        .iter()
        .map(|&(i, j)| (t[i] - t[j]).norm())
        .fold(0.0, f64::max);
    ((longest / spacing).ceil() as usize).clamp(1, 64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// The closed, outward-wound surface of the cells of a grid (`planes` per axis) that `solid`
    /// holds: each face between a solid cell and an empty one, as two triangles.
    fn cells_mesh(planes: [&[f64]; 3], solid: impl Fn([usize; 3]) -> bool) -> TriangleMesh {
        let inside = |c: [i64; 3]| {
            (0..3).all(|k| c[k] >= 0 && (c[k] as usize) < planes[k].len() - 1) && solid(c.map(|v| v as usize))
        };
        let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
        let n = planes.map(|p| p.len() as i64 - 1);
        for x in 0..n[0] {
            for y in 0..n[1] {
                for z in 0..n[2] {
                    let cell = [x, y, z];
                    if !inside(cell) {
                        continue;
                    }
                    for axis in 0..3 {
                        for side in [0i64, 1] {
                            let mut next = cell;
                            next[axis] += 2 * side - 1;
                            if inside(next) {
                                continue;
                            }
                            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                            let mut quad: Vec<Point3<f64>> = [(0, 0), (1, 0), (1, 1), (0, 1)]
                                .iter()
                                .map(|&(du, dv)| {
                                    let mut p = [0.0; 3];
                                    p[axis] = planes[axis][(cell[axis] + side) as usize];
                                    p[u] = planes[u][(cell[u] + du) as usize];
                                    p[v] = planes[v][(cell[v] + dv) as usize];
                                    Point3::from(p)
                                })
                                .collect();
                            if side == 0 {
                                quad.reverse();
                            }
                            let base = vertices.len() as u32;
                            vertices.extend(quad);
                            triangles.push([base, base + 1, base + 2]);
                            triangles.push([base, base + 2, base + 3]);
                        }
                    }
                }
            }
        }
        TriangleMesh::new(vertices, triangles, [1.0; 3], Path::new("cells")).unwrap()
    }

    #[test]
    fn an_l_shaped_solid_is_covered_and_keeps_its_notch_free() {
        // An L: 1 m x 1 m x 0.2 m with the 0.8 m x 0.8 m corner at high x and y cut away.
        let mesh = cells_mesh([&[0.0, 0.2, 1.0], &[0.0, 0.2, 1.0], &[0.0, 0.2]], |c| {
            c[0] == 0 || c[1] == 0
        });
        let (closed, volume) = closed_volume(&mesh);
        assert!(closed && (volume - 0.072).abs() < 1e-12, "{closed} {volume}");
        let d = decompose(&mesh, DECOMPOSITION_RESOLUTION).unwrap();
        assert!(d.pieces.len() >= 2 && (d.hull_volume - 0.2 * (1.0 - 0.32)).abs() < 1e-9);
        let inside = |p: &Point3<f64>| d.pieces.iter().any(|h| h.plane_distance(p) <= 1e-9);
        for t in mesh.triangles() {
            let [a, b, c] = t.map(|i| mesh.vertices()[i as usize]);
            for (u, v) in [
                (0.0, 0.0),
                (1.0, 0.0),
                (0.0, 1.0),
                (0.3, 0.3),
                (0.5, 0.5),
                (0.1, 0.8),
            ] {
                let p = a + (b - a) * u + (c - a) * v;
                assert!(inside(&p), "{p:?} of the surface is outside every piece");
            }
        }
        assert!(inside(&Point3::new(0.1, 0.5, 0.1)) && inside(&Point3::new(0.5, 0.1, 0.1)));
        assert!(!inside(&Point3::new(0.6, 0.6, 0.1)), "the notch is free");
        // The same bits again.
        let again = decompose(&mesh, DECOMPOSITION_RESOLUTION).unwrap();
        let bits = |d: &Decomposition| -> Vec<u64> {
            d.pieces
                .iter()
                .flat_map(|h| {
                    h.vertices()
                        .iter()
                        .flat_map(|p| p.coords.map(f64::to_bits).data.0[0])
                })
                .collect()
        };
        assert_eq!(bits(&d), bits(&again));
    }

    #[test]
    fn an_open_mesh_is_not_closed() {
        let mesh = TriangleMesh::new(
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(0.0, 0.0, 1.0),
            ],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2]],
            [1.0; 3],
            Path::new("open"),
        )
        .unwrap();
        assert!(!closed_volume(&mesh).0);
    }
}
