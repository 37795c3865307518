//! Convex hulls of meshes, computed with parry once per file content and scale.
//!
//! A hull is never smaller than its mesh: every vertex of the mesh lies inside or on it (the
//! integration tests check this for every real mesh to 1e-9 m). It may be much larger than the
//! mesh where the mesh is concave (an L-shaped part becomes a wedge).

use std::collections::{BTreeMap, HashMap};
use std::hash::{BuildHasher, Hasher, RandomState};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

use nalgebra::{Matrix3, Point3, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::shape::{ConvexPolyhedron, SharedShape};

use super::mesh::{affine_extent, check_scale, MeshFormat, TriangleMesh};
use crate::error::{Error, Result};

/// The convex hull of a mesh, with the file and scale it came from.
///
/// ```no_run
/// let hull = basepose::convex_hull("meshes/forearm.stl", [1.0; 3])?;
/// assert!(hull.plane_distance(&hull.vertices()[0]) <= 1e-12);
/// println!("{} vertices, {:.4} m³", hull.vertices().len(), hull.volume());
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone)]
pub struct ConvexHull {
    source: PathBuf,
    scale: [f64; 3],
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
    /// Outward unit normal and offset of each hull triangle's plane: `n · p = d` on it.
    planes: Vec<(Vector3<f64>, f64)>,
    shape: SharedShape,
}

impl std::fmt::Debug for ConvexHull {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConvexHull")
            .field("source", &self.source)
            .field("scale", &self.scale)
            .field("vertices", &self.vertices.len())
            .field("triangles", &self.triangles.len())
            .finish()
    }
}

impl PartialEq for ConvexHull {
    fn eq(&self, other: &Self) -> bool {
        self.source == other.source && self.scale == other.scale && self.vertices == other.vertices
    }
}

impl ConvexHull {
    /// The convex hull of the vertices the mesh's triangles use.
    ///
    /// # Errors
    /// [`Error::DegenerateMesh`] when the vertices span no volume or parry cannot build a hull of
    /// them.
    pub fn from_mesh(mesh: &TriangleMesh) -> Result<Self> {
        Self::from_points(&mesh.used_vertices(), mesh.source(), mesh.scale())
    }

    /// The convex hull of points; `source` and `scale` are recorded for messages. It has at most
    /// [`MAX_HULL_POINTS`] vertices, and takes time linear in the number of points when there are
    /// more than that (see there).
    ///
    /// # Errors
    /// [`Error::DegenerateMesh`] when the points are not finite, span no volume, or parry cannot
    /// build a hull of them.
    pub fn from_points(points: &[Point3<f64>], source: &Path, scale: [f64; 3]) -> Result<Self> {
        let degenerate = |message: String| Error::DegenerateMesh {
            path: source.to_path_buf(),
            message,
        };
        check_finite(points, source)?;
        affine_extent(points).map_err(degenerate)?;
        // Exact duplicates (shared corners) only slow the hull down.
        let mut seen = std::collections::HashSet::with_capacity(points.len());
        let unique: Vec<Point3<f64>> = points
            .iter()
            .filter(|p| seen.insert(p.coords.map(|c| (c + 0.0).to_bits())))
            .copied()
            .collect();
        drop(seen);
        let built = if unique.len() <= MAX_HULL_POINTS {
            parry_hull(&unique)
        } else {
            bounded_hull(&unique)
        };
        let (vertices, triangles) = built.ok_or_else(|| {
            degenerate(format!(
                "parry could not build a convex polyhedron of its {} distinct vertices",
                unique.len()
            ))
        })?;
        // The one way a hull is made, so that one rebuilt from its parts is this one to the bit.
        Self::from_parts(vertices, triangles, source, scale)
    }

