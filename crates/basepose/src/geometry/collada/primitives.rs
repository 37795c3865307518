//! The polygons of a COLLADA `<geometry>`: its `<vertices>`' positions and its primitives'
//! triangles (see the parent module for what is read).

use std::collections::HashMap;
use std::rc::Rc;

use nalgebra::Point3;
use roxmltree::{Node, NodeId};

use super::{child, describe, LocalName};
use crate::geometry::mesh::parse_number;

/// The positions and triangles of one `<geometry>`, in its own frame.
pub(super) struct Geometry {
    pub(super) positions: Vec<Point3<f64>>,
    pub(super) triangles: Vec<[u32; 3]>,
}
/// The numbers of each `<float_array>` read so far.
pub(super) type Arrays = HashMap<NodeId, Rc<[f64]>>;

/// The whitespace-separated finite numbers of an element's text.
pub(super) fn floats(node: Node) -> Result<Vec<f64>, String> {
    node.text()
        .unwrap_or_default()
        .split_whitespace()
        .map(|w| parse_number(w).map_err(|e| format!("{}: {e}", describe(node))))
        .collect()
}

/// The whitespace-separated indices of an element's text.
fn indices(node: Node) -> Result<Vec<u32>, String> {
    node.text()
        .unwrap_or_default()
        .split_whitespace()
        .map(|w| {
            w.parse::<u32>()
                .map_err(|_| format!("{}: {w:?} is not an index", describe(node)))
        })
        .collect()
}

/// The positions and triangles of a `<geometry>` (none when it holds no `<mesh>`).
pub(super) fn read_geometry<'a>(
    geometry: Node<'a, 'a>,
    ids: &HashMap<&str, Node<'a, 'a>>,
    arrays: &mut Arrays,
) -> Result<Geometry, String> {
    let Some(mesh) = child(geometry, "mesh") else {
        return Ok(Geometry {
            positions: Vec::new(),
            triangles: Vec::new(),
        });
    };
    let mut positions: Option<(roxmltree::NodeId, Vec<Point3<f64>>)> = None;
    let mut triangles = Vec::new();
    for primitive in mesh.children().filter(Node::is_element) {
        let kind = primitive.tag_name().name();
        if !matches!(
            kind,
            "triangles" | "polylist" | "polygons" | "trifans" | "tristrips"
        ) {
            continue;
        }
        let inputs: Vec<Node> = primitive
            .children()
            .filter(|n| n.has_tag_name_local("input"))
            .collect();
        let mut stride = 1usize;
        let mut vertex = None;
        for input in &inputs {
            let offset: usize = input
                .attribute("offset")
                .unwrap_or("0")
                .parse()
                .map_err(|_| format!("{}: an <input> offset is not an index", describe(primitive)))?;
            stride = stride.max(offset.saturating_add(1));
            if input.attribute("semantic") == Some("VERTEX") {
                vertex = Some((offset, input.attribute("source").unwrap_or_default()));
            }
        }
        let Some((offset, source)) = vertex else {
            return Err(format!(
                "{} in {} has no VERTEX input",
                describe(primitive),
                describe(geometry)
            ));
        };
        let vertices = lookup(ids, source, "vertices", geometry)?;
        if positions.as_ref().map_or(true, |(id, _)| *id != vertices.id()) {
            if positions.is_some() {
                return Err(format!("{} uses two <vertices> elements", describe(geometry)));
            }
            positions = Some((vertices.id(), read_positions(vertices, ids, arrays)?));
        }
        let count = positions.as_ref().map_or(0, |(_, p)| p.len());
        let corner = |p: &[u32], k: usize| -> Result<u32, String> {
            let index = p[k * stride + offset];
            if (index as usize) < count {
                Ok(index)
            } else {
                Err(format!(
                    "{} in {} uses vertex {index}, but its source has {count} positions",
                    describe(primitive),
                    describe(geometry)
                ))
            }
        };
        let lists: Vec<Node> = if kind == "polygons" {
            // A <ph>'s outer boundary is its <p>; its <h> holes do not change the hull.
            primitive
                .children()
                .flat_map(|n| {
                    if n.has_tag_name_local("ph") {
                        child(n, "p")
                    } else {
                        Some(n)
                    }
                })
                .filter(|n| n.has_tag_name_local("p"))
                .collect()
        } else {
            primitive
                .children()
                .filter(|n| n.has_tag_name_local("p"))
                .collect()
        };
        let vcount = match child(primitive, "vcount") {
            Some(v) if kind == "polylist" => Some(indices(v)?),
            _ => None,
        };
        for list in lists {
            let p = indices(list)?;
            if p.len() % stride != 0 {
                return Err(format!(
                    "{} has {} indices, not a multiple of its {stride} inputs",
                    describe(list),
                    p.len()
                ));
            }
            let corners = p.len() / stride;
            let polygon = |start: usize, n: usize, out: &mut Vec<[u32; 3]>| -> Result<(), String> {
                for k in 1..n.saturating_sub(1) {
                    out.push([
                        corner(&p, start)?,
                        corner(&p, start + k)?,
                        corner(&p, start + k + 1)?,
                    ]);
                }
                Ok(())
            };
            match kind {
                "triangles" => {
                    if corners % 3 != 0 {
                        return Err(format!(
                            "{} has {corners} corners, not a multiple of 3",
                            describe(list)
                        ));
                    }
                    for t in 0..corners / 3 {
                        polygon(3 * t, 3, &mut triangles)?;
                    }
                }
                "polylist" => {
                    let counts = vcount.as_deref().unwrap_or_default();
                    let total: u64 = counts.iter().map(|&c| u64::from(c)).sum();
                    if total != corners as u64 {
                        return Err(format!(
                            "{}: <vcount> adds up to {total} corners, but <p> has {corners}",
                            describe(primitive)
                        ));
                    }
                    let mut start = 0;
                    for &n in counts {
                        polygon(start, n as usize, &mut triangles)?;
                        start += n as usize;
                    }
                }
                "polygons" | "trifans" => polygon(0, corners, &mut triangles)?,
                _ => {
                    // tristrips: every three consecutive corners, alternating orientation.
                    for k in 0..corners.saturating_sub(2) {
                        let (a, b) = if k % 2 == 0 { (k, k + 1) } else { (k + 1, k) };
                        triangles.push([corner(&p, a)?, corner(&p, b)?, corner(&p, k + 2)?]);
                    }
                }
            }
        }
    }
    Ok(Geometry {
        positions: positions.map(|(_, p)| p).unwrap_or_default(),
        triangles,
    })
}

