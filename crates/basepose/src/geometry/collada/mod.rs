//! COLLADA (`.dae`) geometry, read with `roxmltree`.
//!
//! Each `<geometry>` that the visual scene instances (`<visual_scene>` -> `<node>`, nested ->
//! `<instance_geometry url="#id">`, also through `<instance_node>`) contributes its `<mesh>`'s
//! polygons, with the vertices moved by the node transforms above it: `<matrix>` (row-major),
//! `<translate>`, `<rotate>` (axis and degrees) and `<scale>`, composed in document order, each
//! node's after its parent's. The asset's `<up_axis>` and `<unit>` are ignored, as RViz and
//! MoveIt ignore them. A file whose visual scene instances no geometry yields every geometry
//! untransformed.
//!
//! A primitive's `<input semantic="VERTEX" offset>` names the `<vertices>` whose `POSITION`
//! `<source>` holds the positions (a `float_array` read through its `<accessor>`'s offset and
//! stride); `<p>` interleaves one index per input, so the vertex index of corner `k` is
//! `p[k * stride + offset]` with `stride` the largest input offset plus one. `<triangles>`,
//! `<polylist>` (with `<vcount>`), `<polygons>` (holes of `<ph>` are ignored: they do not change
//! the hull), `<trifans>` and `<tristrips>` are read; lines are not surfaces and are skipped.
//!
//! Bounds: the text's nesting, the attributes per element and the namespace declarations are
//! checked before parsing ([`crate::xml::check_depth`], [`MAX_ATTRIBUTES`], [`MAX_NAMESPACES`]),
//! the tree may have at most [`MAX_NODES`] nodes, the walk of the scene graph (which
//! `<instance_node>` can make exponential) takes at most one step (a node or an instance) per byte
//! of the file, and the instanced vertices and triangles may not outnumber the file's bytes (nor
//! [`MAX_INSTANCED`]). Reading is linear in the file's size: ids are looked up in an
//! index built once, each `<float_array>` is parsed once however many sources read it, and each
//! node's transform and children are found once however often it is instanced.

use std::collections::HashMap;
use std::rc::Rc;

use nalgebra::{Matrix4, Point3, Unit, Vector3};
use roxmltree::{Document, Node, NodeId, ParsingOptions};

use crate::xml::{check_depth, MAX_XML_DEPTH};

mod primitives;

use primitives::{floats, read_geometry, Arrays, Geometry};

type Parsed = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// The vertices and triangles of a COLLADA file's bytes, or what is wrong with them.
pub(crate) fn parse(bytes: &[u8]) -> Result<Parsed, String> {
    parse_bounded(bytes, MAX_NODES, MAX_INSTANCED)
}

/// [`parse`] with other bounds than [`MAX_NODES`] and [`MAX_INSTANCED`] (for tests).
fn parse_bounded(bytes: &[u8], max_nodes: u32, max_instanced: usize) -> Result<Parsed, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("not UTF-8 text: {e}"))?;
    check_depth(text, MAX_XML_DEPTH)
        .map_err(|line| format!("elements nest more than {MAX_XML_DEPTH} levels deep (line {line})"))?;
    check_attributes(text)?;
    let options = ParsingOptions {
        nodes_limit: max_nodes,
        ..ParsingOptions::default()
    };
    let document = Document::parse_with_options(text, options).map_err(|e| match e {
        roxmltree::Error::NodesLimitReached => {
            format!("it has more than {max_nodes} XML nodes (elements, texts, comments)")
        }
        e => format!("not well-formed XML: {e}"),
    })?;
    let root = document.root_element();
    if root.tag_name().name() != "COLLADA" {
        return Err(format!(
            "the root element is <{}>, not <COLLADA>",
            root.tag_name().name()
        ));
    }
    let ids: HashMap<&str, Node> = root
        .descendants()
        .filter_map(|n| n.attribute("id").map(|id| (id, n)))
        .collect();
    let mut reader = Reader {
        ids,
        arrays: HashMap::new(),
        geometries: HashMap::new(),
        nodes: HashMap::new(),
        out: (Vec::new(), Vec::new()),
        budget: text.len().min(max_instanced),
        limit: max_instanced,
        visits: text.len(),
    };
    if let Some(scene) = visual_scene(root, &reader.ids) {
        for node in scene.children().filter(|n| n.has_tag_name_local("node")) {
            reader.node(node, &Matrix4::identity(), 0)?;
        }
    }
    if reader.out.1.is_empty() {
        let all: Vec<Node> = root
            .descendants()
            .filter(|n| n.has_tag_name_local("geometry"))
            .collect();
        for geometry in all {
            reader.instance(geometry, &Matrix4::identity())?;
        }
    }
    Ok(reader.out)
}