    /// A hull from its vertices and surface triangles as [`ConvexHull::vertices`] and
    /// [`ConvexHull::triangles`] gave them, as they are (not hulled again): the same hull, to the
    /// bit, as the one they came from (for a robot rebuilt from a pickle, elsewhere or later,
    /// without its mesh files).
    ///
    /// # Errors
    /// [`Error::DegenerateMesh`] when a vertex is not finite, a triangle indexes past the
    /// vertices, or parry cannot make a convex polyhedron of them.
    pub fn from_parts(
        vertices: Vec<Point3<f64>>,
        triangles: Vec<[u32; 3]>,
        source: &Path,
        scale: [f64; 3],
    ) -> Result<Self> {
        let degenerate = |message: String| Error::DegenerateMesh {
            path: source.to_path_buf(),
            message,
        };
        check_finite(&vertices, source)?;
        if let Some(t) = triangles
            .iter()
            .find(|t| t.iter().any(|&i| i as usize >= vertices.len()))
        {
            return Err(degenerate(format!(
                "triangle {t:?} indexes past its {} vertices",
                vertices.len()
            )));
        }
        let polyhedron = polyhedron(&vertices, &triangles).ok_or_else(|| {
            degenerate(format!(
                "parry could not make a convex polyhedron of its {} vertices and {} triangles",
                vertices.len(),
                triangles.len()
            ))
        })?;
        let planes = planes(&vertices, &triangles);
        Ok(ConvexHull {
            source: source.to_path_buf(),
            scale,
            vertices,
            triangles,
            planes,
            shape: SharedShape::new(polyhedron),
        })
    }

    /// The mesh file (or label) the hull was made from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The scale the mesh was read with.
    pub fn scale(&self) -> [f64; 3] {
        self.scale
    }

    /// The hull's vertices: a subset of the mesh's, unless the mesh has more than
    /// [`MAX_HULL_POINTS`] distinct vertices and more than that many lie outside the hull of its
    /// support points in 1,024 directions (then they are that hull's, scaled about their centroid
    /// to enclose every vertex of the mesh: see [`MAX_HULL_POINTS`]).
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// The hull's surface as triangles (indices into [`ConvexHull::vertices`]).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The largest signed distance of `point` from the planes of the hull's faces: at most 0
    /// inside or on the hull, positive outside (where it is a lower bound on the distance to
    /// the hull, exact when the nearest hull point lies inside a face).
    pub fn plane_distance(&self, point: &Point3<f64>) -> f64 {
        self.planes
            .iter()
            .map(|(n, d)| n.dot(&point.coords) - d)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The enclosed volume in m³.
    pub fn volume(&self) -> f64 {
        let centre = self.centre();
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize] - centre);
                a.dot(&b.cross(&c)).abs() / 6.0
            })
            .sum()
    }

    /// The parry shape (a `ConvexPolyhedron`).
    pub fn parry_shape(&self) -> &SharedShape {
        &self.shape
    }

    /// An estimate of the heap bytes the hull holds, from its element counts: its vertices,
    /// triangles and planes, and parry's polyhedron of them (points, faces, edges, adjacency).
    pub(crate) fn memory_bytes(&self) -> usize {
        let (v, t) = (self.vertices.len(), self.triangles.len());
        let own = v * std::mem::size_of::<Point3<f64>>()
            + t * (std::mem::size_of::<[u32; 3]>() + std::mem::size_of::<(Vector3<f64>, f64)>());
        // parry: 32 bytes per vertex; per triangle at most one face (32 bytes), 1.5 edges
        // (48 bytes each) and 6 adjacency entries (4 bytes each).
        let polyhedron = 32 * v + (32 + 72 + 24) * t;
        std::mem::size_of::<Self>() + self.source.as_os_str().len() + own + polyhedron
    }

    fn centre(&self) -> Point3<f64> {
        let sum: Vector3<f64> = self.vertices.iter().map(|v| v.coords).sum();
        Point3::from(sum / self.vertices.len().max(1) as f64)
    }
}

/// [`Error::DegenerateMesh`] naming the first point that is not finite, if any.
fn check_finite(points: &[Point3<f64>], source: &Path) -> Result<()> {
    match points.iter().find(|p| !p.iter().all(|c| c.is_finite())) {
        Some(p) => Err(Error::DegenerateMesh {
            path: source.to_path_buf(),
            message: format!("vertex {:?} is not finite", p.coords.as_slice()),
        }),
        None => Ok(()),
    }
}

/// The outward planes of the triangles of a convex surface (outward: away from its centroid).
fn planes(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Vec<(Vector3<f64>, f64)> {
    let sum: Vector3<f64> = vertices.iter().map(|v| v.coords).sum();
    let centre = sum / vertices.len().max(1) as f64;
    triangles
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize].coords);
            let normal = (b - a).cross(&(c - a)).try_normalize(0.0)?;
            let normal = if normal.dot(&(centre - a)) > 0.0 {
                -normal
            } else {
                normal
            };
            Some((normal, normal.dot(&a)))
        })
        .collect()
}

