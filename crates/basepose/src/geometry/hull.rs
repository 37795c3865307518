//! Convex hulls of meshes, computed with parry once per file content and scale.
//!
//! A hull is never smaller than its mesh: every vertex of the mesh lies inside or on it (the
//! integration tests check this for every real mesh to 1e-9 m). It may be much larger than the
//! mesh where the mesh is concave (an L-shaped part becomes a wedge).

use std::collections::HashMap;
use std::hash::{BuildHasher, Hasher, RandomState};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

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

fn cache() -> &'static Mutex<HashMap<Key, Arc<ConvexHull>>> {
    static HULLS: OnceLock<Mutex<HashMap<Key, Arc<ConvexHull>>>> = OnceLock::new();
    HULLS.get_or_init(Mutex::default)
}

/// The convex hull of the mesh file at `path` scaled by `scale`, computed once per file content
/// and scale and then shared.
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
    let lock = || cache().lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(hull) = lock().get(&key) {
        return Ok(Arc::clone(hull));
    }
    let mesh = TriangleMesh::from_bytes(&bytes, format, scale, path)?;
    drop(bytes);
    let hull = Arc::new(ConvexHull::from_mesh(&mesh)?);
    Ok(Arc::clone(lock().entry(key).or_insert(hull)))
}

/// Empties the hull cache (hulls still in use stay alive until their last user drops them).
pub fn clear_hull_cache() {
    cache()
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
        .clear();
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
}
