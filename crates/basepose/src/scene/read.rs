//! Reading scene files (the format is in the module docs of `scene`).

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};
use yaml_rust2::Yaml;

use super::{obstacle_error, Given, Part, Scene};
use crate::error::{Error, Num, Result};
use crate::geometry::{ConvexHull, Shape, UriResolver};
use crate::yaml::describe;

/// How far from 1 the norm of a quaternion that was normalised before may be: within it the
/// quaternion is taken as written, so that a scene written and read back is the same scene to
/// the bit.
const ROUND_TRIP_TOLERANCE: f64 = 4.0 * f64::EPSILON;

/// How far from 1 an orientation's norm may be before it is an error rather than rounding.
const QUATERNION_TOLERANCE: f64 = 1e-3;

/// Where in the document a value is, for messages: `objects[2] (id "table"): primitives[0]`.
#[derive(Clone)]
struct At<'a> {
    origin: &'a str,
    path: String,
}

impl<'a> At<'a> {
    fn error(&self, message: impl std::fmt::Display) -> Error {
        let message = if self.path.is_empty() {
            message.to_string()
        } else {
            format!("{}: {message}", self.path)
        };
        Error::SceneFile {
            origin: self.origin.to_string(),
            message,
        }
    }

    fn join(&self, key: impl std::fmt::Display) -> At<'a> {
        let path = if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        };
        At {
            origin: self.origin,
            path,
        }
    }

    fn index(&self, i: usize) -> At<'a> {
        At {
            origin: self.origin,
            path: format!("{}[{i}]", self.path),
        }
    }
}

/// The top-level keys of a `moveit_msgs/PlanningScene` (any of them but `frame_id` and
/// `objects` makes the document one).
const PLANNING_SCENE_KEYS: &[&str] = &[
    "name",
    "robot_state",
    "robot_model_name",
    "fixed_frame_transforms",
    "allowed_collision_matrix",
    "link_padding",
    "link_scale",
    "object_colors",
    "world",
    "is_diff",
];

pub(super) fn read(
    text: &str,
    origin: &str,
    resolver: &UriResolver,
    frames: &[(String, Isometry3<f64>)],
) -> Result<Scene> {
    let at = At {
        origin,
        path: String::new(),
    };
    let docs = crate::yaml::load(text).map_err(|e| at.error(format!("not valid YAML: {e}")))?;
    let mut scene = Scene::new();
    let doc = match docs.as_slice() {
        [] | [Yaml::Null] => return Ok(scene),
        [doc] => doc,
        _ => return Err(at.error(format!("it holds {} YAML documents, not one", docs.len()))),
    };
    let planning_scene =
        matches!(doc, Yaml::Hash(map) if PLANNING_SCENE_KEYS.iter().any(|k| get(map, k).is_some()));
    let (file_frame, objects, objects_at, transforms) = if planning_scene {
        let top = mapping(doc, &at, PLANNING_SCENE_KEYS)?;
        let world_at = at.join("world");
        let objects = match get(top, "world") {
            Some(world) => optional_list(
                mapping(world, &world_at, &["collision_objects", "octomap"])?,
                "collision_objects",
                &world_at,
            )?,
            None => &[],
        };
        let transforms_at = at.join("fixed_frame_transforms");
        let transforms = optional_list(top, "fixed_frame_transforms", &at)?
            .iter()
            .enumerate()
            .map(|(i, t)| read_transform(t, &transforms_at.index(i)))
            .collect::<Result<Vec<_>>>()?;
        if let Some(name) = get(top, "name") {
            scene.set_name(string(name, &at.join("name"))?);
        }
        if let Some(state) = get(top, "robot_state") {
            scene.robot_state = read_robot_state(state, &at.join("robot_state"))?;
        }
        // MoveIt lists its planning frame's transform to itself first: that frame is the
        // file's.
        let planning_frame = transforms
            .iter()
            .find(|(parent, child, _)| parent == child)
            .map(|(parent, _, _)| parent.clone());
        (
            planning_frame,
            objects,
            world_at.join("collision_objects"),
            transforms,
        )
    } else {
        let top = mapping(doc, &at, &["frame_id", "objects"])?;
        let file_frame = match get(top, "frame_id") {
            Some(value) => Some(string(value, &at.join("frame_id"))?.to_string()),
            None => None,
        };
        let objects = match get(top, "objects") {
            None => &[][..],
            Some(value) => list(value, &at.join("objects"))?,
        };
        (file_frame, objects, at.join("objects"), Vec::new())
    };
    // With frames, everything is placed in the map frame; without, the file's frame is the
    // scene's.
    let scene_frame = match (&file_frame, frames.is_empty()) {
        (Some(frame), true) => frame.clone(),
        _ => "map".to_string(),
    };
    scene.set_frame_id(&scene_frame);
    let known = known_frames(&scene_frame, frames, &transforms);
    let default_frame = file_frame.unwrap_or_else(|| scene_frame.clone());
    for (i, object) in objects.iter().enumerate() {
        let at = objects_at.index(i);
        let (name, parts) = read_object(object, &at, &default_frame, &known, resolver)?;
        scene.add_obstacle(&name, parts)?;
    }
    Ok(scene)
}