/// The most distinct points a hull is built of exactly, by parry's quickhull. Its time and memory
/// grow with the square of the points that lie on one face, and it cannot be interrupted: a cone
/// of 2,048 vertices on its base circle takes 0.5 s and 300 MB, one of 10,000 took 22 to 35 s and
/// 7 GB, 600,000 points on a sphere 61 s.
///
/// A mesh of more distinct vertices is hulled from at most this many of them, in time linear in
/// their number (0.1 s for that cone, 1.8 s for those 600,000 points). Its support points in 1,024
/// fixed directions (the axes, and directions spread evenly in the frame of its principal axes
/// scaled to its extents, so that a long or flat part is sampled as evenly as a ball) are hulled
/// first, and the vertices strictly inside that hull are dropped: they cannot be vertices of the
/// mesh's hull. If at most `MAX_HULL_POINTS` remain, their hull is the exact hull of the mesh (as
/// for every real robot mesh tried: AMIGO's largest has 11,042 distinct vertices, 329 on its
/// hull). Otherwise the support points' hull is scaled about its vertices' centroid `c` by the
/// smallest factor that puts every vertex `p` inside it, the largest gauge
/// `n · (p - c) / (d - n · c)` over its face planes `n · x = d`. The result is convex, never
/// smaller than the mesh, has at most 1,024 vertices, and lies within `(factor - 1) r` of the exact
/// hull (`r` the farthest hull vertex from `c`). Measured: a factor of 1.0034 to 1.0038 for points
/// spread over a sphere or a 10:2:1 ellipsoid (volume 0.4 to 0.6 % above the exact hull's), 1.0004
/// for a cylinder of 10,000 vertices (0.1 %), 1.00002 for the cone (0.004 %).
pub const MAX_HULL_POINTS: usize = 2048;

/// How many directions a mesh of more than [`MAX_HULL_POINTS`] distinct vertices is sampled in
/// (see `hull_directions`).
const HULL_DIRECTIONS: usize = 1024;

/// A convex surface: vertices, and triangles indexing them.
type Surface = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// parry's hull of distinct points, or `None` where parry fails. parry asserts on some
/// numerically degenerate inputs; a panic there is caught instead of unwinding through the caller.
fn parry_hull(points: &[Point3<f64>]) -> Option<Surface> {
    let input: Vec<Vector> = points.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
    let hull = std::panic::catch_unwind(|| parry3d_f64::transformation::try_convex_hull(&input).ok());
    let (vertices, triangles) = hull.ok().flatten()?;
    Some((
        vertices.iter().map(|v| Point3::new(v.x, v.y, v.z)).collect(),
        triangles,
    ))
}

/// parry's polyhedron of a convex surface, or `None` where parry refuses it (or panics).
fn polyhedron(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Option<ConvexPolyhedron> {
    let points: Vec<Vector> = vertices.iter().map(|v| Vector::new(v.x, v.y, v.z)).collect();
    std::panic::catch_unwind(|| ConvexPolyhedron::from_convex_mesh(points, triangles))
        .ok()
        .flatten()
}

/// The directions a point set is sampled in: the six axis directions (so that the sample's bounding
/// box is the points'), then the six principal axis directions and a Fibonacci sphere (evenly
/// spread unit vectors) of the rest in the frame where the points' extents along their principal
/// axes are all 1 (so that an elongated or flat part is sampled as evenly as a ball).
fn hull_directions(points: &[Point3<f64>]) -> Vec<Vector3<f64>> {
    let n = points.len() as f64;
    let mean = points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n;
    let covariance = points
        .iter()
        .map(|p| (p.coords - mean) * (p.coords - mean).transpose())
        .sum::<Matrix3<f64>>()
        / n;
    let axes = covariance.symmetric_eigen().eigenvectors;
    let extents = Vector3::from_fn(|i, _| {
        let axis = axes.column(i);
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let t = axis.dot(&(p.coords - mean));
                (lo.min(t), hi.max(t))
            });
        hi - lo
    });
    let largest = extents.max();
    // Directions in the unit frame are normals there; back in the points' frame they are
    // `axes * diag(1 / extents) * u`.
    let to_points = axes * Matrix3::from_diagonal(&extents.map(|e| 1.0 / e.max(1e-9 * largest)));
    let signed_axes = [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
        -Vector3::z(),
    ];
    let mut unit = signed_axes.to_vec();
    let count = HULL_DIRECTIONS - 2 * unit.len();
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    unit.extend((0..count).map(|i| {
        let z = 1.0 - (2 * i + 1) as f64 / count as f64;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let (sin, cos) = (golden * i as f64).sin_cos();
        Vector3::new(r * cos, r * sin, z)
    }));
    signed_axes
        .into_iter()
        .chain(unit.iter().map(|u| to_points * u))
        .collect()
}

