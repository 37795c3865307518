//! Writing scene files (the format is in the module docs of `scene`).

use std::fmt::Write;
use std::path::Path;

use super::{Given, Part, Scene};
use crate::geometry::{Concave, ShapeKind};

/// The scene as YAML; mesh paths beneath `folder` are written relative to it.
pub(super) fn write(scene: &Scene, folder: Option<&Path>) -> String {
    let mut out = String::from("# basepose scene: collision objects, after moveit_msgs/CollisionObject\n");
    let _ = writeln!(out, "frame_id: {}", quote(scene.frame_id()));
    if scene.is_empty() {
        out.push_str("objects: []\n");
        return out;
    }
    out.push_str("objects:\n");
    for obstacle in scene.obstacles() {
        let _ = writeln!(out, "  - id: {}", quote(obstacle.name()));
        let is_cone = |p: &Part| matches!(p.given.as_deref(), Some(Given::Cone { .. }));
        let (meshes, primitives): (Vec<&Part>, Vec<&Part>) = obstacle
            .parts()
            .iter()
            .partition(|p| matches!(p.shape.kind(), ShapeKind::ConvexMesh { .. }) && !is_cone(p));
        if !primitives.is_empty() {
            out.push_str("    primitives:\n");
            for part in &primitives {
                let (kind, dimensions) = match (part.shape.kind(), part.given.as_deref()) {
                    (_, Some(&Given::Cone { height, radius })) => ("cone", vec![height, radius]),
                    (&ShapeKind::Box { size }, _) => ("box", size.to_vec()),
                    (&ShapeKind::Sphere { radius }, _) => ("sphere", vec![radius]),
                    (&ShapeKind::Cylinder { radius, length }, _) => ("cylinder", vec![length, radius]),
                    (&ShapeKind::Capsule { radius, length }, _) => ("capsule", vec![length, radius]),
                    (ShapeKind::ConvexMesh { .. }, _) => continue,
                };
                let _ = writeln!(
                    out,
                    "      - {{type: {kind}, dimensions: {}}}",
                    numbers_text(&dimensions)
                );
            }
            write_poses(&mut out, "primitive_poses", &primitives);
        }
        // The pieces of one decomposed mesh share their `Given`: the mesh is written once.
        let mut meshes = meshes;
        let mut seen: Vec<&std::sync::Arc<Given>> = Vec::new();
        meshes.retain(|p| match &p.given {
            Some(g) if matches!(**g, Given::MeshFile { .. }) => {
                let first = !seen.iter().any(|s| std::sync::Arc::ptr_eq(s, g));
                seen.push(g);
                first
            }
            _ => true,
        });
        if !meshes.is_empty() {
            out.push_str("    meshes:\n");
            for part in &meshes {
                if let Some(Given::Mesh { vertices, triangles }) = part.given.as_deref() {
                    let vertices: Vec<String> = vertices.iter().map(|v| numbers_text(v)).collect();
                    let triangles: Vec<String> = triangles
                        .iter()
                        .map(|t| format!("[{}, {}, {}]", t[0], t[1], t[2]))
                        .collect();
                    let _ = writeln!(
                        out,
                        "      - {{vertices: [{}], triangles: [{}]}}",
                        vertices.join(", "),
                        triangles.join(", ")
                    );
                    continue;
                }
                let ShapeKind::ConvexMesh { hull } = part.shape.kind() else {
                    continue;
                };
                let resource = match (&part.uri, folder) {
                    (Some(uri), _) => uri.clone(),
                    (None, Some(folder)) => {
                        let source = std::fs::canonicalize(hull.source())
                            .unwrap_or_else(|_| hull.source().to_path_buf());
                        source
                            .strip_prefix(folder)
                            .unwrap_or(&source)
                            .display()
                            .to_string()
                    }
                    (None, None) => std::path::absolute(hull.source())
                        .unwrap_or_else(|_| hull.source().to_path_buf())
                        .display()
                        .to_string(),
                };
                let concave = match part.given.as_deref() {
                    Some(Given::MeshFile { concave }) if *concave != Concave::default() => {
                        format!(", concave: {}", concave.as_str())
                    }
                    _ => String::new(),
                };
                let _ = writeln!(
                    out,
                    "      - {{resource: {}, scale: {}{concave}}}",
                    quote(&resource),
                    numbers_text(&hull.scale())
                );
            }
            write_poses(&mut out, "mesh_poses", &meshes);
        }
    }
    out
}

fn write_poses(out: &mut String, key: &str, parts: &[&Part]) {
    let _ = writeln!(out, "    {key}:");
    for part in parts {
        let t = part.pose.translation.vector;
        let q = part.pose.rotation.quaternion().coords; // x, y, z, w
        let _ = writeln!(
            out,
            "      - {{position: {}, orientation: {}}}",
            numbers_text(&[t.x, t.y, t.z]),
            numbers_text(&[q.x, q.y, q.z, q.w])
        );
    }
}

/// `[a, b, c]` with each number in the shortest form that reads back to the same `f64`.
fn numbers_text(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
    format!("[{}]", items.join(", "))
}

/// A YAML double-quoted string.
pub(super) fn quote(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
