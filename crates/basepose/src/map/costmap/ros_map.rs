//! ROS map_server maps: a YAML file naming an image, read as nav2's `map_io` reads them.
//!
//! The YAML is parsed with `yaml-rust2`: a pure-Rust, YAML 1.2 parser maintained as the successor
//! of the unmaintained `yaml-rust`, dual MIT/Apache-2.0, without serde and (with default features
//! off) without dependencies of its own. A map YAML is seven flat keys whose types vary in the wild
//! (`negate: 0` or `negate: false`, `origin: [0, 0, 0]` with integers), which a DOM reads more
//! simply than serde types would. The 0.11 line is used because it still builds with the
//! workspace's minimum Rust version (1.80).
//!
//! Per pixel, as map_server does: the colour channels are averaged (a grey pixel counts as three
//! equal channels); in `trinary` mode an alpha channel joins the average (opaque = full intensity);
//! `shade` = average / maximum sample value; `occ = 1 - shade` (`shade` when `negate`). Then:
//! - trinary: `occ > occupied_thresh` -> 100, `occ < free_thresh` -> 0, otherwise -1;
//! - scale: a pixel that is not fully opaque -> -1; otherwise as trinary, except that values
//!   between the thresholds map linearly onto 0..100 (rounded half to even, like `std::rint`);
//! - raw: `round(shade * 255)` if within 0..=100, otherwise -1 (no negate, no thresholds).
//!
//! The image's top row is the map's highest y, so image row i becomes grid row `height - 1 - i`.

use std::path::{Path, PathBuf};

use yaml_rust2::Yaml;

use super::image::{self, Image};
use crate::error::{Error, Result};
use crate::yaml::describe;

/// How map_server turns pixels into occupancy (the YAML's `mode`; `trinary` when absent).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapMode {
    /// Occupied (100), free (0) or unknown (-1) by the two thresholds.
    Trinary,
    /// Like trinary, but values between the thresholds are scaled onto 0..100, and transparent
    /// pixels are unknown.
    Scale,
    /// The pixel value itself (0..=100), anything else unknown.
    Raw,
}

/// Yaw below this (radians) counts as zero: map_saver writes `0`, but a yaw computed by a tool
/// may carry rounding noise.
const YAW_TOLERANCE: f64 = 1e-9;

/// A loaded map, in OccupancyGrid layout.
pub(crate) struct RosMap {
    pub width: usize,
    pub height: usize,
    pub resolution: f64,
    pub origin: [f64; 2],
    pub occupancy: Vec<i8>,
}

struct Params {
    image: PathBuf,
    resolution: f64,
    origin: [f64; 2],
    negate: bool,
    occupied_thresh: f64,
    free_thresh: f64,
    mode: MapMode,
}

pub(crate) fn load(yaml_path: &Path) -> Result<RosMap> {
    let params = read_yaml(yaml_path)?;
    let image = image::read(&params.image)?;
    Ok(RosMap {
        width: image.width,
        height: image.height,
        resolution: params.resolution,
        origin: params.origin,
        occupancy: occupancy(&image, &params),
    })
}

/// What image format the regular file at `path` begins as (`PGM`, `PNG`), if any: a map's image
/// given where its YAML is expected. Anything but a regular file is left to the reader (a FIFO
/// is not opened: that would wait for a writer).
fn image_format(path: &Path) -> Option<&'static str> {
    use std::io::Read;
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return None;
    }
    let mut head = [0u8; 8];
    let read = std::fs::File::open(path).ok()?.read(&mut head).ok()?;
    match &head[..read] {
        [b'P', b'2' | b'5', ..] => Some("PGM"),
        [0x89, b'P', b'N', b'G', ..] => Some("PNG"),
        _ => None,
    }
}

fn read_yaml(path: &Path) -> Result<Params> {
    let malformed = |message: String| Error::MapYaml {
        path: path.to_path_buf(),
        message,
    };
    let expected = "a map_server map is read from its YAML file, which names the image \
                    (image: ..., resolution: ..., origin: [x, y, yaw])";
    if let Some(format) = image_format(path) {
        return Err(malformed(format!(
            "this is a {format} image, not a YAML file: {expected}"
        )));
    }
    let text = match crate::file::read_text(path, crate::file::MAX_YAML_BYTES) {
        Err(Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::InvalidData => {
            return Err(malformed(format!("this is not text (UTF-8): {expected}")));
        }
        text => text?,
    };
    let docs = crate::yaml::load(&text).map_err(malformed)?;
    let doc = match docs.first() {
        Some(doc @ Yaml::Hash(_)) => doc,
        _ => {
            return Err(malformed(
                "the document is not a mapping of keys to values".to_string(),
            ))
        }
    };
    let keys = Keys { path, doc };
    let image = keys.string("image")?;
    if image.is_empty() {
        return Err(keys.invalid("image", "is empty".to_string()));
    }
    // Relative to the YAML's folder; `join` keeps an absolute image path as it is.
    let folder = path.parent().unwrap_or(Path::new(""));
    let resolution = keys.number("resolution")?;
    // The bounds of every costmap (`check_geometry`), said here with the file and key.
    if !(resolution > 0.0 && resolution <= super::MAX_RESOLUTION) {
        return Err(keys.invalid(
            "resolution",
            format!(
                "is {resolution}, but must be positive and at most {} m",
                super::MAX_RESOLUTION
            ),
        ));
    }
    let origin = keys.origin()?;
    Ok(Params {
        image: folder.join(image),
        resolution,
        origin,
        negate: keys.negate()?,
        occupied_thresh: keys.number("occupied_thresh")?,
        free_thresh: keys.number("free_thresh")?,
        mode: keys.mode()?,
    })
}

/// Typed access to the YAML's keys, with errors naming the file and the key.
struct Keys<'a> {
    path: &'a Path,
    doc: &'a Yaml,
}

