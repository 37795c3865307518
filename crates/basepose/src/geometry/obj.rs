//! Wavefront OBJ: the `v x y z` and `f` lines; every other line (normals, texture coordinates,
//! groups, materials, lines, points) is ignored.
//!
//! A face corner is `v`, `v/vt`, `v//vn` or `v/vt/vn`; indices count from 1, and negative ones
//! count back from the last vertex defined so far (`-1` is the latest). Polygons are
//! fan-triangulated from their first corner.

use nalgebra::Point3;

use super::mesh::parse_number;

type Parsed = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// The vertices and triangles of an OBJ file's bytes, or what is wrong with them.
pub(crate) fn parse(bytes: &[u8]) -> Result<Parsed, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("not UTF-8 text: {e}"))?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut corners = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let mut p = [0.0; 3];
                for c in &mut p {
                    let word = words
                        .next()
                        .ok_or_else(|| format!("line {n}: a vertex needs 3 coordinates"))?;
                    *c = parse_number(word).map_err(|e| format!("line {n}: {e}"))?;
                }
                vertices.push(Point3::new(p[0], p[1], p[2]));
            }
            Some("f") => {
                corners.clear();
                for word in words {
                    corners.push(corner(word, vertices.len()).map_err(|e| format!("line {n}: {e}"))?);
                }
                if corners.len() < 3 {
                    return Err(format!(
                        "line {n}: a face needs at least 3 corners, got {}",
                        corners.len()
                    ));
                }
                for k in 1..corners.len() - 1 {
                    triangles.push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok((vertices, triangles))
}

/// The 0-based vertex index of a face corner, given how many vertices are defined so far.
fn corner(word: &str, defined: usize) -> Result<u32, String> {
    let index = word.split('/').next().unwrap_or_default();
    let value: i64 = index
        .parse()
        .map_err(|_| format!("face corner {word:?} does not start with a vertex index"))?;
    let resolved = match value {
        v if v > 0 => v - 1,
        v if v < 0 => defined as i64 + v,
        _ => return Err(format!("face corner {word:?}: OBJ indices start at 1, not 0")),
    };
    if resolved < 0 || resolved >= defined as i64 {
        return Err(format!(
            "face corner {word:?} names vertex {value}, but {defined} vertices are defined before it"
        ));
    }
    u32::try_from(resolved).map_err(|_| format!("face corner {word:?}: index too large"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_corner_form_and_relative_indices_are_read() {
        let text =
            "# a unit square pyramid\no pyramid\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1 1.0\n\
                    vt 0 0\nvn 0 0 1\ns off\nusemtl none\n\
                    f 1 4 3 2\nf 1/1 2/1 5/1\nf 2//1 3//1 5//1\nf -3/1/1 -2/1/1 -1/1/1\nf -2 -5 -1\nl 1 2\n";
        let (vertices, triangles) = parse(text.as_bytes()).unwrap();
        assert_eq!(vertices.len(), 5);
        assert_eq!(vertices[4], Point3::new(0.5, 0.5, 1.0));
        assert_eq!(
            triangles,
            vec![[0, 3, 2], [0, 2, 1], [0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
        );
    }

    #[test]
    fn bad_faces_and_vertices_name_the_line() {
        let err = parse(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap_err();
        assert!(
            err.starts_with("line 4") && err.contains("3 vertices are defined"),
            "{err}"
        );
        assert!(parse(b"v 0 0 0\nf 0 1 1\n").unwrap_err().contains("start at 1"));
        assert!(parse(b"v 0 0 0\nf -2 1 1\n").is_err());
        assert!(parse(b"v 0 0 0\nf 1 1\n").unwrap_err().contains("at least 3"));
        assert!(parse(b"v 0 inf 0\n").unwrap_err().contains("finite"));
        assert!(parse(b"v 0 0\n").unwrap_err().contains("3 coordinates"));
        assert!(parse(b"v 0 0 0\nf a b c\n").unwrap_err().contains("vertex index"));
        let (_, triangles) = parse(b"v 0 0 0\n").unwrap();
        assert!(triangles.is_empty(), "no triangles is the mesh check's to report");
    }
}
