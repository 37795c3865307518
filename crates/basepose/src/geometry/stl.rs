//! STL, binary and ASCII.
//!
//! A binary STL is an 80-byte header, a little-endian `u32` triangle count and 50 bytes per
//! triangle (normal, three vertices as `f32`, a 2-byte attribute). The file is binary if and only
//! if its length is exactly `84 + 50 * count`; the header's first word is no guide, since binary
//! files whose header begins with `solid` are common. Anything else must be ASCII STL:
//! `solid`, then `facet normal .. / outer loop / vertex x y z (x3) / endloop / endfacet`, ...
//!
//! Vertices are shared by exact position (STL stores one per triangle corner), so the mesh is
//! indexed; allocations are bounded by the file's length.

use std::collections::HashMap;

use nalgebra::Point3;

use super::mesh::parse_number;

type Parsed = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// The vertices and triangles of an STL file's bytes, or what is wrong with them.
pub(crate) fn parse(bytes: &[u8]) -> Result<Parsed, String> {
    let binary_size = binary_length(bytes);
    if binary_size == Some(bytes.len() as u64) {
        return parse_binary(bytes);
    }
    parse_ascii(bytes).map_err(|ascii| {
        let binary = match binary_size {
            None => format!(
                "{} bytes, shorter than a binary STL's 84-byte header",
                bytes.len()
            ),
            Some(expected) => format!(
                "{} bytes, but a binary STL with the {} triangles its header counts has {expected}",
                bytes.len(),
                expected.saturating_sub(84) / 50
            ),
        };
        format!("not a binary STL ({binary}) and not an ASCII STL ({ascii})")
    })
}

/// The length a binary STL with the triangle count at byte 80 has, `None` for fewer than 84 bytes.
fn binary_length(bytes: &[u8]) -> Option<u64> {
    let count = bytes.get(80..84)?;
    let count = u32::from_le_bytes([count[0], count[1], count[2], count[3]]);
    Some(84 + 50 * u64::from(count))
}

/// Shares vertices by exact position (`-0.0` and `0.0` are the same position).
#[derive(Default)]
struct Welder {
    index: HashMap<[u64; 3], u32>,
    vertices: Vec<Point3<f64>>,
}

impl Welder {
    fn with_capacity(n: usize) -> Self {
        Welder {
            index: HashMap::with_capacity(n),
            vertices: Vec::with_capacity(n),
        }
    }

    fn add(&mut self, p: [f64; 3]) -> u32 {
        let key = p.map(|c| (c + 0.0).to_bits());
        let next = self.vertices.len() as u32;
        *self.index.entry(key).or_insert_with(|| {
            self.vertices.push(Point3::new(p[0], p[1], p[2]));
            next
        })
    }
}

fn parse_binary(bytes: &[u8]) -> Result<Parsed, String> {
    // The length check guarantees 50 bytes per counted triangle: the count is bounded by the size.
    let records = bytes[84..].chunks_exact(50);
    let mut welder = Welder::with_capacity(records.len());
    let mut triangles = Vec::with_capacity(records.len());
    for (t, record) in records.enumerate() {
        let mut triangle = [0u32; 3];
        for (corner, index) in triangle.iter_mut().enumerate() {
            let at = 12 + 12 * corner;
            let mut p = [0.0f64; 3];
            for (axis, c) in p.iter_mut().enumerate() {
                let b = &record[at + 4 * axis..at + 4 * axis + 4];
                let value = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                if !value.is_finite() {
                    return Err(format!(
                        "triangle {t} (byte {}) has a vertex coordinate {value}, but it must be finite",
                        84 + 50 * t + at + 4 * axis
                    ));
                }
                *c = f64::from(value);
            }
            *index = welder.add(p);
        }
        triangles.push(triangle);
    }
    Ok((welder.vertices, triangles))
}

