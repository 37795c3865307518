//! MoveIt's `.scene` text format (the format is in the module docs of `scene`): read as
//! `PlanningScene::loadGeometryFromStream` reads it, written as `saveGeometryToStream` writes
//! it.

use std::fmt::Write;

use nalgebra::{Isometry3, Translation3};

use super::planning::{solid, Solid};
use super::read::{cone, mesh_hull, rotation};
use super::{Given, Part, Scene};
use crate::error::{Error, Result};
use crate::geometry::Shape;

/// The fewest bytes an item takes in the file, for bounding a count by the bytes left before
/// anything is read for it: a number and the whitespace after it take 2.
const NUMBER_BYTES: usize = 2;

/// The tokens of a `.scene` text (split at whitespace, as C++ streams read it), with the line
/// each is on.
struct Cursor<'a> {
    text: &'a str,
    pos: usize,
    /// The 1-based line `pos` is on.
    line: usize,
    origin: &'a str,
}

impl<'a> Cursor<'a> {
    fn error(&self, line: usize, message: impl std::fmt::Display) -> Error {
        Error::SceneFile {
            origin: self.origin.to_string(),
            message: format!("line {line}: {message}"),
        }
    }

    /// The rest of the current line (without its line break), moving past it.
    fn rest_of_line(&mut self) -> &'a str {
        let rest = &self.text[self.pos..];
        let (line, next) = match rest.find('\n') {
            Some(end) => (&rest[..end], self.pos + end + 1),
            None => (rest, self.text.len()),
        };
        if next > self.pos + line.len() {
            self.line += 1;
        }
        self.pos = next;
        line.strip_suffix('\r').unwrap_or(line)
    }

    fn skip_whitespace(&mut self) {
        let bytes = self.text.as_bytes();
        while let Some(&b) = bytes.get(self.pos) {
            if !b.is_ascii_whitespace() && b != 0x0b {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
    }

    /// The line the next token is on.
    fn next_line(&mut self) -> usize {
        self.skip_whitespace();
        self.line
    }

    /// The next token and its line, or the line the text ends on.
    fn token(&mut self) -> std::result::Result<(&'a str, usize), usize> {
        self.skip_whitespace();
        let start = self.pos;
        let bytes = self.text.as_bytes();
        while bytes
            .get(self.pos)
            .is_some_and(|&b| !b.is_ascii_whitespace() && b != 0x0b)
        {
            self.pos += 1;
        }
        if start == self.pos {
            Err(self.line)
        } else {
            Ok((&self.text[start..self.pos], self.line))
        }
    }

    /// The next token, or an error saying that `what` was expected where the text ends.
    fn expect(&mut self, what: &str) -> Result<(&'a str, usize)> {
        self.token()
            .map_err(|line| self.error(line, format!("expected {what}, but the file ends")))
    }

    fn number(&mut self, what: &str) -> Result<f64> {
        let (token, line) = self.expect(what)?;
        match token.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.error(
                line,
                format!("expected {what} (a finite number), got {}", shown(token)),
            )),
        }
    }

    fn numbers<const N: usize>(&mut self, what: &str) -> Result<[f64; N]> {
        let mut out = [0.0; N];
        for v in &mut out {
            *v = self.number(what)?;
        }
        Ok(out)
    }

    /// A count of items each at least `item_bytes` long, refused when that many cannot fit in
    /// the rest of the text (so that no crafted count makes the reader allocate or loop).
    fn count(&mut self, what: &str, item_bytes: usize) -> Result<(usize, usize)> {
        let (token, line) = self.expect(what)?;
        let count = token
            .bytes()
            .all(|b| b.is_ascii_digit())
            .then(|| token.parse::<usize>().ok())
            .flatten()
            .ok_or_else(|| {
                self.error(
                    line,
                    format!("expected {what} (a whole number), got {}", shown(token)),
                )
            })?;
        let left = self.text.len() - self.pos;
        if count > left / item_bytes {
            return Err(self.error(
                line,
                format!("{what} is {count}, more than the {left} bytes left in the file can hold"),
            ));
        }
        Ok((count, line))
    }

    /// A pose as MoveIt writes it: `x y z` and the quaternion `x y z w`.
    fn pose(&mut self, what: &str) -> Result<Isometry3<f64>> {
        let [x, y, z] = self.numbers::<3>(&format!("the position x y z of {what}"))?;
        let line = self.next_line();
        let q = self.numbers::<4>(&format!("the orientation quaternion x y z w of {what}"))?;
        let rotation =
            rotation(q).map_err(|m| self.error(line, format!("the orientation of {what}: {m}")))?;
        Ok(Isometry3::from_parts(Translation3::new(x, y, z), rotation))
    }
}

/// A token for a message: quoted, cut short when long.
fn shown(token: &str) -> String {
    match token.char_indices().nth(40) {
        Some((end, _)) => format!("{:?}...", &token[..end]),
        None => format!("{token:?}"),
    }
}

