//! Triangle meshes read from STL, COLLADA and OBJ files.
//!
//! The format is chosen by the file's extension (case-insensitive), as ROS tools choose it. Every
//! reader bounds what it allocates by the size of the input, never by a count written in it, and
//! every mesh is checked the same way before it is returned: finite vertices, indices in range, at
//! least one triangle, and vertices that span a volume (see [`FLATNESS_TOLERANCE`]).

use std::path::{Path, PathBuf};

use nalgebra::{Point3, Vector3};

use super::shape::Aabb;
use super::{collada, obj, stl};
use crate::error::{Error, Result};
pub use crate::file::MAX_MESH_BYTES;

/// A mesh whose thinnest extent is at most this fraction of its longest is flat: it encloses no
/// volume that a convex hull could be made of (STL stores `f32`, whose rounding alone makes a
/// plane about 1e-7 of its size thick).
pub const FLATNESS_TOLERANCE: f64 = 1e-6;

/// The largest coordinate a vertex may have after scaling, in metres (so that no product of
/// coordinates overflows; a mesh in millimetres without its scale stays far below it).
pub const MAX_COORDINATE: f64 = 1e6;

/// The file formats [`TriangleMesh`] reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, binary or ASCII (told apart by the file's size, see [`TriangleMesh::from_bytes`]).
    Stl,
    /// COLLADA (`.dae`): `<triangles>`, `<polylist>`, `<polygons>`, `<trifans>` and
    /// `<tristrips>` of every geometry the visual scene instances, with the node transforms.
    Collada,
    /// Wavefront OBJ: `v` and `f` lines.
    Obj,
}

impl MeshFormat {
    /// The format a file's extension names: `.stl`, `.dae` or `.obj`, in any case.
    ///
    /// # Errors
    /// [`Error::UnsupportedMeshFormat`] for any other extension, or none.
    pub fn from_path(path: &Path) -> Result<Self> {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default();
        match extension.to_ascii_lowercase().as_str() {
            "stl" => Ok(MeshFormat::Stl),
            "dae" => Ok(MeshFormat::Collada),
            "obj" => Ok(MeshFormat::Obj),
            _ => Err(Error::UnsupportedMeshFormat {
                path: path.to_path_buf(),
                extension,
            }),
        }
    }
}