/// A `moveit_msgs/RobotState`'s `joint_state` as joint names and positions (its other fields
/// are accepted and not read).
fn read_robot_state(value: &Yaml, at: &At) -> Result<Vec<(String, f64)>> {
    let fields = mapping(
        value,
        at,
        &[
            "joint_state",
            "multi_dof_joint_state",
            "attached_collision_objects",
            "is_diff",
        ],
    )?;
    let Some(joint_state) = get(fields, "joint_state") else {
        return Ok(Vec::new());
    };
    let at = at.join("joint_state");
    let joints = mapping(
        joint_state,
        &at,
        &["header", "name", "position", "velocity", "effort"],
    )?;
    let names = optional_list(joints, "name", &at)?;
    let positions = optional_list(joints, "position", &at)?;
    if names.len() != positions.len() {
        return Err(at.error(format!(
            "has {} names but {} positions",
            names.len(),
            positions.len()
        )));
    }
    let state = names
        .iter()
        .zip(positions)
        .enumerate()
        .map(|(i, (name, position))| {
            let name = string(name, &at.join("name").index(i))?.to_string();
            let position = as_number(position)
                .ok_or_else(|| at.join("position").index(i).error("must be a finite number"))?;
            Ok((name, position))
        })
        .collect::<Result<Vec<_>>>()?;
    super::state::check_robot_state(&state).map_err(|e| at.error(e))?;
    Ok(state)
}

/// Every frame whose pose in the scene's frame is known: the scene's own, those given, and
/// those the file's fixed transforms reach from them (a frame given wins over a transform).
fn known_frames(
    scene: &str,
    given: &[(String, Isometry3<f64>)],
    transforms: &[(String, String, Isometry3<f64>)],
) -> Vec<(String, Isometry3<f64>)> {
    let mut known: Vec<(String, Isometry3<f64>)> = vec![(scene.to_string(), Isometry3::identity())];
    for (name, pose) in given {
        if !known.iter().any(|(k, _)| k == name) {
            known.push((name.clone(), *pose));
        }
    }
    loop {
        let before = known.len();
        for (parent, child, transform) in transforms {
            let parent_pose = known.iter().find(|(k, _)| k == parent).map(|(_, p)| *p);
            if let Some(pose) = parent_pose.filter(|_| !known.iter().any(|(k, _)| k == child)) {
                known.push((child.clone(), pose * transform));
            }
        }
        if known.len() == before {
            return known;
        }
    }
}

/// A `geometry_msgs/TransformStamped`: (parent frame, child frame, the child's pose in the
/// parent).
fn read_transform(value: &Yaml, at: &At) -> Result<(String, String, Isometry3<f64>)> {
    let fields = mapping(value, at, &["header", "child_frame_id", "transform"])?;
    let parent = match get(fields, "header") {
        Some(header) => {
            let header_at = at.join("header");
            let header = mapping(header, &header_at, &["frame_id", "stamp", "seq"])?;
            match get(header, "frame_id") {
                Some(id) => string(id, &header_at.join("frame_id"))?.to_string(),
                None => return Err(header_at.error("the transform's header has no frame_id")),
            }
        }
        None => return Err(at.error("the transform has no header (its parent frame)")),
    };
    let child = match get(fields, "child_frame_id") {
        Some(id) => string(id, &at.join("child_frame_id"))?.to_string(),
        None => return Err(at.error("the transform has no child_frame_id")),
    };
    let transform_at = at.join("transform");
    let pose = match get(fields, "transform") {
        Some(t) => {
            let t = mapping(t, &transform_at, &["translation", "rotation"])?;
            let mut as_pose = yaml_rust2::yaml::Hash::new();
            if let Some(v) = get(t, "translation") {
                as_pose.insert(Yaml::String("position".into()), v.clone());
            }
            if let Some(v) = get(t, "rotation") {
                as_pose.insert(Yaml::String("orientation".into()), v.clone());
            }
            read_pose(&Yaml::Hash(as_pose), &transform_at)?
        }
        None => Isometry3::identity(),
    };
    Ok((parent, child, pose))
}