/// Whether the file carries object poses and subframes, decided as MoveIt decides it: the
/// line after the first that starts with `*` holds a position (numbers apart) in the newer
/// format and the number of shapes in the older.
fn newer_format(text: &str) -> bool {
    let mut lines = text.lines().skip(1).skip_while(|l| !l.starts_with('*'));
    lines.next();
    lines
        .next()
        .is_some_and(|l| l.trim().contains(|c: char| c.is_ascii_whitespace()))
}

pub(super) fn read_in_frames(text: &str, origin: &str, frames: &[(String, Isometry3<f64>)]) -> Result<Scene> {
    if let Some((frame, _)) = frames.first() {
        return Err(Error::SceneFile {
            origin: origin.to_string(),
            message: format!(
                "a .scene file names no frames (its objects are in MoveIt's planning frame, which is the scene's), so frames (here {frame:?}) do not apply to it"
            ),
        });
    }
    let newer = newer_format(text);
    let mut cursor = Cursor {
        text,
        pos: 0,
        line: 1,
        origin,
    };
    let mut scene = Scene::new();
    scene.set_name(cursor.rest_of_line());
    loop {
        let (marker, line) = cursor.expect("\"* <id>\" (an object) or \".\" (the end of the scene)")?;
        match marker {
            "." => return Ok(scene),
            "*" => read_object(&mut cursor, &mut scene, line, newer)?,
            other => {
                return Err(cursor.error(
                    line,
                    format!(
                        "expected \"* <id>\" (an object) or \".\" (the end of the scene), got {}",
                        shown(other)
                    ),
                ))
            }
        }
    }
}

fn read_object(cursor: &mut Cursor, scene: &mut Scene, line: usize, newer: bool) -> Result<()> {
    let id = cursor.rest_of_line().trim();
    if id.is_empty() {
        return Err(cursor.error(line, "expected the object's id after \"*\""));
    }
    let object = format!("object {id:?}");
    let object_pose = if newer {
        cursor.pose(&object)?
    } else {
        Isometry3::identity()
    };
    // A shape is at least its type, a dimension, a pose and a colour: 13 tokens.
    let (count, count_line) =
        cursor.count(&format!("the number of shapes of {object}"), 13 * NUMBER_BYTES)?;
    let mut parts = Vec::new();
    for i in 0..count {
        let what = format!("shape {i} of {object}");
        let (kind, kind_line) = cursor.expect(&format!("the type of {what}"))?;
        let (shape, given) = read_shape(cursor, kind, kind_line, &what, id)?;
        let pose_line = cursor.next_line();
        let pose = cursor.pose(&what)?;
        cursor.numbers::<4>(&format!("the colour r g b a of {what}"))?;
        let mut part = Part::new(shape, object_pose * pose)
            .map_err(|e| cursor.error(pose_line, format!("the pose of {what}: {e}")))?;
        part.given = given.map(std::sync::Arc::new);
        parts.push(part);
    }
    if newer {
        // A subframe is at least its name and a pose: 8 tokens.
        let (count, _) = cursor.count(&format!("the number of subframes of {object}"), 8 * NUMBER_BYTES)?;
        for i in 0..count {
            cursor.expect(&format!("the name of subframe {i} of {object}"))?;
            cursor.pose(&format!("subframe {i} of {object}"))?;
        }
    }
    if parts.is_empty() {
        return Err(cursor.error(
            count_line,
            format!("{object} has no shapes; an obstacle has at least one"),
        ));
    }
    scene.add_obstacle(id, parts).map_err(|e| cursor.error(line, e))
}

/// The shape of `kind` whose dimensions follow, as geometric_shapes writes them.
fn read_shape(
    cursor: &mut Cursor,
    kind: &str,
    line: usize,
    what: &str,
    id: &str,
) -> Result<(Shape, Option<Given>)> {
    let dims_line = cursor.next_line();
    let invalid = |cursor: &Cursor, e: Error| cursor.error(dims_line, format!("the size of {what}: {e}"));
    let shape = match kind {
        "box" => {
            let size = cursor.numbers::<3>(&format!("the sizes x y z of {what} (a box)"))?;
            Shape::cuboid(size).map_err(|e| invalid(cursor, e))?
        }
        "sphere" => {
            let [radius] = cursor.numbers::<1>(&format!("the radius of {what} (a sphere)"))?;
            Shape::sphere(radius).map_err(|e| invalid(cursor, e))?
        }
        "cylinder" => {
            let [radius, length] = cursor.numbers::<2>(&format!("the radius and length of {what} (a cylinder)"))?;
            Shape::cylinder(radius, length).map_err(|e| invalid(cursor, e))?
        }
        "cone" => {
            let [radius, height] = cursor.numbers::<2>(&format!("the radius and length of {what} (a cone)"))?;
            let shape = cone(height, radius).map_err(|e| invalid(cursor, e))?;
            return Ok((shape, Some(Given::Cone { height, radius })));
        }
        "mesh" => return read_mesh(cursor, what, id, line).map(|(shape, given)| (shape, Some(given))),
        "plane" => {
            return Err(cursor.error(
                line,
                format!(
                    "{what} is a plane, which is unbounded: basepose keeps a robot clear of bounded obstacles only; give the floor or wall as a thin box instead"
                ),
            ))
        }
        other => {
            return Err(cursor.error(
                line,
                format!(
                    "expected the type of {what} (box, sphere, cylinder, cone or mesh), got {}",
                    shown(other)
                ),
            ))
        }
    };
    Ok((shape, None))
}