/// The most XML nodes (elements, texts, comments) a file may have. roxmltree keeps some 70 bytes
/// per node, so 64 MiB of `<e/>x` would take 2 GB as a tree; a real robot mesh has about a hundred
/// elements, an exported scene of a thousand parts some tens of thousands.
pub(crate) const MAX_NODES: u32 = 1 << 20;

/// The most vertices plus triangles the instanced geometries may add up to (besides one per byte
/// of the file): each takes some 50 bytes until the mesh is hulled, so 2^23 of them take 400 MB.
pub(crate) const MAX_INSTANCED: usize = 1 << 23;

/// The most attributes an element may have. roxmltree compares each attribute of an element with
/// the element's earlier ones, so an element of 300,000 attributes (a 2.5 MB file) takes minutes;
/// COLLADA elements have a handful.
pub(crate) const MAX_ATTRIBUTES: usize = 256;

/// The most XML namespace declarations (`xmlns`, `xmlns:prefix`) a file may have. roxmltree
/// copies every binding in scope into each element that declares one of its own, so 60,000
/// declarations on the root and as many elements declaring one more take a minute and gigabytes;
/// COLLADA files declare one or two.
pub(crate) const MAX_NAMESPACES: usize = 64;

/// Refuses an element with more than [`MAX_ATTRIBUTES`] attributes and a file with more than
/// [`MAX_NAMESPACES`] namespace declarations, before roxmltree sees the text. One pass: text,
/// comments, CDATA and processing instructions are skipped; in a start tag, each `=` outside a
/// quoted value is an attribute (malformed tags may be over-counted; the parser refuses them).
fn check_attributes(text: &str) -> Result<(), String> {
    let bytes = text.as_bytes();
    let after = |from: usize, end: &str| {
        text[from.min(text.len())..]
            .find(end)
            .map_or(text.len(), |at| from + at + end.len())
    };
    let line = |at: usize| 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
    let mut namespaces = 0;
    let mut i = 0;
    while let Some(offset) = text[i..].find('<') {
        i += offset;
        let rest = &bytes[i..];
        if rest.starts_with(b"<!--") {
            i = after(i + 4, "-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = after(i + 9, "]]>");
        } else if rest.starts_with(b"<?") {
            i = after(i + 2, "?>");
        } else if rest.starts_with(b"<!") || rest.starts_with(b"</") {
            i = after(i + 2, ">");
        } else {
            let start = i;
            let (mut attributes, mut quote, mut previous) = (0usize, None, b'<');
            i += 1;
            while let Some(&b) = bytes.get(i) {
                match quote {
                    Some(q) if b == q => quote = None,
                    Some(_) => {}
                    None if b == b'"' || b == b'\'' => quote = Some(b),
                    None if b == b'>' => break,
                    None if b == b'=' => attributes += 1,
                    None if previous.is_ascii_whitespace() && bytes[i..].starts_with(b"xmlns") => {
                        namespaces += 1;
                    }
                    None => {}
                }
                previous = b;
                i += 1;
            }
            if attributes > MAX_ATTRIBUTES {
                return Err(format!(
                    "the element on line {} has more than {MAX_ATTRIBUTES} attributes",
                    line(start)
                ));
            }
            if namespaces > MAX_NAMESPACES {
                return Err(format!(
                    "the file declares more than {MAX_NAMESPACES} XML namespaces (line {})",
                    line(start)
                ));
            }
        }
    }
    Ok(())
}

