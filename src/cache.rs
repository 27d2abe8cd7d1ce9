//! lamina's on-disk caches of derived data: SPIR-V, the pipeline cache, mip chains, the
//! tangent frames of big meshes and the built-in scenes' procedural textures. Every entry is
//! keyed by the content it was derived from and, where lamina's own code derives it, by the
//! fingerprint of that code ([`ContentHash::derived`]), so a stale entry is never found; entries are written to a temporary name and
//! renamed, so a concurrent reader never sees half a file; and a missing, truncated or
//! foreign file is a miss, never an error — deriving again is always safe.

use std::path::{Path, PathBuf};

use crate::scene::{ColorSpace, MipRule, NormalEncoding, Texture};

/// The default cache folder: `LAMINA_CACHE_DIR`, else `$XDG_CACHE_HOME/lamina`, else
/// `~/.cache/lamina`. `LAMINA_CACHE_DIR=off` disables the disk caches.
pub fn default_cache_dir() -> Option<PathBuf> {
    match std::env::var_os("LAMINA_CACHE_DIR") {
        Some(v) if v == "off" => None,
        // Empty is unset (`LAMINA_CACHE_DIR= lamina …` would otherwise fill the current folder).
        Some(v) if !v.is_empty() => Some(PathBuf::from(v)),
        _ => std::env::var_os("XDG_CACHE_HOME")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
            .map(|d| d.join("lamina")),
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename; failures are logged, not
/// returned (a cache that cannot be written only costs time). A cache folder that cannot be
/// written fails every entry of a run (about twenty), so each folder's first failure is a
/// warning and the rest are debug messages.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) {
    let Some(dir) = path.parent() else { return };
    let name = path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default();
    let tmp = dir.join(format!(".{}.{name}", std::process::id()));
    let ok = std::fs::create_dir_all(dir)
        .and_then(|_| std::fs::write(&tmp, bytes))
        .and_then(|_| std::fs::rename(&tmp, path));
    if let Err(e) = ok {
        let _ = std::fs::remove_file(&tmp);
        // The folder reported: the cache folder the file is in (its entries' subfolders
        // fail alike), else the file's own.
        let folder = default_cache_dir().filter(|root| path.starts_with(root)).unwrap_or_else(|| dir.to_path_buf());
        static WARNED: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());
        let mut warned = WARNED.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if warned.contains(&folder) {
            log::debug!("could not write cache file {}: {e}", path.display());
        } else {
            warned.push(folder);
            log::warn!(
                "could not write cache file {}: {e} (later failures in this folder are not reported; \
                 LAMINA_CACHE_DIR names another, `off` turns the caches off)",
                path.display()
            );
        }
    }
}

/// Magic of a [`write_sealed`] file's trailer.
const SEAL: &[u8; 8] = b"LAMSEAL1";

/// [`write_atomic`] with a trailer: a magic and the [`ContentHash`] of `bytes`, which
/// [`read_sealed`] checks. For what a driver is handed as it is (SPIR-V, pipeline cache data):
/// a truncated or damaged file must be a miss, since a driver may crash on bad SPIR-V.
pub(crate) fn write_sealed(path: &Path, bytes: &[u8]) {
    let hash = ContentHash::default().add(bytes).finish();
    write_atomic(path, &[bytes, SEAL.as_slice(), &hash.to_le_bytes()].concat());
}

