//! Resolving the mesh file names of URDFs and scene files to paths.
//!
//! - `package://<pkg>/<rest>`: `<dir>/<pkg>/<rest>` for each of the given package folders, then
//!   for each folder of `ROS_PACKAGE_PATH` (ROS 1), then `<prefix>/share/<pkg>/<rest>` for each
//!   prefix of `AMENT_PREFIX_PATH` (ROS 2); a folder that is itself the package (its name is
//!   `<pkg>`) also gives `<dir>/<rest>`. Packages are looked for directly inside each folder:
//!   there is no recursive crawl as `rospack` does.
//! - `file:///abs/path` (or `file://localhost/abs/path`), with `%XX` escapes decoded: that path.
//!   `file://` followed by a relative path is taken as a plain relative path.
//! - Any other text without a scheme: a path, relative to the base folder (the URDF's or scene
//!   file's folder) when one is given, else to the working directory.
//!
//! The first candidate that is an existing regular file wins; when none is, the error lists every
//! candidate in the order tried.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Where mesh URIs are looked for.
///
/// ```
/// use basepose::UriResolver;
///
/// let dir = std::env::temp_dir().join(format!("basepose-uri-doc-{}", std::process::id()));
/// std::fs::create_dir_all(dir.join("my_robot/meshes"))?;
/// std::fs::write(dir.join("my_robot/meshes/arm.stl"), b"")?;
/// let resolver = UriResolver::new().with_package_dirs([&dir]).with_ros_package_path(None);
/// assert_eq!(resolver.resolve("package://my_robot/meshes/arm.stl")?, dir.join("my_robot/meshes/arm.stl"));
/// let err = resolver.resolve("package://my_robot/meshes/leg.stl").unwrap_err();
/// assert!(err.to_string().contains("leg.stl")); // and names every place tried
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct UriResolver {
    base_dir: Option<PathBuf>,
    package_dirs: Vec<PathBuf>,
    ros_package_path: Vec<PathBuf>,
    ament_prefix_path: Vec<PathBuf>,
}

impl UriResolver {
    /// A resolver with no base folder and no package folders, searching the folders of the
    /// `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH` environment variables as they are now.
    pub fn new() -> Self {
        UriResolver::default()
            .with_ros_package_path(std::env::var_os("ROS_PACKAGE_PATH").as_deref())
            .with_ament_prefix_path(std::env::var_os("AMENT_PREFIX_PATH").as_deref())
    }

    /// Resolves relative paths against `dir` (the folder of the URDF or scene file).
    pub fn with_base_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.base_dir = Some(dir.into());
        self
    }

    /// Adds folders that hold packages as sub-folders named after them, searched before the
    /// environment's, in order.
    pub fn with_package_dirs<P: Into<PathBuf>>(mut self, dirs: impl IntoIterator<Item = P>) -> Self {
        self.package_dirs.extend(dirs.into_iter().map(Into::into));
        self
    }

    /// Replaces the `ROS_PACKAGE_PATH` folders with those of `value` (a `:`-separated list on
    /// Unix, as the variable holds it; `None` for none).
    pub fn with_ros_package_path(mut self, value: Option<&OsStr>) -> Self {
        self.ros_package_path = split(value);
        self
    }

    /// Replaces the `AMENT_PREFIX_PATH` prefixes with those of `value` (`None` for none).
    pub fn with_ament_prefix_path(mut self, value: Option<&OsStr>) -> Self {
        self.ament_prefix_path = split(value);
        self
    }

    /// The base folder, if any.
    pub fn base_dir(&self) -> Option<&Path> {
        self.base_dir.as_deref()
    }

    /// The path of the existing regular file `uri` names.
    ///
    /// # Errors
    /// [`Error::InvalidUri`] for a scheme other than `package://` and `file://`, or a
    /// `package://` URI without a package or a path in it; [`Error::NotAFile`] when none of the
    /// paths tried is a regular file but one is something else (a directory, a device);
    /// [`Error::MeshNotFound`] listing every path tried when none exists.
    pub fn resolve(&self, uri: &str) -> Result<PathBuf> {
        let candidates = self.candidates(uri)?;
        if let Some(found) = candidates.iter().find(|p| p.is_file()) {
            return Ok(found.clone());
        }
        let other = candidates
            .iter()
            .find_map(|p| std::fs::metadata(p).ok().map(|m| (p, m.file_type())));
        match other {
            Some((path, kind)) => Err(Error::NotAFile {
                path: path.clone(),
                kind: crate::file::file_kind(&kind),
            }),
            None => Err(Error::MeshNotFound {
                uri: uri.to_string(),
                tried: candidates,
            }),
        }
    }

    /// Every path `uri` may name, in the order [`UriResolver::resolve`] tries them.
    ///
    /// # Errors
    /// [`Error::InvalidUri`] as for [`UriResolver::resolve`].
    pub fn candidates(&self, uri: &str) -> Result<Vec<PathBuf>> {
        let invalid = |message: &str| Error::InvalidUri {
            uri: uri.to_string(),
            message: message.to_string(),
        };
        if let Some(rest) = uri.strip_prefix("package://") {
            let (package, path) = rest.split_once('/').unwrap_or((rest, ""));
            let path = path.trim_start_matches('/');
            if package.is_empty() {
                return Err(invalid("it names no package (package://<package>/<path>)"));
            }
            if path.is_empty() {
                return Err(invalid("it names no file inside the package"));
            }
            let mut candidates = Vec::new();
            for dir in self.package_dirs.iter().chain(&self.ros_package_path) {
                candidates.push(dir.join(package).join(path));
                if dir.file_name() == Some(OsStr::new(package)) {
                    candidates.push(dir.join(path));
                }
            }
            for prefix in &self.ament_prefix_path {
                candidates.push(prefix.join("share").join(package).join(path));
            }
            return Ok(candidates);
        }
        if let Some(rest) = uri.strip_prefix("file://") {
            let rest = rest
                .strip_prefix("localhost")
                .filter(|r| r.starts_with('/'))
                .unwrap_or(rest);
            let decoded = percent_decode(rest).ok_or_else(|| invalid("it has a malformed %-escape"))?;
            return Ok(vec![self.plain(Path::new(&decoded))]);
        }
        if let Some((scheme, _)) = uri.split_once("://") {
            let is_scheme = !scheme.is_empty()
                && scheme.starts_with(|c: char| c.is_ascii_alphabetic())
                && scheme
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c));
            if is_scheme {
                return Err(invalid(&format!(
                    "basepose resolves package:// and file:// URIs and paths, not {scheme}://"
                )));
            }
        }
        if uri.is_empty() {
            return Err(invalid("it is empty"));
        }
        Ok(vec![self.plain(Path::new(uri))])
    }

    /// A plain path: absolute as it is, relative against the base folder when there is one.
    fn plain(&self, path: &Path) -> PathBuf {
        match &self.base_dir {
            Some(dir) if path.is_relative() => dir.join(path),
            _ => path.to_path_buf(),
        }
    }
}

