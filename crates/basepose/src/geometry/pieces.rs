//! Mesh files as obstacle pieces: their convex hull or their decomposition ([`super::decompose`])
//! as [`Concave`] asks, each decomposition computed once per file content, scale and resolution.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

use super::concave::{
    closed_volume, decompose, Concave, Decomposition, CONCAVE_AUTO_RATIO, DECOMPOSITION_RESOLUTION,
};
use super::hull::{content_hash, ConvexHull};
use super::mesh::{check_scale, MeshFormat, TriangleMesh};
use crate::error::{Error, Result};

/// What identifies a cached decomposition: the file, its content, the scale and the resolution.
#[derive(Clone, PartialEq, Eq, Hash)]
struct Key {
    path: PathBuf,
    content: [u64; 2],
    scale: [u64; 3],
    resolution: u32,
}

/// The most decompositions the process keeps (least recently used dropped first).
pub const DECOMPOSITION_CACHE_ENTRIES: usize = 64;

type Cached = Arc<Decomposition>;

/// A use counter and the cached decompositions with their last use.
type Store = (u64, HashMap<Key, (Cached, u64)>);

fn cache() -> MutexGuard<'static, Store> {
    static CACHE: OnceLock<Mutex<Store>> = OnceLock::new();
    CACHE
        .get_or_init(|| Mutex::new((0, HashMap::new())))
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The pieces of the mesh file at `path` scaled by `scale` as `concave` asks: one (its convex
/// hull, from [`crate::convex_hull`]) or its [`decompose`]d pieces, computed once per file
/// content, scale and resolution and then shared (the last [`DECOMPOSITION_CACHE_ENTRIES`]).
///
/// # Errors
/// Those of [`crate::convex_hull`] and [`decompose`] ([`Concave::Auto`] falls back to the hull
/// where [`decompose`] refuses a mesh).
pub fn mesh_pieces(
    path: impl AsRef<Path>,
    scale: [f64; 3],
    concave: Concave,
) -> Result<Vec<Arc<ConvexHull>>> {
    let path = path.as_ref();
    if concave == Concave::Never {
        return Ok(vec![super::hull::convex_hull(path, scale)?]);
    }
    let format = MeshFormat::from_path(path)?;
    check_scale(path, scale)?;
    let bytes = crate::file::read_bytes(path, crate::file::MAX_MESH_BYTES)?;
    let canonical = std::fs::canonicalize(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let key = Key {
        path: canonical,
        content: content_hash(&bytes),
        scale: scale.map(|s| (s + 0.0).to_bits()),
        resolution: DECOMPOSITION_RESOLUTION,
    };
    let cached = {
        let mut guard = cache();
        guard.0 += 1;
        let now = guard.0;
        guard.1.get_mut(&key).map(|(d, used)| {
            *used = now;
            Arc::clone(d)
        })
    };
    let decomposition = match cached {
        Some(d) => Some(d),
        None => {
            let mesh = TriangleMesh::from_bytes(&bytes, format, scale, path)?;
            drop(bytes);
            let wanted = match concave {
                Concave::Always => true,
                _ => {
                    let (closed, volume) = closed_volume(&mesh);
                    let hull = super::hull::convex_hull(path, scale)?;
                    closed && hull.volume() > CONCAVE_AUTO_RATIO * volume
                }
            };
            if !wanted {
                None
            } else {
                match decompose(&mesh, DECOMPOSITION_RESOLUTION) {
                    Ok(d) => Some(remember(key, d)),
                    Err(e) if concave == Concave::Always => return Err(e),
                    Err(_) => None,
                }
            }
        }
    };
    match decomposition {
        Some(d)
            if concave == Concave::Always
                || (d.closed && d.hull_volume > CONCAVE_AUTO_RATIO * d.mesh_volume) =>
        {
            Ok(d.pieces.clone())
        }
        _ => Ok(vec![super::hull::convex_hull(path, scale)?]),
    }
}

fn remember(key: Key, decomposition: Decomposition) -> Cached {
    let mut guard = cache();
    let (clock, entries) = &mut *guard;
    *clock += 1;
    let now = *clock;
    if let Some((d, used)) = entries.get_mut(&key) {
        *used = now;
        return Arc::clone(d);
    }
    while entries.len() >= DECOMPOSITION_CACHE_ENTRIES {
        let Some(oldest) = entries
            .iter()
            .min_by_key(|(_, (_, used))| *used)
            .map(|(k, _)| k.clone())
        else {
            break;
        };
        entries.remove(&oldest);
    }
    let d = Arc::new(decomposition);
    entries.insert(key, (Arc::clone(&d), now));
    d
}

/// Empties the decomposition cache.
pub fn clear_decomposition_cache() {
    cache().1.clear();
}