fn parse_ascii(bytes: &[u8]) -> Result<Parsed, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("not text: {e}"))?;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let first = lines.by_ref().find(|(_, l)| !l.trim().is_empty());
    match first {
        Some((_, line)) if line.split_whitespace().next() == Some("solid") => {}
        Some((n, _)) => return Err(format!("line {n} does not start with \"solid\"")),
        None => return Err("the file is empty".to_string()),
    }
    let mut welder = Welder::default();
    let mut triangles = Vec::new();
    // The corners of the facet being read, and the line it started on.
    let mut facet: Option<(usize, Vec<u32>)> = None;
    let mut ended = false;
    for (n, line) in lines {
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else { continue };
        match (keyword, facet.as_mut()) {
            ("facet", None) => facet = Some((n, Vec::with_capacity(3))),
            ("vertex", Some((_, corners))) => {
                let mut p = [0.0; 3];
                for c in &mut p {
                    let word = words
                        .next()
                        .ok_or_else(|| format!("line {n}: a vertex needs 3 coordinates"))?;
                    *c = parse_number(word).map_err(|e| format!("line {n}: {e}"))?;
                }
                corners.push(welder.add(p));
            }
            ("outer" | "endloop", Some(_)) => {}
            ("endfacet", Some((start, corners))) => {
                if corners.len() < 3 {
                    return Err(format!(
                        "the facet of line {start} has {} vertices, but needs 3",
                        corners.len()
                    ));
                }
                // Exporters write 3; more are taken as a polygon and fanned.
                for k in 1..corners.len() - 1 {
                    triangles.push([corners[0], corners[k], corners[k + 1]]);
                }
                facet = None;
            }
            ("endsolid", None) => ended = true,
            // A file may hold several solids; all are read.
            ("solid", None) => ended = false,
            (word, _) => return Err(format!("line {n}: unexpected {word:?}")),
        }
    }
    if let Some((start, _)) = facet {
        return Err(format!("the facet of line {start} never ends (truncated file?)"));
    }
    if !ended {
        return Err("no \"endsolid\" (truncated file?)".to_string());
    }
    if triangles.is_empty() {
        return Err("it has no facets".to_string());
    }
    Ok((welder.vertices, triangles))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A binary STL of the given triangles, with the given 80-byte header prefix.
    fn binary(header: &[u8], triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut bytes = vec![b' '; 80];
        bytes[..header.len()].copy_from_slice(header);
        bytes.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
        for t in triangles {
            bytes.extend_from_slice(&[0u8; 12]);
            for v in t {
                for c in v {
                    bytes.extend_from_slice(&c.to_le_bytes());
                }
            }
            bytes.extend_from_slice(&[0, 0]);
        }
        bytes
    }

    const TETRA: [[[f32; 3]; 3]; 4] = [
        [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    ];

    #[test]
    fn a_binary_file_starting_with_solid_is_binary() {
        let (vertices, triangles) = parse(&binary(b"solid looks like ascii", &TETRA)).unwrap();
        assert_eq!(triangles.len(), 4);
        assert_eq!(vertices.len(), 4, "corners are shared by position");
        assert_eq!(triangles[3], [2, 1, 3]);
    }

    #[test]
    fn truncated_or_padded_binary_files_are_refused_with_the_sizes() {
        let bytes = binary(b"", &TETRA);
        let err = parse(&bytes[..bytes.len() - 1]).unwrap_err();
        assert!(
            err.contains("283 bytes") && err.contains("4 triangles") && err.contains("284"),
            "{err}"
        );
        let mut padded = bytes.clone();
        padded.push(0);
        assert!(parse(&padded).is_err());
        assert!(parse(&bytes[..50]).unwrap_err().contains("shorter than"));
        let mut nan = binary(b"", &TETRA);
        nan[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(parse(&nan).unwrap_err().contains("byte 96"));
    }

    #[test]
    fn a_huge_count_in_a_short_file_allocates_nothing() {
        let mut bytes = binary(b"", &TETRA);
        bytes[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        let err = parse(&bytes).unwrap_err();
        assert!(err.contains("4294967295 triangles"), "{err}");
    }

    #[test]
    fn ascii_files_are_read_and_checked() {
        let facet = |v: [[f32; 3]; 3]| {
            let mut s = String::from("  facet normal 0 0 0\n    outer loop\n");
            for p in v {
                s += &format!("      vertex {} {} {}\n", p[0], p[1], p[2]);
            }
            s + "    endloop\n  endfacet\n"
        };
        let body: String = TETRA.iter().map(|t| facet(*t)).collect();
        let text = format!("solid tetra\n{body}endsolid tetra\n");
        let (vertices, triangles) = parse(text.as_bytes()).unwrap();
        assert_eq!((vertices.len(), triangles.len()), (4, 4));
        let truncated = &text[..text.rfind("endloop").unwrap()];
        assert!(parse(truncated.as_bytes()).unwrap_err().contains("never ends"));
        let nan = text.replacen("vertex 0 1 0", "vertex 0 nan 0", 1);
        assert!(parse(nan.as_bytes()).unwrap_err().contains("must be finite"));
        let short = text.replacen("vertex 0 1 0", "vertex 0 1", 1);
        assert!(parse(short.as_bytes()).unwrap_err().contains("3 coordinates"));
        assert!(parse(b"solid x\nendsolid x\n").unwrap_err().contains("no facets"));
        assert!(parse(b"hello").unwrap_err().contains("does not start with"));
    }
}