/// The hull of more than [`MAX_HULL_POINTS`] distinct points, made of at most that many (see
/// there): exact when few points lie outside the hull of the support points, else that hull
/// scaled about its centroid to enclose every point. `None` where parry fails.
fn bounded_hull(points: &[Point3<f64>]) -> Option<Surface> {
    let sample: Vec<Point3<f64>> = support_points(points, &hull_directions(points))
        .into_iter()
        .map(|i| points[i])
        .collect();
    let (vertices, triangles) = parry_hull(&sample)?;
    let gauge = Gauge::new(&vertices, &triangles);
    let gauges: Vec<f64> = points.iter().map(|p| gauge.of(p)).collect();
    // A point whose gauge is below 1 by more than rounding lies inside the sample's hull, so it
    // is no vertex of the points' hull.
    let outside: Vec<Point3<f64>> = points
        .iter()
        .zip(&gauges)
        .filter(|(_, g)| **g > 1.0 - 1e-9)
        .map(|(p, _)| *p)
        .collect();
    if outside.len() <= MAX_HULL_POINTS {
        return parry_hull(&outside);
    }
    // The margin keeps the rounding of the scaled vertices' planes from leaving a point out.
    let factor = gauges.iter().fold(1.0, |a: f64, &g| a.max(g)) * (1.0 + 1e-12);
    let centre = gauge.centre;
    let scaled = vertices.iter().map(|v| centre + (v - centre) * factor).collect();
    Some((scaled, triangles))
}

/// The index of the support point of `points` in each direction (the first of equals), each
/// index once, ascending.
fn support_points(points: &[Point3<f64>], directions: &[Vector3<f64>]) -> Vec<usize> {
    let mut best = vec![f64::NEG_INFINITY; directions.len()];
    let mut chosen = vec![0usize; directions.len()];
    // Points outside, directions inside: the inner loop runs over short arrays and vectorises.
    for (i, p) in points.iter().enumerate() {
        for ((u, best), chosen) in directions.iter().zip(&mut best).zip(&mut chosen) {
            let height = u.x * p.x + u.y * p.y + u.z * p.z;
            if height > *best {
                *best = height;
                *chosen = i;
            }
        }
    }
    chosen.sort_unstable();
    chosen.dedup();
    chosen
}

/// The gauge of a convex polytope about its vertices' centroid `c`: the factor by which the
/// polytope, scaled about `c`, reaches a point `p` (at most 1 inside it), the largest
/// `n · (p - c) / (d - n · c)` of its faces' planes `n · x = d`.
struct Gauge {
    centre: Point3<f64>,
    /// The faces' `n / (d - n · c)`, in groups of [`LANES`] (the last padded with zeros, which
    /// change no gauge: some face of a polytope around `c` has a positive one).
    faces: Vec<[[f64; LANES]; 3]>,
}

/// How many faces [`Gauge::of`] takes at once (so that the loop vectorises).
const LANES: usize = 8;

