//! Decoding the images of ROS maps: PGM (P5 binary, P2 ASCII) and PNG, recognised by their first
//! bytes (as map_server's image library does), not by the file name.
//!
//! The result keeps the raw samples and their maximum, so that the map loader can apply
//! map_server's rules (which depend on the colour channels and alpha) exactly.

use std::io::Cursor;
use std::path::Path;

use crate::error::{Error, Result};

/// A decoded image, top row first.
#[derive(Debug)]
pub(crate) struct Image {
    pub width: usize,
    pub height: usize,
    /// 1 (grey) or 3 (RGB) colour samples per pixel.
    pub colour: usize,
    /// Whether an alpha sample follows the colour samples (alpha = `max` is opaque).
    pub alpha: bool,
    /// The value of a full-intensity sample (PGM maxval; 255 or 65535 for PNG).
    pub max: u16,
    /// `colour + alpha` samples per pixel, row by row from the top.
    pub samples: Vec<u16>,
}

impl Image {
    pub fn samples_per_pixel(&self) -> usize {
        self.colour + usize::from(self.alpha)
    }
}

/// Reads and decodes the image at `path`; a missing file is [`Error::Io`], anything else that is
/// wrong is [`Error::MapImage`] naming the file.
pub(crate) fn read(path: &Path) -> Result<Image> {
    let bytes = crate::file::read_bytes(path, crate::file::MAX_BINARY_BYTES)?;
    decode(&bytes).map_err(|message| Error::MapImage {
        path: path.to_path_buf(),
        message,
    })
}

const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";

fn decode(bytes: &[u8]) -> std::result::Result<Image, String> {
    match bytes {
        [b'P', b'5', ..] => pgm(bytes, true),
        [b'P', b'2', ..] => pgm(bytes, false),
        _ if bytes.starts_with(PNG_SIGNATURE) => png_image(bytes),
        [b'P', kind, ..] if kind.is_ascii_digit() => Err(format!(
            "netpbm type P{} is not supported; use a greyscale PGM (P5 or P2) or a PNG",
            *kind as char
        )),
        _ => Err(format!(
            "not a PGM or PNG image (it starts with {:?})",
            String::from_utf8_lossy(&bytes[..bytes.len().min(8)])
        )),
    }
}