/// The contents of a [`write_sealed`] file whose trailer matches them; `None` for anything
/// else (missing, truncated, damaged, written by an older build).
pub(crate) fn read_sealed(path: &Path) -> Option<Vec<u8>> {
    let mut bytes = std::fs::read(path).ok()?;
    let body = bytes.len().checked_sub(16)?;
    let (seal, hash) = bytes[body..].split_at(8);
    let hash = u64::from_le_bytes(hash.try_into().ok()?);
    if seal != SEAL || ContentHash::default().add(&bytes[..body]).finish() != hash {
        return None;
    }
    bytes.truncate(body);
    Some(bytes)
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

/// The fingerprint of this build's code (`build.rs` hashes `src/`, `Cargo.toml` and
/// `Cargo.lock`).
pub(crate) const CODE_FINGERPRINT: &str = env!("LAMINA_SOURCE_HASH");

impl ContentHash {
    /// A key for data that this build's code derives: `what` (the kind of data) and the code's
    /// fingerprint, so a build with different code — a changed generator, filter or tangent
    /// algorithm — never reads another build's entry.
    pub fn derived(what: &str) -> Self {
        let mut h = Self::default();
        h.add(b"lamina").add(CODE_FINGERPRINT.as_bytes()).add(what.as_bytes());
        h
    }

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

/// A texture that lamina's code generates from `key` alone (the built-in scenes' procedural
/// maps): read from the disk cache when this build wrote it before, else made by `make` and
/// written. `key` must name everything the texture depends on besides the code (the
/// generator and its arguments). Returns the texture and whether it came from the cache.
///
/// Why: generating the built-in scenes' maps (noise, bevels, lettering, the sky) is most of a
/// warm start's time; reading them back is a few milliseconds.
pub(crate) fn generated_texture(
    dir: Option<&Path>,
    key: &str,
    make: impl FnOnce() -> crate::Result<Texture>,
) -> crate::Result<(Texture, bool)> {
    let path = dir.map(|d| {
        let h = ContentHash::derived("procedural texture").add(key.as_bytes()).finish();
        d.join("textures").join(format!("{h:016x}.tex"))
    });
    if let Some(t) = path.as_deref().and_then(|p| read_texture(p, key)) {
        return Ok((t, true));
    }
    let t = make()?;
    if let Some(p) = &path {
        write_atomic(p, &encode_texture(&t, key));
    }
    Ok((t, false))
}

const TEXTURE_MAGIC: &[u8; 8] = b"LAMTEX02";

fn mips_tag(m: MipRule) -> u8 {
    match m {
        MipRule::Average => 0,
        MipRule::NormalSpread(NormalEncoding::Xyz) => 1,
        MipRule::NormalSpread(NormalEncoding::Xy) => 2,
        MipRule::NormalSpread(NormalEncoding::Octahedral) => 3,
    }
}

/// The file: magic, then length-prefixed key and name, width, height, layers, colour space,
/// mip rule, whether the floats are 16-bit UNORM values, and the length-prefixed RGBA8 bytes
/// and RGBA32F floats.
fn encode_texture(t: &Texture, key: &str) -> Vec<u8> {
    let mut b = TEXTURE_MAGIC.to_vec();
    let mut bytes = |v: &[u8]| {
        b.extend((v.len() as u64).to_le_bytes());
        b.extend_from_slice(v);
    };
    bytes(key.as_bytes());
    bytes(t.name.as_bytes());
    bytes(&[t.width, t.height, t.layers].map(u32::to_le_bytes).concat());
    bytes(&[t.color_space as u8, mips_tag(t.mips), u8::from(t.unorm16)]);
    bytes(&t.rgba8);
    bytes(bytemuck::cast_slice(&t.rgba32f));
    b
}

/// The texture in `path` if it is a whole file written for `key` whose sizes agree; anything
/// else (missing, truncated, another key, another layout) is a miss.
fn read_texture(path: &Path, key: &str) -> Option<Texture> {
    let file = std::fs::read(path).ok()?;
    let mut rest = file.strip_prefix(TEXTURE_MAGIC.as_slice())?;
    let mut next = || -> Option<&[u8]> {
        let len = u64::from_le_bytes(rest.get(..8)?.try_into().ok()?) as usize;
        let v = rest.get(8..8 + len)?;
        rest = &rest[8 + len..];
        Some(v)
    };
    if next()? != key.as_bytes() {
        return None;
    }
    let name = String::from_utf8(next()?.to_vec()).ok()?;
    let dims = next()?;
    let word = |i: usize| Some(u32::from_le_bytes(dims.get(4 * i..4 * i + 4)?.try_into().ok()?));
    let (width, height, layers) = (word(0)?, word(1)?, word(2)?);
    let modes = next()?;
    let (space_tag, mip_tag, unorm16) = (*modes.first()?, *modes.get(1)?, *modes.get(2)? == 1);
    let color_space =
        [ColorSpace::Srgb, ColorSpace::Linear, ColorSpace::Float].into_iter().find(|c| *c as u8 == space_tag)?;
    let mips = [
        MipRule::Average,
        MipRule::NormalSpread(NormalEncoding::Xyz),
        MipRule::NormalSpread(NormalEncoding::Xy),
        MipRule::NormalSpread(NormalEncoding::Octahedral),
    ]
    .into_iter()
    .find(|m| mips_tag(*m) == mip_tag)?;
    let rgba8 = next()?.to_vec();
    let floats = next()?;
    if !rest.is_empty() || floats.len() % 4 != 0 {
        return None;
    }
    let rgba32f: Vec<f32> = floats.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let texels = width as usize * height as usize * layers as usize * 4;
    let sizes_agree = width > 0
        && height > 0
        && (layers == 1 || (layers == 6 && width == height))
        && if color_space == ColorSpace::Float {
            rgba8.is_empty() && rgba32f.len() == texels && rgba32f.iter().all(|v| v.is_finite())
        } else {
            rgba32f.is_empty() && rgba8.len() == texels
        };
    let unorm16_agrees = !unorm16 || color_space == ColorSpace::Float;
    (sizes_agree && unorm16_agrees).then_some(Texture {
        name,
        width,
        height,
        layers,
        rgba8,
        rgba32f,
        color_space,
        mips,
        unorm16,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_textures_read_back_and_a_bad_file_is_a_miss() {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/tmp-procedural-cache");
        let _ = std::fs::remove_dir_all(&dir);
        let rgba8 = Texture::new("grid", 3, 2, (0..24).collect(), ColorSpace::Linear)
            .unwrap()
            .with_normal_spread(NormalEncoding::Octahedral);
        let float = Texture::new_float("light", 2, 1, vec![0.5, 1.5, -2.0, 1.0, 0.0, 1e-9, 3.0, 1.0]).unwrap();
        let same = |a: &Texture, b: &Texture| {
            (&a.name, a.width, a.height, a.layers, a.color_space, a.mips, a.unorm16, &a.rgba8, &a.rgba32f)
                == (&b.name, b.width, b.height, b.layers, b.color_space, b.mips, b.unorm16, &b.rgba8, &b.rgba32f)
        };
        for (key, t) in [("grid 3x2", &rgba8), ("light 2x1", &float)] {
            let (made, hit) = generated_texture(Some(&dir), key, || Ok(t.clone())).unwrap();
            assert!(!hit && same(&made, t));
            let (read, hit) = generated_texture(Some(&dir), key, || panic!("`{key}` was generated twice")).unwrap();
            assert!(hit && same(&read, t), "`{key}` read back differently");
        }
        // Every file found is the grid's or the light's; cut one short and it is a miss again.
        let files: Vec<PathBuf> = std::fs::read_dir(dir.join("textures")).unwrap().map(|e| e.unwrap().path()).collect();
        assert_eq!(files.len(), 2);
        for f in &files {
            let bytes = std::fs::read(f).unwrap();
            assert!(read_texture(f, "another key").is_none(), "a file answered for another key");
            std::fs::write(f, &bytes[..bytes.len() - 1]).unwrap();
        }
        let (again, hit) = generated_texture(Some(&dir), "grid 3x2", || Ok(rgba8.clone())).unwrap();
        assert!(!hit && same(&again, &rgba8), "a truncated file was read");
        // No folder: no cache.
        assert!(!generated_texture(None, "grid 3x2", || Ok(rgba8.clone())).unwrap().1);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_sealed_file_reads_back_only_whole_and_unchanged() {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/tmp-sealed-cache");
        let path = dir.join("f.bin");
        let body: Vec<u8> = (0..=255).collect();
        write_sealed(&path, &body);
        assert_eq!(read_sealed(&path).as_deref(), Some(body.as_slice()));
        let sealed = std::fs::read(&path).unwrap();
        for (what, bytes) in [
            ("cut short", sealed[..sealed.len() - 1].to_vec()),
            ("its body cut", [&sealed[..100], &sealed[sealed.len() - 16..]].concat()),
            ("a byte changed", [&sealed[..7], &[sealed[7] ^ 1], &sealed[8..]].concat()),
            ("unsealed", body.clone()),
            ("empty", Vec::new()),
        ] {
            std::fs::write(&path, bytes).unwrap();
            assert!(read_sealed(&path).is_none(), "a file {what} was read");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn hash_sees_every_byte_and_the_split() {
        let h = |parts: &[&[u8]]| parts.iter().fold(ContentHash::default(), |mut h, p| *h.add(p)).finish();
        assert_eq!(h(&[b"abcdefghij"]), h(&[b"abcdefghij"]));
        assert_ne!(h(&[b"abcdefghij"]), h(&[b"abcdefghik"]));
        assert_ne!(h(&[b"abc", b"def"]), h(&[b"abcd", b"ef"]));
        assert_ne!(h(&[b""]), h(&[b"\0"]));
    }
}
