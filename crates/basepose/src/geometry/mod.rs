//! Collision geometry: meshes, convex hulls, shapes, poses, signed distances and mesh URIs.
//!
//! - [`TriangleMesh`] reads STL (binary and ASCII), COLLADA and OBJ files, scaled as a URDF
//!   `<mesh scale>` asks, and refuses files that are truncated, hold NaN, index out of range or
//!   enclose no volume.
//! - [`ConvexHull`] is a mesh's convex hull (never smaller than the mesh); [`convex_hull`]
//!   computes it once per file content and scale and shares it.
//! - [`Shape`] is a box, cylinder, sphere, capsule or convex mesh, validated, with its parry
//!   shape and exact bounding box ([`Aabb`]) at a pose.
//! - [`signed_distance`] and [`contact_within`] give the signed distance between two posed
//!   shapes with witness points and a normal ([`Contact`]).
//! - [`UriResolver`] turns `package://`, `file://` and relative mesh names into paths.
//! - [`pose_from_matrix`] checks that a 4x4 matrix is rigid.
//!
//! Poses are nalgebra `Isometry3<f64>` (the child frame in the parent frame, as URDF origins);
//! lengths are metres. parry (`parry3d-f64`) does the geometry; its shapes are reachable through
//! [`Shape::parry_shape`] and [`Shape::parry_pose`].
//!
//! ```
//! use basepose::{signed_distance, Shape};
//! use nalgebra::{Isometry3, Vector3};
//!
//! let post = Shape::cylinder(0.1, 2.0)?;
//! let cube = Shape::cuboid([0.4, 0.4, 0.4])?;
//! let gap = signed_distance(&post, &Isometry3::identity(), &cube, &Isometry3::translation(1.0, 0.0, 0.0))?;
//! assert!((gap.distance - 0.7).abs() < 1e-9); // 1.0 - 0.1 - 0.2
//! assert!((gap.point_a.x - 0.1).abs() < 1e-9 && (gap.point_b.x - 0.8).abs() < 1e-9);
//! assert!((gap.normal.into_inner() - Vector3::x()).norm() < 1e-6); // GJK on a curved side
//! # Ok::<(), basepose::Error>(())
//! ```

mod collada;
mod distance;
pub(crate) mod epa;
pub(crate) mod footprint;
mod hull;
mod mesh;
pub(crate) mod narrow;
mod obj;
mod obstacle;
mod pose;
mod shape;
mod stl;
mod support;
mod uri;

pub use distance::{contact_within, signed_distance, Contact};
pub use footprint::Footprint;
pub use hull::{clear_hull_cache, convex_hull, ConvexHull, HULL_CACHE_BYTES, MAX_HULL_POINTS};
pub use mesh::{MeshFormat, TriangleMesh, FLATNESS_TOLERANCE, MAX_COORDINATE, MAX_MESH_BYTES};
pub(crate) use obstacle::Given;
pub use obstacle::{Obstacle, Part};
pub use pose::{pose_from_matrix, IntoPose, RIGIDITY_TOLERANCE};
pub use shape::{Aabb, Shape, ShapeKind, MAX_SHAPE_SIZE};
pub use uri::UriResolver;