const OBJECT_KEYS: &[&str] = &[
    "id",
    "header",
    "pose",
    "primitives",
    "primitive_poses",
    "meshes",
    "mesh_poses",
    "planes",
    "plane_poses",
    "operation",
    "type",
    "subframe_names",
    "subframe_poses",
];

fn read_object(
    object: &Yaml,
    at: &At,
    frame: &str,
    known: &[(String, Isometry3<f64>)],
    resolver: &UriResolver,
) -> Result<(String, Vec<Part>)> {
    let keys = mapping(object, at, OBJECT_KEYS)?;
    let name = match get(keys, "id") {
        Some(id) => string(id, &at.join("id"))?.to_string(),
        None => return Err(at.error("the object has no \"id\"")),
    };
    let at = &At {
        origin: at.origin,
        path: format!("{} (id {name:?})", at.path),
    };
    let mut object_frame = frame.to_string();
    let header_at = at.join("header");
    if let Some(header) = get(keys, "header") {
        let fields = mapping(header, &header_at, &["frame_id", "stamp", "seq"])?;
        if let Some(id) = get(fields, "frame_id") {
            let id = string(id, &header_at.join("frame_id"))?;
            if !id.is_empty() {
                object_frame = id.to_string();
            }
        }
    }
    let Some(in_scene) = known
        .iter()
        .find(|(k, _)| *k == object_frame)
        .map(|(_, pose)| *pose)
    else {
        let names: Vec<String> = known.iter().map(|(k, _)| format!("{k:?}")).collect();
        return Err(header_at.join("frame_id").error(format!(
            "{object_frame:?} is not a frame whose pose is known (known: {}); give its pose in the map frame with frames= (Scene.from_file(path, frames={{{object_frame:?}: pose}}))",
            names.join(", ")
        )));
    };
    if let Some(operation) = get(keys, "operation") {
        let add = matches!(operation, Yaml::Integer(0))
            || matches!(operation.as_str(), Some("ADD" | "add" | "0" | "b'\\x00'"));
        if !add {
            return Err(at
                .join("operation")
                .error("only ADD (0) is accepted in a scene file"));
        }
    }
    for key in ["planes", "plane_poses"] {
        if get(keys, key).is_some_and(|v| !matches!(v, Yaml::Array(a) if a.is_empty()) && !v.is_null()) {
            return Err(at.join(key).error("planes are unbounded; give a box instead"));
        }
    }
    let object_pose = match get(keys, "pose") {
        Some(pose) => in_scene * read_pose(pose, &at.join("pose"))?,
        None => in_scene,
    };
    let mut parts = Vec::new();
    let primitives = optional_list(keys, "primitives", at)?;
    let primitive_poses = poses(keys, "primitive_poses", primitives.len(), at)?;
    for (i, (primitive, pose)) in primitives.iter().zip(primitive_poses).enumerate() {
        let (shape, given) = read_primitive(primitive, &at.join("primitives").index(i))?;
        let pose_at = at.join("primitive_poses").index(i);
        let mut part = Part::new(shape, object_pose * pose).map_err(|e| pose_at.error(e))?;
        part.given = given.map(std::sync::Arc::new);
        parts.push(part);
    }
    let meshes = optional_list(keys, "meshes", at)?;
    let mesh_poses = poses(keys, "mesh_poses", meshes.len(), at)?;
    for (i, (mesh, pose)) in meshes.iter().zip(mesh_poses).enumerate() {
        let mesh_at = at.join("meshes").index(i);
        let fields = mapping(
            mesh,
            &mesh_at,
            &["resource", "scale", "vertices", "triangles", "concave"],
        )?;
        if get(fields, "vertices").is_some() || get(fields, "triangles").is_some() {
            if get(fields, "resource").is_some() {
                return Err(
                    mesh_at.error("a mesh is a \"resource\" file or inline vertices and triangles, not both")
                );
            }
            if get(fields, "concave").is_some() {
                return Err(mesh_at
                    .error("\"concave\" applies to a \"resource\" mesh; an inline mesh is its convex hull"));
            }
            let (shape, given) = inline_mesh(fields, &mesh_at, &name)?;
            let pose_at = at.join("mesh_poses").index(i);
            let mut part = Part::new(shape, object_pose * pose).map_err(|e| pose_at.error(e))?;
            part.given = Some(std::sync::Arc::new(given));
            parts.push(part);
            continue;
        }
        let resource = match get(fields, "resource") {
            Some(r) => string(r, &mesh_at.join("resource"))?,
            None => return Err(mesh_at.error("the mesh has no \"resource\" (its file)")),
        };
        let scale = match get(fields, "scale") {
            Some(s) => numbers::<3>(s, &mesh_at.join("scale"))?,
            None => [1.0; 3],
        };
        let concave = match get(fields, "concave") {
            Some(c) => super::concave_key(c).map_err(|e| mesh_at.join("concave").error(e))?,
            None => crate::geometry::Concave::default(),
        };
        let path = resolver.resolve(resource).map_err(|e| obstacle_error(&name, e))?;
        let pose_at = at.join("mesh_poses").index(i);
        let pose = object_pose * pose;
        let pieces = Part::mesh(path, scale, concave, pose).map_err(|e| match e {
            Error::InvalidValue { .. } => pose_at.error(e),
            e => obstacle_error(&name, e),
        })?;
        for mut part in pieces {
            part.uri = resource.starts_with("package://").then(|| resource.to_string());
            parts.push(part);
        }
    }
    if parts.is_empty() {
        return Err(at.error("the object has no primitives and no meshes"));
    }
    Ok((name, parts))
}