/// The visual scene `<scene><instance_visual_scene url>` names, else the first one.
fn visual_scene<'a>(root: Node<'a, 'a>, ids: &HashMap<&str, Node<'a, 'a>>) -> Option<Node<'a, 'a>> {
    let named = child(root, "scene")
        .and_then(|s| child(s, "instance_visual_scene"))
        .and_then(|i| i.attribute("url"))
        .and_then(|url| ids.get(url.strip_prefix('#').unwrap_or(url)))
        .filter(|n| n.has_tag_name_local("visual_scene"))
        .copied();
    named.or_else(|| root.descendants().find(|n| n.has_tag_name_local("visual_scene")))
}

trait LocalName {
    fn has_tag_name_local(&self, name: &str) -> bool;
}

impl LocalName for Node<'_, '_> {
    /// Element names are compared without their namespace (COLLADA 1.4 and 1.5 differ in it).
    fn has_tag_name_local(&self, name: &str) -> bool {
        self.is_element() && self.tag_name().name() == name
    }
}

fn child<'a>(node: Node<'a, 'a>, name: &str) -> Option<Node<'a, 'a>> {
    node.children().find(|n| n.has_tag_name_local(name))
}

/// What an element is called in messages: `<node id="base">`.
fn describe(node: Node) -> String {
    let name = node.tag_name().name();
    match node.attribute("id").or_else(|| node.attribute("name")) {
        Some(id) => format!("<{name} id=\"{id}\">"),
        None => format!(
            "<{name}> (line {})",
            node.document().text_pos_at(node.range().start).row
        ),
    }
}

struct Reader<'a> {
    ids: HashMap<&'a str, Node<'a, 'a>>,
    /// Each `<float_array>` read so far, parsed once however many sources read it.
    arrays: Arrays,
    geometries: HashMap<NodeId, Geometry>,
    /// Each `<node>` visited so far: its own transform and the children the walk follows
    /// (`<node>`, `<instance_node>`, `<instance_geometry>`), found once however often it is
    /// instanced.
    nodes: HashMap<NodeId, (Matrix4<f64>, Rc<[Node<'a, 'a>]>)>,
    out: Parsed,
    /// How many more vertices plus triangles may be instanced.
    budget: usize,
    /// The most vertices plus triangles that may be instanced, whatever the file's size.
    limit: usize,
    /// How many more steps the walk of the scene graph may take (a node or an instance each).
    visits: usize,
}