/// An indexed triangle mesh, scaled, in the frame of the file it was read from.
///
/// ```no_run
/// use basepose::TriangleMesh;
///
/// let mesh = TriangleMesh::from_file("meshes/base.stl", [0.001; 3])?; // millimetres to metres
/// println!("{} triangles within {:?}", mesh.triangles().len(), mesh.bounds());
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleMesh {
    source: PathBuf,
    scale: [f64; 3],
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// Reads the mesh file at `path` (its format from its extension) and multiplies every vertex
    /// by `scale` component-wise, as a URDF `<mesh scale>` does.
    ///
    /// A file of more than [`MAX_MESH_BYTES`] (64 MiB) is refused by its size, unread
    /// ([`Error::FileTooLarge`] names the file, its size and the cap), so that reading one stays
    /// well under 2 GB of memory. Each scale component must be finite and non-zero; a
    /// negative one mirrors the mesh.
    ///
    /// # Errors
    /// [`Error::UnsupportedMeshFormat`], the errors of reading a file ([`Error::Io`],
    /// [`Error::NotAFile`], [`Error::FileTooLarge`]), and those of [`TriangleMesh::from_bytes`].
    pub fn from_file(path: impl AsRef<Path>, scale: [f64; 3]) -> Result<Self> {
        let path = path.as_ref();
        let format = MeshFormat::from_path(path)?;
        check_scale(path, scale)?;
        let bytes = crate::file::read_bytes(path, MAX_MESH_BYTES)?;
        Self::from_bytes(&bytes, format, scale, path)
    }

    /// Parses a mesh held in memory; `source` names it in errors and in [`TriangleMesh::source`].
    ///
    /// An STL is binary if and only if its length is exactly `84 + 50 n`, where `n` is the
    /// little-endian `u32` at byte 80, and ASCII otherwise. (The first word says nothing: binary
    /// files whose 80-byte header starts with `solid` are common.)
    ///
    /// A COLLADA file's `<up_axis>` and `<unit>` are ignored, as RViz and MoveIt ignore them (URDF
    /// origins are written for that reading); node transforms (`<matrix>`, `<translate>`,
    /// `<rotate>`, `<scale>`) are applied. A file with geometries that no visual scene instances
    /// yields every geometry untransformed.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] for a zero or non-finite scale; [`Error::MeshParse`] for a
    /// truncated or malformed file, a vertex that is not finite or (after scaling) farther than
    /// [`MAX_COORDINATE`] from the origin, an index out of range or no triangles; [`Error::DegenerateMesh`] when the vertices do not span a volume.
    pub fn from_bytes(bytes: &[u8], format: MeshFormat, scale: [f64; 3], source: &Path) -> Result<Self> {
        check_scale(source, scale)?;
        let malformed = |message: String| Error::MeshParse {
            path: source.to_path_buf(),
            message,
        };
        let (vertices, triangles) = match format {
            MeshFormat::Stl => stl::parse(bytes),
            MeshFormat::Collada => collada::parse(bytes),
            MeshFormat::Obj => obj::parse(bytes),
        }
        .map_err(malformed)?;
        Self::new(vertices, triangles, scale, source)
    }

    /// A mesh from vertices (before `scale`) and triangles, checked as a file's mesh is.
    ///
    /// # Errors
    /// As [`TriangleMesh::from_bytes`], `source` naming the mesh.
    pub fn new(
        vertices: Vec<Point3<f64>>,
        triangles: Vec<[u32; 3]>,
        scale: [f64; 3],
        source: &Path,
    ) -> Result<Self> {
        check_scale(source, scale)?;
        let malformed = |message: String| Error::MeshParse {
            path: source.to_path_buf(),
            message,
        };
        let scaled: Vec<Point3<f64>> = vertices
            .into_iter()
            .map(|v| Point3::new(v.x * scale[0], v.y * scale[1], v.z * scale[2]))
            .collect();
        if let Some(index) = scaled
            .iter()
            .position(|v| !v.iter().all(|c| c.abs() <= MAX_COORDINATE))
        {
            return Err(malformed(format!(
                "vertex {index} is {:?} after scaling by {scale:?}, but must be finite and within {MAX_COORDINATE:e} m of the origin",
                scaled[index].coords.as_slice()
            )));
        }
        if triangles.is_empty() {
            return Err(malformed("it has no triangles".to_string()));
        }
        let count = scaled.len();
        if let Some((index, triangle)) = triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&i| i as usize >= count))
        {
            return Err(malformed(format!(
                "triangle {index} has indices {triangle:?}, but there are only {count} vertices"
            )));
        }
        let mesh = TriangleMesh {
            source: source.to_path_buf(),
            scale,
            vertices: scaled,
            triangles,
        };
        mesh.check_volume()?;
        Ok(mesh)
    }

    /// The file (or label) the mesh was read from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The scale that was applied to the file's vertices.
    pub fn scale(&self) -> [f64; 3] {
        self.scale
    }

    /// The vertices, scaled. Formats that store a vertex per triangle corner (STL) have exact
    /// duplicates merged; COLLADA keeps every position of each instanced geometry's source.
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// The triangles, as indices into [`TriangleMesh::vertices`].
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The vertices that some triangle uses, each once, in order of first use.
    pub fn used_vertices(&self) -> Vec<Point3<f64>> {
        let mut seen = vec![false; self.vertices.len()];
        let mut used = Vec::new();
        for &i in self.triangles.iter().flatten() {
            let i = i as usize;
            if !seen[i] {
                seen[i] = true;
                used.push(self.vertices[i]);
            }
        }
        used
    }

    /// The axis-aligned box around the vertices the triangles use.
    pub fn bounds(&self) -> Aabb {
        Aabb::around(
            self.triangles
                .iter()
                .flatten()
                .map(|&i| self.vertices[i as usize]),
        )
        .unwrap_or_else(|| Aabb::new(Point3::origin(), Point3::origin()))
    }

    /// Refuses vertices that coincide or lie on one line or plane (within [`FLATNESS_TOLERANCE`]).
    fn check_volume(&self) -> Result<()> {
        let points = self.used_vertices();
        match affine_extent(&points) {
            Ok(_) => Ok(()),
            Err(message) => Err(Error::DegenerateMesh {
                path: self.source.clone(),
                message,
            }),
        }
    }
}

/// Checks that the points span a volume: returns their approximate diameter, or says how they
/// are degenerate. Four extreme points are found greedily (the farthest from the first, the
/// farthest from their line, the farthest from their plane); the last one's height over the plane
/// is compared with the diameter.
pub(crate) fn affine_extent(points: &[Point3<f64>]) -> std::result::Result<f64, String> {
    let Some(&p0) = points.first() else {
        return Err("it has no vertices".to_string());
    };
    let farthest = |distance: &dyn Fn(&Point3<f64>) -> f64| {
        points
            .iter()
            .map(|p| (distance(p), *p))
            .fold((0.0, p0), |best, next| if next.0 > best.0 { next } else { best })
    };
    let (diameter, p1) = farthest(&|p| (p - p0).norm());
    if diameter == 0.0 {
        return Err(format!(
            "all {} vertices coincide at {:?}",
            points.len(),
            p0.coords.as_slice()
        ));
    }
    let axis = (p1 - p0) / diameter;
    let off_line = |p: &Point3<f64>| {
        let d = p - p0;
        (d - axis * d.dot(&axis)).norm()
    };
    let (width, p2) = farthest(&off_line);
    let tolerance = FLATNESS_TOLERANCE * diameter;
    if width <= tolerance {
        return Err(format!(
            "its vertices lie on a line (within {width:.3e} of it over a length of {diameter:.6})"
        ));
    }
    let normal: Vector3<f64> = (p1 - p0).cross(&(p2 - p0)).normalize();
    let (height, _) = farthest(&|p| (p - p0).dot(&normal).abs());
    if height <= tolerance {
        return Err(format!(
            "its vertices lie on a plane (within {height:.3e} of it over a size of {diameter:.6})"
        ));
    }
    Ok(diameter)
}