/// The sides of the polygon around a cone's base: its hull holds the cone (the polygon's
/// inscribed circle is the base), never less.
const CONE_SIDES: usize = 32;

/// A cone of MoveIt's `[height, radius]` (its box centred, the tip up +z) as the convex hull of
/// its tip and a polygon around its base.
pub(super) fn cone(height: f64, radius: f64) -> Result<Shape> {
    if !(height > 0.0 && radius > 0.0) {
        return Err(Error::invalid(
            "cone size",
            height.min(radius),
            "must be positive",
        ));
    }
    let outer = radius / (std::f64::consts::PI / CONE_SIDES as f64).cos();
    let mut points: Vec<Point3<f64>> = (0..CONE_SIDES)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / CONE_SIDES as f64;
            Point3::new(outer * a.cos(), outer * a.sin(), -height / 2.0)
        })
        .collect();
    points.push(Point3::new(0.0, 0.0, height / 2.0));
    let hull = ConvexHull::from_points(&points, std::path::Path::new("<cone>"), [1.0; 3])?;
    Ok(Shape::convex_mesh(std::sync::Arc::new(hull)))
}

/// A `shape_msgs/Mesh` given inline: its vertices (`{x, y, z}` or `[x, y, z]`) and triangles
/// (`{vertex_indices: [a, b, c]}` or `[a, b, c]`), as the convex hull of the vertices the
/// triangles use.
fn inline_mesh(fields: &yaml_rust2::yaml::Hash, at: &At, name: &str) -> Result<(Shape, Given)> {
    let vertices_at = at.join("vertices");
    let vertices = optional_list(fields, "vertices", at)?
        .iter()
        .enumerate()
        .map(|(i, v)| components(v, &vertices_at.index(i), ["x", "y", "z"]))
        .collect::<Result<Vec<[f64; 3]>>>()?;
    let triangles_at = at.join("triangles");
    let triangles = optional_list(fields, "triangles", at)?
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let t_at = triangles_at.index(i);
            let indices = match t {
                Yaml::Hash(_) => {
                    let f = mapping(t, &t_at, &["vertex_indices"])?;
                    get(f, "vertex_indices")
                        .ok_or_else(|| t_at.error("the triangle has no vertex_indices"))?
                }
                other => other,
            };
            let [a, b, c] = numbers::<3>(indices, &t_at)?;
            let index = |v: f64| -> Result<u32> {
                if v.fract() == 0.0 && v >= 0.0 && (v as usize) < vertices.len() {
                    Ok(v as u32)
                } else {
                    Err(t_at.error(format!(
                        "{v} is not the index of one of the {} vertices",
                        vertices.len()
                    )))
                }
            };
            Ok([index(a)?, index(b)?, index(c)?])
        })
        .collect::<Result<Vec<[u32; 3]>>>()?;
    if triangles.is_empty() {
        return Err(at.error("the inline mesh has no triangles"));
    }
    mesh_hull(vertices, triangles, name)
}