fn read_mesh(cursor: &mut Cursor, what: &str, id: &str, line: usize) -> Result<(Shape, Given)> {
    let (vertex_count, _) = cursor.count(
        &format!("the number of vertices of {what} (a mesh)"),
        3 * NUMBER_BYTES,
    )?;
    let (triangle_count, _) = cursor.count(
        &format!("the number of triangles of {what} (a mesh)"),
        3 * NUMBER_BYTES,
    )?;
    let mut vertices = Vec::new();
    for i in 0..vertex_count {
        vertices.push(cursor.numbers::<3>(&format!("vertex {i} x y z of {what}"))?);
    }
    let mut triangles = Vec::new();
    for i in 0..triangle_count {
        let mut triangle = [0u32; 3];
        for slot in &mut triangle {
            let what = format!("the vertex indices of triangle {i} of {what}");
            let (token, line) = cursor.expect(&what)?;
            *slot = token
                .parse::<u32>()
                .ok()
                .filter(|&v| (v as usize) < vertex_count)
                .ok_or_else(|| {
                    cursor.error(
                        line,
                        format!(
                            "expected {what} (each one of the {vertex_count} vertices, from 0), got {}",
                            shown(token)
                        ),
                    )
                })?;
        }
        triangles.push(triangle);
    }
    if triangles.is_empty() {
        return Err(cursor.error(cursor.line, format!("{what} is a mesh without triangles")));
    }
    mesh_hull(vertices, triangles, id).map_err(|e| {
        let e = match e {
            Error::InvalidObstacle { source, .. } => *source,
            e => e,
        };
        cursor.error(line, format!("{what}: {e}"))
    })
}

/// The scene as MoveIt's `saveGeometryToStream` writes it (the newer format: object poses and
/// subframes), each obstacle at the identity with its parts at their poses, every number in
/// the shortest form that reads back to the same `f64`, colours `0 0 0 0` (none).
pub(super) fn write(scene: &Scene) -> Result<String> {
    let mut out = String::new();
    let _ = writeln!(out, "{}", scene.name());
    for obstacle in scene.obstacles() {
        let name = obstacle.name();
        if name.is_empty() || name.trim() != name || name.contains(['\n', '\r']) {
            return Err(super::obstacle_error(
                name,
                Error::Shape {
                    what: "its name",
                    expected: "one line, not empty and without surrounding whitespace (a .scene file holds it on the line of its \"*\")".to_string(),
                    actual: format!("{name:?}"),
                },
            ));
        }
        let _ = writeln!(
            out,
            "* {}\n0 0 0\n0 0 0 1\n{}",
            obstacle.name(),
            obstacle.parts().len()
        );
        for part in obstacle.parts() {
            match solid(obstacle, part, "MoveIt .scene file")? {
                Solid::Box(size) => line(&mut out, "box", &size),
                Solid::Sphere(radius) => line(&mut out, "sphere", &[radius]),
                Solid::Cylinder { radius, length } => line(&mut out, "cylinder", &[radius, length]),
                Solid::Cone { height, radius } => line(&mut out, "cone", &[radius, height]),
                Solid::Mesh { vertices, triangles } => {
                    let _ = writeln!(out, "mesh\n{} {}", vertices.len(), triangles.len());
                    for v in vertices.iter() {
                        let _ = writeln!(out, "{:?} {:?} {:?}", v[0], v[1], v[2]);
                    }
                    for t in triangles {
                        let _ = writeln!(out, "{} {} {}", t[0], t[1], t[2]);
                    }
                }
            }
            let t = part.pose.translation.vector;
            let q = part.pose.rotation.quaternion().coords; // x, y, z, w
            let _ = writeln!(
                out,
                "{:?} {:?} {:?}\n{:?} {:?} {:?} {:?}\n0 0 0 0",
                t.x, t.y, t.z, q.x, q.y, q.z, q.w
            );
        }
        out.push_str("0\n");
    }
    out.push_str(".\n");
    Ok(out)
}

fn line(out: &mut String, kind: &str, values: &[f64]) {
    let values: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
    let _ = writeln!(out, "{kind}\n{}", values.join(" "));
}
