//! Writing a scene as a `moveit_msgs/PlanningScene` YAML document (the format is in the module
//! docs of `scene`), and the shapes MoveIt's formats hold.

use std::borrow::Cow;
use std::fmt::Write;

use super::{Given, Obstacle, Part, Scene};
use crate::error::{Error, Result};
use crate::geometry::ShapeKind;

/// A part's shape as MoveIt holds it: a `shape_msgs/SolidPrimitive` or an inline mesh.
pub(super) enum Solid<'a> {
    Box([f64; 3]),
    Sphere(f64),
    Cylinder {
        radius: f64,
        length: f64,
    },
    Cone {
        height: f64,
        radius: f64,
    },
    Mesh {
        vertices: Cow<'a, [[f64; 3]]>,
        triangles: &'a [[u32; 3]],
    },
}

/// The part's shape in MoveIt's terms: an inline mesh as it was given, a mesh file as its
/// convex hull (the obstacle basepose checks); a capsule is an error naming the obstacle.
pub(super) fn solid<'a>(obstacle: &Obstacle, part: &'a Part, format: &'static str) -> Result<Solid<'a>> {
    Ok(match (part.shape.kind(), part.given.as_deref()) {
        (_, Some(&Given::Cone { height, radius })) => Solid::Cone { height, radius },
        (_, Some(Given::Mesh { vertices, triangles })) => Solid::Mesh {
            vertices: Cow::Borrowed(vertices),
            triangles,
        },
        (&ShapeKind::Box { size }, _) => Solid::Box(size),
        (&ShapeKind::Sphere { radius }, _) => Solid::Sphere(radius),
        (&ShapeKind::Cylinder { radius, length }, _) => Solid::Cylinder { radius, length },
        (ShapeKind::Capsule { .. }, _) => {
            return Err(Error::SceneFormatShape {
                obstacle: obstacle.name().to_string(),
                shape: "capsule",
                format,
            })
        }
        (ShapeKind::ConvexMesh { hull }, _) => Solid::Mesh {
            vertices: Cow::Owned(hull.vertices().iter().map(|p| [p.x, p.y, p.z]).collect()),
            triangles: hull.triangles(),
        },
    })
}

/// The scene as a `moveit_msgs/PlanningScene` diff: its name, the robot state (when there is
/// one), the scene frame's transform to itself (as MoveIt writes its planning frame's), and
/// one collision object per obstacle in the scene's frame, its parts at their poses.
pub(super) fn write(scene: &Scene) -> Result<String> {
    const FORMAT: &str = "moveit_msgs/PlanningScene";
    let mut out = String::from("# moveit_msgs/PlanningScene, written by basepose\n");
    let _ = writeln!(out, "name: {}", quote(scene.name()));
    if !scene.robot_state().is_empty() {
        let (names, positions): (Vec<String>, Vec<String>) = scene
            .robot_state()
            .iter()
            .map(|(name, value)| (quote(name), number(*value)))
            .unzip();
        out.push_str("robot_state:\n  joint_state:\n");
        let _ = writeln!(out, "    name: [{}]", names.join(", "));
        let _ = writeln!(out, "    position: [{}]", positions.join(", "));
        out.push_str("  is_diff: true\n");
    }
    let frame = quote(scene.frame_id());
    let _ = writeln!(
        out,
        "fixed_frame_transforms:\n  - header: {{frame_id: {frame}}}\n    child_frame_id: {frame}\n    transform: {{translation: {{x: 0.0, y: 0.0, z: 0.0}}, rotation: {{x: 0.0, y: 0.0, z: 0.0, w: 1.0}}}}"
    );
    if scene.is_empty() {
        out.push_str("world:\n  collision_objects: []\n");
    } else {
        out.push_str("world:\n  collision_objects:\n");
    }
    for obstacle in scene.obstacles() {
        let _ = writeln!(out, "    - header: {{frame_id: {frame}}}");
        let _ = writeln!(out, "      id: {}", quote(obstacle.name()));
        out.push_str("      pose: {position: {x: 0.0, y: 0.0, z: 0.0}, orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}}\n");
        let mut primitives = Vec::new();
        let mut meshes = Vec::new();
        for part in obstacle.parts() {
            match solid(obstacle, part, FORMAT)? {
                Solid::Mesh { vertices, triangles } => meshes.push((part, vertices, triangles)),
                primitive => primitives.push((part, primitive)),
            }
        }
        if !primitives.is_empty() {
            out.push_str("      primitives:\n");
            for (_, primitive) in &primitives {
                let (kind, dimensions) = match *primitive {
                    Solid::Box(size) => (1, size.to_vec()),
                    Solid::Sphere(radius) => (2, vec![radius]),
                    Solid::Cylinder { radius, length } => (3, vec![length, radius]),
                    Solid::Cone { height, radius } => (4, vec![height, radius]),
                    Solid::Mesh { .. } => continue,
                };
                let _ = writeln!(
                    out,
                    "        - {{type: {kind}, dimensions: {}}}",
                    list(&dimensions)
                );
            }
            out.push_str("      primitive_poses:\n");
            for (part, _) in &primitives {
                let _ = writeln!(out, "        - {}", pose(part));
            }
        }
        if !meshes.is_empty() {
            out.push_str("      meshes:\n");
            for (_, vertices, triangles) in &meshes {
                out.push_str("        - vertices:\n");
                for v in vertices.iter() {
                    let _ = writeln!(
                        out,
                        "            - {{x: {}, y: {}, z: {}}}",
                        number(v[0]),
                        number(v[1]),
                        number(v[2])
                    );
                }
                out.push_str("          triangles:\n");
                for t in triangles.iter() {
                    let _ = writeln!(
                        out,
                        "            - {{vertex_indices: [{}, {}, {}]}}",
                        t[0], t[1], t[2]
                    );
                }
            }
            out.push_str("      mesh_poses:\n");
            for (part, _, _) in &meshes {
                let _ = writeln!(out, "        - {}", pose(part));
            }
        }
        out.push_str("      operation: 0\n");
    }
    out.push_str("is_diff: true\n");
    Ok(out)
}

/// A `geometry_msgs/Pose` in the message's mapping form.
fn pose(part: &Part) -> String {
    let t = part.pose.translation.vector;
    let q = part.pose.rotation.quaternion().coords; // x, y, z, w
    format!(
        "{{position: {{x: {}, y: {}, z: {}}}, orientation: {{x: {}, y: {}, z: {}, w: {}}}}}",
        number(t.x),
        number(t.y),
        number(t.z),
        number(q.x),
        number(q.y),
        number(q.z),
        number(q.w)
    )
}

fn list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|&v| number(v)).collect();
    format!("[{}]", items.join(", "))
}

/// The shortest text that reads back to the same `f64`, in a form YAML 1.1 readers (PyYAML,
/// which ROS's tools use) take for a float too: a point in the mantissa and a signed exponent
/// (`1.0e-05`, not `1e-5`).
pub(super) fn number(value: f64) -> String {
    let text = format!("{value:?}");
    match text.split_once('e') {
        Some((mantissa, exponent)) => {
            let mantissa = if mantissa.contains('.') {
                mantissa.to_string()
            } else {
                format!("{mantissa}.0")
            };
            let exponent = exponent
                .strip_prefix('-')
                .map_or_else(|| format!("+{exponent}"), |e| format!("-{e}"));
            format!("{mantissa}e{exponent}")
        }
        None => text,
    }
}

/// A YAML double-quoted string.
fn quote(text: &str) -> String {
    super::write::quote(text)
}