/// The convex hull of the vertices `triangles` use (each index below `vertices.len()`), and
/// the mesh as given.
pub(super) fn mesh_hull(
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    name: &str,
) -> Result<(Shape, Given)> {
    let mut used: Vec<bool> = vec![false; vertices.len()];
    for t in &triangles {
        for &i in t {
            used[i as usize] = true;
        }
    }
    let points: Vec<Point3<f64>> = vertices
        .iter()
        .zip(&used)
        .filter(|(_, &u)| u)
        .map(|(v, _)| Point3::new(v[0], v[1], v[2]))
        .collect();
    let label = format!("<inline mesh of {name:?}>");
    let hull = ConvexHull::from_points(&points, std::path::Path::new(&label), [1.0; 3])
        .map_err(|e| obstacle_error(name, e))?;
    Ok((
        Shape::convex_mesh(std::sync::Arc::new(hull)),
        Given::Mesh { vertices, triangles },
    ))
}

fn read_primitive(primitive: &Yaml, at: &At) -> Result<(Shape, Option<Given>)> {
    let fields = mapping(primitive, at, &["type", "dimensions"])?;
    let kind = match get(fields, "type") {
        Some(Yaml::Integer(n)) => match n {
            1 => "box",
            2 => "sphere",
            3 => "cylinder",
            4 => "cone",
            _ => {
                return Err(at
                    .join("type")
                    .error(format!("{n} is not a SolidPrimitive type (1 to 4)")))
            }
        },
        Some(Yaml::String(s)) => match s.to_ascii_lowercase().as_str() {
            "box" => "box",
            "sphere" => "sphere",
            "cylinder" => "cylinder",
            "capsule" => "capsule",
            "cone" => "cone",
            _ => {
                return Err(at.join("type").error(format!(
                    "{s:?} is not one of box, sphere, cylinder, cone, capsule"
                )))
            }
        },
        Some(other) => {
            return Err(at
                .join("type")
                .error(format!("must be a name, got {}", describe(other))))
        }
        None => return Err(at.error("the primitive has no \"type\"")),
    };
    let dims = at.join("dimensions");
    let dimensions =
        get(fields, "dimensions").ok_or_else(|| at.error("the primitive has no \"dimensions\""))?;
    let mut given = None;
    let shape = match kind {
        "box" => Shape::cuboid(numbers::<3>(dimensions, &dims)?),
        "sphere" => Shape::sphere(numbers::<1>(dimensions, &dims)?[0]),
        "cylinder" => {
            let [height, radius] = numbers::<2>(dimensions, &dims)?;
            Shape::cylinder(radius, height)
        }
        "capsule" => {
            let [height, radius] = numbers::<2>(dimensions, &dims)?;
            Shape::capsule(radius, height)
        }
        _ => {
            let [height, radius] = numbers::<2>(dimensions, &dims)?;
            given = Some(Given::Cone { height, radius });
            cone(height, radius)
        }
    };
    shape.map(|shape| (shape, given)).map_err(|e| dims.error(e))
}

/// The `count` poses under `key`, which must be as many as the shapes they pose.
fn poses(keys: &yaml_rust2::yaml::Hash, key: &str, count: usize, at: &At) -> Result<Vec<Isometry3<f64>>> {
    let items = optional_list(keys, key, at)?;
    if items.len() != count {
        return Err(at.join(key).error(format!(
            "has {} poses for {count} {}",
            items.len(),
            key.trim_end_matches("_poses").to_string() + "s"
        )));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, p)| read_pose(p, &at.join(key).index(i)))
        .collect()
}

fn read_pose(pose: &Yaml, at: &At) -> Result<Isometry3<f64>> {
    let fields = mapping(pose, at, &["position", "orientation"])?;
    let [x, y, z] = match get(fields, "position") {
        Some(p) => components(p, &at.join("position"), ["x", "y", "z"])?,
        None => [0.0; 3],
    };
    let rotation = match get(fields, "orientation") {
        Some(o) => {
            let oat = at.join("orientation");
            rotation(components(o, &oat, ["x", "y", "z", "w"])?).map_err(|m| oat.error(m))?
        }
        None => UnitQuaternion::identity(),
    };
    Ok(Isometry3::from_parts(Translation3::new(x, y, z), rotation))
}

