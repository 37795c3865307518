//! Convex hulls of meshes, computed with parry once per file content and scale.
//!
//! A hull is never smaller than its mesh: every vertex of the mesh lies inside or on it (the
//! integration tests check this for every real mesh to 1e-9 m). It may be much larger than the
//! mesh where the mesh is concave (an L-shaped part becomes a wedge).

use std::collections::{BTreeMap, HashMap};
use std::hash::{BuildHasher, Hasher, RandomState};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

use nalgebra::{Point3, Vector3};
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

    /// The convex hull of points; `source` and `scale` are recorded for messages.
    ///
    /// # Errors
    /// [`Error::DegenerateMesh`] when the points are not finite, span no volume, or parry cannot
    /// build a hull of them.
    pub fn from_points(points: &[Point3<f64>], source: &Path, scale: [f64; 3]) -> Result<Self> {
        let degenerate = |message: String| Error::DegenerateMesh {
            path: source.to_path_buf(),
            message,
        };
        if let Some(p) = points.iter().find(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(degenerate(format!(
                "vertex {:?} is not finite",
                p.coords.as_slice()
            )));
        }
        affine_extent(points).map_err(degenerate)?;
        // Exact duplicates (shared corners) only slow the hull down.
        let mut seen = std::collections::HashSet::with_capacity(points.len());
        let unique: Vec<Vector> = points
            .iter()
            .filter(|p| seen.insert(p.coords.map(|c| (c + 0.0).to_bits())))
            .map(|p| Vector::new(p.x, p.y, p.z))
            .collect();
        // parry's hull asserts on some numerically degenerate inputs; a panic there is turned
        // into this error instead of unwinding through the caller.
        let built = std::panic::catch_unwind(|| {
            let (vertices, triangles) = parry3d_f64::transformation::try_convex_hull(&unique).ok()?;
            let polyhedron = ConvexPolyhedron::from_convex_mesh(vertices.clone(), &triangles)?;
            Some((vertices, triangles, polyhedron))
        });
        let (vertices, triangles, polyhedron) = built.ok().flatten().ok_or_else(|| {
            degenerate(format!(
                "parry could not build a convex polyhedron of its {} distinct vertices",
                unique.len()
            ))
        })?;
        let vertices: Vec<Point3<f64>> = vertices.iter().map(|v| Point3::new(v.x, v.y, v.z)).collect();
        let planes = planes(&vertices, &triangles);
        Ok(ConvexHull {
            source: source.to_path_buf(),
            scale,
            vertices,
            triangles: triangles.to_vec(),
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

    /// The hull's vertices (a subset of the mesh's).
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
fn content_hash(bytes: &[u8]) -> [u64; 2] {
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
    let bytes = crate::file::read_bytes(path, crate::file::MAX_BINARY_BYTES)?;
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
}
