//! Reading the `<disable_collisions>` pairs of a MoveIt SRDF.
//!
//! Only `<disable_collisions link1=".." link2=".." reason=".."/>` elements directly under
//! `<robot>` are read; groups, group states, end effectors and virtual joints are not basepose's
//! concern. A pair naming a link that the URDF lacks is kept apart and reported, as MoveIt warns
//! about it and ignores it.

use std::path::Path;

use crate::error::{Error, Result};

/// One `<disable_collisions>` element.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SrdfPair {
    /// `link1`.
    pub a: String,
    /// `link2`.
    pub b: String,
    /// `reason` as written (`Adjacent`, `Never`, `Default`, ...; empty when absent).
    pub reason: String,
}

/// The `<disable_collisions>` pairs of an SRDF document; `origin` names where it came from in
/// errors (a file path, or `<string>`).
///
/// ```
/// let srdf = r#"<robot name="r">
///   <group name="arm"><chain base_link="a" tip_link="c"/></group>
///   <disable_collisions link1="a" link2="c" reason="Never"/>
/// </robot>"#;
/// let pairs = basepose::read_srdf_pairs(srdf, "<string>")?;
/// assert_eq!((pairs[0].a.as_str(), pairs[0].b.as_str(), pairs[0].reason.as_str()), ("a", "c", "Never"));
/// # Ok::<(), basepose::Error>(())
/// ```
///
/// # Errors
/// [`Error::SrdfParse`] for text that is not XML, a root element other than `<robot>`, or a
/// `<disable_collisions>` without `link1` or `link2`.
pub fn read_srdf_pairs(text: &str, origin: &str) -> Result<Vec<SrdfPair>> {
    let malformed = |message: String| Error::SrdfParse {
        origin: origin.to_string(),
        message,
    };
    crate::xml::check_depth(text, crate::xml::MAX_XML_DEPTH).map_err(|line| {
        malformed(format!(
            "elements nest more than {} levels deep (line {line})",
            crate::xml::MAX_XML_DEPTH
        ))
    })?;
    let document = roxmltree::Document::parse(text).map_err(|e| malformed(e.to_string()))?;
    let robot = document.root_element();
    if !robot.has_tag_name("robot") {
        return Err(malformed(format!(
            "the root element is <{}>, not <robot>",
            robot.tag_name().name()
        )));
    }
    robot
        .children()
        .filter(|n| n.has_tag_name("disable_collisions"))
        .map(|element| {
            let link = |name: &str| {
                element.attribute(name).map(str::to_string).ok_or_else(|| {
                    // Finding the line scans the text: only for the error.
                    let line = document.text_pos_at(element.range().start).row;
                    malformed(format!("line {line}: <disable_collisions> has no {name}"))
                })
            };
            Ok(SrdfPair {
                a: link("link1")?,
                b: link("link2")?,
                reason: element.attribute("reason").unwrap_or_default().to_string(),
            })
        })
        .collect()
}

/// [`read_srdf_pairs`] of a file.
///
/// # Errors
/// The errors of reading a file, and those of [`read_srdf_pairs`].
pub fn read_srdf_file(path: &Path) -> Result<Vec<SrdfPair>> {
    let text = crate::file::read_text(path, crate::file::MAX_XML_BYTES)?;
    read_srdf_pairs(&text, &path.display().to_string())
}