impl Gauge {
    fn new(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Self {
        let sum: Vector3<f64> = vertices.iter().map(|v| v.coords).sum();
        let centre = Point3::from(sum / vertices.len() as f64);
        let scaled: Vec<Vector3<f64>> = planes(vertices, triangles)
            .into_iter()
            .map(|(n, d)| n / (d - n.dot(&centre.coords)))
            .collect();
        let faces = scaled
            .chunks(LANES)
            .map(|group| {
                let mut lanes = [[0.0; LANES]; 3];
                for (lane, a) in group.iter().enumerate() {
                    for k in 0..3 {
                        lanes[k][lane] = a[k];
                    }
                }
                lanes
            })
            .collect();
        Gauge { centre, faces }
    }

    fn of(&self, p: &Point3<f64>) -> f64 {
        let o = p - self.centre;
        let mut largest = [f64::NEG_INFINITY; LANES];
        for [x, y, z] in &self.faces {
            for lane in 0..LANES {
                largest[lane] = largest[lane].max(x[lane] * o.x + y[lane] * o.y + z[lane] * o.z);
            }
        }
        largest.into_iter().fold(f64::NEG_INFINITY, f64::max)
    }
}

/// What identifies a cached hull: the file's canonical path (so that the hull names the file it
/// was asked for), a 128-bit hash of its bytes (so that a file rewritten in place, even with its
/// old length and modification time as `cp -p` or `rsync -a` leave them, is read again) and the
/// scale's bits.
#[derive(Clone, PartialEq, Eq, Hash)]
struct Key {
    path: PathBuf,
    content: [u64; 2],
    scale: [u64; 3],
}

/// A 128-bit hash of a file's bytes: std's SipHash-1-3 twice, with two keys drawn at random once
/// per process. SipHash is std's (no new dependency) and fast (about 1.5 GB/s: a few milliseconds
/// for the largest real robot mesh); 128 bits make an accidental collision among the files one
/// process reads negligible, and the secret keys keep a crafted pair of files from colliding.
pub(crate) fn content_hash(bytes: &[u8]) -> [u64; 2] {
    static KEYS: OnceLock<[RandomState; 2]> = OnceLock::new();
    let keys = KEYS.get_or_init(|| [RandomState::new(), RandomState::new()]);
    keys.each_ref().map(|key| {
        let mut hasher = key.build_hasher();
        hasher.write_usize(bytes.len());
        hasher.write(bytes);
        hasher.finish()
    })
}

/// The most bytes of hulls the process-wide hull cache holds (256 MiB: at some 400 bytes per hull
/// vertex, over 600,000 hull vertices; the 44 collision meshes of AMIGO, the PR2 and TIAGo take
/// 2.2 MiB). When a new hull would exceed it, the least recently used hulls are dropped from
/// the cache (those still in use stay alive until their last user drops them); a hull larger than
/// the whole bound is returned but not kept. [`clear_hull_cache`] empties the cache.
pub const HULL_CACHE_BYTES: usize = 256 << 20;

/// Hulls by [`Key`], at most `limit` bytes of them (as [`ConvexHull::memory_bytes`] counts),
/// the least recently used dropped first.
pub(crate) struct HullCache {
    limit: usize,
    bytes: usize,
    /// Counts uses: each `get` and `insert` takes the next value.
    clock: u64,
    /// Each hull with its last use and its size in bytes.
    entries: HashMap<Key, (Arc<ConvexHull>, u64, usize)>,
    /// The keys by last use, least recent first.
    order: BTreeMap<u64, Key>,
}

impl HullCache {
    /// An empty cache of at most `limit` bytes of hulls.
    pub(crate) fn with_limit(limit: usize) -> Self {
        HullCache {
            limit,
            bytes: 0,
            clock: 0,
            entries: HashMap::new(),
            order: BTreeMap::new(),
        }
    }

    /// The hull of `key`, now the most recently used.
    fn get(&mut self, key: &Key) -> Option<Arc<ConvexHull>> {
        self.clock += 1;
        let (hull, used, _) = self.entries.get_mut(key)?;
        let last = std::mem::replace(used, self.clock);
        if let Some(key) = self.order.remove(&last) {
            self.order.insert(self.clock, key);
        }
        Some(Arc::clone(hull))
    }

    /// Keeps `hull` as `key`'s (unless it is larger than the limit), dropping the least recently
    /// used hulls to make room; returns the hull cached for `key` (another thread's, if it came
    /// first).
    fn insert(&mut self, key: Key, hull: Arc<ConvexHull>) -> Arc<ConvexHull> {
        if let Some(cached) = self.get(&key) {
            return cached;
        }
        let size = hull.memory_bytes() + key.path.as_os_str().len() + std::mem::size_of::<Key>();
        if size > self.limit {
            return hull;
        }
        while self.bytes + size > self.limit {
            let Some((_, oldest)) = self.order.pop_first() else {
                break;
            };
            if let Some((_, _, freed)) = self.entries.remove(&oldest) {
                self.bytes -= freed;
            }
        }
        self.clock += 1;
        self.order.insert(self.clock, key.clone());
        self.entries.insert(key, (Arc::clone(&hull), self.clock, size));
        self.bytes += size;
        hull
    }

    /// How many hulls, and how many bytes of them, the cache holds.
    #[cfg(test)]
    fn usage(&self) -> (usize, usize) {
        (self.entries.len(), self.bytes)
    }