/// A cursor over a netpbm file: whitespace and `#` comments (to the end of the line) may appear
/// between any two header tokens.
struct Netpbm<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Netpbm<'_> {
    fn skip_space_and_comments(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            if b == b'#' {
                while self
                    .bytes
                    .get(self.pos)
                    .is_some_and(|&b| b != b'\n' && b != b'\r')
                {
                    self.pos += 1;
                }
            } else if b.is_ascii_whitespace() {
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    /// The next unsigned decimal number, or `None` at the end of the data.
    fn number(&mut self, what: &str) -> std::result::Result<Option<u32>, String> {
        self.skip_space_and_comments();
        let start = self.pos;
        while self.bytes.get(self.pos).is_some_and(u8::is_ascii_digit) {
            self.pos += 1;
        }
        if start == self.pos {
            return match self.bytes.get(self.pos) {
                None => Ok(None),
                Some(&b) => Err(format!(
                    "expected the {what}, found {:?} at byte {}",
                    b as char, self.pos
                )),
            };
        }
        let text = std::str::from_utf8(&self.bytes[start..self.pos]).unwrap_or_default();
        text.parse()
            .map(Some)
            .map_err(|_| format!("the {what} {text} is too large"))
    }

    fn header_number(&mut self, what: &str) -> std::result::Result<u32, String> {
        self.number(what)?
            .ok_or_else(|| format!("the header ends before the {what}"))
    }
}

fn pgm(bytes: &[u8], binary: bool) -> std::result::Result<Image, String> {
    let mut reader = Netpbm { bytes, pos: 2 };
    let width = reader.header_number("width")? as usize;
    let height = reader.header_number("height")? as usize;
    let maxval = reader.header_number("maxval")?;
    if !(1..=65535).contains(&maxval) {
        return Err(format!("maxval is {maxval}, but must be 1..=65535"));
    }
    let max = maxval as u16;
    let count = checked_pixels(width, height)?;
    let samples = if binary {
        // Exactly one whitespace byte separates the header from the raster (a comment may come
        // before it).
        if bytes.get(reader.pos) == Some(&b'#') {
            while bytes.get(reader.pos).is_some_and(|&b| b != b'\n' && b != b'\r') {
                reader.pos += 1;
            }
        }
        match bytes.get(reader.pos) {
            Some(b) if b.is_ascii_whitespace() => reader.pos += 1,
            _ => return Err("no whitespace after maxval".to_string()),
        }
        binary_samples(&bytes[reader.pos..], count, max)?
    } else {
        ascii_samples(&mut reader, count)?
    };
    if let Some(index) = samples.iter().position(|&v| v > max) {
        return Err(format!(
            "pixel {} (row {}, column {}) is {}, above maxval {maxval}",
            index,
            index / width,
            index % width,
            samples[index]
        ));
    }
    Ok(Image {
        width,
        height,
        colour: 1,
        alpha: false,
        max,
        samples,
    })
}

/// The largest image accepted, in pixels: a costmap's [`MAX_CELLS`](super::MAX_CELLS), far beyond
/// real maps (nav2's warehouse is 1.7 M), and a guard against a corrupt header making us allocate
/// gigabytes.
const MAX_PIXELS: usize = super::MAX_CELLS;

fn checked_pixels(width: usize, height: usize) -> std::result::Result<usize, String> {
    if width == 0 || height == 0 {
        return Err(format!("the image is {width} x {height} pixels"));
    }
    match width.checked_mul(height) {
        Some(count) if count <= MAX_PIXELS => Ok(count),
        _ => Err(format!(
            "the image is {width} x {height} pixels, more than basepose accepts ({MAX_PIXELS})"
        )),
    }
}

fn binary_samples(raster: &[u8], count: usize, max: u16) -> std::result::Result<Vec<u16>, String> {
    let bytes_per_sample = if max < 256 { 1 } else { 2 };
    let needed = count.saturating_mul(bytes_per_sample);
    if raster.len() < needed {
        return Err(format!(
            "the raster is truncated: {} bytes for {count} pixels, {needed} needed",
            raster.len()
        ));
    }
    Ok(if bytes_per_sample == 1 {
        raster[..count].iter().map(|&b| u16::from(b)).collect()
    } else {
        raster[..needed]
            .chunks_exact(2)
            .map(|pair| u16::from_be_bytes([pair[0], pair[1]]))
            .collect()
    })
}

fn ascii_samples(reader: &mut Netpbm<'_>, count: usize) -> std::result::Result<Vec<u16>, String> {
    // Capacity bounded by the file size, so that a header claiming a huge image cannot make us
    // allocate more than the file could hold.
    let mut samples = Vec::with_capacity(count.min(reader.bytes.len() / 2 + 1));
    while samples.len() < count {
        match reader.number("pixel value")? {
            Some(v) => samples.push(u16::try_from(v).unwrap_or(u16::MAX)),
            None => {
                return Err(format!(
                    "the raster is truncated: {} of {count} pixel values",
                    samples.len()
                ))
            }
        }
    }
    Ok(samples)
}

fn png_image(bytes: &[u8]) -> std::result::Result<Image, String> {
    let mut decoder = png::Decoder::new(Cursor::new(bytes));
    // Palette -> RGB, tRNS -> alpha, 1/2/4-bit grey -> 8 bit; 16-bit samples stay 16-bit.
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(|e| format!("PNG: {e}"))?;
    let header = reader.info();
    checked_pixels(header.width as usize, header.height as usize)?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| "PNG: the image is too large".to_string())?;
    let mut buffer = vec![0; size];
    let frame = reader.next_frame(&mut buffer).map_err(|e| format!("PNG: {e}"))?;
    let (width, height) = (frame.width as usize, frame.height as usize);
    let (colour, alpha) = match frame.color_type {
        png::ColorType::Grayscale => (1, false),
        png::ColorType::GrayscaleAlpha => (1, true),
        png::ColorType::Rgb => (3, false),
        png::ColorType::Rgba => (3, true),
        png::ColorType::Indexed => return Err("PNG: palette not expanded".to_string()),
    };
    let per_pixel = colour + usize::from(alpha);
    let sixteen = frame.bit_depth == png::BitDepth::Sixteen;
    let bytes_per_sample = if sixteen { 2 } else { 1 };
    let row_bytes = width * per_pixel * bytes_per_sample;
    let mut samples = Vec::with_capacity(width * height * per_pixel);
    for row in 0..height {
        let start = row * frame.line_size;
        let line = buffer
            .get(start..start + row_bytes)
            .ok_or_else(|| "PNG: the decoded frame is shorter than its size".to_string())?;
        if sixteen {
            samples.extend(line.chunks_exact(2).map(|p| u16::from_be_bytes([p[0], p[1]])));
        } else {
            samples.extend(line.iter().map(|&b| u16::from(b)));
        }
    }
    Ok(Image {
        width,
        height,
        colour,
        alpha,
        max: if sixteen { u16::MAX } else { 255 },
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pgm_headers_may_hold_comments_anywhere() {
        let mut bytes = b"P5\n# made by GIMP\n3 # width\n2\n# maxval next\n255\n".to_vec();
        bytes.extend([0, 128, 255, 10, 20, 30]);
        let image = decode(&bytes).unwrap();
        assert_eq!((image.width, image.height, image.max), (3, 2, 255));
        assert_eq!(image.samples, [0, 128, 255, 10, 20, 30]);
        let ascii = decode(b"P2\n# c\n2 2\n# c\n15\n0 15\n# inside\n7 3\n").unwrap();
        assert_eq!((ascii.max, ascii.samples), (15, vec![0, 15, 7, 3]));
    }

    #[test]
    fn sixteen_bit_pgm_is_big_endian() {
        let mut bytes = b"P5 2 1 65535\n".to_vec();
        bytes.extend([0x01, 0x02, 0xff, 0xff]);
        let image = decode(&bytes).unwrap();
        assert_eq!(image.samples, [0x0102, 0xffff]);
    }

    #[test]
    fn malformed_images_say_what_is_wrong() {
        let cases: &[(&[u8], &str)] = &[
            (b"P5\n3 2\n255\n\x00\x01", "truncated"),
            (b"P5\n3 2\n", "before the maxval"),
            (b"P5\n3 x 255\n", "expected the height"),
            (b"P5\n0 2 255\n", "0 x 2"),
            (b"P5\n100000 100000 255\n", "more than basepose accepts"),
            (b"P5\n1 1 0\n\x00", "maxval is 0"),
            (b"P2\n2 1 10\n3 11\n", "above maxval 10"),
            (b"P2\n2 1 10\n3\n", "truncated"),
            (b"P6\n1 1 255\n\x00\x00\x00", "P6 is not supported"),
            (b"GIF89a", "not a PGM or PNG"),
            (b"\x89PNG\r\n\x1a\n\x00\x00", "PNG"),
        ];
        for (bytes, expected) in cases {
            let message = decode(bytes).unwrap_err();
            assert!(
                message.contains(expected),
                "{message:?} should mention {expected:?}"
            );
        }
    }
}