/// The non-empty folders of a path-list variable.
fn split(value: Option<&OsStr>) -> Vec<PathBuf> {
    value
        .map(|v| {
            std::env::split_paths(v)
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default()
}

/// `%XX` escapes decoded; `None` for a malformed escape or a result that is not UTF-8.
fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bare() -> UriResolver {
        UriResolver::default()
    }

    #[test]
    fn candidates_follow_the_documented_order() {
        let resolver = bare()
            .with_base_dir("/urdf")
            .with_package_dirs(["/a", "/b/robot"])
            .with_ros_package_path(Some(OsStr::new("/ros1:/ws/src/robot:")))
            .with_ament_prefix_path(Some(OsStr::new("/opt/ros/humble")));
        let got = resolver.candidates("package://robot/meshes/x.dae").unwrap();
        let expected: Vec<PathBuf> = [
            "/a/robot/meshes/x.dae",
            "/b/robot/robot/meshes/x.dae",
            "/b/robot/meshes/x.dae",
            "/ros1/robot/meshes/x.dae",
            "/ws/src/robot/robot/meshes/x.dae",
            "/ws/src/robot/meshes/x.dae",
            "/opt/ros/humble/share/robot/meshes/x.dae",
        ]
        .iter()
        .map(PathBuf::from)
        .collect();
        assert_eq!(got, expected);
        assert_eq!(
            resolver.candidates("m/x.stl").unwrap(),
            [PathBuf::from("/urdf/m/x.stl")]
        );
        assert_eq!(
            resolver.candidates("/abs/x.stl").unwrap(),
            [PathBuf::from("/abs/x.stl")]
        );
        assert_eq!(
            resolver.candidates("file:///abs/my%20mesh.stl").unwrap(),
            [PathBuf::from("/abs/my mesh.stl")]
        );
        assert_eq!(
            resolver.candidates("file://localhost/abs/x.stl").unwrap(),
            [PathBuf::from("/abs/x.stl")]
        );
        assert_eq!(
            bare().candidates("rel/x.stl").unwrap(),
            [PathBuf::from("rel/x.stl")]
        );
    }

    #[test]
    fn unusable_uris_are_refused() {
        for (uri, says) in [
            ("package:///meshes/x.stl", "no package"),
            ("package://robot", "no file"),
            ("package://robot/", "no file"),
            ("http://example.com/x.stl", "not http://"),
            ("file:///bad%zz", "%-escape"),
            ("", "empty"),
        ] {
            let err = bare().candidates(uri).unwrap_err();
            assert!(matches!(err, Error::InvalidUri { .. }), "{uri}: {err}");
            assert!(err.to_string().contains(says), "{uri}: {err}");
        }
    }
}