    fn clear(&mut self) {
        self.entries.clear();
        self.order.clear();
        self.bytes = 0;
    }
}

fn cache() -> MutexGuard<'static, HullCache> {
    static HULLS: OnceLock<Mutex<HullCache>> = OnceLock::new();
    HULLS
        .get_or_init(|| Mutex::new(HullCache::with_limit(HULL_CACHE_BYTES)))
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The convex hull of the mesh file at `path` scaled by `scale`, computed once per file content
/// and scale and then shared (from a cache of at most [`HULL_CACHE_BYTES`]).
///
/// The file is read (and hashed) on every call, and the mesh is parsed from those same bytes when
/// the cache has no hull of them: a file rewritten since, whatever its length and modification
/// time, is read again. The hull is built outside the cache's lock, so threads asking for
/// different meshes build them in parallel.
///
/// # Errors
/// The errors of [`TriangleMesh::from_file`] (a path that does not exist is an [`Error::Io`])
/// and of [`ConvexHull::from_mesh`].
pub fn convex_hull(path: impl AsRef<Path>, scale: [f64; 3]) -> Result<Arc<ConvexHull>> {
    let path = path.as_ref();
    let format = MeshFormat::from_path(path)?;
    check_scale(path, scale)?;
    let bytes = crate::file::read_bytes(path, crate::file::MAX_MESH_BYTES)?;
    let canonical = std::fs::canonicalize(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let key = Key {
        path: canonical,
        content: content_hash(&bytes),
        scale: scale.map(|s| (s + 0.0).to_bits()),
    };
    if let Some(hull) = cache().get(&key) {
        return Ok(hull);
    }
    let mesh = TriangleMesh::from_bytes(&bytes, format, scale, path)?;
    drop(bytes);
    let hull = Arc::new(ConvexHull::from_mesh(&mesh)?);
    Ok(cache().insert(key, hull))
}

/// Empties the hull cache, which [`convex_hull`] fills (at most [`HULL_CACHE_BYTES`]); hulls
/// still in use stay alive until their last user drops them.
pub fn clear_hull_cache() {
    cache().clear();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cube_with_inner_points_has_the_corners_as_hull() {
        let mut points: Vec<Point3<f64>> = (0..8)
            .map(|i| Point3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        points.push(Point3::new(0.5, 0.5, 0.5));
        points.push(Point3::new(0.2, 0.9, 0.1));
        points.push(points[3]);
        let hull = ConvexHull::from_points(&points, Path::new("cube"), [1.0; 3]).unwrap();
        assert_eq!(hull.vertices().len(), 8);
        assert!((hull.volume() - 1.0).abs() < 1e-12);
        for p in &points {
            assert!(hull.plane_distance(p) <= 1e-12);
        }
        assert!((hull.plane_distance(&Point3::new(2.0, 0.5, 0.5)) - 1.0).abs() < 1e-12);
        assert!(hull.plane_distance(&Point3::new(0.5, 0.5, 0.5)) < -0.49);
    }

    #[test]
    fn flat_point_sets_have_no_hull() {
        let square = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        let err = ConvexHull::from_points(&square, Path::new("sq.stl"), [1.0; 3]).unwrap_err();
        assert!(matches!(err, Error::DegenerateMesh { .. }) && err.to_string().contains("sq.stl"));
        let nan = [Point3::new(f64::NAN, 0.0, 0.0)];
        assert!(ConvexHull::from_points(&nan, Path::new("n"), [1.0; 3]).is_err());
    }

    fn cube(size: f64) -> Arc<ConvexHull> {
        let points: Vec<Point3<f64>> = (0..8)
            .map(|i| Point3::from([i & 1, (i >> 1) & 1, (i >> 2) & 1].map(|b| size * b as f64)))
            .collect();
        Arc::new(ConvexHull::from_points(&points, Path::new("cube"), [size; 3]).unwrap())
    }

    fn key(n: u64) -> Key {
        Key {
            path: PathBuf::from("cube"),
            content: [n, 0],
            scale: [0; 3],
        }
    }

    #[test]
    fn the_cache_drops_the_least_recently_used_hulls_beyond_its_bound() {
        let one = cube(1.0).memory_bytes() + "cube".len() + std::mem::size_of::<Key>();
        let mut cache = HullCache::with_limit(3 * one);
        for n in 0..3 {
            cache.insert(key(n), cube(n as f64 + 1.0));
        }
        assert_eq!(cache.usage(), (3, 3 * one));
        assert!(cache.get(&key(0)).is_some(), "0 is now the most recently used");
        let kept = cache.insert(key(3), cube(4.0));
        assert!(Arc::ptr_eq(&kept, &cache.get(&key(3)).unwrap()));
        assert_eq!(cache.usage(), (3, 3 * one));
        assert!(cache.get(&key(1)).is_none(), "1 was the least recently used");
        assert!(cache.get(&key(0)).is_some() && cache.get(&key(2)).is_some());
        // Far more than the bound: the cache never holds more than it.
        for n in 10..1000 {
            cache.insert(key(n), cube(1.0));
            assert!(cache.usage().1 <= 3 * one);
        }
        assert_eq!(cache.usage().0, 3);
        assert!(cache.get(&key(999)).is_some() && cache.get(&key(996)).is_none());
        // A hull larger than the bound is returned, not kept.
        let mut small = HullCache::with_limit(one - 1);
        let hull = cube(1.0);
        assert!(Arc::ptr_eq(&small.insert(key(0), Arc::clone(&hull)), &hull));
        assert_eq!(small.usage(), (0, 0));
        cache.clear();
        assert_eq!(cache.usage(), (0, 0));
        assert!(cache.get(&key(999)).is_none());
    }

    #[test]
    fn clear_hull_cache_empties_the_process_cache() {
        let dir = std::env::temp_dir().join(format!("basepose-hull-clear-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("tetra.obj");
        std::fs::write(
            &path,
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
        )
        .unwrap();
        let first = convex_hull(&path, [1.0; 3]).unwrap();
        assert!(Arc::ptr_eq(&first, &convex_hull(&path, [1.0; 3]).unwrap()));
        clear_hull_cache();
        let again = convex_hull(&path, [1.0; 3]).unwrap();
        assert!(
            !Arc::ptr_eq(&first, &again),
            "built anew after the cache was emptied"
        );
        assert_eq!(
            first.vertices(),
            again.vertices(),
            "and the hull in use is still whole"
        );
    }

    /// `n` points spread evenly over the unit sphere, stretched by `axes`.
    fn ellipsoid(n: usize, axes: [f64; 3]) -> Vec<Point3<f64>> {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..n)
            .map(|i| {
                let z = 1.0 - (2 * i + 1) as f64 / n as f64;
                let r = (1.0 - z * z).sqrt();
                let (sin, cos) = (golden * i as f64).sin_cos();
                Point3::new(axes[0] * r * cos, axes[1] * r * sin, axes[2] * z)
            })
            .collect()
    }

    #[test]
    fn many_points_with_few_hull_candidates_get_the_exact_hull() {
        // 400 points on a sphere around 5,000 inside it: the hull is that of the 400.
        let mut points = ellipsoid(400, [1.0; 3]);
        let mut state = 12345u64;
        let mut random = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        while points.len() < 5_400 {
            let p = Point3::new(random(), random(), random()) * 0.9;
            if p.coords.norm() < 0.9 {
                points.push(p);
            }
        }
        let hull = ConvexHull::from_points(&points, Path::new("ball"), [1.0; 3]).unwrap();
        let (exact, _) = parry_hull(&points[..400]).unwrap();
        let bits = |v: &[Point3<f64>]| {
            let mut b: Vec<[u64; 3]> = v.iter().map(|p| p.coords.map(f64::to_bits).into()).collect();
            b.sort_unstable();
            b
        };
        assert_eq!(bits(hull.vertices()), bits(&exact));
    }

    #[test]
    fn round_point_clouds_beyond_the_cap_get_a_close_enclosing_hull() {
        // Every point is a hull vertex: the hull is the sampled one, scaled to enclose them all.
        for axes in [[1.0; 3], [5.0, 1.0, 0.5]] {
            let points = ellipsoid(5_000, axes);
            let hull = ConvexHull::from_points(&points, Path::new("egg"), [1.0; 3]).unwrap();
            assert!(hull.vertices().len() <= HULL_DIRECTIONS);
            let worst = points
                .iter()
                .map(|p| hull.plane_distance(p))
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(worst <= 0.0, "{axes:?}: a point is {worst:e} outside");
            let volume = 4.0 / 3.0 * std::f64::consts::PI * axes.iter().product::<f64>();
            let ratio = hull.volume() / volume;
            assert!((1.0..1.01).contains(&ratio), "{axes:?}: {ratio}");
        }
    }
}
