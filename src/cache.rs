//! lamina's on-disk caches of derived data: SPIR-V, the pipeline cache and the tangent frames
//! of big meshes. Every entry is keyed by the content it was derived from (and lamina's
//! version), so a stale entry is never found; entries are written to a temporary name and
//! renamed, so a concurrent reader never sees half a file; and a missing, truncated or
//! foreign file is a miss, never an error — deriving again is always safe.

use std::path::{Path, PathBuf};

/// The default cache folder: `LAMINA_CACHE_DIR`, else `$XDG_CACHE_HOME/lamina`, else
/// `~/.cache/lamina`. `LAMINA_CACHE_DIR=off` disables the disk caches.
pub fn default_cache_dir() -> Option<PathBuf> {
    match std::env::var_os("LAMINA_CACHE_DIR") {
        Some(v) if v == "off" => None,
        Some(v) => Some(PathBuf::from(v)),
        None => std::env::var_os("XDG_CACHE_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
            .map(|d| d.join("lamina")),
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename; failures are logged, not
/// returned (a cache that cannot be written only costs time).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) {
    let Some(dir) = path.parent() else { return };
    let name = path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default();
    let tmp = dir.join(format!(".{}.{name}", std::process::id()));
    let ok = std::fs::create_dir_all(dir)
        .and_then(|_| std::fs::write(&tmp, bytes))
        .and_then(|_| std::fs::rename(&tmp, path));
    if let Err(e) = ok {
        log::warn!("could not write cache file {}: {e}", path.display());
        let _ = std::fs::remove_file(&tmp);
    }
}

/// A fast 64-bit content hash for cache keys (not cryptographic): eight bytes at a time,
/// multiply–xorshift mixing, fast enough to key a 100 MB mesh in tens of milliseconds.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ContentHash(u64);

impl Default for ContentHash {
    fn default() -> Self {
        Self(0x9e37_79b9_7f4a_7c15)
    }
}

impl ContentHash {
    fn mix(&mut self, word: u64) {
        let x = (self.0 ^ word).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        self.0 = (x ^ (x >> 31)).wrapping_mul(0x94d0_49bb_1331_11eb) ^ (x >> 29);
    }

    /// Adds `bytes` (and their length, so concatenations of different splits differ).
    pub fn add(&mut self, bytes: &[u8]) -> &mut Self {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.mix(u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]));
        }
        let mut tail = [0u8; 8];
        tail[..chunks.remainder().len()].copy_from_slice(chunks.remainder());
        self.mix(u64::from_le_bytes(tail));
        self.mix(bytes.len() as u64);
        self
    }

    /// The hash so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_sees_every_byte_and_the_split() {
        let h = |parts: &[&[u8]]| parts.iter().fold(ContentHash::default(), |mut h, p| *h.add(p)).finish();
        assert_eq!(h(&[b"abcdefghij"]), h(&[b"abcdefghij"]));
        assert_ne!(h(&[b"abcdefghij"]), h(&[b"abcdefghik"]));
        assert_ne!(h(&[b"abc", b"def"]), h(&[b"abcd", b"ef"]));
        assert_ne!(h(&[b""]), h(&[b"\0"]));
    }
}
