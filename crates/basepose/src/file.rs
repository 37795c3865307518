//! Reading the files basepose is given (URDFs, map YAMLs and images, meshes, scenes): regular
//! files only, and never more than a stated number of bytes.
//!
//! A FIFO would block `open` until a writer appears and `/dev/zero` never ends, so the file's
//! type is checked before it is opened, and the read stops one byte past the cap.

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// The most bytes read from a URDF or SRDF file (64 MiB; TIAGo's expanded URDF is 200 kB).
pub const MAX_XML_BYTES: u64 = 64 << 20;
/// The most bytes read from a map YAML or a scene file (16 MiB).
pub const MAX_YAML_BYTES: u64 = 16 << 20;
/// The most bytes read from a map image (1 GiB).
pub const MAX_BINARY_BYTES: u64 = 1 << 30;
/// The most bytes read from a mesh file (STL, COLLADA or OBJ): 64 MiB. Reading and hulling a mesh
/// takes several times its size in memory (crafted COLLADA files of 64 MiB, within the reader's
/// bounds on nodes and instances, peak at 0.4 to 0.9 GB), so a mesh's peak stays well under 2 GB;
/// the largest real robot mesh in reach (AMIGO's `bottomcovers.dae`) has 3.2 MB.
pub const MAX_MESH_BYTES: u64 = 64 << 20;

/// The bytes of the regular file at `path`, at most `limit` of them.
///
/// # Errors
/// [`Error::Io`] when the file cannot be opened or read, [`Error::NotAFile`] for a directory,
/// FIFO, socket or device, [`Error::FileTooLarge`] when it holds more than `limit` bytes.
pub(crate) fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let io = |source: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let metadata = std::fs::metadata(path).map_err(io)?;
    if !metadata.is_file() {
        return Err(Error::NotAFile {
            path: path.to_path_buf(),
            kind: file_kind(&metadata.file_type()),
        });
    }
    let too_large = |size: u64| Error::FileTooLarge {
        path: path.to_path_buf(),
        size,
        limit,
    };
    if metadata.len() > limit {
        return Err(too_large(metadata.len()));
    }
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// The text of the regular file at `path` (UTF-8), at most `limit` bytes of it.
///
/// # Errors
/// Those of [`read_bytes`], and [`Error::Io`] (kind `InvalidData`) for text that is not UTF-8.
pub(crate) fn read_text(path: &Path, limit: u64) -> Result<String> {
    let bytes = read_bytes(path, limit)?;
    String::from_utf8(bytes).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()),
    })
}

/// What a file that is not a regular file is, in words.
pub(crate) fn file_kind(kind: &std::fs::FileType) -> &'static str {
    if kind.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if kind.is_socket() {
            return "a socket";
        }
        if kind.is_char_device() || kind.is_block_device() {
            return "a device";
        }
    }
    "not a regular file"
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("basepose-file-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_regular_file_is_read_up_to_the_cap() {
        let dir = temp_dir("cap");
        let path = dir.join("ten.txt");
        std::fs::write(&path, "0123456789").unwrap();
        assert_eq!(read_text(&path, 10).unwrap(), "0123456789");
        let err = read_bytes(&path, 9).unwrap_err();
        assert!(
            matches!(
                err,
                Error::FileTooLarge {
                    size: 10,
                    limit: 9,
                    ..
                }
            ),
            "{err}"
        );
        assert!(
            err.to_string()
                .contains("ten.txt: it is 10 bytes, larger than 9 bytes"),
            "{err}"
        );
    }

    #[test]
    fn directories_and_devices_are_refused_by_kind() {
        let dir = temp_dir("kind");
        let err = read_bytes(&dir, 100).unwrap_err();
        assert!(
            matches!(
                err,
                Error::NotAFile {
                    kind: "a directory",
                    ..
                }
            ),
            "{err}"
        );
        #[cfg(unix)]
        {
            let err = read_bytes(Path::new("/dev/zero"), 100).unwrap_err();
            assert!(matches!(err, Error::NotAFile { kind: "a device", .. }), "{err}");
            let fifo = dir.join("pipe");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                let err = read_bytes(&fifo, 100).unwrap_err();
                assert!(
                    matches!(
                        err,
                        Error::NotAFile {
                            kind: "a FIFO (named pipe)",
                            ..
                        }
                    ),
                    "{err}"
                );
            }
        }
    }

    #[test]
    fn a_missing_file_is_an_io_error_naming_it() {
        let err = read_bytes(Path::new("/nonexistent/basepose.urdf"), 100).unwrap_err();
        assert!(matches!(err, Error::Io { .. }));
        assert!(err.to_string().contains("/nonexistent/basepose.urdf"));
    }

    #[test]
    fn text_that_is_not_utf8_is_refused() {
        let dir = temp_dir("utf8");
        let path = dir.join("latin1.txt");
        std::fs::write(&path, [0x66, 0xff, 0x6f]).unwrap();
        assert!(matches!(read_text(&path, 100), Err(Error::Io { .. })));
    }
}