/// The element of kind `what` that `url` (`#id`) names, for a message about `from`.
fn lookup<'a>(
    ids: &HashMap<&str, Node<'a, 'a>>,
    url: &str,
    what: &str,
    from: Node,
) -> Result<Node<'a, 'a>, String> {
    ids.get(url.strip_prefix('#').unwrap_or(url))
        .filter(|n| n.has_tag_name_local(what))
        .copied()
        .ok_or_else(|| {
            format!(
                "{} refers to {url:?}, which is no <{what}> of the file",
                describe(from)
            )
        })
}

/// The positions of a `<vertices>` element: its POSITION `<source>`, through the accessor. The
/// array is parsed once however many sources read it (each through its own accessor).
fn read_positions<'a>(
    vertices: Node<'a, 'a>,
    ids: &HashMap<&str, Node<'a, 'a>>,
    arrays: &mut Arrays,
) -> Result<Vec<Point3<f64>>, String> {
    let source = vertices
        .children()
        .find(|n| n.has_tag_name_local("input") && n.attribute("semantic") == Some("POSITION"))
        .and_then(|n| n.attribute("source"))
        .ok_or_else(|| format!("{} has no POSITION input", describe(vertices)))?;
    let source = lookup(ids, source, "source", vertices)?;
    let accessor = child(source, "technique_common").and_then(|t| child(t, "accessor"));
    let array = match accessor.and_then(|a| a.attribute("source")) {
        Some(url) => ids
            .get(url.strip_prefix('#').unwrap_or(url))
            .filter(|n| n.has_tag_name_local("float_array"))
            .copied(),
        None => child(source, "float_array"),
    }
    .ok_or_else(|| format!("{} has no <float_array> of positions", describe(source)))?;
    let values = match arrays.get(&array.id()) {
        Some(values) => Rc::clone(values),
        None => {
            let values: Rc<[f64]> = floats(array)?.into();
            arrays.insert(array.id(), Rc::clone(&values));
            values
        }
    };
    let attribute = |name: &str, default: usize| -> Result<usize, String> {
        match accessor.and_then(|a| a.attribute(name)) {
            None => Ok(default),
            Some(v) => v
                .parse()
                .map_err(|_| format!("{}: accessor {name} {v:?} is not a count", describe(source))),
        }
    };
    let stride = attribute("stride", 3)?;
    let offset = attribute("offset", 0)?;
    let count = attribute("count", values.len().saturating_sub(offset) / stride.max(1))?;
    if stride < 3 {
        return Err(format!(
            "{}: positions need a stride of at least 3, got {stride}",
            describe(source)
        ));
    }
    let needed = count
        .checked_mul(stride)
        .and_then(|n| n.checked_add(offset))
        .filter(|&n| count == 0 || n - stride + 3 <= values.len());
    if needed.is_none() {
        return Err(format!(
            "{}: the accessor reads {count} positions of stride {stride} from offset {offset}, but the array holds {} numbers",
            describe(source),
            values.len()
        ));
    }
    Ok((0..count)
        .map(|i| {
            let at = offset + i * stride;
            Point3::new(values[at], values[at + 1], values[at + 2])
        })
        .collect())
}