impl Keys<'_> {
    fn get(&self, key: &'static str) -> Result<&Yaml> {
        match &self.doc[key] {
            Yaml::BadValue => Err(Error::MapKeyMissing {
                path: self.path.to_path_buf(),
                key,
            }),
            value => Ok(value),
        }
    }

    fn invalid(&self, key: &'static str, message: String) -> Error {
        Error::MapKeyInvalid {
            path: self.path.to_path_buf(),
            key,
            message,
        }
    }

    fn string(&self, key: &'static str) -> Result<&str> {
        let value = self.get(key)?;
        value
            .as_str()
            .ok_or_else(|| self.invalid(key, format!("must be a string, got {}", describe(value))))
    }

    fn number(&self, key: &'static str) -> Result<f64> {
        let value = self.get(key)?;
        as_number(value)
            .ok_or_else(|| self.invalid(key, format!("must be a finite number, got {}", describe(value))))
    }

    fn origin(&self) -> Result<[f64; 2]> {
        let value = self.get("origin")?;
        let numbers: Option<Vec<f64>> = value
            .as_vec()
            .and_then(|items| items.iter().map(as_number).collect());
        match numbers.as_deref() {
            Some(&[x, y, _]) if !(x.abs() <= super::MAX_ORIGIN && y.abs() <= super::MAX_ORIGIN) => Err(self
                .invalid(
                    "origin",
                    format!(
                        "is [{x}, {y}, ..], but x and y must be within +-{:.0e} m",
                        super::MAX_ORIGIN
                    ),
                )),
            Some(&[x, y, yaw]) if yaw.abs() <= YAW_TOLERANCE => Ok([x, y]),
            Some(&[_, _, yaw]) => Err(Error::RotatedMapOrigin {
                path: self.path.to_path_buf(),
                yaw,
            }),
            _ => Err(self.invalid(
                "origin",
                format!(
                    "must be a list of 3 finite numbers [x, y, yaw], got {}",
                    describe(value)
                ),
            )),
        }
    }

    fn negate(&self) -> Result<bool> {
        match self.get("negate")? {
            Yaml::Integer(i) => Ok(*i != 0),
            Yaml::Boolean(b) => Ok(*b),
            other => Err(self.invalid(
                "negate",
                format!("must be 0, 1, true or false, got {}", describe(other)),
            )),
        }
    }

    fn mode(&self) -> Result<MapMode> {
        let mode = match &self.doc["mode"] {
            Yaml::BadValue => return Ok(MapMode::Trinary),
            Yaml::String(mode) => mode.clone(),
            other => describe(other),
        };
        match mode.as_str() {
            "trinary" => Ok(MapMode::Trinary),
            "scale" => Ok(MapMode::Scale),
            "raw" => Ok(MapMode::Raw),
            _ => Err(Error::UnsupportedMapMode {
                path: self.path.to_path_buf(),
                mode,
            }),
        }
    }
}

/// A finite number from a YAML integer or real.
fn as_number(value: &Yaml) -> Option<f64> {
    let number = match value {
        Yaml::Integer(i) => *i as f64,
        Yaml::Real(_) => value.as_f64()?,
        _ => return None,
    };
    number.is_finite().then_some(number)
}

/// The OccupancyGrid data of the image, by map_server's rules (see the module docs).
fn occupancy(image: &Image, params: &Params) -> Vec<i8> {
    let per_pixel = image.samples_per_pixel();
    let max = f64::from(image.max);
    let mut data = vec![-1i8; image.width * image.height];
    for (i, pixel) in image.samples.chunks_exact(per_pixel).enumerate() {
        let (row, col) = (i / image.width, i % image.width);
        let grid_row = image.height - 1 - row;
        data[grid_row * image.width + col] = pixel_occupancy(pixel, image, max, params);
    }
    data
}

