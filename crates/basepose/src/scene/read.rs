//! Reading scene files (the format is in the module docs of `scene`).

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use yaml_rust2::Yaml;

use super::{obstacle_error, Part, Scene};
use crate::error::{Error, Num, Result};
use crate::geometry::{Shape, UriResolver};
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

pub(super) fn read(text: &str, origin: &str, resolver: &UriResolver) -> Result<Scene> {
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
    let top = mapping(doc, &at, &["frame_id", "objects"])?;
    if let Some(value) = get(top, "frame_id") {
        scene.set_frame_id(string(value, &at.join("frame_id"))?);
    }
    let frame = scene.frame_id().to_string();
    let objects = match get(top, "objects") {
        None => return Ok(scene),
        Some(value) => list(value, &at.join("objects"))?,
    };
    for (i, object) in objects.iter().enumerate() {
        let at = at.join("objects").index(i);
        let (name, parts) = read_object(object, &at, &frame, resolver)?;
        scene.add_obstacle(&name, parts)?;
    }
    Ok(scene)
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

fn read_object(object: &Yaml, at: &At, frame: &str, resolver: &UriResolver) -> Result<(String, Vec<Part>)> {
    let keys = mapping(object, at, OBJECT_KEYS)?;
    let name = match get(keys, "id") {
        Some(id) => string(id, &at.join("id"))?.to_string(),
        None => return Err(at.error("the object has no \"id\"")),
    };
    let at = &At {
        origin: at.origin,
        path: format!("{} (id {name:?})", at.path),
    };
    if let Some(header) = get(keys, "header") {
        let header_at = at.join("header");
        let fields = mapping(header, &header_at, &["frame_id", "stamp", "seq"])?;
        if let Some(id) = get(fields, "frame_id") {
            let id = string(id, &header_at.join("frame_id"))?;
            if id != frame && !id.is_empty() {
                return Err(header_at.error(format!(
                    "frame_id is {id:?}, but the scene is in {frame:?}; basepose does not transform between frames"
                )));
            }
        }
    }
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
        Some(pose) => read_pose(pose, &at.join("pose"))?,
        None => Isometry3::identity(),
    };
    let mut parts = Vec::new();
    let primitives = optional_list(keys, "primitives", at)?;
    let primitive_poses = poses(keys, "primitive_poses", primitives.len(), at)?;
    for (i, (primitive, pose)) in primitives.iter().zip(primitive_poses).enumerate() {
        let shape = read_primitive(primitive, &at.join("primitives").index(i))?;
        let pose_at = at.join("primitive_poses").index(i);
        parts.push(Part::new(shape, object_pose * pose).map_err(|e| pose_at.error(e))?);
    }
    let meshes = optional_list(keys, "meshes", at)?;
    let mesh_poses = poses(keys, "mesh_poses", meshes.len(), at)?;
    for (i, (mesh, pose)) in meshes.iter().zip(mesh_poses).enumerate() {
        let mesh_at = at.join("meshes").index(i);
        let fields = mapping(mesh, &mesh_at, &["resource", "scale", "vertices", "triangles"])?;
        if get(fields, "vertices").is_some() || get(fields, "triangles").is_some() {
            return Err(
                mesh_at.error("inline mesh triangles are not read; name a mesh file with \"resource\"")
            );
        }
        let resource = match get(fields, "resource") {
            Some(r) => string(r, &mesh_at.join("resource"))?,
            None => return Err(mesh_at.error("the mesh has no \"resource\" (its file)")),
        };
        let scale = match get(fields, "scale") {
            Some(s) => numbers::<3>(s, &mesh_at.join("scale"))?,
            None => [1.0; 3],
        };
        let shape = resolver
            .resolve(resource)
            .and_then(|path| Shape::mesh_file(path, scale))
            .map_err(|e| obstacle_error(&name, e))?;
        let pose_at = at.join("mesh_poses").index(i);
        let mut part = Part::new(shape, object_pose * pose).map_err(|e| pose_at.error(e))?;
        part.uri = resource.starts_with("package://").then(|| resource.to_string());
        parts.push(part);
    }
    if parts.is_empty() {
        return Err(at.error("the object has no primitives and no meshes"));
    }
    Ok((name, parts))
}

fn read_primitive(primitive: &Yaml, at: &At) -> Result<Shape> {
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
                    .error(format!("{n} is not a SolidPrimitive type (1 to 3)")))
            }
        },
        Some(Yaml::String(s)) => match s.to_ascii_lowercase().as_str() {
            "box" => "box",
            "sphere" => "sphere",
            "cylinder" => "cylinder",
            "capsule" => "capsule",
            "cone" => "cone",
            _ => {
                return Err(at
                    .join("type")
                    .error(format!("{s:?} is not one of box, sphere, cylinder, capsule")))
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
        _ => return Err(at.join("type").error("cones are not supported")),
    };
    shape.map_err(|e| dims.error(e))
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
            let [qx, qy, qz, qw] = components(o, &oat, ["x", "y", "z", "w"])?;
            let q = Quaternion::new(qw, qx, qy, qz);
            let norm = q.norm();
            if norm == 0.0 {
                UnitQuaternion::identity()
            } else if (norm - 1.0).abs() <= ROUND_TRIP_TOLERANCE {
                // A unit quaternion as written (by `to_file`, or a pickle): normalising it again
                // would move its last bits, and with them the answers of every solve.
                UnitQuaternion::new_unchecked(q)
            } else if (norm - 1.0).abs() <= QUATERNION_TOLERANCE {
                UnitQuaternion::from_quaternion(q)
            } else {
                return Err(oat.error(format!(
                    "[{}, {}, {}, {}] has norm {}, but a rotation quaternion has norm 1",
                    Num(qx),
                    Num(qy),
                    Num(qz),
                    Num(qw),
                    Num(norm)
                )));
            }
        }
        None => UnitQuaternion::identity(),
    };
    Ok(Isometry3::from_parts(Translation3::new(x, y, z), rotation))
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
