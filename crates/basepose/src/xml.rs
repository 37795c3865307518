//! Guards for the XML basepose reads (URDF, SRDF, COLLADA).
//!
//! The XML parsers underneath build and drop their element trees recursively, so a document
//! nested some ten thousand elements deep overflows the stack and kills the process. Real robot
//! descriptions nest a handful of levels (`robot > link > collision > geometry > mesh`), COLLADA
//! scene graphs a few dozen; [`check_depth`] refuses anything deeper than [`MAX_XML_DEPTH`]
//! before any parser sees the text, with a scan that does not recurse.

/// The deepest element nesting accepted.
pub const MAX_XML_DEPTH: usize = 256;

/// Where the nesting of `text` first exceeds `limit`: `Err(line)` (1-based). Comments, CDATA,
/// processing instructions, declarations and quoted attribute values are skipped, so a `<` or
/// `>` inside them does not count. Malformed text may be over-counted, never under-counted
/// (the parser then refuses it anyway).
pub(crate) fn check_depth(text: &str, limit: usize) -> Result<(), usize> {
    let bytes = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    while let Some(offset) = find(bytes, i, b"<") {
        i = offset;
        let rest = &bytes[i..];
        if rest.starts_with(b"<!--") {
            i = find(bytes, i + 4, b"-->").map_or(bytes.len(), |end| end + 3);
        } else if rest.starts_with(b"<![CDATA[") {
            i = find(bytes, i + 9, b"]]>").map_or(bytes.len(), |end| end + 3);
        } else if rest.starts_with(b"<?") {
            i = find(bytes, i + 2, b"?>").map_or(bytes.len(), |end| end + 2);
        } else if rest.starts_with(b"<!") {
            i = declaration_end(bytes, i + 2);
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = tag_end(bytes, i + 2).0;
        } else {
            let (end, self_closing) = tag_end(bytes, i + 1);
            if !self_closing {
                depth += 1;
                if depth > limit {
                    return Err(line_of(bytes, i));
                }
            }
            i = end;
        }
    }
    Ok(())
}

/// The index of the first `needle` at or after `from`.
fn find(bytes: &[u8], from: usize, needle: &[u8]) -> Option<usize> {
    if from >= bytes.len() {
        return None;
    }
    bytes[from..]
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|p| p + from)
}

/// The index just past the `>` that ends a tag, skipping quoted attribute values, and whether
/// the tag closes itself (`/>`).
fn tag_end(bytes: &[u8], mut i: usize) -> (usize, bool) {
    let mut quote = None;
    let mut previous = 0u8;
    while i < bytes.len() {
        let b = bytes[i];
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None if b == b'"' || b == b'\'' => quote = Some(b),
            None if b == b'>' => return (i + 1, previous == b'/'),
            None if !b.is_ascii_whitespace() => previous = b,
            None => {}
        }
        i += 1;
    }
    (bytes.len(), false)
}

/// The index just past a `<!DOCTYPE ...>`-like declaration, whose internal subset `[...]` may
/// hold further `<...>` markup.
fn declaration_end(bytes: &[u8], mut i: usize) -> usize {
    let (mut brackets, mut quote) = (0usize, None);
    while i < bytes.len() {
        let b = bytes[i];
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None => match b {
                b'"' | b'\'' => quote = Some(b),
                b'[' => brackets += 1,
                b']' => brackets = brackets.saturating_sub(1),
                b'>' if brackets == 0 => return i + 1,
                _ => {}
            },
        }
        i += 1;
    }
    bytes.len()
}

fn line_of(bytes: &[u8], offset: usize) -> usize {
    1 + bytes[..offset].iter().filter(|&&b| b == b'\n').count()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nested(depth: usize) -> String {
        format!("{}{}", "<a>".repeat(depth), "</a>".repeat(depth))
    }

    #[test]
    fn depth_at_the_limit_passes_and_one_more_fails() {
        assert_eq!(check_depth(&nested(10), 10), Ok(()));
        assert_eq!(check_depth(&nested(11), 10), Err(1));
        assert_eq!(check_depth(&nested(100_000), MAX_XML_DEPTH), Err(1));
    }

    #[test]
    fn siblings_and_self_closing_tags_do_not_add_depth() {
        let text = format!("<r>{}</r>", "<a><b/><c x='>'/></a>\n".repeat(1000));
        assert_eq!(check_depth(&text, 2), Ok(()));
        assert_eq!(check_depth("<r>\n<a>\n<b>", 2), Err(3));
    }

    #[test]
    fn markup_inside_comments_cdata_quotes_and_doctypes_is_skipped() {
        let hidden = "<a><b><c>".repeat(50);
        let text = format!(
            "<?xml version=\"1.0\"?><!DOCTYPE r [<!ENTITY e \"<x>\">]><r><!-- {hidden} -->\
             <![CDATA[{hidden}]]><l name=\"{}\"/></r>",
            "&lt;".repeat(3)
        );
        assert_eq!(check_depth(&text, 1), Ok(()));
        assert_eq!(check_depth("<r a='<b>'><c/></r>", 1), Ok(()));
    }

    #[test]
    fn unterminated_markup_ends_the_scan() {
        assert_eq!(check_depth("<r><!-- never closed <a><a><a>", 1), Ok(()));
        assert_eq!(check_depth("<r x=\"unclosed", 1), Ok(()));
    }
}