impl<'a> Reader<'a> {
    fn node(&mut self, node: Node<'a, 'a>, parent: &Matrix4<f64>, depth: usize) -> Result<(), String> {
        if depth > MAX_XML_DEPTH {
            return Err(format!(
                "the scene graph nests more than {MAX_XML_DEPTH} nodes deep at {} (a cycle of <instance_node>?)",
                describe(node)
            ));
        }
        self.step()?;
        let (local, items) = match self.nodes.get(&node.id()) {
            Some((local, items)) => (*local, Rc::clone(items)),
            None => {
                let local = local_transform(node)?;
                let items: Rc<[Node]> = node
                    .children()
                    .filter(|n| {
                        n.is_element()
                            && matches!(
                                n.tag_name().name(),
                                "node" | "instance_node" | "instance_geometry"
                            )
                    })
                    .collect();
                self.nodes.insert(node.id(), (local, Rc::clone(&items)));
                (local, items)
            }
        };
        let transform = parent * local;
        for &item in items.iter() {
            self.step()?;
            match item.tag_name().name() {
                "node" => self.node(item, &transform, depth + 1)?,
                "instance_node" => {
                    let target = self.resolve(item, "node")?;
                    self.node(target, &transform, depth + 1)?;
                }
                "instance_geometry" => {
                    let geometry = self.resolve(item, "geometry")?;
                    self.instance(geometry, &transform)?;
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Counts a step of the walk of the scene graph, which may take one per byte of the file.
    fn step(&mut self) -> Result<(), String> {
        self.visits = self.visits.checked_sub(1).ok_or_else(|| {
            "the scene graph instances more nodes and geometries than the file has bytes (<instance_node> repeated)"
                .to_string()
        })?;
        Ok(())
    }

    /// The element of kind `what` that `instance`'s `url="#id"` names.
    fn resolve(&self, instance: Node<'a, 'a>, what: &str) -> Result<Node<'a, 'a>, String> {
        let url = instance.attribute("url").unwrap_or_default();
        self.ids
            .get(url.strip_prefix('#').unwrap_or(url))
            .filter(|n| n.has_tag_name_local(what))
            .copied()
            .ok_or_else(|| {
                format!(
                    "{} names {url:?}, which is no <{what}> of the file",
                    describe(instance)
                )
            })
    }

    /// Appends the geometry's triangles, its positions moved by `transform`.
    fn instance(&mut self, geometry: Node<'a, 'a>, transform: &Matrix4<f64>) -> Result<(), String> {
        if !self.geometries.contains_key(&geometry.id()) {
            let read = read_geometry(geometry, &self.ids, &mut self.arrays)?;
            self.geometries.insert(geometry.id(), read);
        }
        let Some(read) = self.geometries.get(&geometry.id()) else {
            return Ok(());
        };
        let cost = read.positions.len() + read.triangles.len();
        self.budget = self.budget.checked_sub(cost).ok_or_else(|| {
            format!(
                "{} is instanced so often that the mesh would have more vertices and triangles than the file has bytes (or {})",
                describe(geometry),
                self.limit
            )
        })?;
        let (vertices, triangles) = &mut self.out;
        let first = u32::try_from(vertices.len()).map_err(|_| "too many vertices".to_string())?;
        let rotation = transform.fixed_view::<3, 3>(0, 0);
        let translation = transform.fixed_view::<3, 1>(0, 3);
        vertices.extend(
            read.positions
                .iter()
                .map(|p| Point3::from(rotation * p.coords + translation)),
        );
        triangles.extend(read.triangles.iter().map(|t| t.map(|i| i + first)));
        Ok(())
    }
}

/// The node's own transform: its transform elements multiplied in document order.
fn local_transform(node: Node) -> Result<Matrix4<f64>, String> {
    let mut m = Matrix4::identity();
    for item in node.children().filter(Node::is_element) {
        let name = item.tag_name().name();
        let numbers = |count: usize| -> Result<Vec<f64>, String> {
            let values = floats(item)?;
            if values.len() == count {
                Ok(values)
            } else {
                Err(format!(
                    "{} needs {count} numbers, got {}",
                    describe(item),
                    values.len()
                ))
            }
        };
        let step = match name {
            "matrix" => {
                let v = numbers(16)?;
                // Only the affine part moves a vertex: a projective last row would be dropped.
                let last = [v[12], v[13], v[14], v[15]];
                let affine = [0.0, 0.0, 0.0, 1.0];
                if last.iter().zip(affine).any(|(a, b)| (a - b).abs() > 1e-6) {
                    return Err(format!(
                        "{} has the last row {last:?}, but a node transform's is [0, 0, 0, 1]",
                        describe(item)
                    ));
                }
                Matrix4::from_row_slice(&v)
            }
            "translate" => {
                let v = numbers(3)?;
                Matrix4::new_translation(&Vector3::new(v[0], v[1], v[2]))
            }
            "scale" => {
                let v = numbers(3)?;
                Matrix4::new_nonuniform_scaling(&Vector3::new(v[0], v[1], v[2]))
            }
            "rotate" => {
                let v = numbers(4)?;
                let angle = v[3].to_radians();
                match Unit::try_new(Vector3::new(v[0], v[1], v[2]), 0.0) {
                    Some(axis) => Matrix4::from_axis_angle(&axis, angle),
                    None if angle == 0.0 => Matrix4::identity(),
                    None => return Err(format!("{} rotates about a zero axis", describe(item))),
                }
            }
            "lookat" | "skew" => {
                let instances = node
                    .descendants()
                    .any(|n| n.has_tag_name_local("instance_geometry"));
                if instances {
                    return Err(format!(
                        "{} has a <{name}> transform, which basepose does not support",
                        describe(node)
                    ));
                }
                continue;
            }
            _ => continue,
        };
        m *= step;
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_projective_node_matrix_is_refused() {
        let text = r#"<node><matrix>1 0 0 0  0 1 0 0  0 0 1 0  1 1 1 0</matrix></node>"#;
        let doc = Document::parse(text).unwrap();
        let err = local_transform(doc.root_element()).unwrap_err();
        assert!(err.contains("last row [1.0, 1.0, 1.0, 0.0]"), "{err}");
        let text = r#"<node><matrix>1 0 0 2  0 1 0 0  0 0 1 0  0 0 0 1</matrix></node>"#;
        let doc = Document::parse(text).unwrap();
        assert_eq!(local_transform(doc.root_element()).unwrap()[(0, 3)], 2.0);
    }

    const CUBE_POSITIONS: &str = "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1";

    fn document(primitives: &str, scene: &str) -> String {
        format!(
            r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter="0.01"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="cube">
      <mesh>
        <source id="pos"><float_array id="pos-array" count="24">{CUBE_POSITIONS}</float_array>
          <technique_common><accessor source="#pos-array" count="8" stride="3"/></technique_common>
        </source>
        <source id="nrm"><float_array id="nrm-array" count="3">0 0 1</float_array></source>
        <vertices id="verts"><input semantic="POSITION" source="#pos"/></vertices>
        {primitives}
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="s">{scene}</visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##
        )
    }

    /// The 12 triangles of the unit cube, each index followed by a normal index (stride 2).
    const TRIANGLES: &str = r##"<triangles count="12">
          <input semantic="VERTEX" source="#verts" offset="0"/>
          <input semantic="NORMAL" source="#nrm" offset="1"/>
          <p>0 0 2 0 1 0  0 0 3 0 2 0  4 0 5 0 6 0  4 0 6 0 7 0  0 0 1 0 5 0  0 0 5 0 4 0
             1 0 2 0 6 0  1 0 6 0 5 0  2 0 3 0 7 0  2 0 7 0 6 0  3 0 0 0 4 0  3 0 4 0 7 0</p>
        </triangles>"##;

    fn bounds(points: &[Point3<f64>]) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in points {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        (lo, hi)
    }

    #[test]
    fn node_transforms_compose_in_document_order_and_up_axis_is_ignored() {
        let scene = r##"<node id="outer"><translate>10 0 0</translate>
              <node id="inner"><rotate>0 0 1 90</rotate><scale>2 1 1</scale>
                <instance_geometry url="#cube"/></node></node>"##;
        let (vertices, triangles) = parse(document(TRIANGLES, scene).as_bytes()).unwrap();
        assert_eq!((vertices.len(), triangles.len()), (8, 12));
        assert_eq!(triangles[0], [0, 2, 1]);
        // x scaled by 2, then rotated 90 degrees about z (x -> y), then moved by 10 along x.
        let (lo, hi) = bounds(&vertices);
        let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        assert!(
            close(lo, [9.0, 0.0, 0.0]) && close(hi, [10.0, 2.0, 1.0]),
            "{lo:?} {hi:?}"
        );
    }

    #[test]
    fn matrices_are_row_major_and_instances_repeat() {
        let scene = r##"<node><matrix>1 0 0 5  0 1 0 0  0 0 1 0  0 0 0 1</matrix><instance_geometry url="#cube"/></node>
                        <node><instance_geometry url="#cube"/></node>"##;
        let (vertices, triangles) = parse(document(TRIANGLES, scene).as_bytes()).unwrap();
        assert_eq!((vertices.len(), triangles.len()), (16, 24));
        assert_eq!(vertices[1], Point3::new(6.0, 0.0, 0.0));
        assert_eq!(triangles[12], [8, 10, 9]);
    }

    #[test]
    fn polylists_polygons_fans_and_strips_are_triangulated() {
        let faces = "<input semantic=\"VERTEX\" source=\"#verts\" offset=\"0\"/>";
        let polylist =
            format!("<polylist count=\"2\">{faces}<vcount>4 3</vcount><p>0 1 2 3 4 5 6</p></polylist>");
        let polygons =
            format!("<polygons>{faces}<p>0 1 2 3</p><ph><p>4 5 6 7</p><h>5 6 7</h></ph></polygons>");
        let fans =
            format!("<trifans>{faces}<p>0 1 2 3</p></trifans><tristrips>{faces}<p>4 5 6 7</p></tristrips>");
        let scene = "<node><instance_geometry url=\"#cube\"/></node>";
        let (_, t) = parse(document(&polylist, scene).as_bytes()).unwrap();
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 3], [4, 5, 6]]);
        let (_, t) = parse(document(&polygons, scene).as_bytes()).unwrap();
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]]);
        let (_, t) = parse(document(&fans, scene).as_bytes()).unwrap();
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [6, 5, 7]]);
    }

    #[test]
    fn geometries_no_scene_instances_are_used_untransformed() {
        let scene = "<node><translate>1 2 3</translate></node>";
        let (vertices, triangles) = parse(document(TRIANGLES, scene).as_bytes()).unwrap();
        assert_eq!((vertices.len(), triangles.len()), (8, 12));
        assert_eq!(vertices[6], Point3::new(1.0, 1.0, 1.0));
    }

    #[test]
    fn malformed_files_say_what_is_wrong() {
        let scene = "<node><instance_geometry url=\"#cube\"/></node>";
        let out_of_range = TRIANGLES.replacen("0 0 2 0 1 0", "0 0 2 0 8 0", 1);
        let err = parse(document(&out_of_range, scene).as_bytes()).unwrap_err();
        assert!(
            err.contains("vertex 8") && err.contains("8 positions") && err.contains("cube"),
            "{err}"
        );
        let odd = TRIANGLES.replacen("0 0 2 0 1 0", "0 0 2 0 1", 1);
        assert!(parse(document(&odd, scene).as_bytes())
            .unwrap_err()
            .contains("multiple of its 2 inputs"));
        let nan = document(TRIANGLES, scene).replacen("1 1 0 0 1 0", "1 1 0 nan 1 0", 1);
        assert!(parse(nan.as_bytes()).unwrap_err().contains("must be finite"));
        let short = document(TRIANGLES, scene).replacen("count=\"8\"", "count=\"9\"", 1);
        assert!(parse(short.as_bytes()).unwrap_err().contains("reads 9 positions"));
        let dangling = document(TRIANGLES, "<node><instance_geometry url=\"#nope\"/></node>");
        assert!(parse(dangling.as_bytes()).unwrap_err().contains("\"#nope\""));
        let deep = format!(
            "<COLLADA>{}{}</COLLADA>",
            "<node>".repeat(300),
            "</node>".repeat(300)
        );
        assert!(parse(deep.as_bytes()).unwrap_err().contains("nest more than 256"));
        assert!(parse(b"<COLLADA><unclosed></COLLADA>")
            .unwrap_err()
            .contains("well-formed"));
        assert!(parse(b"<mesh/>").unwrap_err().contains("not <COLLADA>"));
    }

    #[test]
    fn instance_node_cycles_and_bombs_are_bounded() {
        let cycle = document(
            TRIANGLES,
            "<node id=\"a\"><instance_node url=\"#a\"/><instance_geometry url=\"#cube\"/></node>",
        );
        assert!(parse(cycle.as_bytes()).is_err());
        // Each level instances the next twice: 2^40 visits unless the walk is bounded.
        let mut nodes = String::from("<library_nodes>");
        for level in 0..40 {
            nodes += &format!(
                "<node id=\"n{level}\"><instance_node url=\"#n{next}\"/><instance_node url=\"#n{next}\"/></node>",
                next = level + 1
            );
        }
        nodes += "<node id=\"n40\"/></library_nodes>";
        let bomb = document(TRIANGLES, "<node><instance_node url=\"#n0\"/></node>").replacen(
            "<library_visual_scenes>",
            &format!("{nodes}<library_visual_scenes>"),
            1,
        );
        let err = parse(bomb.as_bytes()).unwrap_err();
        assert!(
            err.contains("more nodes and geometries than the file has bytes"),
            "{err}"
        );
    }

    #[test]
    fn elements_of_too_many_attributes_and_files_of_too_many_namespaces_are_refused() {
        let scene = "<node><instance_geometry url=\"#cube\"/></node>";
        let with = |attributes: &str| {
            document(TRIANGLES, scene).replacen("<node>", &format!("<node {attributes}>"), 1)
        };
        let many = |n: usize| {
            (0..n)
                .map(|i| format!("a{i}='x=y'"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        assert!(parse(with(&many(MAX_ATTRIBUTES - 2)).as_bytes()).is_ok());
        let err = parse(with(&many(MAX_ATTRIBUTES + 1)).as_bytes()).unwrap_err();
        assert!(err.contains("line 21 has more than 256 attributes"), "{err}");
        // 300,000 attributes took roxmltree a minute; now the scan refuses them at once.
        assert!(parse(with(&many(300_000)).as_bytes()).is_err());
        // Declarations in comments and text, and `=` in quoted values, do not count.
        let quiet = format!(
            "<!-- {} --><extra>{}</extra>",
            many(1000),
            "xmlns:a=\"b\" ".repeat(1000)
        );
        assert!(parse(document(TRIANGLES, &format!("{scene}{quiet}")).as_bytes()).is_ok());
        let declaring = |n: usize| {
            let elements: String = (0..n)
                .map(|i| format!("<extra xmlns:p{i}=\"urn:{i}\"/>"))
                .collect();
            document(TRIANGLES, &format!("{scene}{elements}"))
        };
        assert!(
            parse(declaring(MAX_NAMESPACES - 1).as_bytes()).is_ok(),
            "the file's own and 63 more"
        );
        let err = parse(declaring(MAX_NAMESPACES).as_bytes()).unwrap_err();
        assert!(err.contains("more than 64 XML namespaces"), "{err}");
    }

    #[test]
    fn the_tree_and_the_instanced_mesh_are_bounded_whatever_the_file_size() {
        let scene = "<node><instance_geometry url=\"#cube\"/></node>".repeat(10);
        let text = document(TRIANGLES, &scene);
        assert_eq!(parse(text.as_bytes()).unwrap().1.len(), 120);
        let nodes = Document::parse(&text).unwrap().descendants().count() as u32;
        assert!(parse_bounded(text.as_bytes(), nodes, 1000).is_ok());
        let err = parse_bounded(text.as_bytes(), nodes - 1, 1000).unwrap_err();
        assert!(
            err.contains(&format!("more than {} XML nodes", nodes - 1)),
            "{err}"
        );
        // Ten cubes of 8 vertices and 12 triangles: 200.
        assert!(parse_bounded(text.as_bytes(), nodes, 200).is_ok());
        let err = parse_bounded(text.as_bytes(), nodes, 199).unwrap_err();
        assert!(
            err.contains("instanced so often") && err.contains("(or 199)"),
            "{err}"
        );
        assert_eq!((MAX_NODES, MAX_INSTANCED), (1 << 20, 1 << 23));
    }
}