fn pixel_occupancy(pixel: &[u16], image: &Image, max: f64, params: &Params) -> i8 {
    let colour = &pixel[..image.colour];
    let alpha = image.alpha.then(|| pixel[image.colour]);
    // A grey pixel is three equal channels to map_server, which matters once alpha joins in.
    let (mut sum, mut count) = if image.colour == 1 {
        (3.0 * f64::from(colour[0]), 3.0)
    } else {
        (colour.iter().map(|&c| f64::from(c)).sum(), 3.0)
    };
    if let (MapMode::Trinary, Some(a)) = (params.mode, alpha) {
        sum += f64::from(a);
        count += 1.0;
    }
    let shade = sum / count / max;
    let occ = if params.negate { shade } else { 1.0 - shade };
    match params.mode {
        MapMode::Trinary => threshold(occ, params).unwrap_or(-1),
        MapMode::Scale => {
            if alpha.is_some_and(|a| a != image.max) {
                -1
            } else {
                threshold(occ, params).unwrap_or_else(|| scaled(occ, params))
            }
        }
        MapMode::Raw => {
            let value = (shade * 255.0).round();
            if (0.0..=100.0).contains(&value) {
                value as i8
            } else {
                -1
            }
        }
    }
}

/// 100 above the occupied threshold, 0 below the free one, `None` in between.
fn threshold(occ: f64, params: &Params) -> Option<i8> {
    if params.occupied_thresh < occ {
        Some(100)
    } else if occ < params.free_thresh {
        Some(0)
    } else {
        None
    }
}

/// Scale mode between the thresholds: linear onto 0..100, rounded half to even (`std::rint`).
fn scaled(occ: f64, params: &Params) -> i8 {
    let value = ((occ - params.free_thresh) / (params.occupied_thresh - params.free_thresh) * 100.0)
        .round_ties_even();
    if value.is_finite() {
        value.clamp(0.0, 100.0) as i8
    } else {
        // Equal thresholds leave 0 / 0 here; map_server's behaviour is undefined, ours unknown.
        -1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(mode: MapMode, negate: bool) -> Params {
        Params {
            image: PathBuf::new(),
            resolution: 0.05,
            origin: [0.0, 0.0],
            negate,
            occupied_thresh: 0.65,
            free_thresh: 0.25,
            mode,
        }
    }

    fn grey(samples: Vec<u16>, alpha: bool) -> Image {
        let per = 1 + usize::from(alpha);
        Image {
            width: samples.len() / per,
            height: 1,
            colour: 1,
            alpha,
            max: 255,
            samples,
        }
    }

    #[test]
    fn trinary_thresholds_and_negate() {
        // occ = 1 - v/255: 0 -> 1.0 (occupied), 254 -> 0.004 (free), 205 -> 0.196 (free),
        // 128 -> 0.498 (unknown), 89 -> 0.651 (occupied), 90 -> 0.647 (unknown).
        let image = grey(vec![0, 254, 205, 128, 89, 90], false);
        assert_eq!(
            occupancy(&image, &params(MapMode::Trinary, false)),
            [100, 0, 0, -1, 100, -1]
        );
        assert_eq!(
            occupancy(&image, &params(MapMode::Trinary, true)),
            [0, 100, 100, -1, -1, -1]
        );
    }

    #[test]
    fn trinary_averages_alpha_in() {
        // Black opaque: (0 + 0 + 0 + 255) / 4 = 63.75 -> occ 0.75 -> occupied. Black transparent:
        // occ 1 -> occupied. White transparent: (3 * 255 + 0) / 4 -> occ 0.25 -> unknown.
        let image = grey(vec![0, 255, 0, 0, 255, 0, 255, 255], true);
        assert_eq!(
            occupancy(&image, &params(MapMode::Trinary, false)),
            [100, 100, -1, 0]
        );
    }

    #[test]
    fn scale_maps_between_the_thresholds_and_transparency_is_unknown() {
        // v = 140: occ = 0.45098 -> (0.45098 - 0.25) / 0.4 * 100 = 50.2 -> 50.
        let image = grey(vec![140, 255, 140, 254, 0, 255], true);
        assert_eq!(occupancy(&image, &params(MapMode::Scale, false)), [50, -1, 100]);
    }

    #[test]
    fn raw_is_the_pixel_value() {
        let image = grey(vec![0, 37, 100, 101, 255], false);
        assert_eq!(
            occupancy(&image, &params(MapMode::Raw, true)),
            [0, 37, 100, -1, -1]
        );
    }

    #[test]
    fn rgb_channels_are_averaged() {
        let image = Image {
            width: 2,
            height: 1,
            colour: 3,
            alpha: false,
            max: 255,
            samples: vec![255, 0, 0, 10, 20, 30],
        };
        // (255 + 0 + 0) / 3 = 85 -> occ 0.667 -> occupied; 20 -> occupied.
        assert_eq!(occupancy(&image, &params(MapMode::Trinary, false)), [100, 100]);
        assert_eq!(occupancy(&image, &params(MapMode::Raw, false)), [85, 20]);
    }

    #[test]
    fn the_top_image_row_is_the_highest_grid_row() {
        let image = Image {
            width: 2,
            height: 2,
            colour: 1,
            alpha: false,
            max: 255,
            samples: vec![0, 255, 255, 255],
        };
        assert_eq!(
            occupancy(&image, &params(MapMode::Trinary, false)),
            [0, 0, 100, 0]
        );
    }
}