/// The rotation of a quaternion `[x, y, z, w]` as a scene file gives it: as written when its
/// norm is within 4 ulps of 1, normalised within 1e-3, the identity for all zeros (as MoveIt
/// reads it); otherwise the message of the error.
pub(super) fn rotation([qx, qy, qz, qw]: [f64; 4]) -> std::result::Result<UnitQuaternion<f64>, String> {
    let q = Quaternion::new(qw, qx, qy, qz);
    let norm = q.norm();
    if norm == 0.0 {
        Ok(UnitQuaternion::identity())
    } else if (norm - 1.0).abs() <= ROUND_TRIP_TOLERANCE {
        // A unit quaternion as written (by `to_file`, or a pickle): normalising it again
        // would move its last bits, and with them the answers of every solve.
        Ok(UnitQuaternion::new_unchecked(q))
    } else if (norm - 1.0).abs() <= QUATERNION_TOLERANCE {
        Ok(UnitQuaternion::from_quaternion(q))
    } else {
        Err(format!(
            "[{}, {}, {}, {}] has norm {}, but a rotation quaternion has norm 1",
            Num(qx),
            Num(qy),
            Num(qz),
            Num(qw),
            Num(norm)
        ))
    }
}

/// A list of N numbers, or a mapping with the N named keys.
fn components<const N: usize>(value: &Yaml, at: &At, names: [&str; N]) -> Result<[f64; N]> {
    if let Yaml::Hash(map) = value {
        let mut out = [0.0; N];
        for key in map.keys() {
            if !key.as_str().is_some_and(|k| names.contains(&k)) {
                return Err(at.error(format!(
                    "unknown key {}; expected {}",
                    describe(key),
                    names.join(", ")
                )));
            }
        }
        for (slot, name) in out.iter_mut().zip(names) {
            let field = map.get(&Yaml::String(name.to_string()));
            *slot = match field.and_then(as_number) {
                Some(v) => v,
                None => return Err(at.join(name).error("must be a finite number")),
            };
        }
        return Ok(out);
    }
    numbers::<N>(value, at)
}

fn numbers<const N: usize>(value: &Yaml, at: &At) -> Result<[f64; N]> {
    let parsed: Option<Vec<f64>> = value
        .as_vec()
        .and_then(|items| items.iter().map(as_number).collect());
    match parsed {
        Some(v) if v.len() == N => {
            let mut out = [0.0; N];
            out.copy_from_slice(&v);
            Ok(out)
        }
        _ => Err(at.error(format!(
            "must be a list of {N} finite numbers, got {}",
            describe(value)
        ))),
    }
}

fn as_number(value: &Yaml) -> Option<f64> {
    let number = match value {
        Yaml::Integer(i) => *i as f64,
        Yaml::Real(_) => value.as_f64()?,
        _ => return None,
    };
    number.is_finite().then_some(number)
}

fn mapping<'y>(value: &'y Yaml, at: &At, allowed: &[&str]) -> Result<&'y yaml_rust2::yaml::Hash> {
    let Yaml::Hash(map) = value else {
        return Err(at.error(format!("must be a mapping, got {}", describe(value))));
    };
    for key in map.keys() {
        if !key.as_str().is_some_and(|k| allowed.contains(&k)) {
            return Err(at.error(format!(
                "unknown key {}; expected one of {}",
                describe(key),
                allowed.join(", ")
            )));
        }
    }
    Ok(map)
}

fn get<'y>(map: &'y yaml_rust2::yaml::Hash, key: &str) -> Option<&'y Yaml> {
    map.get(&Yaml::String(key.to_string()))
}

fn string<'y>(value: &'y Yaml, at: &At) -> Result<&'y str> {
    value
        .as_str()
        .ok_or_else(|| at.error(format!("must be a string, got {}", describe(value))))
}

fn list<'y>(value: &'y Yaml, at: &At) -> Result<&'y [Yaml]> {
    match value {
        Yaml::Array(items) => Ok(items),
        Yaml::Null => Ok(&[]),
        _ => Err(at.error(format!("must be a list, got {}", describe(value)))),
    }
}

fn optional_list<'y>(map: &'y yaml_rust2::yaml::Hash, key: &str, at: &At) -> Result<&'y [Yaml]> {
    match get(map, key) {
        Some(value) => list(value, &at.join(key)),
        None => Ok(&[]),
    }
}