/// Each scale component must be finite and non-zero.
pub(crate) fn check_scale(path: &Path, scale: [f64; 3]) -> Result<()> {
    match scale.iter().position(|s| !(s.is_finite() && *s != 0.0)) {
        Some(i) => Err(Error::InvalidValue {
            what: format!("mesh scale {} of {}", ["x", "y", "z"][i], path.display()),
            value: scale[i],
            requirement: "must be finite and non-zero".to_string(),
        }),
        None => Ok(()),
    }
}

/// A finite number parsed from text, or a message quoting it.
pub(crate) fn parse_number(token: &str) -> std::result::Result<f64, String> {
    match token.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("the number {token:?} is {v}, but must be finite")),
        Err(_) => Err(format!("{token:?} is not a number")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron() -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
        let v = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ];
        (v, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    }

    #[test]
    fn scale_is_applied_and_checked() {
        let (v, t) = tetrahedron();
        let mesh = TriangleMesh::new(v.clone(), t.clone(), [2.0, -1.0, 0.5], Path::new("t")).unwrap();
        assert_eq!(mesh.vertices()[1], Point3::new(2.0, 0.0, 0.0));
        assert_eq!(mesh.vertices()[2], Point3::new(0.0, -1.0, 0.0));
        let bounds = mesh.bounds();
        assert_eq!(
            (bounds.min, bounds.max),
            (Point3::new(0.0, -1.0, 0.0), Point3::new(2.0, 0.0, 0.5))
        );
        for bad in [0.0, f64::NAN, f64::INFINITY] {
            let err = TriangleMesh::new(v.clone(), t.clone(), [1.0, bad, 1.0], Path::new("t")).unwrap_err();
            assert!(err.to_string().contains("mesh scale y of t"), "{err}");
        }
        let err = TriangleMesh::new(v, t, [1e7; 3], Path::new("t")).unwrap_err();
        assert!(err.to_string().contains("after scaling"), "{err}");
    }

    #[test]
    fn bad_meshes_name_what_is_wrong() {
        let (v, _) = tetrahedron();
        let err = TriangleMesh::new(v.clone(), vec![], [1.0; 3], Path::new("m.obj")).unwrap_err();
        assert!(err.to_string().contains("no triangles"), "{err}");
        let err = TriangleMesh::new(v.clone(), vec![[0, 1, 4]], [1.0; 3], Path::new("m.obj")).unwrap_err();
        assert!(err.to_string().contains("[0, 1, 4]"), "{err}");
        let flat = vec![v[0], v[1], v[2], Point3::new(1.0, 1.0, 1e-9)];
        let err =
            TriangleMesh::new(flat, vec![[0, 1, 2], [1, 2, 3]], [1.0; 3], Path::new("m.obj")).unwrap_err();
        assert!(matches!(err, Error::DegenerateMesh { .. }), "{err}");
        assert!(err.to_string().contains("plane"), "{err}");
        let line = vec![v[0], v[1], Point3::new(2.0, 0.0, 0.0)];
        let err = TriangleMesh::new(line, vec![[0, 1, 2]], [1.0; 3], Path::new("m.obj")).unwrap_err();
        assert!(err.to_string().contains("line"), "{err}");
        let point = vec![v[1]; 3];
        let err = TriangleMesh::new(point, vec![[0, 1, 2]], [1.0; 3], Path::new("m.obj")).unwrap_err();
        assert!(err.to_string().contains("coincide"), "{err}");
    }

    #[test]
    fn the_format_comes_from_the_extension() {
        assert_eq!(
            MeshFormat::from_path(Path::new("a/B.STL")).unwrap(),
            MeshFormat::Stl
        );
        assert_eq!(
            MeshFormat::from_path(Path::new("b.Dae")).unwrap(),
            MeshFormat::Collada
        );
        assert_eq!(
            MeshFormat::from_path(Path::new("c.obj")).unwrap(),
            MeshFormat::Obj
        );
        let err = MeshFormat::from_path(Path::new("d.ply")).unwrap_err();
        assert!(matches!(err, Error::UnsupportedMeshFormat { ref extension, .. } if extension == "ply"));
        assert!(MeshFormat::from_path(Path::new("noext")).is_err());
    }
}
